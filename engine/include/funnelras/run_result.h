#pragma once
// What synthesis returns and the verifier measures: per start a status, the controller (its
// circumvents), the closed-loop trajectory, its metrics and the iteration log.

#include <optional>
#include <string>
#include <vector>

#include "funnelras/funnel.h"
#include "funnelras/params.h"
#include "funnelras/simulate.h"

namespace funnelras {

/// How a run ended: a controller found (reach, avoid and stay verified), none found, the start
/// rejected before any work (`pointer` names it), cut short by the stop condition, or never
/// begun because the stop condition had fired during an earlier start; or (the `guided`
/// strategy) the guide found no path through the free space from the start to the target.
enum class RunStatus { kSuccess, kFailed, kRejected, kStopped, kNotAttempted, kNoPath };
const char* ToString(RunStatus status);

/// The first obstacle a trajectory enters, with [t̲, t̄] (eqn:firstobs, Erratum 4).
struct Hit {
  int obstacle = -1;
  std::string obstacle_id;
  double t_enter = 0.0;
  double t_exit = 0.0;
};

struct Choice {
  int dim = 0;
  Side side = Side::kLower;
  std::string why;
};

struct IterationRecord {
  int attempt = 0;    // 0 for the first try, then one per restart
  int iteration = 0;  // circumvents in place when this trajectory was simulated
  std::optional<Hit> hit;
  std::optional<Choice> choice;
  std::string outcome;                   // what this iteration concluded, in words
  std::optional<Trajectory> trajectory;  // only with keep_iteration_trajectories
};

/// Figures of merit of one closed-loop run (the result format's "metrics").
struct Metrics {
  std::optional<double> reach_time;  // first time from which x stays in T to the end
  /// Smallest signed distance from the robot to any obstacle over the continuous trajectory
  /// (none: no obstacles), within clearance_tolerance of the truth.
  std::optional<double> min_clearance;
  double clearance_tolerance = 0.0;
  double max_abs_input = 0.0;      // largest |u_k|
  double control_effort = 0.0;     // ∫ ‖u‖² dt
  double min_funnel_margin = 0.0;  // smallest distance from x to a funnel bound
};

/// How params.controller.input_limit was met (or not) for one run.
struct InputLimitReport {
  double limit = 0.0;
  bool met = false;
  /// The returned run's largest |u_k|, or the smallest one of any success when none met it.
  double peak = 0.0;
  CircumventTuning chosen;  // the (k, δt) of the returned run
  int tried = 0;            // settings of InputTuningGrid synthesized
  int succeeded = 0;        // of those, how many reached, avoided and stayed
};

/// One leg of a `guided` run: a reach-and-stay problem of its own, solved by the funnel
/// controller from where the previous leg switched. Its problem is the scenario with the state
/// space `state_space`, the target `target` (η its centre), its own ρ∞ and the obstacles near
/// the leg (LegScenario); the last leg's target lies in the scenario's.
struct Leg {
  Box state_space;                      // the leg's X, in the scenario's coordinates
  Box target;                           // a box around the waypoint; in T for the last leg
  /// ρ∞ of the leg's funnel: the scenario's, or less where eqn:perform asks for it (a long box
  /// closing on a small target).
  double rho_inf = 0.0;
  std::vector<Circumvent> circumvents;  // the leg's controller, times from the leg's start
  double t_begin = 0.0;                 // run time at which the leg starts
  double t_switch = 0.0;                // run time at which the next leg takes over (its end)
  /// The leg's samples in the run's trajectory, [first_sample, last_sample]; the switching
  /// state appears twice, as the last sample of one leg and the first of the next.
  std::size_t first_sample = 0;
  std::size_t last_sample = 0;
};

struct RunResult {
  Vector start;
  RunStatus status = RunStatus::kFailed;
  std::string reason;                   // empty on success
  std::string pointer;                  // the field a rejection concerns, e.g. "/starts/1"
  int iterations = 0;                   // circumvents of the returned controller
  int attempts = 0;                     // 1 + restarts used
  std::vector<Circumvent> circumvents;  // the whole controller, with the scenario
  Trajectory trajectory;
  SimulationStatus end = SimulationStatus::kHorizon;
  Metrics metrics;
  std::vector<IterationRecord> log;
  std::optional<InputLimitReport> input_limit;  // only with params.controller.input_limit
  /// The `guided` strategy's legs (empty otherwise): `trajectory` is theirs back to back, and
  /// `circumvents` the last leg's (its times from that leg's start).
  std::vector<Leg> legs;
};

struct SynthesisResult {
  std::vector<RunResult> runs;
  std::vector<std::string> warnings;
  double total_ms = 0.0;
  bool stopped = false;
};

}  // namespace funnelras
