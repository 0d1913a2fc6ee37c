#pragma once
// Axis ticks: a round step for a range, and a tick's label.

#include <string>

namespace funnelras::render::internal {

/// 1, 2 or 5 times a power of ten, near range / count; 1 for a range that is not positive and
/// finite.
double NiceStep(double range, int count);

/// `value` with as many decimals as `step` needs (at most 6), and never "-0".
std::string TickLabel(double value, double step);

}  // namespace funnelras::render::internal
