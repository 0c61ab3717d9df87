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

#include <algorithm>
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

#include "core/check.h"

namespace rlsf {

class ThreadPool {
 public:
  // std::thread::hardware_concurrency(), or 1 when the platform does not know it.
  static int DefaultThreadCount();
  // What a `threads: auto` setting means: the environment's RLSF_AUTO_THREADS when set (an
  // integer in [1, kMaxThreads], else InputError naming it), else DefaultThreadCount(). rlsf sweep
  // --jobs N sets it for its runs to the cores divided among the N jobs.
  static int AutoThreadCount();
  static constexpr const char* kAutoThreadsVariable = "RLSF_AUTO_THREADS";

  // `num_threads` in [1, kMaxThreads] (else InputError, field "threads"), the caller included.
  explicit ThreadPool(int num_threads = DefaultThreadCount());
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int num_threads() const { return static_cast<int>(workers_.size()) + 1; }

  // Calls fn(begin, end) on min(n, num_threads) contiguous chunks of near-equal size that cover
  // [0, n) exactly once, and returns when all have run. Chunk boundaries depend only on n and
  // num_threads; which thread runs a chunk does not matter to the result. Chunk c runs on thread c
  // (the caller is thread 0) unless that thread is late (asleep, descheduled), in which case the
  // caller runs it: calls that split the same data alike find it in the same core's cache. A
  // small trivially copyable fn (a lambda capturing a few pointers or references) is called
  // through a copy of it. If chunks throw, the remaining chunks are skipped and the first
  // exception is rethrown here. One call at a time per pool, and fn must not call ParallelFor on
  // the same pool (checked: both abort).
  template <typename Fn>
  void ParallelFor(std::size_t n, Fn&& fn) {
    using Callable = std::remove_reference_t<Fn>;
    // A type-erased pointer to fn instead of std::function: no allocation per call.
    const ChunkFunction function = [](void* callable, std::size_t begin, std::size_t end) {
      (*static_cast<Callable*>(callable))(begin, end);
    };
    void* callable = const_cast<void*>(static_cast<const void*>(std::addressof(fn)));
    if constexpr (std::is_trivially_copyable_v<Callable> && sizeof(Callable) <= kInlineBytes &&
                  alignof(Callable) <= alignof(std::uint64_t)) {
      // A small lambda (a few pointers, references) travels in the job's cache line: a worker
      // would otherwise miss on the caller's stack, rewritten each call, before it can start.
      Run(n, callable, function, sizeof(Callable));
    } else {
      Run(n, callable, function, 0);
    }
  }

  // Calls fn(c) once for every c in [0, count), balancing the load: thread t (the caller is 0)
  // first runs the t-th of min(count, num_threads) contiguous shares of [0, count), in order,
  // then the chunks of other shares that nobody has started (the next share's first). So on
  // balanced work each thread keeps its share, and its data stays in its core's cache from one
  // call to the next, while a thread slowed down by another process hands its last chunks to the
  // others. Which thread runs a chunk must not matter to the result. count < 2^24 (checked);
  // otherwise the same rules as ParallelFor.
  template <typename Fn>
  void ParallelForChunks(std::size_t count, Fn&& fn) {
    const std::size_t shares = std::min<std::size_t>(count, workers_.size() + 1);
    if (shares <= 1) {
      for (std::size_t c = 0; c < count; ++c) fn(c);
      return;
    }
    RLSF_CHECK(count < kMaxShareChunks) << "ParallelForChunks of " << count << " chunks";
    const std::uint64_t generation = ++share_generation_;
    ParallelFor(shares, [this, count, shares, generation, &fn](std::size_t part, std::size_t) {
      for (std::size_t k = 0; k < shares; ++k) {
        const std::size_t share = (part + k) % shares;
        std::size_t chunk = 0;
        while (ClaimInShare(share, generation, count * share / shares, count * (share + 1) / shares,
                            &chunk)) {
          fn(chunk);
        }
      }
    });
  }

  static constexpr int kMaxThreads = 1024;

 private:
  using ChunkFunction = void (*)(void* callable, std::size_t begin, std::size_t end);

  static constexpr std::size_t kInlineBytes = 32;

  // ParallelForChunks: claims the next unstarted chunk of the share [begin, end) in call
  // `generation` (the first claim in a call starts the share); false when none is left.
  static constexpr std::size_t kMaxShareChunks = std::size_t{1} << 24;
  bool ClaimInShare(std::size_t share, std::uint64_t generation, std::size_t begin, std::size_t end,
                    std::size_t* chunk);

  // inline_bytes > 0: *callable is trivially copyable and that big; the job runs a copy of it.
  void Run(std::size_t n, void* callable, ChunkFunction function, std::size_t inline_bytes);
  void WorkerLoop(std::uint32_t index);
  std::uint64_t WaitForJob(std::uint64_t seen_word);
  // Claims chunk `chunk` of the job `word` unless a thread did, runs it and marks it done.
  bool TryRunChunk(std::uint64_t word, std::uint32_t chunk);
  // The caller's wait for every chunk but its own; runs those nobody claimed.
  void WaitForChunks(std::uint64_t word, std::uint32_t num_chunks);

  // The protocol, for a call on a pool of T threads, which splits into C <= T chunks: chunk 0 is
  // the caller's, chunk c the c-th worker's. The caller writes the job (below), publishes its word,
  // runs chunk 0, then waits for each chunk's done word; a worker that sees a new word claims its
  // own chunk (a compare-and-swap on its own line), runs it and stores the done word. The caller
  // takes over a chunk nobody claimed when it has waited a while (a worker asleep or descheduled).
  // In the usual case a call moves two cache lines between cores: the job line to each worker, and
  // each worker's done line back; the claim lines stay with their workers.

  // The job line: the job's word, counter (bits 16-63) | number of chunks (bits 0-15),
  // and its fields, written by the caller before it publishes the word (so that the worker's one
  // miss on the word brings them), read by a thread only after it claimed a chunk of that job (so
  // never while the caller rewrites them for the next job).
  alignas(64) std::atomic<std::uint64_t> job_word_{0};
  std::size_t n_ = 0;
  void* callable_ = nullptr;  // the caller's callable, or inline_callable_
  ChunkFunction function_ = nullptr;
  alignas(std::uint64_t) unsigned char inline_callable_[kInlineBytes];

  // One line per chunk for its claim and one for its done mark: the job word of the last job in
  // which that chunk was claimed, or finished. Indexed by chunk (= thread) number.
  struct alignas(64) LineWord {
    std::atomic<std::uint64_t> word{0};
  };
  std::unique_ptr<LineWord[]> claimed_;
  std::unique_ptr<LineWord[]> done_;
  // ParallelForChunks: share t's call generation (bits 24-63; wraps after 2^40 calls) | next
  // unstarted chunk (bits 0-23), on a line its owner claims from (so that on balanced work it
  // stays in the owner's cache); and the generation of the last call (the caller's).
  std::unique_ptr<LineWord[]> share_next_;
  std::uint64_t share_generation_ = 0;

  // Written rarely (a thread falls asleep, a chunk throws, the pool stops): shared by every core's
  // cache, so reading them each call costs nothing.
  alignas(64) std::atomic<int> sleeping_workers_{0};
  std::atomic<bool> caller_sleeping_{false};
  std::atomic<std::uint64_t> failed_word_{0};  // the word of the last job in which a chunk threw
  std::atomic<bool> stop_{false};

  alignas(64) std::atomic<bool> running_{false};  // a ParallelFor is in progress (misuse check)

  std::mutex mutex_;  // guards error_ and the sleeps on the two condition variables
  std::condition_variable job_published_;
  std::condition_variable chunks_done_;
  std::exception_ptr error_;

  std::vector<std::thread> workers_;
};

}  // namespace rlsf
