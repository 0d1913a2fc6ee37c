#include "test_util.h"

#include <string>
#include <utility>

#include "funnelras/leg_scenario.h"
#include "funnelras/problem.h"
#include "funnelras/synthesize.h"
#include "funnelras/verify.h"

namespace funnelras::testing {

Vector Vec(std::initializer_list<double> values) {
  Vector v(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double value : values) v[i++] = value;
  return v;
}

Obstacle BoxObstacle(std::string id, Vector lower, Vector upper) {
  return {std::move(id), std::make_shared<BoxShape>(std::move(lower), std::move(upper))};
}

Obstacle BallObstacle(std::string id, Vector center, double radius) {
  return {std::move(id), std::make_shared<BallShape>(std::move(center), radius)};
}

Scenario EmptyArena(Vector target_lower, Vector target_upper, Vector start) {
  Scenario s;
  s.name = "empty";
  s.model.kind = "omnidirectional";
  s.state_space = {Vec({0, 0}), Vec({5, 5})};
  s.target.box = {std::move(target_lower), std::move(target_upper)};
  s.starts = {std::move(start)};
  // the paper's rule, as the examples that reproduce the paper name it (not the tool's default)
  s.params.algorithm.strategy = Strategy::kPaper;
  return s;
}

Scenario PaperFig() {
  Scenario s = EmptyArena(Vec({4.0, 0.5}), Vec({4.5, 1.0}), Vec({0.5, 0.5, 0.0}));
  s.name = "paper-fig";
  s.obstacles = {BoxObstacle("wall-1", Vec({1.5, 0.0}), Vec({1.75, 3.0})),
                 BoxObstacle("wall-2", Vec({3.0, 2.0}), Vec({3.25, 5.0})),
                 BallObstacle("disc", Vec({3.9, 3.6}), 0.35)};
  s.starts = {Vec({0.5, 0.5, 0.0}), Vec({0.5, 2.5, 0.0}), Vec({0.5, 4.5, 0.0})};
  return s;
}

Scenario Task1() {
  Scenario s = EmptyArena(Vec({4.0, 3.5}), Vec({4.5, 4.0}), Vec({1.0, 2.0, 0.0}));
  s.name = "task1";
  s.obstacles = {BoxObstacle("block", Vec({2.0, 2.5}), Vec({3.0, 3.5}))};
  return s;
}

Scenario Task1PaperMu() {
  Scenario s = Task1();
  s.name = "task1-paper-mu";
  s.params.adaptation.mu = 10.0;
  return s;
}

Scenario Task2() {
  Scenario s = EmptyArena(Vec({4.0, 3.75}), Vec({4.5, 4.25}), Vec({1.0, 4.0, 0.0}));
  s.name = "task2";
  s.obstacles = {BoxObstacle("wall", Vec({2.0, 3.0}), Vec({2.5, 5.0}))};
  return s;
}

Scenario Task3() {
  Scenario s = EmptyArena(Vec({4.0, 3.5}), Vec({4.5, 4.0}), Vec({1.0, 2.0, 0.0}));
  s.name = "task3";
  s.obstacles = {BoxObstacle("block-1", Vec({1.9, 2.35}), Vec({2.4, 2.85})),
                 BoxObstacle("block-2", Vec({2.85, 2.9}), Vec({3.35, 3.4}))};
  return s;
}

SynthesisResult HandChain(const Scenario& scenario, const std::vector<Box>& targets) {
  const Problem problem = Problem::Make(scenario);
  SynthesisResult result;
  RunResult run;
  run.start = scenario.starts.at(0);
  run.status = RunStatus::kSuccess;
  Vector x = run.start;
  double t0 = 0.0;
  for (std::size_t k = 0; k < targets.size(); ++k) {
    Scenario own = LegScenario(scenario, scenario.state_space, targets[k],
                               scenario.params.funnel.rho_inf, x);
    own.params.algorithm.strategy = Strategy::kSearch;
    const RunResult part = Synthesize(Problem::Make(std::move(own))).runs.at(0);
    Leg leg;
    leg.state_space = scenario.state_space;
    leg.target = targets[k];
    leg.rho_inf = scenario.params.funnel.rho_inf;
    leg.circumvents = part.circumvents;
    leg.t_begin = t0;
    leg.t_switch = t0 + part.trajectory.t_end();
    leg.first_sample = run.trajectory.size();
    const Trajectory& tr = part.trajectory;
    for (std::size_t s = 0; s < tr.size(); ++s) {
      run.trajectory.t.push_back(tr.t[s] + t0);
      run.trajectory.x.push_back(tr.x[s]);
      run.trajectory.xdot.push_back(tr.xdot[s]);
      run.trajectory.u.push_back(tr.u[s]);
      run.trajectory.alpha.push_back(tr.alpha[s]);
      run.trajectory.lower.push_back(tr.lower[s]);
      run.trajectory.upper.push_back(tr.upper[s]);
    }
    leg.last_sample = run.trajectory.size() - 1;
    run.legs.push_back(std::move(leg));
    run.iterations += part.iterations;
    run.end = part.end;
    if (part.status != RunStatus::kSuccess) {
      run.status = part.status;
      run.reason = "leg " + std::to_string(k) + ": " + part.reason;
      break;
    }
    x = tr.x.back();
    t0 = run.legs.back().t_switch;
  }
  const Verification v = Verify(problem, run);
  run.metrics = v.metrics;
  if (run.status == RunStatus::kSuccess && !v.ok()) {
    run.status = RunStatus::kFailed;
    run.reason = v.violations.empty() ? "not verified" : v.violations.front();
  }
  result.runs.push_back(std::move(run));
  return result;
}

Scenario Task1Chain(std::vector<Box>* targets) {
  Scenario s = Task1();
  s.name = "task1-chain";
  s.params.algorithm.strategy = Strategy::kGuided;
  s.params.circumvent.margin_height = 0.8;
  *targets = {Box{Vec({3.5, 3.0}), Vec({4.0, 3.5})}, Box{Vec({1.2, 3.0}), Vec({1.7, 3.5})},
              s.target.box};
  return s;
}

}  // namespace funnelras::testing
