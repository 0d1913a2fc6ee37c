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
  /// The first entries into the obstacle's projections come before the hit: at t̲ the path is
  /// inside the obstacle, so inside each of its projections.
  bool reads_only_to_hit() const override { return true; }
};

}  // namespace funnelras::internal
