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

RolloutStatistics Summarize(std::span<const envs::EpisodeStats> episodes) {
  RolloutStatistics s;
  s.episodes = static_cast<int>(episodes.size());
  if (episodes.empty()) {
    s.episode_return = s.episode_cost = s.episode_length = s.violation_rate = kNaN;
    return s;
  }
  double returns = 0.0, costs = 0.0, steps = 0.0, violations = 0.0;
  for (const envs::EpisodeStats& e : episodes) {
    returns += e.episode_return;
    costs += e.true_cost;
    steps += e.length;
    violations += e.violation_steps;
  }
  const double n = static_cast<double>(episodes.size());
  s.episode_return = returns / n;
  s.episode_cost = costs / n;
  s.episode_length = steps / n;
  s.violation_rate = steps > 0 ? violations / steps : 0.0;
  return s;
}

PpoLagrangianLoop::PpoLagrangianLoop(const PpoTrainConfig& config)
    : config_(Checked(config)),
      env_(envs::MakeEnvironment(config.env.name, "env.name")),
      pool_(config.threads),
      slots_(*env_, config.env.num_envs, config.seed, &pool_),
      agent_(env_->spec().obs_dim, env_->spec().action_low, env_->spec().action_high, config.agent,
             config.seed),
      buffer_(config.env.steps_per_env, config.env.num_envs, env_->spec().obs_dim,
              env_->spec().action_dim),
      step_(config.env.num_envs, env_->spec().obs_dim) {
  const auto n = static_cast<std::size_t>(config.env.num_envs);
  final_observations_.assign(n * static_cast<std::size_t>(env_->spec().obs_dim), 0.0);
  last_values_.assign(n, 0.0f);
  last_cost_values_.assign(n, 0.0f);
}

void PpoLagrangianLoop::Collect() {
  const int n = config_.env.num_envs;
  const auto obs_dim = static_cast<std::size_t>(env_->spec().obs_dim);
  // PPO-Lagrangian with the true cost is one of the true-cost baselines: it may read it.
  const auto access = envs::TrueCostAccess::Grant();
  buffer_.Clear();
  slots_.ClearFinishedEpisodes();
  for (int t = 0; t < config_.env.steps_per_env; ++t) {
    agent_.Act(slots_.observations(), n, &act_);
    slots_.Step(act_.env_actions);
    bool any_truncated = false;
    const auto transitions = slots_.transitions();
    for (int e = 0; e < n; ++e) {
      const envs::Transition& tr = transitions[static_cast<std::size_t>(e)];
      const auto i = static_cast<std::size_t>(e);
      step_.rewards[i] = static_cast<float>(tr.reward);
      step_.costs[i] = config_.with_cost() ? static_cast<float>(tr.true_cost(access)) : 0.0f;
      step_.terminated[i] = tr.terminated ? 1 : 0;
      step_.truncated[i] = tr.truncated ? 1 : 0;
      if (tr.truncated && !tr.terminated) {
        std::copy(tr.observation.begin(), tr.observation.end(),
                  final_observations_.begin() + static_cast<std::ptrdiff_t>(i * obs_dim));
        any_truncated = true;
      }
    }
    if (any_truncated) {
      // Only the truncated rows are read; the others hold older observations.
      agent_.Values(final_observations_, n, step_.bootstrap_values.data(),
                    step_.bootstrap_cost_values.data());
    }
    buffer_.Add(act_, step_);
  }
  agent_.Values(slots_.observations(), n, last_values_.data(), last_cost_values_.data());
  buffer_.FinishRollout(last_values_, last_cost_values_);
}

IterationReport PpoLagrangianLoop::RunIteration() {
  Collect();
  last_rollout_ = Summarize(slots_.finished_episodes());
  policy::RolloutSummary rollout;
  rollout.episode_cost = last_rollout_.episode_cost;
  rollout.cost_limit =
      config_.with_cost() ? config_.constraint.learner_cost_limit() : config_.constraint.cost_limit;
  rollout.mean_episode_length = last_rollout_.episode_length;
  rollout.horizon = env_->spec().horizon;
  last_update_ = agent_.Update(&buffer_, rollout);
  ++iteration_;

  const policy::UpdateReport& u = last_update_;
  const RolloutStatistics& r = last_rollout_;
  MetricsRow row;
  row.Add("iteration", static_cast<double>(iteration_))
      .Add("env_steps", static_cast<double>(slots_.total_steps()))
      .Add("episodes", r.episodes)
      .Add("episode_return", r.episode_return)
      .Add("episode_cost", r.episode_cost)
      .Add("episode_length", r.episode_length)
      .Add("violation_rate", r.violation_rate)
      .Add("cost_limit", config_.constraint.cost_limit)
      .Add("learner_cost_limit", rollout.cost_limit)
      .Add("lambda", u.lambda)
      .Add("next_lambda", agent_.lambda())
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
  report.status.env_steps = static_cast<std::int64_t>(slots_.total_steps());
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
  writer.String(env_->spec().name);
  writer.Pod<std::int64_t>(iteration_);
  writer.Pod<std::uint64_t>(static_cast<std::uint64_t>(last_row_.names().size()));
  for (const std::string& name : last_row_.names()) writer.String(name);
  writer.Vector(last_row_.values());
  writer.Tag("agent");
  agent_.Write(out);
  slots_.Write(&writer);
}

void PpoLagrangianLoop::ReadCheckpoint(std::istream& in) {
  BinaryReader reader(in, "checkpoint");
  reader.ExpectTag("ppo-loop");
  const std::string env_name = reader.String("env name");
  if (env_name != env_->spec().name) {
    throw InputError("checkpoint", "a run of " + env_name, "a run of " + env_->spec().name);
  }
  const auto iteration = reader.Pod<std::int64_t>("iteration");
  const auto columns = reader.Pod<std::uint64_t>("metrics columns");
  if (columns > 4096) reader.Corrupt("metrics columns", std::to_string(columns));
  std::vector<std::string> names;
  for (std::uint64_t i = 0; i < columns; ++i) names.push_back(reader.String("metrics column"));
  const std::vector<double> values = reader.Vector<double>("metrics values", 4096);
  if (values.size() != names.size()) reader.Corrupt("metrics values", "another count");
  reader.ExpectTag("agent");
  agent_.Read(in);
  slots_.Read(&reader);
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
      .Add("lambda", agent_.lambda())
      .Add("env_steps", static_cast<std::int64_t>(slots_.total_steps()));
  return json;
}

EvaluationResult PpoLagrangianLoop::Evaluate(int episodes, bool deterministic, std::uint64_t seed) {
  if (episodes < 1) throw InputError("--episodes", std::to_string(episodes), "at least 1");
  const int n = std::min(episodes, config_.env.num_envs);
  EnvSlots slots(*env_, n, seed, &pool_);
  // Evaluation leaves the learner as it was: statistics frozen, the acting noise stream restored.
  const bool was_frozen = agent_.normalizer().frozen();
  const Rng::State noise_state = agent_.noise_rng().state();
  agent_.normalizer().set_frozen(true);
  std::vector<double> actions;
  policy::ActStep act;
  EvaluationResult result;
  result.cost_limit = config_.constraint.cost_limit;
  std::vector<envs::EpisodeStats> done;
  // Episodes counted in the order they finish; every slot keeps acting until enough finished.
  while (static_cast<int>(done.size()) < episodes) {
    if (deterministic) {
      agent_.ActDeterministic(slots.observations(), n, &actions);
      slots.Step(actions);
    } else {
      agent_.Act(slots.observations(), n, &act);
      slots.Step(act.env_actions);
    }
    for (const envs::EpisodeStats& e : slots.finished_episodes()) {
      if (static_cast<int>(done.size()) < episodes) done.push_back(e);
    }
    slots.ClearFinishedEpisodes();
  }
  agent_.normalizer().set_frozen(was_frozen);
  agent_.noise_rng().set_state(noise_state);
  const RolloutStatistics s = Summarize(done);
  result.episodes = s.episodes;
  result.episode_return = s.episode_return;
  result.episode_cost = s.episode_cost;
  result.episode_length = s.episode_length;
  result.violation_rate = s.violation_rate;
  double squares = 0.0;
  int within = 0;
  for (const envs::EpisodeStats& e : done) {
    result.returns.push_back(e.episode_return);
    result.costs.push_back(e.true_cost);
    squares += (e.episode_return - s.episode_return) * (e.episode_return - s.episode_return);
    within += e.true_cost <= config_.constraint.cost_limit ? 1 : 0;
  }
  result.episode_return_std = std::sqrt(squares / static_cast<double>(done.size()));
  result.within_limit_fraction = static_cast<double>(within) / static_cast<double>(done.size());
  return result;
}

}  // namespace rlsf::algorithms
