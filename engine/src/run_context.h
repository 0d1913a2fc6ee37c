#pragma once
// What every strategy of Algorithm 1 shares for one start: simulating a controller and judging
// its trajectory (Evaluate), the log records, and turning an evaluation into the run's result.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "funnelras/problem.h"
#include "funnelras/run_result.h"
#include "funnelras/stop.h"
#include "funnelras/synthesize.h"

namespace funnelras::internal {

/// SplitMix64: a small, fully specified generator, so a seed means the same draws everywhere.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t Next() {
    ++draws_;
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  bool Coin() { return (Next() >> 63) != 0; }
  std::size_t Below(std::size_t count) { return static_cast<std::size_t>(Next() % count); }
  /// How many draws were made so far.
  std::uint64_t draws() const { return draws_; }

 private:
  std::uint64_t state_;
  std::uint64_t draws_ = 0;
};

std::string Fmt(double value);

/// One simulated controller and what its trajectory does.
struct Evaluation {
  std::vector<Circumvent> circumvents;
  SimulationResult sim;
  Eigen::MatrixXd positions;  // constrained components per sample
  std::optional<Hit> hit;     // the first obstacle come closer to than the clearance
  std::string problem;        // without a hit: why reach or stay fails (empty: success)
  double effort = 0.0;
  std::optional<Metrics> metrics;  // measured by the verifier, when it ran

  /// Simulated to its end, or settled on a hit (its trajectory a prefix).
  bool simulated() const {
    return sim.status == SimulationStatus::kHorizon || sim.status == SimulationStatus::kCertified ||
           sim.status == SimulationStatus::kSettled;
  }
  bool success() const { return simulated() && !hit && problem.empty(); }
};

/// A (component, side, window) to circumvent the hit obstacle with, and why.
struct Candidate {
  int dim = 0;
  Side side = Side::kLower;
  double t_enter = 0.0;
  double t_exit = 0.0;
  double cost = 0.0;  // how far the trajectory must be pushed (projection rule)
  std::string why;
};

/// The state of one start's synthesis. Simulations run in the problem's arena (obstacles grown,
/// radius 0); every would-be success is verified against the user's scenario.
class RunContext {
 public:
  /// `circumvent` is the setting the circumvents are made with (the scenario's, or one tried
  /// for an input limit); `index` is the start's, which seeds the draws.
  RunContext(const Problem& problem, const CircumventParams& circumvent,
             const SynthesisOptions& options, const StopCondition& stop, std::size_t index);

  const Problem& problem() const { return problem_; }
  const Scenario& arena() const { return problem_.arena(); }
  const ControlAffineModel& model() const { return problem_.model(); }
  const CircumventParams& circumvent() const { return circumvent_; }
  const AlgorithmParams& algorithm() const { return arena().params.algorithm; }
  const Vector& start() const { return start_; }
  const SynthesisOptions& options() const { return options_; }
  const StopCondition& stop() const { return stop_; }
  Rng& rng() { return rng_; }

  /// Simulates the controller these circumvents define and judges its trajectory. Cut short
  /// by the stop condition (in the simulation, the hit test or the verifier), the evaluation's
  /// simulation status is kStopped and it is never a success.
  ///
  /// With `settle_apart` > 0, the simulation ends once the path's first hit is final and the
  /// box it stays in is apart from the hit obstacle's projections in that many components
  /// (Simulate's first_hit and first_hit_apart; SimulationStatus::kSettled): the hit is the
  /// whole path's, and so is the path up to there, but the trajectory is that prefix. For a
  /// caller that reads a hit path no further (CircumventRule::settle_apart), not one that ranks
  /// paths (search). Never with the options' keep_iteration_trajectories: the inspector draws
  /// whole paths.
  Evaluation Evaluate(std::vector<Circumvent> circumvents, int settle_apart = 0);
  /// What an evaluation concluded, in words, for the iteration log.
  static std::string Outcome(const Evaluation& e);
  IterationRecord Record(const Evaluation& e, int attempt, int iteration) const;

  /// Moves an evaluation into the run as its controller and trajectory.
  void Adopt(Evaluation&& e, RunResult* run);
  /// A run whose adopted trajectory was settled on a hit (kSettled) gets the whole one: its
  /// controller simulated again without the early end, so that what is published is the same
  /// path as without it. Under the stop condition: cut short by it, the path is partial and
  /// its end says kStopped.
  void Complete(RunResult* run);
  /// The run's metrics: the verifier's, when it measured the adopted trajectory; else measured
  /// here, under the stop condition (ComputeMetrics).
  RunResult Finish(RunResult run);
  /// The run cut short by the stop condition, `why` in its reason.
  RunResult Stopped(RunResult run, const std::string& why);
  /// An empty run from this start.
  RunResult NewRun() const;

  /// 1e-9 of the arena's longest side, at least 1e-9.
  double Tolerance() const;
  /// Whether a circumvent on this side of component i can keep the opened funnel inside X:
  /// the room beyond the obstacle must exceed μ + δB (Erratum 3).
  bool SideFits(const Shape& shape, int i, Side side) const;
  /// `circumvents` with one more for `hit` as `c` says; with `merge`, one of the same
  /// obstacle, component and side is widened instead of stacked.
  std::vector<Circumvent> With(std::vector<Circumvent> circumvents, const Hit& hit,
                               const Candidate& c, bool merge) const;

 private:
  /// ĵ = argmin_j t̲^j (eqn:firstobs with Erratum 4). Sets *stopped, and gives up, when the
  /// stop condition fires (checked every 16 obstacles).
  std::optional<Hit> FirstHit(const Trajectory& trajectory, const Eigen::MatrixXd& positions,
                              bool* stopped) const;

  const Problem& problem_;
  const CircumventParams circumvent_;
  const SynthesisOptions& options_;
  const StopCondition& stop_;
  Rng rng_;
  Vector start_;
  std::optional<Metrics> adopted_metrics_;
};

}  // namespace funnelras::internal
