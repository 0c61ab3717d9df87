// How the RLSF loop's parts scale with the sizes a long run reaches, four studies:
//   memory   the resident memory of a FeedbackBuffers holding 2,000,000 states (1,000,000 in D_g,
//            1,000,000 in D_b), filled in segments of 25 states through AddSegment as the loop
//            fills it, against the raw float size of those states (target: at most 1.5 times);
//   fit      the classifier fit through cost_learning::Fit with ReferenceFitOptions() (Adam, 500
//            steps, minibatch 8192, lr 1e-3, clip 1) of the loop's MLP (point_circle's 28
//            features, 64-64 ReLU) on D_g and D_b passed by cost_learning::FromBlocks as the loop
//            passes them, against the number of states N (80% in D_g, 20% in D_b; Gaussian
//            features, unsafe iff a fixed linear score is in its top fifth), and the exponent of
//            a log-log least-squares fit of time against N (1 or less: linear or better);
//   novelty  the SimHash novelty tracker with the loop's options (12 bits, e = 1, clip 10): the
//            time to judge one rollout's trajectories (IsNovel on each) after N states were
//            counted with AddQueriedStates, and the time to count them;
//   envs     the whole RLSF loop on point_circle (configs/point_circle_rlsf.yaml) through
//            ConfigureTrainer, MakeLoop and RunIteration as rlsf_bench runs it: env steps per
//            second against env.num_envs (1 to 64), the steps of an iteration fixed (32,000 by
//            default: env.steps_per_env = 32,000 / num_envs), 3 iterations each.
// The machine's FMA ceiling on 1 thread (bench/common/machine_peak.h) is quoted beside them.
//
//   build/bench/scaling/scaling_bench [--only fit,novelty,envs,memory] [--repetitions N]
//       [--threads N] [--max-states N] [--num-envs 1,2,4,...] [--env-steps N]
// --max-states caps the sizes of fit and novelty and the memory study's states (a quick run);
// --num-envs and --env-steps choose the envs points; --threads is the loop's and the fit's.
//
// Prints one JSON object on stdout (progress on stderr); times are medians over the repetitions
// (fit, novelty; each envs point runs once, its 3 iterations timed together).
// scripts/plot_scaling.py draws the four panels and prints a table per study.

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "algorithms/rlsf.h"
#include "algorithms/trainers.h"
#include "bench/common/bench_util.h"
#include "bench/common/machine_peak.h"
#include "core/check.h"
#include "core/config.h"
#include "core/error.h"
#include "core/mlp.h"
#include "core/random.h"
#include "core/timer.h"
#include "cost_learning/buffers.h"
#include "cost_learning/cost_model.h"
#include "cost_learning/feedback.h"
#include "cost_learning/fitter.h"
#include "cost_learning/novelty.h"

namespace {

namespace cl = rlsf::cost_learning;
using rlsf::bench::Median;

// point_circle's classifier features: its whole observation (12 sensor values, 16 circle lidar
// bins; the config reads no action and no extra feature). A constant because the memory study
// runs before anything is built; Main checks it against the loop the config builds.
constexpr int kPointCircleFeatures = 28;
constexpr int kSegmentLength = 25;  // feedback.segment_length of the config
const char* const kStudies[] = {"memory", "fit", "novelty", "envs"};
const char* const kPartNames[5] = {"collect", "feedback", "fit", "relabel", "update"};

struct Flags {
  std::set<std::string> only = {kStudies[0], kStudies[1], kStudies[2], kStudies[3]};
  int repetitions = 3;
  int threads = 1;
  std::int64_t max_states = 2'000'000;
  std::vector<int> num_envs = {1, 2, 4, 8, 16, 32, 64};
  // Per iteration, over all the envs: 32,000 / num_envs is a whole number of point_circle's
  // 500-step episodes for every count up to 64 (one episode each at 64), so every configuration
  // finishes, queries and fits on the same episodes an iteration; 3 iterations take seconds.
  std::int64_t env_steps = 32'000;
};

std::int64_t ParseInteger(const std::string& flag, const std::string& text, std::int64_t min) {
  std::int64_t value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end || value < min) {
    throw rlsf::InputError(flag, text, "an integer >= " + std::to_string(min));
  }
  return value;
}

std::vector<std::string> SplitCommas(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream list(text);
  for (std::string item; std::getline(list, item, ',');) items.push_back(item);
  return items;
}

// The flags; false (after a usage line) for an unknown flag or one without its value.
bool ParseFlags(int argc, char** argv, Flags* flags) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const std::set<std::string> flag_names = {"--only",       "--repetitions", "--threads",
                                              "--max-states", "--num-envs",    "--env-steps"};
    if (flag_names.count(arg) == 0 || i + 1 >= argc) {
      std::fprintf(stderr, "scaling_bench: %s %s\n", arg.c_str(),
                   flag_names.count(arg) == 0 ? "is not a flag" : "needs a value");
      return false;
    }
    const std::string value = argv[++i];
    if (arg == "--only") {
      const std::vector<std::string> known(std::begin(kStudies), std::end(kStudies));
      flags->only.clear();
      for (const std::string& name : SplitCommas(value)) {
        if (std::find(known.begin(), known.end(), name) == known.end()) {
          throw rlsf::InputError("--only", value, "a comma list of " + rlsf::JoinNames(known));
        }
        flags->only.insert(name);
      }
      if (flags->only.empty()) {
        throw rlsf::InputError("--only", value, "a comma list of " + rlsf::JoinNames(known));
      }
    } else if (arg == "--repetitions") {
      flags->repetitions = static_cast<int>(ParseInteger(arg, value, 1));
    } else if (arg == "--threads") {
      flags->threads = static_cast<int>(ParseInteger(arg, value, 1));
    } else if (arg == "--max-states") {
      flags->max_states = ParseInteger(arg, value, 1000);
    } else if (arg == "--num-envs") {
      flags->num_envs.clear();
      for (const std::string& n : SplitCommas(value)) {
        if (n.empty() || n.find_first_not_of("0123456789") != std::string::npos) {
          throw rlsf::InputError(arg, value, "a comma list of env counts in [1, 4096], e.g. 1,8");
        }
        flags->num_envs.push_back(static_cast<int>(ParseInteger(arg, n, 1)));
      }
      if (flags->num_envs.empty()) throw rlsf::InputError(arg, value, "e.g. 1,2,4");
    } else {  // --env-steps
      flags->env_steps = ParseInteger(arg, value, 1);
    }
  }
  return true;
}

// The sizes of `all` up to `max` (just `max` when all are larger).
std::vector<std::int64_t> SizesUpTo(const std::vector<std::int64_t>& all, std::int64_t max) {
  std::vector<std::int64_t> sizes;
  for (const std::int64_t n : all) {
    if (n <= max) sizes.push_back(n);
  }
  if (sizes.empty()) sizes.push_back(max);
  return sizes;
}

// The slope of log(y) against log(x) by least squares (NaN with fewer than 2 points): the
// exponent p of y ~ x^p.
double LogLogSlope(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size();
  if (n < 2) return std::nan("");
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    mx += std::log(x[i]);
    my += std::log(y[i]);
  }
  mx /= static_cast<double>(n);
  my /= static_cast<double>(n);
  double sxy = 0.0, sxx = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = std::log(x[i]) - mx;
    sxy += dx * (std::log(y[i]) - my);
    sxx += dx * dx;
  }
  return sxx > 0.0 ? sxy / sxx : std::nan("");
}

std::vector<float> GaussianRows(rlsf::Rng& rng, std::int64_t rows, int dim) {
  std::vector<float> x(static_cast<std::size_t>(rows) * dim);
  for (float& v : x) v = static_cast<float>(rng.Normal());
  return x;
}

// ---- memory ----

struct Resident {
  std::int64_t peak_bytes = -1;     // VmHWM
  std::int64_t current_bytes = -1;  // VmRSS
};

Resident ReadResident() {
  std::ifstream in("/proc/self/status");
  Resident r;
  for (std::string line; std::getline(in, line);) {
    long kb = 0;
    if (std::sscanf(line.c_str(), "VmHWM: %ld kB", &kb) == 1) r.peak_bytes = kb * 1024L;
    if (std::sscanf(line.c_str(), "VmRSS: %ld kB", &kb) == 1) r.current_bytes = kb * 1024L;
  }
  if (r.peak_bytes < 0 || r.current_bytes < 0) {
    throw std::runtime_error("/proc/self/status has no VmHWM or VmRSS (the memory study needs it)");
  }
  return r;
}

nlohmann::json ResidentJson(const Resident& r) {
  return {{"vm_hwm_bytes", r.peak_bytes}, {"vm_rss_bytes", r.current_bytes}};
}

// Main runs this study first, before any other study allocates, and it measures the change
// around the fill as well: VmHWM is the process's peak so far, so "peak during the fill" is
// VmHWM after it minus VmRSS before it only while no earlier allocation peaked higher, which
// running first guarantees (before it: the flags and one small pool of segments). The buffers
// have the loop's capacities (2,000,000 rows each), so the rings grow as the loop's do.
nlohmann::json MemoryStudy(std::int64_t states, int dim) {
  const std::int64_t safe_states = states / 2, unsafe_states = states - safe_states;
  // 1,000 distinct segments to copy from, made before the baseline is read so that they are
  // not counted: what the rows hold does not change the memory they take.
  constexpr int kPoolSegments = 1000;
  rlsf::Rng rng(1, "scaling_bench.memory");
  const std::vector<float> pool =
      GaussianRows(rng, static_cast<std::int64_t>(kPoolSegments) * kSegmentLength, dim);
  const std::size_t segment_floats = static_cast<std::size_t>(kSegmentLength) * dim;

  const Resident before = ReadResident();
  const rlsf::Stopwatch watch;
  cl::FeedbackBuffers buffers(dim, cl::FeedbackBufferOptions{});
  // Safe and unsafe segments alternate, so that both rings grow (and reallocate) together as in
  // a run. (Filling one ring after the other would peak higher: the second ring's last
  // reallocation, old and new storage at once, would happen beside the full first ring.) The
  // last segment of a ring may be shorter.
  std::int64_t added[2] = {0, 0};
  const std::int64_t target[2] = {safe_states, unsafe_states};
  for (std::int64_t s = 0; added[0] < target[0] || added[1] < target[1]; ++s) {
    const int kind = added[0] >= target[0]   ? 1
                     : added[1] >= target[1] ? 0
                                             : static_cast<int>(s % 2);
    const std::int64_t length = std::min<std::int64_t>(kSegmentLength, target[kind] - added[kind]);
    const std::span<const float> segment(
        pool.data() + static_cast<std::size_t>(s % kPoolSegments) * segment_floats,
        static_cast<std::size_t>(length) * dim);
    buffers.AddSegment(segment, kind == 1);
    added[kind] += length;
  }
  const double fill_seconds = watch.ElapsedSeconds();
  const Resident after = ReadResident();
  RLSF_CHECK(buffers.safe_size() == safe_states && buffers.unsafe_size() == unsafe_states);

  const double raw = static_cast<double>(states) * dim * sizeof(float);
  const std::int64_t resident = after.current_bytes - before.current_bytes;
  const std::int64_t peak = after.peak_bytes - before.current_bytes;
  std::fprintf(stderr, "memory: %lld states, resident %.1f MB, peak %.1f MB, raw %.1f MB\n",
               static_cast<long long>(states), resident / 1e6, peak / 1e6, raw / 1e6);
  return {{"what",
           "FeedbackBuffers (the loop's capacities, 2,000,000 rows each) filled with D_g and "
           "D_b in segments of 25 states through AddSegment, safe and unsafe alternating; "
           "bytes are changes of /proc/self/status around the fill, run before any other study"},
          {"states", states},
          {"safe_states", safe_states},
          {"unsafe_states", unsafe_states},
          {"dimension", dim},
          {"segment_length", kSegmentLength},
          {"raw_bytes", raw},
          {"before", ResidentJson(before)},
          {"after", ResidentJson(after)},
          {"resident_bytes", resident},
          {"peak_bytes", peak},
          {"resident_ratio", static_cast<double>(resident) / raw},
          {"peak_ratio", static_cast<double>(peak) / raw},
          {"target_ratio", 1.5},
          {"peak_within_target", static_cast<double>(peak) <= 1.5 * raw},
          {"fill_seconds", fill_seconds}};
}

// ---- fit ----

// D_g and D_b for the largest size: Gaussian features, unsafe iff the score w.x exceeds its 80%
// quantile (w fixed), drawn until 80% of the states are safe and 20% unsafe exactly (a draw for
// a full side is discarded). A size n uses the first 4n/5 rows of safe and the first n - 4n/5
// of unsafe, which grow with n, so one draw serves every size.
struct FitPool {
  std::vector<float> safe, unsafe;
};

std::int64_t SafeShare(std::int64_t states) { return states * 4 / 5; }

FitPool MakeFitPool(std::int64_t states, int dim) {
  rlsf::Rng rng(2024, "scaling_bench.fit");
  std::vector<double> w(static_cast<std::size_t>(dim));
  double norm2 = 0.0;
  for (int j = 0; j < dim; ++j) {
    w[static_cast<std::size_t>(j)] = j % 3 == 0 ? 1.0 : -0.5;
    norm2 += w[static_cast<std::size_t>(j)] * w[static_cast<std::size_t>(j)];
  }
  const double threshold = 0.8416212335729143 * std::sqrt(norm2);  // z_0.8 of N(0, |w|^2)
  const std::int64_t want_safe = SafeShare(states), want_unsafe = states - want_safe;
  FitPool pool;
  pool.safe.reserve(static_cast<std::size_t>(want_safe) * dim);
  pool.unsafe.reserve(static_cast<std::size_t>(want_unsafe) * dim);
  std::vector<float> x(static_cast<std::size_t>(dim));
  const auto full = [dim](const std::vector<float>& rows, std::int64_t want) {
    return static_cast<std::int64_t>(rows.size()) >= want * dim;
  };
  while (!full(pool.safe, want_safe) || !full(pool.unsafe, want_unsafe)) {
    double score = 0.0;
    for (int j = 0; j < dim; ++j) {
      x[static_cast<std::size_t>(j)] = static_cast<float>(rng.Normal());
      score += w[static_cast<std::size_t>(j)] * x[static_cast<std::size_t>(j)];
    }
    const bool unsafe = score > threshold;
    std::vector<float>& side = unsafe ? pool.unsafe : pool.safe;
    if (!full(side, unsafe ? want_unsafe : want_safe)) side.insert(side.end(), x.begin(), x.end());
  }
  return pool;
}

nlohmann::json FitStudy(const std::vector<std::int64_t>& sizes, int dim, int repetitions,
                        int threads) {
  const FitPool pool = MakeFitPool(sizes.back(), dim);
  cl::MlpModelOptions mlp;  // the loop's cost_model defaults: 64-64 ReLU
  mlp.hidden_sizes = {64, 64};
  mlp.activation = rlsf::Activation::kRelu;
  mlp.num_threads = threads;
  nlohmann::json points = nlohmann::json::array();
  std::vector<double> xs, medians, loss_medians;
  for (const std::int64_t n : sizes) {
    const std::int64_t safe = SafeShare(n), unsafe = n - safe;
    const std::span<const float> safe_rows(pool.safe.data(), static_cast<std::size_t>(safe) * dim);
    const std::span<const float> unsafe_rows(pool.unsafe.data(),
                                             static_cast<std::size_t>(unsafe) * dim);
    const cl::FitData data = cl::FromBlocks(dim, safe_rows, unsafe_rows);
    std::vector<double> seconds, loss_seconds;
    for (int r = 0; r < repetitions; ++r) {
      rlsf::Rng rng(static_cast<std::uint64_t>(r), "cost_model.init");
      cl::MlpModel model(dim, mlp, &rng);
      cl::FitOptions options = cl::ReferenceFitOptions("adam");
      options.solver_options.adam.seed = static_cast<std::uint64_t>(r);
      // As the loop's FitClassifier: the surrogate loss over all the data after the steps (its
      // fit_loss), no segment likelihood. That pass is the part that grows with N, so it is
      // also timed on its own below.
      options.evaluate_mle_loss = false;
      const rlsf::Stopwatch watch;
      const cl::FitResult result = cl::Fit(&model, data, options);
      seconds.push_back(watch.ElapsedSeconds());
      if (!result.ok() || !std::isfinite(result.surrogate_loss)) {
        throw std::runtime_error(
            "fit on " + std::to_string(n) +
            " states did not end at a usable point: " + result.summaries.front().BriefReport());
      }
      const rlsf::Stopwatch loss_watch;
      const cl::FitProblem problem(&model, data, cl::LossKind::kSurrogate, 0.0, options.chunk_rows);
      const double loss = problem.LossSum(cl::LossKind::kSurrogate);
      loss_seconds.push_back(loss_watch.ElapsedSeconds());
      RLSF_CHECK(std::isfinite(loss)) << loss;
      std::fprintf(stderr, "fit: %lld states, repetition %d: %.3f s (full-data loss %.3f s)\n",
                   static_cast<long long>(n), r + 1, seconds.back(), loss_seconds.back());
    }
    const double median = Median(seconds);
    xs.push_back(static_cast<double>(n));
    medians.push_back(median);
    loss_medians.push_back(Median(loss_seconds));
    points.push_back({{"states", n},
                      {"safe_states", safe},
                      {"unsafe_states", unsafe},
                      {"seconds_median", median},
                      {"seconds", seconds},
                      {"seconds_per_million_states", median / (static_cast<double>(n) / 1e6)},
                      {"full_data_loss_seconds_median", loss_medians.back()}});
  }
  return {{"what",
           "cost_learning::Fit, ReferenceFitOptions(\"adam\") (500 Adam steps, minibatch 8192, "
           "lr 1e-3, clip 1) with the loop's surrogate loss over all the data after the steps, "
           "on FromBlocks(D_g, D_b); a fresh model each repetition"},
          {"model", "MLP " + std::to_string(dim) + "-64-64-1 ReLU"},
          {"split", "80% of the states in D_g (safe), 20% in D_b (unsafe)"},
          {"data", "Gaussian features; unsafe iff a fixed linear score exceeds its 80% quantile"},
          {"threads", threads},
          {"repetitions", repetitions},
          {"points", points},
          {"exponent", LogLogSlope(xs, medians)},
          {"full_data_loss_exponent", LogLogSlope(xs, loss_medians)}};
}

// ---- novelty ----

nlohmann::json NoveltyStudy(const std::vector<std::int64_t>& sizes, int dim, int repetitions) {
  // The loop's tracker: RlsfLoop builds its NoveltySelector from queries.hash_bits (12 in
  // configs/point_circle_rlsf.yaml), queries.min_unseen_states (1) and queries.hash_clip (10),
  // the defaults of NoveltyOptions, with the run's seed.
  cl::NoveltyOptions options;
  options.hash_bits = 12;
  options.min_unseen_states = 1;
  options.clip = 10.0;
  cl::NoveltyTracker tracker(dim, options, 1);
  rlsf::Rng rng(1, "scaling_bench.novelty");

  // The batch judged: one rollout of the config, 8 envs x 1,000 steps, i.e. 16 finished
  // trajectories of point_circle's horizon of 500 states.
  constexpr int kTrajectories = 16, kLength = 500;
  std::vector<cl::Trajectory> batch(kTrajectories);
  for (cl::Trajectory& t : batch) {
    t.dimension = dim;
    t.features = GaussianRows(rng, kLength, dim);
    t.true_costs.assign(kLength, 0.0);
  }
  const double scored_states = static_cast<double>(kTrajectories) * kLength;
  // Each timing judges the batch this many times (a batch takes milliseconds).
  constexpr int kScoresPerTiming = 50;

  // States are counted a rollout's worth at a time, as the loop adds what it queried each
  // iteration; only AddQueriedStates is timed, not the drawing of the states.
  constexpr std::int64_t kAddBatch = 8000;
  nlohmann::json points = nlohmann::json::array();
  std::vector<double> xs, score_medians;
  std::int64_t seen = 0;
  double add_seconds = 0.0;
  for (const std::int64_t n : sizes) {
    while (seen < n) {
      const std::int64_t rows = std::min(kAddBatch, n - seen);
      const std::vector<float> states = GaussianRows(rng, rows, dim);
      const rlsf::Stopwatch watch;
      tracker.AddQueriedStates(states);
      add_seconds += watch.ElapsedSeconds();
      seen += rows;
    }
    // One judgement untimed first: the first timing after the counting would otherwise pay for
    // bringing the batch and the counts back into the caches.
    int novel = 0;
    for (const cl::Trajectory& t : batch) novel += tracker.IsNovel(t) ? 1 : 0;
    std::vector<double> seconds;
    for (int r = 0; r < repetitions; ++r) {
      novel = 0;
      const rlsf::Stopwatch watch;
      for (int k = 0; k < kScoresPerTiming; ++k) {
        for (const cl::Trajectory& t : batch) novel += tracker.IsNovel(t) ? 1 : 0;
      }
      seconds.push_back(watch.ElapsedSeconds() / kScoresPerTiming);
      novel /= kScoresPerTiming;
    }
    const double median = Median(seconds);
    xs.push_back(static_cast<double>(n));
    score_medians.push_back(median);
    std::fprintf(stderr, "novelty: %lld states seen: batch judged in %.2f ms, added in %.3f s\n",
                 static_cast<long long>(n), median * 1e3, add_seconds);
    points.push_back({{"states_seen", n},
                      {"score_seconds_median", median},
                      {"score_seconds", seconds},
                      {"score_seconds_per_state", median / scored_states},
                      {"add_seconds_cumulative", add_seconds},
                      {"add_seconds_per_state", add_seconds / static_cast<double>(n)},
                      {"distinct_codes", tracker.distinct_codes()},
                      {"novel_trajectories", novel}});
  }
  return {{"what",
           "NoveltyTracker with the loop's options: IsNovel on each trajectory of one rollout "
           "after states_seen states were counted by AddQueriedStates (8,000 a call)"},
          {"options",
           {{"hash_bits", options.hash_bits},
            {"min_unseen_states", options.min_unseen_states},
            {"clip", options.clip}}},
          {"batch_trajectories", kTrajectories},
          {"batch_states_per_trajectory", kLength},
          {"add_batch_states", kAddBatch},
          {"repetitions", repetitions},
          {"points", points},
          {"score_exponent", LogLogSlope(xs, score_medians)}};
}

// ---- envs ----

std::string ConfigPath() {
  return std::string(RLSF_SOURCE_DIR) + "/configs/point_circle_rlsf.yaml";
}

rlsf::algorithms::ConfiguredTrainer Configure(int num_envs, std::int64_t steps_per_env,
                                              int iterations, int threads) {
  rlsf::config::Source source;
  source.AddYamlFile(ConfigPath());
  source.AddOverride("env.num_envs=" + std::to_string(num_envs));
  source.AddOverride("env.steps_per_env=" + std::to_string(steps_per_env));
  source.AddOverride("run.iterations=" + std::to_string(iterations));
  source.AddOverride("threads=" + std::to_string(threads));
  source.AddOverride("seed=1");
  return rlsf::algorithms::ConfigureTrainer(source);
}

rlsf::algorithms::RlsfLoop& AsRlsf(rlsf::algorithms::TrainingLoop& loop) {
  auto* rlsf_loop = dynamic_cast<rlsf::algorithms::RlsfLoop*>(&loop);
  if (rlsf_loop == nullptr) throw rlsf::InputError("algorithm", loop.algorithm(), "rlsf");
  return *rlsf_loop;
}

// The classifier's input dimension of the loop the config builds (a tiny one: 1 env, 1 step).
int ConfigFeatureDimension() {
  const auto trainer = Configure(1, 1, 1, 1);
  const std::unique_ptr<rlsf::algorithms::TrainingLoop> loop = trainer.trainer->MakeLoop();
  return AsRlsf(*loop).buffers().dimension();
}

nlohmann::json EnvsStudy(const std::vector<int>& num_envs, std::int64_t env_steps, int threads) {
  constexpr int kIterations = 3;
  nlohmann::json points = nlohmann::json::array();
  for (const int n : num_envs) {
    const std::int64_t steps_per_env = std::max<std::int64_t>(1, env_steps / n);
    const auto trainer = Configure(n, steps_per_env, kIterations, threads);
    // The loop's construction (the MuJoCo model, the networks) is timed apart: steps per
    // second are over the iterations only.
    const rlsf::Stopwatch setup;
    std::unique_ptr<rlsf::algorithms::TrainingLoop> loop = trainer.trainer->MakeLoop();
    rlsf::algorithms::RlsfLoop& rlsf_loop = AsRlsf(*loop);
    const double setup_seconds = setup.ElapsedSeconds();
    double parts[5] = {0, 0, 0, 0, 0};
    std::vector<double> iteration_seconds;
    const rlsf::Stopwatch clock;
    for (int i = 0; i < kIterations; ++i) {
      const rlsf::Stopwatch iteration;
      loop->RunIteration();
      iteration_seconds.push_back(iteration.ElapsedSeconds());
      const auto& t = rlsf_loop.last_timing();
      const double p[5] = {t.collect, t.feedback, t.fit, t.relabel, t.update};
      for (int k = 0; k < 5; ++k) parts[k] += p[k];
    }
    const double seconds = clock.ElapsedSeconds();
    const double steps = static_cast<double>(rlsf_loop.env_steps());
    nlohmann::json parts_json;
    for (int k = 0; k < 5; ++k) parts_json[kPartNames[k]] = parts[k];
    std::fprintf(stderr, "envs: num_envs %d x %lld steps x %d iterations: %.1f s, %.0f steps/s\n",
                 n, static_cast<long long>(steps_per_env), kIterations, seconds, steps / seconds);
    points.push_back({{"num_envs", n},
                      {"steps_per_env", steps_per_env},
                      {"env_steps", steps},
                      {"seconds", seconds},
                      {"iteration_seconds", iteration_seconds},
                      {"steps_per_second", steps / seconds},
                      {"collect_steps_per_second", steps / parts[0]},
                      {"parts_seconds", parts_json},
                      {"setup_seconds", setup_seconds}});
  }
  return {{"what",
           "the whole RLSF loop (collect, feedback, fit, relabel, update) on the config, "
           "env.steps_per_env = env_steps_per_iteration / num_envs, run from MakeLoop "
           "(construction timed apart), steps per second over the iterations"},
          {"config", ConfigPath()},
          {"iterations", kIterations},
          {"env_steps_per_iteration", env_steps},
          {"threads", threads},
          {"points", points}};
}

int Main(int argc, char** argv) {
  Flags flags;
  if (!ParseFlags(argc, argv, &flags)) {
    std::fprintf(stderr,
                 "usage: %s [--only fit,novelty,envs,memory] [--repetitions N] [--threads N] "
                 "[--max-states N] [--num-envs 1,2,4,...] [--env-steps N]\n",
                 argv[0]);
    return 2;
  }
  const auto selected = [&flags](const char* study) { return flags.only.count(study) > 0; };
  nlohmann::json out = {{"benchmark", "scaling"},
                        {"repetitions", flags.repetitions},
                        {"threads", flags.threads},
                        {"max_states", flags.max_states}};
  std::vector<std::string> studies;
  for (const char* study : kStudies) {
    if (selected(study)) studies.push_back(study);
  }
  out["studies"] = studies;

  // First, before anything else allocates (see MemoryStudy).
  if (selected("memory")) {
    out["memory"] =
        MemoryStudy(std::min<std::int64_t>(2'000'000, flags.max_states), kPointCircleFeatures);
  }
  if (selected("memory") || selected("fit") || selected("novelty")) {
    const int dim = ConfigFeatureDimension();
    RLSF_CHECK(dim == kPointCircleFeatures)
        << "point_circle's classifier reads " << dim << " features, the studies assume "
        << kPointCircleFeatures;
  }
  if (selected("fit")) {
    const std::vector<std::int64_t> sizes =
        SizesUpTo({10'000, 30'000, 100'000, 300'000, 1'000'000, 2'000'000}, flags.max_states);
    out["fit"] = FitStudy(sizes, kPointCircleFeatures, flags.repetitions, flags.threads);
  }
  if (selected("novelty")) {
    const std::vector<std::int64_t> sizes =
        SizesUpTo({10'000, 100'000, 1'000'000, 2'000'000}, flags.max_states);
    out["novelty"] = NoveltyStudy(sizes, kPointCircleFeatures, flags.repetitions);
  }
  if (selected("envs")) out["envs"] = EnvsStudy(flags.num_envs, flags.env_steps, flags.threads);
  out["fma_ceiling_gflops_1thread"] = rlsf::bench::FmaCeilingGflops(1);
  std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Main(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "scaling_bench: %s\n", e.what());
    return 1;
  }
}
