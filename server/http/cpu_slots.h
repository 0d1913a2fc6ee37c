#pragma once
// The CPU side of the server: synthesis and rendering run in at most `slots` requests at
// once (the cores), whatever the number of connections. A request that finds every slot
// taken waits a bounded time for one, then is refused with 503 and Retry-After, so cheap
// requests (health, the page, examples) never queue behind the expensive ones.

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <optional>

#include <nlohmann/json.hpp>

namespace funnelras::http {

class CpuSlots {
 public:
  /// A slot held until destroyed.
  class Lease {
   public:
    explicit Lease(CpuSlots* slots) : slots_(slots) {}
    Lease(Lease&& other) noexcept : slots_(other.slots_) { other.slots_ = nullptr; }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    Lease& operator=(Lease&&) = delete;
    ~Lease();

   private:
    CpuSlots* slots_;
  };

  CpuSlots(std::size_t slots, std::chrono::milliseconds max_wait);

  /// A slot, waiting at most max_wait (and not at all once Close() is called); nullopt if
  /// none came free.
  std::optional<Lease> Acquire();
  /// Ends every wait now and refuses later ones (the server is stopping).
  void Close();

  std::chrono::milliseconds max_wait() const { return max_wait_; }
  /// Counters for /api/v1/health.
  nlohmann::json Stats() const;

 private:
  void Release();

  const std::size_t slots_;
  const std::chrono::milliseconds max_wait_;
  mutable std::mutex mutex_;
  std::condition_variable freed_;
  std::size_t busy_ = 0, waiting_ = 0, served_ = 0, refused_ = 0;
  bool closed_ = false;
};

}  // namespace funnelras::http
