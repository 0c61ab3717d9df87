#pragma once
// PPO (unconstrained) and PPO-Lagrangian with the true cost: the upper bound RLSF is measured
// against. One iteration: roll out env.steps_per_env steps of env.num_envs environments with the
// current policy (algorithms::AgentRunner: policy::Agent acts, EnvSlots step), hand the true cost
// to the learner (PPO-Lagrangian) or nothing (PPO), then policy::Agent::Update (GAE, multiplier,
// critics, actor; the form chosen by update.solver).
//
//   PpoTrainConfig config("ppo_lagrangian");
//   ... load it (algorithms/trainers.h), config.Resolve(spec) ...
//   PpoLagrangianLoop loop(config);
//   loop.Train(config.run.iterations, [](const IterationReport& r) { ...; return kContinue; });
//
// Metrics row (metrics.csv; the session appends wall_seconds):
//   iteration, env_steps, episodes (finished in the iteration), episode_return, episode_cost
//   (true), episode_length, violation_rate (violation steps / steps of those episodes),
//   cost_limit, learner_cost_limit (the limit the learner is given), lambda (used by this
//   update's actor), next_lambda (after the multiplier update),
//   value_loss, cost_value_loss (after the fits), actor_loss_before, actor_loss_after,
//   approx_kl, kl (exact mean KL), clip_fraction, entropy (at the result), actor_steps,
//   early_stopped (0/1), kl_backtracked (0/1), solver_lambda (trust-region form: the solver's
//   cost multiplier in lambda's units, else NaN).
// Episode figures are NaN in an iteration in which no episode finished.
//
// Episodes continue across iterations (as in RLtools, CleanRL, SB3); a checkpoint holds each
// slot's episode in progress (algorithms/env_slots.h), so resuming needs no reset.

#include <cstdint>
#include <string>

#include "algorithms/agent_runner.h"
#include "algorithms/lagrangian_steps.h"
#include "algorithms/train_config.h"
#include "algorithms/training.h"
#include "envs/environment.h"
#include "policy/agent.h"

namespace rlsf::algorithms {

class PpoLagrangianLoop : public TrainingLoop {
 public:
  // `config` resolved (PpoTrainConfig::Resolve). Builds the task, the env slots, the agent and
  // the buffer; InputError for a bad task or option.
  explicit PpoLagrangianLoop(const PpoTrainConfig& config);

  std::string algorithm() const override { return config_.algorithm; }
  std::int64_t iteration() const override { return record_.iteration; }
  IterationReport RunIteration() override;
  void WriteCheckpoint(std::ostream& out) const override;
  void ReadCheckpoint(std::istream& in) override;
  JsonObject Summary() const override;
  EvaluationResult Evaluate(int episodes, bool deterministic, std::uint64_t seed) override;
  std::string NumericFault() const override { return NumericFaultOf(runner_); }

  const PpoTrainConfig& config() const { return config_; }
  policy::Agent& agent() { return runner_.agent(); }
  const envs::Environment& environment() const { return runner_.environment(); }
  const policy::UpdateReport& last_update() const { return record_.last_update; }
  const RolloutStatistics& last_rollout() const { return record_.last_rollout; }
  std::uint64_t env_steps() const { return runner_.total_steps(); }

 private:
  PpoTrainConfig config_;
  AgentRunner runner_;
  LoopRecord record_;
};

}  // namespace rlsf::algorithms
