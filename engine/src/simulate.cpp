#include "funnelras/simulate.h"

#include <algorithm>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "funnelras/controller.h"
#include "text.h"

namespace funnelras {

const char* ToString(SimulationStatus status) {
  switch (status) {
    case SimulationStatus::kHorizon:
      return "horizon";
    case SimulationStatus::kCertified:
      return "certified";
    case SimulationStatus::kFailed:
      return "failed";
    case SimulationStatus::kStopped:
      return "stopped";
    case SimulationStatus::kSettled:
      return "settled";
  }
  return "unknown";
}

Vector Trajectory::StateAt(double time) const {
  if (t.empty()) throw std::logic_error("Trajectory::StateAt: empty trajectory");
  if (time <= t.front()) return x.front();
  if (time >= t.back()) return x.back();
  const auto it = std::upper_bound(t.begin(), t.end(), time);
  const auto k = static_cast<std::size_t>(it - t.begin()) - 1;
  const double h = t[k + 1] - t[k];
  if (h <= 0.0) return x[k];
  // Cubic Hermite on (x, ẋ) at both ends.
  const double s = (time - t[k]) / h;
  const double s2 = s * s;
  const double s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1;
  const double h10 = s3 - 2 * s2 + s;
  const double h01 = -2 * s3 + 3 * s2;
  const double h11 = s3 - s2;
  return h00 * x[k] + h10 * h * xdot[k] + h01 * x[k + 1] + h11 * h * xdot[k + 1];
}

double ControlEffort(const Trajectory& trajectory) {
  double effort = 0.0;
  for (std::size_t k = 1; k < trajectory.size(); ++k) {
    effort += 0.5 * (trajectory.t[k] - trajectory.t[k - 1]) *
              (trajectory.u[k].squaredNorm() + trajectory.u[k - 1].squaredNorm());
  }
  return effort;
}

namespace {

/// The box [ρ_L − A_L, ρ_U + A_U] the state stays in from t on (see Certify), or false when no
/// such box holds yet (a window is still to close, or ψ's limit is not positive). Its bounds
/// live on the stack for the common sizes, on the heap only beyond them, and each component's
/// is computed when first asked for: this runs on every step once the last window has closed,
/// and the target test mostly fails on the first component.
class HullFromNowOn {
 public:
  HullFromNowOn(const AdaptiveFunnel& funnel, double t, const double* alpha)
      : reach_(funnel.reach()),
        t_(t),
        n_(funnel.dimension()),
        heap_(n_ > kOnStack ? static_cast<std::size_t>(2 * n_) : 0),
        lower_(n_ > kOnStack ? heap_.data() : stack_),
        upper_(lower_ + n_) {
    if (t < funnel.last_active_end()) return;
    const AdaptationParams& adaptation = funnel.adaptation();
    std::fill(lower_, lower_ + 2 * n_, 0.0);  // first the widening of each side
    for (int k = 0; k < funnel.alpha_size(); ++k) {
      const AlphaSlot& slot = funnel.alpha_slots()[static_cast<std::size_t>(k)];
      const int i = slot.dim;
      // After every window β sits at its base, so ψ falls monotonically to this limit.
      const double psi_limit =
          slot.bound == Side::kUpper
              ? reach_.LimitUpper(i) - reach_.state_space().lower[i] - adaptation.mu
              : reach_.state_space().upper[i] - reach_.LimitLower(i) - adaptation.mu;
      if (!(psi_limit > 0.0)) return;
      // α̇ <= θ(ψ∞)/ψ∞ − κα, so α never exceeds max(α(t), θ(ψ∞)/(κ ψ∞)).
      const double equilibrium = funnel.Theta(psi_limit) / (adaptation.kappa * psi_limit);
      (slot.bound == Side::kUpper ? upper_ : lower_)[i] = std::max({alpha[k], equilibrium, 0.0});
    }
    holds_ = true;
  }

  bool holds() const { return holds_; }

  /// Both corners strictly inside T.
  bool Inside(const Box& target) {
    for (int i = 0; i < n_; ++i) {
      Ensure(i + 1);
      if (!(lower_[i] > target.lower[i] && lower_[i] < target.upper[i] &&
            upper_[i] > target.lower[i] && upper_[i] < target.upper[i])) {
        return false;
      }
    }
    return true;
  }

  /// In how many components the box is apart from the box b (an obstacle's bounding box, whose
  /// interval in each component is the obstacle's projection there).
  int ComponentsApart(const Box& b) {
    Ensure(n_);
    int apart = 0;
    for (int i = 0; i < n_; ++i) apart += b.upper[i] < lower_[i] || b.lower[i] > upper_[i];
    return apart;
  }

  /// Apart from the obstacle's bounding box in some component.
  bool Apart(const Obstacle& obstacle) { return ComponentsApart(obstacle.shape->BoundingBox()) > 0; }

  /// Apart from every obstacle's bounding box.
  bool Clear(const std::vector<Obstacle>& obstacles) {
    for (const auto& obstacle : obstacles) {
      if (!Apart(obstacle)) return false;
    }
    return true;
  }

 private:
  // The bounds of the components below `count`, the widening held until then.
  void Ensure(int count) {
    for (; known_ < count; ++known_) {
      double rl, ru, rl_dot, ru_dot;
      reach_.Bounds(known_, t_, &rl, &ru, &rl_dot, &ru_dot);
      lower_[known_] = rl - lower_[known_];
      upper_[known_] = ru + upper_[known_];
    }
  }

  static constexpr int kOnStack = 32;
  const ReachFunnel& reach_;
  double t_;
  int n_;
  double stack_[2 * kOnStack];
  std::vector<double> heap_;
  double* lower_;
  double* upper_;
  int known_ = 0;  // components whose bounds are computed
  bool holds_ = false;
};

}  // namespace

bool Certify(const AdaptiveFunnel& funnel, double t, const double* alpha, const Box& target,
             const std::vector<Obstacle>& obstacles) {
  HullFromNowOn hull(funnel, t, alpha);
  return hull.holds() && hull.Inside(target) && hull.Clear(obstacles);
}

namespace internal {

/// One recorded sample, kept aside while the next is checked against it.
struct SampleBuffers {
  Vector x, xdot, u, alpha, lower, upper;
};

/// The closed loop in integration coordinates y = [ε (constrained), x (free), α].
class ClosedLoop {
 public:
  ClosedLoop(const ControlAffineModel& model, const AdaptiveFunnel& funnel, double gain)
      : model_(model),
        funnel_(funnel),
        controller_(model, gain),
        constrained_(model.constrained()),
        n_(model.state_size()),
        nc_(model.constrained_size()),
        na_(funnel.alpha_size()),
        driftless_(model.driftless()) {
    std::vector<bool> is_constrained(static_cast<std::size_t>(n_), false);
    for (int i : model.constrained()) is_constrained[static_cast<std::size_t>(i)] = true;
    for (int i = 0; i < n_; ++i) {
      if (!is_constrained[static_cast<std::size_t>(i)]) free_.push_back(i);
    }
    x_.resize(n_);
    v_.resize(n_);
    f_.resize(n_);
    u_.resize(model.input_size());
    xdot_.resize(n_);
    e_hat_.resize(nc_);
    eps_.resize(nc_);
    xi_.resize(nc_);
    psi_.resize(static_cast<std::size_t>(na_));
    psi_dot_.resize(static_cast<std::size_t>(na_));
    alpha_.resize(static_cast<std::size_t>(na_));
    alpha_dot_.resize(static_cast<std::size_t>(na_));
  }

  std::size_t size() const {
    return static_cast<std::size_t>(nc_) + free_.size() + static_cast<std::size_t>(na_);
  }

  /// Integration coordinates of a physical start x0 with α = 0, or a reason it has none.
  std::string Initial(const Vector& x0, std::vector<double>* y) {
    y->assign(size(), 0.0);
    std::vector<double> zeros(static_cast<std::size_t>(na_), 0.0);
    for (int k = 0; k < na_; ++k) {
      funnel_.Psi(k, 0.0, &psi_[static_cast<std::size_t>(k)], &psi_dot_[static_cast<std::size_t>(k)]);
      const double psi = psi_[static_cast<std::size_t>(k)];
      if (!(psi > 0.0)) {
        std::ostringstream why;
        why << "the adaptive law is singular at t = 0: ψ(0) = " << psi
            << " <= 0 on " << internal::ComponentName(funnel_.alpha_slots()[static_cast<std::size_t>(k)].dim)
            << " (μ too large for the room left, or a circumvent already active at t = 0)";
        return why.str();
      }
    }
    funnel_.Evaluate(0.0, zeros.data(), zeros.data(), &point_);
    for (int k = 0; k < nc_; ++k) {
      const auto ik = static_cast<Eigen::Index>(k);
      const double lo = point_.lower[ik];
      const double hi = point_.upper[ik];
      const double xi = x0[constrained_[static_cast<std::size_t>(k)]];
      const double e = (2.0 * xi - (hi + lo)) / (hi - lo);
      if (!(hi > lo) || !(std::abs(e) < 1.0)) {
        std::ostringstream why;
        why << "the start is not strictly inside the funnel at t = 0: " << internal::ComponentName(k) << " is "
            << xi << ", the funnel is (" << lo << ", " << hi << ")";
        return why.str();
      }
      (*y)[static_cast<std::size_t>(k)] = std::log((1.0 + e) / (1.0 - e));
    }
    for (std::size_t j = 0; j < free_.size(); ++j) {
      (*y)[static_cast<std::size_t>(nc_) + j] = x0[free_[j]];
    }
    return {};
  }

  /// Evaluates the closed loop at (y, t): fills x_, u_, xdot_, alpha_, point_. Returns an
  /// empty string, or why the state is outside the domain of the law.
  const char* Evaluate(const double* y, double t) {
    ++all_evaluations_;
    evaluated_ = false;
    funnel_.Prepare(t, &snapshot_);
    for (int k = 0; k < na_; ++k) {
      const auto uk = static_cast<std::size_t>(k);
      funnel_.Psi(snapshot_, k, &psi_[uk], &psi_dot_[uk]);
      alpha_[uk] = y[OffsetA() + uk];
      const double w = psi_[uk] + alpha_[uk];
      if (!(w > 0.0)) return "ψ + α reached 0: the adaptive law is singular";
      alpha_dot_[uk] = funnel_.Theta(psi_[uk]) / w - funnel_.adaptation().kappa * alpha_[uk];
    }
    funnel_.Evaluate(snapshot_, alpha_.data(), alpha_dot_.data(), &point_);
    for (int k = 0; k < nc_; ++k) {
      const auto ik = static_cast<Eigen::Index>(k);
      const double lo = point_.lower[ik];
      const double hi = point_.upper[ik];
      if (!(hi - lo > 0.0)) return "the funnel closed (γ_U <= γ_L)";
      const double eps = y[k];
      if (!(std::abs(eps) < 700.0)) return "the state was pinned against the funnel boundary";
      // One exponential gives ê = tanh(ε/2) and cosh²(ε/2) = 1 / (1 − ê²).
      const double half = std::exp(0.5 * eps);
      const double inverse = 1.0 / half;
      const double e = (half - inverse) / (half + inverse);
      e_hat_[ik] = e;
      eps_[ik] = eps;
      xi_[ik] = (half + inverse) * (half + inverse) / (hi - lo);  // 4 cosh²(ε/2) / γ_d
      x_[constrained_[static_cast<std::size_t>(k)]] = 0.5 * (hi + lo) + 0.5 * (hi - lo) * e;
    }
    for (std::size_t j = 0; j < free_.size(); ++j) x_[free_[j]] = y[static_cast<std::size_t>(nc_) + j];
    controller_.VirtualInput(point_, e_hat_, eps_, xi_, v_);
    // g û = −g gᵀ (g gᵀ)⁻¹ v = −v exactly (Assumption 1), so ẋ = f − v needs no g here.
    if (driftless_) {
      xdot_ = -v_;
    } else {
      model_.Drift(x_, f_);
      xdot_ = f_ - v_;
    }
    return nullptr;
  }

  /// dy/dt at (y, t). Returns false outside the law's domain (ψ + α <= 0, a closed funnel),
  /// last_problem() says why; the stepper then rejects its step.
  bool Rhs(const double* y, double* dy, double t) {
    ++evaluations_;
    if (const char* problem = Evaluate(y, t); problem != nullptr) {
      last_problem_ = problem;
      evaluated_ = false;
      return false;
    }
    evaluated_ = true;
    evaluated_time_ = t;
    for (int k = 0; k < nc_; ++k) {
      const auto ik = static_cast<Eigen::Index>(k);
      const double xi = xi_[ik];
      const double gs_dot = point_.upper_dot[ik] + point_.lower_dot[ik];
      const double gd_dot = point_.upper_dot[ik] - point_.lower_dot[ik];
      // ε̇ = ξ̂ (ẋᵢ − γ̇_s/2 − γ̇_d ê/2)
      dy[k] = xi * (xdot_[constrained_[static_cast<std::size_t>(k)]] - 0.5 * gs_dot -
                    0.5 * gd_dot * e_hat_[ik]);
    }
    for (std::size_t j = 0; j < free_.size(); ++j) dy[static_cast<std::size_t>(nc_) + j] = xdot_[free_[j]];
    for (int k = 0; k < na_; ++k) {
      dy[OffsetA() + static_cast<std::size_t>(k)] = alpha_dot_[static_cast<std::size_t>(k)];
    }
    return true;
  }

  /// Evaluates the physical sample at (y, t) into the loop's buffers. Returns why it could
  /// not, or nullptr.
  const char* Sample(const double* y, double t) {
    if (const char* problem = Evaluate(y, t); problem != nullptr) return problem;
    return FinishSample();
  }

  /// Completes the sample at the point last evaluated (Evaluate or Rhs) with its input.
  const char* FinishSample() {
    model_.ApplyInverse(x_, v_, u_);
    if (!x_.allFinite() || !u_.allFinite()) return "the state or input became non-finite";
    return nullptr;
  }

  /// Copies the sample last computed by Sample or FinishSample (no allocation once sized).
  void Capture(SampleBuffers* out) const {
    out->x = x_;
    out->xdot = xdot_;
    out->u = u_;
    out->alpha = Eigen::Map<const Vector>(alpha_.data(), na_);
    out->lower = point_.lower;
    out->upper = point_.upper;
  }

  static void Append(double t, const SampleBuffers& sample, Trajectory* out) {
    out->t.push_back(t);
    out->x.push_back(sample.x);
    out->xdot.push_back(sample.xdot);
    out->u.push_back(sample.u);
    out->alpha.push_back(sample.alpha);
    out->lower.push_back(sample.lower);
    out->upper.push_back(sample.upper);
  }

  /// Whether the buffers hold a successful Rhs evaluation at time t (nothing evaluated since).
  bool evaluated_at(double t) const { return evaluated_ && evaluated_time_ == t; }

  const Vector& x() const { return x_; }
  const Vector& xdot() const { return xdot_; }

  long evaluations() const { return evaluations_; }
  long all_evaluations() const { return all_evaluations_; }
  const std::string& last_problem() const { return last_problem_; }
  const std::vector<double>& alpha() const { return alpha_; }

 private:
  std::size_t OffsetA() const { return static_cast<std::size_t>(nc_) + free_.size(); }

  const ControlAffineModel& model_;
  const AdaptiveFunnel& funnel_;
  FunnelController controller_;
  // The model's constrained indices, looked up once: a virtual call per component and
  // evaluation was 2% of a 30-component simulation.
  const std::vector<int>& constrained_;
  int n_, nc_, na_;
  bool driftless_;
  std::vector<int> free_;
  FunnelSnapshot snapshot_;
  FunnelPoint point_;
  Vector x_, v_, f_, u_, xdot_, e_hat_, eps_, xi_;
  std::vector<double> psi_, psi_dot_, alpha_, alpha_dot_;
  long evaluations_ = 0;
  long all_evaluations_ = 0;
  bool evaluated_ = false;  // the buffers hold Rhs's evaluation at evaluated_time_
  double evaluated_time_ = 0.0;
  std::string last_problem_;
};

/// Why the funnel cannot stay open at t when circumvents on the lower and the upper bound of
/// one component are active together: the bumps push the two bounds towards each other, and
/// where they overlap the funnel is squeezed shut (MATH.md, Algorithm 1: a later circumvent
/// took the other side of an earlier one). Empty when no such pair is active at t.
std::string Squeeze(const AdaptiveFunnel& funnel, double t) {
  const auto& circumvents = funnel.circumvents();
  const auto active = [t](const Circumvent& c) {
    const double slack = 1e-9 * std::max(1.0, std::abs(t));
    return t >= c.active_begin() - slack && t <= c.active_end() + slack;
  };
  for (const auto& lower : circumvents) {
    if (lower.side != Side::kLower || !active(lower)) continue;
    for (const auto& upper : circumvents) {
      if (upper.side != Side::kUpper || upper.dim != lower.dim || !active(upper)) continue;
      return "the funnel was squeezed shut on " + internal::ComponentName(lower.dim) +
             ": the circumvent raising its lower bound for obstacle \"" + lower.obstacle_id +
             "\" (active " + Short(lower.active_begin(), 4) + " to " + Short(lower.active_end(), 4) +
             " s) overlaps the one lowering its upper bound for obstacle \"" + upper.obstacle_id +
             "\" (" + Short(upper.active_begin(), 4) + " to " + Short(upper.active_end(), 4) +
             " s): opposite sides of one component cannot both be circumvented at once";
    }
  }
  return {};
}

/// Where the step size is capped: near each window's edges, where a circumvent with small k
/// rises or falls within ≈ 4.5 k r.
struct StepPlan {
  std::vector<double> breakpoints;  // ascending, ending with the horizon
  struct Edge {
    double begin, end, cap;
    double smoothness;  // the circumvent's k
  };
  std::vector<Edge> edges;

  StepPlan(const AdaptiveFunnel& funnel, double horizon) {
    for (const auto& c : funnel.circumvents()) {
      const double kr = c.smoothness * c.radius;
      const double width = std::min(40.0 * kr, 0.5 * c.radius);
      const double cap = std::max(2.0 * kr, 1e-7);
      edges.push_back({c.active_begin(), c.active_begin() + width, cap, c.smoothness});
      edges.push_back({c.active_end() - width, c.active_end(), cap, c.smoothness});
      for (double p : {c.active_begin(), c.active_begin() + width, c.active_end() - width,
                       c.active_end()}) {
        if (p > 0.0 && p < horizon) breakpoints.push_back(p);
      }
    }
    breakpoints.push_back(horizon);
    std::sort(breakpoints.begin(), breakpoints.end());
    breakpoints.erase(std::unique(breakpoints.begin(), breakpoints.end()), breakpoints.end());
  }

  double NextBreakpoint(double t) const {
    const auto it = std::upper_bound(breakpoints.begin(), breakpoints.end(), t + 1e-12);
    return it == breakpoints.end() ? breakpoints.back() : *it;
  }

  /// The edge t lies on (widened by `slack` on both sides), or nullptr.
  const Edge* EdgeNear(double t, double slack) const {
    for (const auto& e : edges) {
      if (t >= e.begin - slack && t <= e.end + slack) return &e;
    }
    return nullptr;
  }

  double CapAt(double t, double max_step) const {
    double cap = max_step;
    for (const auto& e : edges) {
      if (t >= e.begin - 1e-12 && t < e.end) cap = std::min(cap, e.cap);
    }
    return cap;
  }
};

/// Boost.Odeint's Dormand-Prince 5(4) with dense output. Outside the law's domain the loop is
/// given a huge finite rate: the stepper evaluates the rate at the step's end for its error
/// estimate, so such a step is always rejected, never accepted as NaN. The last evaluation of
/// an accepted step is at its end (the FSAL stage), which the recorder reuses as its sample.
class DormandPrince {
 public:
  using State = std::vector<double>;
  DormandPrince(double abs_tol, double rel_tol, double max_step)
      : stepper_(boost::numeric::odeint::make_dense_output(
            abs_tol, rel_tol, max_step, boost::numeric::odeint::runge_kutta_dopri5<State>())) {}

  void Initialize(const State& y0, double t0, double h0) {
    stepper_.initialize(y0, t0, h0);
    between_.resize(y0.size());
  }

  enum class Outcome { kAccepted, kRejectedTooOften };
  Outcome Step(ClosedLoop& loop, double limit) {
    if (stepper_.current_time_step() > limit) {
      stepper_.initialize(stepper_.current_state(), stepper_.current_time(), limit);
    }
    auto system = [&loop](const State& y, State& rate, double t) {
      if (!loop.Rhs(y.data(), rate.data(), t)) std::fill(rate.begin(), rate.end(), 1e30);
    };
    try {
      stepper_.do_step(system);
    } catch (const std::runtime_error&) {
      return Outcome::kRejectedTooOften;
    }
    return Outcome::kAccepted;
  }

  double time() const { return stepper_.current_time(); }
  double previous_time() const { return stepper_.previous_time(); }
  void DenseState(double t, double* out) {
    stepper_.calc_state(t, between_);
    std::copy(between_.begin(), between_.end(), out);
  }

 private:
  decltype(boost::numeric::odeint::make_dense_output(
      1.0, 1.0, 1.0, boost::numeric::odeint::runge_kutta_dopri5<State>())) stepper_;
  State between_;
};

}  // namespace internal

namespace {

// A step shorter than this fraction of the step plan's cap has collapsed (see Run): a millionth.
// The legitimate steps on a circumvent's edge are a few hundredth of its cap.
constexpr double kCollapse = 1e-6;
constexpr int kCollapsedSteps = 64;

/// When the first hit is final (SimulationProblem::first_hit). Until a hit is found, the hit
/// test is asked again each time the samples have doubled since it was last asked (so all its
/// asks cost at most twice one of the whole path), and once more when the box is clear of every
/// obstacle (no hit then: none can come, it is not asked again).
class Settle {
 public:
  explicit Settle(const SimulationProblem& closed_loop) : closed_loop_(closed_loop) {}

  bool Final(HullFromNowOn& hull, const Trajectory& prefix) {
    if (done_ || !closed_loop_.first_hit) return false;
    const auto& obstacles = closed_loop_.obstacles;
    if (!hit_) {
      const bool clear = hull.Clear(obstacles);
      if (!clear && prefix.size() < 2 * asked_at_) return false;
      asked_at_ = prefix.size();
      const std::optional<int> hit = closed_loop_.first_hit(prefix);
      if (!hit) {
        done_ = clear;
        return false;
      }
      hit_box_ = obstacles[static_cast<std::size_t>(*hit)].shape->BoundingBox();
      hit_ = true;
    }
    return hull.ComponentsApart(hit_box_) >= closed_loop_.first_hit_apart;
  }

 private:
  const SimulationProblem& closed_loop_;
  std::size_t asked_at_ = 0;  // the samples there were when the hit test was last asked
  bool hit_ = false;          // an obstacle is hit first; hit_box_ is its bounding box
  Box hit_box_;
  bool done_ = false;         // clear of every obstacle and no hit: there will be none
};

/// Does the simulation's work once Simulate has checked its arguments.
SimulationResult Run(const SimulationProblem& closed_loop, const SimulationOptions& options,
                     const StopCondition& stop) {
  const ControlAffineModel& model = closed_loop.model;
  const AdaptiveFunnel& funnel = closed_loop.funnel;
  const double horizon = closed_loop.horizon;
  SimulationResult result;
  internal::ClosedLoop loop(model, funnel, closed_loop.gain);
  std::vector<double> y;
  // Moved out, not copied: a run that fails late has a long trajectory, and copying it took
  // up to 0.1 s, the stop condition unpolled.
  const auto fail = [&](std::string reason) {
    result.status = SimulationStatus::kFailed;
    result.reason = std::move(reason);
    result.rhs_evaluations = loop.evaluations();
    result.evaluations = loop.all_evaluations();
    return std::move(result);
  };
  if (std::string problem = loop.Initial(closed_loop.x0, &y); !problem.empty()) return fail(problem);
  Trajectory& tr = result.trajectory;
  for (auto* column : {&tr.x, &tr.xdot, &tr.u, &tr.alpha, &tr.lower, &tr.upper}) column->reserve(256);
  tr.t.reserve(256);
  internal::SampleBuffers sample, end;
  if (const char* problem = loop.Sample(y.data(), 0.0)) {
    return fail(std::string(problem) + " at t = 0");
  }
  loop.Capture(&sample);
  internal::ClosedLoop::Append(0.0, sample, &tr);

  const internal::StepPlan plan(funnel, horizon);
  internal::DormandPrince stepper(options.abs_tol, options.rel_tol, options.max_step);
  stepper.Initialize(y, 0.0, std::min(1e-4, plan.CapAt(0.0, options.max_step)));
  std::vector<double> between(y.size());
  const auto describe = [&](const std::string& what, double t) {
    std::ostringstream why;
    why << what << " at t = " << t << " s";
    return why.str();
  };
  // A failure of the law during a squeeze is the squeeze's fault: say so first.
  const auto explain = [&](const std::string& what, double t) {
    std::string squeeze = internal::Squeeze(funnel, t);
    return squeeze.empty() ? describe(what, t) : describe(squeeze + " (" + what + ")", t);
  };
  const Box& space = funnel.reach().state_space();
  const double dense_tolerance =
      options.dense_tolerance * (space.upper - space.lower).maxCoeff();
  const double chord_tolerance =
      options.chord_tolerance * (space.upper - space.lower).maxCoeff();
  Vector midpoint(model.state_size());
  std::vector<double> targets;
  // The stop condition is polled every 32 steps, and every 256 halvings within a step: on
  // a steep circumvent edge one step can take many.
  bool stopped = false;
  long halvings = 0;
  int collapsed = 0;  // accepted steps in a row that collapsed (see below)
  Settle settle(closed_loop);
  // Records samples from the last one up to `goal`, halving each gap until the Hermite
  // midpoint agrees with the stepper's dense output. `end` holds the sample at `goal` when
  // `have_end`. Returns why it could not, or empty (also when the stop condition fired:
  // `stopped` says so, the samples so far kept).
  const auto record_agreeing = [&](double goal, bool have_end) -> std::string {
    const double shortest = 1e-3 * (goal - tr.t.back());
    targets.assign(1, goal);
    while (!targets.empty()) {
      if ((++halvings & 255) == 0 && stop.ShouldStop()) {
        stopped = true;
        return {};
      }
      const double tb = targets.back();
      const double ta = tr.t.back();
      const bool reuse = have_end && tb == goal;
      if (!reuse) {
        stepper.DenseState(tb, between.data());
        if (const char* problem = loop.Sample(between.data(), tb)) return explain(problem, tb);
        loop.Capture(&sample);
      }
      const internal::SampleBuffers& next = reuse ? end : sample;
      if (tb - ta > shortest) {
        // Only the state is compared here: the closed loop without the input's g inverse.
        const double tm = 0.5 * (ta + tb);
        stepper.DenseState(tm, between.data());
        if (const char* problem = loop.Evaluate(between.data(), tm)) return explain(problem, tm);
        midpoint = loop.x();
        // H(½) = (x_a + x_b)/2 + h (ẋ_a − ẋ_b)/8: it must agree with the dense output, and
        // bulge little from the chord, which the hit test and the published path follow.
        const double h = tb - ta;
        double worst = 0.0, bulge = 0.0;
        for (int i : model.constrained()) {
          const double off_chord = 0.125 * h * (tr.xdot.back()[i] - next.xdot[i]);
          const double hermite = 0.5 * (tr.x.back()[i] + next.x[i]) + off_chord;
          worst = std::max(worst, std::abs(hermite - midpoint[i]));
          bulge = std::max(bulge, std::abs(off_chord));
        }
        if (worst > dense_tolerance || bulge > chord_tolerance) {
          targets.push_back(tm);
          continue;
        }
      }
      internal::ClosedLoop::Append(tb, next, &tr);
      targets.pop_back();
    }
    return {};
  };

  while (true) {
    const double t = stepper.time();
    if (t >= horizon - 1e-12) break;
    if ((result.steps & 31) == 0 && stop.ShouldStop()) {
      result.status = SimulationStatus::kStopped;
      result.reason = describe("stopped by the caller's deadline", t);
      break;
    }
    if (result.steps >= options.max_steps) {
      return fail(describe("the integrator needed more than " +
                               std::to_string(options.max_steps) + " steps",
                           t));
    }
    const double cap = plan.CapAt(t, options.max_step);
    const double to_breakpoint = plan.NextBreakpoint(t) - t;
    const double limit = std::min(cap, to_breakpoint);
    if (stepper.Step(loop, limit) != internal::DormandPrince::Outcome::kAccepted) {
      const std::string what = loop.last_problem().empty()
                                   ? std::string("the integrator could not meet its tolerance")
                                   : loop.last_problem();
      return fail(explain(what + ", the step size adjustment failed", t));
    }
    const double t0 = stepper.previous_time();
    // A funnel squeezed shut ahead (circumvents on both sides of one component, active
    // together) closes on the state: the steps collapse far below the step plan's cap and
    // crawl on to the underflow below, tens of thousands of them (77,580 samples within
    // 1.2 ms on one restart of a resized paper-fig, 0.2 s of its synthesis). kCollapsedSteps
    // in a row under kCollapse times the cap, none cut short by a breakpoint, end the run
    // there when a squeeze is active; elsewhere they go on as before.
    const double h = stepper.time() - t0;
    if (h < kCollapse * cap && h < 0.999 * to_breakpoint) {
      if (++collapsed >= kCollapsedSteps) {
        if (std::string squeeze = internal::Squeeze(funnel, t0); !squeeze.empty()) {
          std::ostringstream why;
          why << squeeze << " (the steps collapsed: " << collapsed
              << " in a row shorter than " << kCollapse << " of the step plan's cap, the last "
              << h << " s)";
          return fail(describe(why.str(), t0));
        }
      }
    } else {
      collapsed = 0;
    }
    if (h < 1e-13 * std::max(1.0, stepper.time())) {
      std::string what = "the step size underflowed";
      if (std::string squeeze = internal::Squeeze(funnel, t0); !squeeze.empty()) {
        what = squeeze + " (" + what + ")";
      } else if (const auto* edge = plan.EdgeNear(t0, 1e-6 * std::max(1.0, t0))) {
        std::ostringstream why;
        why << " on the edge of a circumvent with smoothness k = " << edge->smoothness
            << " (its funnel bound moves faster than the closed loop can follow; a larger "
               "/params/circumvent/smoothness softens it)";
        what += why.str();
      } else if (!loop.last_problem().empty()) {
        what += " (" + loop.last_problem() + ")";
      }
      return fail(describe(what, t0));
    }
    const double t1 = std::min(stepper.time(), horizon);
    // The stepper's last evaluation, at the step's end, is the sample there: no second one.
    bool have_end = false;
    if (loop.evaluated_at(stepper.time()) && t1 == stepper.time()) {
      if (const char* problem = loop.FinishSample()) return fail(explain(problem, t1));
      loop.Capture(&end);
      have_end = true;
    }
    // Samples at most sample_step apart, and close enough that the cubic Hermite through them
    // (Trajectory::StateAt, the path the verifier bounds) agrees with the stepper's own
    // dense output at each midpoint within the dense tolerance: where it does not (on the
    // steep edge of a circumvent), the gap is halved.
    const int pieces =
        std::max(1, static_cast<int>(std::ceil((t1 - t0) / options.sample_step - 1e-9)));
    for (int p = 1; p <= pieces && !stopped; ++p) {
      const double tp = p == pieces ? t1 : t0 + (t1 - t0) * p / pieces;
      if (std::string problem = record_agreeing(tp, have_end && p == pieces); !problem.empty()) {
        return fail(problem);
      }
    }
    if (stopped) {
      result.status = SimulationStatus::kStopped;
      result.reason = describe("stopped by the caller's deadline", tr.t.back());
      break;
    }
    ++result.steps;
    if ((options.stop_when_certified || closed_loop.first_hit) && t1 >= funnel.last_active_end()) {
      HullFromNowOn hull(funnel, t1, loop.alpha().data());
      if (hull.holds() && settle.Final(hull, tr)) {
        result.status = SimulationStatus::kSettled;
        break;
      }
      if (options.stop_when_certified && hull.holds() && hull.Inside(closed_loop.target) &&
          hull.Clear(closed_loop.obstacles)) {
        result.status = SimulationStatus::kCertified;
        break;
      }
    }
    if (stepper.time() >= horizon) break;
  }
  result.rhs_evaluations = loop.evaluations();
  result.evaluations = loop.all_evaluations();
  return result;
}

}  // namespace

SimulationResult Simulate(const SimulationProblem& closed_loop, const SimulationOptions& options,
                          const StopCondition& stop) {
  const ControlAffineModel& model = closed_loop.model;
  const AdaptiveFunnel& funnel = closed_loop.funnel;
  if (closed_loop.x0.size() != model.state_size()) {
    throw std::invalid_argument("Simulate: start has size " + std::to_string(closed_loop.x0.size()) +
                                ", the model's state has size " +
                                std::to_string(model.state_size()));
  }
  if (funnel.dimension() != model.constrained_size()) {
    throw std::invalid_argument("Simulate: funnel and model disagree on the constrained size");
  }
  for (const auto& [name, value] :
       {std::pair{"rel_tol", options.rel_tol}, std::pair{"abs_tol", options.abs_tol},
        std::pair{"max_step", options.max_step}, std::pair{"sample_step", options.sample_step},
        std::pair{"dense_tolerance", options.dense_tolerance},
        std::pair{"chord_tolerance", options.chord_tolerance}}) {
    if (!(value > 0.0) || !std::isfinite(value)) {
      throw std::invalid_argument(std::string("Simulate: SimulationOptions::") + name +
                                  " must be a positive finite number");
    }
  }
  if (options.max_steps < 1) {
    throw std::invalid_argument("Simulate: SimulationOptions::max_steps must be at least 1");
  }
  return Run(closed_loop, options, stop);
}

}  // namespace funnelras
