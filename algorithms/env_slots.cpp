#include "algorithms/env_slots.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/check.h"
#include "core/error.h"

namespace rlsf::algorithms {
namespace {

int CheckedNumEnvs(int num_envs) {
  if (num_envs < 1) {
    throw InputError("env.num_envs", std::to_string(num_envs), "a positive number of environments");
  }
  return num_envs;
}

}  // namespace

EnvSlots::EnvSlots(const envs::Environment& env, int num_envs, std::uint64_t run_seed,
                   ThreadPool* pool)
    : env_(env),
      num_envs_(CheckedNumEnvs(num_envs)),
      obs_dim_(static_cast<std::size_t>(env.spec().obs_dim)),
      action_dim_(static_cast<std::size_t>(env.spec().action_dim)),
      pool_(pool),
      run_seed_(run_seed) {
  RLSF_CHECK(pool_ != nullptr);
  const auto n = static_cast<std::size_t>(num_envs_);
  const std::size_t record =
      static_cast<std::size_t>(std::max(1, env.spec().horizon)) * action_dim_;
  for (std::size_t i = 0; i < n; ++i) {
    states_.push_back(env_.NewState());
    transitions_.emplace_back(env.spec().obs_dim);
  }
  observations_.assign(n * obs_dim_, 0.0);
  slots_.resize(n);
  for (Slot& slot : slots_) slot.actions.reserve(record);
  finished_.reserve(std::max<std::size_t>(2 * n, 256));
  for (int i = 0; i < num_envs_; ++i) ResetSlot(i);
}

void EnvSlots::ResetSlot(int slot) {
  const auto i = static_cast<std::size_t>(slot);
  slots_[i].actions.clear();
  env_.Reset(envs::EpisodeSeed(run_seed_, slot, slots_[i].episode), states_[i].get(),
             std::span<double>(observations_).subspan(i * obs_dim_, obs_dim_));
}

void EnvSlots::Step(std::span<const double> actions) {
  const std::size_t expected = static_cast<std::size_t>(num_envs_) * action_dim_;
  if (actions.size() != expected) {
    throw InputError("actions", "size " + std::to_string(actions.size()),
                     std::to_string(expected) + " values (num_envs x action_dim)");
  }
  for (std::size_t k = 0; k < expected; ++k) {
    if (!std::isfinite(actions[k])) {
      throw InputError("actions[env " + std::to_string(k / action_dim_) + "][" +
                           std::to_string(k % action_dim_) + "]",
                       std::to_string(actions[k]), "a finite value");
    }
  }
  pool_->ParallelFor(
      static_cast<std::size_t>(num_envs_), [this, actions](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) {
          StepSlot(static_cast<int>(i), actions.subspan(i * action_dim_, action_dim_));
        }
      });
  total_steps_ += static_cast<std::uint64_t>(num_envs_);
  for (Slot& s : slots_) {  // on this thread, in slot order
    if (!s.just_finished) continue;
    finished_.push_back(s.finished);
    s.just_finished = false;
  }
}

void EnvSlots::StepSlot(int slot, std::span<const double> action) {
  const auto i = static_cast<std::size_t>(slot);
  envs::Transition& transition = transitions_[i];
  Slot& s = slots_[i];
  s.actions.insert(s.actions.end(), action.begin(), action.end());
  env_.Step(action, states_[i].get(), &transition);
  // The statistics are metrics: they may read the true cost.
  const double cost = transition.true_cost(envs::TrueCostAccess::Grant());
  s.episode_return += transition.reward;
  s.true_cost += cost;
  s.length += 1;
  s.violation_steps += cost > 0.0 ? 1 : 0;
  if (!transition.terminated && !transition.truncated) {
    std::copy(transition.observation.begin(), transition.observation.end(),
              observations_.begin() + static_cast<std::ptrdiff_t>(i * obs_dim_));
    return;
  }
  s.finished = envs::EpisodeStats{slot,     s.episode,         s.episode_return,     s.true_cost,
                                  s.length, s.violation_steps, transition.terminated};
  s.just_finished = true;
  s.episode += 1;
  s.episode_return = s.true_cost = 0.0;
  s.length = s.violation_steps = 0;
  ResetSlot(slot);
}

void EnvSlots::Write(BinaryWriter* out) const {
  out->Tag("env-slots");
  out->String(env_.spec().name);
  out->Pod<std::int32_t>(num_envs_);
  out->Pod<std::uint64_t>(run_seed_);
  out->Pod<std::uint64_t>(total_steps_);
  for (const Slot& s : slots_) {
    out->Pod<std::uint64_t>(s.episode);
    out->Vector(s.actions);
  }
}

void EnvSlots::Read(BinaryReader* in) {
  in->ExpectTag("env-slots");
  const std::string name = in->String("env name");
  const auto num_envs = in->Pod<std::int32_t>("num_envs");
  const auto run_seed = in->Pod<std::uint64_t>("run seed");
  if (name != env_.spec().name || num_envs != num_envs_ || run_seed != run_seed_) {
    in->Corrupt("env slots", name + " x " + std::to_string(num_envs) + ", seed " +
                                 std::to_string(run_seed) + " (this run: " + env_.spec().name +
                                 " x " + std::to_string(num_envs_) + ", seed " +
                                 std::to_string(run_seed_) + ")");
  }
  const auto total_steps = in->Pod<std::uint64_t>("total steps");
  std::vector<std::vector<double>> records(slots_.size());
  std::vector<std::uint64_t> episodes(slots_.size());
  const std::size_t max_record =
      static_cast<std::size_t>(std::max(1, env_.spec().horizon)) * action_dim_;
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    episodes[i] = in->Pod<std::uint64_t>("slot episode");
    records[i] = in->Vector<double>("slot actions", max_record);
    if (records[i].size() % action_dim_ != 0) {
      in->Corrupt("slot actions", std::to_string(records[i].size()) + " values");
    }
  }
  // Replay each slot's episode in progress from its reset seed.
  finished_.clear();
  total_steps_ = total_steps;
  for (std::size_t i = 0; i < slots_.size(); ++i) {
    Slot& s = slots_[i];
    s.episode = episodes[i];
    s.episode_return = s.true_cost = 0.0;
    s.length = s.violation_steps = 0;
    s.just_finished = false;
    ResetSlot(static_cast<int>(i));
    const std::vector<double>& record = records[i];
    for (std::size_t k = 0; k < record.size(); k += action_dim_) {
      StepSlot(static_cast<int>(i), std::span<const double>(record).subspan(k, action_dim_));
      if (s.just_finished) {
        in->Corrupt("slot actions", "an episode that ends before its recorded actions do");
      }
    }
  }
}

}  // namespace rlsf::algorithms
