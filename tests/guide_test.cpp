// The guide of the `guided` strategy against arenas whose answer can be checked by hand.

#include "guide.h"

#include <gtest/gtest.h>

#include <memory>
#include <vector>

namespace funnelras::internal {
namespace {

Vector V(std::initializer_list<double> values) {
  Vector v(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double value : values) v[i++] = value;
  return v;
}

Box B(std::initializer_list<double> lower, std::initializer_list<double> upper) {
  return Box{V(lower), V(upper)};
}

std::vector<const Shape*> Pointers(const std::vector<std::unique_ptr<Shape>>& shapes) {
  std::vector<const Shape*> out;
  for (const auto& shape : shapes) out.push_back(shape.get());
  return out;
}

// The boxes of a path: each free, consecutive ones meeting in their junction, the first holding
// the start's waypoint and the last meeting the target.
void ExpectChained(const GuidePath& path, const std::vector<const Shape*>& obstacles,
                   const Box& target) {
  ASSERT_FALSE(path.boxes.empty());
  ASSERT_EQ(path.junctions.size() + 1, path.boxes.size());
  for (std::size_t k = 0; k < path.boxes.size(); ++k) {
    EXPECT_TRUE(BoxFree(path.boxes[k], obstacles)) << "box " << k;
    if (k + 1 < path.boxes.size()) {
      EXPECT_TRUE(path.boxes[k].ContainsBox(path.junctions[k])) << k;
      EXPECT_TRUE(path.boxes[k + 1].ContainsBox(path.junctions[k])) << k;
    }
  }
  EXPECT_TRUE(path.boxes.front().Contains(path.waypoints.front()));
  EXPECT_TRUE(target.Contains(path.waypoints.back()));
  EXPECT_TRUE(path.boxes.back().Contains(path.waypoints.back()));
}

TEST(Guide, GoesThroughTheGapOfAWall) {
  // A wall across x1 = 4.5..5.5 with one gap at x2 in [7, 8]: every path from the left half
  // to the right half crosses the wall's band through the gap.
  std::vector<std::unique_ptr<Shape>> shapes;
  shapes.push_back(std::make_unique<BoxShape>(V({4.5, 0.0}), V({5.5, 7.0})));
  shapes.push_back(std::make_unique<BoxShape>(V({4.5, 8.0}), V({5.5, 10.0})));
  const auto obstacles = Pointers(shapes);
  const Box space = B({0, 0}, {10, 10});
  const Box target = B({8, 1}, {9.5, 2.5});
  const auto path = FindGuide(space, obstacles, V({1.0, 1.0}), target);
  ASSERT_TRUE(path.has_value());
  ExpectChained(*path, obstacles, target);
  // The box that spans the band x1 in [4.5, 5.5] lies inside the gap.
  bool crossed = false;
  for (const Box& box : path->boxes) {
    if (box.lower[0] < 5.5 && box.upper[0] > 4.5) {
      EXPECT_GE(box.lower[1], 7.0);
      EXPECT_LE(box.upper[1], 8.0);
      crossed = true;
    }
  }
  EXPECT_TRUE(crossed);
}

TEST(Guide, FindsNoPathThroughAClosedWall) {
  std::vector<std::unique_ptr<Shape>> shapes;
  shapes.push_back(std::make_unique<BoxShape>(V({4.5, 0.0}), V({5.5, 10.0})));
  const auto path =
      FindGuide(B({0, 0}, {10, 10}), Pointers(shapes), V({1.0, 1.0}), B({8, 1}, {9.5, 2.5}));
  EXPECT_FALSE(path.has_value());
}

TEST(Guide, FindsNoPathToATargetInsideAnObstacle) {
  std::vector<std::unique_ptr<Shape>> shapes;
  shapes.push_back(std::make_unique<BallShape>(V({8.5, 8.5}), 1.5));
  const auto path =
      FindGuide(B({0, 0}, {10, 10}), Pointers(shapes), V({1.0, 1.0}), B({8, 8}, {9, 9}));
  EXPECT_FALSE(path.has_value());
}

TEST(Guide, AnOpenArenaIsOneBox) {
  // Nothing in the way and no limit on a box: the start's cell and the target's span one box.
  const Box target = B({8, 8}, {9, 9});
  const auto path = FindGuide(B({0, 0}, {10, 10}), {}, V({1.0, 1.0}), target);
  ASSERT_TRUE(path.has_value());
  EXPECT_EQ(path->boxes.size(), 1u);
  ExpectChained(*path, {}, target);
}

TEST(Guide, WorksInThreeDimensions) {
  // A slab across x3 = 4..6 with a hole at x1, x2 in [1, 2]: the path goes through the hole.
  std::vector<std::unique_ptr<Shape>> shapes;
  shapes.push_back(std::make_unique<BoxShape>(V({2, 0, 4}), V({10, 10, 6})));
  shapes.push_back(std::make_unique<BoxShape>(V({0, 2, 4}), V({2, 10, 6})));
  shapes.push_back(std::make_unique<BoxShape>(V({0, 0, 4}), V({1, 2, 6})));
  shapes.push_back(std::make_unique<BoxShape>(V({1, 0, 4}), V({2, 1, 6})));
  const auto obstacles = Pointers(shapes);
  const Box target = B({7, 7, 8}, {9, 9, 9.5});
  GuideOptions options;
  options.coarsest_divisions = 20;
  options.finest_divisions = 40;
  const auto path = FindGuide(B({0, 0, 0}, {10, 10, 10}), obstacles, V({8, 8, 1}), target, options);
  ASSERT_TRUE(path.has_value());
  ExpectChained(*path, obstacles, target);
  for (const Box& box : path->boxes) {
    if (box.lower[2] < 6.0 && box.upper[2] > 4.0) {
      EXPECT_GE(box.lower[0], 1.0);
      EXPECT_LE(box.upper[0], 2.0);
      EXPECT_GE(box.lower[1], 1.0);
      EXPECT_LE(box.upper[1], 2.0);
    }
  }
}

TEST(Guide, WorksInFourDimensionsWithinTheCellBudget) {
  // A hypercube in the middle of [0, 10]⁴: the default grid of 32 divisions a side would be
  // 32⁴ > 2¹⁸ cells, so the guide must take a coarser one rather than report no path.
  std::vector<std::unique_ptr<Shape>> shapes;
  shapes.push_back(std::make_unique<BoxShape>(V({3, 3, 3, 3}), V({7, 7, 7, 7})));
  const auto obstacles = Pointers(shapes);
  const Box target = B({8, 8, 8, 8}, {9.5, 9.5, 9.5, 9.5});
  const auto path =
      FindGuide(B({0, 0, 0, 0}, {10, 10, 10, 10}), obstacles, V({1, 1, 1, 1}), target);
  ASSERT_TRUE(path.has_value());
  ExpectChained(*path, obstacles, target);
}

TEST(Guide, BoxesRespectTheirSizeLimit) {
  const Box target = B({8, 8}, {9, 9});
  GuideOptions options;
  options.max_box_cells = [](const Vector&) { return 4.0; };
  const auto path = FindGuide(B({0, 0}, {10, 10}), {}, V({1.0, 1.0}), target, options);
  ASSERT_TRUE(path.has_value());
  EXPECT_GT(path->boxes.size(), 1u);
  for (const Box& box : path->boxes) {
    EXPECT_LE(((box.upper - box.lower).array() / path->cell.array()).maxCoeff(), 4.0 + 1e-9);
  }
  ExpectChained(*path, {}, target);
}

TEST(Guide, BoxFreeIsSoundForBalls) {
  std::vector<std::unique_ptr<Shape>> shapes;
  shapes.push_back(std::make_unique<BallShape>(V({0.0, 0.0}), 1.0));
  const auto obstacles = Pointers(shapes);
  // The ball's bounding box meets both; only the second box meets the ball.
  EXPECT_TRUE(BoxFree(B({0.8, 0.8}, {1.0, 1.0}), obstacles));
  EXPECT_FALSE(BoxFree(B({0.6, 0.6}, {1.0, 1.0}), obstacles));
}

}  // namespace
}  // namespace funnelras::internal
