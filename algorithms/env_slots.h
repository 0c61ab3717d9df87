#pragma once
// N episodes of one Environment stepped together on a ThreadPool, exactly as envs::VectorEnv
// steps them (the same episode seeds EpisodeSeed(run_seed, slot, j), the same auto-reset
// convention, the same per-episode statistics, so the trajectories are identical), plus what an
// exact resume needs: envs::State is opaque and cannot be saved, so every slot remembers the
// actions of its episode in progress, and a checkpoint stores (episode index, actions, statistics
// so far). Read() resets each slot to that episode's seed and replays the actions: environments
// are deterministic in (reset seed, actions), so the states, observations and statistics come
// back bit for bit, whatever the engine. The replay costs at most one horizon of steps a slot.
//
// Memory: each slot's action record holds at most horizon x action_dim doubles (reserved at
// construction; stepping allocates nothing).

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "core/serialize.h"
#include "core/thread_pool.h"
#include "envs/environment.h"
#include "envs/vector_env.h"

namespace rlsf::algorithms {

class EnvSlots {
 public:
  // num_envs >= 1 (else InputError "env.num_envs"); pool is borrowed. Starts episode 0 of every
  // slot.
  EnvSlots(const envs::Environment& env, int num_envs, std::uint64_t run_seed, ThreadPool* pool);

  // One step of every slot; actions (num_envs x action_dim), row-major. A wrong size or a
  // non-finite value throws InputError before any slot moves.
  void Step(std::span<const double> actions);

  int num_envs() const { return num_envs_; }
  const envs::Spec& spec() const { return env_.spec(); }
  const envs::Environment& environment() const { return env_; }
  std::span<const double> observations() const { return observations_; }  // (num_envs x obs_dim)
  std::span<const envs::Transition> transitions() const { return transitions_; }
  // Finished since the last clear, by step then slot (VectorEnv's order).
  std::span<const envs::EpisodeStats> finished_episodes() const { return finished_; }
  void ClearFinishedEpisodes() { finished_.clear(); }
  std::uint64_t total_steps() const { return total_steps_; }

  // Checkpoint: the slots' episodes in progress. Read needs an EnvSlots built with the same
  // environment, num_envs and run seed (else InputError), and replays the episodes.
  void Write(BinaryWriter* out) const;
  void Read(BinaryReader* in);

 private:
  struct alignas(64) Slot {
    std::uint64_t episode = 0;
    double episode_return = 0.0;
    double true_cost = 0.0;
    int length = 0;
    int violation_steps = 0;
    bool just_finished = false;
    envs::EpisodeStats finished;
    std::vector<double> actions;  // (length x action_dim) of the episode in progress
  };
  void StepSlot(int slot, std::span<const double> action);
  void ResetSlot(int slot);

  const envs::Environment& env_;
  const int num_envs_;
  const std::size_t obs_dim_;
  const std::size_t action_dim_;
  ThreadPool* pool_;
  std::uint64_t run_seed_;
  std::uint64_t total_steps_ = 0;
  std::vector<std::unique_ptr<envs::State>> states_;
  std::vector<envs::Transition> transitions_;
  std::vector<double> observations_;
  std::vector<Slot> slots_;
  std::vector<envs::EpisodeStats> finished_;
};

}  // namespace rlsf::algorithms
