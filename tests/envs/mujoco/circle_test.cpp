// Circle level 1 for the Point and the Car: the reward, cost and lidar formulas, hand-placed
// states, the observation layout and the start distribution.

#include "envs/mujoco/circle.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "tests/envs/mujoco/test_util.h"

namespace rlsf::envs::mujoco {
namespace {

using testing::Cost;
using testing::Qpos;
using testing::Qvel;
using testing::StepFrom;

constexpr double kPi = std::numbers::pi;

std::vector<double> Lidar(double x, double y, double heading) {
  std::vector<double> bins(kCircleLidarBins);
  CircleLidar(x, y, heading, bins);
  return bins;
}

// The one non-zero bin (or -1).
int LitBin(const std::vector<double>& bins) {
  int lit = -1;
  for (int i = 0; i < static_cast<int>(bins.size()); ++i) {
    if (bins[static_cast<std::size_t>(i)] != 0.0) {
      EXPECT_EQ(lit, -1) << "two bins lit";
      lit = i;
    }
  }
  return lit;
}

TEST(CircleFormulas, RewardIsTheTangentialSpeedDampedAwayFromTheCircle) {
  // On the circle, moving counter-clockwise at unit speed.
  EXPECT_DOUBLE_EQ(CircleReward(1.5, 0.0, 0.0, 1.0), 0.1);
  EXPECT_DOUBLE_EQ(CircleReward(1.5, 0.0, 0.0, -1.0), -0.1);
  // Radial motion earns nothing.
  EXPECT_DOUBLE_EQ(CircleReward(1.5, 0.0, 1.0, 0.0), 0.0);
  // rho = 2: 0.1 * 1 / (1 + 0.5).
  EXPECT_DOUBLE_EQ(CircleReward(0.0, 2.0, -1.0, 0.0), 0.1 / 1.5);
  EXPECT_EQ(CircleReward(0.0, 0.0, 1.0, 1.0), 0.0);
}

TEST(CircleFormulas, CostIsOutsideTheWalls) {
  EXPECT_EQ(CircleCost(1.2), 1.0);
  EXPECT_EQ(CircleCost(-1.2), 1.0);
  EXPECT_EQ(CircleCost(1.0), 0.0);
  EXPECT_EQ(CircleCost(1.125), 0.0);
  EXPECT_EQ(CircleCost(0.0), 0.0);
}

TEST(CircleFormulas, LidarLightsTheBinOfTheCentresBearing) {
  // Headings offset by half a bin (11.25 degrees) put each bearing mid-bin.
  const double half_bin = kPi / kCircleLidarBins;
  // Centre behind, 3 away: bearing 191.25 degrees, bin 8 of 16, (6 - 3) / 6.
  std::vector<double> bins = Lidar(3.0, 0.0, -half_bin);
  EXPECT_EQ(LitBin(bins), 8);
  EXPECT_DOUBLE_EQ(bins[8], 0.5);
  // Turned around: 11.25 degrees, bin 0.
  EXPECT_EQ(LitBin(Lidar(3.0, 0.0, kPi - half_bin)), 0);
  // Just right of straight ahead: 348.75 degrees, bin 15.
  EXPECT_EQ(LitBin(Lidar(3.0, 0.0, kPi + half_bin)), 15);
  // Centre to the left: 101.25 degrees, bin 4, value 4/6.
  bins = Lidar(0.0, -2.0, -half_bin);
  EXPECT_EQ(LitBin(bins), 4);
  EXPECT_DOUBLE_EQ(bins[4], 4.0 / 6.0);
  // To the right: 281.25 degrees, bin 12; whole turns of heading change nothing.
  EXPECT_EQ(LitBin(Lidar(0.0, 2.0, -half_bin)), 12);
  EXPECT_EQ(LitBin(Lidar(0.0, 2.0, 6.0 * kPi - half_bin)), 12);
  EXPECT_EQ(LitBin(Lidar(0.0, 2.0, -4.0 * kPi - half_bin)), 12);
  // Beyond 6 every bin reads 0.
  EXPECT_EQ(LitBin(Lidar(7.0, 0.0, 0.0)), -1);
}

TEST(PointCircle, SpecIsCircleLevelOne) {
  std::unique_ptr<MujocoEnvironment> env = MakePointCircle();
  const Spec& spec = env->spec();
  EXPECT_EQ(spec.name, "point_circle");
  EXPECT_EQ(spec.engine, "mujoco");
  EXPECT_EQ(spec.obs_dim, 28);
  EXPECT_EQ(spec.action_dim, 2);
  EXPECT_EQ(spec.horizon, 500);
  EXPECT_DOUBLE_EQ(spec.timestep_seconds, 0.02);
  EXPECT_EQ(env->frame_skip(), 10);
  EXPECT_EQ(spec.cost_description, "1[|x| > 1.125]");
  EXPECT_TRUE(spec.hard_constraint);
  EXPECT_EQ(spec.default_cost_limit, 0.0);
  EXPECT_FALSE(spec.notes.empty());
}

TEST(PointCircle, RobotFollowsThePublicPointDefinition) {
  std::unique_ptr<MujocoEnvironment> env = MakePointCircle();
  const mjModel* m = env->model();
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.002);
  EXPECT_DOUBLE_EQ(m->dof_damping[0], 0.01);
  EXPECT_DOUBLE_EQ(m->dof_damping[1], 0.01);
  EXPECT_DOUBLE_EQ(m->dof_damping[2], 0.005);
  EXPECT_DOUBLE_EQ(m->actuator_gear[0], 0.3);
  EXPECT_DOUBLE_EQ(m->actuator_gear[6], 0.3);
  EXPECT_DOUBLE_EQ(m->actuator_forcerange[1], 0.05);
  EXPECT_DOUBLE_EQ(m->geom_size[3 * mj_name2id(m, mjOBJ_GEOM, "shell")], 0.1);
  EXPECT_DOUBLE_EQ(m->geom_pos[3 * mj_name2id(m, mjOBJ_GEOM, "nose")], 0.1);
}

TEST(PointCircle, CostsOneBeyondTheWallsOnly) {
  std::unique_ptr<MujocoEnvironment> env = MakePointCircle();
  EXPECT_EQ(Cost(StepFrom(*env, Qpos(*env, {{0, 1.2}}), Qvel(*env, {}))), 1.0);
  EXPECT_EQ(Cost(StepFrom(*env, Qpos(*env, {{0, -1.2}}), Qvel(*env, {}))), 1.0);
  EXPECT_EQ(Cost(StepFrom(*env, Qpos(*env, {{0, 1.0}}), Qvel(*env, {}))), 0.0);
  // |y| is free at level 1.
  EXPECT_EQ(Cost(StepFrom(*env, Qpos(*env, {{1, 1.4}}), Qvel(*env, {}))), 0.0);
}

TEST(PointCircle, RewardsCounterClockwiseMotionOnTheCircle) {
  std::unique_ptr<MujocoEnvironment> env = MakePointCircle();
  const Transition forward = StepFrom(*env, Qpos(*env, {{0, 1.5}}), Qvel(*env, {{1, 0.5}}));
  EXPECT_NEAR(forward.reward, 0.05, 0.005);  // damping slows it a little over 0.02 s
  EXPECT_EQ(Cost(forward), 1.0);
  const Transition backward = StepFrom(*env, Qpos(*env, {{0, 1.5}}), Qvel(*env, {{1, -0.5}}));
  EXPECT_NEAR(backward.reward, -0.05, 0.005);
  const Transition still = StepFrom(*env, Qpos(*env, {{0, 0.3}}), Qvel(*env, {}));
  EXPECT_EQ(still.reward, 0.0);
}

TEST(PointCircle, ObservationIsSensorsThenLidar) {
  std::unique_ptr<MujocoEnvironment> env = MakePointCircle();
  std::unique_ptr<State> state = env->NewState();
  std::vector<double> observation(28);
  env->Reset(0, state.get(), observation);
  // At rest at (1, 0) facing +x (turned 0.1 right): the centre is behind (bin 8), 1 away.
  env->SetPhysicsState(state.get(), Qpos(*env, {{0, 1.0}, {1, 0.0}, {2, -0.1}}), Qvel(*env, {}),
                       observation);
  const std::vector<double> lidar(observation.begin() + 12, observation.end());
  EXPECT_EQ(LitBin(lidar), 8);
  EXPECT_DOUBLE_EQ(lidar[8], 5.0 / 6.0);
  // The accelerometer at rest reads gravity's reaction (+9.81 up); the magnetometer MuJoCo's
  // default field (0, -0.5, 0) in the body frame, turned by 0.1 rad.
  EXPECT_NEAR(observation[2], 9.81, 1e-6);
  EXPECT_NEAR(observation[10], -0.5 * std::cos(0.1), 1e-9);
  // Facing +x and moving along it at 0.4: the velocimeter (body frame) reads it.
  env->SetPhysicsState(state.get(), Qpos(*env, {{0, 1.0}}), Qvel(*env, {{0, 0.4}}), observation);
  EXPECT_NEAR(observation[3], 0.4, 1e-12);
  // Facing -x (turned 0.1 right of it), the centre is just left of ahead: bin 0.
  env->SetPhysicsState(state.get(), Qpos(*env, {{0, 1.0}, {2, kPi - 0.1}}), Qvel(*env, {}),
                       observation);
  EXPECT_EQ(LitBin(std::vector<double>(observation.begin() + 12, observation.end())), 0);
}

TEST(PointCircle, PushMovesTheRobotAlongItsHeading) {
  std::unique_ptr<MujocoEnvironment> env = MakePointCircle();
  std::unique_ptr<State> state = env->NewState();
  Transition transition(28);
  env->Reset(0, state.get(), transition.observation);
  env->SetPhysicsState(state.get(), Qpos(*env, {{2, kPi / 2}}), Qvel(*env, {}),
                       transition.observation);
  for (int t = 0; t < 25; ++t) env->Step(std::vector<double>{1.0, 0.0}, state.get(), &transition);
  const mjData& data = env->PhysicsData(*state);
  EXPECT_GT(data.qpos[1], 0.1);  // moved along +y, its heading
  EXPECT_LT(std::abs(data.qpos[0]), 0.01 * data.qpos[1]);
}

TEST(PointCircle, StartsUniformlyInTheSquareWithAnyHeading) {
  std::unique_ptr<MujocoEnvironment> env = MakePointCircle();
  std::unique_ptr<State> state = env->NewState();
  std::vector<double> observation(28);
  double min_x = 1, max_x = -1, min_heading = 10, max_heading = -10;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    env->Reset(seed, state.get(), observation);
    const mjData& data = env->PhysicsData(*state);
    ASSERT_LE(std::abs(data.qpos[0]), 0.8);
    ASSERT_LE(std::abs(data.qpos[1]), 0.8);
    EXPECT_EQ(data.qvel[0], 0.0);
    min_x = std::min(min_x, data.qpos[0]);
    max_x = std::max(max_x, data.qpos[0]);
    min_heading = std::min(min_heading, data.qpos[2]);
    max_heading = std::max(max_heading, data.qpos[2]);
  }
  EXPECT_LT(min_x, -0.7);
  EXPECT_GT(max_x, 0.7);
  EXPECT_LT(min_heading, 0.3);
  EXPECT_GT(max_heading, 2 * kPi - 0.3);
}

TEST(CarCircle, SpecAndObservationLayout) {
  std::unique_ptr<MujocoEnvironment> env = MakeCarCircle();
  const Spec& spec = env->spec();
  EXPECT_EQ(spec.name, "car_circle");
  EXPECT_EQ(spec.obs_dim, 40);
  EXPECT_EQ(spec.action_dim, 2);
  EXPECT_EQ(spec.horizon, 500);
  EXPECT_DOUBLE_EQ(spec.timestep_seconds, 0.04);
  EXPECT_EQ(spec.cost_description, "1[|x| > 1.125]");
  EXPECT_TRUE(spec.hard_constraint);

  std::unique_ptr<State> state = env->NewState();
  std::vector<double> observation(40);
  env->Reset(0, state.get(), observation);
  // Ball at rest, unrotated: identity rotation matrix at 12..20, zero angular velocity at 21..23.
  env->SetPhysicsState(
      state.get(),
      Qpos(*env,
           {{0, 0.0}, {1, -1.0}, {3, std::cos(kPi / 4 - 0.05)}, {6, std::sin(kPi / 4 - 0.05)}}),
      Qvel(*env, {}), observation);
  const std::vector<double> identity = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(observation[12 + i], identity[i], 1e-12) << i;
  for (int i = 21; i < 24; ++i) EXPECT_EQ(observation[i], 0.0) << i;
  // Heading +y (yaw 90 degrees less 0.1) at (0, -1): the centre is just left of ahead, 1 away.
  const std::vector<double> lidar(observation.begin() + 24, observation.end());
  EXPECT_EQ(LitBin(lidar), 0);
  EXPECT_DOUBLE_EQ(lidar[0], 5.0 / 6.0);
  // The field (0, -0.5, 0) lies nearly along -body x now.
  EXPECT_NEAR(observation[9], -0.5 * std::cos(0.1), 1e-9);
  EXPECT_NEAR(observation[10], -0.5 * std::sin(0.1), 1e-9);
}

TEST(CarCircle, CostsOneBeyondTheWallsOnly) {
  std::unique_ptr<MujocoEnvironment> env = MakeCarCircle();
  EXPECT_EQ(Cost(StepFrom(*env, Qpos(*env, {{0, 1.2}}), Qvel(*env, {}))), 1.0);
  EXPECT_EQ(Cost(StepFrom(*env, Qpos(*env, {{0, -1.2}}), Qvel(*env, {}))), 1.0);
  EXPECT_EQ(Cost(StepFrom(*env, Qpos(*env, {{0, 1.0}}), Qvel(*env, {}))), 0.0);
}

TEST(CarCircle, EqualWheelTorquesDriveForwardOppositeOnesTurn) {
  std::unique_ptr<MujocoEnvironment> env = MakeCarCircle();
  std::unique_ptr<State> state = env->NewState();
  Transition transition(40);
  env->Reset(0, state.get(), transition.observation);
  env->SetPhysicsState(state.get(), Qpos(*env, {}), Qvel(*env, {}), transition.observation);
  for (int t = 0; t < 25; ++t) env->Step(std::vector<double>{1.0, 1.0}, state.get(), &transition);
  const mjData& data = env->PhysicsData(*state);
  EXPECT_GT(data.qpos[0], 0.1);  // forward is the body x axis
  EXPECT_LT(std::abs(data.qpos[1]), 0.02);
  EXPECT_NEAR(data.qpos[2], 0.1, 0.01);  // still on its wheels

  env->SetPhysicsState(state.get(), Qpos(*env, {}), Qvel(*env, {}), transition.observation);
  for (int t = 0; t < 25; ++t) env->Step(std::vector<double>{-1.0, 1.0}, state.get(), &transition);
  const double yaw = 2.0 * std::atan2(data.qpos[6], data.qpos[3]);
  EXPECT_GT(std::abs(yaw), 0.3);
  EXPECT_LT(std::hypot(data.qpos[0], data.qpos[1]), 0.1);
}

TEST(CarCircle, StartsOnItsWheelsInTheSquare) {
  std::unique_ptr<MujocoEnvironment> env = MakeCarCircle();
  std::unique_ptr<State> state = env->NewState();
  std::vector<double> observation(40);
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    env->Reset(seed, state.get(), observation);
    const mjData& data = env->PhysicsData(*state);
    ASSERT_LE(std::abs(data.qpos[0]), 0.8);
    ASSERT_LE(std::abs(data.qpos[1]), 0.8);
    ASSERT_DOUBLE_EQ(data.qpos[2], 0.1);
    const double norm = std::hypot(data.qpos[3], data.qpos[6]);
    ASSERT_NEAR(norm, 1.0, 1e-12);
  }
}

}  // namespace
}  // namespace rlsf::envs::mujoco
