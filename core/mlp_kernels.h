#pragma once
// The three matrix operations of a dense layer, for core/mlp.cpp (internal). All matrices are
// column-major with the given leading dimensions; a "column" is one sample.
//   Forward:    Z (out x n) = act(W (out x in) X (in x n) + b)
//   InputGrad:  dA (in x n) = (W^T dZ (out x n)) .* act'(A)   where A (in x n) is the layer's
//               input as the previous layer's activation output (act' from it; identity: none)
//   WeightGrad: dW (out x in) (+)= dZ X^T,  db (out) (+)= dZ 1
// W is (out x in) column-major with leading dimension out (the flat parameter layout). Three
// implementations: Eigen's products, and two sets of kernels of the same design (register-blocked
// FMA tiles, bias and activation fused into the stores, no packing of W and no allocation), one
// for AVX-512 (16-float vectors, compiled only when the build targets AVX-512) and one for AVX2
// with FMA (8-float vectors, compiled when the build targets AVX2 and FMA). The SIMD kernels use
// unaligned loads and a summation order fixed by the shapes alone, so their results do not
// depend on the alignment of the caller's buffers.

#include <cstddef>

#include "core/mlp.h"

namespace rlsf::internal {

bool Avx512KernelsCompiled();
bool Avx2KernelsCompiled();

// Elementwise helpers shared by the implementations.
void ApplyTanh(float* values, std::ptrdiff_t count);

void ForwardLayerEigen(const float* w, const float* b, int in, int out, const float* x,
                       std::ptrdiff_t ldx, int n, float* z, std::ptrdiff_t ldz,
                       Activation activation);
void InputGradEigen(const float* w, int in, int out, const float* dz, std::ptrdiff_t lddz, int n,
                    const float* a, std::ptrdiff_t lda, Activation activation, float* da,
                    std::ptrdiff_t ldda);
void WeightGradEigen(const float* dz, std::ptrdiff_t lddz, const float* x, std::ptrdiff_t ldx,
                     int in, int out, int n, float* dw, float* db, bool accumulate);

// The AVX-512 versions; InputGrad takes W^T (in x out, column-major, leading dimension in).
void ForwardLayerAvx512(const float* w, const float* b, int in, int out, const float* x,
                        std::ptrdiff_t ldx, int n, float* z, std::ptrdiff_t ldz,
                        Activation activation);
void InputGradAvx512(const float* wt, int in, int out, const float* dz, std::ptrdiff_t lddz, int n,
                     const float* a, std::ptrdiff_t lda, Activation activation, float* da,
                     std::ptrdiff_t ldda);
void WeightGradAvx512(const float* dz, std::ptrdiff_t lddz, const float* x, std::ptrdiff_t ldx,
                      int in, int out, int n, float* dw, float* db, bool accumulate);

// The AVX2 + FMA versions, with the same arguments as the AVX-512 ones (InputGrad takes W^T).
void ForwardLayerAvx2(const float* w, const float* b, int in, int out, const float* x,
                      std::ptrdiff_t ldx, int n, float* z, std::ptrdiff_t ldz,
                      Activation activation);
void InputGradAvx2(const float* wt, int in, int out, const float* dz, std::ptrdiff_t lddz, int n,
                   const float* a, std::ptrdiff_t lda, Activation activation, float* da,
                   std::ptrdiff_t ldda);
void WeightGradAvx2(const float* dz, std::ptrdiff_t lddz, const float* x, std::ptrdiff_t ldx,
                    int in, int out, int n, float* dw, float* db, bool accumulate);

}  // namespace rlsf::internal
