#pragma once
// Cooperative stopping (OMPL's PlannerTerminationCondition): long work polls ShouldStop() and
// returns what it has, marked as stopped.

#include <array>
#include <atomic>
#include <chrono>
#include <optional>
#include <stdexcept>

namespace funnelras {

class StopCondition {
 public:
  using Clock = std::chrono::steady_clock;
  StopCondition() = default;
  /// Stops once `deadline` has passed or `*cancel` or `*also` turns true (each may be absent).
  StopCondition(std::optional<Clock::time_point> deadline, const std::atomic<bool>* cancel,
                const std::atomic<bool>* also = nullptr)
      : deadline_(deadline), flags_{cancel, also, nullptr} {}
  static StopCondition After(std::chrono::milliseconds budget) {
    return StopCondition(Clock::now() + budget, nullptr);
  }

  /// The same condition with its deadline moved to `sooner` if that comes first.
  StopCondition Sooner(Clock::time_point sooner) const {
    StopCondition copy = *this;
    if (!copy.deadline_ || sooner < *copy.deadline_) copy.deadline_ = sooner;
    return copy;
  }
  /// The same condition that also stops once `*flag` turns true (nullptr: unchanged).
  /// @throws std::logic_error when it watches three flags already.
  StopCondition OrWhen(const std::atomic<bool>* flag) const {
    StopCondition copy = *this;
    if (flag == nullptr) return copy;
    for (auto& slot : copy.flags_) {
      if (slot == nullptr) {
        slot = flag;
        return copy;
      }
    }
    throw std::logic_error("StopCondition::OrWhen: it watches three flags already");
  }
  const std::optional<Clock::time_point>& deadline() const { return deadline_; }

  bool ShouldStop() const {
    for (const std::atomic<bool>* flag : flags_) {
      if (flag != nullptr && flag->load(std::memory_order_relaxed)) return true;
    }
    return deadline_.has_value() && Clock::now() >= *deadline_;
  }

 private:
  std::optional<Clock::time_point> deadline_;
  std::array<const std::atomic<bool>*, 3> flags_{};
};

}  // namespace funnelras
