#include "funnelras/model.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

namespace funnelras {
namespace {

// u = −gᵀ (g gᵀ)⁻¹ v means g u = −v: checked for every model against its own g.
TEST(ModelTest, InverseMapSatisfiesGuEqualsMinusV) {
  std::vector<std::unique_ptr<ControlAffineModel>> models;
  models.push_back(MakeOmnidirectional());
  models.push_back(MakeSingleIntegrator(5));
  models.push_back(MakeOmnidirectionalCurrent(0.3, -0.1, 0.2, 0.5));
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  for (const auto& model : models) {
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
      EXPECT_LT((g * u + v).norm(), 1e-12) << model->kind();
      // g gᵀ is positive definite (Assumption 1).
      EXPECT_EQ((g * g.transpose()).llt().info(), Eigen::Success);
    }
  }
}

TEST(ModelTest, OmnidirectionalMatchesThePaper) {
  const auto model = MakeOmnidirectional();
  EXPECT_EQ(model->state_size(), 3);
  EXPECT_EQ(model->constrained(), (std::vector<int>{0, 1}));
  Eigen::VectorXd x(3);
  x << 1.0, 2.0, 0.3;
  Eigen::MatrixXd g(3, 3);
  model->InputMatrix(x, g);
  EXPECT_DOUBLE_EQ(g(0, 0), std::cos(0.3));
  EXPECT_DOUBLE_EQ(g(1, 1), -std::cos(0.3));
  EXPECT_DOUBLE_EQ(g(0, 1), std::sin(0.3));
  Eigen::VectorXd f(3);
  model->Drift(x, f);
  EXPECT_EQ(f, Eigen::VectorXd::Zero(3));
}

TEST(ModelTest, CurrentModelHasPositionDependentDrift) {
  const auto model = MakeOmnidirectionalCurrent(0.3, 0.0, 0.1, 0.2);
  Eigen::VectorXd a(3), b(3), fa(3), fb(3);
  a << 0.0, 0.0, 0.0;
  b << 1.0, 2.0, 0.0;
  model->Drift(a, fa);
  model->Drift(b, fb);
  EXPECT_DOUBLE_EQ(fa[0], 0.3);
  EXPECT_DOUBLE_EQ(fb[0], 0.3 + 0.1 * 2.0);
  EXPECT_DOUBLE_EQ(fb[1], 0.2 * std::sin(1.0));
}

TEST(ModelTest, SizesAreCheckedAtTheBoundary) {
  const auto model = MakeSingleIntegrator(3);
  Eigen::VectorXd x(2), f(3);
  EXPECT_THROW(model->Drift(x, f), std::invalid_argument);
  EXPECT_THROW(MakeSingleIntegrator(0), std::invalid_argument);
  ModelSpec spec;
  spec.kind = "hovercraft";
  EXPECT_THROW(MakeModel(spec), std::invalid_argument);
  spec.kind = "omnidirectional_current";
  spec.parameters = {{"viscosity", 1.0}};
  EXPECT_THROW(MakeModel(spec), std::invalid_argument);
}

}  // namespace
}  // namespace funnelras
