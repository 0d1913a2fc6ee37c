#pragma once
// The parameters whose valid range the arena sets: ρ∞ (the funnel must end inside the target,
// eqn:perform) and μ (the opened funnel must fit beside each obstacle, Erratum 3). Validation
// checks them; the server states them so the studio's sliders stop where validity ends.

#include <optional>
#include <string>
#include <vector>

#include "funnelras/scenario.h"

namespace funnelras {

/// One parameter's upper bound in this arena: a valid value lies strictly below `upper` (μ's
/// is 0, and no value fits, when an obstacle spans the state space).
struct ArenaBound {
  std::string pointer;  ///< the parameter, e.g. "/params/funnel/rho_inf"
  double upper = 0.0;
  std::string why;      ///< in plain words, naming the component or obstacle that sets it
  std::string see;      ///< where the rule is explained (a README section)
};

/// The upper end of eqn:perform's bound on ρ∞ for component i:
/// min(ρ0, |T_i − η_i| / max(c̲_i, c̄_i)).
double RhoInfBound(const Scenario& scenario, int i);

/// The widest gap between an obstacle and the state-space faces, over components and sides,
/// less the circumvent's margin: μ must stay below it (Erratum 3).
double RoomBeside(const Shape& shape, const Box& space, double margin_height);

/// The arena's bounds on ρ∞ and μ (the tightest component, the tightest obstacle), for a
/// scenario whose arena (state space, target, η, obstacles) is valid; μ's is left out without
/// obstacles.
std::vector<ArenaBound> ArenaBounds(const Scenario& scenario);

/// A round value below `upper` (two significant digits, rounded down, strictly below), the
/// quick fix a message offers: 0.0593 → 0.059, 3.25 → 3.2, 0.06 → 0.059. None for a bound
/// that is not positive and finite, or too small for one (a subnormal).
std::optional<double> RoundBelow(double upper);

}  // namespace funnelras
