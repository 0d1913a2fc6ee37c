// The verifier catches what is wrong, independently of the synthesizer.
#include "funnelras/verify.h"

#include <gtest/gtest.h>

#include "funnelras/synthesize.h"

#include "test_util.h"

namespace funnelras {
namespace {

using testing::Vec;

TEST(VerifyTest, DetectsAnObstacleThatTheRunIgnored) {
  Scenario s = testing::Task1();
  RunResult run = Synthesize(s).runs[0];
  ASSERT_TRUE(Verify(Problem::Make(s), run).ok());
  // Place a new obstacle on the trajectory's midpoint: the same run must now fail.
  const Vector mid = run.trajectory.StateAt(0.5 * run.trajectory.t_end()).head(2);
  s.obstacles.push_back(testing::BallObstacle("intruder", mid, 0.05));
  const Verification v = Verify(Problem::Make(s), run);
  EXPECT_FALSE(v.avoids_obstacles);
  ASSERT_FALSE(v.violations.empty());
  EXPECT_NE(v.violations.front().find("intruder"), std::string::npos);
  EXPECT_LT(*v.metrics.min_clearance, 0.0);
}

TEST(VerifyTest, DetectsATamperedFunnel) {
  const Scenario s = testing::Task1();
  RunResult run = Synthesize(s).runs[0];
  ASSERT_FALSE(run.circumvents.empty());
  // Flip the first circumvent to the other side: the funnel now closes over where x was.
  Circumvent& c = run.circumvents.front();
  const auto [lo, hi] = s.obstacles[static_cast<std::size_t>(c.obstacle)].shape->Projection(c.dim);
  c = MakeCircumvent(c.obstacle, c.obstacle_id, c.dim,
                     c.side == Side::kLower ? Side::kUpper : Side::kLower, c.t_enter, c.t_exit, lo,
                     hi, s.state_space, s.params.circumvent);
  const Verification v = Verify(Problem::Make(s), run);
  EXPECT_FALSE(v.inside_funnel);
}

TEST(VerifyTest, DetectsATruncatedRunThatNeverReaches) {
  const Scenario s = testing::Task1();
  RunResult run = Synthesize(s).runs[0];
  Trajectory& tr = run.trajectory;
  const std::size_t keep = tr.size() / 10;
  for (auto* column : {&tr.x, &tr.xdot, &tr.u, &tr.alpha, &tr.lower, &tr.upper}) column->resize(keep);
  tr.t.resize(keep);
  const Verification v = Verify(Problem::Make(s), run);
  EXPECT_FALSE(v.reaches_target);
  EXPECT_FALSE(v.ok());
}

TEST(VerifyTest, MetricsAreConsistent) {
  const Scenario s = testing::PaperFig();
  for (const auto& run : Synthesize(s).runs) {
    const Metrics m = ComputeMetrics(Problem::Make(s), run.trajectory);
    EXPECT_EQ(m.max_abs_input, run.metrics.max_abs_input);
    EXPECT_GT(m.control_effort, 0.0);
    EXPECT_GE(m.max_abs_input, run.trajectory.u.front().cwiseAbs().maxCoeff());
    // reach_time is when the final stay in T began: x is in T from then on.
    ASSERT_TRUE(m.reach_time.has_value());
    for (std::size_t k = 0; k < run.trajectory.size(); ++k) {
      if (run.trajectory.t[k] >= *m.reach_time) {
        EXPECT_TRUE(s.target.box.Contains(run.trajectory.x[k].head(2)));
      }
    }
  }
}

}  // namespace
}  // namespace funnelras
