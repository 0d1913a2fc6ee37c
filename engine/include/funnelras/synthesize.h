#pragma once
// Algorithm 1 of the paper: add circumvents one obstacle at a time until the closed loop
// reaches T, avoids U and stays in X (Erratum 6: the paper checks only avoidance).

#include <chrono>
#include <cstddef>
#include <functional>
#include <optional>

#include "funnelras/problem.h"
#include "funnelras/run_result.h"
#include "funnelras/scenario.h"
#include "funnelras/simulate.h"
#include "funnelras/stop.h"

namespace funnelras {

struct SynthesisOptions {
  SimulationOptions simulation;
  /// Keep each iteration's trajectory in the log (for an iteration inspector).
  bool keep_iteration_trajectories = false;
  /// An evaluation one start's Algorithm 1 asks for again (the same circumvents: every
  /// restart's first iteration, a side the paper's rule draws again) is the one already made,
  /// not simulated anew: the simulation, the hit test and the verifier depend on the
  /// circumvents alone, so it is the same to the last digit. Off: every one is simulated (to
  /// compare).
  bool reuse_evaluations = true;
  /// Called with each run as soon as it and every earlier start's are final, in start order,
  /// on the caller's thread (a server streams it); with one thread, before the next start is
  /// begun. The run is also in the result.
  std::function<void(std::size_t index, const RunResult& run)> on_run;
  /// The starts run side by side on this many threads (at most one a start). Each start's run
  /// is the same whatever the number (its random choices are drawn from its own index's
  /// stream); only what a deadline cuts short can differ.
  std::size_t threads = 1;
  /// Shares the time up to the stop condition's deadline among the starts: each start still to
  /// run gets an equal share of what is left when its turn comes (time a quick start leaves
  /// goes to the later ones; on T threads, T times that share), so one hopeless start cannot
  /// leave the others unattempted. A start stopped by its share is kStopped, says so, and the
  /// later starts still run.
  bool share_time = false;
  /// A bound of each start's own, whatever the deadline (none: only the deadline and the share).
  std::optional<std::chrono::milliseconds> run_budget;
  /// Only this start (an index into the scenario's starts): the result holds its run alone,
  /// the run the whole synthesis would give it (its random choices are drawn from its own
  /// index's stream, so a scenario cut down to that start would not do).
  std::optional<std::size_t> only_start;
};

/// Runs Algorithm 1 (params.algorithm.strategy) for every accepted start; a rejected start's
/// run says why (Problem::start_problem). An infeasible arena is an outcome (status failed
/// with a reason), never an exception. Once `stop` fires, the run in progress comes back
/// kStopped and every later one kNotAttempted, and the result is marked stopped (as it is when
/// a start's own share or budget stops it: options.share_time, options.run_budget).
SynthesisResult Synthesize(const Problem& problem, const SynthesisOptions& options = {},
                           const StopCondition& stop = {});

/// Synthesize(Problem::Make(scenario), options, stop).
/// @throws ScenarioError when Validate(scenario) finds a problem (misuse).
SynthesisResult Synthesize(const Scenario& scenario, const SynthesisOptions& options = {},
                           const StopCondition& stop = {});

}  // namespace funnelras
