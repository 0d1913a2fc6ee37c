#pragma once
// Convex obstacle shapes in the constrained components of a model, and axis-aligned boxes.
//
// Every shape answers the same questions, each with its own exact geometry:
//  - Contains(p): closed-set membership;
//  - Clip(p0, p1): the parameter interval [s_in, s_out] ⊂ [0, 1] of the segment p0 + s (p1 - p0)
//    that lies in the shape (slab test for boxes, a quadratic for balls, Cyrus-Beck for
//    polygons), or nothing;
//  - SignedDistance(p): Euclidean distance to the boundary, negative inside;
//  - Projection(i): the interval [U̲_i, Ū_i] of the shape on component i.

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace funnelras {

using Vector = Eigen::VectorXd;

/// Closed axis-aligned box Π [lower_i, upper_i].
struct Box {
  Vector lower;
  Vector upper;

  int dimension() const { return static_cast<int>(lower.size()); }
  Vector center() const { return 0.5 * (lower + upper); }
  bool Contains(const Eigen::Ref<const Vector>& p) const;
  /// True when p lies in the open box, at least `margin` from every face.
  bool ContainsStrictly(const Eigen::Ref<const Vector>& p, double margin = 0.0) const;
  bool ContainsBox(const Box& other) const;
  /// True when the two closed boxes share a point.
  bool Overlaps(const Box& other) const;
};

/// Parameter interval of a segment inside a shape.
struct SegmentClip {
  double s_in;
  double s_out;
};

enum class ShapeKind { kBox, kBall, kPolygon };

/// An immutable convex compact shape. Dimension is checked when the shape is built.
class Shape {
 public:
  virtual ~Shape() = default;
  virtual ShapeKind kind() const = 0;
  virtual int dimension() const = 0;
  virtual bool Contains(const Eigen::Ref<const Vector>& p) const = 0;
  virtual std::optional<SegmentClip> Clip(const Eigen::Ref<const Vector>& p0,
                                          const Eigen::Ref<const Vector>& p1) const = 0;
  virtual double SignedDistance(const Eigen::Ref<const Vector>& p) const = 0;
  /// Interval of the shape on component i, as {lower, upper}.
  virtual std::pair<double, double> Projection(int i) const = 0;
  /// The smallest axis-aligned box containing the shape.
  Box BoundingBox() const;
};

class BoxShape final : public Shape {
 public:
  /// @throws std::invalid_argument unless lower < upper componentwise and sizes match.
  BoxShape(Vector lower, Vector upper);
  ShapeKind kind() const override { return ShapeKind::kBox; }
  int dimension() const override { return box_.dimension(); }
  bool Contains(const Eigen::Ref<const Vector>& p) const override;
  std::optional<SegmentClip> Clip(const Eigen::Ref<const Vector>& p0,
                                  const Eigen::Ref<const Vector>& p1) const override;
  double SignedDistance(const Eigen::Ref<const Vector>& p) const override;
  std::pair<double, double> Projection(int i) const override;
  const Box& box() const { return box_; }

 private:
  Box box_;
};

class BallShape final : public Shape {
 public:
  /// @throws std::invalid_argument unless radius > 0.
  BallShape(Vector center, double radius);
  ShapeKind kind() const override { return ShapeKind::kBall; }
  int dimension() const override { return static_cast<int>(center_.size()); }
  bool Contains(const Eigen::Ref<const Vector>& p) const override;
  std::optional<SegmentClip> Clip(const Eigen::Ref<const Vector>& p0,
                                  const Eigen::Ref<const Vector>& p1) const override;
  double SignedDistance(const Eigen::Ref<const Vector>& p) const override;
  std::pair<double, double> Projection(int i) const override;
  const Vector& center() const { return center_; }
  double radius() const { return radius_; }

 private:
  Vector center_;
  double radius_;
};

/// A convex polygon in 2-D, vertices in either orientation (stored counter-clockwise).
class PolygonShape final : public Shape {
 public:
  /// @throws std::invalid_argument unless there are >= 3 vertices forming a strictly convex,
  /// non-degenerate polygon.
  explicit PolygonShape(std::vector<Eigen::Vector2d> vertices);
  ShapeKind kind() const override { return ShapeKind::kPolygon; }
  int dimension() const override { return 2; }
  bool Contains(const Eigen::Ref<const Vector>& p) const override;
  std::optional<SegmentClip> Clip(const Eigen::Ref<const Vector>& p0,
                                  const Eigen::Ref<const Vector>& p1) const override;
  double SignedDistance(const Eigen::Ref<const Vector>& p) const override;
  std::pair<double, double> Projection(int i) const override;
  const std::vector<Eigen::Vector2d>& vertices() const { return vertices_; }

 private:
  std::vector<Eigen::Vector2d> vertices_;  // counter-clockwise
  std::vector<Eigen::Vector2d> normals_;   // outward unit normals, one per edge i -> i+1
  std::vector<double> offsets_;            // normals_[i] · p <= offsets_[i] inside
};

/// A named obstacle U^j of the unsafe region.
struct Obstacle {
  std::string id;
  std::shared_ptr<const Shape> shape;
};

}  // namespace funnelras
