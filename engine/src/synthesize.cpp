#include "funnelras/synthesize.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <tuple>

#include "funnelras/verify.h"
#include "hit.h"
#include "text.h"

namespace funnelras {

const char* ToString(RunStatus status) {
  switch (status) {
    case RunStatus::kSuccess:
      return "success";
    case RunStatus::kFailed:
      return "failed";
    case RunStatus::kRejected:
      return "rejected";
  }
  return "unknown";
}

AdaptiveFunnel BuildFunnel(const Scenario& scenario, std::vector<Circumvent> circumvents) {
  // The robot's centre lives in the state space shrunk by its radius.
  Box space = scenario.state_space;
  space.lower.array() += scenario.params.robot.radius;
  space.upper.array() -= scenario.params.robot.radius;
  return AdaptiveFunnel(ReachFunnel(space, scenario.eta(), scenario.params.funnel),
                        std::move(circumvents), scenario.params.adaptation,
                        scenario.params.smooth_max);
}

namespace internal {
namespace {

/// SplitMix64: a small, fully specified generator, so a seed means the same draws everywhere.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t Next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  bool Coin() { return (Next() >> 63) != 0; }
  std::size_t Below(std::size_t count) { return static_cast<std::size_t>(Next() % count); }

 private:
  std::uint64_t state_;
};

std::string Fmt(double value) { return Short(value, 3); }

/// Why a trajectory that avoids every obstacle still fails the spec, or empty if it holds.
std::string ReachStayProblem(const Scenario& scenario, const std::vector<int>& constrained,
                             const Trajectory& tr, SimulationStatus status) {
  for (std::size_t s = 0; s < tr.size(); ++s) {
    for (std::size_t k = 0; k < constrained.size(); ++k) {
      const double v = tr.x[s][constrained[k]];
      const auto i = static_cast<Eigen::Index>(k);
      if (v < scenario.state_space.lower[i] || v > scenario.state_space.upper[i]) {
        return "leaves the state space at t = " + Fmt(tr.t[s]) + " s (component " +
               std::to_string(k) + ")";
      }
    }
  }
  if (status == SimulationStatus::kCertified) return {};
  Vector end(static_cast<Eigen::Index>(constrained.size()));
  for (std::size_t k = 0; k < constrained.size(); ++k) {
    end[static_cast<Eigen::Index>(k)] = tr.x.back()[constrained[k]];
  }
  if (!scenario.target.box.Contains(end)) {
    return "avoids every obstacle but does not reach the target by the horizon (t = " +
           Fmt(tr.t_end()) + " s)";
  }
  return "reaches the target, but by the horizon (t = " + Fmt(tr.t_end()) +
         " s) the funnel does not lie inside it, so staying is not guaranteed (α has not "
         "decayed: see MATH.md Erratum 6; a longer horizon or sharper sign may help)";
}

/// One simulated controller and what its trajectory does.
struct Evaluation {
  std::vector<Circumvent> circumvents;
  SimulationResult sim;
  Eigen::MatrixXd positions;  // constrained components per sample
  std::optional<Hit> hit;     // the first obstacle come closer to than the clearance
  std::string problem;        // without a hit: why reach or stay fails (empty: success)
  double effort = 0.0;
  std::optional<Metrics> metrics;  // measured by the verifier, when it ran

  bool simulated() const {
    return sim.status == SimulationStatus::kHorizon || sim.status == SimulationStatus::kCertified;
  }
  bool success() const { return simulated() && !hit && problem.empty(); }
};

/// A (component, side, window) to circumvent the hit obstacle with, and why.
struct Candidate {
  int dim = 0;
  Side side = Side::kLower;
  double t_enter = 0.0;
  double t_exit = 0.0;
  double cost = 0.0;  // how far the trajectory must be pushed (projection rule)
  std::string why;
};

class RunSynthesizer {
 public:
  /// `scenario` is the arena the robot's centre sees (Inflated, radius 0); `original` is the
  /// user's, against which the metrics are measured.
  RunSynthesizer(const Scenario& scenario, const Scenario& original,
                 const ControlAffineModel& model, const SynthesisOptions& options,
                 const StopCondition& stop, std::size_t index)
      : scenario_(scenario),
        original_(original),
        model_(model),
        options_(options),
        stop_(stop),
        rng_(scenario.params.algorithm.seed ^ (0x5851f42d4c957f2dULL * (index + 1))) {}

  RunResult Run(const Vector& start) {
    start_ = start;
    switch (scenario_.params.algorithm.strategy) {
      case Strategy::kPaper:
        return Iterate(scenario_.params.algorithm.restarts, /*paper=*/true);
      case Strategy::kProjection: {
        // Deterministic: a restart would repeat the same choices. Where the projection
        // windows trap the trajectory (two obstacles' circumvents can hold it in a corner
        // between them), the paper's rule with its restarts takes over, so the strategy never
        // does worse than the paper's.
        RunResult projection = Iterate(0, /*paper=*/false);
        if (projection.status == RunStatus::kSuccess || projection.stopped) return projection;
        RunResult paper = Iterate(scenario_.params.algorithm.restarts, /*paper=*/true);
        const int offset = projection.attempts;
        for (auto& record : paper.log) record.attempt += offset;
        paper.log.insert(paper.log.begin(), std::make_move_iterator(projection.log.begin()),
                         std::make_move_iterator(projection.log.end()));
        paper.attempts += offset;
        if (paper.status != RunStatus::kSuccess) {
          paper.reason = "the projection windows failed (" + projection.reason +
                         "), and so did the paper's rule: " + paper.reason;
        }
        return paper;
      }
      case Strategy::kSearch:
        return Search();
    }
    return {};
  }

 private:
  // --- Shared ------------------------------------------------------------------------------

  Evaluation Evaluate(std::vector<Circumvent> circumvents) {
    Evaluation e;
    e.circumvents = std::move(circumvents);
    const AdaptiveFunnel funnel = BuildFunnel(scenario_, e.circumvents);
    e.sim = Simulate(model_, funnel, scenario_.params.controller.gain, start_,
                     scenario_.params.algorithm.horizon, scenario_.target.box, scenario_.obstacles,
                     options_.simulation, stop_);
    if (!e.simulated()) return e;
    e.positions = Positions(e.sim.trajectory, model_.constrained());
    bool stopped = false;
    e.hit = FirstHit(e.sim.trajectory, e.positions, &stopped);
    if (stopped) {  // many obstacles: the hit test itself can outlast the deadline
      e.sim.status = SimulationStatus::kStopped;
      e.sim.reason = "stopped by the caller's deadline while testing the obstacles";
      e.hit.reset();
      return e;
    }
    if (!e.hit) {
      e.problem = ReachStayProblem(scenario_, model_.constrained(), e.sim.trajectory, e.sim.status);
    }
    if (!e.hit && e.problem.empty()) {
      // Every would-be success goes through the independent verifier, on the continuous path
      // and against the user's arena. A path that comes closer than the clearance to an
      // obstacle between the samples the hit test saw is a hit like any other.
      const Verification v = Verify(original_, e.circumvents, e.sim.trajectory);
      e.metrics = v.metrics;
      if (v.contact) {
        e.hit = Hit{v.contact->obstacle, v.contact->obstacle_id, v.contact->t_enter,
                    v.contact->t_exit};
      } else if (!v.ok()) {
        e.problem = "fails the verifier: it " + v.violations.front();
      }
    }
    e.effort = ControlEffort(e.sim.trajectory);
    return e;
  }

  /// What an evaluation concluded, in words, for the iteration log.
  static std::string Outcome(const Evaluation& e) {
    if (e.sim.status == SimulationStatus::kFailed) return "the closed loop failed: " + e.sim.reason;
    if (e.sim.status == SimulationStatus::kStopped) return e.sim.reason;
    if (e.hit) {
      return "comes within the clearance of obstacle \"" + e.hit->obstacle_id + "\" at t = " +
             Fmt(e.hit->t_enter) + " s";
    }
    if (!e.problem.empty()) return "the trajectory " + e.problem;
    return "reach, avoid and stay hold";
  }

  IterationRecord Record(const Evaluation& e, int attempt, int iteration) const {
    IterationRecord record;
    record.attempt = attempt;
    record.iteration = iteration;
    record.hit = e.hit;
    record.outcome = Outcome(e);
    if (options_.keep_iteration_trajectories) record.trajectory = e.sim.trajectory;
    return record;
  }

  /// Moves an evaluation into the run as its controller and trajectory.
  void Adopt(Evaluation&& e, RunResult* run) {
    run->circumvents = std::move(e.circumvents);
    run->iterations = static_cast<int>(run->circumvents.size());
    run->trajectory = std::move(e.sim.trajectory);
    run->end = e.sim.status;
    adopted_metrics_ = std::move(e.metrics);
  }

  /// The run's metrics: the verifier's, when it measured the adopted trajectory.
  RunResult Finish(RunResult run) {
    if (adopted_metrics_) {
      run.metrics = *adopted_metrics_;
    } else if (!run.trajectory.empty()) {
      run.metrics = ComputeMetrics(original_, run.trajectory);
    }
    return run;
  }

  RunResult Stopped(RunResult run, const std::string& why) {
    run.stopped = true;
    run.status = RunStatus::kFailed;
    run.reason = "stopped before a controller was found (" + why + ")";
    return Finish(std::move(run));
  }

  /// ĵ = argmin_j t̲^j (eqn:firstobs with Erratum 4). Sets *stopped, and gives up, when the
  /// stop condition fires (checked every 64 obstacles).
  std::optional<Hit> FirstHit(const Trajectory& trajectory, const Eigen::MatrixXd& positions,
                              bool* stopped) {
    std::optional<Hit> first;
    for (std::size_t j = 0; j < scenario_.obstacles.size(); ++j) {
      if ((j & 63) == 63 && stop_.ShouldStop()) {
        *stopped = true;
        return std::nullopt;
      }
      const auto& obstacle = scenario_.obstacles[j];
      const auto hit = FindHit(trajectory, positions, model_.constrained(), *obstacle.shape);
      if (hit && (!first || hit->t_enter < first->t_enter)) {
        first = Hit{static_cast<int>(j), obstacle.id, hit->t_enter, hit->t_exit};
      }
    }
    return first;
  }

  double Tolerance() const {
    const Box& space = scenario_.state_space;
    return 1e-9 * std::max(1.0, (space.upper - space.lower).maxCoeff());
  }

  /// Whether a circumvent on this side of component i can keep the opened funnel inside X:
  /// the room beyond the obstacle must exceed μ + δB (Erratum 3).
  bool SideFits(const Shape& shape, int i, Side side) const {
    const Box& space = scenario_.state_space;
    const auto [lo, hi] = shape.Projection(i);
    const double need = scenario_.params.adaptation.mu + scenario_.params.circumvent.margin_height;
    return side == Side::kLower ? space.upper[i] - hi > need : lo - space.lower[i] > need;
  }

  std::vector<Circumvent> With(std::vector<Circumvent> circumvents, const Hit& hit,
                               const Candidate& c, bool merge) const {
    const auto& obstacle = scenario_.obstacles[static_cast<std::size_t>(hit.obstacle)];
    const auto [lo, hi] = obstacle.shape->Projection(c.dim);
    double t_enter = c.t_enter;
    double t_exit = c.t_exit;
    if (merge) {
      // One obstacle, component and side: one wider window, not stacked bumps (stacking N
      // equal bumps shifts the smooth max by ln(N)/ν and narrows the funnel).
      for (auto it = circumvents.begin(); it != circumvents.end(); ++it) {
        if (it->obstacle == hit.obstacle && it->dim == c.dim && it->side == c.side) {
          t_enter = std::min(t_enter, it->t_enter);
          t_exit = std::max(t_exit, it->t_exit);
          circumvents.erase(it);
          break;
        }
      }
    }
    circumvents.push_back(MakeCircumvent(hit.obstacle, obstacle.id, c.dim, c.side, t_enter, t_exit,
                                         lo, hi, scenario_.state_space,
                                         scenario_.params.circumvent));
    return circumvents;
  }

  // --- Paper and projection: one circumvent per iteration -----------------------------------

  RunResult Iterate(int restarts, bool paper) {
    RunResult run;
    run.start = start_;
    const AlgorithmParams& algo = scenario_.params.algorithm;
    std::string last_outcome;
    for (int attempt = 0; attempt <= restarts; ++attempt) {
      run.attempts = attempt + 1;
      std::vector<Circumvent> circumvents;
      for (int iteration = 0;; ++iteration) {
        Evaluation e = Evaluate(circumvents);
        IterationRecord record = Record(e, attempt, iteration);
        const std::optional<Hit> hit = e.hit;
        std::optional<Candidate> choice;
        // The next controller starts from this one (the projection rule may drop a circumvent
        // that was shown not to work; the run keeps the one that made this trajectory).
        std::vector<Circumvent> next = e.circumvents;
        if (hit && iteration < algo.max_iterations) {
          choice = paper ? PaperChoice(*hit, e.sim.trajectory, e.positions)
                         : ProjectionChoice(*hit, e.sim.trajectory, e.positions, &next);
        }
        const bool success = e.success();
        const SimulationStatus status = e.sim.status;
        Adopt(std::move(e), &run);
        if (status == SimulationStatus::kStopped) {
          // Copied first: the order in which arguments are evaluated is unspecified, and clang
          // moves `run` (and its log) into the parameter before reading the outcome.
          const std::string why = record.outcome;
          run.log.push_back(std::move(record));
          return Stopped(std::move(run), why);
        }
        if (success) {
          run.log.push_back(std::move(record));
          run.status = RunStatus::kSuccess;
          return Finish(std::move(run));
        }
        if (!hit) {  // failed simulation, or avoids everything and misses reach or stay
          last_outcome = record.outcome;
          run.log.push_back(std::move(record));
          break;
        }
        if (iteration >= algo.max_iterations) {
          record.outcome = "still comes within the clearance of obstacle \"" + hit->obstacle_id +
                           "\" at t = " + Fmt(hit->t_enter) + " s after " +
                           std::to_string(iteration) + " circumvents (the iteration cap)";
          last_outcome = record.outcome;
          run.log.push_back(std::move(record));
          break;
        }
        if (!choice) {
          record.outcome = "obstacle \"" + hit->obstacle_id +
                           "\" cannot be circumvented: no component has room for the funnel "
                           "beside it";
          last_outcome = record.outcome;
          run.log.push_back(std::move(record));
          break;
        }
        record.choice = Choice{choice->dim, choice->side, choice->why};
        circumvents = With(std::move(next), *hit, *choice, /*merge=*/!paper);
        record.outcome = std::string(paper || circumvents.size() > run.circumvents.size()
                                         ? "added a circumvent on the "
                                         : "widened the circumvent on the ") +
                         ToString(choice->side) + " bound of component " +
                         std::to_string(choice->dim);
        run.log.push_back(std::move(record));
      }
    }
    run.status = RunStatus::kFailed;
    run.reason = "no controller found in " + std::to_string(run.attempts) +
                 " attempt(s) of up to " + std::to_string(algo.max_iterations) +
                 " circumvents; the last one: " + last_outcome;
    return Finish(std::move(run));
  }

  /// The paper's rule: i^ĵ = argmin_i t_i^ĵ (eqn:firstdim), random among ties; the side forced
  /// for a wall that touches a face of X, random otherwise; the window is [t̲, t̄]. Components
  /// in which the obstacle spans all of X cannot be circumvented and are skipped.
  std::optional<Candidate> PaperChoice(const Hit& hit, const Trajectory& trajectory,
                                       const Eigen::MatrixXd& positions) {
    const auto& shape = *scenario_.obstacles[static_cast<std::size_t>(hit.obstacle)].shape;
    const Box& space = scenario_.state_space;
    const double tol = Tolerance();
    std::vector<int> candidates;
    std::vector<double> entries;
    for (int i = 0; i < model_.constrained_size(); ++i) {
      const auto [lo, hi] = shape.Projection(i);
      if (lo <= space.lower[i] + tol && hi >= space.upper[i] - tol) continue;
      const auto entry = FirstProjectionEntry(
          trajectory, positions, i, model_.constrained()[static_cast<std::size_t>(i)], lo, hi);
      candidates.push_back(i);
      entries.push_back(entry.value_or(hit.t_enter));
    }
    if (candidates.empty()) return std::nullopt;
    double first = entries[0];
    for (double e : entries) first = std::min(first, e);
    std::vector<int> ties;
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      if (entries[c] <= first + 1e-9) ties.push_back(candidates[c]);
    }
    Candidate choice;
    choice.t_enter = hit.t_enter;
    choice.t_exit = hit.t_exit;
    choice.dim = ties.size() == 1 ? ties[0] : ties[rng_.Below(ties.size())];
    const auto [lo, hi] = shape.Projection(choice.dim);
    std::ostringstream why;
    why << "component " << choice.dim
        << " entered the obstacle's projection first (t = " << Fmt(first) << " s"
        << (ties.size() > 1 ? ", drawn among " + std::to_string(ties.size()) + " tied components"
                            : std::string())
        << "); ";
    if (lo <= space.lower[choice.dim] + tol) {
      choice.side = Side::kLower;
      why << "the obstacle touches the lower face";
    } else if (hi >= space.upper[choice.dim] - tol) {
      choice.side = Side::kUpper;
      why << "the obstacle touches the upper face";
    } else {
      choice.side = rng_.Coin() ? Side::kUpper : Side::kLower;
      why << "side drawn at random";
    }
    choice.why = why.str();
    return choice;
  }

  /// Every (component, side) the projection rule allows for this hit, cheapest first.
  std::vector<Candidate> ProjectionCandidates(
      const Hit& hit, const Trajectory& trajectory, const Eigen::MatrixXd& positions,
      const std::vector<Circumvent>& existing,
      const std::set<std::tuple<int, int, int>>& infeasible = {}) const {
    const auto& shape = *scenario_.obstacles[static_cast<std::size_t>(hit.obstacle)].shape;
    const int nc = model_.constrained_size();
    const auto count = static_cast<std::size_t>(positions.cols());
    // Samples at which each component is inside the obstacle's projection.
    std::vector<std::vector<bool>> inside(static_cast<std::size_t>(nc));
    for (int i = 0; i < nc; ++i) {
      const auto [lo, hi] = shape.Projection(i);
      auto& row = inside[static_cast<std::size_t>(i)];
      row.resize(count);
      for (std::size_t k = 0; k < count; ++k) {
        const double v = positions(i, static_cast<Eigen::Index>(k));
        row[k] = v >= lo && v <= hi;
      }
    }
    // The sample nearest the hit's entry: the window grows from there.
    const auto entry = static_cast<std::size_t>(
        std::lower_bound(trajectory.t.begin(), trajectory.t.end(), hit.t_enter) -
        trajectory.t.begin());
    const std::size_t anchor = std::min(entry, count - 1);
    std::vector<Candidate> out;
    for (int i = 0; i < nc; ++i) {
      const auto others_inside = [&](std::size_t k) {
        for (int j = 0; j < nc; ++j) {
          if (j != i && !inside[static_cast<std::size_t>(j)][k]) return false;
        }
        return true;
      };
      // Grow [first, last] around the anchor while every other component stays inside.
      std::size_t first = anchor, last = anchor;
      while (first > 0 && others_inside(first - 1)) --first;
      while (last + 1 < count && others_inside(last + 1)) ++last;
      // A window that runs to the end would hold the funnel off the target for good.
      if (last + 1 >= count) continue;
      // Before component i itself reaches the obstacle's slab the trajectory is outside the
      // obstacle whatever the others do: the window need not open earlier.
      while (first < anchor && !inside[static_cast<std::size_t>(i)][first]) ++first;
      const double t_enter = std::min(trajectory.t[first == 0 ? 0 : first - 1], hit.t_enter);
      const double t_exit = std::max(trajectory.t[last + 1], hit.t_exit);
      // A window open at t = 0 would put the start outside the funnel.
      if (t_enter < scenario_.params.circumvent.margin_time) continue;
      const auto [lo, hi] = shape.Projection(i);
      for (Side side : {Side::kLower, Side::kUpper}) {
        if (!SideFits(shape, i, side)) continue;
        if (infeasible.count({hit.obstacle, i, static_cast<int>(side)}) != 0) continue;
        Candidate c;
        c.dim = i;
        c.side = side;
        c.t_enter = t_enter;
        c.t_exit = t_exit;
        // How far into the forbidden slab the trajectory goes while the window is open.
        for (std::size_t k = first; k <= last; ++k) {
          const double v = positions(i, static_cast<Eigen::Index>(k));
          c.cost = std::max(c.cost, side == Side::kLower ? hi - v : v - lo);
        }
        std::ostringstream why;
        why << "while every other component is inside the obstacle's projection (t = "
            << Fmt(t_enter) << " to " << Fmt(t_exit) << " s), keep component " << i
            << (side == Side::kLower ? " above " : " below ") << Fmt(side == Side::kLower ? hi : lo)
            << " (push " << Fmt(std::max(c.cost, 0.0)) << ")";
        for (const auto& prior : existing) {
          if (prior.obstacle == hit.obstacle && prior.dim == i && prior.side == side) {
            c.cost = -std::numeric_limits<double>::infinity();  // keep the side chosen first
            why << "; the side chosen before for this obstacle";
          }
        }
        c.why = why.str();
        out.push_back(std::move(c));
      }
    }
    std::stable_sort(out.begin(), out.end(),
                     [](const Candidate& a, const Candidate& b) { return a.cost < b.cost; });
    return out;
  }

  std::optional<Candidate> ProjectionChoice(const Hit& hit, const Trajectory& trajectory,
                                            const Eigen::MatrixXd& positions,
                                            std::vector<Circumvent>* existing) {
    // The obstacle is entered while its own circumvent is active: that component and side
    // have been shown not to work; drop the circumvent and never choose them again for it.
    for (auto it = existing->begin(); it != existing->end(); ++it) {
      if (it->obstacle == hit.obstacle && hit.t_enter >= it->active_begin() &&
          hit.t_enter <= it->active_end()) {
        infeasible_.insert({it->obstacle, it->dim, static_cast<int>(it->side)});
        existing->erase(it);
        break;
      }
    }
    auto candidates = ProjectionCandidates(hit, trajectory, positions, *existing, infeasible_);
    if (!candidates.empty()) return candidates.front();
    // No window that ends: fall back to the time inside the obstacle, on the first component
    // and side that fit, keeping a side chosen before.
    const auto& shape = *scenario_.obstacles[static_cast<std::size_t>(hit.obstacle)].shape;
    for (const auto& prior : *existing) {
      if (prior.obstacle == hit.obstacle && SideFits(shape, prior.dim, prior.side)) {
        return Candidate{prior.dim,
                         prior.side,
                         hit.t_enter,
                         hit.t_exit,
                         0.0,
                         "no projection window ends before the target; the side chosen before "
                         "for this obstacle, over the time inside it"};
      }
    }
    for (int i = 0; i < model_.constrained_size(); ++i) {
      for (Side side : {Side::kLower, Side::kUpper}) {
        if (SideFits(shape, i, side) &&
            infeasible_.count({hit.obstacle, i, static_cast<int>(side)}) == 0) {
          return Candidate{i,
                           side,
                           hit.t_enter,
                           hit.t_exit,
                           0.0,
                           "no projection window ends before the target; the first component and "
                           "side with room, over the time inside the obstacle"};
        }
      }
    }
    return std::nullopt;
  }

  // --- Search: best-first over both rules' candidates ---------------------------------------

  /// Lower is better: a success, then a later first hit, then fewer circumvents and less effort.
  static std::tuple<int, double, std::size_t, double> Score(const Evaluation& e) {
    if (e.success()) return {0, 0.0, e.circumvents.size(), e.effort};
    if (!e.simulated()) return {3, 0.0, e.circumvents.size(), e.effort};
    if (!e.hit) return {2, 0.0, e.circumvents.size(), e.effort};
    return {1, -e.hit->t_enter, e.circumvents.size(), e.effort};
  }

  RunResult Search() {
    RunResult run;
    run.start = start_;
    run.attempts = 1;
    const AlgorithmParams& algo = scenario_.params.algorithm;
    // The same simulation budget the paper's rule could spend with all its restarts.
    const int budget = std::max(1, algo.max_iterations * (algo.restarts + 1));
    std::vector<Evaluation> nodes;
    std::vector<int> depth;
    std::vector<bool> expanded;
    std::set<std::string> seen;
    const auto key = [](const std::vector<Circumvent>& cs) {
      std::ostringstream k;
      for (const auto& c : cs) {
        k << c.obstacle << ':' << c.dim << ':' << static_cast<int>(c.side) << ':' << c.t_enter
          << ':' << c.t_exit << ';';
      }
      return k.str();
    };
    const auto add = [&](Evaluation e, int d, const std::optional<Candidate>& choice) {
      IterationRecord record = Record(e, static_cast<int>(nodes.size()), d);
      if (choice) record.choice = Choice{choice->dim, choice->side, choice->why};
      run.log.push_back(std::move(record));
      nodes.push_back(std::move(e));
      depth.push_back(d);
      expanded.push_back(false);
    };
    add(Evaluate({}), 0, std::nullopt);
    seen.insert(key({}));
    while (true) {
      // The best node found so far; a verified success ends the search.
      std::size_t best = 0;
      for (std::size_t n = 1; n < nodes.size(); ++n) {
        if (Score(nodes[n]) < Score(nodes[best])) best = n;
      }
      if (nodes[best].success()) {
        Adopt(std::move(nodes[best]), &run);
        run.status = RunStatus::kSuccess;
        return Finish(std::move(run));
      }
      if (nodes.back().sim.status == SimulationStatus::kStopped) {
        Adopt(std::move(nodes[best]), &run);
        const std::string why = run.log.back().outcome;  // before `run` is moved (see Iterate)
        return Stopped(std::move(run), why);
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
        const std::string outcome = Outcome(nodes[best]);
        Adopt(std::move(nodes[best]), &run);
        run.status = RunStatus::kFailed;
        run.reason = "no controller found: " + why + "; the best candidate " + outcome;
        return Finish(std::move(run));
      }
      expanded[*open] = true;
      const Evaluation& parent = nodes[*open];
      const Hit hit = *parent.hit;
      std::vector<Candidate> candidates =
          ProjectionCandidates(hit, parent.sim.trajectory, parent.positions, parent.circumvents);
      const auto& shape = *scenario_.obstacles[static_cast<std::size_t>(hit.obstacle)].shape;
      for (int i = 0; i < model_.constrained_size(); ++i) {
        for (Side side : {Side::kLower, Side::kUpper}) {
          if (!SideFits(shape, i, side)) continue;
          candidates.push_back(Candidate{i, side, hit.t_enter, hit.t_exit, 0.0,
                                         "the time inside the obstacle, component " +
                                             std::to_string(i) + ", " + ToString(side) + " side"});
        }
      }
      const std::vector<Circumvent> base = parent.circumvents;
      const int d = depth[*open] + 1;
      for (const Candidate& c : candidates) {
        if (static_cast<int>(nodes.size()) >= budget) break;
        std::vector<Circumvent> child = With(base, hit, c, /*merge=*/true);
        if (!seen.insert(key(child)).second) continue;
        add(Evaluate(std::move(child)), d, c);
        if (nodes.back().success() || nodes.back().sim.status == SimulationStatus::kStopped) break;
      }
    }
  }

  const Scenario& scenario_;
  const Scenario& original_;
  const ControlAffineModel& model_;
  const SynthesisOptions& options_;
  const StopCondition& stop_;
  Rng rng_;
  Vector start_;
  std::set<std::tuple<int, int, int>> infeasible_;  // (obstacle, dim, side) shown not to work
  std::optional<Metrics> adopted_metrics_;
};

/// Algorithm 1 for one start under params.controller.input_limit: the settings of
/// InputTuningGrid in order, until a success whose largest input is under the limit. When
/// none is, the success with the smallest peak comes back marked failed, with the reason.
RunResult RunWithInputLimit(const Scenario& work, const Scenario& original,
                            const ControlAffineModel& model, const SynthesisOptions& options,
                            const StopCondition& stop, std::size_t index) {
  InputLimitReport report;
  report.limit = original.params.controller.input_limit;
  std::optional<RunResult> first_failure, best;  // best: the success with the lowest peak
  CircumventTuning first_failure_tuning;
  bool cut_short = false;
  for (const CircumventTuning& tuning : InputTuningGrid(original.params.circumvent)) {
    if (report.tried > 0 && stop.ShouldStop()) {
      cut_short = true;
      break;
    }
    Scenario tuned_work = work;
    Scenario tuned_original = original;
    for (Scenario* s : {&tuned_work, &tuned_original}) {
      s->params.circumvent.smoothness = tuning.smoothness;
      s->params.circumvent.margin_time = tuning.margin_time;
    }
    RunResult run = RunSynthesizer(tuned_work, tuned_original, model, options, stop, index)
                        .Run(original.starts[index]);
    ++report.tried;
    cut_short = run.stopped;
    if (run.status == RunStatus::kSuccess) {
      ++report.succeeded;
      if (!best || run.metrics.max_abs_input < report.peak) {
        report.peak = run.metrics.max_abs_input;
        report.chosen = tuning;
        best = std::move(run);
      }
      report.met = report.peak <= report.limit;
      if (report.met) break;
    } else if (!first_failure) {
      first_failure_tuning = tuning;
      first_failure = std::move(run);
    }
    if (cut_short) break;
  }
  if (!best) {  // no setting succeeded: the first failure as it is (the scenario's own setting)
    report.chosen = first_failure_tuning;
    first_failure->input_limit = report;
    return std::move(*first_failure);
  }
  RunResult run = std::move(*best);
  run.input_limit = report;
  if (!report.met) {
    std::ostringstream why;
    why << "no controller keeps the input under the limit " << report.limit << ": of "
        << report.tried << " settings of smoothness and margin_time tried, " << report.succeeded
        << " reach, avoid and stay, and the lowest input peak among them is " << report.peak
        << " (smoothness " << report.chosen.smoothness << ", margin_time "
        << report.chosen.margin_time << ")";
    if (cut_short) why << "; stopped by the deadline before every setting was tried";
    run.status = RunStatus::kFailed;
    run.reason = why.str();
  }
  return run;
}

}  // namespace
}  // namespace internal

SynthesisResult Synthesize(const Scenario& scenario, const SynthesisOptions& options,
                           const StopCondition& stop) {
  if (auto errors = Validate(scenario); !errors.empty()) throw ScenarioError(std::move(errors));
  const auto started = std::chrono::steady_clock::now();
  const auto model = MakeModel(scenario.model);
  const Scenario work = Inflated(scenario);
  SynthesisResult result;
  for (std::size_t s = 0; s < scenario.starts.size(); ++s) {
    RunResult run;
    if (auto problem = StartProblem(scenario, s)) {
      run.start = scenario.starts[s];
      run.status = RunStatus::kRejected;
      run.pointer = problem->pointer;
      run.reason = problem->message;
      run.attempts = 0;
    } else if (result.stopped) {
      run.start = scenario.starts[s];
      run.status = RunStatus::kFailed;
      run.stopped = true;
      run.reason = "not attempted: stopped by the caller's deadline";
    } else {
      run = scenario.params.controller.input_limit > 0.0
                ? internal::RunWithInputLimit(work, scenario, *model, options, stop, s)
                : internal::RunSynthesizer(work, scenario, *model, options, stop, s)
                      .Run(scenario.starts[s]);
      result.stopped = result.stopped || run.stopped;
    }
    result.runs.push_back(std::move(run));
  }
  if (result.stopped) result.warnings.push_back("stopped by the deadline: the result is partial");
  result.total_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  return result;
}

}  // namespace funnelras
