// One test per erratum of MATH.md: the engine follows the corrected form.
#include <gtest/gtest.h>

#include <cmath>

#include "funnelras/controller.h"
#include "funnelras/synthesize.h"
#include "funnelras/verify.h"
#include "test_util.h"

namespace funnelras {
namespace {

using testing::Vec;

// Erratum 1: ξ̂ is elementwise, 4 / (γ_d,i (1 − êᵢ²)); the printed 4 γ_d⁻¹ / (1 − êᵀê) turns
// negative inside the funnel, e.g. at ê = (0.8, 0.8).
TEST(ErrataTest, Erratum1XiIsElementwise) {
  const double e[] = {0.8, 0.8};
  const double printed = 4.0 / (1.0 - (e[0] * e[0] + e[1] * e[1]));
  EXPECT_LT(printed, 0.0);
  for (double ei : e) EXPECT_GT(XiHat(1.0, ei), 0.0);
  EXPECT_NEAR(XiHat(2.0, 0.8), 4.0 / (2.0 * 0.36), 1e-12);
  // The controller therefore pushes both components back toward the centre.
  const auto model = MakeSingleIntegrator(2);
  const FunnelController controller(*model, 1.0);
  FunnelPoint p;
  p.lower = Vec({0.0, 0.0});
  p.upper = Vec({1.0, 1.0});
  p.lower_dot = p.upper_dot = Vec({0.0, 0.0});
  Vector u(2);
  ASSERT_TRUE(controller.Control(p, Vec({0.9, 0.9}), u));  // ê = (0.8, 0.8)
  EXPECT_LT(u[0], 0.0);
  EXPECT_LT(u[1], 0.0);
}

// Erratum 2: r = (t̄ − t̲)/2 + δt, positive; the printed (t̲ − t̄)/2 + δt is negative for any
// window longer than 2 δt.
TEST(ErrataTest, Erratum2RadiusIsPositive) {
  const Box space{Vec({0.0, 0.0}), Vec({5.0, 5.0})};
  CircumventParams params;
  const Circumvent c = MakeCircumvent(0, "b", 0, Side::kLower, 1.0, 2.0, 2.0, 3.0, space, params);
  EXPECT_NEAR(c.radius, 0.6, 1e-12);
  EXPECT_LT((1.0 - 2.0) / 2 + params.margin_time, 0.0);
  EXPECT_NEAR(c.active_begin(), 1.0 - params.margin_time, 1e-12);
  EXPECT_NEAR(c.active_end(), 2.0 + params.margin_time, 1e-12);
}

// Erratum 3: μ = 10 cannot work in a 5-unit arena. Validation says so, naming the field; and
// the maths agrees: the adaptive law is singular from the start.
TEST(ErrataTest, Erratum3PrintedMuIsInfeasible) {
  const Scenario bad = testing::Task1PaperMu();
  const auto errors = Validate(bad);
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors.front().pointer, "/params/adaptation/mu");
  EXPECT_NE(errors.front().message.find("block"), std::string::npos);
  EXPECT_THROW(Synthesize(bad), ScenarioError);

  // Bypassing validation: with the circumvent that works for μ = 0.1, μ = 10 fails.
  const Scenario good = testing::Task1();
  const SynthesisResult solved = Synthesize(good);
  ASSERT_EQ(solved.runs[0].status, RunStatus::kSuccess);
  const auto model = MakeModel(bad.model);
  const AdaptiveFunnel funnel(ReachFunnel(bad.state_space, bad.eta(), bad.params.funnel),
                              solved.runs[0].circumvents, bad.params.adaptation,
                              bad.params.smooth_max);
  const SimulationResult sim = Simulate({.model = *model,
                                         .funnel = funnel,
                                         .gain = 1.0,
                                         .x0 = bad.starts[0],
                                         .horizon = 20.0,
                                         .target = bad.target.box,
                                         .obstacles = bad.obstacles});
  EXPECT_EQ(sim.status, SimulationStatus::kFailed);
  EXPECT_NE(sim.reason.find("singular"), std::string::npos) << sim.reason;
}

// Erratum 4: ĵ = argmin_j t̲^j, the obstacle met first in time, whatever its index or component.
TEST(ErrataTest, Erratum4FirstObstacleIsTheFirstMetInTime) {
  Scenario s = testing::Task3();
  std::swap(s.obstacles[0], s.obstacles[1]);  // list the later one first
  const SynthesisResult r = Synthesize(s);
  ASSERT_FALSE(r.runs[0].log.empty());
  ASSERT_TRUE(r.runs[0].log[0].hit.has_value());
  EXPECT_EQ(r.runs[0].log[0].hit->obstacle_id, "block-1");
  EXPECT_EQ(r.runs[0].log[0].hit->obstacle, 1);
}

// Erratum 5: X̲_ai and X̲_i are one bound: both sides' circumvents sit on the state-space faces.
TEST(ErrataTest, Erratum5CircumventBaseIsTheStateSpaceFace) {
  const Box space{Vec({-1.0, 0.5}), Vec({4.0, 5.0})};
  CircumventParams params;
  const Circumvent lower = MakeCircumvent(0, "b", 1, Side::kLower, 1, 2, 2.0, 3.0, space, params);
  const Circumvent upper = MakeCircumvent(0, "b", 0, Side::kUpper, 1, 2, 2.0, 3.0, space, params);
  EXPECT_DOUBLE_EQ(lower.base, 0.5);
  EXPECT_DOUBLE_EQ(lower.peak(), 3.0);
  EXPECT_DOUBLE_EQ(upper.base, 4.0);
  EXPECT_DOUBLE_EQ(upper.peak(), 2.0);
}

// Erratum 6: with sign ≈ tanh(ψ) (sharpness 1) in a 3-unit arena θ never switches off, α
// settles instead of decaying, and the funnel never closes onto T: the run avoids everything
// but must not be reported a success. Sharpness 20 succeeds.
Scenario SmallArena(double sharpness) {
  Scenario s;
  s.name = "three-unit";
  s.state_space = {Vec({0.0, 0.0}), Vec({3.0, 3.0})};
  s.target.box = {Vec({2.4, 2.1}), Vec({2.7, 2.4})};
  // A shelf on the right face, between the start below and the target above: the circumvent
  // must take the upper bound of x, and its α then sits where ψ = X̄ − ρ_L − μ is small.
  s.obstacles = {testing::BoxObstacle("shelf", Vec({1.8, 1.2}), Vec({3.0, 1.6}))};
  s.starts = {Vec({2.4, 0.5, 0.0})};
  s.params.adaptation.sign_sharpness = sharpness;
  s.params.funnel.rho_inf = 0.04;
  return s;
}

TEST(ErrataTest, Erratum6SignNeedsASharpnessAndSuccessNeedsReach) {
  const Scenario blunt = SmallArena(1.0);
  ASSERT_TRUE(Validate(blunt).empty());
  const SynthesisResult r1 = Synthesize(blunt);
  const RunResult& run1 = r1.runs[0];
  EXPECT_NE(run1.status, RunStatus::kSuccess) << "sharpness 1 must not pass as a success";
  // At least one attempt avoided every obstacle and was still refused for reach/stay.
  bool refused_for_reach = false;
  for (const auto& record : run1.log) {
    refused_for_reach |= !record.hit && record.outcome.find("target") != std::string::npos;
  }
  EXPECT_TRUE(refused_for_reach) << run1.reason;

  const Scenario sharp = SmallArena(20.0);
  const SynthesisResult r20 = Synthesize(sharp);
  EXPECT_EQ(r20.runs[0].status, RunStatus::kSuccess) << r20.runs[0].reason;
  EXPECT_TRUE(Verify(Problem::Make(sharp), r20.runs[0]).ok());
}

}  // namespace
}  // namespace funnelras
