#include "algorithms/ppo_lagrangian.h"

#include <utility>

#include "algorithms/lagrangian_steps.h"
#include "core/check.h"
#include "core/error.h"
#include "core/serialize.h"
#include "envs/registry.h"

namespace rlsf::algorithms {
namespace {

const PpoTrainConfig& Checked(const PpoTrainConfig& config) {
  if (config.constraint.cost_limit < 0.0) {
    throw InputError("constraint.cost_limit", config::FormatDouble(config.constraint.cost_limit),
                     "a resolved limit >= 0 (PpoTrainConfig::Resolve)");
  }
  return config;
}

}  // namespace

PpoLagrangianLoop::PpoLagrangianLoop(const PpoTrainConfig& config)
    : config_(Checked(config)),
      runner_(config.env.name, config.env.num_envs, config.env.steps_per_env, config.seed,
              config.threads, config.agent) {}

IterationReport PpoLagrangianLoop::RunIteration() {
  // PPO-Lagrangian with the true cost is one of the true-cost baselines: it is given it.
  runner_.Collect(config_.with_cost() ? CostFeed::kTrueCost : CostFeed::kNone);
  record_.last_rollout = runner_.Finished();
  const double learner_limit =
      config_.with_cost() ? config_.constraint.learner_cost_limit() : config_.constraint.cost_limit;
  record_.last_update = UpdatePolicy(&runner_, record_.last_rollout,
                                     record_.last_rollout.episode_cost, learner_limit);
  ++record_.iteration;
  MetricsRow row = CoreMetrics(record_, runner_, config_.constraint.cost_limit, learner_limit,
                               config_.with_cost());
  record_.last_row = row;
  return MakeReport(record_, runner_, std::move(row), config_.with_cost());
}

void PpoLagrangianLoop::WriteCheckpoint(std::ostream& out) const {
  BinaryWriter writer(out);
  WriteLoopHeader("ppo-loop", record_, runner_.spec(), &writer);
  runner_.Write(out);
}

void PpoLagrangianLoop::ReadCheckpoint(std::istream& in) {
  BinaryReader reader(in, "checkpoint");
  LoopRecord header = ReadLoopHeader("ppo-loop", runner_.spec(), &reader);
  runner_.Read(in, &reader);
  RestoreLoopRecord(std::move(header), &record_);
}

JsonObject PpoLagrangianLoop::Summary() const {
  const RolloutStatistics& r = record_.last_rollout;
  JsonObject json = CoreSummary(record_, config_.algorithm, config_.env.name, config_.seed,
                                config_.constraint.cost_limit);
  json.Add("learner_cost_limit", config_.with_cost() ? config_.constraint.learner_cost_limit()
                                                     : config_.constraint.cost_limit)
      .Add("within_cost_limit",
           record_.iteration > 0 && r.episode_cost <= config_.constraint.cost_limit)
      .Add("lambda", runner_.agent().lambda())
      .Add("env_steps", static_cast<std::int64_t>(runner_.total_steps()));
  return json;
}

EvaluationResult PpoLagrangianLoop::Evaluate(int episodes, bool deterministic, std::uint64_t seed) {
  return runner_.Evaluate(episodes, deterministic, seed, config_.constraint.cost_limit);
}

}  // namespace rlsf::algorithms
