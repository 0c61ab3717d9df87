// The baselines' density-ratio loss: its terms, the gradient of the fit problem against finite
// differences (full and minibatch forms), the minimiser it should have, and bad input.

#include "cost_learning/density_ratio.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

#include "core/error.h"
#include "core/random.h"
#include "tests/testing/gradient_check.h"

namespace rlsf::cost_learning {
namespace {

std::vector<float> RandomRows(int rows, int dim, Rng* rng) {
  std::vector<float> values(static_cast<std::size_t>(rows * dim));
  for (float& v : values) v = static_cast<float>(rng->Normal());
  return values;
}

TEST(DensityRatioTerm, QuadraticWithTheSignOfTheGroup) {
  const std::vector<float> logits = {0.0f, 2.0f, -4.0f};
  std::vector<float> d(3);
  // bad: l^2/8 + l -> 0, 0.5 + 2, 2 - 4
  EXPECT_DOUBLE_EQ(DensityRatioTerm(logits, false, 1.0, d), 0.0 + 2.5 - 2.0);
  EXPECT_FLOAT_EQ(d[1], 2.0f / 4.0f + 1.0f);
  EXPECT_FLOAT_EQ(d[2], -4.0f / 4.0f + 1.0f);  // 0 at l = -4, the bad rows' minimiser
  // good: l^2/8 - l, weighted
  EXPECT_DOUBLE_EQ(DensityRatioTerm(logits, true, 0.5, d), 0.5 * (0.0 + 0.5 - 2.0 + 2.0 + 4.0));
  EXPECT_FLOAT_EQ(d[1], 0.5f * (2.0f / 4.0f - 1.0f));
}

TEST(DensityRatioProblem, GradientMatchesFiniteDifferences) {
  Rng rng(3);
  const int dim = 3;
  MlpModelOptions options;
  options.hidden_sizes = {8, 8};
  options.activation = Activation::kTanh;  // smooth: central differences see no ReLU kink
  options.num_threads = 1;
  MlpModel model(dim, options, &rng);
  const std::vector<float> bad = RandomRows(7, dim, &rng), good = RandomRows(5, dim, &rng),
                           best = RandomRows(3, dim, &rng);
  const DensityRatioProblem problem(&model, {bad, good, best});
  EXPECT_EQ(problem.NumSamples(), 15);
  Eigen::VectorXd x(model.num_parameters());
  model.GetParameters(std::span<double>(x.data(), x.size()));
  Eigen::VectorXd analytic(x.size());
  double objective = 0.0;
  ASSERT_TRUE(problem.Evaluate(x.data(), &objective, analytic.data()));
  const auto f = [&](const Eigen::VectorXd& p) {
    double value = 0.0;
    problem.Evaluate(p.data(), &value, nullptr);
    return value;
  };
  const Eigen::VectorXd numeric = testing::NumericalGradient(f, x, 1e-3);
  EXPECT_LT(testing::RelativeMaxError(analytic, numeric), 2e-3);
  EXPECT_GT(analytic.norm(), 1e-3);  // not a vanishing gradient that would match anything
  EXPECT_NE(analytic, numeric);      // two computations, not one compared with itself
  // The minibatch form: every row once estimates the full objective exactly.
  std::vector<std::int64_t> all(15);
  std::iota(all.begin(), all.end(), 0);
  double sampled = 0.0;
  Eigen::VectorXd sampled_gradient(x.size());
  ASSERT_TRUE(problem.EvaluateSamples(x.data(), all, &sampled, sampled_gradient.data()));
  EXPECT_NEAR(sampled, objective, 1e-5 * std::max(1.0, std::abs(objective)));
  EXPECT_LT(testing::RelativeMaxError(sampled_gradient, analytic), 1e-4);
  // A minibatch of bad rows only: their term scaled by N / (|B| n_bad).
  const std::vector<std::int64_t> two_bad = {0, 1};
  double part = 0.0;
  ASSERT_TRUE(problem.EvaluateSamples(x.data(), two_bad, &part, nullptr));
  std::vector<float> logits(2);
  model.SetParameters(std::span<const double>(x.data(), x.size()));
  model.Logits(bad.data(), 2, logits.data());
  EXPECT_NEAR(part, DensityRatioTerm(logits, false, 15.0 / (2.0 * 7.0)), 1e-5);
}

// One input seen in both groups: the loss is least at l = 4 (d_g - d_b) / (d_g + d_b).
TEST(DensityRatioProblem, MinimisedAtTheDensityRatio) {
  TabularModel model(1);
  const std::vector<float> bad = {0.0f, 0.0f, 0.0f, 1.0f};  // x = 0: 3 of 4 bad rows
  const std::vector<float> good = {0.0f, 1.0f, 1.0f};       // x = 0: 1 of 3 good rows
  model.RegisterRows(bad.data(), 4);
  model.RegisterRows(good.data(), 3);
  const DensityRatioProblem problem(&model, {bad, good, {}});
  const double d_b = 0.75, d_g = 1.0 / 3.0;
  const double l0 = 4.0 * (d_g - d_b) / (d_g + d_b);
  const double d_b1 = 0.25, d_g1 = 2.0 / 3.0;
  const double l1 = 4.0 * (d_g1 - d_b1) / (d_g1 + d_b1);
  Eigen::VectorXd x(model.num_parameters());
  model.GetParameters(std::span<double>(x.data(), x.size()));
  ASSERT_EQ(x.size(), 2);
  // Which parameter is x = 0's: the one whose logit moves when it does.
  std::vector<float> logit(1);
  const float zero = 0.0f;
  x.setZero();
  x[0] = 1.0;
  model.SetParameters(std::span<const double>(x.data(), 2));
  model.Logits(&zero, 1, logit.data());
  const int index_of_zero = logit[0] == 1.0f ? 0 : 1;
  x[index_of_zero] = l0;
  x[1 - index_of_zero] = l1;
  Eigen::VectorXd gradient(2);
  double objective = 0.0;
  ASSERT_TRUE(problem.Evaluate(x.data(), &objective, gradient.data()));
  EXPECT_LT(gradient.cwiseAbs().maxCoeff(), 1e-6);
  // Anywhere else it is higher.
  Eigen::VectorXd moved = x;
  moved[index_of_zero] += 0.3;
  double higher = 0.0;
  problem.Evaluate(moved.data(), &higher, nullptr);
  EXPECT_GT(higher, objective);
}

TEST(DensityRatioProblem, RefusesNoRowsAndRaggedRows) {
  TabularModel model(2);
  EXPECT_THROW(DensityRatioProblem(&model, {std::span<const float>(), {}, {}}), InputError);
  const std::vector<float> ragged = {1.0f, 2.0f, 3.0f};
  EXPECT_THROW(DensityRatioProblem(&model, {ragged, {}, {}}), InputError);
}

}  // namespace
}  // namespace rlsf::cost_learning
