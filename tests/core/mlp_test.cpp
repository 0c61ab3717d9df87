#include "core/mlp.h"

#include <gtest/gtest.h>
#include <Eigen/Core>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/error.h"
#include "core/mlp_kernels.h"
#include "core/random.h"

// Counts the heap allocations made while `g_counting` is set (glibc: malloc and aligned_alloc
// are interposed here and forwarded to glibc's own), to check that Forward and Backward do not
// allocate once their workspace is big enough. Not under AddressSanitizer or ThreadSanitizer, which
// own malloc (an interposed one crashes their start-up): `make sanitize` and `make tsan` run that
// test as skipped, saying why.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define RLSF_COUNTS_ALLOCATIONS 0
#else
#define RLSF_COUNTS_ALLOCATIONS 1
#endif
extern "C" void* __libc_malloc(std::size_t size);
extern "C" void* __libc_memalign(std::size_t alignment, std::size_t size);
namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace
#if RLSF_COUNTS_ALLOCATIONS
extern "C" void* malloc(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  return __libc_malloc(size);
}
extern "C" void* aligned_alloc(std::size_t alignment, std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  return __libc_memalign(alignment, size);
}
#endif

namespace rlsf {
namespace {

std::vector<MlpKernel> AvailableKernels() {
  std::vector<MlpKernel> kernels = {MlpKernel::kEigen};
  if (MlpKernelAvailable(MlpKernel::kAvx512)) kernels.push_back(MlpKernel::kAvx512);
  if (MlpKernelAvailable(MlpKernel::kAvx2)) kernels.push_back(MlpKernel::kAvx2);
  return kernels;
}

// The built-in SIMD kernels compiled in (those that do not allocate).
std::vector<MlpKernel> SimdKernels() {
  std::vector<MlpKernel> kernels;
  for (MlpKernel kernel : AvailableKernels()) {
    if (kernel != MlpKernel::kEigen) kernels.push_back(kernel);
  }
  return kernels;
}

MlpWorkspace MakeWorkspace(MlpKernel kernel, int threads) {
  MlpWorkspace::Options options;
  options.kernel = kernel;
  options.num_threads = threads;
  return MlpWorkspace(options);
}

Mlp RandomNetwork(int input, std::vector<int> hidden, int output, Activation activation,
                  std::uint64_t seed) {
  Mlp network(MlpSpec{input, std::move(hidden), output, activation});
  Rng rng(seed);
  MlpInitOptions init;
  init.bias = 0.0;
  network.Initialize(init, &rng);
  // Random biases too, so that a bias gradient bug cannot hide behind constant biases.
  for (int l = 0; l < network.num_layers(); ++l) {
    for (int o = 0; o < network.layer_sizes()[l + 1]; ++o) {
      network.mutable_parameters()[network.bias_offset(l) + o] =
          static_cast<float>(rng.Uniform(-0.3, 0.3));
    }
  }
  return network;
}

std::vector<float> RandomVector(std::size_t size, std::uint64_t seed, double scale = 1.0) {
  Rng rng(seed);
  std::vector<float> values(size);
  for (float& value : values) value = static_cast<float>(rng.Uniform(-scale, scale));
  return values;
}

// The network evaluated in double from its float parameters, independently of the library's
// kernels; also returns, for ReLU networks, the sign pattern of every hidden pre-activation.
std::vector<double> ReferenceForward(const Mlp& network, const std::vector<float>& input, int batch,
                                     std::vector<bool>* pattern = nullptr) {
  const std::vector<int>& sizes = network.layer_sizes();
  std::vector<double> output;
  if (pattern != nullptr) pattern->clear();
  for (int b = 0; b < batch; ++b) {
    std::vector<double> a(input.begin() + static_cast<std::ptrdiff_t>(b) * sizes[0],
                          input.begin() + static_cast<std::ptrdiff_t>(b + 1) * sizes[0]);
    for (int l = 0; l < network.num_layers(); ++l) {
      std::vector<double> z(sizes[l + 1]);
      for (int o = 0; o < sizes[l + 1]; ++o) {
        double sum = network.bias(l, o);
        for (int i = 0; i < sizes[l]; ++i) sum += network.weight(l, i, o) * a[i];
        const bool last = l + 1 == network.num_layers();
        if (!last && pattern != nullptr) pattern->push_back(sum > 0);
        if (!last && network.hidden_activation() == Activation::kRelu) sum = std::max(sum, 0.0);
        if (!last && network.hidden_activation() == Activation::kTanh) sum = std::tanh(sum);
        z[o] = sum;
      }
      a = std::move(z);
    }
    output.insert(output.end(), a.begin(), a.end());
  }
  return output;
}

// L = sum_{b,o} c[b,o] y[b,o], so d(L)/d(y) = c; summed in double from the float outputs.
double Loss(const Mlp& network, const std::vector<float>& input, int batch,
            const std::vector<float>& weights, MlpWorkspace* workspace) {
  std::vector<float> output(static_cast<std::size_t>(batch) * network.output_size());
  network.Forward(input.data(), batch, workspace, output.data());
  double loss = 0;
  for (std::size_t i = 0; i < output.size(); ++i)
    loss += static_cast<double>(weights[i]) * output[i];
  return loss;
}

struct GradientCheck {
  double relative_error = 0;        // ||fd - analytic|| / ||analytic|| over checked entries
  double relative_error_wrong = 0;  // the same against a deliberately wrong gradient
  double analytic_norm = 0;
  int checked = 0;
  int skipped = 0;  // a ReLU kink inside the difference interval
};

// Central differences in double on the float network; the step is the float difference actually
// taken, so the denominator is exact.
template <typename Perturb>
GradientCheck CheckAgainstDifferences(const Mlp& network, const std::vector<float>& input,
                                      int batch, const std::vector<float>& weights,
                                      const std::vector<float>& analytic,
                                      const std::vector<std::size_t>& indices, Perturb perturb) {
  MlpWorkspace workspace = MakeWorkspace(MlpKernel::kAuto, 1);
  std::vector<bool> base_pattern;
  ReferenceForward(network, input, batch, &base_pattern);
  double error = 0, error_wrong = 0, norm = 0;
  GradientCheck check;
  for (std::size_t k = 0; k < indices.size(); ++k) {
    const std::size_t index = indices[k];
    Mlp plus_network = network, minus_network = network;
    std::vector<float> plus_input = input, minus_input = input;
    const double step = perturb(index, &plus_network, &plus_input, +1) -
                        perturb(index, &minus_network, &minus_input, -1);
    if (network.hidden_activation() == Activation::kRelu) {
      std::vector<bool> plus_pattern, minus_pattern;
      ReferenceForward(plus_network, plus_input, batch, &plus_pattern);
      ReferenceForward(minus_network, minus_input, batch, &minus_pattern);
      if (plus_pattern != base_pattern || minus_pattern != base_pattern) {
        ++check.skipped;
        continue;
      }
    }
    const double difference = (Loss(plus_network, plus_input, batch, weights, &workspace) -
                               Loss(minus_network, minus_input, batch, weights, &workspace)) /
                              step;
    // A plausible bug: the gradient of the neighbouring entry (a layout off by one).
    const double wrong = analytic[indices[(k + 1) % indices.size()]];
    error += std::pow(difference - analytic[index], 2);
    error_wrong += std::pow(difference - wrong, 2);
    norm += std::pow(analytic[index], 2);
    ++check.checked;
  }
  check.analytic_norm = std::sqrt(norm);
  check.relative_error = std::sqrt(error) / std::max(check.analytic_norm, 1e-12);
  check.relative_error_wrong = std::sqrt(error_wrong) / std::max(check.analytic_norm, 1e-12);
  return check;
}

std::vector<std::size_t> SampleIndices(std::size_t count, std::size_t at_most) {
  std::vector<std::size_t> indices;
  const std::size_t stride = std::max<std::size_t>(1, count / at_most);
  for (std::size_t i = 0; i < count; i += stride) indices.push_back(i);
  if (indices.back() != count - 1) indices.push_back(count - 1);  // the last bias
  return indices;
}

constexpr float kStep = 1.0f / 1024;

struct Shape {
  int input;
  std::vector<int> hidden;
  int output;
  int batch;
};

class MlpGradientTest : public ::testing::TestWithParam<std::tuple<Activation, int>> {};

TEST_P(MlpGradientTest, ParameterAndInputGradientsMatchFiniteDifferences) {
  const Activation activation = std::get<0>(GetParam());
  const std::vector<Shape> shapes = {
      {3, {5}, 2, 4}, {4, {7, 6}, 3, 5}, {17, {33}, 1, 7}, {28, {64, 64}, 1, 3}, {2, {}, 3, 2}};
  const Shape& shape = shapes[std::get<1>(GetParam())];
  const Mlp network = RandomNetwork(shape.input, shape.hidden, shape.output, activation, 7);
  const std::vector<float> input =
      RandomVector(static_cast<std::size_t>(shape.batch) * shape.input, 11);
  const std::vector<float> weights =
      RandomVector(static_cast<std::size_t>(shape.batch) * shape.output, 13);
  for (MlpKernel kernel : AvailableKernels()) {
    SCOPED_TRACE(MlpKernelName(kernel));
    MlpWorkspace workspace = MakeWorkspace(kernel, 1);
    std::vector<float> output(weights.size());
    network.Forward(input.data(), shape.batch, &workspace, output.data());
    std::vector<float> parameter_gradient(network.num_parameters(), 123.0f);
    std::vector<float> input_gradient(input.size(), 123.0f);
    network.Backward(input.data(), weights.data(), shape.batch, &workspace,
                     parameter_gradient.data(), GradientMode::kOverwrite, input_gradient.data());

    const GradientCheck parameters = CheckAgainstDifferences(
        network, input, shape.batch, weights, parameter_gradient,
        SampleIndices(network.num_parameters(), 300),
        [](std::size_t index, Mlp* perturbed, std::vector<float>*, int sign) {
          float& value = perturbed->mutable_parameters()[index];
          value += static_cast<float>(sign) * kStep;
          return static_cast<double>(value);
        });
    EXPECT_GT(parameters.analytic_norm, 1e-2);
    EXPECT_GT(parameters.checked, parameters.skipped * 4);
    EXPECT_LT(parameters.relative_error, 2e-3);
    EXPECT_GT(parameters.relative_error_wrong, 0.1);

    const GradientCheck inputs = CheckAgainstDifferences(
        network, input, shape.batch, weights, input_gradient, SampleIndices(input.size(), 300),
        [](std::size_t index, Mlp*, std::vector<float>* perturbed, int sign) {
          float& value = (*perturbed)[index];
          value += static_cast<float>(sign) * kStep;
          return static_cast<double>(value);
        });
    EXPECT_GT(inputs.analytic_norm, 1e-2);
    EXPECT_GT(inputs.checked, inputs.skipped * 4);
    EXPECT_LT(inputs.relative_error, 2e-3);
    EXPECT_GT(inputs.relative_error_wrong, 0.1);
  }
}

INSTANTIATE_TEST_SUITE_P(
    ActivationsAndShapes, MlpGradientTest,
    ::testing::Combine(::testing::Values(Activation::kRelu, Activation::kTanh,
                                         Activation::kIdentity),
                       ::testing::Range(0, 5)),
    [](const ::testing::TestParamInfo<MlpGradientTest::ParamType>& param_info) {
      return ActivationName(std::get<0>(param_info.param)) + "_shape" +
             std::to_string(std::get<1>(param_info.param));
    });

TEST(MlpTest, ForwardMatchesAHandComputation) {
  // 2 -> 2 (relu) -> 1:  h = relu(W1 x + b1), y = W2 h + b2.
  Mlp network(MlpSpec{2, {2}, 1, Activation::kRelu});
  // Layer 0 weights (in x out) row-major: w(i=0,o=0), w(0,1), w(1,0), w(1,1); then b1.
  // W1 = [[1, -2], [3, 0.5]] (rows = outputs), b1 = [0.5, -1].
  // Layer 1: W2 = [2, -1], b2 = 0.25.
  const std::vector<float> parameters = {1, 3, -2, 0.5f, 0.5f, -1, 2, -1, 0.25f};
  network.SetParameters(std::span<const float>(parameters));
  EXPECT_EQ(network.weight(0, 1, 0), -2.0f);
  EXPECT_EQ(network.weight(0, 0, 1), 3.0f);
  // x = (1, 1):  z1 = (1 - 2 + 0.5, 3 + 0.5 - 1) = (-0.5, 2.5) -> h = (0, 2.5)
  //              y = 2 * 0 - 2.5 + 0.25 = -2.25
  // x = (2, -1): z1 = (2 + 2 + 0.5, 6 - 0.5 - 1) = (4.5, 4.5) -> y = 9 - 4.5 + 0.25 = 4.75
  const std::vector<float> input = {1, 1, 2, -1};
  for (MlpKernel kernel : AvailableKernels()) {
    MlpWorkspace workspace = MakeWorkspace(kernel, 1);
    std::vector<float> output(2);
    network.Forward(input.data(), 2, &workspace, output.data());
    EXPECT_FLOAT_EQ(output[0], -2.25f) << MlpKernelName(kernel);
    EXPECT_FLOAT_EQ(output[1], 4.75f) << MlpKernelName(kernel);
    // d(y0 + y1)/d(b2) = 2, d/d(W2[0]) = h0 summed = 0 + 4.5, d/d(b1[0]) = 2 * [z>0] = 0 + 2.
    std::vector<float> gradient(network.num_parameters());
    const std::vector<float> ones = {1, 1};
    network.Backward(input.data(), ones.data(), 2, &workspace, gradient.data(),
                     GradientMode::kOverwrite);
    EXPECT_FLOAT_EQ(gradient[network.bias_offset(1)], 2.0f);
    EXPECT_FLOAT_EQ(gradient[network.weight_offset(1) + 0], 4.5f);
    EXPECT_FLOAT_EQ(gradient[network.bias_offset(0) + 0], 2.0f);
    EXPECT_FLOAT_EQ(gradient[network.bias_offset(0) + 1], -2.0f);
  }
}

TEST(MlpTest, KernelsAndThreadCountsAgreeOnOddShapes) {
  const std::vector<Shape> shapes = {
      {1, {1}, 1, 1},   {5, {15, 17}, 2, 37}, {28, {65, 100}, 3, 301}, {9, {16, 64, 48}, 1, 200},
      {33, {31}, 7, 7}, {64, {256}, 2, 130},  {5, {20}, 2, 4500},      {20, {3, 18}, 1, 50}};
  for (const Shape& shape : shapes) {
    for (Activation activation : {Activation::kRelu, Activation::kTanh}) {
      const Mlp network = RandomNetwork(shape.input, shape.hidden, shape.output, activation, 3);
      const std::vector<float> input =
          RandomVector(static_cast<std::size_t>(shape.batch) * shape.input, 5);
      const std::vector<float> output_gradient =
          RandomVector(static_cast<std::size_t>(shape.batch) * shape.output, 6);
      const std::vector<double> reference = ReferenceForward(network, input, shape.batch);
      std::vector<float> first_gradient, first_input_gradient;
      for (MlpKernel kernel : AvailableKernels()) {
        for (int threads : {1, 2, 3}) {
          SCOPED_TRACE(network.Describe() + " " + MlpKernelName(kernel) + " threads " +
                       std::to_string(threads));
          MlpWorkspace workspace = MakeWorkspace(kernel, threads);
          std::vector<float> output(output_gradient.size());
          network.Forward(input.data(), shape.batch, &workspace, output.data());
          for (std::size_t i = 0; i < output.size(); ++i) {
            ASSERT_NEAR(output[i], reference[i], 1e-4 * (1 + std::abs(reference[i])));
          }
          std::vector<float> gradient(network.num_parameters());
          std::vector<float> input_gradient(input.size());
          network.Backward(input.data(), output_gradient.data(), shape.batch, &workspace,
                           gradient.data(), GradientMode::kOverwrite, input_gradient.data());
          if (first_gradient.empty()) {
            first_gradient = gradient;
            first_input_gradient = input_gradient;
            continue;
          }
          for (std::size_t i = 0; i < gradient.size(); ++i) {
            ASSERT_NEAR(gradient[i], first_gradient[i], 1e-4 * (1 + std::abs(first_gradient[i])))
                << "parameter " << i;
          }
          for (std::size_t i = 0; i < input_gradient.size(); ++i) {
            ASSERT_NEAR(input_gradient[i], first_input_gradient[i],
                        1e-4 * (1 + std::abs(first_input_gradient[i])))
                << "input " << i;
          }
        }
      }
    }
  }
}

TEST(MlpTest, AccumulateAddsAndOverwriteReplaces) {
  const Mlp network = RandomNetwork(6, {40, 20}, 2, Activation::kRelu, 1);
  const int batch = 100;
  const std::vector<float> input = RandomVector(batch * 6, 2);
  const std::vector<float> output_gradient = RandomVector(batch * 2, 3);
  for (MlpKernel kernel : AvailableKernels()) {
    for (int threads : {1, 2}) {
      MlpWorkspace workspace = MakeWorkspace(kernel, threads);
      std::vector<float> output(batch * 2);
      network.Forward(input.data(), batch, &workspace, output.data());
      std::vector<float> once(network.num_parameters(), 5.0f);
      network.Backward(input.data(), output_gradient.data(), batch, &workspace, once.data(),
                       GradientMode::kOverwrite);
      std::vector<float> twice = once;
      network.Backward(input.data(), output_gradient.data(), batch, &workspace, twice.data(),
                       GradientMode::kAccumulate);
      for (std::size_t i = 0; i < once.size(); ++i) {
        ASSERT_NEAR(twice[i], 2 * once[i], 1e-5 * (1 + std::abs(once[i])));
      }
    }
  }
}

// The batch's partition into chunks depends on the batch alone: 1, 2, 3 and 4 threads give the
// same bits (outputs, parameter and input gradients), for batches of one chunk up to eight.
TEST(MlpTest, AnyThreadCountGivesTheSameBits) {
  const Mlp network = RandomNetwork(28, {64, 64}, 2, Activation::kRelu, 4);
  for (const int batch : {10, 64, 500, 3000, 9000}) {
    const std::vector<float> input = RandomVector(static_cast<std::size_t>(batch) * 28, 5);
    const std::vector<float> output_gradient = RandomVector(static_cast<std::size_t>(batch) * 2, 6);
    std::vector<float> first;
    for (const int threads : {1, 2, 3, 4}) {
      SCOPED_TRACE("batch " + std::to_string(batch) + " threads " + std::to_string(threads));
      MlpWorkspace workspace = MakeWorkspace(MlpKernel::kAuto, threads);
      std::vector<float> output(static_cast<std::size_t>(batch) * 2);
      network.Forward(input.data(), batch, &workspace, output.data());
      std::vector<float> gradient(network.num_parameters());
      std::vector<float> input_gradient(input.size());
      network.Backward(input.data(), output_gradient.data(), batch, &workspace, gradient.data(),
                       GradientMode::kOverwrite, input_gradient.data());
      gradient.insert(gradient.end(), output.begin(), output.end());
      gradient.insert(gradient.end(), input_gradient.begin(), input_gradient.end());
      if (first.empty()) {
        first = gradient;
        continue;
      }
      ASSERT_EQ(gradient.size(), first.size());
      ASSERT_EQ(std::memcmp(gradient.data(), first.data(), gradient.size() * sizeof(float)), 0);
    }
  }
}

TEST(MlpTest, SameThreadCountGivesBitIdenticalResults) {
  const Mlp network = RandomNetwork(28, {64, 64}, 1, Activation::kRelu, 4);
  const int batch = 9000;  // 8 chunks of rows on 2 threads
  const std::vector<float> input = RandomVector(batch * 28, 5);
  const std::vector<float> output_gradient = RandomVector(batch, 6);
  std::vector<float> previous;
  for (int repeat = 0; repeat < 3; ++repeat) {
    MlpWorkspace workspace = MakeWorkspace(MlpKernel::kAuto, 2);
    std::vector<float> output(batch);
    network.Forward(input.data(), batch, &workspace, output.data());
    std::vector<float> gradient(network.num_parameters());
    network.Backward(input.data(), output_gradient.data(), batch, &workspace, gradient.data(),
                     GradientMode::kOverwrite);
    gradient.insert(gradient.end(), output.begin(), output.end());
    if (!previous.empty()) {
      ASSERT_EQ(std::memcmp(gradient.data(), previous.data(), gradient.size() * sizeof(float)), 0);
    }
    previous = gradient;
  }
}

TEST(MlpTest, WorkspaceGrowsAndShrinksBatchesWithoutStaleState) {
  const Mlp network = RandomNetwork(4, {8}, 2, Activation::kTanh, 9);
  MlpWorkspace workspace = MakeWorkspace(MlpKernel::kAuto, 2);
  for (int batch : {3, 500, 1, 64, 500, 0}) {
    const std::vector<float> input = RandomVector(static_cast<std::size_t>(batch) * 4, batch);
    std::vector<float> output(static_cast<std::size_t>(batch) * 2);
    network.Forward(input.data(), batch, &workspace, output.data());
    const std::vector<double> reference = ReferenceForward(network, input, batch);
    for (std::size_t i = 0; i < output.size(); ++i) ASSERT_NEAR(output[i], reference[i], 1e-5);
    std::vector<float> gradient(network.num_parameters(), 1.0f);
    const std::vector<float> output_gradient(output.size(), 1.0f);
    network.Backward(input.data(), output_gradient.data(), batch, &workspace, gradient.data(),
                     GradientMode::kOverwrite);
    if (batch == 0) {
      for (float value : gradient) EXPECT_EQ(value, 0.0f);
    }
  }
}

TEST(MlpTest, NoAllocationAfterTheWorkspaceIsReservedOrWarm) {
  if (SimdKernels().empty())
    GTEST_SKIP() << "no SIMD kernels compiled in; Eigen's products allocate";
  if (!RLSF_COUNTS_ALLOCATIONS) {
    GTEST_SKIP() << "the sanitizer owns malloc: allocations are counted in the normal build";
  }
  const Mlp network = RandomNetwork(28, {64, 48}, 2, Activation::kRelu, 4);
  const int max_batch = 9000;
  const std::vector<float> input = RandomVector(max_batch * 28, 5);
  const std::vector<float> output_gradient = RandomVector(max_batch * 2, 6);
  std::vector<float> output(max_batch * 2), gradient(network.num_parameters());
  std::vector<float> input_gradient(input.size());
  for (MlpKernel kernel : SimdKernels()) {
    SCOPED_TRACE(MlpKernelName(kernel));
    {  // The counter sees the allocations of a first call (else this test would prove nothing).
      MlpWorkspace fresh = MakeWorkspace(kernel, 2);
      g_allocations = 0;
      g_counting = true;
      network.Forward(input.data(), max_batch, &fresh, output.data());
      g_counting = false;
      EXPECT_GT(g_allocations.load(), 0);
    }
    for (int threads : {1, 2, 3}) {
      MlpWorkspace reserved = MakeWorkspace(kernel, threads);
      network.ReserveWorkspace(max_batch, &reserved);
      MlpWorkspace warm = MakeWorkspace(kernel, threads);
      for (int batch : {max_batch, 5000, 4095, 3000, 2049, 1000, 100, 64, 63, 10, 1}) {
        for (MlpWorkspace* workspace : {&reserved, &warm}) {
          if (workspace == &warm) {  // warm: the same call once before
            network.Forward(input.data(), batch, workspace, output.data());
            network.Backward(input.data(), output_gradient.data(), batch, workspace,
                             gradient.data(), GradientMode::kOverwrite, input_gradient.data());
          }
          g_allocations = 0;
          g_counting = true;
          network.Forward(input.data(), batch, workspace, output.data());
          network.Backward(input.data(), output_gradient.data(), batch, workspace, gradient.data(),
                           GradientMode::kAccumulate, input_gradient.data());
          g_counting = false;
          EXPECT_EQ(g_allocations.load(), 0) << "batch " << batch << ", threads " << threads
                                             << (workspace == &warm ? ", warm" : ", reserved");
        }
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The layer kernels themselves (core/mlp_kernels.h): each SIMD set against Eigen's.

struct SimdKernelSet {
  std::string name;
  decltype(&internal::ForwardLayerEigen) forward;
  decltype(&internal::InputGradAvx2) input_grad;  // takes W^T
  decltype(&internal::WeightGradEigen) weight_grad;
};

std::vector<SimdKernelSet> SimdKernelSets() {
  std::vector<SimdKernelSet> sets;
  if (internal::Avx512KernelsCompiled()) {
    sets.push_back({"avx512", &internal::ForwardLayerAvx512, &internal::InputGradAvx512,
                    &internal::WeightGradAvx512});
  }
  if (internal::Avx2KernelsCompiled()) {
    sets.push_back(
        {"avx2", &internal::ForwardLayerAvx2, &internal::InputGradAvx2, &internal::WeightGradAvx2});
  }
  return sets;
}

// (rows x columns) column-major with leading dimension ld, from [-1, 1]; the padding rows hold
// kSentinel, which the kernels must neither read into a result nor overwrite.
constexpr float kSentinel = 12345.0f;
std::vector<float> RandomMatrix(int rows, int columns, std::ptrdiff_t ld, std::uint64_t seed) {
  std::vector<float> values(static_cast<std::size_t>(std::max<std::ptrdiff_t>(ld * columns, 1)),
                            kSentinel);
  Rng rng(seed);
  for (int j = 0; j < columns; ++j) {
    for (int i = 0; i < rows; ++i) values[j * ld + i] = static_cast<float>(rng.Uniform(-1, 1));
  }
  return values;
}

using Matrix = Eigen::MatrixXf;
using ConstMap = Eigen::Map<const Eigen::MatrixXf, 0, Eigen::OuterStride<>>;

// |simd - eigen| <= 1e-5 times the sum of the absolute terms of the entry (plus a little for
// the tanh approximations), and the padding rows untouched.
void ExpectClose(const std::vector<float>& simd, const std::vector<float>& eigen,
                 const Matrix& magnitude, std::ptrdiff_t ld, const std::string& what) {
  ASSERT_EQ(simd.size(), eigen.size());
  for (int j = 0; j < magnitude.cols(); ++j) {
    for (int i = 0; i < ld; ++i) {
      const std::size_t index = static_cast<std::size_t>(j * ld + i);
      if (i >= magnitude.rows()) {
        ASSERT_EQ(simd[index], kSentinel) << what << ": padding (" << i << ", " << j << ")";
        continue;
      }
      ASSERT_NEAR(simd[index], eigen[index], 1e-5 * magnitude(i, j) + 1e-6)
          << what << " (" << i << ", " << j << ")";
    }
  }
}

TEST(MlpKernelTest, SimdKernelsMatchEigenOnManyShapes) {
  const std::vector<SimdKernelSet> sets = SimdKernelSets();
  if (sets.empty()) GTEST_SKIP() << "no SIMD kernels compiled in";
  const std::vector<int> sizes = {1, 2, 3, 7, 8, 9, 16, 28, 64, 65};
  const std::vector<int> batches = {1, 5, 8, 13, 256, 1000};
  std::uint64_t seed = 1;
  for (int in : sizes) {
    for (int out : sizes) {
      for (int n : batches) {
        // Leading dimensions equal to the rows, or larger (alternately).
        const int pad = (in + out + n) % 2 == 0 ? 0 : 5;
        const std::ptrdiff_t ldx = in + pad, ldz = out + pad + 1;
        const std::vector<float> w = RandomMatrix(out, in, out, ++seed);
        const std::vector<float> b = RandomMatrix(out, 1, out, ++seed);
        std::vector<float> wt(static_cast<std::size_t>(in) * out);
        for (int i = 0; i < in; ++i) {
          for (int o = 0; o < out; ++o) wt[o * in + i] = w[i * out + o];
        }
        const std::vector<float> x = RandomMatrix(in, n, ldx, ++seed);
        const std::vector<float> dz = RandomMatrix(out, n, ldz, ++seed);
        const ConstMap w_map(w.data(), out, in, Eigen::OuterStride<>(out));
        const ConstMap x_map(x.data(), in, n, Eigen::OuterStride<>(ldx));
        const ConstMap dz_map(dz.data(), out, n, Eigen::OuterStride<>(ldz));
        const Matrix forward_magnitude =
            (w_map.cwiseAbs() * x_map.cwiseAbs()).colwise() +
            Eigen::Map<const Eigen::VectorXf>(b.data(), out).cwiseAbs();
        const Matrix input_magnitude = w_map.cwiseAbs().transpose() * dz_map.cwiseAbs();
        Matrix weight_magnitude = dz_map.cwiseAbs() * x_map.cwiseAbs().transpose();
        Matrix bias_magnitude = dz_map.cwiseAbs().rowwise().sum();
        for (const SimdKernelSet& set : sets) {
          for (Activation activation :
               {Activation::kRelu, Activation::kTanh, Activation::kIdentity}) {
            const std::string what = set.name + " in " + std::to_string(in) + " out " +
                                     std::to_string(out) + " n " + std::to_string(n) + " " +
                                     ActivationName(activation);
            std::vector<float> z_simd(std::max<std::ptrdiff_t>(ldz * n, 1), kSentinel);
            std::vector<float> z_eigen = z_simd;
            set.forward(w.data(), b.data(), in, out, x.data(), ldx, n, z_simd.data(), ldz,
                        activation);
            internal::ForwardLayerEigen(w.data(), b.data(), in, out, x.data(), ldx, n,
                                        z_eigen.data(), ldz, activation);
            ExpectClose(z_simd, z_eigen, forward_magnitude, ldz, "forward " + what);

            // The input A of the layer as an activation output (ReLU: >= 0 with zeros; tanh: in
            // (-1, 1)); identity also with a = nullptr.
            std::vector<float> a = RandomMatrix(in, n, ldx, seed + 1000);
            for (int j = 0; j < n; ++j) {
              for (int i = 0; i < in; ++i) {
                float& value = a[j * ldx + i];
                value = activation == Activation::kRelu ? std::max(value, 0.0f) : 0.9f * value;
              }
            }
            const float* a_pointer =
                activation == Activation::kIdentity && n % 2 == 1 ? nullptr : a.data();
            std::vector<float> da_simd(std::max<std::ptrdiff_t>(ldx * n, 1), kSentinel);
            std::vector<float> da_eigen = da_simd;
            set.input_grad(wt.data(), in, out, dz.data(), ldz, n, a_pointer, ldx, activation,
                           da_simd.data(), ldx);
            internal::InputGradEigen(w.data(), in, out, dz.data(), ldz, n, a_pointer, ldx,
                                     activation, da_eigen.data(), ldx);
            ExpectClose(da_simd, da_eigen, input_magnitude, ldx, "input gradient " + what);
          }
          for (bool accumulate : {false, true}) {
            const std::string what = set.name + " in " + std::to_string(in) + " out " +
                                     std::to_string(out) + " n " + std::to_string(n) +
                                     (accumulate ? " accumulate" : " overwrite");
            // dW and db followed by sentinels (nothing may be written past them).
            std::vector<float> dw_simd = RandomMatrix(out * in, 1, out * in + 3, ++seed);
            std::vector<float> db_simd = RandomMatrix(out, 1, out + 3, ++seed);
            std::vector<float> dw_eigen = dw_simd, db_eigen = db_simd;
            set.weight_grad(dz.data(), ldz, x.data(), ldx, in, out, n, dw_simd.data(),
                            db_simd.data(), accumulate);
            internal::WeightGradEigen(dz.data(), ldz, x.data(), ldx, in, out, n, dw_eigen.data(),
                                      db_eigen.data(), accumulate);
            Matrix dw_magnitude = weight_magnitude, db_magnitude = bias_magnitude;
            if (accumulate) {
              dw_magnitude.array() += 1.0f;  // the previous values are in [-1, 1]
              db_magnitude.array() += 1.0f;
            }
            ExpectClose(dw_simd, dw_eigen, dw_magnitude.reshaped(out * in, 1), out * in + 3,
                        "weight gradient " + what);
            ExpectClose(db_simd, db_eigen, db_magnitude, out + 3, "bias gradient " + what);
          }
        }
      }
    }
  }
}

TEST(MlpKernelTest, SimdKernelsDoNotDependOnTheAlignmentOfTheBuffers) {
  const std::vector<SimdKernelSet> sets = SimdKernelSets();
  if (sets.empty()) GTEST_SKIP() << "no SIMD kernels compiled in";
  struct LayerShape {
    int in, out, n;
  };
  const std::vector<LayerShape> shapes = {{28, 64, 300}, {64, 64, 300}, {64, 1, 300},
                                          {64, 2, 77},   {7, 3, 50},    {65, 9, 1000},
                                          {2, 65, 13},   {16, 28, 256}};
  for (const SimdKernelSet& set : sets) {
    for (const LayerShape& shape : shapes) {
      for (Activation activation : {Activation::kRelu, Activation::kTanh}) {
        const int in = shape.in, out = shape.out, n = shape.n;
        const std::ptrdiff_t ldx = in + 3, ldz = out + 1;
        const std::vector<float> w = RandomMatrix(out, in, out, 1);
        const std::vector<float> wt = RandomMatrix(in, out, in, 2);
        const std::vector<float> b = RandomMatrix(out, 1, out, 3);
        const std::vector<float> x = RandomMatrix(in, n, ldx, 4);
        const std::vector<float> dz = RandomMatrix(out, n, ldz, 5);
        const std::vector<float> dw0 = RandomMatrix(out * in, 1, out * in, 6);
        const std::vector<float> db0 = RandomMatrix(out, 1, out, 7);
        // Every result for the buffers copied to `shift` floats past a 64-byte boundary.
        auto run = [&](int shift) {
          auto place = [shift](const std::vector<float>& values, std::vector<float>* storage) {
            storage->assign(values.size() + 32, 0.0f);
            float* start = storage->data();
            while (reinterpret_cast<std::uintptr_t>(start) % 64 != 0) ++start;
            start += shift;
            std::copy(values.begin(), values.end(), start);
            return start;
          };
          std::vector<float> sw, swt, sb, sx, sdz, sz, sda, sdw, sdb;
          const std::vector<float> zeros_z(ldz * n, 0.0f), zeros_x(ldx * n, 0.0f);
          float* pw = place(w, &sw);
          float* pwt = place(wt, &swt);
          float* pb = place(b, &sb);
          float* px = place(x, &sx);
          float* pdz = place(dz, &sdz);
          float* pz = place(zeros_z, &sz);
          float* pda = place(zeros_x, &sda);
          float* pdw = place(dw0, &sdw);
          float* pdb = place(db0, &sdb);
          set.forward(pw, pb, in, out, px, ldx, n, pz, ldz, activation);
          set.input_grad(pwt, in, out, pdz, ldz, n, px, ldx, activation, pda, ldx);
          set.weight_grad(pdz, ldz, px, ldx, in, out, n, pdw, pdb, true);
          std::vector<float> results(pz, pz + ldz * n);
          results.insert(results.end(), pda, pda + ldx * n);
          results.insert(results.end(), pdw, pdw + in * out);
          results.insert(results.end(), pdb, pdb + out);
          set.weight_grad(pdz, ldz, px, ldx, in, out, n, pdw, pdb, false);
          results.insert(results.end(), pdw, pdw + in * out);
          results.insert(results.end(), pdb, pdb + out);
          return results;
        };
        const std::vector<float> aligned = run(0);
        for (int shift = 1; shift < 8; ++shift) {
          const std::vector<float> shifted = run(shift);
          ASSERT_EQ(shifted.size(), aligned.size());
          EXPECT_EQ(std::memcmp(shifted.data(), aligned.data(), aligned.size() * sizeof(float)), 0)
              << set.name << " in " << in << " out " << out << " n " << n << " "
              << ActivationName(activation) << " shift " << shift;
        }
      }
    }
  }
}

TEST(MlpTest, SimdResultsDoNotDependOnTheAlignmentOfTheCallersBuffers) {
  if (SimdKernels().empty()) GTEST_SKIP() << "no SIMD kernels compiled in";
  const Mlp network = RandomNetwork(28, {64, 64}, 1, Activation::kRelu, 4);
  const int batch = 3000;
  const std::vector<float> input = RandomVector(batch * 28, 5);
  const std::vector<float> output_gradient = RandomVector(batch, 6);
  for (MlpKernel kernel : SimdKernels()) {
    for (int threads : {1, 2}) {
      auto run = [&](int shift) {
        std::vector<float> storage(input.size() + output_gradient.size() + 64);
        float* start = storage.data();
        while (reinterpret_cast<std::uintptr_t>(start) % 64 != 0) ++start;
        float* in = start + shift;
        float* out_gradient = in + input.size() + shift;
        std::copy(input.begin(), input.end(), in);
        std::copy(output_gradient.begin(), output_gradient.end(), out_gradient);
        MlpWorkspace workspace = MakeWorkspace(kernel, threads);
        std::vector<float> output_storage(batch + 16);
        float* output = output_storage.data() + shift;
        network.Forward(in, batch, &workspace, output);
        std::vector<float> gradient_storage(network.num_parameters() + 16, 0.5f);
        float* gradient = gradient_storage.data() + shift;
        std::vector<float> input_gradient(input.size() + 16);
        network.Backward(in, out_gradient, batch, &workspace, gradient, GradientMode::kAccumulate,
                         input_gradient.data() + (7 - shift));
        std::vector<float> results(output, output + batch);
        results.insert(results.end(), gradient, gradient + network.num_parameters());
        results.insert(results.end(), input_gradient.data() + (7 - shift),
                       input_gradient.data() + (7 - shift) + input.size());
        return results;
      };
      const std::vector<float> first = run(0);
      for (int shift = 1; shift < 8; ++shift) {
        const std::vector<float> shifted = run(shift);
        EXPECT_EQ(std::memcmp(shifted.data(), first.data(), first.size() * sizeof(float)), 0)
            << MlpKernelName(kernel) << " threads " << threads << " shift " << shift;
      }
    }
  }
}

TEST(MlpDeathTest, BackwardWithoutMatchingForwardAborts) {
  const Mlp network = RandomNetwork(2, {3}, 1, Activation::kRelu, 1);
  MlpWorkspace workspace;
  const std::vector<float> input(8, 0.5f), output_gradient(4, 1.0f);
  std::vector<float> output(4), gradient(network.num_parameters());
  network.Forward(input.data(), 4, &workspace, output.data());
  EXPECT_DEATH(network.Backward(input.data(), output_gradient.data(), 3, &workspace,
                                gradient.data(), GradientMode::kOverwrite),
               "Backward needs");
}

TEST(MlpInitTest, XavierAndHeBoundsAndMoments) {
  for (WeightInit init : {WeightInit::kXavierUniform, WeightInit::kHeUniform}) {
    Mlp network(MlpSpec{28, {64, 256}, 2, Activation::kRelu});
    Rng rng(17);
    MlpInitOptions options;
    options.weight_init = init;
    options.output_gain = 0.5;
    network.Initialize(options, &rng);
    for (int l = 0; l < network.num_layers(); ++l) {
      const int in = network.layer_sizes()[l];
      const int out = network.layer_sizes()[l + 1];
      const double gain = l + 1 == network.num_layers() ? 0.5 : 1.0;
      const double bound =
          gain * std::sqrt(6.0 / (init == WeightInit::kXavierUniform ? in + out : in));
      double sum = 0, sum_squares = 0, largest = 0;
      for (int i = 0; i < in; ++i) {
        for (int o = 0; o < out; ++o) {
          const double w = network.weight(l, i, o);
          sum += w;
          sum_squares += w * w;
          largest = std::max(largest, std::abs(w));
        }
      }
      const double count = static_cast<double>(in) * out;
      EXPECT_LE(largest, bound);
      EXPECT_GT(largest, 0.9 * bound);  // the whole interval is used
      // Mean 0 and variance bound^2 / 3, within a few standard errors.
      EXPECT_NEAR(sum / count, 0.0, 4 * bound / std::sqrt(3 * count));
      EXPECT_NEAR(sum_squares / count / (bound * bound / 3), 1.0,
                  6 * std::sqrt(0.8 / count) + 0.01);
      for (int o = 0; o < out; ++o) EXPECT_EQ(network.bias(l, o), 0.01f);
    }
  }
}

TEST(MlpInitTest, OrthogonalRowsOrColumnsAreOrthonormalTimesGain) {
  Mlp network(MlpSpec{28, {64}, 2, Activation::kTanh});
  Rng rng(3);
  MlpInitOptions options;
  options.weight_init = WeightInit::kOrthogonal;
  options.hidden_gain = std::sqrt(2.0);
  options.output_gain = 0.01;
  options.bias = 0.0;
  network.Initialize(options, &rng);
  for (int l = 0; l < network.num_layers(); ++l) {
    const int in = network.layer_sizes()[l];
    const int out = network.layer_sizes()[l + 1];
    const double gain = l == 0 ? std::sqrt(2.0) : 0.01;
    // The smaller dimension's vectors are orthonormal: W^T W = g^2 I (in <= out) or W W^T.
    const bool columns = in <= out;
    const int count = columns ? in : out;
    for (int p = 0; p < count; ++p) {
      for (int q = 0; q < count; ++q) {
        double dot = 0;
        for (int k = 0; k < (columns ? out : in); ++k) {
          dot += columns ? network.weight(l, p, k) * network.weight(l, q, k)
                         : network.weight(l, k, p) * network.weight(l, k, q);
        }
        EXPECT_NEAR(dot, p == q ? gain * gain : 0.0, 1e-5 * std::max(1.0, gain * gain));
      }
    }
  }
}

TEST(MlpInitTest, SameSeedSameNetwork) {
  Mlp a(MlpSpec{5, {7}, 3}), b(MlpSpec{5, {7}, 3});
  Rng rng_a(42), rng_b(42);
  a.Initialize({}, &rng_a);
  b.Initialize({}, &rng_b);
  EXPECT_TRUE(std::equal(a.parameters().begin(), a.parameters().end(), b.parameters().begin()));
}

TEST(MlpLayoutTest, OffsetsCountsAndSingleParameterEffects) {
  Mlp network(MlpSpec{3, {4}, 2, Activation::kIdentity});
  EXPECT_EQ(network.num_parameters(), 3u * 4 + 4 + 4 * 2 + 2);
  EXPECT_EQ(network.weight_offset(0), 0u);
  EXPECT_EQ(network.bias_offset(0), 12u);
  EXPECT_EQ(network.weight_offset(1), 16u);
  EXPECT_EQ(network.bias_offset(1), 24u);
  EXPECT_EQ(network.Describe(), "3-4-2 identity");
  // With every parameter zero the output is zero; one weight (i=2 -> o=1) of layer 0 and one
  // (i=1 -> o=0) of layer 1 set to 1 give y0 = x2, y1 = 0; a bias of layer 1 shifts y1.
  std::span<float> parameters = network.mutable_parameters();
  parameters[network.weight_offset(0) + 2 * 4 + 1] = 1.0f;
  parameters[network.weight_offset(1) + 1 * 2 + 0] = 1.0f;
  parameters[network.bias_offset(1) + 1] = -0.5f;
  EXPECT_EQ(network.weight(0, 2, 1), 1.0f);
  EXPECT_EQ(network.weight(1, 1, 0), 1.0f);
  const std::vector<float> input = {10, 20, 30};
  for (MlpKernel kernel : AvailableKernels()) {
    MlpWorkspace workspace = MakeWorkspace(kernel, 1);
    std::vector<float> output(2);
    network.Forward(input.data(), 1, &workspace, output.data());
    EXPECT_EQ(output[0], 30.0f);
    EXPECT_EQ(output[1], -0.5f);
  }
}

TEST(MlpLayoutTest, DoubleRoundTripAndCopiesAreIndependent) {
  Mlp network = RandomNetwork(4, {5}, 2, Activation::kRelu, 8);
  std::vector<double> values(network.num_parameters());
  network.GetParameters(values);
  Mlp copy = network;
  for (double& value : values) value = value * 2 + 0.125;
  copy.SetParameters(std::span<const double>(values));
  for (std::size_t i = 0; i < values.size(); ++i) {
    EXPECT_EQ(copy.parameters()[i], static_cast<float>(values[i]));
    EXPECT_EQ(network.parameters()[i] * 2 + 0.125f, copy.parameters()[i]);
  }
}

TEST(MlpSerializationTest, RoundTripKeepsArchitectureAndParameters) {
  const Mlp network = RandomNetwork(6, {9, 4}, 3, Activation::kTanh, 21);
  std::stringstream stream;
  network.Write(stream);
  const Mlp read = Mlp::Read(stream);
  EXPECT_TRUE(read.SameArchitecture(network));
  EXPECT_EQ(read.Describe(), "6-9-4-3 tanh");
  EXPECT_TRUE(std::equal(read.parameters().begin(), read.parameters().end(),
                         network.parameters().begin(), network.parameters().end()));
  Mlp target(network.spec());
  std::stringstream again(stream.str());
  target.ReadParameters(again);
  EXPECT_TRUE(std::equal(target.parameters().begin(), target.parameters().end(),
                         network.parameters().begin(), network.parameters().end()));
}

TEST(MlpSerializationTest, CorruptTruncatedOrMismatchedStreamsAreInputErrors) {
  const Mlp network = RandomNetwork(3, {4}, 2, Activation::kRelu, 2);
  std::stringstream stream;
  network.Write(stream);
  const std::string bytes = stream.str();
  auto read = [](const std::string& data) {
    std::stringstream in(data);
    return Mlp::Read(in);
  };
  EXPECT_THROW(read(""), InputError);
  EXPECT_THROW(read("not a network at all, but long enough to hold a header"), InputError);
  for (std::size_t length = 0; length < bytes.size(); ++length) {
    EXPECT_THROW(read(bytes.substr(0, length)), InputError) << "truncated to " << length;
  }
  // Every single-byte corruption is caught (by a field check or the checksum), never a crash.
  for (std::size_t position = 0; position < bytes.size(); ++position) {
    std::string corrupt = bytes;
    corrupt[position] = static_cast<char>(corrupt[position] ^ 0x5a);
    EXPECT_THROW(read(corrupt), InputError) << "byte " << position;
  }
  // A header claiming a huge network fails before allocating it.
  std::string huge = bytes;
  const std::uint32_t width = 1u << 24;
  std::memcpy(huge.data() + 8 + 4 + 4 + 4, &width, sizeof(width));
  std::memcpy(huge.data() + 8 + 4 + 4 + 4 + 4, &width, sizeof(width));
  try {
    read(huge);
    ADD_FAILURE() << "no error";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("parameter count"), std::string::npos) << error.what();
  }
  // A valid stream of another architecture.
  Mlp other(MlpSpec{3, {5}, 2, Activation::kRelu});
  std::stringstream valid(bytes);
  try {
    other.ReadParameters(valid);
    ADD_FAILURE() << "no error";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("3-4-2 relu"), std::string::npos) << error.what();
  }
}

TEST(MlpTest, BadSpecAndActivationNamesAreInputErrors) {
  EXPECT_THROW(Mlp(MlpSpec{0, {4}, 1}), InputError);
  EXPECT_THROW(Mlp(MlpSpec{3, {4, -1}, 1}), InputError);
  EXPECT_THROW(ParseActivation("sigmoid"), InputError);
  EXPECT_EQ(ParseActivation("tanh"), Activation::kTanh);
}

TEST(MlpTest, ConcurrentForwardWithSeparateWorkspacesMatchesSerial) {
  const Mlp network = RandomNetwork(28, {256, 256}, 2, Activation::kRelu, 12);
  const int batch = 10;
  std::vector<std::vector<float>> inputs, expected;
  MlpWorkspace serial = MakeWorkspace(MlpKernel::kAuto, 1);
  for (int t = 0; t < 4; ++t) {
    inputs.push_back(RandomVector(batch * 28, 100 + t));
    expected.emplace_back(batch * 2);
    network.Forward(inputs[t].data(), batch, &serial, expected[t].data());
  }
  std::vector<int> mismatches(4, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      MlpWorkspace workspace = MakeWorkspace(MlpKernel::kAuto, 1);
      std::vector<float> output(batch * 2);
      for (int repeat = 0; repeat < 200; ++repeat) {
        network.Forward(inputs[t].data(), batch, &workspace, output.data());
        if (output != expected[t]) ++mismatches[t];
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  for (int t = 0; t < 4; ++t) EXPECT_EQ(mismatches[t], 0) << "thread " << t;
}

}  // namespace
}  // namespace rlsf
