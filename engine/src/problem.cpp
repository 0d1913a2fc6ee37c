#include "funnelras/problem.h"

#include <cmath>
#include <string>
#include <utility>

#include "text.h"

namespace funnelras {
namespace {

/// StartProblem, with the arena (Inflated) and the model already built.
std::optional<FieldError> StartVerdict(const Scenario& original, const Scenario& scenario,
                                       const ControlAffineModel& model, double clearance,
                                       std::size_t index) {
  const double radius = original.params.robot.radius;
  const std::string pointer = JsonPointerAppend("/starts", index);
  const Vector& start = scenario.starts.at(index);
  if (start.size() != model.state_size()) {
    return FieldError{pointer, "expected " + std::to_string(model.state_size()) +
                                   " numbers (the model's full state), got " +
                                   std::to_string(start.size())};
  }
  for (Eigen::Index i = 0; i < start.size(); ++i) {
    if (!std::isfinite(start[i])) {
      return FieldError{JsonPointerAppend(pointer, static_cast<std::size_t>(i)),
                        "must be a finite number"};
    }
  }
  Vector position(model.constrained_size());
  for (int k = 0; k < model.constrained_size(); ++k) {
    position[k] = start[model.constrained()[static_cast<std::size_t>(k)]];
  }
  if (!scenario.state_space.ContainsStrictly(position)) {
    return FieldError{pointer,
                      "the start must lie in the interior of the state space" +
                          std::string(radius > 0.0 ? ", a robot's radius from its faces" : "")};
  }
  if (!scenario.state_space.ContainsStrictly(position, clearance)) {
    return FieldError{pointer, "the start lies closer than the clearance " +
                                   internal::Short(clearance) +
                                   " (/params/verify/clearance) to a face of the state space" +
                                   (radius > 0.0 ? " (a robot's radius in from the faces)" : "")};
  }
  for (std::size_t j = 0; j < scenario.obstacles.size(); ++j) {
    const Obstacle& grown = scenario.obstacles[j];
    if (!grown.shape->Contains(position)) continue;
    const Obstacle& obstacle = original.obstacles[j];
    if (obstacle.shape->SignedDistance(position) <= radius) {
      return FieldError{pointer, "the start lies inside obstacle \"" + obstacle.id + "\"" +
                                     (radius > 0.0 ? " (grown by the robot's radius)" : "")};
    }
    return FieldError{pointer, "the start lies inside obstacle \"" + obstacle.id +
                                   "\" grown by the clearance " + internal::Short(clearance) +
                                   " (/params/verify/clearance)" +
                                   (radius > 0.0 ? " and the robot's radius" : "")};
  }
  return std::nullopt;
}

}  // namespace

Problem Problem::Make(Scenario scenario) {
  if (auto errors = Validate(scenario); !errors.empty()) throw ScenarioError(std::move(errors));
  Problem problem;
  problem.model_ = MakeModel(scenario.model);
  problem.arena_ = Inflated(scenario);
  problem.clearance_ = Clearance(scenario);
  for (std::size_t s = 0; s < scenario.starts.size(); ++s) {
    problem.start_problems_.push_back(
        StartVerdict(scenario, problem.arena_, *problem.model_, problem.clearance_, s));
  }
  problem.scenario_ = std::move(scenario);
  return problem;
}

std::optional<FieldError> StartProblem(const Scenario& scenario, std::size_t index) {
  return StartVerdict(scenario, Inflated(scenario), *MakeModel(scenario.model), Clearance(scenario),
                      index);
}

AdaptiveFunnel BuildFunnel(const Problem& problem, std::vector<Circumvent> circumvents) {
  const Scenario& arena = problem.arena();
  return AdaptiveFunnel(ReachFunnel(arena.state_space, arena.eta(), arena.params.funnel),
                        std::move(circumvents), arena.params.adaptation, arena.params.smooth_max);
}

}  // namespace funnelras
