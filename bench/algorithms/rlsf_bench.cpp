// The whole RLSF loop on `point_circle` (issue 7 item 8): env steps per second of collection,
// feedback, classifier fit, relabel and update together, the share of time each part takes, and
// the wall time until the run reaches its final return.
//
// Each run trains configs/point_circle_rlsf.yaml (or --config) from scratch with its own seed
// (seeds 1..runs), timed from the loop's construction to the end of the last update (no files
// written). The final return is the mean of the last 10 iterations' episode returns; the time to
// reach it is the wall time at the first iteration whose 10-iteration running mean comes within
// (1 - reach) of it (of its absolute value; --reach 0.95 by default, 0.9: "90% of the final").
// With --threads 1,2 each seed runs once on each count, the order alternating seed by seed, and
// the output adds per count the medians and, per seed, the speed ratio to the first count, beside
// the FMA ceiling on 1 and on 2 threads measured in the same run (bench/common/machine_peak.h).
// Results do not depend on the thread count, so the runs of a seed end at the same return.
// For scale: the reference code spends about 169 s per 50,000-step iteration on these 2 cores at
// its best set-up.
//
//   build/bench/algorithms/rlsf_bench [--runs N] [--threads T1,T2,...] [--reach F]
//       [--config FILE] [--set key=value ...]
// prints one JSON object: each run, and the medians.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "algorithms/rlsf.h"
#include "algorithms/trainers.h"
#include "bench/common/bench_util.h"
#include "bench/common/machine_peak.h"
#include "core/config.h"
#include "core/error.h"
#include "core/timer.h"

namespace {

const char* const kPartNames[5] = {"collect", "feedback", "fit", "relabel", "update"};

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

struct RunResult {
  nlohmann::json json;
  double seconds = 0.0, steps_per_second = 0.0, final_return = 0.0, reached = 0.0;
  double parts[5] = {0, 0, 0, 0, 0};
};

// One training of `seed` (on `threads` threads, or the config's when empty).
RunResult RunOnce(const std::string& config_path, const std::vector<std::string>& overrides,
                  int seed, const std::string& threads, double reach) {
  rlsf::config::Source source;
  source.AddYamlFile(config_path);
  for (const std::string& o : overrides) source.AddOverride(o);
  if (!threads.empty()) source.AddOverride("threads=" + threads);
  source.AddOverride("seed=" + std::to_string(seed));
  const rlsf::algorithms::ConfiguredTrainer trainer = rlsf::algorithms::ConfigureTrainer(source);
  const std::int64_t iterations = trainer.trainer->run().iterations;
  const rlsf::Stopwatch clock;
  std::unique_ptr<rlsf::algorithms::TrainingLoop> loop = trainer.trainer->MakeLoop();
  auto* rlsf_loop = dynamic_cast<rlsf::algorithms::RlsfLoop*>(loop.get());
  if (rlsf_loop == nullptr) throw rlsf::InputError("algorithm", loop->algorithm(), "rlsf");
  std::vector<double> returns, wall;
  RunResult r;
  for (std::int64_t i = 0; i < iterations; ++i) {
    const auto report = loop->RunIteration();
    returns.push_back(report.metrics.Get("episode_return"));
    wall.push_back(clock.ElapsedSeconds());
    const auto& t = rlsf_loop->last_timing();
    const double p[5] = {t.collect, t.feedback, t.fit, t.relabel, t.update};
    for (int k = 0; k < 5; ++k) r.parts[k] += p[k];
  }
  r.seconds = clock.ElapsedSeconds();
  r.final_return = RunningMean(returns, returns.size(), 10);
  r.reached = r.seconds;
  for (std::size_t i = 1; i <= returns.size(); ++i) {
    if (RunningMean(returns, i, 10) >= r.final_return - (1.0 - reach) * std::abs(r.final_return)) {
      r.reached = wall[i - 1];
      break;
    }
  }
  const double steps = static_cast<double>(rlsf_loop->env_steps());
  r.steps_per_second = steps / r.seconds;
  double parts_sum = 0.0;
  for (double p : r.parts) parts_sum += p;
  nlohmann::json shares;
  for (int k = 0; k < 5; ++k) shares[kPartNames[k]] = r.parts[k] / parts_sum;
  r.json = {{"seed", seed},
            {"threads", threads.empty() ? "config" : threads},
            {"seconds", r.seconds},
            {"env_steps", steps},
            {"steps_per_second", r.steps_per_second},
            {"final_return", r.final_return},
            {"seconds_to_final_return", r.reached},
            {"queries", rlsf_loop->planner().accountant().charged()},
            {"shares", shares}};
  std::fprintf(
      stderr, "seed %d, threads %s: %.1f s, %.0f steps/s, final return %.2f reached after %.1f s\n",
      seed, threads.empty() ? "(config)" : threads.c_str(), r.seconds, r.steps_per_second,
      r.final_return, r.reached);
  return r;
}

int Main(int argc, char** argv) {
  int runs = 3;
  double reach = 0.95;
  std::vector<std::string> thread_counts = {""};  // "": the config's
  std::string config_path = std::string(RLSF_SOURCE_DIR) + "/configs/point_circle_rlsf.yaml";
  std::vector<std::string> overrides;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--runs" && i + 1 < argc) {
      runs = std::stoi(argv[++i]);
    } else if (arg == "--reach" && i + 1 < argc) {
      reach = std::stod(argv[++i]);
      if (!(reach > 0.0 && reach <= 1.0)) throw rlsf::InputError("--reach", argv[i], "in (0, 1]");
    } else if (arg == "--threads" && i + 1 < argc) {
      thread_counts.clear();
      std::stringstream list(argv[++i]);
      for (std::string t; std::getline(list, t, ',');) {
        if (t.empty() || t.find_first_not_of("0123456789") != std::string::npos || t == "0") {
          throw rlsf::InputError("--threads", argv[i], "a list of thread counts >= 1, e.g. 1,2");
        }
        thread_counts.push_back(t);
      }
      if (thread_counts.empty()) throw rlsf::InputError("--threads", argv[i], "e.g. 1,2");
    } else if (arg == "--config" && i + 1 < argc) {
      config_path = argv[++i];
    } else if (arg == "--set" && i + 1 < argc) {
      overrides.push_back(argv[++i]);
    } else {
      std::fprintf(stderr,
                   "usage: %s [--runs N] [--threads T1,T2,...] [--reach F] [--config FILE] "
                   "[--set key=value ...]\n",
                   argv[0]);
      return 2;
    }
  }
  const std::size_t counts = thread_counts.size();
  std::vector<double> fma_ceiling;
  if (counts > 1) {
    fma_ceiling = {rlsf::bench::FmaCeilingGflops(1), rlsf::bench::FmaCeilingGflops(2)};
  }
  nlohmann::json out_runs = nlohmann::json::array();
  std::vector<std::vector<double>> steps_per_second(counts), seconds(counts), final_returns(counts),
      time_to_final(counts), ratio_to_first(counts);
  double parts_total[5] = {0, 0, 0, 0, 0};
  for (int seed = 1; seed <= runs; ++seed) {
    std::vector<RunResult> of_seed(counts);
    for (std::size_t j = 0; j < counts; ++j) {
      const std::size_t c = seed % 2 == 1 ? j : counts - 1 - j;  // alternate the order
      of_seed[c] = RunOnce(config_path, overrides, seed, thread_counts[c], reach);
    }
    for (std::size_t c = 0; c < counts; ++c) {
      const RunResult& r = of_seed[c];
      out_runs.push_back(r.json);
      steps_per_second[c].push_back(r.steps_per_second);
      seconds[c].push_back(r.seconds);
      final_returns[c].push_back(r.final_return);
      time_to_final[c].push_back(r.reached);
      ratio_to_first[c].push_back(of_seed[0].seconds / r.seconds);
      for (int k = 0; k < 5; ++k) parts_total[k] += r.parts[k];
    }
  }
  double parts_sum = 0.0;
  for (double p : parts_total) parts_sum += p;
  nlohmann::json shares;
  for (int k = 0; k < 5; ++k) shares[kPartNames[k]] = parts_total[k] / parts_sum;
  using rlsf::bench::Median;
  const double per_50k = 50000.0 / Median(steps_per_second[0]);
  nlohmann::json out = {{"benchmark", "rlsf_loop"},
                        {"config", config_path},
                        {"overrides", overrides},
                        {"reach", reach},
                        {"runs", out_runs},
                        {"median_steps_per_second", Median(steps_per_second[0])},
                        {"median_seconds", Median(seconds[0])},
                        {"median_final_return", Median(final_returns[0])},
                        {"median_seconds_to_final_return", Median(time_to_final[0])},
                        {"seconds_per_50000_steps", per_50k},
                        {"reference_seconds_per_50000_steps", 169.0},
                        {"speedup_per_50000_steps", 169.0 / per_50k},
                        {"shares", shares}};
  if (counts > 1) {
    nlohmann::json by_threads = nlohmann::json::array();
    for (std::size_t c = 0; c < counts; ++c) {
      by_threads.push_back({{"threads", thread_counts[c]},
                            {"median_seconds", Median(seconds[c])},
                            {"median_steps_per_second", Median(steps_per_second[c])},
                            {"median_final_return", Median(final_returns[c])},
                            {"seconds_to_final_return", time_to_final[c]},
                            {"median_seconds_to_final_return", Median(time_to_final[c])},
                            {"speedup_over_first_per_seed", ratio_to_first[c]},
                            {"median_speedup_over_first", Median(ratio_to_first[c])}});
    }
    out["by_threads"] = by_threads;
    out["fma_ceiling_gflops"] = {{"1_thread", fma_ceiling[0]}, {"2_threads", fma_ceiling[1]}};
  }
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
