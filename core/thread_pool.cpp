#include "core/thread_pool.h"

#include <algorithm>
#include <chrono>
#include <string>

#include "core/check.h"
#include "core/error.h"

namespace rlsf {
namespace {

// How long an idle thread waits awake before it sleeps. A vector-env step comes every few to a few
// hundred microseconds (the policy runs in between): waiting awake that long keeps the next call at
// sub-microsecond latency, while a sleep and futex wake-up costs 5-50 us. Longer pauses (logging,
// learner updates) put the threads to sleep, so an idle pool uses no CPU. The first kPauseBudget
// is a busy spin; after it the thread yields between looks, so that on an oversubscribed machine
// the thread it waits for (or anyone else) gets the core.
constexpr std::chrono::microseconds kPauseBudget{20};
constexpr std::chrono::microseconds kAwakeBudget{200};
// Clock reads are ~20 ns: look at the clock once every this many pauses.
constexpr int kPausesPerClockRead = 64;

void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}

constexpr std::uint64_t kChunkMask = 0xffff;

std::uint32_t Generation(std::uint64_t word) { return static_cast<std::uint32_t>(word >> 32); }
std::uint32_t NextChunk(std::uint64_t word) {
  return static_cast<std::uint32_t>((word >> 16) & kChunkMask);
}
std::uint32_t NumChunks(std::uint64_t word) {
  return static_cast<std::uint32_t>(word & kChunkMask);
}
std::uint64_t JobWord(std::uint32_t generation, std::uint32_t num_chunks) {
  return (static_cast<std::uint64_t>(generation) << 32) | num_chunks;
}

// Waits awake until done() or the budget is spent; returns done().
template <typename Done>
bool SpinUntil(Done done) {
  const auto start = std::chrono::steady_clock::now();
  for (;;) {
    for (int i = 0; i < kPausesPerClockRead; ++i) {
      if (done()) return true;
      CpuRelax();
    }
    const auto waited = std::chrono::steady_clock::now() - start;
    if (waited >= kAwakeBudget) return done();
    if (waited >= kPauseBudget) std::this_thread::yield();
  }
}

}  // namespace

int ThreadPool::DefaultThreadCount() {
  const unsigned count = std::thread::hardware_concurrency();
  return count == 0 ? 1 : static_cast<int>(std::min<unsigned>(count, kMaxThreads));
}

ThreadPool::ThreadPool(int num_threads) {
  if (num_threads < 1 || num_threads > kMaxThreads) {
    throw InputError("threads", std::to_string(num_threads),
                     "an integer in [1, " + std::to_string(kMaxThreads) + "]");
  }
  workers_.reserve(static_cast<std::size_t>(num_threads - 1));
  for (int i = 1; i < num_threads; ++i) workers_.emplace_back([this] { WorkerLoop(); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_.store(true);
  }
  job_published_.notify_all();
  for (std::thread& worker : workers_) worker.join();
}

void ThreadPool::Run(std::size_t n, void* callable, ChunkFunction function) {
  if (n == 0) return;
  bool expected = false;
  RLSF_CHECK(running_.compare_exchange_strong(expected, true))
      << "ThreadPool::ParallelFor called while another call runs (nested or concurrent)";
  struct Finish {
    std::atomic<bool>* running;
    ~Finish() { running->store(false, std::memory_order_relaxed); }
  } finish{&running_};
  const std::size_t num_chunks = std::min<std::size_t>(n, workers_.size() + 1);
  if (num_chunks == 1) {
    function(callable, 0, n);  // one chunk: no hand-over, the exception (if any) passes as is
    return;
  }
  n_ = n;
  num_chunks_ = static_cast<std::uint32_t>(num_chunks);
  callable_ = callable;
  function_ = function;
  failed_.store(false, std::memory_order_relaxed);
  chunks_left_.store(num_chunks_, std::memory_order_relaxed);
  const std::uint64_t word = JobWord(Generation(job_word_.load()) + 1, num_chunks_);
  // seq_cst store then seq_cst load of sleeping_workers_ (and the reverse order in WaitForJob):
  // either the worker sees the new job or we see it asleep and wake it.
  job_word_.store(word);
  if (sleeping_workers_.load() > 0) {
    { std::lock_guard<std::mutex> lock(mutex_); }
    job_published_.notify_all();
  }
  RunChunks(word);
  WaitForChunks();
  if (failed_.load(std::memory_order_relaxed)) {
    std::exception_ptr error;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      std::swap(error, error_);
    }
    std::rethrow_exception(error);
  }
}

void ThreadPool::RunChunks(std::uint64_t word) {
  const std::uint32_t generation = Generation(word);
  while (Generation(word) == generation && NextChunk(word) < NumChunks(word)) {
    // A successful claim of generation g means job g is not finished (this chunk is not), so the
    // job fields still describe it; the acquire pairs with the caller's publishing store.
    if (job_word_.compare_exchange_weak(word, word + (std::uint64_t{1} << 16),
                                        std::memory_order_acquire, std::memory_order_acquire)) {
      RunChunk(NextChunk(word));
      word = job_word_.load(std::memory_order_acquire);
    }
  }
}

void ThreadPool::RunChunk(std::uint32_t chunk) {
  const std::size_t base = n_ / num_chunks_;
  const std::size_t extra = n_ % num_chunks_;  // the first `extra` chunks hold one more
  const std::size_t begin = chunk * base + std::min<std::size_t>(chunk, extra);
  const std::size_t end = begin + base + (chunk < extra ? 1 : 0);
  if (!failed_.load(std::memory_order_relaxed)) {
    try {
      function_(callable_, begin, end);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!error_) error_ = std::current_exception();
      failed_.store(true, std::memory_order_relaxed);
    }
  }
  // The last chunk wakes the caller if it sleeps (seq_cst pairs with WaitForChunks).
  if (chunks_left_.fetch_sub(1) == 1 && caller_sleeping_.load()) {
    { std::lock_guard<std::mutex> lock(mutex_); }
    chunks_done_.notify_one();
  }
}

void ThreadPool::WaitForChunks() {
  const auto done = [this] { return chunks_left_.load(std::memory_order_acquire) == 0; };
  if (SpinUntil(done)) return;
  std::unique_lock<std::mutex> lock(mutex_);
  caller_sleeping_.store(true);
  chunks_done_.wait(lock, [this] { return chunks_left_.load() == 0; });
  caller_sleeping_.store(false);
}

std::uint64_t ThreadPool::WaitForJob(std::uint32_t seen_generation) {
  std::uint64_t word = 0;
  const auto published = [&] {
    word = job_word_.load(std::memory_order_acquire);
    return Generation(word) != seen_generation || stop_.load(std::memory_order_relaxed);
  };
  if (SpinUntil(published)) return word;
  std::unique_lock<std::mutex> lock(mutex_);
  sleeping_workers_.fetch_add(1);
  job_published_.wait(lock, [&] {
    word = job_word_.load();
    return Generation(word) != seen_generation || stop_.load();
  });
  sleeping_workers_.fetch_sub(1);
  return word;
}

void ThreadPool::WorkerLoop() {
  std::uint32_t seen_generation = 0;
  for (;;) {
    const std::uint64_t word = WaitForJob(seen_generation);
    if (stop_.load()) return;
    seen_generation = Generation(word);
    RunChunks(word);
  }
}

}  // namespace rlsf
