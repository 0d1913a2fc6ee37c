#pragma once
// A scenario checked and built once: the model, the arena the robot's centre sees and each
// start's verdict. Synthesis, the verifier, the metrics and the renderer take a const Problem&
// and never check or rebuild the scenario again (Pinocchio's immutable Model).

#include <cstddef>
#include <memory>
#include <optional>
#include <vector>

#include "funnelras/error.h"
#include "funnelras/funnel.h"
#include "funnelras/model.h"
#include "funnelras/scenario.h"

namespace funnelras {

class Problem {
 public:
  /// Checks `scenario` (Validate) and builds the model, the arena and the start verdicts.
  /// @throws ScenarioError with every error Validate finds, each naming its JSON pointer.
  static Problem Make(Scenario scenario);

  /// The scenario as the user gave it; the metrics and the verifier measure against it.
  const Scenario& scenario() const { return scenario_; }
  /// MakeModel(scenario().model), built once.
  const ControlAffineModel& model() const { return *model_; }
  /// Inflated(scenario()): obstacles grown by the robot's radius plus the clearance, the state
  /// space shrunk by the radius; its own radius and clearance are 0. Algorithm 1 works here.
  const Scenario& arena() const { return arena_; }
  /// Clearance(scenario()), the gap a success keeps.
  double clearance() const { return clearance_; }

  /// Why start `index` cannot be used (StartProblem: its pointer is "/starts/index"), or
  /// nothing when it is accepted. @pre index < scenario().starts.size().
  const std::optional<FieldError>& start_problem(std::size_t index) const {
    return start_problems_.at(index);
  }
  bool accepted(std::size_t index) const { return !start_problem(index).has_value(); }

 private:
  Problem() = default;

  Scenario scenario_;
  std::unique_ptr<const ControlAffineModel> model_;
  Scenario arena_;
  double clearance_ = 0.0;
  std::vector<std::optional<FieldError>> start_problems_;
};

/// The adaptive funnel a run's circumvents define (what the synthesizer's simulations and the
/// verifier share): the reach funnel on the arena's state space (shrunk by the robot's radius).
AdaptiveFunnel BuildFunnel(const Problem& problem, std::vector<Circumvent> circumvents);

}  // namespace funnelras
