#pragma once
// Numbers as the engine's reasons, log lines and field errors write them.

#include <sstream>
#include <string>

namespace funnelras::internal {

/// `value` with at most `digits` significant digits (6 is the stream's default).
inline std::string Short(double value, int digits = 6) {
  std::ostringstream out;
  out.precision(digits);
  out << value;
  return out.str();
}

}  // namespace funnelras::internal
