#include "funnelras/synthesize.h"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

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
/// the time left (`waiting` starts still to begin, this one included, on `threads` threads) and
/// its own budget. `why` names what set the sooner deadline, if anything did.
StopCondition StartStop(const StopCondition& stop, const SynthesisOptions& options,
                        std::size_t waiting, std::size_t threads, std::string* why) {
  const auto now = Clock::now();
  StopCondition own = stop;
  if (options.share_time && stop.deadline() && waiting > threads) {
    const auto left = *stop.deadline() - now;
    if (left > Clock::duration::zero()) {
      const auto share = left * static_cast<long>(threads) / static_cast<long>(waiting);
      own = own.Sooner(now + share);
      *why = "its share of the time left: " + Milliseconds(share) + " of " + Milliseconds(left) +
             " for " + std::to_string(waiting) + " starts" +
             (threads > 1 ? " on " + std::to_string(threads) + " threads" : "");
    }
  }
  if (options.run_budget && (!own.deadline() || now + *options.run_budget < *own.deadline())) {
    own = own.Sooner(now + *options.run_budget);
    *why = "its budget of " + Milliseconds(*options.run_budget) + " per start";
  }
  return own;
}

/// The runs of one synthesis, begun in start order by one or more threads: what each start
/// gets (rejected, not attempted, or its strategy's run) and what the result says of them.
class Starts {
 public:
  Starts(const Problem& problem, const SynthesisOptions& options, const StopCondition& stop)
      : problem_(problem), options_(options), stop_(stop) {
    const std::size_t n = problem.scenario().starts.size();
    runs_.resize(n);
    for (std::size_t s = 0; s < n; ++s) waiting_ += Chosen(s) && !problem.start_problem(s);
    threads_ = std::max<std::size_t>(1, std::min(options.threads, waiting_));
  }

  bool Chosen(std::size_t s) const { return !options_.only_start || *options_.only_start == s; }
  std::size_t size() const { return runs_.size(); }
  /// The threads the starts run on: options.threads, at most one a start to run, at least 1.
  std::size_t threads() const { return threads_; }

  /// Begins the next chosen start, runs it and keeps its run; false when none is left. Called
  /// by each thread until it returns false.
  bool RunNext(internal::SynthesisStrategy& strategy) {
    std::unique_lock lock(mutex_);
    while (next_ < runs_.size() && !Chosen(next_)) ++next_;
    if (next_ == runs_.size() || error_ || abandoned_) return false;
    const std::size_t s = next_++;
    const Scenario& scenario = problem_.scenario();
    RunResult run;
    if (const auto& rejected = problem_.start_problem(s)) {
      run.start = scenario.starts[s];
      run.status = RunStatus::kRejected;
      run.pointer = rejected->pointer;
      run.reason = rejected->message;
      run.attempts = 0;
    } else if (out_of_time_) {
      --waiting_;
      run.start = scenario.starts[s];
      run.status = RunStatus::kNotAttempted;
      run.reason = "not attempted: the deadline had passed before this start's turn";
      run.attempts = 0;
    } else {
      std::string sooner;
      const StopCondition own = StartStop(stop_, options_, waiting_, threads_, &sooner);
      --waiting_;
      lock.unlock();
      try {
        if (scenario.params.controller.input_limit > 0.0) {
          run = internal::RunWithInputLimit(problem_, strategy, options_, own, s);
        } else {
          internal::RunContext context(problem_, scenario.params.circumvent, options_, own, s);
          run = strategy.Run(context);
        }
      } catch (...) {
        // Kept for the caller's thread, which rethrows it; no other start is begun.
        lock.lock();
        if (!error_) error_ = std::current_exception();
        done_.notify_all();
        return false;
      }
      lock.lock();
      if (run.status == RunStatus::kStopped) {
        if (stop_.ShouldStop() || sooner.empty()) {
          out_of_time_ = true;
        } else {
          ++stopped_by_share_;
          run.reason += " after " + sooner + "; the later starts still run";
        }
      }
    }
    runs_[s] = std::move(run);
    done_.notify_all();
    return true;
  }

  /// Waits for start s's run; nullptr when a run threw instead (error()).
  const RunResult* Wait(std::size_t s) {
    std::unique_lock lock(mutex_);
    done_.wait(lock, [&] { return runs_[s].has_value() || error_; });
    return runs_[s] ? &*runs_[s] : nullptr;
  }
  /// No start is begun after this (on_run threw on the caller's thread).
  void Abandon() {
    std::lock_guard lock(mutex_);
    abandoned_ = true;
  }
  /// What a run threw, once every thread has ended.
  std::exception_ptr error() const { return error_; }

  /// The result, once every chosen start's run is in.
  SynthesisResult Take() {
    SynthesisResult result;
    for (std::size_t s = 0; s < runs_.size(); ++s) {
      if (!runs_[s]) continue;
      const RunResult& run = *runs_[s];
      result.stopped = result.stopped || run.status == RunStatus::kStopped ||
                       run.status == RunStatus::kNotAttempted;
      result.runs.push_back(std::move(*runs_[s]));
    }
    if (out_of_time_) result.warnings.push_back("stopped by the deadline: the result is partial");
    if (stopped_by_share_ > 0) {
      result.warnings.push_back(std::to_string(stopped_by_share_) +
                                " start(s) stopped after their own share of the time: the "
                                "result is partial");
    }
    return result;
  }

 private:
  const Problem& problem_;
  const SynthesisOptions& options_;
  const StopCondition& stop_;
  std::size_t threads_ = 1;
  std::mutex mutex_;
  std::condition_variable done_;
  std::vector<std::optional<RunResult>> runs_;  // by start index
  std::size_t next_ = 0;     // the next start to begin
  std::size_t waiting_ = 0;  // accepted starts not yet begun
  bool out_of_time_ = false;  // `stop` itself stopped a run
  int stopped_by_share_ = 0;
  std::exception_ptr error_;  // the first a run threw
  bool abandoned_ = false;
};

}  // namespace

SynthesisResult Synthesize(const Problem& problem, const SynthesisOptions& options,
                           const StopCondition& stop) {
  const auto started = std::chrono::steady_clock::now();
  const Scenario& scenario = problem.scenario();
  Starts starts(problem, options, stop);
  const auto strategy_of = [&scenario] {
    return internal::MakeStrategy(scenario.params.algorithm.strategy);
  };
  // One thread: the caller's own, which begins each start just before handing its run to
  // on_run. More: a pool begins them, and the caller hands the runs over in start order as they
  // come in. The pool is joined before anything is rethrown (jthread), a run's exception after
  // every thread has ended.
  const auto single = starts.threads() == 1 ? strategy_of() : nullptr;
  std::vector<std::jthread> pool;
  if (!single) {
    pool.reserve(starts.threads());
    for (std::size_t k = 0; k < starts.threads(); ++k) {
      pool.emplace_back([&starts, &strategy_of] {
        const auto strategy = strategy_of();
        while (starts.RunNext(*strategy)) {
        }
      });
    }
  }
  try {
    for (std::size_t s = 0; s < starts.size(); ++s) {
      if (!starts.Chosen(s)) continue;
      if (single) starts.RunNext(*single);
      const RunResult* run = starts.Wait(s);
      if (run == nullptr) break;
      if (options.on_run) options.on_run(s, *run);
    }
  } catch (...) {
    starts.Abandon();
    throw;
  }
  pool.clear();
  if (starts.error()) std::rethrow_exception(starts.error());
  SynthesisResult result = starts.Take();
  result.total_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  return result;
}

SynthesisResult Synthesize(const Scenario& scenario, const SynthesisOptions& options,
                           const StopCondition& stop) {
  return Synthesize(Problem::Make(scenario), options, stop);
}

}  // namespace funnelras
