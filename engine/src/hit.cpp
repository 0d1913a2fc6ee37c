#include "hit.h"

namespace funnelras::internal {
namespace {

constexpr int kRefine = 16;  // Hermite sub-samples per segment when refining t̲ and t̄

Eigen::VectorXd Select(const Vector& x, const std::vector<int>& constrained) {
  Eigen::VectorXd p(static_cast<Eigen::Index>(constrained.size()));
  for (std::size_t k = 0; k < constrained.size(); ++k) {
    p[static_cast<Eigen::Index>(k)] = x[constrained[k]];
  }
  return p;
}

/// Refines a candidate segment [t_a, t_b] on the dense output: the entry (first) or exit
/// (last) time of the curve in the shape, or nothing if the curve itself misses it.
std::optional<double> Refine(const Trajectory& trajectory, const std::vector<int>& constrained,
                             const Shape& shape, double t_a, double t_b, bool entry) {
  Eigen::VectorXd points[kRefine + 1];
  for (int s = 0; s <= kRefine; ++s) {
    points[s] = Select(trajectory.StateAt(t_a + (t_b - t_a) * s / kRefine), constrained);
  }
  const double h = (t_b - t_a) / kRefine;
  for (int q = 0; q < kRefine; ++q) {
    const int s = entry ? q : kRefine - 1 - q;
    if (const auto clip = shape.Clip(points[s], points[s + 1])) {
      return t_a + h * s + h * (entry ? clip->s_in : clip->s_out);
    }
  }
  return std::nullopt;
}

}  // namespace

Eigen::MatrixXd Positions(const Trajectory& trajectory, const std::vector<int>& constrained) {
  Eigen::MatrixXd positions(static_cast<Eigen::Index>(constrained.size()),
                            static_cast<Eigen::Index>(trajectory.size()));
  for (std::size_t s = 0; s < trajectory.size(); ++s) {
    for (std::size_t k = 0; k < constrained.size(); ++k) {
      positions(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(s)) =
          trajectory.x[s][constrained[k]];
    }
  }
  return positions;
}

std::optional<ObstacleHit> FindHit(const Trajectory& trajectory, const Eigen::MatrixXd& positions,
                                   const std::vector<int>& constrained, const Shape& shape) {
  const Eigen::Index count = positions.cols();
  if (count == 0) return std::nullopt;
  if (count == 1) {
    if (!shape.Contains(positions.col(0))) return std::nullopt;
    return ObstacleHit{trajectory.t[0], trajectory.t[0]};
  }
  const Box bounds = shape.BoundingBox();
  const auto touches = [&](Eigen::Index s) {
    // Cheap rejection on the segment's bounding box before the exact clip.
    const auto a = positions.col(s);
    const auto b = positions.col(s + 1);
    if ((a.cwiseMax(b).array() < bounds.lower.array()).any() ||
        (a.cwiseMin(b).array() > bounds.upper.array()).any()) {
      return false;
    }
    return shape.Clip(a, b).has_value();
  };
  const auto time = [&](Eigen::Index s) { return trajectory.t[static_cast<std::size_t>(s)]; };

  std::optional<double> enter;
  Eigen::Index first = -1;
  for (Eigen::Index s = 0; s + 1 < count && !enter; ++s) {
    if (!touches(s)) continue;
    enter = Refine(trajectory, constrained, shape, time(s), time(s + 1), /*entry=*/true);
    first = s;
  }
  if (!enter) return std::nullopt;
  for (Eigen::Index s = count - 2; s >= first; --s) {
    if (!touches(s)) continue;
    if (auto exit = Refine(trajectory, constrained, shape, time(s), time(s + 1), false)) {
      return ObstacleHit{*enter, std::max(*enter, *exit)};
    }
  }
  return ObstacleHit{*enter, *enter};
}

std::optional<double> FirstProjectionEntry(const Trajectory& trajectory,
                                           const Eigen::MatrixXd& positions, int row,
                                           int state_index, double lo, double hi) {
  const Eigen::Index count = positions.cols();
  for (Eigen::Index s = 0; s < count; ++s) {
    const double a = positions(row, s);
    if (a >= lo && a <= hi) return trajectory.t[static_cast<std::size_t>(s)];
    if (s + 1 == count) break;
    const double b = positions(row, s + 1);
    if ((a < lo && b < lo) || (a > hi && b > hi)) continue;
    // The segment crosses into [lo, hi]: refine the crossing of the nearer face by bisection on
    // the dense output.
    const double face = a < lo ? lo : hi;
    double t_a = trajectory.t[static_cast<std::size_t>(s)];
    double t_b = trajectory.t[static_cast<std::size_t>(s + 1)];
    const bool below = a < lo;
    for (int it = 0; it < 40; ++it) {
      const double mid = 0.5 * (t_a + t_b);
      const double value = trajectory.StateAt(mid)[state_index];
      if (below ? value < face : value > face) {
        t_a = mid;
      } else {
        t_b = mid;
      }
    }
    return t_b;
  }
  return std::nullopt;
}

}  // namespace funnelras::internal
