#pragma once
// A multilayer perceptron in float, in the style of the deep-learning frameworks: dense layers
// input -> hidden widths -> output, one activation for the hidden layers (the output layer is
// linear), all parameters in one flat contiguous vector, batched Forward and Backward as matrix
// products.
//
// Parameter layout (flat, `num_parameters()` floats), layer by layer from the input:
//   layer l (in_l -> out_l): the weights, in_l * out_l floats, as an (in_l x out_l) row-major
//   block (entry (i, o) at offset i * out_l + o: the weight from input i to output o; i.e. the
//   (out_l x in_l) matrix W_l of z = W_l a + b_l in column-major order), then the out_l biases.
//   `weight_offset(l)` and `bias_offset(l)` give the offsets. Gradients use the same layout.
// Matrix layouts: inputs, outputs and their gradients are (batch x size) row-major, i.e. one
// sample's values contiguous (what environments produce). Internally activations are kept the
// same way, so a layer is Z (out x batch) = W (out x in) A (in x batch) in column-major terms.
//
// Threads: a const Mlp may be used by many threads at once, each with its own MlpWorkspace.
// One workspace may also use several threads itself (MlpWorkspace::Options::num_threads, default
// the machine's cores): it cuts a batch into chunks of rows (one a thread, up to four a thread for
// large batches, fixed by the batch size and the thread count), which idle threads take in turn,
// runs each chunk through the whole network, and sums the chunks' parameter gradients in a fixed
// order. Results are therefore deterministic for a given thread count (they differ in the last
// bits between thread counts). Batches below 64 rows run on the calling thread alone.
//
// Speed: with the built-in SIMD kernels (AVX-512 or AVX2; kAuto on a build for such a CPU)
// nothing is allocated after a workspace has seen its largest batch. The Eigen kernels are the
// portable fallback; Eigen's products allocate their packing buffers on each call.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/random.h"

namespace rlsf {

enum class Activation { kRelu, kTanh, kIdentity };
// "relu", "tanh", "identity"; ParseActivation throws InputError on an unknown name.
std::string ActivationName(Activation activation);
Activation ParseActivation(const std::string& name);

// The architecture: layer widths from the input to the output (at least two entries).
struct MlpSpec {
  int input_size = 0;
  std::vector<int> hidden_sizes;
  int output_size = 0;
  Activation hidden_activation = Activation::kRelu;
};

enum class WeightInit {
  kXavierUniform,  // U(-a, a), a = gain * sqrt(6 / (in + out))  (Glorot and Bengio)
  kHeUniform,      // U(-a, a), a = gain * sqrt(6 / in)          (He et al., "kaiming_uniform")
  kOrthogonal,     // gain * a (semi-)orthogonal matrix from the QR of a Gaussian one (Saxe et al.)
};

struct MlpInitOptions {
  WeightInit weight_init = WeightInit::kXavierUniform;
  double bias = 0.01;        // every bias starts at this constant (the RLSF reference: 0.01)
  double hidden_gain = 1.0;  // weight scale of the hidden layers
  double output_gain = 1.0;  // weight scale of the output layer (PPO actors often use 0.01)
};

enum class GradientMode { kOverwrite, kAccumulate };

// Which matrix kernels run the products. kAuto picks the fastest one compiled in: the built-in
// AVX-512 kernels when the build targets AVX-512 (-march=native on such a machine), else the
// built-in AVX2 kernels when it targets AVX2 and FMA, else Eigen.
enum class MlpKernel { kAuto, kEigen, kAvx512, kAvx2 };
bool MlpKernelAvailable(MlpKernel kernel);
std::string MlpKernelName(MlpKernel kernel);  // "eigen", "avx512", "avx2"; resolved for kAuto

class ThreadPool;
namespace internal {
struct MlpThreadBuffers;
}  // namespace internal

// Preallocated activations for a batch size; grown (only) when a larger batch arrives, so a loop
// with a fixed batch size allocates on its first call only. Not shareable between threads that
// run at the same time; movable, not copyable.
class MlpWorkspace {
 public:
  struct Options {
    int num_threads = 0;  // threads one call may use; 0 = the machine's cores
    MlpKernel kernel = MlpKernel::kAuto;
  };
  MlpWorkspace();
  explicit MlpWorkspace(const Options& options);
  ~MlpWorkspace();
  MlpWorkspace(MlpWorkspace&&) noexcept;
  MlpWorkspace& operator=(MlpWorkspace&&) noexcept;
  MlpWorkspace(const MlpWorkspace&) = delete;
  MlpWorkspace& operator=(const MlpWorkspace&) = delete;

  int num_threads() const { return num_threads_; }
  MlpKernel kernel() const { return kernel_; }  // resolved, never kAuto

  // Calls fn(begin, end) on up to num_threads() contiguous parts of [0, n) on this workspace's
  // threads (the caller's included), for work around a Forward or Backward: not during one.
  void ParallelFor(std::size_t n, const std::function<void(std::size_t, std::size_t)>& fn);

 private:
  friend class Mlp;
  // Calls chunk(c) for c in [0, count) on this workspace's threads (ThreadPool::
  // ParallelForChunks: each thread its own share first, then others' unstarted chunks), or in
  // order on this thread when threads == 1. Chunk c always gets the same rows and buffers,
  // whichever thread runs it, so the results do not depend on the timing; and since a thread
  // keeps its share on balanced work, the Backward of a chunk usually runs on the core whose
  // cache holds that chunk's activations from the Forward.
  template <typename Chunk>
  void RunChunks(int threads, int count, Chunk& chunk);
  ThreadPool& pool();  // created on first use
  int num_threads_ = 1;
  MlpKernel kernel_ = MlpKernel::kEigen;
  std::unique_ptr<ThreadPool> pool_;  // created when a batch is first split
  std::vector<std::unique_ptr<internal::MlpThreadBuffers>> buffers_;  // one a chunk of rows
  std::vector<float> packed_transposed_weights_;  // W_l^T of every layer, for Backward
  // What the last Forward ran, so that Backward can check it is given the matching call.
  const void* forward_network_ = nullptr;
  int forward_batch_ = -1;
  int forward_threads_ = 0;
  int forward_chunks_ = 0;
};

class Mlp {
 public:
  Mlp() = default;  // an empty network (no layers); assign or Read one before use
  // Parameters start at zero; call Initialize. Throws InputError on a width < 1.
  explicit Mlp(const MlpSpec& spec);

  void Initialize(const MlpInitOptions& options, Rng* rng);

  // Architecture.
  int input_size() const { return layer_sizes_.empty() ? 0 : layer_sizes_.front(); }
  int output_size() const { return layer_sizes_.empty() ? 0 : layer_sizes_.back(); }
  int num_layers() const { return static_cast<int>(layer_sizes_.size()) - 1; }  // weight layers
  const std::vector<int>& layer_sizes() const { return layer_sizes_; }  // input, hidden.., output
  Activation hidden_activation() const { return hidden_activation_; }
  MlpSpec spec() const;
  std::string Describe() const;  // "28-64-64-1 relu"
  bool SameArchitecture(const Mlp& other) const;

  // Parameters (layout at the top of this file).
  std::size_t num_parameters() const { return parameters_.size(); }
  std::size_t weight_offset(int layer) const { return weight_offsets_[layer]; }
  std::size_t bias_offset(int layer) const { return weight_offsets_[layer] + WeightCount(layer); }
  std::span<const float> parameters() const { return parameters_; }
  std::span<float> mutable_parameters() { return parameters_; }
  float weight(int layer, int input, int output) const;
  float bias(int layer, int output) const;
  // The solver layer works on double: one conversion each way per evaluation.
  void GetParameters(std::span<double> parameters) const;
  void SetParameters(std::span<const double> parameters);
  void SetParameters(std::span<const float> parameters);

  // Allocates in `workspace` what Forward and Backward on this network need for any batch of at
  // most max_batch rows, so that not even their first call allocates (optional: they grow the
  // workspace themselves).
  void ReserveWorkspace(int max_batch, MlpWorkspace* workspace) const;

  // output (batch x output_size) = network(input (batch x input_size)), both row-major and
  // contiguous. Keeps what Backward needs in `workspace`.
  void Forward(const float* input, int batch, MlpWorkspace* workspace, float* output) const;

  // After Forward(input, batch, workspace, ...) on this network and unchanged parameters:
  // given output_gradient = d(loss)/d(output) (batch x output_size, row-major), writes or adds
  // d(loss)/d(parameters) to parameter_gradient (num_parameters() floats, the parameter layout)
  // and, if input_gradient is not null, writes d(loss)/d(input) (batch x input_size) to it.
  void Backward(const float* input, const float* output_gradient, int batch,
                MlpWorkspace* workspace, float* parameter_gradient, GradientMode mode,
                float* input_gradient = nullptr) const;

  // Binary serialisation: a format tag, the architecture, the parameters and a checksum
  // (little-endian). Read throws InputError on a truncated, corrupt or unknown stream;
  // ReadParameters also when the stored architecture differs from this network's.
  void Write(std::ostream& out) const;
  static Mlp Read(std::istream& in);
  void ReadParameters(std::istream& in);

  // Floating-point operations of one Forward / Backward on `batch` rows (2 per multiply-add of
  // the matrix products; Backward without the input gradient unless asked).
  double ForwardFlops(int batch) const;
  double BackwardFlops(int batch, bool input_gradient) const;

 private:
  std::size_t WeightCount(int layer) const {
    return static_cast<std::size_t>(layer_sizes_[layer]) * layer_sizes_[layer + 1];
  }
  void PrepareWorkspace(int batch, MlpWorkspace* workspace) const;
  void ReserveChunks(int threads, int chunks, std::size_t rows_per_chunk,
                     MlpWorkspace* workspace) const;
  int RowsPerBlock() const;

  std::vector<int> layer_sizes_;
  Activation hidden_activation_ = Activation::kRelu;
  std::vector<std::size_t> weight_offsets_;
  std::vector<float> parameters_;
};

}  // namespace rlsf
