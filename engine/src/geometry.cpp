#include "funnelras/geometry.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace funnelras {
namespace {

constexpr double kParallel = 1e-300;

std::optional<SegmentClip> MakeClip(double s_in, double s_out) {
  if (s_in > s_out) return std::nullopt;
  return SegmentClip{s_in, s_out};
}

}  // namespace

bool Box::Contains(const Eigen::Ref<const Vector>& p) const {
  return (p.array() >= lower.array()).all() && (p.array() <= upper.array()).all();
}

bool Box::ContainsStrictly(const Eigen::Ref<const Vector>& p, double margin) const {
  return (p.array() > lower.array() + margin).all() && (p.array() < upper.array() - margin).all();
}

bool Box::ContainsBox(const Box& other) const {
  return (other.lower.array() >= lower.array()).all() &&
         (other.upper.array() <= upper.array()).all();
}

bool Box::Overlaps(const Box& other) const {
  return (lower.array() <= other.upper.array()).all() &&
         (other.lower.array() <= upper.array()).all();
}

Box Shape::BoundingBox() const {
  const int n = dimension();
  Box box{Vector(n), Vector(n)};
  for (int i = 0; i < n; ++i) std::tie(box.lower[i], box.upper[i]) = Projection(i);
  return box;
}

// --- Box -----------------------------------------------------------------------------------

BoxShape::BoxShape(Vector lower, Vector upper) : box_{std::move(lower), std::move(upper)} {
  if (box_.lower.size() != box_.upper.size() || box_.lower.size() == 0) {
    throw std::invalid_argument("box: lower and upper must have the same, nonzero size (got " +
                                std::to_string(box_.lower.size()) + " and " +
                                std::to_string(box_.upper.size()) + ")");
  }
  for (int i = 0; i < box_.dimension(); ++i) {
    if (!(box_.lower[i] < box_.upper[i])) {
      throw std::invalid_argument("box: lower must be below upper in every component (not in x" +
                                  std::to_string(i + 1) + ")");
    }
  }
}

bool BoxShape::Contains(const Eigen::Ref<const Vector>& p) const { return box_.Contains(p); }

std::optional<SegmentClip> BoxShape::Clip(const Eigen::Ref<const Vector>& p0,
                                          const Eigen::Ref<const Vector>& p1) const {
  // Slab test: intersect the parameter intervals in which each coordinate is inside its slab.
  double s_in = 0.0;
  double s_out = 1.0;
  for (int i = 0; i < box_.dimension(); ++i) {
    const double d = p1[i] - p0[i];
    if (std::abs(d) < kParallel) {
      if (p0[i] < box_.lower[i] || p0[i] > box_.upper[i]) return std::nullopt;
      continue;
    }
    double a = (box_.lower[i] - p0[i]) / d;
    double b = (box_.upper[i] - p0[i]) / d;
    if (a > b) std::swap(a, b);
    s_in = std::max(s_in, a);
    s_out = std::min(s_out, b);
    if (s_in > s_out) return std::nullopt;
  }
  return MakeClip(s_in, s_out);
}

double BoxShape::SignedDistance(const Eigen::Ref<const Vector>& p) const {
  // q_i = max(lower_i − p_i, p_i − upper_i): outside, the norm of q's positive part; inside,
  // the largest (least negative) q_i. A loop, not Eigen temporaries: the verifier calls this
  // in its inner loop and must not allocate.
  double outside = 0.0;
  double deepest = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < box_.dimension(); ++i) {
    const double q = std::max(box_.lower[i] - p[i], p[i] - box_.upper[i]);
    if (q > 0.0) outside += q * q;
    deepest = std::max(deepest, q);
  }
  return std::sqrt(outside) + std::min(deepest, 0.0);
}

std::pair<double, double> BoxShape::Projection(int i) const {
  return {box_.lower[i], box_.upper[i]};
}

// --- Ball ----------------------------------------------------------------------------------

BallShape::BallShape(Vector center, double radius) : center_(std::move(center)), radius_(radius) {
  if (center_.size() == 0) throw std::invalid_argument("ball: center must not be empty");
  if (!(radius_ > 0.0) || !std::isfinite(radius_)) {
    throw std::invalid_argument("ball: radius must be a positive finite number");
  }
}

bool BallShape::Contains(const Eigen::Ref<const Vector>& p) const {
  return (p - center_).squaredNorm() <= radius_ * radius_;
}

std::optional<SegmentClip> BallShape::Clip(const Eigen::Ref<const Vector>& p0,
                                           const Eigen::Ref<const Vector>& p1) const {
  // |p0 + s d − c|² = r², a quadratic in s.
  const Vector d = p1 - p0;
  const Vector w = p0 - center_;
  const double a = d.squaredNorm();
  const double c = w.squaredNorm() - radius_ * radius_;
  if (a < kParallel) {
    if (c > 0.0) return std::nullopt;
    return SegmentClip{0.0, 1.0};
  }
  const double b = w.dot(d);  // half of the linear coefficient
  const double disc = b * b - a * c;
  if (disc < 0.0) return std::nullopt;
  const double root = std::sqrt(disc);
  return MakeClip(std::max(0.0, (-b - root) / a), std::min(1.0, (-b + root) / a));
}

double BallShape::SignedDistance(const Eigen::Ref<const Vector>& p) const {
  return (p - center_).norm() - radius_;
}

std::pair<double, double> BallShape::Projection(int i) const {
  return {center_[i] - radius_, center_[i] + radius_};
}

// --- Convex polygon ------------------------------------------------------------------------

PolygonShape::PolygonShape(std::vector<Eigen::Vector2d> vertices) : vertices_(std::move(vertices)) {
  const std::size_t count = vertices_.size();
  if (count < 3) throw std::invalid_argument("polygon: needs at least 3 vertices");
  double area2 = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    const auto& a = vertices_[i];
    const auto& b = vertices_[(i + 1) % count];
    area2 += a.x() * b.y() - b.x() * a.y();
  }
  if (!(std::abs(area2) > 0.0)) throw std::invalid_argument("polygon: has no area");
  if (area2 < 0.0) std::reverse(vertices_.begin(), vertices_.end());
  double turning = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    const Eigen::Vector2d e1 = vertices_[(i + 1) % count] - vertices_[i];
    const Eigen::Vector2d e2 = vertices_[(i + 2) % count] - vertices_[(i + 1) % count];
    const double cross = e1.x() * e2.y() - e1.y() * e2.x();
    if (cross <= 0.0) {
      throw std::invalid_argument("polygon: vertices must form a strictly convex polygon (at vertex " +
                                  std::to_string((i + 1) % count) + ")");
    }
    turning += std::atan2(cross, e1.dot(e2));
    const Eigen::Vector2d normal = Eigen::Vector2d(e1.y(), -e1.x()).normalized();
    normals_.push_back(normal);
    offsets_.push_back(normal.dot(vertices_[i]));
  }
  // Every turn to the left, yet winding twice or more (a star: 4π for a pentagram): the
  // boundary crosses itself. A convex polygon turns once, 2π.
  if (turning > 3.0 * std::numbers::pi) {
    const long windings = std::lround(turning / (2.0 * std::numbers::pi));
    throw std::invalid_argument("polygon: vertices must form a strictly convex polygon (its edges "
                                "cross each other, winding " + std::to_string(windings) +
                                " times around)");
  }
}

bool PolygonShape::Contains(const Eigen::Ref<const Vector>& p) const {
  const Eigen::Vector2d q(p[0], p[1]);
  for (std::size_t i = 0; i < normals_.size(); ++i) {
    if (normals_[i].dot(q) > offsets_[i]) return false;
  }
  return true;
}

std::optional<SegmentClip> PolygonShape::Clip(const Eigen::Ref<const Vector>& p0,
                                              const Eigen::Ref<const Vector>& p1) const {
  // Cyrus-Beck: clip the segment against each edge's half-plane n·p <= offset.
  const Eigen::Vector2d a(p0[0], p0[1]);
  const Eigen::Vector2d d = Eigen::Vector2d(p1[0], p1[1]) - a;
  double s_in = 0.0;
  double s_out = 1.0;
  for (std::size_t i = 0; i < normals_.size(); ++i) {
    const double slack = offsets_[i] - normals_[i].dot(a);
    const double rate = normals_[i].dot(d);
    if (std::abs(rate) < kParallel) {
      if (slack < 0.0) return std::nullopt;
      continue;
    }
    const double s = slack / rate;
    if (rate > 0.0) {
      s_out = std::min(s_out, s);
    } else {
      s_in = std::max(s_in, s);
    }
    if (s_in > s_out) return std::nullopt;
  }
  return MakeClip(s_in, s_out);
}

double PolygonShape::SignedDistance(const Eigen::Ref<const Vector>& p) const {
  const Eigen::Vector2d q(p[0], p[1]);
  if (Contains(p)) {
    double depth = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < normals_.size(); ++i) {
      depth = std::min(depth, offsets_[i] - normals_[i].dot(q));
    }
    return -depth;
  }
  double distance = std::numeric_limits<double>::infinity();
  const std::size_t count = vertices_.size();
  for (std::size_t i = 0; i < count; ++i) {
    const Eigen::Vector2d& a = vertices_[i];
    const Eigen::Vector2d e = vertices_[(i + 1) % count] - a;
    const double s = std::clamp((q - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
    distance = std::min(distance, (q - (a + s * e)).norm());
  }
  return distance;
}

std::pair<double, double> PolygonShape::Projection(int i) const {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (const auto& v : vertices_) {
    lo = std::min(lo, v[i]);
    hi = std::max(hi, v[i]);
  }
  return {lo, hi};
}

}  // namespace funnelras
