// One test per erratum of MATH.md: the engine follows the corrected form.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "funnelras/controller.h"
#include "funnelras/synthesize.h"
#include "funnelras/verify.h"
#include "oracle/oracle.h"
#include "test_util.h"

namespace funnelras {
namespace {

using testing::Vec;

// Erratum 1: ξ̂ is elementwise, 4 / (γ_d,i (1 − êᵢ²)); the printed 4 γ_d⁻¹ / (1 − êᵀê) turns
// negative inside the funnel, e.g. at ê = (0.8, 0.8).
TEST(ErrataTest, Erratum1XiIsElementwise) {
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

// The same erratum where it matters, in Simulate's closed loop (which computes ξ̂ from ε, not
// through XiHat): a single integrator starts at ê = (0.8, 0.8), where the printed gain is
// negative. The input it records at t = 0 is the one MATH.md's law gives by hand, and its
// trajectory is the independent oracle's.
TEST(ErrataTest, Erratum1HoldsInTheSimulatedClosedLoop) {
  // At t = 0 the funnel is the whole X = [0, 5]² (ρ(0) = 1), so ê = 0.8 at x = 2.5 + 0.8 · 2.5.
  Scenario s = testing::EmptyArena(Vec({0.75, 0.75}), Vec({1.25, 1.25}), Vec({4.5, 4.5}));
  s.model.kind = "single_integrator";
  s.model.dimension = 2;
  ASSERT_TRUE(Validate(s).empty());
  const Problem problem = Problem::Make(s);
  const AdaptiveFunnel funnel = BuildFunnel(problem, {});
  const SimulationResult sim = Simulate({.model = problem.model(),
                                         .funnel = funnel,
                                         .gain = s.params.controller.gain,
                                         .x0 = s.starts[0],
                                         .horizon = 10.0,
                                         .target = s.target.box,
                                         .obstacles = s.obstacles});
  const Trajectory& tr = sim.trajectory;

  // vᵢ = k̂ ξ̂ᵢ ε̂ᵢ − ½ γ̇_d,i êᵢ with ξ̂ = 4 / (5 (1 − 0.8²)), ε̂ = ln(1.8 / 0.2) = ln 9,
  // γ̇_d(0) = 5 ρ̇(0) = −5 l (ρ0 − ρ∞); the single integrator's u = −v.
  const FunnelParams& f = s.params.funnel;
  const double v = s.params.controller.gain * (4.0 / (5.0 * 0.36)) * std::log(9.0) -
                   0.5 * (-5.0 * f.decay * (f.rho0 - f.rho_inf)) * 0.8;
  ASSERT_FALSE(tr.empty()) << sim.reason;
  EXPECT_NEAR(tr.u[0][0], -v, 1e-9);
  EXPECT_NEAR(tr.u[0][1], -v, 1e-9);
  ASSERT_NE(sim.status, SimulationStatus::kFailed) << sim.reason;

  oracle::ClosedLoopOracle reference(s, {});
  ASSERT_TRUE(reference.Integrate(s.starts[0], tr.t_end())) << reference.failure();
  for (double t : {0.05, 0.2, 0.5, 1.0, 2.0, 4.0, tr.t_end()}) {
    EXPECT_LT((tr.StateAt(t) - reference.StateAt(t)).norm(), 1e-4) << "t = " << t;
  }
  EXPECT_TRUE(s.target.box.Contains(tr.x.back()));
}

// Erratum 2: r = (t̄ − t̲)/2 + δt, positive; the printed (t̲ − t̄)/2 + δt is negative for any
// window longer than 2 δt.
TEST(ErrataTest, Erratum2RadiusIsPositive) {
  const Box space{Vec({0.0, 0.0}), Vec({5.0, 5.0})};
  CircumventParams params;
  const Circumvent c = MakeCircumvent(0, "b", 0, Side::kLower, 1.0, 2.0, 2.0, 3.0, space, params);
  EXPECT_NEAR(c.radius, 0.6, 1e-12);
  EXPECT_NEAR(c.active_begin(), 1.0 - params.margin_time, 1e-12);
  EXPECT_NEAR(c.active_end(), 2.0 + params.margin_time, 1e-12);
  // β on the window, by hand from eqn:bump1 with m = 1.5, r = 0.6, B = 3 − 0 + δB, base 0:
  // β(m + s) = B exp(−k s² / (r² − s²)). The printed r = −0.4 would end the bump at |s| = 0.4.
  const double k = params.smoothness;
  const double height = 3.0 + params.margin_height;
  for (double offset : {0.0, 0.3, -0.45, 0.55, -0.59}) {
    double value, derivative;
    c.Evaluate(1.5 + offset, &value, &derivative);
    const double q = 0.36 - offset * offset;
    EXPECT_NEAR(value, height * std::exp(-k * offset * offset / q), 1e-12) << offset;
  }
  double outside, outside_dot;
  c.Evaluate(1.5 + 0.61, &outside, &outside_dot);
  EXPECT_EQ(outside, 0.0);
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

// Erratum 4: ĵ = argmin_j t̲^j, the obstacle met first in time, whatever its index or component;
// the printed argmin_j t̲^j_i would take the obstacle whose projection on some component i the
// path enters first. Each arena below has a box that the path enters first and another,
// listed before it, whose projection on one component (a different one per arena, in both
// directions of travel, in 2 and 3 dimensions) it enters first; the first box is a wall in
// the 2-d arenas, on each face in turn, so the side of its circumvent is forced both ways.
struct FirstObstacleCase {
  std::string name;
  Scenario scenario;
  std::string first;         // the box met first in time
  int misleading_component;  // where the other box's projection is entered first
  std::optional<Side> side;  // forced by the wall the first box is
};

FirstObstacleCase FirstObstacleArena(std::string name, Vector start, Vector target_lower,
                                     Vector target_upper, Obstacle decoy, Obstacle first,
                                     int misleading_component, std::optional<Side> side) {
  FirstObstacleCase c;
  c.name = std::move(name);
  Scenario& s = c.scenario;
  const auto n = target_lower.size();
  s.name = c.name;
  s.model.kind = n == 2 ? "omnidirectional" : "single_integrator";
  s.model.dimension = static_cast<int>(n);
  s.state_space = {Vector::Zero(n), Vector::Constant(n, 5.0)};
  s.target.box = {std::move(target_lower), std::move(target_upper)};
  c.first = first.id;
  s.obstacles = {std::move(decoy), std::move(first)};  // the decoy is listed first
  s.starts = {std::move(start)};
  s.params.algorithm.strategy = Strategy::kPaper;  // the erratum is about the paper's rule
  s.params.algorithm.max_iterations = 1;  // the first iteration's choice is all we look at
  s.params.algorithm.restarts = 0;
  c.misleading_component = misleading_component;
  c.side = side;
  return c;
}

std::vector<FirstObstacleCase> FirstObstacleCases() {
  using testing::BoxObstacle;
  // The 2-d arenas: from (0.5, 0.5) up to T = [4, 4.5]², or from (4.5, 4.5) down to [0.5, 1]²;
  // each case gives the decoy's corners, then the first box's.
  const auto planar = [](std::string name, bool up, Vector decoy_lower, Vector decoy_upper,
                         Vector first_lower, Vector first_upper, int component, Side side) {
    return FirstObstacleArena(
        std::move(name), up ? Vec({0.5, 0.5, 0.0}) : Vec({4.5, 4.5, 0.0}),
        up ? Vec({4.0, 4.0}) : Vec({0.5, 0.5}), up ? Vec({4.5, 4.5}) : Vec({1.0, 1.0}),
        BoxObstacle("decoy", std::move(decoy_lower), std::move(decoy_upper)),
        BoxObstacle("first", std::move(first_lower), std::move(first_upper)), component, side);
  };
  return {
      planar("up, x misleads, wall on the lower y face", true, Vec({1.2, 3.0}), Vec({4.0, 3.4}),
             Vec({2.0, 0.0}), Vec({2.6, 2.4}), 0, Side::kLower),
      planar("up, y misleads, wall on the lower x face", true, Vec({3.0, 1.2}), Vec({3.4, 4.0}),
             Vec({0.0, 2.0}), Vec({2.4, 2.6}), 1, Side::kLower),
      planar("down, x misleads, wall on the upper y face", false, Vec({1.0, 1.6}), Vec({3.8, 2.0}),
             Vec({2.4, 2.6}), Vec({3.0, 5.0}), 0, Side::kUpper),
      planar("down, y misleads, wall on the upper x face", false, Vec({1.6, 1.0}), Vec({2.0, 3.8}),
             Vec({2.6, 2.4}), Vec({5.0, 3.0}), 1, Side::kUpper),
      FirstObstacleArena(
          "3-d, z misleads", Vec({0.5, 0.5, 0.5}), Vec({4.0, 4.0, 4.0}), Vec({4.5, 4.5, 4.5}),
          BoxObstacle("decoy", Vec({2.8, 2.8, 1.0}), Vec({3.4, 3.4, 4.0})),
          BoxObstacle("first", Vec({2.0, 1.5, 1.7}), Vec({2.6, 2.4, 2.4})), 2, std::nullopt),
  };
}

// When the oracle's closed loop without circumvents first comes within `clearance` of each box
// (the synthesizer's hit test: the box grown by it) and first enters each grown projection,
// on a 2 ms grid of its own re-integrated states; infinity for never.
struct Entries {
  std::vector<double> box;                      // per obstacle
  std::vector<std::vector<double>> projection;  // per obstacle, per component
};
Entries OracleEntries(const Scenario& s, double t_end) {
  const double inf = std::numeric_limits<double>::infinity();
  const double c = Clearance(s);
  const auto n = s.state_space.dimension();
  Entries e;
  e.box.assign(s.obstacles.size(), inf);
  e.projection.assign(s.obstacles.size(), std::vector<double>(static_cast<std::size_t>(n), inf));
  oracle::ClosedLoopOracle replay(s, {});
  EXPECT_TRUE(replay.Integrate(s.starts[0], t_end)) << replay.failure();
  for (double t = 0.0; t <= replay.t_reached(); t += 0.002) {
    const Vector x = replay.StateAt(t);
    for (std::size_t j = 0; j < s.obstacles.size(); ++j) {
      const Box& box = dynamic_cast<const BoxShape&>(*s.obstacles[j].shape).box();
      bool inside = true;
      for (int i = 0; i < n; ++i) {
        const bool in = x[i] >= box.lower[i] - c && x[i] <= box.upper[i] + c;
        double& entered = e.projection[j][static_cast<std::size_t>(i)];
        if (in) entered = std::min(entered, t);
        inside = inside && in;
      }
      if (inside) e.box[j] = std::min(e.box[j], t);
    }
  }
  return e;
}

TEST(ErrataTest, Erratum4FirstObstacleIsTheFirstMetInTime) {
  for (const FirstObstacleCase& c : FirstObstacleCases()) {
    SCOPED_TRACE(c.name);
    const Scenario& s = c.scenario;
    ASSERT_TRUE(Validate(s).empty());
    const Entries e = OracleEntries(s, 6.0);
    // The arena separates the rules: the first box is met first, the decoy is met later and
    // its projection on the misleading component entered first.
    const auto mislead = static_cast<std::size_t>(c.misleading_component);
    ASSERT_LT(e.box[1], e.box[0] - 0.05);
    ASSERT_LT(e.box[0], std::numeric_limits<double>::infinity());
    ASSERT_LT(e.projection[0][mislead], e.projection[1][mislead] - 0.05);

    const SynthesisResult r = Synthesize(s);
    ASSERT_FALSE(r.runs[0].log.empty());
    const IterationRecord& first = r.runs[0].log[0];
    ASSERT_TRUE(first.hit.has_value());
    EXPECT_EQ(first.hit->obstacle_id, c.first);
    EXPECT_EQ(first.hit->obstacle, 1);
    EXPECT_NEAR(first.hit->t_enter, e.box[1], 0.005);
    // eqn:firstdim: the component whose projection of ĵ is entered first.
    const auto& entered = e.projection[1];
    const auto dim = std::min_element(entered.begin(), entered.end()) - entered.begin();
    ASSERT_TRUE(first.choice.has_value());
    EXPECT_EQ(first.choice->dim, dim);
    if (c.side) {
      EXPECT_EQ(first.choice->side, *c.side) << first.choice->why;
    }
  }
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
// but must not be reported a success. The default sharpness, 20, succeeds.
Scenario SmallArena(std::optional<double> sharpness) {
  Scenario s;
  s.name = "three-unit";
  s.state_space = {Vec({0.0, 0.0}), Vec({3.0, 3.0})};
  s.target.box = {Vec({2.4, 2.1}), Vec({2.7, 2.4})};
  // A shelf on the right face, between the start below and the target above: the circumvent
  // must take the upper bound of x, and its α then sits where ψ = X̄ − ρ_L − μ is small.
  s.obstacles = {testing::BoxObstacle("shelf", Vec({1.8, 1.2}), Vec({3.0, 1.6}))};
  s.starts = {Vec({2.4, 0.5, 0.0})};
  if (sharpness) s.params.adaptation.sign_sharpness = *sharpness;
  s.params.funnel.rho_inf = 0.04;
  return s;
}

TEST(ErrataTest, Erratum6DefaultSharpnessIs20) {
  EXPECT_EQ(AdaptationParams{}.sign_sharpness, 20.0);
  EXPECT_EQ(Scenario{}.params.adaptation.sign_sharpness, 20.0);
  // θ = θ_o (1 − tanh(20 ψ)) in the funnel a default scenario builds, by hand at a few ψ.
  const Scenario s = SmallArena(std::nullopt);
  const AdaptiveFunnel funnel = BuildFunnel(Problem::Make(s), {});
  const double theta0 = s.params.adaptation.theta0;
  EXPECT_NEAR(funnel.Theta(0.05), theta0 * (1.0 - std::tanh(1.0)), 1e-12);
  EXPECT_NEAR(funnel.Theta(0.2), theta0 * (1.0 - std::tanh(4.0)), 1e-12);
  EXPECT_NEAR(funnel.Theta(-0.1), theta0 * (1.0 + std::tanh(2.0)), 1e-12);
}

TEST(ErrataTest, Erratum6SignNeedsASharpnessAndSuccessNeedsReach) {
  Scenario blunt = SmallArena(1.0);
  // the paper's rule: a bounded number of attempts, each refused for reach (the default search
  // spends its whole budget of simulations before it gives up, minutes under the sanitizers)
  blunt.params.algorithm.strategy = Strategy::kPaper;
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

  // With the default sharpness the same arena succeeds, and the oracle's own closed loop of
  // the returned controller ends in T clear of the shelf, with α decayed (it settles near 0.3
  // with sharpness 1).
  const Scenario sharp = SmallArena(std::nullopt);
  const SynthesisResult r20 = Synthesize(sharp);
  const RunResult& run20 = r20.runs[0];
  ASSERT_EQ(run20.status, RunStatus::kSuccess) << run20.reason;
  EXPECT_TRUE(Verify(Problem::Make(sharp), run20).ok());
  const oracle::OracleReport report =
      oracle::Replay(sharp, run20.circumvents, run20.start, run20.trajectory.t_end());
  ASSERT_TRUE(report.ok) << report.failure;
  EXPECT_TRUE(report.end_in_target);
  EXPECT_GT(report.min_clearance, 0.0);
  ASSERT_FALSE(run20.trajectory.alpha.back().size() == 0);
  EXPECT_LT(run20.trajectory.alpha.back().maxCoeff(), 0.1);
}

}  // namespace
}  // namespace funnelras
