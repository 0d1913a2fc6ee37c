#include "cpu_slots.h"

#include <algorithm>

namespace funnelras::http {

CpuSlots::CpuSlots(std::size_t slots, std::chrono::milliseconds max_wait)
    : slots_(std::max<std::size_t>(1, slots)), max_wait_(max_wait) {}

CpuSlots::Lease::~Lease() {
  if (slots_ != nullptr) slots_->Release();
}

std::optional<CpuSlots::Lease> CpuSlots::Acquire() {
  std::unique_lock<std::mutex> lock(mutex_);
  ++waiting_;
  const bool got = freed_.wait_for(lock, max_wait_, [this] { return closed_ || busy_ < slots_; });
  --waiting_;
  if (!got || closed_) {
    ++refused_;
    return std::nullopt;
  }
  ++busy_;
  ++served_;
  return Lease(this);
}

void CpuSlots::Release() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    --busy_;
  }
  freed_.notify_one();
}

void CpuSlots::Close() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
  }
  freed_.notify_all();
}

nlohmann::json CpuSlots::Stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return {{"slots", slots_},   {"busy", busy_},       {"waiting", waiting_},
          {"served", served_}, {"refused", refused_}, {"max_wait_ms", max_wait_.count()}};
}

}  // namespace funnelras::http
