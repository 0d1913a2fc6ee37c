#pragma once
// Fewer samples of a trajectory for display, with a bound on what the drawing gets wrong.

#include <cstddef>
#include <limits>
#include <vector>

#include "funnelras/simulate.h"

namespace funnelras {

struct ThinnedPath {
  std::vector<std::size_t> keep;  // ascending sample indices, the first and the last included
  /// The polyline through the kept samples' constrained components lies within this distance
  /// of the continuous path (the cubic Hermite of Trajectory::StateAt), and the path within
  /// it of the polyline: at most `tolerance`, unless one segment between two samples bulges
  /// further from its own chord (then that bulge), or `max_keep` stopped the thinning first.
  double deviation = 0.0;
};

/// Douglas-Peucker on the path with a rigorous bound per segment: a chord between kept samples
/// a and b stands for the path when every sample between them lies within `tolerance` of it,
/// less the bulge bound of the segments beside it (clearance.h). `also_keep` (ascending) are
/// kept whatever the path does (the input plots' peaks); the stated deviation is that of the
/// polyline through every kept sample, these included. An obstacle the path clears by more than
/// `deviation` is never crossed by the polyline. The chord farthest from the path is split
/// first, and no split is made once `max_keep` samples are kept (the first, the last and
/// `also_keep` are kept whatever it says), so a cap keeps the best polyline it can.
ThinnedPath ThinPath(const Trajectory& trajectory, const std::vector<int>& constrained,
                     double tolerance, const std::vector<std::size_t>& also_keep = {},
                     std::size_t max_keep = std::numeric_limits<std::size_t>::max());

}  // namespace funnelras
