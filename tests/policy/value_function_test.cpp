#include "policy/value_function.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "core/error.h"
#include "solvers/minimizer.h"
#include "tests/policy/synthetic_batch.h"

namespace rlsf::policy {
namespace {

using testing::FloatNumericalGradient;
using testing::ScaledError;

ValueFunction SmallCritic(int obs_dim = 3) {
  ValueFunctionOptions options;
  options.hidden_sizes = {6};
  options.activation = Activation::kTanh;
  Rng rng(2);
  return ValueFunction(obs_dim, options, &rng);
}

TEST(ValueLossProblem, GradientMatchesFiniteDifferences) {
  ValueFunction critic = SmallCritic();
  const auto b = testing::MakeBatch(testing::SmallPolicy(), 40);
  MlpWorkspace workspace;
  const ValueLossProblem problem(&critic, b.observations.data(), b.reward_returns.data(), b.rows,
                                 &workspace);
  Eigen::VectorXd x(problem.NumParameters());
  critic.network().GetParameters(std::span<double>(x.data(), x.size()));
  auto f = [&](const Eigen::VectorXd& p) {
    double value = 0.0;
    EXPECT_TRUE(problem.Evaluate(p.data(), &value, nullptr));
    return value;
  };
  Eigen::VectorXd analytic(x.size());
  double value = 0.0;
  ASSERT_TRUE(problem.Evaluate(x.data(), &value, analytic.data()));
  EXPECT_LT(ScaledError(analytic, FloatNumericalGradient(f, x)), 5e-3);
  EXPECT_GT(analytic.norm(), 1e-2);
  // The loss is the plain mean squared error.
  ASSERT_TRUE(problem.Evaluate(x.data(), &value, nullptr));  // back at x after the probes
  std::vector<float> values(40);
  critic.Predict(b.observations.data(), 40, &workspace, values.data());
  double mse = 0.0;
  for (int i = 0; i < 40; ++i)
    mse += (values[i] - b.reward_returns[i]) * (values[i] - b.reward_returns[i]) / 40.0;
  EXPECT_NEAR(value, mse, 1e-6);

  // Minibatch form.
  const std::vector<std::int64_t> samples = {1, 5, 5, 39, 20};
  auto g = [&](const Eigen::VectorXd& p) {
    double v = 0.0;
    EXPECT_TRUE(problem.EvaluateSamples(p.data(), samples, &v, nullptr));
    return v;
  };
  ASSERT_TRUE(problem.EvaluateSamples(x.data(), samples, &value, analytic.data()));
  EXPECT_LT(ScaledError(analytic, FloatNumericalGradient(g, x)), 5e-3);
}

TEST(ValueLossProblem, AdamFitsTheReturns) {
  ValueFunction critic = SmallCritic();
  const auto b = testing::MakeBatch(testing::SmallPolicy(), 256);
  MlpWorkspace workspace;
  const ValueLossProblem problem(&critic, b.observations.data(), b.reward_returns.data(), b.rows,
                                 &workspace);
  Eigen::VectorXd x(problem.NumParameters());
  critic.network().GetParameters(std::span<double>(x.data(), x.size()));
  solvers::Options options;
  options.max_iterations = 300;
  options.adam.learning_rate = 1e-2;
  solvers::Summary summary;
  solvers::CreateMinimizer("adam")->Minimize(options, problem, &x, &summary);
  EXPECT_LT(summary.final_objective, 0.3 * summary.initial_objective) << summary.BriefReport();
}

TEST(ValueFunction, WriteReadAndBadNetworks) {
  const ValueFunction critic = SmallCritic();
  std::stringstream stream;
  critic.Write(stream);
  ValueFunction other = SmallCritic();
  other.mutable_network().mutable_parameters()[0] += 1.0f;
  other.ReadParameters(stream);
  EXPECT_EQ(other.network().parameters()[0], critic.network().parameters()[0]);
  EXPECT_THROW(ValueFunction(Mlp(MlpSpec{3, {4}, 2, Activation::kRelu})), InputError);
}

}  // namespace
}  // namespace rlsf::policy
