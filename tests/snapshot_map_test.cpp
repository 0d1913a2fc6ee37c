// `funnelras snapshot --map`, run in process through the cli library: a where-it-works map of
// paper-fig drawn under the arena shows a success cell in the studio's success colour over the
// floor and an obstacle cell as the obstacle; a map of other components or of another arena,
// a shard and a malformed map are refused naming the field. And a snapshot without its font
// fails naming the path and the package (exit status 4) before any synthesis.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "funnelras/codec.h"
#include "funnelras/render.h"
#include "funnelras/snapshot.h"
#include "map_command.h"
#include "server_util.h"
#include "snapshot_command.h"

namespace funnelras::cli {
namespace {

namespace fs = std::filesystem;
using http_test::ReadText;
using http_test::WriteText;
using nlohmann::json;


// The studio's colours of a map cell (web/src/map-layer.js), RGBA 0 … 255, the alpha over the
// floor: what the snapshot must agree with.
constexpr int kStudioSuccess[4] = {46, 160, 67, 120};

fs::path TempDir() { return http_test::TestDir("funnelras-snapshot-map-test"); }

// A 5 × 5 map of paper-fig, as `funnelras map --grid 5` writes it.
std::string MakeMap() {
  MapArgs args;
  args.scenario_path = http_test::kPaperFigPath;
  args.grid = 5;
  args.threads = 1;
  args.cell_budget_ms = 20000;  // no cell stops on the clock
  args.quiet = true;
  args.output_path = (TempDir() / "map.json").string();
  std::ostringstream out, err;
  EXPECT_EQ(RunMap(args, out, err), 0) << err.str();
  return *args.output_path;
}

struct Outcome {
  int status = -1;
  std::string err;
};

Outcome Snapshot(SnapshotArgs args) {
  args.scenario_path = http_test::kPaperFigPath;
  std::ostringstream out, err;
  const int status = RunSnapshot(args, out, err);
  return {status, err.str()};
}

// Skips when no GL context starts here, unless FUNNELRAS_REQUIRE_GL=1 (scripts/test.sh).
bool NoGl(const Outcome& outcome) {
  if (outcome.status != 4 || outcome.err.find("OpenGL") == std::string::npos) return false;
  const char* require = std::getenv("FUNNELRAS_REQUIRE_GL");
  return require == nullptr || std::string(require) != "1";
}

render::Image ReadPng(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return render::DecodePng({std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()});
}

TEST(SnapshotMap, ASuccessCellHasTheStudiosColourAndAnObstacleCellTheObstacle) {
  const std::string map_path = MakeMap();
  // No run drawn, so nothing translucent lies over the floor from the top.
  const std::string empty = (TempDir() / "empty.json").string();
  WriteText(empty, R"({"format": "funnel-ras-result/1", "runs": []})");
  SnapshotArgs args;
  args.result_path = empty;
  args.options.view = render::ViewPreset::kTop;
  args.quiet = true;
  args.output_path = (TempDir() / "plain.png").string();
  const Outcome plain = Snapshot(args);
  if (NoGl(plain)) GTEST_SKIP() << plain.err;
  ASSERT_EQ(plain.status, 0) << plain.err;
  args.map_path = map_path;
  args.output_path = (TempDir() / "mapped.png").string();
  const Outcome mapped = Snapshot(args);
  ASSERT_EQ(mapped.status, 0) << mapped.err;
  const render::Image without = ReadPng((TempDir() / "plain.png").string());
  const render::Image with = ReadPng(args.output_path);

  // Where each cell lands, from the same options the command drew with.
  const Problem problem = codec::ProblemFromJson(json::parse(ReadText(http_test::kPaperFigPath)));
  const SynthesisResult none;
  render::SnapshotOptions options = args.options;
  const json map = json::parse(ReadText(map_path));
  options.map = snapshot::MapFromJson(map).layer;
  const int n = map["grid"]["n"];
  int success_cells = 0, obstacle_cells = 0;
  for (int c = 0; c < n * n; ++c) {
    const double x = 0.5 + (c % n), y = 0.5 + (c / n);  // the centre: cells are 1 × 1 here
    const auto at = render::ImagePosition(problem, none, options, x, y, 0.0);
    const auto p = with.Pixel(static_cast<int>(at[0]), static_cast<int>(at[1]));
    const auto floor = without.Pixel(static_cast<int>(at[0]), static_cast<int>(at[1]));
    Vector centre(2);
    centre << x, y;
    const Box& target = problem.scenario().target.box;
    const bool in_target = ((centre - target.lower).array() >= 0).all() &&
                           ((target.upper - centre).array() >= 0).all();
    bool in_obstacle = false;
    for (const auto& obstacle : problem.scenario().obstacles) {
      in_obstacle = in_obstacle || obstacle.shape->Contains(centre);
    }
    const std::string status = map["cells"][static_cast<std::size_t>(c)]["status"];
    SCOPED_TRACE("cell " + std::to_string(c) + " (" + status + ")");
    if (status == "success" && !in_target && !in_obstacle) {
      ++success_cells;
      // The studio's RGBA over the floor as the image without the map shows it.
      for (std::size_t k = 0; k < 3; ++k) {
        const double a = kStudioSuccess[3] / 255.0;
        const double expected = floor[k] + (kStudioSuccess[k] - floor[k]) * a;
        EXPECT_NEAR(p[k], expected, 3.0) << "channel " << k;
      }
    }
    if (in_obstacle) {
      ++obstacle_cells;
      EXPECT_EQ(status, "rejected");
      for (std::size_t k = 0; k < 3; ++k) EXPECT_NEAR(p[k], floor[k], 2.0) << "channel " << k;
      EXPECT_LT(std::abs(int{p[1]} - int{p[0]}), 20) << "an obstacle cell is not grey";
    }
  }
  EXPECT_GE(success_cells, 10);
  EXPECT_GE(obstacle_cells, 2);
}

// Writes `map` with one change, to `name`; its path.
std::string Changed(const std::string& name, const std::string& pointer, const json& value) {
  json map = json::parse(ReadText(MakeMap()));
  if (value.is_null()) {
    map.erase(pointer.substr(1));
  } else {
    map[json::json_pointer(pointer)] = value;
  }
  const std::string path = (TempDir() / name).string();
  WriteText(path, map.dump());
  return path;
}

TEST(SnapshotMap, AMapOfAnotherArenaOrComponentsOrMalformedIsRefusedNamingTheField) {
  struct Case {
    std::string name, pointer;
    json value;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {"wide.json", "/grid/upper/0", 6.0, "/grid/upper/0: is 6 but the scenario's state space ends at 5"},
      {"low.json", "/grid/lower/1", -1.0, "/grid/lower/1: is -1 but the scenario's state space starts at 0"},
      {"swapped.json", "/grid/components", json::array({1, 0}), "/grid/components: the map spans components [1, 0]"},
      {"status.json", "/cells/3/status", "maybe", "/cells/3/status: expected \"success\""},
      {"format.json", "/format", "funnel-ras-result/1", "/format: expected \"funnel-ras-map/1\""},
      {"shard.json", "/shard", json{{"index", 0}, {"count", 2}}, "/shard: this file is one shard"},
      {"n.json", "/grid/n", 4, "/cells: has 25 cells; a grid of n = 4 has 16"},
      {"nogrid.json", "/grid", nullptr, "/grid: expected the grid"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    SnapshotArgs args;
    args.map_path = Changed(c.name, c.pointer, c.value);
    args.output_path = (TempDir() / "refused.png").string();
    const Outcome outcome = Snapshot(args);
    EXPECT_EQ(outcome.status, 2) << outcome.err;
    EXPECT_NE(outcome.err.find(*args.map_path + ": " + c.expected), std::string::npos)
        << outcome.err;
    EXPECT_FALSE(fs::exists(args.output_path));
  }
  // Not JSON at all: the parser's message, naming the file.
  SnapshotArgs args;
  args.map_path = (TempDir() / "broken.json").string();
  WriteText(*args.map_path, "{\"format\": ");
  args.output_path = (TempDir() / "refused.png").string();
  const Outcome broken = Snapshot(args);
  EXPECT_EQ(broken.status, 2) << broken.err;
  EXPECT_NE(broken.err.find(*args.map_path), std::string::npos) << broken.err;
}

// Before any synthesis (the scenario would take a while), the font is opened: one that is not
// there is exit status 4 with its path and the package.
TEST(SnapshotFont, AMissingFontIsExitStatusFourNamingThePathAndThePackage) {
  const std::string missing = (TempDir() / "no-such-font.ttf").string();
  setenv("FUNNELRAS_FONT", missing.c_str(), 1);
  SnapshotArgs args;
  args.output_path = (TempDir() / "no-font.png").string();
  const Outcome outcome = Snapshot(args);
  unsetenv("FUNNELRAS_FONT");
  EXPECT_EQ(outcome.status, 4) << outcome.err;
  EXPECT_NE(outcome.err.find("funnelras snapshot: the snapshot font " + missing + " is not there"),
            std::string::npos) << outcome.err;
  EXPECT_NE(outcome.err.find("fonts-dejavu-core"), std::string::npos) << outcome.err;
  EXPECT_EQ(outcome.err.find("run 0"), std::string::npos) << "synthesized first: " << outcome.err;
  EXPECT_FALSE(fs::exists(args.output_path));
}

}  // namespace
}  // namespace funnelras::cli
