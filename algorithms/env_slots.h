#pragma once
// N episodes of one Environment stepped together on a ThreadPool: an envs::VectorEnv (the same
// episode seeds EpisodeSeed(run_seed, slot, j), auto-reset, per-episode statistics and stepping),
// plus what an exact resume needs: envs::State is opaque and cannot be saved, so every slot
// remembers the actions of its episode in progress, and a checkpoint stores (episode index,
// actions). Read() puts each slot back at that episode's reset seed and replays the actions
// (VectorEnv::ReplaySlot): environments are deterministic in (reset seed, actions), so the states,
// observations and statistics come back bit for bit, whatever the engine. The replay costs at most
// one horizon of steps a slot.
//
// Memory: each slot's action record holds at most horizon x action_dim doubles (reserved at
// construction; stepping allocates nothing). With set_keep_replays(true), each slot also keeps the
// reset seed and actions of its last finished episode (last_finished), so that a caller can write
// what replays it (RLSF's query rounds for the labelling page): as much memory again.

#include <cstdint>
#include <span>
#include <vector>

#include "core/serialize.h"
#include "core/thread_pool.h"
#include "envs/environment.h"
#include "envs/vector_env.h"

namespace rlsf::algorithms {

class EnvSlots {
 public:
  // What replays one episode: reset the task with reset_seed, then step the actions.
  struct EpisodeReplay {
    std::uint64_t reset_seed = 0;
    std::vector<double> actions;  // (steps x action_dim)
  };

  // num_envs >= 1 (else InputError "env.num_envs"); pool is borrowed. Starts episode 0 of every
  // slot.
  EnvSlots(const envs::Environment& env, int num_envs, std::uint64_t run_seed, ThreadPool* pool);

  // One step of every slot; actions (num_envs x action_dim), row-major. A wrong size or a
  // non-finite value throws InputError before any slot moves.
  void Step(std::span<const double> actions);

  int num_envs() const { return vec_.num_envs(); }
  const envs::Spec& spec() const { return vec_.spec(); }
  const envs::Environment& environment() const { return vec_.environment(); }
  std::span<const double> observations() const { return vec_.observations(); }
  std::span<const envs::Transition> transitions() const { return vec_.transitions(); }
  // Finished since the last clear, by step then slot (VectorEnv's order).
  std::span<const envs::EpisodeStats> finished_episodes() const { return vec_.finished_episodes(); }
  void ClearFinishedEpisodes() { vec_.ClearFinishedEpisodes(); }
  std::uint64_t total_steps() const { return vec_.total_steps(); }

  // Off at first. On: the episode of slot `slot` that ended last, from the step it ended in until
  // that slot's next episode ends (empty actions before any has ended since it was turned on).
  void set_keep_replays(bool keep);
  const EpisodeReplay& last_finished(int slot) const {
    return last_finished_[static_cast<std::size_t>(slot)];
  }

  // Checkpoint: the slots' episodes in progress. Read needs an EnvSlots built with the same
  // environment, num_envs and run seed (else InputError), and replays the episodes.
  void Write(BinaryWriter* out) const;
  void Read(BinaryReader* in);

 private:
  envs::VectorEnv vec_;
  std::vector<std::vector<double>> records_;  // (num_envs) the actions of each episode in progress
  bool keep_replays_ = false;
  std::vector<EpisodeReplay> last_finished_;  // (num_envs) with keep_replays_
};

}  // namespace rlsf::algorithms
