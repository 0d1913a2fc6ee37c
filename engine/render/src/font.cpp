#include "font.h"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <unordered_map>

#include "funnelras/render.h"

namespace funnelras::render::internal {
namespace {

// A subscript is drawn at this fraction of the em, its baseline this fraction of the em lower
// (DejaVu Sans' own OS/2 subscript metrics are 0.65 and 0.14; a little larger reads better at
// the small sizes of tick labels).
constexpr double kSubscriptScale = 0.72;
constexpr double kSubscriptDrop = 0.18;

// Glyphs kept per font before the cache is emptied: a few sizes of a few hundred characters.
constexpr std::size_t kCachedGlyphs = 4096;

constexpr char32_t kReplacement = 0xFFFD;

// UTF-8 to code points; a malformed sequence is one U+FFFD.
std::u32string Decode(std::string_view text) {
  std::u32string out;
  std::size_t k = 0;
  while (k < text.size()) {
    const auto lead = static_cast<unsigned char>(text[k]);
    int length = lead < 0x80 ? 1 : (lead >> 5) == 0x6 ? 2 : (lead >> 4) == 0xE ? 3
                                 : (lead >> 3) == 0x1E ? 4 : 0;
    if (length == 0 || k + static_cast<std::size_t>(length) > text.size()) {
      out.push_back(kReplacement);
      ++k;
      continue;
    }
    char32_t c = length == 1 ? lead : lead & (0x7F >> length);
    bool ok = true;
    for (int j = 1; j < length; ++j) {
      const auto next = static_cast<unsigned char>(text[k + static_cast<std::size_t>(j)]);
      if ((next >> 6) != 0x2) ok = false;
      c = (c << 6) | (next & 0x3F);
    }
    if (!ok) {
      out.push_back(kReplacement);
      ++k;
      continue;
    }
    out.push_back(c);
    k += static_cast<std::size_t>(length);
  }
  return out;
}

std::size_t CodePointLength(std::string_view text) {
  const auto lead = static_cast<unsigned char>(text[0]);
  const std::size_t length = lead < 0x80 ? 1 : (lead >> 5) == 0x6 ? 2 : (lead >> 4) == 0xE ? 3
                                              : (lead >> 3) == 0x1E ? 4 : 1;
  return std::min(length, text.size());
}

struct Glyph {
  int left = 0;  // from the pen to the bitmap's left edge, px
  int top = 0;   // from the baseline up to the bitmap's top row, px
  int width = 0;
  int rows = 0;
  long advance = 0;  // 26.6 pixels
  std::vector<std::uint8_t> coverage;
};

int SubscriptEm(int em) { return std::max(1, static_cast<int>(std::lround(kSubscriptScale * em))); }
int SubscriptDrop(int em) { return static_cast<int>(std::lround(kSubscriptDrop * em)); }

}  // namespace

RichText Plain(std::string text) { return {TextSpan{std::move(text), false}}; }

RichText Math(std::string_view text) {
  RichText out;
  auto add = [&](std::string_view piece, bool subscript) {
    if (piece.empty()) return;
    if (!out.empty() && out.back().subscript == subscript) {
      out.back().text += piece;
    } else {
      out.push_back({std::string(piece), subscript});
    }
  };
  std::size_t k = 0;
  while (k < text.size()) {
    if (text[k] == '_' && k + 1 < text.size()) {
      if (text[k + 1] == '{') {
        const std::size_t close = text.find('}', k + 2);
        if (close != std::string_view::npos) {
          add(text.substr(k + 2, close - k - 2), true);
          k = close + 1;
          continue;
        }
      } else {
        const std::size_t length = CodePointLength(text.substr(k + 1));
        add(text.substr(k + 1, length), true);
        k += 1 + length;
        continue;
      }
    }
    const std::size_t length = CodePointLength(text.substr(k));
    add(text.substr(k, length), false);
    k += length;
  }
  return out;
}

struct Font::Impl {
  FT_Library library = nullptr;
  FT_Face face = nullptr;
  std::mutex mutex;
  int em = 0;  // the size the face is set to
  std::unordered_map<std::uint64_t, Glyph> cache;

  // The glyph of `c` at `em` pixels (the font's "missing glyph" box when it has none).
  // Called with the lock held.
  const Glyph& GlyphFor(char32_t c, int size) {
    const std::uint64_t key = (static_cast<std::uint64_t>(size) << 32U) | c;
    auto found = cache.find(key);
    if (found != cache.end()) return found->second;
    if (cache.size() >= kCachedGlyphs) cache.clear();
    Glyph glyph;
    if (em != size && FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(size)) == 0) em = size;
    // Light hinting: snapped to the pixel grid vertically only, so stems stay crisp and the
    // shapes keep their widths.
    const FT_UInt index = FT_Get_Char_Index(face, c);
    if (em == size && FT_Load_Glyph(face, index, FT_LOAD_RENDER | FT_LOAD_TARGET_LIGHT) == 0) {
      const FT_GlyphSlot slot = face->glyph;
      const FT_Bitmap& bitmap = slot->bitmap;
      glyph.left = slot->bitmap_left;
      glyph.top = slot->bitmap_top;
      glyph.width = static_cast<int>(bitmap.width);
      glyph.rows = static_cast<int>(bitmap.rows);
      glyph.advance = slot->advance.x;
      if (bitmap.pixel_mode == FT_PIXEL_MODE_GRAY) {
        glyph.coverage.resize(static_cast<std::size_t>(glyph.width) *
                              static_cast<std::size_t>(glyph.rows));
        for (int r = 0; r < glyph.rows; ++r) {
          const unsigned char* row = bitmap.buffer + static_cast<std::ptrdiff_t>(r) * bitmap.pitch;
          std::copy(row, row + glyph.width,
                    glyph.coverage.begin() + static_cast<std::ptrdiff_t>(r) * glyph.width);
        }
      } else {
        glyph.width = glyph.rows = 0;
      }
    }
    return cache.emplace(key, std::move(glyph)).first->second;
  }

  // Calls `place(glyph, pen_x, drop)` for each character, pen_x in 26.6 pixels from the
  // start, drop the baseline's offset downwards in pixels. Returns the advance in 26.6.
  template <typename Place>
  long Walk(const RichText& text, int size, const Place& place) {
    long pen = 0;
    for (const TextSpan& span : text) {
      const int span_em = span.subscript ? SubscriptEm(size) : size;
      const int drop = span.subscript ? SubscriptDrop(size) : 0;
      for (const char32_t c : Decode(span.text)) {
        const Glyph& glyph = GlyphFor(c, span_em);
        place(glyph, pen, drop);
        pen += glyph.advance;
      }
    }
    return pen;
  }
};

Font::Font(const std::string& path) : impl_(std::make_unique<Impl>()), path_(path) {
  auto fail = [&](const std::string& why) {
    throw RenderError("the snapshot font " + path + " " + why +
                      ": install the Debian package fonts-dejavu-core (the default font, "
                      "DejaVu Sans, is its file), or set FUNNELRAS_FONT to a TrueType font file");
  };
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) fail("is not there");
  if (FT_Init_FreeType(&impl_->library) != 0) fail("cannot be read: FreeType does not start");
  if (FT_New_Face(impl_->library, path.c_str(), 0, &impl_->face) != 0) {
    FT_Done_FreeType(impl_->library);
    fail("cannot be read as a font by FreeType");
  }
  if (FT_Select_Charmap(impl_->face, FT_ENCODING_UNICODE) != 0 || !FT_IS_SCALABLE(impl_->face)) {
    FT_Done_Face(impl_->face);
    FT_Done_FreeType(impl_->library);
    fail("is not a scalable font with a Unicode character map");
  }
}

Font::~Font() {
  FT_Done_Face(impl_->face);
  FT_Done_FreeType(impl_->library);
}

double Font::Width(const RichText& text, int em) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return static_cast<double>(impl_->Walk(text, em, [](const Glyph&, long, int) {})) / 64.0;
}

double Font::CapHeight(int em) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->GlyphFor(U'H', em).top;
}

TextBitmap Font::Draw(const RichText& text, double x, double baseline, int em, Color color) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  const long origin_x = std::lround(x), origin_y = std::lround(baseline);
  // First the extent of the ink, then the ink.
  long x0 = LONG_MAX, y0 = LONG_MAX, x1 = LONG_MIN, y1 = LONG_MIN;
  auto left_of = [&](const Glyph& g, long pen) { return origin_x + ((pen + 32) >> 6) + g.left; };
  auto top_of = [&](const Glyph& g, int drop) { return origin_y + drop - g.top; };
  impl_->Walk(text, em, [&](const Glyph& g, long pen, int drop) {
    if (g.width == 0 || g.rows == 0) return;
    x0 = std::min(x0, left_of(g, pen));
    y0 = std::min(y0, top_of(g, drop));
    x1 = std::max(x1, left_of(g, pen) + g.width);
    y1 = std::max(y1, top_of(g, drop) + g.rows);
  });
  TextBitmap out;
  out.color = color;
  if (x0 >= x1 || y0 >= y1) return out;
  out.x = static_cast<int>(x0);
  out.y = static_cast<int>(y0);
  out.width = static_cast<int>(x1 - x0);
  out.height = static_cast<int>(y1 - y0);
  out.coverage.assign(static_cast<std::size_t>(out.width) * static_cast<std::size_t>(out.height), 0);
  impl_->Walk(text, em, [&](const Glyph& g, long pen, int drop) {
    const long gx = left_of(g, pen) - x0, gy = top_of(g, drop) - y0;
    for (int r = 0; r < g.rows; ++r) {
      for (int c = 0; c < g.width; ++c) {
        std::uint8_t& to = out.coverage[static_cast<std::size_t>((gy + r) * out.width + gx + c)];
        to = std::max(to, g.coverage[static_cast<std::size_t>(r * g.width + c)]);
      }
    }
  });
  return out;
}

std::string SnapshotFontPath() {
  const char* path = std::getenv("FUNNELRAS_FONT");
  if (path != nullptr && *path != '\0') return path;
  return FUNNELRAS_DEFAULT_FONT;
}

const Font& SnapshotFont() {
  // Never destroyed: a server thread may still draw while exit() runs the destructors.
  static std::mutex& mutex = *new std::mutex;
  static auto& fonts = *new std::map<std::string, std::unique_ptr<Font>>;
  const std::string path = SnapshotFontPath();
  std::lock_guard<std::mutex> lock(mutex);
  auto found = fonts.find(path);
  if (found == fonts.end()) found = fonts.emplace(path, std::make_unique<Font>(path)).first;
  return *found->second;
}

void Composite(const TextBitmap& bitmap, int width, int height, std::uint8_t* rgba) {
  const float ink[3] = {bitmap.color.r * 255.0F, bitmap.color.g * 255.0F, bitmap.color.b * 255.0F};
  for (int r = 0; r < bitmap.height; ++r) {
    const int y = bitmap.y + r;
    if (y < 0 || y >= height) continue;
    for (int c = 0; c < bitmap.width; ++c) {
      const int x = bitmap.x + c;
      if (x < 0 || x >= width) continue;
      const std::uint8_t cover = bitmap.coverage[static_cast<std::size_t>(r * bitmap.width + c)];
      if (cover == 0) continue;
      const float a = bitmap.color.a * static_cast<float>(cover) / 255.0F;
      std::uint8_t* p = rgba + (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                                static_cast<std::size_t>(x)) * 4;
      for (int k = 0; k < 3; ++k) {
        const float blended = static_cast<float>(p[k]) + (ink[k] - static_cast<float>(p[k])) * a;
        p[k] = static_cast<std::uint8_t>(std::lround(std::clamp(blended, 0.0F, 255.0F)));
      }
    }
  }
}

}  // namespace funnelras::render::internal

namespace funnelras::render {

std::string FontPath() { return internal::SnapshotFontPath(); }

void CheckFont() { internal::SnapshotFont(); }

}  // namespace funnelras::render
