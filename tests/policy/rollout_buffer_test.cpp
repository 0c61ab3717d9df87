#include "policy/rollout_buffer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "core/error.h"

namespace rlsf::policy {
namespace {

// Two envs, four steps, gamma 0.9, lambda 0.8 (gamma lambda = 0.72). Env 0 is truncated at step 1
// (bootstrap V = 10 from its final observation) and terminated at step 3; env 1 runs through and
// bootstraps from last value 3. The expected numbers are worked by hand in the comments.
struct HandCase {
  static constexpr int kSteps = 4, kEnvs = 2;
  // Row = step * envs + env.
  std::vector<float> rewards = {1, 0, 2, 0, 3, 1, 4, 0};
  std::vector<float> values = {0.5f, 0.2f, 1.0f, 0.4f, 1.5f, 0.6f, 2.0f, 0.8f};
  std::vector<std::uint8_t> terminated = {0, 0, 0, 0, 0, 0, 1, 0};
  std::vector<std::uint8_t> truncated = {0, 0, 1, 0, 0, 0, 0, 0};
  std::vector<float> bootstrap = {0, 0, 10, 0, 0, 0, 0, 0};
  std::vector<float> last = {7, 3};  // env 0's 7 is never used (terminated at the last step)
  // Env 0: t3 terminated: A = 4 - 2 = 2.                      R = 4
  //        t2: delta = 3 + 0.9 * 2 - 1.5 = 3.3, A = 3.3 + 0.72 * 2 = 4.74,  R = 6.24
  //        t1 truncated: delta = 2 + 0.9 * 10 - 1 = 10, A = 10 (cut),        R = 11
  //        t0: delta = 1 + 0.9 * 1 - 0.5 = 1.4, A = 1.4 + 0.72 * 10 = 8.6,   R = 9.1
  // Env 1: t3: delta = 0.9 * 3 - 0.8 = 1.9, A = 1.9
  //        t2: delta = 1 + 0.9 * 0.8 - 0.6 = 1.12, A = 1.12 + 0.72 * 1.9 = 2.488
  //        t1: delta = 0.9 * 0.6 - 0.4 = 0.14, A = 0.14 + 0.72 * 2.488 = 1.93136
  //        t0: delta = 0.9 * 0.4 - 0.2 = 0.16, A = 0.16 + 0.72 * 1.93136 = 1.5505792
  std::vector<double> advantages = {8.6, 1.5505792, 10.0, 1.93136, 4.74, 2.488, 2.0, 1.9};
};

TEST(ComputeGae, MatchesAHandComputationWithTruncatedAndTerminatedEpisodes) {
  HandCase c;
  std::vector<float> advantages(8), returns(8);
  ComputeGae(HandCase::kSteps, HandCase::kEnvs, c.rewards.data(), c.values.data(),
             c.terminated.data(), c.truncated.data(), c.bootstrap.data(), c.last.data(), 0.9, 0.8,
             0.0, advantages.data(), returns.data());
  for (int r = 0; r < 8; ++r) {
    EXPECT_NEAR(advantages[r], c.advantages[r], 1e-5) << "row " << r;
    EXPECT_NEAR(returns[r], c.advantages[r] + c.values[r], 1e-5) << "row " << r;
  }
}

TEST(ComputeGae, TerminatedWinsOverTruncatedAndRewardClipApplies) {
  // One env, one step that is both terminated and truncated: no bootstrap.
  const float reward = 5.0f, value = 1.0f, bootstrap = 100.0f, last = 50.0f;
  const std::uint8_t yes = 1;
  float advantage = 0, ret = 0;
  ComputeGae(1, 1, &reward, &value, &yes, &yes, &bootstrap, &last, 0.9, 0.8, 0.0, &advantage, &ret);
  EXPECT_NEAR(advantage, 4.0, 1e-6);
  ComputeGae(1, 1, &reward, &value, &yes, &yes, &bootstrap, &last, 0.9, 0.8, 3.0, &advantage, &ret);
  EXPECT_NEAR(advantage, 2.0, 1e-6);  // reward clipped to 3
}

TEST(NormalizeAdvantages, StandardizeAndCenter) {
  std::vector<float> a = {1, 2, 3, 4, 10};
  std::vector<float> b = a;
  NormalizeAdvantages(AdvantageNormalization::kStandardize, a);
  double mean = std::accumulate(a.begin(), a.end(), 0.0) / a.size();
  double squares = 0.0;
  for (float v : a) squares += (v - mean) * (v - mean);
  EXPECT_NEAR(mean, 0.0, 1e-6);
  EXPECT_NEAR(std::sqrt(squares / (a.size() - 1)), 1.0, 1e-6);  // unbiased std, as torch.std
  NormalizeAdvantages(AdvantageNormalization::kCenter, b);
  EXPECT_NEAR(std::accumulate(b.begin(), b.end(), 0.0), 0.0, 1e-5);
  EXPECT_NEAR(b[4] - b[0], 9.0, 1e-6);  // the scale is kept
  std::vector<float> c = {1, 2};
  NormalizeAdvantages(AdvantageNormalization::kNone, c);
  EXPECT_EQ(c[1], 2.0f);
}

// The same case through the buffer: costs get their own bootstraps and only the centring.
TEST(RolloutBuffer, AddFinishAndComputeAdvantages) {
  HandCase c;
  RolloutBuffer buffer(HandCase::kSteps, HandCase::kEnvs, /*obs_dim=*/1, /*action_dim=*/1);
  ActStep act;
  EnvStep step(HandCase::kEnvs, 1);
  step.raw_observations.clear();
  for (int t = 0; t < HandCase::kSteps; ++t) {
    act.observations = {static_cast<float>(t), static_cast<float>(-t)};
    act.raw_actions = {0.1f, 0.2f};
    act.log_probs = {-1.0f, -2.0f};
    act.values = {c.values[2 * t], c.values[2 * t + 1]};
    act.cost_values = {c.values[2 * t], c.values[2 * t + 1]};  // costs = rewards below
    for (int e = 0; e < 2; ++e) {
      step.rewards[e] = c.rewards[2 * t + e];
      step.costs[e] = c.rewards[2 * t + e];
      step.terminated[e] = c.terminated[2 * t + e];
      step.truncated[e] = c.truncated[2 * t + e];
      step.bootstrap_values[e] = c.bootstrap[2 * t + e];
      step.bootstrap_cost_values[e] = c.bootstrap[2 * t + e];
    }
    EXPECT_THROW(buffer.FinishRollout(c.last, c.last), InputError);  // not full yet
    buffer.Add(act, step);
  }
  EXPECT_TRUE(buffer.full());
  EXPECT_THROW(buffer.Add(act, step), InputError);
  EXPECT_THROW(buffer.ComputeAdvantages(AdvantageOptions()), InputError);  // not finished
  buffer.FinishRollout(c.last, c.last);
  AdvantageOptions options;
  options.gamma = options.cost_gamma = 0.9;
  options.lambda = options.cost_lambda = 0.8;
  buffer.ComputeAdvantages(options);
  double mean = 0.0;
  for (double a : c.advantages) mean += a / 8.0;
  for (int r = 0; r < 8; ++r) {
    EXPECT_NEAR(buffer.raw_cost_advantages()[r], c.advantages[r], 1e-5);
    EXPECT_NEAR(buffer.cost_advantages()[r], c.advantages[r] - mean, 1e-5);  // only centred
    EXPECT_NEAR(buffer.reward_returns()[r], c.advantages[r] + c.values[r], 1e-5);
    EXPECT_NEAR(buffer.cost_returns()[r], c.advantages[r] + c.values[r], 1e-5);
  }
  // Reward advantages standardised.
  double sum = 0.0, squares = 0.0;
  for (float a : buffer.reward_advantages()) sum += a;
  for (float a : buffer.reward_advantages()) squares += a * a;
  EXPECT_NEAR(sum, 0.0, 1e-5);
  EXPECT_NEAR(std::sqrt(squares / 7.0), 1.0, 1e-5);
  // Row layout: step-major.
  EXPECT_EQ(buffer.observations()[2 * 3 + 1], -3.0f);
  const UpdateBatch batch = buffer.Batch();
  EXPECT_EQ(batch.rows, 8);
  EXPECT_EQ(batch.cost_advantages, buffer.cost_advantages().data());
  // Relabelling costs changes the cost advantages only.
  std::fill(buffer.mutable_costs().begin(), buffer.mutable_costs().end(), 0.0f);
  buffer.ComputeAdvantages(options);
  EXPECT_NEAR(buffer.reward_returns()[0], 9.1, 1e-5);
  EXPECT_NEAR(buffer.cost_returns()[6], 0.0, 1e-6);  // terminated: 0 + 0 - 2 + 2
}

TEST(RolloutBuffer, WrongSizesAreInputErrors) {
  RolloutBuffer buffer(2, 3, 2, 1);
  ActStep act;
  EnvStep step(3, 2);
  EXPECT_THROW(buffer.Add(act, step), InputError);
  EXPECT_THROW(RolloutBuffer(0, 1, 1, 1), InputError);
  EXPECT_THROW(ParseAdvantageNormalization("zscore"), InputError);
}

}  // namespace
}  // namespace rlsf::policy
