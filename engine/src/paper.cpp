#include "paper.h"

#include <algorithm>
#include <sstream>
#include <string>

#include "hit.h"
#include "strategy.h"
#include "text.h"

namespace funnelras::internal {

std::optional<Candidate> PaperRule::Choose(RunContext& context, const Evaluation& e,
                                           std::vector<Circumvent>* /*next*/) {
  const Hit& hit = *e.hit;
  const ControlAffineModel& model = context.model();
  const auto& shape = *context.arena().obstacles[static_cast<std::size_t>(hit.obstacle)].shape;
  const Box& space = context.arena().state_space;
  const double tol = context.Tolerance();
  std::vector<int> candidates;
  std::vector<double> entries;
  for (int i = 0; i < model.constrained_size(); ++i) {
    const auto [lo, hi] = shape.Projection(i);
    if (lo <= space.lower[i] + tol && hi >= space.upper[i] - tol) continue;
    const auto entry = FirstProjectionEntry(
        e.sim.trajectory, e.positions, i, model.constrained()[static_cast<std::size_t>(i)], lo, hi);
    candidates.push_back(i);
    entries.push_back(entry.value_or(hit.t_enter));
  }
  if (candidates.empty()) return std::nullopt;
  double first = entries[0];
  for (double entry : entries) first = std::min(first, entry);
  std::vector<int> ties;
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    if (entries[c] <= first + 1e-9) ties.push_back(candidates[c]);
  }
  Candidate choice;
  choice.t_enter = hit.t_enter;
  choice.t_exit = hit.t_exit;
  choice.dim = ties.size() == 1 ? ties[0] : ties[context.rng().Below(ties.size())];
  const auto [lo, hi] = shape.Projection(choice.dim);
  std::ostringstream why;
  why << internal::ComponentName(choice.dim)
      << " entered the obstacle's projection first (t = " << Fmt(first) << " s"
      << (ties.size() > 1 ? ", drawn among " + std::to_string(ties.size()) + " tied components"
                          : std::string())
      << "); ";
  if (lo <= space.lower[choice.dim] + tol) {
    choice.side = Side::kLower;
    why << "the obstacle touches the lower face";
  } else if (hi >= space.upper[choice.dim] - tol) {
    choice.side = Side::kUpper;
    why << "the obstacle touches the upper face";
  } else {
    choice.side = context.rng().Coin() ? Side::kUpper : Side::kLower;
    why << "side drawn at random";
  }
  choice.why = why.str();
  return choice;
}

namespace {

/// The paper's rule with its restarts, each redrawing the random choices.
class PaperStrategy final : public SynthesisStrategy {
 public:
  RunResult Run(RunContext& context) override {
    PaperRule rule;
    return Iterate(context, rule, context.algorithm().restarts);
  }
};

}  // namespace

std::unique_ptr<SynthesisStrategy> MakePaperStrategy() { return std::make_unique<PaperStrategy>(); }

}  // namespace funnelras::internal
