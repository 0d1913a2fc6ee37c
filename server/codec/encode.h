#pragma once
// What every encoder of the codec writes numbers with (private to the codec).

#include <cmath>
#include <nlohmann/json.hpp>

#include "funnelras/geometry.h"

namespace funnelras::codec::internal {

/// Every double the codec writes passes through here: the format has no NaN or infinity, and
/// a non-finite number reaching the encoder is a bug upstream, not something to paper over.
/// @throws std::logic_error naming `what` for a non-finite value.
[[noreturn]] void ThrowNonFinite(const char* what);
inline double Finite(double value, const char* what) {
  // Inline: every number of a result passes here, and a call apiece showed in its encoding.
  if (!std::isfinite(value)) [[unlikely]] ThrowNonFinite(what);
  return value;
}
nlohmann::json EncodeVector(const Vector& vector, const char* what);

}  // namespace funnelras::codec::internal
