#include "funnelras/simulate.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

#include "funnelras/synthesize.h"
#include "funnelras/verify.h"
#include "test_util.h"

namespace funnelras {
namespace {

using testing::Vec;

SimulationResult SimulateCase(
    const Scenario& s, const std::vector<Circumvent>& circumvents,
    const SimulationOptions& options = {}, const StopCondition& stop = {},
    std::function<std::optional<int>(const Trajectory&)> first_hit = {}, int first_hit_apart = 1) {
  const Problem problem = Problem::Make(s);
  const AdaptiveFunnel funnel = BuildFunnel(problem, circumvents);
  return Simulate({.model = problem.model(),
                   .funnel = funnel,
                   .gain = s.params.controller.gain,
                   .x0 = s.starts[0],
                   .horizon = s.params.algorithm.horizon,
                   .target = s.target.box,
                   .obstacles = s.obstacles,
                   .first_hit = std::move(first_hit),
                   .first_hit_apart = first_hit_apart},
                  options, stop);
}

Circumvent Task1LowerBump(const Scenario& s, double t_enter, double t_exit) {
  return MakeCircumvent(0, "block", 1, Side::kLower, t_enter, t_exit, 2.5, 3.5, s.state_space,
                        s.params.circumvent);
}

// The test's own hit test of a trajectory's chords (the first two components): the obstacle
// whose chord is entered first, its entry and its last exit.
struct ChordHit {
  int obstacle = -1;
  double t_enter = 0.0;
  double t_exit = 0.0;
};
std::optional<ChordHit> FirstChordHit(const Trajectory& tr, const std::vector<Obstacle>& obstacles) {
  std::optional<ChordHit> first;
  for (std::size_t j = 0; j < obstacles.size(); ++j) {
    std::optional<ChordHit> hit;
    for (std::size_t k = 1; k < tr.size(); ++k) {
      const Vector a = tr.x[k - 1].head(2);
      const Vector b = tr.x[k].head(2);
      const auto clip = obstacles[j].shape->Clip(a, b);
      if (!clip) continue;
      const double h = tr.t[k] - tr.t[k - 1];
      if (!hit) hit = ChordHit{static_cast<int>(j), tr.t[k - 1] + clip->s_in * h, 0.0};
      hit->t_exit = tr.t[k - 1] + clip->s_out * h;
    }
    if (hit && (!first || hit->t_enter < first->t_enter)) first = hit;
  }
  return first;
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
  EXPECT_GT(ComputeMetrics(Problem::Make(s), tr).max_abs_input, 100.0);
}

TEST(SimulateTest, OptionsAreChecked) {
  const Scenario s = testing::Task1();
  for (auto spoil : std::vector<void (*)(SimulationOptions*)>{
           [](SimulationOptions* o) { o->sample_step = 0.0; },
           [](SimulationOptions* o) { o->rel_tol = -1.0; },
           [](SimulationOptions* o) { o->max_step = std::nan(""); },
           [](SimulationOptions* o) { o->dense_tolerance = 0.0; },
           [](SimulationOptions* o) { o->max_steps = 0; }}) {
    SimulationOptions options;
    spoil(&options);
    EXPECT_THROW(SimulateCase(s, {}, options), std::invalid_argument);
  }
  EXPECT_NO_THROW(SimulateCase(s, {}, SimulationOptions{}));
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

// The same plant once declared driftless and once not: skipping f ≡ 0 changes nothing, and
// a driftless model's Drift is never called.
TEST(SimulateTest, ADriftlessModelSkipsItsDriftAndKeepsItsTrajectory) {
  class Plant : public ControlAffineModel {
   public:
    explicit Plant(bool driftless) : driftless_(driftless) {}
    std::string kind() const override { return "test_plant"; }
    int state_size() const override { return 3; }
    int input_size() const override { return 3; }
    const std::vector<int>& constrained() const override { return constrained_; }
    bool driftless() const override { return driftless_; }
    mutable long drift_calls = 0;

   protected:
    void DoDrift(const Eigen::Ref<const Eigen::VectorXd>&,
                 Eigen::Ref<Eigen::VectorXd> f) const override {
      ++drift_calls;
      f.setZero();
    }
    void DoInputMatrix(const Eigen::Ref<const Eigen::VectorXd>&,
                       Eigen::Ref<Eigen::MatrixXd> g) const override {
      g.setIdentity();
    }

   private:
    bool driftless_;
    std::vector<int> constrained_{0, 1};
  };
  const Scenario s = testing::Task1();
  const Problem problem = Problem::Make(s);
  const AdaptiveFunnel funnel = BuildFunnel(problem, {Task1LowerBump(s, 0.5, 1.5)});
  std::vector<SimulationResult> runs;
  std::vector<long> calls;
  for (const bool driftless : {false, true}) {
    const Plant plant(driftless);
    runs.push_back(Simulate({.model = plant, .funnel = funnel, .gain = s.params.controller.gain,
                             .x0 = s.starts[0], .horizon = s.params.algorithm.horizon,
                             .target = s.target.box, .obstacles = s.obstacles}));
    calls.push_back(plant.drift_calls);
  }
  EXPECT_GT(calls[0], 100);
  EXPECT_EQ(calls[1], 0);
  ASSERT_EQ(runs[0].trajectory.size(), runs[1].trajectory.size());
  for (std::size_t k = 0; k < runs[0].trajectory.size(); ++k) {
    ASSERT_EQ(runs[0].trajectory.t[k], runs[1].trajectory.t[k]);
    ASSERT_EQ(runs[0].trajectory.x[k], runs[1].trajectory.x[k]) << "sample " << k;
    ASSERT_EQ(runs[0].trajectory.u[k], runs[1].trajectory.u[k]) << "sample " << k;
  }
}

// Each recorded sample at a step's end is the stepper's own last evaluation there (the FSAL
// stage), not a second one: beyond the stepper's evaluations, about one per sample remains
// (the midpoint check) and a few for the gaps halved on the edges (1.5 per sample here).
// Evaluating every sample afresh, as before, cost over two per sample.
TEST(SimulateTest, SamplesReuseTheStepperEvaluationAtTheStepEnd) {
  const Scenario s = testing::Task1();
  const SimulationResult r = SimulateCase(s, {Task1LowerBump(s, 0.5, 1.5)});
  ASSERT_NE(r.status, SimulationStatus::kFailed) << r.reason;
  const long extra = r.evaluations - r.rhs_evaluations;
  const auto samples = static_cast<long>(r.trajectory.size());
  EXPECT_GT(extra, samples / 2);  // the midpoint checks ran
  EXPECT_LT(extra, samples * 7 / 4) << extra << " evaluations for " << samples << " samples";
}

TEST(SimulateTest, HermiteDenseOutputInterpolatesSamples) {
  const Scenario s = testing::Task1();
  const SimulationResult r = SimulateCase(s, {Task1LowerBump(s, 0.5, 1.5)});
  const Trajectory& tr = r.trajectory;
  ASSERT_GT(tr.size(), 10u);
  EXPECT_EQ(tr.StateAt(tr.t[5]), tr.x[5]);
  // The cubic Hermite's midpoint, H(½) = (x_a + x_b)/2 + h (ẋ_a − ẋ_b)/8, where the velocity
  // changes most (the steep edge): linear interpolation would miss it by the second term.
  std::size_t k = 0;
  double turn = 0.0;
  for (std::size_t j = 0; j + 1 < tr.size(); ++j) {
    const double d = (tr.t[j + 1] - tr.t[j]) * (tr.xdot[j] - tr.xdot[j + 1]).norm();
    if (d > turn) {
      turn = d;
      k = j;
    }
  }
  const double h = tr.t[k + 1] - tr.t[k];
  const Vector hermite = 0.5 * (tr.x[k] + tr.x[k + 1]) + 0.125 * h * (tr.xdot[k] - tr.xdot[k + 1]);
  const Vector mid = tr.StateAt(tr.t[k] + 0.5 * h);
  EXPECT_LT((mid - hermite).norm(), 1e-12);
  EXPECT_GT((mid - 0.5 * (tr.x[k] + tr.x[k + 1])).norm(), 1e-9);
}

TEST(SimulateTest, TheDenseOutputFollowsAFinerSimulationBetweenSamples) {
  // The simulator adds samples until the Hermite path agrees with the integrator's own dense
  // output; against a run 1e4 times tighter with samples every millisecond, the path between
  // the samples stays within the stated clearance tolerance (1e-4 of the arena's side).
  const Scenario s = testing::Task1();
  const std::vector<Circumvent> bump = {Task1LowerBump(s, 0.5, 1.5)};
  const Trajectory coarse = SimulateCase(s, bump).trajectory;
  SimulationOptions fine_options;
  fine_options.rel_tol = 1e-10;
  fine_options.abs_tol = 1e-11;
  fine_options.sample_step = 1e-3;
  const Trajectory fine = SimulateCase(s, bump, fine_options).trajectory;
  double worst = 0.0;
  const double end = std::min(coarse.t_end(), fine.t_end());
  for (std::size_t k = 0; k + 1 < coarse.size() && coarse.t[k + 1] <= end; ++k) {
    const double t = 0.5 * (coarse.t[k] + coarse.t[k + 1]);
    worst = std::max(worst, (coarse.StateAt(t) - fine.StateAt(t)).head(2).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, ClearanceTolerance(s));
  std::printf("coarse vs fine dense output: largest gap at a midpoint %.3g\n", worst);
}

}  // namespace
}  // namespace funnelras

namespace funnelras {
namespace {

// Algorithm 1's early end: a path that has met an obstacle ends once the box it stays in is
// apart from that obstacle. Its trajectory is the whole run's, sample for sample, up to there,
// and the whole run's first hit (obstacle, entry, last exit) is the prefix's, by the test's own
// chord test; also when the hit test names the obstacle from the first step on (the end waits
// for the box, not for the hit test). A hit test that never names one changes nothing.
TEST(SimulateTest, AHitPathEndsOnceItsFirstHitIsFinal) {
  for (const Scenario& s : {testing::PaperFig(), testing::Task1()}) {
    SCOPED_TRACE(s.name);
    int asked = 0;
    enum class Answer { kPrefix, kFromTheStart, kNever };
    std::optional<ChordHit> whole_hit;
    const auto run = [&](Answer answer) {
      std::function<std::optional<int>(const Trajectory&)> first_hit =
          [&](const Trajectory& prefix) -> std::optional<int> {
        ++asked;
        if (answer == Answer::kNever) return std::nullopt;
        if (answer == Answer::kFromTheStart) return whole_hit->obstacle;
        const auto hit = FirstChordHit(prefix, s.obstacles);
        if (!hit) return std::nullopt;
        return hit->obstacle;
      };
      return SimulateCase(s, {}, {}, {}, first_hit);
    };
    const SimulationResult whole = SimulateCase(s, {});
    ASSERT_EQ(whole.status, SimulationStatus::kCertified) << whole.reason;
    whole_hit = FirstChordHit(whole.trajectory, s.obstacles);
    ASSERT_TRUE(whole_hit.has_value()) << "the start's straight path should meet an obstacle";

    for (const Answer answer : {Answer::kPrefix, Answer::kFromTheStart}) {
      SCOPED_TRACE(answer == Answer::kPrefix ? "the prefix's hit" : "the hit from the start");
      const SimulationResult settled = run(answer);
      EXPECT_EQ(settled.status, SimulationStatus::kSettled);
      const Trajectory& prefix = settled.trajectory;
      ASSERT_LT(prefix.size(), whole.trajectory.size());
      EXPECT_LT(prefix.t_end(), 0.5 * whole.trajectory.t_end());
      for (std::size_t k = 0; k < prefix.size(); ++k) {
        ASSERT_EQ(prefix.t[k], whole.trajectory.t[k]) << k;
        ASSERT_EQ(prefix.x[k], whole.trajectory.x[k]) << k;
        ASSERT_EQ(prefix.u[k], whole.trajectory.u[k]) << k;
      }
      const auto prefix_hit = FirstChordHit(prefix, s.obstacles);
      ASSERT_TRUE(prefix_hit.has_value());
      EXPECT_EQ(prefix_hit->obstacle, whole_hit->obstacle);
      EXPECT_EQ(prefix_hit->t_enter, whole_hit->t_enter);
      EXPECT_EQ(prefix_hit->t_exit, whole_hit->t_exit);
      EXPECT_LT(whole_hit->t_exit, prefix.t_end());
    }

    asked = 0;
    const SimulationResult never = run(Answer::kNever);
    EXPECT_GE(asked, 2);  // from the first step on, as the samples double, and once clear
    EXPECT_EQ(never.status, whole.status);
    EXPECT_EQ(never.trajectory.t, whole.trajectory.t);
    ASSERT_EQ(never.trajectory.x.size(), whole.trajectory.x.size());
    for (std::size_t k = 0; k < never.trajectory.size(); ++k) {
      ASSERT_EQ(never.trajectory.x[k], whole.trajectory.x[k]) << k;
    }
  }
}

// Asked to be apart from the hit obstacle in two components (the projection rule's need), the
// path ends only where, from then on, at most n − 2 components are inside the obstacle's
// projections at once: checked on the whole run, sample by sample after the end. Task 1's block
// is left in both components before the funnel is certified; paper-fig's first wall spans the
// target's height, so that path never ends early and is the whole run's.
TEST(SimulateTest, AHitPathEndsOnlyOnceApartInTheComponentsAsked) {
  for (const Scenario& s : {testing::Task1(), testing::PaperFig()}) {
    SCOPED_TRACE(s.name);
    const SimulationResult whole = SimulateCase(s, {});
    const auto whole_hit = FirstChordHit(whole.trajectory, s.obstacles);
    ASSERT_TRUE(whole_hit.has_value());
    const auto first_hit = [&](const Trajectory& prefix) -> std::optional<int> {
      const auto hit = FirstChordHit(prefix, s.obstacles);
      if (!hit) return std::nullopt;
      return hit->obstacle;
    };
    const SimulationResult one = SimulateCase(s, {}, {}, {}, first_hit, 1);
    const SimulationResult two = SimulateCase(s, {}, {}, {}, first_hit, 2);
    EXPECT_EQ(one.status, SimulationStatus::kSettled);
    EXPECT_LE(one.trajectory.size(), two.trajectory.size());
    const Trajectory& prefix = two.trajectory;
    for (std::size_t k = 0; k < prefix.size(); ++k) {
      ASSERT_EQ(prefix.t[k], whole.trajectory.t[k]) << k;
      ASSERT_EQ(prefix.x[k], whole.trajectory.x[k]) << k;
    }
    const Shape& shape = *s.obstacles[static_cast<std::size_t>(whole_hit->obstacle)].shape;
    const std::size_t end = two.status == SimulationStatus::kSettled ? prefix.size() - 1
                                                                     : whole.trajectory.size();
    for (std::size_t k = end; k < whole.trajectory.size(); ++k) {
      int outside = 0;
      for (int i = 0; i < 2; ++i) {
        const auto [lo, hi] = shape.Projection(i);
        const double v = whole.trajectory.x[k][i];
        outside += v < lo || v > hi;
      }
      ASSERT_EQ(outside, 2) << "at t = " << whole.trajectory.t[k];
    }
    if (s.name == "task1") {
      EXPECT_EQ(two.status, SimulationStatus::kSettled);
      EXPECT_LT(prefix.t_end(), whole.trajectory.t_end());
    } else {
      EXPECT_EQ(two.status, whole.status);
      EXPECT_EQ(prefix.t, whole.trajectory.t);
    }
  }
}

}  // namespace
}  // namespace funnelras
