// Problem::Make checks a scenario once and builds what synthesis, the verifier and the
// renderer share: the model, the grown arena and each start's verdict.
#include "funnelras/problem.h"

#include <gtest/gtest.h>

#include <atomic>

#include "funnelras/synthesize.h"
#include "test_util.h"

namespace funnelras {
namespace {

using testing::Vec;

TEST(ProblemTest, ABadScenarioThrowsEveryErrorWithItsPointer) {
  Scenario s = testing::PaperFig();
  s.params.robot.radius = -1.0;
  try {
    (void)Problem::Make(s);
    FAIL() << "Problem::Make accepted a negative robot radius";
  } catch (const ScenarioError& e) {
    ASSERT_FALSE(e.errors().empty());
    EXPECT_EQ(e.errors().front().pointer, "/params/robot/radius");
    EXPECT_EQ(e.errors().size(), Validate(s).size());
  }
}

TEST(ProblemTest, TheModelIsBuiltOnceAndMovesWithTheProblem) {
  Problem p = Problem::Make(testing::PaperFig());
  const ControlAffineModel* model = &p.model();
  EXPECT_EQ(&p.model(), model);  // an accessor, not a rebuild
  EXPECT_EQ(model->state_size(), 3);
  EXPECT_EQ(model->constrained(), (std::vector<int>{0, 1}));
  const Problem moved = std::move(p);
  EXPECT_EQ(&moved.model(), model);
}

TEST(ProblemTest, RejectedStartsAreCarriedWithReasonAndPointer) {
  Scenario s = testing::Task1();
  s.starts = {Vec({2.5, 3.0, 0.0}), Vec({-1.0, 2.0, 0.0}), Vec({1.0, 2.0, 0.0})};
  const Problem p = Problem::Make(s);
  ASSERT_FALSE(p.accepted(0));
  EXPECT_EQ(p.start_problem(0)->pointer, "/starts/0");
  EXPECT_NE(p.start_problem(0)->message.find("inside obstacle"), std::string::npos);
  ASSERT_FALSE(p.accepted(1));
  EXPECT_EQ(p.start_problem(1)->pointer, "/starts/1");
  EXPECT_TRUE(p.accepted(2));
  for (std::size_t k = 0; k < s.starts.size(); ++k) {
    const auto expected = StartProblem(s, k);
    EXPECT_EQ(p.start_problem(k).has_value(), expected.has_value()) << k;
    if (expected) {
      EXPECT_EQ(p.start_problem(k)->message, expected->message) << k;
    }
  }
  // Synthesis reports the verdict as it is and does no work for a rejected start.
  s.starts.resize(2);
  const SynthesisResult r = Synthesize(Problem::Make(s));
  ASSERT_EQ(r.runs.size(), 2U);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(r.runs[k].status, RunStatus::kRejected);
    EXPECT_EQ(r.runs[k].pointer, "/starts/" + std::to_string(k));
    EXPECT_EQ(r.runs[k].attempts, 0);
    EXPECT_TRUE(r.runs[k].trajectory.empty());
  }
}

TEST(ProblemTest, TheArenaIsGrownByTheRadiusAndTheClearance) {
  Scenario s = testing::PaperFig();
  s.params.robot.radius = 0.1;
  s.params.verify.clearance = 0.05;
  const Problem p = Problem::Make(s);
  EXPECT_EQ(p.clearance(), 0.05);
  EXPECT_EQ(p.scenario().params.robot.radius, 0.1);  // the user's scenario, untouched
  const Scenario& arena = p.arena();
  EXPECT_EQ(arena.params.robot.radius, 0.0);
  EXPECT_EQ(arena.params.verify.clearance, 0.0);
  EXPECT_EQ(arena.state_space.lower, Vec({0.1, 0.1}));
  EXPECT_EQ(arena.state_space.upper, Vec({4.9, 4.9}));
  ASSERT_EQ(arena.obstacles.size(), s.obstacles.size());
  for (std::size_t j = 0; j < s.obstacles.size(); ++j) {
    // A point 0.149 left of the original (within r + c = 0.15) lies in the grown shape; one
    // 0.16 left of it does not.
    const Box b = s.obstacles[j].shape->BoundingBox();
    const double y = 0.5 * (b.lower[1] + b.upper[1]);
    EXPECT_FALSE(s.obstacles[j].shape->Contains(Vec({b.lower[0] - 0.149, y}))) << j;
    EXPECT_TRUE(arena.obstacles[j].shape->Contains(Vec({b.lower[0] - 0.149, y}))) << j;
    EXPECT_FALSE(arena.obstacles[j].shape->Contains(Vec({b.lower[0] - 0.16, y}))) << j;
  }
}

TEST(ProblemTest, AStopConditionThatFiresGivesStoppedRuns) {
  const Problem p = Problem::Make(testing::PaperFig());
  std::atomic<bool> cancel{false};
  const SynthesisResult free = Synthesize(p, {}, StopCondition(std::nullopt, &cancel));
  EXPECT_FALSE(free.stopped);
  for (const auto& run : free.runs) EXPECT_NE(run.status, RunStatus::kStopped);
  cancel = true;
  const SynthesisResult cut = Synthesize(p, {}, StopCondition(std::nullopt, &cancel));
  EXPECT_TRUE(cut.stopped);
  ASSERT_EQ(cut.runs.size(), p.scenario().starts.size());
  // The first start is cut short; the starts after it are never begun.
  for (std::size_t k = 0; k < cut.runs.size(); ++k) {
    const RunResult& run = cut.runs[k];
    EXPECT_EQ(run.status, k == 0 ? RunStatus::kStopped : RunStatus::kNotAttempted);
    EXPECT_NE(run.reason.find(k == 0 ? "stopped" : "not attempted"), std::string::npos)
        << run.reason;
  }
  EXPECT_STREQ(ToString(RunStatus::kStopped), "stopped");
}

}  // namespace
}  // namespace funnelras
