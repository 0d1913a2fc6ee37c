#pragma once
// What every encoder of the codec writes numbers with (private to the codec).

#include <nlohmann/json.hpp>

#include "funnelras/geometry.h"

namespace funnelras::codec::internal {

/// Every double the codec writes passes through here: the format has no NaN or infinity, and
/// a non-finite number reaching the encoder is a bug upstream, not something to paper over.
/// @throws std::logic_error naming `what` for a non-finite value.
double Finite(double value, const char* what);
nlohmann::json EncodeVector(const Vector& vector, const char* what);

}  // namespace funnelras::codec::internal
