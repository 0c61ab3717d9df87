#include "core/thread_pool.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "core/error.h"

namespace rlsf {
namespace {

using Chunk = std::pair<std::size_t, std::size_t>;

std::vector<Chunk> RecordChunks(ThreadPool& pool, std::size_t n, std::vector<int>* visits) {
  std::mutex mutex;
  std::vector<Chunk> chunks;
  visits->assign(n, 0);
  pool.ParallelFor(n, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) ++(*visits)[i];  // disjoint chunks: no race
    std::lock_guard<std::mutex> lock(mutex);
    chunks.emplace_back(begin, end);
  });
  std::sort(chunks.begin(), chunks.end());
  return chunks;
}

TEST(ThreadPoolTest, CoversEveryIndexOnceInNearEqualContiguousChunks) {
  for (const int threads : {1, 2, 3, 4}) {
    ThreadPool pool(threads);
    EXPECT_EQ(pool.num_threads(), threads);
    for (const std::size_t n : {1u, 2u, 3u, 5u, 7u, 64u, 1001u}) {
      std::vector<int> visits;
      const std::vector<Chunk> chunks = RecordChunks(pool, n, &visits);
      EXPECT_EQ(visits, std::vector<int>(n, 1)) << threads << " threads, n = " << n;
      const std::size_t expected_chunks = std::min<std::size_t>(n, threads);
      ASSERT_EQ(chunks.size(), expected_chunks) << threads << " threads, n = " << n;
      for (std::size_t c = 0; c < chunks.size(); ++c) {
        EXPECT_EQ(chunks[c].first, c == 0 ? 0 : chunks[c - 1].second);
        const std::size_t size = chunks[c].second - chunks[c].first;
        EXPECT_TRUE(size == n / expected_chunks || size == n / expected_chunks + 1) << size;
      }
      EXPECT_EQ(chunks.back().second, n);
    }
  }
}

TEST(ThreadPoolTest, ZeroItemsCallsNothing) {
  ThreadPool pool(2);
  int calls = 0;
  pool.ParallelFor(0, [&](std::size_t, std::size_t) { ++calls; });
  EXPECT_EQ(calls, 0);
}

TEST(ThreadPoolTest, ChunksRunConcurrently) {
  // Each chunk waits until both have started: a pool that ran them one after the other would
  // time out here instead.
  ThreadPool pool(2);
  std::atomic<int> started{0};
  std::atomic<int> saw_both{0};
  pool.ParallelFor(2, [&](std::size_t, std::size_t) {
    started.fetch_add(1);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (started.load() < 2 && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::yield();
    }
    if (started.load() == 2) saw_both.fetch_add(1);
  });
  EXPECT_EQ(saw_both.load(), 2);
}

TEST(ThreadPoolTest, RethrowsAWorkersExceptionAndStaysUsable) {
  ThreadPool pool(4);
  for (int round = 0; round < 50; ++round) {
    // Chunk 3 may run on any thread; its exception must reach the caller.
    EXPECT_THROW(pool.ParallelFor(4,
                                  [](std::size_t begin, std::size_t) {
                                    if (begin == 3) throw std::runtime_error("chunk 3");
                                  }),
                 std::runtime_error);
  }
  try {
    pool.ParallelFor(8, [](std::size_t, std::size_t) { throw std::invalid_argument("every"); });
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "every");
  }
  std::vector<int> visits;
  RecordChunks(pool, 100, &visits);
  EXPECT_EQ(visits, std::vector<int>(100, 1));
}

TEST(ThreadPoolTest, SingleThreadRunsInlineAndPassesExceptions) {
  ThreadPool pool(1);
  const std::thread::id caller = std::this_thread::get_id();
  std::thread::id ran_on;
  pool.ParallelFor(10, [&](std::size_t, std::size_t) { ran_on = std::this_thread::get_id(); });
  EXPECT_EQ(ran_on, caller);
  EXPECT_THROW(pool.ParallelFor(3, [](std::size_t, std::size_t) { throw InputError("x"); }),
               InputError);
}

TEST(ThreadPoolTest, ManyShortCallsAllComplete) {
  for (const int threads : {2, 3}) {
    ThreadPool pool(threads);
    std::vector<long> values(16, 0);
    for (int call = 0; call < 20000; ++call) {
      pool.ParallelFor(values.size(), [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) values[i] += static_cast<long>(i);
      });
    }
    for (std::size_t i = 0; i < values.size(); ++i) EXPECT_EQ(values[i], 20000L * long(i));
  }
}

TEST(ThreadPoolTest, SleepingWorkersWakeForTheNextCall) {
  ThreadPool pool(3);
  for (int round = 0; round < 5; ++round) {
    // Longer than the spin budget, so that the workers (and then the caller) go to sleep.
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::vector<int> visits;
    const std::vector<Chunk> chunks = RecordChunks(pool, 30, &visits);
    EXPECT_EQ(visits, std::vector<int>(30, 1));
    EXPECT_EQ(chunks.size(), 3u);
  }
  // A chunk that outlasts the spin budget puts the caller to sleep until the last chunk ends.
  std::atomic<int> done{0};
  pool.ParallelFor(3, [&](std::size_t begin, std::size_t) {
    if (begin == 2) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    done.fetch_add(1);
  });
  EXPECT_EQ(done.load(), 3);
}

TEST(ThreadPoolTest, TheCallerRunsTheFirstChunk) {
  // Chunk c belongs to thread c; the caller is thread 0, and only the caller takes over chunks,
  // so chunk 0 never runs elsewhere, whether the workers are awake or asleep.
  ThreadPool pool(3);
  const std::thread::id caller = std::this_thread::get_id();
  int elsewhere = 0;
  for (int call = 0; call < 2000; ++call) {
    if (call % 500 == 499) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    pool.ParallelFor(3, [&](std::size_t begin, std::size_t) {
      if (begin == 0 && std::this_thread::get_id() != caller) ++elsewhere;
    });
  }
  EXPECT_EQ(elsewhere, 0);
}

TEST(ThreadPoolTest, LargeOrNonTrivialCallablesRunInPlace) {
  // Small trivially copyable callables travel in the job's cache line; larger ones, and those
  // with a non-trivial copy, are called where they are. Every kind must cover [0, n) once and see
  // its own captured values.
  ThreadPool pool(2);
  for (int call = 0; call < 200; ++call) {
    const std::vector<int> offsets(64, call);  // captured by value: a non-trivial copy
    std::vector<long> sums(64, 0);
    long* out = sums.data();
    pool.ParallelFor(64, [offsets, out](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) out[i] += offsets[i] + static_cast<long>(i);
    });
    struct Big {
      long values[8];
    };
    Big big{};
    for (long& v : big.values) v = call;
    pool.ParallelFor(8, [big, out](std::size_t begin, std::size_t end) {  // 72 bytes, trivial
      for (std::size_t i = begin; i < end; ++i) out[i] += big.values[i];
    });
    for (std::size_t i = 0; i < sums.size(); ++i) {
      ASSERT_EQ(sums[i], call + static_cast<long>(i) + (i < 8 ? call : 0)) << "call " << call;
    }
  }
}

TEST(ThreadPoolTest, ParallelForChunksRunsEveryChunkOnce) {
  for (const int threads : {1, 2, 3}) {
    ThreadPool pool(threads);
    for (const std::size_t count : {0, 1, 2, 5, 64, 1000}) {
      for (int call = 0; call < 20; ++call) {
        std::vector<std::atomic<int>> runs(count);
        pool.ParallelForChunks(count, [&](std::size_t c) { runs[c].fetch_add(1); });
        for (std::size_t c = 0; c < count; ++c) {
          ASSERT_EQ(runs[c].load(), 1) << threads << " threads, count " << count << ", chunk " << c;
        }
      }
    }
  }
}

TEST(ThreadPoolTest, ParallelForChunksHandsASlowThreadsChunksToTheOthers) {
  // Chunks 4-7 are the worker's share; the worker sleeps in chunk 4, so the caller, done with
  // chunks 0-3 in microseconds, takes chunks 5-7, which nobody has started.
  ThreadPool pool(2);
  const std::thread::id caller = std::this_thread::get_id();
  std::vector<std::thread::id> ran_on(8);
  pool.ParallelForChunks(8, [&](std::size_t c) {
    ran_on[c] = std::this_thread::get_id();
    if (c == 4 && ran_on[c] != caller) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  });
  for (std::size_t c = 0; c < 4; ++c) EXPECT_EQ(ran_on[c], caller) << "chunk " << c;
  for (std::size_t c = 5; c < 8; ++c) EXPECT_EQ(ran_on[c], caller) << "chunk " << c;
}

TEST(ThreadPoolTest, ParallelForChunksPassesExceptions) {
  ThreadPool pool(2);
  for (int call = 0; call < 20; ++call) {
    EXPECT_THROW(pool.ParallelForChunks(16,
                                        [](std::size_t c) {
                                          if (c == 11) throw std::runtime_error("chunk 11");
                                        }),
                 std::runtime_error);
  }
  std::atomic<int> total{0};
  pool.ParallelForChunks(16, [&](std::size_t c) { total += static_cast<int>(c); });
  EXPECT_EQ(total.load(), 120);
}

TEST(ThreadPoolTest, RejectsThreadCountsOutOfRange) {
  for (const int bad : {0, -1, ThreadPool::kMaxThreads + 1}) {
    try {
      ThreadPool pool(bad);
      ADD_FAILURE() << bad << " accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), "threads");
      EXPECT_EQ(e.value(), std::to_string(bad));
    }
  }
}

TEST(ThreadPoolTest, DefaultIsTheHardwareConcurrency) {
  const unsigned hardware = std::thread::hardware_concurrency();
  EXPECT_EQ(ThreadPool::DefaultThreadCount(), hardware == 0 ? 1 : static_cast<int>(hardware));
  ThreadPool pool;
  EXPECT_EQ(pool.num_threads(), ThreadPool::DefaultThreadCount());
}

TEST(ThreadPoolTest, AutoIsTheEnvironmentsCountOrTheHardwares) {
  ::unsetenv(ThreadPool::kAutoThreadsVariable);
  EXPECT_EQ(ThreadPool::AutoThreadCount(), ThreadPool::DefaultThreadCount());
  ::setenv(ThreadPool::kAutoThreadsVariable, "3", 1);
  EXPECT_EQ(ThreadPool::AutoThreadCount(), 3);
  for (const char* bad : {"0", "-1", "2x", "", "100000"}) {
    ::setenv(ThreadPool::kAutoThreadsVariable, bad, 1);
    try {
      ThreadPool::AutoThreadCount();
      ADD_FAILURE() << "'" << bad << "' accepted";
    } catch (const InputError& e) {
      EXPECT_NE(e.field().find(ThreadPool::kAutoThreadsVariable), std::string::npos);
      EXPECT_EQ(e.value(), bad);
    }
  }
  ::unsetenv(ThreadPool::kAutoThreadsVariable);
}

TEST(ThreadPoolDeathTest, NestedCallAborts) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  ThreadPool pool(1);
  EXPECT_DEATH(pool.ParallelFor(1,
                                [&](std::size_t, std::size_t) {
                                  pool.ParallelFor(1, [](std::size_t, std::size_t) {});
                                }),
               "another call runs");
}

}  // namespace
}  // namespace rlsf
