#pragma once
// The configuration of the PPO / PPO-Lagrangian training loops, declared once for YAML files,
// `--set` overrides, validation and the resolved config.yaml (core/config.h).
//
// config.yaml of `rlsf train` (top level; every key with its default in the resolved file):
//   algorithm: ppo_lagrangian      which loop (algorithms/trainers.h lists them)
//   preset: default                the defaults the rest starts from: default | reference |
//   omnisafe seed: 1                        the run seed (every stream derives from it) threads: 1
//   threads of env stepping and network passes (results are bit
//                                  for bit the same for a given count)
//   env:        name, num_envs, steps_per_env
//   constraint: cost_limit, learner_limit_offset (ppo_lagrangian)
//   run:        iterations, checkpoint_every_iterations, keep_checkpoints, progress, ...
//   policy:     the Gaussian policy (policy/gaussian_policy.h)
//   critic:     both critics (policy/value_function.h)
//   normalizer: running observation normalisation (policy/normalizer.h)
//   advantages: GAE and its normalisation (policy/rollout_buffer.h)
//   update:     the PPO-Lagrangian update, its three forms (policy/ppo_update.h)
//   multiplier: the Lagrange multiplier rule (policy/multiplier.h; ppo_lagrangian only)
//
// A later loop (RLSF) reuses these sections and adds its own (cost_model, feedback, selector,
// ...) in its own root struct: DeclareEnvRunAndAgent below declares the shared part.

#include <cstdint>
#include <string>

#include "core/config.h"
#include "core/progress.h"
#include "cost_learning/overestimation.h"
#include "envs/environment.h"
#include "policy/agent.h"

namespace rlsf::algorithms {

struct EnvOptions {
  std::string name = "pendulum";
  int num_envs = 4;
  int steps_per_env = 1024;  // rollout steps of each env per iteration
  void DeclareFields(config::Fields& f);
};

// The constraint J_c(pi) = E[sum_t c_t] <= cost_limit (per episode, undiscounted true cost), and
// the limit the learner is given: cost_limit + learner_limit_offset. A Lagrangian method settles
// with J oscillating around the limit it is given; an offset < 0 is a safety margin that keeps it
// below the task's limit; RLSF's threshold bonus delta (>= 0, RLSF_SPEC.md corollary 1) is the
// other sign.
struct ConstraintOptions {
  double cost_limit = -1.0;  // -1: the task's default (Spec::default_cost_limit), resolved
  double learner_limit_offset = 0.0;
  // Not a key: true declares learner_limit_offset as `threshold_bonus` (>= 0), RLSF's delta.
  bool offset_is_threshold_bonus = false;
  // RLSF's adaptive bonus (section adaptive_bonus, declared when with_adaptive_bonus): the limit
  // becomes rho_hat * cost_limit + delta (cost_learning/overestimation.h).
  cost_learning::OverestimationOptions adaptive_bonus;
  bool with_adaptive_bonus = false;  // not a key
  double learner_cost_limit() const { return cost_limit + learner_limit_offset; }
  // with_offset: declare learner_limit_offset (loops that learn against a cost).
  void DeclareFields(config::Fields& f, bool with_offset);
};

struct RunOptions {
  std::int64_t iterations = 100;
  std::int64_t checkpoint_every_iterations = 10;  // 0: only at the end and on interrupt
  int keep_checkpoints = 2;                       // the newest ones kept in checkpoints/
  ProgressMode progress = ProgressMode::kAuto;
  double progress_line_seconds = 0.0;  // plain-line mode: least time between lines
  void DeclareFields(config::Fields& f);
};

// The sections policy, critic, normalizer, advantages, update (and multiplier when with_cost) of
// an AgentOptions. update.threads and acting_threads are not keys: they follow `threads`.
void DeclareAgentFields(config::Fields& f, policy::AgentOptions* agent, bool with_cost);

// The preset defaults ("default", "reference", "omnisafe") applied to env and agent before the
// YAML; InputError for another name.
void ApplyPreset(const std::string& preset, EnvOptions* env, policy::AgentOptions* agent);
const std::vector<std::string>& PresetNames();

// The configuration of algorithms "ppo" (use_cost false) and "ppo_lagrangian".
// What every training config holds at its root: the top-level keys algorithm, preset, seed,
// threads and the sections env, constraint, run, policy, critic, normalizer, advantages, update
// and (with_cost) multiplier. Each algorithm's config derives from it and adds its own sections.
struct CommonTrainConfig {
  std::string algorithm;
  std::string preset;
  std::uint64_t seed = 1;
  // The key `threads`: "auto" (the machine's cores) or a count; results are the same bits on any
  // count. `threads` holds the count it resolves to (ResolveThreads).
  std::string threads_setting = "auto";
  int threads = 1;
  EnvOptions env;
  ConstraintOptions constraint;
  RunOptions run;
  policy::AgentOptions agent;

  // The keys above; with_cost declares the learner's limit offset and the multiplier.
  void DeclareCommonFields(config::Fields& f, const std::string& algorithm_doc, bool with_cost);
  // threads from threads_setting; InputError naming `threads` for anything but "auto" or a
  // count in [1, 1024].
  void ResolveThreads();
};

struct PpoTrainConfig : CommonTrainConfig {
  explicit PpoTrainConfig(std::string algorithm_name = "ppo_lagrangian",
                          std::string preset_name = "default");

  bool with_cost() const { return algorithm != "ppo"; }
  void DeclareFields(config::Fields& f);
  // After loading: the task's cost limit for -1, thread counts into the agent, checks that need
  // the task (InputError naming the key).
  void Resolve(const envs::Spec& spec);
};

}  // namespace rlsf::algorithms
