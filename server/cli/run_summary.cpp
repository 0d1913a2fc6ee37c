#include "run_summary.h"

#include <cmath>
#include <cstdio>

namespace funnelras::cli {

std::string Short(double value) {
  // Enough to read a summary, short enough for one line. Large values (input peaks of
  // thousands) read better whole than as 7.5e+03.
  char buffer[32];
  if (std::fabs(value) >= 1000.0 && std::fabs(value) < 1e9) {
    std::snprintf(buffer, sizeof buffer, "%.0f", value);
  } else {
    std::snprintf(buffer, sizeof buffer, "%.3g", value);
  }
  return buffer;
}

std::string RunSummary(std::size_t index, const RunResult& run) {
  std::string line = "run " + std::to_string(index) + ": ";
  switch (run.status) {
    case RunStatus::kSuccess: {
      if (run.legs.empty()) {
        line += "success in " + std::to_string(run.iterations) +
                (run.iterations == 1 ? " iteration" : " iterations");
      } else {
        std::size_t circumvents = 0;
        for (const Leg& leg : run.legs) circumvents += leg.circumvents.size();
        line += "success in " + std::to_string(run.legs.size()) + " legs with " +
                std::to_string(circumvents) + (circumvents == 1 ? " circumvent" : " circumvents");
      }
      if (run.metrics.reach_time) line += ", reach " + Short(*run.metrics.reach_time) + " s";
      if (run.metrics.min_clearance) line += ", clearance " + Short(*run.metrics.min_clearance);
      line += ", max |u| " + Short(run.metrics.max_abs_input);
      break;
    }
    case RunStatus::kFailed:
    case RunStatus::kStopped:
      line += "failed: " + run.reason;
      break;
    case RunStatus::kRejected:
      line += "rejected: " + (run.pointer.empty() ? "" : run.pointer + ": ") + run.reason;
      break;
    case RunStatus::kNotAttempted:
      line += run.reason;  // "not attempted: …"
      break;
    case RunStatus::kNoPath:
      line += run.reason;  // "no path in the free space: …"
      break;
  }
  if (run.status == RunStatus::kStopped) line += " (stopped early)";
  return line;
}

}  // namespace funnelras::cli
