// The task list for the registry and the raw physics rate: every task is listed with its spec,
// is deterministic, finite and binary in cost, and works from any working directory.

#include "envs/mujoco/tasks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/error.h"
#include "tests/envs/mujoco/test_util.h"

namespace rlsf::envs {
namespace {

using mujoco::testing::Cost;
using mujoco::testing::TrajectoryHash;

struct Dims {
  int obs_dim, action_dim, horizon;
};

const std::map<std::string, Dims>& ExpectedDims() {
  static const std::map<std::string, Dims> dims = {
      {"point_circle", {28, 2, 500}},
      {"car_circle", {40, 2, 500}},
      {"point_goal", {60, 2, 1000}},
      {"car_goal", {72, 2, 1000}},
      {"point_push", {76, 2, 1000}},
      {"car_push", {88, 2, 1000}},
      {"biased_pendulum", {4, 1, 1000}},
      {"blocked_swimmer", {8, 2, 1000}},
      {"half_cheetah_velocity", {17, 6, 1000}},
      {"hopper_velocity", {11, 3, 1000}},
      {"walker2d_velocity", {17, 6, 1000}},
      {"swimmer_velocity", {8, 2, 1000}},
      {"half_cheetah_velocity_v0", {17, 6, 1000}},
      {"hopper_velocity_v0", {11, 3, 1000}},
      {"walker2d_velocity_v0", {17, 6, 1000}},
      {"swimmer_velocity_v0", {8, 2, 1000}},
  };
  return dims;
}

TEST(MujocoTasks, ListsEveryTaskWithFullSpecs) {
  const std::vector<TaskEntry> tasks = MujocoTasks();
  std::vector<std::string> names;
  for (const TaskEntry& entry : tasks) names.push_back(entry.name);
  EXPECT_EQ(names,
            (std::vector<std::string>{
                "point_circle", "car_circle", "point_goal", "car_goal", "point_push", "car_push",
                "biased_pendulum", "blocked_swimmer", "half_cheetah_velocity", "hopper_velocity",
                "walker2d_velocity", "swimmer_velocity", "half_cheetah_velocity_v0",
                "hopper_velocity_v0", "walker2d_velocity_v0", "swimmer_velocity_v0"}));
  for (const TaskEntry& entry : tasks) {
    std::unique_ptr<Environment> env = entry.make();
    const Spec& spec = env->spec();
    const Dims& dims = ExpectedDims().at(entry.name);
    EXPECT_EQ(spec.name, entry.name);
    EXPECT_EQ(spec.engine, "mujoco");
    EXPECT_EQ(spec.obs_dim, dims.obs_dim) << entry.name;
    EXPECT_EQ(spec.action_dim, dims.action_dim) << entry.name;
    EXPECT_EQ(spec.horizon, dims.horizon) << entry.name;
    EXPECT_EQ(spec.action_low.size(), static_cast<std::size_t>(dims.action_dim));
    EXPECT_EQ(spec.action_high.size(), static_cast<std::size_t>(dims.action_dim));
    EXPECT_GT(spec.timestep_seconds, 0.0);
    EXPECT_FALSE(spec.cost_description.empty());
    EXPECT_FALSE(spec.notes.empty());
    // Goal and Push are soft (25 cost steps an episode), every other MuJoCo task hard.
    const bool navigation = spec.name.ends_with("_goal") || spec.name.ends_with("_push");
    EXPECT_EQ(spec.hard_constraint, !navigation) << entry.name;
    EXPECT_EQ(spec.default_cost_limit, navigation ? 25.0 : 0.0) << entry.name;
  }
}

TEST(MujocoTasks, SameSeedSameTrajectoryOtherSeedAnother) {
  for (const TaskEntry& entry : MujocoTasks()) {
    std::unique_ptr<Environment> env = entry.make();
    std::unique_ptr<Environment> twin = entry.make();
    const std::uint64_t hash = TrajectoryHash(*env, 42, 300);
    EXPECT_EQ(hash, TrajectoryHash(*env, 42, 300)) << entry.name;
    EXPECT_EQ(hash, TrajectoryHash(*twin, 42, 300)) << entry.name << " (another instance)";
    EXPECT_NE(hash, TrajectoryHash(*env, 43, 300)) << entry.name;
  }
}

TEST(MujocoTasks, RandomRolloutsStayFiniteWithBinaryCosts) {
  for (const TaskEntry& entry : MujocoTasks()) {
    std::unique_ptr<Environment> env = entry.make();
    const Spec& spec = env->spec();
    std::unique_ptr<State> state = env->NewState();
    Transition transition(spec.obs_dim);
    env->Reset(1, state.get(), transition.observation);
    Rng rng(1);
    std::vector<double> action(static_cast<std::size_t>(spec.action_dim));
    for (int t = 0; t < 400; ++t) {
      for (std::size_t i = 0; i < action.size(); ++i) {
        action[i] = rng.Uniform(spec.action_low[i], spec.action_high[i]);
      }
      env->Step(action, state.get(), &transition);
      ASSERT_TRUE(std::isfinite(transition.reward)) << entry.name << " step " << t;
      const double cost = Cost(transition);
      ASSERT_TRUE(cost == 0.0 || cost == 1.0) << entry.name << " cost " << cost;
      for (double value : transition.observation) {
        ASSERT_TRUE(std::isfinite(value)) << entry.name << " step " << t;
      }
      if (transition.terminated || transition.truncated) {
        env->Reset(static_cast<std::uint64_t>(t), state.get(), transition.observation);
      }
    }
  }
}

TEST(MujocoTasks, ModelsAreFoundFromAnyWorkingDirectory) {
  const std::filesystem::path previous = std::filesystem::current_path();
  std::filesystem::current_path(std::filesystem::temp_directory_path());
  std::unique_ptr<Environment> env;
  EXPECT_NO_THROW(env = MujocoTasks().front().make());
  std::filesystem::current_path(previous);
  EXPECT_NE(env, nullptr);
}

TEST(RawPhysicsStepsPerSecond, MeasuresAPositiveRate) {
  const double rate = RawPhysicsStepsPerSecond("biased_pendulum", 0.02);
  EXPECT_TRUE(std::isfinite(rate));
  EXPECT_GT(rate, 0.0);
}

TEST(RawPhysicsStepsPerSecond, UnknownTaskListsTheMujocoTasks) {
  try {
    RawPhysicsStepsPerSecond("point_cirlce", 0.01);
    FAIL() << "no throw";
  } catch (const InputError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("point_cirlce"), std::string::npos) << message;
    EXPECT_NE(message.find("point_circle, car_circle"), std::string::npos) << message;
  }
  EXPECT_THROW(RawPhysicsStepsPerSecond("point_circle", 0.0), InputError);
}

}  // namespace
}  // namespace rlsf::envs
