#include "progress.h"

#include <unistd.h>

#include <cstdio>
#include <ostream>
#include <utility>

namespace funnelras::cli {
namespace {

std::string Seconds(double s) {
  char text[32];
  std::snprintf(text, sizeof text, s < 10 ? "%.1f s" : "%.0f s", s);
  return text;
}

}  // namespace

Progress::Progress(std::ostream& err, std::string label, bool terminal)
    : err_(err), label_(std::move(label)), terminal_(terminal) {}

void Progress::Update(std::size_t done, std::size_t total) {
  if (total == 0) return;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double fraction = static_cast<double>(done) / static_cast<double>(total);
  const std::string counts = std::to_string(done) + "/" + std::to_string(total);
  if (terminal_) {
    constexpr int kWidth = 30;
    const int filled = static_cast<int>(fraction * kWidth);
    const std::string bar = std::string(static_cast<std::size_t>(filled), '#') +
                            std::string(static_cast<std::size_t>(kWidth - filled), '.');
    const std::string eta =
        done == 0 ? "ETA ?" : "ETA " + Seconds(elapsed * (1.0 - fraction) / fraction);
    err_ << "\r" << label_ << " [" << bar << "] " << static_cast<int>(fraction * 100.0) << "% "
         << counts << ", " << eta << "   " << std::flush;
    drawn_ = true;
    return;
  }
  const std::size_t tenths = done * 10 / total;
  if (tenths <= tenths_shown_) return;
  tenths_shown_ = tenths;
  err_ << label_ << ": " << tenths * 10 << "% (" << counts << ", " << Seconds(elapsed)
       << ")\n" << std::flush;
}

void Progress::Finish() {
  if (terminal_ && drawn_) err_ << "\n" << std::flush;
}

bool StandardErrorIsTerminal() { return isatty(STDERR_FILENO) == 1; }

}  // namespace funnelras::cli
