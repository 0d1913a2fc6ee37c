#include "funnelras/synthesize.h"

#include <chrono>
#include <cmath>
#include <sstream>

#include "funnelras/verify.h"
#include "hit.h"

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
  return AdaptiveFunnel(
      ReachFunnel(scenario.state_space, scenario.eta(), scenario.params.funnel),
      std::move(circumvents), scenario.params.adaptation, scenario.params.smooth_max);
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

std::string Fmt(double value) {
  std::ostringstream out;
  out.precision(3);
  out << value;
  return out.str();
}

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

class RunSynthesizer {
 public:
  RunSynthesizer(const Scenario& scenario, const ControlAffineModel& model,
                 const SynthesisOptions& options, const StopCondition& stop, std::size_t index)
      : scenario_(scenario),
        model_(model),
        options_(options),
        stop_(stop),
        rng_(scenario.params.algorithm.seed ^ (0x5851f42d4c957f2dULL * (index + 1))) {}

  RunResult Run(const Vector& start) {
    RunResult run;
    run.start = start;
    const AlgorithmParams& algo = scenario_.params.algorithm;
    std::string last_outcome;
    for (int attempt = 0; attempt <= algo.restarts; ++attempt) {
      run.attempts = attempt + 1;
      std::vector<Circumvent> circumvents;
      for (int iteration = 0;; ++iteration) {
        IterationRecord record;
        record.attempt = attempt;
        record.iteration = iteration;
        const AdaptiveFunnel funnel = BuildFunnel(scenario_, circumvents);
        SimulationResult sim =
            Simulate(model_, funnel, scenario_.params.controller.gain, start, algo.horizon,
                     scenario_.target.box, scenario_.obstacles, options_.simulation, stop_);
        if (options_.keep_iteration_trajectories) record.trajectory = sim.trajectory;
        run.circumvents = circumvents;
        run.iterations = static_cast<int>(circumvents.size());
        run.trajectory = std::move(sim.trajectory);
        run.end = sim.status;
        if (sim.status == SimulationStatus::kStopped) {
          record.outcome = sim.reason;
          run.log.push_back(std::move(record));
          run.stopped = true;
          run.status = RunStatus::kFailed;
          run.reason = "stopped before a controller was found (" + sim.reason + ")";
          return Finish(std::move(run));
        }
        if (sim.status == SimulationStatus::kFailed) {
          record.outcome = "the closed loop failed: " + sim.reason;
          last_outcome = record.outcome;
          run.log.push_back(std::move(record));
          break;
        }
        const std::optional<Hit> hit = FirstHit(run.trajectory);
        if (!hit) {
          const std::string problem =
              ReachStayProblem(scenario_, model_.constrained(), run.trajectory, sim.status);
          if (problem.empty()) {
            record.outcome = "reach, avoid and stay hold";
            run.log.push_back(std::move(record));
            run.status = RunStatus::kSuccess;
            return Finish(std::move(run));
          }
          record.outcome = "the trajectory " + problem;
          last_outcome = record.outcome;
          run.log.push_back(std::move(record));
          break;
        }
        record.hit = hit;
        if (iteration >= algo.max_iterations) {
          record.outcome = "still enters obstacle \"" + hit->obstacle_id + "\" at t = " +
                           Fmt(hit->t_enter) + " s after " + std::to_string(iteration) +
                           " circumvents (the iteration cap)";
          last_outcome = record.outcome;
          run.log.push_back(std::move(record));
          break;
        }
        const std::optional<Choice> choice = Choose(*hit, run.trajectory);
        if (!choice) {
          record.outcome = "obstacle \"" + hit->obstacle_id +
                           "\" spans the whole state space in every component and cannot be "
                           "circumvented";
          last_outcome = record.outcome;
          run.log.push_back(std::move(record));
          break;
        }
        record.choice = choice;
        const auto& obstacle = scenario_.obstacles[static_cast<std::size_t>(hit->obstacle)];
        const auto [lo, hi] = obstacle.shape->Projection(choice->dim);
        circumvents.push_back(MakeCircumvent(hit->obstacle, obstacle.id, choice->dim, choice->side,
                                             hit->t_enter, hit->t_exit, lo, hi,
                                             scenario_.state_space, scenario_.params.circumvent));
        record.outcome = "added a circumvent on the " + std::string(ToString(choice->side)) +
                         " bound of component " + std::to_string(choice->dim);
        run.log.push_back(std::move(record));
      }
    }
    run.status = RunStatus::kFailed;
    run.reason = "no controller found in " + std::to_string(run.attempts) + " attempt(s) of up to " +
                 std::to_string(algo.max_iterations) + " circumvents; the last one: " +
                 last_outcome;
    return Finish(std::move(run));
  }

 private:
  RunResult Finish(RunResult run) {
    if (!run.trajectory.empty()) run.metrics = ComputeMetrics(scenario_, run.trajectory);
    return run;
  }

  /// ĵ = argmin_j t̲^j (eqn:firstobs with Erratum 4).
  std::optional<Hit> FirstHit(const Trajectory& trajectory) {
    positions_ = Positions(trajectory, model_.constrained());
    std::optional<Hit> first;
    for (std::size_t j = 0; j < scenario_.obstacles.size(); ++j) {
      const auto& obstacle = scenario_.obstacles[j];
      const auto hit = FindHit(trajectory, positions_, model_.constrained(), *obstacle.shape);
      if (hit && (!first || hit->t_enter < first->t_enter)) {
        first = Hit{static_cast<int>(j), obstacle.id, hit->t_enter, hit->t_exit};
      }
    }
    return first;
  }

  /// i^ĵ = argmin_i t_i^ĵ (eqn:firstdim), random among ties; the side forced for a wall that
  /// touches a face of X, random otherwise. Components in which the obstacle spans all of X
  /// cannot be circumvented and are skipped.
  std::optional<Choice> Choose(const Hit& hit, const Trajectory& trajectory) {
    const auto& shape = *scenario_.obstacles[static_cast<std::size_t>(hit.obstacle)].shape;
    const Box& space = scenario_.state_space;
    const double tol = 1e-9 * std::max(1.0, (space.upper - space.lower).maxCoeff());
    std::vector<int> candidates;
    std::vector<double> entries;
    for (int i = 0; i < model_.constrained_size(); ++i) {
      const auto [lo, hi] = shape.Projection(i);
      const bool touches_lower = lo <= space.lower[i] + tol;
      const bool touches_upper = hi >= space.upper[i] - tol;
      if (touches_lower && touches_upper) continue;
      const auto entry = FirstProjectionEntry(trajectory, positions_, i,
                                              model_.constrained()[static_cast<std::size_t>(i)],
                                              lo, hi);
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
    Choice choice;
    choice.dim = ties.size() == 1 ? ties[0] : ties[rng_.Below(ties.size())];
    const auto [lo, hi] = shape.Projection(choice.dim);
    std::ostringstream why;
    why << "component " << choice.dim << " entered the obstacle's projection first (t = "
        << Fmt(first) << " s" << (ties.size() > 1 ? ", drawn among " + std::to_string(ties.size()) +
                                                        " tied components"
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

  const Scenario& scenario_;
  const ControlAffineModel& model_;
  const SynthesisOptions& options_;
  const StopCondition& stop_;
  Rng rng_;
  Eigen::MatrixXd positions_;
};

}  // namespace
}  // namespace internal

SynthesisResult Synthesize(const Scenario& scenario, const SynthesisOptions& options,
                           const StopCondition& stop) {
  if (auto errors = Validate(scenario); !errors.empty()) throw ScenarioError(std::move(errors));
  const auto started = std::chrono::steady_clock::now();
  const auto model = MakeModel(scenario.model);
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
      run = internal::RunSynthesizer(scenario, *model, options, stop, s).Run(scenario.starts[s]);
      result.stopped = result.stopped || run.stopped;
    }
    result.runs.push_back(std::move(run));
  }
  if (result.stopped) result.warnings.push_back("stopped by the deadline: the result is partial");
  result.total_ms = std::chrono::duration<double, std::milli>(
                        std::chrono::steady_clock::now() - started)
                        .count();
  return result;
}

}  // namespace funnelras
