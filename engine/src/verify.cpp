#include "funnelras/verify.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string_view>

#include "clearance.h"
#include "leg.h"
#include "text.h"

namespace funnelras {
namespace {

using internal::Short;

constexpr std::string_view kNotFullyVerified = "was not fully verified: the stop condition fired first";

std::string At(double t) { return " at t = " + Short(t, 4) + " s"; }

/// The branch and bound's own bracket, far inside ClearanceTolerance.
double BracketTolerance(const Scenario& scenario) { return 1e-2 * ClearanceTolerance(scenario); }

std::vector<const Shape*> Shapes(const Scenario& scenario) {
  std::vector<const Shape*> shapes;
  for (const auto& obstacle : scenario.obstacles) shapes.push_back(obstacle.shape.get());
  return shapes;
}

struct Measured {
  Metrics metrics;
  std::optional<internal::DistanceBracket> obstacles;  // gap to the nearest obstacle
};

Measured Measure(const Scenario& scenario, const Trajectory& trajectory,
                 const internal::HermitePath& path, const StopCondition& stop) {
  Measured out;
  Metrics& m = out.metrics;
  m.clearance_tolerance = ClearanceTolerance(scenario);
  if (trajectory.empty()) return out;
  const std::size_t count = trajectory.size();

  // Reach time: the start of the final stretch of segments that lie in T, curve and all.
  const Box& target = scenario.target.box;
  const auto inside = [&](std::size_t k) {
    for (int i = 0; i < path.dimension(); ++i) {
      const auto [lo, hi] = path.Range(k, i);
      if (lo < target.lower[i] || hi > target.upper[i]) return false;
    }
    return true;
  };
  if (target.Contains(path.sample(count - 1))) {
    std::size_t first = count - 1;
    while (first > 0 && inside(first - 1)) --first;
    m.reach_time = trajectory.t[first];
  }

  out.obstacles = internal::MinimumDistance(path, Shapes(scenario), scenario.params.robot.radius,
                                            BracketTolerance(scenario), stop);
  if (out.obstacles && std::isfinite(out.obstacles->lower)) {
    m.min_clearance = out.obstacles->lower;
    // A bracket left wider than its own tolerance (the work bound ran out, or the stop
    // condition fired) widens the stated one.
    m.clearance_tolerance +=
        std::max(0.0, out.obstacles->upper - out.obstacles->lower - BracketTolerance(scenario));
  } else if (out.obstacles) {
    // The curve cannot be bounded (its derivatives overflow), or the stop condition fired
    // before it was: the smallest gap seen at the samples, with no tolerance to state.
    if (std::isfinite(out.obstacles->upper)) m.min_clearance = out.obstacles->upper;
    m.clearance_tolerance = std::numeric_limits<double>::infinity();
  }

  double margin = std::numeric_limits<double>::infinity();
  double max_input = 0.0;
  for (std::size_t s = 0; s < count; ++s) {
    const auto p = path.sample(s);
    for (Eigen::Index k = 0; k < p.size(); ++k) {
      margin = std::min({margin, p[k] - trajectory.lower[s][k], trajectory.upper[s][k] - p[k]});
    }
    max_input = std::max(max_input, trajectory.u[s].cwiseAbs().maxCoeff());
  }
  m.min_funnel_margin = margin;
  m.max_abs_input = max_input;
  m.control_effort = ControlEffort(trajectory);
  return out;
}

}  // namespace

Metrics ComputeMetrics(const Problem& problem, const Trajectory& trajectory,
                       const StopCondition& stop) {
  const internal::HermitePath path(trajectory, problem.model().constrained());
  return Measure(problem.scenario(), trajectory, path, stop).metrics;
}

Verification Verify(const Problem& problem, const RunResult& run, const StopCondition& stop) {
  if (!run.legs.empty()) return internal::VerifyLegs(problem, run, stop);
  return Verify(problem, run.circumvents, run.trajectory, stop);
}

Verification Verify(const Problem& problem, const std::vector<Circumvent>& circumvents,
                    const Trajectory& tr, const StopCondition& stop) {
  Verification v;
  if (tr.empty()) {
    v.avoids_obstacles = v.stays_in_state_space = v.reaches_target = v.stays_in_target =
        v.inside_funnel = false;
    v.violations.push_back("the run has no trajectory");
    return v;
  }
  const Scenario& scenario = problem.scenario();
  const auto& constrained = problem.model().constrained();
  const AdaptiveFunnel funnel = BuildFunnel(problem, circumvents);
  const double radius = scenario.params.robot.radius;
  const double clearance = problem.clearance();
  const internal::HermitePath path(tr, constrained);
  const auto note = [&v](bool* flag, const std::string& what) {
    if (*flag) v.violations.push_back(what);
    *flag = false;
  };
  // Cut short, nothing is verified: the checks not run are not failures either.
  const auto stopped = [&v] {
    v.stopped = true;
    v.violations.emplace_back(kNotFullyVerified);
    return v;
  };
  Measured measured = Measure(scenario, tr, path, stop);
  v.metrics = measured.metrics;
  if (measured.obstacles && measured.obstacles->stopped) return stopped();

  // Avoid: the continuous gap to every obstacle, at least the clearance. The first obstacle
  // in time that the path comes closer to is the contact.
  if (measured.obstacles && measured.obstacles->lower < clearance) {
    for (std::size_t j = 0; j < scenario.obstacles.size(); ++j) {
      if (stop.ShouldStop()) return stopped();
      const Obstacle& obstacle = scenario.obstacles[j];
      const auto window = internal::CloserThan(path, *obstacle.shape, radius, clearance, stop);
      if (!window || (v.contact && v.contact->t_enter <= window->first)) continue;
      v.contact =
          ObstacleContact{static_cast<int>(j), obstacle.id, window->first, window->second, 0.0};
    }
    if (!v.contact) {  // the bracket straddles the clearance: the minimum's own place
      const auto& nearest = *measured.obstacles;
      const auto j = static_cast<std::size_t>(nearest.shape);
      v.contact =
          ObstacleContact{nearest.shape, scenario.obstacles[j].id, nearest.t, nearest.t, 0.0};
    }
    const auto one = internal::MinimumDistance(
        path, {scenario.obstacles[static_cast<std::size_t>(v.contact->obstacle)].shape.get()},
        radius, BracketTolerance(scenario), stop);
    // CloserThan gives up on `stop` too (its window then too wide): checked here for both.
    if ((one && one->stopped) || stop.ShouldStop()) return stopped();
    v.contact->clearance = one ? one->lower : measured.obstacles->lower;
    if (!std::isfinite(v.contact->clearance)) {
      v.contact->clearance = -std::numeric_limits<double>::infinity();
      note(&v.avoids_obstacles, "cannot be kept clear of obstacle \"" + v.contact->obstacle_id +
                                    "\": the path's derivatives overflow" +
                                    At(v.contact->t_enter));
    } else {
      const bool inside = v.contact->clearance < 0.0;
      note(&v.avoids_obstacles,
           std::string(inside ? (radius > 0.0 ? "comes within the robot's radius of obstacle \""
                                              : "enters obstacle \"")
                              : "comes closer than the clearance " + Short(clearance, 4) +
                                    " to obstacle \"") +
               v.contact->obstacle_id + "\"" + At(v.contact->t_enter) + " (gap " +
               Short(v.contact->clearance, 4) + ")");
    }
  }

  // Stay in X, the clearance in from its faces (the funnel's own X: shrunk by the radius).
  const auto [face_gap, face_time] =
      internal::MinimumFaceDistance(path, funnel.reach().state_space());
  if (face_gap < clearance) {
    note(&v.stays_in_state_space,
         std::string(face_gap < 0.0 ? "leaves the state space"
                                    : "comes closer than the clearance " + Short(clearance, 4) +
                                          " to a face of the state space") +
             At(face_time) + " (gap " + Short(face_gap, 4) + ")");
  }

  // Inside its funnel, re-evaluated from the circumvents and the recorded α (one snapshot's
  // storage for every sample: a fresh one allocated six vectors a sample).
  FunnelSnapshot snapshot;
  FunnelPoint point;
  std::vector<double> zeros(static_cast<std::size_t>(funnel.alpha_size()), 0.0);
  for (std::size_t s = 0; s < tr.size() && v.inside_funnel; ++s) {
    // Each sample re-evaluates every circumvent: a long path of many is slow.
    if ((s & 255) == 255 && stop.ShouldStop()) return stopped();
    if (tr.alpha[s].size() != funnel.alpha_size()) {
      note(&v.inside_funnel, "records " + std::to_string(tr.alpha[s].size()) +
                                 " adaptive updates, its circumvents define " +
                                 std::to_string(funnel.alpha_size()));
      break;
    }
    funnel.Prepare(tr.t[s], &snapshot);
    funnel.Evaluate(snapshot, tr.alpha[s].data(), zeros.data(), &point);
    const auto p = path.sample(s);
    for (Eigen::Index k = 0; k < p.size(); ++k) {
      const double slack = 1e-9 * std::max(1.0, point.upper[k] - point.lower[k]);
      if (!(p[k] >= point.lower[k] - slack && p[k] <= point.upper[k] + slack)) {
        note(&v.inside_funnel, "leaves its funnel on " + internal::ComponentName(k) + At(tr.t[s]));
        break;
      }
    }
  }

  if (!v.metrics.reach_time) {
    note(&v.reaches_target, "does not end in the target" + At(tr.t_end()));
    v.stays_in_target = false;
  } else if (tr.alpha.back().size() != funnel.alpha_size()) {
    // The recorded α does not fit these circumvents (noted above): nothing to certify with.
    note(&v.stays_in_target, "cannot be certified: its adaptive updates do not fit its funnel");
  } else if (!Certify(funnel, tr.t_end(), tr.alpha.back().data(), scenario.target.box,
                      problem.arena().obstacles)) {
    note(&v.stays_in_target,
         "ends in the target, but the funnel does not lie inside it for good" + At(tr.t_end()));
  }
  return v;
}

}  // namespace funnelras
