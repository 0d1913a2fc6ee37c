#pragma once
// The legs of a `guided` run: the reach-and-stay problem each leg solves, and their check.

#include "funnelras/problem.h"
#include "funnelras/run_result.h"
#include "funnelras/verify.h"

namespace funnelras::internal {

/// The problem of one leg: `scenario` with the state space `state_space` (the scenario's
/// coordinates, inside its X), the target `target` (η: the scenario's for its own target, else
/// the centre), ρ∞ = `rho_inf`, the one start `start`, the clearance in force fixed (Clearance(scenario), not
/// re-derived from the smaller X) and only the obstacles whose bounding box meets
/// `state_space`. Leaving the others out is sound: the verifier checks that the robot's centre
/// keeps the clearance from the faces of the leg's X shrunk by the radius, so the robot keeps
/// the radius plus the clearance from everything outside X.
Scenario LegScenario(const Scenario& scenario, const Box& state_space, const Box& target,
                     double rho_inf, const Vector& start);

/// The ρ∞ a leg from `state_space` to `target` uses: the scenario's, or half of eqn:perform's
/// bound when that is smaller.
double LegRhoInf(const Scenario& scenario, const Box& state_space, const Box& target);

/// The samples first..last of `trajectory`, times from the first.
Trajectory LegTrajectory(const Trajectory& trajectory, std::size_t first, std::size_t last);

/// Verify for a run with legs: each leg against its own problem (LegScenario) on its own
/// samples, and the whole path's clearance to every obstacle of the scenario. Every violation
/// names its leg. @pre !run.legs.empty()
Verification VerifyLegs(const Problem& problem, const RunResult& run, const StopCondition& stop);

}  // namespace funnelras::internal
