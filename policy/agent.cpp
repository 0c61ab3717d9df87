#include "policy/agent.h"

#include <fmt/format.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <istream>
#include <ostream>

#include "core/check.h"
#include "core/error.h"
#include "core/serialize.h"

namespace rlsf::policy {
namespace {

template <typename T>
void Resize(std::vector<T>* values, std::size_t size) {
  if (values->size() != size) values->resize(size);
}

GaussianPolicy MakePolicy(int obs_dim, std::span<const double> low, std::span<const double> high,
                          const AgentOptions& options, std::uint64_t run_seed) {
  Rng rng(run_seed, "policy.init");
  return GaussianPolicy(obs_dim, low, high, options.policy, &rng);
}

ValueFunction MakeCritic(int obs_dim, const AgentOptions& options, std::uint64_t run_seed,
                         const char* stream) {
  Rng rng(run_seed, stream);
  return ValueFunction(obs_dim, options.critic, &rng);
}

}  // namespace

AgentOptions ReferenceAgentOptions() {
  AgentOptions options;
  options.use_cost = true;
  options.policy = ReferencePolicyOptions();
  options.critic = ReferenceValueFunctionOptions();
  options.normalizer.enabled = false;
  options.advantages = AdvantageOptions();  // gamma 0.99, GAE 0.97, standardise / centre
  options.update = ReferenceUpdateOptions();
  options.multiplier = MultiplierOptions();  // softplus-Adam, lr 0.01, cap 5
  return options;
}

Agent::Agent(int obs_dim, std::span<const double> action_low, std::span<const double> action_high,
             const AgentOptions& options, std::uint64_t run_seed)
    : options_(options),
      policy_(MakePolicy(obs_dim, action_low, action_high, options, run_seed)),
      critic_(MakeCritic(obs_dim, options, run_seed, "critic.init")),
      normalizer_(obs_dim, options.normalizer),
      multiplier_(options.multiplier),
      updater_(options.update, DeriveSeed(run_seed, "update")),
      noise_rng_(run_seed, "policy.noise"),
      acting_workspace_(MlpWorkspace::Options{options.acting_threads, MlpKernel::kAuto}),
      acting_critic_workspace_(MlpWorkspace::Options{options.acting_threads, MlpKernel::kAuto}) {
  if (options.use_cost) cost_critic_ = MakeCritic(obs_dim, options, run_seed, "cost_critic.init");
}

void Agent::Normalize(std::span<const double> observations, int count, bool update) {
  const std::size_t size = static_cast<std::size_t>(std::max(count, 0)) * obs_dim();
  Resize(&normalized_, size);
  NormalizeInto(observations, count, update, normalized_.data());
}

void Agent::NormalizeInto(std::span<const double> observations, int count, bool update,
                          float* out) {
  const std::size_t size = static_cast<std::size_t>(std::max(count, 0)) * obs_dim();
  if (count < 0 || observations.size() < size) {
    throw InputError("observations", fmt::format("{} values", observations.size()),
                     fmt::format("{} rows of {} values", count, obs_dim()));
  }
  if (update) normalizer_.Update(observations.data(), count);
  normalizer_.Normalize(observations.data(), count, out);
}

void Agent::Act(std::span<const double> observations, int count, ActStep* act) {
  RLSF_CHECK(act != nullptr);
  const std::size_t rows = static_cast<std::size_t>(std::max(count, 0));
  const int a = action_dim();
  Resize(&act->observations, rows * obs_dim());
  NormalizeInto(observations, count, true, act->observations.data());
  Resize(&act->raw_actions, rows * a);
  Resize(&act->log_probs, rows);
  Resize(&act->env_actions, rows * a);
  Resize(&act->values, rows);
  Resize(&act->cost_values, rows);
  policy_.Sample(act->observations.data(), count, &noise_rng_, &acting_workspace_,
                 act->raw_actions.data(), act->log_probs.data(), act->env_actions.data());
  critic_.Predict(act->observations.data(), count, &acting_critic_workspace_, act->values.data());
  if (options_.use_cost) {
    cost_critic_.Predict(act->observations.data(), count, &acting_critic_workspace_,
                         act->cost_values.data());
  } else {
    std::fill(act->cost_values.begin(), act->cost_values.end(), 0.0f);
  }
}

void Agent::ActDeterministic(std::span<const double> observations, int count,
                             std::vector<double>* env_actions) {
  RLSF_CHECK(env_actions != nullptr);
  Normalize(observations, count, false);
  Resize(env_actions, static_cast<std::size_t>(count) * action_dim());
  policy_.DeterministicAction(normalized_.data(), count, &acting_workspace_, env_actions->data());
}

void Agent::Values(std::span<const double> observations, int count, float* values,
                   float* cost_values) {
  RLSF_CHECK(values != nullptr);
  Normalize(observations, count, false);
  critic_.Predict(normalized_.data(), count, &acting_critic_workspace_, values);
  if (cost_values != nullptr) {
    if (options_.use_cost) {
      cost_critic_.Predict(normalized_.data(), count, &acting_critic_workspace_, cost_values);
    } else {
      std::fill(cost_values, cost_values + count, 0.0f);
    }
  }
}

UpdateReport Agent::Update(RolloutBuffer* buffer, const RolloutSummary& rollout) {
  RLSF_CHECK(buffer != nullptr);
  buffer->ComputeAdvantages(options_.advantages);
  if (options_.use_cost && !multiplier_.UsesCostValues()) {
    MultiplierInputs inputs;
    inputs.episode_cost = rollout.episode_cost;
    inputs.cost_limit = rollout.cost_limit;
    multiplier_.Update(inputs);
  }
  UpdateContext context;
  context.lambda = lambda();
  context.episode_cost = rollout.episode_cost;
  context.cost_limit = rollout.cost_limit;
  context.mean_episode_length = rollout.mean_episode_length;
  UpdateReport report = updater_.Update(buffer->Batch(), context, &policy_, &critic_,
                                        options_.use_cost ? &cost_critic_ : nullptr);
  if (options_.use_cost && multiplier_.UsesCostValues()) {
    MultiplierInputs inputs;
    inputs.episode_cost = rollout.episode_cost;
    inputs.cost_limit = rollout.cost_limit;
    inputs.cost_values = updater_.last_cost_values();
    inputs.cost_gamma = options_.advantages.cost_gamma;
    inputs.horizon = rollout.horizon;
    multiplier_.Update(inputs);
  }
  return report;
}

void Agent::Write(std::ostream& out) const {
  BinaryWriter writer(out);
  writer.Tag("rlsf.policy_agent.v1");
  writer.Pod<std::uint8_t>(options_.use_cost ? 1 : 0);
  policy_.Write(out);
  critic_.Write(out);
  if (options_.use_cost) cost_critic_.Write(out);
  normalizer_.Write(out);
  multiplier_.Write(out);
  updater_.Write(out);
  writer.Tag("noise_rng");
  for (const std::uint64_t word : noise_rng_.state()) writer.Pod(word);
  writer.Tag("end");
}

void Agent::Read(std::istream& in) {
  BinaryReader reader(in, "policy agent checkpoint");
  reader.ExpectTag("rlsf.policy_agent.v1");
  const bool use_cost = reader.Pod<std::uint8_t>("use_cost") != 0;
  if (use_cost != options_.use_cost) {
    throw InputError("policy agent checkpoint", use_cost ? "with a cost critic" : "plain PPO",
                     options_.use_cost ? "a PPO-Lagrangian agent (use_cost)" : "a plain PPO agent");
  }
  policy_.ReadParameters(in);
  critic_.ReadParameters(in);
  if (options_.use_cost) cost_critic_.ReadParameters(in);
  normalizer_.Read(in);
  multiplier_.Read(in);
  updater_.Read(in);
  reader.ExpectTag("noise_rng");
  Rng::State state{};
  for (std::uint64_t& word : state) word = reader.Pod<std::uint64_t>("noise_rng");
  noise_rng_.set_state(state);
  reader.ExpectTag("end");
}

namespace {

template <typename T>
bool AllFinite(std::span<const T> values) {
  return Eigen::Map<const Eigen::Array<T, Eigen::Dynamic, 1>>(
             values.data(), static_cast<Eigen::Index>(values.size()))
      .allFinite();
}

}  // namespace

std::string Agent::NumericFault() const {
  if (!AllFinite(policy_.mean_network().parameters())) return "the policy's mean network";
  if (!AllFinite(policy_.log_std())) return "the policy's log standard deviation";
  if (!AllFinite(critic_.network().parameters())) return "the reward critic";
  if (options_.use_cost && !AllFinite(cost_critic_.network().parameters())) {
    return "the cost critic";
  }
  if (!AllFinite(normalizer_.mean()) || !AllFinite(normalizer_.m2())) {
    return "the observation normaliser";
  }
  if (!std::isfinite(lambda())) return "the Lagrange multiplier";
  return "";
}

}  // namespace rlsf::policy
