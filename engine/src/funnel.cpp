#include "funnelras/funnel.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace funnelras {
namespace {

/// Scratch space for a handful of doubles: on the stack when small, else on the heap. The
/// funnel is evaluated on every right-hand side call, so the common case must not allocate.
class Scratch {
 public:
  explicit Scratch(std::size_t count) {
    if (count > kInline) heap_.resize(count);
    data_ = count > kInline ? heap_.data() : inline_;
  }
  double* data() { return data_; }
  double& operator[](std::size_t i) { return data_[i]; }

 private:
  static constexpr std::size_t kInline = 32;
  double inline_[kInline];
  std::vector<double> heap_;
  double* data_;
};

}  // namespace

const char* ToString(Side side) { return side == Side::kLower ? "lower" : "upper"; }

SmoothValue SmoothMax(const double* values, const double* derivatives, int count, double nu) {
  if (count == 1) return {values[0], derivatives[0]};
  // Stable log-sum-exp: subtract the largest value before exponentiating.
  const double top = *std::max_element(values, values + count);
  double sum = 0.0;
  double weighted = 0.0;
  for (int j = 0; j < count; ++j) {
    // exp of the largest term is 1, and below −746 exp is exactly 0 in double: neither needs
    // the call (an inactive circumvent sits at X's face, far below ρ, on every evaluation).
    const double exponent = nu * (values[j] - top);
    if (exponent < -746.0) continue;
    const double w = exponent == 0.0 ? 1.0 : std::exp(exponent);
    sum += w;
    weighted += w * derivatives[j];
  }
  return {top + std::log(sum) / nu, weighted / sum};
}

SmoothValue SmoothMin(const double* values, const double* derivatives, int count, double nu) {
  // smin(a…) = −smax(−a…).
  const auto size = static_cast<std::size_t>(count);
  Scratch neg_values(size);
  Scratch neg_derivatives(size);
  for (std::size_t j = 0; j < size; ++j) {
    neg_values[j] = -values[j];
    neg_derivatives[j] = -derivatives[j];
  }
  const SmoothValue m = SmoothMax(neg_values.data(), neg_derivatives.data(), count, nu);
  return {-m.value, -m.derivative};
}

// --- Reach funnel --------------------------------------------------------------------------

ReachFunnel::ReachFunnel(const Box& state_space, const Vector& eta, const FunnelParams& params)
    : state_space_(state_space), eta_(eta), params_(params) {
  if (eta.size() != state_space.dimension()) {
    throw std::invalid_argument("ReachFunnel: η and X differ in dimension");
  }
}

double ReachFunnel::rho(double t) const {  // eqn:perform
  return (params_.rho0 - params_.rho_inf) * std::exp(-params_.decay * t) + params_.rho_inf;
}

double ReachFunnel::rho_dot(double t) const {
  return -params_.decay * (params_.rho0 - params_.rho_inf) * std::exp(-params_.decay * t);
}

void ReachFunnel::Bounds(int i, double t, double* lower, double* upper, double* lower_dot,
                         double* upper_dot) const {  // eqn:ppc
  const double c_lower = eta_[i] - state_space_.lower[i];
  const double c_upper = state_space_.upper[i] - eta_[i];
  const double decay = std::exp(-params_.decay * t);
  const double r = (params_.rho0 - params_.rho_inf) * decay + params_.rho_inf;
  const double r_dot = -params_.decay * (params_.rho0 - params_.rho_inf) * decay;
  *lower = -c_lower * r + eta_[i];
  *upper = c_upper * r + eta_[i];
  *lower_dot = -c_lower * r_dot;
  *upper_dot = c_upper * r_dot;
}

void ReachFunnel::AllBounds(double t, Vector* lower, Vector* upper, Vector* lower_dot,
                            Vector* upper_dot) const {
  // One exponential serves every component.
  const double decay = std::exp(-params_.decay * t);
  const double r = (params_.rho0 - params_.rho_inf) * decay + params_.rho_inf;
  const double r_dot = -params_.decay * (params_.rho0 - params_.rho_inf) * decay;
  for (Eigen::Index i = 0; i < eta_.size(); ++i) {
    const double cl = eta_[i] - state_space_.lower[i];
    const double cu = state_space_.upper[i] - eta_[i];
    (*lower)[i] = -cl * r + eta_[i];
    (*upper)[i] = cu * r + eta_[i];
    (*lower_dot)[i] = -cl * r_dot;
    (*upper_dot)[i] = cu * r_dot;
  }
}

double ReachFunnel::LimitLower(int i) const {
  return -(eta_[i] - state_space_.lower[i]) * params_.rho_inf + eta_[i];
}

double ReachFunnel::LimitUpper(int i) const {
  return (state_space_.upper[i] - eta_[i]) * params_.rho_inf + eta_[i];
}

// --- Circumvent ----------------------------------------------------------------------------

void Circumvent::Evaluate(double t, double* value, double* derivative) const {
  const double s = t - center;
  const double q = radius * radius - s * s;
  if (q <= 0.0) {
    *value = base;
    *derivative = 0.0;
    return;
  }
  // E = −k s² / (r² − s²), dE/dt = −2 k s r² / (r² − s²)².
  const double bump = height * std::exp(-smoothness * s * s / q);
  const double bump_dot = bump * (-2.0 * smoothness * s * radius * radius / (q * q));
  const double sign = side == Side::kLower ? 1.0 : -1.0;
  *value = base + sign * bump;
  *derivative = sign * bump_dot;
}

Circumvent MakeCircumvent(int obstacle, std::string obstacle_id, int dim, Side side,
                          double t_enter, double t_exit, double proj_lower, double proj_upper,
                          const Box& state_space, const CircumventParams& params) {
  Circumvent c;
  c.obstacle = obstacle;
  c.obstacle_id = std::move(obstacle_id);
  c.dim = dim;
  c.side = side;
  c.t_enter = t_enter;
  c.t_exit = t_exit;
  c.center = 0.5 * (t_enter + t_exit);
  c.radius = 0.5 * (t_exit - t_enter) + params.margin_time;  // Erratum 2
  c.smoothness = params.smoothness;
  if (side == Side::kLower) {  // eqn:bump1
    c.base = state_space.lower[dim];
    c.height = proj_upper - state_space.lower[dim] + params.margin_height;
  } else {  // eqn:bump2
    c.base = state_space.upper[dim];
    c.height = state_space.upper[dim] - proj_lower + params.margin_height;
  }
  return c;
}

void ClipAtStart(Circumvent* c, double margin_time) {
  if (c->active_begin() >= 0.0) return;
  const double end = c->t_exit + margin_time;
  c->center = 0.5 * end;
  c->radius = 0.5 * end;
}

// --- Adaptive funnel -----------------------------------------------------------------------

AdaptiveFunnel::AdaptiveFunnel(ReachFunnel reach, std::vector<Circumvent> circumvents,
                               const AdaptationParams& adaptation,
                               const SmoothMaxParams& smooth_max)
    : reach_(std::move(reach)),
      circumvents_(std::move(circumvents)),
      adaptation_(adaptation),
      nu_(smooth_max.nu) {
  const int n = reach_.dimension();
  lower_of_.resize(static_cast<std::size_t>(n));
  upper_of_.resize(static_cast<std::size_t>(n));
  slot_lower_.assign(static_cast<std::size_t>(n), -1);
  slot_upper_.assign(static_cast<std::size_t>(n), -1);
  for (std::size_t j = 0; j < circumvents_.size(); ++j) {
    const Circumvent& c = circumvents_[j];
    if (c.dim < 0 || c.dim >= n) throw std::invalid_argument("AdaptiveFunnel: bad circumvent dim");
    auto& list = c.side == Side::kLower ? lower_of_ : upper_of_;
    list[static_cast<std::size_t>(c.dim)].push_back(static_cast<int>(j));
    last_active_end_ = std::max(last_active_end_, c.active_end());
  }
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    // Lower-side circumvents push γ_L up; α on the upper bound makes room above them.
    if (!lower_of_[ui].empty()) {
      slot_upper_[ui] = static_cast<int>(slots_.size());
      slots_.push_back({i, Side::kUpper});
    }
    if (!upper_of_[ui].empty()) {
      slot_lower_[ui] = static_cast<int>(slots_.size());
      slots_.push_back({i, Side::kLower});
    }
  }
}

void AdaptiveFunnel::Prepare(double t, FunnelSnapshot* snapshot) const {
  const int n = dimension();
  snapshot->t = t;
  snapshot->rho_lower.resize(n);
  snapshot->rho_upper.resize(n);
  snapshot->rho_lower_dot.resize(n);
  snapshot->rho_upper_dot.resize(n);
  reach_.AllBounds(t, &snapshot->rho_lower, &snapshot->rho_upper, &snapshot->rho_lower_dot,
                   &snapshot->rho_upper_dot);
  snapshot->beta.resize(circumvents_.size());
  snapshot->beta_dot.resize(circumvents_.size());
  for (std::size_t j = 0; j < circumvents_.size(); ++j) {
    circumvents_[j].Evaluate(t, &snapshot->beta[j], &snapshot->beta_dot[j]);
  }
}

void AdaptiveFunnel::Psi(int k, double t, double* psi, double* psi_dot) const {
  FunnelSnapshot snapshot;
  Prepare(t, &snapshot);
  Psi(snapshot, k, psi, psi_dot);
}

void AdaptiveFunnel::Psi(const FunnelSnapshot& snapshot, int k, double* psi,
                         double* psi_dot) const {
  const AlphaSlot& slot = slots_[static_cast<std::size_t>(k)];
  const double mu = adaptation_.mu;
  const auto dim = static_cast<std::size_t>(slot.dim);
  const auto i = static_cast<Eigen::Index>(slot.dim);
  if (slot.bound == Side::kUpper) {
    // ψ = ρ_U − max β_lower − μ
    double top = -std::numeric_limits<double>::infinity();
    double top_dot = 0.0;
    for (int j : lower_of_[dim]) {
      const auto uj = static_cast<std::size_t>(j);
      if (snapshot.beta[uj] > top) {
        top = snapshot.beta[uj];
        top_dot = snapshot.beta_dot[uj];
      }
    }
    *psi = snapshot.rho_upper[i] - top - mu;
    *psi_dot = snapshot.rho_upper_dot[i] - top_dot;
  } else {
    // ψ = min β_upper − ρ_L − μ
    double bottom = std::numeric_limits<double>::infinity();
    double bottom_dot = 0.0;
    for (int j : upper_of_[dim]) {
      const auto uj = static_cast<std::size_t>(j);
      if (snapshot.beta[uj] < bottom) {
        bottom = snapshot.beta[uj];
        bottom_dot = snapshot.beta_dot[uj];
      }
    }
    *psi = bottom - snapshot.rho_lower[i] - mu;
    *psi_dot = bottom_dot - snapshot.rho_lower_dot[i];
  }
}

double AdaptiveFunnel::Theta(double psi) const {
  // θ_o (1 − tanh z) = θ_o · 2 / (1 + e^{2z}): exact, and keeps its digits when θ is tiny.
  return adaptation_.theta0 * 2.0 / (1.0 + std::exp(2.0 * adaptation_.sign_sharpness * psi));
}

double AdaptiveFunnel::AlphaRate(double psi, double alpha) const {  // eqn:adap
  return Theta(psi) / (psi + alpha) - adaptation_.kappa * alpha;
}

SmoothValue AdaptiveFunnel::Combine(const FunnelSnapshot& snapshot,
                                   const std::vector<int>& members, double rho, double rho_dot,
                                   bool maximum) const {
  if (members.empty()) return {rho, rho_dot};
  const std::size_t count = members.size() + 1;
  Scratch values(count);
  Scratch rates(count);
  values[0] = rho;
  rates[0] = rho_dot;
  for (std::size_t j = 1; j < count; ++j) {
    const auto member = static_cast<std::size_t>(members[j - 1]);
    values[j] = snapshot.beta[member];
    rates[j] = snapshot.beta_dot[member];
  }
  const int size = static_cast<int>(count);
  return maximum ? SmoothMax(values.data(), rates.data(), size, nu_)
                 : SmoothMin(values.data(), rates.data(), size, nu_);
}

void AdaptiveFunnel::Evaluate(double t, const double* alpha, const double* alpha_dot,
                              FunnelPoint* out) const {
  FunnelSnapshot snapshot;
  Prepare(t, &snapshot);
  Evaluate(snapshot, alpha, alpha_dot, out);
}

void AdaptiveFunnel::Evaluate(const FunnelSnapshot& snapshot, const double* alpha,
                              const double* alpha_dot, FunnelPoint* out) const {
  const int n = dimension();
  out->lower.resize(n);
  out->upper.resize(n);
  out->lower_dot.resize(n);
  out->upper_dot.resize(n);
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    if (lower_of_[ui].empty() && upper_of_[ui].empty()) {
      // No circumvent on this component (most of them in many dimensions): the reach funnel.
      out->lower[i] = snapshot.rho_lower[i];
      out->upper[i] = snapshot.rho_upper[i];
      out->lower_dot[i] = snapshot.rho_lower_dot[i];
      out->upper_dot[i] = snapshot.rho_upper_dot[i];
      continue;
    }
    SmoothValue lo = Combine(snapshot, lower_of_[ui], snapshot.rho_lower[i],
                             snapshot.rho_lower_dot[i], /*maximum=*/true);
    if (slot_lower_[ui] >= 0) {
      lo.value -= alpha[slot_lower_[ui]];
      lo.derivative -= alpha_dot[slot_lower_[ui]];
    }
    SmoothValue hi = Combine(snapshot, upper_of_[ui], snapshot.rho_upper[i],
                             snapshot.rho_upper_dot[i], /*maximum=*/false);
    if (slot_upper_[ui] >= 0) {
      hi.value += alpha[slot_upper_[ui]];
      hi.derivative += alpha_dot[slot_upper_[ui]];
    }
    out->lower[i] = lo.value;
    out->upper[i] = hi.value;
    out->lower_dot[i] = lo.derivative;
    out->upper_dot[i] = hi.derivative;
  }
}

std::vector<double> AdaptiveFunnel::Breakpoints() const {
  std::vector<double> points;
  for (const auto& c : circumvents_) {
    points.push_back(c.active_begin());
    points.push_back(c.active_end());
  }
  std::sort(points.begin(), points.end());
  points.erase(std::unique(points.begin(), points.end()), points.end());
  return points;
}

}  // namespace funnelras
