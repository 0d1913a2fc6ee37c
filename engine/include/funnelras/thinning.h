#pragma once
// Fewer samples of a trajectory for display, with a bound on what the drawing gets wrong.

#include <cstddef>
#include <vector>

#include "funnelras/simulate.h"

namespace funnelras {

struct ThinnedPath {
  std::vector<std::size_t> keep;  // ascending sample indices, the first and the last included
  /// The polyline through the kept samples' constrained components lies within this distance
  /// of the continuous path (the cubic Hermite of Trajectory::StateAt), and the path within
  /// it of the polyline: at most `tolerance`, unless one segment between two samples bulges
  /// further from its own chord (then that bulge).
  double deviation = 0.0;
};

/// Douglas-Peucker on the path with a rigorous bound per segment: a chord between kept samples
/// a and b stands for the path when every sample between them lies within `tolerance` of it,
/// less the bulge bound of the segments beside it (clearance.h). `also_keep` (ascending) are
/// kept whatever the path does (the input plots' peaks); the stated deviation is that of the
/// polyline through every kept sample, these included. An obstacle the path clears by more than
/// `deviation` is never crossed by the polyline.
ThinnedPath ThinPath(const Trajectory& trajectory, const std::vector<int>& constrained,
                     double tolerance, const std::vector<std::size_t>& also_keep = {});

}  // namespace funnelras
