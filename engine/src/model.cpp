#include "funnelras/model.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace funnelras {
namespace {

void CheckSize(const char* what, Eigen::Index got, int expected) {
  if (got != expected) {
    throw std::invalid_argument(std::string(what) + ": expected size " + std::to_string(expected) +
                                ", got " + std::to_string(got));
  }
}

/// The paper's robot; `current` adds the drift of MakeOmnidirectionalCurrent.
class Omnidirectional : public ControlAffineModel {
 public:
  Omnidirectional(std::string kind, double cx, double cy, double shear, double swirl)
      : kind_(std::move(kind)), cx_(cx), cy_(cy), shear_(shear), swirl_(swirl) {}
  std::string kind() const override { return kind_; }
  int state_size() const override { return 3; }
  int input_size() const override { return 3; }
  const std::vector<int>& constrained() const override { return constrained_; }
  bool driftless() const override {
    return cx_ == 0.0 && cy_ == 0.0 && shear_ == 0.0 && swirl_ == 0.0;
  }

 protected:
  void DoDrift(const Eigen::Ref<const Eigen::VectorXd>& x,
               Eigen::Ref<Eigen::VectorXd> f) const override {
    f[0] = cx_ + shear_ * x[1];
    f[1] = swirl_ == 0.0 ? cy_ : cy_ + swirl_ * std::sin(x[0]);
    f[2] = 0.0;
  }
  void DoInputMatrix(const Eigen::Ref<const Eigen::VectorXd>& x,
                     Eigen::Ref<Eigen::MatrixXd> g) const override {
    const double c = std::cos(x[2]);
    const double s = std::sin(x[2]);
    g << c, s, 0.0, s, -c, 0.0, 0.0, 0.0, 1.0;
  }
  // g gᵀ = I for every θ, so u = −gᵀ v.
  void DoApplyInverse(const Eigen::Ref<const Eigen::VectorXd>& x,
                      const Eigen::Ref<const Eigen::VectorXd>& v,
                      Eigen::Ref<Eigen::VectorXd> u) const override {
    const double c = std::cos(x[2]);
    const double s = std::sin(x[2]);
    u[0] = -(c * v[0] + s * v[1]);
    u[1] = -(s * v[0] - c * v[1]);
    u[2] = -v[2];
  }

 private:
  std::string kind_;
  double cx_, cy_, shear_, swirl_;
  std::vector<int> constrained_{0, 1};
};

class SingleIntegrator : public ControlAffineModel {
 public:
  explicit SingleIntegrator(int n) : n_(n) {
    for (int i = 0; i < n; ++i) constrained_.push_back(i);
  }
  std::string kind() const override { return "single_integrator"; }
  int state_size() const override { return n_; }
  int input_size() const override { return n_; }
  const std::vector<int>& constrained() const override { return constrained_; }
  bool driftless() const override { return true; }

 protected:
  void DoDrift(const Eigen::Ref<const Eigen::VectorXd>&,
               Eigen::Ref<Eigen::VectorXd> f) const override {
    f.setZero();
  }
  void DoInputMatrix(const Eigen::Ref<const Eigen::VectorXd>&,
                     Eigen::Ref<Eigen::MatrixXd> g) const override {
    g.setIdentity();
  }
  void DoApplyInverse(const Eigen::Ref<const Eigen::VectorXd>&,
                      const Eigen::Ref<const Eigen::VectorXd>& v,
                      Eigen::Ref<Eigen::VectorXd> u) const override {
    u = -v;
  }

 private:
  int n_;
  std::vector<int> constrained_;
};

const ModelKindInfo* FindKind(const std::string& kind);

/// The spec's value of a parameter, or the catalogue's default.
double Parameter(const ModelSpec& spec, const std::string& name) {
  for (const auto& [key, value] : spec.parameters) {
    if (key == name) return value;
  }
  for (const auto& parameter : FindKind(spec.kind)->parameters) {
    if (parameter.name == name) return parameter.default_value;
  }
  throw std::invalid_argument("model " + spec.kind + " has no parameter \"" + name + "\"");
}

}  // namespace

void ControlAffineModel::Drift(const Eigen::Ref<const Eigen::VectorXd>& x,
                               Eigen::Ref<Eigen::VectorXd> f) const {
  CheckSize("Drift: x", x.size(), state_size());
  CheckSize("Drift: f", f.size(), state_size());
  DoDrift(x, f);
}

void ControlAffineModel::InputMatrix(const Eigen::Ref<const Eigen::VectorXd>& x,
                                     Eigen::Ref<Eigen::MatrixXd> g) const {
  CheckSize("InputMatrix: x", x.size(), state_size());
  CheckSize("InputMatrix: rows of g", g.rows(), state_size());
  CheckSize("InputMatrix: columns of g", g.cols(), input_size());
  DoInputMatrix(x, g);
}

void ControlAffineModel::ApplyInverse(const Eigen::Ref<const Eigen::VectorXd>& x,
                                      const Eigen::Ref<const Eigen::VectorXd>& v,
                                      Eigen::Ref<Eigen::VectorXd> u) const {
  CheckSize("ApplyInverse: x", x.size(), state_size());
  CheckSize("ApplyInverse: v", v.size(), state_size());
  CheckSize("ApplyInverse: u", u.size(), input_size());
  DoApplyInverse(x, v, u);
}

void ControlAffineModel::DoApplyInverse(const Eigen::Ref<const Eigen::VectorXd>& x,
                                        const Eigen::Ref<const Eigen::VectorXd>& v,
                                        Eigen::Ref<Eigen::VectorXd> u) const {
  Eigen::MatrixXd g(state_size(), input_size());
  DoInputMatrix(x, g);
  const Eigen::MatrixXd ggt = g * g.transpose();
  u = -g.transpose() * ggt.llt().solve(v);
}

std::unique_ptr<ControlAffineModel> MakeOmnidirectional() {
  return std::make_unique<Omnidirectional>("omnidirectional", 0.0, 0.0, 0.0, 0.0);
}

std::unique_ptr<ControlAffineModel> MakeSingleIntegrator(int n) {
  if (n < 1 || n > 64) {
    throw std::invalid_argument("single_integrator: dimension must be between 1 and 64, got " +
                                std::to_string(n));
  }
  return std::make_unique<SingleIntegrator>(n);
}

std::unique_ptr<ControlAffineModel> MakeOmnidirectionalCurrent(double current_x, double current_y,
                                                              double shear, double swirl) {
  return std::make_unique<Omnidirectional>("omnidirectional_current", current_x, current_y, shear,
                                           swirl);
}

const std::vector<ModelKindInfo>& ModelCatalog() {
  static const std::vector<ModelKindInfo> catalog = {
      {"omnidirectional",
       "The paper's three-wheeled omnidirectional robot: x' = g(θ) (u, v, ω) with "
       "g(θ) = [[cos θ, sin θ, 0], [sin θ, −cos θ, 0], [0, 0, 1]]; the funnel constrains (x, y).",
       false,
       3,
       {},
       {"x", "y", "theta"},
       {"u", "v", "omega"}},
      {"single_integrator",
       "x' = u in R^n; every component is constrained (for scaling studies).",
       true,
       2,
       {},
       {},
       {}},
      {"omnidirectional_current",
       "The omnidirectional robot carried by a position-dependent current "
       "f(x, y, θ) = (current_x + shear·y, current_y + swirl·sin x, 0). The controller never "
       "uses f: this model shows the law's robustness to drift.",
       false,
       3,
       {{"current_x", 0.3, "uniform current along x, units/s"},
        {"current_y", 0.0, "uniform current along y, units/s"},
        {"shear", 0.1, "current along x growing with y, 1/s"},
        {"swirl", 0.2, "current along y varying as sin x, units/s"}},
       {"x", "y", "theta"},
       {"u", "v", "omega"}},
  };
  return catalog;
}

namespace {
const ModelKindInfo* FindKind(const std::string& kind) {
  for (const auto& info : ModelCatalog()) {
    if (info.kind == kind) return &info;
  }
  return nullptr;
}
}  // namespace

std::unique_ptr<ControlAffineModel> MakeModel(const ModelSpec& spec) {
  if (spec.kind == "omnidirectional") return MakeOmnidirectional();
  if (spec.kind == "single_integrator") return MakeSingleIntegrator(spec.dimension);
  if (spec.kind == "omnidirectional_current") {
    for (const auto& [key, value] : spec.parameters) {
      if (!std::isfinite(value)) {
        throw std::invalid_argument("omnidirectional_current: parameter " + key +
                                    " must be finite");
      }
      const auto& known = FindKind(spec.kind)->parameters;
      // An init-capture: clang before 16 cannot capture a structured binding.
      if (std::none_of(known.begin(), known.end(),
                       [&name = key](const auto& p) { return p.name == name; })) {
        throw std::invalid_argument("model omnidirectional_current has no parameter \"" + key +
                                    "\"");
      }
    }
    return MakeOmnidirectionalCurrent(Parameter(spec, "current_x"), Parameter(spec, "current_y"),
                                      Parameter(spec, "shear"), Parameter(spec, "swirl"));
  }
  throw std::invalid_argument("unknown model kind \"" + spec.kind +
                              "\" (known: omnidirectional, single_integrator, "
                              "omnidirectional_current)");
}

}  // namespace funnelras
