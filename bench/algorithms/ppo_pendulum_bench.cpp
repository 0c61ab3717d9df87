// PPO on `pendulum` with RLtools' published setting (issue 6 item 7 (a)): 4 envs x 1024 steps an
// iteration, 75 iterations = 307,200 env steps, 2 x 64 ReLU actor and critic, minibatch 256, 2
// epochs, Adam 1e-3, gamma 0.9, GAE 0.95, clip 0.2, initial std 2.0 (configs/pendulum_ppo.yaml).
// RLtools: a return of about -179 in 0.68 s on one core (-march=native, OpenBLAS). Target: at
// most 1.0 s at a return of -200 or better.
//
// Each run trains from scratch with its own seed (seeds seed_base..seed_base + runs - 1, from 1 by
// default) on one thread (`--set threads=N` for more), timed from the loop's construction to the
// end of the last update (no files written); its final return is the mean over the episodes that
// finished in the last iteration (what summary.json reports), and separately the mean return of
// --evaluation-episodes deterministic episodes of the final policy (20 by default; not timed).
// RLtools' example evaluates 1,000 (bench/peers/rltools_pendulum.sh sets the same).
//
//   build/bench/algorithms/ppo_pendulum_bench [--runs N] [--seed-base S] [--evaluation-episodes E]
//       [--config FILE] [--set key=value ...]
// prints one JSON object: the runs, and the medians of wall time and final return.

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "algorithms/trainers.h"
#include "algorithms/training.h"
#include "bench/common/bench_util.h"
#include "core/config.h"
#include "core/error.h"
#include "core/mlp.h"
#include "core/random.h"
#include "core/timer.h"

namespace {

using rlsf::bench::Median;

int Main(int argc, char** argv) {
  int runs = 5;
  int seed_base = 1;
  int evaluation_episodes = 20;
  std::string config_path = std::string(RLSF_SOURCE_DIR) + "/configs/pendulum_ppo.yaml";
  std::vector<std::string> overrides;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--runs" && i + 1 < argc) {
      runs = std::stoi(argv[++i]);
    } else if (arg == "--seed-base" && i + 1 < argc) {
      seed_base = std::stoi(argv[++i]);
    } else if (arg == "--evaluation-episodes" && i + 1 < argc) {
      evaluation_episodes = std::stoi(argv[++i]);
      if (evaluation_episodes < 1) {
        throw rlsf::InputError("--evaluation-episodes", argv[i], "at least 1");
      }
    } else if (arg == "--config" && i + 1 < argc) {
      config_path = argv[++i];
    } else if (arg == "--set" && i + 1 < argc) {
      overrides.push_back(argv[++i]);
    } else {
      std::fprintf(stderr,
                   "usage: %s [--runs N] [--seed-base S] [--evaluation-episodes E] [--config FILE] "
                   "[--set key=value ...]\n",
                   argv[0]);
      return 2;
    }
  }
  nlohmann::json result_runs = nlohmann::json::array();
  std::vector<double> seconds, returns, evaluation_returns;
  std::int64_t env_steps = 0;
  std::string threads = "1";  // the last threads=N among the overrides wins
  for (const std::string& o : overrides) {
    if (o.rfind("threads=", 0) == 0) threads = o.substr(8);
  }
  for (int run = seed_base; run < seed_base + runs; ++run) {
    rlsf::config::Source source;
    source.AddYamlFile(config_path);
    source.AddOverride("threads=1");  // the configs say auto; a --set threads=N comes after
    for (const std::string& o : overrides) source.AddOverride(o);
    source.AddOverride("seed=" + std::to_string(run));
    const rlsf::algorithms::ConfiguredTrainer trainer = rlsf::algorithms::ConfigureTrainer(source);
    const std::int64_t iterations = trainer.trainer->run().iterations;

    const rlsf::Stopwatch clock;
    std::unique_ptr<rlsf::algorithms::TrainingLoop> loop = trainer.trainer->MakeLoop();
    rlsf::algorithms::IterationReport last;
    loop->Train(iterations, [&](const rlsf::algorithms::IterationReport& report) {
      last = report;
      return rlsf::algorithms::LoopControl::kContinue;
    });
    const double wall = clock.ElapsedSeconds();

    const double final_return = last.metrics.Get("episode_return");
    env_steps = static_cast<std::int64_t>(last.metrics.Get("env_steps"));
    const rlsf::algorithms::EvaluationResult evaluation = loop->Evaluate(
        evaluation_episodes, true, rlsf::DeriveSeed(static_cast<std::uint64_t>(run), "evaluation"));
    seconds.push_back(wall);
    returns.push_back(final_return);
    evaluation_returns.push_back(evaluation.episode_return);
    result_runs.push_back({{"seed", run},
                           {"wall_seconds", wall},
                           {"final_return", final_return},
                           {"final_episodes", last.metrics.Get("episodes")},
                           {"deterministic_evaluation_return", evaluation.episode_return},
                           {"env_steps", env_steps},
                           {"env_steps_per_second", static_cast<double>(env_steps) / wall}});
  }
  const nlohmann::json out = {
      {"benchmark", "ppo_pendulum_rltools_setting"},
      {"config", config_path},
      {"overrides", overrides},
      {"mlp_kernel", rlsf::MlpKernelName(rlsf::MlpKernel::kAuto)},
      {"threads", threads},
      {"evaluation_episodes", evaluation_episodes},
      {"env_steps", env_steps},
      {"runs", result_runs},
      {"median_wall_seconds", Median(seconds)},
      {"median_final_return", Median(returns)},
      {"median_deterministic_evaluation_return", Median(evaluation_returns)},
      {"final_returns", returns},
      {"reference", {{"rltools_wall_seconds", 0.68}, {"rltools_return", -179.0}}},
      {"target", {{"max_wall_seconds", 1.0}, {"min_return", -200.0}}},
      {"meets_target", Median(seconds) <= 1.0 && Median(returns) >= -200.0}};
  std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Main(argc, argv);
  } catch (const rlsf::InputError& e) {
    std::fprintf(stderr, "ppo_pendulum_bench: error: %s\n", e.what());
    return 2;
  }
}
