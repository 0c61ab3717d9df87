#include "policy/rollout_buffer.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/check.h"
#include "core/error.h"

namespace rlsf::policy {
namespace {

void CheckSize(const char* field, std::size_t size, std::size_t expected) {
  if (size != expected) {
    throw InputError(field, fmt::format("{} values", size), fmt::format("{} values", expected));
  }
}

}  // namespace

std::string AdvantageNormalizationName(AdvantageNormalization normalization) {
  switch (normalization) {
    case AdvantageNormalization::kNone:
      return "none";
    case AdvantageNormalization::kCenter:
      return "center";
    case AdvantageNormalization::kStandardize:
      return "standardize";
  }
  return "unknown";
}

AdvantageNormalization ParseAdvantageNormalization(const std::string& name,
                                                   const std::string& field) {
  if (name == "none") return AdvantageNormalization::kNone;
  if (name == "center") return AdvantageNormalization::kCenter;
  if (name == "standardize") return AdvantageNormalization::kStandardize;
  throw InputError(field, name, "none, center or standardize");
}

EnvStep::EnvStep(int envs, int obs_dim) { Resize(envs, obs_dim); }

void EnvStep::Resize(int envs, int obs_dim) {
  const auto n = static_cast<std::size_t>(std::max(envs, 0));
  rewards.assign(n, 0.0f);
  costs.assign(n, 0.0f);
  terminated.assign(n, 0);
  truncated.assign(n, 0);
  bootstrap_values.assign(n, 0.0f);
  bootstrap_cost_values.assign(n, 0.0f);
  raw_observations.assign(n * static_cast<std::size_t>(std::max(obs_dim, 0)), 0.0);
}

void ComputeGae(int steps, int envs, const float* rewards, const float* values,
                const std::uint8_t* terminated, const std::uint8_t* truncated,
                const float* bootstrap_values, const float* last_values, double gamma,
                double lambda, double reward_clip, float* advantages, float* returns) {
  for (int e = 0; e < envs; ++e) {
    double next_advantage = 0.0;
    double next_value = last_values[e];
    for (int t = steps - 1; t >= 0; --t) {
      const std::size_t r = static_cast<std::size_t>(t) * envs + e;
      double reward = rewards[r];
      if (reward_clip > 0.0) reward = std::clamp(reward, -reward_clip, reward_clip);
      double bootstrap = next_value;
      bool ended = false;
      if (terminated[r] != 0) {
        bootstrap = 0.0;
        ended = true;
      } else if (truncated[r] != 0) {
        bootstrap = bootstrap_values[r];
        ended = true;
      }
      const double value = values[r];
      const double delta = reward + gamma * bootstrap - value;
      const double advantage = delta + (ended ? 0.0 : gamma * lambda * next_advantage);
      advantages[r] = static_cast<float>(advantage);
      returns[r] = static_cast<float>(advantage + value);
      next_advantage = advantage;
      next_value = value;
    }
  }
}

void NormalizeAdvantages(AdvantageNormalization normalization, std::span<float> advantages) {
  if (normalization == AdvantageNormalization::kNone || advantages.empty()) return;
  double sum = 0.0;
  for (const float a : advantages) sum += a;
  const double mean = sum / static_cast<double>(advantages.size());
  double scale = 1.0;
  if (normalization == AdvantageNormalization::kStandardize) {
    double squares = 0.0;
    for (const float a : advantages) squares += (a - mean) * (a - mean);
    const double n = static_cast<double>(advantages.size());
    const double std = n > 1 ? std::sqrt(squares / (n - 1.0)) : 0.0;
    scale = 1.0 / (std + 1e-8);
  }
  for (float& a : advantages) a = static_cast<float>((a - mean) * scale);
}

RolloutBuffer::RolloutBuffer(int steps, int envs, int obs_dim, int action_dim)
    : steps_(steps), envs_(envs), obs_dim_(obs_dim), action_dim_(action_dim) {
  auto check = [](const char* field, int value) {
    if (value < 1) throw InputError(field, std::to_string(value), "at least 1");
  };
  check("rollout steps", steps);
  check("num_envs", envs);
  check("obs_dim", obs_dim);
  check("action_dim", action_dim);
  const auto n = static_cast<std::size_t>(rows());
  observations_.resize(n * obs_dim);
  raw_observations_.resize(n * obs_dim);
  raw_actions_.resize(n * action_dim);
  for (auto* v : {&log_probs_, &rewards_, &costs_, &values_, &cost_values_, &bootstrap_values_,
                  &bootstrap_cost_values_, &reward_advantages_, &cost_advantages_, &reward_returns_,
                  &cost_returns_, &raw_cost_advantages_}) {
    v->assign(n, 0.0f);
  }
  terminated_.assign(n, 0);
  truncated_.assign(n, 0);
  last_values_.assign(envs, 0.0f);
  last_cost_values_.assign(envs, 0.0f);
}

void RolloutBuffer::Clear() {
  size_ = 0;
  finished_ = false;
  has_raw_observations_ = false;
}

void RolloutBuffer::Add(const ActStep& act, const EnvStep& env) {
  if (full()) {
    throw InputError("rollout buffer", fmt::format("step {} of {}", size_ + 1, steps_),
                     "at most the buffer's steps (Clear it before the next rollout)");
  }
  const auto envs = static_cast<std::size_t>(envs_);
  CheckSize("act.observations", act.observations.size(), envs * obs_dim_);
  CheckSize("act.raw_actions", act.raw_actions.size(), envs * action_dim_);
  CheckSize("act.log_probs", act.log_probs.size(), envs);
  CheckSize("act.values", act.values.size(), envs);
  CheckSize("act.cost_values", act.cost_values.size(), envs);
  CheckSize("step.rewards", env.rewards.size(), envs);
  CheckSize("step.costs", env.costs.size(), envs);
  CheckSize("step.terminated", env.terminated.size(), envs);
  CheckSize("step.truncated", env.truncated.size(), envs);
  CheckSize("step.bootstrap_values", env.bootstrap_values.size(), envs);
  CheckSize("step.bootstrap_cost_values", env.bootstrap_cost_values.size(), envs);
  const bool raw = !env.raw_observations.empty();
  if (raw) CheckSize("step.raw_observations", env.raw_observations.size(), envs * obs_dim_);
  if (size_ == 0) has_raw_observations_ = raw;
  if (raw != has_raw_observations_) {
    throw InputError("step.raw_observations", raw ? "given" : "empty",
                     "given for every step of a rollout or for none");
  }
  const std::size_t row = static_cast<std::size_t>(size_) * envs;
  std::memcpy(observations_.data() + row * obs_dim_, act.observations.data(),
              sizeof(float) * envs * obs_dim_);
  if (raw) {
    std::memcpy(raw_observations_.data() + row * obs_dim_, env.raw_observations.data(),
                sizeof(double) * envs * obs_dim_);
  }
  std::memcpy(raw_actions_.data() + row * action_dim_, act.raw_actions.data(),
              sizeof(float) * envs * action_dim_);
  auto copy = [&](std::vector<float>* to, const std::vector<float>& from) {
    std::memcpy(to->data() + row, from.data(), sizeof(float) * envs);
  };
  copy(&log_probs_, act.log_probs);
  copy(&values_, act.values);
  copy(&cost_values_, act.cost_values);
  copy(&rewards_, env.rewards);
  copy(&costs_, env.costs);
  copy(&bootstrap_values_, env.bootstrap_values);
  copy(&bootstrap_cost_values_, env.bootstrap_cost_values);
  std::memcpy(terminated_.data() + row, env.terminated.data(), envs);
  std::memcpy(truncated_.data() + row, env.truncated.data(), envs);
  ++size_;
  finished_ = false;
}

void RolloutBuffer::FinishRollout(std::span<const float> last_values,
                                  std::span<const float> last_cost_values) {
  if (!full()) {
    throw InputError("rollout buffer", fmt::format("{} of {} steps", size_, steps_),
                     "a full rollout before FinishRollout");
  }
  CheckSize("last_values", last_values.size(), envs_);
  CheckSize("last_cost_values", last_cost_values.size(), envs_);
  std::copy(last_values.begin(), last_values.end(), last_values_.begin());
  std::copy(last_cost_values.begin(), last_cost_values.end(), last_cost_values_.begin());
  finished_ = true;
}

void RolloutBuffer::ComputeAdvantages(const AdvantageOptions& options) {
  if (!finished_) {
    throw InputError("rollout buffer", "not finished",
                     "FinishRollout(last values) before ComputeAdvantages");
  }
  ComputeGae(steps_, envs_, rewards_.data(), values_.data(), terminated_.data(), truncated_.data(),
             bootstrap_values_.data(), last_values_.data(), options.gamma, options.lambda,
             options.reward_clip, reward_advantages_.data(), reward_returns_.data());
  ComputeGae(steps_, envs_, costs_.data(), cost_values_.data(), terminated_.data(),
             truncated_.data(), bootstrap_cost_values_.data(), last_cost_values_.data(),
             options.cost_gamma, options.cost_lambda, 0.0, raw_cost_advantages_.data(),
             cost_returns_.data());
  NormalizeAdvantages(options.reward_normalization, reward_advantages_);
  cost_advantages_ = raw_cost_advantages_;
  NormalizeAdvantages(options.cost_normalization, cost_advantages_);
}

UpdateBatch RolloutBuffer::Batch() const {
  UpdateBatch batch;
  batch.rows = rows();
  batch.obs_dim = obs_dim_;
  batch.action_dim = action_dim_;
  batch.observations = observations_.data();
  batch.raw_actions = raw_actions_.data();
  batch.log_probs = log_probs_.data();
  batch.reward_advantages = reward_advantages_.data();
  batch.cost_advantages = cost_advantages_.data();
  batch.reward_returns = reward_returns_.data();
  batch.cost_returns = cost_returns_.data();
  return batch;
}

}  // namespace rlsf::policy
