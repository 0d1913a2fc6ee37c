#include "funnelras/controller.h"

#include <gtest/gtest.h>

#include "test_util.h"

namespace funnelras {
namespace {

FunnelPoint StaticFunnel(double lo, double hi, int n) {
  FunnelPoint p;
  p.lower = Vector::Constant(n, lo);
  p.upper = Vector::Constant(n, hi);
  p.lower_dot = Vector::Zero(n);
  p.upper_dot = Vector::Zero(n);
  return p;
}

TEST(ControllerTest, MatchesTheClosedFormOfEqnControlRas) {
  const auto model = MakeSingleIntegrator(2);
  const FunnelController controller(*model, 2.0);
  FunnelPoint p = StaticFunnel(0.0, 4.0, 2);
  p.upper_dot << -0.5, 0.0;
  Vector x = testing::Vec({3.0, 1.0});
  Vector u(2);
  ASSERT_TRUE(controller.Control(p, x, u));
  // Component 0: ê = 2 (3 − 2) / 4 = 0.5, ε̂ = ln 3, ξ̂ = 4 / (4 · 0.75), γ̇_d = −0.5.
  const double e = 0.5;
  const double v0 = 2.0 * (4.0 / (4.0 * (1 - e * e))) * std::log(3.0) - 0.5 * (-0.5) * e;
  EXPECT_NEAR(u[0], -v0, 1e-12);  // single integrator: u = −v
  // Component 1 is symmetric about the centre: ê = −0.5.
  EXPECT_NEAR(u[1], 2.0 * (4.0 / 3.0) * std::log(3.0), 1e-12);
}

TEST(ControllerTest, PushesTowardTheCentreAndRefusesOutsideTheFunnel) {
  const auto model = MakeOmnidirectional();
  const FunnelController controller(*model, 1.0);
  const FunnelPoint p = StaticFunnel(1.0, 2.0, 2);
  Vector u(3);
  Vector x = testing::Vec({1.9, 1.1, 0.7});
  ASSERT_TRUE(controller.Control(p, x, u));
  Eigen::MatrixXd g(3, 3);
  model->InputMatrix(x, g);
  const Vector xdot = g * u;
  EXPECT_LT(xdot[0], 0.0);
  EXPECT_GT(xdot[1], 0.0);
  EXPECT_NEAR(xdot[2], 0.0, 1e-12);  // the heading is not constrained
  EXPECT_FALSE(controller.Control(p, testing::Vec({2.0, 1.5, 0.0}), u));
  EXPECT_FALSE(controller.Control(p, testing::Vec({0.5, 1.5, 0.0}), u));
}

TEST(ControllerTest, GainGrowsWithoutBoundAtTheBarrier) {
  EXPECT_LT(XiHat(1.0, 0.0), XiHat(1.0, 0.9));
  EXPECT_LT(XiHat(1.0, 0.9), XiHat(1.0, 0.999));
  EXPECT_GT(XiHat(1.0, -0.999999), 1e5);
}

}  // namespace
}  // namespace funnelras
