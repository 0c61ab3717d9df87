#include "algorithms/agent_runner.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "envs/registry.h"

namespace rlsf::algorithms {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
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

AgentRunner::AgentRunner(const std::string& task, int num_envs, int steps_per_env,
                         std::uint64_t seed, int threads, const policy::AgentOptions& agent_options)
    : env_(envs::MakeEnvironment(task, "env.name")),
      steps_per_env_(steps_per_env),
      pool_(threads),
      slots_(*env_, num_envs, seed, &pool_),
      agent_(env_->spec().obs_dim, env_->spec().action_low, env_->spec().action_high, agent_options,
             seed),
      buffer_(steps_per_env, num_envs, env_->spec().obs_dim, env_->spec().action_dim),
      step_(num_envs, env_->spec().obs_dim) {
  const auto n = static_cast<std::size_t>(num_envs);
  final_observations_.assign(n * static_cast<std::size_t>(env_->spec().obs_dim), 0.0);
  last_values_.assign(n, 0.0f);
  last_cost_values_.assign(n, 0.0f);
}

void AgentRunner::Collect(CostFeed feed, const StepObserver& observer) {
  const int n = slots_.num_envs();
  const auto obs_dim = static_cast<std::size_t>(env_->spec().obs_dim);
  buffer_.Clear();
  slots_.ClearFinishedEpisodes();
  for (int t = 0; t < steps_per_env_; ++t) {
    agent_.Act(slots_.observations(), n, &act_);
    slots_.Step(act_.env_actions);
    bool any_truncated = false;
    const auto transitions = slots_.transitions();
    if (observer) observer(t, act_.env_actions, transitions);
    for (int e = 0; e < n; ++e) {
      const envs::Transition& tr = transitions[static_cast<std::size_t>(e)];
      const auto i = static_cast<std::size_t>(e);
      step_.rewards[i] = static_cast<float>(tr.reward);
      // The one place where a learner may be handed the true cost: the true-cost baselines.
      step_.costs[i] = feed == CostFeed::kTrueCost
                           ? static_cast<float>(tr.true_cost(envs::TrueCostAccess::Grant()))
                           : 0.0f;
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

EvaluationResult AgentRunner::Evaluate(int episodes, bool deterministic, std::uint64_t seed,
                                       double cost_limit) {
  if (episodes < 1) throw InputError("--episodes", std::to_string(episodes), "at least 1");
  const int n = std::min(episodes, slots_.num_envs());
  EnvSlots slots(*env_, n, seed, &pool_);
  // Evaluation leaves the learner as it was: statistics frozen, the acting noise stream restored.
  const bool was_frozen = agent_.normalizer().frozen();
  const Rng::State noise_state = agent_.noise_rng().state();
  agent_.normalizer().set_frozen(true);
  std::vector<double> actions;
  policy::ActStep act;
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
  return EvaluationOf(done, cost_limit);
}

EvaluationResult EvaluationOf(std::span<const envs::EpisodeStats> done, double cost_limit) {
  const RolloutStatistics s = Summarize(done);
  EvaluationResult result;
  result.cost_limit = cost_limit;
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
    within += e.true_cost <= cost_limit ? 1 : 0;
  }
  result.episode_return_std = std::sqrt(squares / static_cast<double>(done.size()));
  result.within_limit_fraction = static_cast<double>(within) / static_cast<double>(done.size());
  return result;
}

void AgentRunner::Write(std::ostream& out) const {
  BinaryWriter writer(out);
  writer.Tag("agent");
  agent_.Write(out);
  slots_.Write(&writer);
}

void AgentRunner::Read(std::istream& in, BinaryReader* reader) {
  reader->ExpectTag("agent");
  agent_.Read(in);
  slots_.Read(reader);
}

}  // namespace rlsf::algorithms
