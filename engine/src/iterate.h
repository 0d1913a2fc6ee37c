#pragma once
// The loop of Algorithm 1: simulate, find the first hit, add a circumvent for it, repeat,
// until reach, avoid and stay hold or no circumvent helps. How the circumvent is picked is the
// rule's (the paper's, or the projection rule).

#include <optional>
#include <vector>

#include "funnelras/run_result.h"
#include "run_context.h"

namespace funnelras::internal {

/// How one iteration picks the next circumvent for the first hit.
class CircumventRule {
 public:
  virtual ~CircumventRule() = default;
  /// The circumvent for `e.hit`, or nothing when no component has room beside the obstacle.
  /// `next` is the controller the next iteration starts from (e's circumvents): a rule may drop
  /// from it a circumvent its trajectory has shown not to work.
  /// @pre e.hit is set.
  virtual std::optional<Candidate> Choose(RunContext& context, const Evaluation& e,
                                          std::vector<Circumvent>* next) = 0;
  /// Whether a circumvent of an obstacle, component and side already in place is widened
  /// (true) or another one stacked on it (false, the paper's).
  virtual bool merges() const = 0;
  /// Whether Choose depends on nothing but its arguments and the context's random draws (no
  /// state of its own carried from one attempt to the next).
  virtual bool stateless() const = 0;
  /// How far Choose reads a hit path, as RunContext::Evaluate's settle_apart: 0, the whole
  /// path; k > 0, only until its first hit is final and the path can no longer be inside the
  /// hit obstacle's projections in more than n − k components at once. So the simulation may
  /// end there.
  virtual int settle_apart() const { return 0; }
};

/// Algorithm 1 with `rule`: up to params.algorithm.max_iterations circumvents per attempt,
/// then `restarts` further attempts from no circumvents. An attempt that made no random draw
/// (every choice forced) ends the restarts with a stateless rule: the simulation, the hit test
/// and the verifier are deterministic, so the next attempt would repeat it exactly.
RunResult Iterate(RunContext& context, CircumventRule& rule, int restarts);

}  // namespace funnelras::internal
