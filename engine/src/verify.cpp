#include "funnelras/verify.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace funnelras {
namespace {

constexpr int kSubsamples = 8;  // Hermite points per segment, beyond the samples themselves

Vector Position(const Vector& x, const std::vector<int>& constrained) {
  Vector p(static_cast<Eigen::Index>(constrained.size()));
  for (std::size_t k = 0; k < constrained.size(); ++k) p[static_cast<Eigen::Index>(k)] = x[constrained[k]];
  return p;
}

std::string At(double t) {
  std::ostringstream out;
  out.precision(4);
  out << " at t = " << t << " s";
  return out.str();
}

}  // namespace

Metrics ComputeMetrics(const Scenario& scenario, const Trajectory& trajectory) {
  Metrics m;
  if (trajectory.empty()) return m;
  const auto model = MakeModel(scenario.model);
  const auto& constrained = model->constrained();
  const std::size_t count = trajectory.size();

  // Reach time: the start of the final stretch of samples inside T.
  std::optional<std::size_t> settled;
  for (std::size_t s = count; s-- > 0;) {
    if (!scenario.target.box.Contains(Position(trajectory.x[s], constrained))) break;
    settled = s;
  }
  if (settled) m.reach_time = trajectory.t[*settled];

  double clearance = std::numeric_limits<double>::infinity();
  double margin = std::numeric_limits<double>::infinity();
  double max_input = 0.0;
  double effort = 0.0;
  for (std::size_t s = 0; s < count; ++s) {
    const Vector p = Position(trajectory.x[s], constrained);
    for (const auto& obstacle : scenario.obstacles) {
      clearance = std::min(clearance, obstacle.shape->SignedDistance(p));
    }
    for (Eigen::Index k = 0; k < p.size(); ++k) {
      margin = std::min({margin, p[k] - trajectory.lower[s][k], trajectory.upper[s][k] - p[k]});
    }
    max_input = std::max(max_input, trajectory.u[s].cwiseAbs().maxCoeff());
    if (s > 0) {
      effort += 0.5 * (trajectory.t[s] - trajectory.t[s - 1]) *
                (trajectory.u[s].squaredNorm() + trajectory.u[s - 1].squaredNorm());
    }
  }
  if (!scenario.obstacles.empty()) m.min_clearance = clearance;
  m.min_funnel_margin = margin;
  m.max_abs_input = max_input;
  m.control_effort = effort;
  return m;
}

Verification Verify(const Scenario& scenario, const RunResult& run) {
  Verification v;
  const Trajectory& tr = run.trajectory;
  if (tr.empty()) {
    v.avoids_obstacles = v.stays_in_state_space = v.reaches_target = v.stays_in_target =
        v.inside_funnel = false;
    v.violations.push_back("the run has no trajectory");
    return v;
  }
  const auto model = MakeModel(scenario.model);
  const auto& constrained = model->constrained();
  const AdaptiveFunnel funnel = BuildFunnel(scenario, run.circumvents);
  const double radius = scenario.params.robot.radius;
  Box space = scenario.state_space;  // where the robot's centre may go
  space.lower.array() += radius;
  space.upper.array() -= radius;
  const auto note = [&v](bool* flag, const std::string& what) {
    if (*flag) v.violations.push_back(what);
    *flag = false;
  };

  // Avoid and stay in X on a finer resampling of the dense output, by signed distance.
  for (std::size_t s = 0; s < tr.size(); ++s) {
    const int pieces = s + 1 < tr.size() ? kSubsamples : 1;
    for (int q = 0; q < pieces; ++q) {
      const double t =
          q == 0 ? tr.t[s] : tr.t[s] + (tr.t[s + 1] - tr.t[s]) * q / static_cast<double>(pieces);
      const Vector p = Position(q == 0 ? tr.x[s] : tr.StateAt(t), constrained);
      for (const auto& obstacle : scenario.obstacles) {
        if (v.avoids_obstacles && obstacle.shape->SignedDistance(p) <= radius) {
          note(&v.avoids_obstacles,
               (radius > 0.0 ? "comes within the robot's radius of obstacle \""
                             : "enters obstacle \"") +
                   obstacle.id + "\"" + At(t));
        }
      }
      if (v.stays_in_state_space && !space.Contains(p)) {
        note(&v.stays_in_state_space, "leaves the state space" + At(t));
      }
    }
  }

  // Inside its funnel, re-evaluated from the circumvents and the recorded α.
  FunnelPoint point;
  std::vector<double> zeros(static_cast<std::size_t>(funnel.alpha_size()), 0.0);
  for (std::size_t s = 0; s < tr.size() && v.inside_funnel; ++s) {
    if (tr.alpha[s].size() != funnel.alpha_size()) {
      note(&v.inside_funnel, "records " + std::to_string(tr.alpha[s].size()) +
                                 " adaptive updates, its circumvents define " +
                                 std::to_string(funnel.alpha_size()));
      break;
    }
    funnel.Evaluate(tr.t[s], tr.alpha[s].data(), zeros.data(), &point);
    const Vector p = Position(tr.x[s], constrained);
    for (Eigen::Index k = 0; k < p.size(); ++k) {
      const double slack = 1e-9 * std::max(1.0, point.upper[k] - point.lower[k]);
      if (!(p[k] >= point.lower[k] - slack && p[k] <= point.upper[k] + slack)) {
        note(&v.inside_funnel, "leaves its funnel on component " + std::to_string(k) + At(tr.t[s]));
        break;
      }
    }
  }

  v.metrics = ComputeMetrics(scenario, tr);
  if (!v.metrics.reach_time) {
    note(&v.reaches_target, "does not end in the target" + At(tr.t_end()));
    v.stays_in_target = false;
  } else if (tr.alpha.back().size() != funnel.alpha_size()) {
    // The recorded α does not fit these circumvents (noted above): nothing to certify with.
    note(&v.stays_in_target, "cannot be certified: its adaptive updates do not fit its funnel");
  } else if (!Certify(funnel, tr.t_end(), tr.alpha.back().data(), scenario.target.box,
                      Inflated(scenario).obstacles)) {
    note(&v.stays_in_target,
         "ends in the target, but the funnel does not lie inside it for good" + At(tr.t_end()));
  }
  return v;
}

}  // namespace funnelras
