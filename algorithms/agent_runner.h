#pragma once
// A policy::Agent acting in the env slots of one task: the collection, update, evaluation and
// checkpoint steps that every on-policy loop shares (PPO, PPO-Lagrangian with the true cost, RLSF
// with an inferred one). What the learner is given as cost is the caller's choice, made here in
// one place: CostFeed::kTrueCost copies the true cost into the rollout buffer (the true-cost
// baselines); CostFeed::kNone leaves zeros, to be replaced by the caller (RLSF relabels the buffer
// with its classifier's c_hat through buffer().mutable_costs() before Update).
//
//   AgentRunner runner(task, num_envs, steps_per_env, seed, threads, agent_options);
//   runner.Collect(CostFeed::kNone, observer);     // one rollout, the buffer finished
//   ... relabel runner.buffer().mutable_costs() ...
//   policy::UpdateReport u = runner.Update(summary);
//
// A StepObserver sees every step as it happens (the actions taken and the transitions), for
// loops that record what the learner does not keep (RLSF's trajectories).

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "algorithms/env_slots.h"
#include "algorithms/training.h"
#include "core/serialize.h"
#include "core/thread_pool.h"
#include "envs/environment.h"
#include "policy/agent.h"
#include "policy/rollout_buffer.h"

namespace rlsf::algorithms {

// Figures of the episodes that finished in one rollout.
struct RolloutStatistics {
  int episodes = 0;
  double episode_return = 0.0;  // means; NaN when no episode finished
  double episode_cost = 0.0;    // true cost
  double episode_length = 0.0;
  double violation_rate = 0.0;  // violation steps / steps
};
RolloutStatistics Summarize(std::span<const envs::EpisodeStats> episodes);
// The figures of evaluation episodes (at least one), in the order they finished.
EvaluationResult EvaluationOf(std::span<const envs::EpisodeStats> episodes, double cost_limit);

enum class CostFeed {
  kTrueCost,  // the buffer's costs are the true costs (true-cost baselines)
  kNone,      // zeros: the caller writes the learner's cost before Update
};

// Step t of the rollout: env_actions (num_envs x action_dim) were taken and gave `transitions`
// (their observations are the ones after the step, before any auto-reset).
using StepObserver = std::function<void(int t, std::span<const double> env_actions,
                                        std::span<const envs::Transition> transitions)>;

class AgentRunner {
 public:
  // InputError for an unknown task ("env.name") or a bad count.
  AgentRunner(const std::string& task, int num_envs, int steps_per_env, std::uint64_t seed,
              int threads, const policy::AgentOptions& agent_options);

  // One rollout of steps_per_env steps of every env into buffer() (cleared first, finished at
  // the end); the finished episodes are in finished_episodes() until the next Collect.
  void Collect(CostFeed feed, const StepObserver& observer = {});
  RolloutStatistics Finished() const { return Summarize(slots_.finished_episodes()); }
  std::span<const envs::EpisodeStats> finished_episodes() const {
    return slots_.finished_episodes();
  }
  policy::UpdateReport Update(const policy::RolloutSummary& rollout) {
    return agent_.Update(&buffer_, rollout);
  }

  // The current policy on fresh episodes (their own seed stream, the learner left as it was).
  EvaluationResult Evaluate(int episodes, bool deterministic, std::uint64_t seed,
                            double cost_limit);

  const envs::Environment& environment() const { return *env_; }
  // What each slot acts on next: (num_envs x obs_dim), raw (before the policy's normaliser).
  std::span<const double> observations() const { return slots_.observations(); }
  const envs::Spec& spec() const { return env_->spec(); }
  int num_envs() const { return slots_.num_envs(); }
  int steps_per_env() const { return steps_per_env_; }
  policy::Agent& agent() { return agent_; }
  const policy::Agent& agent() const { return agent_; }
  policy::RolloutBuffer& buffer() { return buffer_; }
  ThreadPool& pool() { return pool_; }
  std::uint64_t total_steps() const { return slots_.total_steps(); }
  // What replays each slot's last finished episode (EnvSlots::set_keep_replays).
  void set_keep_replays(bool keep) { slots_.set_keep_replays(keep); }
  const EnvSlots::EpisodeReplay& last_finished(int slot) const {
    return slots_.last_finished(slot);
  }

  // The agent and the episodes in progress.
  void Write(std::ostream& out) const;
  void Read(std::istream& in, BinaryReader* reader);

 private:
  std::unique_ptr<envs::Environment> env_;
  int steps_per_env_;
  ThreadPool pool_;
  EnvSlots slots_;
  policy::Agent agent_;
  policy::RolloutBuffer buffer_;
  policy::ActStep act_;
  policy::EnvStep step_;
  std::vector<double> final_observations_;  // (num_envs x obs_dim), of truncated slots
  std::vector<float> last_values_, last_cost_values_;
};

}  // namespace rlsf::algorithms
