// A guided run's legs and the "no_path" status in the result format: written by both encoders,
// read back, and results written before legs existed still read.
#include <gtest/gtest.h>

#include <string>

#include "funnelras/codec.h"
#include "funnelras/synthesize.h"
#include "test_util.h"

namespace funnelras::codec {
namespace {

using nlohmann::json;
using testing::Vec;

Scenario GuidedTask1() {
  Scenario s = testing::Task1();
  s.params.algorithm.strategy = Strategy::kGuided;
  return s;
}

// GuidedTask1's result, a success of several legs (checked by the caller's ASSERT_GT).
const SynthesisResult& GuidedTask1Result() {
  static const SynthesisResult result = Synthesize(GuidedTask1());
  EXPECT_EQ(result.runs[0].status, RunStatus::kSuccess) << result.runs[0].reason;
  return result;
}

TEST(LegsCodec, BothEncodersWriteTheLegsAndTheyReadBack) {
  const Scenario s = GuidedTask1();
  const SynthesisResult& result = GuidedTask1Result();
  const auto& legs = result.runs[0].legs;
  ASSERT_GT(legs.size(), 1u);
  const json tree = ResultToJson(s, result);
  EXPECT_EQ(json::parse(WriteResultJson(s, result)), tree);
  const json& written = tree["runs"][0]["legs"];
  ASSERT_EQ(written.size(), legs.size());
  EXPECT_EQ(written[0]["target"]["lower"][0], legs[0].target.lower[0]);
  EXPECT_EQ(written.back()["t_switch"], legs.back().t_switch);
  const SynthesisResult back = ResultFromJson(tree, s);
  const RunResult& run = back.runs[0];
  ASSERT_EQ(run.legs.size(), legs.size());
  for (std::size_t k = 0; k < legs.size(); ++k) {
    EXPECT_EQ(run.legs[k].state_space.lower, legs[k].state_space.lower) << k;
    EXPECT_EQ(run.legs[k].target.upper, legs[k].target.upper) << k;
    EXPECT_DOUBLE_EQ(run.legs[k].t_begin, legs[k].t_begin) << k;
    // The leg's samples, found from its times in the written (perhaps thinned) trajectory.
    const auto& t = run.trajectory.t;
    ASSERT_LE(run.legs[k].first_sample, run.legs[k].last_sample) << k;
    ASSERT_LT(run.legs[k].last_sample, t.size()) << k;
    EXPECT_LE(t[run.legs[k].first_sample], legs[k].t_begin + 1e-6) << k;
    EXPECT_GE(t[run.legs[k].last_sample], legs[k].t_switch - 1e-6) << k;
  }
  EXPECT_EQ(run.legs.back().last_sample + 1, run.trajectory.size());
}

// Thinned as the studio asks (a few hundred samples, a coarse tolerance) and under the
// response cap, the written trajectory still holds both samples of every switch, the end of
// one leg's funnel and the start of the next's, one state at one time; read back, each leg
// begins at the sample after the one where the last switched, at the same time and state.
TEST(LegsCodec, ThinningKeepsBothSamplesOfEverySwitch) {
  const Scenario s = GuidedTask1();
  const SynthesisResult& result = GuidedTask1Result();
  const auto& legs = result.runs[0].legs;
  ASSERT_GT(legs.size(), 1u);
  ResultJsonOptions thin;
  thin.max_samples = 200;
  thin.path_tolerance = 0.01;
  ResultJsonOptions capped;
  capped.max_numbers = 2000;
  for (const ResultJsonOptions& options : {thin, capped}) {
    const json tree = ResultToJson(s, result, options);
    EXPECT_EQ(json::parse(WriteResultJson(s, result, options)), tree);
    const auto& t = tree["runs"][0]["funnel"]["t"];
    ASSERT_LT(t.size(), result.runs[0].trajectory.size());  // thinned indeed
    const RunResult run = ResultFromJson(tree, s).runs[0];
    ASSERT_EQ(run.legs.size(), legs.size());
    for (std::size_t k = 0; k + 1 < legs.size(); ++k) {
      const Leg& leg = run.legs[k];
      const Leg& next = run.legs[k + 1];
      EXPECT_EQ(next.first_sample, leg.last_sample + 1) << k;
      const auto& tr = run.trajectory;
      EXPECT_NEAR(tr.t[leg.last_sample], legs[k].t_switch, 1e-7) << k;
      EXPECT_EQ(tr.t[next.first_sample], tr.t[leg.last_sample]) << k;
      EXPECT_EQ(tr.x[next.first_sample], tr.x[leg.last_sample]) << k;
      // the two funnels of the switch, as the engine has them
      const auto& engine = result.runs[0].trajectory.upper;
      EXPECT_LT((tr.upper[leg.last_sample] - engine[legs[k].last_sample]).norm(), 1e-6) << k;
      EXPECT_LT((tr.upper[next.first_sample] - engine[legs[k + 1].first_sample]).norm(), 1e-6) << k;
    }
  }
}

TEST(LegsCodec, ResultsWithoutLegsStillRead) {
  Scenario s = testing::Task1();
  s.params.algorithm.strategy = Strategy::kSearch;
  const SynthesisResult result = Synthesize(s);
  const json tree = ResultToJson(s, result);
  EXPECT_FALSE(tree["runs"][0].contains("legs"));  // other strategies write none
  EXPECT_TRUE(ResultFromJson(tree, s).runs[0].legs.empty());
  // A guided result with its legs taken out reads as the runs it draws.
  const Scenario g = GuidedTask1();
  json guided = ResultToJson(g, Synthesize(g));
  guided["runs"][0].erase("legs");
  const SynthesisResult back = ResultFromJson(guided, g);
  EXPECT_TRUE(back.runs[0].legs.empty());
  EXPECT_FALSE(back.runs[0].trajectory.empty());
}

TEST(LegsCodec, BadLegsAreNamedByTheirPointer) {
  const Scenario s = GuidedTask1();
  json tree = ResultToJson(s, Synthesize(s));
  tree["runs"][0]["legs"][1]["t_switch"] = "soon";
  try {
    ResultFromJson(tree, s);
    ADD_FAILURE() << "a leg without a switching time was read";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("/runs/0/legs/1/t_switch"), std::string::npos)
        << e.what();
  }
  tree = ResultToJson(s, Synthesize(s));
  tree["runs"][0]["legs"][0]["target"]["lower"] = json::array({1.0});
  EXPECT_THROW(ResultFromJson(tree, s), ScenarioError);
}

TEST(LegsCodec, NoPathIsWrittenAndReadAsSuch) {
  Scenario s = GuidedTask1();
  // A wall across the whole arena between the start and the target.
  s.obstacles.push_back(testing::BoxObstacle("wall", Vec({3.2, 0.0}), Vec({3.4, 5.0})));
  const SynthesisResult result = Synthesize(s);
  ASSERT_EQ(result.runs[0].status, RunStatus::kNoPath) << result.runs[0].reason;
  const json tree = ResultToJson(s, result);
  EXPECT_EQ(json::parse(WriteResultJson(s, result)), tree);
  EXPECT_EQ(tree["runs"][0]["status"], "no_path");
  EXPECT_EQ(tree["runs"][0]["stopped"], false);
  const SynthesisResult back = ResultFromJson(tree, s);
  EXPECT_EQ(back.runs[0].status, RunStatus::kNoPath);
  json bare = tree;
  bare["runs"][0].erase("trajectory");
  EXPECT_EQ(ResultFromJson(bare, s).runs[0].status, RunStatus::kNoPath);
}

}  // namespace
}  // namespace funnelras::codec
