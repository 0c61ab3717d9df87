#include "policy/gaussian_policy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include "core/error.h"
#include "tests/policy/synthetic_batch.h"

namespace rlsf::policy {
namespace {

using testing::FloatNumericalGradient;
using testing::ScaledError;
using testing::SmallPolicy;
using testing::ToEigen;

TEST(LogOneMinusTanhSquared, MatchesTheNaiveFormulaAndStaysFiniteFarOut) {
  for (const double u : {-3.0, -0.7, 0.0, 0.2, 1.5, 4.0}) {
    const double t = std::tanh(u);
    EXPECT_NEAR(LogOneMinusTanhSquared(u), std::log(1.0 - t * t), 1e-12) << u;
  }
  // Far out the naive formula gives log(0); the stable one follows 2 log 2 - 2 |u|.
  for (const double u : {-40.0, 25.0, 400.0}) {
    EXPECT_NEAR(LogOneMinusTanhSquared(u), 2.0 * std::log(2.0) - 2.0 * std::abs(u), 1e-9) << u;
    EXPECT_EQ(std::log(1.0 - std::tanh(u) * std::tanh(u)), -HUGE_VAL) << u;
  }
}

TEST(GaussianPolicy, SampleLogProbMatchesLogProbAndActionsStayInTheBox) {
  for (const ActionSquash squash : {ActionSquash::kTanh, ActionSquash::kClip}) {
    const GaussianPolicy policy = SmallPolicy(squash);
    Rng rng(3);
    const int batch = 200;
    std::vector<float> obs(batch * 3);
    for (float& v : obs) v = static_cast<float>(2.0 * rng.Normal());
    std::vector<float> raw(batch * 2), log_probs(batch), again(batch);
    std::vector<double> env(batch * 2), mapped(batch * 2);
    PolicyWorkspace workspace;
    policy.Sample(obs.data(), batch, &rng, &workspace, raw.data(), log_probs.data(), env.data());
    policy.Forward(obs.data(), batch, &workspace);
    policy.LogProb(raw.data(), batch, workspace, again.data());
    policy.ToEnvActions(raw.data(), batch, mapped.data());
    for (int i = 0; i < batch; ++i) {
      EXPECT_FLOAT_EQ(log_probs[i], again[i]);
      EXPECT_GE(env[2 * i], -1.0);
      EXPECT_LE(env[2 * i], 1.0);
      EXPECT_GE(env[2 * i + 1], -2.0);
      EXPECT_LE(env[2 * i + 1], 3.0);
      EXPECT_EQ(env[2 * i], mapped[2 * i]);
    }
    // The box mapping: y = tanh(u) or clip(u) in [-1, 1] -> low + (y + 1) / 2 (high - low).
    const double y = squash == ActionSquash::kTanh ? std::tanh(static_cast<double>(raw[1]))
                                                   : std::clamp<double>(raw[1], -1, 1);
    EXPECT_NEAR(env[1], -2.0 + 0.5 * (y + 1.0) * 5.0, 1e-12);
  }
}

TEST(GaussianPolicy, SamplesHaveTheMeanAndStdOfTheGaussian) {
  GaussianPolicy policy = SmallPolicy(ActionSquash::kClip);
  policy.mutable_log_std()[0] = std::log(0.5f);
  policy.mutable_log_std()[1] = std::log(2.0f);
  const int batch = 20000;
  std::vector<float> obs(batch * 3, 0.25f);  // one state repeated
  std::vector<float> raw(batch * 2);
  PolicyWorkspace workspace;
  Rng rng(11);
  policy.Sample(obs.data(), batch, &rng, &workspace, raw.data(), nullptr, nullptr);
  policy.Forward(obs.data(), 1, &workspace);
  for (int j = 0; j < 2; ++j) {
    double sum = 0.0, squares = 0.0;
    for (int i = 0; i < batch; ++i) sum += raw[2 * i + j];
    const double mean = sum / batch;
    for (int i = 0; i < batch; ++i) squares += (raw[2 * i + j] - mean) * (raw[2 * i + j] - mean);
    const double std = std::sqrt(squares / (batch - 1));
    const double sigma = j == 0 ? 0.5 : 2.0;
    EXPECT_NEAR(mean, workspace.means[j], 4.0 * sigma / std::sqrt(batch));
    EXPECT_NEAR(std, sigma, 0.03 * sigma);
  }
}

TEST(GaussianPolicy, DeterministicActionIsTheSquashedMean) {
  const GaussianPolicy policy = SmallPolicy(ActionSquash::kTanh);
  std::vector<float> obs = {0.3f, -1.0f, 2.0f};
  PolicyWorkspace workspace;
  std::vector<double> env(2);
  policy.DeterministicAction(obs.data(), 1, &workspace, env.data());
  EXPECT_NEAR(env[0], std::tanh(static_cast<double>(workspace.means[0])), 1e-6);
  EXPECT_NEAR(env[1], -2.0 + 0.5 * (std::tanh(static_cast<double>(workspace.means[1])) + 1.0) * 5.0,
              1e-6);
}

// d/d(theta) sum_i w_i log pi(u_i|s_i) against central differences, for both squashes.
TEST(GaussianPolicy, LogProbGradientMatchesFiniteDifferences) {
  for (const ActionSquash squash : {ActionSquash::kTanh, ActionSquash::kClip}) {
    GaussianPolicy policy = SmallPolicy(squash);
    const auto b = testing::MakeBatch(policy, 32);
    const int rows = static_cast<int>(b.rows);
    std::vector<double> weights(rows);
    Rng rng(5);
    for (double& w : weights) w = rng.Normal();
    PolicyWorkspace workspace;
    auto f = [&](const Eigen::VectorXd& x) {
      policy.SetParameters(std::span<const double>(x.data(), x.size()));
      std::vector<float> lp(rows);
      policy.Forward(b.observations.data(), rows, &workspace);
      policy.LogProb(b.raw_actions.data(), rows, workspace, lp.data());
      double sum = 0.0;
      for (int i = 0; i < rows; ++i) sum += weights[i] * lp[i];
      return sum;
    };
    const Eigen::VectorXd x = ToEigen(policy.Parameters());
    const Eigen::VectorXd numeric = FloatNumericalGradient(f, x);
    policy.SetParameters(policy.Parameters());
    policy.Forward(b.observations.data(), rows, &workspace);
    std::vector<float> g(policy.num_parameters());
    policy.LogProbGradient(b.observations.data(), b.raw_actions.data(), weights.data(), rows,
                           &workspace, g.data());
    const Eigen::VectorXd analytic = Eigen::Map<Eigen::VectorXf>(g.data(), g.size()).cast<double>();
    EXPECT_LT(ScaledError(analytic, numeric), 5e-3) << ActionSquashName(squash);
    // Non-trivial: both the network part and the log-std part carry signal.
    EXPECT_GT(analytic.head(policy.log_std_offset()).norm(), 1e-2);
    EXPECT_GT(analytic.tail(2).norm(), 1e-2);
  }
}

// The reparameterised log-probability, where the tanh correction depends on the parameters.
TEST(GaussianPolicy, ReparameterizedLogProbGradientIncludesTheTanhCorrection) {
  GaussianPolicy policy = SmallPolicy(ActionSquash::kTanh);
  const auto b = testing::MakeBatch(policy, 24);
  const int rows = static_cast<int>(b.rows);
  std::vector<float> noise(rows * 2);
  Rng rng(9);
  for (float& e : noise) e = static_cast<float>(1.5 * rng.Normal());
  std::vector<double> weights(rows, 1.0);
  PolicyWorkspace workspace;
  std::vector<float> g(policy.num_parameters()), lp(rows);
  auto f = [&](const Eigen::VectorXd& x) {
    policy.SetParameters(std::span<const double>(x.data(), x.size()));
    policy.Forward(b.observations.data(), rows, &workspace);
    policy.ReparameterizedLogProbGradient(b.observations.data(), noise.data(), weights.data(), rows,
                                          &workspace, g.data(), lp.data());
    double sum = 0.0;
    for (int i = 0; i < rows; ++i) sum += lp[i];
    return sum;
  };
  const Eigen::VectorXd x = ToEigen(policy.Parameters());
  const Eigen::VectorXd numeric = FloatNumericalGradient(f, x);
  f(x);
  const Eigen::VectorXd analytic = Eigen::Map<Eigen::VectorXf>(g.data(), g.size()).cast<double>();
  EXPECT_LT(ScaledError(analytic, numeric), 5e-3);
  EXPECT_GT(analytic.head(policy.log_std_offset()).norm(), 1e-2);
  // Without the correction the gradient of the network part would be exactly zero
  // (log N(mu + sigma eps; mu, sigma) does not depend on mu).
  EXPECT_GT(numeric.head(policy.log_std_offset()).cwiseAbs().maxCoeff(), 1e-2);
}

TEST(GaussianPolicy, GaussianEntropyAndItsGradient) {
  GaussianPolicy policy = SmallPolicy();
  policy.mutable_log_std()[0] = 0.3f;
  policy.mutable_log_std()[1] = -1.2f;
  const double expected = 0.3 - 1.2 + 2.0 * 0.5 * (1.0 + std::log(2.0 * std::numbers::pi));
  EXPECT_NEAR(policy.GaussianEntropy(), expected, 1e-6);
  auto f = [&](const Eigen::VectorXd& x) {
    GaussianPolicy p = policy;
    p.SetParameters(std::span<const double>(x.data(), x.size()));
    return p.GaussianEntropy();
  };
  const Eigen::VectorXd numeric = FloatNumericalGradient(f, ToEigen(policy.Parameters()));
  // Analytic: 0 for the network, 1 per log-std entry.
  Eigen::VectorXd analytic = Eigen::VectorXd::Zero(numeric.size());
  analytic.tail(2).setOnes();
  EXPECT_LT(ScaledError(analytic, numeric), 1e-4);
  EXPECT_GT(analytic.norm(), 1.0);
}

TEST(GaussianPolicy, MeanKlIsZeroAtTheSamePolicyAndMatchesTheClosedForm) {
  const GaussianPolicy policy = SmallPolicy();
  std::vector<float> old_means = {0.0f, 1.0f, 0.5f, -0.5f};
  const std::vector<float> old_log_std = {0.0f, std::log(2.0f)};
  EXPECT_NEAR(policy.MeanKl(old_means.data(), policy.log_std(), old_means.data(), 2), 0.0, 1e-12);
  // New policy: log_std 0.7 (both), means shifted by 0.1.
  GaussianPolicy moved = policy;
  moved.mutable_log_std()[0] = std::log(0.7f);
  moved.mutable_log_std()[1] = std::log(0.7f);
  std::vector<float> means = {0.1f, 1.1f, 0.6f, -0.4f};
  double expected = 0.0;
  for (int j = 0; j < 2; ++j) {
    const double so = std::exp(old_log_std[j]), s = 0.7;
    expected += std::log(s / so) + (so * so + 0.01) / (2.0 * s * s) - 0.5;
  }
  EXPECT_NEAR(moved.MeanKl(old_means.data(), old_log_std, means.data(), 2), expected, 1e-6);
}

TEST(GaussianPolicy, WriteReadRestoresIdenticalSamples) {
  const GaussianPolicy policy = SmallPolicy(ActionSquash::kTanh);
  std::stringstream stream;
  policy.Write(stream);
  GaussianPolicy read = GaussianPolicy::Read(stream);
  std::vector<float> obs = {0.1f, 0.2f, 0.3f, -1.0f, 0.0f, 2.0f};
  std::vector<float> raw_a(4), raw_b(4), lp_a(2), lp_b(2);
  std::vector<double> env_a(4), env_b(4);
  PolicyWorkspace wa, wb;
  Rng ra(4), rb(4);
  policy.Sample(obs.data(), 2, &ra, &wa, raw_a.data(), lp_a.data(), env_a.data());
  read.Sample(obs.data(), 2, &rb, &wb, raw_b.data(), lp_b.data(), env_b.data());
  EXPECT_EQ(raw_a, raw_b);
  EXPECT_EQ(lp_a, lp_b);
  EXPECT_EQ(env_a, env_b);
  // Reading into a policy of another architecture is refused.
  Rng rng(1);
  GaussianPolicyOptions other = testing::SmallPolicyOptions();
  other.hidden_sizes = {5};
  GaussianPolicy different(3, read.action_low(), read.action_high(), other, &rng);
  std::stringstream again;
  policy.Write(again);
  EXPECT_THROW(different.ReadParameters(again), InputError);
}

TEST(GaussianPolicy, BadBoundsAreInputErrors) {
  Rng rng(1);
  const std::vector<double> low = {-1.0}, high = {-1.0}, inf = {HUGE_VAL};
  EXPECT_THROW(GaussianPolicy(3, low, high, testing::SmallPolicyOptions(), &rng), InputError);
  EXPECT_THROW(GaussianPolicy(3, low, inf, testing::SmallPolicyOptions(), &rng), InputError);
  GaussianPolicyOptions zero_std = testing::SmallPolicyOptions();
  zero_std.initial_std = 0.0;
  EXPECT_THROW(
      GaussianPolicy(3, std::vector<double>{-1.0}, std::vector<double>{1.0}, zero_std, &rng),
      InputError);
  EXPECT_THROW(ParseActionSquash("sigmoid"), InputError);
}

TEST(GaussianPolicy, InitialStdIsConfigurable) {
  Rng rng(1);
  GaussianPolicyOptions options = testing::SmallPolicyOptions();
  options.initial_std = 2.0;
  const GaussianPolicy policy(3, std::vector<double>{-2.0}, std::vector<double>{2.0}, options,
                              &rng);
  EXPECT_NEAR(std::exp(policy.log_std()[0]), 2.0, 1e-6);
}

}  // namespace
}  // namespace rlsf::policy
