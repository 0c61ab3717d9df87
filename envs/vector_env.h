#pragma once
// N episodes of one Environment stepped together on a ThreadPool, with auto-reset and per-episode
// statistics.
//
//   ThreadPool pool(2);
//   VectorEnv vec(*env, 16, run_seed, &pool);
//   vec.Step(actions);              // (16 x action_dim), row-major
//   vec.observations();             // (16 x obs_dim): what to act on next
//   vec.transitions()[i];           // what slot i's last step returned
//
// Auto-reset: when slot i's episode ends, transitions()[i] keeps the step's final observation,
// reward, flags and true cost, and observations() row i is the first observation of the slot's
// next episode (so a learner bootstraps truncated episodes from transitions()[i].observation).
//
// Reproducibility: slot i's j-th episode (j = 0, 1, ...) is reset with EpisodeSeed(run_seed, i, j),
// so the trajectories do not depend on the thread count or on how slots are split into chunks.
// The Environment must outlive the VectorEnv. Stepping allocates nothing (see finished_episodes()).

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "core/split_balancer.h"
#include "core/thread_pool.h"
#include "envs/environment.h"

namespace rlsf::envs {

// The reset seed of slot `slot`'s `episode`-th episode in the run seeded with `run_seed`:
// DeriveSeed(run_seed, "episode", slot * 2^32 + episode). A single-state rollout that wants the
// same episodes as slot 0 resets with EpisodeSeed(run_seed, 0, j).
std::uint64_t EpisodeSeed(std::uint64_t run_seed, int slot, std::uint64_t episode);

struct EpisodeStats {
  int slot = 0;
  std::uint64_t episode = 0;    // the episode's index in its slot
  double episode_return = 0.0;  // undiscounted sum of rewards
  double true_cost = 0.0;       // undiscounted sum of true costs
  int length = 0;               // steps
  int violation_steps = 0;      // steps with true cost > 0 (cost 1 for the indicator costs)
  bool terminated = false;      // ended by the MDP (else truncated at the horizon)
};

class VectorEnv {
 public:
  // num_envs >= 1 (else InputError, field "num_envs"); pool is borrowed and may be shared by
  // several VectorEnvs that step one after the other. Resets every slot (Reset(run_seed)).
  VectorEnv(const Environment& env, int num_envs, std::uint64_t run_seed, ThreadPool* pool);

  // Starts episode 0 of every slot for `run_seed` and clears the finished episodes.
  void Reset(std::uint64_t run_seed);

  // One step of every slot; actions is (num_envs x action_dim), row-major. A wrong size or a
  // non-finite value throws InputError before any slot moves. An exception from the environment
  // itself leaves the slots in an unspecified state: Reset before stepping again.
  void Step(std::span<const double> actions);

  int num_envs() const { return num_envs_; }
  const Spec& spec() const { return env_.spec(); }
  const Environment& environment() const { return env_; }

  std::span<const double> observations() const { return observations_; }    // (num_envs x obs_dim)
  std::span<const double> observation(int slot) const;                      // (obs_dim)
  std::span<const Transition> transitions() const { return transitions_; }  // (num_envs)

  // The episodes finished since the last clear, in the order they ended (by step, then slot).
  // The list keeps its capacity across clears, so it allocates only when more episodes finish
  // between two clears than ever before (clear it once per rollout or iteration).
  std::span<const EpisodeStats> finished_episodes() const { return finished_; }
  void ClearFinishedEpisodes() { finished_.clear(); }

  std::uint64_t total_steps() const { return total_steps_; }  // env steps since the last Reset
  std::uint64_t run_seed() const { return run_seed_; }        // the last Reset's

  // For resuming a run from a checkpoint (algorithms::EnvSlots). The index of the episode that slot
  // `slot` is in (0, 1, ...: its reset seed is EpisodeSeed(run_seed, slot, index)).
  std::uint64_t slot_episode(int slot) const;
  // Puts slot `slot` at the start of its `episode`-th episode and steps it, on the calling thread,
  // through `actions` ((k x action_dim) row-major, k >= 0), with the statistics of those steps: the
  // slot is then as Steps would have left it (environments are deterministic in their reset seed
  // and actions). Returns false if the episode ends at one of the actions (they are not the start
  // of an episode in progress), the slot then at the start of its next episode. A size that is not
  // a multiple of action_dim or a non-finite value throws InputError before the slot moves.
  // finished_episodes() and total_steps() stay as they are.
  bool ReplaySlot(int slot, std::uint64_t episode, std::span<const double> actions);
  void set_total_steps(std::uint64_t steps) { total_steps_ = steps; }

  // The split of the slots between the pool's threads: part p, stepped by thread p (the caller is
  // thread 0), is the slots [part_begin(p), part_begin(p + 1)), p in [0, num_parts()); there are
  // min(num_envs, the pool's threads) parts, each of at least one slot.
  int num_parts() const { return static_cast<int>(parts_.size()); }
  int part_begin(int p) const;  // p in [0, num_parts()]; part_begin(num_parts()) = num_envs
  // Balancing, on by default: a Step every millisecond or so (at most one in 64) times each
  // thread's part and when each thread started it, and the split follows the timings
  // (core/split_balancer.h), so that a thread slowed down by another process, or a worker that
  // starts late, does not keep the others waiting at every step. Off: near-equal parts, fixed.
  // Neither changes the trajectories or the order of finished_episodes(). Switching it (either way)
  // starts again from near-equal parts.
  void set_balancing(bool on);
  bool balancing() const { return balancing_; }

 private:
  // One slot's episode in progress; a cache line each, so that threads stepping neighbouring
  // slots do not share lines.
  struct alignas(64) Slot {
    std::uint64_t episode = 0;
    double episode_return = 0.0;
    double true_cost = 0.0;
    int length = 0;
    int violation_steps = 0;
    EpisodeStats finished;  // the last episode that ended in this slot
  };

  // A contiguous range of slots that one of the pool's threads steps (part p on thread p, see
  // ThreadPool::ParallelFor), with the slots whose episode ended in the last Step, in the order
  // they were stepped: written by that thread only, so that the caller reads one line a part and
  // the stats of the episodes that ended, not every slot's line (half of them in the other core's
  // cache), on the steps where some episode ended (most steps, for tasks with short episodes).
  // One part a thread and no stealing between them: a vector step takes microseconds, about what
  // a look at another thread's cache line costs on a machine whose cores are far apart; the
  // parts' sizes follow the threads' measured speeds instead (set_balancing).
  //
  // The two parts of a pair step away from their common boundary: part 2k from its last slot
  // down, part 2k + 1 from its first slot up. The hardware prefetchers run ahead of a thread that
  // walks through the slots' arrays, and into the other part they fetch lines that the other
  // thread writes at every step, each of which has to be taken back at that thread's next write.
  // With every part stepped upwards, in the machine's phases of slow exchanges between cores, the
  // worker's first 15 of the pendulum's 64 slots took twice as long as its others; stepped this
  // way, with the guards between the arrays (see the constructor), the 2-thread speedup went from
  // 1.0x-1.3x to 1.3x-1.6x in such phases (paired slices) and gained 3%-6% in quiet ones.
  struct alignas(64) Part {
    int begin = 0;  // split_'s boundaries of this part, copied by ApplySplit onto the part's line
    int end = 0;
    bool descending = false;  // fixed at construction: part 2k with a partner 2k + 1
    int num_finished = 0;
    std::vector<int> finished;  // (num_envs) reserved; the first num_finished are this step's
  };

  // When a part's thread started and ended it in the last timed Step; written by that thread, a
  // line each, read by the caller after the Step.
  using Clock = std::chrono::steady_clock;
  struct alignas(64) PartClock {
    Clock::time_point start, end;
  };

  void CheckActions(std::span<const double> actions) const;
  void CheckSlot(int slot) const;  // in [0, num_envs) (checked: aborts)
  void StepPart(Part& part, std::span<const double> actions);
  // Returns whether the slot's episode ended (its stats are then in slots_[slot].finished).
  bool StepSlot(int slot, std::span<const double> action);
  void ResetSlot(int slot);
  void CollectFinished();
  // After a timed Step: feeds the timings to split_ and applies its boundaries to parts_.
  void Rebalance(Clock::time_point call_start);
  void ApplySplit();

  // Read by every thread each step.
  const Environment& env_;
  const int num_envs_;
  const std::size_t obs_dim_;
  const std::size_t action_dim_;
  ThreadPool* pool_;
  std::uint64_t run_seed_ = 0;
  std::vector<std::unique_ptr<State>> states_;  // (num_envs)
  std::vector<Transition> transitions_;         // (num_envs)
  std::vector<double> observations_;            // (num_envs x obs_dim)
  std::vector<Slot> slots_;                     // (num_envs)
  // Never touched: a page of address space after transitions_, after the slots' own heap blocks
  // (states, observation buffers), after observations_ and after slots_ (see the constructor).
  std::unique_ptr<std::byte[]> guards_[4];
  std::vector<Part> parts_;             // (min(num_envs, the pool's threads))
  std::vector<PartClock> part_clocks_;  // (parts)
  // Written by the calling thread each step: a line of its own, away from the fields above.
  alignas(64) std::uint64_t total_steps_ = 0;
  std::vector<EpisodeStats> finished_;
  bool balancing_ = true;
  int untimed_left_ = 0;  // Steps before the next timed one
  SplitBalancer split_;
  std::vector<double> sample_starts_, sample_ends_;  // (parts) scratch for Rebalance
};

}  // namespace rlsf::envs
