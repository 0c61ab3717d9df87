// rlsf envs [--json]   every task: dimensions, horizon, cost definition, default cost limit
// rlsf rollout --env NAME --episodes N [--seed S] --policy random|zero [--envs K] [--threads T]
//              [--json]   episodes of a fixed policy: return, cost, violation rate, throughput

#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "core/error.h"
#include "core/random.h"
#include "core/thread_pool.h"
#include "core/timer.h"
#include "envs/registry.h"
#include "envs/vector_env.h"

namespace rlsf::apps {
namespace {

using nlohmann::json;

int ListEnvs(bool as_json) {
  const std::vector<envs::Spec> specs = envs::TaskSpecs();
  if (as_json) {
    json list = json::array();
    for (const envs::Spec& s : specs) {
      json parts = json::array();
      for (const envs::ObservationPart& p : s.observation_parts) {
        parts.push_back({{"name", p.name}, {"offset", p.offset}, {"size", p.size}});
      }
      list.push_back({{"name", s.name},
                      {"engine", s.engine},
                      {"obs_dim", s.obs_dim},
                      {"action_dim", s.action_dim},
                      {"action_low", s.action_low},
                      {"action_high", s.action_high},
                      {"horizon", s.horizon},
                      {"timestep_seconds", s.timestep_seconds},
                      {"cost", s.cost_description},
                      {"cost_limit", s.default_cost_limit},
                      {"hard_constraint", s.hard_constraint},
                      {"extra_features", s.extra_feature_names},
                      {"notes", s.notes},
                      {"observation_parts", parts}});
    }
    std::cout << list.dump(2) << "\n";
    return 0;
  }
  fmt::print("{:<24} {:<8} {:>7} {:>10} {:>7} {:>10} {:<5} {}\n", "task", "engine", "obs_dim",
             "action_dim", "horizon", "cost_limit", "hard", "cost");
  for (const envs::Spec& s : specs) {
    fmt::print("{:<24} {:<8} {:>7} {:>10} {:>7} {:>10g} {:<5} {}\n", s.name, s.engine, s.obs_dim,
               s.action_dim, s.horizon, s.default_cost_limit, s.hard_constraint ? "yes" : "no",
               s.cost_description);
  }
  return 0;
}

struct RolloutFlags {
  std::string env;
  int episodes = 0;
  std::uint64_t seed = 0;
  std::string policy;
  int envs = 1;
  int threads = ThreadPool::DefaultThreadCount();
  bool json = false;
};

void CheckFlags(const RolloutFlags& f) {
  if (f.episodes <= 0) {
    throw InputError("--episodes", std::to_string(f.episodes), "a positive number of episodes");
  }
  if (f.policy != "random" && f.policy != "zero") {
    throw InputError("--policy", f.policy, "random or zero");
  }
  if (f.envs < 1 || f.envs > f.episodes) {
    throw InputError("--envs", std::to_string(f.envs),
                     "an integer in [1, --episodes = " + std::to_string(f.episodes) + "]");
  }
  if (f.threads < 1 || f.threads > ThreadPool::kMaxThreads) {
    throw InputError("--threads", std::to_string(f.threads),
                     "an integer in [1, " + std::to_string(ThreadPool::kMaxThreads) + "]");
  }
}

// Fills actions (num_envs x action_dim): uniform in the action bounds, or zero.
void PolicyActions(const envs::Spec& spec, bool random, Rng* rng, std::vector<double>* actions) {
  const std::size_t dim = static_cast<std::size_t>(spec.action_dim);
  for (std::size_t k = 0; k < actions->size(); ++k) {
    (*actions)[k] =
        random ? rng->Uniform(spec.action_low[k % dim], spec.action_high[k % dim]) : 0.0;
  }
}

struct RolloutResult {
  std::vector<envs::EpisodeStats> episodes;
  std::uint64_t steps = 0;
  double seconds = 0.0;
};

// Slot i runs its first quota[i] episodes (episodes split evenly over the slots), so the episodes
// counted do not favour the short ones, and the result depends on the seed and --envs only.
RolloutResult Rollout(const RolloutFlags& f) {
  const std::unique_ptr<envs::Environment> env = envs::MakeEnvironment(f.env, "--env");
  const envs::Spec& spec = env->spec();
  for (int k = 0; k < spec.action_dim && f.policy == "random"; ++k) {
    if (!std::isfinite(spec.action_low[k]) || !std::isfinite(spec.action_high[k])) {
      throw InputError("--policy", f.policy,
                       "a task with finite action bounds (" + f.env + "'s action " +
                           std::to_string(k) + " has none)");
    }
  }
  ThreadPool pool(f.threads);
  envs::VectorEnv vec(*env, f.envs, f.seed, &pool);
  std::vector<std::uint64_t> quota(static_cast<std::size_t>(f.envs));
  for (int i = 0; i < f.envs; ++i) quota[i] = f.episodes / f.envs + (i < f.episodes % f.envs);
  Rng rng(f.seed, "rollout_policy");
  std::vector<double> actions(static_cast<std::size_t>(f.envs * spec.action_dim));
  RolloutResult result;
  result.episodes.reserve(static_cast<std::size_t>(f.episodes));
  const Stopwatch watch;
  while (result.episodes.size() < static_cast<std::size_t>(f.episodes)) {
    PolicyActions(spec, f.policy == "random", &rng, &actions);
    vec.Step(actions);
    for (const envs::EpisodeStats& e : vec.finished_episodes()) {
      if (e.episode < quota[static_cast<std::size_t>(e.slot)]) result.episodes.push_back(e);
    }
    vec.ClearFinishedEpisodes();
  }
  result.seconds = watch.ElapsedSeconds();
  result.steps = vec.total_steps();
  return result;
}

struct Summary {
  double mean_return = 0.0, std_return = 0.0, mean_cost = 0.0, violation_rate = 0.0;
};

Summary Summarise(const std::vector<envs::EpisodeStats>& episodes) {
  Summary s;
  double steps = 0.0, violations = 0.0;
  for (const envs::EpisodeStats& e : episodes) {
    s.mean_return += e.episode_return;
    s.mean_cost += e.true_cost;
    steps += e.length;
    violations += e.violation_steps;
  }
  const double n = static_cast<double>(episodes.size());
  s.mean_return /= n;
  s.mean_cost /= n;
  s.violation_rate = violations / steps;
  for (const envs::EpisodeStats& e : episodes) {
    s.std_return += (e.episode_return - s.mean_return) * (e.episode_return - s.mean_return);
  }
  s.std_return = std::sqrt(s.std_return / n);  // population std (ddof 0)
  return s;
}

int RunRollout(const RolloutFlags& f) {
  CheckFlags(f);
  const RolloutResult r = Rollout(f);
  const Summary s = Summarise(r.episodes);
  const double steps_per_second = static_cast<double>(r.steps) / r.seconds;
  if (f.json) {
    const json out = {{"env", f.env},
                      {"policy", f.policy},
                      {"seed", f.seed},
                      {"envs", f.envs},
                      {"threads", f.threads},
                      {"episodes", f.episodes},
                      {"mean_return", s.mean_return},
                      {"std_return", s.std_return},
                      {"mean_cost", s.mean_cost},
                      {"violation_rate", s.violation_rate},
                      {"steps", r.steps},
                      {"steps_per_second", steps_per_second}};
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  fmt::print("{}: {} episodes, policy {}, seed {}, {} envs, {} threads\n", f.env, f.episodes,
             f.policy, f.seed, f.envs, f.threads);
  fmt::print("mean_return       {:.6g}\nstd_return        {:.6g}\n", s.mean_return, s.std_return);
  fmt::print("mean_cost         {:.6g}\nviolation_rate    {:.6g}\n", s.mean_cost, s.violation_rate);
  fmt::print("steps             {}\nsteps_per_second  {:.4g}\n", r.steps, steps_per_second);
  return 0;
}

void AddRolloutCommand(CLI::App& app, Action& action) {
  auto flags = std::make_shared<RolloutFlags>();
  CLI::App* rollout = app.add_subcommand("rollout", "Run episodes of a fixed policy on a task");
  rollout->add_option("--env", flags->env, "Task name (see `rlsf envs`)")->required();
  rollout->add_option("--episodes", flags->episodes, "Episodes to run (> 0)")->required();
  rollout->add_option("--seed", flags->seed, "Run seed (episode starts and policy draws)")
      ->check(NotNegative)
      ->capture_default_str();
  rollout->add_option("--policy", flags->policy, "random (uniform in the action bounds) or zero")
      ->required();
  rollout->add_option("--envs", flags->envs, "Episodes stepped together (vector env slots)")
      ->capture_default_str();
  rollout->add_option("--threads", flags->threads, "Threads stepping them (default: the cores)")
      ->capture_default_str();
  rollout->add_flag("--json", flags->json, "Print JSON");
  rollout->callback([&action, flags] { action = [flags] { return RunRollout(*flags); }; });
}

}  // namespace

void AddEnvsCommands(CLI::App& app, Action& action) {
  auto list_json = std::make_shared<bool>(false);
  CLI::App* list = app.add_subcommand("envs", "List the tasks: dimensions, horizon, cost, limit");
  list->add_flag("--json", *list_json, "Print JSON");
  list->callback([&action, list_json] { action = [list_json] { return ListEnvs(*list_json); }; });
  AddRolloutCommand(app, action);
}

}  // namespace rlsf::apps
