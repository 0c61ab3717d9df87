// pool_bench: what one ThreadPool::ParallelFor call costs beyond its work, printed as JSON.
//
//   build/bench/envs/pool_bench [--rounds 21]
//
// A call splits into two chunks of a fixed amount of arithmetic (0, about 1 us and about 2.5 us,
// a vector env step of cheap tasks); the same call on a 1-thread pool runs that work once. The
// hand-off overhead is the 2-thread call's time minus the 1-thread call's. Rounds of 50 ms
// slices of both alternate (the machine is shared, its speed changes from one second to the
// next); figures are medians over the rounds, with the per-round values. Each round also measures
// a bare round trip between the two cores (bench/common/round_trip.h), the floor under the
// overhead: overhead_over_round_trip is the round's overhead over its round trip (1 would be a
// call that costs nothing but the job's way to the worker and the done mark's way back).

#include <chrono>
#include <cstddef>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "bench/common/bench_util.h"
#include "bench/common/round_trip.h"
#include "core/thread_pool.h"

namespace {

struct Sink {
  alignas(64) double value[16] = {};  // one line a chunk
};

// Nanoseconds a call of ParallelFor(2) with `iterations` dependent multiply-adds per chunk.
double NanosecondsPerCall(rlsf::ThreadPool& pool, int iterations, double seconds, Sink* sink) {
  const auto start = std::chrono::steady_clock::now();
  long calls = 0;
  double elapsed = 0.0;
  do {
    for (int k = 0; k < 256; ++k, ++calls) {
      // Built each call, like the vector env's lambda: the pool copies it into the job's line.
      pool.ParallelFor(2, [sink, iterations, calls](std::size_t begin, std::size_t) {
        double x = 0.1 + static_cast<double>(begin + calls);
        for (int i = 0; i < iterations; ++i) x = x * 1.0000001 + 0.3;
        sink->value[begin * 8] += x;
      });
    }
    elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  } while (elapsed < seconds);
  return elapsed / static_cast<double>(calls) * 1e9;
}

}  // namespace

int main(int argc, char** argv) {
  const int rounds = rlsf::bench::IntFlag(argc, argv, "--rounds", 21);
  rlsf::ThreadPool two(2), one(1);
  Sink sink;
  nlohmann::json cases = nlohmann::json::array();
  for (const int iterations : {0, 500, 1300}) {
    std::vector<double> one_ns, two_ns, overhead_ns, round_trip_ns, over_round_trip;
    for (int r = 0; r < rounds; ++r) {
      one_ns.push_back(NanosecondsPerCall(one, iterations, 0.05, &sink));
      two_ns.push_back(NanosecondsPerCall(two, iterations, 0.05, &sink));
      overhead_ns.push_back(two_ns.back() - one_ns.back());
      round_trip_ns.push_back(rlsf::bench::CoreRoundTripNanoseconds());
      over_round_trip.push_back(overhead_ns.back() / round_trip_ns.back());
    }
    cases.push_back({{"iterations_per_chunk", iterations},
                     {"one_thread_one_chunk_ns", rlsf::bench::Median(one_ns)},
                     {"two_threads_two_chunks_ns", rlsf::bench::Median(two_ns)},
                     {"overhead_ns", rlsf::bench::Median(overhead_ns)},
                     {"overhead_ns_samples", overhead_ns},
                     {"round_trip_ns", rlsf::bench::Median(round_trip_ns)},
                     {"overhead_over_round_trip", rlsf::bench::Median(over_round_trip)},
                     {"overhead_over_round_trip_samples", over_round_trip}});
  }
  const nlohmann::json out = {{"benchmark", "thread_pool_parallel_for"},
                              {"hardware_concurrency", std::thread::hardware_concurrency()},
                              {"rounds", rounds},
                              {"cases", cases},
                              {"sink", sink.value[0] + sink.value[8]}};
  std::cout << out.dump(2) << "\n";
  return 0;
}
