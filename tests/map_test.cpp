// The "where it works" map (funnelras map) and the merge of its shards, run in process through
// the cli library: one result whatever the thread count, shards that merge into the unsharded
// file byte for byte, and merges that cannot be made refused with a message naming why. And
// the same map as the server's background job (POST /api/v1/map): its result, its cancel, its
// queue bound and its refusals.

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "app.h"
#include "funnelras/codec.h"
#include "map_command.h"
#include "funnelras/map_sweep.h"
#include "jobs.h"
#include "merge_command.h"
#include "server_util.h"

namespace funnelras::cli {
namespace {

using http_test::ReadText;
using http_test::WriteText;
using namespace funnelras::sweep;


std::filesystem::path TempDir() { return http_test::TestDir("funnelras-map-test"); }

// A map (by default 6 × 6 of paper-fig) written to `name` in the temp directory; its text.
std::string Map(const std::string& name, int threads, const std::string& shard = "0/1",
                int grid = 6, const std::string& scenario = http_test::kPaperFigPath) {
  MapArgs args;
  args.scenario_path = scenario;
  args.grid = grid;
  args.threads = threads;
  args.shard = shard;
  // Generous, so no cell stops on the clock (a stopped cell depends on the machine).
  args.cell_budget_ms = 20000;
  args.quiet = true;
  args.output_path = (TempDir() / name).string();
  std::ostringstream out, err;
  EXPECT_EQ(RunMap(args, out, err), 0) << err.str();
  return ReadText(*args.output_path);
}

struct Merged {
  int status = 0;
  std::string text;
  std::string err;
};

Merged Merge(const std::vector<std::string>& names) {
  MergeArgs args;
  for (const std::string& name : names) args.shard_paths.push_back((TempDir() / name).string());
  args.output_path = (TempDir() / "merged.json").string();
  std::filesystem::remove(*args.output_path);
  std::ostringstream out, err;
  Merged merged;
  merged.status = RunMerge(args, out, err);
  merged.err = err.str();
  if (merged.status == 0) merged.text = ReadText(*args.output_path);
  return merged;
}

TEST(Map, PaperFigCellsAndTheirStatuses) {
  const nlohmann::json map = nlohmann::json::parse(Map("one.json", 1));
  EXPECT_EQ(map["format"], "funnel-ras-map/1");
  EXPECT_EQ(map["scenario"]["name"], "paper-fig");
  EXPECT_EQ(map["grid"]["n"], 6);
  EXPECT_FALSE(map.contains("shard"));
  ASSERT_EQ(map["cells"].size(), 36u);
  // Cell 28 (row 4, column 4) has its centre (3.75, 3.75) inside the disc: the engine rejects
  // it as it rejects such a start, and says why.
  const nlohmann::json& disc = map["cells"][28];
  EXPECT_EQ(disc["status"], "rejected");
  EXPECT_NE(disc["reason"].get<std::string>(), "");
  EXPECT_FALSE(disc.contains("iterations"));
  // Cell 0, (0.42, 0.42), is the first start's neighbourhood: a success with its figures.
  const nlohmann::json& corner = map["cells"][0];
  EXPECT_EQ(corner["status"], "success");
  EXPECT_GT(corner["reach_time"].get<double>(), 0.0);
  EXPECT_GT(corner["clearance"].get<double>(), 0.0);
  EXPECT_GT(corner["max_input"].get<double>(), 0.0);
  int counted = 0;
  for (const auto& [status, count] : map["counts"].items()) counted += count.get<int>();
  EXPECT_EQ(counted, 36);
  EXPECT_EQ(map["counts"]["not_attempted"], 0);
}

// With the guided strategy and the target walled in, the cells outside the walls have no path
// in the free space: no_path with the guide's reason and no run's figures, counted as such.
TEST(Map, GuidedCellsWithNoPathSayWhy) {
  nlohmann::json scenario = http_test::PaperFig();
  scenario["params"]["algorithm"]["strategy"] = "guided";
  const auto wall = [](const char* id, double x0, double y0, double x1, double y1) {
    return nlohmann::json{{"id", id}, {"shape", "box"}, {"lower", {x0, y0}}, {"upper", {x1, y1}}};
  };
  scenario["obstacles"] = {wall("left", 3.5, 0.0, 3.6, 1.6), wall("top", 3.5, 1.5, 5.0, 1.6)};
  const std::filesystem::path path = TempDir() / "walled.json";
  http_test::WriteText(path, scenario.dump());
  const nlohmann::json map = nlohmann::json::parse(Map("walled-map.json", 2, "0/1", 5, path.string()));
  int no_path = 0;
  for (const auto& cell : map["cells"]) {
    if (cell["status"] != "no_path") continue;
    ++no_path;
    EXPECT_NE(cell["reason"].get<std::string>().find("no path in the free space"), std::string::npos)
        << cell.dump();
    EXPECT_FALSE(cell.contains("iterations")) << cell.dump();
  }
  EXPECT_GT(no_path, 10);
  EXPECT_EQ(map["counts"]["no_path"], no_path);
  // The cell walled in with the target, (4.5, 0.5), has its path.
  EXPECT_EQ(map["cells"][4]["status"], "success") << map["cells"][4].dump();
}

// On task3, whose cells draw their sides at random (paper-fig's 6 × 6 cells all succeed on the
// deterministic first attempt, so seeding a cell from its thread would pass there unseen; here
// it fails, as was checked by doing so, on this 4 × 4 grid too). Not `heavy`: the release
// stage does not build server_tests, and two 4 × 4 maps take 0.4 s in Release.
TEST(Map, TheSameBytesWhateverTheThreadCount) {
  const std::string task3 = std::string(FUNNELRAS_EXAMPLES_DIR) + "/task3.json";
  EXPECT_EQ(Map("threads-1.json", 1, "0/1", 4, task3), Map("threads-3.json", 3, "0/1", 4, task3));
}

// task3 (random sides): a cell seeded from its place in the shard would show.
TEST(Map, ShardsMergeIntoTheUnshardedFileByteForByte) {
  const std::string task3 = std::string(FUNNELRAS_EXAMPLES_DIR) + "/task3.json";
  const std::string whole = Map("whole.json", 2, "0/1", 5, task3);
  for (int k = 0; k < 3; ++k) {
    Map("shard-" + std::to_string(k) + ".json", 1, std::to_string(k) + "/3", 5, task3);
  }
  const nlohmann::json shard = nlohmann::json::parse(ReadText(TempDir() / "shard-1.json"));
  EXPECT_EQ(shard["shard"]["index"], 1);
  EXPECT_EQ(shard["cells"].size(), 8u);  // cells 1, 4, …, 22 of 25
  // In any order.
  const Merged merged = Merge({"shard-2.json", "shard-0.json", "shard-1.json"});
  ASSERT_EQ(merged.status, 0) << merged.err;
  EXPECT_EQ(merged.text, whole);
}

TEST(Map, MergeRefusesShardsThatAreNotOneMap) {
  for (int k = 0; k < 2; ++k) Map("half-" + std::to_string(k) + ".json", 1, std::to_string(k) + "/2");
  Map("third-1.json", 1, "1/3");
  Map("other-grid.json", 1, "1/2", 5);
  Map("other-scenario.json", 1, "1/2", 6, std::string(FUNNELRAS_EXAMPLES_DIR) + "/task1.json");

  const Merged missing = Merge({"half-0.json"});
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("missing shards: 1/2"), std::string::npos) << missing.err;

  const Merged twice = Merge({"half-0.json", "half-1.json", "half-1.json"});
  EXPECT_EQ(twice.status, 2);
  EXPECT_NE(twice.err.find("overlapping shards"), std::string::npos) << twice.err;

  const Merged grid = Merge({"half-0.json", "other-grid.json"});
  EXPECT_EQ(grid.status, 2);
  EXPECT_NE(grid.err.find("/grid differs"), std::string::npos) << grid.err;

  const Merged scenario = Merge({"half-0.json", "other-scenario.json"});
  EXPECT_EQ(scenario.status, 2);
  EXPECT_NE(scenario.err.find("/scenario differs"), std::string::npos) << scenario.err;

  const Merged counts = Merge({"half-0.json", "third-1.json"});
  EXPECT_EQ(counts.status, 2);
  EXPECT_NE(counts.err.find("/shard/count"), std::string::npos) << counts.err;
}

TEST(Map, AStoppedSweepKeepsTheCellsDoneAndMarksTheRestNotAttempted) {
  const Problem problem = codec::ProblemFromJson(http_test::PaperFig());
  const MapGrid grid = MakeGrid(problem, 20, 0, 1);
  std::atomic<bool> cancel{false};
  SweepOptions options;
  options.threads = 2;
  // Only the cancel may stop a cell: under ASan a cell can outlast the default 250 ms budget
  // and be `stopped` by it (CI saw one).
  options.cell_budget = std::chrono::milliseconds(60000);
  options.cancel = &cancel;
  options.progress_period = std::chrono::milliseconds(1);
  options.on_progress = [&cancel](std::size_t done, std::size_t) {
    if (done > 0) cancel.store(true);
  };
  const std::vector<MapCell> cells = Sweep(problem, grid, options);
  ASSERT_EQ(cells.size(), 400u);
  std::size_t done = 0;
  for (const MapCell& cell : cells) {
    if (cell.status != RunStatus::kNotAttempted) ++done;
    EXPECT_NE(cell.status, RunStatus::kStopped);
  }
  EXPECT_GT(done, 0u);
  EXPECT_LT(done, 400u);
}

TEST(Map, BadComponentsAndShardsNameTheFlag) {
  MapArgs args;
  args.scenario_path = http_test::kPaperFigPath;
  args.grid = 2;
  args.components = "0,2";
  std::ostringstream out, err;
  EXPECT_EQ(RunMap(args, out, err), 2);
  EXPECT_NE(err.str().find("--components"), std::string::npos) << err.str();
  // A shard index counts from 0, so K/K is past the end (CLI11 names the flag).
  const char* argv[] = {"funnelras", "map", http_test::kPaperFigPath.c_str(), "--grid", "2", "--shard", "3/3"};
  EXPECT_EQ(Main(7, argv), 2);
}

TEST(Map, CellSeedsDifferByCell) {
  EXPECT_NE(CellSeed(1, 0), CellSeed(1, 1));
  EXPECT_NE(CellSeed(1, 0), CellSeed(2, 0));
  EXPECT_EQ(CellSeed(7, 12), CellSeed(7, 12));
}

// The server's map jobs, against a server of the examples.
class MapJobTest : public ::testing::Test {
 protected:
  httplib::Result Post(const std::string& path, const nlohmann::json& body) {
    return server_.Post(path, body);
  }
  nlohmann::json Get(const std::string& path, int status = 200) {
    return server_.Get(path, status);
  }
  // Posts a map of paper-fig; the job as the 202 describes it.
  nlohmann::json Start(int grid, int cell_budget_ms = 2000) {
    return server_.Start("/api/v1/map", {{"scenario", http_test::PaperFig()},
                                         {"grid", grid},
                                         {"cell_budget_ms", cell_budget_ms}});
  }
  nlohmann::json Finish(const nlohmann::json& job) { return server_.Finish(job); }

  http_test::JobServer server_;
};

// The job's result is the document the command line writes for the same map, byte for byte.
TEST_F(MapJobTest, ItsResultIsTheCommandLinesMap) {
  const nlohmann::json job = Start(5);
  EXPECT_EQ(job["kind"], "map");
  EXPECT_EQ(job["total"], 25);
  const nlohmann::json state = Finish(job);
  ASSERT_EQ(state["state"], "done") << state.dump();
  EXPECT_EQ(state["done"], 25);
  const std::string result = server_.ResultText(state);

  MapArgs args;
  args.scenario_path = http_test::kPaperFigPath;
  args.grid = 5;
  args.threads = 2;
  args.cell_budget_ms = 2000;
  args.quiet = true;
  args.output_path = (TempDir() / "cli.json").string();
  std::ostringstream out, err;
  ASSERT_EQ(RunMap(args, out, err), 0) << err.str();
  EXPECT_EQ(result, ReadText(*args.output_path));
}

// A cancelled running job keeps its cells done; a cancelled queued one never starts, and has
// no result to fetch. Unknown jobs are 404s, a result asked too early a 409.
TEST_F(MapJobTest, CancelKeepsWhatIsDoneAndAQueuedJobNeverStarts) {
  const nlohmann::json running = Start(100);
  const nlohmann::json queued = Start(100);
  ASSERT_TRUE(http_test::WaitFor([&] { return Get(running["url"].get<std::string>())["done"] > 0; }));
  EXPECT_EQ(Get(running["url"].get<std::string>() + "/result", 409)["type"],
            "urn:funnelras:problem:not-finished");
  for (const auto& job : {queued, running}) {
    const auto result = Post(job["url"].get<std::string>() + "/cancel", nlohmann::json::object());
    ASSERT_TRUE(result);
    EXPECT_EQ(result->status, 202) << result->body;
  }
  const nlohmann::json cancelled = Finish(running);
  EXPECT_EQ(cancelled["state"], "cancelled");
  const nlohmann::json map = Get(cancelled["result_url"].get<std::string>());
  EXPECT_GT(map["counts"]["not_attempted"].get<int>(), 0) << map["counts"].dump();
  EXPECT_LT(map["counts"]["not_attempted"].get<int>(), 10000);
  EXPECT_EQ(map["cells"].size(), 10000u);

  const nlohmann::json never = Get(queued["url"].get<std::string>());
  EXPECT_EQ(never["state"], "failed");
  EXPECT_EQ(never["done"], 0);
  EXPECT_EQ(Get(queued["url"].get<std::string>() + "/result", 409)["type"],
            "urn:funnelras:problem:job-failed");
  EXPECT_EQ(Get("/api/v1/jobs/no-such-job", 404)["type"], "urn:funnelras:problem:not-found");
}

// One job runs and four may wait: the sixth is refused with 503 and Retry-After.
TEST_F(MapJobTest, AFullQueueIsA503) {
  std::vector<nlohmann::json> jobs{Start(100)};
  // Only once the first has left the queue for the worker do four more fit in it.
  ASSERT_TRUE(http_test::WaitFor(
      [&] { return Get(jobs[0]["url"].get<std::string>())["state"] == "running"; }));
  for (int k = 0; k < 4; ++k) jobs.push_back(Start(100));
  const auto refused = Post("/api/v1/map", {{"scenario", http_test::PaperFig()}, {"grid", 2}});
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 503) << refused->body;
  EXPECT_FALSE(refused->get_header_value("Retry-After").empty());
  EXPECT_EQ(Get("/api/v1/health")["load"]["jobs"]["refused"], 1);
  for (const auto& job : jobs) Post(job["url"].get<std::string>() + "/cancel", nlohmann::json::object());
}

// A bad body names each bad field; a bad scenario names its field under /scenario.
TEST_F(MapJobTest, BadRequestsNameTheField) {
  using Pointers = std::vector<std::string>;
  nlohmann::json body = {{"scenario", http_test::PaperFig()}, {"grid", 101}, {"extra", 1}};
  EXPECT_EQ(server_.ErrorPointers("/api/v1/map", body), (Pointers{"/extra", "/grid"}));
  body = {{"scenario", http_test::PaperFig()}, {"grid", 4}, {"components", {0, 0}}};
  EXPECT_EQ(server_.ErrorPointers("/api/v1/map", body), (Pointers{"/components"}));
  body = {{"scenario", http_test::PaperFig()}, {"grid", 4}, {"components", {0, 2}}};
  EXPECT_EQ(server_.ErrorPointers("/api/v1/map", body), (Pointers{"/components/1"}));
  body = {{"scenario", http_test::PaperFig()}, {"grid", 4}};
  body["scenario"]["params"]["controller"]["gain"] = -1;
  EXPECT_EQ(server_.ErrorPointers("/api/v1/map", body), (Pointers{"/scenario/params/controller/gain"}));
  EXPECT_EQ(server_.ErrorPointers("/api/v1/map", {{"grid", 4}}), (Pointers{"/scenario"}));
}

// A job taken off the queue while every CPU slot is busy waits for one; cancelled then, it ends
// failed, never run, with nothing to fetch (not an empty result).
TEST(JobStore, AJobCancelledWhileWaitingForASlotNeverRuns) {
  http::CpuSlots cpu(1, std::chrono::milliseconds(20));
  std::optional<http::CpuSlots::Lease> held = cpu.Acquire();
  ASSERT_TRUE(held);
  http::JobStore jobs(cpu);
  std::atomic<bool> ran{false};
  const auto id = jobs.Submit("map", 1, [&ran](http::JobControl&) {
    ran.store(true);
    return std::string("{}");
  });
  ASSERT_TRUE(id);
  ASSERT_TRUE(http_test::WaitFor([&] { return (*jobs.Status(*id))["state"] == "running"; }));
  ASSERT_TRUE(jobs.Cancel(*id));
  ASSERT_TRUE(http_test::WaitFor([&] { return (*jobs.Status(*id))["state"] == "failed"; }));
  EXPECT_EQ((*jobs.Status(*id))["error"], "cancelled before it started");
  std::string text;
  EXPECT_EQ(jobs.Result(*id, &text), http::JobStore::Fetch::kFailed);
  EXPECT_FALSE(ran.load());
  held.reset();
  jobs.Stop();
}

}  // namespace
}  // namespace funnelras::cli
