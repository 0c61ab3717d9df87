// The MLP of core/mlp.h: flat parameters, batched forward and backward passes in float over
// workspaces allocated once, the thread split of a batch, initialisation and serialisation. One
// concept, a little over 700 lines: the passes share their workspace layout, which splitting them
// across files would scatter.
#include "core/mlp.h"

#include <Eigen/Core>
#include <Eigen/QR>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <istream>
#include <ostream>

#include "core/check.h"
#include "core/error.h"
#include "core/mlp_kernels.h"
#include "core/thread_pool.h"

namespace rlsf {
namespace internal {

// 64-byte aligned, grow-only float storage (never shrinks, so a fixed batch size allocates once).
class AlignedBuffer {
 public:
  AlignedBuffer() = default;
  ~AlignedBuffer() { std::free(data_); }
  AlignedBuffer(const AlignedBuffer&) = delete;
  AlignedBuffer& operator=(const AlignedBuffer&) = delete;

  void Reserve(std::size_t count) {
    if (count <= capacity_) return;
    std::free(data_);
    const std::size_t bytes = (count * sizeof(float) + 63) / 64 * 64;
    data_ = static_cast<float*>(std::aligned_alloc(64, bytes));
    RLSF_CHECK(data_ != nullptr) << "out of memory for " << bytes << " bytes";
    std::memset(data_, 0, bytes);  // touch the pages now rather than in the first timed call
    capacity_ = count;
  }
  float* data() { return data_; }

 private:
  float* data_ = nullptr;
  std::size_t capacity_ = 0;
};

// One thread's share: the hidden activations of its rows, two gradient buffers used in turn
// while going back through the layers, and its private parameter gradient.
struct MlpThreadBuffers {
  AlignedBuffer activations;
  AlignedBuffer gradients;
  AlignedBuffer parameter_gradient;
};

}  // namespace internal

namespace {

constexpr std::uint32_t kFormatVersion = 1;
constexpr char kFormatTag[8] = {'R', 'L', 'S', 'F', 'M', 'L', 'P', '\0'};
constexpr int kMaxLayers = 1024;
constexpr std::uint64_t kMaxWidth = 1u << 24;
constexpr std::uint64_t kMaxParameters = std::uint64_t{1} << 30;
// A batch is cut into chunks whose number depends on the batch alone, never on the thread count,
// and the chunks' gradients are summed in chunk order, so that a result is the same bits on any
// number of threads: the partition is the one a 2-thread split uses (below 2 kMinRowsPerThread
// rows one chunk, else 2 x min(batch / (2 kMinRowsPerChunk), kChunksPerThread), at least 2),
// executed by however many threads there are (at most one a chunk), each claiming whichever chunk
// is next, so that a thread slowed down by another process does not hold up the others.
constexpr int kMinRowsPerThread = 32;
constexpr int kChunksPerThread = 4;
constexpr int kMinRowsPerChunk = 1024;

int ChunksOf(int batch) {
  if (batch < 2 * kMinRowsPerThread) return 1;
  return 2 * std::clamp(batch / (2 * kMinRowsPerChunk), 1, kChunksPerThread);
}
// A chunk runs through the network in blocks of rows whose activations, a layer, take about this
// many floats (256 KB), so that each layer reads its input from L2.
constexpr std::ptrdiff_t kBlockFloats = 64 * 1024;

// Leading dimension of an internal activation buffer: whole 64-byte lines a column.
std::ptrdiff_t PaddedRows(int rows) { return (rows + 15) / 16 * 16; }

MlpKernel ResolveKernel(MlpKernel kernel) {
  if (kernel == MlpKernel::kAuto) {
    if (internal::Avx512KernelsCompiled()) return MlpKernel::kAvx512;
    if (internal::Avx2KernelsCompiled()) return MlpKernel::kAvx2;
    return MlpKernel::kEigen;
  }
  return kernel;
}

struct RowRange {
  int begin;
  int end;
};
RowRange ChunkRows(int batch, int chunks, int c) {
  const std::int64_t b = batch;
  return {static_cast<int>(b * c / chunks), static_cast<int>(b * (c + 1) / chunks)};
}

// wt (in x out, column-major) = the transpose of w (out x in, column-major), in 16 x 16 tiles.
void TransposeWeights(const float* w, int in, int out, float* wt) {
  constexpr int kTile = 16;
  for (int i0 = 0; i0 < in; i0 += kTile) {
    const int i1 = std::min(in, i0 + kTile);
    for (int o0 = 0; o0 < out; o0 += kTile) {
      const int o1 = std::min(out, o0 + kTile);
      for (int i = i0; i < i1; ++i) {
        for (int o = o0; o < o1; ++o) {
          wt[static_cast<std::ptrdiff_t>(o) * in + i] = w[static_cast<std::ptrdiff_t>(i) * out + o];
        }
      }
    }
  }
}

// FNV-1a over the bytes written or read, for the stream checksum.
class Checksum {
 public:
  void Add(const void* data, std::size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) {
      hash_ ^= bytes[i];
      hash_ *= 0x100000001b3ULL;
    }
  }
  std::uint64_t value() const { return hash_; }

 private:
  std::uint64_t hash_ = 0xcbf29ce484222325ULL;
};

class StreamWriter {
 public:
  explicit StreamWriter(std::ostream& out) : out_(out) {}
  template <typename T>
  void Put(const T& value) {
    PutBytes(&value, sizeof(T));
  }
  void PutBytes(const void* data, std::size_t size) {
    checksum_.Add(data, size);
    out_.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  std::uint64_t checksum() const { return checksum_.value(); }

 private:
  std::ostream& out_;
  Checksum checksum_;
};

class StreamReader {
 public:
  explicit StreamReader(std::istream& in) : in_(in) {}
  template <typename T>
  T Get(const char* what) {
    T value;
    GetBytes(&value, sizeof(T), what);
    return value;
  }
  void GetBytes(void* data, std::size_t size, const char* what) {
    in_.read(static_cast<char*>(data), static_cast<std::streamsize>(size));
    if (static_cast<std::size_t>(in_.gcount()) != size) {
      throw InputError("mlp stream",
                       std::string("end of stream in the ") + what + " at byte " +
                           std::to_string(position_ + in_.gcount()),
                       "a complete RLSF MLP stream");
    }
    checksum_.Add(data, size);
    position_ += size;
  }
  std::uint64_t checksum() const { return checksum_.value(); }

 private:
  std::istream& in_;
  Checksum checksum_;
  std::size_t position_ = 0;
};

std::string SizesText(const std::vector<int>& sizes) {
  std::string text;
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    if (i > 0) text += "-";
    text += std::to_string(sizes[i]);
  }
  return text;
}

}  // namespace

std::string ActivationName(Activation activation) {
  switch (activation) {
    case Activation::kRelu:
      return "relu";
    case Activation::kTanh:
      return "tanh";
    case Activation::kIdentity:
      return "identity";
  }
  return "unknown";
}

Activation ParseActivation(const std::string& name) {
  for (Activation activation : {Activation::kRelu, Activation::kTanh, Activation::kIdentity}) {
    if (name == ActivationName(activation)) return activation;
  }
  throw InputError("activation", name, "one of relu, tanh, identity");
}

bool MlpKernelAvailable(MlpKernel kernel) {
  switch (kernel) {
    case MlpKernel::kAvx512:
      return internal::Avx512KernelsCompiled();
    case MlpKernel::kAvx2:
      return internal::Avx2KernelsCompiled();
    case MlpKernel::kAuto:
    case MlpKernel::kEigen:
      break;
  }
  return true;
}

std::string MlpKernelName(MlpKernel kernel) {
  switch (ResolveKernel(kernel)) {
    case MlpKernel::kEigen:
      return "eigen";
    case MlpKernel::kAvx512:
      return "avx512";
    case MlpKernel::kAvx2:
      return "avx2";
    case MlpKernel::kAuto:
      break;
  }
  return "unknown";
}

// ---------------------------------------------------------------------------------------------
// MlpWorkspace

MlpWorkspace::MlpWorkspace() : MlpWorkspace(Options{}) {}

MlpWorkspace::MlpWorkspace(const Options& options)
    : num_threads_(options.num_threads > 0 ? options.num_threads
                                           : ThreadPool::DefaultThreadCount()),
      kernel_(ResolveKernel(options.kernel)) {
  RLSF_CHECK(options.num_threads >= 0) << "num_threads " << options.num_threads;
  RLSF_CHECK(MlpKernelAvailable(kernel_)) << MlpKernelName(kernel_) << " kernels not compiled in";
}

MlpWorkspace::~MlpWorkspace() = default;

void MlpWorkspace::ParallelFor(std::size_t n,
                               const std::function<void(std::size_t, std::size_t)>& fn) {
  if (num_threads_ == 1 || n < 2) {
    if (n > 0) fn(0, n);
    return;
  }
  pool().ParallelFor(n, fn);
}

ThreadPool& MlpWorkspace::pool() {
  if (pool_ == nullptr) pool_ = std::make_unique<ThreadPool>(num_threads_);
  return *pool_;
}

template <typename Chunk>
void MlpWorkspace::RunChunks(int threads, int count, Chunk& chunk) {
  if (threads == 1) {
    for (int c = 0; c < count; ++c) chunk(c);
    return;
  }
  pool_->ParallelForChunks(static_cast<std::size_t>(count),
                           [&chunk](std::size_t c) { chunk(static_cast<int>(c)); });
}

MlpWorkspace::MlpWorkspace(MlpWorkspace&&) noexcept = default;
MlpWorkspace& MlpWorkspace::operator=(MlpWorkspace&&) noexcept = default;

// ---------------------------------------------------------------------------------------------
// Mlp: architecture and parameters

Mlp::Mlp(const MlpSpec& spec) : hidden_activation_(spec.hidden_activation) {
  layer_sizes_.push_back(spec.input_size);
  layer_sizes_.insert(layer_sizes_.end(), spec.hidden_sizes.begin(), spec.hidden_sizes.end());
  layer_sizes_.push_back(spec.output_size);
  std::size_t offset = 0;
  if (num_layers() > kMaxLayers) {
    throw InputError("mlp layer count", std::to_string(num_layers()),
                     "at most " + std::to_string(kMaxLayers));
  }
  for (std::size_t i = 0; i < layer_sizes_.size(); ++i) {
    if (layer_sizes_[i] < 1 || static_cast<std::uint64_t>(layer_sizes_[i]) > kMaxWidth) {
      throw InputError("mlp layer " + std::to_string(i) + " width", std::to_string(layer_sizes_[i]),
                       "an integer in [1, " + std::to_string(kMaxWidth) + "]");
    }
  }
  for (int l = 0; l < num_layers(); ++l) {
    weight_offsets_.push_back(offset);
    offset += WeightCount(l) + static_cast<std::size_t>(layer_sizes_[l + 1]);
  }
  if (offset > kMaxParameters) {
    throw InputError("mlp parameter count", std::to_string(offset),
                     "at most " + std::to_string(kMaxParameters));
  }
  parameters_.assign(offset, 0.0f);
}

MlpSpec Mlp::spec() const {
  MlpSpec spec;
  spec.input_size = input_size();
  spec.output_size = output_size();
  if (layer_sizes_.size() > 2) {
    spec.hidden_sizes.assign(layer_sizes_.begin() + 1, layer_sizes_.end() - 1);
  }
  spec.hidden_activation = hidden_activation_;
  return spec;
}

std::string Mlp::Describe() const {
  return SizesText(layer_sizes_) + " " + ActivationName(hidden_activation_);
}

bool Mlp::SameArchitecture(const Mlp& other) const {
  return layer_sizes_ == other.layer_sizes_ && hidden_activation_ == other.hidden_activation_;
}

float Mlp::weight(int layer, int input, int output) const {
  RLSF_CHECK(layer >= 0 && layer < num_layers()) << "layer " << layer;
  RLSF_CHECK(input >= 0 && input < layer_sizes_[layer]) << "input " << input;
  RLSF_CHECK(output >= 0 && output < layer_sizes_[layer + 1]) << "output " << output;
  return parameters_[weight_offset(layer) +
                     static_cast<std::size_t>(input) * layer_sizes_[layer + 1] + output];
}

float Mlp::bias(int layer, int output) const {
  RLSF_CHECK(layer >= 0 && layer < num_layers()) << "layer " << layer;
  RLSF_CHECK(output >= 0 && output < layer_sizes_[layer + 1]) << "output " << output;
  return parameters_[bias_offset(layer) + output];
}

void Mlp::GetParameters(std::span<double> parameters) const {
  RLSF_CHECK(parameters.size() == parameters_.size())
      << parameters.size() << " != " << parameters_.size();
  std::copy(parameters_.begin(), parameters_.end(), parameters.begin());
}

void Mlp::SetParameters(std::span<const double> parameters) {
  RLSF_CHECK(parameters.size() == parameters_.size())
      << parameters.size() << " != " << parameters_.size();
  std::transform(parameters.begin(), parameters.end(), parameters_.begin(),
                 [](double value) { return static_cast<float>(value); });
}

void Mlp::SetParameters(std::span<const float> parameters) {
  RLSF_CHECK(parameters.size() == parameters_.size())
      << parameters.size() << " != " << parameters_.size();
  std::copy(parameters.begin(), parameters.end(), parameters_.begin());
}

void Mlp::Initialize(const MlpInitOptions& options, Rng* rng) {
  RLSF_CHECK(rng != nullptr);
  // Draws in the order of the flat layout, layer by layer, so a seed fixes the network.
  for (int l = 0; l < num_layers(); ++l) {
    const int in = layer_sizes_[l];
    const int out = layer_sizes_[l + 1];
    const double gain = l + 1 == num_layers() ? options.output_gain : options.hidden_gain;
    float* weights = parameters_.data() + weight_offset(l);  // (in x out) row-major
    switch (options.weight_init) {
      case WeightInit::kXavierUniform:
      case WeightInit::kHeUniform: {
        const double fan = options.weight_init == WeightInit::kXavierUniform ? in + out : in;
        const double bound = gain * std::sqrt(6.0 / fan);
        for (std::size_t i = 0; i < WeightCount(l); ++i) {
          weights[i] = static_cast<float>(rng->Uniform(-bound, bound));
        }
        break;
      }
      case WeightInit::kOrthogonal: {
        // As torch.nn.init.orthogonal_: QR of a Gaussian (max x min) matrix, signs fixed by
        // R's diagonal, transposed back when the layer is wider than tall.
        Eigen::MatrixXd w(out, in);  // W (out x in)
        for (int i = 0; i < in; ++i) {
          for (int o = 0; o < out; ++o) w(o, i) = rng->Normal();
        }
        const bool transpose = out < in;
        const Eigen::MatrixXd tall = transpose ? Eigen::MatrixXd(w.transpose()) : w;
        Eigen::HouseholderQR<Eigen::MatrixXd> qr(tall);
        Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(tall.rows(), tall.cols());
        const Eigen::MatrixXd r = qr.matrixQR().topRows(tall.cols()).triangularView<Eigen::Upper>();
        for (Eigen::Index c = 0; c < q.cols(); ++c) {
          if (r(c, c) < 0) q.col(c) *= -1.0;
        }
        const Eigen::MatrixXd result = transpose ? Eigen::MatrixXd(q.transpose()) : q;
        for (int i = 0; i < in; ++i) {
          for (int o = 0; o < out; ++o) {
            weights[static_cast<std::size_t>(i) * out + o] =
                static_cast<float>(gain * result(o, i));
          }
        }
        break;
      }
    }
    std::fill_n(parameters_.data() + bias_offset(l), out, static_cast<float>(options.bias));
  }
}

double Mlp::ForwardFlops(int batch) const {
  double multiply_adds = 0;
  for (int l = 0; l < num_layers(); ++l) multiply_adds += static_cast<double>(WeightCount(l));
  return 2.0 * batch * multiply_adds;
}

double Mlp::BackwardFlops(int batch, bool input_gradient) const {
  double multiply_adds = 0;
  for (int l = 0; l < num_layers(); ++l) {
    const double count = static_cast<double>(WeightCount(l));
    multiply_adds += count;                               // dW
    if (l > 0 || input_gradient) multiply_adds += count;  // dA
  }
  return 2.0 * batch * multiply_adds;
}

// ---------------------------------------------------------------------------------------------
// Forward and Backward

int Mlp::RowsPerBlock() const {
  std::ptrdiff_t widest = 1;
  for (int size : layer_sizes_) widest = std::max(widest, PaddedRows(size));
  return static_cast<int>(std::clamp<std::ptrdiff_t>(kBlockFloats / widest, 16, 4096));
}

void Mlp::ReserveChunks(int threads, int chunks, std::size_t rows_per_chunk,
                        MlpWorkspace* workspace) const {
  if (threads > 1) workspace->pool();
  while (static_cast<int>(workspace->buffers_.size()) < chunks) {
    workspace->buffers_.push_back(std::make_unique<internal::MlpThreadBuffers>());
  }
  std::ptrdiff_t activation_rows = 0;
  std::ptrdiff_t widest_hidden = 0;
  for (int l = 1; l < num_layers(); ++l) {
    activation_rows += PaddedRows(layer_sizes_[l]);
    widest_hidden = std::max(widest_hidden, PaddedRows(layer_sizes_[l]));
  }
  const std::size_t block_rows = std::min<std::size_t>(rows_per_chunk, RowsPerBlock());
  for (int c = 0; c < chunks; ++c) {
    internal::MlpThreadBuffers& buffers = *workspace->buffers_[c];
    buffers.activations.Reserve(std::max<std::size_t>(1, activation_rows * rows_per_chunk));
    buffers.gradients.Reserve(std::max<std::size_t>(1, 2 * widest_hidden * block_rows));
  }
}

void Mlp::PrepareWorkspace(int batch, MlpWorkspace* workspace) const {
  const int chunks = ChunksOf(batch);
  const int threads = std::min(chunks, workspace->num_threads_);
  ReserveChunks(threads, chunks, static_cast<std::size_t>((batch + chunks - 1) / chunks),
                workspace);
  workspace->forward_network_ = this;
  workspace->forward_batch_ = batch;
  workspace->forward_threads_ = threads;
  workspace->forward_chunks_ = chunks;
}

void Mlp::ReserveWorkspace(int max_batch, MlpWorkspace* workspace) const {
  RLSF_CHECK(workspace != nullptr);
  RLSF_CHECK(max_batch >= 0) << "max_batch " << max_batch;
  if (num_layers() < 1 || max_batch == 0) return;
  // Every batch up to max_batch splits into at most ChunksOf(max_batch) chunks (ChunksOf grows
  // with the batch); the longest chunk is that of a batch at the top of one of ChunksOf's steps, or
  // of max_batch itself.
  const int chunks = ChunksOf(max_batch);
  const int threads = std::min(chunks, workspace->num_threads_);
  std::size_t rows = 0;
  for (const int top : {2 * kMinRowsPerThread - 1, 4 * kMinRowsPerChunk - 1,
                        6 * kMinRowsPerChunk - 1, 8 * kMinRowsPerChunk - 1, max_batch}) {
    const int batch = std::min(top, max_batch);
    if (batch < 1) continue;
    rows =
        std::max(rows, static_cast<std::size_t>((batch + ChunksOf(batch) - 1) / ChunksOf(batch)));
  }
  ReserveChunks(threads, chunks, rows, workspace);
  for (int c = 0; c < chunks && chunks > 1; ++c) {
    workspace->buffers_[c]->parameter_gradient.Reserve(num_parameters());
  }
  if (workspace->packed_transposed_weights_.size() < parameters_.size()) {
    workspace->packed_transposed_weights_.resize(parameters_.size());
  }
  workspace->forward_network_ = nullptr;  // a Backward still needs its Forward
}

void Mlp::Forward(const float* input, int batch, MlpWorkspace* workspace, float* output) const {
  RLSF_CHECK(workspace != nullptr);
  RLSF_CHECK(num_layers() >= 1) << "an empty network";
  RLSF_CHECK(batch >= 0) << "batch " << batch;
  PrepareWorkspace(batch, workspace);
  if (batch == 0) return;
  RLSF_CHECK(input != nullptr && output != nullptr);
  const int threads = workspace->forward_threads_;
  const int chunks = workspace->forward_chunks_;
  const MlpKernel kernel = workspace->kernel_;
  const int block = RowsPerBlock();
  auto run_rows = [&](int c) {
    const RowRange rows = ChunkRows(batch, chunks, c);
    const std::ptrdiff_t chunk_rows = rows.end - rows.begin;
    // Block by block through all the layers, so that a layer reads its input from L2.
    for (int start = rows.begin; start < rows.end; start += block) {
      const int n = std::min(block, rows.end - start);
      const std::ptrdiff_t column = start - rows.begin;
      float* region = workspace->buffers_[c]->activations.data();
      const float* x = input + static_cast<std::ptrdiff_t>(start) * input_size();
      std::ptrdiff_t ldx = input_size();
      for (int l = 0; l < num_layers(); ++l) {
        const int in = layer_sizes_[l];
        const int out = layer_sizes_[l + 1];
        const bool last = l + 1 == num_layers();
        const std::ptrdiff_t ldz = last ? out : PaddedRows(out);
        float* z = last ? output + static_cast<std::ptrdiff_t>(start) * out : region + column * ldz;
        const Activation activation = last ? Activation::kIdentity : hidden_activation_;
        const float* w = parameters_.data() + weight_offset(l);
        const float* b = parameters_.data() + bias_offset(l);
        if (kernel == MlpKernel::kAvx512) {
          internal::ForwardLayerAvx512(w, b, in, out, x, ldx, n, z, ldz, activation);
        } else if (kernel == MlpKernel::kAvx2) {
          internal::ForwardLayerAvx2(w, b, in, out, x, ldx, n, z, ldz, activation);
        } else {
          internal::ForwardLayerEigen(w, b, in, out, x, ldx, n, z, ldz, activation);
        }
        x = z;
        ldx = ldz;
        region += ldz * chunk_rows;
      }
    }
  };
  workspace->RunChunks(threads, chunks, run_rows);
}

void Mlp::Backward(const float* input, const float* output_gradient, int batch,
                   MlpWorkspace* workspace, float* parameter_gradient, GradientMode mode,
                   float* input_gradient) const {
  RLSF_CHECK(workspace != nullptr);
  RLSF_CHECK(workspace->forward_network_ == this && workspace->forward_batch_ == batch)
      << "Backward needs the workspace of a Forward on this network with batch " << batch;
  RLSF_CHECK(parameter_gradient != nullptr);
  const int threads = workspace->forward_threads_;
  const int chunks = workspace->forward_chunks_;
  const MlpKernel kernel = workspace->kernel_;
  const bool simd = kernel == MlpKernel::kAvx512 || kernel == MlpKernel::kAvx2;
  if (batch == 0) {
    if (mode == GradientMode::kOverwrite) {
      std::fill_n(parameter_gradient, num_parameters(), 0.0f);
    }
    return;
  }
  RLSF_CHECK(input != nullptr && output_gradient != nullptr);

  // The SIMD kernels' InputGrad reads W^T with its rows contiguous: transpose each layer once a
  // call.
  if (simd) {
    workspace->packed_transposed_weights_.resize(parameters_.size());
    for (int l = input_gradient != nullptr ? 0 : 1; l < num_layers(); ++l) {
      TransposeWeights(parameters_.data() + weight_offset(l), layer_sizes_[l], layer_sizes_[l + 1],
                       workspace->packed_transposed_weights_.data() + weight_offset(l));
    }
  }
  if (chunks > 1) {
    for (int c = 0; c < chunks; ++c) {
      workspace->buffers_[c]->parameter_gradient.Reserve(num_parameters());
    }
  }

  const int block = RowsPerBlock();
  auto run_rows = [&](int c) {
    const RowRange rows = ChunkRows(batch, chunks, c);
    const std::ptrdiff_t chunk_rows = rows.end - rows.begin;
    internal::MlpThreadBuffers& buffers = *workspace->buffers_[c];
    float* gradient = chunks == 1 ? parameter_gradient : buffers.parameter_gradient.data();
    // Where each hidden layer's activations start in this chunk's buffer.
    std::ptrdiff_t activation_offsets[kMaxLayers];
    std::ptrdiff_t offset = 0;
    std::ptrdiff_t widest_hidden = 0;
    for (int l = 1; l < num_layers(); ++l) {
      activation_offsets[l] = offset;
      offset += PaddedRows(layer_sizes_[l]) * chunk_rows;
      widest_hidden = std::max(widest_hidden, PaddedRows(layer_sizes_[l]));
    }
    float* gradient_buffers[2] = {
        buffers.gradients.data(),
        buffers.gradients.data() + widest_hidden * std::min<std::ptrdiff_t>(block, chunk_rows)};
    for (int start = rows.begin; start < rows.end; start += block) {
      const int n = std::min(block, rows.end - start);
      const std::ptrdiff_t column = start - rows.begin;
      const bool accumulate =
          start > rows.begin || (chunks == 1 && mode == GradientMode::kAccumulate);
      const float* dz = output_gradient + static_cast<std::ptrdiff_t>(start) * output_size();
      std::ptrdiff_t lddz = output_size();
      for (int l = num_layers() - 1; l >= 0; --l) {
        const int in = layer_sizes_[l];
        const int out = layer_sizes_[l + 1];
        const std::ptrdiff_t ldx = l == 0 ? in : PaddedRows(in);
        const float* x = l == 0 ? input + static_cast<std::ptrdiff_t>(start) * in
                                : buffers.activations.data() + activation_offsets[l] + column * ldx;
        float* dw = gradient + weight_offset(l);
        float* db = gradient + bias_offset(l);
        if (kernel == MlpKernel::kAvx512) {
          internal::WeightGradAvx512(dz, lddz, x, ldx, in, out, n, dw, db, accumulate);
        } else if (kernel == MlpKernel::kAvx2) {
          internal::WeightGradAvx2(dz, lddz, x, ldx, in, out, n, dw, db, accumulate);
        } else {
          internal::WeightGradEigen(dz, lddz, x, ldx, in, out, n, dw, db, accumulate);
        }
        if (l == 0 && input_gradient == nullptr) break;
        float* da = l == 0 ? input_gradient + static_cast<std::ptrdiff_t>(start) * in
                           : gradient_buffers[l % 2];
        const std::ptrdiff_t ldda = l == 0 ? in : PaddedRows(in);
        const float* a = l == 0 ? nullptr : x;
        const Activation activation = l == 0 ? Activation::kIdentity : hidden_activation_;
        if (simd) {
          const float* wt = workspace->packed_transposed_weights_.data() + weight_offset(l);
          if (kernel == MlpKernel::kAvx512) {
            internal::InputGradAvx512(wt, in, out, dz, lddz, n, a, ldx, activation, da, ldda);
          } else {
            internal::InputGradAvx2(wt, in, out, dz, lddz, n, a, ldx, activation, da, ldda);
          }
        } else {
          const float* w = parameters_.data() + weight_offset(l);
          internal::InputGradEigen(w, in, out, dz, lddz, n, a, ldx, activation, da, ldda);
        }
        dz = da;
        lddz = ldda;
      }
    }
  };
  workspace->RunChunks(threads, chunks, run_rows);
  if (chunks == 1) return;
  // Sum the chunks' gradients in a fixed order, in ranges of the parameters.
  const std::size_t count = num_parameters();
  auto reduce = [&](int range) {
    const std::size_t begin = count * range / chunks;
    const std::size_t end = count * (range + 1) / chunks;
    for (std::size_t p = begin; p < end; ++p) {
      float sum = workspace->buffers_[0]->parameter_gradient.data()[p];
      for (int c = 1; c < chunks; ++c) sum += workspace->buffers_[c]->parameter_gradient.data()[p];
      parameter_gradient[p] = mode == GradientMode::kAccumulate ? parameter_gradient[p] + sum : sum;
    }
  };
  workspace->RunChunks(threads, chunks, reduce);
}

// ---------------------------------------------------------------------------------------------
// Serialisation: tag, version, activation, layer count, widths, parameter count, parameters,
// checksum (FNV-1a of everything before it).

void Mlp::Write(std::ostream& out) const {
  StreamWriter writer(out);
  writer.PutBytes(kFormatTag, sizeof(kFormatTag));
  writer.Put<std::uint32_t>(kFormatVersion);
  writer.Put<std::uint32_t>(static_cast<std::uint32_t>(hidden_activation_));
  writer.Put<std::uint32_t>(static_cast<std::uint32_t>(layer_sizes_.size()));
  for (int size : layer_sizes_) writer.Put<std::uint32_t>(static_cast<std::uint32_t>(size));
  writer.Put<std::uint64_t>(parameters_.size());
  writer.PutBytes(parameters_.data(), parameters_.size() * sizeof(float));
  const std::uint64_t checksum = writer.checksum();
  out.write(reinterpret_cast<const char*>(&checksum), sizeof(checksum));
  if (!out) throw InputError("mlp stream", "a failed write", "a writable stream");
}

Mlp Mlp::Read(std::istream& in) {
  StreamReader reader(in);
  char tag[sizeof(kFormatTag)];
  reader.GetBytes(tag, sizeof(tag), "format tag");
  if (std::memcmp(tag, kFormatTag, sizeof(tag)) != 0) {
    throw InputError("mlp stream", "a stream without the format tag", "one written by Mlp::Write");
  }
  const auto version = reader.Get<std::uint32_t>("version");
  if (version != kFormatVersion) {
    throw InputError("mlp stream version", std::to_string(version), std::to_string(kFormatVersion));
  }
  const auto activation = reader.Get<std::uint32_t>("activation");
  if (activation > static_cast<std::uint32_t>(Activation::kIdentity)) {
    throw InputError("mlp stream activation", std::to_string(activation), "0, 1 or 2");
  }
  const auto size_count = reader.Get<std::uint32_t>("layer count");
  if (size_count < 2 || size_count > kMaxLayers + 1u) {
    throw InputError("mlp stream layer count", std::to_string(size_count),
                     "an integer in [2, " + std::to_string(kMaxLayers + 1) + "]");
  }
  std::vector<int> sizes;
  for (std::uint32_t i = 0; i < size_count; ++i) {
    const auto size = reader.Get<std::uint32_t>("layer widths");
    if (size < 1 || size > kMaxWidth) {
      throw InputError("mlp stream layer " + std::to_string(i) + " width", std::to_string(size),
                       "an integer in [1, " + std::to_string(kMaxWidth) + "]");
    }
    sizes.push_back(static_cast<int>(size));
  }
  std::uint64_t expected_count = 0;
  for (std::size_t i = 0; i + 1 < sizes.size(); ++i) {
    expected_count += static_cast<std::uint64_t>(sizes[i]) * sizes[i + 1] + sizes[i + 1];
  }
  const auto count = reader.Get<std::uint64_t>("parameter count");
  if (count != expected_count || count > kMaxParameters) {
    throw InputError("mlp stream parameter count", std::to_string(count),
                     std::to_string(expected_count) + " for " + SizesText(sizes) + ", at most " +
                         std::to_string(kMaxParameters));
  }
  MlpSpec spec;
  spec.input_size = sizes.front();
  spec.hidden_sizes.assign(sizes.begin() + 1, sizes.end() - 1);
  spec.output_size = sizes.back();
  spec.hidden_activation = static_cast<Activation>(activation);
  // Read a block at a time before the network is made, so that memory grows with what the stream
  // holds: a corrupt width is a truncated stream, not an allocation of up to 4 GiB.
  std::vector<float> parameters;
  constexpr std::uint64_t kBlock = std::uint64_t{1} << 18;  // floats: 1 MiB
  for (std::uint64_t done = 0; done < count;) {
    const std::uint64_t n = std::min(count - done, kBlock);
    parameters.resize(static_cast<std::size_t>(done + n));
    reader.GetBytes(parameters.data() + done, n * sizeof(float), "parameters");
    done += n;
  }
  Mlp network(spec);
  RLSF_CHECK(network.parameters_.size() == parameters.size());
  network.parameters_ = std::move(parameters);
  const std::uint64_t expected = reader.checksum();
  std::uint64_t checksum = 0;
  in.read(reinterpret_cast<char*>(&checksum), sizeof(checksum));
  if (in.gcount() != sizeof(checksum)) {
    throw InputError("mlp stream", "end of stream in the checksum", "a complete RLSF MLP stream");
  }
  if (checksum != expected) {
    throw InputError("mlp stream checksum", std::to_string(checksum),
                     std::to_string(expected) + " (the stream is corrupt)");
  }
  return network;
}

void Mlp::ReadParameters(std::istream& in) {
  Mlp stored = Read(in);
  if (!SameArchitecture(stored)) {
    throw InputError("mlp stream architecture", stored.Describe(), Describe());
  }
  parameters_ = std::move(stored.parameters_);
}

}  // namespace rlsf
