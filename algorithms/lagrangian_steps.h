#pragma once
// The steps every PPO-Lagrangian loop shares, written once: PPO and PPO-Lagrangian with the true
// cost (algorithms/ppo_lagrangian.h) and RLSF, which is PPO-Lagrangian with a learnt cost
// (algorithms/rlsf.h), differ only in the cost the learner is given and in what they report
// beside it. Each loop holds a LoopRecord and calls:
//
//   runner.Collect(...);  record.last_rollout = runner.Finished();    // the rollout
//   ... the loop's own cost for the learner ...
//   record.last_update = UpdatePolicy(&runner, record.last_rollout, learner_cost, learner_limit);
//   ++record.iteration;
//   MetricsRow row = CoreMetrics(record, runner, cost_limit, learner_limit, with_cost);
//   ... the loop's own columns ...;  record.last_row = row;
//   return MakeReport(record, runner, std::move(row), show_cost);
//
// and writes its checkpoint between WriteLoopHeader and its own sections, reading it back with
// ReadLoopHeader ... RestoreLoopRecord.

#include <cstdint>
#include <string>

#include "algorithms/agent_runner.h"
#include "algorithms/training.h"
#include "core/run_dir.h"
#include "core/serialize.h"
#include "cost_learning/cost_model.h"
#include "policy/agent.h"

namespace rlsf::algorithms {

// What a loop reports and checkpoints of its last iteration.
struct LoopRecord {
  std::int64_t iteration = 0;  // iterations completed
  RolloutStatistics last_rollout;
  policy::UpdateReport last_update;
  MetricsRow last_row;
};

// The multiplier and policy update on the rollout in runner's buffer; `episode_cost` is the
// episode cost the learner sees (the true one, or the learnt one), `limit` its limit.
policy::UpdateReport UpdatePolicy(AgentRunner* runner, const RolloutStatistics& rollout,
                                  double episode_cost, double limit);

// The columns every loop reports, in order: iteration, env_steps, episodes, episode_return,
// episode_cost (true), episode_length, violation_rate, cost_limit, learner_cost_limit, lambda,
// next_lambda, value_loss, cost_value_loss (NaN without a cost critic), actor_loss_before,
// actor_loss_after, approx_kl, kl, clip_fraction, entropy, actor_steps, early_stopped,
// kl_backtracked, solver_lambda.
MetricsRow CoreMetrics(const LoopRecord& record, const AgentRunner& runner, double cost_limit,
                       double learner_limit, bool cost_critic);

// The iteration's report; `show_cost`: the progress line shows the episode cost and lambda.
IterationReport MakeReport(const LoopRecord& record, const AgentRunner& runner, MetricsRow row,
                           bool show_cost);

// The summary.json fields every loop writes first: algorithm, env, seed, episode_return,
// episode_cost, violation_rate, episode_length, episodes, cost_limit (NaN figures before the
// first iteration).
JsonObject CoreSummary(const LoopRecord& record, const std::string& algorithm,
                       const std::string& env, std::uint64_t seed, double cost_limit);

// A loop's checkpoint starts with its tag, the task's name, the iteration and the last metrics
// row; ReadLoopHeader checks the tag and the task (InputError) and returns them, which
// RestoreLoopRecord applies once the loop's own sections have been read.
void WriteLoopHeader(const std::string& tag, const LoopRecord& record, const envs::Spec& spec,
                     BinaryWriter* writer);
LoopRecord ReadLoopHeader(const std::string& tag, const envs::Spec& spec, BinaryReader* reader);
// The same when the caller has read the tag (a loop that reads several versions of its section).
LoopRecord ReadLoopHeaderAfterTag(const envs::Spec& spec, BinaryReader* reader);
void RestoreLoopRecord(LoopRecord header, LoopRecord* record);

// TrainingLoop::NumericFault of a loop that learns with `runner`'s agent and, when given, the
// classifier `model` ("the cost model" or "the classifier": `model_name`).
std::string NumericFaultOf(const AgentRunner& runner,
                           const cost_learning::CostModel* model = nullptr,
                           const std::string& model_name = "the cost model");

}  // namespace rlsf::algorithms
