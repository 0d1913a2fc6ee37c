#pragma once
// The synthesized controller under perturbation: one closed loop of its own, integrated in the
// plant's coordinates x (not the synthesizer's transformed error ε, whose map back keeps every
// state inside the funnel by construction: here the state may leave it, and that is a result).
//
//   ẋ  = f(x) + (1 + e) g(x) u + d(t)          the true plant
//   x̂  = x + n(t)                              what the controller measures
//   u  = −gᵀ(x̂) (g gᵀ)⁻¹(x̂) v(x̂, t)           eqn:Control_ras at x̂, the funnel's own α
//   α̇ = θ(ψ) / (ψ + α) − κ α                  eqn:adap, integrated alongside
//
// Every random number of a run comes from its own seed (RunSeed), so a study is the same
// whatever the number of threads and a run can be replayed from its seed alone.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "funnelras/funnel.h"
#include "funnelras/problem.h"
#include "funnelras/stop.h"

namespace funnelras {

/// The perturbations of a study; each 0 switches its kind off.
struct Perturbations {
  /// D: the additive disturbance on every state component,
  /// dᵢ(t) = D Σₖ aᵢₖ sin(k ω t + φᵢₖ), k = 1 … kDisturbanceTerms, with aᵢₖ >= 0 and
  /// Σₖ aᵢₖ = 1 (so |dᵢ| <= D), the phases φᵢₖ uniform in [0, 2π) and one base frequency ω
  /// per run uniform in [kDisturbanceMinFrequency, kDisturbanceMaxFrequency / kDisturbanceTerms]
  /// rad/s: smooth, bounded, different for every run. Harmonics of one base frequency, so the
  /// closed loop evaluates one sine and cosine, the rest by the angle-addition recurrence (a
  /// sine per term and component was 28% of a run's time).
  double disturbance = 0.0;
  /// σ: Gaussian measurement noise, independent on every state component, of standard
  /// deviation σ, held constant over each interval [k h, (k + 1) h) of h = noise_hold (a
  /// sampled sensor). Unbounded: a draw beyond the funnel's margin is a failure, as it would be.
  double noise = 0.0;
  double noise_hold = 0.02;  // s
  /// E: the plant's input matrix is (1 + e) g with one e per run, uniform in [−E, E]; E < 1.
  double gain_error = 0.0;
  /// R: the start is drawn uniformly from the box of half-side R around the nominal start in
  /// the constrained components (the others kept), redrawn (up to kStartDraws times) while it
  /// lies outside the state space shrunk by the robot's radius or within the radius of an
  /// obstacle.
  double start_error = 0.0;
};

inline constexpr int kDisturbanceTerms = 3;
inline constexpr double kDisturbanceMinFrequency = 0.5;  // rad/s
inline constexpr double kDisturbanceMaxFrequency = 5.0;  // rad/s
inline constexpr int kStartDraws = 100;

/// Why Perturbations cannot be used, naming the field ("gain_error"), or empty.
std::string PerturbationProblem(const Perturbations& perturbations);

/// The seed of run `run` of start `start` in a study seeded with `seed`: splitmix64 applied
/// to the three in turn, so neighbouring runs get unrelated streams.
std::uint64_t RunSeed(std::uint64_t seed, std::size_t start, std::size_t run);

/// What one run drew from its seed (with std::mt19937_64): the gain error, the disturbance's
/// terms, the noise's own seed, then the start.
struct PerturbationDraw {
  std::uint64_t seed = 0;
  double gain_error = 0.0;               // e
  Eigen::MatrixXd amplitude, phase;  // n × kDisturbanceTerms, the amplitude times D
  double frequency = 0.0;             // ω
  std::uint64_t noise_seed = 0;
  Vector start;                           // the perturbed start (full state)
  std::string start_problem;              // why no usable start was drawn, or empty
};

/// @pre nominal has the model's state size; PerturbationProblem(perturbations) is empty.
PerturbationDraw DrawPerturbation(const Problem& problem, const Vector& nominal,
                                  const Perturbations& perturbations, std::uint64_t seed);

/// How a perturbed run failed.
enum class RobustFailure {
  kNone,
  kStart,           // no usable perturbed start was drawn
  kLeftFunnel,      // the measured state reached the funnel's boundary: u is undefined there
  kCollision,       // the robot touched an obstacle (grown by its radius)
  kLeftStateSpace,  // the robot left the state space (shrunk by its radius)
  kNotInTarget,     // not in the target at the horizon
  kNumerical,       // the integrator could not go on (too stiff, non-finite)
  kStopped,         // the caller's stop condition fired
};
const char* ToString(RobustFailure failure);

/// The run's samples: one at every accepted integrator step.
struct PerturbedTrajectory {
  std::vector<double> t;
  std::vector<Vector> x;         // true state
  std::vector<Vector> measured;  // x̂
  std::vector<Vector> u;
  std::vector<Vector> lower, upper;  // γ_L, γ_U
};

struct PerturbedRun {
  bool success = false;  // reached T, stayed in it to the horizon, avoided U, stayed in X
  RobustFailure failure = RobustFailure::kNone;
  std::string reason;    // empty on success
  double end_time = 0.0;  // the horizon, when it was certified, or when the run failed
  bool certified = false;  // ended early: see PerturbedOptions::stop_when_certified
  /// From when the robot stayed in T to the end (sampled; none if it is not in T at the end).
  std::optional<double> reach_time;
  /// Smallest signed distance from the robot's disc to any obstacle at the samples (none:
  /// no obstacles or no sample); negative inside. Sampled, not a bound on the continuous path.
  std::optional<double> min_clearance;
  double max_abs_input = 0.0;  // largest |u_k| at the samples
  int steps = 0;               // accepted steps
  std::optional<PerturbedTrajectory> trajectory;
};

struct PerturbedOptions {
  double rel_tol = 1e-6;
  double abs_tol = 1e-7;
  /// The longest step, and so the longest gap between samples (s).
  double max_step = 0.02;
  int max_steps = 100000;
  /// Without measurement noise, end a run once Certify (simulate.h) holds, as the synthesizer
  /// does: the funnel then lies in the target for good, clear of the obstacles, and the law
  /// keeps x inside it for any bounded d, continuous f and 1 + e > 0 (with V = ε²/2,
  /// V̇ <= |ξ ε| c − (1 + e) k̂ ξ² ε² < 0 once |ε| is large: the barrier outgrows every bounded
  /// term). Measurement noise voids that argument (u is computed at x̂, not x), so a noisy run
  /// always goes to the horizon; so does every run when this is false.
  bool stop_when_certified = true;
  bool keep_trajectory = false;
};

/// Runs the perturbed closed loop of `funnel` (BuildFunnel of a run's circumvents) from
/// draw.start over [0, horizon] (params.algorithm.horizon), gain params.controller.gain. Each
/// run ends on the horizon, its certification or its first failure; nothing it meets is
/// thrown.
/// @throws std::invalid_argument on misuse: sizes that disagree, bad perturbations or options.
PerturbedRun SimulatePerturbed(const Problem& problem, const AdaptiveFunnel& funnel,
                               const Perturbations& perturbations, const PerturbationDraw& draw,
                               const PerturbedOptions& options = {},
                               const StopCondition& stop = {});

}  // namespace funnelras
