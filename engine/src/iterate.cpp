#include "iterate.h"

#include <cstdint>
#include <string>
#include <utility>

#include "text.h"

namespace funnelras::internal {

RunResult Iterate(RunContext& context, CircumventRule& rule, int restarts) {
  RunResult run = context.NewRun();
  const AlgorithmParams& algo = context.algorithm();
  std::string last_outcome;
  // Set when an attempt of a stateless rule made no random draw: a restart would repeat it.
  bool forced = false;
  for (int attempt = 0; attempt <= restarts && !forced; ++attempt) {
    run.attempts = attempt + 1;
    const std::uint64_t draws = context.rng().draws();
    std::vector<Circumvent> circumvents;
    for (int iteration = 0;; ++iteration) {
      Evaluation e = context.Evaluate(circumvents, rule.settle_apart());
      IterationRecord record = context.Record(e, attempt, iteration);
      const std::optional<Hit> hit = e.hit;
      std::optional<Candidate> choice;
      // The next controller starts from this one (the projection rule may drop a circumvent
      // that was shown not to work; the run keeps the one that made this trajectory).
      std::vector<Circumvent> next = e.circumvents;
      if (hit && iteration < algo.max_iterations) choice = rule.Choose(context, e, &next);
      const bool success = e.success();
      const SimulationStatus status = e.sim.status;
      context.Adopt(std::move(e), &run);
      if (status == SimulationStatus::kStopped) {
        // Copied first: the order in which arguments are evaluated is unspecified, and clang
        // moves `run` (and its log) into the parameter before reading the outcome.
        const std::string why = record.outcome;
        run.log.push_back(std::move(record));
        return context.Stopped(std::move(run), why);
      }
      if (success) {
        run.log.push_back(std::move(record));
        run.status = RunStatus::kSuccess;
        return context.Finish(std::move(run));
      }
      if (!hit) {  // failed simulation, or avoids everything and misses reach or stay
        last_outcome = record.outcome;
        run.log.push_back(std::move(record));
        break;
      }
      if (iteration >= algo.max_iterations) {
        record.outcome = "still comes within the clearance of obstacle \"" + hit->obstacle_id +
                         "\" at t = " + Fmt(hit->t_enter) + " s after " +
                         std::to_string(iteration) + " circumvents (the iteration cap)";
        last_outcome = record.outcome;
        run.log.push_back(std::move(record));
        break;
      }
      if (!choice) {
        record.outcome = "obstacle \"" + hit->obstacle_id +
                         "\" cannot be circumvented: no component has room for the funnel "
                         "beside it";
        last_outcome = record.outcome;
        run.log.push_back(std::move(record));
        break;
      }
      record.choice = Choice{choice->dim, choice->side, choice->why};
      circumvents = context.With(std::move(next), *hit, *choice, rule.merges());
      record.outcome = std::string(!rule.merges() || circumvents.size() > run.circumvents.size()
                                       ? "added a circumvent on the "
                                       : "widened the circumvent on the ") +
                       ToString(choice->side) + " bound of " +
                       internal::ComponentName(choice->dim);
      run.log.push_back(std::move(record));
    }
    forced = rule.stateless() && context.rng().draws() == draws;
  }
  // The last path, published with the failure, whole.
  context.Complete(&run);
  run.status = RunStatus::kFailed;
  run.reason = "no controller found in " + std::to_string(run.attempts) + " attempt(s) of up to " +
               std::to_string(algo.max_iterations) + " circumvents; the last one: " + last_outcome;
  if (forced && run.attempts <= restarts) {
    run.reason += " (every choice was forced, no random draw: a restart would repeat this "
                  "attempt, so the " + std::to_string(restarts + 1 - run.attempts) +
                  " left were not made)";
  }
  return context.Finish(std::move(run));
}

}  // namespace funnelras::internal
