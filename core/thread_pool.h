#pragma once
// A small persistent thread pool for data-parallel loops that run often and briefly (one vector-env
// step every few microseconds): the threads live as long as the pool, a call publishes its job
// through one atomic word, and idle threads spin for a short while before they sleep, so that a
// call costs a few hundred nanoseconds rather than a thread start or a futex wake-up.
//
//   ThreadPool pool(2);
//   pool.ParallelFor(n, [&](std::size_t begin, std::size_t end) { ... });
//
// The calling thread takes part in the work: a pool of num_threads runs num_threads - 1 workers.

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <type_traits>
#include <vector>

namespace rlsf {

class ThreadPool {
 public:
  // std::thread::hardware_concurrency(), or 1 when the platform does not know it.
  static int DefaultThreadCount();

  // `num_threads` in [1, kMaxThreads] (else InputError, field "threads"), the caller included.
  explicit ThreadPool(int num_threads = DefaultThreadCount());
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int num_threads() const { return static_cast<int>(workers_.size()) + 1; }

  // Calls fn(begin, end) on min(n, num_threads) contiguous chunks of near-equal size that cover
  // [0, n) exactly once, and returns when all have run. Chunk boundaries depend only on n and
  // num_threads; which thread runs a chunk does not matter to the result. If chunks throw, the
  // remaining chunks are skipped and the first exception is rethrown here. One call at a time per
  // pool, and fn must not call ParallelFor on the same pool (checked: both abort).
  template <typename Fn>
  void ParallelFor(std::size_t n, Fn&& fn) {
    using Callable = std::remove_reference_t<Fn>;
    // A type-erased pointer to fn instead of std::function: no allocation per call.
    Run(n, const_cast<void*>(static_cast<const void*>(std::addressof(fn))),
        [](void* callable, std::size_t begin, std::size_t end) {
          (*static_cast<Callable*>(callable))(begin, end);
        });
  }

  static constexpr int kMaxThreads = 1024;

 private:
  using ChunkFunction = void (*)(void* callable, std::size_t begin, std::size_t end);

  void Run(std::size_t n, void* callable, ChunkFunction function);
  void WorkerLoop();
  std::uint64_t WaitForJob(std::uint32_t seen_generation);
  void WaitForChunks();
  // Claims and runs chunks of the job in `word` until none is left or a newer job was published.
  void RunChunks(std::uint64_t word);
  void RunChunk(std::uint32_t chunk);

  // The job: written by the caller before it publishes the job word, read by a thread only after
  // it claimed a chunk (so never while the caller rewrites them for the next job).
  std::size_t n_ = 0;
  std::uint32_t num_chunks_ = 0;
  void* callable_ = nullptr;
  ChunkFunction function_ = nullptr;

  // generation (bits 32-63) | next unclaimed chunk (16-31) | number of chunks (0-15): one word, so
  // that a claim (compare-and-swap) fails when a new job replaced the one a thread looked at.
  alignas(64) std::atomic<std::uint64_t> job_word_{0};
  alignas(64) std::atomic<std::uint32_t> chunks_left_{0};  // claimed or not, not yet finished
  alignas(64) std::atomic<int> sleeping_workers_{0};
  std::atomic<bool> caller_sleeping_{false};
  std::atomic<bool> failed_{false};
  std::atomic<bool> running_{false};  // a ParallelFor is in progress (misuse check)
  std::atomic<bool> stop_{false};

  std::mutex mutex_;  // guards error_ and the sleeps on the two condition variables
  std::condition_variable job_published_;
  std::condition_variable chunks_done_;
  std::exception_ptr error_;

  std::vector<std::thread> workers_;
};

}  // namespace rlsf
