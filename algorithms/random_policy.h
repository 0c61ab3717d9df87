#pragma once
// `algorithm: random`: the uniform random policy, the floor of the paper table's normalised return
// (R - R_random) / (R_PPOLag - R_random). Each iteration steps every env slot steps_per_env times
// with actions uniform in the task's bounds and reports the episodes that finished, as the other
// loops do (metrics.csv, summary.json); nothing is learnt. It takes the PPO configuration (env,
// run, seed, threads; the policy sections are ignored), so a PPO config with `algorithm=random`
// runs the same env settings.
//
// Reproducible and resumable: iteration i's actions come from a stream seeded by (seed, i), and a
// checkpoint holds the env slots' episodes in progress (algorithms/env_slots.h).

#include <memory>
#include <vector>

#include "algorithms/agent_runner.h"
#include "algorithms/env_slots.h"
#include "algorithms/train_config.h"
#include "algorithms/training.h"
#include "core/thread_pool.h"
#include "envs/environment.h"

namespace rlsf::algorithms {

class RandomPolicyLoop : public TrainingLoop {
 public:
  explicit RandomPolicyLoop(const PpoTrainConfig& config);

  std::string algorithm() const override { return "random"; }
  std::int64_t iteration() const override { return iteration_; }
  IterationReport RunIteration() override;
  void WriteCheckpoint(std::ostream& out) const override;
  void ReadCheckpoint(std::istream& in) override;
  JsonObject Summary() const override;
  EvaluationResult Evaluate(int episodes, bool deterministic, std::uint64_t seed) override;

 private:
  PpoTrainConfig config_;
  std::unique_ptr<envs::Environment> env_;
  ThreadPool pool_;
  EnvSlots slots_;
  std::vector<double> actions_;  // (num_envs x action_dim)
  std::int64_t iteration_ = 0;
  RolloutStatistics last_;
};

}  // namespace rlsf::algorithms
