#include "cpu_slots.h"

#include <algorithm>

namespace funnelras::http {

CpuSlots::CpuSlots(std::size_t slots, std::chrono::milliseconds max_wait)
    : slots_(std::max<std::size_t>(1, slots)), max_wait_(max_wait) {}

CpuSlots::Lease::~Lease() {
  if (slots_ != nullptr) slots_->Release(spare_);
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

std::vector<CpuSlots::Lease> CpuSlots::Lease::Spare(std::size_t up_to) const {
  if (slots_ == nullptr) return {};
  return slots_->TryAcquire(up_to);
}

std::vector<CpuSlots::Lease> CpuSlots::TryAcquire(std::size_t up_to) {
  std::vector<Lease> got;
  std::lock_guard<std::mutex> lock(mutex_);
  if (closed_ || waiting_ > 0) return got;
  while (got.size() < up_to && busy_ + spare_ < slots_) {
    ++spare_;
    ++spared_;
    got.emplace_back(this, true);
  }
  return got;
}

void CpuSlots::Release(bool spare) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    --(spare ? spare_ : busy_);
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
          {"spare", spare_},   {"served", served_},   {"refused", refused_},
          {"spared", spared_},
          {"max_wait_ms", max_wait_.count()}};
}

}  // namespace funnelras::http
