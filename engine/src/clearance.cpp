#include "clearance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>

namespace funnelras::internal {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
/// Pieces shorter than this (in s) are not split: their lower bound is final.
constexpr double kShortestPiece = 1e-9;

/// The roots of p(s) = b + 2c s + 3d s² in (0, 1), where a cubic's derivative vanishes.
int StationaryPoints(double b, double c, double d, double roots[2]) {
  int count = 0;
  const auto keep = [&](double s) {
    if (s > 0.0 && s < 1.0) roots[count++] = s;
  };
  const double qa = 3.0 * d, qb = 2.0 * c, qc = b;
  const double scale = std::max({std::abs(qa), std::abs(qb), std::abs(qc)});
  if (scale == 0.0) return 0;
  if (std::abs(qa) <= 1e-14 * scale) {
    if (qb != 0.0) keep(-qc / qb);
    return count;
  }
  const double disc = qb * qb - 4.0 * qa * qc;
  if (disc < 0.0) return 0;
  // The stable form of the two roots.
  const double q = -0.5 * (qb + std::copysign(std::sqrt(disc), qb));
  if (q != 0.0) {
    keep(q / qa);
    keep(qc / q);
  } else {
    keep(0.0);
  }
  return count;
}

}  // namespace

HermitePath::HermitePath(const Trajectory& trajectory, const std::vector<int>& constrained) {
  const auto n = static_cast<Eigen::Index>(constrained.size());
  const std::size_t count = trajectory.size();
  t_ = trajectory.t;
  samples_.resize(n, static_cast<Eigen::Index>(count));
  const auto segments = static_cast<Eigen::Index>(count > 0 ? count - 1 : 0);
  a_.resize(n, segments);
  b_.resize(n, segments);
  c_.resize(n, segments);
  d_.resize(n, segments);
  for (std::size_t k = 0; k < count; ++k) {
    for (Eigen::Index i = 0; i < n; ++i) {
      samples_(i, static_cast<Eigen::Index>(k)) =
          trajectory.x[k][constrained[static_cast<std::size_t>(i)]];
    }
  }
  for (Eigen::Index k = 0; k < segments; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    const double h = t_[uk + 1] - t_[uk];
    for (Eigen::Index i = 0; i < n; ++i) {
      const int state = constrained[static_cast<std::size_t>(i)];
      const double p0 = samples_(i, k), p1 = samples_(i, k + 1);
      // A zero-length segment (a repeated time) is its sample: StateAt returns x[k] there.
      const double v0 = h > 0.0 ? h * trajectory.xdot[uk][state] : 0.0;
      const double v1 = h > 0.0 ? h * trajectory.xdot[uk + 1][state] : 0.0;
      const double q1 = h > 0.0 ? p1 : p0;
      a_(i, k) = p0;
      b_(i, k) = v0;
      c_(i, k) = 3.0 * (q1 - p0) - 2.0 * v0 - v1;
      d_(i, k) = 2.0 * (p0 - q1) + v0 + v1;
    }
  }
}

void HermitePath::At(std::size_t k, double s, Vector* out) const {
  const auto ik = static_cast<Eigen::Index>(k);
  for (Eigen::Index i = 0; i < a_.rows(); ++i) {
    (*out)[i] = a_(i, ik) + s * (b_(i, ik) + s * (c_(i, ik) + s * d_(i, ik)));
  }
}

double HermitePath::CurvatureBound(std::size_t k, double s0, double s1) const {
  const auto ik = static_cast<Eigen::Index>(k);
  double n0 = 0.0, n1 = 0.0;
  for (Eigen::Index i = 0; i < a_.rows(); ++i) {
    const double h0 = 2.0 * c_(i, ik) + 6.0 * d_(i, ik) * s0;
    const double h1 = 2.0 * c_(i, ik) + 6.0 * d_(i, ik) * s1;
    n0 += h0 * h0;
    n1 += h1 * h1;
  }
  return std::sqrt(std::max(n0, n1));
}

std::pair<double, double> HermitePath::Range(std::size_t k, int i) const {
  const auto ik = static_cast<Eigen::Index>(k);
  const double a = a_(i, ik), b = b_(i, ik), c = c_(i, ik), d = d_(i, ik);
  double lo = std::min(a, a + b + c + d);
  double hi = std::max(a, a + b + c + d);
  double roots[2];
  const int count = StationaryPoints(b, c, d, roots);
  for (int r = 0; r < count; ++r) {
    const double s = roots[r];
    const double v = a + s * (b + s * (c + s * d));
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  return {lo, hi};
}

namespace {

/// A piece [s0, s1] of segment k, with a lower bound on the distance to one shape over it.
struct Piece {
  double lower;
  int shape;
  std::size_t segment;
  double s0, s1;
  bool operator>(const Piece& other) const { return lower > other.lower; }
};

/// Evaluates bounds on pieces of one path with preallocated buffers.
class Bounder {
 public:
  explicit Bounder(const HermitePath& path)
      : path_(path),
        p0_(path.dimension()),
        p1_(path.dimension()),
        mid_(path.dimension()),
        point_(path.dimension()) {}

  /// A cheap lower bound of the shape's signed distance over the piece: the ball around the
  /// chord's midpoint that encloses the curve.
  double Lower(const Shape& shape, std::size_t k, double s0, double s1) {
    Chord(k, s0, s1);
    mid_ = 0.5 * (p0_ + p1_);
    return shape.SignedDistance(mid_) - 0.5 * (p1_ - p0_).norm() - bulge_;
  }

  /// A tighter one: the minimum over the chord itself, less the bulge. The signed distance of
  /// a convex set is convex along a line, so golden-section search finds the chord's minimum;
  /// the 1-Lipschitz bound covers the search's last interval. Where the path runs along an
  /// obstacle at a nearly constant gap the ball's half-chord loss would force splitting down to
  /// the tolerance; this bound converges with the bulge, which falls fourfold per split.
  double TightLower(const Shape& shape, std::size_t k, double s0, double s1) {
    Chord(k, s0, s1);
    constexpr double kGolden = 0.6180339887498949;
    constexpr int kSteps = 48;  // 0.618^48 ≈ 1e-10 of the chord left
    double a = 0.0, b = 1.0;
    double x1 = b - kGolden * (b - a), x2 = a + kGolden * (b - a);
    double f1 = OnChord(shape, x1), f2 = OnChord(shape, x2);
    for (int step = 0; step < kSteps; ++step) {
      if (f1 <= f2) {
        b = x2;
        x2 = x1;
        f2 = f1;
        x1 = b - kGolden * (b - a);
        f1 = OnChord(shape, x1);
      } else {
        a = x1;
        x1 = x2;
        f1 = f2;
        x2 = a + kGolden * (b - a);
        f2 = OnChord(shape, x2);
      }
    }
    const double best = std::min({f1, f2, OnChord(shape, 0.0), OnChord(shape, 1.0)});
    return best - (b - a) * (p1_ - p0_).norm() - bulge_;
  }

  /// The distance at a point of the curve.
  double At(const Shape& shape, std::size_t k, double s) {
    path_.At(k, s, &mid_);
    return shape.SignedDistance(mid_);
  }

 private:
  void Chord(std::size_t k, double s0, double s1) {
    path_.At(k, s0, &p0_);
    path_.At(k, s1, &p1_);
    const double ds = s1 - s0;
    bulge_ = 0.125 * ds * ds * path_.CurvatureBound(k, s0, s1);
  }

  double OnChord(const Shape& shape, double s) {
    point_ = p0_ + s * (p1_ - p0_);
    return shape.SignedDistance(point_);
  }

  const HermitePath& path_;
  Vector p0_, p1_, mid_, point_;
  double bulge_ = 0.0;
};

/// Splits beyond which the bracket is left as wide as it is (and says so): a bound on the work.
constexpr int kMostSplits = 200000;

}  // namespace

std::optional<DistanceBracket> MinimumDistance(const HermitePath& path,
                                               const std::vector<const Shape*>& shapes,
                                               double offset, double tolerance,
                                               const StopCondition& stop) {
  if (shapes.empty() || path.samples() == 0) return std::nullopt;
  DistanceBracket best;
  best.upper = kInfinity;
  // Cut short before every piece has a bound: the samples seen give the upper bound only.
  const auto unbounded = [&best] {
    best.lower = -kInfinity;
    best.stopped = true;
    return best;
  };
  // The samples themselves: the upper bound to prune with.
  for (std::size_t k = 0; k < path.samples(); ++k) {
    if ((k & 63) == 63 && stop.ShouldStop()) return unbounded();
    for (std::size_t j = 0; j < shapes.size(); ++j) {
      const double d = shapes[j]->SignedDistance(path.sample(k)) - offset;
      if (d < best.upper) {
        best.upper = d;
        best.t = path.sample_time(k);
        best.shape = static_cast<int>(j);
      }
    }
  }
  Bounder bounder(path);
  std::priority_queue<Piece, std::vector<Piece>, std::greater<>> queue;
  double settled = kInfinity;  // the smallest lower bound of a piece no longer in the queue
  // A piece is kept while it could still hold a point below the best by more than the
  // tolerance: first by the cheap bound, then by the tight one.
  const auto offer = [&](Piece piece) {
    const Shape& shape = *shapes[static_cast<std::size_t>(piece.shape)];
    // A bound that is not a finite number (the curve's derivatives overflow) bounds nothing,
    // and splitting cannot mend it (the pieces share the segment's coefficients): settle the
    // piece at −∞ so the bracket says so instead of dropping it.
    if (!std::isfinite(piece.lower)) {
      settled = -kInfinity;
      return;
    }
    const bool splittable = piece.s1 - piece.s0 > kShortestPiece;
    if (piece.lower < best.upper - tolerance && splittable) {
      piece.lower = std::max(piece.lower,
                             bounder.TightLower(shape, piece.segment, piece.s0, piece.s1) - offset);
    }
    if (piece.lower < best.upper - tolerance && splittable) {
      queue.push(piece);
    } else {
      settled = std::min(settled, piece.lower);
    }
  };
  // A cheap first bound per segment and shape: the distance between the segment's box (its
  // samples' box grown by its bulge bound) and the shape's bounding box, which no point of the
  // shape is nearer than.
  std::vector<Box> bounds;
  for (const Shape* shape : shapes) bounds.push_back(shape->BoundingBox());
  const int n = path.dimension();
  for (std::size_t k = 0; k < path.segments(); ++k) {
    if ((k & 63) == 63 && stop.ShouldStop()) return unbounded();
    const double bulge = 0.125 * path.CurvatureBound(k, 0.0, 1.0);
    const auto p0 = path.sample(k);
    const auto p1 = path.sample(k + 1);
    for (std::size_t j = 0; j < shapes.size(); ++j) {
      double gap2 = 0.0;
      for (int i = 0; i < n; ++i) {
        const double lo = std::min(p0[i], p1[i]) - bulge, hi = std::max(p0[i], p1[i]) + bulge;
        const double g = std::max({bounds[j].lower[i] - hi, lo - bounds[j].upper[i], 0.0});
        gap2 += g * g;
      }
      const double gap = std::sqrt(gap2) - offset;
      if (gap >= best.upper - tolerance) {
        settled = std::min(settled, gap);
        continue;
      }
      offer({bounder.Lower(*shapes[j], k, 0.0, 1.0) - offset, static_cast<int>(j), k, 0.0, 1.0});
    }
  }
  for (int splits = 0; !queue.empty() && splits < kMostSplits; ++splits) {
    const Piece piece = queue.top();
    if (piece.lower >= best.upper - tolerance) break;
    // Every piece left keeps its bound: cut short, the bracket is only wider.
    if ((splits & 255) == 255 && stop.ShouldStop()) {
      best.stopped = true;
      break;
    }
    queue.pop();
    const Shape& shape = *shapes[static_cast<std::size_t>(piece.shape)];
    const double mid = 0.5 * (piece.s0 + piece.s1);
    const double d = bounder.At(shape, piece.segment, mid) - offset;
    if (d < best.upper) {
      best.upper = d;
      best.t = path.time(piece.segment, mid);
      best.shape = piece.shape;
    }
    offer({bounder.Lower(shape, piece.segment, piece.s0, mid) - offset, piece.shape, piece.segment,
           piece.s0, mid});
    offer({bounder.Lower(shape, piece.segment, mid, piece.s1) - offset, piece.shape, piece.segment,
           mid, piece.s1});
  }
  best.lower = std::min({best.upper, settled, queue.empty() ? kInfinity : queue.top().lower});
  return best;
}

namespace {

/// The first (or last) s in [s0, s1] of segment k where the curve comes closer than the
/// threshold, depth first from the near end. `budget` counts the pieces it may still look at;
/// when it runs out, or `stop` fires (polled every 256 pieces; it then empties the budget),
/// the piece at hand counts as closer (as a lower bound under the threshold says it may be).
std::optional<double> Extreme(Bounder& bounder, const Shape& shape, std::size_t k, double s0,
                              double s1, double offset, double threshold, bool first, int* budget,
                              const StopCondition& stop) {
  if (bounder.Lower(shape, k, s0, s1) - offset >= threshold) return std::nullopt;
  const double end = first ? s0 : s1;
  if (bounder.At(shape, k, end) - offset < threshold) return end;
  if (s1 - s0 <= kShortestPiece || --*budget <= 0) return end;
  if ((*budget & 255) == 0 && stop.ShouldStop()) {
    *budget = 0;
    return end;
  }
  if (bounder.TightLower(shape, k, s0, s1) - offset >= threshold) return std::nullopt;
  const double mid = 0.5 * (s0 + s1);
  const double near0 = first ? s0 : mid, near1 = first ? mid : s1;
  const double far0 = first ? mid : s0, far1 = first ? s1 : mid;
  if (auto s = Extreme(bounder, shape, k, near0, near1, offset, threshold, first, budget, stop)) {
    return s;
  }
  return Extreme(bounder, shape, k, far0, far1, offset, threshold, first, budget, stop);
}

}  // namespace

std::optional<std::pair<double, double>> CloserThan(const HermitePath& path, const Shape& shape,
                                                    double offset, double threshold,
                                                    const StopCondition& stop) {
  if (path.samples() == 0) return std::nullopt;
  if (path.segments() == 0) {
    if (shape.SignedDistance(path.sample(0)) - offset < threshold) {
      return std::pair{path.sample_time(0), path.sample_time(0)};
    }
    return std::nullopt;
  }
  Bounder bounder(path);
  std::optional<double> enter, exit;
  int budget = kMostSplits;
  for (std::size_t k = 0; k < path.segments() && !enter; ++k) {
    if (auto s = Extreme(bounder, shape, k, 0.0, 1.0, offset, threshold, true, &budget, stop)) {
      enter = path.time(k, *s);
    }
  }
  if (!enter) return std::nullopt;
  for (std::size_t k = path.segments(); k-- > 0 && !exit;) {
    if (auto s = Extreme(bounder, shape, k, 0.0, 1.0, offset, threshold, false, &budget, stop)) {
      exit = path.time(k, *s);
    }
  }
  return std::pair{*enter, std::max(*enter, exit.value_or(*enter))};
}

std::pair<double, double> MinimumFaceDistance(const HermitePath& path, const Box& box) {
  double best = kInfinity;
  double when = 0.0;
  const auto consider = [&](double d, double t) {
    if (std::isnan(d)) d = -kInfinity;  // an overflowing curve: no bound, so no clearance
    if (d < best) {
      best = d;
      when = t;
    }
  };
  for (std::size_t k = 0; k < path.samples(); ++k) {
    for (int i = 0; i < path.dimension(); ++i) {
      const double v = path.sample(k)[i];
      consider(std::min(v - box.lower[i], box.upper[i] - v), path.sample_time(k));
    }
  }
  for (std::size_t k = 0; k < path.segments(); ++k) {
    for (int i = 0; i < path.dimension(); ++i) {
      const auto [lo, hi] = path.Range(k, i);
      consider(std::min(lo - box.lower[i], box.upper[i] - hi), path.time(k, 0.5));
    }
  }
  return {best, when};
}

}  // namespace funnelras::internal
