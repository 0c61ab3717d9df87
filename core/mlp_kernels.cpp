// The matrix kernels of the network core (core/mlp_kernels.h): packed GEMM for the forward and
// backward products, each with an AVX-512, an AVX2/FMA and a portable path, and the fused
// bias/activation passes. One concept, longer than 700 lines: the three instruction-set paths of
// each product must stay side by side so that a change to one is made to the others (they are
// checked against each other and against Eigen in tests/core/mlp_test.cpp).
#include "core/mlp_kernels.h"

#include <Eigen/Core>
#include <algorithm>

#include "core/check.h"

#if defined(__AVX512F__) || (defined(__AVX2__) && defined(__FMA__))
#include <immintrin.h>
#endif

namespace rlsf::internal {
namespace {

using MatrixMap = Eigen::Map<Eigen::MatrixXf, 0, Eigen::OuterStride<>>;
using ConstMatrixMap = Eigen::Map<const Eigen::MatrixXf, 0, Eigen::OuterStride<>>;

#if defined(__AVX512F__) || (defined(__AVX2__) && defined(__FMA__))
// Shared by the SIMD kernel sets. Layers with few outputs (the output layer of a critic or an
// actor mean) would fill 1 or 2 of a vector's lanes in the tiles; they run as dot products along
// the inputs instead, or (the weight gradient) as the transposed product dW^T (in x out) = X dZ^T.
constexpr int kSmallOutputs = 4;
constexpr int kSmallOutputsMaxInputs = 1024;

inline bool UseSmallOutputKernels(int in, int out, int lanes) {
  return out <= kSmallOutputs && in >= lanes && in <= kSmallOutputsMaxInputs;
}

// WeightGrad of an empty batch: zero gradients when overwriting, nothing when accumulating.
// Returns whether the batch was empty.
inline bool EmptyBatchWeightGrad(int in, int out, int n, float* dw, float* db, bool accumulate) {
  if (n != 0) return false;
  if (!accumulate) {
    std::fill(dw, dw + static_cast<std::ptrdiff_t>(in) * out, 0.0f);
    std::fill(db, db + out, 0.0f);
  }
  return true;
}
#endif

}  // namespace

void ApplyTanh(float* values, std::ptrdiff_t count) {
  Eigen::Map<Eigen::ArrayXf> array(values, count);
  array = array.tanh();
}

// ---------------------------------------------------------------------------------------------
// Eigen.

void ForwardLayerEigen(const float* w, const float* b, int in, int out, const float* x,
                       std::ptrdiff_t ldx, int n, float* z, std::ptrdiff_t ldz,
                       Activation activation) {
  const ConstMatrixMap weights(w, out, in, Eigen::OuterStride<>(out));
  const ConstMatrixMap inputs(x, in, n, Eigen::OuterStride<>(ldx));
  MatrixMap outputs(z, out, n, Eigen::OuterStride<>(ldz));
  const Eigen::Map<const Eigen::VectorXf> biases(b, out);
  outputs.noalias() = weights * inputs;
  outputs.colwise() += biases;
  switch (activation) {
    case Activation::kRelu:
      outputs = outputs.cwiseMax(0.0f);
      break;
    case Activation::kTanh:
      outputs = outputs.array().tanh().matrix();
      break;
    case Activation::kIdentity:
      break;
  }
}

void InputGradEigen(const float* w, int in, int out, const float* dz, std::ptrdiff_t lddz, int n,
                    const float* a, std::ptrdiff_t lda, Activation activation, float* da,
                    std::ptrdiff_t ldda) {
  const ConstMatrixMap weights(w, out, in, Eigen::OuterStride<>(out));
  const ConstMatrixMap output_gradient(dz, out, n, Eigen::OuterStride<>(lddz));
  MatrixMap input_gradient(da, in, n, Eigen::OuterStride<>(ldda));
  input_gradient.noalias() = weights.transpose() * output_gradient;
  if (a == nullptr || activation == Activation::kIdentity) return;
  const ConstMatrixMap activations(a, in, n, Eigen::OuterStride<>(lda));
  if (activation == Activation::kRelu) {
    input_gradient = (activations.array() > 0.0f).select(input_gradient, 0.0f);
  } else {
    input_gradient.array() *= 1.0f - activations.array().square();
  }
}

void WeightGradEigen(const float* dz, std::ptrdiff_t lddz, const float* x, std::ptrdiff_t ldx,
                     int in, int out, int n, float* dw, float* db, bool accumulate) {
  const ConstMatrixMap output_gradient(dz, out, n, Eigen::OuterStride<>(lddz));
  const ConstMatrixMap inputs(x, in, n, Eigen::OuterStride<>(ldx));
  MatrixMap weight_gradient(dw, out, in, Eigen::OuterStride<>(out));
  Eigen::Map<Eigen::VectorXf> bias_gradient(db, out);
  if (accumulate) {
    weight_gradient.noalias() += output_gradient * inputs.transpose();
  } else {
    weight_gradient.noalias() = output_gradient * inputs.transpose();
    bias_gradient.setZero();
  }
  // Column by column, not rowwise().sum(): Eigen's reductions peel to the first aligned element,
  // so their order (and the float result) would depend on where the caller's buffer starts, and
  // a run resumed from a checkpoint would no longer repeat the original bit for bit.
  for (int j = 0; j < n; ++j) bias_gradient += output_gradient.col(j);
}

// ---------------------------------------------------------------------------------------------
// AVX-512. Every product is C (m x n) = A (m x k) B (k x n) with A column-major (the rows of a
// column contiguous: 16 a vector register) and B addressed as b[kk * b_k + j * b_j], so that the
// three layer products need no transposed copies except W^T for InputGrad. A tile of up to 4
// vectors (64 rows) by 6 columns keeps 24 accumulators in registers; per step of k it loads 4
// vectors of A, broadcasts 6 values of B and issues 24 FMAs.

#if defined(__AVX512F__)

bool Avx512KernelsCompiled() { return true; }

namespace {

constexpr int kTileRowVectors = 4;
constexpr int kTileRows = 16 * kTileRowVectors;
constexpr int kTileColumns = 6;
// Columns of a WeightGrad block: its dZ and X blocks (out x kc, in x kc) stay in L2.
constexpr int kWeightGradBlock = 256;

inline __mmask16 TailMask(int rows) {
  return rows >= 16 ? static_cast<__mmask16>(0xFFFF) : static_cast<__mmask16>((1u << rows) - 1u);
}

template <int R, int N>
__attribute__((always_inline)) inline void MultiplyTile(int k, const float* a, std::ptrdiff_t lda,
                                                        const float* b, std::ptrdiff_t b_k,
                                                        std::ptrdiff_t b_j, __mmask16 tail,
                                                        __m512 (&acc)[R][N]) {
#pragma GCC unroll 8
  for (int r = 0; r < R; ++r) {
#pragma GCC unroll 8
    for (int j = 0; j < N; ++j) acc[r][j] = _mm512_setzero_ps();
  }
  for (int kk = 0; kk < k; ++kk) {
    __m512 av[R];
#pragma GCC unroll 8
    for (int r = 0; r < R - 1; ++r) av[r] = _mm512_loadu_ps(a + 16 * r);
    av[R - 1] = _mm512_maskz_loadu_ps(tail, a + 16 * (R - 1));
#pragma GCC unroll 8
    for (int j = 0; j < N; ++j) {
      const __m512 bv = _mm512_set1_ps(b[j * b_j]);
#pragma GCC unroll 8
      for (int r = 0; r < R; ++r) acc[r][j] = _mm512_fmadd_ps(av[r], bv, acc[r][j]);
    }
    a += lda;
    b += b_k;
  }
}

// Calls body.operator()<R, N>() for R in 1..4 row vectors and N in 1..6 columns.
template <int R, typename Body>
inline void DispatchColumns(int columns, Body& body) {
  switch (columns) {
    case 1:
      body.template operator()<R, 1>();
      break;
    case 2:
      body.template operator()<R, 2>();
      break;
    case 3:
      body.template operator()<R, 3>();
      break;
    case 4:
      body.template operator()<R, 4>();
      break;
    case 5:
      body.template operator()<R, 5>();
      break;
    default:
      body.template operator()<R, 6>();
      break;
  }
}

template <typename Body>
inline void DispatchTile(int row_vectors, int columns, Body& body) {
  switch (row_vectors) {
    case 1:
      DispatchColumns<1>(columns, body);
      break;
    case 2:
      DispatchColumns<2>(columns, body);
      break;
    case 3:
      DispatchColumns<3>(columns, body);
      break;
    default:
      DispatchColumns<4>(columns, body);
      break;
  }
}

inline __mmask16 StoreMask(int r, int row_vectors, __mmask16 tail) {
  return r == row_vectors - 1 ? tail : static_cast<__mmask16>(0xFFFF);
}

// r[c] = the sum of the 16 lanes of v[c], for c in [0, 16).
inline __m512 ReduceSixteen(const __m512 (&v)[16]) {
  __m512 pairs[8];
#pragma GCC unroll 8
  for (int i = 0; i < 8; ++i) {
    pairs[i] = _mm512_add_ps(_mm512_unpacklo_ps(v[2 * i], v[2 * i + 1]),
                             _mm512_unpackhi_ps(v[2 * i], v[2 * i + 1]));
  }
  __m512 quads[4];  // quads[i], 128-bit block L: the block-L sums of v[4i + p] at position p
#pragma GCC unroll 4
  for (int i = 0; i < 4; ++i) {
    const __m512d a = _mm512_castps_pd(pairs[2 * i]);
    const __m512d b = _mm512_castps_pd(pairs[2 * i + 1]);
    quads[i] = _mm512_add_ps(_mm512_castpd_ps(_mm512_unpacklo_pd(a, b)),
                             _mm512_castpd_ps(_mm512_unpackhi_pd(a, b)));
  }
  const __m512 u01 = _mm512_add_ps(_mm512_shuffle_f32x4(quads[0], quads[1], 0x88),
                                   _mm512_shuffle_f32x4(quads[0], quads[1], 0xDD));
  const __m512 u23 = _mm512_add_ps(_mm512_shuffle_f32x4(quads[2], quads[3], 0x88),
                                   _mm512_shuffle_f32x4(quads[2], quads[3], 0xDD));
  return _mm512_add_ps(_mm512_shuffle_f32x4(u01, u23, 0x88), _mm512_shuffle_f32x4(u01, u23, 0xDD));
}

inline __m512 Activate(__m512 v, Activation activation) {
  if (activation == Activation::kRelu) return _mm512_max_ps(v, _mm512_setzero_ps());
  if (activation == Activation::kTanh) return Eigen::internal::ptanh<Eigen::internal::Packet16f>(v);
  return v;
}

// Z (out x n) = act(W X + b) for out <= kSmallOutputs: 16 columns at a time, one dot product of
// length `in` each, reduced together. (Loops over the 16 columns have a constant trip count, so
// that the partial sums stay in registers; missing columns load nothing.)
void ForwardSmallOutputs(const float* w, const float* b, int in, int out, const float* x,
                         std::ptrdiff_t ldx, int n, float* z, std::ptrdiff_t ldz,
                         Activation activation) {
  float rows[kSmallOutputs * kSmallOutputsMaxInputs];  // W's rows (contiguous along the inputs)
  for (int i = 0; i < in; ++i) {
    for (int o = 0; o < out; ++o) rows[o * in + i] = w[static_cast<std::ptrdiff_t>(i) * out + o];
  }
  const __mmask16 tail = TailMask(in - 16 * ((in - 1) / 16));
  for (int j0 = 0; j0 < n; j0 += 16) {
    const int columns = std::min(16, n - j0);
    // The last block's missing columns read column j0 again (with a zero mask, nothing).
    const float* column[16];
#pragma GCC unroll 16
    for (int c = 0; c < 16; ++c) column[c] = x + (j0 + std::min(c, columns - 1)) * ldx;
    for (int o = 0; o < out; ++o) {
      __m512 partial[16];
#pragma GCC unroll 16
      for (int c = 0; c < 16; ++c) partial[c] = _mm512_setzero_ps();
      const float* row = rows + o * in;
      for (int k0 = 0; k0 < in; k0 += 16) {
        const __mmask16 mask = k0 + 16 <= in ? static_cast<__mmask16>(0xFFFF) : tail;
        const __m512 wv = _mm512_maskz_loadu_ps(mask, row + k0);
#pragma GCC unroll 16
        for (int c = 0; c < 16; ++c) {
          const __mmask16 column_mask = c < columns ? mask : static_cast<__mmask16>(0);
          partial[c] =
              _mm512_fmadd_ps(_mm512_maskz_loadu_ps(column_mask, column[c] + k0), wv, partial[c]);
        }
      }
      const __m512 sums =
          Activate(_mm512_add_ps(ReduceSixteen(partial), _mm512_set1_ps(b[o])), activation);
      if (ldz == 1) {
        _mm512_mask_storeu_ps(z + j0, TailMask(columns), sums);
      } else {
        float lanes[16];
        _mm512_storeu_ps(lanes, sums);
        for (int c = 0; c < columns; ++c) z[(j0 + c) * ldz + o] = lanes[c];
      }
    }
  }
}

// dW^T (rows x N) (+)= X (rows x n) dZ^T for one tile of at most 64 inputs and N <= 4 outputs,
// and (with_bias) db (+)= dZ 1. Two sets of accumulators for even and odd columns when N <= 2,
// so that enough FMA chains are in flight.
template <int N>
void WeightGradSmallTile(const float* dz, std::ptrdiff_t lddz, const float* x, std::ptrdiff_t ldx,
                         int rows, int n, float* dw, int out, float* db, bool with_bias,
                         bool accumulate) {
  constexpr int kSets = N <= 2 ? 2 : 1;
  __mmask16 masks[kTileRowVectors];
#pragma GCC unroll 4
  for (int r = 0; r < kTileRowVectors; ++r) {
    masks[r] = TailMask(std::max(0, rows - 16 * r));
  }
  __m512 acc[kSets][kTileRowVectors][N];
  float bias_sums[kSets][N] = {};
#pragma GCC unroll 2
  for (int s = 0; s < kSets; ++s) {
#pragma GCC unroll 4
    for (int r = 0; r < kTileRowVectors; ++r) {
#pragma GCC unroll 4
      for (int o = 0; o < N; ++o) acc[s][r][o] = _mm512_setzero_ps();
    }
  }
  const int whole = n / kSets * kSets;
  auto step = [&](int s, int j) {
    const float* column = x + j * ldx;
    const float* gradient = dz + j * lddz;
    __m512 xv[kTileRowVectors];
#pragma GCC unroll 4
    for (int r = 0; r < kTileRowVectors; ++r)
      xv[r] = _mm512_maskz_loadu_ps(masks[r], column + 16 * r);
#pragma GCC unroll 4
    for (int o = 0; o < N; ++o) {
      const __m512 g = _mm512_set1_ps(gradient[o]);
#pragma GCC unroll 4
      for (int r = 0; r < kTileRowVectors; ++r)
        acc[s][r][o] = _mm512_fmadd_ps(xv[r], g, acc[s][r][o]);
      if (with_bias) bias_sums[s][o] += gradient[o];
    }
  };
  for (int j = 0; j < whole; j += kSets) {
#pragma GCC unroll 2
    for (int s = 0; s < kSets; ++s) step(s, j + s);
  }
  for (int j = whole; j < n; ++j) step(0, j);
  float lanes[16 * kTileRowVectors];
#pragma GCC unroll 4
  for (int o = 0; o < N; ++o) {
#pragma GCC unroll 4
    for (int r = 0; r < kTileRowVectors; ++r) {
      __m512 sum = acc[0][r][o];
      if constexpr (kSets == 2) sum = _mm512_add_ps(sum, acc[1][r][o]);
      _mm512_storeu_ps(lanes + 16 * r, sum);
    }
    for (int i = 0; i < rows; ++i) {
      float& target = dw[static_cast<std::ptrdiff_t>(i) * out + o];
      target = accumulate ? target + lanes[i] : lanes[i];
    }
    if (with_bias) {
      float sum = bias_sums[0][o];
      if constexpr (kSets == 2) sum += bias_sums[1][o];
      db[o] = accumulate ? db[o] + sum : sum;
    }
  }
}

// dW (out x in) (+)= dZ X^T, db (+)= dZ 1 for out <= kSmallOutputs, as dW^T = X dZ^T: tiles of
// 64 inputs by the `out` outputs stay in registers over the whole batch.
void WeightGradSmallOutputs(const float* dz, std::ptrdiff_t lddz, const float* x,
                            std::ptrdiff_t ldx, int in, int out, int n, float* dw, float* db,
                            bool accumulate) {
  for (int i0 = 0; i0 < in; i0 += kTileRows) {
    const int rows = std::min(kTileRows, in - i0);
    float* tile = dw + static_cast<std::ptrdiff_t>(i0) * out;
    const bool with_bias = i0 == 0;
    switch (out) {
      case 1:
        WeightGradSmallTile<1>(dz, lddz, x + i0, ldx, rows, n, tile, out, db, with_bias,
                               accumulate);
        break;
      case 2:
        WeightGradSmallTile<2>(dz, lddz, x + i0, ldx, rows, n, tile, out, db, with_bias,
                               accumulate);
        break;
      case 3:
        WeightGradSmallTile<3>(dz, lddz, x + i0, ldx, rows, n, tile, out, db, with_bias,
                               accumulate);
        break;
      default:
        WeightGradSmallTile<4>(dz, lddz, x + i0, ldx, rows, n, tile, out, db, with_bias,
                               accumulate);
        break;
    }
  }
}

}  // namespace

void ForwardLayerAvx512(const float* w, const float* b, int in, int out, const float* x,
                        std::ptrdiff_t ldx, int n, float* z, std::ptrdiff_t ldz,
                        Activation activation) {
  if (UseSmallOutputKernels(in, out, 16)) {
    ForwardSmallOutputs(w, b, in, out, x, ldx, n, z, ldz, activation);
    return;
  }
  for (int j0 = 0; j0 < n; j0 += kTileColumns) {
    const int columns = std::min(kTileColumns, n - j0);
    for (int m0 = 0; m0 < out; m0 += kTileRows) {
      const int rows = std::min(kTileRows, out - m0);
      const int row_vectors = (rows + 15) / 16;
      const __mmask16 tail = TailMask(rows - 16 * (row_vectors - 1));
      auto body = [&]<int R, int N>() {
        __m512 acc[R][N];
        MultiplyTile<R, N>(in, w + m0, out, x + j0 * ldx, 1, ldx, tail, acc);
        __m512 bias[R];
#pragma GCC unroll 8
        for (int r = 0; r < R; ++r)
          bias[r] = _mm512_maskz_loadu_ps(StoreMask(r, R, tail), b + m0 + 16 * r);
#pragma GCC unroll 8
        for (int j = 0; j < N; ++j) {
          float* column = z + (j0 + j) * ldz + m0;
#pragma GCC unroll 8
          for (int r = 0; r < R; ++r) {
            __m512 v = _mm512_add_ps(acc[r][j], bias[r]);
            if (activation == Activation::kRelu) {
              v = _mm512_max_ps(v, _mm512_setzero_ps());
            } else if (activation == Activation::kTanh) {
              v = Eigen::internal::ptanh<Eigen::internal::Packet16f>(v);
            }
            _mm512_mask_storeu_ps(column + 16 * r, StoreMask(r, R, tail), v);
          }
        }
      };
      DispatchTile(row_vectors, columns, body);
    }
  }
}

void InputGradAvx512(const float* wt, int in, int out, const float* dz, std::ptrdiff_t lddz, int n,
                     const float* a, std::ptrdiff_t lda, Activation activation, float* da,
                     std::ptrdiff_t ldda) {
  if (a == nullptr) activation = Activation::kIdentity;
  for (int j0 = 0; j0 < n; j0 += kTileColumns) {
    const int columns = std::min(kTileColumns, n - j0);
    for (int m0 = 0; m0 < in; m0 += kTileRows) {
      const int rows = std::min(kTileRows, in - m0);
      const int row_vectors = (rows + 15) / 16;
      const __mmask16 tail = TailMask(rows - 16 * (row_vectors - 1));
      auto body = [&]<int R, int N>() {
        __m512 acc[R][N];
        MultiplyTile<R, N>(out, wt + m0, in, dz + j0 * lddz, 1, lddz, tail, acc);
#pragma GCC unroll 8
        for (int j = 0; j < N; ++j) {
          float* column = da + (j0 + j) * ldda + m0;
#pragma GCC unroll 8
          for (int r = 0; r < R; ++r) {
            const __mmask16 mask = StoreMask(r, R, tail);
            __m512 v = acc[r][j];
            if (activation != Activation::kIdentity) {
              const __m512 av = _mm512_maskz_loadu_ps(mask, a + (j0 + j) * lda + m0 + 16 * r);
              if (activation == Activation::kRelu) {
                v = _mm512_maskz_mov_ps(_mm512_cmp_ps_mask(av, _mm512_setzero_ps(), _CMP_GT_OQ), v);
              } else {
                // v * (1 - a^2) = v - (v a) a
                v = _mm512_fnmadd_ps(_mm512_mul_ps(v, av), av, v);
              }
            }
            _mm512_mask_storeu_ps(column + 16 * r, mask, v);
          }
        }
      };
      DispatchTile(row_vectors, columns, body);
    }
  }
}

void WeightGradAvx512(const float* dz, std::ptrdiff_t lddz, const float* x, std::ptrdiff_t ldx,
                      int in, int out, int n, float* dw, float* db, bool accumulate) {
  if (EmptyBatchWeightGrad(in, out, n, dw, db, accumulate)) return;
  if (UseSmallOutputKernels(in, out, 16)) {
    WeightGradSmallOutputs(dz, lddz, x, ldx, in, out, n, dw, db, accumulate);
    return;
  }
  for (int k0 = 0; k0 < n; k0 += kWeightGradBlock) {
    const int block = std::min(kWeightGradBlock, n - k0);
    const bool add = accumulate || k0 > 0;
    const float* dz_block = dz + k0 * lddz;
    const float* x_block = x + k0 * ldx;
    for (int i0 = 0; i0 < in; i0 += kTileColumns) {
      const int columns = std::min(kTileColumns, in - i0);
      for (int m0 = 0; m0 < out; m0 += kTileRows) {
        const int rows = std::min(kTileRows, out - m0);
        const int row_vectors = (rows + 15) / 16;
        const __mmask16 tail = TailMask(rows - 16 * (row_vectors - 1));
        auto body = [&]<int R, int N>() {
          __m512 acc[R][N];
          MultiplyTile<R, N>(block, dz_block + m0, lddz, x_block + i0, ldx, 1, tail, acc);
#pragma GCC unroll 8
          for (int j = 0; j < N; ++j) {
            float* column = dw + static_cast<std::ptrdiff_t>(i0 + j) * out + m0;
#pragma GCC unroll 8
            for (int r = 0; r < R; ++r) {
              const __mmask16 mask = StoreMask(r, R, tail);
              __m512 v = acc[r][j];
              if (add) v = _mm512_add_ps(v, _mm512_maskz_loadu_ps(mask, column + 16 * r));
              _mm512_mask_storeu_ps(column + 16 * r, mask, v);
            }
          }
        };
        DispatchTile(row_vectors, columns, body);
      }
    }
    // db += the row sums of the dZ block, while it is still in cache.
    for (int m0 = 0; m0 < out; m0 += kTileRows) {
      const int rows = std::min(kTileRows, out - m0);
      const int row_vectors = (rows + 15) / 16;
      const __mmask16 tail = TailMask(rows - 16 * (row_vectors - 1));
      __m512 sum[kTileRowVectors];
      for (int r = 0; r < row_vectors; ++r) {
        sum[r] = add ? _mm512_maskz_loadu_ps(StoreMask(r, row_vectors, tail), db + m0 + 16 * r)
                     : _mm512_setzero_ps();
      }
      for (int j = 0; j < block; ++j) {
        const float* column = dz_block + j * lddz + m0;
        for (int r = 0; r < row_vectors; ++r) {
          sum[r] = _mm512_add_ps(
              sum[r], _mm512_maskz_loadu_ps(StoreMask(r, row_vectors, tail), column + 16 * r));
        }
      }
      for (int r = 0; r < row_vectors; ++r) {
        _mm512_mask_storeu_ps(db + m0 + 16 * r, StoreMask(r, row_vectors, tail), sum[r]);
      }
    }
  }
}

#else  // !defined(__AVX512F__): MlpKernelAvailable(kAvx512) is false, so these are never called.

bool Avx512KernelsCompiled() { return false; }

void ForwardLayerAvx512(const float*, const float*, int, int, const float*, std::ptrdiff_t, int,
                        float*, std::ptrdiff_t, Activation) {
  RLSF_CHECK(false) << "the AVX-512 kernels are not compiled in";
}
void InputGradAvx512(const float*, int, int, const float*, std::ptrdiff_t, int, const float*,
                     std::ptrdiff_t, Activation, float*, std::ptrdiff_t) {
  RLSF_CHECK(false) << "the AVX-512 kernels are not compiled in";
}
void WeightGradAvx512(const float*, std::ptrdiff_t, const float*, std::ptrdiff_t, int, int, int,
                      float*, float*, bool) {
  RLSF_CHECK(false) << "the AVX-512 kernels are not compiled in";
}

#endif

// ---------------------------------------------------------------------------------------------
// AVX2 + FMA: the same design as the AVX-512 kernels with 8-float vectors and 16 registers. A
// tile of up to 3 vectors (24 rows) by 4 columns keeps 12 accumulators in registers; per step of
// k it loads 3 vectors of A, broadcasts 4 values of B and issues 12 FMAs. A tile's last row
// vector is loaded and stored with masks when it is partial (no peeling, no aligned loads: the
// order of every sum is fixed by the shapes alone, whatever the buffers' alignment).

#if defined(__AVX2__) && defined(__FMA__)

bool Avx2KernelsCompiled() { return true; }

namespace {
namespace avx2 {

constexpr int kLanes = 8;
constexpr int kTileRowVectors = 3;
constexpr int kTileRows = kLanes * kTileRowVectors;
constexpr int kTileColumns = 4;
// Columns of a WeightGrad block: a tile's rows of the dZ block and the X block (in x kc) stay in
// L1 (with a 32 KB L1 (AMD EPYC, AVX2), 64 columns ran at 1.4-1.6 times the rate of 256).
constexpr int kWeightGradBlock = 64;

// The lanes [0, rows) set.
inline __m256i TailMask(int rows) {
  return _mm256_cmpgt_epi32(_mm256_set1_epi32(rows), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
}

// Row vector r of a tile of R vectors whose last one is partial when M (lanes in `tail`).
template <int R, bool M>
__attribute__((always_inline)) inline __m256 LoadRow(const float* p, int r, __m256i tail) {
  return M && r == R - 1 ? _mm256_maskload_ps(p, tail) : _mm256_loadu_ps(p);
}
template <int R, bool M>
__attribute__((always_inline)) inline void StoreRow(float* p, int r, __m256i tail, __m256 v) {
  if (M && r == R - 1) {
    _mm256_maskstore_ps(p, tail, v);
  } else {
    _mm256_storeu_ps(p, v);
  }
}

// A loaded vector that the FMAs of several columns use: left to itself, GCC folds the load into
// each FMA as a memory operand, and the extra loads then limit the tile below the FMA rate.
__attribute__((always_inline)) inline __m256 KeepInRegister(__m256 v) {
  __asm__("" : "+x"(v));
  return v;
}

// Where a tile of rows [m0, m0 + kTileRows) of `total` rows ends: its row vectors, whether the
// last one is partial, and the lanes it has.
struct TileRows {
  int row_vectors;
  bool masked;
  __m256i tail;
};
inline TileRows RowsOfTile(int total, int m0, int tile_rows) {
  const int rows = std::min(tile_rows, total - m0);
  const int row_vectors = (rows + kLanes - 1) / kLanes;
  const int last = rows - kLanes * (row_vectors - 1);
  return {row_vectors, last < kLanes, TailMask(last)};
}

template <int R, int N, bool M>
__attribute__((always_inline)) inline void MultiplyTile(int k, const float* a, std::ptrdiff_t lda,
                                                        const float* b, std::ptrdiff_t b_k,
                                                        std::ptrdiff_t b_j, __m256i tail,
                                                        __m256 (&acc)[R][N]) {
#pragma GCC unroll 4
  for (int r = 0; r < R; ++r) {
#pragma GCC unroll 4
    for (int j = 0; j < N; ++j) acc[r][j] = _mm256_setzero_ps();
  }
  for (int kk = 0; kk < k; ++kk) {
    __m256 av[R];
#pragma GCC unroll 4
    for (int r = 0; r < R; ++r) av[r] = KeepInRegister(LoadRow<R, M>(a + kLanes * r, r, tail));
#pragma GCC unroll 4
    for (int j = 0; j < N; ++j) {
      const __m256 bv = _mm256_broadcast_ss(b + j * b_j);
#pragma GCC unroll 4
      for (int r = 0; r < R; ++r) acc[r][j] = _mm256_fmadd_ps(av[r], bv, acc[r][j]);
    }
    a += lda;
    b += b_k;
  }
}

// Calls body.operator()<R, N, M>() for R in 1..3 row vectors, N in 1..4 columns and M (the last
// row vector partial).
template <int R, bool M, typename Body>
inline void DispatchColumns(int columns, Body& body) {
  switch (columns) {
    case 1:
      body.template operator()<R, 1, M>();
      break;
    case 2:
      body.template operator()<R, 2, M>();
      break;
    case 3:
      body.template operator()<R, 3, M>();
      break;
    default:
      body.template operator()<R, 4, M>();
      break;
  }
}

template <bool M, typename Body>
inline void DispatchRows(int row_vectors, int columns, Body& body) {
  switch (row_vectors) {
    case 1:
      DispatchColumns<1, M>(columns, body);
      break;
    case 2:
      DispatchColumns<2, M>(columns, body);
      break;
    default:
      DispatchColumns<3, M>(columns, body);
      break;
  }
}

template <typename Body>
inline void DispatchTile(const TileRows& tile, int columns, Body& body) {
  if (tile.masked) {
    DispatchRows<true>(tile.row_vectors, columns, body);
  } else {
    DispatchRows<false>(tile.row_vectors, columns, body);
  }
}

// r[c] = the sum of the 8 lanes of v[c], for c in [0, 8).
inline __m256 ReduceEight(const __m256 (&v)[8]) {
  const __m256 s01 = _mm256_hadd_ps(v[0], v[1]);
  const __m256 s23 = _mm256_hadd_ps(v[2], v[3]);
  const __m256 s45 = _mm256_hadd_ps(v[4], v[5]);
  const __m256 s67 = _mm256_hadd_ps(v[6], v[7]);
  // Each 128-bit half: the sums of that half of v[0..3] (s0123) and of v[4..7] (s4567).
  const __m256 s0123 = _mm256_hadd_ps(s01, s23);
  const __m256 s4567 = _mm256_hadd_ps(s45, s67);
  return _mm256_add_ps(_mm256_permute2f128_ps(s0123, s4567, 0x20),
                       _mm256_permute2f128_ps(s0123, s4567, 0x31));
}

inline __m256 Activate(__m256 v, Activation activation) {
  if (activation == Activation::kRelu) return _mm256_max_ps(v, _mm256_setzero_ps());
  if (activation == Activation::kTanh) return Eigen::internal::ptanh<Eigen::internal::Packet8f>(v);
  return v;
}

// Z (out x n) = act(W X + b) for out <= kSmallOutputs: 8 columns at a time, one dot product of
// length `in` each, reduced together. The last block's missing columns read its last column
// again (the results are dropped).
void ForwardSmallOutputs(const float* w, const float* b, int in, int out, const float* x,
                         std::ptrdiff_t ldx, int n, float* z, std::ptrdiff_t ldz,
                         Activation activation) {
  float rows[kSmallOutputs * kSmallOutputsMaxInputs];  // W's rows (contiguous along the inputs)
  for (int i = 0; i < in; ++i) {
    for (int o = 0; o < out; ++o) rows[o * in + i] = w[static_cast<std::ptrdiff_t>(i) * out + o];
  }
  const int whole = in / kLanes * kLanes;
  const __m256i tail = TailMask(in - whole);
  for (int j0 = 0; j0 < n; j0 += kLanes) {
    const int columns = std::min(kLanes, n - j0);
    const float* column[kLanes];
#pragma GCC unroll 8
    for (int c = 0; c < kLanes; ++c) column[c] = x + (j0 + std::min(c, columns - 1)) * ldx;
    for (int o = 0; o < out; ++o) {
      __m256 partial[kLanes];
#pragma GCC unroll 8
      for (int c = 0; c < kLanes; ++c) partial[c] = _mm256_setzero_ps();
      const float* row = rows + o * in;
      for (int k0 = 0; k0 < whole; k0 += kLanes) {
        const __m256 wv = _mm256_loadu_ps(row + k0);
#pragma GCC unroll 8
        for (int c = 0; c < kLanes; ++c) {
          partial[c] = _mm256_fmadd_ps(_mm256_loadu_ps(column[c] + k0), wv, partial[c]);
        }
      }
      if (whole < in) {
        const __m256 wv = _mm256_maskload_ps(row + whole, tail);
#pragma GCC unroll 8
        for (int c = 0; c < kLanes; ++c) {
          partial[c] = _mm256_fmadd_ps(_mm256_maskload_ps(column[c] + whole, tail), wv, partial[c]);
        }
      }
      const __m256 sums =
          Activate(_mm256_add_ps(ReduceEight(partial), _mm256_set1_ps(b[o])), activation);
      if (ldz == 1) {
        if (columns == kLanes) {
          _mm256_storeu_ps(z + j0, sums);
        } else {
          _mm256_maskstore_ps(z + j0, TailMask(columns), sums);
        }
      } else {
        float lanes[kLanes];
        _mm256_storeu_ps(lanes, sums);
        for (int c = 0; c < columns; ++c) z[(j0 + c) * ldz + o] = lanes[c];
      }
    }
  }
}

// dW^T (rows x N) (+)= X (rows x n) dZ^T for one tile of R row vectors of inputs (the last one
// partial when M) and N <= 4 outputs, and (with_bias) db (+)= dZ 1. S sets of accumulators for
// even and odd columns (S = 2 for N = 1), so that enough FMA chains are in flight.
template <int R, int N, int S, bool M>
void WeightGradSmallTile(const float* dz, std::ptrdiff_t lddz, const float* x, std::ptrdiff_t ldx,
                         int rows, __m256i tail, int n, float* dw, int out, float* db,
                         bool with_bias, bool accumulate) {
  __m256 acc[S][R][N];
  float bias_sums[S][N] = {};
#pragma GCC unroll 2
  for (int s = 0; s < S; ++s) {
#pragma GCC unroll 4
    for (int r = 0; r < R; ++r) {
#pragma GCC unroll 4
      for (int o = 0; o < N; ++o) acc[s][r][o] = _mm256_setzero_ps();
    }
  }
  const int whole = n / S * S;
  auto step = [&](int s, int j) {
    const float* column = x + j * ldx;
    const float* gradient = dz + j * lddz;
    __m256 xv[R];
#pragma GCC unroll 4
    for (int r = 0; r < R; ++r) xv[r] = KeepInRegister(LoadRow<R, M>(column + kLanes * r, r, tail));
#pragma GCC unroll 4
    for (int o = 0; o < N; ++o) {
      const __m256 g = _mm256_broadcast_ss(gradient + o);
#pragma GCC unroll 4
      for (int r = 0; r < R; ++r) acc[s][r][o] = _mm256_fmadd_ps(xv[r], g, acc[s][r][o]);
      if (with_bias) bias_sums[s][o] += gradient[o];
    }
  };
  for (int j = 0; j < whole; j += S) {
#pragma GCC unroll 2
    for (int s = 0; s < S; ++s) step(s, j + s);
  }
  for (int j = whole; j < n; ++j) step(0, j);
  float lanes[kLanes * R];
#pragma GCC unroll 4
  for (int o = 0; o < N; ++o) {
#pragma GCC unroll 4
    for (int r = 0; r < R; ++r) {
      __m256 sum = acc[0][r][o];
      if constexpr (S == 2) sum = _mm256_add_ps(sum, acc[1][r][o]);
      _mm256_storeu_ps(lanes + kLanes * r, sum);
    }
    for (int i = 0; i < rows; ++i) {
      float& target = dw[static_cast<std::ptrdiff_t>(i) * out + o];
      target = accumulate ? target + lanes[i] : lanes[i];
    }
    if (with_bias) {
      float sum = bias_sums[0][o];
      if constexpr (S == 2) sum += bias_sums[1][o];
      db[o] = accumulate ? db[o] + sum : sum;
    }
  }
}

// The tiles of WeightGradSmallOutputs for N outputs: up to RMax row vectors of inputs each.
template <int N, int S, int RMax>
void WeightGradSmallColumns(const float* dz, std::ptrdiff_t lddz, const float* x,
                            std::ptrdiff_t ldx, int in, int n, float* dw, float* db,
                            bool accumulate) {
  for (int i0 = 0; i0 < in; i0 += kLanes * RMax) {
    const int rows = std::min(kLanes * RMax, in - i0);
    const TileRows tile = RowsOfTile(in, i0, kLanes * RMax);
    float* target = dw + static_cast<std::ptrdiff_t>(i0) * N;
    const bool with_bias = i0 == 0;
    auto run = [&]<int R, bool M>() {
      WeightGradSmallTile<R, N, S, M>(dz, lddz, x + i0, ldx, rows, tile.tail, n, target, N, db,
                                      with_bias, accumulate);
    };
    auto run_rows = [&]<int R>() {
      if (tile.masked) {
        run.template operator()<R, true>();
      } else {
        run.template operator()<R, false>();
      }
    };
    switch (tile.row_vectors) {
      case 1:
        run_rows.template operator()<1>();
        break;
      case 2:
        run_rows.template operator()<2>();
        break;
      case 3:
        run_rows.template operator()<3>();
        break;
      default:
        run_rows.template operator()<RMax>();
        break;
    }
  }
}

// dW (out x in) (+)= dZ X^T, db (+)= dZ 1 for out <= kSmallOutputs, as dW^T = X dZ^T: tiles of
// up to 32 inputs by the `out` outputs stay in registers over the whole batch.
void WeightGradSmallOutputs(const float* dz, std::ptrdiff_t lddz, const float* x,
                            std::ptrdiff_t ldx, int in, int out, int n, float* dw, float* db,
                            bool accumulate) {
  switch (out) {
    case 1:
      WeightGradSmallColumns<1, 2, 4>(dz, lddz, x, ldx, in, n, dw, db, accumulate);
      break;
    case 2:
      WeightGradSmallColumns<2, 1, 4>(dz, lddz, x, ldx, in, n, dw, db, accumulate);
      break;
    case 3:
      WeightGradSmallColumns<3, 1, 3>(dz, lddz, x, ldx, in, n, dw, db, accumulate);
      break;
    default:
      WeightGradSmallColumns<4, 1, 3>(dz, lddz, x, ldx, in, n, dw, db, accumulate);
      break;
  }
}

void ForwardLayer(const float* w, const float* b, int in, int out, const float* x,
                  std::ptrdiff_t ldx, int n, float* z, std::ptrdiff_t ldz, Activation activation) {
  if (UseSmallOutputKernels(in, out, kLanes)) {
    ForwardSmallOutputs(w, b, in, out, x, ldx, n, z, ldz, activation);
    return;
  }
  for (int j0 = 0; j0 < n; j0 += kTileColumns) {
    const int columns = std::min(kTileColumns, n - j0);
    for (int m0 = 0; m0 < out; m0 += kTileRows) {
      const TileRows tile = RowsOfTile(out, m0, kTileRows);
      auto body = [&]<int R, int N, bool M>() {
        __m256 acc[R][N];
        MultiplyTile<R, N, M>(in, w + m0, out, x + j0 * ldx, 1, ldx, tile.tail, acc);
        __m256 bias[R];
#pragma GCC unroll 4
        for (int r = 0; r < R; ++r) bias[r] = LoadRow<R, M>(b + m0 + kLanes * r, r, tile.tail);
#pragma GCC unroll 4
        for (int j = 0; j < N; ++j) {
          float* column = z + (j0 + j) * ldz + m0;
#pragma GCC unroll 4
          for (int r = 0; r < R; ++r) {
            const __m256 v = Activate(_mm256_add_ps(acc[r][j], bias[r]), activation);
            StoreRow<R, M>(column + kLanes * r, r, tile.tail, v);
          }
        }
      };
      DispatchTile(tile, columns, body);
    }
  }
}

void InputGrad(const float* wt, int in, int out, const float* dz, std::ptrdiff_t lddz, int n,
               const float* a, std::ptrdiff_t lda, Activation activation, float* da,
               std::ptrdiff_t ldda) {
  if (a == nullptr) activation = Activation::kIdentity;
  for (int j0 = 0; j0 < n; j0 += kTileColumns) {
    const int columns = std::min(kTileColumns, n - j0);
    for (int m0 = 0; m0 < in; m0 += kTileRows) {
      const TileRows tile = RowsOfTile(in, m0, kTileRows);
      auto body = [&]<int R, int N, bool M>() {
        __m256 acc[R][N];
        MultiplyTile<R, N, M>(out, wt + m0, in, dz + j0 * lddz, 1, lddz, tile.tail, acc);
#pragma GCC unroll 4
        for (int j = 0; j < N; ++j) {
          float* column = da + (j0 + j) * ldda + m0;
#pragma GCC unroll 4
          for (int r = 0; r < R; ++r) {
            __m256 v = acc[r][j];
            if (activation != Activation::kIdentity) {
              const __m256 av = LoadRow<R, M>(a + (j0 + j) * lda + m0 + kLanes * r, r, tile.tail);
              if (activation == Activation::kRelu) {
                v = _mm256_and_ps(_mm256_cmp_ps(av, _mm256_setzero_ps(), _CMP_GT_OQ), v);
              } else {
                // v * (1 - a^2) = v - (v a) a
                v = _mm256_fnmadd_ps(_mm256_mul_ps(v, av), av, v);
              }
            }
            StoreRow<R, M>(column + kLanes * r, r, tile.tail, v);
          }
        }
      };
      DispatchTile(tile, columns, body);
    }
  }
}

void WeightGrad(const float* dz, std::ptrdiff_t lddz, const float* x, std::ptrdiff_t ldx, int in,
                int out, int n, float* dw, float* db, bool accumulate) {
  if (EmptyBatchWeightGrad(in, out, n, dw, db, accumulate)) return;
  if (UseSmallOutputKernels(in, out, kLanes)) {
    WeightGradSmallOutputs(dz, lddz, x, ldx, in, out, n, dw, db, accumulate);
    return;
  }
  for (int k0 = 0; k0 < n; k0 += kWeightGradBlock) {
    const int block = std::min(kWeightGradBlock, n - k0);
    const bool add = accumulate || k0 > 0;
    const float* dz_block = dz + k0 * lddz;
    const float* x_block = x + k0 * ldx;
    // Rows of dZ outside: a tile's rows of the dZ block stay in L1 while the tiles along the
    // inputs go by.
    for (int m0 = 0; m0 < out; m0 += kTileRows) {
      const TileRows tile = RowsOfTile(out, m0, kTileRows);
      for (int i0 = 0; i0 < in; i0 += kTileColumns) {
        const int columns = std::min(kTileColumns, in - i0);
        auto body = [&]<int R, int N, bool M>() {
          __m256 acc[R][N];
          MultiplyTile<R, N, M>(block, dz_block + m0, lddz, x_block + i0, ldx, 1, tile.tail, acc);
#pragma GCC unroll 4
          for (int j = 0; j < N; ++j) {
            float* column = dw + static_cast<std::ptrdiff_t>(i0 + j) * out + m0;
#pragma GCC unroll 4
            for (int r = 0; r < R; ++r) {
              __m256 v = acc[r][j];
              if (add) v = _mm256_add_ps(v, LoadRow<R, M>(column + kLanes * r, r, tile.tail));
              StoreRow<R, M>(column + kLanes * r, r, tile.tail, v);
            }
          }
        };
        DispatchTile(tile, columns, body);
      }
    }
    // db += the row sums of the dZ block, while it is still in cache.
    for (int m0 = 0; m0 < out; m0 += kTileRows) {
      const TileRows tile = RowsOfTile(out, m0, kTileRows);
      auto body = [&]<int R, int N, bool M>() {
        __m256 sum[R];
#pragma GCC unroll 4
        for (int r = 0; r < R; ++r) {
          sum[r] = add ? LoadRow<R, M>(db + m0 + kLanes * r, r, tile.tail) : _mm256_setzero_ps();
        }
        for (int j = 0; j < block; ++j) {
          const float* column = dz_block + j * lddz + m0;
#pragma GCC unroll 4
          for (int r = 0; r < R; ++r) {
            sum[r] = _mm256_add_ps(sum[r], LoadRow<R, M>(column + kLanes * r, r, tile.tail));
          }
        }
#pragma GCC unroll 4
        for (int r = 0; r < R; ++r) StoreRow<R, M>(db + m0 + kLanes * r, r, tile.tail, sum[r]);
      };
      DispatchTile(tile, 1, body);
    }
  }
}

}  // namespace avx2
}  // namespace

void ForwardLayerAvx2(const float* w, const float* b, int in, int out, const float* x,
                      std::ptrdiff_t ldx, int n, float* z, std::ptrdiff_t ldz,
                      Activation activation) {
  avx2::ForwardLayer(w, b, in, out, x, ldx, n, z, ldz, activation);
}

void InputGradAvx2(const float* wt, int in, int out, const float* dz, std::ptrdiff_t lddz, int n,
                   const float* a, std::ptrdiff_t lda, Activation activation, float* da,
                   std::ptrdiff_t ldda) {
  avx2::InputGrad(wt, in, out, dz, lddz, n, a, lda, activation, da, ldda);
}

void WeightGradAvx2(const float* dz, std::ptrdiff_t lddz, const float* x, std::ptrdiff_t ldx,
                    int in, int out, int n, float* dw, float* db, bool accumulate) {
  avx2::WeightGrad(dz, lddz, x, ldx, in, out, n, dw, db, accumulate);
}

#else  // !(__AVX2__ && __FMA__): MlpKernelAvailable(kAvx2) is false, so these are never called.

bool Avx2KernelsCompiled() { return false; }

void ForwardLayerAvx2(const float*, const float*, int, int, const float*, std::ptrdiff_t, int,
                      float*, std::ptrdiff_t, Activation) {
  RLSF_CHECK(false) << "the AVX2 kernels are not compiled in";
}
void InputGradAvx2(const float*, int, int, const float*, std::ptrdiff_t, int, const float*,
                   std::ptrdiff_t, Activation, float*, std::ptrdiff_t) {
  RLSF_CHECK(false) << "the AVX2 kernels are not compiled in";
}
void WeightGradAvx2(const float*, std::ptrdiff_t, const float*, std::ptrdiff_t, int, int, int,
                    float*, float*, bool) {
  RLSF_CHECK(false) << "the AVX2 kernels are not compiled in";
}

#endif

}  // namespace rlsf::internal
