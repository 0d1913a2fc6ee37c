#include "test_util.h"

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

}  // namespace funnelras::testing
