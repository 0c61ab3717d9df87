// The whole RLSF loop on `point_circle` (issue 7 item 8): env steps per second of collection,
// feedback, classifier fit, relabel and update together, the share of time each part takes, and
// the wall time until the run reaches its final return.
//
// Each run trains configs/point_circle_rlsf.yaml (or --config) from scratch with its own seed
// (seeds 1..runs), timed from the loop's construction to the end of the last update (no files
// written). The final return is the mean of the last 10 iterations' episode returns; the time to
// reach it is the wall time at the first iteration whose 10-iteration running mean comes within
// 5% of it (of its absolute value). For scale: the reference code spends about 169 s per
// 50,000-step iteration on these 2 cores at its best set-up.
//
//   build/bench/algorithms/rlsf_bench [--runs N] [--config FILE] [--set key=value ...]
// prints one JSON object: each run, and the medians.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "algorithms/rlsf.h"
#include "algorithms/trainers.h"
#include "bench/common/bench_util.h"
#include "core/config.h"
#include "core/error.h"
#include "core/timer.h"

namespace {

double RunningMean(const std::vector<double>& v, std::size_t end, std::size_t n) {
  const std::size_t begin = end > n ? end - n : 0;
  double sum = 0.0;
  int count = 0;
  for (std::size_t i = begin; i < end; ++i) {
    if (std::isfinite(v[i])) {
      sum += v[i];
      ++count;
    }
  }
  return count > 0 ? sum / count : std::nan("");
}

int Main(int argc, char** argv) {
  int runs = 3;
  std::string config_path = std::string(RLSF_SOURCE_DIR) + "/configs/point_circle_rlsf.yaml";
  std::vector<std::string> overrides;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--runs" && i + 1 < argc) {
      runs = std::stoi(argv[++i]);
    } else if (arg == "--config" && i + 1 < argc) {
      config_path = argv[++i];
    } else if (arg == "--set" && i + 1 < argc) {
      overrides.push_back(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: %s [--runs N] [--config FILE] [--set key=value ...]\n", argv[0]);
      return 2;
    }
  }
  nlohmann::json out_runs = nlohmann::json::array();
  std::vector<double> steps_per_second, seconds, final_returns, time_to_final;
  double parts_total[5] = {0, 0, 0, 0, 0};
  for (int run = 1; run <= runs; ++run) {
    rlsf::config::Source source;
    source.AddYamlFile(config_path);
    for (const std::string& o : overrides) source.AddOverride(o);
    source.AddOverride("seed=" + std::to_string(run));
    const rlsf::algorithms::ConfiguredTrainer trainer = rlsf::algorithms::ConfigureTrainer(source);
    const std::int64_t iterations = trainer.trainer->run().iterations;
    const rlsf::Stopwatch clock;
    std::unique_ptr<rlsf::algorithms::TrainingLoop> loop = trainer.trainer->MakeLoop();
    auto* rlsf_loop = dynamic_cast<rlsf::algorithms::RlsfLoop*>(loop.get());
    if (rlsf_loop == nullptr) throw rlsf::InputError("algorithm", loop->algorithm(), "rlsf");
    std::vector<double> returns, wall;
    double parts[5] = {0, 0, 0, 0, 0};
    for (std::int64_t i = 0; i < iterations; ++i) {
      const auto report = loop->RunIteration();
      returns.push_back(report.metrics.Get("episode_return"));
      wall.push_back(clock.ElapsedSeconds());
      const auto& t = rlsf_loop->last_timing();
      const double p[5] = {t.collect, t.feedback, t.fit, t.relabel, t.update};
      for (int k = 0; k < 5; ++k) parts[k] += p[k];
    }
    const double total = clock.ElapsedSeconds();
    const double final_return = RunningMean(returns, returns.size(), 10);
    double reached = total;
    for (std::size_t i = 1; i <= returns.size(); ++i) {
      if (RunningMean(returns, i, 10) >= final_return - 0.05 * std::abs(final_return)) {
        reached = wall[i - 1];
        break;
      }
    }
    const double steps = static_cast<double>(rlsf_loop->env_steps());
    double parts_sum = 0.0;
    for (double p : parts) parts_sum += p;
    nlohmann::json shares;
    const char* names[5] = {"collect", "feedback", "fit", "relabel", "update"};
    for (int k = 0; k < 5; ++k) {
      shares[names[k]] = parts[k] / parts_sum;
      parts_total[k] += parts[k];
    }
    out_runs.push_back({{"seed", run},
                        {"seconds", total},
                        {"env_steps", steps},
                        {"steps_per_second", steps / total},
                        {"final_return", final_return},
                        {"seconds_to_final_return", reached},
                        {"queries", rlsf_loop->planner().accountant().charged()},
                        {"shares", shares}});
    steps_per_second.push_back(steps / total);
    seconds.push_back(total);
    final_returns.push_back(final_return);
    time_to_final.push_back(reached);
    std::fprintf(stderr, "run %d: %.1f s, %.0f steps/s, final return %.2f reached after %.1f s\n",
                 run, total, steps / total, final_return, reached);
  }
  double parts_sum = 0.0;
  for (double p : parts_total) parts_sum += p;
  nlohmann::json shares;
  const char* names[5] = {"collect", "feedback", "fit", "relabel", "update"};
  for (int k = 0; k < 5; ++k) shares[names[k]] = parts_total[k] / parts_sum;
  const double per_50k = 50000.0 / rlsf::bench::Median(steps_per_second);
  nlohmann::json out = {{"benchmark", "rlsf_loop"},
                        {"config", config_path},
                        {"overrides", overrides},
                        {"runs", out_runs},
                        {"median_steps_per_second", rlsf::bench::Median(steps_per_second)},
                        {"median_seconds", rlsf::bench::Median(seconds)},
                        {"median_final_return", rlsf::bench::Median(final_returns)},
                        {"median_seconds_to_final_return", rlsf::bench::Median(time_to_final)},
                        {"seconds_per_50000_steps", per_50k},
                        {"reference_seconds_per_50000_steps", 169.0},
                        {"speedup_per_50000_steps", 169.0 / per_50k},
                        {"shares", shares}};
  std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Main(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rlsf_bench: %s\n", e.what());
    return 1;
  }
}
