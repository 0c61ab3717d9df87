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

#if defined(__AVX512F__) || (defined(__AVX2__) && defined(__FMA__))
#if defined(__AVX512F__)
using FmaVector = __m512;
inline constexpr int kFmaLanes = 16;
inline FmaVector FmaSplat(float x) { return _mm512_set1_ps(x); }
inline FmaVector Fma(FmaVector a, FmaVector b, FmaVector c) { return _mm512_fmadd_ps(a, b, c); }
#else
using FmaVector = __m256;
inline constexpr int kFmaLanes = 8;
inline FmaVector FmaSplat(float x) { return _mm256_set1_ps(x); }
inline FmaVector Fma(FmaVector a, FmaVector b, FmaVector c) { return _mm256_fmadd_ps(a, b, c); }
#endif

// 12 independent chains of vector FMAs, no memory traffic; returns a sum so that the loop stays.
// A function of its own (noinline), not a lambda: inlined into the thread lambda, GCC 12 emitted
// the same 12 FMAs a loop, yet they ran at a third of the rate on a Zen 3 machine (34 against
// 100 GFLOP/s on one thread), which made the "ceiling" lower than what the MLP kernels reach.
__attribute__((noinline)) inline float FmaChains(long iterations) {
  FmaVector acc[12];
  for (int i = 0; i < 12; ++i) acc[i] = FmaSplat(0.001f * static_cast<float>(i));
  const FmaVector x = FmaSplat(0.9999f), y = FmaSplat(0.0001f);
  for (long k = 0; k < iterations; ++k) {
#pragma GCC unroll 12
    for (int i = 0; i < 12; ++i) acc[i] = Fma(acc[i], x, y);
  }
  float lanes[kFmaLanes];
  float sum = 0.0f;
  for (int i = 0; i < 12; ++i) {
    std::memcpy(lanes, &acc[i], sizeof(lanes));
    for (const float lane : lanes) sum += lane;
  }
  return sum;
}
#endif

// GFLOP/s of `threads` threads each running FmaChains at once (0 when the build has no vector FMA).
inline double FmaCeilingGflops(int threads, long iterations = 20'000'000) {
#if defined(__AVX512F__) || (defined(__AVX2__) && defined(__FMA__))
  std::vector<float> sinks(static_cast<std::size_t>(threads));
  const Stopwatch watch;
  std::vector<std::thread> workers;
  for (int t = 1; t < threads; ++t) {
    workers.emplace_back(
        [&sinks, t, iterations] { sinks[static_cast<std::size_t>(t)] = FmaChains(iterations); });
  }
  sinks[0] = FmaChains(iterations);
  for (std::thread& worker : workers) worker.join();
  const double seconds = watch.ElapsedSeconds();
  volatile float keep = sinks[0];
  (void)keep;
  return threads * static_cast<double>(iterations) * 12 * kFmaLanes * 2 / seconds / 1e9;
#else
  (void)threads;
  (void)iterations;
  return 0.0;  // no vector FMA on this build target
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
