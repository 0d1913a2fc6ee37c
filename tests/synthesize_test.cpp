// The paper's cases end to end: the spec holds with clearance, checked by the verifier.
#include "funnelras/synthesize.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "funnelras/verify.h"
#include "test_util.h"

namespace funnelras {
namespace {

using testing::Vec;

void ExpectAllSucceed(const Scenario& s) {
  const SynthesisResult r = Synthesize(s);
  ASSERT_EQ(r.runs.size(), s.starts.size());
  for (std::size_t k = 0; k < r.runs.size(); ++k) {
    const RunResult& run = r.runs[k];
    EXPECT_EQ(run.status, RunStatus::kSuccess) << s.name << " run " << k << ": " << run.reason;
    const Verification v = Verify(Problem::Make(s), run);
    EXPECT_TRUE(v.ok()) << s.name << " run " << k << ": "
                        << (v.violations.empty() ? "" : v.violations.front());
    ASSERT_TRUE(run.metrics.min_clearance.has_value());
    EXPECT_GT(*run.metrics.min_clearance, 1e-3) << s.name << " run " << k;
    ASSERT_TRUE(run.metrics.reach_time.has_value());
    EXPECT_LT(*run.metrics.reach_time, s.params.algorithm.horizon);
    EXPECT_GT(run.metrics.min_funnel_margin, 0.0);
    EXPECT_EQ(run.iterations, static_cast<int>(run.circumvents.size()));
  }
}

TEST(SynthesizeTest, PaperFigure) { ExpectAllSucceed(testing::PaperFig()); }
TEST(SynthesizeTest, Task1) { ExpectAllSucceed(testing::Task1()); }
TEST(SynthesizeTest, Task2WallForcesTheSide) {
  const Scenario s = testing::Task2();
  ExpectAllSucceed(s);
  const SynthesisResult r = Synthesize(s);
  ASSERT_FALSE(r.runs[0].circumvents.empty());
  // The wall hangs from the top face: the circumvent must be on the upper bound of y.
  EXPECT_EQ(r.runs[0].circumvents[0].dim, 1);
  EXPECT_EQ(r.runs[0].circumvents[0].side, Side::kUpper);
  EXPECT_NE(r.runs[0].log[0].choice->why.find("upper face"), std::string::npos);
}

// The paper strategy on Task 3, reported as it is: this seed succeeds.
TEST(SynthesizeTest, Task3WithSeedOne) {
  const Scenario s = testing::Task3();
  const SynthesisResult r = Synthesize(s);
  EXPECT_EQ(r.runs[0].status, RunStatus::kSuccess) << r.runs[0].reason;
  EXPECT_TRUE(Verify(Problem::Make(s), r.runs[0]).ok());
}

bool SameRun(const RunResult& a, const RunResult& b) {
  if (a.status != b.status || a.circumvents.size() != b.circumvents.size()) return false;
  for (std::size_t k = 0; k < a.circumvents.size(); ++k) {
    const Circumvent &x = a.circumvents[k], &y = b.circumvents[k];
    if (x.dim != y.dim || x.side != y.side || x.center != y.center || x.radius != y.radius) return false;
  }
  return true;
}

// only_start gives a start the run the whole synthesis gives it: its random choices come from
// its own index's stream (one start copied four times draws differently each time).
TEST(SynthesizeTest, OnlyStartIsThatStartsRunOfTheWholeSynthesis) {
  Scenario s = testing::Task3();
  s.params.algorithm.strategy = Strategy::kPaper;
  s.starts = {s.starts[0], s.starts[0], s.starts[0], s.starts[0]};
  const SynthesisResult whole = Synthesize(s);
  bool streams_differ = false;
  for (std::size_t k = 0; k < s.starts.size(); ++k) {
    SynthesisOptions options;
    options.only_start = k;
    const SynthesisResult one = Synthesize(s, options);
    ASSERT_EQ(one.runs.size(), 1u);
    EXPECT_TRUE(SameRun(one.runs[0], whole.runs[k])) << "start " << k;
    streams_differ = streams_differ || !SameRun(whole.runs[k], whole.runs[0]);
  }
  EXPECT_TRUE(streams_differ) << "every copy drew the same: the test cannot tell the streams apart";
}

TEST(SynthesizeTest, NoObstacleNeedsNoCircumvent) {
  const Scenario s = testing::EmptyArena(Vec({4.0, 3.5}), Vec({4.5, 4.0}), Vec({1.0, 1.0, 0.5}));
  const SynthesisResult r = Synthesize(s);
  EXPECT_EQ(r.runs[0].status, RunStatus::kSuccess);
  EXPECT_EQ(r.runs[0].iterations, 0);
  EXPECT_FALSE(r.runs[0].metrics.min_clearance.has_value());
}

TEST(SynthesizeTest, DeterministicBySeed) {
  Scenario s = testing::Task1();
  const SynthesisResult a = Synthesize(s);
  const SynthesisResult b = Synthesize(s);
  ASSERT_EQ(a.runs[0].circumvents.size(), b.runs[0].circumvents.size());
  for (std::size_t k = 0; k < a.runs[0].circumvents.size(); ++k) {
    EXPECT_EQ(a.runs[0].circumvents[k].side, b.runs[0].circumvents[k].side);
    EXPECT_EQ(a.runs[0].circumvents[k].t_enter, b.runs[0].circumvents[k].t_enter);
  }
  EXPECT_EQ(a.runs[0].trajectory.x.back(), b.runs[0].trajectory.x.back());
  // Different seeds draw different sides somewhere in 0..11 (the draws are real).
  std::set<std::string> logs;
  for (std::uint64_t seed = 0; seed < 12; ++seed) {
    s.params.algorithm.seed = seed;
    s.params.algorithm.restarts = 0;
    std::string sides;
    const SynthesisResult result = Synthesize(s);
    for (const auto& c : result.runs[0].circumvents) sides += ToString(c.side);
    logs.insert(sides);
  }
  EXPECT_GT(logs.size(), 1u);
}

TEST(SynthesizeTest, BadStartIsRejectedWithItsPointerAndOthersStillRun) {
  Scenario s = testing::Task1();
  s.starts = {Vec({2.5, 3.0, 0.0}), Vec({1.0, 2.0, 0.0}), Vec({6.0, 1.0, 0.0})};
  const SynthesisResult r = Synthesize(s);
  EXPECT_EQ(r.runs[0].status, RunStatus::kRejected);
  EXPECT_EQ(r.runs[0].pointer, "/starts/0");
  EXPECT_NE(r.runs[0].reason.find("block"), std::string::npos);
  EXPECT_EQ(r.runs[1].status, RunStatus::kSuccess);
  EXPECT_EQ(r.runs[2].status, RunStatus::kRejected);
  EXPECT_EQ(r.runs[2].pointer, "/starts/2");
}

TEST(SynthesizeTest, IterationCapIsReportedAsFailureWithReason) {
  Scenario s = testing::Task1();
  s.params.algorithm.max_iterations = 0;
  s.params.algorithm.restarts = 1;
  const SynthesisResult r = Synthesize(s);
  const RunResult& run = r.runs[0];
  EXPECT_EQ(run.status, RunStatus::kFailed);
  // No choice was made, so none was drawn: the restart would repeat the attempt.
  EXPECT_EQ(run.attempts, 1);
  EXPECT_NE(run.reason.find("every choice was forced"), std::string::npos) << run.reason;
  EXPECT_NE(run.reason.find("iteration cap"), std::string::npos) << run.reason;
  EXPECT_NE(run.reason.find("block"), std::string::npos) << run.reason;
  // The failed trajectory really enters the block.
  EXPECT_FALSE(Verify(Problem::Make(s), run).ok());
  ASSERT_TRUE(run.log.front().hit.has_value());
  EXPECT_EQ(run.log.front().hit->obstacle_id, "block");
}

TEST(SynthesizeTest, DeadlineStopsAndMarksThePartialResult) {
  const Scenario s = testing::PaperFig();
  std::atomic<bool> cancel{true};
  const SynthesisResult r = Synthesize(s, {}, StopCondition(std::nullopt, &cancel));
  EXPECT_TRUE(r.stopped);
  // The first start is cut short; the others are never begun, and say so.
  ASSERT_EQ(r.runs.size(), 3u);
  EXPECT_EQ(r.runs[0].status, RunStatus::kStopped) << r.runs[0].reason;
  for (std::size_t k = 1; k < r.runs.size(); ++k) {
    EXPECT_EQ(r.runs[k].status, RunStatus::kNotAttempted) << r.runs[k].reason;
    EXPECT_EQ(r.runs[k].attempts, 0);
    EXPECT_EQ(r.runs[k].reason.rfind("not attempted", 0), 0u) << r.runs[k].reason;
    EXPECT_TRUE(r.runs[k].trajectory.empty());
  }
  EXPECT_STREQ(ToString(RunStatus::kNotAttempted), "not_attempted");
  EXPECT_FALSE(r.warnings.empty());
}

// on_run sees each run once it is final, in start order, the same run the result holds, and
// before the next start is begun (a rejected start's run too): what a stream sends first is
// never revised.
TEST(SynthesizeTest, EachRunIsHandedOverAsSoonAsItIsFinal) {
  Scenario s = testing::Task1();
  s.starts = {Vec({1.0, 2.0, 0.0}), Vec({2.5, 3.0, 0.0}), Vec({1.0, 2.5, 0.0})};
  std::vector<RunResult> seen;
  std::vector<std::size_t> order;
  SynthesisOptions options;
  options.on_run = [&](std::size_t index, const RunResult& run) {
    order.push_back(index);
    seen.push_back(run);
  };
  const SynthesisResult r = Synthesize(s, options);
  ASSERT_EQ(order, (std::vector<std::size_t>{0, 1, 2}));
  ASSERT_EQ(r.runs.size(), 3u);
  EXPECT_EQ(seen[1].status, RunStatus::kRejected);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(seen[k].status, r.runs[k].status) << k;
    EXPECT_EQ(seen[k].reason, r.runs[k].reason) << k;
    EXPECT_EQ(seen[k].trajectory.size(), r.runs[k].trajectory.size()) << k;
    EXPECT_EQ(seen[k].circumvents.size(), r.runs[k].circumvents.size()) << k;
  }
}

// The same run, every number of it: outcome, circumvents, log and trajectory.
void ExpectSameRun(const RunResult& a, const RunResult& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.reason, b.reason);
  EXPECT_EQ(a.attempts, b.attempts);
  EXPECT_EQ(a.end, b.end);
  ASSERT_EQ(a.circumvents.size(), b.circumvents.size());
  for (std::size_t c = 0; c < a.circumvents.size(); ++c) {
    EXPECT_EQ(a.circumvents[c].obstacle, b.circumvents[c].obstacle);
    EXPECT_EQ(a.circumvents[c].dim, b.circumvents[c].dim);
    EXPECT_EQ(a.circumvents[c].side, b.circumvents[c].side);
    EXPECT_EQ(a.circumvents[c].t_enter, b.circumvents[c].t_enter);
    EXPECT_EQ(a.circumvents[c].t_exit, b.circumvents[c].t_exit);
  }
  ASSERT_EQ(a.log.size(), b.log.size());
  for (std::size_t j = 0; j < a.log.size(); ++j) {
    EXPECT_EQ(a.log[j].outcome, b.log[j].outcome) << "iteration " << j;
    ASSERT_EQ(a.log[j].hit.has_value(), b.log[j].hit.has_value()) << "iteration " << j;
    if (a.log[j].hit) {
      EXPECT_EQ(a.log[j].hit->obstacle, b.log[j].hit->obstacle);
      EXPECT_EQ(a.log[j].hit->t_enter, b.log[j].hit->t_enter);
      EXPECT_EQ(a.log[j].hit->t_exit, b.log[j].hit->t_exit);
    }
  }
  EXPECT_EQ(a.trajectory.t, b.trajectory.t);
  ASSERT_EQ(a.trajectory.x.size(), b.trajectory.x.size());
  for (std::size_t j = 0; j < a.trajectory.x.size(); ++j) {
    ASSERT_EQ(a.trajectory.x[j], b.trajectory.x[j]) << "sample " << j;
  }
  EXPECT_EQ(a.metrics.max_abs_input, b.metrics.max_abs_input);
  EXPECT_EQ(a.metrics.min_clearance, b.metrics.min_clearance);
}

// The starts side by side: each run is the one the single thread gives (its draws are its own
// index's), every number of it, and on_run still sees them in start order on the caller's
// thread, a rejected start among them.
TEST(SynthesizeTest, TheSameRunsWhateverTheThreadCount) {
  for (Scenario s : {testing::PaperFig(), testing::Task3()}) {
    s.starts.insert(s.starts.begin() + 1, Vec({-1.0, 2.0, 0.0}));  // outside X: rejected
    SCOPED_TRACE(s.name);
    const SynthesisResult one = Synthesize(s);
    for (const std::size_t threads : {2u, 3u, 8u}) {
      SCOPED_TRACE(threads);
      SynthesisOptions options;
      options.threads = threads;
      std::vector<std::size_t> order;
      bool on_caller = true;
      const auto caller = std::this_thread::get_id();
      options.on_run = [&](std::size_t index, const RunResult&) {
        order.push_back(index);
        on_caller = on_caller && std::this_thread::get_id() == caller;
      };
      const SynthesisResult many = Synthesize(s, options);
      std::vector<std::size_t> all(s.starts.size());
      for (std::size_t k = 0; k < all.size(); ++k) all[k] = k;
      EXPECT_EQ(order, all);
      EXPECT_TRUE(on_caller);
      ASSERT_EQ(many.runs.size(), one.runs.size());
      EXPECT_EQ(many.stopped, one.stopped);
      EXPECT_EQ(many.warnings, one.warnings);
      for (std::size_t k = 0; k < one.runs.size(); ++k) {
        SCOPED_TRACE(k);
        ExpectSameRun(one.runs[k], many.runs[k]);
      }
    }
  }
}

// paper-fig with T1 walled into its corner: T1 has no controller and works until it is
// stopped (a generous iteration cap and a million restarts, minutes of work), while T2 and T3 take milliseconds.
Scenario FirstStartCaged() {
  Scenario s = testing::PaperFig();
  s.params.algorithm.strategy = Strategy::kPaper;
  s.params.algorithm.max_iterations = 200;
  s.params.algorithm.restarts = 1000000;
  using testing::BoxObstacle;
  // with the state space's lower faces, two walls close T1's corner (far enough from the start
  // that the first hit comes after δt, so every attempt simulates)
  s.obstacles.push_back(BoxObstacle("cage-n", Vec({0.0, 1.2}), Vec({1.3, 1.3})));
  s.obstacles.push_back(BoxObstacle("cage-e", Vec({1.2, 0.0}), Vec({1.3, 1.3})));
  return s;
}

// Without a share, a hopeless first start spends the whole deadline and the others are never
// begun; with share_time it gets its third, says so, and the others still run and succeed.
TEST(SynthesizeTest, SharedTimeLetsTheLaterStartsRunAfterAHopelessOne) {
  const Scenario s = FirstStartCaged();
  const auto budget = std::chrono::milliseconds(1500);
  const SynthesisResult plain = Synthesize(s, {}, StopCondition::After(budget));
  ASSERT_EQ(plain.runs.size(), 3u);
  EXPECT_EQ(plain.runs[0].status, RunStatus::kStopped) << plain.runs[0].reason;
  EXPECT_EQ(plain.runs[1].status, RunStatus::kNotAttempted);
  EXPECT_EQ(plain.runs[2].status, RunStatus::kNotAttempted);

  SynthesisOptions options;
  options.share_time = true;
  const SynthesisResult shared = Synthesize(s, options, StopCondition::After(budget));
  ASSERT_EQ(shared.runs.size(), 3u);
  EXPECT_EQ(shared.runs[0].status, RunStatus::kStopped);
  EXPECT_NE(shared.runs[0].reason.find("its share of the time left"), std::string::npos)
      << shared.runs[0].reason;
  EXPECT_NE(shared.runs[0].reason.find("for 3 starts; the later starts still run"),
            std::string::npos)
      << shared.runs[0].reason;
  EXPECT_EQ(shared.runs[1].status, RunStatus::kSuccess) << shared.runs[1].reason;
  EXPECT_EQ(shared.runs[2].status, RunStatus::kSuccess) << shared.runs[2].reason;
  EXPECT_TRUE(shared.stopped);
  ASSERT_EQ(shared.warnings.size(), 1u);
  EXPECT_NE(shared.warnings[0].find("1 start(s) stopped after their own share"),
            std::string::npos);

  // On two threads T1's share is two thirds of the time (T2 runs beside it, T3 after T2).
  options.threads = 2;
  const SynthesisResult side_by_side = Synthesize(s, options, StopCondition::After(budget));
  ASSERT_EQ(side_by_side.runs.size(), 3u);
  EXPECT_EQ(side_by_side.runs[0].status, RunStatus::kStopped);
  EXPECT_NE(side_by_side.runs[0].reason.find("for 3 starts on 2 threads; the later starts still run"),
            std::string::npos)
      << side_by_side.runs[0].reason;
  EXPECT_EQ(side_by_side.runs[1].status, RunStatus::kSuccess) << side_by_side.runs[1].reason;
  EXPECT_EQ(side_by_side.runs[2].status, RunStatus::kSuccess) << side_by_side.runs[2].reason;
}

// A budget per start, without any deadline: the same, named as the budget. The budget is far
// above what T2 and T3 need even under a sanitizer on a loaded machine (300 ms was not: CI saw
// T2 stopped while verifying), as only the caged T1 may meet it.
TEST(SynthesizeTest, ARunBudgetStopsOneStartAndTheOthersStillRun) {
  SynthesisOptions options;
  options.run_budget = std::chrono::milliseconds(2000);
  const SynthesisResult r = Synthesize(FirstStartCaged(), options);
  ASSERT_EQ(r.runs.size(), 3u);
  EXPECT_EQ(r.runs[0].status, RunStatus::kStopped);
  EXPECT_NE(r.runs[0].reason.find("its budget of 2000 ms per start"), std::string::npos)
      << r.runs[0].reason;
  EXPECT_EQ(r.runs[1].status, RunStatus::kSuccess) << r.runs[1].reason;
  EXPECT_EQ(r.runs[2].status, RunStatus::kSuccess) << r.runs[2].reason;
}

// A deadline already past: every strategy, with and without input-limit tuning, stops in its
// first simulation's first poll (one log entry, the start sample alone) and reports stopped
// with a reason, never success. Promptness is counted in work, not timed.
TEST(SynthesizeTest, AnExpiredDeadlineStopsEveryStrategyAtOnceAndNeverSucceeds) {
  const StopCondition expired(StopCondition::Clock::now() - std::chrono::seconds(1), nullptr);
  for (Strategy strategy : {Strategy::kPaper, Strategy::kProjection, Strategy::kSearch}) {
    for (double input_limit : {0.0, 50.0}) {
      Scenario s = testing::PaperFig();
      s.params.algorithm.strategy = strategy;
      s.params.controller.input_limit = input_limit;
      SCOPED_TRACE(std::string(ToString(strategy)) + ", input limit " + std::to_string(input_limit));
      const SynthesisResult r = Synthesize(s, {}, expired);
      EXPECT_TRUE(r.stopped);
      ASSERT_EQ(r.runs.size(), s.starts.size());
      for (std::size_t k = 0; k < r.runs.size(); ++k) {
        const RunResult& run = r.runs[k];
        EXPECT_EQ(run.status, k == 0 ? RunStatus::kStopped : RunStatus::kNotAttempted) << run.reason;
        EXPECT_NE(run.reason.find(k == 0 ? "stopped" : "not attempted"), std::string::npos)
            << run.reason;
        EXPECT_LE(run.log.size(), 1u);
        EXPECT_LE(run.trajectory.size(), 1u);
      }
    }
  }
}

TEST(SynthesizeTest, InvalidScenarioThrowsWithPointers) {
  Scenario s = testing::Task1();
  s.target.box.upper[0] = 5.5;
  try {
    Synthesize(s);
    FAIL() << "expected ScenarioError";
  } catch (const ScenarioError& e) {
    ASSERT_FALSE(e.errors().empty());
    EXPECT_EQ(e.errors().front().pointer, "/target");
  }
}

TEST(SynthesizeTest, LogExplainsEveryChoice) {
  const SynthesisResult r = Synthesize(testing::PaperFig());
  for (const auto& run : r.runs) {
    ASSERT_FALSE(run.log.empty());
    EXPECT_EQ(run.log.back().outcome, "reach, avoid and stay hold");
    for (const auto& record : run.log) {
      if (record.choice) {
        EXPECT_TRUE(record.hit.has_value());
        EXPECT_FALSE(record.choice->why.empty());
      }
    }
  }
}

}  // namespace
}  // namespace funnelras

namespace funnelras {
namespace {

// Task 1 by the paper's rule with seeds 0 to n - 1 and `restarts` restarts, and the caged start
// at the iteration cap (4) with `caged_restarts`: cases that fail for some seeds.
std::vector<Scenario> SeedsAndCage(std::uint64_t n, int restarts, int caged_restarts) {
  std::vector<Scenario> cases;
  for (std::uint64_t seed = 0; seed < n; ++seed) {
    Scenario s = testing::Task1();
    s.name = "task1 seed " + std::to_string(seed);
    s.params.algorithm.strategy = Strategy::kPaper;
    s.params.algorithm.seed = seed;
    s.params.algorithm.restarts = restarts;
    cases.push_back(s);
  }
  Scenario caged = FirstStartCaged();
  caged.params.algorithm.max_iterations = 4;
  caged.params.algorithm.restarts = caged_restarts;
  caged.starts.resize(1);
  cases.push_back(caged);
  return cases;
}

// Each case once more, by the projection rule.
void AddByProjection(std::vector<Scenario>* cases) {
  for (std::size_t k = 0, paper = cases->size(); k < paper; ++k) {
    Scenario by_projection = (*cases)[k];
    by_projection.name += " by projection";
    by_projection.params.algorithm.strategy = Strategy::kProjection;
    cases->push_back(by_projection);
  }
}

// The paper's and the projection rule end a hit path's simulation once its first hit is final
// (Simulate's first_hit; the projection rule once the path is apart from the hit obstacle in
// two components), and publish a failed run's last path whole. Kept iteration trajectories
// turn that off (the inspector draws whole paths): both ways give the same runs, every number
// of them, on successes and on failures (Task 1 without restarts fails for some seeds, the
// caged start at the iteration cap), by either strategy.
TEST(SynthesizeTest, EndingHitPathsEarlyChangesNoRun) {
  std::vector<Scenario> cases = {testing::PaperFig(), testing::Task3()};
  for (Scenario& s : SeedsAndCage(8, 0, 1)) cases.push_back(std::move(s));
  // Three walls in paper-fig's arena (a random arena of the 80 compared by hand): with the
  // projection rule's path ended once apart from the hit obstacle in one component only,
  // one of its windows would look as if it ran to the end.
  Scenario walls = testing::PaperFig();
  walls.name = "three walls";
  walls.obstacles = {testing::BoxObstacle("o0", Vec({2.235, 1.908}), Vec({2.438, 3.107})),
                     testing::BoxObstacle("o1", Vec({1.287, 2.333}), Vec({1.514, 4.088})),
                     testing::BoxObstacle("o2", Vec({1.655, 1.829}), Vec({2.012, 3.679}))};
  walls.starts = {Vec({0.339, 4.494, 0.0}), Vec({0.899, 3.451, 0.0}), Vec({0.855, 2.81, 0.0})};
  walls.params.algorithm.seed = 27;
  cases.push_back(walls);
  AddByProjection(&cases);
  int failures = 0;
  for (const Scenario& s : cases) {
    SCOPED_TRACE(s.name);
    SynthesisOptions whole_paths;
    whole_paths.keep_iteration_trajectories = true;
    const SynthesisResult early = Synthesize(s);
    const SynthesisResult whole = Synthesize(s, whole_paths);
    ASSERT_EQ(early.runs.size(), whole.runs.size());
    for (std::size_t k = 0; k < early.runs.size(); ++k) {
      SCOPED_TRACE(k);
      failures += early.runs[k].status == RunStatus::kFailed;
      ExpectSameRun(early.runs[k], whole.runs[k]);
    }
  }
  EXPECT_GE(failures, 2);  // the failures' last paths are published whole
}

// An evaluation asked for again is the one made before (SynthesisOptions::reuse_evaluations):
// every run comes out the same, every number of it, as when each one is simulated anew. The
// cases restart often: paper-fig with wall-1 lifted off the floor (five attempts draw the same
// first side and leave the state space alike before a sixth succeeds), Task 1 with seeds 0-5
// and three restarts, the caged start at the iteration cap; by the paper's rule and by
// projection (which falls back to it), and once with the iteration paths kept.
TEST(SynthesizeTest, ReusingEvaluationsChangesNoRun) {
  Scenario lifted = testing::PaperFig();
  lifted.name = "wall-1 lifted";
  for (auto& o : lifted.obstacles) {
    if (o.id == "wall-1") o = testing::BoxObstacle("wall-1", Vec({1.5, 0.05}), Vec({1.75, 3.05}));
  }
  std::vector<Scenario> cases = SeedsAndCage(6, 3, 3);
  cases.insert(cases.begin(), lifted);
  AddByProjection(&cases);
  int restarted = 0, failures = 0;
  for (const Scenario& s : cases) {
    for (const bool keep : {false, true}) {
      if (keep && s.name != lifted.name) continue;
      SCOPED_TRACE(s.name + (keep ? ", iteration paths kept" : ""));
      SynthesisOptions reused, anew;
      reused.keep_iteration_trajectories = anew.keep_iteration_trajectories = keep;
      anew.reuse_evaluations = false;
      const SynthesisResult a = Synthesize(s, reused);
      const SynthesisResult b = Synthesize(s, anew);
      ASSERT_EQ(a.runs.size(), b.runs.size());
      for (std::size_t k = 0; k < a.runs.size(); ++k) {
        SCOPED_TRACE(k);
        restarted += a.runs[k].attempts > 1;
        failures += a.runs[k].status == RunStatus::kFailed;
        ExpectSameRun(a.runs[k], b.runs[k]);
        ASSERT_EQ(a.runs[k].log.size(), b.runs[k].log.size());
        for (std::size_t j = 0; j < a.runs[k].log.size(); ++j) {
          EXPECT_EQ(a.runs[k].log[j].attempt, b.runs[k].log[j].attempt);
          const auto& ta = a.runs[k].log[j].trajectory;
          const auto& tb = b.runs[k].log[j].trajectory;
          ASSERT_EQ(ta.has_value(), keep) << j;
          ASSERT_EQ(tb.has_value(), keep) << j;
          if (keep) {
            EXPECT_EQ(ta->t, tb->t) << j;
          }
        }
      }
    }
  }
  EXPECT_GE(restarted, 4);
  EXPECT_GE(failures, 2);
}

}  // namespace
}  // namespace funnelras
