#pragma once
// Everything a PPO / PPO-Lagrangian learner holds, in one object, so that a training loop is
// short: the policy, the reward and cost critics, the observation normaliser, the Lagrange
// multiplier, the updater (with its optimiser states) and the acting noise stream. Write/Read
// checkpoint all of it, so that a resumed run continues bit for bit.
//
//   policy::Agent agent(spec.obs_dim, spec.action_low, spec.action_high, options, run_seed);
//   policy::RolloutBuffer buffer(steps, num_envs, spec.obs_dim, spec.action_dim);
//   policy::ActStep act;
//   policy::EnvStep step(num_envs, spec.obs_dim);
//   for (int iteration = 0; ...; ++iteration) {
//     buffer.Clear();
//     for (int t = 0; t < steps; ++t) {
//       agent.Act(vec.observations(), num_envs, &act);  // updates the normaliser, samples, V, V_c
//       vec.Step(act.env_actions);
//       for (int e = 0; e < num_envs; ++e) {             // rewards, costs, flags of the step
//         const envs::Transition& tr = vec.transitions()[e];
//         step.rewards[e] = tr.reward;  step.costs[e] = tr.true_cost(access);
//         step.terminated[e] = tr.terminated;  step.truncated[e] = tr.truncated;
//       }
//       // Truncated slots bootstrap from their final observation (tr.observation):
//       //   agent.Values(final_observations, num_envs, step.bootstrap_values.data(),
//       //                step.bootstrap_cost_values.data());   (only the truncated rows are read)
//       buffer.Add(act, step);
//     }
//     agent.Values(vec.observations(), num_envs, last_values, last_cost_values);
//     buffer.FinishRollout(last_values, last_cost_values);
//     policy::UpdateReport report = agent.Update(&buffer, {episode_cost, cost_limit, mean_length});
//   }
//
// Modes: AgentOptions::use_cost false is plain PPO (no cost critic, lambda 0: V_c reads as 0);
// true is PPO-Lagrangian (whichever cost the buffer holds).
//
// Streams (all from run_seed): "policy.init", "critic.init", "cost_critic.init" (network
// initialisation), "policy.noise" (acting), "update" (minibatch order).

#include <cstdint>
#include <iosfwd>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "core/random.h"
#include "policy/gaussian_policy.h"
#include "policy/multiplier.h"
#include "policy/normalizer.h"
#include "policy/ppo_update.h"
#include "policy/rollout_buffer.h"
#include "policy/value_function.h"

namespace rlsf::policy {

struct AgentOptions {
  bool use_cost = true;  // false: plain PPO
  GaussianPolicyOptions policy;
  ValueFunctionOptions critic;  // both critics
  NormalizerOptions normalizer;
  AdvantageOptions advantages;
  UpdateOptions update;
  MultiplierOptions multiplier;
  // Threads of the acting passes (batches of a few rows run on the calling thread anyway).
  int acting_threads = 1;
};
// The RLSF reference: 3 x 256 ReLU networks, tanh squash, log-std 0, GAE 0.97, gamma 0.99,
// the reference update schedule and the softplus-Adam multiplier capped at 5, no observation
// normalisation (the reference has none).
AgentOptions ReferenceAgentOptions();

// What the multiplier rule and the trust region need beyond the buffer.
struct RolloutSummary {
  // Mean undiscounted episode cost of the episodes that finished in the rollout (NaN if none),
  // with the cost the learner is given (true or inferred).
  double episode_cost = std::numeric_limits<double>::quiet_NaN();
  double cost_limit = 0.0;  // c_max (+ delta for RLSF)
  double mean_episode_length = std::numeric_limits<double>::quiet_NaN();
  int horizon = 1000;  // the environment's episode horizon T (the reference multiplier target)
};

class Agent {
 public:
  Agent(int obs_dim, std::span<const double> action_low, std::span<const double> action_high,
        const AgentOptions& options, std::uint64_t run_seed);

  const AgentOptions& options() const { return options_; }
  int obs_dim() const { return policy_.obs_dim(); }
  int action_dim() const { return policy_.action_dim(); }

  // Collecting. observations: (count x obs_dim) values as the environments give them (the first
  // count rows are read; fewer values are an InputError). Updates the normaliser with them
  // (unless frozen), normalises, samples, and evaluates both critics; fills every field of `act`
  // (resized to count rows; allocates only when count changes).
  void Act(std::span<const double> observations, int count, ActStep* act);
  // Deterministic actions (tanh(mu) or clip(mu) in the box), no normaliser update: evaluation.
  void ActDeterministic(std::span<const double> observations, int count,
                        std::vector<double>* env_actions);
  // V and V_c (count each; cost_values may be null) of raw observations, normalised without
  // updating the statistics: bootstraps at truncation and at the end of the rollout. V_c is 0
  // without a cost critic.
  void Values(std::span<const double> observations, int count, float* values, float* cost_values);

  // GAE on the buffer (it must be finished), then: rules (a)/(c) update lambda from
  // rollout.episode_cost; the critics and the actor are updated with lambda; rule (b) updates
  // lambda from the fitted cost critic. report.lambda is the value the actor used; lambda() the
  // one for the next update.
  UpdateReport Update(RolloutBuffer* buffer, const RolloutSummary& rollout);

  double lambda() const { return options_.use_cost ? multiplier_.lambda() : 0.0; }

  // Where a non-finite value (NaN or Inf) sits in the learner's state, "" when nowhere: "the
  // policy's mean network", "the policy's log standard deviation", "the reward critic", "the cost
  // critic", "the observation normaliser" or "the Lagrange multiplier" (the first found).
  std::string NumericFault() const;

  GaussianPolicy& policy() { return policy_; }
  const GaussianPolicy& policy() const { return policy_; }
  ValueFunction& critic() { return critic_; }
  ValueFunction& cost_critic() { return cost_critic_; }  // empty network when !use_cost
  RunningNormalizer& normalizer() { return normalizer_; }
  const RunningNormalizer& normalizer() const { return normalizer_; }
  LagrangeMultiplier& multiplier() { return multiplier_; }
  PpoLagrangianUpdater& updater() { return updater_; }
  Rng& noise_rng() { return noise_rng_; }

  // Every piece of state: networks, log-std, normaliser, multiplier, optimiser moments, RNG
  // streams. Read expects the same options (architectures are checked: InputError otherwise).
  void Write(std::ostream& out) const;
  void Read(std::istream& in);

 private:
  void Normalize(std::span<const double> observations, int count, bool update);
  void NormalizeInto(std::span<const double> observations, int count, bool update, float* out);

  AgentOptions options_;
  GaussianPolicy policy_;
  ValueFunction critic_, cost_critic_;
  RunningNormalizer normalizer_;
  LagrangeMultiplier multiplier_;
  PpoLagrangianUpdater updater_;
  Rng noise_rng_;
  PolicyWorkspace acting_workspace_;
  MlpWorkspace acting_critic_workspace_;
  std::vector<float> normalized_;  // (count x obs_dim) scratch for Values / ActDeterministic
};

}  // namespace rlsf::policy
