#include "run_context.h"

#include <algorithm>
#include <functional>

#include "funnelras/verify.h"
#include "hit.h"
#include "text.h"

namespace funnelras::internal {
namespace {

/// Why a trajectory that avoids every obstacle still fails the spec, or empty if it holds.
std::string ReachStayProblem(const Scenario& scenario, const std::vector<int>& constrained,
                             const Trajectory& tr, SimulationStatus status) {
  for (std::size_t s = 0; s < tr.size(); ++s) {
    for (std::size_t k = 0; k < constrained.size(); ++k) {
      const double v = tr.x[s][constrained[k]];
      const auto i = static_cast<Eigen::Index>(k);
      if (v < scenario.state_space.lower[i] || v > scenario.state_space.upper[i]) {
        return "leaves the state space at t = " + Fmt(tr.t[s]) + " s (" +
               internal::ComponentName(k) + ")";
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
         "decayed: see the README, \"The paper's errata\", Erratum 6; a longer horizon or sharper "
         "sign may help)";
}

}  // namespace

std::string Fmt(double value) { return Short(value, 3); }

RunContext::RunContext(const Problem& problem, const CircumventParams& circumvent,
                       const SynthesisOptions& options, const StopCondition& stop,
                       std::size_t index)
    : problem_(problem),
      circumvent_(circumvent),
      options_(options),
      stop_(stop),
      rng_(problem.arena().params.algorithm.seed ^ (0x5851f42d4c957f2dULL * (index + 1))),
      start_(problem.scenario().starts.at(index)) {}

Evaluation RunContext::Evaluate(std::vector<Circumvent> circumvents, int settle_apart) {
  const Scenario& arena = this->arena();
  Evaluation e;
  e.circumvents = std::move(circumvents);
  const AdaptiveFunnel funnel = BuildFunnel(problem_, e.circumvents);
  // The simulation ends once the first hit is final; the hit is then tested again, below, on
  // the trajectory up to there (the hit obstacle's exit may come after the first ask).
  std::function<std::optional<int>(const Trajectory&)> first_hit;
  if (settle_apart > 0 && !options_.keep_iteration_trajectories) {
    first_hit = [this](const Trajectory& prefix) -> std::optional<int> {
      bool stopped = false;
      const std::optional<Hit> hit = FirstHit(prefix, Positions(prefix, model().constrained()), &stopped);
      if (stopped || !hit) return std::nullopt;  // the whole run tests it again
      return hit->obstacle;
    };
  }
  e.sim = Simulate({.model = model(),
                    .funnel = funnel,
                    .gain = arena.params.controller.gain,
                    .x0 = start_,
                    .horizon = arena.params.algorithm.horizon,
                    .target = arena.target.box,
                    .obstacles = arena.obstacles,
                    .first_hit = first_hit,
                    .first_hit_apart = settle_apart},
                   options_.simulation, stop_);
  if (!e.simulated()) return e;
  e.positions = Positions(e.sim.trajectory, model().constrained());
  bool stopped = false;
  e.hit = FirstHit(e.sim.trajectory, e.positions, &stopped);
  if (stopped) {  // many obstacles: the hit test itself can outlast the deadline
    e.sim.status = SimulationStatus::kStopped;
    e.sim.reason = "stopped by the caller's deadline while testing the obstacles";
    e.hit.reset();
    return e;
  }
  if (!e.hit) {
    e.problem = ReachStayProblem(arena, model().constrained(), e.sim.trajectory, e.sim.status);
  }
  if (!e.hit && e.problem.empty()) {
    // Every would-be success goes through the independent verifier, on the continuous path
    // and against the user's arena. A path that comes closer than the clearance to an
    // obstacle between the samples the hit test saw is a hit like any other. A verification
    // the deadline cut short is no success: the run is stopped.
    const Verification v = Verify(problem_, e.circumvents, e.sim.trajectory, stop_);
    e.metrics = v.metrics;
    if (v.stopped) {
      e.sim.status = SimulationStatus::kStopped;
      e.sim.reason = "stopped by the caller's deadline while verifying the trajectory";
      return e;
    }
    if (v.contact) {
      e.hit =
          Hit{v.contact->obstacle, v.contact->obstacle_id, v.contact->t_enter, v.contact->t_exit};
    } else if (!v.ok()) {
      e.problem = "fails the verifier: it " + v.violations.front();
    }
  }
  e.effort = ControlEffort(e.sim.trajectory);
  return e;
}

std::string RunContext::Outcome(const Evaluation& e) {
  if (e.sim.status == SimulationStatus::kFailed) return "the closed loop failed: " + e.sim.reason;
  if (e.sim.status == SimulationStatus::kStopped) return e.sim.reason;
  if (e.hit) {
    return "comes within the clearance of obstacle \"" + e.hit->obstacle_id +
           "\" at t = " + Fmt(e.hit->t_enter) + " s";
  }
  if (!e.problem.empty()) return "the trajectory " + e.problem;
  return "reach, avoid and stay hold";
}

IterationRecord RunContext::Record(const Evaluation& e, int attempt, int iteration) const {
  IterationRecord record;
  record.attempt = attempt;
  record.iteration = iteration;
  record.hit = e.hit;
  record.outcome = Outcome(e);
  if (options_.keep_iteration_trajectories) record.trajectory = e.sim.trajectory;
  return record;
}

void RunContext::Adopt(Evaluation&& e, RunResult* run) {
  run->circumvents = std::move(e.circumvents);
  run->iterations = static_cast<int>(run->circumvents.size());
  run->trajectory = std::move(e.sim.trajectory);
  run->end = e.sim.status;
  adopted_metrics_ = std::move(e.metrics);
}

void RunContext::Complete(RunResult* run) {
  if (run->end != SimulationStatus::kSettled) return;
  Evaluation whole = Evaluate(run->circumvents);
  run->trajectory = std::move(whole.sim.trajectory);
  run->end = whole.sim.status;
}

RunResult RunContext::Finish(RunResult run) {
  if (adopted_metrics_) {
    run.metrics = *adopted_metrics_;
  } else if (!run.trajectory.empty()) {
    // Also after the deadline (a stopped run's trajectory): bounded by the stop condition.
    run.metrics = ComputeMetrics(problem_, run.trajectory, stop_);
  }
  return run;
}

RunResult RunContext::Stopped(RunResult run, const std::string& why) {
  run.status = RunStatus::kStopped;
  run.reason = "stopped before a controller was found (" + why + ")";
  return Finish(std::move(run));
}

RunResult RunContext::NewRun() const {
  RunResult run;
  run.start = start_;
  return run;
}

std::optional<Hit> RunContext::FirstHit(const Trajectory& trajectory,
                                        const Eigen::MatrixXd& positions, bool* stopped) const {
  const auto& obstacles = arena().obstacles;
  std::optional<Hit> first;
  for (std::size_t j = 0; j < obstacles.size(); ++j) {
    if ((j & 15) == 15 && stop_.ShouldStop()) {
      *stopped = true;
      return std::nullopt;
    }
    const auto& obstacle = obstacles[j];
    const auto hit = FindHit(trajectory, positions, model().constrained(), *obstacle.shape);
    if (hit && (!first || hit->t_enter < first->t_enter)) {
      first = Hit{static_cast<int>(j), obstacle.id, hit->t_enter, hit->t_exit};
    }
  }
  return first;
}

double RunContext::Tolerance() const {
  const Box& space = arena().state_space;
  return 1e-9 * std::max(1.0, (space.upper - space.lower).maxCoeff());
}

bool RunContext::SideFits(const Shape& shape, int i, Side side) const {
  const Box& space = arena().state_space;
  const auto [lo, hi] = shape.Projection(i);
  const double need = arena().params.adaptation.mu + circumvent_.margin_height;
  return side == Side::kLower ? space.upper[i] - hi > need : lo - space.lower[i] > need;
}

std::vector<Circumvent> RunContext::With(std::vector<Circumvent> circumvents, const Hit& hit,
                                         const Candidate& c, bool merge) const {
  const auto& obstacle = arena().obstacles[static_cast<std::size_t>(hit.obstacle)];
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
  // A window that opens before t = 0 is clipped there only where, as printed, its bump would
  // already stand on the start's side at t = 0 (the start outside the funnel); a start beyond
  // the printed bump keeps the paper's window, which holds it there from the outset.
  Circumvent made = MakeCircumvent(hit.obstacle, obstacle.id, c.dim, c.side, t_enter, t_exit, lo,
                                   hi, arena().state_space, circumvent_);
  if (circumvent_.early_window == EarlyWindow::kClip && made.active_begin() < 0.0) {
    double at_start = 0.0, slope = 0.0;
    made.Evaluate(0.0, &at_start, &slope);
    const double x0 = start_[model().constrained()[static_cast<std::size_t>(c.dim)]];
    if (c.side == Side::kLower ? x0 <= at_start : x0 >= at_start) {
      ClipAtStart(&made, circumvent_.margin_time);
    }
  }
  circumvents.push_back(std::move(made));
  return circumvents;
}

}  // namespace funnelras::internal
