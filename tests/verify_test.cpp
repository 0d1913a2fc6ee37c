// The verifier catches what is wrong, independently of the synthesizer.
#include "funnelras/verify.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

#include "oracle/oracle.h"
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

// A verification cut short verifies nothing: never ok, marked stopped, and the metrics say
// their distance bound was not established instead of stating one.
TEST(VerifyTest, AVerificationTheDeadlineCutsShortIsNeverOk) {
  const Scenario s = testing::PaperFig();
  const Problem problem = Problem::Make(s);
  const RunResult run = Synthesize(problem).runs[0];
  ASSERT_EQ(run.status, RunStatus::kSuccess) << run.reason;
  ASSERT_GT(run.trajectory.size(), 64u);  // more samples than one poll's worth
  ASSERT_TRUE(Verify(problem, run).ok());
  const StopCondition expired(StopCondition::Clock::now() - std::chrono::seconds(1), nullptr);
  const Verification v = Verify(problem, run, expired);
  EXPECT_FALSE(v.ok());
  EXPECT_TRUE(v.stopped);
  ASSERT_FALSE(v.violations.empty());
  EXPECT_NE(v.violations.back().find("not fully verified"), std::string::npos);
  const Metrics full = ComputeMetrics(problem, run.trajectory);
  const Metrics cut = ComputeMetrics(problem, run.trajectory, expired);
  EXPECT_TRUE(std::isfinite(full.clearance_tolerance));
  EXPECT_FALSE(std::isfinite(cut.clearance_tolerance));
  // What it does state is still true: the gap at the samples it measured.
  ASSERT_TRUE(cut.min_clearance && full.min_clearance);
  EXPECT_GE(*cut.min_clearance, *full.min_clearance);
  EXPECT_EQ(cut.max_abs_input, full.max_abs_input);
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

// The metrics of a run measured again here, by brute force on the same continuous path (the
// cubic Hermite through the samples, written again below) with the oracle's own geometry, and
// against the oracle's own closed loop.
struct BruteMetrics {
  double min_clearance = std::numeric_limits<double>::infinity();
  double resolution = 0.0;  // the longest step between two points of the sweep
  std::optional<double> reach_time;
  double max_abs_input = 0.0;
  double control_effort = 0.0;
  double min_funnel_margin = std::numeric_limits<double>::infinity();
};

// H(s) on segment k, s ∈ [0, 1], from (x, ẋ) at both ends.
Vector Hermite(const Trajectory& tr, std::size_t k, double s) {
  const double h = tr.t[k + 1] - tr.t[k];
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * tr.x[k] + (s3 - 2 * s2 + s) * h * tr.xdot[k] +
         (-2 * s3 + 3 * s2) * tr.x[k + 1] + (s3 - s2) * h * tr.xdot[k + 1];
}

BruteMetrics Sweep(const Scenario& s, const Trajectory& tr) {
  BruteMetrics b;
  const double side = (s.state_space.upper - s.state_space.lower).maxCoeff();
  const double spacing = 2e-5 * side;
  const auto n = s.state_space.dimension();  // the constrained components lead the state
  const auto outside_target = [&](const Vector& x) { return !s.target.box.Contains(x.head(n)); };
  std::size_t stay_from = 0;  // the first sample from which every point is in T
  for (std::size_t k = 0; k < tr.size(); ++k) {
    b.max_abs_input = std::max(b.max_abs_input, tr.u[k].cwiseAbs().maxCoeff());
    for (Eigen::Index i = 0; i < n; ++i) {
      b.min_funnel_margin =
          std::min({b.min_funnel_margin, tr.x[k][i] - tr.lower[k][i], tr.upper[k][i] - tr.x[k][i]});
    }
    if (k + 1 == tr.size()) {
      if (outside_target(tr.x[k])) stay_from = tr.size();
      break;
    }
    b.control_effort +=
        0.5 * (tr.t[k + 1] - tr.t[k]) * (tr.u[k].squaredNorm() + tr.u[k + 1].squaredNorm());
    const double chord = (tr.x[k + 1] - tr.x[k]).head(n).norm();
    const int pieces = std::max(8, static_cast<int>(std::ceil(chord / spacing)));
    Vector previous = tr.x[k];
    for (int j = 0; j <= pieces; ++j) {
      const Vector x = Hermite(tr, k, static_cast<double>(j) / pieces);
      b.resolution = std::max(b.resolution, (x - previous).head(n).norm());
      previous = x;
      for (const auto& obstacle : s.obstacles) {
        b.min_clearance =
            std::min(b.min_clearance,
                     oracle::SignedDistance(*obstacle.shape, x.head(n)) - s.params.robot.radius);
      }
      if (outside_target(x)) stay_from = k + 1;
    }
  }
  if (stay_from < tr.size()) b.reach_time = tr.t[stay_from];
  return b;
}

void ExpectMetricsMatchBruteForce(const Scenario& s) {
  for (const auto& run : Synthesize(s).runs) {
    std::ostringstream start;
    start << run.start.transpose();
    SCOPED_TRACE(s.name + " from " + start.str());
    ASSERT_EQ(run.status, RunStatus::kSuccess) << run.reason;
    const Metrics m = ComputeMetrics(Problem::Make(s), run.trajectory);
    const BruteMetrics b = Sweep(s, run.trajectory);
    // min_clearance is a lower bound on the path's minimum, within the branch and bound's
    // bracket of it; the sweep sees the path no closer than its minimum, and within half a
    // step of it.
    const double side = (s.state_space.upper - s.state_space.lower).maxCoeff();
    ASSERT_TRUE(m.min_clearance.has_value());
    EXPECT_LE(*m.min_clearance, b.min_clearance + 1e-12);
    EXPECT_GE(*m.min_clearance, b.min_clearance - b.resolution - 1e-6 * side);
    // ... and within its stated tolerance of the oracle's closed loop of the same controller.
    const oracle::OracleReport replay =
        oracle::Replay(s, run.circumvents, run.start, run.trajectory.t_end());
    ASSERT_TRUE(replay.ok) << replay.failure;
    EXPECT_NEAR(*m.min_clearance, replay.min_clearance, m.clearance_tolerance);
    EXPECT_EQ(m.reach_time, b.reach_time);
    EXPECT_EQ(m.max_abs_input, b.max_abs_input);
    EXPECT_NEAR(m.control_effort, b.control_effort, 1e-12 * b.control_effort);
    EXPECT_EQ(m.min_funnel_margin, b.min_funnel_margin);
  }
}

TEST(VerifyTest, MetricsMatchABruteForceSweep) {
  ExpectMetricsMatchBruteForce(testing::PaperFig());
  // A disc robot: every gap is measured from its rim.
  Scenario disc = testing::Task1();
  disc.name = "task1-disc";
  disc.params.robot.radius = 0.05;
  ExpectMetricsMatchBruteForce(disc);
}

}  // namespace
}  // namespace funnelras
