#include <algorithm>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "guide.h"
#include "leg.h"
#include "strategy.h"
#include "text.h"

namespace funnelras::internal {
namespace {

// A junction's target is the junction shrunk by this fraction of a cell on every side (at
// least twice the clearance), so the next leg starts well inside its own X.
constexpr double kTargetMargin = 0.1;

/// The strategy of issue 19: the guide's free boxes as legs, each solved by the search strategy
/// on its own reach-and-stay problem (LegScenario), chained at the switching times.
class GuidedStrategy final : public SynthesisStrategy {
 public:
  RunResult Run(RunContext& context) override;
};

Box Grow(const Box& b, double r) { return Box{b.lower.array() - r, b.upper.array() + r}; }

Box Hull(const Box& a, const Box& b) {
  return Box{a.lower.cwiseMin(b.lower), a.upper.cwiseMax(b.upper)};
}

Box Meet(const Box& a, const Box& b) {
  return Box{a.lower.cwiseMax(b.lower), a.upper.cwiseMin(b.upper)};
}

/// Appends `part` to `whole`, its times shifted by `t0`.
void Append(const Trajectory& part, double t0, Trajectory* whole) {
  for (std::size_t s = 0; s < part.size(); ++s) {
    whole->t.push_back(part.t[s] + t0);
    whole->x.push_back(part.x[s]);
    whole->xdot.push_back(part.xdot[s]);
    whole->u.push_back(part.u[s]);
    whole->alpha.push_back(part.alpha[s]);
    whole->lower.push_back(part.lower[s]);
    whole->upper.push_back(part.upper[s]);
  }
}

RunResult GuidedStrategy::Run(RunContext& context) {
  const Problem& problem = context.problem();
  const Scenario& user = problem.scenario();
  const Scenario& arena = problem.arena();
  const double radius = user.params.robot.radius;
  const double clearance = problem.clearance();
  const auto& constrained = context.model().constrained();
  // The constrained components of a state.
  const auto at = [&](const Vector& state) {
    Vector p(static_cast<Eigen::Index>(constrained.size()));
    for (std::size_t k = 0; k < constrained.size(); ++k) {
      p[static_cast<Eigen::Index>(k)] = state[constrained[k]];
    }
    return p;
  };
  const Vector position = at(context.start());
  std::vector<const Shape*> shapes;
  for (const auto& obstacle : arena.obstacles) shapes.push_back(obstacle.shape.get());

  const auto margin = [clearance](const Vector& cell) {
    return std::max(kTargetMargin * cell.maxCoeff(), 2.0 * clearance);
  };
  GuideOptions options;
  // A cell must hold a junction's target with its margin on both sides.
  const double longest = (arena.state_space.upper - arena.state_space.lower).maxCoeff();
  options.finest_divisions = std::clamp(static_cast<int>(longest / (8.0 * clearance)),
                                        options.coarsest_divisions, options.finest_divisions);

  RunResult run = context.NewRun();
  run.attempts = 1;
  const auto guide = FindGuide(arena.state_space, shapes, position, arena.target.box, options);
  if (!guide) {
    run.status = RunStatus::kNoPath;
    run.reason = "no path in the free space: the guide's grid (cells of " +
                 Fmt(FinestCell(arena.state_space, options).maxCoeff()) +
                 ") connects no free cell around the start to one inside the target, with the "
                 "obstacles grown by the robot's radius and the clearance";
    return run;
  }

  const auto search = MakeSearchStrategy();
  Vector x = context.start();
  double t0 = 0.0;
  const double rho_inf = user.params.funnel.rho_inf;
  const double q = margin(guide->cell);
  // What ended the run early (its status and reason), if anything did.
  std::optional<std::pair<RunStatus, std::string>> trouble;
  // One leg in the scenario's coordinates, solved and appended to the run; false (and
  // `trouble` set) when it was not solved.
  const auto run_leg = [&](const Box& space, const Box& target, double leg_rho) {
    const std::string name = "leg " + std::to_string(run.legs.size() + 1) + ": ";
    std::optional<Problem> leg;
    try {
      leg.emplace(Problem::Make(LegScenario(user, space, target, leg_rho, x)));
    } catch (const ScenarioError& e) {
      trouble = {RunStatus::kFailed, name + "its problem is not valid: " + e.what()};
      return false;
    }
    if (const auto& rejected = leg->start_problem(0)) {
      trouble = {RunStatus::kFailed, name + "its start: " + rejected->message};
      return false;
    }
    RunContext own(*leg, context.circumvent(), context.options(), context.stop(), 0);
    RunResult part = search->Run(own);
    Leg record;
    record.state_space = space;
    record.target = target;
    record.rho_inf = leg_rho;
    record.circumvents = part.circumvents;
    record.t_begin = t0;
    record.t_switch = t0 + part.trajectory.t_end();
    record.first_sample = run.trajectory.size();
    Append(part.trajectory, t0, &run.trajectory);
    record.last_sample = run.trajectory.empty() ? 0 : run.trajectory.size() - 1;
    for (IterationRecord& entry : part.log) {
      entry.outcome = name + entry.outcome;
      run.log.push_back(std::move(entry));
    }
    run.iterations += part.iterations;
    run.end = part.end;
    run.legs.push_back(std::move(record));
    if (part.status != RunStatus::kSuccess) {
      trouble = {part.status, name + part.reason};
      return false;
    }
    x = part.trajectory.x.back();
    t0 += part.trajectory.t_end();
    return true;
  };
  // From x to `target` inside the free box `free` (centre coordinates): the leg's X is the
  // part of `free` around x and the target. Where eqn:perform would ask for a far smaller ρ∞
  // (a long way to a small target: a stiff loop), an intermediate target halfway splits it.
  const std::function<bool(const Box&, const Box&, int)> reach = [&](const Box& free,
                                                                     const Box& target,
                                                                     int depth) {
    const Vector p = at(x);
    const Box around = Meet(Grow(Hull(Box{p, p}, target), q), free);
    const Box space = Meet(Grow(around, radius), user.state_space);
    const double needed = LegRhoInf(user, space, target);
    constexpr int kMaxDepth = 8;
    if (needed >= rho_inf || depth >= kMaxDepth) return run_leg(space, target, needed);
    const Vector eta = target.center();
    const Vector mid = 0.5 * (p + eta);
    const Vector half = (0.25 * (eta - p).cwiseAbs()).cwiseMax(0.5 * guide->cell);
    const Box inner = Grow(free, -q);
    const Box step = Meet(Box{mid - half, mid + half}, inner);
    if (!((step.upper - step.lower).array() > 0.0).all()) return run_leg(space, target, needed);
    return reach(free, step, depth + 1) && reach(free, target, depth + 1);
  };

  const std::size_t count = guide->boxes.size();
  for (std::size_t k = 0; k < count && !trouble; ++k) {
    Box box = guide->boxes[k];
    if (k == 0) {  // room around the start, which may lie near a face of its cell
      const Box around = Meet(Grow(Box{position, position}, 3.0 * clearance), arena.state_space);
      if (BoxFree(around, shapes)) box = Hull(box, around);
    }
    if (k + 1 < count) {
      reach(box, Grow(guide->junctions[k], -q), 0);
      continue;
    }
    // The scenario's own target, in a free box around it when there is one; else the part of
    // it in the last box (which holds a whole free cell of it): to reach and stay in a part of
    // T is to reach and stay in T.
    const Box free = Meet(Hull(box, arena.target.box), arena.state_space);
    if (BoxFree(free, shapes)) {
      reach(free, user.target.box, 0);
    } else {
      reach(box, Meet(user.target.box, box), 0);
    }
  }
  if (trouble) {
    run.status = trouble->first;
    run.reason = trouble->second;
  } else {
    run.status = RunStatus::kSuccess;
  }
  return context.Finish(std::move(run));
}

}  // namespace

std::unique_ptr<SynthesisStrategy> MakeGuidedStrategy() {
  return std::make_unique<GuidedStrategy>();
}

}  // namespace funnelras::internal
