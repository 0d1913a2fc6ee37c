#include "funnelras/synthesize.h"

#include <chrono>

#include "input_limit.h"
#include "run_context.h"
#include "strategy.h"

namespace funnelras {

const char* ToString(RunStatus status) {
  switch (status) {
    case RunStatus::kSuccess:
      return "success";
    case RunStatus::kFailed:
      return "failed";
    case RunStatus::kRejected:
      return "rejected";
    case RunStatus::kStopped:
      return "stopped";
    case RunStatus::kNotAttempted:
      return "not_attempted";
  }
  return "unknown";
}

namespace internal {

std::unique_ptr<SynthesisStrategy> MakeStrategy(Strategy strategy) {
  switch (strategy) {
    case Strategy::kPaper:
      return MakePaperStrategy();
    case Strategy::kProjection:
      return MakeProjectionStrategy();
    case Strategy::kSearch:
      return MakeSearchStrategy();
  }
  return MakePaperStrategy();
}

}  // namespace internal

SynthesisResult Synthesize(const Problem& problem, const SynthesisOptions& options,
                           const StopCondition& stop) {
  const auto started = std::chrono::steady_clock::now();
  const Scenario& scenario = problem.scenario();
  const auto strategy = internal::MakeStrategy(scenario.params.algorithm.strategy);
  SynthesisResult result;
  for (std::size_t s = 0; s < scenario.starts.size(); ++s) {
    RunResult run;
    if (const auto& rejected = problem.start_problem(s)) {
      run.start = scenario.starts[s];
      run.status = RunStatus::kRejected;
      run.pointer = rejected->pointer;
      run.reason = rejected->message;
      run.attempts = 0;
    } else if (result.stopped) {
      run.start = scenario.starts[s];
      run.status = RunStatus::kNotAttempted;
      run.reason = "not attempted: the deadline had passed before this start's turn";
      run.attempts = 0;
    } else if (scenario.params.controller.input_limit > 0.0) {
      run = internal::RunWithInputLimit(problem, *strategy, options, stop, s);
    } else {
      internal::RunContext context(problem, scenario.params.circumvent, options, stop, s);
      run = strategy->Run(context);
    }
    result.stopped = result.stopped || run.status == RunStatus::kStopped ||
                     run.status == RunStatus::kNotAttempted;
    result.runs.push_back(std::move(run));
    if (options.on_run) options.on_run(s, result.runs.back());
  }
  if (result.stopped) result.warnings.push_back("stopped by the deadline: the result is partial");
  result.total_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  return result;
}

SynthesisResult Synthesize(const Scenario& scenario, const SynthesisOptions& options,
                           const StopCondition& stop) {
  return Synthesize(Problem::Make(scenario), options, stop);
}

}  // namespace funnelras
