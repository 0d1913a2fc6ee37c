#include "funnelras/controller.h"

#include <cmath>
#include <stdexcept>

namespace funnelras {

double XiHat(double gamma_d, double e_hat) {  // eqn:xi_ras, elementwise (Erratum 1)
  return 4.0 / (gamma_d * (1.0 - e_hat * e_hat));
}

FunnelController::FunnelController(const ControlAffineModel& model, double gain)
    : model_(model), gain_(gain) {
  if (!(gain > 0.0)) throw std::invalid_argument("FunnelController: gain must be positive");
}

void FunnelController::VirtualInput(const FunnelPoint& funnel,
                                    const Eigen::Ref<const Eigen::VectorXd>& e_hat,
                                    const Eigen::Ref<const Eigen::VectorXd>& eps_hat,
                                    const Eigen::Ref<const Eigen::VectorXd>& xi_hat,
                                    Eigen::Ref<Eigen::VectorXd> v) const {
  const auto& constrained = model_.constrained();
  v.setZero();
  for (std::size_t k = 0; k < constrained.size(); ++k) {
    const auto i = static_cast<Eigen::Index>(k);
    const double gamma_d_dot = funnel.upper_dot[i] - funnel.lower_dot[i];
    // vᵢ = k̂ ξ̂ᵢ ε̂ᵢ − ½ γ̇_d,i êᵢ
    v[constrained[k]] = gain_ * xi_hat[i] * eps_hat[i] - 0.5 * gamma_d_dot * e_hat[i];
  }
}

bool FunnelController::Control(const FunnelPoint& funnel,
                               const Eigen::Ref<const Eigen::VectorXd>& x,
                               Eigen::Ref<Eigen::VectorXd> u) const {
  const auto& constrained = model_.constrained();
  const auto nc = static_cast<Eigen::Index>(constrained.size());
  Eigen::VectorXd e_hat(nc), eps_hat(nc), xi_hat(nc);
  for (Eigen::Index i = 0; i < nc; ++i) {
    const double gamma_d = funnel.upper[i] - funnel.lower[i];
    const double gamma_s = funnel.upper[i] + funnel.lower[i];
    const double e = 2.0 * (x[constrained[static_cast<std::size_t>(i)]] - 0.5 * gamma_s) / gamma_d;
    if (!(gamma_d > 0.0) || !(std::abs(e) < 1.0)) return false;
    e_hat[i] = e;
    eps_hat[i] = std::log((1.0 + e) / (1.0 - e));
    xi_hat[i] = XiHat(gamma_d, e);
  }
  Eigen::VectorXd v(model_.state_size());
  VirtualInput(funnel, e_hat, eps_hat, xi_hat, v);
  model_.ApplyInverse(x, v, u);
  return true;
}

}  // namespace funnelras
