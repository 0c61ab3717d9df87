#include "policy/objectives.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "tests/policy/synthetic_batch.h"

namespace rlsf::policy {
namespace {

using testing::FloatNumericalGradient;
using testing::ScaledError;
using testing::SmallPolicy;
using testing::ToEigen;

// A point near theta_old where some rows are clipped and none lies within `margin` of a clip
// boundary (finite differences across the kink of min(.) would be meaningless).
Eigen::VectorXd ClippedMixPoint(GaussianPolicy policy, const testing::SyntheticBatch& b,
                                double clip, double scale = 0.15) {
  const Eigen::VectorXd old = ToEigen(policy.Parameters());
  const int rows = static_cast<int>(b.rows);
  PolicyWorkspace workspace;
  for (std::uint64_t seed = 1; seed < 2000; ++seed) {
    Rng rng(seed);
    Eigen::VectorXd x = old;
    for (Eigen::Index k = 0; k < x.size(); ++k) x[k] += scale * rng.Normal();
    policy.SetParameters(std::span<const double>(x.data(), x.size()));
    policy.Forward(b.observations.data(), rows, &workspace);
    std::vector<float> lp(rows);
    policy.LogProb(b.raw_actions.data(), rows, workspace, lp.data());
    int clipped = 0;
    bool near = false;
    for (int i = 0; i < rows; ++i) {
      const double ratio = std::exp(static_cast<double>(lp[i]) - b.log_probs[i]);
      clipped += std::abs(ratio - 1.0) > clip;
      near |= std::abs(ratio - (1.0 - clip)) < 0.01 || std::abs(ratio - (1.0 + clip)) < 0.01;
    }
    if (!near && clipped > rows / 10 && clipped < rows * 9 / 10) return x;
  }
  ADD_FAILURE() << "no clean point found";
  return old;
}

TEST(ClippedSurrogateProblem, AtThetaOldTheRatiosAreOne) {
  GaussianPolicy policy = SmallPolicy();
  const auto b = testing::MakeBatch(policy, 64);
  PolicyWorkspace workspace;
  const ClippedSurrogateProblem problem(&policy, b.View(), SurrogateOptions(), &workspace);
  const std::vector<double> x = policy.Parameters();
  const ActorStatistics s = problem.Measure(x.data());
  EXPECT_NEAR(s.approx_kl, 0.0, 1e-6);
  EXPECT_NEAR(s.kl, 0.0, 1e-12);
  EXPECT_EQ(s.clip_fraction, 0.0);
  EXPECT_NEAR(s.reward_surrogate, 0.0, 1e-5);  // standardised advantages, ratio 1
  EXPECT_NEAR(s.cost_surrogate, 0.0, 1e-6);
}

TEST(ClippedSurrogateProblem, GradientMatchesFiniteDifferences) {
  for (const EntropyKind entropy : {EntropyKind::kGaussian, EntropyKind::kSampleEstimate}) {
    for (const double lambda : {0.0, 0.7}) {
      GaussianPolicy policy = SmallPolicy();
      const auto b = testing::MakeBatch(policy, 64);
      PolicyWorkspace workspace;
      SurrogateOptions options;
      options.lambda = lambda;
      options.entropy = entropy;
      options.entropy_coefficient = 0.05;
      const ClippedSurrogateProblem problem(&policy, b.View(), options, &workspace);
      const Eigen::VectorXd x = ClippedMixPoint(policy, b, options.clip_ratio);
      auto f = [&](const Eigen::VectorXd& p) {
        double value = 0.0;
        EXPECT_TRUE(problem.Evaluate(p.data(), &value, nullptr));
        return value;
      };
      const Eigen::VectorXd numeric = FloatNumericalGradient(f, x);
      Eigen::VectorXd analytic(x.size());
      double value = 0.0;
      ASSERT_TRUE(problem.Evaluate(x.data(), &value, analytic.data()));
      EXPECT_NEAR(value, f(x), 1e-12);
      EXPECT_GT(problem.last().clip_fraction, 0.05);
      EXPECT_LT(ScaledError(analytic, numeric), 5e-3)
          << EntropyKindName(entropy) << " lambda " << lambda;
      EXPECT_GT(analytic.head(policy.log_std_offset()).norm(), 1e-2);
      EXPECT_GT(analytic.tail(2).norm(), 1e-3);
    }
  }
}

TEST(ClippedSurrogateProblem, MinibatchGradientMatchesFiniteDifferences) {
  GaussianPolicy policy = SmallPolicy(ActionSquash::kClip);
  const auto b = testing::MakeBatch(policy, 64);
  PolicyWorkspace workspace;
  SurrogateOptions options;
  options.lambda = 1.5;
  const ClippedSurrogateProblem problem(&policy, b.View(), options, &workspace);
  const Eigen::VectorXd x = ClippedMixPoint(policy, b, options.clip_ratio);
  const std::vector<std::int64_t> samples = {3, 9, 9, 40, 17, 63, 0, 22, 5, 31};
  auto f = [&](const Eigen::VectorXd& p) {
    double value = 0.0;
    EXPECT_TRUE(problem.EvaluateSamples(p.data(), samples, &value, nullptr));
    return value;
  };
  const Eigen::VectorXd numeric = FloatNumericalGradient(f, x);
  Eigen::VectorXd analytic(x.size());
  double value = 0.0;
  ASSERT_TRUE(problem.EvaluateSamples(x.data(), samples, &value, analytic.data()));
  EXPECT_LT(ScaledError(analytic, numeric), 5e-3);
  EXPECT_GT(analytic.norm(), 1e-2);
  // The full-batch value afterwards is not disturbed by the minibatch's copies.
  double full = 0.0, again = 0.0;
  problem.Evaluate(x.data(), &full, nullptr);
  problem.EvaluateSamples(x.data(), samples, &value, nullptr);
  problem.Evaluate(x.data(), &again, nullptr);
  EXPECT_EQ(full, again);
}

TEST(ClippedSurrogateProblem, CombinedAdvantageIsThePenalisedOne) {
  // With every ratio 1 the clipped surrogate is mean A = mean (A_r - lambda A_c) / (1 + lambda).
  GaussianPolicy policy = SmallPolicy();
  const auto b = testing::MakeBatch(policy, 16);
  PolicyWorkspace workspace;
  SurrogateOptions options;
  options.lambda = 2.0;
  options.entropy_coefficient = 0.0;
  const ClippedSurrogateProblem problem(&policy, b.View(), options, &workspace);
  double expected = 0.0;
  for (int i = 0; i < 16; ++i) {
    expected += (b.reward_advantages[i] - 2.0 * b.cost_advantages[i]) / 3.0 / 16.0;
  }
  const std::vector<double> x = policy.Parameters();
  EXPECT_NEAR(problem.Measure(x.data()).clipped_surrogate, expected, 1e-5);
  EXPECT_THROW(
      ClippedSurrogateProblem(&policy, b.View(), SurrogateOptions{0.0, 0, {}, 0}, &workspace),
      InputError);
}

TrustRegionOptions SmallTrustRegion() {
  TrustRegionOptions options;
  options.max_kl = 0.02;
  options.entropy_coefficient = 0.01;
  options.episode_cost = 30.0;
  options.cost_limit = 25.0;
  options.cost_surrogate_scale = 50.0;
  return options;
}

TEST(TrustRegionProblem, ObjectiveAndConstraintGradientsMatchFiniteDifferences) {
  for (const bool recovery : {false, true}) {
    GaussianPolicy policy = SmallPolicy();
    const auto b = testing::MakeBatch(policy, 64);
    PolicyWorkspace workspace;
    TrustRegionOptions options = SmallTrustRegion();
    options.recovery = recovery;
    const TrustRegionProblem problem(&policy, b.View(), options, &workspace);
    ASSERT_EQ(problem.NumInequalityConstraints(), recovery ? 1 : 2);
    const std::vector<double> old = policy.Parameters();
    // At theta_old: KL 0, cost constraint J_c - limit.
    std::vector<double> g(2, 0.0);
    ASSERT_TRUE(problem.EvaluateInequalities(old.data(), g.data(), nullptr));
    EXPECT_NEAR(g[0], -options.max_kl, 1e-12);
    if (!recovery) {
      EXPECT_NEAR(g[1], 5.0, 1e-3);
    }

    Rng rng(21);
    Eigen::VectorXd x = ToEigen(old);
    for (Eigen::Index k = 0; k < x.size(); ++k) x[k] += 0.1 * rng.Normal();
    auto objective = [&](const Eigen::VectorXd& p) {
      double value = 0.0;
      EXPECT_TRUE(problem.Evaluate(p.data(), &value, nullptr));
      return value;
    };
    Eigen::VectorXd analytic(x.size());
    double value = 0.0;
    ASSERT_TRUE(problem.Evaluate(x.data(), &value, analytic.data()));
    EXPECT_LT(ScaledError(analytic, FloatNumericalGradient(objective, x)), 5e-3)
        << "objective, recovery " << recovery;
    EXPECT_GT(analytic.norm(), 1e-2);

    const int m = problem.NumInequalityConstraints();
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> jacobian(m, x.size());
    ASSERT_TRUE(problem.EvaluateInequalities(x.data(), g.data(), jacobian.data()));
    EXPECT_GT(g[0] + options.max_kl, 1e-3);  // KL > 0 away from theta_old
    for (int row = 0; row < m; ++row) {
      auto constraint = [&](const Eigen::VectorXd& p) {
        std::vector<double> values(2);
        EXPECT_TRUE(problem.EvaluateInequalities(p.data(), values.data(), nullptr));
        return values[row];
      };
      const Eigen::VectorXd numeric = FloatNumericalGradient(constraint, x);
      const Eigen::VectorXd row_gradient = jacobian.row(row).transpose();
      EXPECT_LT(ScaledError(row_gradient, numeric), 5e-3) << "constraint " << row;
      EXPECT_GT(row_gradient.head(policy.log_std_offset()).norm(), 1e-3) << "constraint " << row;
    }
    // The Jacobian after an Evaluate at the same x (the cached forward) is the same.
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> again(m, x.size());
    problem.Evaluate(x.data(), &value, nullptr);
    problem.EvaluateInequalities(x.data(), g.data(), again.data());
    EXPECT_EQ((again - jacobian).cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST(TrustRegionProblem, BoundsAroundThetaOld) {
  GaussianPolicy policy = SmallPolicy();
  const auto b = testing::MakeBatch(policy, 8);
  PolicyWorkspace workspace;
  TrustRegionOptions options = SmallTrustRegion();
  options.parameter_box = 0.5;
  const TrustRegionProblem problem(&policy, b.View(), options, &workspace);
  ASSERT_TRUE(problem.HasBounds());
  const std::vector<double> old = policy.Parameters();
  std::vector<double> lower(old.size()), upper(old.size());
  problem.Bounds(lower.data(), upper.data());
  EXPECT_NEAR(upper[3] - old[3], 0.5, 1e-12);
  EXPECT_NEAR(old[3] - lower[3], 0.5, 1e-12);
  options.episode_cost = std::nan("");
  EXPECT_THROW(TrustRegionProblem(&policy, b.View(), options, &workspace), InputError);
}

}  // namespace
}  // namespace rlsf::policy
