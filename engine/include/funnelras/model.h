#pragma once
// Control-affine models ẋ = f(x) + g(x) u (eqn:sysdyn) behind one narrow interface.
//
// A model is an immutable description: its sizes, which state components the funnel constrains,
// the drift f and the input matrix g. Public non-virtual methods check sizes once; the virtual
// Do… methods compute (Drake's split).

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

namespace funnelras {

/// A named real parameter of a model kind, with its default and meaning.
struct ModelParameter {
  std::string name;
  double default_value;
  std::string description;
};

/// What a model kind is, for catalogues (GET /api/v1/models) and for the codec.
struct ModelKindInfo {
  std::string kind;
  std::string description;
  bool has_dimension;      // single_integrator takes "dimension"
  int default_dimension;   // state size when has_dimension is false
  std::vector<ModelParameter> parameters;
  std::vector<std::string> state_names;  // for fixed-size kinds
  std::vector<std::string> input_names;
};

/// The value the scenario format holds under "model".
struct ModelSpec {
  std::string kind = "omnidirectional";
  int dimension = 2;                          // single_integrator only
  std::vector<std::pair<std::string, double>> parameters;  // by name, kind-specific
};

class ControlAffineModel {
 public:
  virtual ~ControlAffineModel() = default;

  virtual std::string kind() const = 0;
  /// n, the size of x.
  virtual int state_size() const = 0;
  /// m, the size of u.
  virtual int input_size() const = 0;
  /// Indices into x of the components the funnel constrains (the arena's axes), ascending.
  virtual const std::vector<int>& constrained() const = 0;
  int constrained_size() const { return static_cast<int>(constrained().size()); }

  /// Whether f ≡ 0, so callers may skip Drift (the closed loop evaluates it on every step).
  virtual bool driftless() const { return false; }
  /// f(x). @pre x.size() == state_size(), f sized n.
  void Drift(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> f) const;
  /// g(x), n × m; g gᵀ must be positive definite (Assumption 1).
  void InputMatrix(const Eigen::Ref<const Eigen::VectorXd>& x,
                   Eigen::Ref<Eigen::MatrixXd> g) const;
  /// u = −gᵀ (g gᵀ)⁻¹ v, the input map of eqn:Control_ras; v sized n, u sized m.
  /// The default solves with a Cholesky factorization; models with a closed form override it.
  void ApplyInverse(const Eigen::Ref<const Eigen::VectorXd>& x,
                    const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Ref<Eigen::VectorXd> u) const;

 protected:
  virtual void DoDrift(const Eigen::Ref<const Eigen::VectorXd>& x,
                       Eigen::Ref<Eigen::VectorXd> f) const = 0;
  virtual void DoInputMatrix(const Eigen::Ref<const Eigen::VectorXd>& x,
                             Eigen::Ref<Eigen::MatrixXd> g) const = 0;
  virtual void DoApplyInverse(const Eigen::Ref<const Eigen::VectorXd>& x,
                              const Eigen::Ref<const Eigen::VectorXd>& v,
                              Eigen::Ref<Eigen::VectorXd> u) const;
};

/// The paper's omnidirectional robot, state (x, y, θ), inputs (u, v, ω), f = 0,
/// g(θ) = [[cos θ, sin θ, 0], [sin θ, −cos θ, 0], [0, 0, 1]]; the funnel constrains (x, y).
std::unique_ptr<ControlAffineModel> MakeOmnidirectional();
/// ẋ = u in R^n, every component constrained. @throws std::invalid_argument unless 1 <= n <= 64.
std::unique_ptr<ControlAffineModel> MakeSingleIntegrator(int n);
/// The omnidirectional robot carried by a position-dependent current:
/// f(x, y, θ) = (c_x + s·y, c_y + w·sin x, 0): a uniform current, a shear across y and a
/// swirl along x. The law of eqn:Control_ras never uses f; this model shows it is robust to it.
std::unique_ptr<ControlAffineModel> MakeOmnidirectionalCurrent(double current_x, double current_y,
                                                              double shear, double swirl);

/// Every model kind the engine knows.
const std::vector<ModelKindInfo>& ModelCatalog();
/// Builds the model a spec names. @throws std::invalid_argument naming the bad part.
std::unique_ptr<ControlAffineModel> MakeModel(const ModelSpec& spec);

}  // namespace funnelras
