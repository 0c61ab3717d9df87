#pragma once
// The network of core/mlp.h (same flat parameter layout, ReLU hidden layers, linear output) run
// the way the deep-learning frameworks run it: one library GEMM per layer product on the whole
// batch, threads inside the GEMM. Only for comparing GEMM providers with the library's kernels.

#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace rlsf::bench {

// Gemm::Run(trans_a, trans_b, m, n, k, a, lda, b, ldb, c, ldc): C = op(A) op(B), column-major.
template <typename Gemm>
class ReferenceMlp {
 public:
  ReferenceMlp(std::vector<int> sizes, int max_batch) : sizes_(std::move(sizes)) {
    for (std::size_t l = 1; l + 1 < sizes_.size(); ++l) {
      activations_.emplace_back(sizes_[l], max_batch);
    }
    int widest = 1;
    for (int size : sizes_) widest = std::max(widest, size);
    gradients_[0].resize(widest, max_batch);
    gradients_[1].resize(widest, max_batch);
    offsets_.push_back(0);
    for (std::size_t l = 0; l + 1 < sizes_.size(); ++l) {
      offsets_.push_back(offsets_.back() + static_cast<std::size_t>(sizes_[l]) * sizes_[l + 1] +
                         sizes_[l + 1]);
    }
  }

  // y (batch x out, row-major) from x (batch x in, row-major).
  void Forward(const float* parameters, const float* x, int batch, float* y) {
    const float* input = x;
    for (std::size_t l = 0; l + 1 < sizes_.size(); ++l) {
      const int in = sizes_[l], out = sizes_[l + 1];
      const bool last = l + 2 == sizes_.size();
      float* z = last ? y : activations_[l].data();
      const float* w = parameters + offsets_[l];
      Gemm::Run(false, false, out, batch, in, w, out, input, in, z, out);
      Eigen::Map<Eigen::MatrixXf> zm(z, out, batch);
      zm.colwise() +=
          Eigen::Map<const Eigen::VectorXf>(w + static_cast<std::size_t>(in) * out, out);
      if (!last) zm = zm.cwiseMax(0.0f);
      input = z;
    }
  }

  // Overwrites the parameter gradient; no input gradient.
  void Backward(const float* parameters, const float* x, const float* dy, int batch,
                float* gradient) {
    const float* dz = dy;
    for (int l = static_cast<int>(sizes_.size()) - 2; l >= 0; --l) {
      const int in = sizes_[l], out = sizes_[l + 1];
      const float* input = l == 0 ? x : activations_[l - 1].data();
      float* dw = gradient + offsets_[l];
      Gemm::Run(false, true, out, in, batch, dz, out, input, in, dw, out);
      Eigen::Map<Eigen::VectorXf>(dw + static_cast<std::size_t>(in) * out, out) =
          Eigen::Map<const Eigen::MatrixXf>(dz, out, batch).rowwise().sum();
      if (l == 0) break;
      float* da = gradients_[l % 2].data();
      Gemm::Run(true, false, in, batch, out, parameters + offsets_[l], out, dz, out, da, in);
      Eigen::Map<Eigen::MatrixXf> dam(da, in, batch);
      const Eigen::Map<const Eigen::MatrixXf> am(input, in, batch);
      dam = (am.array() > 0.0f).select(dam, 0.0f);
      dz = da;
    }
  }

 private:
  std::vector<int> sizes_;
  std::vector<std::size_t> offsets_;
  std::vector<Eigen::MatrixXf> activations_;
  Eigen::MatrixXf gradients_[2];
};

// Eigen's own products (parallel with OpenMP only in a translation unit built with -fopenmp).
struct EigenGemm {
  static void Run(bool trans_a, bool trans_b, int m, int n, int k, const float* a, int lda,
                  const float* b, int ldb, float* c, int ldc) {
    using Map = Eigen::Map<const Eigen::MatrixXf, 0, Eigen::OuterStride<>>;
    Eigen::Map<Eigen::MatrixXf, 0, Eigen::OuterStride<>> cm(c, m, n, Eigen::OuterStride<>(ldc));
    const Map am(a, trans_a ? k : m, trans_a ? m : k, Eigen::OuterStride<>(lda));
    const Map bm(b, trans_b ? n : k, trans_b ? k : n, Eigen::OuterStride<>(ldb));
    if (!trans_a && !trans_b) cm.noalias() = am * bm;
    if (!trans_a && trans_b) cm.noalias() = am * bm.transpose();
    if (trans_a && !trans_b) cm.noalias() = am.transpose() * bm;
    if (trans_a && trans_b) cm.noalias() = am.transpose() * bm.transpose();
  }
};

}  // namespace rlsf::bench
