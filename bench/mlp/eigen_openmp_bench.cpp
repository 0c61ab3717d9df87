// Eigen's own GEMM threads (OpenMP), for the threading decision of core/mlp: the classifier update
// (issue 5 item 9) and one PPO critic / actor step (issue 6 item 7 (b)) as whole-batch layer
// products with Eigen parallelising each product, at 1 and 2 OpenMP threads. One JSON object.
// Built apart from mlp_bench and without rlsf_core: Eigen's product templates compiled with and
// without -fopenmp must not meet in one program.
//
//   build-mlp/bench/mlp/mlp_bench_eigen_openmp [--repetitions N]

#include <omp.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "bench/mlp/reference_mlp.h"

namespace {

using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

struct Network {
  std::vector<int> sizes;
  std::vector<float> parameters;
  double step_flop = 0;  // forward + backward without the input gradient
};

Network MakeNetwork(std::vector<int> sizes) {
  Network network{std::move(sizes), {}, 0};
  std::mt19937 generator(1);
  std::uniform_real_distribution<float> uniform(-0.1f, 0.1f);
  for (std::size_t l = 0; l + 1 < network.sizes.size(); ++l) {
    const double count = static_cast<double>(network.sizes[l]) * network.sizes[l + 1];
    network.step_flop += 2 * count * (l == 0 ? 2 : 3);
    for (int i = 0; i < network.sizes[l] * network.sizes[l + 1] + network.sizes[l + 1]; ++i) {
      network.parameters.push_back(uniform(generator));
    }
  }
  return network;
}

std::vector<float> RandomVector(std::size_t size, unsigned seed, float scale) {
  std::mt19937 generator(seed);
  std::uniform_real_distribution<float> uniform(-scale, scale);
  std::vector<float> values(size);
  for (float& value : values) value = uniform(generator);
  return values;
}

// The classifier update: 500 steps of forward, BCE-with-logits gradient, backward, Adam.
double ClassifierUpdate(Network network, const std::vector<float>& x,
                        const std::vector<float>& labels, int batch, int steps) {
  rlsf::bench::ReferenceMlp<rlsf::bench::EigenGemm> reference(network.sizes, batch);
  const std::size_t count = network.parameters.size();
  std::vector<float> m(count, 0.0f), v(count, 0.0f), gradient(count), logits(batch),
      logit_gradient(batch);
  const int input = network.sizes.front();
  const int batches = static_cast<int>(labels.size()) / batch;
  const auto start = Clock::now();
  for (int step = 0; step < steps; ++step) {
    const std::size_t row = static_cast<std::size_t>(step % batches) * batch;
    reference.Forward(network.parameters.data(), x.data() + row * input, batch, logits.data());
    const Eigen::Map<const Eigen::ArrayXf> z(logits.data(), batch), y(labels.data() + row, batch);
    Eigen::Map<Eigen::ArrayXf>(logit_gradient.data(), batch) =
        ((1.0f + (-z).exp()).inverse() - y) / static_cast<float>(batch);
    reference.Backward(network.parameters.data(), x.data() + row * input, logit_gradient.data(),
                       batch, gradient.data());
    double norm_squared = 0;
    for (float g : gradient) norm_squared += static_cast<double>(g) * g;
    const float clip =
        static_cast<float>(std::sqrt(norm_squared) > 1.0 ? 1.0 / std::sqrt(norm_squared) : 1.0);
    const float c1 = 1.0f - std::pow(0.9f, static_cast<float>(step + 1));
    const float c2 = 1.0f - std::pow(0.999f, static_cast<float>(step + 1));
    for (std::size_t p = 0; p < count; ++p) {
      const float g = gradient[p] * clip;
      m[p] = 0.9f * m[p] + 0.1f * g;
      v[p] = 0.999f * v[p] + 0.001f * g * g;
      network.parameters[p] -= 1e-3f * (m[p] / c1) / (std::sqrt(v[p] / c2) + 1e-8f);
    }
  }
  return Seconds(start);
}

Json Variant(int threads, const std::vector<double>& seconds, double flop, double pytorch) {
  const double median = Median(seconds);
  return {{"name", "eigen whole batch, " + std::to_string(threads) + " openmp thread" +
                       (threads > 1 ? "s" : "")},
          {"median_seconds", median},
          {"min_seconds", *std::min_element(seconds.begin(), seconds.end())},
          {"repetitions", seconds.size()},
          {"gflops", flop / median / 1e9},
          {"pytorch_over_this", pytorch / median}};
}

}  // namespace

int main(int argc, char** argv) {
  int repetitions = 5;
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--repetitions" && i + 1 < argc) {
      repetitions = std::max(1, std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr, "usage: %s [--repetitions N]\n", argv[0]);
      return 2;
    }
  }
  const int max_threads = omp_get_max_threads();
  Json result = {{"openmp_max_threads", max_threads}};

  // (a)
  const int batch = 8192, steps = 500, input = 28;
  const Network classifier = MakeNetwork({input, 64, 64, 1});
  const std::vector<float> x = RandomVector(static_cast<std::size_t>(8) * batch * input, 2, 1.0f);
  std::vector<float> labels(static_cast<std::size_t>(8) * batch);
  for (std::size_t i = 0; i < labels.size(); ++i) labels[i] = x[i * input] > 0 ? 1.0f : 0.0f;
  Json variants = Json::array();
  for (int threads = 1; threads <= max_threads; ++threads) {
    Eigen::setNbThreads(threads);
    ClassifierUpdate(classifier, x, labels, batch, 20);
    std::vector<double> seconds;
    for (int r = 0; r < repetitions; ++r) {
      seconds.push_back(ClassifierUpdate(classifier, x, labels, batch, steps));
      std::fprintf(stderr, "classifier eigen-openmp %d threads %.3f s\n", threads, seconds.back());
    }
    variants.push_back(Variant(threads, seconds, classifier.step_flop * batch * steps, 3.1));
  }
  result["classifier_update"] = {{"variants", variants}};

  // (b)
  const int rows = 50'000;
  const std::vector<float> observations =
      RandomVector(static_cast<std::size_t>(rows) * input, 3, 1.0f);
  for (const auto& [name, outputs] : {std::pair<std::string, int>{"critic", 1}, {"actor", 2}}) {
    const Network network = MakeNetwork({input, 256, 256, 256, outputs});
    rlsf::bench::ReferenceMlp<rlsf::bench::EigenGemm> reference(network.sizes, rows);
    const std::vector<float> dy = RandomVector(static_cast<std::size_t>(rows) * outputs, 4, 1e-3f);
    std::vector<float> y(dy.size()), gradient(network.parameters.size());
    Json net_variants = Json::array();
    for (int threads = 1; threads <= max_threads; ++threads) {
      Eigen::setNbThreads(threads);
      std::vector<double> seconds;
      for (int r = 0; r <= repetitions; ++r) {
        const auto start = Clock::now();
        reference.Forward(network.parameters.data(), observations.data(), rows, y.data());
        reference.Backward(network.parameters.data(), observations.data(), dy.data(), rows,
                           gradient.data());
        if (r > 0) seconds.push_back(Seconds(start));  // the first call is a warm-up
      }
      std::fprintf(stderr, "%s eigen-openmp %d threads %.3f s\n", name.c_str(), threads,
                   Median(seconds));
      net_variants.push_back(
          Variant(threads, seconds, network.step_flop * rows, outputs == 1 ? 0.66 : 0.32));
    }
    result["ppo_step"][name] = {{"variants", net_variants}};
  }
  std::cout << result.dump(2) << std::endl;
  return 0;
}
