#pragma once
// An independent closed-loop simulator: the oracle the engine's results are checked against.
//
// It reads only data (the Scenario, a run's circumvents, a start) and shares no code with the
// engine's funnel, controller, model, geometry or simulator: every quantity is re-derived from
// MATH.md in its own code,
//   - in physical coordinates (x and one α per (component, bound) slot), not the engine's ε;
//   - with Boost.Odeint's runge_kutta_fehlberg78 under its controlled stepper, tight tolerances;
//   - with the exact γ̇ from forward-mode dual numbers pushed through ρ, β and the smooth max,
//     never a hand-derived formula;
//   - with its own f and g per model kind and u = −gᵀ (g gᵀ)⁻¹ v solved from them;
//   - with its own signed distances to boxes, balls and convex polygons (from the shapes'
//     data accessors only).
// On top of the trajectory it finds the minimum clearance to every obstacle and to the state
// space's faces over the continuous trajectory (not only at samples): see Report.
//
// The engine's contract it follows (engine/include/funnelras/funnel.h): per component i, the
// lower bound is smax(ρ_L, every lower-side β of i) − α_L and the upper bound
// smin(ρ_U, every upper-side β of i) + α_U, each as one log-sum-exp; α_U exists when i has a
// lower-side circumvent and is driven by ψ = ρ_U − max β_lower − μ, α_L when it has an
// upper-side one, with ψ = min β_upper − ρ_L − μ (hard max and min); ρ is built on the scenario's
// state space shrunk by params.robot.radius. Obstacles are the scenario's own, not grown: a
// clearance is the signed distance of the robot's centre to the obstacle minus the radius.

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "funnelras/funnel.h"
#include "funnelras/scenario.h"

namespace funnelras::oracle {

struct OracleOptions {
  /// Odeint's error control: |err_i| <= abs_tol + rel_tol (|y_i| + h |ẏ_i|) per step, and the
  /// same allowance for the step's quadrature of the funnel's time-only part (oracle.cpp).
  /// 1e-12 agrees with 1e-14 to 8e-9 in the state and 2e-11 in the minimum clearance on the
  /// paper's cases, at 1.4 to 1.8 times the steps of 1e-10 (figures in oracle.cpp).
  double abs_tol = 1e-12;
  double rel_tol = 1e-12;
  /// Longest step, s: keeps samples dense enough for the clearance search on quiet stretches.
  double max_step = 0.02;
  /// Step attempts (accepted and rejected) before the replay gives up as a runaway.
  long max_attempts = 400000;
};

/// The closest approach to one obstacle over [0, t_end].
struct ObstacleClearance {
  std::string id;
  double clearance = std::numeric_limits<double>::infinity();  // signed distance − radius
  double time = 0.0;
};

/// What the oracle saw over [0, t_end].
struct OracleReport {
  bool ok = false;                           // integrated to t_end (false: see failure)
  std::string failure;                       // why not, in words
  double t_end = 0.0;                        // the time reached
  std::vector<ObstacleClearance> obstacles;  // one per scenario obstacle, in order
  /// The smallest of `obstacles` (infinity without obstacles) and when it occurs.
  double min_clearance = std::numeric_limits<double>::infinity();
  double min_clearance_time = 0.0;
  std::string closest_obstacle;
  /// The smallest distance from the robot (centre minus radius) to a face of the scenario's
  /// state space; negative when it leaves it.
  double face_clearance = std::numeric_limits<double>::infinity();
  double face_clearance_time = 0.0;
  Vector end_state;            // full model state at t_end
  bool end_in_target = false;  // its constrained components in the (closed) target box
  double max_abs_input = 0.0;  // largest |u_k| at the accepted steps
  long steps = 0;              // accepted steps
  long rejected = 0;           // rejected attempts (error control and domain)
  long rhs_evaluations = 0;    // including the clearance search's re-integrations
};

class ClosedLoopOracle {
 public:
  /// @throws std::invalid_argument for a model kind it does not know or sizes that disagree.
  ClosedLoopOracle(const Scenario& scenario, std::vector<Circumvent> circumvents,
                   const OracleOptions& options = {});
  ~ClosedLoopOracle();
  ClosedLoopOracle(const ClosedLoopOracle&) = delete;
  ClosedLoopOracle& operator=(const ClosedLoopOracle&) = delete;

  /// Integrates from the full model state x0 (α = 0) over [0, t_end], keeping every accepted
  /// step. Returns false when it cannot (start outside the funnel, singular adaptive law, the
  /// step cap, step-size underflow); failure() says why, and the steps kept so far stay usable.
  bool Integrate(const Vector& x0, double t_end);
  const std::string& failure() const;
  /// The time integrated to.
  double t_reached() const;

  /// The full model state at t in [0, t_reached()], re-integrated from the accepted step
  /// before t at the oracle's tolerance (no interpolation).
  Vector StateAt(double t) const;

  /// Clearances, face clearance, end state and input over [0, t_until] (default: everything
  /// integrated). The minima are found on the continuous trajectory: the distance is taken at
  /// every accepted step and at 7 points between on the cubic Hermite interpolant, and around
  /// each local minimum of that sequence that could lie below the best sampled value (by the
  /// step's chord-deviation bound h |Δẋ| / 8) it is minimised in t with Brent's method on
  /// states re-integrated from the step before. Measured against replays with 100 times denser
  /// steps (OracleTest.DISABLED_MeasureClearanceSearch, 60 successes of all families): equal
  /// to 3e-9, 6e-10 of the arena, which is the integration's own agreement at that density.
  OracleReport Report(std::optional<double> t_until = std::nullopt) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Integrate + Report in one call.
OracleReport Replay(const Scenario& scenario, const std::vector<Circumvent>& circumvents,
                    const Vector& x0, double t_end, const OracleOptions& options = {});

/// One leg of a chained (`guided`) run, as the result format holds it (docs/GUIDED.md): the
/// leg's X and target, its ρ∞, its circumvents (times from the leg's start) and its run times.
struct OracleLeg {
  Box state_space;
  Box target;
  double rho_inf = 0.0;
  std::vector<Circumvent> circumvents;
  double t_begin = 0.0;
  double t_switch = 0.0;
};

/// A chained run simulated leg by leg from those data alone: leg k is the scenario with X, T
/// and ρ∞ the leg's (η the scenario's for the scenario's own target box, else the target's
/// centre, as docs/GUIDED.md has it), integrated by its own ClosedLoopOracle from α = 0 and
/// the state where the oracle's leg k − 1 ended at its t_switch (never the engine's). Each
/// leg's report measures the robot against every obstacle of the scenario, not only the leg's.
class ChainOracle {
 public:
  ChainOracle(const Scenario& scenario, std::vector<OracleLeg> legs,
              const OracleOptions& options = {});
  ~ChainOracle();
  ChainOracle(const ChainOracle&) = delete;
  ChainOracle& operator=(const ChainOracle&) = delete;

  /// Integrates every leg over [t_begin, t_switch], the last one on to `last_until` (run time)
  /// when that is later (a success promises to stay in T). False when a leg cannot be
  /// integrated; failure() names it, and the legs before stay usable.
  bool Integrate(const Vector& x0, double last_until = 0.0);
  const std::string& failure() const;
  std::size_t legs_integrated() const;

  /// The state at run time t in leg k (at a switch, each of the two legs has its own).
  Vector StateAt(std::size_t k, double t) const;
  /// Leg k's report over [t_begin, min(t_until, its end)] in the leg's own time; its
  /// face_clearance is to the leg's X, end_in_target about the leg's target.
  OracleReport Report(std::size_t k, std::optional<double> t_until = std::nullopt) const;

 private:
  std::vector<OracleLeg> data_;
  std::vector<std::unique_ptr<ClosedLoopOracle>> legs_;
  std::string failure_;
  Scenario scenario_;
  OracleOptions options_;
};

/// The oracle's own signed distance from p (constrained components) to an obstacle's shape:
/// Euclidean distance to the boundary, negative inside.
double SignedDistance(const Shape& shape, const Eigen::Ref<const Vector>& p);

}  // namespace funnelras::oracle
