#pragma once
// The scenario's "params", read and written by the engine's table (param_table.h); private to
// the codec.

#include <nlohmann/json.hpp>

#include "decoder.h"
#include "funnelras/scenario.h"

namespace funnelras::codec::internal {

/// Decodes "params" into `params`: every field optional (left at its default), unknown groups
/// and fields errors, each value of its field's type; counts are checked against the table's
/// lower bound and their C++ type, the other ranges are Validate()'s.
void DecodeParams(Decoder& d, const nlohmann::json& value, Params* params);

/// Every field of `params` but those the table writes only when not at their default.
nlohmann::json EncodeParams(const Params& params);

}  // namespace funnelras::codec::internal
