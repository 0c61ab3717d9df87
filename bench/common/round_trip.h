#pragma once
// The time of a round trip between two threads on two cores: one writes a word, the other, spinning
// on it, answers on a cache line of its own, and the first spins until it sees the answer. This is
// the least that handing work to another core and learning that it is done can cost (the work's
// word has to reach that core and its done mark has to come back), whatever the protocol: the
// floor under a thread pool call's overhead (bench/envs/pool_bench) and under a vector env step's
// on two threads (bench/envs/envs_bench).

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>
#include <vector>

#include "bench/common/bench_util.h"

namespace rlsf::bench {

// The median over `batches` batches of 64 round trips of a batch's mean, in nanoseconds (a batch
// is timed as a whole: a clock read costs about as much as a trip; the median leaves out the
// batches in which either thread was descheduled).
inline double CoreRoundTripNanoseconds(int batches = 64) {
  constexpr int kTripsPerBatch = 64;
  struct alignas(64) Line {
    std::atomic<std::uint64_t> word{0};
  };
  Line ping, pong;
  const auto total = static_cast<std::uint64_t>(batches) * kTripsPerBatch;
  // Spins, and yields after a while: with the other thread descheduled (the cores are shared), a
  // pure spin would hold the core it needs for a whole time slice.
  const auto wait_for = [](const Line& line, std::uint64_t value) {
    for (int spins = 0; line.word.load(std::memory_order_acquire) != value; ++spins) {
      if (spins > 4096) std::this_thread::yield();
    }
  };
  std::thread answerer([&ping, &pong, total, wait_for] {
    for (std::uint64_t k = 1; k <= total; ++k) {
      wait_for(ping, k);
      pong.word.store(k, std::memory_order_release);
    }
  });
  std::vector<double> batch_ns;
  batch_ns.reserve(static_cast<std::size_t>(batches));
  std::uint64_t k = 0;
  for (int b = 0; b < batches; ++b) {
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < kTripsPerBatch; ++i) {
      ping.word.store(++k, std::memory_order_release);
      wait_for(pong, k);
    }
    const std::chrono::duration<double, std::nano> elapsed =
        std::chrono::steady_clock::now() - start;
    batch_ns.push_back(elapsed.count() / kTripsPerBatch);
  }
  answerer.join();
  return Median(batch_ns);
}

}  // namespace rlsf::bench
