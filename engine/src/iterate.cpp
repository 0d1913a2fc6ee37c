#include "iterate.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "text.h"

namespace funnelras::internal {
namespace {

/// The evaluations one Iterate call has made, by their circumvents. The simulation, the hit
/// test and the verifier depend on nothing else, so the same circumvents give the same
/// evaluation, and a restart often asks for one again: its first iteration always (no
/// circumvents), and the paper's rule redraws the sides it drew before. Shared, not copied
/// (a copy of a path costs a fifth of its simulation); kept up to a number of bytes and a
/// number of circumvents (the early iterations, which attempts share), first come first kept,
/// a stopped one never (SynthesisOptions::reuse_evaluations).
class EvaluationMemo {
 public:
  EvaluationMemo(RunContext& context, int settle_apart)
      : context_(context), settle_apart_(settle_apart) {}

  std::shared_ptr<Evaluation> Evaluate(const std::vector<Circumvent>& circumvents) {
    for (const auto& kept : kept_) {
      if (kept->circumvents == circumvents) return kept;
    }
    auto e = std::make_shared<Evaluation>(context_.Evaluate(circumvents, settle_apart_));
    if (!context_.options().reuse_evaluations || e->sim.status == SimulationStatus::kStopped ||
        e->circumvents.size() > kDepth) {
      return e;
    }
    if (const std::size_t size = Bytes(*e); size <= room_) {
      room_ -= size;
      kept_.push_back(e);
    }
    return e;
  }
  /// Lets go of every evaluation kept, so that the caller's is its own to move.
  void Clear() { kept_.clear(); }

 private:
  static constexpr std::size_t kBytes = std::size_t{8} << 20;  // a start
  static constexpr std::size_t kDepth = 8;

  /// What an evaluation holds, in bytes: each sample's vectors with their own headers and heap
  /// blocks (about 32 bytes a block besides its numbers), the positions, the circumvents.
  static std::size_t Bytes(const Evaluation& e) {
    const Trajectory& tr = e.sim.trajectory;
    const auto column = [](const std::vector<Vector>& v) {
      const std::size_t n = v.empty() ? 0 : static_cast<std::size_t>(v.front().size());
      return v.size() * (sizeof(Vector) + 32 + n * sizeof(double));
    };
    return sizeof(Evaluation) + tr.size() * sizeof(double) + column(tr.x) + column(tr.xdot) +
           column(tr.u) + column(tr.alpha) + column(tr.lower) + column(tr.upper) +
           static_cast<std::size_t>(e.positions.size()) * sizeof(double) +
           e.circumvents.size() * sizeof(Circumvent);
  }

  RunContext& context_;
  const int settle_apart_;
  std::vector<std::shared_ptr<Evaluation>> kept_;
  std::size_t room_ = kBytes;
};

}  // namespace

RunResult Iterate(RunContext& context, CircumventRule& rule, int restarts) {
  RunResult run = context.NewRun();
  EvaluationMemo memo(context, rule.settle_apart());
  // The newest evaluation, made the run's controller and path once the run ends (until then
  // the memo may share it).
  std::shared_ptr<Evaluation> last;
  const auto adopt = [&] {
    memo.Clear();
    context.Adopt(std::move(*last), &run);
  };
  const AlgorithmParams& algo = context.algorithm();
  std::string last_outcome;
  // Set when an attempt of a stateless rule made no random draw: a restart would repeat it.
  bool forced = false;
  for (int attempt = 0; attempt <= restarts && !forced; ++attempt) {
    run.attempts = attempt + 1;
    const std::uint64_t draws = context.rng().draws();
    std::vector<Circumvent> circumvents;
    for (int iteration = 0;; ++iteration) {
      last = memo.Evaluate(circumvents);
      const Evaluation& e = *last;
      IterationRecord record = context.Record(e, attempt, iteration);
      const std::optional<Hit> hit = e.hit;
      std::optional<Candidate> choice;
      // The next controller starts from this one (the projection rule may drop a circumvent
      // that was shown not to work; the run keeps the one that made this trajectory).
      std::vector<Circumvent> next = e.circumvents;
      if (hit && iteration < algo.max_iterations) choice = rule.Choose(context, e, &next);
      if (e.sim.status == SimulationStatus::kStopped) {
        // Copied first: the order in which arguments are evaluated is unspecified, and clang
        // moves `run` (and its log) into the parameter before reading the outcome.
        const std::string why = record.outcome;
        run.log.push_back(std::move(record));
        adopt();
        return context.Stopped(std::move(run), why);
      }
      if (e.success()) {
        run.log.push_back(std::move(record));
        adopt();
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
      record.outcome = std::string(!rule.merges() || circumvents.size() > e.circumvents.size()
                                       ? "added a circumvent on the "
                                       : "widened the circumvent on the ") +
                       ToString(choice->side) + " bound of " +
                       internal::ComponentName(choice->dim);
      run.log.push_back(std::move(record));
    }
    forced = rule.stateless() && context.rng().draws() == draws;
  }
  // The last path, published with the failure, whole.
  adopt();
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
