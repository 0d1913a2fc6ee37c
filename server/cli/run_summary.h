#pragma once
// What the terminal shows of a synthesis: one line per run.

#include <cstddef>
#include <string>

#include "funnelras/synthesize.h"

namespace funnelras::cli {

/// Three significant digits, large values whole (812, 7512, 0.021).
std::string Short(double value);

/// One line per run for the terminal, e.g.
/// "run 0: success in 2 iterations, reach 6.4 s, clearance 0.021, max |u| 812".
std::string RunSummary(std::size_t index, const RunResult& run);

}  // namespace funnelras::cli
