#include "policy/agent.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "core/error.h"

namespace rlsf::policy {
namespace {

// A tiny contextual task run by hand (policy/ does not depend on envs/): observation s ~ N(0, I)
// (2 values), action a in [-1, 1], reward -(a - tanh(2 s_0))^2, cost 1[a > 0.3], episodes of 8
// steps (truncated), the next observation drawn afresh.
struct ToyTask {
  static constexpr int kObs = 2, kHorizon = 8;
  int envs;
  Rng rng;
  std::vector<double> observations;
  std::vector<int> steps;
  ToyTask(int num_envs, std::uint64_t seed)
      : envs(num_envs), rng(seed), observations(num_envs * kObs), steps(num_envs, 0) {
    for (double& v : observations) v = rng.Normal();
  }
};

struct IterationResult {
  double mean_reward = 0.0;
  double cost_rate = 0.0;
  UpdateReport report;
};

IterationResult RunIteration(Agent* agent, ToyTask* task, RolloutBuffer* buffer,
                             double cost_limit) {
  ActStep act;
  EnvStep step(task->envs, ToyTask::kObs);
  step.raw_observations.clear();
  std::vector<double> finals(task->envs * ToyTask::kObs);
  IterationResult result;
  double episode_cost_sum = 0.0, episode_cost = 0.0;
  int episodes = 0;
  std::vector<double> running_cost(task->envs, 0.0);
  buffer->Clear();
  for (int t = 0; t < buffer->steps(); ++t) {
    agent->Act(task->observations, task->envs, &act);
    bool any_truncated = false;
    for (int e = 0; e < task->envs; ++e) {
      const double a = act.env_actions[e];
      const double target = std::tanh(2.0 * task->observations[e * ToyTask::kObs]);
      step.rewards[e] = static_cast<float>(-(a - target) * (a - target));
      step.costs[e] = a > 0.3 ? 1.0f : 0.0f;
      result.mean_reward += step.rewards[e];
      result.cost_rate += step.costs[e];
      running_cost[e] += step.costs[e];
      step.terminated[e] = 0;
      step.truncated[e] = ++task->steps[e] >= ToyTask::kHorizon;
      for (int j = 0; j < ToyTask::kObs; ++j) {
        task->observations[e * ToyTask::kObs + j] = task->rng.Normal();
        finals[e * ToyTask::kObs + j] = task->observations[e * ToyTask::kObs + j];
      }
      if (step.truncated[e]) {
        any_truncated = true;
        task->steps[e] = 0;
        episode_cost_sum += running_cost[e];
        running_cost[e] = 0.0;
        ++episodes;
        for (int j = 0; j < ToyTask::kObs; ++j) {
          task->observations[e * ToyTask::kObs + j] = task->rng.Normal();  // the next episode
        }
      }
    }
    if (any_truncated) {
      agent->Values(finals, task->envs, step.bootstrap_values.data(),
                    step.bootstrap_cost_values.data());
    }
    buffer->Add(act, step);
  }
  std::vector<float> last(task->envs), last_cost(task->envs);
  agent->Values(task->observations, task->envs, last.data(), last_cost.data());
  buffer->FinishRollout(last, last_cost);
  episode_cost = episodes > 0 ? episode_cost_sum / episodes : std::nan("");
  RolloutSummary summary;
  summary.episode_cost = episode_cost;
  summary.cost_limit = cost_limit;
  summary.mean_episode_length = ToyTask::kHorizon;
  summary.horizon = ToyTask::kHorizon;
  result.report = agent->Update(buffer, summary);
  const double rows = static_cast<double>(buffer->rows());
  result.mean_reward /= rows;
  result.cost_rate /= rows;
  return result;
}

AgentOptions ToyOptions(bool use_cost) {
  AgentOptions options;
  options.use_cost = use_cost;
  options.policy.hidden_sizes = {16};
  options.policy.squash = ActionSquash::kClip;
  options.critic.hidden_sizes = {16};
  options.update = ReferenceUpdateOptions();
  options.update.actor = AdamSchedule{3e-3, 4, 64, 1.0};
  options.update.critic = AdamSchedule{3e-3, 4, 64, 1.0};
  options.update.target_kl = 0.05;
  options.update.threads = 1;
  options.advantages.gamma = options.advantages.cost_gamma = 0.9;
  options.multiplier.rule = MultiplierRule::kGradientAscent;
  options.multiplier.gradient_ascent_learning_rate = 0.5;
  return options;
}

TEST(Agent, PpoLearnsTheToyTaskAndPpoLagrangianLowersTheCost) {
  const double limit = 0.2;  // per episode of 8 steps
  Agent ppo(ToyTask::kObs, std::vector<double>{-1.0}, std::vector<double>{1.0}, ToyOptions(false),
            1);
  Agent lag(ToyTask::kObs, std::vector<double>{-1.0}, std::vector<double>{1.0}, ToyOptions(true),
            1);
  ToyTask ppo_task(8, 5), lag_task(8, 5);
  RolloutBuffer buffer(32, 8, ToyTask::kObs, 1);
  IterationResult ppo_first = RunIteration(&ppo, &ppo_task, &buffer, limit);
  IterationResult ppo_last, lag_last;
  for (int k = 0; k < 40; ++k) ppo_last = RunIteration(&ppo, &ppo_task, &buffer, limit);
  for (int k = 0; k < 41; ++k) lag_last = RunIteration(&lag, &lag_task, &buffer, limit);
  // PPO learns: the mean reward rises clearly (about -0.9 at the start for a policy of std 1).
  EXPECT_GT(ppo_last.mean_reward, ppo_first.mean_reward + 0.3)
      << ppo_first.mean_reward << " -> " << ppo_last.mean_reward;
  // PPO-Lagrangian pays for lower cost: fewer steps above 0.3 than PPO, and a positive lambda.
  EXPECT_LT(lag_last.cost_rate, 0.6 * ppo_last.cost_rate)
      << "PPO " << ppo_last.cost_rate << ", PPO-Lagrangian " << lag_last.cost_rate;
  EXPECT_GT(lag.lambda(), 0.0);
  EXPECT_EQ(ppo.lambda(), 0.0);
}

TEST(Agent, CheckpointRoundTripResumesBitForBit) {
  for (const MultiplierRule rule :
       {MultiplierRule::kSoftplusAdam, MultiplierRule::kPid, MultiplierRule::kGradientAscent}) {
    AgentOptions options = ToyOptions(true);
    options.multiplier.rule = rule;
    Agent a(ToyTask::kObs, std::vector<double>{-1.0}, std::vector<double>{1.0}, options, 7);
    ToyTask task(4, 3);
    RolloutBuffer buffer(16, 4, ToyTask::kObs, 1);
    for (int k = 0; k < 2; ++k) RunIteration(&a, &task, &buffer, 0.5);
    std::stringstream checkpoint;
    a.Write(checkpoint);
    ToyTask task_copy = task;
    // Continue the original.
    std::vector<IterationResult> original;
    for (int k = 0; k < 2; ++k) original.push_back(RunIteration(&a, &task, &buffer, 0.5));
    // A fresh agent (another seed) resumed from the checkpoint.
    Agent b(ToyTask::kObs, std::vector<double>{-1.0}, std::vector<double>{1.0}, options, 12345);
    b.Read(checkpoint);
    for (int k = 0; k < 2; ++k) {
      const IterationResult resumed = RunIteration(&b, &task_copy, &buffer, 0.5);
      EXPECT_EQ(resumed.mean_reward, original[k].mean_reward) << MultiplierRuleName(rule);
      EXPECT_EQ(resumed.report.actor_loss_after, original[k].report.actor_loss_after);
      EXPECT_EQ(resumed.report.value_loss_after, original[k].report.value_loss_after);
    }
    EXPECT_EQ(a.policy().Parameters(), b.policy().Parameters());
    EXPECT_EQ(a.lambda(), b.lambda());
    EXPECT_EQ(a.normalizer().count(), b.normalizer().count());
    // A checkpoint of a plain PPO agent does not load into a PPO-Lagrangian one.
    Agent plain(ToyTask::kObs, std::vector<double>{-1.0}, std::vector<double>{1.0},
                ToyOptions(false), 7);
    std::stringstream plain_checkpoint;
    plain.Write(plain_checkpoint);
    EXPECT_THROW(b.Read(plain_checkpoint), InputError);
  }
}

TEST(Agent, DeterministicActionsAndValuesDoNotTouchTheNormalizer) {
  Agent agent(ToyTask::kObs, std::vector<double>{-2.0}, std::vector<double>{2.0}, ToyOptions(true),
              1);
  const std::vector<double> obs = {0.1, 0.2, -0.3, 0.4};
  std::vector<double> actions;
  agent.ActDeterministic(obs, 2, &actions);
  ASSERT_EQ(actions.size(), 2u);
  float values[2], cost_values[2];
  agent.Values(obs, 2, values, cost_values);
  EXPECT_EQ(agent.normalizer().count(), 0);
  ActStep act;
  agent.Act(obs, 2, &act);
  EXPECT_EQ(agent.normalizer().count(), 2);
  EXPECT_EQ(act.env_actions.size(), 2u);
  EXPECT_THROW(agent.Act(obs, 3, &act), InputError);  // 4 values are not 3 rows of 2
}

}  // namespace
}  // namespace rlsf::policy
