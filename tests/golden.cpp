#include "golden.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iterator>

namespace funnelras::testing {

namespace fs = std::filesystem;

std::vector<std::uint8_t> ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

Difference Compare(const render::Image& a, const render::Image& b) {
  Difference d;
  const std::size_t pixels = a.rgba.size() / 4;
  double sum = 0.0;
  std::size_t over = 0;
  for (std::size_t p = 0; p < pixels; ++p) {
    int worst = 0;
    for (std::size_t c = 0; c < 3; ++c) {
      const int delta = std::abs(int{a.rgba[4 * p + c]} - int{b.rgba[4 * p + c]});
      sum += delta;
      worst = std::max(worst, delta);
    }
    if (worst > 32) ++over;
  }
  d.mean_abs = sum / (3.0 * static_cast<double>(pixels));
  d.fraction_over_32 = static_cast<double>(over) / static_cast<double>(pixels);
  return d;
}

void ExpectMatchesGolden(const render::Image& image, const std::string& name) {
  const fs::path path = fs::path(FUNNELRAS_TEST_DATA_DIR) / name;
  const char* update = std::getenv("FUNNELRAS_UPDATE_GOLDEN");
  if (update != nullptr && std::string(update) == "1") {
    render::WritePng(image, path.string());
    GTEST_SKIP() << "wrote " << path;
  }
  ASSERT_TRUE(fs::exists(path)) << path << " is missing (FUNNELRAS_UPDATE_GOLDEN=1 makes it)";
  const render::Image golden = render::DecodePng(ReadBytes(path));
  ASSERT_EQ(golden.width, image.width);
  ASSERT_EQ(golden.height, image.height);
  const Difference d = Compare(image, golden);
  // Rasterisers differ in antialiasing and rounding at edges, not in what is drawn.
  EXPECT_LT(d.mean_abs, 2.0) << name;
  EXPECT_LT(d.fraction_over_32, 0.01) << name;
  if (::testing::Test::HasFailure()) {
    const fs::path actual = fs::temp_directory_path() / ("actual-" + name);
    render::WritePng(image, actual.string());
    ADD_FAILURE() << "the snapshot is in " << actual;
  }
}

}  // namespace funnelras::testing
