// envs_bench: environment steps per second for every registered task, printed as JSON.
//
//   build/bench/envs/envs_bench [--seconds 0.5] [--repetitions 5] [--num-envs 64]
//                                  [--tasks pendulum,point_circle]
//
// For each task: one State stepped in a loop, and a VectorEnv of --num-envs slots stepped on a pool
// of 1 and of 2 threads (speedup = 2 threads / 1 thread), beside the machine's own 2-thread ceiling
// at that moment (machine_2_thread_ceiling: two threads of pure arithmetic over one; below 2 when
// another process holds a core) and the task's own (task_2_thread_ceiling: two threads stepping
// independent states over one, no pool; speedup_share_of_task_ceiling: the speedup over the
// ceiling measured moments apart; vector_2_thread_ceiling: two threads each stepping a vector env
// of half the slots on a pool of its own, nothing shared and no step in common, over the vector
// env on one thread; speedup_even_split: the speedup with the vector env's balancing off,
// near-equal parts; caller_slots: the slots balancing gave the caller; core_round_trip_ns: a round
// trip between the two cores, and handoff_bound: the vector ceiling less what a step in common
// must spend on that round trip, the most any two-thread step could reach (see HandoffBound),
// with speedup_share_of_handoff_bound). These come from rounds of short slices of the
// configurations in turn (10 rounds a repetition; the vector env `--seconds` in all a
// repetition on each pool) and are medians over the rounds. MuJoCo tasks also report the rate of
// bare mj_step x frame skip on the same model (RawPhysicsStepsPerSecond) and ours / raw
// (single_state_over_raw: the median of each repetition's ratio, the two measured back to back).
// The other figures are medians over --repetitions measurements of --seconds each, the
// configurations in turn within a repetition so that a change in the machine's load (it is shared)
// hits them alike. Actions are uniform in the action bounds, drawn before the clock starts.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench/common/bench_util.h"
#include "bench/common/round_trip.h"
#include "core/error.h"
#include "core/random.h"
#include "core/thread_pool.h"
#include "core/timer.h"
#include "envs/registry.h"
#include "envs/vector_env.h"

#if RLSF_HAVE_MUJOCO
#include "envs/mujoco/tasks.h"
#endif

namespace rlsf::envs {
namespace {

using bench::Median;

using nlohmann::json;

struct Settings {
  double seconds = 0.5;
  int repetitions = 5;
  int num_envs = 64;
  std::string tasks;  // comma-separated; empty: every task
};

// `count` action vectors of `dim` values, uniform in the bounds, in one (count x dim) array.
std::vector<double> ActionTable(const Spec& spec, std::size_t count) {
  Rng rng(0, "bench_actions");
  std::vector<double> table(count * static_cast<std::size_t>(spec.action_dim));
  for (std::size_t k = 0; k < table.size(); ++k) {
    const std::size_t j = k % static_cast<std::size_t>(spec.action_dim);
    table[k] = rng.Uniform(spec.action_low[j], spec.action_high[j]);
  }
  return table;
}

double SingleStateRate(const Environment& env, double seconds) {
  const Spec& spec = env.spec();
  const std::size_t dim = static_cast<std::size_t>(spec.action_dim);
  constexpr std::size_t kActions = 1024;  // a power of two: the index is a mask
  const std::vector<double> actions = ActionTable(spec, kActions);
  auto state = env.NewState();
  Transition t(spec.obs_dim);
  std::uint64_t episode = 0, steps = 0;
  env.Reset(EpisodeSeed(1, 0, episode), state.get(), t.observation);
  const Stopwatch watch;
  double elapsed = 0.0;
  do {
    for (int i = 0; i < 256; ++i, ++steps) {
      const std::size_t row = steps & (kActions - 1);
      env.Step(std::span<const double>(actions).subspan(row * dim, dim), state.get(), &t);
      if (t.terminated || t.truncated) {
        env.Reset(EpisodeSeed(1, 0, ++episode), state.get(), t.observation);
      }
    }
    elapsed = watch.ElapsedSeconds();
  } while (elapsed < seconds);
  return static_cast<double>(steps) / elapsed;
}

// A VectorEnv of `num_envs` slots on a pool of its own, stepped for a given time on each call.
class VectorStepper {
 public:
  VectorStepper(const Environment& env, int num_envs, int threads, bool balancing = true)
      : pool_(threads),
        vec_(env, num_envs, 1, &pool_),
        batch_(static_cast<std::size_t>(num_envs * env.spec().action_dim)),
        actions_(ActionTable(env.spec(), kBatches * num_envs)) {
    vec_.set_balancing(balancing);
  }
  const VectorEnv& vec() const { return vec_; }

  // Steps for `seconds`; returns env steps per second.
  double Run(double seconds) {
    const std::uint64_t start_steps = vec_.total_steps();
    const Stopwatch watch;
    double elapsed = 0.0;
    do {
      vec_.Step(std::span<const double>(actions_).subspan((calls_ % kBatches) * batch_, batch_));
      if (++calls_ % 64 == 0) vec_.ClearFinishedEpisodes();
      elapsed = watch.ElapsedSeconds();
    } while (elapsed < seconds);
    return static_cast<double>(vec_.total_steps() - start_steps) / elapsed;
  }

 private:
  static constexpr std::size_t kBatches = 16;
  ThreadPool pool_;
  VectorEnv vec_;
  std::size_t batch_;
  std::vector<double> actions_;
  std::size_t calls_ = 0;
};

// The two-thread figures of one repetition: the vector env on 1 and on 2 threads, and the task's
// own 2-thread ceiling, two threads each stepping a State of their own (no pool, nothing shared
// but the const Environment) over one thread stepping one. The two cores are virtual and share
// their physical cores with other tenants: code that keeps a core's execution units busy (libm,
// physics) loses more to a busy neighbour than ParallelCeiling's chain of dependent operations
// does (from one second to the next, 1.3x to 2.0x for the pendulum's and the driver tasks' steps
// while ParallelCeiling read 1.9x). So the configurations run in turn, in kRounds rounds of short
// slices, and each round gives a vector speedup and a ceiling measured moments apart. The vector
// env on 2 threads runs twice a round: with its balancing on (the default, see
// VectorEnv::set_balancing) and off (near-equal parts), for speedup_even_split.
constexpr int kRounds = 10;

struct TwoThreadRound {
  double vector_1 = 0.0, vector_2 = 0.0;  // steps per second
  double speedup = 0.0;                   // vector_2 / vector_1
  double task_ceiling = 0.0;              // two independent states over one
  double vector_ceiling = 0.0;            // two independent half-size vector envs over vector_1
  double even_split = 0.0;                // the speedup of 2 threads with balancing off
  int caller_slots = 0;                   // the caller's part after the round (balancing on)
  double round_trip_ns = 0.0;             // between the two cores (bench/common/round_trip.h)
  double handoff_bound = 0.0;             // HandoffBound
};

// The most a vector env stepped on two threads in common steps can reach over one thread, given
// the vector ceiling (vc: two half-size vector envs stepping independently, over one thread) and
// the cores' round trip: a step's job has to reach the worker and its done mark has to come back
// (a round trip, rtt), and with the best split the caller steps rtt's worth of slots more than the
// worker while the two messages travel, so the step takes at least t_half + rtt / 2, where t_half
// = t_1 / vc is what a half-size env's step takes while the other steps too and t_1 the step on one
// thread. The bound is t_1 / (t_half + rtt / 2). It leaves out what else a step in common costs
// (the caller's checks, waiting for whichever part a disturbance slowed down), so it is an upper
// bound; at 64 slots of the pendulum (a 6 us step on one thread) a 0.4 us round trip already takes
// it from 2.0 to 1.88.
double HandoffBound(double vector_ceiling, double one_thread_step_seconds, double round_trip_ns) {
  const double half = one_thread_step_seconds / vector_ceiling;
  return one_thread_step_seconds / (half + 0.5e-9 * round_trip_ns);
}

// Runs a() here and b() on a thread of its own at the same time; returns the sum of their rates.
template <typename A, typename B>
double SumOnTwoThreads(A a, B b) {
  double other = 0.0;
  std::thread thread([&] { other = b(); });
  const double mine = a();
  thread.join();
  return mine + other;
}

std::vector<TwoThreadRound> TwoThreadRounds(const Environment& env, int num_envs, double seconds) {
  VectorStepper one(env, num_envs, 1);
  VectorStepper two(env, num_envs, 2);
  VectorStepper even(env, num_envs, 2, false);
  // The same slots as two vector envs of their own, one a thread, each on a 1-thread pool.
  VectorStepper half_a(env, num_envs / 2, 1);
  VectorStepper half_b(env, num_envs - num_envs / 2, 1);
  one.Run(0.1 * seconds);  // warm-up: the pools' threads, the states' pages
  two.Run(0.1 * seconds);
  even.Run(0.1 * seconds);
  half_a.Run(0.1 * seconds);
  half_b.Run(0.1 * seconds);
  const double slice = seconds / kRounds;
  std::vector<TwoThreadRound> rounds(kRounds);
  for (std::size_t r = 0; r < rounds.size(); ++r) {
    TwoThreadRound& round = rounds[r];
    round.vector_1 = one.Run(slice);
    // Balancing on, then off, and the other way round in the next round: with a fixed order,
    // the second of the two 2-thread slices came out about 2% faster on the MuJoCo tasks,
    // whichever it was.
    double even_rate = 0.0;
    if (r % 2 == 0) {
      round.vector_2 = two.Run(slice);
      even_rate = even.Run(slice);
    } else {
      even_rate = even.Run(slice);
      round.vector_2 = two.Run(slice);
    }
    round.even_split = even_rate / round.vector_1;
    round.caller_slots = two.vec().part_begin(1);
    const double single = SingleStateRate(env, 0.5 * slice);
    const auto one_state = [&] { return SingleStateRate(env, 0.5 * slice); };
    round.task_ceiling = SumOnTwoThreads(one_state, one_state) / single;
    round.vector_ceiling = SumOnTwoThreads([&] { return half_a.Run(0.5 * slice); },
                                           [&] { return half_b.Run(0.5 * slice); }) /
                           round.vector_1;
    round.speedup = round.vector_2 / round.vector_1;
    round.round_trip_ns = bench::CoreRoundTripNanoseconds();
    round.handoff_bound =
        HandoffBound(round.vector_ceiling, num_envs / round.vector_1, round.round_trip_ns);
  }
  return rounds;
}

// The machine's own 2-thread / 1-thread throughput on pure arithmetic right now: the machine is
// shared, and when another process holds the second core no pool can reach 2x. Reported beside
// each speedup so that it can be read against what was attainable.
double ParallelCeiling(double seconds) {
  const auto work = [](long iterations, double* sink) {
    double x = 0.1, sum = 0.0;
    for (long i = 0; i < iterations; ++i) {
      x = x * 1.0000001 + 0.3;
      sum += std::sin(x);
    }
    *sink = sum;
  };
  double sinks[3];
  long iterations = 1000;
  double one_thread = 0.0;
  do {  // grow the loop until one thread takes about a third of the time
    iterations *= 2;
    const Stopwatch watch;
    work(iterations, &sinks[0]);
    one_thread = watch.ElapsedSeconds();
  } while (one_thread < seconds / 3);
  const Stopwatch watch;
  std::thread other(work, iterations, &sinks[1]);
  work(iterations, &sinks[2]);
  other.join();
  return 2.0 * one_thread / watch.ElapsedSeconds();
}

struct Samples {
  std::vector<double> single, vector_1, vector_2, raw, ceiling;
  std::vector<double> over_raw;  // single / raw, each repetition's (measured back to back)
  // Every round's: the vector env's speedup, the task's ceiling, the first over the second, the
  // two half-size vector envs' ceiling, the speedup with near-equal parts (balancing off), the
  // caller's slots with balancing on, the cores' round trip, the hand-off bound and the speedup
  // over it.
  std::vector<double> speedups, task_ceilings, shares, vector_ceilings, even_split_speedups,
      caller_slots, round_trips_ns, handoff_bounds, bound_shares;
};

json Figures(const std::string& name, const std::vector<double>& samples) {
  return {{name, Median(samples)}, {name + "_samples", samples}};
}

json BenchTask(const std::string& name, const Settings& settings) {
  const std::unique_ptr<Environment> env = MakeEnvironment(name, "--tasks");
  const bool mujoco = env->spec().engine == "mujoco";
  SingleStateRate(*env, 0.2 * settings.seconds);  // warm-up: caches, page faults, CPU clock
  Samples s;
  const auto raw_rate = [&] {
#if RLSF_HAVE_MUJOCO
    return RawPhysicsStepsPerSecond(name, settings.seconds);
#else
    return 0.0;  // not called: no MuJoCo task without MuJoCo
#endif
  };
  for (int rep = 0; rep < settings.repetitions; ++rep) {
    // One state, and for MuJoCo tasks the bare physics, back to back (in turn first), so that
    // their ratio compares moments of the same load.
    double raw = 0.0;
    if (mujoco && rep % 2 == 1) raw = raw_rate();
    const double single = SingleStateRate(*env, settings.seconds);
    if (mujoco && rep % 2 == 0) raw = raw_rate();
    s.single.push_back(single);
    if (mujoco) {
      s.raw.push_back(raw);
      s.over_raw.push_back(single / raw);
    }
    double vector_1 = 0.0, vector_2 = 0.0;
    for (const TwoThreadRound& round : TwoThreadRounds(*env, settings.num_envs, settings.seconds)) {
      vector_1 += round.vector_1 / kRounds;
      vector_2 += round.vector_2 / kRounds;
      s.speedups.push_back(round.speedup);
      s.task_ceilings.push_back(round.task_ceiling);
      s.shares.push_back(round.speedup / round.task_ceiling);
      s.even_split_speedups.push_back(round.even_split);
      s.vector_ceilings.push_back(round.vector_ceiling);
      s.caller_slots.push_back(round.caller_slots);
      s.round_trips_ns.push_back(round.round_trip_ns);
      s.handoff_bounds.push_back(round.handoff_bound);
      s.bound_shares.push_back(round.speedup / round.handoff_bound);
    }
    s.vector_1.push_back(vector_1);
    s.vector_2.push_back(vector_2);
    s.ceiling.push_back(ParallelCeiling(0.2 * settings.seconds));
  }
  json row = {{"task", name}, {"engine", env->spec().engine}};
  row.update(Figures("single_state_steps_per_second", s.single));
  row.update(Figures("vector_1_thread_steps_per_second", s.vector_1));
  row.update(Figures("vector_2_threads_steps_per_second", s.vector_2));
  // The medians over the rounds (each round's figures: slices moments apart).
  row.update(Figures("speedup_2_threads_over_1", s.speedups));
  row.update(Figures("task_2_thread_ceiling", s.task_ceilings));
  row.update(Figures("speedup_share_of_task_ceiling", s.shares));
  row.update(Figures("vector_2_thread_ceiling", s.vector_ceilings));
  row.update(Figures("speedup_even_split", s.even_split_speedups));
  row.update(Figures("caller_slots", s.caller_slots));
  row.update(Figures("core_round_trip_ns", s.round_trips_ns));
  row.update(Figures("handoff_bound", s.handoff_bounds));
  row.update(Figures("speedup_share_of_handoff_bound", s.bound_shares));
  row.update(Figures("machine_2_thread_ceiling", s.ceiling));
  if (mujoco && !s.raw.empty()) {
    row.update(Figures("raw_physics_steps_per_second", s.raw));
    row.update(Figures("single_state_over_raw", s.over_raw));
  }
  return row;
}

std::vector<std::string> SelectedTasks(const std::string& list) {
  if (list.empty()) return TaskNames();
  std::vector<std::string> names;
  std::stringstream stream(list);
  for (std::string name; std::getline(stream, name, ',');) names.push_back(name);
  return names;
}

int Run(const Settings& settings) {
  if (settings.seconds <= 0.0) {
    throw InputError("--seconds", std::to_string(settings.seconds), "a positive duration");
  }
  if (settings.num_envs < 2) {
    throw InputError("--num-envs", std::to_string(settings.num_envs),
                     "at least 2 (the slots are split between two threads)");
  }
  if (settings.repetitions < 1) {
    throw InputError("--repetitions", std::to_string(settings.repetitions), "at least 1");
  }
  json rows = json::array();
  for (const std::string& name : SelectedTasks(settings.tasks)) {
    rows.push_back(BenchTask(name, settings));
    std::cerr << "envs_bench: " << name << " done\n";  // progress; stdout holds only the JSON
  }
  const json out = {{"hardware_concurrency", std::thread::hardware_concurrency()},
                    {"seconds_per_measurement", settings.seconds},
                    {"repetitions", settings.repetitions},
                    {"num_envs", settings.num_envs},
                    {"mujoco", RLSF_HAVE_MUJOCO == 1},
                    {"tasks", rows}};
  std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace
}  // namespace rlsf::envs

int main(int argc, char** argv) {
  rlsf::envs::Settings settings;
  CLI::App app{"Environment steps per second for every task (JSON on stdout)"};
  app.add_option("--seconds", settings.seconds, "Seconds per measurement")->capture_default_str();
  app.add_option("--repetitions", settings.repetitions, "Measurements per figure (median)")
      ->capture_default_str();
  app.add_option("--num-envs", settings.num_envs, "Vector env slots")->capture_default_str();
  app.add_option("--tasks", settings.tasks, "Comma-separated task names (default: all)");
  CLI11_PARSE(app, argc, argv);
  try {
    return rlsf::envs::Run(settings);
  } catch (const rlsf::InputError& e) {
    std::cerr << "envs_bench: error: " << e.what() << "\n";
    return 2;
  }
}
