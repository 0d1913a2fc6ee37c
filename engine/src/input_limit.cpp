#include "input_limit.h"

#include <optional>
#include <sstream>

namespace funnelras::internal {

RunResult RunWithInputLimit(const Problem& problem, SynthesisStrategy& strategy,
                            const SynthesisOptions& options, const StopCondition& stop,
                            std::size_t index) {
  const Scenario& original = problem.scenario();
  InputLimitReport report;
  report.limit = original.params.controller.input_limit;
  std::optional<RunResult> first_failure, best;  // best: the success with the lowest peak
  CircumventTuning first_failure_tuning;
  bool cut_short = false;
  for (const CircumventTuning& tuning : InputTuningGrid(original.params.circumvent)) {
    if (report.tried > 0 && stop.ShouldStop()) {
      cut_short = true;
      break;
    }
    CircumventParams circumvent = original.params.circumvent;
    circumvent.smoothness = tuning.smoothness;
    circumvent.margin_time = tuning.margin_time;
    RunContext context(problem, circumvent, options, stop, index);
    RunResult run = strategy.Run(context);
    ++report.tried;
    cut_short = run.status == RunStatus::kStopped;
    if (run.status == RunStatus::kSuccess) {
      ++report.succeeded;
      if (!best || run.metrics.max_abs_input < report.peak) {
        report.peak = run.metrics.max_abs_input;
        report.chosen = tuning;
        best = std::move(run);
      }
      report.met = report.peak <= report.limit;
      if (report.met) break;
    } else if (!first_failure) {
      first_failure_tuning = tuning;
      first_failure = std::move(run);
    }
    if (cut_short) break;
  }
  if (!best) {  // no setting succeeded: the first failure as it is (the scenario's own setting)
    report.chosen = first_failure_tuning;
    first_failure->input_limit = report;
    return std::move(*first_failure);
  }
  RunResult run = std::move(*best);
  run.input_limit = report;
  if (!report.met) {
    std::ostringstream why;
    why << "no controller keeps the input under the limit " << report.limit << ": of "
        << report.tried << " settings of smoothness and margin_time tried, " << report.succeeded
        << " reach, avoid and stay, and the lowest input peak among them is " << report.peak
        << " (smoothness " << report.chosen.smoothness << ", margin_time "
        << report.chosen.margin_time << ")";
    if (cut_short) why << "; stopped by the deadline before every setting was tried";
    run.status = RunStatus::kFailed;
    run.reason = why.str();
  }
  return run;
}

}  // namespace funnelras::internal
