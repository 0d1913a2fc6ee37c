#pragma once
// The closed-form controller of eqn:Control_ras.
//
//   êᵢ = 2 (xᵢ − γ_s,i / 2) / γ_d,i                (eqn:e_ras)
//   ε̂ᵢ = ln((1 + êᵢ) / (1 − êᵢ))                  (eqn:eps_ras)
//   ξ̂ᵢ = 4 / (γ_d,i (1 − êᵢ²))                    (eqn:xi_ras, elementwise: Erratum 1)
//   vᵢ = k̂ ξ̂ᵢ ε̂ᵢ − ½ γ̇_d,i êᵢ on constrained components, 0 elsewhere
//   u  = −gᵀ (g gᵀ)⁻¹ v
// f is never used: the law is robust to the drift.

#include <Eigen/Core>

#include "funnelras/funnel.h"
#include "funnelras/model.h"

namespace funnelras {

/// ξ̂ᵢ from γ_d,i and êᵢ; Erratum 1: the paper's 1 − êᵀê turns negative inside the funnel.
double XiHat(double gamma_d, double e_hat);

class FunnelController {
 public:
  /// @pre gain > 0; the model outlives the controller.
  FunnelController(const ControlAffineModel& model, double gain);

  /// The virtual input v (sized n) from the funnel and ê, ε̂, ξ̂ of the constrained
  /// components. Taking ε̂ and ξ̂ as given keeps their digits when êᵢ is close to ±1 (the
  /// simulator derives both from ε̂, never from 1 − ê²).
  void VirtualInput(const FunnelPoint& funnel, const Eigen::Ref<const Eigen::VectorXd>& e_hat,
                    const Eigen::Ref<const Eigen::VectorXd>& eps_hat,
                    const Eigen::Ref<const Eigen::VectorXd>& xi_hat,
                    Eigen::Ref<Eigen::VectorXd> v) const;

  /// u at state x. Returns false (u untouched) when x is not strictly inside the funnel.
  bool Control(const FunnelPoint& funnel, const Eigen::Ref<const Eigen::VectorXd>& x,
               Eigen::Ref<Eigen::VectorXd> u) const;

  const ControlAffineModel& model() const { return model_; }
  double gain() const { return gain_; }

 private:
  const ControlAffineModel& model_;
  double gain_;
};

}  // namespace funnelras
