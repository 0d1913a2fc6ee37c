#pragma once
// The funnel: reach funnel ρ (eqn:ppc, eqn:perform), circumvent functions β (eqn:bump1,
// eqn:bump2, Erratum 2) and the adaptive funnel γ (eqn:adap) with several circumvents per
// component. Every time derivative here is analytic.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "funnelras/geometry.h"
#include "funnelras/params.h"

namespace funnelras {

/// Which constraint boundary a circumvent modifies.
enum class Side { kLower, kUpper };
const char* ToString(Side side);

/// Smooth maximum over values a_j with weights: smax = (1/ν) ln Σ e^{ν a_j}, as a stable
/// log-sum-exp; its derivative Σ w_j ȧ_j with softmax weights w_j. smax(a, a) = a + ln 2 / ν.
struct SmoothValue {
  double value;
  double derivative;
};
SmoothValue SmoothMax(const double* values, const double* derivatives, int count, double nu);
SmoothValue SmoothMin(const double* values, const double* derivatives, int count, double nu);

/// ρ_i(t) = (ρ0 − ρ∞) e^{−l t} + ρ∞, ρ_{i,L} = −c̲_i ρ_i + η_i, ρ_{i,U} = c̄_i ρ_i + η_i.
class ReachFunnel {
 public:
  /// @pre X and η have the same dimension, η inside X.
  ReachFunnel(const Box& state_space, const Vector& eta, const FunnelParams& params);

  int dimension() const { return static_cast<int>(eta_.size()); }
  double rho(double t) const;
  double rho_dot(double t) const;
  /// {ρ_L, ρ_U, ρ̇_L, ρ̇_U} of component i at t.
  void Bounds(int i, double t, double* lower, double* upper, double* lower_dot,
              double* upper_dot) const;
  /// The same for every component at once (sized to dimension()).
  void AllBounds(double t, Vector* lower, Vector* upper, Vector* lower_dot,
                 Vector* upper_dot) const;
  const Box& state_space() const { return state_space_; }
  const Vector& eta() const { return eta_; }
  /// ρ_{i,L}, ρ_{i,U} as t → ∞.
  double LimitLower(int i) const;
  double LimitUpper(int i) const;

 private:
  Box state_space_;
  Vector eta_;
  FunnelParams params_;
};

/// One circumvent β^ĵ_i (eqn:bump1 lower side, eqn:bump2 upper side):
/// β(t) = base ± B exp(−k (t − m)² / (r² − (t − m)²)) on |t − m| < r, base elsewhere,
/// with m = (t̲ + t̄)/2 and r = (t̄ − t̲)/2 + δt (Erratum 2: the paper prints t̲ − t̄).
struct Circumvent {
  int obstacle = -1;       // index into Scenario::obstacles
  std::string obstacle_id;
  int dim = 0;             // constrained component i, 0-based
  Side side = Side::kLower;
  double t_enter = 0.0;    // t̲, first time inside the obstacle
  double t_exit = 0.0;     // t̄, last time inside the obstacle
  double center = 0.0;     // m
  double radius = 0.0;     // r
  double height = 0.0;     // B
  double base = 0.0;       // X̲_i (lower side) or X̄_i (upper side)
  double smoothness = 0.0; // k

  bool operator==(const Circumvent&) const = default;
  double active_begin() const { return center - radius; }
  double active_end() const { return center + radius; }
  /// β(t) and β̇(t).
  void Evaluate(double t, double* value, double* derivative) const;
  /// The bound the circumvent reaches at its peak: base + B (lower) or base − B (upper).
  double peak() const { return side == Side::kLower ? base + height : base - height; }
};

/// Builds the circumvent of an obstacle with projection [proj_lower, proj_upper] on component
/// `dim` for the hit window [t_enter, t_exit]: B = Ū_i − X̲_i + δB (lower side) or
/// X̄_i − U̲_i + δB (upper side). The window is the printed one, whenever it opens.
Circumvent MakeCircumvent(int obstacle, std::string obstacle_id, int dim, Side side,
                          double t_enter, double t_exit, double proj_lower, double proj_upper,
                          const Box& state_space, const CircumventParams& params);

/// Clips a window that opens before t = 0 to [0, t̄ + δt] (EarlyWindow::kClip), so β(0) is
/// X's face as for any later window.
void ClipAtStart(Circumvent* c, double margin_time);

/// One adaptive update α of eqn:adap. `bound` is the side of the funnel α moves: α on the
/// upper bound (γ_U = … + α) is driven by the lower-side circumvents of its component, with
/// ψ = ρ_U − max β_lower − μ; α on the lower bound (γ_L = … − α) by the upper-side ones, with
/// ψ = min β_upper − ρ_L − μ.
struct AlphaSlot {
  int dim;
  Side bound;
};

/// Funnel bounds of every constrained component at one time.
struct FunnelPoint {
  Vector lower, upper;          // γ_L, γ_U
  Vector lower_dot, upper_dot;  // γ̇_L, γ̇_U
};

/// ρ and every β of a funnel at one time, computed once and shared by ψ and γ (the right-hand
/// side needs both at the same t).
struct FunnelSnapshot {
  double t = 0.0;
  Vector rho_lower, rho_upper, rho_lower_dot, rho_upper_dot;
  std::vector<double> beta, beta_dot;  // one per circumvent
};

/// γ_L = smax(ρ_L, β_lower…) − α_L, γ_U = smin(ρ_U, β_upper…) + α_U, per component.
class AdaptiveFunnel {
 public:
  AdaptiveFunnel(ReachFunnel reach, std::vector<Circumvent> circumvents,
                 const AdaptationParams& adaptation, const SmoothMaxParams& smooth_max);

  int dimension() const { return reach_.dimension(); }
  const ReachFunnel& reach() const { return reach_; }
  const std::vector<Circumvent>& circumvents() const { return circumvents_; }
  /// The α's this funnel carries, one per (component, bound) that some circumvent drives.
  const std::vector<AlphaSlot>& alpha_slots() const { return slots_; }
  int alpha_size() const { return static_cast<int>(slots_.size()); }

  /// Fills `snapshot` with ρ and β at t (no allocation once it has been sized).
  void Prepare(double t, FunnelSnapshot* snapshot) const;

  /// ψ and ψ̇ of slot k at t.
  void Psi(int k, double t, double* psi, double* psi_dot) const;
  void Psi(const FunnelSnapshot& snapshot, int k, double* psi, double* psi_dot) const;
  /// θ = θ_o (1 − tanh(s ψ)) (Erratum 6: s is the sign sharpness).
  double Theta(double psi) const;
  /// α̇ = θ / (ψ + α) − κ α, eqn:adap. @pre ψ + α > 0.
  double AlphaRate(double psi, double alpha) const;

  /// γ and γ̇ at t for the given α (sized alpha_size()) and α̇.
  void Evaluate(double t, const double* alpha, const double* alpha_dot, FunnelPoint* out) const;
  void Evaluate(const FunnelSnapshot& snapshot, const double* alpha, const double* alpha_dot,
                FunnelPoint* out) const;
  /// Times where the funnel changes character (each circumvent's window ends), ascending.
  std::vector<double> Breakpoints() const;
  /// End of the last active window, 0 without circumvents.
  double last_active_end() const { return last_active_end_; }
  const AdaptationParams& adaptation() const { return adaptation_; }

 private:
  /// smax (or smin) of ρ and the circumvents `members` at t.
  SmoothValue Combine(const FunnelSnapshot& snapshot, const std::vector<int>& members,
                      double rho, double rho_dot, bool maximum) const;

  ReachFunnel reach_;
  std::vector<Circumvent> circumvents_;
  AdaptationParams adaptation_;
  double nu_;
  std::vector<AlphaSlot> slots_;
  std::vector<std::vector<int>> lower_of_;  // per component: circumvents on the lower side
  std::vector<std::vector<int>> upper_of_;
  std::vector<int> slot_lower_;             // per component: slot moving γ_L, or −1
  std::vector<int> slot_upper_;
  double last_active_end_ = 0.0;
};

}  // namespace funnelras
