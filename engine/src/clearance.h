#pragma once
// Distances of a trajectory's continuous path, not of its samples: the verifier's geometry.
//
// Between two samples the path is the cubic Hermite curve of Trajectory::StateAt (the
// simulator records samples until that curve agrees with the integrator's own dense output,
// see simulate.cpp). Over a piece [s0, s1] of a segment the curve lies in the ball around
// its chord's midpoint of radius |chord|/2 + (s1 − s0)² max|H''| / 8 (a C² function that
// vanishes at both ends of an interval of length h is at most h² max|f''| / 8), and H'' is
// linear in s, so its largest norm is at an end. A signed distance is 1-Lipschitz, so that
// ball gives a lower bound on the distance over the piece, and the curve's midpoint an upper
// bound; branch and bound on those brackets the minimum to any tolerance.

#include <Eigen/Core>
#include <optional>
#include <utility>
#include <vector>

#include "funnelras/geometry.h"
#include "funnelras/simulate.h"
#include "funnelras/stop.h"

namespace funnelras::internal {

/// The trajectory's path in its constrained components, segment by segment in power form
/// H_k(s) = a + b s + c s² + d s³, s ∈ [0, 1], t = t_k + s (t_{k+1} − t_k).
class HermitePath {
 public:
  HermitePath(const Trajectory& trajectory, const std::vector<int>& constrained);

  int dimension() const { return static_cast<int>(a_.rows()); }
  /// Segments between consecutive samples (0 for a single sample).
  std::size_t segments() const { return static_cast<std::size_t>(a_.cols()); }
  std::size_t samples() const { return t_.size(); }
  double time(std::size_t k, double s) const { return t_[k] + s * (t_[k + 1] - t_[k]); }
  double sample_time(std::size_t k) const { return t_[k]; }
  /// The sample k itself (k < samples()).
  Eigen::Ref<const Vector> sample(std::size_t k) const {
    return samples_.col(static_cast<Eigen::Index>(k));
  }
  /// H_k(s), written into `out` (sized dimension()).
  void At(std::size_t k, double s, Vector* out) const;
  /// A bound on |H_k''(s)| over [s0, s1] (per unit s², in state units).
  double CurvatureBound(std::size_t k, double s0, double s1) const;
  /// The exact range of component i over segment k (the cubic's extrema).
  std::pair<double, double> Range(std::size_t k, int i) const;

 private:
  std::vector<double> t_;
  Eigen::MatrixXd samples_;        // dimension × samples
  Eigen::MatrixXd a_, b_, c_, d_;  // dimension × segments
};

/// A bracket of the continuous minimum of a distance: lower <= min <= upper, and the path
/// attains `upper` at time `t`, nearest to shape `shape`. `lower` is −∞ where the curve
/// cannot be bounded (its derivatives overflow a double).
struct DistanceBracket {
  double lower = 0.0;
  double upper = 0.0;
  double t = 0.0;
  int shape = -1;
  /// The stop condition fired first: the bracket still holds, but is wider than asked, and
  /// `lower` is −∞ when it fired before every piece of the path had a bound.
  bool stopped = false;
};

/// min over the path and the shapes of SignedDistance − offset, bracketed to `tolerance`
/// (wider only if a bound on the work, 200,000 splits, or `stop` comes first: upper − lower
/// says how wide). `stop` is polled every 64 samples, 64 segments and 256 splits. Nothing
/// when there are no shapes.
std::optional<DistanceBracket> MinimumDistance(const HermitePath& path,
                                               const std::vector<const Shape*>& shapes,
                                               double offset, double tolerance,
                                               const StopCondition& stop = {});

/// The first and the last time the path comes closer than `threshold` to `shape`
/// (SignedDistance − offset < threshold), or nothing. A piece whose lower bound stays under
/// the threshold when it is too short to split counts as closer, as MinimumDistance's lower
/// bound does, and so does every such piece once the work bound or `stop` (polled every 256
/// pieces) runs out: the window is then never narrower than the truth.
std::optional<std::pair<double, double>> CloserThan(const HermitePath& path, const Shape& shape,
                                                    double offset, double threshold,
                                                    const StopCondition& stop = {});

/// The smallest distance of the path to the faces of `box`, over the whole path (exact on
/// the cubic), and when it occurs. Negative when the path leaves the box.
std::pair<double, double> MinimumFaceDistance(const HermitePath& path, const Box& box);

}  // namespace funnelras::internal
