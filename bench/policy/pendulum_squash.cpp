// Which action squash learns Pendulum better with PPO: tanh (the RLSF reference's) or an
// unsquashed Gaussian clipped to the bounds, each with an initial std of 1 and of 2 (RLtools'),
// on RLtools' published PPO setting (4 envs x 1024 steps an iteration, 75 iterations = 307,200
// env steps, 2 x 64 ReLU actor and critic, minibatch 256, 2 epochs, Adam 1e-3, gamma 0.9, GAE
// 0.95, clip 0.2, observation normalisation, no entropy bonus). One JSON object on stdout: the
// final return (mean over the episodes of the last 5 iterations) per seed and configuration, and
// the wall time. It is also the shortest complete PPO loop on policy::Agent.
//
//   build-pol/bench/policy/pendulum_squash [--seeds N] [--iterations N]

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/thread_pool.h"
#include "core/timer.h"
#include "envs/registry.h"
#include "envs/vector_env.h"
#include "policy/agent.h"

namespace rlsf::policy::bench {
namespace {

struct RunResult {
  double final_return = 0.0;
  double seconds = 0.0;
  std::vector<double> returns;  // per iteration
};

RunResult TrainPpo(const envs::Environment& env, ActionSquash squash, double initial_std,
                   std::uint64_t seed, int iterations) {
  const envs::Spec& spec = env.spec();
  const int num_envs = 4, steps = 1024;
  AgentOptions options;
  options.use_cost = false;
  options.policy.hidden_sizes = {64, 64};
  options.policy.activation = Activation::kRelu;
  options.policy.squash = squash;
  options.policy.initial_std = initial_std;
  options.critic.hidden_sizes = {64, 64};
  options.normalizer.enabled = true;
  options.advantages.gamma = 0.9;
  options.advantages.lambda = 0.95;
  options.update.actor = AdamSchedule{1e-3, 2, 256, 0.0};
  options.update.critic = AdamSchedule{1e-3, 2, 256, 0.0};
  options.update.target_kl = 0.0;
  options.update.entropy_coefficient = 0.0;
  options.update.threads = 1;

  const Stopwatch watch;
  ThreadPool pool(1);
  envs::VectorEnv vec(env, num_envs, seed, &pool);
  Agent agent(spec.obs_dim, spec.action_low, spec.action_high, options, seed);
  RolloutBuffer buffer(steps, num_envs, spec.obs_dim, spec.action_dim);
  ActStep act;
  EnvStep step(num_envs, spec.obs_dim);
  step.raw_observations.clear();
  std::vector<double> finals(static_cast<std::size_t>(num_envs) * spec.obs_dim);
  std::vector<float> last(num_envs), last_cost(num_envs);
  RunResult result;
  for (int iteration = 0; iteration < iterations; ++iteration) {
    buffer.Clear();
    vec.ClearFinishedEpisodes();
    for (int t = 0; t < steps; ++t) {
      agent.Act(vec.observations(), num_envs, &act);
      vec.Step(act.env_actions);
      bool truncated = false;
      for (int e = 0; e < num_envs; ++e) {
        const envs::Transition& tr = vec.transitions()[e];
        step.rewards[e] = static_cast<float>(tr.reward);
        step.costs[e] = 0.0f;
        step.terminated[e] = tr.terminated;
        step.truncated[e] = tr.truncated && !tr.terminated;
        if (step.truncated[e]) {
          truncated = true;
          std::copy(tr.observation.begin(), tr.observation.end(),
                    finals.begin() + static_cast<std::ptrdiff_t>(e) * spec.obs_dim);
        }
      }
      if (truncated) {
        agent.Values(finals, num_envs, step.bootstrap_values.data(),
                     step.bootstrap_cost_values.data());
      }
      buffer.Add(act, step);
    }
    agent.Values(vec.observations(), num_envs, last.data(), last_cost.data());
    buffer.FinishRollout(last, last_cost);
    double sum = 0.0;
    for (const envs::EpisodeStats& e : vec.finished_episodes()) sum += e.episode_return;
    const auto episodes = vec.finished_episodes().size();
    result.returns.push_back(episodes > 0 ? sum / static_cast<double>(episodes) : std::nan(""));
    RolloutSummary summary;
    summary.horizon = spec.horizon;
    agent.Update(&buffer, summary);
  }
  result.seconds = watch.ElapsedSeconds();
  double tail = 0.0;
  int count = 0;
  for (int k = std::max(0, iterations - 5); k < iterations; ++k) {
    tail += result.returns[k];
    ++count;
  }
  result.final_return = tail / count;
  return result;
}

}  // namespace
}  // namespace rlsf::policy::bench

int main(int argc, char** argv) {
  using namespace rlsf;
  int seeds = 3, iterations = 75;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string arg = argv[i];
    if (arg == "--seeds") {
      seeds = std::stoi(argv[i + 1]);
    } else if (arg == "--iterations") {
      iterations = std::stoi(argv[i + 1]);
    } else {
      std::fprintf(stderr, "usage: %s [--seeds N] [--iterations N]\n", argv[0]);
      return 2;
    }
  }
  const auto env = envs::MakeEnvironment("pendulum");
  nlohmann::json result;
  result["setting"] =
      "RLtools PPO Pendulum: 4 envs x 1024 steps, 2 x 64 ReLU, minibatch 256, "
      "2 epochs, Adam 1e-3, gamma 0.9, GAE 0.95, clip 0.2";
  result["iterations"] = iterations;
  for (const auto squash : {policy::ActionSquash::kClip, policy::ActionSquash::kTanh}) {
    for (const double std : {1.0, 2.0}) {
      const std::string name =
          policy::ActionSquashName(squash) + "_std" + std::to_string(static_cast<int>(std));
      nlohmann::json entry;
      double mean = 0.0, seconds = 0.0;
      for (int s = 0; s < seeds; ++s) {
        std::fprintf(stderr, "%s seed %d...\n", name.c_str(), s);
        const auto run =
            policy::bench::TrainPpo(*env, squash, std, static_cast<std::uint64_t>(s), iterations);
        entry["final_return"].push_back(run.final_return);
        entry["seconds"].push_back(run.seconds);
        mean += run.final_return / seeds;
        seconds += run.seconds / seeds;
      }
      entry["mean_final_return"] = mean;
      entry["mean_seconds"] = seconds;
      result[name] = entry;
    }
  }
  std::cout << result.dump(2) << std::endl;
  return 0;
}
