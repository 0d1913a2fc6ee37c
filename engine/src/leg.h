#pragma once
// The legs of a `guided` run: the reach-and-stay problem each leg solves, and their check.

#include "funnelras/leg_scenario.h"
#include "funnelras/problem.h"
#include "funnelras/run_result.h"
#include "funnelras/verify.h"

namespace funnelras::internal {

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
