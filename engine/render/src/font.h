#pragma once
// Text for the snapshots: a TrueType font through FreeType, rasterised to anti-aliased coverage
// that is blended onto the image after the GL draw. The font is DejaVu Sans (Debian's
// fonts-dejavu-core) at the path the build sets, or $FUNNELRAS_FONT. Text is UTF-8; a span can
// be a subscript (smaller, below the baseline), for the maths' x₁, γ_L, ρ_∞.

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "color.h"

namespace funnelras::render::internal {

struct TextSpan {
  std::string text;  // UTF-8
  bool subscript = false;
};
using RichText = std::vector<TextSpan>;

/// `text` as one plain span: names the user wrote (a scenario's name) are drawn as they are.
RichText Plain(std::string text);
/// The maths' own labels: "_c" makes the one character c a subscript, "_{…}" the braces'
/// contents ("γ_L", "x_{12}", "ρ_∞"); everything else is plain.
RichText Math(std::string_view text);

/// Coverage (0 … 255) of a piece of text, its top-left pixel at (x, y) of the image.
struct TextBitmap {
  int x = 0;
  int y = 0;
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> coverage;  // width · height, rows top first
  Color color{0, 0, 0, 1};
};

/// One face at integer pixel sizes. Thread-safe: every call holds the face's lock (FreeType's
/// faces are not).
class Font {
 public:
  /// @throws RenderError naming `path` and the Debian package to install when the font cannot
  /// be opened.
  explicit Font(const std::string& path);
  ~Font();
  Font(const Font&) = delete;
  Font& operator=(const Font&) = delete;

  const std::string& path() const { return path_; }
  /// The advance width of `text` at `em` pixels per em.
  double Width(const RichText& text, int em) const;
  /// The height of a capital (and of a digit) at `em` pixels per em.
  double CapHeight(int em) const;
  /// `text` with its pen starting at (x, baseline) pixels; the origin is rounded to a pixel.
  TextBitmap Draw(const RichText& text, double x, double baseline, int em, Color color) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
};

/// The path snapshots take their font from: $FUNNELRAS_FONT when set and not empty, else the
/// build's default (FUNNELRAS_DEFAULT_FONT).
std::string SnapshotFontPath();
/// The font at SnapshotFontPath(), opened once per path and kept for the process.
/// @throws RenderError as Font's constructor.
const Font& SnapshotFont();

/// Blends `bitmap` onto 8-bit RGBA pixels (rows top first), clipped to the image.
void Composite(const TextBitmap& bitmap, int width, int height, std::uint8_t* rgba);

}  // namespace funnelras::render::internal
