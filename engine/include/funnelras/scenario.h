#pragma once
// The scenario: an arena, a model, start states and the gains (params.h), as one immutable
// value.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "funnelras/error.h"
#include "funnelras/geometry.h"
#include "funnelras/model.h"
#include "funnelras/params.h"

namespace funnelras {

/// Target set T with the point η ∈ int(T \ U) the reach funnel closes on.
struct Target {
  Box box;
  std::optional<Vector> eta;  // default: the centre of T
};

struct Scenario {
  std::string name;
  std::string description;
  ModelSpec model;
  Box state_space;                 // X, in the constrained components
  Target target;                   // T ⊂ X
  std::vector<Obstacle> obstacles; // U = ∪ U^j
  std::vector<Vector> starts;      // full model states
  Params params;

  /// η: the given one, or the centre of T.
  Vector eta() const;
};

/// Everything wrong with a scenario that makes synthesis meaningless: sizes, non-finite
/// numbers, T ⊄ X, η ∉ int(T \ U), ρ∞ outside eqn:perform's bound, gains out of range, μ that
/// no circumvent can work with (Erratum 3). Start states are checked per run (see StartProblem)
/// so one bad start does not hide the others. Empty when the scenario is usable.
std::vector<FieldError> Validate(const Scenario& scenario);

/// Why a start cannot be used (outside X, inside an obstacle, wrong size), or nothing.
/// `index` is the start's position, used in the pointer "/starts/index".
std::optional<FieldError> StartProblem(const Scenario& scenario, std::size_t index);

/// The settings tried for an input limit, in order: k from the scenario's value upward by
/// factors of 4 while it stays at most 1 (a gentler edge lowers the input peak ≈ 0.8 B/(4.5 k r)),
/// and for each k, δt from the scenario's value doubled three times (a gentler bump needs more
/// time to rise before the obstacle). The scenario's own setting comes first.
std::vector<CircumventTuning> InputTuningGrid(const CircumventParams& circumvent);

/// The clearance in force: params.verify.clearance, or kDefaultClearanceFraction of the state
/// space's longest side.
double Clearance(const Scenario& scenario);

/// How far the reported minimum clearance may lie from the true closed loop's: 1e-4 of the
/// state space's longest side. Its parts: the verifier's bracket (1e-6), the Hermite path's
/// agreement with the integrator's dense output (1e-6), and the integrator's own error on the
/// steep circumvent edges, which is not bounded a priori: an independent simulator
/// (tests/oracle_test.cpp) measures it on every success of a 1000-arena suite.
double ClearanceTolerance(const Scenario& scenario);

/// The arena the synthesizer works in: every obstacle grown by the robot's radius r plus the
/// clearance c (boxes and polygons by their faces, a superset of the Minkowski sum; balls
/// exactly), so that Algorithm 1's hit test treats "closer than the clearance" as a hit, and
/// the state space shrunk by r. Its own radius and clearance are 0 (already applied).
Scenario Inflated(const Scenario& scenario);

}  // namespace funnelras
