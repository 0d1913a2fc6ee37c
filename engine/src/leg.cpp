#include "leg.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "funnelras/arena_bounds.h"
#include "text.h"

namespace funnelras {
namespace {

// The leg's target: η the scenario's for the scenario's own target, else the centre.
Target LegTarget(const Scenario& scenario, const Box& target) {
  const bool own = target.lower == scenario.target.box.lower &&
                   target.upper == scenario.target.box.upper;
  return Target{target, own ? scenario.target.eta : std::nullopt};
}

}  // namespace

Scenario LegScenario(const Scenario& scenario, const Box& state_space, const Box& target,
                     double rho_inf, const Vector& start) {
  Scenario leg = scenario;
  const double clearance = Clearance(scenario);
  leg.state_space = state_space;
  leg.target = LegTarget(scenario, target);
  leg.params.verify.clearance = clearance;
  leg.params.funnel.rho_inf = rho_inf;
  leg.starts = {start};
  leg.obstacles.clear();
  for (const Obstacle& obstacle : scenario.obstacles) {
    if (obstacle.shape->BoundingBox().Overlaps(state_space)) leg.obstacles.push_back(obstacle);
  }
  return leg;
}

}  // namespace funnelras

namespace funnelras::internal {

double LegRhoInf(const Scenario& scenario, const Box& state_space, const Box& target) {
  Scenario leg = scenario;
  leg.state_space = state_space;
  leg.target = LegTarget(scenario, target);
  double rho_inf = scenario.params.funnel.rho_inf;
  for (int i = 0; i < state_space.dimension(); ++i) {
    rho_inf = std::min(rho_inf, 0.5 * RhoInfBound(leg, i));
  }
  return rho_inf;
}

Trajectory LegTrajectory(const Trajectory& tr, std::size_t first, std::size_t last) {
  Trajectory out;
  const double t0 = tr.t.at(first);
  for (std::size_t s = first; s <= last && s < tr.size(); ++s) {
    out.t.push_back(tr.t[s] - t0);
    out.x.push_back(tr.x[s]);
    out.xdot.push_back(tr.xdot[s]);
    out.u.push_back(tr.u[s]);
    out.alpha.push_back(tr.alpha[s]);
    out.lower.push_back(tr.lower[s]);
    out.upper.push_back(tr.upper[s]);
  }
  return out;
}

Verification VerifyLegs(const Problem& problem, const RunResult& run, const StopCondition& stop) {
  Verification v;
  const Trajectory& tr = run.trajectory;
  // The whole path against the whole arena first: it does not depend on how the legs were cut.
  v.metrics = ComputeMetrics(problem, tr, stop);
  const double clearance = problem.clearance();
  const Box& space = problem.scenario().state_space;
  const double joint = 1e-9 * (space.upper - space.lower).maxCoeff();
  if (!v.metrics.min_clearance || *v.metrics.min_clearance < clearance) {
    if (v.metrics.min_clearance) {
      v.avoids_obstacles = false;
      v.violations.push_back("comes closer than the clearance to an obstacle (gap " +
                             Short(*v.metrics.min_clearance, 4) + ")");
    }
  }
  for (std::size_t k = 0; k < run.legs.size(); ++k) {
    const Leg& leg = run.legs[k];
    const std::string name = "leg " + std::to_string(k + 1) + " of " +
                             std::to_string(run.legs.size()) + ": ";
    if (leg.first_sample > leg.last_sample || leg.last_sample >= tr.size()) {
      v.inside_funnel = false;
      v.violations.push_back(name + "its samples lie outside the trajectory");
      continue;
    }
    // A chain: each leg begins where the one before switched, the state written twice at the
    // same time (a jump between the two would fall between the legs' own checks). The next
    // leg's first state comes back from its integration coordinates, so it may differ in the
    // last bits: `joint` allows 1e-9 of the state space's longest side, 1e5 times below the
    // clearance's tolerance.
    const bool joined =
        k == 0 ? leg.first_sample == 0
               : leg.first_sample == run.legs[k - 1].last_sample + 1 &&
                     std::abs(tr.t[leg.first_sample] - tr.t[leg.first_sample - 1]) <=
                         1e-12 * std::max(1.0, tr.t[leg.first_sample]) &&
                     (tr.x[leg.first_sample] - tr.x[leg.first_sample - 1]).lpNorm<Eigen::Infinity>() <=
                         joint;
    if (!joined) {
      v.inside_funnel = false;
      v.violations.push_back(name + "it does not begin where the leg before it switched");
    }
    std::optional<Problem> own;
    try {
      own.emplace(Problem::Make(
          LegScenario(problem.scenario(), leg.state_space, leg.target, leg.rho_inf,
                      tr.x[leg.first_sample])));
    } catch (const ScenarioError& e) {
      v.inside_funnel = false;
      v.violations.push_back(name + "its problem is not valid: " + e.what());
      continue;
    }
    const Verification part =
        Verify(*own, leg.circumvents, LegTrajectory(tr, leg.first_sample, leg.last_sample), stop);
    v.stopped = v.stopped || part.stopped;
    v.avoids_obstacles = v.avoids_obstacles && part.avoids_obstacles;
    v.stays_in_state_space = v.stays_in_state_space && part.stays_in_state_space;
    v.reaches_target = v.reaches_target && part.reaches_target;
    v.stays_in_target = v.stays_in_target && part.stays_in_target;
    v.inside_funnel = v.inside_funnel && part.inside_funnel;
    if (!v.contact && part.contact) {
      // The contact names the leg's obstacle list: renamed to the scenario's.
      v.contact = part.contact;
      v.contact->t_enter += leg.t_begin;
      v.contact->t_exit += leg.t_begin;
      const auto& all = problem.scenario().obstacles;
      for (std::size_t j = 0; j < all.size(); ++j) {
        if (all[j].id == v.contact->obstacle_id) v.contact->obstacle = static_cast<int>(j);
      }
    }
    for (const std::string& why : part.violations) v.violations.push_back(name + why);
    if (v.stopped) return v;
  }
  // Each leg ends in its own target for good; the last one's must lie in the scenario's.
  const Leg& last = run.legs.back();
  if (!problem.scenario().target.box.ContainsBox(last.target)) {
    v.reaches_target = false;
    v.stays_in_target = false;
    v.violations.push_back("its last leg's target does not lie in the scenario's");
  }
  if (last.last_sample + 1 != tr.size()) {
    v.reaches_target = false;
    v.violations.push_back("its last leg does not end the trajectory");
  }
  return v;
}

}  // namespace funnelras::internal
