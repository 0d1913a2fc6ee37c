// The examples end to end: each file decodes to the scenario the engine's tests build in code,
// synthesizes, and encodes; and the `funnelras` executable does the same from the shell.

#include <gtest/gtest.h>
#include <unistd.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <tuple>

#include "funnelras/codec.h"
#include "funnelras/verify.h"
#include "test_util.h"

namespace funnelras::codec {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in) << "cannot open " << path;
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

fs::path Example(const std::string& name) {
  return fs::path(FUNNELRAS_EXAMPLES_DIR) / (name + ".json");
}

json LoadExample(const std::string& name) { return ParseJson(ReadFile(Example(name))); }

// The scenarios the engine's tests build in code, by example name.
std::map<std::string, Scenario> InCode() {
  return {{"paper-fig", testing::PaperFig()},
          {"task1", testing::Task1()},
          {"task1-paper-mu", testing::Task1PaperMu()},
          {"task2", testing::Task2()},
          {"task3", testing::Task3()}};
}

TEST(Examples, EveryFileIsKnown) {
  const auto known = InCode();
  int files = 0;
  for (const auto& entry : fs::directory_iterator(FUNNELRAS_EXAMPLES_DIR)) {
    if (entry.path().extension() != ".json") continue;
    ++files;
    EXPECT_TRUE(known.count(entry.path().stem().string()))
        << entry.path() << " has no test: add it to InCode()";
  }
  EXPECT_EQ(files, static_cast<int>(known.size()));
}

TEST(Examples, FilesMatchTheScenariosBuiltInCode) {
  for (const auto& [name, scenario] : InCode()) {
    json file = LoadExample(name);
    json code = ScenarioToJson(scenario);
    // The files explain themselves; the code has no prose.
    file.erase("description");
    code.erase("description");
    EXPECT_EQ(file, code) << name << "\n" << json::diff(code, file).dump(2);
  }
}

TEST(Examples, PaperMuIsRefusedAtMu) {
  try {
    ScenarioFromJson(LoadExample("task1-paper-mu"));
    FAIL() << "task1-paper-mu was accepted";
  } catch (const ScenarioError& e) {
    bool at_mu = false;
    for (const auto& error : e.errors()) at_mu |= error.pointer == "/params/adaptation/mu";
    EXPECT_TRUE(at_mu) << e.what();
  }
}

// Synthesizes an example, checks the encoded result, and returns it.
SynthesisResult SynthesizeExample(const std::string& name, Scenario* scenario) {
  *scenario = ScenarioFromJson(LoadExample(name));
  SynthesisResult result = Synthesize(*scenario);
  EXPECT_EQ(result.runs.size(), scenario->starts.size()) << name;
  const json encoded = ResultToJson(*scenario, result);
  const std::string text = encoded.dump();
  EXPECT_EQ(text.find("NaN"), std::string::npos) << name;
  EXPECT_EQ(text.find("Infinity"), std::string::npos) << name;
  // What the codec wrote parses back as the result format.
  const json reparsed = json::parse(text);
  EXPECT_EQ(reparsed["format"], kResultFormat);
  EXPECT_EQ(reparsed["runs"].size(), result.runs.size());
  for (const auto& run : reparsed["runs"]) {
    EXPECT_EQ(run["trajectory"]["t"].size(), run["trajectory"]["x"].size());
    EXPECT_EQ(run["funnel"]["t"], run["trajectory"]["t"]);
  }
  return result;
}

void ExpectAllSucceed(const std::string& name) {
  Scenario scenario;
  const SynthesisResult result = SynthesizeExample(name, &scenario);
  for (std::size_t k = 0; k < result.runs.size(); ++k) {
    const RunResult& run = result.runs[k];
    EXPECT_EQ(run.status, RunStatus::kSuccess)
        << name << " run " << k << ": " << ToString(run.status) << ": " << run.reason;
    if (run.status != RunStatus::kSuccess) continue;
    // A success must also hold for the independent verifier.
    const Verification check = Verify(Problem::Make(scenario), run);
    EXPECT_TRUE(check.ok()) << name << " run " << k << ": "
                            << (check.violations.empty() ? "" : check.violations.front());
    EXPECT_TRUE(run.metrics.reach_time.has_value()) << name << " run " << k;
  }
}

TEST(Examples, PaperFigSucceeds) { ExpectAllSucceed("paper-fig"); }
TEST(Examples, Task1Succeeds) { ExpectAllSucceed("task1"); }
TEST(Examples, Task2Succeeds) { ExpectAllSucceed("task2"); }

TEST(Examples, Task3EncodesWhateverTheOutcome) {
  Scenario scenario;
  const SynthesisResult result = SynthesizeExample("task3", &scenario);
  for (const auto& run : result.runs) {
    EXPECT_TRUE(run.status == RunStatus::kSuccess || run.status == RunStatus::kFailed)
        << ToString(run.status) << ": " << run.reason;
    if (run.status == RunStatus::kFailed) {
      EXPECT_FALSE(run.reason.empty());
    }
  }
}

// ---- the executable ----

struct Outcome {
  int status = -1;
  std::string err;
};

std::string Quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Runs `funnelras ARGS` through the shell, standard error captured (in a file of this process's
// own: CTest runs the tests of one binary as processes side by side, and two that shared
// "funnelras-version.err" once removed each other's).
Outcome RunCli(const std::string& args, const std::string& tag) {
  const std::string err_path = ::testing::TempDir() + "funnelras-" + tag + "-" +
                               std::to_string(getpid()) + ".err";
  const std::string command =
      Quote(FUNNELRAS_CLI) + " " + args + " 2> " + Quote(err_path) + " < /dev/null";
  const int raw = std::system(command.c_str());
  Outcome outcome;
  outcome.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  outcome.err = ReadFile(err_path);
  std::remove(err_path.c_str());
  return outcome;
}

TEST(Cli, SynthesizesTask1ToAFile) {
  const std::string out_path = ::testing::TempDir() + "funnelras-task1-result.json";
  std::remove(out_path.c_str());
  const Outcome outcome =
      RunCli("synthesize " + Quote(Example("task1").string()) + " -o " + Quote(out_path), "task1");
  EXPECT_EQ(outcome.status, 0) << outcome.err;
  EXPECT_NE(outcome.err.find("run 0: success"), std::string::npos) << outcome.err;
  const json result = json::parse(ReadFile(out_path));
  EXPECT_EQ(result["format"], "funnel-ras-result/1");
  EXPECT_EQ(result["name"], "task1");
  ASSERT_EQ(result["runs"].size(), 1u);
  EXPECT_EQ(result["runs"][0]["status"], "success");
  std::remove(out_path.c_str());
}

TEST(Cli, WritesToStandardOutputQuietly) {
  const std::string out_path = ::testing::TempDir() + "funnelras-task2-stdout.json";
  const Outcome outcome = RunCli("synthesize --quiet --max-samples 200 " +
                                     Quote(Example("task2").string()) + " > " + Quote(out_path),
                                 "task2");
  EXPECT_EQ(outcome.status, 0) << outcome.err;
  EXPECT_EQ(outcome.err, "");
  const json result = json::parse(ReadFile(out_path));
  EXPECT_EQ(result["format"], "funnel-ras-result/1");
  EXPECT_LE(result["runs"][0]["trajectory"]["t"].size(), 200u);
  std::remove(out_path.c_str());
}

// A guided run's controller from a result file: the same header as from the synthesis, and the
// summary counts the legs and their circumvents (a hand-made chain whose legs have some).
TEST(Cli, ExportsAGuidedResultsChain) {
  const std::string dir = ::testing::TempDir() + "funnelras-chain-" + std::to_string(getpid());
  fs::create_directories(dir);
  json maze = ParseJson(ReadFile(fs::path(FUNNELRAS_EXAMPLES_DIR).parent_path() / "bench" /
                                 "maze-15.json"));
  maze["params"]["algorithm"]["strategy"] = "guided";
  std::ofstream(dir + "/maze.json") << maze.dump();
  const std::string scenario = Quote(dir + "/maze.json");
  ASSERT_EQ(RunCli("synthesize -q " + scenario + " -o " + Quote(dir + "/result.json"), "chain-s").status, 0);
  const Outcome direct = RunCli("export -q " + scenario + " -o " + Quote(dir + "/direct.h"), "chain-d");
  ASSERT_EQ(direct.status, 0) << direct.err;
  const Outcome read = RunCli("export " + scenario + " --result " + Quote(dir + "/result.json") +
                                  " -o " + Quote(dir + "/read.h"),
                              "chain-r");
  ASSERT_EQ(read.status, 0) << read.err;
  EXPECT_TRUE(ReadFile(dir + "/read.h") == ReadFile(dir + "/direct.h"));
  EXPECT_NE(read.err.find(" legs, 0 circumvent(s) in all, "), std::string::npos) << read.err;

  std::vector<Box> targets;
  const Scenario chain = testing::Task1Chain(&targets);
  const SynthesisResult result = testing::HandChain(chain, targets);
  ASSERT_EQ(result.runs[0].status, RunStatus::kSuccess) << result.runs[0].reason;
  std::ofstream(dir + "/chain.json") << ScenarioToJson(chain).dump();
  std::ofstream(dir + "/chain-result.json") << WriteResultJson(chain, result);
  const Outcome legs = RunCli("export " + Quote(dir + "/chain.json") + " --result " +
                                  Quote(dir + "/chain-result.json") + " -o " + Quote(dir + "/chain.h"),
                              "chain-c");
  ASSERT_EQ(legs.status, 0) << legs.err;
  std::string expected = ", 3 legs, ";
  std::size_t all = 0;
  std::string each;
  for (std::size_t k = 0; k < 3; ++k) {
    const std::size_t count = result.runs[0].legs[k].circumvents.size();
    all += count;
    each += (k == 0 ? " (" : ", ") + std::string("leg ") + std::to_string(k) + ": " + std::to_string(count);
  }
  expected += std::to_string(all) + " circumvent(s) in all" + each + "), ";
  EXPECT_NE(legs.err.find(expected), std::string::npos) << legs.err << "\nexpected " << expected;
  fs::remove_all(dir);
}

TEST(Cli, InvalidScenarioNamesTheField) {
  const std::string path = Example("task1-paper-mu").string();
  const Outcome outcome = RunCli("synthesize " + Quote(path), "paper-mu");
  EXPECT_EQ(outcome.status, 2);
  EXPECT_NE(outcome.err.find(path + ": /params/adaptation/mu: "), std::string::npos) << outcome.err;
}

TEST(Cli, MissingFileIsAnError) {
  const std::string path = ::testing::TempDir() + "no-such-scenario.json";
  const Outcome outcome = RunCli("synthesize " + Quote(path), "missing");
  EXPECT_EQ(outcome.status, 2);
  EXPECT_NE(outcome.err.find(path), std::string::npos) << outcome.err;
}

TEST(Cli, SyntaxErrorIsAnError) {
  const std::string path = ::testing::TempDir() + "funnelras-broken.json";
  std::ofstream(path) << "{\"model\": }";
  const Outcome outcome = RunCli("synthesize " + Quote(path), "broken");
  EXPECT_EQ(outcome.status, 2);
  EXPECT_NE(outcome.err.find("byte"), std::string::npos) << outcome.err;
  std::remove(path.c_str());
}

TEST(Cli, UsageErrors) {
  EXPECT_EQ(RunCli("", "none").status, 2);
  EXPECT_EQ(RunCli("frobnicate", "unknown").status, 2);
  EXPECT_EQ(RunCli("synthesize", "no-file").status, 2);
  EXPECT_EQ(
      RunCli("synthesize --max-samples x " + Quote(Example("task1").string()), "bad-n").status, 2);
  EXPECT_EQ(RunCli("synthesize --colour " + Quote(Example("task1").string()), "bad-flag").status,
            2);
}

// paper-fig with its first start walled in and the paper's rule given work without end: the
// run budget stops T1 alone, each run's line is printed as it ends, and T2 and T3 still run.
// The budget is far above what T2 and T3 need even under a sanitizer on a loaded machine
// (300 ms was not: CI saw T2 stopped).
TEST(Cli, ARunBudgetStopsTheHopelessStartAndTheOthersStillRun) {
  json sc = json::parse(ReadFile(Example("paper-fig").string()));
  sc["params"]["algorithm"]["max_iterations"] = 200;
  sc["params"]["algorithm"]["restarts"] = 1000000;
  for (const auto& [id, lower, upper] :
       {std::tuple{"cage-n", json{0.0, 1.2}, json{1.3, 1.3}},
        std::tuple{"cage-e", json{1.2, 0.0}, json{1.3, 1.3}}}) {
    sc["obstacles"].push_back({{"id", id}, {"shape", "box"}, {"lower", lower}, {"upper", upper}});
  }
  const std::string path = ::testing::TempDir() + "funnelras-caged-start.json";
  std::ofstream(path) << sc.dump();
  const Outcome outcome =
      RunCli("synthesize --run-budget-ms 2000 -o /dev/null " + Quote(path), "run-budget");
  EXPECT_EQ(outcome.status, 1) << outcome.err;
  const auto line0 = outcome.err.find("run 0: failed");
  const auto line1 = outcome.err.find("run 1: success");
  const auto line2 = outcome.err.find("run 2: success");
  ASSERT_NE(line0, std::string::npos) << outcome.err;
  EXPECT_NE(outcome.err.find("its budget of 2000 ms per start", line0), std::string::npos)
      << outcome.err;
  ASSERT_NE(line1, std::string::npos) << outcome.err;
  ASSERT_NE(line2, std::string::npos) << outcome.err;
  EXPECT_LT(line0, line1);
  EXPECT_LT(line1, line2);
  EXPECT_EQ(RunCli("synthesize --budget-ms 0 " + Quote(path), "zero-budget").status, 2);
  std::remove(path.c_str());
}

// A flag whose value is unusable is a usage error that names the flag and the value.
TEST(Cli, BadFlagValueNamesTheFlag) {
  const Outcome samples = RunCli(
      "synthesize --max-samples 2 " + Quote(Example("task1").string()), "bad-samples");
  EXPECT_EQ(samples.status, 2);
  EXPECT_NE(samples.err.find("--max-samples: "), std::string::npos) << samples.err;
  EXPECT_NE(samples.err.find("\"2\""), std::string::npos) << samples.err;
  const Outcome port = RunCli("serve --port 70000", "bad-port");
  EXPECT_EQ(port.status, 2);
  EXPECT_NE(port.err.find("--port: "), std::string::npos) << port.err;
  EXPECT_NE(port.err.find("65535"), std::string::npos) << port.err;
  const Outcome unknown = RunCli("synthesize --colour " + Quote(Example("task1").string()),
                                 "unknown-flag");
  EXPECT_EQ(unknown.status, 2);
  EXPECT_NE(unknown.err.find("unknown flag \"--colour\""), std::string::npos) << unknown.err;
}

// Runs a shell command and returns its exit status and what it wrote to standard output.
Outcome RunShell(const std::string& command) {
  Outcome outcome;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return outcome;
  char buffer[512];
  while (fgets(buffer, sizeof buffer, pipe) != nullptr) outcome.err += buffer;
  const int raw = pclose(pipe);
  outcome.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return outcome;
}

// `funnelras` loads no HTTP library (they cost every command ~2.5 ms to load and initialise):
// the dynamic loader's own list of the libraries it initialises, for a synthesis.
TEST(Cli, LoadsNoHttpLibrary) {
  const Outcome outcome = RunShell("LD_DEBUG=libs " + Quote(FUNNELRAS_CLI) + " synthesize -q -o /dev/null " +
                                   Quote(Example("task2").string()) + " 2>&1 < /dev/null");
  EXPECT_EQ(outcome.status, 0) << outcome.err;
  ASSERT_NE(outcome.err.find("calling init: "), std::string::npos) << outcome.err;
  ASSERT_NE(outcome.err.find("libstdc++"), std::string::npos) << outcome.err;
  for (const char* library : {"httplib", "libssl", "libcrypto"}) {
    EXPECT_EQ(outcome.err.find(library), std::string::npos) << library << " in\n" << outcome.err;
  }
}

// `funnelras serve` becomes the server program beside it: with it, the server runs (here it
// cannot bind an address outside the range, 3, in its own words); without it, the reason
// names the program.
TEST(Cli, ServeBecomesTheServerProgramBesideIt) {
  const Outcome bind = RunCli("serve --quiet --host 256.0.0.1 --port 1", "serve-bind");
  EXPECT_EQ(bind.status, 3) << bind.err;
  EXPECT_NE(bind.err.find("funnelras serve: cannot bind 256.0.0.1:1"), std::string::npos)
      << bind.err;
  const fs::path alone =
      fs::path(::testing::TempDir()) / ("funnelras-alone-" + std::to_string(getpid()));
  fs::create_directories(alone);
  fs::copy_file(FUNNELRAS_CLI, alone / "funnelras", fs::copy_options::overwrite_existing);
  const Outcome missing =
      RunShell(Quote((alone / "funnelras").string()) +
               " serve --quiet --host 256.0.0.1 --port 1 2>&1 < /dev/null");
  EXPECT_EQ(missing.status, 1) << missing.err;
  EXPECT_NE(missing.err.find("cannot run the server program " +
                             (alone / "funnelras-serve").string()),
            std::string::npos)
      << missing.err;
  fs::remove_all(alone);
}

// The version has one source, project(VERSION) in CMake; the executable reports that.
TEST(Cli, VersionIsTheProjectVersion) {
  const std::string out_path = ::testing::TempDir() + "funnelras-version.txt";
  const Outcome outcome = RunCli("--version > " + Quote(out_path), "version");
  EXPECT_EQ(outcome.status, 0) << outcome.err;
  EXPECT_EQ(ReadFile(out_path), std::string("funnelras ") + FUNNELRAS_PROJECT_VERSION + "\n");
  std::remove(out_path.c_str());
}

#ifndef FUNNELRAS_HAVE_RENDER

TEST(Cli, HelpVersionAndSnapshot) {
  EXPECT_EQ(RunCli("--help > /dev/null", "help").status, 0);
  EXPECT_EQ(RunCli("--version > /dev/null", "version").status, 0);
  const Outcome snapshot = RunCli("snapshot", "snapshot");
  EXPECT_EQ(snapshot.status, 3);
  EXPECT_NE(snapshot.err.find("not built"), std::string::npos) << snapshot.err;
}

#else

TEST(Cli, HelpVersionAndSnapshotUsage) {
  EXPECT_EQ(RunCli("--help > /dev/null", "help").status, 0);
  EXPECT_EQ(RunCli("--version > /dev/null", "version").status, 0);
  const Outcome bare = RunCli("snapshot", "snapshot");
  EXPECT_EQ(bare.status, 2);
  EXPECT_NE(bare.err.find("SCENARIO is required"), std::string::npos) << bare.err;
  const std::string paper = Quote(Example("paper-fig").string());
  const Outcome no_output = RunCli("snapshot " + paper, "snapshot-no-output");
  EXPECT_EQ(no_output.status, 2);
  EXPECT_NE(no_output.err.find("-o"), std::string::npos) << no_output.err;
  const std::string out = Quote(::testing::TempDir() + "funnelras-cli-bad.png");
  const Outcome wide = RunCli("snapshot " + paper + " -o " + out + " --width 5000", "wide");
  EXPECT_EQ(wide.status, 2);
  EXPECT_NE(wide.err.find("--width: width must be"), std::string::npos) << wide.err;
  EXPECT_NE(wide.err.find("4096"), std::string::npos) << wide.err;
  EXPECT_EQ(RunCli("snapshot " + paper + " -o " + out + " --gl glx", "gl").status, 2);
  EXPECT_EQ(RunCli("snapshot " + paper + " -o " + out + " --view front", "view").status, 2);
  const Outcome comps = RunCli("snapshot " + paper + " -o " + out + " --components 0,5", "comps");
  EXPECT_EQ(comps.status, 2);
  EXPECT_NE(comps.err.find("--components"), std::string::npos) << comps.err;
}

bool IsPng(const std::string& path) {
  return ReadFile(path).rfind(std::string("\x89PNG\r\n\x1a\n", 8), 0) == 0;
}

TEST(Cli, SnapshotsAResultAndAFailedScenario) {
  const std::string dir = ::testing::TempDir();
  const std::string result = dir + "funnelras-cli-paper.json";
  const std::string png = dir + "funnelras-cli-paper.png";
  ASSERT_EQ(RunCli("synthesize -q " + Quote(Example("paper-fig").string()) + " -o " +
                       Quote(result), "paper").status, 0);
  const Outcome drawn = RunCli("snapshot " + Quote(Example("paper-fig").string()) + " --result " +
                                   Quote(result) + " -o " + Quote(png) +
                                   " --width 300 --height 200 --view top --run 2",
                               "snapshot-result");
  if (drawn.status == 4) GTEST_SKIP() << "no GL context here: " << drawn.err;
  EXPECT_EQ(drawn.status, 0) << drawn.err;
  EXPECT_NE(drawn.err.find("300x200"), std::string::npos) << drawn.err;
  EXPECT_TRUE(IsPng(png));
  // Synthesis that fails at the iteration cap still draws (the run is drawn as failed).
  json scenario = json::parse(ReadFile(Example("task1").string()));
  scenario["params"]["algorithm"]["max_iterations"] = 1;
  scenario["params"]["algorithm"]["restarts"] = 0;
  const std::string failing = dir + "funnelras-cli-failing.json";
  std::ofstream(failing) << scenario.dump();
  const Outcome failed = RunCli("snapshot " + Quote(failing) + " -o " + Quote(png), "failing");
  EXPECT_EQ(failed.status, 0) << failed.err;
  EXPECT_NE(failed.err.find("run 0: failed"), std::string::npos) << failed.err;
  EXPECT_TRUE(IsPng(png));
  // A result that does not fit the scenario names the field.
  std::ofstream(result) << R"({"runs": [{"status": "success", "trajectory": {"t": [0], "x": [[1]]}}]})";
  const Outcome bad = RunCli("snapshot " + Quote(Example("paper-fig").string()) + " --result " +
                                 Quote(result) + " -o " + Quote(png), "bad-result");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("/runs/0/trajectory/x/0"), std::string::npos) << bad.err;
  std::remove(result.c_str());
  std::remove(png.c_str());
  std::remove(failing.c_str());
}

#endif

}  // namespace
}  // namespace funnelras::codec
