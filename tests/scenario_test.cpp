// Validation names the field of every problem.
#include "funnelras/scenario.h"
#include "funnelras/arena_bounds.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "test_util.h"

namespace funnelras {
namespace {

using testing::Vec;

std::vector<std::string> Pointers(const Scenario& s) {
  std::vector<std::string> pointers;
  for (const auto& e : Validate(s)) pointers.push_back(e.pointer);
  return pointers;
}

bool Has(const std::vector<std::string>& pointers, const std::string& p) {
  return std::find(pointers.begin(), pointers.end(), p) != pointers.end();
}

TEST(ScenarioTest, ExamplesAreValid) {
  for (const Scenario& s : {testing::PaperFig(), testing::Task1(), testing::Task2(),
                            testing::Task3()}) {
    EXPECT_TRUE(Validate(s).empty()) << s.name << ": " << Validate(s).front().message;
  }
}

TEST(ScenarioTest, TargetOutsideTheStateSpace) {
  Scenario s = testing::Task1();
  s.target.box = {Vec({4.5, 3.5}), Vec({5.5, 4.0})};
  EXPECT_TRUE(Has(Pointers(s), "/target"));
}

TEST(ScenarioTest, EmptyTarget) {
  Scenario s = testing::Task1();
  s.target.box.upper[1] = s.target.box.lower[1];
  EXPECT_TRUE(Has(Pointers(s), "/target/upper/1"));
}

TEST(ScenarioTest, EtaMustBeInTheInteriorOfTargetMinusObstacles) {
  Scenario s = testing::Task1();
  s.target.eta = Vec({4.5, 3.75});  // on the face
  EXPECT_TRUE(Has(Pointers(s), "/target/eta"));
  s.target.eta.reset();
  s.obstacles.push_back(testing::BallObstacle("in-target", Vec({4.25, 3.75}), 0.1));
  const auto errors = Validate(s);
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors.front().pointer, "/target");
  EXPECT_NE(errors.front().message.find("in-target"), std::string::npos);
  s.target.eta = Vec({4.1, 3.6});  // a valid η off the obstacle fixes it
  s.params.funnel.rho_inf = 0.02;  // (with ρ∞ inside its bound for this η)
  EXPECT_TRUE(Validate(s).empty()) << Validate(s).front().pointer;
}

TEST(ScenarioTest, RhoInfinityBoundOfEqnPerform) {
  Scenario s = testing::Task1();
  // Target half-width 0.25, largest c = 4.25 ⇒ bound 0.25 / 4.25.
  EXPECT_NEAR(RhoInfBound(s, 0), 0.25 / 4.25, 1e-12);
  s.params.funnel.rho_inf = 0.06;
  EXPECT_TRUE(Has(Pointers(s), "/params/funnel/rho_inf"));
  s.params.funnel.rho_inf = 0.058;
  EXPECT_TRUE(Pointers(s).empty());
  s.params.funnel.rho_inf = 0.0;
  EXPECT_TRUE(Has(Pointers(s), "/params/funnel/rho_inf"));
}

// The bounds the arena sets, by hand: Task 1's target is 0.5 wide about η = (4.25, 3.75) in
// [0, 5]², so ρ∞ < 0.25 / 4.25 (on x1); the block [2, 3] × [2.5, 3.5] leaves μ a widest gap of
// 2.5 (below it), less the circumvent's margin.
TEST(ScenarioTest, ArenaBoundsAreTheTightestComponentAndObstacle) {
  Scenario s = testing::Task1();
  const std::vector<ArenaBound> bounds = ArenaBounds(s);
  ASSERT_EQ(bounds.size(), 2u);
  EXPECT_EQ(bounds[0].pointer, "/params/funnel/rho_inf");
  EXPECT_NEAR(bounds[0].upper, 0.25 / 4.25, 1e-12);
  EXPECT_EQ(bounds[1].pointer, "/params/adaptation/mu");
  double room = 0.0;  // the widest gap beside the one obstacle, less the margin, by hand
  for (int i = 0; i < 2; ++i) {
    const auto [lo, hi] = s.obstacles[0].shape->Projection(i);
    room = std::max({room, s.state_space.upper[i] - hi, lo - s.state_space.lower[i]});
  }
  EXPECT_NEAR(bounds[1].upper, room - s.params.circumvent.margin_height, 1e-12);
  EXPECT_NE(bounds[1].why.find("\"" + s.obstacles[0].id + "\""), std::string::npos);
  // Without obstacles only ρ∞ is bounded; with ρ0 below the target's bound, ρ0 is the bound.
  s.obstacles.clear();
  s.params.funnel.rho0 = 0.03;
  ASSERT_EQ(ArenaBounds(s).size(), 1u);
  EXPECT_EQ(ArenaBounds(s)[0].upper, 0.03);
  EXPECT_NE(ArenaBounds(s)[0].why.find("ρ0"), std::string::npos);
}

TEST(ScenarioTest, RoundBelowIsTwoDigitsStrictlyBelow) {
  EXPECT_EQ(RoundBelow(0.0593), 0.059);
  EXPECT_EQ(RoundBelow(3.25), 3.2);
  EXPECT_EQ(RoundBelow(0.06), 0.059);
  EXPECT_EQ(RoundBelow(2.5), 2.4);
  EXPECT_EQ(RoundBelow(125.0), 120.0);
  for (double upper : {1e-7, 0.0123456, 0.1, 1.0, 7.77, 1e6, 1e-300, 1e300}) {
    ASSERT_TRUE(RoundBelow(upper).has_value()) << upper;
    EXPECT_LT(*RoundBelow(upper), upper);
    EXPECT_GT(*RoundBelow(upper), 0.0);
  }
  // No round value to offer: not positive, not finite, subnormal (a fuzzer's find: 1e-320).
  for (double upper : {0.0, -1.0, 1e-320, std::numeric_limits<double>::infinity()}) {
    EXPECT_FALSE(RoundBelow(upper).has_value()) << upper;
  }
}

// A value at a bound is refused with a fix; the fix is accepted.
TEST(ScenarioTest, AnArenaBoundsRefusalOffersAFixThatValidates) {
  Scenario s = testing::Task1();
  s.params.funnel.rho_inf = 0.2;
  s.params.adaptation.mu = 10.0;
  const auto errors = Validate(s);
  ASSERT_EQ(errors.size(), 2u);
  for (const FieldError& error : errors) {
    SCOPED_TRACE(error.message);
    ASSERT_TRUE(error.fix.has_value());
    EXPECT_NE(error.message.find("cannot work here"), std::string::npos);
    const bool rho = error.pointer == "/params/funnel/rho_inf";
    EXPECT_EQ(*error.fix, rho ? 0.058 : 2.4);  // 0.0588 and 2.5 rounded down to two digits
    EXPECT_NE(error.message.find(rho ? "Set ρ∞ = 0.058" : "Set μ = 2.4"), std::string::npos);
    (rho ? s.params.funnel.rho_inf : s.params.adaptation.mu) = *error.fix;
  }
  EXPECT_TRUE(Validate(s).empty());
}

// A disc touching all four faces of the state space leaves μ no room beside it: refused
// without a fix (the target and the start sit in the corners outside it).
TEST(ScenarioTest, NoRoomBesideAnObstacleIsRefusedWithoutAFix) {
  Scenario s = testing::Task1();
  s.obstacles = {testing::BallObstacle("disc", Vec({2.5, 2.5}), 2.5)};
  s.target.box = {Vec({4.5, 4.5}), Vec({4.9, 4.9})};
  s.starts = {Vec({0.3, 0.3, 0.0})};
  ASSERT_EQ(ArenaBounds(s).back().pointer, "/params/adaptation/mu");
  EXPECT_EQ(ArenaBounds(s).back().upper, 0.0);
  for (const FieldError& error : Validate(s)) {
    if (error.pointer != "/params/adaptation/mu") continue;
    EXPECT_FALSE(error.fix.has_value());
    EXPECT_NE(error.message.find("no value can"), std::string::npos) << error.message;
    return;
  }
  ADD_FAILURE() << "μ was not refused beside an obstacle that fills the state space";
}

TEST(ScenarioTest, NonFiniteNumbersAndBadGains) {
  Scenario s = testing::Task1();
  s.params.controller.gain = std::nan("");
  s.params.smooth_max.nu = -1.0;
  s.params.algorithm.horizon = std::numeric_limits<double>::infinity();
  s.params.circumvent.margin_time = 0.0;
  const auto p = Pointers(s);
  EXPECT_TRUE(Has(p, "/params/controller/gain"));
  EXPECT_TRUE(Has(p, "/params/smooth_max/nu"));
  EXPECT_TRUE(Has(p, "/params/algorithm/horizon"));
  EXPECT_TRUE(Has(p, "/params/circumvent/margin_time"));
}

TEST(ScenarioTest, MismatchedDimensions) {
  Scenario s = testing::Task1();
  s.obstacles.push_back(testing::BoxObstacle("cube", Vec({1, 1, 1}), Vec({2, 2, 2})));
  EXPECT_TRUE(Has(Pointers(s), "/obstacles/1"));
  s = testing::Task1();
  s.state_space.lower = Vec({0.0, 0.0, 0.0});
  EXPECT_TRUE(Has(Pointers(s), "/state_space/lower"));
  s = testing::Task1();
  s.model.kind = "single_integrator";
  s.model.dimension = 3;
  EXPECT_TRUE(Has(Pointers(s), "/state_space/lower"));
}

TEST(ScenarioTest, DuplicateObstacleIds) {
  Scenario s = testing::PaperFig();
  s.obstacles[2].id = "wall-1";
  EXPECT_TRUE(Has(Pointers(s), "/obstacles/2/id"));
}

TEST(ScenarioTest, StartProblems) {
  Scenario s = testing::Task1();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  s.starts = {Vec({2.5, 3.0, 0.0}), Vec({-1.0, 2.0, 0.0}), Vec({1.0, 2.0}), Vec({1.0, 2.0, nan}),
              Vec({1.0, 2.0, 0.0})};
  EXPECT_NE(StartProblem(s, 0)->message.find("inside obstacle"), std::string::npos);
  EXPECT_EQ(StartProblem(s, 1)->pointer, "/starts/1");
  EXPECT_NE(StartProblem(s, 2)->message.find("expected 3"), std::string::npos);
  EXPECT_EQ(StartProblem(s, 3)->pointer, "/starts/3/2");
  EXPECT_FALSE(StartProblem(s, 4).has_value());
}

// The one collector of the engine, the codec and the snapshot decoder.
TEST(FieldErrors, ListsUpToItsLimitThenCountsAndSaysSo) {
  FieldErrors errors(2);
  EXPECT_TRUE(errors.empty());
  errors.Add("/a", "first");
  errors.Add("/b", "second");
  EXPECT_TRUE(errors.full());
  errors.Add("/c", "third");
  EXPECT_EQ(errors.count(), 3u);
  const auto listed = errors.Take();
  ASSERT_EQ(listed.size(), 3u);
  EXPECT_EQ(listed[1].pointer, "/b");
  EXPECT_EQ(listed[2].pointer, "");
  EXPECT_EQ(listed[2].message, "too many problems; only the first 2 are listed");
  EXPECT_TRUE(errors.empty());
  EXPECT_NO_THROW(errors.ThrowIfAny());
  errors.Add("/d", "fourth");
  try {
    errors.ThrowIfAny();
    ADD_FAILURE() << "no throw";
  } catch (const ScenarioError& e) {
    ASSERT_EQ(e.errors().size(), 1u);
    EXPECT_EQ(e.errors()[0].pointer, "/d");
  }
}

}  // namespace
}  // namespace funnelras
