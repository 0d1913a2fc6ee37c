#pragma once
// Progress of long work on standard error: a bar with an ETA redrawn in place on a terminal,
// otherwise a plain line at each tenth (logs and CI keep a line per 10%).

#include <chrono>
#include <cstddef>
#include <iosfwd>
#include <string>

namespace funnelras::cli {

class Progress {
 public:
  /// `label` starts each line ("map"); `terminal` chooses the bar.
  Progress(std::ostream& err, std::string label, bool terminal);

  /// Reports `done` of `total`; on a terminal redraws the bar, otherwise prints a line when a
  /// new tenth is reached. Call from one thread.
  void Update(std::size_t done, std::size_t total);
  /// Ends the bar's line on a terminal.
  void Finish();

 private:
  std::ostream& err_;
  std::string label_;
  bool terminal_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::size_t tenths_shown_ = 0;
  bool drawn_ = false;
};

/// Whether standard error is a terminal.
bool StandardErrorIsTerminal();

}  // namespace funnelras::cli
