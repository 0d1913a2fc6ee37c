#include "projection.h"

#include <algorithm>
#include <limits>
#include <sstream>
#include <string>

#include "paper.h"
#include "strategy.h"
#include "text.h"

namespace funnelras::internal {

std::vector<Candidate> ProjectionCandidates(const RunContext& context, const Hit& hit,
                                            const Evaluation& e,
                                            const std::vector<Circumvent>& existing,
                                            const Infeasible& infeasible) {
  const Trajectory& trajectory = e.sim.trajectory;
  const Eigen::MatrixXd& positions = e.positions;
  const auto& shape = *context.arena().obstacles[static_cast<std::size_t>(hit.obstacle)].shape;
  const int nc = context.model().constrained_size();
  const auto count = static_cast<std::size_t>(positions.cols());
  // Samples at which each component is inside the obstacle's projection.
  std::vector<std::vector<bool>> inside(static_cast<std::size_t>(nc));
  for (int i = 0; i < nc; ++i) {
    const auto [lo, hi] = shape.Projection(i);
    auto& row = inside[static_cast<std::size_t>(i)];
    row.resize(count);
    for (std::size_t k = 0; k < count; ++k) {
      const double v = positions(i, static_cast<Eigen::Index>(k));
      row[k] = v >= lo && v <= hi;
    }
  }
  // The sample nearest the hit's entry: the window grows from there.
  const auto entry = static_cast<std::size_t>(
      std::lower_bound(trajectory.t.begin(), trajectory.t.end(), hit.t_enter) -
      trajectory.t.begin());
  const std::size_t anchor = std::min(entry, count - 1);
  std::vector<Candidate> out;
  for (int i = 0; i < nc; ++i) {
    const auto others_inside = [&](std::size_t k) {
      for (int j = 0; j < nc; ++j) {
        if (j != i && !inside[static_cast<std::size_t>(j)][k]) return false;
      }
      return true;
    };
    // Grow [first, last] around the anchor while every other component stays inside.
    std::size_t first = anchor, last = anchor;
    while (first > 0 && others_inside(first - 1)) --first;
    while (last + 1 < count && others_inside(last + 1)) ++last;
    // A window that runs to the end would hold the funnel off the target for good.
    if (last + 1 >= count) continue;
    // Before component i itself reaches the obstacle's slab the trajectory is outside the
    // obstacle whatever the others do: the window need not open earlier.
    while (first < anchor && !inside[static_cast<std::size_t>(i)][first]) ++first;
    const double t_enter = std::min(trajectory.t[first == 0 ? 0 : first - 1], hit.t_enter);
    const double t_exit = std::max(trajectory.t[last + 1], hit.t_exit);
    // A window open at t = 0 would put the start outside the funnel.
    if (t_enter < context.circumvent().margin_time) continue;
    const auto [lo, hi] = shape.Projection(i);
    for (Side side : {Side::kLower, Side::kUpper}) {
      if (!context.SideFits(shape, i, side)) continue;
      if (infeasible.count({hit.obstacle, i, static_cast<int>(side)}) != 0) continue;
      Candidate c;
      c.dim = i;
      c.side = side;
      c.t_enter = t_enter;
      c.t_exit = t_exit;
      // How far into the forbidden slab the trajectory goes while the window is open.
      for (std::size_t k = first; k <= last; ++k) {
        const double v = positions(i, static_cast<Eigen::Index>(k));
        c.cost = std::max(c.cost, side == Side::kLower ? hi - v : v - lo);
      }
      std::ostringstream why;
      why << "while every other component is inside the obstacle's projection (t = " << Fmt(t_enter)
          << " to " << Fmt(t_exit) << " s), keep " << internal::ComponentName(i)
          << (side == Side::kLower ? " above " : " below ") << Fmt(side == Side::kLower ? hi : lo)
          << " (push " << Fmt(std::max(c.cost, 0.0)) << ")";
      for (const auto& prior : existing) {
        if (prior.obstacle == hit.obstacle && prior.dim == i && prior.side == side) {
          c.cost = -std::numeric_limits<double>::infinity();  // keep the side chosen first
          why << "; the side chosen before for this obstacle";
        }
      }
      c.why = why.str();
      out.push_back(std::move(c));
    }
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Candidate& a, const Candidate& b) { return a.cost < b.cost; });
  return out;
}

std::optional<Candidate> ProjectionRule::Choose(RunContext& context, const Evaluation& e,
                                                std::vector<Circumvent>* existing) {
  const Hit& hit = *e.hit;
  // The obstacle is entered while its own circumvent is active: that component and side
  // have been shown not to work; drop the circumvent and never choose them again for it.
  for (auto it = existing->begin(); it != existing->end(); ++it) {
    if (it->obstacle == hit.obstacle && hit.t_enter >= it->active_begin() &&
        hit.t_enter <= it->active_end()) {
      infeasible_.insert({it->obstacle, it->dim, static_cast<int>(it->side)});
      existing->erase(it);
      break;
    }
  }
  auto candidates = ProjectionCandidates(context, hit, e, *existing, infeasible_);
  if (!candidates.empty()) return candidates.front();
  // No window that ends: fall back to the time inside the obstacle, on the first component
  // and side that fit, keeping a side chosen before.
  const auto& shape = *context.arena().obstacles[static_cast<std::size_t>(hit.obstacle)].shape;
  for (const auto& prior : *existing) {
    if (prior.obstacle == hit.obstacle && context.SideFits(shape, prior.dim, prior.side)) {
      return Candidate{prior.dim,
                       prior.side,
                       hit.t_enter,
                       hit.t_exit,
                       0.0,
                       "no projection window ends before the target; the side chosen before "
                       "for this obstacle, over the time inside it"};
    }
  }
  for (int i = 0; i < context.model().constrained_size(); ++i) {
    for (Side side : {Side::kLower, Side::kUpper}) {
      if (context.SideFits(shape, i, side) &&
          infeasible_.count({hit.obstacle, i, static_cast<int>(side)}) == 0) {
        return Candidate{i,
                         side,
                         hit.t_enter,
                         hit.t_exit,
                         0.0,
                         "no projection window ends before the target; the first component and "
                         "side with room, over the time inside the obstacle"};
      }
    }
  }
  return std::nullopt;
}

namespace {

/// Deterministic: a restart would repeat the same choices. Where the projection windows trap
/// the trajectory (two obstacles' circumvents can hold it in a corner between them), the
/// paper's rule with its restarts takes over, so the strategy never does worse than the
/// paper's.
class ProjectionStrategy final : public SynthesisStrategy {
 public:
  RunResult Run(RunContext& context) override {
    ProjectionRule projection_rule;
    RunResult projection = Iterate(context, projection_rule, 0);
    if (projection.status == RunStatus::kSuccess || projection.status == RunStatus::kStopped) {
      return projection;
    }
    PaperRule paper_rule;
    RunResult paper = Iterate(context, paper_rule, context.algorithm().restarts);
    const int offset = projection.attempts;
    for (auto& record : paper.log) record.attempt += offset;
    paper.log.insert(paper.log.begin(), std::make_move_iterator(projection.log.begin()),
                     std::make_move_iterator(projection.log.end()));
    paper.attempts += offset;
    if (paper.status != RunStatus::kSuccess) {
      paper.reason = "the projection windows failed (" + projection.reason +
                     "), and so did the paper's rule: " + paper.reason;
    }
    return paper;
  }
};

}  // namespace

std::unique_ptr<SynthesisStrategy> MakeProjectionStrategy() {
  return std::make_unique<ProjectionStrategy>();
}

}  // namespace funnelras::internal
