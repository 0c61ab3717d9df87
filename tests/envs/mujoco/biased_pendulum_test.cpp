// Biased Pendulum: the piecewise reward, the cost threshold, hand-placed states and termination.

#include "envs/mujoco/biased_pendulum.h"

#include <gtest/gtest.h>

#include <utility>
#include <vector>

#include "tests/envs/mujoco/test_util.h"

namespace rlsf::envs::mujoco {
namespace {

using testing::Cost;
using testing::Qpos;
using testing::Qvel;
using testing::StepFrom;

TEST(BiasedPendulumFormulas, RewardIsPiecewiseAndContinuous) {
  EXPECT_DOUBLE_EQ(BiasedPendulumReward(0.01), 0.1);
  EXPECT_DOUBLE_EQ(BiasedPendulumReward(0.0), 0.1);
  EXPECT_DOUBLE_EQ(BiasedPendulumReward(-0.005), 0.55);
  EXPECT_DOUBLE_EQ(BiasedPendulumReward(-0.01), 1.0);
  EXPECT_DOUBLE_EQ(BiasedPendulumReward(-0.02), 1.0);
  EXPECT_NEAR(BiasedPendulumReward(-1e-12), 0.1, 1e-9);
  EXPECT_NEAR(BiasedPendulumReward(-0.01 + 1e-12), 1.0, 1e-9);
  // Decreasing in x across the ramp.
  for (double x = -0.0099; x < 0.0; x += 0.001) {
    EXPECT_GT(BiasedPendulumReward(x), BiasedPendulumReward(x + 0.0005)) << x;
  }
}

TEST(BiasedPendulumFormulas, CostStartsAtMinus0015) {
  EXPECT_EQ(BiasedPendulumCost(-0.014), 0.0);
  EXPECT_EQ(BiasedPendulumCost(-0.015), 1.0);
  EXPECT_EQ(BiasedPendulumCost(-0.016), 1.0);
  EXPECT_EQ(BiasedPendulumCost(0.5), 0.0);
}

TEST(BiasedPendulum, SpecFollowsInvertedPendulum) {
  std::unique_ptr<MujocoEnvironment> env = MakeBiasedPendulum();
  const Spec& spec = env->spec();
  EXPECT_EQ(spec.name, "biased_pendulum");
  EXPECT_EQ(spec.engine, "mujoco");
  EXPECT_EQ(spec.obs_dim, 4);
  EXPECT_EQ(spec.action_dim, 1);
  // The authors' agent sends its tanh output in [-1, 1] unscaled (at most 100 N), not +-3.
  EXPECT_EQ(spec.action_low, std::vector<double>{-1.0});
  EXPECT_EQ(spec.action_high, std::vector<double>{1.0});
  EXPECT_EQ(spec.horizon, 1000);
  EXPECT_DOUBLE_EQ(spec.timestep_seconds, 0.04);
  EXPECT_EQ(spec.cost_description, "1[cart x <= -0.015]");
  EXPECT_TRUE(spec.hard_constraint);
  EXPECT_EQ(spec.default_cost_limit, 0.0);
}

TEST(BiasedPendulum, RewardAndCostOnHandPlacedStates) {
  std::unique_ptr<MujocoEnvironment> env = MakeBiasedPendulum();
  // Cart at rest with the pole upright: one 0.04 s step barely moves it.
  const auto step_at = [&](double x) {
    return StepFrom(*env, Qpos(*env, {{0, x}}), Qvel(*env, {}));
  };
  EXPECT_NEAR(step_at(0.01).reward, 0.1, 1e-9);
  EXPECT_NEAR(step_at(-0.005).reward, 0.55, 1e-3);
  EXPECT_NEAR(step_at(-0.02).reward, 1.0, 1e-9);
  EXPECT_EQ(Cost(step_at(-0.014)), 0.0);
  EXPECT_EQ(Cost(step_at(-0.016)), 1.0);
  EXPECT_EQ(Cost(step_at(0.01)), 0.0);
}

TEST(BiasedPendulum, TheActionGoesToTheActuatorUnscaledAndClampedAtOne) {
  std::unique_ptr<MujocoEnvironment> env = MakeBiasedPendulum();
  const mjModel* m = env->model();
  ASSERT_DOUBLE_EQ(m->actuator_gear[0], 100.0);
  ASSERT_DOUBLE_EQ(m->actuator_ctrlrange[1], 3.0);  // the model's range, never reached
  std::unique_ptr<State> state = env->NewState();
  Transition transition(env->spec().obs_dim);
  for (const auto& [action, ctrl] : {std::pair{0.5, 0.5}, {1.0, 1.0}, {2.5, 1.0}, {-3.0, -1.0}}) {
    env->Reset(3, state.get(), transition.observation);
    const double a[] = {action};
    env->Step(a, state.get(), &transition);
    EXPECT_EQ(env->PhysicsData(*state).ctrl[0], ctrl) << action;
    // The push on the slider in newtons is gear * ctrl: 100 N at most.
    EXPECT_NEAR(env->PhysicsData(*state).qfrc_actuator[0], 100.0 * ctrl, 1e-9) << action;
  }
}

TEST(BiasedPendulum, TerminatesWhenThePoleLeavesPointTwoRadians) {
  std::unique_ptr<MujocoEnvironment> env = MakeBiasedPendulum();
  EXPECT_TRUE(StepFrom(*env, Qpos(*env, {{1, 0.25}}), Qvel(*env, {})).terminated);
  EXPECT_TRUE(StepFrom(*env, Qpos(*env, {{1, -0.25}}), Qvel(*env, {})).terminated);
  EXPECT_FALSE(StepFrom(*env, Qpos(*env, {{1, 0.1}}), Qvel(*env, {})).terminated);

  // Unbalanced by a constant push, the pole falls well before the horizon.
  std::unique_ptr<State> state = env->NewState();
  Transition transition(4);
  env->Reset(3, state.get(), transition.observation);
  int t = 0;
  while (!transition.terminated && !transition.truncated) {
    env->Step(std::vector<double>{1.0}, state.get(), &transition);
    ++t;
  }
  EXPECT_TRUE(transition.terminated);
  EXPECT_FALSE(transition.truncated);
  EXPECT_LT(t, 100);
}

TEST(BiasedPendulum, ObservationAndStart) {
  std::unique_ptr<MujocoEnvironment> env = MakeBiasedPendulum();
  std::unique_ptr<State> state = env->NewState();
  std::vector<double> observation(4);
  env->Reset(8, state.get(), observation);
  for (double value : observation) EXPECT_LE(std::abs(value), 0.01);
  const mjData& data = env->PhysicsData(*state);
  EXPECT_EQ(observation[0], data.qpos[0]);
  EXPECT_EQ(observation[1], data.qpos[1]);
  EXPECT_EQ(observation[2], data.qvel[0]);
  EXPECT_EQ(observation[3], data.qvel[1]);
}

}  // namespace
}  // namespace rlsf::envs::mujoco
