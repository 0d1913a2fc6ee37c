#pragma once
// The gains and settings of a scenario (its "params"), as plain structs. Every parameter
// defaults to the paper's value (MATH.md; μ per Erratum 3, the sign sharpness per Erratum 6).

#include <cstdint>
#include <optional>
#include <string>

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

/// What a circumvent does with a hit that comes before δt, whose active window
/// [t̲ − δt, t̄ + δt] would open before the run does (t = 0).
///  - kClip: where the printed bump would stand on the start's side at t = 0 (the start outside
///    the funnel), the window is clipped at t = 0, [0, t̄ + δt], with m and r its middle and
///    half-width, so β(0) is X's face as for any later window and the bump rises at t = 0; a
///    start beyond the printed bump keeps the printed window (RunContext::With decides, knowing
///    the start; ClipAtStart clips).
///  - kPaper: as printed, m = (t̲ + t̄)/2 and r = (t̄ − t̲)/2 + δt: the bump has (nearly) risen
///    by t = 0, and a start beside the obstacle lies outside the funnel (the simulation fails).
enum class EarlyWindow { kClip, kPaper };
inline constexpr EarlyWindow kEarlyWindows[] = {EarlyWindow::kClip, EarlyWindow::kPaper};
/// Parses "clip" | "paper".
std::optional<EarlyWindow> EarlyWindowFromString(const std::string& name);
const char* ToString(EarlyWindow early_window);

struct CircumventParams {
  double smoothness = 0.001;   // k of eqn:bump1: small ⇒ nearly rectangular, steep edges
  double margin_height = 0.0;  // δB, how far above the obstacle the bump reaches
  double margin_time = 0.1;    // δt, s, widening of the active window on both sides
  EarlyWindow early_window = EarlyWindow::kClip;  // a hit before δt (the paper: kPaper)
};

struct AdaptationParams {
  double mu = 0.1;               // μ of eqn:adap (the paper prints 10: Erratum 3)
  double kappa = 0.3;            // κ, decay of α, 1/s
  double theta0 = 0.1;           // θ_o
  double sign_sharpness = 20.0;  // s in sign ψ ≈ tanh(s ψ), per unit length (Erratum 6)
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
///  - kGuided: a grid A* through the free space (the obstacles grown by the radius and the
///    clearance) from the start to the target, simplified into free boxes; each box a leg
///    with its own funnel to a box around the next waypoint, solved by the search strategy,
///    the legs chained at their switching times. A start the guide cannot connect ends as
///    kNoPath.
enum class Strategy { kPaper, kProjection, kSearch, kGuided };
inline constexpr Strategy kStrategies[] = {Strategy::kPaper, Strategy::kProjection,
                                           Strategy::kSearch, Strategy::kGuided};
/// Parses "paper" | "projection" | "search" | "guided".
std::optional<Strategy> StrategyFromString(const std::string& name);
const char* ToString(Strategy strategy);

struct AlgorithmParams {
  Strategy strategy = Strategy::kSearch;  // the tool's default: it solves the most (strategy report)
  int max_iterations = 50;  // circumvents added per attempt before giving up
  int restarts = 10;        // further attempts with fresh random draws
  std::uint64_t seed = 1;
  double horizon = 20.0;  // s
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

/// One (k, δt) setting tried for params.controller.input_limit.
struct CircumventTuning {
  double smoothness = 0.0;
  double margin_time = 0.0;
};

}  // namespace funnelras
