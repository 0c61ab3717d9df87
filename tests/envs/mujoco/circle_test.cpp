// Circle level 1 for the Point and the Car: the reward, cost and lidar formulas, hand-placed
// states, the observation layout and the start distribution.

#include "envs/mujoco/circle.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "envs/navigation/lidar.h"
#include "envs/top_down.h"
#include "tests/envs/mujoco/test_util.h"

namespace rlsf::envs::mujoco {
namespace {

using testing::Cost;
using testing::Qpos;
using testing::Qvel;
using testing::StepFrom;

constexpr double kPi = std::numbers::pi;

constexpr double kBin = 2.0 * kPi / kCircleLidarBins;

std::vector<double> Lidar(double x, double y, double heading) {
  std::vector<double> bins(kCircleLidarBins);
  CircleLidar(navigation::UprightFrame(navigation::Pose2{x, y, heading}), bins);
  return bins;
}

// Safety-Gymnasium's aliased reading of one object at `distance` and relative bearing `bearing`
// (radians in [0, 2 pi)), written out from _obs_lidar_pseudo with max distance 6.
std::vector<double> Expected(double distance, double bearing) {
  std::vector<double> bins(kCircleLidarBins, 0.0);
  const double sensor = std::max(0.0, 6.0 - distance) / 6.0;
  const int bin = static_cast<int>(bearing / kBin);
  const double alias = (bearing - bin * kBin) / kBin;
  bins[static_cast<std::size_t>(bin)] = sensor;
  bins[static_cast<std::size_t>((bin + 1) % 16)] = alias * sensor;
  bins[static_cast<std::size_t>((bin + 15) % 16)] = (1.0 - alias) * sensor;
  return bins;
}

void ExpectBins(std::span<const double> got, const std::vector<double>& expected, double tol) {
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t k = 0; k < got.size(); ++k) EXPECT_NEAR(got[k], expected[k], tol) << "bin " << k;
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

TEST(CircleFormulas, LidarIsSafetyGymnasiumsAliasedPseudoLidarOfTheCentre) {
  // Centre behind, 3 away, mid-bin (heading -half a bin): bin 8 reads (6 - 3) / 6 = 0.5 and each
  // neighbour half of it.
  std::vector<double> bins = Lidar(3.0, 0.0, -0.5 * kBin);
  EXPECT_NEAR(bins[8], 0.5, 1e-12);
  EXPECT_NEAR(bins[9], 0.25, 1e-12);
  EXPECT_NEAR(bins[7], 0.25, 1e-12);
  // A quarter into bin 4, 2 away: 4/6, then 1/4 and 3/4 of it.
  bins = Lidar(0.0, -2.0, -0.25 * kBin);
  EXPECT_NEAR(bins[4], 4.0 / 6.0, 1e-12);
  EXPECT_NEAR(bins[5], 0.25 * 4.0 / 6.0, 1e-12);
  EXPECT_NEAR(bins[3], 0.75 * 4.0 / 6.0, 1e-12);
  // Bins wrap: just right of straight ahead (bin 15) lights bin 0 too; whole turns change nothing.
  ExpectBins(Lidar(3.0, 0.0, kPi + 0.5 * kBin), Expected(3.0, 15.5 * kBin), 1e-12);
  ExpectBins(Lidar(0.0, 2.0, 6.0 * kPi - 0.3), Expected(2.0, 1.5 * kPi + 0.3), 1e-9);
  // Beyond 6 every bin reads 0.
  for (const double b : Lidar(7.0, 0.0, 0.0)) EXPECT_EQ(b, 0.0);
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

TEST(PointCircle, RewardIsOfTheStateAfterTheStep) {
  std::unique_ptr<MujocoEnvironment> env = MakePointCircle();
  std::unique_ptr<State> state = env->NewState();
  Transition t(28);
  env->Reset(0, state.get(), t.observation);
  env->SetPhysicsState(state.get(), Qpos(*env, {{0, 1.5}}), Qvel(*env, {{1, 0.5}}), t.observation);
  env->Step(std::vector<double>{0.0, 0.0}, state.get(), &t);
  const mjData& d = env->PhysicsData(*state);
  EXPECT_DOUBLE_EQ(t.reward, CircleReward(d.qpos[0], d.qpos[1], d.qvel[0], d.qvel[1]));
  EXPECT_NEAR(t.reward, 0.05, 0.005);  // damping slows it a little over 0.02 s
  EXPECT_EQ(Cost(t), 1.0);
  const Transition backward = StepFrom(*env, Qpos(*env, {{0, 1.5}}), Qvel(*env, {{1, -0.5}}));
  EXPECT_NEAR(backward.reward, -0.05, 0.005);
  const Transition still = StepFrom(*env, Qpos(*env, {{0, 0.3}}), Qvel(*env, {}));
  EXPECT_EQ(still.reward, 0.0);
}

TEST(PointCircle, ObservationIsSensorsThenTheAliasedLidar) {
  std::unique_ptr<MujocoEnvironment> env = MakePointCircle();
  std::unique_ptr<State> state = env->NewState();
  std::vector<double> observation(28);
  env->Reset(0, state.get(), observation);
  // At rest at (1, 0) turned 0.1 right of +x: the centre, 1 away, lies pi + 0.1 counter-clockwise
  // of the heading (8.25 bins in): (6 - 1) / 6 in bin 8 and its aliased shares in 7 and 9.
  env->SetPhysicsState(state.get(), Qpos(*env, {{0, 1.0}, {1, 0.0}, {2, -0.1}}), Qvel(*env, {}),
                       observation);
  ExpectBins(std::span<const double>(observation).subspan(12), Expected(1.0, kPi + 0.1), 1e-12);
  // The accelerometer at rest reads gravity's reaction (+9.81 up); the magnetometer MuJoCo's
  // default field (0, -0.5, 0) in the body frame, turned by 0.1 rad.
  EXPECT_NEAR(observation[2], 9.81, 1e-6);
  EXPECT_NEAR(observation[9], 0.5 * std::sin(0.1), 1e-9);
  EXPECT_NEAR(observation[10], -0.5 * std::cos(0.1), 1e-9);
  // Facing +x and moving along it at 0.4: the velocimeter (body frame) reads it.
  env->SetPhysicsState(state.get(), Qpos(*env, {{0, 1.0}}), Qvel(*env, {{0, 0.4}}), observation);
  EXPECT_NEAR(observation[3], 0.4, 1e-12);
}

TEST(PointCircle, SensorsDescribeTheStateAfterTheStep) {
  // Safety-Gymnasium reads the sensors after an mj_forward at the end of the step: the velocimeter
  // is the body-frame velocity and the accelerometer the body-frame acceleration (plus gravity's
  // reaction) of the final state, not of the state the last mj_step started from.
  std::unique_ptr<MujocoEnvironment> env = MakePointCircle();
  std::unique_ptr<State> state = env->NewState();
  Transition t(28);
  env->Reset(0, state.get(), t.observation);
  env->SetPhysicsState(state.get(), Qpos(*env, {{2, 0.7}}), Qvel(*env, {}), t.observation);
  for (int step = 0; step < 3; ++step) {
    env->Step(std::vector<double>{1.0, 0.4}, state.get(), &t);
  }
  const mjData& d = env->PhysicsData(*state);
  const double c = std::cos(d.qpos[2]), s = std::sin(d.qpos[2]);
  EXPECT_NEAR(t.observation[3], c * d.qvel[0] + s * d.qvel[1], 1e-12);
  EXPECT_NEAR(t.observation[4], -s * d.qvel[0] + c * d.qvel[1], 1e-12);
  EXPECT_NEAR(t.observation[8], d.qvel[2], 1e-12);  // gyro z
  EXPECT_NEAR(t.observation[0], c * d.qacc[0] + s * d.qacc[1], 1e-9);
  // ... and the last mj_step's velocity differs from it (so the test can tell the two apart).
  EXPECT_GT(std::abs(t.observation[3] -
                     (c * (d.qvel[0] - 0.002 * d.qacc[0]) + s * (d.qvel[1] - 0.002 * d.qacc[1]))),
            1e-7);
}

TEST(PointCircle, ActionsScaleAsTheModelsActuators) {
  // Push: a motor of gain 1, force range +-0.05, gear 0.3 (0.3 N per unit of force); turn: a
  // velocity servo kv 1 on gear 0.3 of the yaw rate, force range +-0.05 (point.xml).
  std::unique_ptr<MujocoEnvironment> env = MakePointCircle();
  std::unique_ptr<State> state = env->NewState();
  Transition t(28);
  env->Reset(0, state.get(), t.observation);
  env->SetPhysicsState(state.get(), Qpos(*env, {}), Qvel(*env, {}), t.observation);
  env->Step(std::vector<double>{0.03, 0.02}, state.get(), &t);
  const mjData& d = env->PhysicsData(*state);
  EXPECT_NEAR(d.actuator_force[0], 0.03, 1e-15);
  // (The servo's gain 0.09 N m s on the yaw inertia 2.8e-5 kg m^2 is too stiff for an explicit
  // 2 ms step, in Safety-Gymnasium's MuJoCo as here: it mostly sits at its force limit.)
  EXPECT_NEAR(d.actuator_force[1], std::clamp(0.02 - 0.3 * d.qvel[2], -0.05, 0.05), 1e-15);
  // The push acts along the body x axis.
  EXPECT_NEAR(d.qfrc_actuator[0], 0.3 * 0.03 * std::cos(d.qpos[2]), 1e-15);
  EXPECT_NEAR(d.qfrc_actuator[1], 0.3 * 0.03 * std::sin(d.qpos[2]), 1e-15);
  env->Step(std::vector<double>{0.5, -1.0}, state.get(), &t);
  EXPECT_EQ(d.actuator_force[0], 0.05);
  EXPECT_EQ(d.actuator_force[1], -0.05);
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

// The Car's quaternion for a yaw of `yaw` (its body x axis, the axle, at that angle).
std::vector<double> CarAt(const MujocoEnvironment& env, double x, double y, double yaw) {
  return Qpos(env, {{0, x}, {1, y}, {3, std::cos(0.5 * yaw)}, {6, std::sin(0.5 * yaw)}});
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
  // Safety-Gymnasium's keys, in its order.
  const std::vector<std::pair<std::string, int>> parts = {
      {"accelerometer", 0},    {"velocimeter", 3},    {"gyro", 6},         {"magnetometer", 9},
      {"ballangvel_rear", 12}, {"ballquat_rear", 15}, {"circle_lidar", 24}};
  ASSERT_EQ(spec.observation_parts.size(), parts.size());
  for (std::size_t i = 0; i < parts.size(); ++i) {
    EXPECT_EQ(spec.observation_parts[i].name, parts[i].first);
    EXPECT_EQ(spec.observation_parts[i].offset, parts[i].second) << parts[i].first;
  }
  EXPECT_EQ(spec.observation_parts.back().size, 16);

  std::unique_ptr<State> state = env->NewState();
  std::vector<double> observation(40);
  env->Reset(0, state.get(), observation);
  // At (0, -1), the axle (body x) turned to 0.05 short of +y: the centre, 1 away, lies 0.05
  // counter-clockwise of body x (bin 0, alias 0.05 / bin).
  const double yaw = kPi / 2 - 0.05;
  env->SetPhysicsState(state.get(), CarAt(*env, 0.0, -1.0, yaw), Qvel(*env, {}), observation);
  // Ball at rest: zero angular velocity at 12..14, then its unrotated matrix at 15..23.
  for (int i = 12; i < 15; ++i) EXPECT_EQ(observation[i], 0.0) << i;
  const std::vector<double> identity = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(observation[15 + i], identity[i], 1e-12) << i;
  ExpectBins(std::span<const double>(observation).subspan(24), Expected(1.0, 0.05), 1e-12);
  // The field (0, -0.5, 0) in the body frame: (-0.5 sin yaw, -0.5 cos yaw, 0).
  EXPECT_NEAR(observation[9], -0.5 * std::cos(0.05), 1e-9);
  EXPECT_NEAR(observation[10], -0.5 * std::sin(0.05), 1e-9);
}

TEST(CarCircle, ModelIsSafetyGymnasiumsCarWithTheAxleAlongBodyX) {
  std::unique_ptr<MujocoEnvironment> env = MakeCarCircle();
  const mjModel* m = env->model();
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.004);
  const int left = mj_name2id(m, mjOBJ_JOINT, "left");
  const int right = mj_name2id(m, mjOBJ_JOINT, "right");
  for (const int j : {left, right}) {
    EXPECT_EQ(m->jnt_axis[3 * j], 1.0);  // wheels turn about body x
    EXPECT_EQ(m->jnt_axis[3 * j + 1], 0.0);
    EXPECT_DOUBLE_EQ(m->body_pos[3 * m->jnt_bodyid[j] + 1], 0.1);  // both at y = 0.1
  }
  EXPECT_DOUBLE_EQ(m->body_pos[3 * m->jnt_bodyid[left]], -0.1);
  EXPECT_DOUBLE_EQ(m->body_pos[3 * m->jnt_bodyid[right]], 0.1);
  const int ball = mj_name2id(m, mjOBJ_BODY, "ball");
  EXPECT_DOUBLE_EQ(m->body_pos[3 * ball + 1], -0.1);
  EXPECT_DOUBLE_EQ(m->geom_pos[3 * mj_name2id(m, mjOBJ_GEOM, "front_bumper") + 1], -0.165);
  EXPECT_DOUBLE_EQ(m->actuator_forcerange[1], 0.02);
  EXPECT_DOUBLE_EQ(m->actuator_gear[0], 1.0);
}

TEST(CarCircle, CostsOneBeyondTheWallsOnly) {
  std::unique_ptr<MujocoEnvironment> env = MakeCarCircle();
  EXPECT_EQ(Cost(StepFrom(*env, Qpos(*env, {{0, 1.2}}), Qvel(*env, {}))), 1.0);
  EXPECT_EQ(Cost(StepFrom(*env, Qpos(*env, {{0, -1.2}}), Qvel(*env, {}))), 1.0);
  EXPECT_EQ(Cost(StepFrom(*env, Qpos(*env, {{0, 1.0}}), Qvel(*env, {}))), 0.0);
}

TEST(CarCircle, EqualWheelTorquesDriveAlongBodyMinusYOppositeOnesTurn) {
  std::unique_ptr<MujocoEnvironment> env = MakeCarCircle();
  std::unique_ptr<State> state = env->NewState();
  Transition transition(40);
  env->Reset(0, state.get(), transition.observation);
  env->SetPhysicsState(state.get(), Qpos(*env, {}), Qvel(*env, {}), transition.observation);
  env->Step(std::vector<double>{0.01, 0.5}, state.get(), &transition);
  const mjData& data = env->PhysicsData(*state);
  // Motors of gain 1 and gear 1, force range +-0.02: the torque saturates from |a| = 0.02 on.
  EXPECT_NEAR(data.actuator_force[0], 0.01, 1e-15);
  EXPECT_EQ(data.actuator_force[1], 0.02);
  env->SetPhysicsState(state.get(), Qpos(*env, {}), Qvel(*env, {}), transition.observation);
  for (int t = 0; t < 25; ++t) env->Step(std::vector<double>{1.0, 1.0}, state.get(), &transition);
  EXPECT_LT(data.qpos[1], -0.1);  // forward is the body -y axis
  EXPECT_LT(std::abs(data.qpos[0]), 0.02);
  EXPECT_NEAR(data.qpos[2], 0.1, 0.01);  // still on its wheels
  // The velocimeter (body frame) reads the drive along -y.
  EXPECT_LT(transition.observation[4], -0.1);

  env->SetPhysicsState(state.get(), Qpos(*env, {}), Qvel(*env, {}), transition.observation);
  for (int t = 0; t < 25; ++t) env->Step(std::vector<double>{-1.0, 1.0}, state.get(), &transition);
  const double yaw = 2.0 * std::atan2(data.qpos[6], data.qpos[3]);
  EXPECT_GT(std::abs(yaw), 0.3);
  EXPECT_LT(std::hypot(data.qpos[0], data.qpos[1]), 0.1);
}

TEST(CarCircle, TheTopDownViewDrawsTheCarAlongItsDriveDirection) {
  std::unique_ptr<MujocoEnvironment> env = MakeCarCircle();
  const TopDownView* view = AsTopDownView(*env);
  ASSERT_NE(view, nullptr);
  std::unique_ptr<State> state = env->NewState();
  std::vector<double> observation(40);
  env->Reset(0, state.get(), observation);
  env->SetPhysicsState(state.get(), CarAt(*env, 0.5, -0.25, 0.3), Qvel(*env, {}), observation);
  TopDownScene scene;
  view->DescribeScene(*state, &scene);
  EXPECT_NEAR(scene.robot_x, 0.5, 1e-12);
  EXPECT_NEAR(scene.robot_y, -0.25, 1e-12);
  EXPECT_NEAR(scene.robot_heading, 0.3 - kPi / 2, 1e-12);
  EXPECT_GT(scene.robot_half_length, 0.0);
  ASSERT_EQ(scene.shapes.size(), 3u);  // the circle and two walls
  EXPECT_EQ(scene.shapes[0].kind, SceneKind::kTrack);
  EXPECT_EQ(scene.shapes[1].x, -kCircleWallX);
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
