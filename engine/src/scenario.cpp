#include "funnelras/scenario.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

#include "funnelras/arena_bounds.h"
#include "funnelras/param_table.h"
#include "text.h"

namespace funnelras {

using internal::Short;

namespace {

bool CheckFinite(FieldErrors& check, const std::string& pointer, const Vector& v) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      check.Add(JsonPointerAppend(pointer, static_cast<std::size_t>(i)), "must be a finite number");
      return false;
    }
  }
  return true;
}

bool CheckSize(FieldErrors& check, const std::string& pointer, const Vector& v, int expected,
               const std::string& what) {
  if (v.size() == expected) return true;
  check.Add(pointer, "expected " + std::to_string(expected) + " numbers (" + what + "), got " +
                         std::to_string(v.size()));
  return false;
}

bool CheckBox(FieldErrors& check, const std::string& pointer, const Box& box, int n,
              const std::string& what) {
  // Both sizes are checked, so both errors are reported.
  const bool lower_sized = CheckSize(check, pointer + "/lower", box.lower, n, what);
  const bool upper_sized = CheckSize(check, pointer + "/upper", box.upper, n, what);
  if (!lower_sized || !upper_sized) return false;
  if (!CheckFinite(check, pointer + "/lower", box.lower) ||
      !CheckFinite(check, pointer + "/upper", box.upper)) {
    return false;
  }
  for (int i = 0; i < n; ++i) {
    if (!(box.lower[i] < box.upper[i])) {
      check.Add(JsonPointerAppend(pointer + "/upper", static_cast<std::size_t>(i)),
                "must be above lower (" + Short(box.lower[i]) + "): the box has no interior");
      return false;
    }
  }
  return true;
}

}  // namespace

Vector Scenario::eta() const { return target.eta ? *target.eta : target.box.center(); }

const char* ToString(Strategy strategy) {
  switch (strategy) {
    case Strategy::kPaper:
      return "paper";
    case Strategy::kProjection:
      return "projection";
    case Strategy::kSearch:
      return "search";
    case Strategy::kGuided:
      return "guided";
  }
  return "unknown";
}

std::vector<CircumventTuning> InputTuningGrid(const CircumventParams& circumvent) {
  constexpr double kLargestSmoothness = 1.0;
  constexpr int kMarginDoublings = 3;
  std::vector<CircumventTuning> grid;
  for (double k = circumvent.smoothness;; k *= 4.0) {
    for (int j = 0; j <= kMarginDoublings; ++j) {
      grid.push_back({k, circumvent.margin_time * std::ldexp(1.0, j)});
    }
    if (!(k * 4.0 <= kLargestSmoothness)) break;
  }
  return grid;
}

std::optional<Strategy> StrategyFromString(const std::string& name) {
  for (Strategy s : kStrategies) {
    if (name == ToString(s)) return s;
  }
  return std::nullopt;
}

const char* ToString(EarlyWindow early_window) {
  return early_window == EarlyWindow::kClip ? "clip" : "paper";
}

std::optional<EarlyWindow> EarlyWindowFromString(const std::string& name) {
  for (EarlyWindow w : kEarlyWindows) {
    if (name == ToString(w)) return w;
  }
  return std::nullopt;
}

namespace {

std::shared_ptr<const Shape> Grown(const Shape& shape, double r) {
  switch (shape.kind()) {
    case ShapeKind::kBox: {
      const Box& b = static_cast<const BoxShape&>(shape).box();
      return std::make_shared<BoxShape>(b.lower.array() - r, b.upper.array() + r);
    }
    case ShapeKind::kBall: {
      const auto& ball = static_cast<const BallShape&>(shape);
      return std::make_shared<BallShape>(ball.center(), ball.radius() + r);
    }
    case ShapeKind::kPolygon: {
      // Move every edge out by r and intersect neighbouring edges' lines.
      const auto& v = static_cast<const PolygonShape&>(shape).vertices();
      const std::size_t n = v.size();
      std::vector<Eigen::Vector2d> normals(n);
      for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector2d e = v[(i + 1) % n] - v[i];
        normals[i] = Eigen::Vector2d(e.y(), -e.x()).normalized();
      }
      std::vector<Eigen::Vector2d> grown(n);
      for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector2d& a = normals[(i + n - 1) % n];
        const Eigen::Vector2d& b = normals[i];
        // Solve a·p = a·v_i + r and b·p = b·v_i + r.
        Eigen::Matrix2d m;
        m << a.x(), a.y(), b.x(), b.y();
        const Eigen::Vector2d rhs(a.dot(v[i]) + r, b.dot(v[i]) + r);
        grown[i] = m.inverse() * rhs;
      }
      return std::make_shared<PolygonShape>(std::move(grown));
    }
  }
  return nullptr;
}

}  // namespace

double Clearance(const Scenario& scenario) {
  if (scenario.params.verify.clearance) return *scenario.params.verify.clearance;
  const Box& x = scenario.state_space;
  if (x.lower.size() == 0 || x.lower.size() != x.upper.size()) return 0.0;
  return kDefaultClearanceFraction * (x.upper - x.lower).maxCoeff();
}

double ClearanceTolerance(const Scenario& scenario) {
  const Box& x = scenario.state_space;
  if (x.lower.size() == 0 || x.lower.size() != x.upper.size()) return 0.0;
  return 1e-4 * (x.upper - x.lower).maxCoeff();
}

Scenario Inflated(const Scenario& scenario) {
  const double r = scenario.params.robot.radius;
  const double grow = r + Clearance(scenario);
  Scenario work = scenario;
  work.params.robot.radius = 0.0;
  work.params.verify.clearance = 0.0;
  if (!(grow > 0.0)) return work;
  if (r > 0.0) {
    work.state_space.lower.array() += r;
    work.state_space.upper.array() -= r;
  }
  for (auto& obstacle : work.obstacles) {
    if (obstacle.shape) obstacle.shape = Grown(*obstacle.shape, grow);
  }
  return work;
}

namespace {
std::vector<FieldError> ValidateArena(const Scenario& scenario);
}  // namespace

std::vector<FieldError> Validate(const Scenario& scenario) {
  // The radius and the clearance grow the arena: out of range, nothing else can be checked.
  FieldErrors growth;
  for (const char* pointer : {"/params/robot/radius", "/params/verify/clearance"}) {
    if (auto problem = RangeProblem(scenario.params, pointer)) growth.Add(pointer, *problem);
  }
  if (!growth.empty()) return growth.Take();
  const double radius = scenario.params.robot.radius;
  const std::optional<double> clearance = scenario.params.verify.clearance;
  if (radius > 0.0) {
    const Box& x = scenario.state_space;
    if (x.lower.size() == x.upper.size() && x.lower.size() > 0 &&
        !((x.upper - x.lower).array() > 2.0 * radius).all()) {
      return {{"/params/robot/radius", "a robot of radius " + Short(radius) +
                                           " does not fit in the state space"}};
    }
  }
  Scenario point = scenario;
  point.params.robot.radius = 0.0;
  point.params.verify.clearance = 0.0;
  if (radius == 0.0 && clearance && *clearance == 0.0) return ValidateArena(point);
  auto errors = ValidateArena(point);
  if (!errors.empty()) return errors;
  // The synthesizer sees every obstacle grown by the radius and the clearance.
  const double grow = radius + Clearance(scenario);
  const std::string grown = radius > 0.0 ? "the robot's radius and the clearance" : "the clearance";
  // A polygon grown can stop being strictly convex in floating point (a sliver whose edge
  // normals are nearly parallel): an error of that obstacle, not an exception.
  for (std::size_t j = 0; j < scenario.obstacles.size(); ++j) {
    if (!scenario.obstacles[j].shape) continue;
    try {
      (void)Grown(*scenario.obstacles[j].shape, grow);
    } catch (const std::invalid_argument& e) {
      return {{JsonPointerAppend("/obstacles", j),
               "grown by " + grown + " (" + Short(grow) + ") it is no longer a valid shape (" +
                   e.what() + ")"}};
    }
  }
  // The same checks in the arena the robot's centre sees.
  errors = ValidateArena(Inflated(scenario));
  for (auto& e : errors) e.message += " (with the obstacles grown by " + grown + ")";
  if (!errors.empty() && clearance && *clearance > 0.0) {
    // The user's own clearance made the arena unusable: say so where it was set, too.
    errors.push_back({"/params/verify/clearance",
                      "a clearance of " + Short(*clearance) +
                          " grows the obstacles until the arena no longer works: " +
                          errors.front().pointer + " " + errors.front().message});
  }
  return errors;
}

namespace {

/// Validate for a point robot with no clearance: the arena as given.
std::vector<FieldError> ValidateArena(const Scenario& scenario) {
  FieldErrors check;
  int n = 0;
  try {
    n = MakeModel(scenario.model)->constrained_size();
  } catch (const std::invalid_argument& e) {
    check.Add(scenario.model.kind == "single_integrator" ? "/model/dimension" : "/model/kind",
              e.what());
    return check.Take();
  }

  const bool space_ok = CheckBox(check, "/state_space", scenario.state_space, n,
                                 "one per constrained component");
  const bool target_ok =
      CheckBox(check, "/target", scenario.target.box, n, "one per constrained component");
  if (space_ok && target_ok && !scenario.state_space.ContainsBox(scenario.target.box)) {
    check.Add("/target", "the target must lie inside the state space");
  }

  std::set<std::string> ids;
  bool obstacles_ok = true;
  for (std::size_t j = 0; j < scenario.obstacles.size(); ++j) {
    const Obstacle& obstacle = scenario.obstacles[j];
    const std::string pointer = JsonPointerAppend("/obstacles", j);
    if (!obstacle.shape || obstacle.shape->dimension() != n) {
      check.Add(pointer, "the obstacle must have " + std::to_string(n) +
                             " dimensions, one per constrained component");
      obstacles_ok = false;
      continue;
    }
    if (!ids.insert(obstacle.id).second) {
      check.Add(pointer + "/id", "duplicate obstacle id \"" + obstacle.id + "\"");
    }
  }

  if (space_ok && target_ok && obstacles_ok) {
    const Vector eta = scenario.eta();
    const std::string where = scenario.target.eta ? "/target/eta" : "/target";
    if (scenario.target.eta && !CheckSize(check, where, eta, n, "one per constrained component")) {
      // reported
    } else if (CheckFinite(check, where, eta)) {
      if (!scenario.target.box.ContainsStrictly(eta)) {
        check.Add(where, "η must lie in the interior of the target");
      }
      for (const auto& obstacle : scenario.obstacles) {
        if (obstacle.shape->Contains(eta)) {
          check.Add(where, std::string(scenario.target.eta ? "η" : "the target's centre (the "
                                                                   "default η)") +
                               " lies in obstacle \"" + obstacle.id +
                               "\": η must lie inside the target and outside every "
                               "obstacle; move the obstacle or give target.eta");
        }
      }
    }
  }

  const Params& p = scenario.params;
  const bool arena_clean = check.empty();
  CheckRanges(p, check);
  // The bounds the arena sets on ρ∞ (from ρ0 too) and μ (with the margin): each only with the
  // arena and the fields it depends on sound.
  const auto sound = [&p](std::initializer_list<const char*> pointers) {
    return std::none_of(pointers.begin(), pointers.end(),
                        [&p](const char* pointer) { return RangeProblem(p, pointer).has_value(); });
  };
  if (space_ok && target_ok && arena_clean) {
    for (const ArenaBound& bound : ArenaBounds(scenario)) {
      const bool rho = bound.pointer == "/params/funnel/rho_inf";
      if (rho ? !sound({"/params/funnel/rho0", "/params/funnel/rho_inf"})
              : !sound({"/params/adaptation/mu", "/params/circumvent/margin_height"})) {
        continue;
      }
      const double value = rho ? p.funnel.rho_inf : p.adaptation.mu;
      if (value < bound.upper) continue;
      const std::string symbol = rho ? "ρ∞" : "μ";
      const std::string head = symbol + " = " + Short(value) + " cannot work here: ";
      if (!(bound.upper > 0.0)) {  // an obstacle as wide as the state space: no value fits
        check.Add(bound.pointer, head + "no value can, because " + bound.why +
                                     ": move or shrink the obstacle (see " + bound.see + ")");
        continue;
      }
      const std::optional<double> fix = RoundBelow(bound.upper);
      check.Add(bound.pointer,
                head + "it must be below " + Short(bound.upper, 4) + ", because " + bound.why +
                    (fix ? ". Set " + symbol + " = " + Short(*fix) : std::string()) + " (see " +
                    bound.see + ")",
                fix);
    }
  }
  return check.Take();
}

}  // namespace

}  // namespace funnelras
