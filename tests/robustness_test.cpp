// The robustness study: the perturbed closed loop against the synthesizer's own run, the
// Wilson interval against values computed independently, determinism across thread counts,
// shards merged byte for byte, the replay of a run from its seed, and the command's errors.

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "app.h"
#include "funnelras/codec.h"
#include "funnelras/robustness.h"
#include "funnelras/robustness_study.h"
#include "funnelras/statistics.h"
#include "funnelras/synthesize.h"
#include "merge_command.h"
#include "robustness_command.h"
#include "server_util.h"

namespace funnelras::cli {
namespace {

using http_test::ReadText;
using sweep::RunStudy;
using sweep::StartsFromSynthesis;
using sweep::StudyOptions;
using sweep::StudyRun;
using sweep::StudyStart;


std::filesystem::path RobustnessDir() { return http_test::TestDir("funnelras-robustness-test"); }

// The arguments of a small study of paper-fig with every kind of perturbation, written to
// `name` in the test's directory.
RobustnessArgs SmallStudy(const std::string& name, int threads, const std::string& shard = "0/1") {
  RobustnessArgs args;
  args.scenario_path = http_test::kPaperFigPath;
  args.runs = 6;
  args.seed = 7;
  args.disturbance = 0.1;
  args.noise = 0.002;
  args.gain_error = 0.2;
  args.start_error = 0.05;
  args.threads = threads;
  args.shard = shard;
  args.quiet = true;
  args.output_path = (RobustnessDir() / name).string();
  return args;
}

std::string Study(const RobustnessArgs& args) {
  std::ostringstream out, err;
  EXPECT_EQ(RunRobustness(args, out, err), 0) << err.str();
  return ReadText(*args.output_path);
}

TEST(Robustness, WithoutPerturbationTheRunReproducesTheSynthesizersVerdictAndReachTime) {
  const Problem problem = codec::ProblemFromJson(http_test::PaperFig());
  const SynthesisResult result = Synthesize(problem);
  int compared = 0;
  for (const RunResult& run : result.runs) {
    if (run.status != RunStatus::kSuccess) continue;
    const AdaptiveFunnel funnel = BuildFunnel(problem, run.circumvents);
    const Perturbations none;
    const PerturbationDraw draw = DrawPerturbation(problem, run.start, none, 1);
    const PerturbedRun perturbed = SimulatePerturbed(problem, funnel, none, draw);
    ASSERT_TRUE(perturbed.success) << perturbed.reason;
    EXPECT_TRUE(perturbed.certified);
    // To the horizon the same: it stays in the target, and its reach time does not move.
    PerturbedOptions to_horizon;
    to_horizon.stop_when_certified = false;
    const PerturbedRun whole = SimulatePerturbed(problem, funnel, none, draw, to_horizon);
    ASSERT_TRUE(whole.success) << whole.reason;
    EXPECT_EQ(whole.end_time, problem.scenario().params.algorithm.horizon);
    EXPECT_EQ(whole.reach_time, perturbed.reach_time);
    ASSERT_TRUE(run.metrics.reach_time && perturbed.reach_time);
    // Sampled at the steps (at most 0.02 s apart) rather than at the crossing.
    EXPECT_NEAR(*perturbed.reach_time, *run.metrics.reach_time, 0.03);
    ASSERT_TRUE(run.metrics.min_clearance && perturbed.min_clearance);
    // The synthesizer's clearance is a lower bound over the continuous path; the samples' can
    // only lie above it, by little.
    EXPECT_GE(*perturbed.min_clearance, *run.metrics.min_clearance - 1e-3);
    EXPECT_LE(*perturbed.min_clearance, *run.metrics.min_clearance + 0.02);
    ++compared;
  }
  EXPECT_EQ(compared, 3);
}

TEST(Robustness, WilsonIntervalMatchesValuesComputedIndependently) {
  // Python's standard library: z = NormalDist().inv_cdf(0.975), then the formula in
  // statistics.h, for each (successes, trials).
  EXPECT_NEAR(kZ95, 1.9599639845400536, 1e-15);
  struct Case {
    std::size_t successes, trials;
    double lower, upper;
  };
  for (const Case& c : {Case{0, 10, 0.0, 0.27753279986288915},
                        Case{10, 10, 0.7224672001371109, 1.0},
                        Case{7, 10, 0.39677814746114537, 0.8922087325936989},
                        Case{987, 1000, 0.9778855576244203, 0.9923871796106489},
                        Case{1, 3, 0.06149194472039632, 0.7923403991979523}}) {
    const Interval interval = Wilson95(c.successes, c.trials);
    EXPECT_NEAR(interval.lower, c.lower, 1e-12) << c.successes << "/" << c.trials;
    EXPECT_NEAR(interval.upper, c.upper, 1e-12) << c.successes << "/" << c.trials;
  }
  const Interval none = Wilson95(0, 0);
  EXPECT_EQ(none.lower, 0.0);
  EXPECT_EQ(none.upper, 1.0);
}

TEST(Robustness, QuantilesAndHistogramMatchPythonsInclusiveMethod) {
  // statistics.quantiles([3, 1, 4, 1.5, 9, 2.6], n=4, method="inclusive") = [1.775, 2.8, 3.75].
  const std::vector<double> sorted = {1.0, 1.5, 2.6, 3.0, 4.0, 9.0};
  EXPECT_NEAR(Quantile(sorted, 0.25), 1.775, 1e-12);
  EXPECT_NEAR(Quantile(sorted, 0.5), 2.8, 1e-12);
  EXPECT_NEAR(Quantile(sorted, 0.75), 3.75, 1e-12);
  EXPECT_NEAR(Quantile(sorted, 0.05), 1.125, 1e-12);
  EXPECT_EQ(Quantile(sorted, 1.0), 9.0);
  const Histogram histogram = MakeHistogram(sorted, 4);  // bins of 2 from 1 to 9
  EXPECT_EQ(histogram.edges, (std::vector<double>{1.0, 3.0, 5.0, 7.0, 9.0}));
  EXPECT_EQ(histogram.counts, (std::vector<std::size_t>{3, 2, 0, 1}));
}

TEST(Robustness, TheSameBytesWhateverTheThreadCount) {
  const std::string one = Study(SmallStudy("one.json", 1));
  const std::string two = Study(SmallStudy("two.json", 2));
  EXPECT_EQ(one, two);
  const nlohmann::json study = nlohmann::json::parse(one);
  EXPECT_EQ(study["format"], "funnel-ras-robustness/1");
  EXPECT_EQ(study["runs"].size(), 18u);
  EXPECT_EQ(study["starts"][0]["summary"]["attempted"], 6);
}

TEST(Robustness, ShardsMergeIntoTheUnshardedFileByteForByte) {
  const std::string whole = Study(SmallStudy("whole.json", 2));
  MergeArgs merge;
  for (const char* shard : {"2/3", "0/3", "1/3"}) {
    const RobustnessArgs args = SmallStudy(std::string("shard-") + shard[0] + ".json", 1, shard);
    Study(args);
    merge.shard_paths.push_back(*args.output_path);
  }
  merge.output_path = (RobustnessDir() / "merged.json").string();
  std::ostringstream out, err;
  ASSERT_EQ(RunMerge(merge, out, err), 0) << err.str();
  EXPECT_EQ(ReadText(*merge.output_path), whole);

  // A shard of another study (another seed) is refused, naming the field.
  RobustnessArgs other = SmallStudy("other.json", 1, "1/3");
  other.seed = 8;
  Study(other);
  merge.shard_paths[2] = *other.output_path;
  std::ostringstream out2, err2;
  EXPECT_EQ(RunMerge(merge, out2, err2), 2);
  EXPECT_NE(err2.str().find("/study"), std::string::npos) << err2.str();
}

TEST(Robustness, TheWorstRunReplaysFromItsSeed) {
  const nlohmann::json study = nlohmann::json::parse(Study(SmallStudy("study.json", 2)));
  const nlohmann::json& worst = study["starts"][1]["summary"]["worst"];
  ASSERT_TRUE(worst.is_object());
  const std::string seed = worst["seed"];
  const std::string start = std::to_string(worst["start"].get<int>());
  const std::string path = (RobustnessDir() / "replay.json").string();
  const char* argv[] = {"funnelras", "robustness", http_test::kPaperFigPath.c_str(), "--disturbance", "0.1",
                        "--noise", "0.002", "--gain-error", "0.2", "--start-error", "0.05",
                        "--replay", seed.c_str(), "--start", start.c_str(), "-o", path.c_str()};
  ASSERT_EQ(Main(17, argv), 0);
  const nlohmann::json replay = nlohmann::json::parse(ReadText(path));
  for (const char* key : {"seed", "status", "end_time", "clearance", "max_input", "initial"}) {
    EXPECT_EQ(replay["replay"][key], worst[key]) << key;
  }
  EXPECT_GT(replay["trajectory"].size(), 100u);
}

// The failures of `runs` by kind; every failure has a reason.
std::map<RobustFailure, int> Failures(const std::vector<StudyRun>& runs) {
  std::map<RobustFailure, int> kinds;
  for (const StudyRun& run : runs) {
    EXPECT_TRUE(run.attempted);
    if (run.result.success) continue;
    ++kinds[run.result.failure];
    EXPECT_FALSE(run.result.reason.empty());
  }
  return kinds;
}

TEST(Robustness, ALargeDisturbanceOrNoiseMakesRunsFailWithAReason) {
  const Problem problem = codec::ProblemFromJson(http_test::PaperFig());
  const std::vector<StudyStart> starts = StartsFromSynthesis(problem, Synthesize(problem));
  StudyOptions options;
  options.runs = 4;
  options.threads = 2;
  // |d| <= 5 pushes the robot into an obstacle where the funnel, wide early on, still allows
  // it (the circumvents guard only the windows the nominal path was in the obstacles).
  options.perturbations.disturbance = 5.0;
  const std::map<RobustFailure, int> pushed = Failures(RunStudy(problem, starts, options));
  EXPECT_GT(pushed.count(RobustFailure::kCollision), 0u);
  // Noise beyond the funnel's final half-width puts the measured state outside it.
  options.perturbations.disturbance = 0.0;
  options.perturbations.noise = 0.05;
  const std::map<RobustFailure, int> noisy = Failures(RunStudy(problem, starts, options));
  EXPECT_GT(noisy.count(RobustFailure::kLeftFunnel), 0u);
}

TEST(Robustness, AStoppedStudyKeepsTheRunsDoneAndMarksTheRestNotAttempted) {
  const Problem problem = codec::ProblemFromJson(http_test::PaperFig());
  const std::vector<StudyStart> starts = StartsFromSynthesis(problem, Synthesize(problem));
  std::atomic<bool> cancel{false};
  StudyOptions options;
  options.runs = 200;
  options.threads = 2;
  options.cancel = &cancel;
  options.progress_period = std::chrono::milliseconds(1);
  options.on_progress = [&cancel](std::size_t done, std::size_t) {
    if (done > 0) cancel.store(true);
  };
  const std::vector<StudyRun> runs = RunStudy(problem, starts, options);
  ASSERT_EQ(runs.size(), 600u);
  std::size_t done = 0;
  for (const StudyRun& run : runs) done += run.attempted ? 1 : 0;
  EXPECT_GT(done, 0u);
  EXPECT_LT(done, 600u);
}

TEST(Robustness, BadArgumentsNameTheFlag) {
  const auto run = [](std::vector<const char*> words, const std::string& expected) {
    words.insert(words.begin(), {"funnelras", "robustness", http_test::kPaperFigPath.c_str()});
    testing::internal::CaptureStderr();
    const int status = Main(static_cast<int>(words.size()), words.data());
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_EQ(status, 2) << err;
    EXPECT_NE(err.find(expected), std::string::npos) << err;
  };
  run({}, "--runs");
  run({"--runs", "0"}, "--runs");
  run({"--runs", "10", "--gain-error", "1"}, "--gain-error");
  run({"--runs", "10", "--noise", "-0.1"}, "--noise");
  run({"--runs", "10", "--shard", "2/2"}, "--shard");
  run({"--replay", "12", "--start", "3"}, "--start");
  run({"--runs", "10", "--result", "/nonexistent/r.json"}, "--result");
}

TEST(Robustness, RunSeedsDifferByStartAndRun) {
  EXPECT_NE(RunSeed(1, 0, 0), RunSeed(1, 0, 1));
  EXPECT_NE(RunSeed(1, 0, 1), RunSeed(1, 1, 0));
  EXPECT_NE(RunSeed(1, 0, 0), RunSeed(2, 0, 0));
  EXPECT_EQ(RunSeed(7, 2, 12), RunSeed(7, 2, 12));
}

// The body of the job SmallStudy's study is on the command line.
nlohmann::json SmallStudyBody() {
  return {{"scenario", http_test::PaperFig()},
          {"runs", 6},
          {"seed", 7},
          {"perturbations",
           {{"disturbance", 0.1}, {"noise", 0.002}, {"gain_error", 0.2}, {"start_error", 0.05}}}};
}

// The job's study is the command line's, byte for byte, and so is the replay of its worst run;
// given a result, both read the controllers from it.
TEST(RobustnessJob, ItsStudyAndReplayAreTheCommandLines) {
  const http_test::JobServer server;
  const std::string cli = Study(SmallStudy("cli.json", 2));
  const nlohmann::json job = server.Start("/api/v1/robustness", SmallStudyBody());
  EXPECT_EQ(job["kind"], "robustness");
  EXPECT_EQ(job["total"], 18);
  const nlohmann::json state = server.Finish(job);
  ASSERT_EQ(state["state"], "done") << state.dump();
  EXPECT_EQ(state["done"], 18);
  ASSERT_EQ(server.ResultText(state), cli);

  const nlohmann::json worst = nlohmann::json::parse(cli)["starts"][1]["summary"]["worst"];
  const std::string seed = worst["seed"];
  const std::string replay_path = (RobustnessDir() / "replay.json").string();
  const char* argv[] = {"funnelras", "robustness", http_test::kPaperFigPath.c_str(), "--disturbance", "0.1",
                        "--noise", "0.002", "--gain-error", "0.2", "--start-error", "0.05",
                        "--replay", seed.c_str(), "--start", "1", "-o", replay_path.c_str()};
  ASSERT_EQ(Main(17, argv), 0);
  nlohmann::json body = SmallStudyBody();
  body.erase("runs");
  body.erase("seed");
  body["replay"] = {{"start", 1}, {"seed", seed}};
  const nlohmann::json replay = server.Finish(server.Start("/api/v1/robustness", body));
  ASSERT_EQ(replay["state"], "done") << replay.dump();
  EXPECT_EQ(server.ResultText(replay), ReadText(replay_path));

  // From a result: the CLI's --result and the body's result give the same document.
  const std::string result_path = (RobustnessDir() / "result.json").string();
  const char* synthesize[] = {"funnelras", "synthesize", http_test::kPaperFigPath.c_str(), "-o",
                              result_path.c_str()};
  ASSERT_EQ(Main(5, synthesize), 0);
  RobustnessArgs from_result = SmallStudy("from-result.json", 1);
  from_result.result_path = result_path;
  const std::string cli_from_result = Study(from_result);
  EXPECT_EQ(nlohmann::json::parse(cli_from_result)["controller"]["source"], "result");
  body = SmallStudyBody();
  body["result"] = nlohmann::json::parse(ReadText(result_path));
  EXPECT_EQ(server.ResultText(server.Finish(server.Start("/api/v1/robustness", body))),
            cli_from_result);
}

// Each bad field is named; a replay of a start without a controller fails saying why.
TEST(RobustnessJob, BadRequestsNameTheField) {
  const http_test::JobServer server;
  const auto pointers = [&server](const nlohmann::json& body) {
    return server.ErrorPointers("/api/v1/robustness", body);
  };
  using Pointers = std::vector<std::string>;
  nlohmann::json body = SmallStudyBody();
  body["runs"] = 10001;
  body["seed"] = "12x";
  body["extra"] = true;
  body["perturbations"]["gain_error"] = 1.0;
  body["perturbations"]["wind"] = 1.0;
  EXPECT_EQ(pointers(body), (Pointers{"/extra", "/perturbations/wind", "/perturbations/gain_error",
                                      "/runs", "/seed"}));
  body = SmallStudyBody();
  body.erase("runs");
  EXPECT_EQ(pointers(body), (Pointers{"/runs"}));
  body["replay"] = {{"start", 3}, {"seed", "1"}};
  EXPECT_EQ(pointers(body), (Pointers{"/replay/start"}));
  body = SmallStudyBody();
  body["runs"] = 10000;
  for (int k = 0; k < 2; ++k) body["scenario"]["starts"].push_back(body["scenario"]["starts"][0]);
  EXPECT_EQ(pointers(body), (Pointers{"/runs"}));  // 5 starts × 10,000 runs
  body = SmallStudyBody();
  body["scenario"]["params"]["controller"]["gain"] = -1;
  EXPECT_EQ(pointers(body), (Pointers{"/scenario/params/controller/gain"}));
  body = SmallStudyBody();
  body["result"] = {{"runs", nlohmann::json::array()}};
  EXPECT_EQ(pointers(body), (Pointers{"/result/runs"}));

  // A start whose run did not succeed has no controller: its replay fails, saying so.
  const std::string result_path = (RobustnessDir() / "result.json").string();
  const char* synthesize[] = {"funnelras", "synthesize", http_test::kPaperFigPath.c_str(), "-o",
                              result_path.c_str()};
  ASSERT_EQ(Main(5, synthesize), 0);
  body = SmallStudyBody();
  body.erase("runs");
  body["result"] = nlohmann::json::parse(ReadText(result_path));
  body["result"]["runs"][1]["status"] = "failed";
  body["replay"] = {{"start", 1}, {"seed", 5}};
  const nlohmann::json failed = server.Finish(server.Start("/api/v1/robustness", body));
  EXPECT_EQ(failed["state"], "failed");
  EXPECT_NE(failed.value("error", "").find("start 1 cannot be replayed: its run is failed"),
            std::string::npos)
      << failed.dump();
}

}  // namespace
}  // namespace funnelras::cli
