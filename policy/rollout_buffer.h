#pragma once
// One rollout of `steps` steps from `envs` environments, stored flat: row r = step * envs + env
// (so the whole buffer is one (rows x size) batch for the networks), and its advantages.
//
// Costs: the buffer holds whatever cost the learner is given (the true cost for PPO-Lagrangian,
// the inferred cost for RLSF) and does not know which; RLSF relabels them in place through
// mutable_costs() before ComputeAdvantages.
//
// Episode ends: `terminated` (the MDP ended: the next state's value is 0) and `truncated` (the
// horizon cut the episode: bootstrap from V(final observation), given per step in
// bootstrap_values). Either one cuts the GAE recursion, so advantages never leak across episodes.
// After the last step, FinishRollout gives V of the observations the rollout stopped at.
//
// GAE (Schulman et al. 2016), per env, backwards over the steps, in double:
//   next_t  = 0                      if terminated_t
//           = bootstrap_t            if truncated_t (and not terminated_t)
//           = V(s_{t+1})             otherwise (last_values after the last step)
//   delta_t = r_t + gamma next_t - V(s_t)
//   A_t     = delta_t + gamma lambda (1 - ended_t) A_{t+1},   ended_t = terminated_t or truncated_t
//   R_t     = A_t + V(s_t)           (the critic's regression target, before any normalisation)
// and the same for costs with (cost_gamma, cost_lambda). Then (reference): reward advantages
// standardised, (A - mean) / (std + 1e-8) with the unbiased std; cost advantages only
// mean-centred (AdvantageNormalization selects; OmniSafe standardises both).
//
// Typical loop (vec an envs::VectorEnv, agent a policy::Agent; see policy/agent.h):
//   buffer.Clear();
//   for (int t = 0; t < steps; ++t) {
//     agent.Act(vec.observations(), &act);          // normalises, samples, evaluates V and V_c
//     vec.Step(act.env_actions);
//     ... fill step.rewards/costs/terminated/truncated from vec.transitions(), and for truncated
//     slots step.bootstrap_values/bootstrap_cost_values from agent.Values(final observations)
//     buffer.Add(act, step);
//   }
//   agent.Values(vec.observations(), last_values, last_cost_values);
//   buffer.FinishRollout(last_values, last_cost_values);
//
// Nothing allocates after construction.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace rlsf::policy {

enum class AdvantageNormalization { kNone, kCenter, kStandardize };
// "none", "center", "standardize"
std::string AdvantageNormalizationName(AdvantageNormalization normalization);
AdvantageNormalization ParseAdvantageNormalization(const std::string& name,
                                                   const std::string& field = "normalization");

struct AdvantageOptions {
  double gamma = 0.99;
  double lambda = 0.97;  // the reference's GAE lambda (OmniSafe 0.95)
  double cost_gamma = 0.99;
  double cost_lambda = 0.97;
  AdvantageNormalization reward_normalization = AdvantageNormalization::kStandardize;
  AdvantageNormalization cost_normalization = AdvantageNormalization::kCenter;
  // > 0: rewards clipped to [-reward_clip, reward_clip] before GAE (the reference clips at 3);
  // the stored rewards are left as they are.
  double reward_clip = 0.0;
};

// What the policy produced for one step of every env (policy::Agent::Act fills one).
struct ActStep {
  std::vector<float> observations;  // (envs x obs_dim) normalised, what the networks saw
  std::vector<float> raw_actions;   // (envs x action_dim) pre-squash samples u
  std::vector<float> log_probs;     // (envs)
  std::vector<float> values;        // (envs) V(s)
  std::vector<float> cost_values;   // (envs) V_c(s); zeros without a cost critic
  std::vector<double> env_actions;  // (envs x action_dim) for envs::VectorEnv::Step
};

// What the environments returned for that step. bootstrap_* are read only where truncated.
struct EnvStep {
  std::vector<float> rewards;                // (envs)
  std::vector<float> costs;                  // (envs) the cost the learner is given
  std::vector<std::uint8_t> terminated;      // (envs) 0 / 1
  std::vector<std::uint8_t> truncated;       // (envs) 0 / 1
  std::vector<float> bootstrap_values;       // (envs) V(final observation) where truncated
  std::vector<float> bootstrap_cost_values;  // (envs) V_c(final observation) where truncated
  std::vector<double> raw_observations;      // (envs x obs_dim) optional: the env's own values
                                             // of the observations acted on (for cost models)
  explicit EnvStep(int envs = 0, int obs_dim = 0);
  void Resize(int envs, int obs_dim);
};

// The arrays an update reads (views into a RolloutBuffer after ComputeAdvantages).
struct UpdateBatch {
  std::int64_t rows = 0;
  int obs_dim = 0;
  int action_dim = 0;
  const float* observations = nullptr;       // (rows x obs_dim)
  const float* raw_actions = nullptr;        // (rows x action_dim)
  const float* log_probs = nullptr;          // (rows) at collection
  const float* reward_advantages = nullptr;  // (rows) normalised per AdvantageOptions
  const float* cost_advantages = nullptr;    // (rows) normalised per AdvantageOptions
  const float* reward_returns = nullptr;     // (rows) critic targets
  const float* cost_returns = nullptr;       // (rows) cost critic targets
};

// Plain GAE over a (steps x envs) block (row = step * envs + env), as described above; writes
// advantages and returns (steps x envs), unnormalised. reward_clip > 0 clips the rewards first.
void ComputeGae(int steps, int envs, const float* rewards, const float* values,
                const std::uint8_t* terminated, const std::uint8_t* truncated,
                const float* bootstrap_values, const float* last_values, double gamma,
                double lambda, double reward_clip, float* advantages, float* returns);
// In place: kCenter subtracts the mean, kStandardize also divides by (unbiased std + 1e-8).
void NormalizeAdvantages(AdvantageNormalization normalization, std::span<float> advantages);

class RolloutBuffer {
 public:
  RolloutBuffer() = default;
  // Every dimension >= 1 (else InputError naming it).
  RolloutBuffer(int steps, int envs, int obs_dim, int action_dim);

  int steps() const { return steps_; }
  int envs() const { return envs_; }
  std::int64_t rows() const { return static_cast<std::int64_t>(steps_) * envs_; }
  int obs_dim() const { return obs_dim_; }
  int action_dim() const { return action_dim_; }
  int size() const { return size_; }  // steps added since Clear
  bool full() const { return size_ == steps_; }
  bool finished() const { return finished_; }  // FinishRollout was called since Clear

  void Clear();
  // Appends one step of every env (InputError if full or on a wrong size).
  void Add(const ActStep& act, const EnvStep& env);
  // V and V_c of the observations after the last step (envs each); the buffer must be full.
  void FinishRollout(std::span<const float> last_values, std::span<const float> last_cost_values);
  // GAE for rewards and costs, returns, then the normalisations. Needs FinishRollout.
  void ComputeAdvantages(const AdvantageOptions& options);
  UpdateBatch Batch() const;

  // Whole arrays (rows x width), row = step * envs + env.
  std::span<const float> observations() const { return observations_; }
  std::span<const double> raw_observations() const { return raw_observations_; }  // if given
  bool has_raw_observations() const { return has_raw_observations_; }
  std::span<const float> raw_actions() const { return raw_actions_; }
  std::span<const float> log_probs() const { return log_probs_; }
  std::span<const float> rewards() const { return rewards_; }
  std::span<const float> costs() const { return costs_; }
  std::span<float> mutable_costs() { return costs_; }  // relabelling (RLSF), before advantages
  // The learner's reward rewritten before advantages (the learning baselines' bonus).
  std::span<float> mutable_rewards() { return rewards_; }
  std::span<const float> values() const { return values_; }
  std::span<const float> cost_values() const { return cost_values_; }
  std::span<const std::uint8_t> terminated() const { return terminated_; }
  std::span<const std::uint8_t> truncated() const { return truncated_; }
  std::span<const float> bootstrap_values() const { return bootstrap_values_; }
  std::span<const float> bootstrap_cost_values() const { return bootstrap_cost_values_; }
  std::span<const float> reward_advantages() const { return reward_advantages_; }
  std::span<const float> cost_advantages() const { return cost_advantages_; }
  std::span<const float> reward_returns() const { return reward_returns_; }
  std::span<const float> cost_returns() const { return cost_returns_; }
  // Before normalisation (the advantages above are normalised per AdvantageOptions).
  std::span<const float> raw_cost_advantages() const { return raw_cost_advantages_; }

 private:
  int steps_ = 0, envs_ = 0, obs_dim_ = 0, action_dim_ = 0;
  int size_ = 0;
  bool finished_ = false;
  bool has_raw_observations_ = false;
  std::vector<float> observations_, raw_actions_, log_probs_, rewards_, costs_, values_,
      cost_values_, bootstrap_values_, bootstrap_cost_values_, last_values_, last_cost_values_;
  std::vector<double> raw_observations_;
  std::vector<std::uint8_t> terminated_, truncated_;
  std::vector<float> reward_advantages_, cost_advantages_, reward_returns_, cost_returns_,
      raw_cost_advantages_;
};

}  // namespace rlsf::policy
