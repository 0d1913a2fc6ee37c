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
#include <vector>

#include <nlohmann/json.hpp>

namespace funnelras::http {

class CpuSlots {
 public:
  /// A slot held until destroyed.
  class Lease {
   public:
    explicit Lease(CpuSlots* slots, bool spare = false) : slots_(slots), spare_(spare) {}
    Lease(Lease&& other) noexcept : slots_(other.slots_), spare_(other.spare_) {
      other.slots_ = nullptr;
    }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    Lease& operator=(Lease&&) = delete;
    ~Lease();
    /// Up to `up_to` spare slots of the same pool (TryAcquire): a synthesis runs its starts on
    /// them as well.
    std::vector<Lease> Spare(std::size_t up_to) const;

   private:
    CpuSlots* slots_;
    bool spare_;
  };

  CpuSlots(std::size_t slots, std::chrono::milliseconds max_wait);

  /// A slot, waiting at most max_wait (and not at all once Close() is called); nullopt if
  /// none came free.
  std::optional<Lease> Acquire();
  /// Up to `up_to` spare slots: of those free now (held by no request and lent to none), without
  /// waiting; none once closed or while a request waits. A spare slot never keeps a request
  /// out: Acquire counts only the slots requests hold, so a request that comes while slots are
  /// lent gets one (the cores carry a thread more for a while).
  std::vector<Lease> TryAcquire(std::size_t up_to);
  /// Ends every wait now and refuses later ones (the server is stopping).
  void Close();

  std::chrono::milliseconds max_wait() const { return max_wait_; }
  /// Counters for /api/v1/health.
  nlohmann::json Stats() const;

 private:
  void Release(bool spare);

  const std::size_t slots_;
  const std::chrono::milliseconds max_wait_;
  mutable std::mutex mutex_;
  std::condition_variable freed_;
  // busy_: slots requests hold; spare_: slots lent now (TryAcquire); spared_: lent in all
  std::size_t busy_ = 0, spare_ = 0, waiting_ = 0, served_ = 0, refused_ = 0, spared_ = 0;
  bool closed_ = false;
};

}  // namespace funnelras::http
