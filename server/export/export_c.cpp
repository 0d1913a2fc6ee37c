// The C99 header of one run's controller. The law is the engine's, operation for operation
// (engine/src/funnel.cpp, engine/src/controller.cpp, ControlAffineModel::ApplyInverse), so in
// double precision the header's u and funnel bounds agree with the engine's to rounding; the
// data are written with 17 significant digits, which a double reads back exactly.

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "funnelras/export.h"
#include "funnelras/leg_scenario.h"
#include "funnelras/version.h"

namespace funnelras::exporter {
namespace {

// A C floating literal of `value` that a double reads back exactly: always with a '.' or an
// exponent, so the header's R(x) macro can paste an 'f' on it for float builds.
std::string Literal(double value) {
  if (!std::isfinite(value)) throw std::invalid_argument("export: a non-finite number");
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  std::string text = buffer;
  if (text.find_first_of(".eE") == std::string::npos) text += ".0";
  return text;
}

// "R(…)" for the header's literal macro.
std::string Real(const std::string& macro, double value) {
  return macro + "R(" + Literal(value) + ")";
}

std::string Upper(const std::string& text) {
  std::string out = text;
  for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

void ReplaceAll(std::string* text, const std::string& from, const std::string& to) {
  for (std::size_t at = text->find(from); at != std::string::npos; at = text->find(from, at)) {
    text->replace(at, from.size(), to);
    at += to.size();
  }
}

// Keeps a comment a comment: no "*/" from a name or a reason can end it early.
std::string CommentSafe(std::string text) {
  ReplaceAll(&text, "*/", "* /");
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return text;
}

// The header's fixed code. @p@ is the prefix, @P@ its upper case (macros). The law follows
// the engine operation for operation; comments name the engine's function each part mirrors.
constexpr const char* kCode = R"C(
/* ---- Numbers --------------------------------------------------------------------------- */

#if defined(FUNNELRAS_FLOAT32) || defined(@P@FLOAT32)
typedef float @p@real;
#define @P@R(x) x##f
#define @P@EXP expf
#define @P@LOG logf
#define @P@SQRT sqrtf
#define @P@CBRT cbrtf
#define @P@SIN sinf
#define @P@COS cosf
#define @P@FABS fabsf
#ifndef @P@STEP_TOL
#define @P@STEP_TOL 1e-6f
#endif
#else
typedef double @p@real;
#define @P@R(x) x
#define @P@EXP exp
#define @P@LOG log
#define @P@SQRT sqrt
#define @P@CBRT cbrt
#define @P@SIN sin
#define @P@COS cos
#define @P@FABS fabs
#ifndef @P@STEP_TOL
#define @P@STEP_TOL 1e-12
#endif
#endif
#ifndef @P@MAX_SUBSTEPS
#define @P@MAX_SUBSTEPS 1000000L
#endif

/* Status codes. */
#define @P@OK 0
#define @P@OUTSIDE 1  /* control: x is not strictly inside the funnel (u left as it was) */
#define @P@SINGULAR 2 /* ψ + α <= 0: the adaptive law (eqn:adap) is singular */
#define @P@SUBSTEPS 3 /* step: @P@STEP_TOL not met within @P@MAX_SUBSTEPS; α advanced anyway */

/* The controller's state: α, one per (component, bound) that a circumvent drives. */
typedef struct {
  @p@real alpha[@P@ALPHA_SLOTS];
  @p@real h; /* step(): the internal step it last used (0: none yet); leave it to step() */
} @p@state;

/* A circumvent function β (eqn:bump1 lower side, eqn:bump2 upper side, Erratum 2):
 * β(t) = base ± height·exp(−k (t − center)² / (radius² − (t − center)²)) on
 * |t − center| < radius, base elsewhere. side 0 raises the lower bound, 1 lowers the upper. */
typedef struct {
  int dim;
  int side;
  @p@real center, radius, height, base, smoothness;
} @p@circumvent;

@DATA@
/* ---- The funnel ------------------------------------------------------------------------ */

/* smax (sign +1) or smin (sign −1) of v[0..n) as a stable log-sum-exp, with its rate
 * (SmoothMax / SmoothMin in engine/src/funnel.cpp). */
static inline void @p@smooth_(int n, const @p@real *v, const @p@real *d, @p@real sign,
                              @p@real *value, @p@real *rate) {
  @p@real top, sum = @P@R(0.0), weighted = @P@R(0.0);
  int j;
  if (n == 1) {
    *value = v[0];
    *rate = d[0];
    return;
  }
  top = sign * v[0];
  for (j = 1; j < n; ++j) {
    if (sign * v[j] > top) top = sign * v[j];
  }
  for (j = 0; j < n; ++j) {
    const @p@real w = @P@EXP(@p@nu * (sign * v[j] - top));
    sum += w;
    weighted += w * (sign * d[j]);
  }
  *value = sign * (top + @P@LOG(sum) / @p@nu);
  *rate = sign * (weighted / sum);
}

/* ρ_L, ρ_U and their rates (ReachFunnel::AllBounds), every β and β̇ (Circumvent::Evaluate)
 * and ψ of every α (AdaptiveFunnel::Psi) at t. */
static inline void @p@prepare_(@p@real t, @p@real *rl, @p@real *ru, @p@real *rld,
                               @p@real *rud, @p@real *beta, @p@real *beta_dot, @p@real *psi) {
  const @p@real decay = @P@EXP(-@p@decay * t);
  const @p@real r = (@p@rho0 - @p@rho_inf) * decay + @p@rho_inf;
  const @p@real r_dot = -@p@decay * (@p@rho0 - @p@rho_inf) * decay;
  int i, j, k;
  for (i = 0; i < @P@CONSTRAINED_SIZE; ++i) {
    const @p@real cl = @p@eta[i] - @p@space_lower[i];
    const @p@real cu = @p@space_upper[i] - @p@eta[i];
    rl[i] = -cl * r + @p@eta[i];
    ru[i] = cu * r + @p@eta[i];
    rld[i] = -cl * r_dot;
    rud[i] = cu * r_dot;
  }
  for (j = 0; j < @P@CIRCUMVENT_COUNT; ++j) {
    const @p@circumvent *c = &@p@circumvents[j];
    const @p@real s = t - c->center;
    const @p@real q = c->radius * c->radius - s * s;
    if (q <= @P@R(0.0)) {
      beta[j] = c->base;
      beta_dot[j] = @P@R(0.0);
    } else {
      const @p@real bump = c->height * @P@EXP(-c->smoothness * s * s / q);
      const @p@real bump_dot =
          bump * (-@P@R(2.0) * c->smoothness * s * c->radius * c->radius / (q * q));
      const @p@real sign = c->side == 0 ? @P@R(1.0) : @P@R(-1.0);
      beta[j] = c->base + sign * bump;
      beta_dot[j] = sign * bump_dot;
    }
  }
  for (k = 0; k < @P@ALPHA_SIZE; ++k) {
    const int dim = @p@slot_dim[k];
    const int upper = @p@slot_bound[k]; /* 1: α raises γ_U, driven by the lower-side β */
    int first = 1;
    @p@real extreme = @P@R(0.0);
    for (j = 0; j < @P@CIRCUMVENT_COUNT; ++j) {
      if (@p@circumvents[j].dim != dim || @p@circumvents[j].side != (upper ? 0 : 1)) continue;
      if (first || (upper ? beta[j] > extreme : beta[j] < extreme)) extreme = beta[j];
      first = 0;
    }
    /* ψ = ρ_U − max β_lower − μ, or ψ = min β_upper − ρ_L − μ */
    psi[k] = upper ? ru[dim] - extreme - @p@mu : extreme - rl[dim] - @p@mu;
  }
}

/* θ = θ_o (1 − tanh(s ψ)) = θ_o · 2 / (1 + e^{2 s ψ}) (AdaptiveFunnel::Theta, Erratum 6). */
static inline @p@real @p@theta_(@p@real psi) {
  return @p@theta0 * @P@R(2.0) / (@P@R(1.0) + @P@EXP(@P@R(2.0) * @p@sign_sharpness * psi));
}

/* α̇ = θ / (ψ + α) − κ α of every α (eqn:adap, AdaptiveFunnel::AlphaRate). Returns
 * @P@SINGULAR, with α̇ = 0 where ψ + α <= 0, else @P@OK. */
static inline int @p@rates_(const @p@real *psi, const @p@real *alpha, @p@real *alpha_dot) {
  int k, status = @P@OK;
  for (k = 0; k < @P@ALPHA_SIZE; ++k) {
    const @p@real w = psi[k] + alpha[k];
    if (!(w > @P@R(0.0))) {
      status = @P@SINGULAR;
      alpha_dot[k] = @P@R(0.0);
    } else {
      alpha_dot[k] = @p@theta_(psi[k]) / w - @p@kappa * alpha[k];
    }
  }
  return status;
}

/* γ_L, γ_U, their rates and α̇ at t for α (AdaptiveFunnel::Evaluate with eqn:adap's α̇).
 * Returns @P@SINGULAR (the rates then count α̇ as 0) when some ψ + α <= 0. */
static inline int @p@evaluate_(const @p@real *alpha, @p@real t, @p@real *lower,
                               @p@real *upper, @p@real *lower_dot, @p@real *upper_dot,
                               @p@real *alpha_dot) {
  @p@real rl[@P@CONSTRAINED_SIZE], ru[@P@CONSTRAINED_SIZE];
  @p@real rld[@P@CONSTRAINED_SIZE], rud[@P@CONSTRAINED_SIZE];
  @p@real beta[@P@CIRCUMVENT_SLOTS], beta_dot[@P@CIRCUMVENT_SLOTS], psi[@P@ALPHA_SLOTS];
  @p@real v[@P@CIRCUMVENT_SLOTS + 1], d[@P@CIRCUMVENT_SLOTS + 1];
  int status, i, j, n;
  @p@prepare_(t, rl, ru, rld, rud, beta, beta_dot, psi);
  status = @p@rates_(psi, alpha, alpha_dot);
  for (i = 0; i < @P@CONSTRAINED_SIZE; ++i) {
    /* γ_L = smax(ρ_L, β_lower…) − α_L */
    v[0] = rl[i];
    d[0] = rld[i];
    n = 1;
    for (j = 0; j < @P@CIRCUMVENT_COUNT; ++j) {
      if (@p@circumvents[j].dim == i && @p@circumvents[j].side == 0) {
        v[n] = beta[j];
        d[n] = beta_dot[j];
        ++n;
      }
    }
    @p@smooth_(n, v, d, @P@R(1.0), &lower[i], &lower_dot[i]);
    if (@p@slot_lower[i] >= 0) {
      lower[i] -= alpha[@p@slot_lower[i]];
      lower_dot[i] -= alpha_dot[@p@slot_lower[i]];
    }
    /* γ_U = smin(ρ_U, β_upper…) + α_U */
    v[0] = ru[i];
    d[0] = rud[i];
    n = 1;
    for (j = 0; j < @P@CIRCUMVENT_COUNT; ++j) {
      if (@p@circumvents[j].dim == i && @p@circumvents[j].side == 1) {
        v[n] = beta[j];
        d[n] = beta_dot[j];
        ++n;
      }
    }
    @p@smooth_(n, v, d, @P@R(-1.0), &upper[i], &upper_dot[i]);
    if (@p@slot_upper[i] >= 0) {
      upper[i] += alpha[@p@slot_upper[i]];
      upper_dot[i] += alpha_dot[@p@slot_upper[i]];
    }
  }
  return status;
}

/* ---- The input map u = −g(x)ᵀ (g(x) g(x)ᵀ)⁻¹ v ----------------------------------------- */

#ifdef @P@USER_INVERSE
/* Your model's input map, defined in one of your C files (see the comment at the top). */
void @p@user_inverse(const @p@real *x, const @p@real *v, @p@real *u);
#endif

static inline void @p@apply_inverse(const @p@real *x, const @p@real *v, @p@real *u) {
#ifdef @P@USER_INVERSE
  @p@user_inverse(x, v, u);
#else
@INVERSE@
#endif
}

/* ---- The API --------------------------------------------------------------------------- */

/* α(0) = 0. */
static inline void @p@init(@p@state *state) {
  int k;
  for (k = 0; k < @P@ALPHA_SLOTS; ++k) state->alpha[k] = @P@R(0.0);
  state->h = @P@R(0.0);
}

/* The funnel bounds γ_L, γ_U of the constrained components (@p@constrained) at t, for
 * monitoring. Returns @P@OK, or @P@SINGULAR when the adaptive law is singular at (t, α). */
static inline int @p@funnel(const @p@state *state, @p@real t, @p@real *lower, @p@real *upper) {
  @p@real lower_dot[@P@CONSTRAINED_SIZE], upper_dot[@P@CONSTRAINED_SIZE];
  @p@real alpha_dot[@P@ALPHA_SLOTS];
  return @p@evaluate_(state->alpha, t, lower, upper, lower_dot, upper_dot, alpha_dot);
}

/* α̇ at (t, α) (eqn:adap), for a caller that integrates α itself. Returns @P@OK or
 * @P@SINGULAR. */
static inline int @p@alpha_rate(@p@real t, const @p@real *alpha, @p@real *alpha_dot) {
  @p@real rl[@P@CONSTRAINED_SIZE], ru[@P@CONSTRAINED_SIZE];
  @p@real rld[@P@CONSTRAINED_SIZE], rud[@P@CONSTRAINED_SIZE];
  @p@real beta[@P@CIRCUMVENT_SLOTS], beta_dot[@P@CIRCUMVENT_SLOTS], psi[@P@ALPHA_SLOTS];
  @p@prepare_(t, rl, ru, rld, rud, beta, beta_dot, psi);
  return @p@rates_(psi, alpha, alpha_dot);
}

/* u(x, t) of eqn:Control_ras with the elementwise ξ̂ (Erratum 1):
 *   ê = 2 (x_i − γ_s/2) / γ_d, ε̂ = ln((1 + ê)/(1 − ê)), ξ̂ = 4 / (γ_d (1 − ê²)),
 *   v_i = k̂ ξ̂ ε̂ − ½ γ̇_d ê on the constrained components, 0 elsewhere, u = −gᵀ (g gᵀ)⁻¹ v.
 * x has @P@STATE_SIZE entries, u @P@INPUT_SIZE. Returns @P@OK; @P@OUTSIDE (u untouched) when
 * x is not strictly inside the funnel; @P@SINGULAR (u untouched) when ψ + α <= 0. */
static inline int @p@control(const @p@state *state, @p@real t, const @p@real *x, @p@real *u) {
  @p@real lower[@P@CONSTRAINED_SIZE], upper[@P@CONSTRAINED_SIZE];
  @p@real lower_dot[@P@CONSTRAINED_SIZE], upper_dot[@P@CONSTRAINED_SIZE];
  @p@real alpha_dot[@P@ALPHA_SLOTS], v[@P@STATE_SIZE];
  int i, k;
  if (@p@evaluate_(state->alpha, t, lower, upper, lower_dot, upper_dot, alpha_dot) != @P@OK) {
    return @P@SINGULAR;
  }
  for (i = 0; i < @P@STATE_SIZE; ++i) v[i] = @P@R(0.0);
  for (k = 0; k < @P@CONSTRAINED_SIZE; ++k) {
    const @p@real gamma_d = upper[k] - lower[k];
    const @p@real gamma_s = upper[k] + lower[k];
    const @p@real e = @P@R(2.0) * (x[@p@constrained[k]] - @P@R(0.5) * gamma_s) / gamma_d;
    @p@real eps, xi;
    if (!(gamma_d > @P@R(0.0)) || !(@P@FABS(e) < @P@R(1.0))) return @P@OUTSIDE;
    eps = @P@LOG((@P@R(1.0) + e) / (@P@R(1.0) - e));
    xi = @P@R(4.0) / (gamma_d * (@P@R(1.0) - e * e));
    v[@p@constrained[k]] =
        @p@gain * xi * eps - @P@R(0.5) * (upper_dot[k] - lower_dot[k]) * e;
  }
  @p@apply_inverse(x, v, u);
  return @P@OK;
}

/* For run-time safety monitors: 0 when x is strictly inside the funnel at t (control() would
 * answer), k + 1 when constrained component k (x[@p@constrained[k]]) is on or outside its
 * bounds, −1 when the adaptive law is singular at (t, α). */
static inline int @p@funnel_violated(const @p@state *state, @p@real t, const @p@real *x) {
  @p@real lower[@P@CONSTRAINED_SIZE], upper[@P@CONSTRAINED_SIZE];
  @p@real lower_dot[@P@CONSTRAINED_SIZE], upper_dot[@P@CONSTRAINED_SIZE];
  @p@real alpha_dot[@P@ALPHA_SLOTS];
  int k;
  if (@p@evaluate_(state->alpha, t, lower, upper, lower_dot, upper_dot, alpha_dot) != @P@OK) {
    return -1;
  }
  for (k = 0; k < @P@CONSTRAINED_SIZE; ++k) {
    const @p@real gamma_d = upper[k] - lower[k];
    const @p@real e =
        @P@R(2.0) * (x[@p@constrained[k]] - @P@R(0.5) * (upper[k] + lower[k])) / gamma_d;
    if (!(gamma_d > @P@R(0.0)) || !(@P@FABS(e) < @P@R(1.0))) return k + 1;
  }
  return 0;
}

/* One implicit stage a = c + h·(θ/(ψ + a) − κ a) at time t, solved exactly: with w = ψ + a,
 * (1 + hκ) w² − ((1 + hκ) ψ + c) w − hθ = 0, whose positive root keeps ψ + α > 0. */
static inline void @p@stage_(@p@real t, @p@real h, const @p@real *c, @p@real *a) {
  @p@real rl[@P@CONSTRAINED_SIZE], ru[@P@CONSTRAINED_SIZE];
  @p@real rld[@P@CONSTRAINED_SIZE], rud[@P@CONSTRAINED_SIZE];
  @p@real beta[@P@CIRCUMVENT_SLOTS], beta_dot[@P@CIRCUMVENT_SLOTS], psi[@P@ALPHA_SLOTS];
  int k;
  @p@prepare_(t, rl, ru, rld, rud, beta, beta_dot, psi);
  for (k = 0; k < @P@ALPHA_SIZE; ++k) {
    const @p@real a2 = @P@R(1.0) + h * @p@kappa;
    const @p@real b = a2 * psi[k] + c[k];
    const @p@real ht = h * @p@theta_(psi[k]);
    const @p@real root = @P@SQRT(b * b + @P@R(4.0) * a2 * ht);
    const @p@real w = b >= @P@R(0.0) ? (b + root) / (@P@R(2.0) * a2)
                                     : @P@R(2.0) * ht / (root - b);
    a[k] = w - psi[k];
  }
}

/* One TR-BDF2 step (a trapezoidal stage to t + γh, then BDF2 to t + h, γ = 2 − √2): second
 * order and L-stable, so the stiff rise of α on a circumvent's edge needs no tiny steps for
 * stability, only for accuracy. */
static inline int @p@trbdf2_(@p@real t, @p@real h, const @p@real *a0, @p@real *a1) {
  const @p@real g = @P@R(0.58578643762690495); /* 2 − √2 */
  @p@real f0[@P@ALPHA_SLOTS], c[@P@ALPHA_SLOTS], ag[@P@ALPHA_SLOTS];
  int k;
  if (@p@alpha_rate(t, a0, f0) != @P@OK) return @P@SINGULAR;
  for (k = 0; k < @P@ALPHA_SIZE; ++k) c[k] = a0[k] + @P@R(0.5) * g * h * f0[k];
  @p@stage_(t + g * h, @P@R(0.5) * g * h, c, ag);
  for (k = 0; k < @P@ALPHA_SIZE; ++k) {
    c[k] = (ag[k] - (@P@R(1.0) - g) * (@P@R(1.0) - g) * a0[k]) / (g * (@P@R(2.0) - g));
  }
  @p@stage_(t + h, (@P@R(1.0) - g) / (@P@R(2.0) - g) * h, c, a1);
  return @P@OK;
}

/* Advances α from t to t + dt (eqn:adap; α does not depend on x, which is accepted for a
 * uniform call and not read). Adaptive TR-BDF2 with step doubling: each internal step's
 * error estimate is at most @P@STEP_TOL (1 + |α|). Returns @P@OK, @P@SINGULAR (α untouched)
 * when ψ + α <= 0 at t, or @P@SUBSTEPS when the tolerance could not be met within
 * @P@MAX_SUBSTEPS internal steps (the rest is then one step: α is valid, less accurate). */
static inline int @p@step(@p@state *state, @p@real t, const @p@real *x, @p@real dt) {
  const @p@real end = t + dt;
  @p@real tau = t, h, a[@P@ALPHA_SLOTS], full[@P@ALPHA_SLOTS];
  @p@real half[@P@ALPHA_SLOTS], two[@P@ALPHA_SLOTS];
  long count = 0;
  int k, status = @P@OK;
  (void)x;
  if (!(dt > @P@R(0.0)) || @P@ALPHA_SIZE == 0) return @P@OK;
  for (k = 0; k < @P@ALPHA_SLOTS; ++k) a[k] = state->alpha[k];
  h = state->h > @P@R(0.0) && state->h < dt ? state->h : dt;
  while (tau < end) {
    @p@real error = @P@R(0.0), factor;
    const int last = h >= (end - tau) * @P@R(0.999999);
    if (last) h = end - tau;
    if (++count > @P@MAX_SUBSTEPS) {
      if (@p@trbdf2_(tau, end - tau, a, two) != @P@OK) return @P@SINGULAR;
      for (k = 0; k < @P@ALPHA_SIZE; ++k) a[k] = two[k];
      status = @P@SUBSTEPS;
      break;
    }
    if (@p@trbdf2_(tau, h, a, full) != @P@OK) return @P@SINGULAR;
    if (@p@trbdf2_(tau, @P@R(0.5) * h, a, half) != @P@OK) return @P@SINGULAR;
    if (@p@trbdf2_(tau + @P@R(0.5) * h, @P@R(0.5) * h, half, two) != @P@OK) return @P@SINGULAR;
    for (k = 0; k < @P@ALPHA_SIZE; ++k) {
      const @p@real e = @P@FABS(two[k] - full[k]) / (@P@R(3.0) * (@P@R(1.0) + @P@FABS(two[k])));
      if (e > error) error = e;
    }
    factor = error > @P@R(0.0) ? @P@R(0.9) * @P@CBRT(@P@STEP_TOL / error) : @P@R(4.0);
    if (factor > @P@R(4.0)) factor = @P@R(4.0);
    if (factor < @P@R(0.2)) factor = @P@R(0.2);
    if (error <= @P@STEP_TOL || tau + @P@R(0.5) * h <= tau) { /* accepted (or h underflowed) */
      for (k = 0; k < @P@ALPHA_SIZE; ++k) a[k] = two[k];
      tau = last ? end : tau + h;
      if (!last || factor < @P@R(1.0)) state->h = h * factor;
    }
    h *= factor;
  }
  for (k = 0; k < @P@ALPHA_SIZE; ++k) state->alpha[k] = a[k];
  return status;
}
)C";

std::string Inverse(const ControlAffineModel& model, const std::string& p, const std::string& P) {
  std::ostringstream out;
  const std::string kind = model.kind();
  if (kind == "omnidirectional" || kind == "omnidirectional_current") {
    out << "  /* " << kind << ": g gᵀ = I for every θ, so u = −gᵀ v (the drift is not used). */\n"
        << "  const " << p << "real c = " << P << "COS(x[2]), s = " << P << "SIN(x[2]);\n"
        << "  u[0] = -(c * v[0] + s * v[1]);\n"
        << "  u[1] = -(s * v[0] - c * v[1]);\n"
        << "  u[2] = -v[2];\n";
  } else if (kind == "single_integrator") {
    out << "  /* single_integrator: g = I, so u = −v. */\n"
        << "  int i;\n"
        << "  (void)x;\n"
        << "  for (i = 0; i < " << P << "STATE_SIZE; ++i) u[i] = -v[i];\n";
  } else {
    throw std::invalid_argument("export: no input map for model kind \"" + kind +
                                "\": define " + P + "USER_INVERSE");
  }
  return out.str();
}

std::string IntList(const std::vector<int>& values) {
  std::string out;
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (k > 0) out += ", ";
    out += std::to_string(values[k]);
  }
  return out.empty() ? "0" : out;
}

std::string RealList(const std::string& P, const std::vector<double>& values) {
  std::string out;
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (k > 0) out += ", ";
    out += Real(P, values[k]);
  }
  return out;
}

std::string StartText(const Vector& start) {
  std::string out = "(";
  for (Eigen::Index i = 0; i < start.size(); ++i) {
    if (i > 0) out += ", ";
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.6g", start[i]);
    out += buffer;
  }
  return out + ")";
}

}  // namespace

std::string PrefixProblem(const std::string& prefix) {
  if (prefix.empty()) return "the prefix is empty";
  if (prefix.size() > 32) return "the prefix is longer than 32 characters";
  if (!(std::isalpha(static_cast<unsigned char>(prefix[0])) || prefix[0] == '_')) {
    return "the prefix must begin with a letter or '_'";
  }
  for (char c : prefix) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) {
      return "the prefix may hold only letters, digits and '_' (got \"" + prefix + "\")";
    }
  }
  if (prefix[0] == '_' && prefix.size() > 1 &&
      (prefix[1] == '_' || std::isupper(static_cast<unsigned char>(prefix[1])))) {
    return "a prefix beginning with \"__\" or '_' and a capital is reserved to the C "
           "implementation";
  }
  return "";
}

namespace {

// A one-funnel controller's header in two parts: its first comment, and its code (sizes, data,
// law and API, every symbol prefixed p), which a chained header repeats once per leg.
struct Parts {
  std::string head;
  std::string body;
};

Parts Generate(const Problem& problem, int index, const std::vector<Circumvent>& run_circumvents,
               const std::string& p, const std::string& source) {
  const std::string P = Upper(p);
  const Scenario& arena = problem.arena();
  const ControlAffineModel& model = problem.model();
  // The funnel exactly as the engine builds it (its slots, in its order).
  const AdaptiveFunnel funnel = BuildFunnel(problem, run_circumvents);
  const int n = model.state_size(), m = model.input_size(), nc = model.constrained_size();
  const int na = funnel.alpha_size();
  const auto& circumvents = funnel.circumvents();
  const int count = static_cast<int>(circumvents.size());
  const Vector eta = arena.eta();
  const Scenario& scenario = problem.scenario();

  std::ostringstream head;
  head << "/* " << CommentSafe(p) << "controller: a FunnelRAS controller, generated by funnelras "
       << kVersion << " export.\n"
       << " *\n"
       << " * Scenario \"" << CommentSafe(scenario.name) << "\""
       << (source.empty() ? "" : " (" + CommentSafe(source) + ")") << ", run "
       << index << ", start " << StartText(scenario.starts.at(static_cast<std::size_t>(index)))
       << ": status success, verified\n"
       << " * by the engine (reach, avoid and stay on the continuous trajectory). Model "
       << model.kind() << ": " << n << " states, " << m << " inputs, " << nc
       << " constrained.\n"
       << " * " << count << " circumvent function(s), " << na << " adaptive α.\n"
       << " *\n"
       << " * One C99 header: <math.h> only, no allocation, every symbol prefixed \""
       << CommentSafe(p) << "\" (macros \"" << CommentSafe(P) << "\").\n"
       << " * Define FUNNELRAS_FLOAT32" << (P == "FUNNELRAS_" ? "" : " (or " + P + "FLOAT32)")
       << " before including it for float arithmetic.\n"
       << " *\n"
       << " * Use, every control period dt (α depends on t only, so one step per period):\n"
       << " *   " << p << "state s;  " << p << "init(&s);\n"
       << " *   for (t = 0;; t += dt) {\n"
       << " *     read x;\n"
       << " *     if (" << p << "funnel_violated(&s, t, x)) { stop safely; }\n"
       << " *     " << p << "control(&s, t, x, u);   apply u;\n"
       << " *     " << p << "step(&s, t, x, dt);\n"
       << " *   }\n"
       << " * The funnel guarantee is the continuous law's: u must follow x closely, so dt must\n"
       << " * be small beside the closed loop's fastest rate (about 8 k^ / gamma_d^2 once the\n"
       << " * funnel is narrow) and beside each circumvent edge (about 4.5 k r seconds wide):\n"
       << " * with k = 0.001 a fixed RK4 step of 1e-5 s already leaves the funnel on an edge of\n"
       << " * the paper's figure (README.md, \"Exporting a controller\").\n"
       << " * step() integrates α itself to " << P
       << "STEP_TOL per internal step whatever dt is.\n"
       << " *\n"
       << " * Another model: define " << P << "USER_INVERSE before including this header and\n"
       << " * define, in one C file, u = -g(x)^T (g(x) g(x)^T)^-1 v for your g:\n"
       << " *   void " << p << "user_inverse(const " << p << "real *x, const " << p
       << "real *v, " << p << "real *u);\n"
       << " * e.g. for g(x) = 2 I:  for (i = 0; i < " << P
       << "STATE_SIZE; ++i) u[i] = -0.5 * v[i];\n"
       << " * v is zero off the constrained components; the law never uses the drift f.\n"
       << " */\n";
  std::ostringstream sizes;
  sizes << "/* Sizes. */\n"
       << "#define " << P << "STATE_SIZE " << n << "\n"
       << "#define " << P << "INPUT_SIZE " << m << "\n"
       << "#define " << P << "CONSTRAINED_SIZE " << nc << "\n"
       << "#define " << P << "ALPHA_SIZE " << na << "\n"
       << "#define " << P << "CIRCUMVENT_COUNT " << count << "\n"
       << "/* Array sizes (C has no empty arrays). */\n"
       << "#define " << P << "ALPHA_SLOTS " << std::max(na, 1) << "\n"
       << "#define " << P << "CIRCUMVENT_SLOTS " << std::max(count, 1) << "\n";

  std::ostringstream data;
  data << "/* ---- The run's data -------------------------------------------------------------------- */\n\n";
  const auto param = [&](const char* name, double value, const char* what) {
    data << "static const " << p << "real " << p << name << " = " << Real(P, value) << "; /* "
         << what << " */\n";
  };
  param("rho0", arena.params.funnel.rho0, "ρ_{i,0} (eqn:perform)");
  param("rho_inf", arena.params.funnel.rho_inf, "ρ_{i,∞}");
  param("decay", arena.params.funnel.decay, "l_i, 1/s");
  param("gain", arena.params.controller.gain, "k̂ (eqn:Control_ras)");
  param("mu", arena.params.adaptation.mu, "μ (eqn:adap, Erratum 3)");
  param("kappa", arena.params.adaptation.kappa, "κ, 1/s");
  param("theta0", arena.params.adaptation.theta0, "θ_o");
  param("sign_sharpness", arena.params.adaptation.sign_sharpness,
        "s in sign ψ ≈ tanh(s ψ) (Erratum 6)");
  param("nu", arena.params.smooth_max.nu, "ν of the smooth max");
  std::vector<double> lower, upper, etas;
  for (int i = 0; i < nc; ++i) {
    lower.push_back(arena.state_space.lower[i]);
    upper.push_back(arena.state_space.upper[i]);
    etas.push_back(eta[i]);
  }
  std::vector<double> start, target_lower, target_upper;
  const Vector& x0 = scenario.starts.at(static_cast<std::size_t>(index));
  for (Eigen::Index i = 0; i < x0.size(); ++i) start.push_back(x0[i]);
  for (int i = 0; i < nc; ++i) {
    target_lower.push_back(scenario.target.box.lower[i]);
    target_upper.push_back(scenario.target.box.upper[i]);
  }
  param("horizon", arena.params.algorithm.horizon, "the scenario's horizon, s");
  data << "/* The run's start state and the target T (constrained components), for monitoring. */\n"
       << "static const " << p << "real " << p << "start[" << P << "STATE_SIZE] = {"
       << RealList(P, start) << "};\n"
       << "static const " << p << "real " << p << "target_lower[" << P << "CONSTRAINED_SIZE] = {"
       << RealList(P, target_lower) << "};\n"
       << "static const " << p << "real " << p << "target_upper[" << P << "CONSTRAINED_SIZE] = {"
       << RealList(P, target_upper) << "};\n";
  data << "/* Indices into x of the constrained components (the arena's axes). */\n"
       << "static const int " << p << "constrained[" << P << "CONSTRAINED_SIZE] = {"
       << IntList(model.constrained()) << "};\n"
       << "/* The state space X (shrunk by the robot's radius) and η, per constrained component. */\n"
       << "static const " << p << "real " << p << "space_lower[" << P << "CONSTRAINED_SIZE] = {"
       << RealList(P, lower) << "};\n"
       << "static const " << p << "real " << p << "space_upper[" << P << "CONSTRAINED_SIZE] = {"
       << RealList(P, upper) << "};\n"
       << "static const " << p << "real " << p << "eta[" << P << "CONSTRAINED_SIZE] = {"
       << RealList(P, etas) << "};\n";
  data << "/* The circumvents, in the engine's order: {dim, side, center, radius, height, base, k}. */\n"
       << "static const " << p << "circumvent " << p << "circumvents[" << P
       << "CIRCUMVENT_SLOTS] = {\n";
  if (count == 0) data << "    {0, 0, " << P << "R(0.0), " << P << "R(0.0), " << P << "R(0.0), "
                       << P << "R(0.0), " << P << "R(0.0)} /* none: a placeholder */\n";
  for (int j = 0; j < count; ++j) {
    const Circumvent& c = circumvents[static_cast<std::size_t>(j)];
    data << "    {" << c.dim << ", " << (c.side == Side::kLower ? 0 : 1) << ", "
         << Real(P, c.center) << ", " << Real(P, c.radius) << ", " << Real(P, c.height) << ", "
         << Real(P, c.base) << ", " << Real(P, c.smoothness) << "}" << (j + 1 < count ? "," : "")
         << " /* obstacle \"" << CommentSafe(c.obstacle_id) << "\", " << ToString(c.side)
         << " side, window " << Literal(c.t_enter) << " to " << Literal(c.t_exit) << " s */\n";
  }
  data << "};\n";
  std::vector<int> slot_dim, slot_bound;
  std::vector<int> slot_lower(static_cast<std::size_t>(nc), -1), slot_upper(static_cast<std::size_t>(nc), -1);
  for (int k = 0; k < na; ++k) {
    const AlphaSlot& slot = funnel.alpha_slots()[static_cast<std::size_t>(k)];
    slot_dim.push_back(slot.dim);
    slot_bound.push_back(slot.bound == Side::kUpper ? 1 : 0);
    (slot.bound == Side::kUpper ? slot_upper : slot_lower)[static_cast<std::size_t>(slot.dim)] = k;
  }
  data << "/* α k moves bound slot_bound[k] (0: γ_L, 1: γ_U) of component slot_dim[k]. */\n"
       << "static const int " << p << "slot_dim[" << P << "ALPHA_SLOTS] = {" << IntList(slot_dim)
       << "};\n"
       << "static const int " << p << "slot_bound[" << P << "ALPHA_SLOTS] = {"
       << IntList(slot_bound) << "};\n"
       << "/* Per constrained component, the α on its lower / upper bound, or −1. */\n"
       << "static const int " << p << "slot_lower[" << P << "CONSTRAINED_SIZE] = {"
       << IntList(slot_lower) << "};\n"
       << "static const int " << p << "slot_upper[" << P << "CONSTRAINED_SIZE] = {"
       << IntList(slot_upper) << "};\n";

  std::string code = kCode;
  ReplaceAll(&code, "@DATA@", data.str());
  ReplaceAll(&code, "@INVERSE@", Inverse(model, "@p@", "@P@"));
  ReplaceAll(&code, "@p@", p);
  ReplaceAll(&code, "@P@", P);
  return {head.str(), sizes.str() + code};
}

std::string Guard(const std::string& P) {
  return "#ifndef " + P + "CONTROLLER_H\n#define " + P + "CONTROLLER_H\n\n#include <math.h>\n\n";
}

// The leg's own problem, as the engine synthesizes and verifies it (funnelras/leg_scenario.h);
// the law does not read the obstacles, so they are left out.
Problem LegProblem(const Problem& problem, const ExportLeg& leg) {
  Scenario s = LegScenario(problem.scenario(), leg.state_space, leg.target, leg.rho_inf, leg.start);
  s.obstacles.clear();
  return Problem::Make(std::move(s));
}

// `call` once per leg in a switch on `which`: @q@ the leg's prefix, @k@ its index.
std::string Dispatch(const std::string& which, const std::string& call, std::size_t legs,
                     const std::string& p) {
  std::string out = "  switch (" + which + ") {\n";
  for (std::size_t k = 0; k < legs; ++k) {
    std::string line = call;
    ReplaceAll(&line, "@q@", p + "leg" + std::to_string(k) + "_");
    ReplaceAll(&line, "@k@", std::to_string(k));
    out += "    case " + std::to_string(k) + ": " + line + "\n";
  }
  return out + "    default: break;\n  }\n";
}

// A guided run: one funnel per leg (prefix p + "leg<k>_"), and p's API on top choosing the leg.
std::string ExportChain(const Problem& problem, const ExportRun& run, const ExportOptions& options) {
  const std::string& p = options.prefix;
  const std::string P = Upper(p);
  const std::size_t legs = run.legs.size();
  const ControlAffineModel& model = problem.model();
  std::ostringstream out;
  std::vector<double> begin, end;
  std::size_t circumvent_count = 0;
  for (std::size_t k = 0; k < legs; ++k) {
    const ExportLeg& leg = run.legs[k];
    const Problem own = LegProblem(problem, leg);
    const std::string q = p + "leg" + std::to_string(k) + "_", Q = Upper(q);
    out << "/* ==== Leg " << k << " of " << legs << ": run time [" << Literal(leg.t_begin) << ", "
        << Literal(leg.t_switch) << ") s; its own time is t - t_begin. ==== */\n";
    for (const char* knob : {"FLOAT32", "STEP_TOL", "MAX_SUBSTEPS"}) {
      out << "#if defined(" << P << knob << ") && !defined(" << Q << knob << ")\n#define " << Q
          << knob << " " << P << knob << "\n#endif\n";
    }
    out << "#if defined(" << P << "USER_INVERSE) && !defined(" << Q << "USER_INVERSE)\n#define " << Q
        << "USER_INVERSE\n#define " << q << "user_inverse " << p << "user_inverse\n#endif\n";
    out << Generate(own, 0, leg.circumvents, q, "").body << "\n";
    circumvent_count += leg.circumvents.size();
    begin.push_back(leg.t_begin);
    end.push_back(leg.t_switch);
  }
  const std::string q0 = p + "leg0_";
  std::ostringstream top;
  top << "/* ==== The chain: " << p << "'s API over the legs ==== */\n\n"
      << "#define " << P << "LEGS " << legs << "\n"
      << "#define " << P << "STATE_SIZE " << model.state_size() << "\n"
      << "#define " << P << "INPUT_SIZE " << model.input_size() << "\n"
      << "#define " << P << "CONSTRAINED_SIZE " << model.constrained_size() << "\n"
      << "#define " << P << "OK 0\n#define " << P << "OUTSIDE 1\n#define " << P
      << "SINGULAR 2\n#define " << P << "SUBSTEPS 3\n"
      << "typedef " << q0 << "real " << p << "real;\n"
      << "#define " << P << "R(x) " << Upper(q0) << "R(x)\n\n"
      << "/* Run time at which each leg takes over, and at which the next one does. */\n"
      << "static const " << p << "real " << p << "t_begin[" << P << "LEGS] = {"
      << RealList(P, begin) << "};\n"
      << "static const " << p << "real " << p << "t_switch[" << P << "LEGS] = {"
      << RealList(P, end) << "};\n\n"
      << "/* The current leg and every leg's own state (α from its own start). */\n"
      << "typedef struct {\n  int leg;\n";
  for (std::size_t k = 0; k < legs; ++k) {
    top << "  " << p << "leg" << k << "_state leg" << k << ";\n";
  }
  top << "} " << p << "state;\n\n"
      << "/* The leg whose [t_begin, t_switch) holds t (the last one for ever after its t_begin). */\n"
      << "static inline int " << p << "leg_at(" << p << "real t) {\n"
      << "  int k = 0;\n"
      << "  while (k + 1 < " << P << "LEGS && t >= " << p << "t_switch[k]) ++k;\n"
      << "  return k;\n}\n\n"
      << "/* The leg step() has reached. */\n"
      << "static inline int " << p << "leg(const " << p << "state *state) { return state->leg; }\n\n"
      << "/* Leg 0, every leg's α(0) = 0. */\n"
      << "static inline void " << p << "init(" << p << "state *state) {\n"
      << "  state->leg = 0;\n";
  for (std::size_t k = 0; k < legs; ++k) top << "  " << p << "leg" << k << "_init(&state->leg" << k << ");\n";
  top << "}\n\n"
      << "/* u at run time t: the law of leg " << p << "leg_at(t) at its own time, with its α (0 on a\n"
      << " * leg step() has not reached: the value it starts with). Statuses as a leg's control(). */\n"
      << "static inline int " << p << "control(const " << p << "state *state, " << p
      << "real t, const " << p << "real *x, " << p << "real *u) {\n"
      << Dispatch(p + "leg_at(t)",
                  "return @q@control(&state->leg@k@, t - " + p + "t_begin[@k@], x, u);", legs, p)
      << "  return " << P << "SINGULAR;\n}\n\n"
      << "/* The funnel bounds of leg " << p << "leg_at(t) at run time t. */\n"
      << "static inline int " << p << "funnel(const " << p << "state *state, " << p
      << "real t, " << p << "real *lower, " << p << "real *upper) {\n"
      << Dispatch(p + "leg_at(t)",
                  "return @q@funnel(&state->leg@k@, t - " + p + "t_begin[@k@], lower, upper);",
                  legs, p)
      << "  return " << P << "SINGULAR;\n}\n\n"
      << "/* funnel_violated() of leg " << p << "leg_at(t) at run time t. */\n"
      << "static inline int " << p << "funnel_violated(const " << p << "state *state, " << p
      << "real t, const " << p << "real *x) {\n"
      << Dispatch(p + "leg_at(t)",
                  "return @q@funnel_violated(&state->leg@k@, t - " + p + "t_begin[@k@], x);",
                  legs, p)
      << "  return -1;\n}\n\n"
      << "/* Advances the chain from run time t to t + dt: the current leg's α up to its t_switch,\n"
      << " * then the next leg (its α from 0) for the rest, and so on. Reaching a leg's t_switch\n"
      << " * enters the next leg. Returns the first non-OK status of a leg's step(). */\n"
      << "static inline int " << p << "step(" << p << "state *state, " << p << "real t, const "
      << p << "real *x, " << p << "real dt) {\n"
      << "  const " << p << "real end = t + dt;\n"
      << "  " << p << "real tau = t;\n"
      << "  int status = " << P << "OK;\n"
      << "  for (;;) {\n"
      << "    const int k = state->leg, more = k + 1 < " << P << "LEGS;\n"
      << "    const " << p << "real stop = more && " << p << "t_switch[k] < end ? " << p
      << "t_switch[k] : end;\n"
      << "    if (stop > tau) {\n"
      << "      int r = " << P << "OK;\n"
      << Dispatch("k",
                  "r = @q@step(&state->leg@k@, tau - " + p + "t_begin[@k@], x, stop - tau); break;",
                  legs, p)
      << "      if (r == " << P << "SINGULAR) return r;\n"
      << "      if (status == " << P << "OK) status = r;\n"
      << "      tau = stop;\n"
      << "    }\n"
      << "    if (!more || tau < " << p << "t_switch[k]) break;\n"
      << "    state->leg = k + 1;\n"
      << Dispatch("k + 1", "@q@init(&state->leg@k@); break;", legs, p)
      << "  }\n"
      << "  return status;\n}\n";

  const Parts first = Generate(problem, run.index, run.circumvents, p, options.source);
  std::string head = first.head;
  // The one-funnel head describes the run; a chain adds what it is made of.
  const std::string note = " * A guided run: a chain of " + std::to_string(legs) +
                           " legs, each its own funnel (symbols \"" + CommentSafe(p) +
                           "leg<k>_\"); " + CommentSafe(p) +
                           "control(), step(), funnel() and funnel_violated() take the run's\n"
                           " * time and answer for the leg in charge (" +
                           CommentSafe(p) + "leg_at(t), " + CommentSafe(p) + "leg(state)).\n */\n";
  head.replace(head.size() - 4, 4, " *\n" + note);
  const std::size_t counts = head.find(" circumvent function(s), ");
  const std::size_t line = head.rfind("\n", counts) + 1;
  head.replace(line, head.find("\n", counts) - line,
               " * " + std::to_string(circumvent_count) + " circumvent function(s) over the legs.");
  return head + Guard(P) + out.str() + top.str() + "\n#endif /* " + P + "CONTROLLER_H */\n";
}

}  // namespace

std::string ExportC(const Problem& problem, const ExportRun& run, const ExportOptions& options) {
  if (const std::string why = PrefixProblem(options.prefix); !why.empty()) {
    throw std::invalid_argument("export: " + why);
  }
  if (run.status != RunStatus::kSuccess) {
    throw std::invalid_argument("export: run " + std::to_string(run.index) +
                                " did not succeed; only a verified controller is exported");
  }
  if (!run.legs.empty()) return ExportChain(problem, run, options);
  const std::string P = Upper(options.prefix);
  const Parts parts =
      Generate(problem, run.index, run.circumvents, options.prefix, options.source);
  return parts.head + Guard(P) + parts.body + "\n#endif /* " + P + "CONTROLLER_H */\n";
}

}  // namespace funnelras::exporter
