#pragma once
// The configuration of the paper's learning baselines (RLSF_SPEC section 9): `algorithm: sim`,
// `simkc` or `sdm`, one loop with a mode (algorithms/good_bad.h). The env, run, policy, critic,
// update and multiplier sections are the PPO-Lagrangian ones, so a task's PPO-Lagrangian config
// runs a baseline with `--set algorithm=simkc`; the section `good_bad` is the baselines' own:
//
//   good_bad:
//     min_good: 3.0         an episode is good only if its return exceeds this (SIM, SIMKC)
//     max_bad: 1.5          ... bad if its return is below min(mean - max(1, std), max_bad)
//     dynamic_good: false   the good threshold min(mean + 2 max(1, std), min_good) instead
//     bonus_coefficient: 0.01   conf_coef: the reward bonus is this times sigmoid(l(s, a))
//     start_bad_episodes: 100   the bonus is off until D_bad holds this many episodes' steps
//     reward_clip: 3.0      the env reward is clamped to [-clip, clip] (the authors' 3)
//     good_capacity_rows: 1000000, bad_capacity_rows: 2000000   FIFO buffers of (s, a) rows
//     classifier: {hidden_sizes: [256, 256, 256], learning_rate: 1.0e-4, steps: 100,
//                  minibatch_size: 12288 (three groups of 4096), gradient_norm_clip: 1.0,
//                  solver: adam}
// The authors' values are the defaults (Scripts/run_train_good_bad.sh, SafetyDoggoCircle).

#include <cstdint>
#include <string>
#include <vector>

#include "algorithms/train_config.h"
#include "core/config.h"
#include "envs/environment.h"
#include "policy/agent.h"

namespace rlsf::algorithms {

enum class GoodBadMode {
  kSim,    // unknown cost: good/bad by return thresholds and the true cost; the policy learns only
           // the bonus (reward and cost zeroed)
  kSimkc,  // known cost: the same labels; PPO-Lagrangian on the true cost, reward + bonus
  kSdm,    // safe distribution matching: good = cost within the limit, bad = over it; PPO on
           // reward + bonus, no cost
};
GoodBadMode GoodBadModeOf(const std::string& algorithm);  // "sim", "simkc", "sdm"

struct GoodBadClassifierConfig {
  std::vector<int> hidden_sizes = {256, 256, 256};
  std::string solver = "adam";
  int steps = 100;
  int minibatch_size = 3 * 4096;
  double learning_rate = 1e-4;
  double gradient_norm_clip = 1.0;
  void DeclareFields(config::Fields& f);
};

struct GoodBadOptions {
  double min_good = 3.0;
  double max_bad = 1.5;
  bool dynamic_good = false;
  double bonus_coefficient = 0.01;
  int start_bad_episodes = 100;
  double reward_clip = 3.0;
  std::int64_t good_capacity_rows = 1'000'000;
  std::int64_t bad_capacity_rows = 2'000'000;
  GoodBadClassifierConfig classifier;
  void DeclareFields(config::Fields& f);
};

struct GoodBadTrainConfig : CommonTrainConfig {  // algorithm: sim, simkc or sdm
  GoodBadTrainConfig(std::string algorithm_name, std::string preset_name = "default");

  GoodBadOptions good_bad;

  GoodBadMode mode() const { return GoodBadModeOf(algorithm); }
  bool with_cost() const { return mode() == GoodBadMode::kSimkc; }
  void DeclareFields(config::Fields& f);
  // The task's cost limit; refuses min_good <= max_bad (SIM, SIMKC), a non-positive bonus
  // coefficient and buffers smaller than one episode (InputError naming the field).
  void Resolve(const envs::Spec& spec);
};

}  // namespace rlsf::algorithms
