#pragma once
// What the render tests compare snapshots with: two images' difference, and a golden image
// under tests/data/ matched within the rasterisers' tolerance.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "funnelras/render.h"

namespace funnelras::testing {

std::vector<std::uint8_t> ReadBytes(const std::filesystem::path& path);

struct Difference {
  double mean_abs = 0.0;        // per channel, 0 … 255
  double fraction_over_32 = 0;  // pixels with some channel off by more than 32
};

/// @pre a and b are the same size.
Difference Compare(const render::Image& a, const render::Image& b);

/// Compares `image` with tests/data/<name>; FUNNELRAS_UPDATE_GOLDEN=1 writes it instead (and
/// skips the test). On a mismatch the snapshot is written to the temporary directory.
void ExpectMatchesGolden(const render::Image& image, const std::string& name);

}  // namespace funnelras::testing
