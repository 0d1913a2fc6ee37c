#include "funnelras/synthesize.h"

#include <chrono>
#include <string>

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
    case RunStatus::kNoPath:
      return "no_path";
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
    case Strategy::kGuided:
      return MakeGuidedStrategy();
  }
  return MakePaperStrategy();
}

}  // namespace internal

namespace {

using Clock = StopCondition::Clock;

std::string Milliseconds(Clock::duration d) {
  return std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(d).count()) + " ms";
}

/// Start s's own stop condition: `stop`, its deadline brought forward to the start's share of
/// the time left (`waiting` starts still to run, this one included) and its own budget. `why`
/// names what set the sooner deadline, if anything did.
StopCondition StartStop(const StopCondition& stop, const SynthesisOptions& options,
                        std::size_t waiting, std::string* why) {
  const auto now = Clock::now();
  StopCondition own = stop;
  if (options.share_time && stop.deadline() && waiting > 1) {
    const auto left = *stop.deadline() - now;
    if (left > Clock::duration::zero()) {
      const auto share = left / static_cast<long>(waiting);
      own = own.Sooner(now + share);
      *why = "its share of the time left: " + Milliseconds(share) + " of " + Milliseconds(left) +
             " for " + std::to_string(waiting) + " starts";
    }
  }
  if (options.run_budget && (!own.deadline() || now + *options.run_budget < *own.deadline())) {
    own = own.Sooner(now + *options.run_budget);
    *why = "its budget of " + Milliseconds(*options.run_budget) + " per start";
  }
  return own;
}

}  // namespace

SynthesisResult Synthesize(const Problem& problem, const SynthesisOptions& options,
                           const StopCondition& stop) {
  const auto started = std::chrono::steady_clock::now();
  const Scenario& scenario = problem.scenario();
  const auto strategy = internal::MakeStrategy(scenario.params.algorithm.strategy);
  SynthesisResult result;
  std::size_t waiting = 0;  // accepted starts not yet run
  const auto chosen = [&options](std::size_t s) {
    return !options.only_start || *options.only_start == s;
  };
  for (std::size_t s = 0; s < scenario.starts.size(); ++s) {
    waiting += chosen(s) && !problem.start_problem(s);
  }
  bool out_of_time = false;  // `stop` itself stopped a run
  int stopped_by_share = 0;
  for (std::size_t s = 0; s < scenario.starts.size(); ++s) {
    if (!chosen(s)) continue;
    RunResult run;
    std::string sooner;
    const StopCondition own =
        problem.start_problem(s) ? stop : StartStop(stop, options, waiting, &sooner);
    if (const auto& rejected = problem.start_problem(s)) {
      run.start = scenario.starts[s];
      run.status = RunStatus::kRejected;
      run.pointer = rejected->pointer;
      run.reason = rejected->message;
      run.attempts = 0;
    } else if (out_of_time) {
      run.start = scenario.starts[s];
      run.status = RunStatus::kNotAttempted;
      run.reason = "not attempted: the deadline had passed before this start's turn";
      run.attempts = 0;
    } else {
      --waiting;
      if (scenario.params.controller.input_limit > 0.0) {
        run = internal::RunWithInputLimit(problem, *strategy, options, own, s);
      } else {
        internal::RunContext context(problem, scenario.params.circumvent, options, own, s);
        run = strategy->Run(context);
      }
      if (run.status == RunStatus::kStopped) {
        if (stop.ShouldStop() || sooner.empty()) {
          out_of_time = true;
        } else {
          ++stopped_by_share;
          run.reason += " after " + sooner + "; the later starts still run";
        }
      }
    }
    result.stopped = result.stopped || run.status == RunStatus::kStopped ||
                     run.status == RunStatus::kNotAttempted;
    result.runs.push_back(std::move(run));
    if (options.on_run) options.on_run(s, result.runs.back());
  }
  if (out_of_time) result.warnings.push_back("stopped by the deadline: the result is partial");
  if (stopped_by_share > 0) {
    result.warnings.push_back(std::to_string(stopped_by_share) +
                              " start(s) stopped after their own share of the time: the result "
                              "is partial");
  }
  result.total_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  return result;
}

SynthesisResult Synthesize(const Scenario& scenario, const SynthesisOptions& options,
                           const StopCondition& stop) {
  return Synthesize(Problem::Make(scenario), options, stop);
}

}  // namespace funnelras
