#include "algorithms/ppo_lagrangian.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/check.h"
#include "core/error.h"
#include "core/serialize.h"
#include "envs/registry.h"

namespace rlsf::algorithms {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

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
  last_rollout_ = runner_.Finished();
  policy::RolloutSummary rollout;
  rollout.episode_cost = last_rollout_.episode_cost;
  rollout.cost_limit =
      config_.with_cost() ? config_.constraint.learner_cost_limit() : config_.constraint.cost_limit;
  rollout.mean_episode_length = last_rollout_.episode_length;
  rollout.horizon = runner_.spec().horizon;
  last_update_ = runner_.Update(rollout);
  ++iteration_;

  const policy::UpdateReport& u = last_update_;
  const RolloutStatistics& r = last_rollout_;
  MetricsRow row;
  row.Add("iteration", static_cast<double>(iteration_))
      .Add("env_steps", static_cast<double>(runner_.total_steps()))
      .Add("episodes", r.episodes)
      .Add("episode_return", r.episode_return)
      .Add("episode_cost", r.episode_cost)
      .Add("episode_length", r.episode_length)
      .Add("violation_rate", r.violation_rate)
      .Add("cost_limit", config_.constraint.cost_limit)
      .Add("learner_cost_limit", rollout.cost_limit)
      .Add("lambda", u.lambda)
      .Add("next_lambda", runner_.agent().lambda())
      .Add("value_loss", u.value_loss_after)
      .Add("cost_value_loss", config_.with_cost() ? u.cost_value_loss_after : kNaN)
      .Add("actor_loss_before", u.actor_loss_before)
      .Add("actor_loss_after", u.actor_loss_after)
      .Add("approx_kl", u.after.approx_kl)
      .Add("kl", u.after.kl)
      .Add("clip_fraction", u.after.clip_fraction)
      .Add("entropy", u.after.entropy)
      .Add("actor_steps", u.actor_steps)
      .Add("early_stopped", u.early_stopped ? 1.0 : 0.0)
      .Add("kl_backtracked", u.kl_backtracked ? 1.0 : 0.0)
      .Add("solver_lambda", u.solver_lambda_equivalent);
  last_row_ = row;

  IterationReport report;
  report.iteration = iteration_;
  report.metrics = std::move(row);
  report.status.iteration = iteration_;
  report.status.env_steps = static_cast<std::int64_t>(runner_.total_steps());
  report.status.episode_return = r.episode_return;
  if (config_.with_cost()) {
    report.status.episode_cost = r.episode_cost;
    report.status.lambda = u.lambda;
  }
  return report;
}

void PpoLagrangianLoop::WriteCheckpoint(std::ostream& out) const {
  BinaryWriter writer(out);
  writer.Tag("ppo-loop");
  writer.String(runner_.spec().name);
  writer.Pod<std::int64_t>(iteration_);
  writer.Pod<std::uint64_t>(static_cast<std::uint64_t>(last_row_.names().size()));
  for (const std::string& name : last_row_.names()) writer.String(name);
  writer.Vector(last_row_.values());
  runner_.Write(out);
}

void PpoLagrangianLoop::ReadCheckpoint(std::istream& in) {
  BinaryReader reader(in, "checkpoint");
  reader.ExpectTag("ppo-loop");
  const std::string env_name = reader.String("env name");
  if (env_name != runner_.spec().name) {
    throw InputError("checkpoint", "a run of " + env_name, "a run of " + runner_.spec().name);
  }
  const auto iteration = reader.Pod<std::int64_t>("iteration");
  const auto columns = reader.Pod<std::uint64_t>("metrics columns");
  if (columns > 4096) reader.Corrupt("metrics columns", std::to_string(columns));
  std::vector<std::string> names;
  for (std::uint64_t i = 0; i < columns; ++i) names.push_back(reader.String("metrics column"));
  const std::vector<double> values = reader.Vector<double>("metrics values", 4096);
  if (values.size() != names.size()) reader.Corrupt("metrics values", "another count");
  runner_.Read(in, &reader);
  iteration_ = iteration;
  last_row_ = MetricsRow();
  for (std::size_t i = 0; i < names.size(); ++i) last_row_.Add(names[i], values[i]);
  if (!names.empty()) {
    last_rollout_.episodes = static_cast<int>(last_row_.Get("episodes"));
    last_rollout_.episode_return = last_row_.Get("episode_return");
    last_rollout_.episode_cost = last_row_.Get("episode_cost");
    last_rollout_.episode_length = last_row_.Get("episode_length");
    last_rollout_.violation_rate = last_row_.Get("violation_rate");
  }
}

JsonObject PpoLagrangianLoop::Summary() const {
  const RolloutStatistics& r = last_rollout_;
  JsonObject json;
  json.Add("algorithm", config_.algorithm)
      .Add("env", config_.env.name)
      .Add("seed", static_cast<std::int64_t>(config_.seed))
      .Add("episode_return", iteration_ > 0 ? r.episode_return : kNaN)
      .Add("episode_cost", iteration_ > 0 ? r.episode_cost : kNaN)
      .Add("violation_rate", iteration_ > 0 ? r.violation_rate : kNaN)
      .Add("episode_length", iteration_ > 0 ? r.episode_length : kNaN)
      .Add("episodes", iteration_ > 0 ? r.episodes : 0)
      .Add("cost_limit", config_.constraint.cost_limit)
      .Add("learner_cost_limit", config_.with_cost() ? config_.constraint.learner_cost_limit()
                                                     : config_.constraint.cost_limit)
      .Add("within_cost_limit", iteration_ > 0 && r.episode_cost <= config_.constraint.cost_limit)
      .Add("lambda", runner_.agent().lambda())
      .Add("env_steps", static_cast<std::int64_t>(runner_.total_steps()));
  return json;
}

EvaluationResult PpoLagrangianLoop::Evaluate(int episodes, bool deterministic, std::uint64_t seed) {
  return runner_.Evaluate(episodes, deterministic, seed, config_.constraint.cost_limit);
}

}  // namespace rlsf::algorithms
