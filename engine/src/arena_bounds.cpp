#include "funnelras/arena_bounds.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

#include "text.h"

namespace funnelras {

using internal::Short;

double RhoInfBound(const Scenario& scenario, int i) {
  const Vector eta = scenario.eta();
  const Box& x = scenario.state_space;
  const Box& t = scenario.target.box;
  const double to_face = std::min(eta[i] - t.lower[i], t.upper[i] - eta[i]);
  const double c = std::max(eta[i] - x.lower[i], x.upper[i] - eta[i]);
  return std::min(scenario.params.funnel.rho0, to_face / c);
}

double RoomBeside(const Shape& shape, const Box& space, double margin_height) {
  double room = 0.0;
  for (int i = 0; i < space.dimension(); ++i) {
    const auto [lo, hi] = shape.Projection(i);
    room = std::max({room, space.upper[i] - hi - margin_height, lo - space.lower[i] - margin_height});
  }
  return room;
}

std::vector<ArenaBound> ArenaBounds(const Scenario& scenario) {
  std::vector<ArenaBound> bounds;
  const int n = scenario.state_space.dimension();
  int tightest = 0;
  for (int i = 1; i < n; ++i) {
    if (RhoInfBound(scenario, i) < RhoInfBound(scenario, tightest)) tightest = i;
  }
  if (n > 0) {
    const int i = tightest;
    const Vector eta = scenario.eta();
    const Box& x = scenario.state_space;
    const Box& t = scenario.target.box;
    const double to_face = std::min(eta[i] - t.lower[i], t.upper[i] - eta[i]);
    const double widest = std::max(eta[i] - x.lower[i], x.upper[i] - eta[i]);
    const double bound = RhoInfBound(scenario, i);
    std::ostringstream why;
    if (bound < to_face / widest) {
      why << "ρ∞ must stay below ρ0 = " << Short(bound);
    } else {
      why << "the funnel must end inside the target: on x" << i + 1 << " its final half-width, "
          << "ρ∞ times " << Short(widest) << " (η's widest distance to the state space's faces), "
          << "must stay below " << Short(to_face) << " (η's distance to the target's nearest face)";
    }
    bounds.push_back({"/params/funnel/rho_inf", bound, why.str(),
                      "docs/MATH.md, \"Reach funnel\""});
  }
  const Obstacle* narrowest = nullptr;
  double room = 0.0;
  for (const auto& obstacle : scenario.obstacles) {
    const double beside = RoomBeside(*obstacle.shape, scenario.state_space,
                                     scenario.params.circumvent.margin_height);
    if (narrowest == nullptr || beside < room) {
      narrowest = &obstacle;
      room = beside;
    }
  }
  if (narrowest != nullptr) {
    bounds.push_back({"/params/adaptation/mu", room,
                      "the adaptive funnel opens by μ beyond an obstacle and must stay inside the "
                      "state space: the widest gap beside obstacle \"" + narrowest->id + "\" is " +
                      Short(room),
                      "README, \"The paper's errata\", Erratum 3"});
  }
  return bounds;
}

std::optional<double> RoundBelow(double upper) {
  if (!(upper > 0.0) || !std::isfinite(upper)) return std::nullopt;
  // Two digits d times 10^e, made by one correctly rounded operation so that 0.059 is the
  // double the literal 0.059 is (59 / 1000, not 59 × 0.001).
  const double e = std::floor(std::log10(upper)) - 1.0;
  const auto scaled = [e](double d) { return e < 0.0 ? d / std::pow(10.0, -e) : d * std::pow(10.0, e); };
  double digits = std::floor(upper / std::pow(10.0, e));
  double value = scaled(digits);
  if (!(value < upper)) value = scaled(--digits);
  // A subnormal bound: 10^-e overflows, and no such value is worth offering.
  if (!(value > 0.0) || !std::isfinite(value) || !(value < upper)) return std::nullopt;
  return value;
}

}  // namespace funnelras
