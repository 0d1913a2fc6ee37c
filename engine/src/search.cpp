#include <algorithm>
#include <cstdint>
#include <optional>
#include <sstream>
#include <string>
#include <tuple>
#include <unordered_set>
#include <utility>
#include <vector>

#include "projection.h"
#include "strategy.h"
#include "text.h"

namespace funnelras::internal {
namespace {

/// Deterministic best-first search over the candidates of both rules (the projection windows
/// and the time inside the obstacle on every component and side with room), scored by the
/// next trajectory's first-hit time, then by control effort; the first verified success is
/// returned. It spends at most the simulations the paper's rule could with all its restarts.
class SearchStrategy final : public SynthesisStrategy {
 public:
  RunResult Run(RunContext& context) override;
};

/// Lower is better: a success, then a later first hit, then fewer circumvents and less effort.
std::tuple<int, double, std::size_t, double> Score(const Evaluation& e) {
  if (e.success()) return {0, 0.0, e.circumvents.size(), e.effort};
  if (!e.simulated()) return {3, 0.0, e.circumvents.size(), e.effort};
  if (!e.hit) return {2, 0.0, e.circumvents.size(), e.effort};
  return {1, -e.hit->t_enter, e.circumvents.size(), e.effort};
}

// What the search keeps of the nodes it may still expand (their times, positions and
// circumvents: 24 bytes a sample in the plane). Past it the worst of them are dropped, so that,
// with the best node's whole trajectory and the simulation under way, the search's memory is
// bounded whatever its budget (a 15-wall maze spends 550 simulations; the server allows 10,200).
constexpr std::size_t kFrontierBytes = std::size_t{64} << 20;

// The bytes of what an open node keeps.
std::size_t KeptBytes(const Evaluation& e) {
  return e.sim.trajectory.t.capacity() * sizeof(double) +
         static_cast<std::size_t>(e.positions.size()) * sizeof(double) +
         e.circumvents.capacity() * sizeof(Circumvent);
}

// A node's circumvents (obstacle, component, side, window to 6 digits) as the 64-bit FNV-1a
// hash of their text: the text itself grows with the depth, and the search keeps one a node.
std::uint64_t Key(const std::vector<Circumvent>& cs) {
  std::ostringstream k;
  for (const auto& c : cs) {
    k << c.obstacle << ':' << c.dim << ':' << static_cast<int>(c.side) << ':' << c.t_enter << ':'
      << c.t_exit << ';';
  }
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (const char ch : k.str()) hash = (hash ^ static_cast<unsigned char>(ch)) * 0x100000001b3ULL;
  return hash;
}

RunResult SearchStrategy::Run(RunContext& context) {
  RunResult run = context.NewRun();
  run.attempts = 1;
  const AlgorithmParams& algo = context.algorithm();
  // The same simulation budget the paper's rule could spend with all its restarts.
  const int budget = std::max(1, algo.max_iterations * (algo.restarts + 1));
  std::vector<Evaluation> nodes;
  std::vector<int> depth;
  // Whether a node may still be expanded: it has a hit and room for another circumvent, and
  // was neither expanded nor dropped.
  std::vector<bool> open;
  std::vector<std::size_t> kept;  // what an open node keeps, in bytes
  std::size_t frontier_bytes = 0;
  int dropped = 0;
  std::unordered_set<std::uint64_t> seen;
  // Only the best node so far (the first of the lowest score) can become the run, and a node
  // that is not the best never becomes it. The others keep what expanding them reads (the
  // times, the positions, the circumvents) while they are open, and nothing of their
  // trajectory once closed. A long search then neither holds every trajectory it made nor
  // frees them all at its end, past the deadline.
  std::size_t leader = 0;
  const auto release = [&](std::size_t n) {
    if (n == leader) return;
    Evaluation& e = nodes[n];
    Trajectory& tr = e.sim.trajectory;
    for (auto* column : {&tr.x, &tr.xdot, &tr.u, &tr.alpha, &tr.lower, &tr.upper}) {
      std::vector<Vector>().swap(*column);
    }
    if (open[n]) return;
    std::vector<double>().swap(tr.t);
    e.positions.resize(0, 0);
    std::vector<Circumvent>().swap(e.circumvents);
  };
  const auto close = [&](std::size_t n) {
    open[n] = false;
    frontier_bytes -= kept[n];
    kept[n] = 0;
    release(n);
  };
  const auto add = [&](Evaluation e, int d, const std::optional<Candidate>& choice) {
    IterationRecord record = context.Record(e, static_cast<int>(nodes.size()), d);
    if (choice) record.choice = Choice{choice->dim, choice->side, choice->why};
    run.log.push_back(std::move(record));
    nodes.push_back(std::move(e));
    depth.push_back(d);
    std::size_t n = nodes.size() - 1;
    open.push_back(nodes[n].hit.has_value() && d < algo.max_iterations);
    kept.push_back(open[n] ? KeptBytes(nodes[n]) : 0);
    frontier_bytes += kept[n];
    if (n > 0 && Score(nodes[n]) < Score(nodes[leader])) std::swap(leader, n);
    release(n);  // the node that is not the leader now: the new one, or the one it replaced
    // Over the cap, the open nodes that would be expanded last go first (never the leader,
    // which is the best).
    while (frontier_bytes > kFrontierBytes) {
      std::optional<std::size_t> worst;
      for (std::size_t m = 0; m < nodes.size(); ++m) {
        if (!open[m] || m == leader) continue;
        if (!worst || !(Score(nodes[m]) < Score(nodes[*worst]))) worst = m;
      }
      if (!worst) break;
      close(*worst);
      ++dropped;
    }
  };
  add(context.Evaluate({}), 0, std::nullopt);
  seen.insert(Key({}));
  while (true) {
    // The best node found so far; a verified success ends the search.
    const std::size_t best = leader;
    if (nodes[best].success()) {
      context.Adopt(std::move(nodes[best]), &run);
      run.status = RunStatus::kSuccess;
      return context.Finish(std::move(run));
    }
    if (nodes.back().sim.status == SimulationStatus::kStopped) {
      context.Adopt(std::move(nodes[best]), &run);
      const std::string why = run.log.back().outcome;  // before `run` is moved (see Iterate)
      return context.Stopped(std::move(run), why);
    }
    // Expand the best open node.
    std::optional<std::size_t> next;
    for (std::size_t n = 0; n < nodes.size(); ++n) {
      if (!open[n]) continue;
      if (!next || Score(nodes[n]) < Score(nodes[*next])) next = n;
    }
    if (!next || static_cast<int>(nodes.size()) >= budget) {
      std::string why =
          !next ? "every candidate was tried"
                : "the search budget of " + std::to_string(budget) + " simulations ran out";
      if (dropped > 0) {
        why += " (" + std::to_string(dropped) +
               " open candidates were dropped to bound the search's memory)";
      }
      const std::string outcome = context.Outcome(nodes[best]);
      context.Adopt(std::move(nodes[best]), &run);
      run.status = RunStatus::kFailed;
      run.reason = "no controller found: " + why + "; the best candidate " + outcome;
      return context.Finish(std::move(run));
    }
    const Evaluation& parent = nodes[*next];
    const Hit hit = *parent.hit;
    std::vector<Candidate> candidates =
        ProjectionCandidates(context, hit, parent, parent.circumvents);
    const auto& shape = *context.arena().obstacles[static_cast<std::size_t>(hit.obstacle)].shape;
    for (int i = 0; i < context.model().constrained_size(); ++i) {
      for (Side side : {Side::kLower, Side::kUpper}) {
        if (!context.SideFits(shape, i, side)) continue;
        candidates.push_back(Candidate{i, side, hit.t_enter, hit.t_exit, 0.0,
                                       "the time inside the obstacle, " +
                                           internal::ComponentName(i) + ", " + ToString(side) +
                                           " side"});
      }
    }
    const std::vector<Circumvent> base = parent.circumvents;
    const int d = depth[*next] + 1;
    close(*next);  // `parent` is not read past here
    for (const Candidate& c : candidates) {
      if (static_cast<int>(nodes.size()) >= budget) break;
      std::vector<Circumvent> child = context.With(base, hit, c, /*merge=*/true);
      if (!seen.insert(Key(child)).second) continue;
      add(context.Evaluate(std::move(child)), d, c);
      if (nodes.back().success() || nodes.back().sim.status == SimulationStatus::kStopped) break;
    }
  }
}

}  // namespace

std::unique_ptr<SynthesisStrategy> MakeSearchStrategy() {
  return std::make_unique<SearchStrategy>();
}

}  // namespace funnelras::internal
