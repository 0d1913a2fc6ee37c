#pragma once
// The scenario: an arena, a model, start states and the gains, as one immutable value.
// Every parameter defaults to the paper's value (MATH.md; μ per Erratum 3, the sign
// sharpness per Erratum 6).

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "funnelras/error.h"
#include "funnelras/geometry.h"
#include "funnelras/model.h"

namespace funnelras {

struct FunnelParams {
  double rho0 = 1.0;      // ρ_{i,0}; the paper fixes 1 so the funnel starts as the whole X
  double rho_inf = 0.05;  // ρ_{i,∞}, bounded by eqn:perform
  double decay = 0.7;     // l_i, 1/s
};

struct ControllerParams {
  double gain = 1.0;  // k̂ of eqn:Control_ras
  /// Largest |u_k| the actuators allow; 0: no limit. With a limit, synthesis tunes the
  /// circumvent smoothness and time margin within fixed bounds (InputTuningGrid) until the
  /// run's largest input is under it, and says so when no setting gets there.
  double input_limit = 0.0;
};

struct CircumventParams {
  double smoothness = 0.001;  // k of eqn:bump1: small ⇒ nearly rectangular, steep edges
  double margin_height = 0.0; // δB, how far above the obstacle the bump reaches
  double margin_time = 0.1;   // δt, s, widening of the active window on both sides
};

struct AdaptationParams {
  double mu = 0.1;              // μ of eqn:adap (the paper prints 10: Erratum 3)
  double kappa = 0.3;           // κ, decay of α, 1/s
  double theta0 = 0.1;          // θ_o
  double sign_sharpness = 20.0; // s in sign ψ ≈ tanh(s ψ), per unit length (Erratum 6)
};

struct SmoothMaxParams {
  double nu = 50.0;  // ν of smax(a, b) = (1/ν) ln(e^{νa} + e^{νb})
};

/// How Algorithm 1 picks each circumvent.
///  - kPaper: the paper's rule: first-entry component, side forced for walls and drawn at
///    random otherwise, window = the time inside the obstacle; restarts redraw.
///  - kProjection: deterministic; the window is the time every other constrained component is
///    inside the obstacle's projection (enough for avoidance when the closed loop decouples the
///    components), never one that runs to the end and holds the funnel off the target; the
///    (component, side) that needs the least push; circumvents of one obstacle, component and
///    side are merged, and an obstacle keeps the side chosen first while it stays feasible.
///    If that deterministic attempt fails, the paper's rule with its restarts takes over.
///  - kSearch: deterministic best-first search over the candidates of both rules, scored by
///    the next trajectory's first-hit time, then by control effort; the first verified
///    success is returned.
enum class Strategy { kPaper, kProjection, kSearch };
/// Parses "paper" | "projection" | "search".
std::optional<Strategy> StrategyFromString(const std::string& name);

struct AlgorithmParams {
  Strategy strategy = Strategy::kPaper;
  int max_iterations = 50;  // circumvents added per attempt before giving up
  int restarts = 10;        // further attempts with fresh random draws
  std::uint64_t seed = 1;
  double horizon = 20.0;    // s
};

/// The robot as a disc (ball) instead of a point.
struct RobotParams {
  /// Obstacles grow and the state-space faces move in by this much, in synthesis and in the
  /// verifier, which then asks for a clearance of at least the radius.
  double radius = 0.0;
};

/// What a success must keep (MATH.md, "What a verdict means").
struct VerifyParams {
  /// The smallest distance a successful run keeps from every obstacle (grown by the robot's
  /// radius) and from the faces of the state space, over the continuous trajectory, in the
  /// state space's units. Obstacles are closed sets: a touch is a hit. Absent: the default,
  /// kDefaultClearanceFraction of the state space's longest side (see Clearance).
  std::optional<double> clearance;
};

/// The default clearance as a fraction of the state space's longest side: ten times the
/// verifier's stated tolerance (ClearanceTolerance) and below any gap a user draws.
inline constexpr double kDefaultClearanceFraction = 1e-3;

struct Params {
  VerifyParams verify;
  RobotParams robot;
  FunnelParams funnel;
  ControllerParams controller;
  CircumventParams circumvent;
  AdaptationParams adaptation;
  SmoothMaxParams smooth_max;
  AlgorithmParams algorithm;
};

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

/// The upper end of eqn:perform's bound on ρ∞ for component i:
/// min(ρ0, |T_i − η_i| / max(c̲_i, c̄_i)).
double RhoInfBound(const Scenario& scenario, int i);

const char* ToString(Strategy strategy);

/// One (k, δt) setting tried for params.controller.input_limit.
struct CircumventTuning {
  double smoothness = 0.0;
  double margin_time = 0.0;
};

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
