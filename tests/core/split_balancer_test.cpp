#include "core/split_balancer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

namespace rlsf {
namespace {

// A machine on which part p's items cost cost[p] seconds each and part p starts start[p] after the
// call does.
struct Machine {
  std::vector<double> cost;
  std::vector<double> start;
};

// One call at the balancer's current split: what the caller would measure. Returns Update's value.
bool Call(const Machine& m, SplitBalancer* split) {
  const std::size_t n = m.cost.size();
  std::vector<double> starts(n), ends(n);
  for (std::size_t p = 0; p < n; ++p) {
    starts[p] = m.start[p];
    ends[p] = m.start[p] + m.cost[p] * split->size(static_cast<int>(p));
  }
  return split->Update(starts, ends);
}

std::vector<int> Sizes(const SplitBalancer& split) {
  std::vector<int> sizes;
  for (int p = 0; p < split.parts(); ++p) sizes.push_back(split.size(p));
  return sizes;
}

void Settle(const Machine& m, SplitBalancer* split) {
  for (int call = 0; call < 20; ++call) Call(m, split);
}

constexpr double kUs = 1e-6;

TEST(SplitBalancerTest, StartsFromNearEqualParts) {
  const SplitBalancer split(10, 3);
  EXPECT_EQ(split.items(), 10);
  EXPECT_EQ(split.parts(), 3);
  EXPECT_EQ(split.begin(0), 0);
  EXPECT_EQ(split.begin(1), 3);
  EXPECT_EQ(split.begin(2), 6);
  EXPECT_EQ(split.begin(3), 10);
}

TEST(SplitBalancerTest, EqualThreadsWithoutLatencyKeepTheEqualSplit) {
  SplitBalancer split(64, 2);
  const Machine m{{0.08 * kUs, 0.08 * kUs}, {0.0, 0.0}};
  for (int call = 0; call < 20; ++call) EXPECT_FALSE(Call(m, &split)) << "call " << call;
  EXPECT_EQ(Sizes(split), (std::vector<int>{32, 32}));
}

TEST(SplitBalancerTest, ASlowerThreadGetsFewerItems) {
  SplitBalancer split(60, 2);
  const Machine m{{0.1 * kUs, 0.2 * kUs}, {0.0, 0.0}};
  EXPECT_FALSE(Call(m, &split));  // a new split is taken when two calls in a row ask for it
  EXPECT_TRUE(Call(m, &split));
  Settle(m, &split);
  EXPECT_EQ(Sizes(split), (std::vector<int>{40, 20}));  // both finish at 4 us
}

TEST(SplitBalancerTest, AWorkersLateStartGoesToTheCaller) {
  SplitBalancer split(64, 2);
  // Equal speeds; the worker starts 1 us late: the caller takes 10 items more than the worker.
  const Machine m{{0.1 * kUs, 0.1 * kUs}, {0.0, 1.0 * kUs}};
  Settle(m, &split);
  EXPECT_EQ(Sizes(split), (std::vector<int>{37, 27}));
}

TEST(SplitBalancerTest, SharesFollowTheSpeedsOfThreeThreads) {
  SplitBalancer split(50, 3);
  const Machine m{{1 * kUs, 1 * kUs, 2 * kUs}, {0.0, 0.0, 0.0}};
  Settle(m, &split);
  EXPECT_EQ(Sizes(split), (std::vector<int>{20, 20, 10}));
}

TEST(SplitBalancerTest, AVerySlowThreadKeepsOneItem) {
  SplitBalancer split(64, 3);
  const Machine m{{1 * kUs, 1000 * kUs, 1 * kUs}, {0.0, 0.0, 0.0}};
  Settle(m, &split);
  EXPECT_EQ(Sizes(split), (std::vector<int>{32, 1, 31}));
}

TEST(SplitBalancerTest, OneSlowCallDoesNotMoveTheSplit) {
  SplitBalancer split(64, 2);
  const Machine even{{0.1 * kUs, 0.1 * kUs}, {0.0, 0.0}};
  Settle(even, &split);
  // A worker preempted in one call: ten times slower, once.
  const Machine preempted{{0.1 * kUs, 1.0 * kUs}, {0.0, 0.0}};
  EXPECT_FALSE(Call(preempted, &split));
  EXPECT_FALSE(Call(even, &split));
  EXPECT_EQ(Sizes(split), (std::vector<int>{32, 32}));
  // Slower for good: the median follows once most of the calls it keeps were slow, and the split
  // one call later, when a second call asks for the same split.
  for (std::size_t call = 0; call < SplitBalancer::kHistory / 2; ++call) {
    EXPECT_FALSE(Call(preempted, &split)) << "slow call " << call;
  }
  EXPECT_TRUE(Call(preempted, &split));
  EXPECT_GT(split.size(0), 50);
}

TEST(SplitBalancerTest, MovesForAGainOfTenPercentOrEvery64thCall) {
  SplitBalancer split(200, 2);
  // A 15% slower worker: 107 / 93 would shorten the call by 7%, not worth moving items at once.
  const Machine slower{{1 * kUs, 1.15 * kUs}, {0.0, 0.0}};
  for (std::size_t call = 1; call < SplitBalancer::kFreeMoveEvery; ++call) {
    ASSERT_FALSE(Call(slower, &split)) << "call " << call;
  }
  EXPECT_EQ(Sizes(split), (std::vector<int>{100, 100}));
  // The 64th call takes any gain.
  EXPECT_TRUE(Call(slower, &split));
  EXPECT_EQ(Sizes(split), (std::vector<int>{107, 93}));
  // 50% slower: 120 / 80 shortens the call by 14%, at once (once two calls agree).
  Settle(Machine{{1 * kUs, 1.5 * kUs}, {0.0, 0.0}}, &split);
  EXPECT_EQ(Sizes(split), (std::vector<int>{120, 80}));
}

TEST(SplitBalancerTest, ResetForgetsTheTimings) {
  SplitBalancer split(60, 2);
  Settle(Machine{{0.1 * kUs, 0.2 * kUs}, {0.0, 0.0}}, &split);
  ASSERT_EQ(split.size(0), 40);
  split.Reset();
  EXPECT_EQ(Sizes(split), (std::vector<int>{30, 30}));
  // The old timings are gone: one call on equal threads keeps the equal split.
  EXPECT_FALSE(Call(Machine{{0.1 * kUs, 0.1 * kUs}, {0.0, 0.0}}, &split));
}

TEST(SplitBalancerTest, OutOfOrderClockReadsCountAsZero) {
  SplitBalancer split(8, 2);
  // The worker "ended before it started" (a zero-cost part that starts late) and the caller
  // "started before the call": the split stays a split of 8 items, each part one at least.
  const std::vector<double> starts = {-1 * kUs, 2 * kUs}, ends = {1 * kUs, 1 * kUs};
  split.Update(starts, ends);
  EXPECT_EQ(split.size(0) + split.size(1), 8);
  EXPECT_GE(split.size(1), 1);
  EXPECT_GE(split.size(0), 1);
}

TEST(SplitBalancerTest, OnePartNeverMoves) {
  SplitBalancer split(5, 1);
  const std::vector<double> starts = {0.0}, ends = {1 * kUs};
  EXPECT_FALSE(split.Update(starts, ends));
  EXPECT_EQ(split.size(0), 5);
}

TEST(SplitBalancerDeathTest, RejectsFewerItemsThanParts) {
  EXPECT_DEATH(SplitBalancer(2, 3), "2 items in 3 parts");
  EXPECT_DEATH(SplitBalancer(4, 0), "4 items in 0 parts");
}

}  // namespace
}  // namespace rlsf
