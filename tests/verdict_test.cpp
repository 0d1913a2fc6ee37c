// What `success` means: reach, avoid and stay on the continuous trajectory with a real
// clearance (docs/MATH.md, "What a verdict means").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "funnelras/synthesize.h"
#include "funnelras/thinning.h"
#include "funnelras/verify.h"
#include "test_util.h"

namespace funnelras {
namespace {

using testing::Vec;

double ToSegment(const Vector& p, const Vector& a, const Vector& b) {
  const Vector d = b - a;
  const double s =
      d.squaredNorm() > 0.0 ? std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
  return (p - (a + s * d)).norm();
}

/// A two-sample trajectory whose samples are far from (1, 1) but whose Hermite curve passes
/// through it: H(½) = (x_a + x_b)/2 + h (ẋ_a − ẋ_b)/8 = (1, 1).
Trajectory Arc() {
  Trajectory tr;
  tr.t = {0.0, 1.0};
  tr.x = {Vec({0.5, 0.0, 0.0}), Vec({1.5, 0.0, 0.0})};
  tr.xdot = {Vec({1.0, 4.0, 0.0}), Vec({1.0, -4.0, 0.0})};
  tr.u = {Vec({0.0, 0.0, 0.0}), Vec({0.0, 0.0, 0.0})};
  tr.alpha = {Vector(0), Vector(0)};
  tr.lower = {Vec({0.0, 0.0}), Vec({0.0, 0.0})};
  tr.upper = {Vec({5.0, 5.0}), Vec({5.0, 5.0})};
  return tr;
}

TEST(VerdictTest, TheClearanceDefaultsToAThousandthOfTheArena) {
  Scenario s = testing::PaperFig();
  EXPECT_DOUBLE_EQ(Clearance(s), 0.005);
  EXPECT_DOUBLE_EQ(ClearanceTolerance(s), 5e-4);
  s.params.verify.clearance = 0.02;
  EXPECT_DOUBLE_EQ(Clearance(s), 0.02);
  s.params.verify.clearance = -1.0;
  ASSERT_FALSE(Validate(s).empty());
  EXPECT_EQ(Validate(s).front().pointer, "/params/verify/clearance");
  s.params.verify.clearance = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(Validate(s).front().pointer, "/params/verify/clearance");
  // A clearance so large that the grown obstacles swallow η: the conflict where it shows, and
  // the clearance named too.
  s = testing::Task1();
  s.params.verify.clearance = 2.5;
  const auto errors = Validate(s);
  ASSERT_GE(errors.size(), 2u);
  EXPECT_EQ(errors.front().pointer, "/target");
  EXPECT_EQ(errors.back().pointer, "/params/verify/clearance");
}

TEST(VerdictTest, PaperFigT3NowGetsACircumventAndARealClearance) {
  // T3 runs along x + y = 5, exactly through the corner (3, 2) of wall-2: a touch is a hit.
  const Scenario s = testing::PaperFig();
  const RunResult t3 = Synthesize(s).runs[2];
  ASSERT_EQ(t3.status, RunStatus::kSuccess) << t3.reason;
  EXPECT_GE(t3.iterations, 1);
  ASSERT_TRUE(t3.metrics.min_clearance.has_value());
  EXPECT_GE(*t3.metrics.min_clearance, Clearance(s));
  // Without the circumvent the verifier sees the graze on the continuous path.
  const Problem problem = Problem::Make(s);
  const AdaptiveFunnel funnel = BuildFunnel(problem, {});
  const SimulationResult free = Simulate({.model = problem.model(),
                                          .funnel = funnel,
                                          .gain = s.params.controller.gain,
                                          .x0 = s.starts[2],
                                          .horizon = s.params.algorithm.horizon,
                                          .target = s.target.box,
                                          .obstacles = problem.arena().obstacles});
  const Verification v = Verify(problem, {}, free.trajectory);
  EXPECT_FALSE(v.avoids_obstacles);
  ASSERT_TRUE(v.contact.has_value());
  EXPECT_EQ(v.contact->obstacle_id, "wall-2");
  EXPECT_LT(v.contact->clearance, 1e-4);
  EXPECT_NEAR(v.contact->t_enter, 1.042, 0.02);
}

TEST(VerdictTest, TheVerifierBoundsThePathBetweenSamples) {
  Scenario s = testing::EmptyArena(Vec({4.0, 4.0}), Vec({4.5, 4.5}), Vec({0.5, 0.5, 0.0}));
  s.obstacles.push_back(testing::BallObstacle("between", Vec({1.0, 1.0}), 0.1));
  const Trajectory arc = Arc();
  // Both samples are more than 1.1 from the ball; the curve passes through its centre.
  for (const auto& x : arc.x) EXPECT_GT(s.obstacles[0].shape->SignedDistance(x.head(2)), 1.0);
  EXPECT_NEAR(s.obstacles[0].shape->SignedDistance(arc.StateAt(0.5).head(2)), -0.1, 1e-12);
  const Metrics m = ComputeMetrics(Problem::Make(s), arc);
  ASSERT_TRUE(m.min_clearance.has_value());
  EXPECT_NEAR(*m.min_clearance, -0.1, m.clearance_tolerance);
  const Verification v = Verify(Problem::Make(s), {}, arc);
  EXPECT_FALSE(v.avoids_obstacles);
  ASSERT_TRUE(v.contact.has_value());
  EXPECT_LT(v.contact->t_enter, 0.5);
  EXPECT_GT(v.contact->t_exit, 0.5);
}

TEST(VerdictTest, APathWhoseCurveOverflowsIsNeverClear) {
  // Derivatives of 1e200 (a fuzzed drift can do this before the step size underflows): the
  // curve's bound overflows a double, so nothing bounds the gap between the samples. The
  // samples are far from the ball; the verdict must still refuse, and the metrics must say
  // the tolerance is unknown rather than carry −∞ or NaN into the result.
  Scenario s = testing::EmptyArena(Vec({4.0, 4.0}), Vec({4.5, 4.5}), Vec({0.5, 0.5, 0.0}));
  s.obstacles.push_back(testing::BallObstacle("far", Vec({3.0, 3.0}), 0.1));
  Trajectory tr = Arc();
  tr.xdot = {Vec({1e200, 1e200, 0.0}), Vec({-1e200, 1e200, 0.0})};
  const Metrics m = ComputeMetrics(Problem::Make(s), tr);
  ASSERT_TRUE(m.min_clearance.has_value());
  EXPECT_TRUE(std::isfinite(*m.min_clearance));
  EXPECT_TRUE(std::isinf(m.clearance_tolerance));
  const Verification v = Verify(Problem::Make(s), {}, tr);
  EXPECT_FALSE(v.avoids_obstacles);
  EXPECT_FALSE(v.stays_in_state_space);
  ASSERT_FALSE(v.violations.empty());
  EXPECT_NE(v.violations.front().find("overflow"), std::string::npos) << v.violations.front();
}

TEST(VerdictTest, APathAlongAWallAtAConstantGapIsBracketedQuickly) {
  // The worst case for a branch and bound on balls around chords: every piece is as near as
  // the minimum. Here a straight path runs 0.1 from the slanted face y = x − 1 of a triangle
  // (so no bounding box settles it); the chord's own minimum does, within the split budget.
  Scenario s = testing::EmptyArena(Vec({0.2, 4.0}), Vec({0.7, 4.5}), Vec({0.5, 0.5, 0.0}));
  s.obstacles.push_back({"slope", std::make_shared<PolygonShape>(std::vector<Eigen::Vector2d>{
                                      {1.0, 0.0}, {5.0, 0.0}, {5.0, 4.0}})});
  const double lift = 0.1 * std::sqrt(2.0);  // vertical offset of a line 0.1 from the face
  Trajectory tr;
  for (int k = 0; k <= 2000; ++k) {
    const double x = 1.5 + 0.0015 * k;
    tr.t.push_back(0.001 * k);
    tr.x.push_back(Vec({x, x - 1.0 + lift, 0.0}));
    tr.xdot.push_back(Vec({1.5, 1.5, 0.0}));
    tr.u.push_back(Vec({0.0, 0.0, 0.0}));
    tr.alpha.push_back(Vector(0));
    tr.lower.push_back(Vec({0.0, 0.0}));
    tr.upper.push_back(Vec({5.0, 5.0}));
  }
  const Metrics m = ComputeMetrics(Problem::Make(s), tr);
  ASSERT_TRUE(m.min_clearance.has_value());
  EXPECT_NEAR(*m.min_clearance, 0.1, 1e-6);
  EXPECT_LE(*m.min_clearance, 0.1 + 1e-12);
  EXPECT_DOUBLE_EQ(m.clearance_tolerance, ClearanceTolerance(s));  // the bracket closed
}

TEST(VerdictTest, TheReportedClearanceMatchesADenseSweepOfThePath) {
  for (const Scenario& s : {testing::Task1(), testing::PaperFig(), testing::Task3()}) {
    for (const RunResult& run : Synthesize(s).runs) {
      ASSERT_EQ(run.status, RunStatus::kSuccess) << s.name;
      const Trajectory& tr = run.trajectory;
      double swept = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k + 1 < tr.size(); ++k) {
        for (int q = 0; q < 64; ++q) {
          const Vector p = tr.StateAt(tr.t[k] + (tr.t[k + 1] - tr.t[k]) * q / 64.0).head(2);
          for (const auto& o : s.obstacles) swept = std::min(swept, o.shape->SignedDistance(p));
        }
      }
      // A lower bound, and within the tolerance of the sweep (which only overestimates).
      EXPECT_LE(*run.metrics.min_clearance, swept + 1e-12) << s.name;
      EXPECT_GE(*run.metrics.min_clearance, swept - run.metrics.clearance_tolerance) << s.name;
    }
  }
}

/// The largest distance from the continuous path to the polyline through `keep`.
double WorstOffPolyline(const Trajectory& tr, const std::vector<std::size_t>& keep) {
  std::size_t chord = 0;
  double worst = 0.0;
  for (std::size_t k = 0; k + 1 < tr.size(); ++k) {
    while (keep[chord + 1] <= k) ++chord;
    const Vector a = tr.x[keep[chord]].head(2), b = tr.x[keep[chord + 1]].head(2);
    for (int q = 0; q <= 16; ++q) {
      const Vector p = tr.StateAt(tr.t[k] + (tr.t[k + 1] - tr.t[k]) * q / 16.0).head(2);
      worst = std::max(worst, ToSegment(p, a, b));
    }
  }
  return worst;
}

TEST(VerdictTest, ThePublishedPathStaysWithinItsToleranceAndClearOfObstacles) {
  const Scenario s = testing::PaperFig();
  for (const RunResult& run : Synthesize(s).runs) {
    const Trajectory& tr = run.trajectory;
    const double tolerance = 2.5e-4 * 5.0;
    const ThinnedPath thin = ThinPath(tr, {0, 1}, tolerance);
    ASSERT_GE(thin.keep.size(), 2u);
    EXPECT_EQ(thin.keep.front(), 0u);
    EXPECT_EQ(thin.keep.back(), tr.size() - 1);
    EXPECT_LE(thin.deviation, tolerance);
    EXPECT_LT(thin.keep.size(), tr.size() / 2) << "thinning kept almost everything";
    // Every point of the continuous path lies within the deviation of the polyline.
    EXPECT_LE(WorstOffPolyline(tr, thin.keep), thin.deviation * (1.0 + 1e-9) + 1e-12);
    // And the polyline crosses no obstacle (each chord clipped exactly).
    for (std::size_t c = 0; c + 1 < thin.keep.size(); ++c) {
      for (const auto& o : s.obstacles) {
        EXPECT_FALSE(o.shape->Clip(tr.x[thin.keep[c]].head(2), tr.x[thin.keep[c + 1]].head(2)))
            << o.id;
      }
    }
    // Samples kept for another reason (the input plots' peaks) count in the stated bound: a
    // chord split off the thinned one can lie farther from the path than its parent did.
    std::vector<std::size_t> peaks;
    for (std::size_t k = 3; k < tr.size(); k += 7) peaks.push_back(k);
    const ThinnedPath merged = ThinPath(tr, {0, 1}, tolerance, peaks);
    for (std::size_t k : peaks) {
      EXPECT_TRUE(std::binary_search(merged.keep.begin(), merged.keep.end(), k));
    }
    EXPECT_LE(WorstOffPolyline(tr, merged.keep), merged.deviation * (1.0 + 1e-9) + 1e-12);
    // Capped at half the samples (the response cap): no more are kept, the ends are, and the
    // deviation it states, over the tolerance now, still bounds the coarser polyline.
    const std::size_t cap = std::max<std::size_t>(2, thin.keep.size() / 2);
    const ThinnedPath capped = ThinPath(tr, {0, 1}, tolerance, {}, cap);
    EXPECT_EQ(capped.keep.size(), cap);
    EXPECT_EQ(capped.keep.front(), 0u);
    EXPECT_EQ(capped.keep.back(), tr.size() - 1);
    EXPECT_GT(capped.deviation, tolerance);
    EXPECT_LE(WorstOffPolyline(tr, capped.keep), capped.deviation * (1.0 + 1e-9) + 1e-12);
  }
}

TEST(VerdictTest, ASqueezedFunnelIsNamedAsTheCause) {
  // Task 1 with the paper's rule, seed 0, no restarts: a later circumvent takes the other side
  // of the block and the two overlap (docs/MATH.md, Algorithm 1).
  Scenario s = testing::Task1();
  s.params.algorithm.seed = 0;
  s.params.algorithm.restarts = 0;
  const RunResult run = Synthesize(s).runs[0];
  ASSERT_EQ(run.status, RunStatus::kFailed);
  EXPECT_NE(run.reason.find("squeezed shut on x1"), std::string::npos) << run.reason;
  EXPECT_EQ(run.reason.find("a larger /params/circumvent/smoothness"), std::string::npos)
      << run.reason;
  // A true underflow on one steep edge keeps its own message.
  s = testing::Task1();
  s.params.circumvent.smoothness = 1e-9;
  s.params.algorithm.restarts = 0;
  const RunResult steep = Synthesize(s).runs[0];
  ASSERT_EQ(steep.status, RunStatus::kFailed);
  EXPECT_NE(steep.reason.find("/params/circumvent/smoothness"), std::string::npos) << steep.reason;
}

TEST(VerdictTest, ASqueezeEndsItsSimulationOnceTheStepsCollapse) {
  // paper-fig with wall-1 dragged and resized in the studio: T3's first attempt draws the upper
  // side of x1, then the lower one, and the two overlap. As the funnel closes on the state the
  // steps shrink towards the underflow; they used to crawl there over 6,877 steps (7,109
  // samples), and on the next attempt's squeeze 77,580 samples within 1.2 ms of time, about
  // 0.49 s of the 0.52 s synthesis. Now 64 collapsed steps in a row end it, where it was heading.
  Scenario s = testing::PaperFig();
  s.obstacles[0] = testing::BoxObstacle("wall-1", Vec({1.601106, 0.0}), Vec({1.926935, 3.075829}));
  s.params.algorithm.seed = 1;  // as examples/paper-fig.json
  s.params.algorithm.restarts = 0;
  SynthesisOptions options;
  options.keep_iteration_trajectories = true;
  const RunResult run = Synthesize(s, options).runs[2];
  ASSERT_EQ(run.status, RunStatus::kFailed);
  EXPECT_NE(run.reason.find("squeezed shut on x1"), std::string::npos) << run.reason;
  EXPECT_NE(run.reason.find("the steps collapsed"), std::string::npos) << run.reason;
  ASSERT_FALSE(run.log.empty());
  const auto& last = run.log.back();
  ASSERT_TRUE(last.trajectory.has_value());
  EXPECT_LT(last.trajectory->size(), 1000u);
  // where the underflow ended it before (t = 0.440769 s)
  EXPECT_NEAR(last.trajectory->t_end(), 0.440769, 2e-6);
}

TEST(VerdictTest, AStartWithinTheClearanceIsRejectedNamingIt) {
  Scenario s = testing::Task1();
  s.starts[0] = Vec({0.003, 2.0, 0.0});  // inside X, 0.003 from its face
  auto problem = StartProblem(s, 0);
  ASSERT_TRUE(problem.has_value());
  EXPECT_NE(problem->message.find("/params/verify/clearance"), std::string::npos);
  s.starts[0] = Vec({1.997, 3.0, 0.0});  // 0.003 left of the block
  problem = StartProblem(s, 0);
  ASSERT_TRUE(problem.has_value());
  EXPECT_NE(problem->message.find("grown by the clearance"), std::string::npos);
  s.params.verify.clearance = 0.0;  // a touch is still a hit, but 0.003 away is clear
  EXPECT_FALSE(StartProblem(s, 0).has_value());
}

}  // namespace
}  // namespace funnelras
