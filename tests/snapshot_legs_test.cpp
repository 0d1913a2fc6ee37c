// A guided run's legs in the snapshot (issue 19), on bench/maze-15.json with strategy guided:
// the funnel a tube a leg, with no skin stretched across a switch (in the result as synthesized
// and as read back from the studio's thinned JSON); a ring at the state where each leg switches
// to the next, where ImagePosition puts that state; the legend's "leg targets" swatch; and the
// whole picture against a golden, written by `funnelras snapshot` itself.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "color.h"
#include "funnelras/codec.h"
#include "funnelras/render.h"
#include "funnelras/synthesize.h"
#include "golden.h"
#include "legend.h"
#include "pen.h"
#include "scene.h"
#include "server_util.h"
#include "snapshot_command.h"

namespace funnelras::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using render::Image;
using render::SnapshotOptions;

json GuidedMaze() {
  std::ifstream in(fs::path(FUNNELRAS_EXAMPLES_DIR) / ".." / "bench" / "maze-15.json");
  json scenario = json::parse(in);
  scenario["params"]["algorithm"]["strategy"] = "guided";
  return scenario;
}

const Problem& MazeProblem() {
  static const Problem problem = codec::ProblemFromJson(GuidedMaze());
  return problem;
}

const SynthesisResult& MazeResult() {
  static const SynthesisResult result = Synthesize(MazeProblem());
  return result;
}

// The maze's result with its legs taken out: the run as one funnel, as drawn before legs.
SynthesisResult WithoutLegs(SynthesisResult result) {
  for (RunResult& run : result.runs) run.legs.clear();
  return result;
}

// A renderer for the test, or nothing when no GL context starts here (skipped unless
// FUNNELRAS_REQUIRE_GL=1). Never destroyed: see render.h.
render::Renderer* TheRenderer() {
  static render::Renderer* renderer = [] {
    try {
      return new render::Renderer();
    } catch (const render::RenderError&) {
      return static_cast<render::Renderer*>(nullptr);
    }
  }();
  return renderer;
}

#define REQUIRE_RENDERER()                                                           \
  do {                                                                               \
    if (TheRenderer() == nullptr) {                                                  \
      const char* require = std::getenv("FUNNELRAS_REQUIRE_GL");                     \
      if (require != nullptr && std::string(require) == "1") FAIL() << "no GL here"; \
      GTEST_SKIP() << "no GL context starts here";                                   \
    }                                                                                \
  } while (false)

// The tube's triangles in `drawn`'s snapshot that are not of one leg's own funnel: each vertex
// of a tube lies at a sample's time on a corner of the box [γ_L, γ_U] there, and a triangle of
// leg k's tube has all three on leg k's samples (the engine's, MazeResult's). A skin across a
// switch joins the end of one leg's funnel to the start of the next's. The target's prism,
// drawn first, is left out.
int StrayTriangles(const SynthesisResult& drawn) {
  using render::internal::BuildScene;
  SnapshotOptions options;
  const auto arena = BuildScene(MazeProblem(), SynthesisResult{}, options);
  const auto scene = BuildScene(MazeProblem(), drawn, options);
  EXPECT_TRUE(arena && scene);
  if (!arena || !scene) return -1;
  render::internal::Frame frame;
  render::internal::Camera camera;
  render::internal::Layout(MazeProblem(), drawn, options, &frame, &camera);
  const RunResult& run = MazeResult().runs[0];
  const Trajectory& tr = run.trajectory;
  const auto clamp = [](double v, double lo, double hi) {
    const double pad = 0.05 * (hi - lo);
    return std::clamp(v, lo - pad, hi + pad);
  };
  // Whether the world point w is a corner of one of leg k's samples at its time.
  const auto on_leg = [&](const float* w, const Leg& leg) {
    const double t = static_cast<double>(w[2]) * frame.t_top / render::internal::kTubeHeight;
    const double xi = static_cast<double>(w[0]) * frame.scale + frame.center_i,
                 xj = static_cast<double>(w[1]) * frame.scale + frame.center_j;
    const double tol = 1e-4 * frame.scale;
    for (std::size_t s = leg.first_sample; s <= leg.last_sample; ++s) {
      if (std::fabs(tr.t[s] - t) > 1e-6 * std::max(1.0, t)) continue;
      const double li = clamp(tr.lower[s][0], frame.lo_i, frame.hi_i);
      const double ui = clamp(tr.upper[s][0], frame.lo_i, frame.hi_i);
      const double lj = clamp(tr.lower[s][1], frame.lo_j, frame.hi_j);
      const double uj = clamp(tr.upper[s][1], frame.lo_j, frame.hi_j);
      const bool i_ok = std::fabs(xi - li) < tol || std::fabs(xi - ui) < tol;
      const bool j_ok = std::fabs(xj - lj) < tol || std::fabs(xj - uj) < tol;
      if (i_ok && j_ok) return true;
    }
    return false;
  };
  const auto& v = scene->lit_translucent;
  int stray = 0;
  for (std::size_t k = arena->lit_translucent.size(); k + 2 < v.size(); k += 3) {
    const bool owned = std::any_of(run.legs.begin(), run.legs.end(), [&](const Leg& leg) {
      return on_leg(v[k].position, leg) && on_leg(v[k + 1].position, leg) &&
             on_leg(v[k + 2].position, leg);
    });
    if (!owned) ++stray;
  }
  return stray;
}

TEST(SnapshotLegs, TheMazeIsGuidedInSeveralLegs) {
  const RunResult& run = MazeResult().runs.at(0);
  ASSERT_EQ(run.status, RunStatus::kSuccess) << run.reason;
  EXPECT_GT(run.legs.size(), 5u);
}

TEST(SnapshotLegs, EachLegsFunnelIsATubeOfItsOwnWithNoSkinAcrossASwitch) {
  ASSERT_GT(MazeResult().runs.at(0).legs.size(), 1u);
  EXPECT_EQ(StrayTriangles(MazeResult()), 0);
  // read back from the JSON the studio asks for (thinned), the legs' samples found again
  codec::ResultJsonOptions thin;
  thin.max_samples = 256;
  thin.path_tolerance = 0.005;
  const json written = codec::ResultToJson(MazeProblem().scenario(), MazeResult(), thin);
  EXPECT_EQ(StrayTriangles(codec::ResultFromJson(written, MazeProblem().scenario())), 0);
  // the check can fail: one tube through the whole run has a skin at every switch, a quad of
  // its four walls (two triangles each)
  EXPECT_GE(StrayTriangles(WithoutLegs(MazeResult())),
            8 * (static_cast<int>(MazeResult().runs[0].legs.size()) - 1));
}

// Pixels within `radius` of (x, y) for which `is` holds.
template <typename Pred>
int Count(const Image& image, double x, double y, double radius, Pred is) {
  int n = 0;
  for (int r = static_cast<int>(y - radius); r <= static_cast<int>(y + radius); ++r) {
    for (int c = static_cast<int>(x - radius); c <= static_cast<int>(x + radius); ++c) {
      if (c < 0 || r < 0 || c >= image.width || r >= image.height) continue;
      if (std::hypot(c + 0.5 - x, r + 0.5 - y) > radius) continue;
      if (is(image.Pixel(c, r))) ++n;
    }
  }
  return n;
}

// A switching ring seen at (x, y): white inside, the run's blue on its rim.
bool RingAt(const Image& image, double x, double y, const render::internal::Sizes& sizes) {
  const double r = render::internal::kSwitchRadius * sizes.line;
  const auto white = [](auto p) { return p[0] > 235 && p[1] > 235 && p[2] > 235; };
  const auto blue = [](auto p) { return p[2] > p[0] + 60 && p[2] > p[1] + 40; };
  const int inside = Count(image, x, y, 0.5 * r, white);
  const int rim = Count(image, x, y, r + 2.0, blue) - Count(image, x, y, 0.8 * r, blue);
  return inside >= 3 && rim >= 6;
}

int RingsSeen(const Image& image, const SnapshotOptions& options) {
  const RunResult& run = MazeResult().runs[0];
  const auto sizes = render::internal::SizesFor(options.width, options.height);
  int seen = 0;
  for (std::size_t l = 0; l + 1 < run.legs.size(); ++l) {
    const Vector& x = run.trajectory.x[run.legs[l].last_sample];
    const auto at = render::ImagePosition(MazeProblem(), MazeResult(), options, x[0], x[1],
                                          run.legs[l].t_switch);
    seen += RingAt(image, at[0], at[1], sizes) ? 1 : 0;
  }
  return seen;
}

TEST(SnapshotLegs, ARingWhereEachLegSwitchesToTheNext) {
  REQUIRE_RENDERER();
  const RunResult& run = MazeResult().runs.at(0);
  ASSERT_GT(run.legs.size(), 1u);
  SnapshotOptions options;
  options.view = render::ViewPreset::kTop;
  const Image image = TheRenderer()->Render(MazeProblem(), MazeResult(), options);
  // rings close together may cover one another's middle
  const int switches = static_cast<int>(run.legs.size()) - 1;
  EXPECT_GE(RingsSeen(image, options), switches * 3 / 4) << "of " << switches;
  // the check can fail: drawn without its legs, the run has no rings
  const SynthesisResult plain = WithoutLegs(MazeResult());
  EXPECT_EQ(RingsSeen(TheRenderer()->Render(MazeProblem(), plain, options), options), 0);
}

// In the legend column of `drawn`'s snapshot: the pixels of the leg targets' dashed outline
// colour, and the lowest row with ink (each entry is a row of text).
struct LegendInk {
  int outline = 0;
  int bottom = 0;
};

LegendInk LegendOf(const SynthesisResult& drawn, const SnapshotOptions& options) {
  const Image image = TheRenderer()->Render(MazeProblem(), drawn, options);
  const double legend =
      render::internal::LegendWidthFor(MazeProblem().scenario(), drawn, {0}, options);
  EXPECT_GT(legend, 0.0);
  const auto c = render::internal::LegTargetColor(0);
  const int want[3] = {static_cast<int>(255 * c.r), static_cast<int>(255 * c.g),
                       static_cast<int>(255 * c.b)};
  LegendInk ink;
  for (int y = 0; y < image.height; ++y) {
    for (int x = image.width - static_cast<int>(legend); x < image.width; ++x) {
      const auto p = image.Pixel(x, y);
      int worst = 0;
      for (std::size_t k = 0; k < 3; ++k) worst = std::max(worst, std::abs(int{p[k]} - want[k]));
      if (worst <= 30) ++ink.outline;
      if (std::min({p[0], p[1], p[2]}) < 200) ink.bottom = y;
    }
  }
  return ink;
}

// Two entries more for a guided run: "leg targets" beside a dashed box in the outline's colour,
// and "leg switches".
TEST(SnapshotLegs, TheLegendHasTheLegTargetsAndSwitches) {
  REQUIRE_RENDERER();
  SnapshotOptions options;
  options.view = render::ViewPreset::kTop;
  const LegendInk with = LegendOf(MazeResult(), options);
  const LegendInk without = LegendOf(WithoutLegs(MazeResult()), options);
  const int em = render::internal::SizesFor(options.width, options.height).em;
  EXPECT_GT(with.bottom - without.bottom, 2 * em);
  EXPECT_GT(with.outline, without.outline + 15);
}

TEST(SnapshotLegs, TheGuidedMazeSnapshotMatchesTheGolden) {
  const fs::path dir = http_test::TestDir("funnelras-snapshot-legs-test");
  SnapshotArgs args;
  args.scenario_path = (dir / "maze-15-guided.json").string();
  http_test::WriteText(args.scenario_path, GuidedMaze().dump());
  args.output_path = (dir / "maze-15-guided.png").string();
  args.options.width = 640;
  args.options.height = 480;
  args.options.view = render::ViewPreset::kTop;
  args.quiet = true;
  std::ostringstream out, err;
  const int status = RunSnapshot(args, out, err);
  if (status == 4 && err.str().find("OpenGL") != std::string::npos) REQUIRE_RENDERER();
  ASSERT_EQ(status, 0) << err.str();
  testing::ExpectMatchesGolden(render::DecodePng(testing::ReadBytes(args.output_path)),
                               "maze-15-guided-top.png");
}

}  // namespace
}  // namespace funnelras::cli
