#pragma once
// A small synthetic rollout for the policy tests: observations, raw actions sampled from a policy
// at theta_old with their log-probabilities, and random advantages and returns.

#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <vector>

#include "core/random.h"
#include "policy/gaussian_policy.h"
#include "policy/rollout_buffer.h"
#include "policy/value_function.h"

namespace rlsf::policy::testing {

inline GaussianPolicyOptions SmallPolicyOptions(ActionSquash squash = ActionSquash::kTanh) {
  GaussianPolicyOptions options;
  options.hidden_sizes = {8};
  options.activation = Activation::kTanh;  // smooth, for finite differences
  options.squash = squash;
  options.initial_std = 0.7;
  return options;
}

inline GaussianPolicy SmallPolicy(ActionSquash squash = ActionSquash::kTanh, int obs_dim = 3,
                                  std::uint64_t seed = 1) {
  Rng rng(seed);
  const std::vector<double> low = {-1.0, -2.0}, high = {1.0, 3.0};
  return GaussianPolicy(obs_dim, low, high, SmallPolicyOptions(squash), &rng);
}

struct SyntheticBatch {
  int obs_dim = 0, action_dim = 0;
  std::int64_t rows = 0;
  std::vector<float> observations, raw_actions, log_probs, reward_advantages, cost_advantages,
      reward_returns, cost_returns;
  UpdateBatch View(bool with_cost = true) const {
    UpdateBatch batch;
    batch.rows = rows;
    batch.obs_dim = obs_dim;
    batch.action_dim = action_dim;
    batch.observations = observations.data();
    batch.raw_actions = raw_actions.data();
    batch.log_probs = log_probs.data();
    batch.reward_advantages = reward_advantages.data();
    batch.cost_advantages = with_cost ? cost_advantages.data() : nullptr;
    batch.reward_returns = reward_returns.data();
    batch.cost_returns = cost_returns.data();
    return batch;
  }
};

// Actions drawn from `policy`; reward advantages favour actions along a fixed direction of the
// observation (so that the surrogate can improve), cost advantages favour the opposite of the
// first action dimension; returns are a smooth function of the observations plus noise.
inline SyntheticBatch MakeBatch(const GaussianPolicy& policy, std::int64_t rows,
                                std::uint64_t seed = 7) {
  SyntheticBatch b;
  b.obs_dim = policy.obs_dim();
  b.action_dim = policy.action_dim();
  b.rows = rows;
  Rng rng(seed);
  b.observations.resize(rows * b.obs_dim);
  for (float& v : b.observations) v = static_cast<float>(rng.Normal());
  b.raw_actions.resize(rows * b.action_dim);
  b.log_probs.resize(rows);
  PolicyWorkspace workspace;
  policy.Sample(b.observations.data(), static_cast<int>(rows), &rng, &workspace,
                b.raw_actions.data(), b.log_probs.data(), nullptr);
  policy.Forward(b.observations.data(), static_cast<int>(rows), &workspace);
  b.reward_advantages.resize(rows);
  b.cost_advantages.resize(rows);
  b.reward_returns.resize(rows);
  b.cost_returns.resize(rows);
  for (std::int64_t i = 0; i < rows; ++i) {
    const float* s = b.observations.data() + i * b.obs_dim;
    const float* u = b.raw_actions.data() + i * b.action_dim;
    const float* mu = workspace.means.data() + i * b.action_dim;
    double good = 0.0;
    for (int j = 0; j < b.action_dim; ++j)
      good += (u[j] - mu[j]) * (j == 0 ? s[0] : -s[1 % b.obs_dim]);
    b.reward_advantages[i] = static_cast<float>(good + 0.3 * rng.Normal());
    b.cost_advantages[i] = static_cast<float>((u[0] - mu[0]) + 0.3 * rng.Normal());
    b.reward_returns[i] =
        static_cast<float>(std::sin(s[0]) + 0.5 * s[1 % b.obs_dim] + 0.1 * rng.Normal());
    b.cost_returns[i] = static_cast<float>(s[0] > 0 ? 1.0 : 0.0);
  }
  NormalizeAdvantages(AdvantageNormalization::kStandardize, b.reward_advantages);
  NormalizeAdvantages(AdvantageNormalization::kCenter, b.cost_advantages);
  return b;
}

inline Eigen::VectorXd ToEigen(const std::vector<double>& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

// Central differences with a step suited to float networks.
inline Eigen::VectorXd FloatNumericalGradient(
    const std::function<double(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& x,
    double h = 2e-3) {
  Eigen::VectorXd gradient(x.size());
  Eigen::VectorXd probe = x;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    probe[i] = x[i] + h;
    const double up = f(probe);
    probe[i] = x[i] - h;
    const double down = f(probe);
    probe[i] = x[i];
    gradient[i] = (up - down) / (2.0 * h);
  }
  return gradient;
}

// max |a - b| / max(1e-2 * max|a|, ...) style comparison: the error relative to the gradient's
// scale.
inline double ScaledError(const Eigen::VectorXd& analytic, const Eigen::VectorXd& numeric) {
  const double scale = std::max(analytic.cwiseAbs().maxCoeff(), numeric.cwiseAbs().maxCoeff());
  return (analytic - numeric).cwiseAbs().maxCoeff() / std::max(scale, 1e-12);
}

}  // namespace rlsf::policy::testing
