#include "core/thread_pool.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdlib>
#include <cstring>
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

std::uint32_t NumChunks(std::uint64_t word) {
  return static_cast<std::uint32_t>(word & kChunkMask);
}

// Pauses until done(); at every clock read (every kPausesPerClockRead pauses) it calls
// look_around() and, after kPauseBudget, yields between looks. Returns done() as it is once
// kAwakeBudget has passed.
template <typename Done, typename LookAround>
bool SpinUntil(Done done, LookAround look_around) {
  const auto start = std::chrono::steady_clock::now();
  for (;;) {
    for (int i = 0; i < kPausesPerClockRead; ++i) {
      if (done()) return true;
      CpuRelax();
    }
    look_around();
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

int ThreadPool::AutoThreadCount() {
  const char* value = std::getenv(kAutoThreadsVariable);
  if (value == nullptr) return DefaultThreadCount();
  const std::string text(value);
  int count = 0;
  const auto parsed = std::from_chars(text.data(), text.data() + text.size(), count);
  if (parsed.ec != std::errc() || parsed.ptr != text.data() + text.size() || count < 1 ||
      count > kMaxThreads) {
    throw InputError(std::string("environment variable ") + kAutoThreadsVariable, text,
                     "an integer in [1, " + std::to_string(kMaxThreads) +
                         "] (the count `threads: auto` means), or unset");
  }
  return count;
}

ThreadPool::ThreadPool(int num_threads) {
  if (num_threads < 1 || num_threads > kMaxThreads) {
    throw InputError("threads", std::to_string(num_threads),
                     "an integer in [1, " + std::to_string(kMaxThreads) + "]");
  }
  static_assert(sizeof(job_word_) + sizeof(n_) + sizeof(callable_) + sizeof(function_) +
                        sizeof(inline_callable_) <=
                    64,
                "the job's word, fields and inline callable share one cache line");
  const auto count = static_cast<std::size_t>(num_threads);
  claimed_ = std::make_unique<LineWord[]>(count);
  done_ = std::make_unique<LineWord[]>(count);
  share_next_ = std::make_unique<LineWord[]>(count);
  workers_.reserve(count - 1);
  for (std::uint32_t i = 1; i < count; ++i) workers_.emplace_back([this, i] { WorkerLoop(i); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_.store(true);
  }
  job_published_.notify_all();
  for (std::thread& worker : workers_) worker.join();
}

void ThreadPool::Run(std::size_t n, void* callable, ChunkFunction function,
                     std::size_t inline_bytes) {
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
  if (inline_bytes > 0) {
    std::memcpy(inline_callable_, callable, inline_bytes);
    callable_ = inline_callable_;
  } else {
    callable_ = callable;
  }
  function_ = function;
  const std::uint64_t word =
      ((job_word_.load(std::memory_order_relaxed) | kChunkMask) + 1) | num_chunks;
  // seq_cst store then seq_cst load of sleeping_workers_ (and the reverse order in WaitForJob):
  // either the worker sees the new job or we see it asleep and wake it.
  job_word_.store(word);
  if (sleeping_workers_.load() > 0) {
    { std::lock_guard<std::mutex> lock(mutex_); }
    job_published_.notify_all();
  }
  TryRunChunk(word, 0);
  WaitForChunks(word, static_cast<std::uint32_t>(num_chunks));
  if (failed_word_.load(std::memory_order_relaxed) == word) {
    std::exception_ptr error;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      std::swap(error, error_);
    }
    std::rethrow_exception(error);
  }
}

bool ThreadPool::TryRunChunk(std::uint64_t word, std::uint32_t chunk) {
  // Words only grow: a claim older than `word` means the chunk is free in this job. A successful
  // claim means job `word` is not finished (this chunk is not), so the job fields still describe
  // it; the worker's acquire load of the word (or the caller's own writes) made them visible.
  std::atomic<std::uint64_t>& claim = claimed_[chunk].word;
  std::uint64_t seen = claim.load(std::memory_order_relaxed);
  if (seen >= word || !claim.compare_exchange_strong(seen, word, std::memory_order_relaxed)) {
    return false;
  }
  const std::uint32_t num_chunks = NumChunks(word);
  const std::size_t base = n_ / num_chunks;
  const std::size_t extra = n_ % num_chunks;  // the first `extra` chunks hold one more
  const std::size_t begin = chunk * base + std::min<std::size_t>(chunk, extra);
  const std::size_t end = begin + base + (chunk < extra ? 1 : 0);
  if (failed_word_.load(std::memory_order_relaxed) != word) {
    try {
      function_(callable_, begin, end);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!error_) error_ = std::current_exception();
      failed_word_.store(word, std::memory_order_relaxed);
    }
  }
  // seq_cst store, then seq_cst load of caller_sleeping_ (the reverse order in WaitForChunks):
  // either the caller sees the mark or we see it asleep and wake it.
  done_[chunk].word.store(word);
  if (chunk != 0 && caller_sleeping_.load()) {
    { std::lock_guard<std::mutex> lock(mutex_); }
    chunks_done_.notify_one();
  }
  return true;
}

bool ThreadPool::ClaimInShare(std::size_t share, std::uint64_t generation, std::size_t begin,
                              std::size_t end, std::size_t* chunk) {
  constexpr std::uint64_t kIndexMask = kMaxShareChunks - 1;
  const std::uint64_t tag = generation << 24;  // this call's generation, in bits 24-63
  std::atomic<std::uint64_t>& next = share_next_[share].word;
  std::uint64_t word = next.load(std::memory_order_relaxed);
  for (;;) {
    std::uint64_t index = 0;
    if ((word & ~kIndexMask) != tag) {
      index = begin;  // an earlier call's word: nobody has started the share in this call
    } else {
      index = word & kIndexMask;
      if (index >= end) return false;
    }
    if (next.compare_exchange_weak(word, tag | (index + 1), std::memory_order_relaxed)) {
      *chunk = index;
      return true;
    }
  }
}

void ThreadPool::WaitForChunks(std::uint64_t word, std::uint32_t num_chunks) {
  for (std::uint32_t c = 1; c < num_chunks; ++c) {
    std::atomic<std::uint64_t>& mark = done_[c].word;
    const auto done = [&] { return mark.load(std::memory_order_acquire) == word; };
    // A worker asleep or descheduled may not have claimed its chunk yet: after each round of
    // pauses, run any chunk nobody claimed (reading a claim line only then, so that in the usual
    // case it stays in its worker's cache).
    const auto take_unclaimed = [&] {
      for (std::uint32_t k = c; k < num_chunks; ++k) TryRunChunk(word, k);
    };
    if (SpinUntil(done, take_unclaimed)) continue;
    take_unclaimed();  // before sleeping: a chunk nobody claimed would never be marked done
    std::unique_lock<std::mutex> lock(mutex_);
    caller_sleeping_.store(true);
    chunks_done_.wait(lock, [&] { return mark.load() == word; });
    caller_sleeping_.store(false);
  }
}

std::uint64_t ThreadPool::WaitForJob(std::uint64_t seen_word) {
  std::uint64_t word = 0;
  const auto published = [&] {
    word = job_word_.load(std::memory_order_acquire);
    return word != seen_word || stop_.load(std::memory_order_relaxed);
  };
  if (SpinUntil(published, [] {})) return word;
  std::unique_lock<std::mutex> lock(mutex_);
  sleeping_workers_.fetch_add(1);
  job_published_.wait(lock, [&] {
    word = job_word_.load();
    return word != seen_word || stop_.load();
  });
  sleeping_workers_.fetch_sub(1);
  return word;
}

void ThreadPool::WorkerLoop(std::uint32_t index) {
  std::uint64_t seen_word = 0;
  for (;;) {
    seen_word = WaitForJob(seen_word);
    if (stop_.load()) return;
    if (index < NumChunks(seen_word)) TryRunChunk(seen_word, index);
  }
}

}  // namespace rlsf
