// The `guided` strategy end to end: legs chained through a maze, each verified; a start the
// guide cannot connect is "no path"; the verifier catches a leg that does not hold.
#include <gtest/gtest.h>

#include <cmath>

#include "arenas.h"
#include "funnelras/synthesize.h"
#include "funnelras/verify.h"
#include "test_util.h"

namespace funnelras {
namespace {

using testing::Vec;

/// bench/maze-15.json rebuilt: 15 walls between (0.5, 0.5) and the target [8.6, 9.6]².
Scenario Maze15() {
  Scenario s = testing::EmptyArena(Vec({8.6, 8.6}), Vec({9.6, 9.6}), Vec({0.5, 0.5, 0.0}));
  s.name = "maze-15";
  s.state_space = {Vec({0, 0}), Vec({10, 10})};
  const double walls[15][4] = {
      {1.5, 0, 1.7, 7},     {3.0, 3, 3.2, 10},    {4.5, 0, 4.7, 6},     {6.0, 4, 6.2, 10},
      {7.5, 0, 7.7, 7},     {1.7, 8.0, 2.5, 8.2}, {2.2, 1.5, 3.0, 1.7}, {3.2, 7.5, 4.0, 7.7},
      {3.7, 2.5, 4.5, 2.7}, {4.7, 8.5, 5.5, 8.7}, {5.2, 1.0, 6.0, 1.2}, {6.2, 7.0, 7.0, 7.2},
      {6.7, 3.0, 7.5, 3.2}, {7.7, 8.0, 8.7, 8.2}, {8.8, 2.0, 9.0, 5.0}};
  for (int j = 0; j < 15; ++j) {
    s.obstacles.push_back(testing::BoxObstacle("wall-" + std::to_string(j + 1),
                                               Vec({walls[j][0], walls[j][1]}),
                                               Vec({walls[j][2], walls[j][3]})));
  }
  s.params.algorithm.strategy = Strategy::kGuided;
  return s;
}

// The legs tile the run: consecutive, each starting where the last switched, in its target.
void ExpectChainedLegs(const Scenario& s, const RunResult& run) {
  ASSERT_FALSE(run.legs.empty());
  const Trajectory& tr = run.trajectory;
  EXPECT_EQ(run.legs.front().first_sample, 0u);
  EXPECT_EQ(run.legs.back().last_sample + 1, tr.size());
  for (std::size_t k = 0; k < run.legs.size(); ++k) {
    const Leg& leg = run.legs[k];
    EXPECT_DOUBLE_EQ(tr.t[leg.first_sample], leg.t_begin) << k;
    EXPECT_DOUBLE_EQ(tr.t[leg.last_sample], leg.t_switch) << k;
    const Vector end = tr.x[leg.last_sample].head(2);
    EXPECT_TRUE(leg.target.Contains(end)) << "leg " << k << " switches outside its target";
    if (k + 1 < run.legs.size()) {
      const Leg& next = run.legs[k + 1];
      EXPECT_EQ(next.first_sample, leg.last_sample + 1) << k;
      EXPECT_LT((tr.x[next.first_sample] - tr.x[leg.last_sample]).norm(), 1e-9) << k;
      EXPECT_DOUBLE_EQ(next.t_begin, leg.t_switch) << k;
    }
  }
  EXPECT_TRUE(s.target.box.ContainsBox(run.legs.back().target));
}

TEST(GuidedTest, SolvesMaze15WhereTheLocalStrategiesFail) {
  const Scenario s = Maze15();
  const Problem problem = Problem::Make(s);
  const RunResult run = Synthesize(problem).runs[0];
  ASSERT_EQ(run.status, RunStatus::kSuccess) << run.reason;
  EXPECT_GT(run.legs.size(), 3u);  // around at least five walls
  ExpectChainedLegs(s, run);
  const Verification v = Verify(problem, run);
  EXPECT_TRUE(v.ok()) << (v.violations.empty() ? "" : v.violations.front());
  // The whole path, measured against every wall of the arena on its continuous curve.
  ASSERT_TRUE(run.metrics.min_clearance.has_value());
  EXPECT_GE(*run.metrics.min_clearance, problem.clearance());
  ASSERT_TRUE(run.metrics.reach_time.has_value());
  EXPECT_TRUE(s.target.box.Contains(run.trajectory.x.back().head(2)));
}

TEST(GuidedTest, AClosedWallIsNoPath) {
  Scenario s = Maze15();
  s.obstacles.push_back(testing::BoxObstacle("seal", Vec({7.7, 7.0}), Vec({10.0, 7.3})));
  s.obstacles.push_back(testing::BoxObstacle("seal-2", Vec({7.4, 7.0}), Vec({7.8, 10.0})));
  const RunResult run = Synthesize(s).runs[0];
  EXPECT_EQ(run.status, RunStatus::kNoPath) << run.reason;
  EXPECT_NE(run.reason.find("no path in the free space"), std::string::npos) << run.reason;
  EXPECT_STREQ(ToString(run.status), "no_path");
}

TEST(GuidedTest, TheVerifierChecksEveryLeg) {
  const Scenario s = Maze15();
  const Problem problem = Problem::Make(s);
  const RunResult run = Synthesize(problem).runs[0];
  ASSERT_EQ(run.status, RunStatus::kSuccess) << run.reason;
  ASSERT_GT(run.legs.size(), 2u);
  {  // a leg that claims a target (inside its X) it never reached
    RunResult broken = run;
    Leg& leg = broken.legs[1];
    const Vector extent = leg.state_space.upper - leg.state_space.lower;
    const Vector end = broken.trajectory.x[leg.last_sample].head(2);
    const bool end_high = end[0] > leg.state_space.lower[0] + 0.5 * extent[0];
    const Vector corner = end_high ? leg.state_space.lower : Vector(leg.state_space.upper - 0.3 * extent);
    leg.target = Box{corner + 0.1 * extent, corner + 0.2 * extent};
    ASSERT_FALSE(leg.target.Contains(end));
    const Verification v = Verify(problem, broken);
    EXPECT_FALSE(v.ok());
    EXPECT_FALSE(v.reaches_target);
  }
  {  // one sample moved into a wall: the whole path's clearance fails, and the leg's
    RunResult broken = run;
    const std::size_t s_mid = (broken.legs[1].first_sample + broken.legs[1].last_sample) / 2;
    broken.trajectory.x[s_mid].head(2) = Vec({1.6, 3.0});
    const Verification v = Verify(problem, broken);
    EXPECT_FALSE(v.ok());
    EXPECT_FALSE(v.avoids_obstacles);
  }
  {  // the last leg cut off before the target
    RunResult broken = run;
    broken.legs.pop_back();
    EXPECT_FALSE(Verify(problem, broken).ok());
  }
  {  // a jump at a switch: leg 2 begins a little away from where leg 1 switched (its own path
     // moved with it, so each leg alone still passes)
    RunResult broken = run;
    const Leg& leg = broken.legs[1];
    for (std::size_t k = leg.first_sample; k <= leg.last_sample; ++k) {
      broken.trajectory.x[k][0] += 1e-3;
    }
    const Verification v = Verify(problem, broken);
    EXPECT_FALSE(v.ok());
    ASSERT_FALSE(v.violations.empty());
    EXPECT_NE(v.violations.front().find("does not begin where the leg before it switched"),
              std::string::npos)
        << v.violations.front();
  }
}

// The spiral family: the target sits in the spiral's centre, walled off from the start, and
// the guided run winds in: its path is at least twice the straight distance, and none of it
// crosses a wall (the verifier's check, against every obstacle).
TEST(GuidedTest, ASpiralIsWoundInto) {
  const arenas::Family* spiral = nullptr;
  for (const auto& family : arenas::MazeFamilies()) {
    if (family.name == "maze-spiral") spiral = &family;
  }
  ASSERT_NE(spiral, nullptr);
  arenas::SplitMix64 rng(7);
  for (int k = 0; k < 3; ++k) {
    Scenario s = arenas::DrawValid(*spiral, rng);
    s.params.algorithm.strategy = Strategy::kGuided;
    const Vector start = s.starts[0].head(2);
    const Vector goal = 0.5 * (s.target.box.lower + s.target.box.upper);
    // The straight way in meets a wall.
    bool blocked = false;
    for (int step = 0; step <= 1000; ++step) {
      const Vector p = start + (goal - start) * (step / 1000.0);
      for (const auto& o : s.obstacles) blocked = blocked || o.shape->Contains(p);
    }
    EXPECT_TRUE(blocked) << k;
    const Problem problem = Problem::Make(s);
    const RunResult run = Synthesize(problem).runs[0];
    ASSERT_EQ(run.status, RunStatus::kSuccess) << k << ": " << run.reason;
    EXPECT_TRUE(Verify(problem, run).ok()) << k;
    double length = 0.0;
    for (std::size_t i = 1; i < run.trajectory.size(); ++i) {
      length += (run.trajectory.x[i].head(2) - run.trajectory.x[i - 1].head(2)).norm();
    }
    EXPECT_GT(length, 2.0 * (goal - start).norm()) << k;
  }
}

TEST(GuidedTest, SolvesTheMazeFamiliesItConnects) {
  // A few seeded mazes of each family: every one the guide connects is solved and verified.
  arenas::SplitMix64 rng(19);
  for (const auto& family : arenas::MazeFamilies()) {
    for (int k = 0; k < 3; ++k) {
      Scenario s = arenas::DrawValid(family, rng);
      s.params.algorithm.strategy = Strategy::kGuided;
      const Problem problem = Problem::Make(s);
      const RunResult run = Synthesize(problem).runs[0];
      if (run.status == RunStatus::kNoPath) continue;
      EXPECT_EQ(run.status, RunStatus::kSuccess) << family.name << " " << k << ": " << run.reason;
      if (run.status == RunStatus::kSuccess) {
        EXPECT_TRUE(Verify(problem, run).ok()) << family.name << " " << k;
        ExpectChainedLegs(s, run);
      }
    }
  }
}

}  // namespace
}  // namespace funnelras
