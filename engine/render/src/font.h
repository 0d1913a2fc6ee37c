#pragma once
// A built-in 5 × 7 bitmap font: digits, capitals, lowercase x and t (the axis names), and a
// little punctuation. Other lowercase letters are drawn as capitals; anything else as '?'.

#include <array>
#include <string_view>

namespace funnelras::render::internal {

inline constexpr int kGlyphColumns = 5;
inline constexpr int kGlyphRows = 7;
inline constexpr int kGlyphAdvance = 6;  // columns from one glyph to the next

/// Row r (0 at the top) of the glyph for `c`; bit 4 is the leftmost column.
using Glyph = std::array<unsigned char, kGlyphRows>;
const Glyph& GlyphFor(char c);

/// Width of `text` in font pixels (no trailing gap).
int TextColumns(std::string_view text);

}  // namespace funnelras::render::internal
