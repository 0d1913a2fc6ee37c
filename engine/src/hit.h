#pragma once
// The synthesizer's hit test: exact segment-vs-shape clipping between consecutive samples of a
// trajectory, refined on the Hermite dense output. The verifier does not use it.

#include <optional>
#include <vector>

#include "funnelras/geometry.h"
#include "funnelras/simulate.h"

namespace funnelras::internal {

/// The constrained components of every sample, one column per sample.
Eigen::MatrixXd Positions(const Trajectory& trajectory, const std::vector<int>& constrained);

struct ObstacleHit {
  double t_enter;  // t̲ = inf {t : x(t) ∈ U}
  double t_exit;   // t̄ = sup {t : x(t) ∈ U}
};

/// [t̲, t̄] of one obstacle, or nothing if the trajectory never enters it.
std::optional<ObstacleHit> FindHit(const Trajectory& trajectory, const Eigen::MatrixXd& positions,
                                   const std::vector<int>& constrained, const Shape& shape);

/// t_i = inf {t : x_i(t) ∈ [lo, hi]} (eqn:firstdim) for the constrained component at row `row`.
std::optional<double> FirstProjectionEntry(const Trajectory& trajectory,
                                           const Eigen::MatrixXd& positions, int row,
                                           int state_index, double lo, double hi);

}  // namespace funnelras::internal
