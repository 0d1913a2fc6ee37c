#pragma once
// Cooperative stopping (OMPL's PlannerTerminationCondition): long work polls ShouldStop() and
// returns what it has, marked as stopped.

#include <atomic>
#include <chrono>
#include <optional>

namespace funnelras {

class StopCondition {
 public:
  using Clock = std::chrono::steady_clock;
  StopCondition() = default;
  /// Stops once `deadline` has passed or `*cancel` or `*also` turns true (each may be absent).
  StopCondition(std::optional<Clock::time_point> deadline, const std::atomic<bool>* cancel,
                const std::atomic<bool>* also = nullptr)
      : deadline_(deadline), cancel_(cancel), also_(also) {}
  static StopCondition After(std::chrono::milliseconds budget) {
    return StopCondition(Clock::now() + budget, nullptr);
  }

  /// The same condition with its deadline moved to `sooner` if that comes first.
  StopCondition Sooner(Clock::time_point sooner) const {
    StopCondition copy = *this;
    if (!copy.deadline_ || sooner < *copy.deadline_) copy.deadline_ = sooner;
    return copy;
  }
  const std::optional<Clock::time_point>& deadline() const { return deadline_; }

  bool ShouldStop() const {
    if (cancel_ != nullptr && cancel_->load(std::memory_order_relaxed)) return true;
    if (also_ != nullptr && also_->load(std::memory_order_relaxed)) return true;
    return deadline_.has_value() && Clock::now() >= *deadline_;
  }

 private:
  std::optional<Clock::time_point> deadline_;
  const std::atomic<bool>* cancel_ = nullptr;
  const std::atomic<bool>* also_ = nullptr;
};

}  // namespace funnelras
