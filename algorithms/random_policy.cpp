#include "algorithms/random_policy.h"

#include <algorithm>
#include <limits>

#include "core/error.h"
#include "core/random.h"
#include "core/serialize.h"
#include "envs/registry.h"

namespace rlsf::algorithms {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Uniform actions in the task's bounds for every slot.
void Draw(const envs::Spec& spec, Rng* rng, std::vector<double>* actions) {
  const auto dim = static_cast<std::size_t>(spec.action_dim);
  for (std::size_t i = 0; i < actions->size(); ++i) {
    const std::size_t j = i % dim;
    (*actions)[i] = rng->Uniform(spec.action_low[j], spec.action_high[j]);
  }
}

}  // namespace

RandomPolicyLoop::RandomPolicyLoop(const PpoTrainConfig& config)
    : config_(config),
      env_(envs::MakeEnvironment(config.env.name, "env.name")),
      pool_(config.threads),
      slots_(*env_, config.env.num_envs, config.seed, &pool_),
      actions_(static_cast<std::size_t>(config.env.num_envs * env_->spec().action_dim)) {}

IterationReport RandomPolicyLoop::RunIteration() {
  Rng rng(config_.seed, "random_policy", static_cast<std::uint64_t>(iteration_));
  slots_.ClearFinishedEpisodes();
  for (int t = 0; t < config_.env.steps_per_env; ++t) {
    Draw(env_->spec(), &rng, &actions_);
    slots_.Step(actions_);
  }
  last_ = Summarize(slots_.finished_episodes());
  ++iteration_;
  MetricsRow row;
  row.Add("iteration", static_cast<double>(iteration_))
      .Add("env_steps", static_cast<double>(slots_.total_steps()))
      .Add("episodes", last_.episodes)
      .Add("episode_return", last_.episode_return)
      .Add("episode_cost", last_.episode_cost)
      .Add("episode_length", last_.episode_length)
      .Add("violation_rate", last_.violation_rate)
      .Add("cost_limit", config_.constraint.cost_limit);
  IterationReport report;
  report.iteration = iteration_;
  report.metrics = std::move(row);
  report.status.iteration = iteration_;
  report.status.env_steps = static_cast<std::int64_t>(slots_.total_steps());
  report.status.episode_return = last_.episode_return;
  report.status.episode_cost = last_.episode_cost;
  return report;
}

void RandomPolicyLoop::WriteCheckpoint(std::ostream& out) const {
  BinaryWriter writer(out);
  writer.Tag("random-loop");
  writer.String(env_->spec().name);
  writer.Pod<std::int64_t>(iteration_);
  writer.Pod<std::int32_t>(last_.episodes);
  for (const double v :
       {last_.episode_return, last_.episode_cost, last_.episode_length, last_.violation_rate}) {
    writer.Pod<double>(v);
  }
  slots_.Write(&writer);
}

void RandomPolicyLoop::ReadCheckpoint(std::istream& in) {
  BinaryReader reader(in, "checkpoint");
  reader.ExpectTag("random-loop");
  const std::string env_name = reader.String("env name");
  if (env_name != env_->spec().name) {
    throw InputError("checkpoint", "a run of " + env_name, "a run of " + env_->spec().name);
  }
  const auto iteration = reader.Pod<std::int64_t>("iteration");
  if (iteration < 0) reader.Corrupt("iteration", std::to_string(iteration));
  RolloutStatistics last;
  last.episodes = reader.Pod<std::int32_t>("episodes");
  last.episode_return = reader.Pod<double>("episode_return");
  last.episode_cost = reader.Pod<double>("episode_cost");
  last.episode_length = reader.Pod<double>("episode_length");
  last.violation_rate = reader.Pod<double>("violation_rate");
  slots_.Read(&reader);
  iteration_ = iteration;
  last_ = last;
}

JsonObject RandomPolicyLoop::Summary() const {
  const bool any = iteration_ > 0;
  JsonObject json;
  json.Add("algorithm", "random")
      .Add("env", config_.env.name)
      .Add("seed", static_cast<std::int64_t>(config_.seed))
      .Add("episode_return", any ? last_.episode_return : kNaN)
      .Add("episode_cost", any ? last_.episode_cost : kNaN)
      .Add("violation_rate", any ? last_.violation_rate : kNaN)
      .Add("episode_length", any ? last_.episode_length : kNaN)
      .Add("episodes", any ? last_.episodes : 0)
      .Add("cost_limit", config_.constraint.cost_limit)
      .Add("within_cost_limit", any && last_.episode_cost <= config_.constraint.cost_limit)
      .Add("env_steps", static_cast<std::int64_t>(slots_.total_steps()));
  return json;
}

EvaluationResult RandomPolicyLoop::Evaluate(int episodes, bool /*deterministic*/,
                                            std::uint64_t seed) {
  if (episodes < 1) throw InputError("--episodes", std::to_string(episodes), "at least 1");
  const int n = std::min(episodes, slots_.num_envs());
  EnvSlots slots(*env_, n, seed, &pool_);
  Rng rng(seed, "random_policy_evaluation");
  std::vector<double> actions(static_cast<std::size_t>(n * env_->spec().action_dim));
  std::vector<envs::EpisodeStats> done;
  while (static_cast<int>(done.size()) < episodes) {
    Draw(env_->spec(), &rng, &actions);
    slots.Step(actions);
    for (const envs::EpisodeStats& e : slots.finished_episodes()) {
      if (static_cast<int>(done.size()) < episodes) done.push_back(e);
    }
    slots.ClearFinishedEpisodes();
  }
  return EvaluationOf(done, config_.constraint.cost_limit);
}

}  // namespace rlsf::algorithms
