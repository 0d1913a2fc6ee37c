#include "oracle.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <functional>
#include <sstream>
#include <stdexcept>

#include "funnelras/model.h"

// What had to be looked up beyond MATH.md and the headers (engine/src/funnel.cpp):
//  - ψ takes the hard max of the lower-side β values (min of the upper-side ones), not the
//    smooth one; funnel.h says "max β_lower" without saying which;
//  - a component without circumvents on a side has γ = ρ exactly (no log-sum-exp of one
//    term); the oracle's log-sum-exp of a single value gives the same number anyway.
// And from engine/src/model.cpp the model equations only (the current's parameter names; their
// defaults are read from the public ModelCatalog, the kind's documented definition).
//
// Tolerance (measured by OracleTest.DISABLED_MeasureTolerance: paper-fig's three starts and
// Tasks 1-3 with their synthesized circumvents, each replayed at abs = rel = 1e-10 … 1e-14 and
// compared with 1e-14 at every engine sample):
//   - 1e-12 agrees with 1e-14 to 8e-9 in the state (1.6e-9 of the arena; Task 1, on a steep
//     edge, where x moves at ~1,000 units/s and 1e-11 s of timing is 1e-8: 1e-13 is no closer,
//     so this is the floor the time grid's round-off sets), and to 2e-11 in the minimum
//     clearance;
//   - 1e-10 agrees to 2.4e-8 and 1.2e-10;
//   - 1e-12 takes 1.4 to 1.8 times the steps of 1e-10 (Task 1: 3,038 against 1,722, 26 ms),
//     1e-14 another 1.3 to 1.7 times.
// So 1e-12: at the floor, and affordable.

namespace funnelras::oracle {
namespace {

namespace odeint = boost::numeric::odeint;
using State = std::vector<double>;

// --- Forward-mode dual numbers: value and time derivative -----------------------------------

/// a + ȧ ε with ε² = 0: every operation carries d/dt along, so γ̇ is exact by construction.
struct Dual {
  double v = 0.0;  // value
  double d = 0.0;  // derivative with respect to t
};
Dual operator+(Dual a, Dual b) { return {a.v + b.v, a.d + b.d}; }
Dual operator-(Dual a, Dual b) { return {a.v - b.v, a.d - b.d}; }
Dual operator-(Dual a) { return {-a.v, -a.d}; }
Dual operator*(Dual a, Dual b) { return {a.v * b.v, a.d * b.v + a.v * b.d}; }
Dual operator/(Dual a, Dual b) { return {a.v / b.v, (a.d * b.v - a.v * b.d) / (b.v * b.v)}; }
Dual operator+(Dual a, double b) { return {a.v + b, a.d}; }
Dual operator-(double a, Dual b) { return {a - b.v, -b.d}; }
Dual operator*(double a, Dual b) { return {a * b.v, a * b.d}; }
Dual Exp(Dual a) {
  const double e = std::exp(a.v);
  return {e, e * a.d};
}
Dual Log(Dual a) { return {std::log(a.v), a.d / a.v}; }

// --- The funnel of MATH.md, in its own code -------------------------------------------------

/// ρ(t) = (ρ0 − ρ∞) e^{−l t} + ρ∞ (eqn:perform), with t a dual number (t, 1).
Dual Rho(const FunnelParams& p, Dual t) {
  return (p.rho0 - p.rho_inf) * Exp(-p.decay * t) + p.rho_inf;
}

/// β(t) = base ± B exp(−k (t − m)² / (r² − (t − m)²)) on |t − m| < r, base elsewhere
/// (eqn:bump1, eqn:bump2; r = (t̄ − t̲)/2 + δt by Erratum 2 is already in the circumvent).
Dual Beta(const Circumvent& c, Dual t) {
  const Dual s = t + (-c.center);
  const Dual q = c.radius * c.radius - s * s;
  if (!(q.v > 0.0)) return {c.base, 0.0};
  const Dual exponent = -c.smoothness * (s * s) / q;
  // Below −745 exp underflows to 0: β equals its base to every digit, and so does β̇ (the
  // exponent's derivative grows only like 1/q, the exponential falls like e^{−1/q}).
  if (!(exponent.v > -745.0)) return {c.base, 0.0};
  const Dual bump = c.height * Exp(exponent);
  return c.side == Side::kLower ? bump + c.base : c.base - bump;
}

/// smax(a_1, …) = (1/ν) ln Σ e^{ν a_j}, shifted by the largest value so no term overflows
/// (the shift is a constant, so the derivative is untouched).
Dual SmoothMax(const std::vector<Dual>& a, double nu) {
  double top = a.front().v;
  for (const Dual& x : a) top = std::max(top, x.v);
  Dual sum;
  for (const Dual& x : a) sum = sum + Exp(nu * (x + (-top)));
  return (1.0 / nu) * Log(sum) + top;
}
Dual SmoothMin(std::vector<Dual> a, double nu) {
  for (Dual& x : a) x = -x;
  return -SmoothMax(a, nu);
}

// --- The models: f and g of each kind -------------------------------------------------------

struct Model {
  int n = 0;  // state size
  int m = 0;  // input size
  std::vector<int> constrained;
  bool omnidirectional = false;
  double current_x = 0.0, current_y = 0.0, shear = 0.0, swirl = 0.0;

  /// f(x): zero, or the current f = (c_x + s·y, c_y + w·sin x, 0).
  void Drift(const Vector& x, Vector* f) const {
    f->setZero(n);
    if (omnidirectional) {
      (*f)[0] = current_x + shear * x[1];
      (*f)[1] = current_y + swirl * std::sin(x[0]);
    }
  }
  /// g(x): the paper's [[cos θ, sin θ, 0], [sin θ, −cos θ, 0], [0, 0, 1]], or I.
  void InputMatrix(const Vector& x, Eigen::MatrixXd* g) const {
    if (omnidirectional) {
      const double c = std::cos(x[2]);
      const double s = std::sin(x[2]);
      *g << c, s, 0.0, s, -c, 0.0, 0.0, 0.0, 1.0;
    } else {
      g->setIdentity(n, m);
    }
  }
};

double CatalogDefault(const std::string& kind, const std::string& name) {
  for (const auto& info : ModelCatalog()) {
    if (info.kind != kind) continue;
    for (const auto& p : info.parameters) {
      if (p.name == name) return p.default_value;
    }
  }
  throw std::invalid_argument("oracle: model " + kind + " has no parameter " + name);
}

Model MakeOwnModel(const ModelSpec& spec) {
  Model model;
  if (spec.kind == "omnidirectional" || spec.kind == "omnidirectional_current") {
    model.n = model.m = 3;
    model.constrained = {0, 1};
    model.omnidirectional = true;
    if (spec.kind == "omnidirectional_current") {
      const auto parameter = [&spec](const std::string& name) {
        for (const auto& [key, value] : spec.parameters) {
          if (key == name) return value;
        }
        return CatalogDefault(spec.kind, name);
      };
      model.current_x = parameter("current_x");
      model.current_y = parameter("current_y");
      model.shear = parameter("shear");
      model.swirl = parameter("swirl");
    }
  } else if (spec.kind == "single_integrator") {
    model.n = model.m = spec.dimension;
    for (int i = 0; i < spec.dimension; ++i) model.constrained.push_back(i);
  } else {
    throw std::invalid_argument("oracle: unknown model kind " + spec.kind);
  }
  return model;
}

// --- Geometry --------------------------------------------------------------------------------

double BoxSignedDistance(const Box& box, const Eigen::Ref<const Vector>& p) {
  // q_i > 0: outside the slab of component i by q_i; all q_i <= 0: inside, −max q_i from a face.
  double outside = 0.0;
  double inside = -std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    const double q = std::max(box.lower[i] - p[i], p[i] - box.upper[i]);
    if (q > 0.0) outside += q * q;
    inside = std::max(inside, q);
  }
  return outside > 0.0 ? std::sqrt(outside) : inside;
}

double SegmentDistance(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                       const Eigen::Vector2d& p) {
  const Eigen::Vector2d ab = b - a;
  const double s = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + s * ab - p).norm();
}

double PolygonSignedDistance(const std::vector<Eigen::Vector2d>& vertices,
                             const Eigen::Ref<const Vector>& q) {
  const Eigen::Vector2d p(q[0], q[1]);
  const std::size_t count = vertices.size();
  double area2 = 0.0;  // twice the signed area: the orientation, whatever the storage order
  for (std::size_t k = 0; k < count; ++k) {
    const Eigen::Vector2d& a = vertices[k];
    const Eigen::Vector2d& b = vertices[(k + 1) % count];
    area2 += a.x() * b.y() - b.x() * a.y();
  }
  const double orientation = area2 > 0.0 ? 1.0 : -1.0;
  bool inside = true;
  double distance = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < count; ++k) {
    const Eigen::Vector2d& a = vertices[k];
    const Eigen::Vector2d& b = vertices[(k + 1) % count];
    const Eigen::Vector2d ab = b - a;
    const Eigen::Vector2d ap = p - a;
    if (orientation * (ab.x() * ap.y() - ab.y() * ap.x()) < 0.0) inside = false;
    distance = std::min(distance, SegmentDistance(a, b, p));
  }
  return inside ? -distance : distance;
}

// --- Brent's minimisation in one variable ----------------------------------------------------

struct Minimum {
  double t;
  double value;
};

/// Brent (1973): golden section with parabolic steps on [a, b], from x (value fx). Stops when
/// the bracket is within tol_rel |x| + tol_abs of x, or after `max_iterations` evaluations.
Minimum BrentMinimize(const std::function<double(double)>& f, double a, double b, double x,
                      double fx, double tol_rel, double tol_abs, int max_iterations) {
  constexpr double kGolden = 0.3819660112501051;  // (3 − √5) / 2
  double w = x, v = x, fw = fx, fv = fx;
  double d = 0.0, e = 0.0;
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    const double xm = 0.5 * (a + b);
    const double tol1 = tol_rel * std::abs(x) + tol_abs;
    const double tol2 = 2.0 * tol1;
    if (std::abs(x - xm) <= tol2 - 0.5 * (b - a)) break;
    bool golden = true;
    if (std::abs(e) > tol1) {
      const double r = (x - w) * (fx - fv);
      double q = (x - v) * (fx - fw);
      double p = (x - v) * q - (x - w) * r;
      q = 2.0 * (q - r);
      if (q > 0.0) p = -p;
      q = std::abs(q);
      const double previous = e;
      e = d;
      if (std::abs(p) < std::abs(0.5 * q * previous) && p > q * (a - x) && p < q * (b - x)) {
        d = p / q;
        const double u = x + d;
        if (u - a < tol2 || b - u < tol2) d = std::copysign(tol1, xm - x);
        golden = false;
      }
    }
    if (golden) {
      e = x >= xm ? a - x : b - x;
      d = kGolden * e;
    }
    const double u = std::abs(d) >= tol1 ? x + d : x + std::copysign(tol1, d);
    const double fu = f(u);
    if (fu <= fx) {
      (u >= x ? a : b) = x;
      v = w, fv = fw;
      w = x, fw = fx;
      x = u, fx = fu;
    } else {
      (u < x ? a : b) = u;
      if (fu <= fw || w == x) {
        v = w, fv = fw;
        w = u, fw = fu;
      } else if (fu <= fv || v == x || v == w) {
        v = u, fv = fu;
      }
    }
  }
  return {x, fx};
}

}  // namespace

double SignedDistance(const Shape& shape, const Eigen::Ref<const Vector>& p) {
  switch (shape.kind()) {
    case ShapeKind::kBox:
      return BoxSignedDistance(dynamic_cast<const BoxShape&>(shape).box(), p);
    case ShapeKind::kBall: {
      const auto& ball = dynamic_cast<const BallShape&>(shape);
      return (p - ball.center()).norm() - ball.radius();
    }
    case ShapeKind::kPolygon:
      return PolygonSignedDistance(dynamic_cast<const PolygonShape&>(shape).vertices(), p);
  }
  throw std::invalid_argument("oracle: unknown shape kind");
}

// --- The closed loop ------------------------------------------------------------------------

struct ClosedLoopOracle::Impl {
  using Stepper = odeint::runge_kutta_fehlberg78<State>;
  using Controlled = odeint::controlled_runge_kutta<Stepper>;

  Impl(const Scenario& s, std::vector<Circumvent> cs, const OracleOptions& o)
      : scenario(s),
        circumvents(std::move(cs)),
        options(o),
        model(MakeOwnModel(s.model)),
        controlled(Controlled::error_checker_type(o.abs_tol, o.rel_tol)) {
    nc = static_cast<int>(model.constrained.size());
    if (s.state_space.dimension() != nc || s.target.box.dimension() != nc) {
      throw std::invalid_argument("oracle: state space or target size differs from the model's");
    }
    // ρ lives in the state space the robot's centre may use: X shrunk by the radius.
    space = s.state_space;
    space.lower.array() += s.params.robot.radius;
    space.upper.array() -= s.params.robot.radius;
    eta = s.target.eta ? *s.target.eta : Vector(0.5 * (s.target.box.lower + s.target.box.upper));
    lower_of.resize(static_cast<std::size_t>(nc));
    upper_of.resize(static_cast<std::size_t>(nc));
    for (const Circumvent& c : circumvents) {
      if (c.dim < 0 || c.dim >= nc) throw std::invalid_argument("oracle: circumvent dim");
      (c.side == Side::kLower ? lower_of : upper_of)[static_cast<std::size_t>(c.dim)].push_back(&c);
      for (double edge : {c.center - c.radius, c.center + c.radius}) {
        if (edge > 0.0) breakpoints.push_back(edge);
      }
    }
    std::sort(breakpoints.begin(), breakpoints.end());
    // One α per (component, bound) that some circumvent drives: lower-side β's push γ_L up
    // and α_U makes room above them; upper-side ones push γ_U down, α_L makes room below.
    slot_upper.assign(static_cast<std::size_t>(nc), -1);
    slot_lower.assign(static_cast<std::size_t>(nc), -1);
    for (std::size_t i = 0; i < static_cast<std::size_t>(nc); ++i) {
      if (!lower_of[i].empty()) slot_upper[i] = na++;
      if (!upper_of[i].empty()) slot_lower[i] = na++;
    }
    v.resize(model.n);
    f.resize(model.n);
    u.resize(model.m);
    g.resize(model.n, model.m);
  }

  std::size_t size() const { return static_cast<std::size_t>(model.n + na); }

  /// The part of component i's funnel that depends on t alone: smax(ρ_L, β_lower…) and
  /// smin(ρ_U, β_upper…) with their time derivatives, and the hard max β_lower / min β_upper
  /// that ψ uses.
  struct TimePart {
    Dual rho_lower, rho_upper;
    Dual lower, upper;
    double beta_top = -std::numeric_limits<double>::infinity();
    double beta_bottom = std::numeric_limits<double>::infinity();
  };
  TimePart FunnelAt(int i, Dual time, Dual rho) const {
    const auto ui = static_cast<std::size_t>(i);
    const double nu = scenario.params.smooth_max.nu;
    TimePart part;
    part.rho_lower = -(eta[i] - space.lower[i]) * rho + eta[i];  // eqn:ppc
    part.rho_upper = (space.upper[i] - eta[i]) * rho + eta[i];
    std::vector<Dual>& low = scratch_low;
    low.assign(1, part.rho_lower);
    for (const Circumvent* c : lower_of[ui]) {
      low.push_back(Beta(*c, time));
      part.beta_top = std::max(part.beta_top, low.back().v);
    }
    std::vector<Dual>& high = scratch_high;
    high.assign(1, part.rho_upper);
    for (const Circumvent* c : upper_of[ui]) {
      high.push_back(Beta(*c, time));
      part.beta_bottom = std::min(part.beta_bottom, high.back().v);
    }
    part.lower = SmoothMax(low, nu);
    part.upper = SmoothMin(high, nu);
    return part;
  }

  /// ẏ at (y, t) for y = [x, α]. Returns an empty string, or why (y, t) lies outside the law's
  /// domain (then ẏ is zero and the caller must not accept the step). Sets `u_max` to max |u_k|.
  const char* Rhs(const State& y, State& dy, double t, double* u_max = nullptr) const {
    ++rhs_evaluations;
    std::fill(dy.begin(), dy.end(), 0.0);
    const AdaptationParams& ad = scenario.params.adaptation;
    const Dual time{t, 1.0};
    const Dual rho = Rho(scenario.params.funnel, time);
    v.setZero();
    for (int i = 0; i < nc; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      const TimePart part = FunnelAt(i, time, rho);
      const Dual& rho_lower = part.rho_lower;
      const Dual& rho_upper = part.rho_upper;
      const double beta_top = part.beta_top;
      const double beta_bottom = part.beta_bottom;
      // γ_L = smax(ρ_L, β_lower…) − α_L, γ_U = smin(ρ_U, β_upper…) + α_U.
      Dual gamma_lower = part.lower;
      Dual gamma_upper = part.upper;
      // α̇ = θ / (ψ + α) − κ α with θ = θ_o (1 − tanh(s ψ)) (eqn:adap, Erratum 6).
      const auto adapt = [&](int slot, double psi) -> std::optional<Dual> {
        const double alpha = y[static_cast<std::size_t>(model.n + slot)];
        if (!(psi + alpha > 0.0)) return std::nullopt;
        const double theta = ad.theta0 * (1.0 - std::tanh(ad.sign_sharpness * psi));
        const double rate = theta / (psi + alpha) - ad.kappa * alpha;
        dy[static_cast<std::size_t>(model.n + slot)] = rate;
        return Dual{alpha, rate};
      };
      if (slot_upper[ui] >= 0) {
        const auto alpha = adapt(slot_upper[ui], rho_upper.v - beta_top - ad.mu);
        if (!alpha) return "ψ + α <= 0 on an upper bound";
        gamma_upper = gamma_upper + *alpha;
      }
      if (slot_lower[ui] >= 0) {
        const auto alpha = adapt(slot_lower[ui], beta_bottom - rho_lower.v - ad.mu);
        if (!alpha) return "ψ + α <= 0 on a lower bound";
        gamma_lower = gamma_lower - *alpha;
      }
      // ê, ε̂, ξ̂ (eqn:e_ras, eqn:eps_ras, eqn:xi_ras elementwise by Erratum 1) from the two
      // gaps to the bounds, which keep their digits near the boundary:
      // 1 + ê = 2 below / γ_d, 1 − ê = 2 above / γ_d.
      const double xi = y[static_cast<std::size_t>(model.constrained[ui])];
      const double below = xi - gamma_lower.v;
      const double above = gamma_upper.v - xi;
      if (!(below > 0.0 && above > 0.0)) return "the state left the funnel";
      const Dual gamma_d = gamma_upper - gamma_lower;
      const double e_hat = (below - above) / gamma_d.v;
      const double eps_hat = std::log(below / above);
      const double xi_hat = gamma_d.v / (below * above);  // 4 / (γ_d (1 − ê²))
      // v = k̂ ξ̂ ε̂ − ½ γ̇_d ê (eqn:Control_ras)
      v[model.constrained[ui]] =
          scenario.params.controller.gain * xi_hat * eps_hat - 0.5 * gamma_d.d * e_hat;
    }
    // u = −gᵀ (g gᵀ)⁻¹ v, ẋ = f(x) + g(x) u, with the oracle's own f and g.
    const Eigen::Map<const Vector> x(y.data(), model.n);
    x_scratch = x;
    model.InputMatrix(x_scratch, &g);
    model.Drift(x_scratch, &f);
    llt.compute(g * g.transpose());
    u = -g.transpose() * llt.solve(v);
    const Vector xdot = f + g * u;
    if (!xdot.allFinite()) return "the rate became non-finite";
    for (int k = 0; k < model.n; ++k) dy[static_cast<std::size_t>(k)] = xdot[k];
    if (u_max != nullptr) *u_max = u.cwiseAbs().maxCoeff();
    return nullptr;
  }

  /// RKF78's embedded error estimate, (41/840)(k1 + k11 − k12 − k13), vanishes identically for
  /// a rate that depends on t alone (k1 and k12 sit at c = 0, k11 and k13 at c = 1), and a
  /// steep circumvent edge is nearly that: the bound moves by ~B within ~4.5 k r whatever x
  /// does. Measured without this check on paper-fig's first start, a step on the edge of the
  /// upper circumvent was accepted at 1e-13 with an error of 3e-6. So each step must also
  /// integrate the time-only part of the funnel S(t) (FunnelAt) with the method's own nodes
  /// and 8th-order weights, h Σ b_j Ṡ(t + c_j h), and reproduce S(t + h) − S(t), known in
  /// closed form, to the tolerance. Returns the worst error over its allowance (> 1: reject).
  double QuadratureRatio(double t, double h) const {
    // Fehlberg's 7(8) pair as Boost.Odeint's rk78_coefficients_c and _b (the 8th-order
    // solution is the one it propagates).
    static constexpr double kC[13] = {0.0, 2.0 / 27.0, 1.0 / 9.0, 1.0 / 6.0, 5.0 / 12.0,
                                      0.5, 5.0 / 6.0,  1.0 / 6.0, 2.0 / 3.0, 1.0 / 3.0,
                                      1.0, 0.0,        1.0};
    static constexpr double kB[13] = {
        0.0,        0.0,         0.0,         0.0, 0.0,          34.0 / 105.0, 9.0 / 35.0,
        9.0 / 35.0, 9.0 / 280.0, 9.0 / 280.0, 0.0, 41.0 / 840.0, 41.0 / 840.0};
    double worst = 0.0;
    for (int i = 0; i < nc; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      bool active = false;
      for (const auto* list : {&lower_of[ui], &upper_of[ui]}) {
        for (const Circumvent* c : *list) {
          active = active || (c->center - c->radius < t + h && c->center + c->radius > t);
        }
      }
      if (!active) continue;
      double q_lower = 0.0, q_upper = 0.0;
      double steepest = 0.0;
      TimePart begin, end;
      for (int j = 0; j < 13; ++j) {
        const Dual time{t + kC[j] * h, 1.0};
        const TimePart part = FunnelAt(i, time, Rho(scenario.params.funnel, time));
        q_lower += kB[j] * part.lower.d;
        q_upper += kB[j] * part.upper.d;
        steepest = std::max({steepest, std::abs(part.lower.d), std::abs(part.upper.d)});
        if (j == 0) begin = part;
        if (j == 10) end = part;
      }
      // The nodes t + c h are rounded to the grid of t: on a steep edge that alone moves S by
      // |Ṡ| ulp(t), a floor no step size can get below.
      const double floor =
          4.0 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(t)) * steepest;
      const auto ratio = [&](double quadrature, double from, double to) {
        const double allowed =
            options.abs_tol + options.rel_tol * std::max(std::abs(from), std::abs(to)) + floor;
        return std::abs(h * quadrature - (to - from)) / allowed;
      };
      worst = std::max({worst, ratio(q_lower, begin.lower.v, end.lower.v),
                        ratio(q_upper, begin.upper.v, end.upper.v)});
    }
    return worst;
  }

  /// The first window edge after t (circumvents change character there), or infinity.
  double NextBreakpoint(double t) const {
    // Edges within 1e-13 s of t count as passed: circumvents with the same window (the paper's
    // rule repeats them) put their edges an ulp apart, and a step between them would underflow.
    const double passed = t + 1e-13 * std::max(1.0, std::abs(t));
    const auto it = std::upper_bound(breakpoints.begin(), breakpoints.end(), passed);
    return it == breakpoints.end() ? std::numeric_limits<double>::infinity() : *it;
  }

  struct Samples {
    std::vector<double> t;
    std::vector<State> y;
    std::vector<State> rate;
    std::vector<double> u_max;
  };

  /// Advances (y, t) to t1 with the controlled RK78, *dt the step to try first (updated).
  /// Steps whose stages leave the law's domain are rejected and halved, whatever the error
  /// estimate says (the barrier is never crossed by an accepted step). Appends each accepted
  /// step to `out` when given. Returns an empty string or why it stopped.
  std::string Advance(State* y, double* t, double t1, double* dt, Samples* out) const {
    const auto rhs = [this](const State& state, State& rate, double time) {
      if (const char* problem = Rhs(state, rate, time); problem != nullptr) {
        out_of_domain = true;
        last_problem = problem;
      }
    };
    State trial(size());
    State rate(size());
    long tries = 0;
    while (*t < t1) {
      if (++tries > options.max_attempts) {
        std::ostringstream why;
        why << "more than " << options.max_attempts << " step attempts at t = " << *t;
        return why.str();
      }
      // No step straddles a window's edge, where β leaves its base: the edge is a step's end.
      const double stop = std::min(t1, NextBreakpoint(*t));
      const double h = std::min({*dt, options.max_step, stop - *t});
      if (!(h > 1e-15 * std::max(1.0, *t))) {
        std::ostringstream why;
        why << "the step size underflowed at t = " << *t << " (" << last_problem << ")";
        return why.str();
      }
      trial = *y;
      double t_trial = *t;
      double h_next = h;
      out_of_domain = false;
      if (controlled.try_step(rhs, trial, t_trial, h_next) == odeint::fail) {
        ++rejected;
        *dt = h_next;
        continue;
      }
      double u_max = 0.0;
      if (out_of_domain || Rhs(trial, rate, t_trial, &u_max) != nullptr) {
        ++rejected;
        *dt = 0.5 * h;
        continue;
      }
      if (const double ratio = QuadratureRatio(*t, h); ratio > 1.0) {
        ++rejected;
        *dt = h * std::max(0.1, 0.9 * std::pow(ratio, -1.0 / 9.0));
        continue;
      }
      *y = trial;
      *t = h == stop - *t ? stop : t_trial;
      *dt = h_next;
      if (out != nullptr) {
        ++steps;
        out->t.push_back(*t);
        out->y.push_back(*y);
        out->rate.push_back(rate);
        out->u_max.push_back(u_max);
      }
    }
    return {};
  }

  State At(double time) const {
    const auto it = std::upper_bound(samples.t.begin(), samples.t.end(), time);
    const auto k =
        static_cast<std::size_t>(std::max<std::ptrdiff_t>(it - samples.t.begin() - 1, 0));
    State y = samples.y[k];
    double t = samples.t[k];
    double dt = time - t;
    // A time within a step's floor of the sample (a leg's time t − t_begin rounds so) is the
    // sample: no step is that short (Advance would report the step size underflowing).
    if (dt > 1e-15 * std::max(1.0, t)) {
      const std::string problem = Advance(&y, &t, time, &dt, nullptr);
      if (!problem.empty()) throw std::runtime_error("oracle: re-integration failed: " + problem);
    }
    return y;
  }

  Vector Position(const State& y) const {
    Vector p(nc);
    for (int i = 0; i < nc; ++i) {
      p[i] = y[static_cast<std::size_t>(model.constrained[static_cast<std::size_t>(i)])];
    }
    return p;
  }

  /// The minimum of distance(p(t)) over the samples (ts, ys, rates) and the continuous
  /// trajectory between them, with the time it occurs.
  Minimum MinimizeAlong(const std::function<double(const Vector&)>& distance,
                        const std::vector<double>& ts, const std::vector<State>& ys,
                        const std::vector<State>& rates) const;

  Scenario scenario;
  std::vector<Circumvent> circumvents;
  OracleOptions options;
  Model model;
  int nc = 0;
  int na = 0;
  Box space;
  Vector eta;
  std::vector<std::vector<const Circumvent*>> lower_of, upper_of;
  std::vector<int> slot_upper, slot_lower;
  std::vector<double> breakpoints;

  Samples samples;
  double t_reached = 0.0;
  std::string failure;
  mutable long steps = 0, rejected = 0, rhs_evaluations = 0;

  mutable Controlled controlled;
  mutable bool out_of_domain = false;
  mutable const char* last_problem = "";
  mutable Vector v, f, u, x_scratch;
  mutable Eigen::MatrixXd g;
  mutable Eigen::LLT<Eigen::MatrixXd> llt;
  mutable std::vector<Dual> scratch_low, scratch_high;
};

Minimum ClosedLoopOracle::Impl::MinimizeAlong(const std::function<double(const Vector&)>& distance,
                                              const std::vector<double>& ts,
                                              const std::vector<State>& ys,
                                              const std::vector<State>& rates) const {
  const std::size_t count = ts.size();
  // The samples themselves: the only values known exactly (to the integration tolerance).
  Minimum best{ts[0], distance(Position(ys[0]))};
  std::vector<double> at_sample(count);
  for (std::size_t k = 0; k < count; ++k) {
    at_sample[k] = distance(Position(ys[k]));
    if (at_sample[k] < best.value) best = {ts[k], at_sample[k]};
  }
  // A dense look at the path between samples: 7 points per step on the cubic Hermite
  // interpolant of (x, ẋ), so a dip inside a step shows as a local minimum of the sequence.
  constexpr int kPieces = 8;
  struct Point {
    double t, value, slack;
  };
  std::vector<Point> dense;
  dense.reserve(count * kPieces);
  for (std::size_t k = 0; k + 1 < count; ++k) {
    const double h = ts[k + 1] - ts[k];
    const Vector p0 = Position(ys[k]), p1 = Position(ys[k + 1]);
    const Vector v0 = Position(rates[k]), v1 = Position(rates[k + 1]);
    // How far the path can stray from what the samples show: h |Δẋ| / 8 is its largest
    // distance from the chord under constant acceleration (the true path between two RK78
    // steps at 1e-12 is far smoother than that); a distance is 1-Lipschitz in p.
    const double slack = h * (v1 - v0).norm() / 8.0;
    dense.push_back({ts[k], at_sample[k], slack});
    for (int j = 1; j < kPieces; ++j) {
      const double s = static_cast<double>(j) / kPieces;
      const double s2 = s * s, s3 = s2 * s;
      const Vector p = (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * h * v0 +
                       (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * h * v1;
      dense.push_back({ts[k] + s * h, distance(p), slack});
    }
  }
  dense.push_back({ts[count - 1], at_sample[count - 1], 0.0});

  // Candidates: the local minima of the dense sequence, whose bracket is their two neighbours.
  struct Candidate {
    std::size_t index;
    double bound;  // the least value the continuous path could take near it
  };
  std::vector<Candidate> candidates;
  for (std::size_t a = 0; a < dense.size(); ++a) {
    const bool left = a == 0 || dense[a].value <= dense[a - 1].value;
    const bool right = a + 1 == dense.size() || dense[a].value < dense[a + 1].value;
    if (!left || !right) continue;
    const double slack = std::max(dense[a].slack, a > 0 ? dense[a - 1].slack : 0.0);
    candidates.push_back({a, dense[a].value - slack});
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& a, const Candidate& b) { return a.bound < b.bound; });
  // Refine until no candidate can beat the best by more than the report's resolution; noise at
  // the round-off level on flat stretches (x at rest in T) makes many minima worth nothing.
  const double resolution =
      1e-12 * (scenario.state_space.upper - scenario.state_space.lower).maxCoeff();
  const auto along = [&](double t) { return distance(Position(At(t))); };
  for (const Candidate& c : candidates) {
    if (!(c.bound < best.value - resolution)) break;
    const double a = dense[c.index > 0 ? c.index - 1 : 0].t;
    const double b = dense[std::min(c.index + 1, dense.size() - 1)].t;
    const double x = dense[c.index].t;
    const double fx = along(x);
    const Minimum m = BrentMinimize(along, a, b, x, fx, 1e-11, 1e-14, 200);
    if (m.value < best.value) best = m;
  }
  return best;
}

ClosedLoopOracle::ClosedLoopOracle(const Scenario& scenario, std::vector<Circumvent> circumvents,
                                   const OracleOptions& options)
    : impl_(std::make_unique<Impl>(scenario, std::move(circumvents), options)) {}

ClosedLoopOracle::~ClosedLoopOracle() = default;

const std::string& ClosedLoopOracle::failure() const { return impl_->failure; }
double ClosedLoopOracle::t_reached() const { return impl_->t_reached; }

bool ClosedLoopOracle::Integrate(const Vector& x0, double t_end) {
  Impl& m = *impl_;
  m.samples = {};
  m.failure.clear();
  m.steps = m.rejected = m.rhs_evaluations = 0;
  m.t_reached = 0.0;
  if (x0.size() != m.model.n) throw std::invalid_argument("oracle: start has the wrong size");
  State y(m.size(), 0.0);  // α(0) = 0
  for (int k = 0; k < m.model.n; ++k) y[static_cast<std::size_t>(k)] = x0[k];
  State rate(m.size());
  double u_max = 0.0;
  if (const char* problem = m.Rhs(y, rate, 0.0, &u_max); problem != nullptr) {
    m.failure = std::string("at t = 0: ") + problem;
    return false;
  }
  m.samples.t.push_back(0.0);
  m.samples.y.push_back(y);
  m.samples.rate.push_back(rate);
  m.samples.u_max.push_back(u_max);
  double t = 0.0;
  double dt = 1e-4;
  m.failure = m.Advance(&y, &t, t_end, &dt, &m.samples);
  m.t_reached = t;
  return m.failure.empty();
}

Vector ClosedLoopOracle::StateAt(double t) const {
  if (impl_->samples.t.empty()) throw std::logic_error("oracle: StateAt before Integrate");
  const State y = impl_->At(std::clamp(t, 0.0, impl_->t_reached));
  return Eigen::Map<const Vector>(y.data(), impl_->model.n);
}

OracleReport ClosedLoopOracle::Report(std::optional<double> t_until) const {
  const Impl& m = *impl_;
  OracleReport report;
  report.ok = m.failure.empty();
  report.failure = m.failure;
  report.steps = m.steps;
  report.rejected = m.rejected;
  if (m.samples.t.empty()) return report;
  const double until = std::min(t_until.value_or(m.t_reached), m.t_reached);
  report.t_end = until;
  // The samples in [0, until], closed by the state at `until` itself.
  std::vector<double> ts;
  std::vector<State> ys, rates;
  for (std::size_t k = 0; k < m.samples.t.size() && m.samples.t[k] <= until; ++k) {
    ts.push_back(m.samples.t[k]);
    ys.push_back(m.samples.y[k]);
    rates.push_back(m.samples.rate[k]);
    report.max_abs_input = std::max(report.max_abs_input, m.samples.u_max[k]);
  }
  if (ts.back() < until) {
    State y = m.At(until);
    State rate(m.size());
    double u_max = 0.0;
    m.Rhs(y, rate, until, &u_max);
    report.max_abs_input = std::max(report.max_abs_input, u_max);
    ts.push_back(until);
    ys.push_back(std::move(y));
    rates.push_back(std::move(rate));
  }
  report.end_state = Eigen::Map<const Vector>(ys.back().data(), m.model.n);
  const Vector end = m.Position(ys.back());
  const Box& target = m.scenario.target.box;
  report.end_in_target =
      (end.array() >= target.lower.array()).all() && (end.array() <= target.upper.array()).all();

  const double radius = m.scenario.params.robot.radius;
  for (const Obstacle& obstacle : m.scenario.obstacles) {
    const Shape& shape = *obstacle.shape;
    const Minimum closest = m.MinimizeAlong(
        [&](const Vector& p) { return SignedDistance(shape, p) - radius; }, ts, ys, rates);
    report.obstacles.push_back({obstacle.id, closest.value, closest.t});
    if (closest.value < report.min_clearance) {
      report.min_clearance = closest.value;
      report.min_clearance_time = closest.t;
      report.closest_obstacle = obstacle.id;
    }
  }
  const Box& x = m.scenario.state_space;
  for (int i = 0; i < m.nc; ++i) {
    for (const bool lower : {true, false}) {
      const Minimum closest = m.MinimizeAlong(
          [&](const Vector& p) { return (lower ? p[i] - x.lower[i] : x.upper[i] - p[i]) - radius; },
          ts, ys, rates);
      if (closest.value < report.face_clearance) {
        report.face_clearance = closest.value;
        report.face_clearance_time = closest.t;
      }
    }
  }
  report.rhs_evaluations = m.rhs_evaluations;
  return report;
}

OracleReport Replay(const Scenario& scenario, const std::vector<Circumvent>& circumvents,
                    const Vector& x0, double t_end, const OracleOptions& options) {
  ClosedLoopOracle oracle(scenario, circumvents, options);
  oracle.Integrate(x0, t_end);
  return oracle.Report();
}

// --- A chained run, leg by leg ----------------------------------------------------------------

namespace {

/// Leg `leg`'s own problem, from docs/GUIDED.md: the scenario with the leg's X, target and ρ∞,
/// η the scenario's for its own target box, else the centre. Every obstacle is kept, so the
/// reports measure the whole arena.
Scenario LegProblem(const Scenario& scenario, const OracleLeg& leg) {
  Scenario s = scenario;
  const bool own = leg.target.lower == scenario.target.box.lower &&
                   leg.target.upper == scenario.target.box.upper;
  s.state_space = leg.state_space;
  s.target.box = leg.target;
  if (!own) s.target.eta.reset();
  s.params.funnel.rho_inf = leg.rho_inf;
  return s;
}

}  // namespace

ChainOracle::ChainOracle(const Scenario& scenario, std::vector<OracleLeg> legs,
                         const OracleOptions& options)
    : data_(std::move(legs)), scenario_(scenario), options_(options) {
  if (data_.empty()) throw std::invalid_argument("oracle: a chain without legs");
}

ChainOracle::~ChainOracle() = default;

const std::string& ChainOracle::failure() const { return failure_; }
std::size_t ChainOracle::legs_integrated() const { return legs_.size(); }

bool ChainOracle::Integrate(const Vector& x0, double last_until) {
  legs_.clear();
  failure_.clear();
  Vector x = x0;
  for (std::size_t k = 0; k < data_.size(); ++k) {
    const OracleLeg& leg = data_[k];
    const bool last = k + 1 == data_.size();
    const double length = leg.t_switch - leg.t_begin;
    const double until = last ? std::max(length, last_until - leg.t_begin) : length;
    legs_.push_back(std::make_unique<ClosedLoopOracle>(LegProblem(scenario_, leg),
                                                       leg.circumvents, options_));
    if (!legs_.back()->Integrate(x, until)) {
      failure_ = "leg " + std::to_string(k) + ": " + legs_.back()->failure();
      return false;
    }
    x = legs_.back()->StateAt(length);
  }
  return true;
}

Vector ChainOracle::StateAt(std::size_t k, double t) const {
  return legs_.at(k)->StateAt(t - data_.at(k).t_begin);
}

OracleReport ChainOracle::Report(std::size_t k, std::optional<double> t_until) const {
  if (t_until) return legs_.at(k)->Report(*t_until - data_.at(k).t_begin);
  return legs_.at(k)->Report();
}

}  // namespace funnelras::oracle
