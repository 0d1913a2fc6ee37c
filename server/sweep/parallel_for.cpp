#include "funnelras/parallel_for.h"

#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

namespace funnelras::sweep {

void ParallelFor(std::size_t count, const PoolOptions& options,
                 const std::function<void(std::size_t item)>& work) {
  const auto cancelled = [&options] {
    return options.cancel != nullptr && options.cancel->load();
  };
  std::atomic<std::size_t> next{0};
  std::mutex mutex;  // guards `done`; `changed` wakes the reporter when a worker ends an item
  std::condition_variable changed;
  std::size_t done = 0;
  unsigned working = options.threads == 0 ? 1 : options.threads;
  const auto worker = [&] {
    for (std::size_t k = next++; k < count && !cancelled(); k = next++) {
      work(k);
      const std::lock_guard lock(mutex);
      ++done;
      changed.notify_one();
    }
    const std::lock_guard lock(mutex);
    --working;
    changed.notify_one();
  };
  {
    std::vector<std::jthread> pool;
    for (unsigned t = working; t > 0; --t) pool.emplace_back(worker);
    std::unique_lock lock(mutex);
    while (working > 0) {
      if (options.on_progress) {
        const std::size_t now = done;
        lock.unlock();
        options.on_progress(now, count);
        lock.lock();
      }
      changed.wait_for(lock, options.progress_period);
    }
  }  // the pool joins here
  if (options.on_progress) options.on_progress(done, count);
}

}  // namespace funnelras::sweep
