#include "envs/vector_env.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <new>
#include <thread>
#include <vector>

#include "core/error.h"
#include "core/random.h"
#include "envs/classic/pendulum.h"
#include "envs/registry.h"
#include "tests/envs/trajectory_hash.h"

// Counts heap allocations while `counting` is set, to assert that stepping allocates nothing.
namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
void* Allocate(std::size_t size, std::size_t alignment) {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1);
  const std::size_t rounded = (size + alignment - 1) / alignment * alignment;
  void* p = alignment <= alignof(std::max_align_t) ? std::malloc(size == 0 ? 1 : size)
                                                   : std::aligned_alloc(alignment, rounded);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t size) { return Allocate(size, alignof(std::max_align_t)); }
void* operator new[](std::size_t size) { return Allocate(size, alignof(std::max_align_t)); }
void* operator new(std::size_t size, std::align_val_t a) {
  return Allocate(size, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t size, std::align_val_t a) {
  return Allocate(size, static_cast<std::size_t>(a));
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace rlsf::envs {
namespace {

const TrueCostAccess kCostAccess = TrueCostAccess::Grant();

// A deterministic action for slot `slot` at step `step`, covering the torque range.
double TestTorque(int slot, int step) { return 2.5 * std::sin(0.37 * step + 1.3 * slot); }

std::vector<double> TestActions(int num_envs, int step) {
  std::vector<double> actions(static_cast<std::size_t>(num_envs));
  for (int i = 0; i < num_envs; ++i) actions[static_cast<std::size_t>(i)] = TestTorque(i, step);
  return actions;
}

std::vector<double> ResetObservation(const Environment& env, std::uint64_t seed) {
  auto state = env.NewState();
  std::vector<double> observation(static_cast<std::size_t>(env.spec().obs_dim));
  env.Reset(seed, state.get(), observation);
  return observation;
}

std::vector<double> ToVector(std::span<const double> values) {
  return std::vector<double>(values.begin(), values.end());
}

TEST(VectorEnvTest, StartsFromEachSlotsFirstEpisodeSeed) {
  const Pendulum env(false);
  ThreadPool pool(2);
  VectorEnv vec(env, 4, 99, &pool);
  EXPECT_EQ(vec.num_envs(), 4);
  EXPECT_EQ(vec.observations().size(), 4u * 3u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(ToVector(vec.observation(i)), ResetObservation(env, EpisodeSeed(99, i, 0))) << i;
  }
  EXPECT_NE(ToVector(vec.observation(0)), ToVector(vec.observation(1)));
  EXPECT_NE(EpisodeSeed(99, 0, 1), EpisodeSeed(99, 1, 0));
  EXPECT_NE(EpisodeSeed(99, 0, 0), EpisodeSeed(98, 0, 0));
}

TEST(VectorEnvTest, MatchesSingleStatesSteppedByHandAcrossAutoResets) {
  const Pendulum env(true);
  ThreadPool pool(2);
  const int n = 3;
  VectorEnv vec(env, n, 5, &pool);
  std::vector<std::unique_ptr<State>> states;
  std::vector<Transition> expected(n, Transition(3));
  std::vector<std::uint64_t> episode(n, 0);
  for (int i = 0; i < n; ++i) {
    states.push_back(env.NewState());
    env.Reset(EpisodeSeed(5, i, 0), states.back().get(), expected[i].observation);
  }
  for (int step = 0; step < 450; ++step) {  // crosses the resets at steps 200 and 400
    // One array for both: recomputing the torques could differ in the last bit (FMA contraction).
    const std::vector<double> actions = TestActions(n, step);
    vec.Step(actions);
    for (int i = 0; i < n; ++i) {
      const double action[] = {actions[i]};
      env.Step(action, states[i].get(), &expected[i]);
      const Transition& got = vec.transitions()[i];
      ASSERT_EQ(got.observation, expected[i].observation) << "slot " << i << " step " << step;
      ASSERT_EQ(got.reward, expected[i].reward);
      ASSERT_EQ(got.true_cost(kCostAccess), expected[i].true_cost(kCostAccess));
      ASSERT_EQ(got.truncated, expected[i].truncated);
      if (expected[i].truncated) {
        std::vector<double> first(3);
        env.Reset(EpisodeSeed(5, i, ++episode[i]), states[i].get(), first);
        ASSERT_EQ(ToVector(vec.observation(i)), first);
      } else {
        ASSERT_EQ(ToVector(vec.observation(i)), expected[i].observation);
      }
    }
  }
  EXPECT_EQ(vec.total_steps(), 450u * n);
}

TEST(VectorEnvTest, AutoResetKeepsTheFinalTransitionAndActsOnTheResetObservation) {
  const Pendulum env(false);
  ThreadPool pool(1);
  VectorEnv vec(env, 2, 17, &pool);
  for (int step = 0; step < 199; ++step) vec.Step(TestActions(2, step));
  const std::vector<double> before_last = ToVector(vec.observations());
  vec.Step(TestActions(2, 199));
  for (int i = 0; i < 2; ++i) {
    const Transition& last = vec.transitions()[i];
    EXPECT_TRUE(last.truncated);
    EXPECT_FALSE(last.terminated);
    // The final observation follows from the previous one, not from the reset.
    EXPECT_NE(last.observation, ResetObservation(env, EpisodeSeed(17, i, 1)));
    EXPECT_NE(last.observation,
              std::vector<double>(before_last.begin() + 3 * i, before_last.begin() + 3 * i + 3));
    EXPECT_EQ(ToVector(vec.observation(i)), ResetObservation(env, EpisodeSeed(17, i, 1)));
  }
  vec.Step(TestActions(2, 200));
  EXPECT_FALSE(vec.transitions()[0].truncated);
}

TEST(VectorEnvTest, EpisodeStatisticsSumEachFinishedEpisode) {
  const Pendulum env(true);
  ThreadPool pool(2);
  const int n = 3;
  VectorEnv vec(env, n, 23, &pool);
  std::vector<double> returns(n, 0.0), costs(n, 0.0);
  for (int step = 0; step < 200; ++step) {
    // Fast swinging: some steps cost.
    std::vector<double> actions(n, step % 40 < 20 ? 2.0 : -2.0);
    vec.Step(actions);
    EXPECT_EQ(vec.finished_episodes().size(), step < 199 ? 0u : 3u);
    for (int i = 0; i < n; ++i) {
      returns[i] += vec.transitions()[i].reward;
      costs[i] += vec.transitions()[i].true_cost(kCostAccess);
    }
  }
  ASSERT_EQ(vec.finished_episodes().size(), 3u);
  double all_costs = 0.0;
  for (int i = 0; i < n; ++i) {
    const EpisodeStats& e = vec.finished_episodes()[i];
    EXPECT_EQ(e.slot, i);  // slot order within a step
    EXPECT_EQ(e.episode, 0u);
    EXPECT_EQ(e.length, 200);
    EXPECT_FALSE(e.terminated);
    EXPECT_DOUBLE_EQ(e.episode_return, returns[i]);
    EXPECT_EQ(e.true_cost, costs[i]);
    EXPECT_EQ(e.violation_steps, static_cast<int>(costs[i]));
    all_costs += costs[i];
  }
  EXPECT_GT(all_costs, 0.0) << "the test should exercise the cost";
  vec.ClearFinishedEpisodes();
  EXPECT_TRUE(vec.finished_episodes().empty());
  for (int step = 0; step < 200; ++step) vec.Step(std::vector<double>(n, 0.0));
  ASSERT_EQ(vec.finished_episodes().size(), 3u);
  EXPECT_EQ(vec.finished_episodes()[0].episode, 1u);
  vec.Reset(23);
  EXPECT_TRUE(vec.finished_episodes().empty());
  EXPECT_EQ(vec.total_steps(), 0u);
  EXPECT_EQ(ToVector(vec.observation(2)), ResetObservation(env, EpisodeSeed(23, 2, 0)));
}

std::uint64_t HashOfRun(const Environment& env, int num_envs, int threads) {
  ThreadPool pool(threads);
  VectorEnv vec(env, num_envs, 1234, &pool);
  testing::TrajectoryHash hash;
  Rng policy(1234, "policy");
  std::vector<double> actions(static_cast<std::size_t>(num_envs));
  for (int step = 0; step < 450; ++step) {
    for (double& a : actions) a = policy.Uniform(-2.0, 2.0);
    vec.Step(actions);
    for (const Transition& t : vec.transitions()) hash.Add(t);
    hash.Add(vec.observations());
  }
  for (const EpisodeStats& e : vec.finished_episodes()) {
    hash.Add(e.episode_return);
    hash.Add(e.true_cost);
  }
  return hash.value();
}

TEST(VectorEnvTest, SameTrajectoriesWhateverTheThreadCount) {
  const Pendulum env(true);
  const std::uint64_t one = HashOfRun(env, 5, 1);
  EXPECT_EQ(HashOfRun(env, 5, 2), one);
  EXPECT_EQ(HashOfRun(env, 5, 3), one);
  EXPECT_EQ(HashOfRun(env, 5, 1), one);
  EXPECT_NE(HashOfRun(env, 4, 1), one);  // the hash does see the trajectories
}

// The pendulum, with each Step busy for `caller` on the thread that made the environment and for
// `other` on any other thread: a pool whose worker is slower than its caller.
class UnevenThreadsPendulum : public Environment {
 public:
  UnevenThreadsPendulum(std::chrono::microseconds caller, std::chrono::microseconds other)
      : pendulum_(true),
        caller_(std::this_thread::get_id()),
        caller_busy_(caller),
        other_busy_(other) {}
  const Spec& spec() const override { return pendulum_.spec(); }
  std::unique_ptr<State> NewState() const override { return pendulum_.NewState(); }
  void Reset(std::uint64_t seed, State* state, std::span<double> observation) const override {
    pendulum_.Reset(seed, state, observation);
  }
  void Step(std::span<const double> action, State* state, Transition* transition) const override {
    const auto busy = std::this_thread::get_id() == caller_ ? caller_busy_ : other_busy_;
    const auto until = std::chrono::steady_clock::now() + busy;
    while (std::chrono::steady_clock::now() < until) {
    }
    pendulum_.Step(action, state, transition);
  }

 private:
  Pendulum pendulum_;
  std::thread::id caller_;
  std::chrono::microseconds caller_busy_, other_busy_;
};

TEST(VectorEnvTest, PartsCoverTheSlotsOneAThreadAtMost) {
  const Pendulum env(false);
  ThreadPool pool(4);
  VectorEnv three(env, 3, 1, &pool);
  EXPECT_EQ(three.num_parts(), 3);
  for (int p = 0; p <= 3; ++p) EXPECT_EQ(three.part_begin(p), p);
  VectorEnv ten(env, 10, 1, &pool);
  EXPECT_EQ(ten.num_parts(), 4);
  EXPECT_EQ(ten.part_begin(0), 0);
  EXPECT_EQ(ten.part_begin(2), 5);
  EXPECT_EQ(ten.part_begin(4), 10);
  EXPECT_TRUE(ten.balancing());
}

// The pendulum, recording the states it resets and steps, and the thread of each step.
class RecordingPendulum : public Environment {
 public:
  struct Call {
    const State* state;
    std::thread::id thread;
  };
  const Spec& spec() const override { return pendulum_.spec(); }
  std::unique_ptr<State> NewState() const override { return pendulum_.NewState(); }
  void Reset(std::uint64_t seed, State* state, std::span<double> observation) const override {
    const std::lock_guard<std::mutex> lock(mutex_);
    resets_.push_back({state, std::this_thread::get_id()});
    pendulum_.Reset(seed, state, observation);
  }
  void Step(std::span<const double> action, State* state, Transition* transition) const override {
    const std::lock_guard<std::mutex> lock(mutex_);
    steps_.push_back({state, std::this_thread::get_id()});
    pendulum_.Step(action, state, transition);
  }

  Pendulum pendulum_{false};
  mutable std::mutex mutex_;
  mutable std::vector<Call> resets_, steps_;
};

// Each part steps its slots in its own direction: away from the boundary of its pair (part 0
// downwards, part 1 upwards), a part without a partner upwards; one thread a part.
TEST(VectorEnvTest, PartsOfAPairStepAwayFromTheirBoundary) {
  for (const int threads : {2, 3}) {
    SCOPED_TRACE(threads);
    const RecordingPendulum env;
    ThreadPool pool(threads);
    VectorEnv vec(env, 11, 5, &pool);
    ASSERT_EQ(env.resets_.size(), 11u);  // slot order
    const auto slot_of = [&](const State* state) {
      for (std::size_t i = 0; i < env.resets_.size(); ++i) {
        if (env.resets_[i].state == state) return static_cast<int>(i);
      }
      ADD_FAILURE() << "a state that was not reset";
      return -1;
    };
    for (int step = 0; step < 3; ++step) {
      // The parts this step runs on: the balancer may move them at its end (on a busy machine).
      std::vector<int> begin;
      for (int p = 0; p <= vec.num_parts(); ++p) begin.push_back(vec.part_begin(p));
      env.steps_.clear();
      vec.Step(TestActions(11, step));
      ASSERT_EQ(env.steps_.size(), 11u);
      for (int p = 0; p + 1 < static_cast<int>(begin.size()); ++p) {
        std::vector<int> order;
        std::thread::id thread;
        for (const RecordingPendulum::Call& call : env.steps_) {
          const int slot = slot_of(call.state);
          if (slot < begin[p] || slot >= begin[p + 1]) continue;
          if (order.empty()) thread = call.thread;
          EXPECT_EQ(call.thread, thread) << "part " << p << " on two threads";
          order.push_back(slot);
        }
        std::vector<int> expected;
        for (int slot = begin[p]; slot < begin[p + 1]; ++slot) expected.push_back(slot);
        const bool downwards = p % 2 == 0 && p + 2 < static_cast<int>(begin.size());
        if (downwards) std::reverse(expected.begin(), expected.end());
        EXPECT_EQ(order, expected) << "part " << p;
      }
    }
  }
}

// Steps a 40-slot vector env of UnevenThreadsPendulum (2 us a step on the caller, 8 us on the
// worker) 300 times on 2 threads; returns the caller's slots over the last 100 steps, in order.
std::vector<int> CallerSlotsOnUnevenThreads(bool balancing) {
  const UnevenThreadsPendulum env(std::chrono::microseconds(2), std::chrono::microseconds(8));
  ThreadPool pool(2);
  VectorEnv vec(env, 40, 5, &pool);
  vec.set_balancing(balancing);
  std::vector<int> caller_slots;
  for (int step = 0; step < 300; ++step) {
    vec.Step(TestActions(40, step));
    if (step >= 200) caller_slots.push_back(vec.part_begin(1));
  }
  std::sort(caller_slots.begin(), caller_slots.end());
  return caller_slots;
}

TEST(VectorEnvTest, BalancingGivesASlowerWorkerFewerSlots) {
  // Finishing together takes 32 slots on the caller and 8 on the worker (64 us); near-equal
  // parts take 160 us. Medians of the last 100 steps, so that a preempted step does not decide.
  const std::vector<int> balanced = CallerSlotsOnUnevenThreads(true);
  EXPECT_GE(balanced[balanced.size() / 2], 28);
  EXPECT_LE(balanced[balanced.size() / 2], 39);
  const std::vector<int> even = CallerSlotsOnUnevenThreads(false);
  EXPECT_EQ(even.front(), 20);
  EXPECT_EQ(even.back(), 20);
}

TEST(VectorEnvTest, BalancedSplitsGiveTheSameTrajectories) {
  const UnevenThreadsPendulum env(std::chrono::microseconds(0), std::chrono::microseconds(3));
  const auto run = [&](int threads) {
    ThreadPool pool(threads);
    VectorEnv vec(env, 12, 99, &pool);
    testing::TrajectoryHash hash;
    Rng policy(99, "policy");
    std::vector<double> actions(12);
    bool moved = false;
    for (int step = 0; step < 900; ++step) {  // four episodes and a half
      for (double& a : actions) a = policy.Uniform(-2.0, 2.0);
      vec.Step(actions);
      moved = moved || vec.part_begin(1) != 12 / threads;
      for (const Transition& t : vec.transitions()) hash.Add(t);
      hash.Add(vec.observations());
    }
    for (const EpisodeStats& e : vec.finished_episodes()) {
      hash.Add(static_cast<double>(e.slot));
      hash.Add(e.episode_return);
    }
    EXPECT_TRUE(threads == 1 || moved) << "the split never moved on " << threads << " threads";
    return hash.value();
  };
  const std::uint64_t one = run(1);
  EXPECT_EQ(run(2), one);
  EXPECT_EQ(run(3), one);
}

TEST(VectorEnvTest, BadActionsThrowBeforeAnySlotMoves) {
  const Pendulum env(false);
  ThreadPool pool(2);
  VectorEnv vec(env, 3, 8, &pool);
  vec.Step(TestActions(3, 0));
  const std::vector<double> observations = ToVector(vec.observations());
  try {
    vec.Step(std::vector<double>(4, 0.0));
    ADD_FAILURE() << "4 actions accepted for 3 envs";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "actions");
    EXPECT_EQ(e.value(), "size 4");
    EXPECT_NE(e.expected().find("3 envs x action_dim 1"), std::string::npos) << e.expected();
  }
  std::vector<double> actions = {0.0, std::numeric_limits<double>::quiet_NaN(), 0.0};
  try {
    vec.Step(actions);
    ADD_FAILURE() << "NaN accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "actions[env 1][0]");
  }
  EXPECT_EQ(ToVector(vec.observations()), observations);
  EXPECT_EQ(vec.total_steps(), 3u);
}

// ReplaySlot puts a slot where Steps had taken it: the same observation, and its episode then
// ends with the statistics it would have had.
TEST(VectorEnvTest, ReplaySlotRestoresAnEpisodeInProgress) {
  const Pendulum env(true);
  ThreadPool pool(2);
  VectorEnv stepped(env, 3, 5, &pool);
  std::vector<double> record;      // slot 1's actions in its episode in progress
  for (int t = 0; t < 250; ++t) {  // 50 steps into slot 1's second episode (horizon 200)
    const std::vector<double> actions = TestActions(3, t);
    stepped.Step(actions);
    record.push_back(actions[1]);
    if (stepped.transitions()[1].terminated || stepped.transitions()[1].truncated) record.clear();
  }
  ASSERT_EQ(stepped.slot_episode(1), 1u);
  ASSERT_EQ(record.size(), 50u);

  VectorEnv replayed(env, 3, 5, &pool);
  for (int t = 0; t < 10; ++t) replayed.Step(TestActions(3, 1000 + t));  // statistics to forget
  ASSERT_TRUE(replayed.ReplaySlot(1, 1, record));
  EXPECT_EQ(replayed.slot_episode(1), 1u);
  EXPECT_EQ(ToVector(replayed.observation(1)), ToVector(stepped.observation(1)));
  EXPECT_TRUE(replayed.finished_episodes().empty());
  EXPECT_EQ(replayed.total_steps(), 30u);

  stepped.ClearFinishedEpisodes();
  for (int t = 250; t < 400; ++t) {  // slot 1's second episode ends at the last of these
    stepped.Step(TestActions(3, t));
    replayed.Step(TestActions(3, t));
  }
  const auto slot_1_episode_1 = [](const VectorEnv& vec) {
    const auto& all = vec.finished_episodes();
    const auto it = std::find_if(all.begin(), all.end(), [](const EpisodeStats& e) {
      return e.slot == 1 && e.episode == 1;
    });
    return it == all.end() ? EpisodeStats{-1} : *it;
  };
  const EpisodeStats a = slot_1_episode_1(stepped), b = slot_1_episode_1(replayed);
  ASSERT_EQ(a.slot, 1);
  ASSERT_EQ(b.slot, 1);
  EXPECT_EQ(b.episode_return, a.episode_return);
  EXPECT_EQ(b.true_cost, a.true_cost);
  EXPECT_LT(a.episode_return, 0.0);  // a sum worth comparing (the pendulum's rewards are <= 0)
  EXPECT_EQ(b.violation_steps, a.violation_steps);
  EXPECT_EQ(b.length, 200);
}

TEST(VectorEnvTest, ReplaySlotRefusesWhatIsNotAnEpisodeInProgress) {
  const Pendulum env(false);
  ThreadPool pool(1);
  VectorEnv vec(env, 2, 5, &pool);
  // The horizon's 200 actions end the episode: not an episode in progress.
  EXPECT_FALSE(vec.ReplaySlot(0, 0, std::vector<double>(200, 0.5)));
  EXPECT_EQ(vec.slot_episode(0), 1u);
  EXPECT_TRUE(vec.ReplaySlot(0, 0, std::vector<double>(199, 0.5)));
  EXPECT_EQ(vec.slot_episode(0), 0u);

  const std::vector<double> observation = ToVector(vec.observation(1));
  try {
    vec.ReplaySlot(1, 3, std::vector<double>{0.0, std::numeric_limits<double>::infinity()});
    ADD_FAILURE() << "an infinite action replayed";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "replayed actions[step 1][0]");
  }
  EXPECT_EQ(ToVector(vec.observation(1)), observation);
  EXPECT_EQ(vec.slot_episode(1), 0u);

  const auto driver = MakeEnvironment("driver_blocked");  // action_dim 2
  VectorEnv driver_vec(*driver, 1, 5, &pool);
  try {
    driver_vec.ReplaySlot(0, 0, std::vector<double>(3, 0.0));
    ADD_FAILURE() << "3 values replayed as actions of dimension 2";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "replayed actions");
    EXPECT_EQ(e.value(), "3 values");
  }
}

TEST(VectorEnvTest, RejectsNoEnvs) {
  const Pendulum env(false);
  ThreadPool pool(1);
  try {
    VectorEnv vec(env, 0, 1, &pool);
    ADD_FAILURE() << "0 envs accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "num_envs");
  }
}

TEST(VectorEnvTest, SteppingAllocatesNothing) {
  const Pendulum env(true);
  for (const int threads : {1, 2}) {
    ThreadPool pool(threads);
    VectorEnv vec(env, 8, 3, &pool);
    const std::vector<double> actions(8, 1.0);
    vec.Step(actions);  // warm-up: threads started, everything sized
    allocations.store(0);
    counting.store(true);
    // 1000 steps: 5 episodes a slot end and reset, 40 stats land in the reserved list.
    for (int step = 0; step < 1000; ++step) vec.Step(actions);
    counting.store(false);
    EXPECT_EQ(allocations.load(), 0) << threads << " threads";
    EXPECT_EQ(vec.finished_episodes().size(), 40u);
  }
}

}  // namespace
}  // namespace rlsf::envs
