#pragma once
// This machine's single-precision arithmetic ceilings, measured in the benchmark's own run so that
// achieved GFLOP/s can be quoted beside them: the FMA ceiling (independent vector FMA chains, no
// memory traffic) on 1..threads threads, and a large GEMM through Eigen's own kernels.

#include <immintrin.h>

#include <Eigen/Core>
#include <algorithm>
#include <cstring>
#include <thread>
#include <vector>

#include "core/timer.h"

namespace rlsf::bench {

// GFLOP/s of `threads` threads each running 12 independent chains of vector FMAs.
inline double FmaCeilingGflops(int threads, long iterations = 20'000'000) {
#if defined(__AVX512F__)
  using Vector = __m512;
  constexpr int kLanes = 16;
  auto fma = [](Vector a, Vector b, Vector c) { return _mm512_fmadd_ps(a, b, c); };
  auto splat = [](float x) { return _mm512_set1_ps(x); };
#elif defined(__AVX2__) && defined(__FMA__)
  using Vector = __m256;
  constexpr int kLanes = 8;
  auto fma = [](Vector a, Vector b, Vector c) { return _mm256_fmadd_ps(a, b, c); };
  auto splat = [](float x) { return _mm256_set1_ps(x); };
#else
  (void)threads;
  (void)iterations;
  return 0.0;  // no vector FMA on this build target
#endif
#if defined(__AVX512F__) || (defined(__AVX2__) && defined(__FMA__))
  std::vector<float> sinks(static_cast<std::size_t>(threads));
  auto work = [&](int t) {
    Vector acc[12];
    for (int i = 0; i < 12; ++i) acc[i] = splat(0.001f * static_cast<float>(i));
    const Vector x = splat(0.9999f), y = splat(0.0001f);
    for (long k = 0; k < iterations; ++k) {
      for (Vector& a : acc) a = fma(a, x, y);
    }
    float lanes[kLanes];
    float sum = 0.0f;
    for (const Vector& a : acc) {
      std::memcpy(lanes, &a, sizeof(lanes));
      for (const float lane : lanes) sum += lane;
    }
    sinks[static_cast<std::size_t>(t)] = sum;
  };
  const Stopwatch watch;
  std::vector<std::thread> workers;
  for (int t = 1; t < threads; ++t) workers.emplace_back(work, t);
  work(0);
  for (std::thread& worker : workers) worker.join();
  const double seconds = watch.ElapsedSeconds();
  volatile float keep = sinks[0];
  (void)keep;
  return threads * static_cast<double>(iterations) * 12 * kLanes * 2 / seconds / 1e9;
#endif
}

// GFLOP/s of an n x n x n single-precision product by Eigen's kernels (one thread), best of 3.
inline double EigenSgemmGflops(int n = 1024) {
  const Eigen::MatrixXf a = Eigen::MatrixXf::Random(n, n), b = Eigen::MatrixXf::Random(n, n);
  Eigen::MatrixXf c(n, n);
  c.noalias() = a * b;  // warm up
  double best = 1e30;
  for (int r = 0; r < 3; ++r) {
    const Stopwatch watch;
    c.noalias() = a * b;
    best = std::min(best, watch.ElapsedSeconds());
  }
  return 2.0 * n * n * static_cast<double>(n) / best / 1e9;
}

}  // namespace rlsf::bench
