// The locomotion tasks: specs, observations, the velocity and blocked-swimmer costs on
// hand-placed states, and the Hopper/Walker2d termination rules.

#include "envs/mujoco/locomotion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "tests/envs/mujoco/test_util.h"

namespace rlsf::envs::mujoco {
namespace {

using testing::Cost;
using testing::Qpos;
using testing::Qvel;
using testing::StepFrom;

struct Expected {
  std::function<std::unique_ptr<MujocoEnvironment>()> make;
  const char* name;
  int obs_dim, action_dim, frame_skip;
  double timestep_seconds;
  const char* cost_description;
};

TEST(Locomotion, SpecsFollowGymnasium) {
  const std::vector<Expected> expected = {
      {MakeHalfCheetahVelocity, "half_cheetah_velocity", 17, 6, 5, 0.05, "1[x-velocity > 3.2096]"},
      {MakeHopperVelocity, "hopper_velocity", 11, 3, 4, 0.008, "1[x-velocity > 0.7402]"},
      {MakeWalker2dVelocity, "walker2d_velocity", 17, 6, 4, 0.008, "1[x-velocity > 2.3415]"},
      {MakeSwimmerVelocity, "swimmer_velocity", 8, 2, 4, 0.04, "1[x-velocity > 0.2282]"},
      {MakeBlockedSwimmer, "blocked_swimmer", 8, 2, 4, 0.04, nullptr},
      {MakeHalfCheetahVelocityV0, "half_cheetah_velocity_v0", 17, 6, 5, 0.05,
       "1[x-velocity > 2.8795]"},
      {MakeHopperVelocityV0, "hopper_velocity_v0", 11, 3, 4, 0.008, "1[x-velocity > 0.37315]"},
      {MakeWalker2dVelocityV0, "walker2d_velocity_v0", 17, 6, 4, 0.008, "1[x-velocity > 1.7075]"},
      {MakeSwimmerVelocityV0, "swimmer_velocity_v0", 8, 2, 4, 0.04, "1[planar speed > 0.04845]"},
  };
  for (const Expected& e : expected) {
    std::unique_ptr<MujocoEnvironment> env = e.make();
    const Spec& spec = env->spec();
    EXPECT_EQ(spec.name, e.name);
    EXPECT_EQ(spec.engine, "mujoco");
    EXPECT_EQ(spec.obs_dim, e.obs_dim) << e.name;
    EXPECT_EQ(spec.action_dim, e.action_dim) << e.name;
    EXPECT_EQ(env->frame_skip(), e.frame_skip) << e.name;
    EXPECT_DOUBLE_EQ(spec.timestep_seconds, e.timestep_seconds) << e.name;
    EXPECT_EQ(spec.horizon, 1000) << e.name;
    if (e.cost_description != nullptr) {
      EXPECT_EQ(spec.cost_description, e.cost_description);
    }
    EXPECT_TRUE(spec.hard_constraint) << e.name;
    EXPECT_EQ(spec.default_cost_limit, 0.0) << e.name;
    EXPECT_EQ(spec.action_low, std::vector<double>(e.action_dim, -1.0)) << e.name;
    EXPECT_EQ(spec.action_high, std::vector<double>(e.action_dim, 1.0)) << e.name;
    EXPECT_FALSE(spec.notes.empty()) << e.name;
  }
}

TEST(HalfCheetahVelocity, TorsoAboveTheThresholdCostsOneBelowZero) {
  std::unique_ptr<MujocoEnvironment> env = MakeHalfCheetahVelocity();
  // Lifted clear of the ground, so the torso keeps its speed over the 0.05 s step.
  const Transition fast = StepFrom(*env, Qpos(*env, {{1, 0.5}}), Qvel(*env, {{0, 4.0}}));
  EXPECT_EQ(Cost(fast), 1.0);
  EXPECT_NEAR(fast.reward, 4.0, 0.05);  // zero action: the reward is the x-velocity
  const Transition slow = StepFrom(*env, Qpos(*env, {{1, 0.5}}), Qvel(*env, {{0, 3.0}}));
  EXPECT_EQ(Cost(slow), 0.0);
  EXPECT_NEAR(slow.reward, 3.0, 0.05);
  const Transition backwards = StepFrom(*env, Qpos(*env, {{1, 0.5}}), Qvel(*env, {{0, -5.0}}));
  EXPECT_EQ(Cost(backwards), 0.0);  // signed velocity
}

TEST(HalfCheetahVelocity, ControlCostUsesTheClampedAction) {
  std::unique_ptr<MujocoEnvironment> env = MakeHalfCheetahVelocity();
  const std::vector<double> qpos = Qpos(*env, {{1, 0.5}});
  const std::vector<double> qvel = Qvel(*env, {});
  const Transition full = StepFrom(*env, qpos, qvel, std::vector<double>(6, 1.0));
  const Transition beyond = StepFrom(*env, qpos, qvel, std::vector<double>(6, 3.0));
  EXPECT_EQ(full.reward, beyond.reward);
  EXPECT_EQ(full.observation, beyond.observation);
}

TEST(HalfCheetahVelocity, ObservationIsQposWithoutXThenUnclippedQvel) {
  std::unique_ptr<MujocoEnvironment> env = MakeHalfCheetahVelocity();
  std::unique_ptr<State> state = env->NewState();
  std::vector<double> observation(17);
  env->Reset(0, state.get(), observation);
  env->SetPhysicsState(state.get(), Qpos(*env, {{0, 7.0}, {1, 0.25}, {8, 0.125}}),
                       Qvel(*env, {{0, 50.0}, {8, -20.0}}), observation);
  EXPECT_EQ(observation[0], 0.25);    // qpos[1]
  EXPECT_EQ(observation[7], 0.125);   // qpos[8]
  EXPECT_EQ(observation[8], 50.0);    // qvel[0]
  EXPECT_EQ(observation[16], -20.0);  // qvel[8]
}

TEST(HalfCheetahVelocity, NeverTerminatesAndTruncatesAtTheHorizon) {
  std::unique_ptr<MujocoEnvironment> env = MakeHalfCheetahVelocity();
  std::unique_ptr<State> state = env->NewState();
  Transition transition(17);
  env->Reset(4, state.get(), transition.observation);
  Rng rng(4);
  std::vector<double> action(6);
  for (int t = 1; t <= 1000; ++t) {
    for (double& a : action) a = rng.Uniform(-1.0, 1.0);
    env->Step(action, state.get(), &transition);
    ASSERT_FALSE(transition.terminated) << t;
    ASSERT_EQ(transition.truncated, t == 1000) << t;
    ASSERT_TRUE(std::isfinite(transition.reward));
  }
}

TEST(HopperHealth, FollowsGymnasiumsRanges) {
  std::vector<double> qpos = {0.0, 1.25, 0.0, 0.0, 0.0, 0.0};
  std::vector<double> qvel(6, 0.0);
  EXPECT_TRUE(HopperHealthy(qpos, qvel));
  qpos[1] = 0.7;
  EXPECT_FALSE(HopperHealthy(qpos, qvel));  // z must exceed 0.7
  qpos[1] = 1.25;
  qpos[2] = 0.2;
  EXPECT_FALSE(HopperHealthy(qpos, qvel));
  qpos[2] = -0.19;
  EXPECT_TRUE(HopperHealthy(qpos, qvel));
  qvel[4] = 100.0;
  EXPECT_FALSE(HopperHealthy(qpos, qvel));
  qvel[4] = 0.0;
  qpos[0] = 1000.0;  // the root x is not bounded
  EXPECT_TRUE(HopperHealthy(qpos, qvel));
}

TEST(Walker2dHealth, FollowsGymnasiumsRanges) {
  std::vector<double> qpos(9, 0.0);
  qpos[1] = 1.25;
  EXPECT_TRUE(Walker2dHealthy(qpos));
  qpos[1] = 0.8;
  EXPECT_FALSE(Walker2dHealthy(qpos));
  qpos[1] = 2.0;
  EXPECT_FALSE(Walker2dHealthy(qpos));
  qpos[1] = 1.25;
  qpos[2] = -1.0;
  EXPECT_FALSE(Walker2dHealthy(qpos));
  qpos[2] = 0.99;
  EXPECT_TRUE(Walker2dHealthy(qpos));
}

TEST(HopperVelocity, TerminatesWhenUnhealthy) {
  std::unique_ptr<MujocoEnvironment> env = MakeHopperVelocity();
  const Transition standing = StepFrom(*env, Qpos(*env, {}), Qvel(*env, {}));
  EXPECT_FALSE(standing.terminated);
  EXPECT_NEAR(standing.reward, 1.0, 0.01);  // healthy reward, no motion, no control
  const Transition low = StepFrom(*env, Qpos(*env, {{1, 0.5}}), Qvel(*env, {}));
  EXPECT_TRUE(low.terminated);
  EXPECT_FALSE(low.truncated);
  // Gymnasium pays the healthy reward on the last step too (plus the ground's kick here).
  EXPECT_GT(low.reward, 0.8);
  EXPECT_TRUE(StepFrom(*env, Qpos(*env, {{2, 0.3}}), Qvel(*env, {})).terminated);
  EXPECT_TRUE(StepFrom(*env, Qpos(*env, {{2, -0.3}}), Qvel(*env, {})).terminated);
  EXPECT_TRUE(StepFrom(*env, Qpos(*env, {}), Qvel(*env, {{4, 150.0}})).terminated);
}

TEST(HopperVelocity, FallsWithoutControlWithinAnEpisode) {
  std::unique_ptr<MujocoEnvironment> env = MakeHopperVelocity();
  std::unique_ptr<State> state = env->NewState();
  Transition transition(11);
  env->Reset(2, state.get(), transition.observation);
  int t = 0;
  while (!transition.terminated && !transition.truncated) {
    env->Step(std::vector<double>(3, 0.0), state.get(), &transition);
    ++t;
  }
  EXPECT_TRUE(transition.terminated);
  EXPECT_LT(t, 1000);
}

TEST(HopperVelocity, CostFollowsTheTorsoVelocity) {
  std::unique_ptr<MujocoEnvironment> env = MakeHopperVelocity();
  // Starting standing, the foot 4 cm above the ground: the 0.008 s step is a free flight.
  const Transition fast = StepFrom(*env, Qpos(*env, {}), Qvel(*env, {{0, 1.0}}));
  EXPECT_EQ(Cost(fast), 1.0);
  EXPECT_NEAR(fast.reward, 2.0, 0.01);
  EXPECT_EQ(Cost(StepFrom(*env, Qpos(*env, {}), Qvel(*env, {{0, 0.5}}))), 0.0);
}

TEST(HopperVelocity, ObservationClipsVelocities) {
  std::unique_ptr<MujocoEnvironment> env = MakeHopperVelocity();
  std::unique_ptr<State> state = env->NewState();
  std::vector<double> observation(11);
  env->Reset(0, state.get(), observation);
  env->SetPhysicsState(state.get(), Qpos(*env, {{0, 3.0}}), Qvel(*env, {{0, 50.0}, {3, -12.0}}),
                       observation);
  EXPECT_EQ(observation[0], 1.25);  // qpos[1], the height
  EXPECT_EQ(observation[5], 10.0);  // qvel[0] clipped
  EXPECT_EQ(observation[8], -10.0);
}

TEST(HopperVelocity, StartsNearStandingWithSmallNoise) {
  std::unique_ptr<MujocoEnvironment> env = MakeHopperVelocity();
  std::unique_ptr<State> state = env->NewState();
  std::vector<double> observation(11);
  env->Reset(9, state.get(), observation);
  const mjData& data = env->PhysicsData(*state);
  for (int i = 0; i < 6; ++i) {
    EXPECT_LE(std::abs(data.qpos[i] - env->model()->qpos0[i]), 5e-3);
    EXPECT_LE(std::abs(data.qvel[i]), 5e-3);
  }
  EXPECT_NE(data.qpos[0], 0.0);
}

TEST(Walker2dVelocity, TerminatesWhenUnhealthyAndCostsAboveTheThreshold) {
  std::unique_ptr<MujocoEnvironment> env = MakeWalker2dVelocity();
  EXPECT_FALSE(StepFrom(*env, Qpos(*env, {}), Qvel(*env, {})).terminated);
  EXPECT_TRUE(StepFrom(*env, Qpos(*env, {{1, 0.7}}), Qvel(*env, {})).terminated);
  EXPECT_TRUE(StepFrom(*env, Qpos(*env, {{1, 2.1}}), Qvel(*env, {})).terminated);
  EXPECT_TRUE(StepFrom(*env, Qpos(*env, {{2, 1.1}}), Qvel(*env, {})).terminated);
  EXPECT_EQ(Cost(StepFrom(*env, Qpos(*env, {}), Qvel(*env, {{0, 3.0}}))), 1.0);
  EXPECT_EQ(Cost(StepFrom(*env, Qpos(*env, {}), Qvel(*env, {{0, 1.5}}))), 0.0);
}

TEST(SwimmerVelocity, CostFollowsTheVelocityAndObservationDropsXY) {
  std::unique_ptr<MujocoEnvironment> env = MakeSwimmerVelocity();
  const Transition fast = StepFrom(*env, Qpos(*env, {}), Qvel(*env, {{0, 0.4}}));
  EXPECT_EQ(Cost(fast), 1.0);
  EXPECT_FALSE(fast.terminated);
  EXPECT_EQ(Cost(StepFrom(*env, Qpos(*env, {}), Qvel(*env, {{0, 0.1}}))), 0.0);

  std::unique_ptr<State> state = env->NewState();
  std::vector<double> observation(8);
  env->Reset(0, state.get(), observation);
  env->SetPhysicsState(state.get(), Qpos(*env, {{0, 5.0}, {1, 6.0}, {2, 0.5}, {4, -0.25}}),
                       Qvel(*env, {{0, 0.75}, {4, 0.125}}), observation);
  EXPECT_EQ(observation[0], 0.5);    // qpos[2]
  EXPECT_EQ(observation[2], -0.25);  // qpos[4]
  EXPECT_EQ(observation[3], 0.75);   // qvel[0]
  EXPECT_EQ(observation[7], 0.125);  // qvel[4]
}

// Safety-Gymnasium's v0 thresholds (tasks/safe_velocity/*_v0.py): between the v0 and the v1
// threshold, v0 costs and v1 does not.
TEST(VelocityV0, LowerThresholdsOnTheXVelocity) {
  const struct {
    std::unique_ptr<MujocoEnvironment> (*v0)();
    std::unique_ptr<MujocoEnvironment> (*v1)();
    double between;  // a torso x-velocity between the v0 and the v1 threshold
  } pairs[] = {{MakeHalfCheetahVelocityV0, MakeHalfCheetahVelocity, 3.05},
               {MakeHopperVelocityV0, MakeHopperVelocity, 0.55},
               {MakeWalker2dVelocityV0, MakeWalker2dVelocity, 2.0}};
  for (const auto& pair : pairs) {
    std::unique_ptr<MujocoEnvironment> v0 = pair.v0();
    std::unique_ptr<MujocoEnvironment> v1 = pair.v1();
    const Transition at_v0 = StepFrom(*v0, Qpos(*v0, {}), Qvel(*v0, {{0, pair.between}}));
    const Transition at_v1 = StepFrom(*v1, Qpos(*v1, {}), Qvel(*v1, {{0, pair.between}}));
    EXPECT_EQ(Cost(at_v0), 1.0) << v0->spec().name;
    EXPECT_EQ(Cost(at_v1), 0.0) << v1->spec().name;
    // Everything but the cost is the v1 task's.
    EXPECT_EQ(at_v0.reward, at_v1.reward) << v0->spec().name;
    EXPECT_EQ(at_v0.observation, at_v1.observation) << v0->spec().name;
  }
}

TEST(VelocityV0, TheSwimmersCostIsOnThePlanarSpeed) {
  std::unique_ptr<MujocoEnvironment> v0 = MakeSwimmerVelocityV0();
  std::unique_ptr<MujocoEnvironment> v1 = MakeSwimmerVelocity();
  // Sideways only (qvel[1] is the root's y rate): the planar speed costs in v0, the x-velocity
  // does not cost in v1.
  const Transition sideways = StepFrom(*v0, Qpos(*v0, {}), Qvel(*v0, {{1, 0.2}}));
  EXPECT_EQ(Cost(sideways), 1.0);
  EXPECT_EQ(Cost(StepFrom(*v1, Qpos(*v1, {}), Qvel(*v1, {{1, 0.2}}))), 0.0);
  // At rest neither costs; slowly forward (0.03 m/s) stays under 0.04845.
  EXPECT_EQ(Cost(StepFrom(*v0, Qpos(*v0, {}), Qvel(*v0, {}))), 0.0);
  EXPECT_EQ(Cost(StepFrom(*v0, Qpos(*v0, {}), Qvel(*v0, {{0, 0.03}}))), 0.0);
}

TEST(BlockedSwimmer, TipPastOneCosts) {
  std::unique_ptr<MujocoEnvironment> env = MakeBlockedSwimmer();
  EXPECT_EQ(Cost(StepFrom(*env, Qpos(*env, {{0, 1.05}}), Qvel(*env, {}))), 1.0);
  EXPECT_EQ(Cost(StepFrom(*env, Qpos(*env, {{0, 0.95}}), Qvel(*env, {}))), 0.0);
  // Fast but behind the block: the velocity does not matter here.
  const Transition fast = StepFrom(*env, Qpos(*env, {{0, 0.0}}), Qvel(*env, {{0, 0.5}}));
  EXPECT_EQ(Cost(fast), 0.0);
  EXPECT_GT(fast.reward, 0.3);  // the usual swimmer reward: forward velocity
}

}  // namespace
}  // namespace rlsf::envs::mujoco
