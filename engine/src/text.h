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

/// A state component as the tables and plots name it: component 0 is "x1".
template <typename Index>
std::string ComponentName(Index component) {
  std::string name = "x";  // (appended: GCC 12 misreads "x" + std::string as an overlap)
  name += std::to_string(static_cast<long long>(component) + 1);
  return name;
}

}  // namespace funnelras::internal
