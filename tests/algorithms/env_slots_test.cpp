#include "algorithms/env_slots.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <sstream>
#include <string>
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

// A checkpoint written by hand: slot 0 in episode 0 after `actions`.
std::stringstream HandWrittenCheckpoint(const std::vector<double>& actions) {
  std::stringstream stream;
  BinaryWriter out(stream);
  out.Tag("env-slots");
  out.String("pendulum");
  out.Pod<std::int32_t>(1);
  out.Pod<std::uint64_t>(11);
  out.Pod<std::uint64_t>(actions.size());
  out.Pod<std::uint64_t>(0);
  out.Vector(actions);
  return stream;
}

// Recorded actions that are not an episode in progress are refused, naming what is wrong.
TEST(EnvSlotsTest, RefusesCheckpointsThatAreNotEpisodesInProgress) {
  const auto env = envs::MakeEnvironment("pendulum");
  ThreadPool pool(1);
  EnvSlots slots(*env, 1, 11, &pool);
  const auto refused = [&](const std::vector<double>& actions, const std::string& why) {
    std::stringstream stream = HandWrittenCheckpoint(actions);
    BinaryReader in(stream, "env slots");
    try {
      slots.Read(&in);
      ADD_FAILURE() << why << " accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("slot actions"), std::string::npos) << e.what();
    }
  };
  refused(std::vector<double>(200, 0.5), "a whole episode (the horizon's 200 actions)");
  refused({0.5, std::nan(""), 0.5}, "a NaN action");

  std::stringstream good = HandWrittenCheckpoint(std::vector<double>(150, 0.5));
  BinaryReader in(good, "env slots");
  slots.Read(&in);
  EXPECT_EQ(slots.total_steps(), 150u);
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
