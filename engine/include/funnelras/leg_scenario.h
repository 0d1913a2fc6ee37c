#pragma once
// The reach-and-stay problem one leg of a `guided` run solves (docs/GUIDED.md): what the
// synthesizer, the verifier and the exporter each rebuild a leg from, so the three agree.

#include "funnelras/geometry.h"
#include "funnelras/scenario.h"

namespace funnelras {

/// The problem of one leg: `scenario` with the state space `state_space` (the scenario's
/// coordinates, inside its X), the target `target` (η: the scenario's for its own target, else
/// the centre), ρ∞ = `rho_inf`, the one start `start`, the clearance in force fixed (Clearance(scenario), not
/// re-derived from the smaller X) and only the obstacles whose bounding box meets
/// `state_space`. Leaving the others out is sound: the verifier checks that the robot's centre
/// keeps the clearance from the faces of the leg's X shrunk by the radius, so the robot keeps
/// the radius plus the clearance from everything outside X.
Scenario LegScenario(const Scenario& scenario, const Box& state_space, const Box& target,
                     double rho_inf, const Vector& start);

}  // namespace funnelras
