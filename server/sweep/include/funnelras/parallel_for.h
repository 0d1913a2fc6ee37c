#pragma once
// Independent items of work on a pool of threads, with progress and a cancel flag: what the map
// and the robustness study share. Each item writes only its own slot of the caller's output, so
// the result does not depend on the thread count or on which thread took which item.

#include <atomic>
#include <chrono>
#include <cstddef>
#include <functional>

namespace funnelras::sweep {

struct PoolOptions {
  unsigned threads = 1;  // 0 counts as 1
  /// Stops the work when it turns true: items not yet begun are never begun (what is done is
  /// kept; the item in progress runs to its end, or polls the flag itself).
  const std::atomic<bool>* cancel = nullptr;
  /// Called from the calling thread, every `progress_period` and once at the end, with the
  /// items done and the items to do.
  std::function<void(std::size_t done, std::size_t total)> on_progress;
  std::chrono::milliseconds progress_period{100};
};

/// Calls work(k) for every k in [0, count), the items taken in increasing k by `threads`
/// threads, and returns once all have ended (or the cancel flag stopped the rest).
void ParallelFor(std::size_t count, const PoolOptions& options,
                 const std::function<void(std::size_t item)>& work);

}  // namespace funnelras::sweep
