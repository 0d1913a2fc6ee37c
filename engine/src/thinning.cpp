#include "funnelras/thinning.h"

#include <algorithm>
#include <cmath>
#include <queue>
#include <utility>

#include "clearance.h"

namespace funnelras {
namespace {

/// Distance from p to the segment [a, b].
double ToSegment(const Eigen::Ref<const Vector>& p, const Eigen::Ref<const Vector>& a,
                 const Eigen::Ref<const Vector>& b) {
  const Vector d = b - a;
  const double length2 = d.squaredNorm();
  const double s = length2 > 0.0 ? std::clamp((p - a).dot(d) / length2, 0.0, 1.0) : 0.0;
  return (p - (a + s * d)).norm();
}

}  // namespace

ThinnedPath ThinPath(const Trajectory& trajectory, const std::vector<int>& constrained,
                     double tolerance, const std::vector<std::size_t>& also_keep,
                     std::size_t max_keep) {
  ThinnedPath out;
  const std::size_t n = trajectory.size();
  if (n == 0) return out;
  const internal::HermitePath path(trajectory, constrained);
  // How far the curve of segment k can stray from its own chord (h² max|H''| / 8, s ∈ [0, 1]).
  std::vector<double> bulge(path.segments());
  for (std::size_t k = 0; k < path.segments(); ++k) {
    bulge[k] = 0.125 * path.CurvatureBound(k, 0.0, 1.0);
  }
  // How far the curve of segments a..b-1 lies from the chord [a, b], at most; and the sample
  // between a and b farthest from the chord, where Douglas-Peucker splits.
  std::vector<double> off(n, 0.0);
  const auto error = [&](std::size_t a, std::size_t b, std::size_t* farthest) {
    double far = -1.0;
    off[a] = off[b] = 0.0;
    for (std::size_t k = a + 1; k < b; ++k) {
      off[k] = ToSegment(path.sample(k), path.sample(a), path.sample(b));
      if (off[k] > far) {
        far = off[k];
        *farthest = k;
      }
    }
    double worst = 0.0;
    for (std::size_t k = a; k < b; ++k)
      worst = std::max(worst, std::max(off[k], off[k + 1]) + bulge[k]);
    return worst;
  };
  std::vector<bool> kept(n, false);
  kept[0] = kept[n - 1] = true;
  for (std::size_t k : also_keep) {
    if (k < n) kept[k] = true;
  }
  std::size_t count = static_cast<std::size_t>(std::count(kept.begin(), kept.end(), true));
  // The chords still to split, the one farthest from the path first. Without a cap every one
  // is split until it is within the tolerance, in whatever order: the same samples.
  struct Range {
    double worst;
    std::size_t a, b, farthest;
    bool operator<(const Range& other) const { return worst < other.worst; }
  };
  std::priority_queue<Range> open;
  const auto offer = [&](std::size_t a, std::size_t b) {
    std::size_t farthest = a;
    const double worst = error(a, b, &farthest);
    if (worst <= tolerance || b == a + 1) {
      out.deviation = std::max(out.deviation, worst);
    } else {
      open.push({worst, a, b, farthest});
    }
  };
  for (std::size_t a = 0, b = 1; b < n; ++b) {
    if (!kept[b]) continue;
    offer(a, b);
    a = b;
  }
  while (!open.empty() && count < max_keep) {
    const Range range = open.top();
    open.pop();
    kept[range.farthest] = true;
    ++count;
    offer(range.a, range.farthest);
    offer(range.farthest, range.b);
  }
  if (!open.empty()) out.deviation = std::max(out.deviation, open.top().worst);  // capped
  for (std::size_t k = 0; k < n; ++k) {
    if (kept[k]) out.keep.push_back(k);
  }
  return out;
}

}  // namespace funnelras
