#include "interrupt.h"

#include <csignal>

namespace funnelras::cli {
namespace {

std::atomic<bool> g_interrupted{false};
static_assert(std::atomic<bool>::is_always_lock_free);

extern "C" void OnInterrupt(int /*signal*/) { g_interrupted.store(true); }

}  // namespace

InterruptGuard::InterruptGuard() : previous_(std::signal(SIGINT, OnInterrupt)) {
  g_interrupted.store(false);
}

InterruptGuard::~InterruptGuard() { std::signal(SIGINT, previous_); }

const std::atomic<bool>& InterruptGuard::interrupted() { return g_interrupted; }

}  // namespace funnelras::cli
