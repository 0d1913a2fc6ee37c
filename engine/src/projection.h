#pragma once
// The projection rule for the next circumvent: windows from the obstacle's projections.

#include <set>
#include <tuple>
#include <vector>

#include "iterate.h"

namespace funnelras::internal {

/// (obstacle, component, side) shown not to work.
using Infeasible = std::set<std::tuple<int, int, int>>;

/// Every (component, side) the projection rule allows for `hit` on `e`'s trajectory, cheapest
/// first: the window is the time every other constrained component is inside the obstacle's
/// projection, never one that runs to the end or opens at t = 0; `existing` circumvents of
/// this obstacle keep their side (cost −∞).
std::vector<Candidate> ProjectionCandidates(const RunContext& context, const Hit& hit,
                                            const Evaluation& e,
                                            const std::vector<Circumvent>& existing,
                                            const Infeasible& infeasible = {});

/// The cheapest projection candidate; a circumvent whose own window the trajectory enters the
/// obstacle in is dropped and its (component, side) never chosen again for that obstacle.
/// Without a window that ends, the time inside the obstacle on a side chosen before, or on the
/// first component and side with room. Circumvents merge.
class ProjectionRule final : public CircumventRule {
 public:
  std::optional<Candidate> Choose(RunContext& context, const Evaluation& e,
                                  std::vector<Circumvent>* existing) override;
  bool merges() const override { return true; }
  bool stateless() const override { return false; }  // the sides shown not to work
  /// A window is a stretch where every other component is inside the obstacle's projection,
  /// and one that runs to the path's end is refused: with the path apart from the projections
  /// in two components, no stretch can begin or go on, for any component, and the windows
  /// seen on the prefix are the whole path's.
  int settle_apart() const override { return 2; }

 private:
  Infeasible infeasible_;
};

}  // namespace funnelras::internal
