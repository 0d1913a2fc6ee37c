#include "funnelras/funnel.h"

#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>

#include "test_util.h"

namespace funnelras {
namespace {

using testing::Vec;

const Box kSpace{Vec({0.0, 0.0}), Vec({5.0, 5.0})};

Circumvent LowerBump(double t_enter = 1.0, double t_exit = 1.6) {
  CircumventParams params;
  return MakeCircumvent(0, "block", 1, Side::kLower, t_enter, t_exit, 2.5, 3.5, kSpace, params);
}

TEST(ReachFunnelTest, StartsAsTheStateSpaceAndClosesOnEta) {
  FunnelParams params;
  const ReachFunnel reach(kSpace, Vec({4.25, 3.75}), params);
  double lo, hi, lo_dot, hi_dot;
  reach.Bounds(0, 0.0, &lo, &hi, &lo_dot, &hi_dot);
  EXPECT_DOUBLE_EQ(lo, 0.0);
  EXPECT_DOUBLE_EQ(hi, 5.0);
  reach.Bounds(1, 200.0, &lo, &hi, &lo_dot, &hi_dot);
  EXPECT_NEAR(lo, 3.75 - 3.75 * 0.05, 1e-12);
  EXPECT_NEAR(hi, 3.75 + 1.25 * 0.05, 1e-12);
  EXPECT_NEAR(reach.LimitLower(1), lo, 1e-12);
}

TEST(ReachFunnelTest, DerivativesMatchFiniteDifferences) {
  FunnelParams params;
  const ReachFunnel reach(kSpace, Vec({4.25, 3.75}), params);
  for (double t : {0.0, 0.3, 1.7, 6.0}) {
    for (int i = 0; i < 2; ++i) {
      double lo, hi, lo_dot, hi_dot, lo2, hi2, d1, d2, lo0, hi0;
      reach.Bounds(i, t, &lo, &hi, &lo_dot, &hi_dot);
      const double h = 1e-6;
      reach.Bounds(i, t + h, &lo2, &hi2, &d1, &d2);
      reach.Bounds(i, t - h, &lo0, &hi0, &d1, &d2);
      EXPECT_NEAR(lo_dot, (lo2 - lo0) / (2 * h), 1e-7);
      EXPECT_NEAR(hi_dot, (hi2 - hi0) / (2 * h), 1e-7);
    }
  }
}

TEST(CircumventTest, ShapeIsANearlyRectangularBumpOverTheWindow) {
  const Circumvent c = LowerBump();
  EXPECT_DOUBLE_EQ(c.center, 1.3);
  EXPECT_NEAR(c.radius, 0.3 + 0.1, 1e-12);  // Erratum 2: (t̄ − t̲)/2 + δt
  EXPECT_DOUBLE_EQ(c.height, 3.5);          // Ū − X̲ + δB
  double value, rate;
  c.Evaluate(c.center, &value, &rate);
  EXPECT_DOUBLE_EQ(value, 3.5);
  EXPECT_DOUBLE_EQ(rate, 0.0);
  c.Evaluate(c.active_begin() - 1e-9, &value, &rate);
  EXPECT_DOUBLE_EQ(value, 0.0);
  c.Evaluate(c.active_end() + 0.5, &value, &rate);
  EXPECT_DOUBLE_EQ(value, 0.0);
  // Inside the obstacle window it covers the obstacle's whole projection.
  for (double t = c.t_enter; t <= c.t_exit; t += 0.01) {
    c.Evaluate(t, &value, &rate);
    EXPECT_GT(value, 3.5 * 0.99);
  }
}

TEST(CircumventTest, EdgeRisesWithinAboutFourAndAHalfKR) {
  const Circumvent c = LowerBump();
  // Find the 10% and 90% crossings of the rising edge by bisection.
  const auto crossing = [&](double fraction) {
    double a = c.active_begin(), b = c.center;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (a + b);
      double value, rate;
      c.Evaluate(mid, &value, &rate);
      (value < fraction * c.height ? a : b) = mid;
    }
    return a;
  };
  const double rise = crossing(0.9) - crossing(0.1);
  const double kr = c.smoothness * c.radius;
  EXPECT_GT(rise, 3.5 * kr);
  EXPECT_LT(rise, 5.5 * kr);
}

TEST(CircumventTest, UpperSideMirrorsLowerSide) {
  CircumventParams params;
  params.margin_height = 0.2;
  const Circumvent c =
      MakeCircumvent(0, "block", 0, Side::kUpper, 1.0, 2.0, 2.0, 3.0, kSpace, params);
  EXPECT_DOUBLE_EQ(c.base, 5.0);
  EXPECT_DOUBLE_EQ(c.height, 5.0 - 2.0 + 0.2);
  double value, rate;
  c.Evaluate(1.5, &value, &rate);
  EXPECT_DOUBLE_EQ(value, 1.8);
}

TEST(CircumventTest, DerivativeMatchesFiniteDifferences) {
  CircumventParams params;
  params.smoothness = 0.05;  // steep enough to matter, smooth enough for a difference quotient
  for (Side side : {Side::kLower, Side::kUpper}) {
    const Circumvent c = MakeCircumvent(0, "b", 0, side, 1.0, 1.6, 2.0, 3.0, kSpace, params);
    for (double t = c.active_begin() + 0.003; t < c.active_end(); t += 0.0137) {
      double v, d, v1, v0, ignored;
      c.Evaluate(t, &v, &d);
      const double h = 1e-7;
      c.Evaluate(t + h, &v1, &ignored);
      c.Evaluate(t - h, &v0, &ignored);
      EXPECT_NEAR(d, (v1 - v0) / (2 * h), 1e-4 * std::max(1.0, std::abs(d))) << "t = " << t;
    }
  }
}

TEST(SmoothMaxTest, ValuesAndStability) {
  const double nu = 50.0;
  double a[] = {1.0, 1.0};
  double da[] = {0.0, 0.0};
  EXPECT_NEAR(SmoothMax(a, da, 2, nu).value, 1.0 + std::log(2.0) / nu, 1e-15);
  // N equal values shift the smooth max by ln(N)/ν.
  double four[] = {2.0, 2.0, 2.0, 2.0};
  double zeros[] = {0.0, 0.0, 0.0, 0.0};
  EXPECT_NEAR(SmoothMax(four, zeros, 4, nu).value, 2.0 + std::log(4.0) / nu, 1e-14);
  // Large ν and large values do not overflow (stable log-sum-exp).
  double big[] = {800.0, 799.0};
  double rates[] = {1.0, -1.0};
  const SmoothValue m = SmoothMax(big, rates, 2, 1e4);
  EXPECT_TRUE(std::isfinite(m.value));
  EXPECT_NEAR(m.value, 800.0, 1e-12);
  EXPECT_NEAR(m.derivative, 1.0, 1e-12);
  const SmoothValue n = SmoothMin(big, rates, 2, 1e4);
  EXPECT_NEAR(n.value, 799.0, 1e-12);
  EXPECT_NEAR(n.derivative, -1.0, 1e-12);
}

// The terms whose exponential underflows are skipped: the result must be the naive formula's,
// bit for bit, both for terms far below (skipped) and for terms just within reach (kept).
TEST(SmoothMaxTest, SkippedTermsChangeNothing) {
  const double nu = 100.0;
  const auto naive = [nu](const std::vector<double>& a, const std::vector<double>& da) {
    const double top = *std::max_element(a.begin(), a.end());
    double sum = 0.0, weighted = 0.0;
    for (std::size_t j = 0; j < a.size(); ++j) {
      const double w = std::exp(nu * (a[j] - top));
      sum += w;
      weighted += w * da[j];
    }
    return SmoothValue{top + std::log(sum) / nu, weighted / sum};
  };
  for (const double below : {7.0, 7.45, 7.47, 100.0}) {  // ν·gap = 700, 745, 747, 10⁴
    const std::vector<double> a = {1.0, 1.0 - below, 0.99};
    const std::vector<double> da = {0.5, 1e9, -2.0};
    const SmoothValue fast = SmoothMax(a.data(), da.data(), 3, nu);
    const SmoothValue slow = naive(a, da);
    EXPECT_EQ(fast.value, slow.value) << "gap " << below;
    EXPECT_EQ(fast.derivative, slow.derivative) << "gap " << below;
  }
}

AdaptiveFunnel FunnelWith(std::vector<Circumvent> circumvents) {
  FunnelParams params;
  return AdaptiveFunnel(ReachFunnel(kSpace, Vec({4.25, 3.75}), params), std::move(circumvents),
                        AdaptationParams{}, SmoothMaxParams{});
}

TEST(AdaptiveFunnelTest, LowerCircumventDrivesAnAlphaOnTheUpperBound) {
  const AdaptiveFunnel f = FunnelWith({LowerBump()});
  ASSERT_EQ(f.alpha_size(), 1);
  EXPECT_EQ(f.alpha_slots()[0].dim, 1);
  EXPECT_EQ(f.alpha_slots()[0].bound, Side::kUpper);
  const double alpha[] = {0.4};
  const double alpha_dot[] = {0.0};
  FunnelPoint p;
  f.Evaluate(1.3, alpha, alpha_dot, &p);
  double rl, ru, d1, d2;
  f.reach().Bounds(1, 1.3, &rl, &ru, &d1, &d2);
  EXPECT_NEAR(p.lower[1], 3.5, 1e-6);  // smax(ρ_L, β) with β far above ρ_L
  EXPECT_NEAR(p.upper[1], ru + 0.4, 1e-12);
  // Component 0 is untouched.
  f.reach().Bounds(0, 1.3, &rl, &ru, &d1, &d2);
  EXPECT_DOUBLE_EQ(p.lower[0], rl);
  EXPECT_DOUBLE_EQ(p.upper[0], ru);
  // At t = 0 the lower bound sits ln 2 / ν above X̲ (MATH.md).
  f.Evaluate(0.0, alpha, alpha_dot, &p);
  EXPECT_NEAR(p.lower[1], std::log(2.0) / 50.0, 1e-12);
}

TEST(AdaptiveFunnelTest, PsiAndAdaptiveLaw) {
  const AdaptiveFunnel f = FunnelWith({LowerBump()});
  double psi, psi_dot;
  f.Psi(0, 1.3, &psi, &psi_dot);
  double rl, ru, d1, d2;
  f.reach().Bounds(1, 1.3, &rl, &ru, &d1, &d2);
  EXPECT_NEAR(psi, ru - 3.5 - 0.1, 1e-12);  // ψ = ρ_U − β − μ
  // θ switches on only when ψ < 0 (sharpness 20): tiny for ψ = 0.5, near 2θ_o for ψ = −0.5.
  EXPECT_LT(f.Theta(0.5), 1e-8);
  EXPECT_NEAR(f.Theta(-0.5), 0.2, 1e-8);
  EXPECT_NEAR(f.AlphaRate(-0.5, 0.6), f.Theta(-0.5) / 0.1 - 0.3 * 0.6, 1e-12);
}

TEST(AdaptiveFunnelTest, DerivativesMatchFiniteDifferences) {
  CircumventParams params;
  params.smoothness = 0.05;
  std::vector<Circumvent> circumvents = {
      MakeCircumvent(0, "a", 1, Side::kLower, 1.0, 1.6, 2.5, 3.5, kSpace, params),
      MakeCircumvent(1, "b", 1, Side::kLower, 1.4, 2.0, 2.0, 3.0, kSpace, params),
      MakeCircumvent(2, "c", 0, Side::kUpper, 0.5, 1.2, 2.0, 3.0, kSpace, params)};
  const AdaptiveFunnel f = FunnelWith(circumvents);
  ASSERT_EQ(f.alpha_size(), 2);
  // α(t) = a0 + a1 t is a test input: γ̇ must use the α̇ it is given.
  const double a0[] = {0.2, 0.1}, a1[] = {0.3, -0.05};
  const auto at = [&](double t, FunnelPoint* p) {
    const double alpha[] = {a0[0] + a1[0] * t, a0[1] + a1[1] * t};
    f.Evaluate(t, alpha, a1, p);
  };
  for (double t = 0.05; t < 2.5; t += 0.0731) {
    FunnelPoint p, plus, minus;
    at(t, &p);
    const double h = 1e-7;
    at(t + h, &plus);
    at(t - h, &minus);
    for (int i = 0; i < 2; ++i) {
      const double fd_lower = (plus.lower[i] - minus.lower[i]) / (2 * h);
      const double fd_upper = (plus.upper[i] - minus.upper[i]) / (2 * h);
      EXPECT_NEAR(p.lower_dot[i], fd_lower, 1e-4 * std::max(1.0, std::abs(fd_lower)));
      EXPECT_NEAR(p.upper_dot[i], fd_upper, 1e-4 * std::max(1.0, std::abs(fd_upper)));
    }
  }
}

}  // namespace
}  // namespace funnelras
