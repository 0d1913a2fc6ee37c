#include "funnelras/simulate.h"

#include <gtest/gtest.h>

#include "funnelras/synthesize.h"
#include "funnelras/verify.h"
#include "test_util.h"

namespace funnelras {
namespace {

using testing::Vec;

SimulationResult SimulateCase(const Scenario& s, const std::vector<Circumvent>& circumvents,
                     const SimulationOptions& options = {}, const StopCondition& stop = {}) {
  const auto model = MakeModel(s.model);
  const AdaptiveFunnel funnel = BuildFunnel(s, circumvents);
  return Simulate(*model, funnel, s.params.controller.gain, s.starts[0],
                  s.params.algorithm.horizon, s.target.box, s.obstacles, options, stop);
}

Circumvent Task1LowerBump(const Scenario& s, double t_enter, double t_exit) {
  return MakeCircumvent(0, "block", 1, Side::kLower, t_enter, t_exit, 2.5, 3.5, s.state_space,
                        s.params.circumvent);
}

TEST(SimulateTest, ReachFunnelAloneConvergesAndIsCertified) {
  const Scenario s = testing::Task1();
  const SimulationResult r = SimulateCase(s, {});
  ASSERT_EQ(r.status, SimulationStatus::kCertified) << r.reason;
  const Vector end = r.trajectory.x.back();
  EXPECT_TRUE(s.target.box.Contains(end.head(2)));
  EXPECT_LT(r.trajectory.t_end(), s.params.algorithm.horizon);
}

TEST(SimulateTest, SteepCircumventIsFollowedAndTheBarrierHolds) {
  const Scenario s = testing::Task1();
  const Circumvent bump = Task1LowerBump(s, 0.5, 1.5);  // k = 0.001: nearly rectangular
  const SimulationResult r = SimulateCase(s, {bump});
  ASSERT_NE(r.status, SimulationStatus::kFailed) << r.reason;
  const Trajectory& tr = r.trajectory;
  for (std::size_t k = 0; k < tr.size(); ++k) {
    for (int i = 0; i < 2; ++i) {
      // Strictly inside the funnel at every accepted and dense sample.
      EXPECT_GT(tr.x[k][i], tr.lower[k][i]);
      EXPECT_LT(tr.x[k][i], tr.upper[k][i]);
    }
    if (tr.t[k] >= bump.t_enter && tr.t[k] <= bump.t_exit) {
      EXPECT_GT(tr.x[k][1], 3.5) << "at t = " << tr.t[k];  // above the block while it is active
    }
  }
  // The edge forces a large, reported input: a property of the paper's design.
  EXPECT_GT(ComputeMetrics(s, tr).max_abs_input, 100.0);
}

TEST(SimulateTest, TighterTolerancesGiveTheSameTrajectory) {
  const Scenario s = testing::Task1();
  const Circumvent bump = Task1LowerBump(s, 0.5, 1.5);
  SimulationOptions tight;
  tight.rel_tol = 1e-9;
  tight.abs_tol = 1e-10;
  const SimulationResult a = SimulateCase(s, {bump});
  const SimulationResult b = SimulateCase(s, {bump}, tight);
  ASSERT_NE(a.status, SimulationStatus::kFailed);
  ASSERT_NE(b.status, SimulationStatus::kFailed);
  for (double t : {0.3, 0.7, 1.2, 2.0, 4.0, 6.0}) {
    EXPECT_LT((a.trajectory.StateAt(t) - b.trajectory.StateAt(t)).norm(), 1e-3) << "t = " << t;
  }
}

TEST(SimulateTest, ClosedFunnelFailsWithItsReason) {
  Scenario s = testing::Task1();
  // Lower bump up to 3.5 and upper bump down to 2.5 on the same component, same window.
  const Circumvent up = Task1LowerBump(s, 0.5, 1.5);
  const Circumvent down = MakeCircumvent(0, "block", 1, Side::kUpper, 0.5, 1.5, 2.5, 3.5,
                                         s.state_space, s.params.circumvent);
  const SimulationResult r = SimulateCase(s, {up, down});
  EXPECT_EQ(r.status, SimulationStatus::kFailed);
  EXPECT_FALSE(r.reason.empty());
  EXPECT_NE(r.reason.find("t = "), std::string::npos) << r.reason;
}

TEST(SimulateTest, StartOutsideTheFunnelFails) {
  Scenario s = testing::Task1();
  s.starts[0] = Vec({0.0, 2.0, 0.0});  // on the face of X: not strictly inside at t = 0
  const SimulationResult r = SimulateCase(s, {});
  EXPECT_EQ(r.status, SimulationStatus::kFailed);
  EXPECT_NE(r.reason.find("not strictly inside the funnel"), std::string::npos) << r.reason;
}

TEST(SimulateTest, StopConditionEndsTheRunMarked) {
  const Scenario s = testing::Task1();
  std::atomic<bool> cancel{true};
  const SimulationResult r = SimulateCase(s, {}, {}, StopCondition(std::nullopt, &cancel));
  EXPECT_EQ(r.status, SimulationStatus::kStopped);
}

TEST(SimulateTest, LawIsRobustToDrift) {
  Scenario s = testing::Task1();
  s.obstacles.clear();
  s.model.kind = "omnidirectional_current";
  s.model.parameters = {{"current_x", -0.8}, {"shear", 0.3}, {"swirl", 0.5}};
  const SimulationResult r = SimulateCase(s, {});
  ASSERT_EQ(r.status, SimulationStatus::kCertified) << r.reason;
  EXPECT_TRUE(s.target.box.Contains(r.trajectory.x.back().head(2)));
}

TEST(SimulateTest, HermiteDenseOutputInterpolatesSamples) {
  const Scenario s = testing::Task1();
  const SimulationResult r = SimulateCase(s, {});
  const Trajectory& tr = r.trajectory;
  ASSERT_GT(tr.size(), 10u);
  EXPECT_EQ(tr.StateAt(tr.t[5]), tr.x[5]);
  const double mid = 0.5 * (tr.t[5] + tr.t[6]);
  EXPECT_LT((tr.StateAt(mid) - 0.5 * (tr.x[5] + tr.x[6])).norm(), 1e-2);
}

}  // namespace
}  // namespace funnelras
