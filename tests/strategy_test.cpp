// The strategies that go beyond the paper's random rule: projection windows, best-first
// search, merging, and honest reports of the paper rule where it fails.
#include <gtest/gtest.h>

#include <cstdlib>
#include <map>
#include <random>
#include <set>
#include <tuple>

#include "funnelras/synthesize.h"
#include "funnelras/verify.h"
#include "test_util.h"

namespace funnelras {
namespace {

using testing::Vec;

RunResult Solve(Scenario s, Strategy strategy) {
  s.params.algorithm.strategy = strategy;
  return Synthesize(s).runs[0];
}

void ExpectNoStackedCircumvents(const RunResult& run) {
  std::set<std::tuple<int, int, int>> keys;
  for (const auto& c : run.circumvents) {
    EXPECT_TRUE(keys.insert({c.obstacle, c.dim, static_cast<int>(c.side)}).second)
        << "two circumvents for obstacle " << c.obstacle_id << ", component " << c.dim << ", "
        << ToString(c.side) << " side: they must be merged";
  }
}

TEST(StrategyTest, ProjectionAndSearchClearTask3) {
  const Scenario s = testing::Task3();
  for (Strategy strategy : {Strategy::kProjection, Strategy::kSearch}) {
    const RunResult run = Solve(s, strategy);
    EXPECT_EQ(run.status, RunStatus::kSuccess) << ToString(strategy) << ": " << run.reason;
    EXPECT_TRUE(Verify(Problem::Make(s), run).ok()) << ToString(strategy);
    EXPECT_LE(run.iterations, 2) << ToString(strategy);
    ASSERT_TRUE(run.metrics.min_clearance.has_value());
    EXPECT_GT(*run.metrics.min_clearance, 1e-3);
    ExpectNoStackedCircumvents(run);
  }
}

TEST(StrategyTest, ProjectionClearsTask1InOneIteration) {
  const Scenario s = testing::Task1();
  const RunResult run = Solve(s, Strategy::kProjection);
  ASSERT_EQ(run.status, RunStatus::kSuccess) << run.reason;
  EXPECT_EQ(run.iterations, 1);
  // The window is the time y is inside the block's projection [2.5, 3.5], wider than the
  // time inside the block itself.
  const Circumvent& c = run.circumvents.front();
  const RunResult first = Solve(
      [&] {
        Scenario bare = s;
        bare.params.algorithm.max_iterations = 0;
        bare.params.algorithm.restarts = 0;
        return bare;
      }(),
      Strategy::kPaper);
  ASSERT_TRUE(first.log.front().hit.has_value());
  EXPECT_LE(c.t_enter, first.log.front().hit->t_enter);
  EXPECT_GE(c.t_exit, first.log.front().hit->t_exit);
}

// Reported as it is: the paper's rule fails on some seeds without restarts, and says why.
TEST(StrategyTest, PaperRuleOutcomeOnTask1And3IsReportedPerSeed) {
  for (const Scenario& base : {testing::Task1(), testing::Task3()}) {
    int failures = 0;
    for (std::uint64_t seed = 0; seed < 12; ++seed) {
      Scenario s = base;
      s.params.algorithm.seed = seed;
      s.params.algorithm.restarts = 0;
      const RunResult run = Solve(s, Strategy::kPaper);
      if (run.status != RunStatus::kSuccess) {
        ++failures;
        EXPECT_FALSE(run.reason.empty());
      } else {
        EXPECT_TRUE(Verify(Problem::Make(s), run).ok());
      }
    }
    EXPECT_GT(failures, 0) << base.name << ": the random rule is not infallible";
    EXPECT_LT(failures, 12) << base.name;
    // The projection rule has no draw: it solves it whatever the seed.
    EXPECT_EQ(Solve(base, Strategy::kProjection).status, RunStatus::kSuccess) << base.name;
  }
}

/// A wall from the lower face 0.25 ahead of the start, which lies inside the wall's
/// y-projection: the paper's rule picks y (entered at t = 0), the lower side (forced: the wall
/// touches the lower face), and the first hit comes before δt.
Scenario WallAtTheStart() {
  Scenario s = testing::EmptyArena(Vec({4.0, 0.5}), Vec({4.5, 1.0}), Vec({0.5, 0.5, 0.0}));
  s.obstacles.push_back(testing::BoxObstacle("wall", Vec({0.75, 0.0}), Vec({1.0, 3.0})));
  s.params.algorithm.strategy = Strategy::kPaper;
  return s;
}

// Issue 19: a hit before δt. As printed the window opens before t = 0, the bump has risen by
// then and the start lies below it, outside the funnel; clipped at t = 0 the start stays
// inside and the same forced choice succeeds.
TEST(StrategyTest, AHitBeforeTheTimeMarginIsClippedAtTheStart) {
  Scenario s = WallAtTheStart();
  s.params.algorithm.restarts = 0;
  s.params.circumvent.early_window = EarlyWindow::kPaper;
  const RunResult faithful = Synthesize(s).runs[0];
  ASSERT_FALSE(faithful.log.empty());
  ASSERT_TRUE(faithful.log.front().hit.has_value());
  EXPECT_LT(faithful.log.front().hit->t_enter, s.params.circumvent.margin_time);
  EXPECT_EQ(faithful.status, RunStatus::kFailed);
  EXPECT_NE(faithful.reason.find("not strictly inside the funnel at t = 0"), std::string::npos)
      << faithful.reason;

  s.params.circumvent.early_window = EarlyWindow::kClip;
  const Problem problem = Problem::Make(s);
  const RunResult clipped = Synthesize(problem).runs[0];
  ASSERT_EQ(clipped.status, RunStatus::kSuccess) << clipped.reason;
  EXPECT_TRUE(Verify(problem, clipped).ok());
  ASSERT_FALSE(clipped.circumvents.empty());
  const Circumvent& c = clipped.circumvents.front();
  EXPECT_EQ(c.dim, 1);
  EXPECT_LT(c.t_enter, s.params.circumvent.margin_time);
  EXPECT_NEAR(c.active_begin(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(c.active_end(), c.t_exit + s.params.circumvent.margin_time);
  // The funnel's lower bound at t = 0 is below the start (X's face plus ln 2/ν).
  EXPECT_LT(clipped.trajectory.lower.front()[1], s.starts[0][1]);
}

// Issue 19: every choice of the attempt was forced (no random draw), so the 10 restarts would
// repeat it exactly; they are not made, and the reason says so.
TEST(StrategyTest, AnAttemptWithOnlyForcedChoicesIsNotRepeated) {
  Scenario s = WallAtTheStart();
  s.params.circumvent.early_window = EarlyWindow::kPaper;  // fails, as above
  s.params.algorithm.restarts = 10;
  const RunResult run = Synthesize(s).runs[0];
  EXPECT_EQ(run.status, RunStatus::kFailed);
  EXPECT_EQ(run.attempts, 1);
  EXPECT_NE(run.reason.find("every choice was forced"), std::string::npos) << run.reason;
  // What the restarts would have given: the same failure (restarts = 0, the same seed).
  s.params.algorithm.restarts = 0;
  const RunResult once = Synthesize(s).runs[0];
  EXPECT_EQ(once.status, run.status);
  EXPECT_EQ(once.log.size(), run.log.size());
}

// With a random draw in the attempt the restarts are made: Task 1's paper rule fails on some
// seeds without restarts (its sides are drawn) and succeeds on all of them with them.
TEST(StrategyTest, AnAttemptWithARandomDrawIsRestarted) {
  int restarted = 0;
  for (std::uint64_t seed = 0; seed < 12; ++seed) {
    Scenario s = testing::Task1();
    s.params.algorithm.seed = seed;
    s.params.algorithm.strategy = Strategy::kPaper;
    const RunResult run = Synthesize(s).runs[0];
    EXPECT_EQ(run.status, RunStatus::kSuccess) << seed << ": " << run.reason;
    restarted += run.attempts > 1 ? 1 : 0;
  }
  EXPECT_GT(restarted, 0);
}

TEST(StrategyTest, DeterministicAndIndependentOfTheSeed) {
  Scenario s = testing::PaperFig();
  for (Strategy strategy : {Strategy::kProjection, Strategy::kSearch}) {
    s.params.algorithm.strategy = strategy;
    s.params.algorithm.seed = 1;
    const SynthesisResult a = Synthesize(s);
    s.params.algorithm.seed = 77;
    const SynthesisResult b = Synthesize(s);
    ASSERT_EQ(a.runs.size(), b.runs.size());
    for (std::size_t k = 0; k < a.runs.size(); ++k) {
      EXPECT_EQ(a.runs[k].status, b.runs[k].status);
      ASSERT_EQ(a.runs[k].circumvents.size(), b.runs[k].circumvents.size());
      for (std::size_t c = 0; c < a.runs[k].circumvents.size(); ++c) {
        EXPECT_EQ(a.runs[k].circumvents[c].t_enter, b.runs[k].circumvents[c].t_enter);
        EXPECT_EQ(a.runs[k].circumvents[c].side, b.runs[k].circumvents[c].side);
      }
    }
  }
}

TEST(StrategyTest, RandomArenasVerifiedAndMerged) {
  std::mt19937_64 rng(4242);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::map<Strategy, int> successes;
  int valid = 0;
  for (int index = 0; index < 60; ++index) {
    Scenario s = testing::EmptyArena(Vec({0, 0}), Vec({1, 1}), Vec({0.5, 0.5, 0.0}));
    const double tx = 3.2 + 1.2 * u(rng), ty = 0.3 + 4.2 * u(rng);
    s.target.box = {Vec({tx, ty}), Vec({tx + 0.5, ty + 0.5})};
    s.starts = {Vec({0.3 + 0.8 * u(rng), 0.3 + 4.4 * u(rng), 0.0})};
    for (int j = 0; j < 3; ++j) {
      const double x = 1.4 + 1.6 * u(rng), y = 4.0 * u(rng);
      s.obstacles.push_back(testing::BoxObstacle(std::string("b").append(std::to_string(j)),
                                                 Vec({x, y}), Vec({x + 0.3, y + 0.3 + u(rng)})));
    }
    s.params.algorithm.max_iterations = 10;
    s.params.algorithm.restarts = 1;
    if (!Validate(s).empty() || StartProblem(s, 0)) continue;
    ++valid;
    for (Strategy strategy : {Strategy::kPaper, Strategy::kProjection, Strategy::kSearch}) {
      const RunResult run = Solve(s, strategy);
      if (run.status == RunStatus::kSuccess) {
        ++successes[strategy];
        EXPECT_TRUE(Verify(Problem::Make(s), run).ok()) << ToString(strategy) << " arena " << index;
      }
      // Merged circumvents: search always; projection unless its fallback (the paper's rule) ran.
      if (strategy == Strategy::kSearch ||
          (strategy == Strategy::kProjection && run.attempts == 1)) {
        ExpectNoStackedCircumvents(run);
      }
      if (std::getenv("FUNNELRAS_VERBOSE") && run.status != RunStatus::kSuccess) {
        std::printf("arena %d %s: %s\n", index, ToString(strategy), run.reason.c_str());
      }
    }
  }
  EXPECT_GT(valid, 30);
  EXPECT_GE(successes[Strategy::kSearch], successes[Strategy::kPaper]);
  std::printf("random arenas: %d valid; successes paper %d, projection %d, search %d\n", valid,
              successes[Strategy::kPaper], successes[Strategy::kProjection],
              successes[Strategy::kSearch]);
}

TEST(InputLimitTest, GridStartsAtTheScenarioAndStaysInBounds) {
  const auto grid = InputTuningGrid(CircumventParams{});
  ASSERT_FALSE(grid.empty());
  EXPECT_DOUBLE_EQ(grid.front().smoothness, 0.001);
  EXPECT_DOUBLE_EQ(grid.front().margin_time, 0.1);
  for (std::size_t i = 1; i < grid.size(); ++i) {
    EXPECT_GE(grid[i].smoothness, grid[i - 1].smoothness);
    EXPECT_LE(grid[i].smoothness, 1.0);
    EXPECT_LE(grid[i].margin_time, 0.8 + 1e-12);
  }
  // A smoothness above the bound is tried as it is, and only it.
  CircumventParams gentle;
  gentle.smoothness = 2.0;
  for (const auto& setting : InputTuningGrid(gentle)) EXPECT_EQ(setting.smoothness, 2.0);
}

TEST(InputLimitTest, Task1IsTunedUnderALimitItsDefaultsExceed) {
  Scenario s = testing::Task1();
  s.params.algorithm.strategy = Strategy::kProjection;
  const RunResult free = Synthesize(s).runs[0];
  ASSERT_EQ(free.status, RunStatus::kSuccess) << free.reason;
  EXPECT_FALSE(free.input_limit.has_value());
  constexpr double kLimit = 20.0;
  ASSERT_GT(free.metrics.max_abs_input, kLimit) << "the steep default edges must need tuning";

  s.params.controller.input_limit = kLimit;
  const RunResult run = Synthesize(s).runs[0];
  ASSERT_EQ(run.status, RunStatus::kSuccess) << run.reason;
  ASSERT_TRUE(run.input_limit.has_value());
  const InputLimitReport& report = *run.input_limit;
  EXPECT_TRUE(report.met);
  EXPECT_LE(run.metrics.max_abs_input, kLimit);
  EXPECT_DOUBLE_EQ(report.peak, run.metrics.max_abs_input);
  EXPECT_GT(report.chosen.smoothness, s.params.circumvent.smoothness);
  for (const auto& c : run.circumvents) EXPECT_DOUBLE_EQ(c.smoothness, report.chosen.smoothness);
  // The returned controller is the tuned one, and it holds up on its own.
  Scenario tuned = s;
  tuned.params.circumvent.smoothness = report.chosen.smoothness;
  tuned.params.circumvent.margin_time = report.chosen.margin_time;
  EXPECT_TRUE(Verify(Problem::Make(tuned), run).ok());
}

TEST(InputLimitTest, AnUnreachableLimitFailsSayingTheLowestPeak) {
  Scenario s = testing::Task1();
  s.params.algorithm.strategy = Strategy::kProjection;
  s.params.controller.input_limit = 0.05;  // far below every peak the grid reaches
  const RunResult run = Synthesize(s).runs[0];
  EXPECT_EQ(run.status, RunStatus::kFailed);
  ASSERT_TRUE(run.input_limit.has_value());
  EXPECT_FALSE(run.input_limit->met);
  EXPECT_EQ(run.input_limit->tried, static_cast<int>(InputTuningGrid(s.params.circumvent).size()));
  EXPECT_GT(run.input_limit->peak, 0.05);
  EXPECT_NE(run.reason.find("lowest input peak"), std::string::npos) << run.reason;
  // What comes back is the best controller found, so the user sees how close it got.
  EXPECT_DOUBLE_EQ(run.metrics.max_abs_input, run.input_limit->peak);
}

TEST(InputLimitTest, NegativeLimitIsRefusedNamingTheField) {
  Scenario s = testing::Task1();
  s.params.controller.input_limit = -1.0;
  const auto errors = Validate(s);
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors.front().pointer, "/params/controller/input_limit");
}

}  // namespace
}  // namespace funnelras

namespace funnelras {
namespace {

TEST(RobotRadiusTest, ClearanceIsAtLeastTheRadius) {
  for (Strategy strategy : {Strategy::kPaper, Strategy::kProjection, Strategy::kSearch}) {
    Scenario s = testing::Task1();
    s.params.robot.radius = 0.15;
    s.params.algorithm.strategy = strategy;
    const RunResult run = Synthesize(s).runs[0];
    ASSERT_EQ(run.status, RunStatus::kSuccess) << ToString(strategy) << ": " << run.reason;
    const Verification v = Verify(Problem::Make(s), run);
    EXPECT_TRUE(v.ok()) << ToString(strategy) << ": "
                        << (v.violations.empty() ? "" : v.violations.front());
    // min_clearance is the gap between the disc and the obstacle.
    ASSERT_TRUE(run.metrics.min_clearance.has_value());
    EXPECT_GE(*run.metrics.min_clearance, Clearance(s)) << ToString(strategy);
    // And the disc stays inside the state space.
    for (const auto& x : run.trajectory.x) {
      EXPECT_GE(x.head(2).minCoeff(), 0.15);
      EXPECT_LE(x.head(2).maxCoeff(), 5.0 - 0.15);
    }
  }
}

TEST(RobotRadiusTest, APointRobotsControllerIsRejectedForADisc) {
  // A trajectory that passes an obstacle closer than the radius fails the disc's verifier.
  Scenario s = testing::PaperFig();
  const SynthesisResult points = Synthesize(s);
  const RunResult& close = points.runs[0];  // T1 passes 0.134 from wall-1
  ASSERT_EQ(close.status, RunStatus::kSuccess);
  ASSERT_TRUE(close.metrics.min_clearance.has_value());
  ASSERT_LT(*close.metrics.min_clearance, 0.2);
  s.params.robot.radius = 0.2;
  const Verification v = Verify(Problem::Make(s), close);
  EXPECT_FALSE(v.avoids_obstacles);
  ASSERT_FALSE(v.violations.empty());
  EXPECT_NE(v.violations.front().find("radius"), std::string::npos);
}

TEST(RobotRadiusTest, InflationAndValidation) {
  Scenario s = testing::PaperFig();
  s.obstacles.push_back({"tri", std::make_shared<PolygonShape>(std::vector<Eigen::Vector2d>{
                                    {0.5, 3.5}, {1.0, 3.5}, {0.75, 4.0}})});
  s.params.robot.radius = 0.1;
  const Scenario work = Inflated(s);
  EXPECT_EQ(work.state_space.lower, Vec({0.1, 0.1}));
  EXPECT_EQ(work.state_space.upper, Vec({4.9, 4.9}));
  for (std::size_t j = 0; j < s.obstacles.size(); ++j) {
    // A point 0.099 outside the original lies inside the grown shape; the grown shape is a
    // superset of the Minkowski sum.
    const Box b = s.obstacles[j].shape->BoundingBox();
    const Vector beside = Vec({b.lower[0] - 0.099, 0.5 * (b.lower[1] + b.upper[1])});
    if (s.obstacles[j].shape->SignedDistance(beside) < 0.1) {
      EXPECT_TRUE(work.obstacles[j].shape->Contains(beside)) << s.obstacles[j].id;
    }
  }
  s.params.robot.radius = 3.0;
  ASSERT_FALSE(Validate(s).empty());
  EXPECT_EQ(Validate(s).front().pointer, "/params/robot/radius");
  s.params.robot.radius = -0.1;
  EXPECT_EQ(Validate(s).front().pointer, "/params/robot/radius");
  // A start closer than the radius to an obstacle is rejected.
  s = testing::Task1();
  s.params.robot.radius = 0.3;
  s.starts[0] = Vec({1.8, 3.0, 0.0});  // 0.2 left of the block
  const auto problem = StartProblem(s, 0);
  ASSERT_TRUE(problem.has_value());
  EXPECT_NE(problem->message.find("radius"), std::string::npos);
}

}  // namespace
}  // namespace funnelras
