#include "algorithms/lagrangian_steps.h"

#include <Eigen/Core>

#include <algorithm>
#include <limits>
#include <utility>
#include <vector>

#include "core/error.h"

namespace rlsf::algorithms {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

policy::UpdateReport UpdatePolicy(AgentRunner* runner, const RolloutStatistics& rollout,
                                  double episode_cost, double limit) {
  policy::RolloutSummary summary;
  summary.episode_cost = episode_cost;
  summary.cost_limit = limit;
  summary.mean_episode_length = rollout.episode_length;
  summary.horizon = runner->spec().horizon;
  return runner->Update(summary);
}

MetricsRow CoreMetrics(const LoopRecord& record, const AgentRunner& runner, double cost_limit,
                       double learner_limit, bool cost_critic) {
  const policy::UpdateReport& u = record.last_update;
  const RolloutStatistics& r = record.last_rollout;
  MetricsRow row;
  row.Add("iteration", static_cast<double>(record.iteration))
      .Add("env_steps", static_cast<double>(runner.total_steps()))
      .Add("episodes", r.episodes)
      .Add("episode_return", r.episode_return)
      .Add("episode_cost", r.episode_cost)
      .Add("episode_length", r.episode_length)
      .Add("violation_rate", r.violation_rate)
      .Add("cost_limit", cost_limit)
      .Add("learner_cost_limit", learner_limit)
      .Add("lambda", u.lambda)
      .Add("next_lambda", runner.agent().lambda())
      .Add("value_loss", u.value_loss_after)
      .Add("cost_value_loss", cost_critic ? u.cost_value_loss_after : kNaN)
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
  return row;
}

IterationReport MakeReport(const LoopRecord& record, const AgentRunner& runner, MetricsRow row,
                           bool show_cost) {
  IterationReport report;
  report.iteration = record.iteration;
  report.metrics = std::move(row);
  report.status.iteration = record.iteration;
  report.status.env_steps = static_cast<std::int64_t>(runner.total_steps());
  report.status.episode_return = record.last_rollout.episode_return;
  if (show_cost) {
    report.status.episode_cost = record.last_rollout.episode_cost;
    report.status.lambda = record.last_update.lambda;
  }
  return report;
}

JsonObject CoreSummary(const LoopRecord& record, const std::string& algorithm,
                       const std::string& env, std::uint64_t seed, double cost_limit) {
  const RolloutStatistics& r = record.last_rollout;
  const bool any = record.iteration > 0;
  JsonObject json;
  json.Add("algorithm", algorithm)
      .Add("env", env)
      .Add("seed", static_cast<std::int64_t>(seed))
      .Add("episode_return", any ? r.episode_return : kNaN)
      .Add("episode_cost", any ? r.episode_cost : kNaN)
      .Add("violation_rate", any ? r.violation_rate : kNaN)
      .Add("episode_length", any ? r.episode_length : kNaN)
      .Add("episodes", any ? r.episodes : 0)
      .Add("cost_limit", cost_limit);
  return json;
}

void WriteLoopHeader(const std::string& tag, const LoopRecord& record, const envs::Spec& spec,
                     BinaryWriter* writer) {
  writer->Tag(tag);
  writer->String(spec.name);
  writer->Pod<std::int64_t>(record.iteration);
  writer->Pod<std::uint64_t>(static_cast<std::uint64_t>(record.last_row.names().size()));
  for (const std::string& name : record.last_row.names()) writer->String(name);
  writer->Vector(record.last_row.values());
}

LoopRecord ReadLoopHeader(const std::string& tag, const envs::Spec& spec, BinaryReader* reader) {
  reader->ExpectTag(tag);
  return ReadLoopHeaderAfterTag(spec, reader);
}

LoopRecord ReadLoopHeaderAfterTag(const envs::Spec& spec, BinaryReader* reader) {
  const std::string env_name = reader->String("env name");
  if (env_name != spec.name) {
    throw InputError("checkpoint", "a run of " + env_name, "a run of " + spec.name);
  }
  LoopRecord header;
  header.iteration = reader->Pod<std::int64_t>("iteration");
  const auto columns = reader->Pod<std::uint64_t>("metrics columns");
  if (columns > 4096) reader->Corrupt("metrics columns", std::to_string(columns));
  std::vector<std::string> names;
  for (std::uint64_t i = 0; i < columns; ++i) names.push_back(reader->String("metrics column"));
  const std::vector<double> values = reader->Vector<double>("metrics values", 4096);
  if (values.size() != names.size()) reader->Corrupt("metrics values", "another count");
  for (std::size_t i = 0; i < names.size(); ++i) header.last_row.Add(names[i], values[i]);
  if (!names.empty()) {  // what RestoreLoopRecord reads of the row
    for (const char* needed :
         {"episodes", "episode_return", "episode_cost", "episode_length", "violation_rate"}) {
      if (std::find(names.begin(), names.end(), needed) == names.end()) {
        reader->Corrupt("metrics columns", std::string("no column ") + needed);
      }
    }
    const double episodes = header.last_row.Get("episodes");
    if (!(episodes >= 0.0 && episodes <= 1e9)) {
      reader->Corrupt("episodes", std::to_string(episodes));
    }
  }
  return header;
}

void RestoreLoopRecord(LoopRecord header, LoopRecord* record) {
  record->iteration = header.iteration;
  record->last_row = std::move(header.last_row);
  if (!record->last_row.names().empty()) {
    const MetricsRow& row = record->last_row;
    record->last_rollout.episodes = static_cast<int>(row.Get("episodes"));
    record->last_rollout.episode_return = row.Get("episode_return");
    record->last_rollout.episode_cost = row.Get("episode_cost");
    record->last_rollout.episode_length = row.Get("episode_length");
    record->last_rollout.violation_rate = row.Get("violation_rate");
  }
}

std::string NumericFaultOf(const AgentRunner& runner, const cost_learning::CostModel* model,
                           const std::string& model_name) {
  std::string fault = runner.agent().NumericFault();
  if (fault.empty() && model != nullptr) {
    Eigen::VectorXd parameters(model->num_parameters());
    model->GetParameters(std::span<double>(parameters.data(), parameters.size()));
    if (!parameters.allFinite()) return model_name;
  }
  return fault;
}

}  // namespace rlsf::algorithms
