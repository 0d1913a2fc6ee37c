#include <algorithm>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "projection.h"
#include "strategy.h"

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

RunResult SearchStrategy::Run(RunContext& context) {
  RunResult run = context.NewRun();
  run.attempts = 1;
  const AlgorithmParams& algo = context.algorithm();
  // The same simulation budget the paper's rule could spend with all its restarts.
  const int budget = std::max(1, algo.max_iterations * (algo.restarts + 1));
  std::vector<Evaluation> nodes;
  std::vector<int> depth;
  std::vector<bool> expanded;
  std::set<std::string> seen;
  const auto key = [](const std::vector<Circumvent>& cs) {
    std::ostringstream k;
    for (const auto& c : cs) {
      k << c.obstacle << ':' << c.dim << ':' << static_cast<int>(c.side) << ':' << c.t_enter << ':'
        << c.t_exit << ';';
    }
    return k.str();
  };
  // Only the best node so far (the first of the lowest score) can become the run, and a node
  // that is not the best never becomes it: the others keep of their trajectory only what
  // expanding them reads (the times and the positions). A long search then neither holds every
  // trajectory it made nor frees them all at its end, past the deadline.
  std::size_t leader = 0;
  const auto slim = [](Evaluation& e) {
    Trajectory& tr = e.sim.trajectory;
    for (auto* column : {&tr.x, &tr.xdot, &tr.u, &tr.alpha, &tr.lower, &tr.upper}) {
      std::vector<Vector>().swap(*column);
    }
  };
  const auto add = [&](Evaluation e, int d, const std::optional<Candidate>& choice) {
    IterationRecord record = context.Record(e, static_cast<int>(nodes.size()), d);
    if (choice) record.choice = Choice{choice->dim, choice->side, choice->why};
    run.log.push_back(std::move(record));
    nodes.push_back(std::move(e));
    depth.push_back(d);
    expanded.push_back(false);
    if (nodes.size() == 1) return;
    if (Score(nodes.back()) < Score(nodes[leader])) {
      slim(nodes[leader]);
      leader = nodes.size() - 1;
    } else {
      slim(nodes.back());
    }
  };
  add(context.Evaluate({}), 0, std::nullopt);
  seen.insert(key({}));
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
    // Expand the best unexpanded node that has a hit and room for another circumvent.
    std::optional<std::size_t> open;
    for (std::size_t n = 0; n < nodes.size(); ++n) {
      if (expanded[n] || !nodes[n].hit || depth[n] >= algo.max_iterations) continue;
      if (!open || Score(nodes[n]) < Score(nodes[*open])) open = n;
    }
    if (!open || static_cast<int>(nodes.size()) >= budget) {
      const std::string why =
          !open ? "every candidate was tried"
                : "the search budget of " + std::to_string(budget) + " simulations ran out";
      const std::string outcome = context.Outcome(nodes[best]);
      context.Adopt(std::move(nodes[best]), &run);
      run.status = RunStatus::kFailed;
      run.reason = "no controller found: " + why + "; the best candidate " + outcome;
      return context.Finish(std::move(run));
    }
    expanded[*open] = true;
    const Evaluation& parent = nodes[*open];
    const Hit hit = *parent.hit;
    std::vector<Candidate> candidates =
        ProjectionCandidates(context, hit, parent, parent.circumvents);
    const auto& shape = *context.arena().obstacles[static_cast<std::size_t>(hit.obstacle)].shape;
    for (int i = 0; i < context.model().constrained_size(); ++i) {
      for (Side side : {Side::kLower, Side::kUpper}) {
        if (!context.SideFits(shape, i, side)) continue;
        candidates.push_back(Candidate{i, side, hit.t_enter, hit.t_exit, 0.0,
                                       "the time inside the obstacle, component " +
                                           std::to_string(i) + ", " + ToString(side) + " side"});
      }
    }
    const std::vector<Circumvent> base = parent.circumvents;
    const int d = depth[*open] + 1;
    for (const Candidate& c : candidates) {
      if (static_cast<int>(nodes.size()) >= budget) break;
      std::vector<Circumvent> child = context.With(base, hit, c, /*merge=*/true);
      if (!seen.insert(key(child)).second) continue;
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
