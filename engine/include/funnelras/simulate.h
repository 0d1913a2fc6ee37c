#pragma once
// Closed-loop simulation of ẋ = f(x) + g(x) û(x, t) with the adaptive law, x and α integrated
// together by an adaptive, error-controlled Dormand-Prince 5(4) stepper with dense output
// (Boost.Odeint).
//
// The constrained components are integrated in the transformed error εᵢ (eqn:eps_ras): the map
// back, xᵢ = γ_s,i/2 + (γ_d,i/2) tanh(εᵢ/2), puts every state the stepper can produce strictly
// inside the funnel, so the barrier is never crossed numerically. α is integrated as it is; a
// trial step that would make ψ + α <= 0 (where eqn:adap is singular) is rejected by the step
// control. What can still go wrong (the funnel closes, the error overflows, the stepper cannot
// meet its tolerance) ends the run with that reason.

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "funnelras/funnel.h"
#include "funnelras/model.h"
#include "funnelras/stop.h"

namespace funnelras {

struct SimulationOptions {
  double rel_tol = 1e-6;
  double abs_tol = 1e-7;
  double max_step = 0.05;       // s, anywhere
  double sample_step = 0.02;    // s, longest gap between recorded samples
  /// Samples are added until the cubic Hermite through them agrees with the integrator's dense
  /// output at every midpoint within this fraction of the state space's longest side.
  double dense_tolerance = 1e-6;
  /// ... and until the curve bulges from the chord between two samples by at most this
  /// fraction at its midpoint (the hit test and the published path follow the chords).
  double chord_tolerance = 1e-4;
  /// Accepted steps before giving up. A 120 s horizon (the server's bound) without the early
  /// stop needs about 10,000 (the stiff loop holds the explicit stepper near 0.013 s) plus a few
  /// hundred per circumvent edge; a run that needs ten times that has stalled, and every step
  /// it takes is stored.
  int max_steps = 100000;
  bool stop_when_certified = true;
};

/// Samples of a closed-loop run. x, ẋ give a cubic Hermite dense output between samples.
struct Trajectory {
  std::vector<double> t;
  std::vector<Vector> x;      // full state, n
  std::vector<Vector> xdot;   // n
  std::vector<Vector> u;      // m
  std::vector<Vector> alpha;  // per AlphaSlot of the funnel
  std::vector<Vector> lower;  // γ_L, constrained components
  std::vector<Vector> upper;  // γ_U

  std::size_t size() const { return t.size(); }
  bool empty() const { return t.empty(); }
  double t_end() const { return t.empty() ? 0.0 : t.back(); }
  /// Cubic Hermite interpolation of x at time `time` in [t.front(), t.back()].
  Vector StateAt(double time) const;
};

/// ∫ ‖u‖² dt over the samples, by the trapezoidal rule.
double ControlEffort(const Trajectory& trajectory);

enum class SimulationStatus {
  kHorizon,    // integrated to the horizon
  kCertified,  // stopped early: the funnel lies in T for good (see Certify)
  kFailed,     // numerical failure; `reason` says which
  kStopped,    // the stop condition fired
  kSettled,    // stopped early: the first hit is final (SimulationProblem::first_hit)
};
const char* ToString(SimulationStatus status);

struct SimulationResult {
  SimulationStatus status = SimulationStatus::kHorizon;
  std::string reason;
  Trajectory trajectory;
  int steps = 0;           // accepted steps
  long rhs_evaluations = 0;  // by the stepper
  long evaluations = 0;      // of the closed loop in all, the recorded samples' included
};

/// What must hold for the state to stay in T forever after `t`: no circumvent active after t,
/// each α below its bound for good, and the box [ρ_L − A_L, ρ_U + A_U] inside T and clear of
/// every obstacle (A = max(α, θ(ψ∞)/(κ ψ∞)), the largest α can still become). Because ρ_L
/// only rises, ρ_U only falls and α only decays from then on, and the theorem keeps x in γ,
/// the trajectory stays in that box. Used by the simulator to stop and by the verifier.
bool Certify(const AdaptiveFunnel& funnel, double t, const double* alpha, const Box& target,
             const std::vector<Obstacle>& obstacles);

/// One closed loop to run: the plant, its funnel and gain k̂ (eqn:Control_ras), where it starts
/// and for how long. `target` and `obstacles` are only used for the early ends (Certify,
/// first_hit).
/// Every member refers to values the caller keeps alive for the call.
struct SimulationProblem {
  const ControlAffineModel& model;
  const AdaptiveFunnel& funnel;
  double gain = 1.0;
  const Vector& x0;
  double horizon = 20.0;  // s
  const Box& target;
  const std::vector<Obstacle>& obstacles;
  /// When given, Algorithm 1's hit test of the samples so far: the index in `obstacles` of the
  /// obstacle the path meets first, or none. The run then ends (kSettled) once that hit is
  /// final: no later obstacle's entry can come first, and the box of Certify is apart from
  /// the hit obstacle, so the path can enter it no more. Asked from the first step past the last
  /// window, each time the samples have doubled, and once the box is clear of every obstacle,
  /// until it names one. The trajectory is then the exact prefix of the whole run's.
  std::function<std::optional<int>(const Trajectory&)> first_hit = {};
  /// In how many components the box must be apart from the hit obstacle's projections before
  /// the run ends: 1, apart from its bounding box; a rule that reads the path while the other
  /// components are inside the obstacle's projections (the projection rule's windows) asks 2,
  /// so that no such stretch can begin after the end.
  int first_hit_apart = 1;
};

/// Runs the closed loop from closed_loop.x0 over [0, closed_loop.horizon].
/// @throws std::invalid_argument if sizes disagree or an option is not positive (misuse).
SimulationResult Simulate(const SimulationProblem& closed_loop,
                          const SimulationOptions& options = {}, const StopCondition& stop = {});

}  // namespace funnelras
