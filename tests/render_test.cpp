// The off-screen renderer: golden snapshots of the paper's figure compared within a
// tolerance, colours at known places, a failed run drawn as failed, the options' bounds and
// the PNG codec, on every GL backend that starts here. No display is used: the tests must pass
// with DISPLAY unset.

#include <ft2build.h>
#include FT_FREETYPE_H
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "funnelras/render.h"
#include "funnelras/synthesize.h"
#include "gl_context.h"
#include "golden.h"
#include "pen.h"
#include "test_util.h"

namespace funnelras {
namespace {

namespace fs = std::filesystem;
using render::GlBackend;
using render::Image;
using render::Renderer;
using render::SnapshotOptions;
using render::ViewPreset;

// The obstacle colour of the scene (color.h's kObstacle), which a cap seen from straight
// above shows unshaded.
constexpr int kObstacleRgb[3] = {128, 135, 153};

// One renderer per backend for the whole run: a context is slow to make. Never destroyed:
// Mesa's own atexit handlers run before a static's destructor would (see render.h).
Renderer* RendererFor(GlBackend backend, std::string* why) {
  struct Entry {
    std::unique_ptr<Renderer> renderer;
    std::string why;
  };
  static auto& cache = *new std::map<GlBackend, Entry>();
  auto found = cache.find(backend);
  if (found == cache.end()) {
    Entry entry;
    try {
      entry.renderer = std::make_unique<Renderer>(backend);
    } catch (const render::RenderError& e) {
      entry.why = e.what();
    }
    found = cache.emplace(backend, std::move(entry)).first;
  }
  *why = found->second.why;
  return found->second.renderer.get();
}

const Scenario& PaperFig() {
  static const Scenario scenario = testing::PaperFig();
  return scenario;
}

const Problem& PaperFigProblem() {
  static const Problem problem = Problem::Make(PaperFig());
  return problem;
}

const SynthesisResult& PaperFigResult() {
  static const SynthesisResult result = Synthesize(PaperFigProblem());
  return result;
}

using testing::Compare;
using testing::Difference;

int ChannelDistance(const std::array<std::uint8_t, 4>& pixel, const int rgb[3]) {
  int worst = 0;
  for (std::size_t c = 0; c < 3; ++c) worst = std::max(worst, std::abs(int{pixel[c]} - rgb[c]));
  return worst;
}

// Sets FUNNELRAS_FONT for a scope (CTest runs each test in its own process).
class FontVariable {
 public:
  explicit FontVariable(const std::string& path) { setenv("FUNNELRAS_FONT", path.c_str(), 1); }
  ~FontVariable() { unsetenv("FUNNELRAS_FONT"); }
  FontVariable(const FontVariable&) = delete;
  FontVariable& operator=(const FontVariable&) = delete;
};

// Which pixels are ink: a row-major mask.
struct Ink {
  int width = 0;
  int height = 0;
  std::vector<char> on;
  bool at(int x, int y) const { return on[static_cast<std::size_t>(y * width + x)] != 0; }
};

// `text` as FreeType draws it with this test's own library and face (the same font file, at
// `em` pixels): the glyphs side by side at their advances, coverage of half or more as ink.
Ink FreeTypeInk(const std::u32string& text, int em) {
  FT_Library library = nullptr;
  FT_Face face = nullptr;
  EXPECT_EQ(FT_Init_FreeType(&library), 0);
  EXPECT_EQ(FT_New_Face(library, render::FontPath().c_str(), 0, &face), 0) << render::FontPath();
  if (face == nullptr) return {};
  FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(em));
  struct Placed {
    int x, y, width, rows;
    std::vector<unsigned char> coverage;
  };
  std::vector<Placed> glyphs;
  long pen = 0;
  for (const char32_t c : text) {
    EXPECT_EQ(FT_Load_Char(face, c, FT_LOAD_RENDER | FT_LOAD_TARGET_LIGHT), 0);
    const FT_Bitmap& b = face->glyph->bitmap;
    Placed g{static_cast<int>((pen + 32) >> 6) + face->glyph->bitmap_left, -face->glyph->bitmap_top,
             static_cast<int>(b.width), static_cast<int>(b.rows), {}};
    for (int r = 0; r < g.rows; ++r) {
      g.coverage.insert(g.coverage.end(), b.buffer + r * b.pitch, b.buffer + r * b.pitch + g.width);
    }
    glyphs.push_back(std::move(g));
    pen += face->glyph->advance.x;
  }
  FT_Done_Face(face);
  FT_Done_FreeType(library);
  int x0 = 1 << 20, y0 = 1 << 20, x1 = -(1 << 20), y1 = -(1 << 20);
  for (const Placed& g : glyphs) {
    if (g.width == 0) continue;
    x0 = std::min(x0, g.x);
    y0 = std::min(y0, g.y);
    x1 = std::max(x1, g.x + g.width);
    y1 = std::max(y1, g.y + g.rows);
  }
  Ink ink{x1 - x0, y1 - y0, {}};
  ink.on.assign(static_cast<std::size_t>(ink.width * ink.height), 0);
  for (const Placed& g : glyphs) {
    for (int r = 0; r < g.rows; ++r) {
      for (int c = 0; c < g.width; ++c) {
        if (g.coverage[static_cast<std::size_t>(r * g.width + c)] >= 128) {
          ink.on[static_cast<std::size_t>((g.y - y0 + r) * ink.width + g.x - x0 + c)] = 1;
        }
      }
    }
  }
  return ink;
}

// The best intersection over union of `word` placed anywhere in the rectangle [x0, x1) ×
// [y0, y1) of `image`, dark pixels there (every channel below 140 on the white) being ink.
double BestMatch(const Image& image, const Ink& word, int x0, int y0, int x1, int y1) {
  int word_count = 0;
  for (char c : word.on) word_count += c;
  auto dark = [&](int x, int y) {
    const auto p = image.Pixel(x, y);
    return p[0] < 140 && p[1] < 140 && p[2] < 140;
  };
  double best = 0.0;
  for (int oy = y0; oy + word.height <= y1; ++oy) {
    for (int ox = x0; ox + word.width <= x1; ++ox) {
      int both = 0, image_count = 0;
      for (int y = 0; y < word.height; ++y) {
        for (int x = 0; x < word.width; ++x) {
          const bool d = dark(ox + x, oy + y);
          image_count += d ? 1 : 0;
          both += d && word.at(x, y) ? 1 : 0;
        }
      }
      best = std::max(best, static_cast<double>(both) / (word_count + image_count - both));
    }
  }
  return best;
}

class RenderTest : public ::testing::TestWithParam<GlBackend> {
 protected:
  void SetUp() override {
    std::string why;
    renderer_ = RendererFor(GetParam(), &why);
    if (renderer_ == nullptr) {
      // FUNNELRAS_REQUIRE_GL=1 (scripts/test.sh sets it): every backend must start, so the
      // suite cannot pass with nothing drawn.
      const char* require = std::getenv("FUNNELRAS_REQUIRE_GL");
      if (require != nullptr && std::string(require) == "1") {
        FAIL() << render::ToString(GetParam())
               << " cannot initialise here (FUNNELRAS_REQUIRE_GL=1): " << why;
      }
      GTEST_SKIP() << render::ToString(GetParam()) << " cannot initialise here: " << why;
    }
    ASSERT_EQ(renderer_->backend(), GetParam());
  }

  Image Render(const Scenario& scenario, const SynthesisResult& result,
               const SnapshotOptions& options) {
    return renderer_->Render(Problem::Make(scenario), result, options);
  }

  void ExpectMatchesGolden(const Image& image, const std::string& name) {
    testing::ExpectMatchesGolden(image, name);
  }

  Renderer* renderer_ = nullptr;
};

TEST_P(RenderTest, PaperFigIsoMatchesTheGolden) {
  SnapshotOptions options;
  options.width = 640;
  options.height = 480;
  options.view = ViewPreset::kIso;
  ExpectMatchesGolden(Render(PaperFig(), PaperFigResult(), options), "paper-fig-iso.png");
}

TEST_P(RenderTest, PaperFigTopMatchesTheGolden) {
  SnapshotOptions options;
  options.width = 640;
  options.height = 480;
  options.view = ViewPreset::kTop;
  ExpectMatchesGolden(Render(PaperFig(), PaperFigResult(), options), "paper-fig-top.png");
}

TEST_P(RenderTest, TheGoldenTestCanFail) {
  // A different picture is far outside the tolerance, so the comparison means something.
  SnapshotOptions iso;
  iso.width = 640;
  iso.height = 480;
  SnapshotOptions side = iso;
  side.view = ViewPreset::kSide;
  const Difference d = Compare(Render(PaperFig(), PaperFigResult(), iso),
                               Render(PaperFig(), PaperFigResult(), side));
  EXPECT_GT(d.fraction_over_32, 0.05);
}

TEST_P(RenderTest, FromTheTopObstaclesShowTheirColourAndTheCornersTheBackground) {
  SnapshotOptions options;
  options.view = ViewPreset::kTop;
  const Image image = Render(PaperFig(), PaperFigResult(), options);
  ASSERT_EQ(image.width, 1024);
  ASSERT_EQ(image.height, 768);
  // The tops of the prisms are nearest the eye: nothing translucent lies over them.
  const double t_top = 1.0;  // any time: the view is straight down
  for (const auto& obstacle : PaperFig().obstacles) {
    SCOPED_TRACE(obstacle.id);
    const Box box = obstacle.shape->BoundingBox();
    const Vector c = box.center();
    const auto at =
        render::ImagePosition(PaperFigProblem(), PaperFigResult(), options, c[0], c[1], t_top);
    const auto pixel = image.Pixel(static_cast<int>(at[0]), static_cast<int>(at[1]));
    EXPECT_LE(ChannelDistance(pixel, kObstacleRgb), 6)
        << "at (" << at[0] << ", " << at[1] << "): " << int{pixel[0]} << " " << int{pixel[1]}
        << " " << int{pixel[2]};
  }
  // Far from everything: the bottom corners of the image.
  const int white[3] = {255, 255, 255};
  EXPECT_EQ(ChannelDistance(image.Pixel(2, image.height - 3), white), 0);
  EXPECT_EQ(ChannelDistance(image.Pixel(image.width - 3, image.height - 3), white), 0);
  for (std::size_t k = 3; k < image.rgba.size(); k += 4) ASSERT_EQ(image.rgba[k], 255);
}

TEST_P(RenderTest, TheTimeAxisIsVerticalInTheSideView) {
  SnapshotOptions options;
  options.view = ViewPreset::kSide;
  const auto low =
      render::ImagePosition(PaperFigProblem(), PaperFigResult(), options, 2.0, 2.0, 0.0);
  const auto high =
      render::ImagePosition(PaperFigProblem(), PaperFigResult(), options, 2.0, 2.0, 2.0);
  EXPECT_NEAR(low[0], high[0], 1e-6);
  EXPECT_GT(low[1], high[1] + 50.0);  // later is higher up
}

TEST_P(RenderTest, AFailedRunStillRendersWithItsEndCrossedInRed) {
  Scenario scenario = testing::Task1();
  scenario.params.algorithm.max_iterations = 0;
  scenario.params.algorithm.restarts = 0;
  const SynthesisResult result = Synthesize(scenario);
  ASSERT_EQ(result.runs.size(), 1u);
  ASSERT_EQ(result.runs[0].status, RunStatus::kFailed) << result.runs[0].reason;
  ASSERT_FALSE(result.runs[0].trajectory.empty());

  SnapshotOptions options;
  options.view = ViewPreset::kTop;
  const Image image = Render(scenario, result, options);
  const auto& tr = result.runs[0].trajectory;
  const auto end = render::ImagePosition(Problem::Make(scenario), result, options,
                                         tr.x.back()[0], tr.x.back()[1], tr.t.back());
  // The red cross over the last state.
  int red = 0;
  for (int dy = -8; dy <= 8; ++dy) {
    for (int dx = -8; dx <= 8; ++dx) {
      const int x = static_cast<int>(end[0]) + dx, y = static_cast<int>(end[1]) + dy;
      if (x < 0 || y < 0 || x >= image.width || y >= image.height) continue;
      const auto p = image.Pixel(x, y);
      if (p[0] > 180 && p[1] < 80 && p[2] < 80) ++red;
    }
  }
  EXPECT_GT(red, 10);
  // A successful run has no red cross at its end.
  const auto& ok = PaperFigResult().runs[0];
  ASSERT_EQ(ok.status, RunStatus::kSuccess);
  const Image good = Render(PaperFig(), PaperFigResult(), options);
  const auto ok_end = render::ImagePosition(PaperFigProblem(), PaperFigResult(), options,
                                            ok.trajectory.x.back()[0], ok.trajectory.x.back()[1],
                                            ok.trajectory.t.back());
  int good_red = 0;
  for (int dy = -8; dy <= 8; ++dy) {
    for (int dx = -8; dx <= 8; ++dx) {
      const auto p = good.Pixel(static_cast<int>(ok_end[0]) + dx, static_cast<int>(ok_end[1]) + dy);
      if (p[0] > 180 && p[1] < 80 && p[2] < 80) ++good_red;
    }
  }
  EXPECT_EQ(good_red, 0);
}

TEST_P(RenderTest, OneRunAndOtherComponentsCanBeChosen) {
  // A 3-D single integrator drawn in (x1, x3) and in (x1, x2).
  Scenario scenario;
  scenario.name = "cube";
  scenario.model.kind = "single_integrator";
  scenario.model.dimension = 3;
  scenario.state_space = {testing::Vec({0, 0, 0}), testing::Vec({5, 5, 5})};
  scenario.target.box = {testing::Vec({4, 4, 0.5}), testing::Vec({4.5, 4.5, 1.0})};
  scenario.obstacles = {testing::BallObstacle("ball", testing::Vec({2.5, 2.5, 2.5}), 0.6)};
  scenario.starts = {testing::Vec({0.5, 0.5, 4.5}), testing::Vec({0.5, 4.5, 4.5})};
  const SynthesisResult result = Synthesize(scenario);
  SnapshotOptions options;
  options.width = 320;
  options.height = 240;
  options.components = {0, 2};
  options.run = 1;
  const Image xz = Render(scenario, result, options);
  options.components = {0, 1};
  const Image xy = Render(scenario, result, options);
  EXPECT_GT(Compare(xz, xy).mean_abs, 0.5);
}

TEST_P(RenderTest, SizesFromOnePixelToTheBound) {
  SnapshotOptions options;
  options.width = 1;
  options.height = 1;
  EXPECT_EQ(Render(PaperFig(), PaperFigResult(), options).rgba.size(), 4u);
  options.width = render::kMaxImageSize;
  options.height = 64;
  const Image wide = Render(PaperFig(), PaperFigResult(), options);
  EXPECT_EQ(wide.width, render::kMaxImageSize);
  EXPECT_EQ(wide.rgba.size(), 4u * render::kMaxImageSize * 64);
}

TEST_P(RenderTest, TheContextMovesBetweenThreads) {
  SnapshotOptions options;
  options.width = 160;
  options.height = 120;
  const Image here = Render(PaperFig(), PaperFigResult(), options);
  Image there;
  std::thread worker([&] { there = Render(PaperFig(), PaperFigResult(), options); });
  worker.join();
  EXPECT_EQ(here.rgba, there.rgba);
}

// A stop condition that has fired draws nothing, whether it is polled before the first run's
// geometry or after waiting for the context; one that never fires draws as Render() does. The
// expected duration grows with the size.
TEST_P(RenderTest, AStopThatHasFiredDrawsNothing) {
  SnapshotOptions options;
  options.width = 160;
  options.height = 120;
  const Problem problem = Problem::Make(PaperFig());
  const StopCondition expired(StopCondition::Clock::now() - std::chrono::seconds(1), nullptr);
  EXPECT_FALSE(renderer_->Render(problem, PaperFigResult(), options, expired).has_value());
  const std::optional<Image> drawn =
      renderer_->Render(problem, PaperFigResult(), options, StopCondition{});
  ASSERT_TRUE(drawn.has_value());
  EXPECT_EQ(drawn->rgba, Render(PaperFig(), PaperFigResult(), options).rgba);
  EXPECT_GT(renderer_->ExpectedDuration(160, 120).count(), 0);
  EXPECT_LT(renderer_->ExpectedDuration(160, 120), renderer_->ExpectedDuration(4096, 4096));
}

// The legend's title is the scenario's name as written (lower case, Greek), in the font: the
// ink at the top of the legend column is the ink of FreeType's own drawing of that name.
TEST_P(RenderTest, TheLegendWritesTheNameAsFreeTypeDrawsIt) {
  Scenario scenario = PaperFig();
  scenario.name = "ρ-funnel Hgx";  // UTF-8
  SnapshotOptions options;
  const Image image = Render(scenario, PaperFigResult(), options);
  const int em = render::internal::SizesFor(options.width, options.height).em;
  // The title's row: above the first run's row, right of the arena.
  const int x0 = image.width * 6 / 10, y1 = 56;
  const double written = BestMatch(image, FreeTypeInk(U"ρ-funnel Hgx", em), x0, 0, image.width, y1);
  EXPECT_GT(written, 0.85);
  // The comparison tells words apart: the name in capitals (what the bitmap font drew) is
  // not there.
  const double capitals = BestMatch(image, FreeTypeInk(U"Ρ-FUNNEL HGX", em), x0, 0, image.width, y1);
  EXPECT_LT(capitals, 0.6);
}

// A font that is not there fails the snapshot with the error, and the process goes on.
TEST_P(RenderTest, AMissingFontFailsTheSnapshotWithItsPath) {
  const std::string missing = ::testing::TempDir() + "funnelras-no-such-font.ttf";
  const FontVariable variable(missing);
  SnapshotOptions options;
  options.width = 160;
  options.height = 120;
  try {
    Render(PaperFig(), PaperFigResult(), options);
    ADD_FAILURE() << "drew without its font";
  } catch (const render::RenderError& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, RenderTest,
                         ::testing::Values(GlBackend::kOsMesa, GlBackend::kEgl),
                         [](const ::testing::TestParamInfo<GlBackend>& param_info) {
                           return std::string(render::ToString(param_info.param));
                         });

// ---- Without GL ----

TEST(RenderOptionsTest, BoundsNameTheirField) {
  SnapshotOptions options;
  options.width = 5000;
  options.height = 0;
  options.components = {0, 0};
  options.run = 7;
  options.elevation = 95.0;
  const auto errors = render::CheckOptions(options, PaperFig(), PaperFigResult());
  auto has = [&](const std::string& pointer, const std::string& text) {
    return std::any_of(errors.begin(), errors.end(), [&](const FieldError& e) {
      return e.pointer == pointer && e.message.find(text) != std::string::npos;
    });
  };
  EXPECT_TRUE(has("/width", "4096"));
  EXPECT_TRUE(has("/height", "from 1"));
  EXPECT_TRUE(has("/components/1", "differ"));
  EXPECT_TRUE(has("/run", "3 run"));
  EXPECT_TRUE(has("/elevation", "-90"));
  EXPECT_TRUE(render::CheckOptions(SnapshotOptions{}, PaperFig(), PaperFigResult()).empty());
}

// The font comes from FUNNELRAS_FONT when it is set, else the build's default; one that is not
// there, or is not a font, is an error naming the path, the package and the variable, before
// anything is drawn (ImagePosition measures the legend).
TEST(RenderFontTest, AMissingFontIsAnErrorNamingThePathAndThePackage) {
  EXPECT_TRUE(fs::exists(render::FontPath())) << render::FontPath();
  EXPECT_NO_THROW(render::CheckFont());
  for (const std::string& path : {::testing::TempDir() + "funnelras-no-such-font.ttf",
                                  std::string(FUNNELRAS_TEST_DATA_DIR) + "/paper-fig-top.png"}) {
    SCOPED_TRACE(path);
    const FontVariable variable(path);
    EXPECT_EQ(render::FontPath(), path);
    try {
      render::CheckFont();
      ADD_FAILURE() << "no error";
    } catch (const render::RenderError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_NE(what.find("fonts-dejavu-core"), std::string::npos) << what;
      EXPECT_NE(what.find("FUNNELRAS_FONT"), std::string::npos) << what;
      EXPECT_NE(what.find(fs::exists(path) ? "cannot be read as a font" : "is not there"),
                std::string::npos) << what;
    }
    EXPECT_THROW(render::ImagePosition(PaperFigProblem(), PaperFigResult(), SnapshotOptions{},
                                       1.0, 1.0, 0.0),
                 render::RenderError);
  }
}

TEST(RenderOptionsTest, NamesParse) {
  EXPECT_EQ(render::ParseGlBackend("osmesa"), GlBackend::kOsMesa);
  EXPECT_EQ(render::ParseGlBackend("egl"), GlBackend::kEgl);
  EXPECT_EQ(render::ParseGlBackend("auto"), GlBackend::kAuto);
  EXPECT_FALSE(render::ParseGlBackend("glx"));
  EXPECT_EQ(render::ParseViewPreset("side"), ViewPreset::kSide);
  EXPECT_FALSE(render::ParseViewPreset("front"));
}

TEST(RenderPngTest, EncodeThenDecodeIsTheSameImage) {
  Image image;
  image.width = 3;
  image.height = 2;
  image.rgba = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255,
                1, 2, 3, 255, 10, 20, 30, 128, 200, 100, 50, 255};
  const auto png = render::EncodePng(image);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png[1], 'P');
  const Image back = render::DecodePng(png);
  EXPECT_EQ(back.width, 3);
  EXPECT_EQ(back.height, 2);
  EXPECT_EQ(back.rgba, image.rgba);
  EXPECT_THROW(render::DecodePng({1, 2, 3}), render::RenderError);
}

TEST(RenderBackendTest, AutoPicksAWorkingBackendOrSaysWhyNone) {
  try {
    Renderer renderer(GlBackend::kAuto);
    EXPECT_NE(renderer.backend(), GlBackend::kAuto);
    EXPECT_FALSE(renderer.gl_description().empty());
  } catch (const render::RenderError& e) {
    // Both backends were tried and each said why.
    const std::string what = e.what();
    EXPECT_NE(what.find("OSMesa"), std::string::npos) << what;
    EXPECT_NE(what.find("EGL"), std::string::npos) << what;
  }
}

// A backend whose library is not there (as on a machine without Mesa's OSMesa or EGL) says
// so, naming the library and dlopen's reason, instead of crashing or throwing.
TEST(RenderBackendTest, ABackendWhoseLibraryCannotBeLoadedSaysWhy) {
  struct Backend {
    const char* name;
    std::unique_ptr<render::internal::GlContext> (*create)(std::string*, const char*);
  };
  for (const Backend& backend : {Backend{"OSMesa", &render::internal::CreateOsMesaContext},
                                 Backend{"EGL", &render::internal::CreateEglContext}}) {
    const char* missing = "libfunnelras-no-such-gl.so.1";
    std::string why;
    EXPECT_EQ(backend.create(&why, missing), nullptr) << backend.name;
    if (why.find("not in this build") != std::string::npos) continue;
    const std::string expected = std::string(backend.name) + ": cannot load " + missing + ": ";
    EXPECT_EQ(why.rfind(expected, 0), 0u) << why;                   // starts with it
    EXPECT_NE(why.find("No such file"), std::string::npos) << why;  // dlerror()'s reason
  }
}

}  // namespace
}  // namespace funnelras
