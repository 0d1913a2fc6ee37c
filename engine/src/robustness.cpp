#include "funnelras/robustness.h"

#include <algorithm>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

#include "funnelras/controller.h"
#include "funnelras/simulate.h"
#include "funnelras/splitmix.h"
#include "text.h"

namespace funnelras {
namespace {

// A double uniform in [0, 1) from 53 random bits: the same on every standard library, which
// std::uniform_real_distribution does not promise.
double Uniform01(std::uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * Uniform01(rng());
}

// One standard normal draw for slot `index` of the noise stream (Box–Muller on two
// splitmix64 outputs): the value of an interval depends on its index only, not on the order
// in which the integrator reaches it.
double Normal(std::uint64_t noise_seed, std::uint64_t index) {
  const double u1 = 1.0 - Uniform01(SplitMixSeed(noise_seed, 2 * index));  // (0, 1]
  const double u2 = Uniform01(SplitMixSeed(noise_seed, 2 * index + 1));
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

// The smallest signed distance from the robot's disc to the scenario's obstacles at p, or
// +∞ without obstacles.
double Clearance(const Scenario& scenario, const Vector& p) {
  double clearance = std::numeric_limits<double>::infinity();
  for (const Obstacle& obstacle : scenario.obstacles) {
    clearance = std::min(clearance, obstacle.shape->SignedDistance(p));
  }
  return clearance - scenario.params.robot.radius;
}

// Why the robot's disc at p is not where a start may be (outside X shrunk by the radius,
// touching an obstacle), or empty.
std::string PlaceProblem(const Problem& problem, const Vector& p) {
  if (!problem.arena().state_space.Contains(p)) return "outside the state space";
  if (!(Clearance(problem.scenario(), p) > 0.0)) return "touching an obstacle";
  return {};
}

using State = std::vector<double>;

// The perturbed closed loop in y = [x, α]. Outside the law's domain (the measured state on or
// beyond a funnel bound, ψ + α <= 0) the rate is huge and finite, so the stepper's error
// estimate rejects any step that gets there; `problem_` says which it was.
class PerturbedLoop {
 public:
  PerturbedLoop(const Problem& problem, const AdaptiveFunnel& funnel,
                const Perturbations& perturbations, const PerturbationDraw& draw)
      : model_(problem.model()),
        funnel_(funnel),
        controller_(problem.model(), problem.scenario().params.controller.gain),
        draw_(draw),
        disturbance_(perturbations.disturbance),
        n_(model_.state_size()),
        nc_(model_.constrained_size()),
        na_(funnel.alpha_size()),
        driftless_(model_.driftless()) {
    for (Vector* v : {&x_, &measured_, &noise_, &v_, &f_, &xdot_}) v->setZero(n_);
    for (Vector* v : {&e_hat_, &eps_, &xi_}) v->setZero(nc_);
    u_.setZero(model_.input_size());
    sine_part_ = draw.amplitude.array() * draw.phase.array().cos();
    cosine_part_ = draw.amplitude.array() * draw.phase.array().sin();
    g_.setZero(n_, model_.input_size());
    for (std::vector<double>* v : {&psi_, &psi_dot_, &alpha_, &alpha_dot_}) {
      v->assign(static_cast<std::size_t>(na_), 0.0);
    }
  }

  std::size_t size() const { return static_cast<std::size_t>(n_ + na_); }
  void set_noise(const Vector& noise) {
    noise_ = noise;
    exact_measurement_ = noise_.isZero(0.0);
  }

  // ẏ at (y, t) into dy; false (dy huge) outside the law's domain.
  bool Rhs(const State& y, State& dy, double t) {
    last_time_ = std::numeric_limits<double>::quiet_NaN();
    if (!Evaluate(y, t)) {
      std::fill(dy.begin(), dy.end(), 1e30);
      return false;
    }
    for (int i = 0; i < n_; ++i) dy[static_cast<std::size_t>(i)] = xdot_[i];
    for (int k = 0; k < na_; ++k) {
      dy[static_cast<std::size_t>(n_ + k)] = alpha_dot_[static_cast<std::size_t>(k)];
    }
    last_time_ = t;
    return true;
  }

  // Whether the buffers hold a successful evaluation at t.
  bool evaluated_at(double t) const { return last_time_ == t; }
  const char* problem() const { return problem_; }
  void ClearProblem() {
    problem_ = "";
    problem_component_ = -1;
  }
  int problem_component() const { return problem_component_; }
  const Vector& x() const { return x_; }
  const Vector& measured() const { return measured_; }
  /// u at the point last evaluated.
  const Vector& Input() {
    if (!input_known_) model_.ApplyInverse(measured_, v_, u_);
    input_known_ = true;
    return u_;
  }
  const FunnelPoint& point() const { return point_; }

  bool Evaluate(const State& y, double t) {
    for (int i = 0; i < n_; ++i) x_[i] = y[static_cast<std::size_t>(i)];
    measured_ = x_ + noise_;
    funnel_.Prepare(t, &snapshot_);
    for (int k = 0; k < na_; ++k) {  // eqn:adap
      const auto uk = static_cast<std::size_t>(k);
      funnel_.Psi(snapshot_, k, &psi_[uk], &psi_dot_[uk]);
      alpha_[uk] = y[static_cast<std::size_t>(n_ + k)];
      const double w = psi_[uk] + alpha_[uk];
      if (!(w > 0.0)) return Refuse("ψ + α reached 0: the adaptive law is singular", -1);
      alpha_dot_[uk] = funnel_.Theta(psi_[uk]) / w - funnel_.adaptation().kappa * alpha_[uk];
    }
    funnel_.Evaluate(snapshot_, alpha_.data(), alpha_dot_.data(), &point_);
    const std::vector<int>& constrained = model_.constrained();
    for (int k = 0; k < nc_; ++k) {
      const auto ik = static_cast<Eigen::Index>(k);
      const double gamma_d = point_.upper[ik] - point_.lower[ik];
      if (!(gamma_d > 0.0)) return Refuse("the funnel closed (γ_U <= γ_L)", k);
      const double gamma_s = point_.upper[ik] + point_.lower[ik];
      const double e = 2.0 * (measured_[constrained[static_cast<std::size_t>(k)]] - 0.5 * gamma_s) /
                       gamma_d;  // eqn:e_ras
      if (!(std::abs(e) < 1.0)) return Refuse("the measured state left the funnel", k);
      e_hat_[ik] = e;
      eps_[ik] = std::log((1.0 + e) / (1.0 - e));  // eqn:eps_ras
      xi_[ik] = XiHat(gamma_d, e);
    }
    controller_.VirtualInput(point_, e_hat_, eps_, xi_, v_);
    input_known_ = false;
    if (exact_measurement_) {
      // g û = −g gᵀ (g gᵀ)⁻¹ v = −v exactly (Assumption 1): no g, and u only at the samples.
      xdot_ = -(1.0 + draw_.gain_error) * v_;
    } else {
      Input();
      model_.InputMatrix(x_, g_);
      xdot_.noalias() = (1.0 + draw_.gain_error) * (g_ * u_);
    }
    if (!driftless_) {
      model_.Drift(x_, f_);
      xdot_ += f_;
    }
    if (disturbance_ > 0.0) {
      // sin(k ω t + φ) = sin(k ω t) cos φ + cos(k ω t) sin φ, the harmonics by
      // (s, c)ₖ₊₁ = (sₖ c₁ + cₖ s₁, cₖ c₁ − sₖ s₁).
      const double s1 = std::sin(draw_.frequency * t);
      const double c1 = std::cos(draw_.frequency * t);
      double sk = s1, ck = c1;
      for (int j = 0; j < kDisturbanceTerms; ++j) {
        xdot_ += sk * sine_part_.col(j) + ck * cosine_part_.col(j);
        const double next = sk * c1 + ck * s1;
        ck = ck * c1 - sk * s1;
        sk = next;
      }
    }
    if (!xdot_.allFinite()) return Refuse("the state's rate became non-finite", -1);
    return true;
  }

 private:
  bool Refuse(const char* why, int component) {
    problem_ = why;
    problem_component_ = component;
    return false;
  }

  const ControlAffineModel& model_;
  const AdaptiveFunnel& funnel_;
  FunnelController controller_;
  const PerturbationDraw& draw_;
  double disturbance_;
  int n_, nc_, na_;
  bool driftless_;
  FunnelSnapshot snapshot_;
  FunnelPoint point_;
  Vector x_, measured_, noise_, v_, f_, xdot_, e_hat_, eps_, xi_, u_;
  Eigen::MatrixXd g_;
  Eigen::MatrixXd sine_part_, cosine_part_;  // aᵢₖ cos φᵢₖ, aᵢₖ sin φᵢₖ
  std::vector<double> psi_, psi_dot_, alpha_, alpha_dot_;
  bool exact_measurement_ = true;
  bool input_known_ = false;
  double last_time_ = std::numeric_limits<double>::quiet_NaN();
  const char* problem_ = "";
  int problem_component_ = -1;
};

// The times the integration stops at and restarts from with a small step: every window edge of
// a circumvent (its bump rises or falls within a few k r of it), every change of the held
// noise, and the horizon. Near a window edge the step is also capped at the circumvent's
// k r, so a steep bump is not stepped over.
class Stops {
 public:
  Stops(const AdaptiveFunnel& funnel, double horizon) : horizon_(horizon) {
    for (const Circumvent& c : funnel.circumvents()) {
      const double kr = std::max(c.smoothness * c.radius, 1e-7);
      const double reach = std::min(40.0 * kr, 0.5 * c.radius);
      edges_.push_back({c.active_begin(), c.active_begin() + reach, kr});
      edges_.push_back({c.active_end() - reach, c.active_end(), kr});
    }
    for (double t : funnel.Breakpoints()) {
      if (t > 0.0 && t < horizon) times_.push_back(t);
    }
    times_.push_back(horizon);
  }

  // The first stop after t.
  double Next(double t) const {
    const auto it = std::upper_bound(times_.begin(), times_.end(), t);
    return it == times_.end() ? horizon_ : *it;
  }

  // The largest step allowed at t.
  double Cap(double t, double max_step) const {
    double cap = max_step;
    for (const Edge& e : edges_) {
      if (t >= e.begin && t < e.end) cap = std::min(cap, e.cap);
    }
    return cap;
  }

 private:
  struct Edge {
    double begin, end, cap;
  };
  double horizon_;
  std::vector<double> times_;
  std::vector<Edge> edges_;
};

// What the samples say, as they come.
class Judge {
 public:
  Judge(const Problem& problem, PerturbedRun* run) : problem_(problem), run_(run) {}

  // Records the sample at t; false with the run's failure set when the robot touched an
  // obstacle or left the state space.
  bool Sample(double t, const Vector& x, const Vector& u) {
    const Scenario& scenario = problem_.scenario();
    position_.resize(static_cast<Eigen::Index>(problem_.model().constrained_size()));
    const std::vector<int>& constrained = problem_.model().constrained();
    for (std::size_t k = 0; k < constrained.size(); ++k) {
      position_[static_cast<Eigen::Index>(k)] = x[constrained[k]];
    }
    if (!u.allFinite()) {
      return Fail(RobustFailure::kNumerical,
                  "the input became non-finite at t = " + internal::Short(t, 4) + " s");
    }
    run_->max_abs_input = std::max(run_->max_abs_input, u.cwiseAbs().maxCoeff());
    if (!scenario.obstacles.empty()) {
      const double clearance = Clearance(scenario, position_);
      run_->min_clearance = std::min(run_->min_clearance.value_or(clearance), clearance);
      if (!(clearance > 0.0)) {
        return Fail(RobustFailure::kCollision,
                    "the robot touched an obstacle at t = " + internal::Short(t, 4) + " s");
      }
    }
    if (!problem_.arena().state_space.Contains(position_)) {
      return Fail(RobustFailure::kLeftStateSpace,
                  "the robot left the state space at t = " + internal::Short(t, 4) + " s");
    }
    if (scenario.target.box.Contains(position_)) {
      if (!in_target_since_) in_target_since_ = t;
    } else {
      in_target_since_.reset();
    }
    return true;
  }

  bool Fail(RobustFailure failure, std::string reason) {
    run_->failure = failure;
    run_->reason = std::move(reason);
    return false;
  }

  // Ends a run that reached the horizon or was certified at `end`.
  void Finish(double end) {
    run_->end_time = end;
    run_->reach_time = in_target_since_;
    if (!in_target_since_) {
      Fail(RobustFailure::kNotInTarget,
           "not in the target at the horizon (t = " + internal::Short(end, 4) + " s)");
      return;
    }
    run_->success = true;
  }

 private:
  const Problem& problem_;
  PerturbedRun* run_;
  Vector position_;
  std::optional<double> in_target_since_;
};

}  // namespace

const char* ToString(RobustFailure failure) {
  switch (failure) {
    case RobustFailure::kNone:
      return "none";
    case RobustFailure::kStart:
      return "start";
    case RobustFailure::kLeftFunnel:
      return "left_funnel";
    case RobustFailure::kCollision:
      return "collision";
    case RobustFailure::kLeftStateSpace:
      return "left_state_space";
    case RobustFailure::kNotInTarget:
      return "not_in_target";
    case RobustFailure::kNumerical:
      return "numerical";
    case RobustFailure::kStopped:
      return "stopped";
  }
  return "unknown";
}

std::string PerturbationProblem(const Perturbations& p) {
  for (const auto& [name, value] :
       {std::pair{"disturbance", p.disturbance}, std::pair{"noise", p.noise},
        std::pair{"gain_error", p.gain_error}, std::pair{"start_error", p.start_error}}) {
    if (!(value >= 0.0) || !std::isfinite(value)) {
      return std::string(name) + ": needs a finite number >= 0, got " + internal::Short(value);
    }
  }
  if (!(p.gain_error < 1.0)) {
    return "gain_error: needs E < 1 (at e = -1 the plant has no input), got " +
           internal::Short(p.gain_error);
  }
  if (!(p.noise_hold > 0.0) || !std::isfinite(p.noise_hold)) {
    return "noise_hold: needs a positive finite time, got " + internal::Short(p.noise_hold);
  }
  return {};
}

std::uint64_t RunSeed(std::uint64_t seed, std::size_t start, std::size_t run) {
  return SplitMix64(SplitMix64(SplitMix64(seed) ^ static_cast<std::uint64_t>(start)) ^
                    static_cast<std::uint64_t>(run));
}

PerturbationDraw DrawPerturbation(const Problem& problem, const Vector& nominal,
                                  const Perturbations& perturbations, std::uint64_t seed) {
  const int n = problem.model().state_size();
  if (nominal.size() != n) {
    throw std::invalid_argument("DrawPerturbation: the start has size " +
                                std::to_string(nominal.size()) + ", the model's state " +
                                std::to_string(n));
  }
  if (const std::string why = PerturbationProblem(perturbations); !why.empty()) {
    throw std::invalid_argument("DrawPerturbation: " + why);
  }
  std::mt19937_64 rng(seed);
  PerturbationDraw draw;
  draw.seed = seed;
  draw.gain_error = Uniform(rng, -perturbations.gain_error, perturbations.gain_error);
  draw.amplitude.resize(n, kDisturbanceTerms);
  draw.frequency =
      Uniform(rng, kDisturbanceMinFrequency, kDisturbanceMaxFrequency / kDisturbanceTerms);
  draw.phase.resize(n, kDisturbanceTerms);
  for (int i = 0; i < n; ++i) {
    double sum = 0.0;
    for (int j = 0; j < kDisturbanceTerms; ++j) {
      draw.amplitude(i, j) = 1.0 - Uniform01(rng());  // (0, 1]: the sum is never 0
      sum += draw.amplitude(i, j);
      draw.phase(i, j) = Uniform(rng, 0.0, 2.0 * std::numbers::pi);
    }
    draw.amplitude.row(i) *= perturbations.disturbance / sum;
  }
  draw.noise_seed = rng();
  draw.start = nominal;
  if (!(perturbations.start_error > 0.0)) return draw;
  const std::vector<int>& constrained = problem.model().constrained();
  Vector position(static_cast<Eigen::Index>(constrained.size()));
  std::string why;
  for (int attempt = 0; attempt < kStartDraws; ++attempt) {
    for (std::size_t k = 0; k < constrained.size(); ++k) {
      const double centre = nominal[constrained[k]];
      position[static_cast<Eigen::Index>(k)] = Uniform(
          rng, centre - perturbations.start_error, centre + perturbations.start_error);
    }
    why = PlaceProblem(problem, position);
    if (why.empty()) {
      for (std::size_t k = 0; k < constrained.size(); ++k) {
        draw.start[constrained[k]] = position[static_cast<Eigen::Index>(k)];
      }
      return draw;
    }
  }
  draw.start_problem = "no usable start within " + internal::Short(perturbations.start_error) +
                       " of the nominal one in " + std::to_string(kStartDraws) +
                       " draws (the last " + why + ")";
  return draw;
}

PerturbedRun SimulatePerturbed(const Problem& problem, const AdaptiveFunnel& funnel,
                               const Perturbations& perturbations, const PerturbationDraw& draw,
                               const PerturbedOptions& options, const StopCondition& stop) {
  const ControlAffineModel& model = problem.model();
  const int n = model.state_size();
  if (draw.start.size() != n || draw.amplitude.rows() != n ||
      funnel.dimension() != model.constrained_size()) {
    throw std::invalid_argument(
        "SimulatePerturbed: the draw, the funnel and the model disagree on sizes");
  }
  if (const std::string why = PerturbationProblem(perturbations); !why.empty()) {
    throw std::invalid_argument("SimulatePerturbed: " + why);
  }
  if (!(options.rel_tol > 0.0) || !(options.abs_tol > 0.0) || !(options.max_step > 0.0) ||
      options.max_steps < 1) {
    throw std::invalid_argument("SimulatePerturbed: PerturbedOptions must be positive");
  }
  PerturbedRun run;
  if (options.keep_trajectory) run.trajectory.emplace();
  Judge judge(problem, &run);
  if (!draw.start_problem.empty()) {
    judge.Fail(RobustFailure::kStart, draw.start_problem);
    return run;
  }
  const double horizon = problem.scenario().params.algorithm.horizon;
  const double hold = perturbations.noise_hold;
  const bool noisy = perturbations.noise > 0.0;
  const bool certifiable = options.stop_when_certified && !noisy;
  PerturbedLoop loop(problem, funnel, perturbations, draw);
  Vector noise = Vector::Zero(n);
  long interval = -1;  // the noise interval in force
  const auto set_noise = [&](double t) {
    const long now = static_cast<long>(std::floor(t / hold + 1e-9));
    if (!noisy || now == interval) return;
    interval = now;
    for (int i = 0; i < n; ++i) {
      noise[i] = perturbations.noise *
                 Normal(draw.noise_seed, static_cast<std::uint64_t>(interval) *
                                             static_cast<std::uint64_t>(n) +
                                         static_cast<std::uint64_t>(i));
    }
    loop.set_noise(noise);
  };
  const auto where = [&](double t) {
    std::string at = " at t = " + internal::Short(t, 4) + " s";
    if (loop.problem_component() >= 0) at = " on " + internal::ComponentName(loop.problem_component()) + at;
    return at;
  };
  const auto record = [&](double t) {
    if (run.trajectory) {
      PerturbedTrajectory& tr = *run.trajectory;
      tr.t.push_back(t);
      tr.x.push_back(loop.x());
      tr.measured.push_back(loop.measured());
      tr.u.push_back(loop.Input());
      tr.lower.push_back(loop.point().lower);
      tr.upper.push_back(loop.point().upper);
    }
    return judge.Sample(t, loop.x(), loop.Input());
  };
  const auto left_funnel = [&](double t) {
    run.end_time = t;
    judge.Fail(RobustFailure::kLeftFunnel,
               std::string(loop.problem()) + " (the controller is undefined there)" + where(t));
    return run;
  };

  State y(loop.size(), 0.0), dydt(loop.size()), next(loop.size()), next_dydt(loop.size());
  for (int i = 0; i < n; ++i) y[static_cast<std::size_t>(i)] = draw.start[i];
  set_noise(0.0);
  const auto system = [&loop](const State& state, State& rate, double t) {
    loop.Rhs(state, rate, t);
  };
  if (!loop.Rhs(y, dydt, 0.0)) return left_funnel(0.0);
  if (!record(0.0)) return run;

  namespace odeint = boost::numeric::odeint;
  auto stepper = odeint::make_controlled(options.abs_tol, options.rel_tol,
                                         odeint::runge_kutta_dopri5<State>());
  const Stops stops(funnel, horizon);
  double t = 0.0;
  double dt = std::min(1e-4, options.max_step);
  int rejected = 0;  // in a row
  while (t < horizon) {
    if ((run.steps & 63) == 0 && stop.ShouldStop()) {
      run.end_time = t;
      judge.Fail(RobustFailure::kStopped, "stopped by the caller" + where(t));
      return run;
    }
    if (run.steps >= options.max_steps) {
      run.end_time = t;
      judge.Fail(RobustFailure::kNumerical,
                 "the integrator needed more than " + std::to_string(options.max_steps) +
                     " steps (the closed loop is too stiff to follow)" + where(t));
      return run;
    }
    const double edge = stops.Next(t);
    const double until =
        noisy ? std::min(edge, (static_cast<double>(interval) + 1.0) * hold) : edge;
    double trial = std::min({dt, until - t, stops.Cap(t, options.max_step)});
    const bool to_stop = trial == until - t;
    loop.ClearProblem();
    if (stepper.try_step(system, y, dydt, t, next, next_dydt, trial) == odeint::fail) {
      dt = trial;
      if (++rejected > 200 || dt < 1e-13 * std::max(1.0, t)) {
        if (loop.problem()[0] != '\0') return left_funnel(t);
        run.end_time = t;
        judge.Fail(RobustFailure::kNumerical,
                   "the integrator could not meet its tolerance" + where(t));
        return run;
      }
      continue;
    }
    rejected = 0;
    ++run.steps;
    // A step that reaches the stop ends on it, with no round-off sliver before it; one cut
    // short by the stop keeps the step size it had, not the sliver's.
    const bool reached = to_stop || t >= until;
    if (reached) t = until;
    dt = reached ? std::max(dt, trial) : trial;
    y.swap(next);
    dydt.swap(next_dydt);
    // The stepper's last evaluation is at the step's end (the FSAL stage): the sample there.
    if (!loop.evaluated_at(t) && !loop.Evaluate(y, t)) return left_funnel(t);
    if (!record(t)) {
      run.end_time = t;
      return run;
    }
    if (certifiable && Certify(funnel, t, y.data() + n, problem.arena().target.box,
                               problem.arena().obstacles)) {
      run.certified = true;
      judge.Finish(t);
      return run;
    }
    if (reached && t < horizon) {
      // A new piece: the noise may have jumped (the rate with it), a circumvent window begun
      // or ended (its bump rises or falls steeply right there: start small).
      set_noise(t);
      if (!loop.Rhs(y, dydt, t)) return left_funnel(t);
      if (until == edge) dt = std::min(dt, 1e-4);
    }
  }
  judge.Finish(horizon);
  return run;
}

}  // namespace funnelras
