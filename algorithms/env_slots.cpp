#include "algorithms/env_slots.h"

#include <algorithm>
#include <string>

#include "core/error.h"

namespace rlsf::algorithms {
namespace {

int CheckedNumEnvs(int num_envs) {
  if (num_envs < 1) {
    throw InputError("env.num_envs", std::to_string(num_envs), "a positive number of environments");
  }
  return num_envs;
}

// The most actions an episode in progress can have taken: a horizon's.
std::size_t MaxRecord(const envs::Spec& spec) {
  return static_cast<std::size_t>(std::max(1, spec.horizon)) *
         static_cast<std::size_t>(spec.action_dim);
}

}  // namespace

EnvSlots::EnvSlots(const envs::Environment& env, int num_envs, std::uint64_t run_seed,
                   ThreadPool* pool)
    : vec_(env, CheckedNumEnvs(num_envs), run_seed, pool),
      records_(static_cast<std::size_t>(num_envs)) {
  for (std::vector<double>& record : records_) record.reserve(MaxRecord(env.spec()));
}

void EnvSlots::Step(std::span<const double> actions) {
  const std::size_t already_finished = vec_.finished_episodes().size();
  vec_.Step(actions);  // checks the actions before any slot moves
  const auto dim = static_cast<std::size_t>(spec().action_dim);
  for (std::size_t i = 0; i < records_.size(); ++i) {
    const std::span<const double> action = actions.subspan(i * dim, dim);
    records_[i].insert(records_[i].end(), action.begin(), action.end());
  }
  // A slot whose episode ended in this step has started the next one: nothing taken in it yet.
  for (const envs::EpisodeStats& episode : vec_.finished_episodes().subspan(already_finished)) {
    std::vector<double>& record = records_[static_cast<std::size_t>(episode.slot)];
    if (keep_replays_) {
      EpisodeReplay& last = last_finished_[static_cast<std::size_t>(episode.slot)];
      last.reset_seed = envs::EpisodeSeed(vec_.run_seed(), episode.slot, episode.episode);
      record.swap(last.actions);  // both keep their capacity: nothing allocated
    }
    record.clear();
  }
}

void EnvSlots::set_keep_replays(bool keep) {
  keep_replays_ = keep;
  last_finished_.assign(keep ? records_.size() : 0, EpisodeReplay{});
  for (EpisodeReplay& last : last_finished_) last.actions.reserve(MaxRecord(spec()));
}

void EnvSlots::Write(BinaryWriter* out) const {
  out->Tag("env-slots");
  out->String(spec().name);
  out->Pod<std::int32_t>(num_envs());
  out->Pod<std::uint64_t>(vec_.run_seed());
  out->Pod<std::uint64_t>(total_steps());
  for (int i = 0; i < num_envs(); ++i) {
    out->Pod<std::uint64_t>(vec_.slot_episode(i));
    out->Vector(records_[static_cast<std::size_t>(i)]);
  }
}

void EnvSlots::Read(BinaryReader* in) {
  in->ExpectTag("env-slots");
  const std::string name = in->String("env name");
  const auto num_envs = in->Pod<std::int32_t>("num_envs");
  const auto run_seed = in->Pod<std::uint64_t>("run seed");
  if (name != spec().name || num_envs != this->num_envs() || run_seed != vec_.run_seed()) {
    in->Corrupt("env slots", name + " x " + std::to_string(num_envs) + ", seed " +
                                 std::to_string(run_seed) + " (this run: " + spec().name + " x " +
                                 std::to_string(this->num_envs()) + ", seed " +
                                 std::to_string(vec_.run_seed()) + ")");
  }
  const auto total_steps = in->Pod<std::uint64_t>("total steps");
  const auto dim = static_cast<std::size_t>(spec().action_dim);
  std::vector<std::vector<double>> records(records_.size());
  std::vector<std::uint64_t> episodes(records_.size());
  for (std::size_t i = 0; i < records_.size(); ++i) {
    episodes[i] = in->Pod<std::uint64_t>("slot episode");
    if (episodes[i] >= (std::uint64_t{1} << 32)) {  // EpisodeSeed's range
      in->Corrupt("slot episode", std::to_string(episodes[i]));
    }
    records[i] = in->Vector<double>("slot actions", MaxRecord(spec()));
    if (records[i].size() % dim != 0) {
      in->Corrupt("slot actions", std::to_string(records[i].size()) + " values");
    }
  }
  // Replay each slot's episode in progress from its reset seed.
  vec_.ClearFinishedEpisodes();
  vec_.set_total_steps(total_steps);
  for (std::size_t i = 0; i < records_.size(); ++i) {
    bool replayed = false;
    try {
      replayed = vec_.ReplaySlot(static_cast<int>(i), episodes[i], records[i]);
    } catch (const InputError& e) {  // a non-finite action
      in->Corrupt("slot actions", e.what());
    }
    if (!replayed) {
      in->Corrupt("slot actions", "an episode that ends before its recorded actions do");
    }
    records_[i].assign(records[i].begin(), records[i].end());
  }
}

}  // namespace rlsf::algorithms
