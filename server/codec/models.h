#pragma once
// The model catalogue as the codec reads it (private to the codec).

#include <cstdint>
#include <string>

#include "funnelras/model.h"

namespace funnelras::codec::internal {

// MakeSingleIntegrator accepts 1 <= n <= 64 (model.h); checked by the decoder so the error
// names the field, and listed in the catalogue.
inline constexpr std::uint64_t kMaxDimension = 64;

/// The catalogue's entry for `kind`, or nullptr.
const ModelKindInfo* FindKind(const std::string& kind);

}  // namespace funnelras::codec::internal
