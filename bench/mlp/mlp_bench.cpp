// Benchmarks of the MLP core (issue 5 item 9, issue 6 item 7 (b) and (c)), printed as one JSON
// object on stdout (progress on stderr):
//   classifier_update  500 Adam steps, minibatch 8192, 28 -> 64 -> 64 -> 1 ReLU, BCE with logits
//   ppo_step           one full-batch critic (out 1) and actor-mean (out 2) forward + backward on
//                      50,000 rows through 28 -> 256 -> 256 -> 256 -> out ReLU
//   actor_latency      Forward of the 3 x 256 actor on 10 observations, one thread
//   gemm_peak          this machine's single-precision GEMM rate (OpenBLAS and Eigen, n = 2048)
//                      and the bare FMA-loop ceiling, 1 and 2 threads
// Each case runs every variant (the library's kernels and thread counts, and OpenBLAS GEMMs on the
// whole batch) in turn within each repetition, so that ratios come from one run; figures are
// medians over the repetitions.
//
//   build-mlp/bench/mlp/mlp_bench [--repetitions N] [--threads N] [--only a,b,c,peak]

#include <dlfcn.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench/common/machine_peak.h"
#include "bench/mlp/reference_mlp.h"
#include "core/mlp.h"
#include "core/random.h"
#include "core/thread_pool.h"
#include "core/timer.h"

#if defined(RLSF_BENCH_OPENBLAS)
#include <cblas.h>
#endif
#if defined(__AVX512F__) || defined(__AVX2__)
#include <immintrin.h>
#endif

namespace rlsf::bench {
namespace {

using Json = nlohmann::json;

struct Options {
  int repetitions = 5;
  int threads = 0;  // 0: the machine's cores
  std::set<std::string> only;
};

double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

std::vector<float> RandomVector(std::size_t size, std::uint64_t seed, double scale = 1.0) {
  Rng rng(seed);
  std::vector<float> values(size);
  for (float& value : values) value = static_cast<float>(rng.Uniform(-scale, scale));
  return values;
}

// ---------------------------------------------------------------------------------------------
// Variants: the same network and parameters, run by different kernels.

class Runner {
 public:
  virtual ~Runner() = default;
  virtual std::string name() const = 0;
  virtual void Prepare() {}   // before each timed block (OpenBLAS's thread count is global)
  virtual void Cooldown() {}  // after each timed block
  virtual void Forward(const Mlp& network, const float* x, int batch, float* y) = 0;
  virtual void Backward(const Mlp& network, const float* x, const float* dy, int batch,
                        float* gradient) = 0;
};

class LibraryRunner : public Runner {
 public:
  LibraryRunner(MlpKernel kernel, int threads)
      : workspace_(MlpWorkspace::Options{threads, kernel}) {}
  std::string name() const override {
    return "rlsf " + MlpKernelName(workspace_.kernel()) + ", " +
           std::to_string(workspace_.num_threads()) + " thread" +
           (workspace_.num_threads() > 1 ? "s" : "");
  }
  void Forward(const Mlp& network, const float* x, int batch, float* y) override {
    network.Forward(x, batch, &workspace_, y);
  }
  void Backward(const Mlp& network, const float* x, const float* dy, int batch,
                float* gradient) override {
    network.Backward(x, dy, batch, &workspace_, gradient, GradientMode::kOverwrite);
  }

 private:
  MlpWorkspace workspace_;
};

#if defined(RLSF_BENCH_OPENBLAS)
struct CblasGemm {
  static void Run(bool trans_a, bool trans_b, int m, int n, int k, const float* a, int lda,
                  const float* b, int ldb, float* c, int ldc) {
    cblas_sgemm(CblasColMajor, trans_a ? CblasTrans : CblasNoTrans,
                trans_b ? CblasTrans : CblasNoTrans, m, n, k, 1.0f, a, lda, b, ldb, 0.0f, c, ldc);
  }
};

class OpenBlasRunner : public Runner {
 public:
  OpenBlasRunner(const Mlp& network, int max_batch, int threads)
      : reference_(network.layer_sizes(), max_batch), threads_(threads) {}
  std::string name() const override {
    return "openblas whole batch, " + std::to_string(threads_) + " thread" +
           (threads_ > 1 ? "s" : "");
  }
  void Prepare() override { openblas_set_num_threads(threads_); }
  // OpenBLAS's idle threads spin for a long while after a call: let them fall asleep before the
  // next variant runs, so that they do not slow it down.
  void Cooldown() override {
    if (threads_ > 1) std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  void Forward(const Mlp& network, const float* x, int batch, float* y) override {
    reference_.Forward(network.parameters().data(), x, batch, y);
  }
  void Backward(const Mlp& network, const float* x, const float* dy, int batch,
                float* gradient) override {
    reference_.Backward(network.parameters().data(), x, dy, batch, gradient);
  }

 private:
  ReferenceMlp<CblasGemm> reference_;
  int threads_;
};
#endif

Json VariantJson(const std::string& name, const std::vector<double>& seconds, double flop) {
  const double median = Median(seconds);
  return {{"name", name},
          {"median_seconds", median},
          {"min_seconds", *std::min_element(seconds.begin(), seconds.end())},
          {"max_seconds", *std::max_element(seconds.begin(), seconds.end())},
          {"repetitions", seconds.size()},
          {"gflops", flop / median / 1e9}};
}

// ---------------------------------------------------------------------------------------------
// GEMM peak.

// What the machine (shared) gave at the time of a case: a ~20 ms FMA loop on 1 and on `threads`
// threads, once a repetition. Beside an idle machine's fma_loop figures it shows how far another
// process slowed a case down (2-thread figures suffer first).
class MachineProbe {
 public:
  explicit MachineProbe(int threads) : threads_(threads) {}
  void Sample() {
#if defined(__AVX512F__) || defined(__AVX2__)
    one_.push_back(rlsf::bench::FmaCeilingGflops(1, 10'000'000));
    if (threads_ > 1) all_.push_back(rlsf::bench::FmaCeilingGflops(threads_, 10'000'000));
#endif
  }
  Json ToJson() const {
    Json result = Json::object();
    if (!one_.empty()) result["fma_1thread_gflops_median"] = Median(one_);
    if (!all_.empty()) {
      result["fma_" + std::to_string(threads_) + "threads_gflops_median"] = Median(all_);
    }
    return result;
  }

 private:
  int threads_;
  std::vector<double> one_, all_;
};

Json GemmPeak(const Options& options, int threads) {
  const int n = 2048;
  const double flop = 2.0 * n * n * n;
  Eigen::MatrixXf a = Eigen::MatrixXf::Random(n, n), b = Eigen::MatrixXf::Random(n, n), c(n, n);
  Json result = {{"size", n}};
  std::vector<std::pair<std::string, std::function<void()>>> variants;
  variants.emplace_back("eigen_1thread", [&] { c.noalias() = a * b; });
#if defined(RLSF_BENCH_OPENBLAS)
  for (int t = 1; t <= threads; ++t) {
    variants.emplace_back("openblas_" + std::to_string(t) + (t > 1 ? "threads" : "thread"), [&, t] {
      openblas_set_num_threads(t);
      cblas_sgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, n, n, n, 1.0f, a.data(), n, b.data(),
                  n, 0.0f, c.data(), n);
    });
  }
#endif
  std::vector<std::vector<double>> seconds(variants.size());
  for (auto& [name, run] : variants) run();  // warm up
  for (int r = 0; r < std::max(3, options.repetitions); ++r) {
    for (std::size_t v = 0; v < variants.size(); ++v) {
      Stopwatch watch;
      variants[v].second();
      seconds[v].push_back(watch.ElapsedSeconds());
      std::this_thread::sleep_for(std::chrono::milliseconds(300));  // OpenBLAS's threads sleep
    }
  }
  for (std::size_t v = 0; v < variants.size(); ++v) {
    result[variants[v].first + "_gflops_median"] = flop / Median(seconds[v]) / 1e9;
    result[variants[v].first + "_gflops_best"] =
        flop / *std::min_element(seconds[v].begin(), seconds[v].end()) / 1e9;
  }
#if defined(__AVX512F__) || defined(__AVX2__)
  for (int t = 1; t <= threads; ++t) {
    std::vector<double> rates;
    for (int r = 0; r < 3; ++r) rates.push_back(rlsf::bench::FmaCeilingGflops(t, 50'000'000));
    result["fma_loop_" + std::to_string(t) + (t > 1 ? "threads" : "thread") + "_gflops_median"] =
        Median(rates);
  }
#if defined(__AVX512F__)
  result["fma_loop_vector_bits"] = 512;
#else
  result["fma_loop_vector_bits"] = 256;
#endif
#endif
  return result;
}

// ---------------------------------------------------------------------------------------------
// (a) the reference classifier update.

struct ClassifierResult {
  double seconds;
  double first_loss;
  double last_loss;
};

ClassifierResult RunClassifierUpdate(Runner& runner, Mlp network, const std::vector<float>& x,
                                     const std::vector<float>& labels, int batch, int steps) {
  const int input = network.input_size();
  const int batches = static_cast<int>(labels.size()) / batch;
  const std::size_t count = network.num_parameters();
  std::vector<float> first_moment(count, 0.0f), second_moment(count, 0.0f), gradient(count);
  std::vector<float> logits(batch), logit_gradient(batch);
  const float learning_rate = 1e-3f, beta1 = 0.9f, beta2 = 0.999f, epsilon = 1e-8f;
  const double max_norm = 1.0;
  double first_loss = 0, last_loss = 0;
  runner.Prepare();
  Stopwatch watch;
  for (int step = 0; step < steps; ++step) {
    const std::size_t row = static_cast<std::size_t>(step % batches) * batch;
    const float* xb = x.data() + row * input;
    const float* yb = labels.data() + row;
    runner.Forward(network, xb, batch, logits.data());
    // Binary cross-entropy with logits, mean over the batch: d/dz = (sigmoid(z) - y) / batch
    // (Eigen's vectorised exp); the loss itself only where it is reported.
    const Eigen::Map<const Eigen::ArrayXf> z(logits.data(), batch), y(yb, batch);
    Eigen::Map<Eigen::ArrayXf>(logit_gradient.data(), batch) =
        ((1.0f + (-z).exp()).inverse() - y) / static_cast<float>(batch);
    if (step == 0 || step + 1 == steps) {
      const double loss =
          (z.max(0.0f) - z * y + (1.0f + (-z.abs()).exp()).log()).cast<double>().mean();
      (step == 0 ? first_loss : last_loss) = loss;
    }
    runner.Backward(network, xb, logit_gradient.data(), batch, gradient.data());
    double norm_squared = 0;
    for (float g : gradient) norm_squared += static_cast<double>(g) * g;
    const float clip = static_cast<float>(
        std::sqrt(norm_squared) > max_norm ? max_norm / std::sqrt(norm_squared) : 1.0);
    const float correction1 = 1.0f - std::pow(beta1, static_cast<float>(step + 1));
    const float correction2 = 1.0f - std::pow(beta2, static_cast<float>(step + 1));
    float* parameters = network.mutable_parameters().data();
    for (std::size_t p = 0; p < count; ++p) {
      const float g = gradient[p] * clip;
      first_moment[p] = beta1 * first_moment[p] + (1.0f - beta1) * g;
      second_moment[p] = beta2 * second_moment[p] + (1.0f - beta2) * g * g;
      parameters[p] -= learning_rate * (first_moment[p] / correction1) /
                       (std::sqrt(second_moment[p] / correction2) + epsilon);
    }
  }
  return {watch.ElapsedSeconds(), first_loss, last_loss};
}

Json ClassifierUpdate(const Options& options, int threads) {
  const int input = 28, batch = 8192, steps = 500, batches = 8;
  Mlp network(MlpSpec{input, {64, 64}, 1, Activation::kRelu});
  Rng rng(1);
  network.Initialize(MlpInitOptions{}, &rng);
  // A learnable rule, so that the loss falling shows every variant computes the same update.
  const std::vector<float> x = RandomVector(static_cast<std::size_t>(batches) * batch * input, 2);
  std::vector<float> labels(static_cast<std::size_t>(batches) * batch);
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const float* row = x.data() + i * input;
    labels[i] = row[0] + row[1] * row[2] - 0.5f * row[3] > 0.2f ? 1.0f : 0.0f;
  }
  std::vector<std::unique_ptr<Runner>> runners;
  runners.push_back(std::make_unique<LibraryRunner>(MlpKernel::kAuto, options.threads));
  runners.push_back(std::make_unique<LibraryRunner>(MlpKernel::kAuto, 1));
  runners.push_back(std::make_unique<LibraryRunner>(MlpKernel::kEigen, options.threads));
  runners.push_back(std::make_unique<LibraryRunner>(MlpKernel::kEigen, 1));
#if defined(RLSF_BENCH_OPENBLAS)
  runners.push_back(std::make_unique<OpenBlasRunner>(network, batch, threads));
  runners.push_back(std::make_unique<OpenBlasRunner>(network, batch, 1));
#endif
  const double step_flop = network.ForwardFlops(batch) + network.BackwardFlops(batch, false);
  const double flop = step_flop * steps;
  std::vector<std::vector<double>> seconds(runners.size());
  std::vector<ClassifierResult> last(runners.size());
  for (auto& runner : runners) {
    RunClassifierUpdate(*runner, network, x, labels, batch, 20);
    runner->Cooldown();
  }
  MachineProbe probe(threads);
  for (int r = 0; r < options.repetitions; ++r) {
    probe.Sample();
    for (std::size_t v = 0; v < runners.size(); ++v) {
      last[v] = RunClassifierUpdate(*runners[v], network, x, labels, batch, steps);
      runners[v]->Cooldown();
      seconds[v].push_back(last[v].seconds);
      std::fprintf(stderr, "classifier %-32s %.3f s\n", runners[v]->name().c_str(),
                   last[v].seconds);
    }
  }
  Json variants = Json::array();
  for (std::size_t v = 0; v < runners.size(); ++v) {
    Json entry = VariantJson(runners[v]->name(), seconds[v], flop);
    entry["first_loss"] = last[v].first_loss;
    entry["final_loss"] = last[v].last_loss;
    entry["pytorch_over_this"] = 3.1 / entry["median_seconds"].get<double>();
    variants.push_back(entry);
  }
  return {{"what",
           "500 Adam steps (lr 1e-3, clip 1), minibatch 8192, 28-64-64-1 ReLU, BCE with logits"},
          {"gflop_executed", flop / 1e9},
          {"gflop_issue_convention", (step_flop + 2.0 * batch * input * 64) * steps / 1e9},
          {"pytorch_seconds", 3.1},
          {"target_seconds", 1.0},
          {"machine_probe", probe.ToJson()},
          {"variants", variants}};
}

// ---------------------------------------------------------------------------------------------
// (b) one full-batch PPO critic and actor step.

Json PpoStep(const Options& options, int threads) {
  const int input = 28, batch = 50'000;
  const std::vector<float> x = RandomVector(static_cast<std::size_t>(batch) * input, 3);
  Json result = {{"what", "forward + backward of 50,000 rows, 28-256-256-256-out ReLU"},
                 {"pytorch_critic_seconds", 0.66},
                 {"pytorch_actor_seconds", 0.32},
                 {"pytorch_update_seconds", 163.0},
                 {"target_update_seconds", 130.0}};
  double update_seconds = 0;
  for (const auto& [net_name, outputs] : {std::pair<std::string, int>{"critic", 1}, {"actor", 2}}) {
    Mlp network(MlpSpec{input, {256, 256, 256}, outputs, Activation::kRelu});
    Rng rng(4);
    network.Initialize(MlpInitOptions{}, &rng);
    const std::vector<float> dy = RandomVector(static_cast<std::size_t>(batch) * outputs, 5, 1e-3);
    std::vector<float> y(static_cast<std::size_t>(batch) * outputs);
    std::vector<float> gradient(network.num_parameters());
    std::vector<std::unique_ptr<Runner>> runners;
    runners.push_back(std::make_unique<LibraryRunner>(MlpKernel::kAuto, options.threads));
    runners.push_back(std::make_unique<LibraryRunner>(MlpKernel::kAuto, 1));
    runners.push_back(std::make_unique<LibraryRunner>(MlpKernel::kEigen, options.threads));
#if defined(RLSF_BENCH_OPENBLAS)
    runners.push_back(std::make_unique<OpenBlasRunner>(network, batch, threads));
#endif
    const double flop = network.ForwardFlops(batch) + network.BackwardFlops(batch, false);
    std::vector<std::vector<double>> seconds(runners.size());
    for (auto& runner : runners) {  // warm up: allocates the workspaces
      runner->Prepare();
      runner->Forward(network, x.data(), batch, y.data());
      runner->Backward(network, x.data(), dy.data(), batch, gradient.data());
      runner->Cooldown();
    }
    MachineProbe probe(threads);
    for (int r = 0; r < options.repetitions; ++r) {
      probe.Sample();
      for (std::size_t v = 0; v < runners.size(); ++v) {
        runners[v]->Prepare();
        Stopwatch watch;
        runners[v]->Forward(network, x.data(), batch, y.data());
        runners[v]->Backward(network, x.data(), dy.data(), batch, gradient.data());
        seconds[v].push_back(watch.ElapsedSeconds());
        runners[v]->Cooldown();
        std::fprintf(stderr, "%s %-32s %.3f s\n", net_name.c_str(), runners[v]->name().c_str(),
                     seconds[v].back());
      }
    }
    Json variants = Json::array();
    const double pytorch = outputs == 1 ? 0.66 : 0.32;
    for (std::size_t v = 0; v < runners.size(); ++v) {
      Json entry = VariantJson(runners[v]->name(), seconds[v], flop);
      entry["pytorch_over_this"] = pytorch / entry["median_seconds"].get<double>();
      variants.push_back(entry);
    }
    update_seconds += 160 * Median(seconds[0]);
    result[net_name] = {
        {"gflop_per_step", flop / 1e9}, {"machine_probe", probe.ToJson()}, {"variants", variants}};
  }
  result["update_estimate_seconds"] = update_seconds;
  result["update_estimate_note"] =
      "160 critic + 160 actor steps at the first variant's medians (network part only)";
  return result;
}

// ---------------------------------------------------------------------------------------------
// (c) the actor's latency while collecting.

Json ActorLatency(const Options& options) {
  const int input = 28, batch = 10, calls_per_block = 500;
  Mlp network(MlpSpec{input, {256, 256, 256}, 2, Activation::kRelu});
  Rng rng(6);
  network.Initialize(MlpInitOptions{}, &rng);
  const std::vector<float> x = RandomVector(static_cast<std::size_t>(batch) * input, 7);
  std::vector<float> y(static_cast<std::size_t>(batch) * 2);
  std::vector<std::unique_ptr<Runner>> runners;
  runners.push_back(std::make_unique<LibraryRunner>(MlpKernel::kAuto, options.threads));
  runners.push_back(std::make_unique<LibraryRunner>(MlpKernel::kEigen, 1));
#if defined(RLSF_BENCH_OPENBLAS)
  runners.push_back(std::make_unique<OpenBlasRunner>(network, batch, 1));
#endif
  const double flop = network.ForwardFlops(batch);
  std::vector<std::vector<double>> seconds(runners.size());
  const int blocks = std::max(11, 4 * options.repetitions + 1);
  for (auto& runner : runners) {
    runner->Prepare();
    for (int i = 0; i < 100; ++i) runner->Forward(network, x.data(), batch, y.data());
  }
  MachineProbe probe(1);
  for (int block = 0; block < blocks; ++block) {
    if (block % 4 == 0) probe.Sample();
    for (std::size_t v = 0; v < runners.size(); ++v) {
      runners[v]->Prepare();
      Stopwatch watch;
      for (int i = 0; i < calls_per_block; ++i) {
        runners[v]->Forward(network, x.data(), batch, y.data());
      }
      seconds[v].push_back(watch.ElapsedSeconds() / calls_per_block);
    }
  }
  Json variants = Json::array();
  for (std::size_t v = 0; v < runners.size(); ++v) {
    Json entry = VariantJson(runners[v]->name(), seconds[v], flop);
    entry["median_microseconds"] = 1e6 * entry["median_seconds"].get<double>();
    entry["pytorch_over_this"] = 91e-6 / entry["median_seconds"].get<double>();
    variants.push_back(entry);
  }
  return {{"what", "Forward, 10 observations, 28-256-256-256-2 ReLU, single thread"},
          {"note", "the library picks one thread by itself below 32 rows a thread"},
          {"calls_per_block", calls_per_block},
          {"pytorch_microseconds", 91.0},
          {"target_microseconds", 40.0},
          {"machine_probe", probe.ToJson()},
          {"variants", variants}};
}

std::string LoadAverage() {
  std::FILE* file = std::fopen("/proc/loadavg", "r");
  if (file == nullptr) return "";
  char line[128] = {};
  const bool read = std::fgets(line, sizeof(line), file) != nullptr;
  std::fclose(file);
  std::string text = read ? line : "";
  while (!text.empty() && text.back() == '\n') text.pop_back();
  return text;
}

Json Machine(int threads) {
  Json machine = {{"load_average_at_start", LoadAverage()},
                  {"hardware_threads", ThreadPool::DefaultThreadCount()},
                  {"threads_used", threads},
                  {"mlp_kernel_auto", MlpKernelName(MlpKernel::kAuto)}};
  for (const char* name :
       {"OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE", "OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS"}) {
    const char* value = std::getenv(name);
    machine["env"][name] = value == nullptr ? "" : value;
  }
#if defined(RLSF_BENCH_OPENBLAS)
  Dl_info info;
  if (dladdr(reinterpret_cast<void*>(&cblas_sgemm), &info) != 0 && info.dli_fname != nullptr) {
    machine["sgemm_library"] = info.dli_fname;
  }
  machine["openblas_config"] = openblas_get_config();
  machine["openblas_corename"] = openblas_get_corename();
#else
  machine["sgemm_library"] = "none (OpenBLAS not found at build time)";
#endif
  return machine;
}

}  // namespace
}  // namespace rlsf::bench

int main(int argc, char** argv) {
  using namespace rlsf::bench;
  Options options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--repetitions" && i + 1 < argc) {
      options.repetitions = std::max(1, std::atoi(argv[++i]));
    } else if (arg == "--threads" && i + 1 < argc) {
      options.threads = std::max(0, std::atoi(argv[++i]));
    } else if (arg == "--only" && i + 1 < argc) {
      std::stringstream list(argv[++i]);
      for (std::string item; std::getline(list, item, ',');) options.only.insert(item);
    } else {
      std::fprintf(stderr, "usage: %s [--repetitions N] [--threads N] [--only a,b,c,peak]\n",
                   argv[0]);
      return 2;
    }
  }
  const int threads =
      options.threads > 0 ? options.threads : rlsf::ThreadPool::DefaultThreadCount();
  auto wanted = [&](const char* name) { return options.only.empty() || options.only.count(name); };
  Json result = {{"machine", Machine(threads)}};
  if (wanted("peak")) result["gemm_peak"] = GemmPeak(options, threads);
  if (wanted("a")) result["classifier_update"] = ClassifierUpdate(options, threads);
  if (wanted("b")) result["ppo_step"] = PpoStep(options, threads);
  if (wanted("c")) result["actor_latency"] = ActorLatency(options);
  result["machine"]["load_average_at_end"] = LoadAverage();
  std::cout << result.dump(2) << std::endl;
  return 0;
}
