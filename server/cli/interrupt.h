#pragma once
// Ctrl-C for long subcommands (map, robustness): while an InterruptGuard lives, SIGINT sets a
// flag the work polls, so it stops cleanly and keeps what is done.

#include <atomic>

namespace funnelras::cli {

/// Installs the handler for SIGINT while it lives (clearing the flag), then puts back what was
/// there. One at a time.
class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

  /// Set by SIGINT (a lock-free atomic, safe in a handler).
  static const std::atomic<bool>& interrupted();

 private:
  void (*previous_)(int);
};

}  // namespace funnelras::cli
