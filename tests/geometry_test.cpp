// Every shape's Contains agrees with its segment clip and its signed distance (seeded).
#include "funnelras/geometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "test_util.h"

namespace funnelras {
namespace {

using testing::Vec;

std::vector<std::shared_ptr<const Shape>> Shapes() {
  return {std::make_shared<BoxShape>(Vec({1.0, 2.0}), Vec({2.0, 2.5})),
          std::make_shared<BallShape>(Vec({3.0, 1.0}), 0.6),
          std::make_shared<PolygonShape>(std::vector<Eigen::Vector2d>{
              {0.5, 0.5}, {1.5, 0.7}, {1.8, 1.6}, {0.9, 1.9}}),
          std::make_shared<BoxShape>(Vec({0.0, 0.0, 0.0}), Vec({1.0, 2.0, 0.5})),
          std::make_shared<BallShape>(Vec({0.5, 0.5, 0.5, 0.5}), 0.4)};
}

TEST(GeometryTest, ContainsAgreesWithSignedDistanceAndDegenerateClip) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> coordinate(-0.5, 4.0);
  for (const auto& shape : Shapes()) {
    for (int trial = 0; trial < 2000; ++trial) {
      Vector p(shape->dimension());
      for (Eigen::Index i = 0; i < p.size(); ++i) p[i] = coordinate(rng);
      const double d = shape->SignedDistance(p);
      if (std::abs(d) < 1e-9) continue;
      EXPECT_EQ(shape->Contains(p), d < 0.0) << "shape kind " << static_cast<int>(shape->kind());
      EXPECT_EQ(shape->Clip(p, p).has_value(), d < 0.0);
    }
  }
}

TEST(GeometryTest, ClipEndpointsLieOnTheBoundaryAndMidpointsInside) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> coordinate(-0.5, 4.0);
  int clipped = 0;
  for (const auto& shape : Shapes()) {
    for (int trial = 0; trial < 2000; ++trial) {
      Vector a(shape->dimension()), b(shape->dimension());
      for (Eigen::Index i = 0; i < a.size(); ++i) {
        a[i] = coordinate(rng);
        b[i] = coordinate(rng);
      }
      const auto clip = shape->Clip(a, b);
      // Sampling the segment densely must agree with the clip.
      bool any_inside = false;
      for (int s = 0; s <= 400; ++s) any_inside |= shape->Contains(a + (b - a) * (s / 400.0));
      if (any_inside) {
        EXPECT_TRUE(clip.has_value());
      }
      if (!clip) continue;
      ++clipped;
      EXPECT_LE(clip->s_in, clip->s_out);
      const Vector mid = a + (b - a) * (0.5 * (clip->s_in + clip->s_out));
      EXPECT_LE(shape->SignedDistance(mid), 1e-9);
      for (double s : {clip->s_in, clip->s_out}) {
        if (s > 0.0 && s < 1.0) {
          EXPECT_NEAR(shape->SignedDistance(a + (b - a) * s), 0.0, 1e-9);
        }
      }
    }
  }
  EXPECT_GT(clipped, 500);  // the sample exercises the clipping, not just misses
}

TEST(GeometryTest, ThinWallCannotBeTunnelledThrough) {
  const BoxShape wall(Vec({1.5, 0.0}), Vec({1.55, 3.0}));
  // Both end points outside, on either side: the segment still hits.
  const auto clip = wall.Clip(Vec({1.0, 1.0}), Vec({2.0, 1.2}));
  ASSERT_TRUE(clip.has_value());
  EXPECT_NEAR(clip->s_in, 0.5, 1e-12);
  EXPECT_NEAR(clip->s_out, 0.55, 1e-12);
}

TEST(GeometryTest, ProjectionsAndBoundingBoxes) {
  const BallShape ball(Vec({3.9, 3.6}), 0.35);
  EXPECT_DOUBLE_EQ(ball.Projection(0).first, 3.55);
  EXPECT_DOUBLE_EQ(ball.Projection(1).second, 3.95);
  const PolygonShape tri({{0.0, 0.0}, {2.0, 0.0}, {1.0, 3.0}});
  const Box bb = tri.BoundingBox();
  EXPECT_EQ(bb.lower, Vec({0.0, 0.0}));
  EXPECT_EQ(bb.upper, Vec({2.0, 3.0}));
}

TEST(GeometryTest, SignedDistanceIsEuclidean) {
  const BoxShape box(Vec({0.0, 0.0}), Vec({1.0, 1.0}));
  EXPECT_NEAR(box.SignedDistance(Vec({2.0, 2.0})), std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(box.SignedDistance(Vec({0.5, 0.25})), -0.25, 1e-12);
  const PolygonShape square({{0.0, 0.0}, {1.0, 0.0}, {1.0, 1.0}, {0.0, 1.0}});
  EXPECT_NEAR(square.SignedDistance(Vec({2.0, 2.0})), std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(square.SignedDistance(Vec({0.5, 0.25})), -0.25, 1e-12);
}

TEST(GeometryTest, InvalidShapesAreRejected) {
  EXPECT_THROW(BoxShape(Vec({0.0, 1.0}), Vec({1.0, 1.0})), std::invalid_argument);
  EXPECT_THROW(BallShape(Vec({0.0, 0.0}), 0.0), std::invalid_argument);
  EXPECT_THROW(PolygonShape({{0.0, 0.0}, {1.0, 0.0}}), std::invalid_argument);
  // Not convex: a dart.
  EXPECT_THROW(PolygonShape({{0.0, 0.0}, {2.0, 1.0}, {4.0, 0.0}, {2.0, 3.0}}),
               std::invalid_argument);
  // Every turn to the left, but a star: the pentagram's edges cross, winding twice around.
  std::vector<Eigen::Vector2d> pentagram;
  for (int k = 0; k < 5; ++k) {
    const double angle = 2.0 * std::numbers::pi * (2 * k) / 5.0;
    pentagram.emplace_back(std::cos(angle), std::sin(angle));
  }
  try {
    PolygonShape star(pentagram);
    ADD_FAILURE() << "a pentagram was accepted as a convex polygon";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("winding 2 times"), std::string::npos) << e.what();
  }
  // Clockwise input is accepted and reoriented.
  EXPECT_NO_THROW(PolygonShape({{0.0, 0.0}, {0.0, 1.0}, {1.0, 0.0}}));
}

}  // namespace
}  // namespace funnelras
