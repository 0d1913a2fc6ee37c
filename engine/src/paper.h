#pragma once
// The paper's rule for the next circumvent (eqn:firstdim).

#include "iterate.h"

namespace funnelras::internal {

/// i^ĵ = argmin_i t_i^ĵ (eqn:firstdim), random among ties; the side forced for a wall that
/// touches a face of X, random otherwise; the window is [t̲, t̄]. Components in which the
/// obstacle spans all of X cannot be circumvented and are skipped. Circumvents stack.
class PaperRule final : public CircumventRule {
 public:
  std::optional<Candidate> Choose(RunContext& context, const Evaluation& e,
                                  std::vector<Circumvent>* next) override;
  bool merges() const override { return false; }
  bool stateless() const override { return true; }
  /// Only up to the hit: the first entries into the obstacle's projections come before it (at
  /// t̲ the path is inside the obstacle, so inside each of its projections).
  int settle_apart() const override { return 1; }
};

}  // namespace funnelras::internal
