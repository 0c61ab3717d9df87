#include "envs/vector_env.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/check.h"
#include "core/error.h"
#include "core/random.h"

namespace rlsf::envs {

std::uint64_t EpisodeSeed(std::uint64_t run_seed, int slot, std::uint64_t episode) {
  RLSF_CHECK(slot >= 0) << "slot " << slot;
  RLSF_CHECK(episode < (std::uint64_t{1} << 32)) << "episode index " << episode;
  return DeriveSeed(run_seed, "episode", (static_cast<std::uint64_t>(slot) << 32) | episode);
}

namespace {

constexpr std::size_t kPageBytes = 4096;

int CheckedNumEnvs(int num_envs) {
  if (num_envs < 1) {
    throw InputError("num_envs", std::to_string(num_envs), "a positive number of environments");
  }
  return num_envs;
}

int NumParts(int num_envs, const ThreadPool* pool) {
  RLSF_CHECK(pool != nullptr);
  return std::min(num_envs, pool->num_threads());
}

// Throws InputError, field `what`[`row` i][j], for the first non-finite value of `values`, rows of
// `dim` values.
void CheckFinite(std::span<const double> values, std::size_t dim, const char* what,
                 const char* row) {
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (!std::isfinite(values[k])) {
      throw InputError(std::string(what) + "[" + row + " " + std::to_string(k / dim) + "][" +
                           std::to_string(k % dim) + "]",
                       std::to_string(values[k]), "a finite value");
    }
  }
}

// A timed Step costs four clock reads on the caller and two on each worker (about 30 ns each) and
// a look at each worker's clock line, which comes from another core (0.1 us, 2 us when the cores'
// exchanges are slow). So a Step is timed about every kTimingPeriod, and at most one in
// kMaxUntimed + 1 (the pendulum's Steps of 64 slots take 3 us): 1% of the time at most. Longer
// periods (4 ms) and histories (7 timings) made the split lag the machine's changes by tens of
// milliseconds and cost the MuJoCo tasks 1%-5% in a benchmark's quiet phases.
constexpr double kTimingPeriod = 1e-3;  // seconds
constexpr int kMaxUntimed = 63;

}  // namespace

VectorEnv::VectorEnv(const Environment& env, int num_envs, std::uint64_t run_seed, ThreadPool* pool)
    : env_(env),
      num_envs_(CheckedNumEnvs(num_envs)),
      obs_dim_(static_cast<std::size_t>(env.spec().obs_dim)),
      action_dim_(static_cast<std::size_t>(env.spec().action_dim)),
      pool_(pool),
      split_(num_envs_, NumParts(num_envs_, pool)) {
  RLSF_CHECK(obs_dim_ > 0 && action_dim_ > 0) << env.spec().name << ": empty observation or action";
  const auto n = static_cast<std::size_t>(num_envs_);
  // The arrays that the threads write a part each (and the slots' own heap blocks, which malloc
  // serves mostly one after the other from its arena, the first few from earlier gaps) each end
  // before a guard block of a page: the hardware prefetchers stay within a 4 KiB page, so a thread
  // that steps its part away from the other part (see Part) does not fetch the other part's lines
  // at the start of the next array. Each array on whole pages of its own (mmap) did 2%-3% worse
  // than these guards on the pendulum and the driver tasks (probably the rows of the page-aligned
  // arrays sharing cache sets).
  const auto guard = [] { return std::make_unique_for_overwrite<std::byte[]>(kPageBytes); };
  states_.reserve(n);  // read only while stepping
  transitions_.reserve(n);
  guards_[0] = guard();
  for (std::size_t i = 0; i < n; ++i) {
    states_.push_back(env_.NewState());
    transitions_.emplace_back(env.spec().obs_dim);
  }
  guards_[1] = guard();
  observations_.assign(n * obs_dim_, 0.0);
  guards_[2] = guard();
  slots_.resize(n);
  guards_[3] = guard();
  // Step's ParallelFor over [0, num_parts) gives each thread one part (part p on thread p); the
  // parts start near-equal, and a part may grow to all but one slot of each other part.
  const auto num_parts = static_cast<std::size_t>(split_.parts());
  parts_.resize(num_parts);
  for (std::size_t p = 0; p < num_parts; ++p) {
    parts_[p].descending = p % 2 == 0 && p + 1 < num_parts;  // see Part
    parts_[p].finished.resize(n);
  }
  part_clocks_.resize(num_parts);
  sample_starts_.resize(num_parts);
  sample_ends_.resize(num_parts);
  ApplySplit();
  finished_.reserve(std::max<std::size_t>(2 * n, 256));
  Reset(run_seed);
}

std::span<const double> VectorEnv::observation(int slot) const {
  CheckSlot(slot);
  return std::span<const double>(observations_)
      .subspan(static_cast<std::size_t>(slot) * obs_dim_, obs_dim_);
}

void VectorEnv::Reset(std::uint64_t run_seed) {
  run_seed_ = run_seed;
  total_steps_ = 0;
  finished_.clear();
  for (Part& part : parts_) part.num_finished = 0;
  for (int i = 0; i < num_envs_; ++i) {
    slots_[static_cast<std::size_t>(i)] = Slot();
    ResetSlot(i);
  }
}

void VectorEnv::ResetSlot(int slot) {
  const auto i = static_cast<std::size_t>(slot);
  const std::uint64_t seed = EpisodeSeed(run_seed_, slot, slots_[i].episode);
  env_.Reset(seed, states_[i].get(),
             std::span<double>(observations_).subspan(i * obs_dim_, obs_dim_));
}

void VectorEnv::CheckActions(std::span<const double> actions) const {
  const std::size_t expected = static_cast<std::size_t>(num_envs_) * action_dim_;
  if (actions.size() != expected) {
    throw InputError("actions", "size " + std::to_string(actions.size()),
                     std::to_string(expected) + " values (" + std::to_string(num_envs_) +
                         " envs x action_dim " + std::to_string(action_dim_) + ")");
  }
  CheckFinite(actions, action_dim_, "actions", "env");
}

void VectorEnv::CheckSlot(int slot) const {
  RLSF_CHECK(slot >= 0 && slot < num_envs_) << "slot " << slot << " of " << num_envs_;
}

std::uint64_t VectorEnv::slot_episode(int slot) const {
  CheckSlot(slot);
  return slots_[static_cast<std::size_t>(slot)].episode;
}

bool VectorEnv::ReplaySlot(int slot, std::uint64_t episode, std::span<const double> actions) {
  CheckSlot(slot);
  if (actions.size() % action_dim_ != 0) {
    throw InputError("replayed actions", std::to_string(actions.size()) + " values",
                     "a multiple of action_dim " + std::to_string(action_dim_));
  }
  CheckFinite(actions, action_dim_, "replayed actions", "step");
  const auto i = static_cast<std::size_t>(slot);
  slots_[i] = Slot();
  slots_[i].episode = episode;
  ResetSlot(slot);
  for (std::size_t k = 0; k < actions.size(); k += action_dim_) {
    if (StepSlot(slot, actions.subspan(k, action_dim_))) return false;
  }
  return true;
}

int VectorEnv::part_begin(int p) const {
  RLSF_CHECK(p >= 0 && p <= num_parts()) << "part " << p << " of " << num_parts();
  return split_.begin(p);
}

void VectorEnv::set_balancing(bool on) {
  balancing_ = on;
  split_.Reset();
  ApplySplit();
}

void VectorEnv::ApplySplit() {
  for (std::size_t p = 0; p < parts_.size(); ++p) {
    parts_[p].begin = split_.begin(static_cast<int>(p));
    parts_[p].end = split_.begin(static_cast<int>(p) + 1);
  }
}

void VectorEnv::Step(std::span<const double> actions) {
  CheckActions(actions);
  const bool timed = balancing_ && parts_.size() > 1 && untimed_left_-- == 0;
  const Clock::time_point call_start = timed ? Clock::now() : Clock::time_point();
  pool_->ParallelFor(parts_.size(), [this, actions, timed](std::size_t begin, std::size_t end) {
    for (std::size_t p = begin; p < end; ++p) {
      if (timed) part_clocks_[p].start = Clock::now();
      StepPart(parts_[p], actions);
      if (timed) part_clocks_[p].end = Clock::now();
    }
  });
  total_steps_ += static_cast<std::uint64_t>(num_envs_);
  CollectFinished();
  if (timed) Rebalance(call_start);
}

void VectorEnv::Rebalance(Clock::time_point call_start) {
  const auto since_start = [call_start](Clock::time_point t) {
    return std::chrono::duration<double>(t - call_start).count();
  };
  for (std::size_t p = 0; p < parts_.size(); ++p) {
    sample_starts_[p] = since_start(part_clocks_[p].start);
    sample_ends_[p] = since_start(part_clocks_[p].end);
  }
  const double call = since_start(Clock::now());
  untimed_left_ =
      call >= kTimingPeriod ? 0 : std::min(kMaxUntimed, static_cast<int>(kTimingPeriod / call));
  if (split_.Update(sample_starts_, sample_ends_)) ApplySplit();
}

void VectorEnv::StepPart(Part& part, std::span<const double> actions) {
  // Written only when it changes, so that on the steps without an ending the line stays shared
  // with the caller, who reads it after each Step.
  if (part.num_finished != 0) part.num_finished = 0;
  const int first = part.descending ? part.end - 1 : part.begin;
  const int stride = part.descending ? -1 : 1;
  for (int k = 0, slot = first; k < part.end - part.begin; ++k, slot += stride) {
    const auto i = static_cast<std::size_t>(slot);
    if (StepSlot(slot, actions.subspan(i * action_dim_, action_dim_))) {
      part.finished[static_cast<std::size_t>(part.num_finished++)] = slot;
    }
  }
}

bool VectorEnv::StepSlot(int slot, std::span<const double> action) {
  const auto i = static_cast<std::size_t>(slot);
  Transition& transition = transitions_[i];
  env_.Step(action, states_[i].get(), &transition);
  // The statistics are metrics: they may read the true cost.
  const double cost = transition.true_cost(TrueCostAccess::Grant());
  Slot& s = slots_[i];
  s.episode_return += transition.reward;
  s.true_cost += cost;
  s.length += 1;
  s.violation_steps += cost > 0.0 ? 1 : 0;
  if (!transition.terminated && !transition.truncated) {
    std::copy(transition.observation.begin(), transition.observation.end(),
              observations_.begin() + static_cast<std::ptrdiff_t>(i * obs_dim_));
    return false;
  }
  s.finished = EpisodeStats{slot,     s.episode,         s.episode_return,     s.true_cost,
                            s.length, s.violation_steps, transition.terminated};
  s.episode += 1;
  s.episode_return = s.true_cost = 0.0;
  s.length = s.violation_steps = 0;
  ResetSlot(slot);
  return true;
}

void VectorEnv::CollectFinished() {
  // On the calling thread, parts in order and each part's slots in order: slot order, so that the
  // list's order does not depend on threads.
  for (const Part& part : parts_) {
    for (int k = 0; k < part.num_finished; ++k) {
      const int slot =
          part.finished[static_cast<std::size_t>(part.descending ? part.num_finished - 1 - k : k)];
      finished_.push_back(slots_[static_cast<std::size_t>(slot)].finished);
    }
  }
}

}  // namespace rlsf::envs
