// Every kind of ModelCatalog() against a reference f and g written here from its documented
// equations (MATH.md, model.h), and the properties every control-affine model must have. The
// kinds come from the catalogue: a new kind without a reference fails CatalogueIsCovered.
#include "funnelras/model.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <random>

namespace funnelras {
namespace {

using Parameters = std::map<std::string, double>;

// What a kind is, written from its documentation rather than read from the engine.
struct Reference {
  std::vector<int> constrained;  // for the state size n
  std::function<Eigen::VectorXd(const Eigen::VectorXd& x, const Parameters& p)> drift;
  std::function<Eigen::MatrixXd(const Eigen::VectorXd& x)> input_matrix;
};

// The paper's g(θ) = [[cos θ, sin θ, 0], [sin θ, −cos θ, 0], [0, 0, 1]].
Eigen::MatrixXd OmnidirectionalG(const Eigen::VectorXd& x) {
  Eigen::MatrixXd g(3, 3);
  g << std::cos(x[2]), std::sin(x[2]), 0.0, std::sin(x[2]), -std::cos(x[2]), 0.0, 0.0, 0.0, 1.0;
  return g;
}

// The reference of `kind` with state size n, or nothing for a kind this file does not know.
std::optional<Reference> ReferenceOf(const std::string& kind, int n) {
  if (kind == "omnidirectional") {
    return Reference{
        {0, 1},
        [](const Eigen::VectorXd&, const Parameters&) { return Eigen::VectorXd::Zero(3).eval(); },
        OmnidirectionalG};
  }
  if (kind == "single_integrator") {
    std::vector<int> all;
    for (int i = 0; i < n; ++i) all.push_back(i);
    return Reference{
        all,
        [n](const Eigen::VectorXd&, const Parameters&) { return Eigen::VectorXd::Zero(n).eval(); },
        [n](const Eigen::VectorXd&) { return Eigen::MatrixXd::Identity(n, n).eval(); }};
  }
  if (kind == "omnidirectional_current") {
    // f(x, y, θ) = (current_x + shear·y, current_y + swirl·sin x, 0).
    return Reference{{0, 1},
                     [](const Eigen::VectorXd& x, const Parameters& p) {
                       Eigen::VectorXd f(3);
                       f << p.at("current_x") + p.at("shear") * x[1],
                           p.at("current_y") + p.at("swirl") * std::sin(x[0]), 0.0;
                       return f;
                     },
                     OmnidirectionalG};
  }
  return std::nullopt;
}

// The kinds ReferenceOf knows: each must be in the catalogue (a renamed kind is noticed too).
const std::vector<std::string> kReferenceKinds = {"omnidirectional", "single_integrator",
                                                  "omnidirectional_current"};

// One model of a catalogue kind to check: its spec, its parameters in force, its size.
struct Case {
  ModelSpec spec;
  Parameters parameters;
  int n;
};

// Per kind: the defaults, and (for kinds with parameters) every parameter set to a value of
// its own, so that a parameter the model ignores or mixes up with another is seen; for kinds
// with a dimension, several sizes.
std::vector<Case> CasesOf(const ModelKindInfo& info, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> value(-2.0, 2.0);
  Case defaults;
  defaults.spec.kind = info.kind;
  defaults.n = info.default_dimension;
  defaults.spec.dimension = info.default_dimension;
  for (const auto& p : info.parameters) defaults.parameters[p.name] = p.default_value;
  std::vector<Case> cases = {defaults};
  if (info.has_dimension) {
    for (int n : {1, 3, 7}) {
      Case sized = defaults;
      sized.spec.dimension = sized.n = n;
      cases.push_back(sized);
    }
  }
  if (!info.parameters.empty()) {
    Case set = defaults;
    for (const auto& p : info.parameters) {
      set.parameters[p.name] = value(rng);
      set.spec.parameters.emplace_back(p.name, set.parameters[p.name]);
    }
    cases.push_back(set);
  }
  return cases;
}

std::string Name(const Case& c) {
  std::string name = c.spec.kind + " n=" + std::to_string(c.n);
  for (const auto& [key, value] : c.spec.parameters)
    name += " " + key + "=" + std::to_string(value);
  return name;
}

TEST(ModelTest, CatalogueIsCovered) {
  const auto& catalog = ModelCatalog();
  ASSERT_FALSE(catalog.empty());
  for (const auto& info : catalog) {
    EXPECT_TRUE(ReferenceOf(info.kind, info.default_dimension).has_value())
        << "model kind \"" << info.kind << "\" is in ModelCatalog() but model_test.cpp has no "
        << "reference f and g for it (add it to ReferenceOf)";
  }
  for (const auto& kind : kReferenceKinds) {
    EXPECT_TRUE(std::any_of(catalog.begin(), catalog.end(),
                            [&](const ModelKindInfo& info) { return info.kind == kind; }))
        << "model_test.cpp has a reference for \"" << kind << "\", which the catalogue lacks";
  }
}

// f and g of every catalogue kind equal the documented ones at random states, and the sizes
// and names the catalogue states are the model's.
TEST(ModelTest, EveryKindMatchesItsDocumentedEquations) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(0.0, 2.0);
  for (const auto& info : ModelCatalog()) {
    for (const Case& c : CasesOf(info, rng)) {
      SCOPED_TRACE(Name(c));
      const auto reference = ReferenceOf(info.kind, c.n);
      if (!reference) continue;  // CatalogueIsCovered fails for it
      const auto model = MakeModel(c.spec);
      EXPECT_EQ(model->kind(), info.kind);
      ASSERT_EQ(model->state_size(), c.n);
      EXPECT_EQ(model->constrained(), reference->constrained);
      if (!info.has_dimension) {
        EXPECT_EQ(static_cast<int>(info.state_names.size()), model->state_size());
        EXPECT_EQ(static_cast<int>(info.input_names.size()), model->input_size());
      }
      for (int trial = 0; trial < 20; ++trial) {
        Eigen::VectorXd x(c.n);
        for (int i = 0; i < c.n; ++i) x[i] = normal(rng);
        Eigen::VectorXd f(c.n);
        model->Drift(x, f);
        EXPECT_LT((f - reference->drift(x, c.parameters)).norm(), 1e-12) << x.transpose();
        Eigen::MatrixXd g(c.n, model->input_size());
        model->InputMatrix(x, g);
        EXPECT_LT((g - reference->input_matrix(x)).norm(), 1e-12) << x.transpose();
      }
    }
  }
}

// u = −gᵀ (g gᵀ)⁻¹ v means g u = −v, with g gᵀ positive definite (Assumption 1): for every
// catalogue kind, against the model's own g (checked against the reference above).
TEST(ModelTest, EveryKindInvertsItsInputMap) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  for (const auto& info : ModelCatalog()) {
    for (const Case& c : CasesOf(info, rng)) {
      SCOPED_TRACE(Name(c));
      const auto model = MakeModel(c.spec);
      const int n = model->state_size();
      for (int trial = 0; trial < 50; ++trial) {
        Eigen::VectorXd x(n), v(n), u(model->input_size());
        for (int i = 0; i < n; ++i) {
          x[i] = normal(rng);
          v[i] = normal(rng);
        }
        model->ApplyInverse(x, v, u);
        Eigen::MatrixXd g(n, model->input_size());
        model->InputMatrix(x, g);
        EXPECT_LT((g * u + v).norm(), 1e-12 * (1.0 + v.norm()));
        EXPECT_EQ((g * g.transpose()).llt().info(), Eigen::Success);
      }
    }
  }
}

// Every kind checks sizes at its boundary and refuses parameters it does not have.
TEST(ModelTest, EveryKindChecksItsBoundary) {
  std::mt19937_64 rng(5);
  for (const auto& info : ModelCatalog()) {
    SCOPED_TRACE(info.kind);
    const Case c = CasesOf(info, rng).front();
    const auto model = MakeModel(c.spec);
    const int n = model->state_size();
    Eigen::VectorXd short_x(n + 1), f(n), v(n), u(model->input_size());
    Eigen::MatrixXd g(n, model->input_size());
    EXPECT_THROW(model->Drift(short_x, f), std::invalid_argument);
    EXPECT_THROW(model->InputMatrix(short_x, g), std::invalid_argument);
    EXPECT_THROW(model->ApplyInverse(short_x, v, u), std::invalid_argument);
    if (!info.parameters.empty()) {  // kinds without parameters do not read them
      ModelSpec unknown = c.spec;
      unknown.parameters.emplace_back("viscosity", 1.0);
      EXPECT_THROW(MakeModel(unknown), std::invalid_argument);
    }
    for (const auto& p : info.parameters) {
      ModelSpec infinite = c.spec;
      infinite.parameters = {{p.name, std::numeric_limits<double>::infinity()}};
      EXPECT_THROW(MakeModel(infinite), std::invalid_argument) << p.name;
    }
    if (info.has_dimension) {
      for (int dimension : {0, 65}) {  // 1 <= n <= 64
        ModelSpec bad = c.spec;
        bad.dimension = dimension;
        EXPECT_THROW(MakeModel(bad), std::invalid_argument) << dimension;
      }
    }
  }
  ModelSpec spec;
  spec.kind = "hovercraft";
  EXPECT_THROW(MakeModel(spec), std::invalid_argument);
}

}  // namespace
}  // namespace funnelras
