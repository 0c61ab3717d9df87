#include "algorithms/env_slots.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <sstream>
#include <vector>

#include "core/error.h"
#include "core/random.h"
#include "core/serialize.h"
#include "core/thread_pool.h"
#include "envs/registry.h"
#include "envs/vector_env.h"

namespace rlsf::algorithms {
namespace {

std::vector<double> RandomActions(const envs::Spec& spec, int n, Rng* rng) {
  std::vector<double> actions(static_cast<std::size_t>(n * spec.action_dim));
  for (std::size_t k = 0; k < actions.size(); ++k) {
    const int j = static_cast<int>(k) % spec.action_dim;
    actions[k] = rng->Uniform(spec.action_low[j], spec.action_high[j]);
  }
  return actions;
}

void ExpectSameEpisodes(std::span<const envs::EpisodeStats> a,
                        std::span<const envs::EpisodeStats> b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].slot, b[i].slot);
    EXPECT_EQ(a[i].episode, b[i].episode);
    EXPECT_EQ(a[i].episode_return, b[i].episode_return);
    EXPECT_EQ(a[i].true_cost, b[i].true_cost);
    EXPECT_EQ(a[i].length, b[i].length);
    EXPECT_EQ(a[i].violation_steps, b[i].violation_steps);
  }
}

// The same trajectories as envs::VectorEnv: same seeds, same auto-reset, same statistics.
TEST(EnvSlotsTest, StepsLikeVectorEnv) {
  const auto env = envs::MakeEnvironment("pendulum_constrained");
  ThreadPool pool(2);
  EnvSlots slots(*env, 3, 7, &pool);
  envs::VectorEnv vec(*env, 3, 7, &pool);
  Rng rng(1);
  for (int t = 0; t < 450; ++t) {
    const std::vector<double> actions = RandomActions(env->spec(), 3, &rng);
    slots.Step(actions);
    vec.Step(actions);
    ASSERT_TRUE(std::equal(slots.observations().begin(), slots.observations().end(),
                           vec.observations().begin()))
        << "step " << t;
  }
  ExpectSameEpisodes(slots.finished_episodes(), vec.finished_episodes());
  EXPECT_EQ(slots.finished_episodes().size(), 6u);
  EXPECT_EQ(slots.total_steps(), vec.total_steps());
}

// A checkpoint mid-episode restores the states exactly by replaying the episodes' actions.
TEST(EnvSlotsTest, CheckpointReplaysEpisodesInProgressExactly) {
  const auto env = envs::MakeEnvironment("pendulum_constrained");
  ThreadPool pool(1);
  EnvSlots original(*env, 2, 11, &pool);
  Rng rng(3);
  for (int t = 0; t < 333; ++t) original.Step(RandomActions(env->spec(), 2, &rng));
  std::stringstream stream;
  BinaryWriter writer(stream);
  original.Write(&writer);

  EnvSlots restored(*env, 2, 11, &pool);
  BinaryReader reader(stream, "env slots");
  restored.Read(&reader);
  EXPECT_EQ(restored.total_steps(), original.total_steps());
  ASSERT_TRUE(std::equal(restored.observations().begin(), restored.observations().end(),
                         original.observations().begin()));
  original.ClearFinishedEpisodes();
  for (int t = 0; t < 300; ++t) {
    const std::vector<double> actions = RandomActions(env->spec(), 2, &rng);
    original.Step(actions);
    restored.Step(actions);
    ASSERT_TRUE(std::equal(restored.observations().begin(), restored.observations().end(),
                           original.observations().begin()))
        << "step " << t;
  }
  // The episodes in progress at the checkpoint finish with the statistics they would have had.
  ExpectSameEpisodes(restored.finished_episodes(), original.finished_episodes());
  EXPECT_FALSE(restored.finished_episodes().empty());

  // Another run (seed or size) is refused.
  std::stringstream again;
  BinaryWriter again_writer(again);
  original.Write(&again_writer);
  EnvSlots other(*env, 3, 11, &pool);
  BinaryReader other_reader(again, "env slots");
  EXPECT_THROW(other.Read(&other_reader), InputError);
}

TEST(EnvSlotsTest, RefusesBadActionsAndSizes) {
  const auto env = envs::MakeEnvironment("pendulum");
  ThreadPool pool(1);
  EXPECT_THROW(EnvSlots(*env, 0, 1, &pool), InputError);
  EnvSlots slots(*env, 2, 1, &pool);
  EXPECT_THROW(slots.Step(std::vector<double>{0.0}), InputError);
  EXPECT_THROW(slots.Step(std::vector<double>{0.0, std::nan("")}), InputError);
}

}  // namespace
}  // namespace rlsf::algorithms
