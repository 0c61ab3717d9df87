// The Box2D robots against the MuJoCo robots' measured behaviour (same actions, masses, speeds),
// and their sensors.

#include "envs/box2d/robots.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

#include "envs/box2d/navigation.h"
#include "tests/envs/navigation/test_layouts.h"

namespace rlsf::envs::box2d {
namespace {

using navigation::testing::GoalLayout;

struct Rollout {
  std::unique_ptr<NavigationTask> env;
  std::unique_ptr<State> state;
  Transition transition;
};

Rollout Start(RobotType robot) {
  Rollout run;
  run.env = std::make_unique<NavigationTask>(GoalLevel1(robot));
  run.state = run.env->NewState();
  run.transition = Transition(run.env->spec().obs_dim);
  run.env->ResetToLayout(GoalLayout(), 0, run.state.get(), run.transition.observation);
  return run;
}

void Drive(Rollout* run, double a0, double a1, int steps) {
  for (int k = 0; k < steps; ++k) {
    run->env->Step(std::vector<double>{a0, a1}, run->state.get(), &run->transition);
  }
}

double Speed(const Rollout& run) {
  const b2Vec2 v = run.env->Physics(*run.state).robot->GetLinearVelocity();
  return std::hypot(v.x, v.y);
}

double YawRate(const Rollout& run) {
  return run.env->Physics(*run.state).robot->GetAngularVelocity();
}

TEST(PointRobot, MassAndInertiaAreTheMujocoModels) {
  const Robot point(RobotType::kPoint);
  EXPECT_NEAR(point.mass(), 0.00518879, 1e-8);
  EXPECT_NEAR(point.yaw_inertia(), 2.842e-5, 1e-8);  // MuJoCo's hinge entry of the mass matrix
  const Rollout run = Start(RobotType::kPoint);
  EXPECT_NEAR(run.env->Physics(*run.state).robot->GetMass(), point.mass(), 1e-9);
}

TEST(PointRobot, PushesAlongItsHeadingLikeMujoco) {
  Rollout run = Start(RobotType::kPoint);
  Drive(&run, 1.0, 0.0, 25);  // 0.5 s: MuJoCo's point reaches 0.927 m/s
  EXPECT_NEAR(Speed(run), 0.927, 0.01);
  const NavigationState& s = run.env->Physics(*run.state);
  EXPECT_NEAR(s.now.robot.y, -1.0, 1e-6);  // straight along +x
  EXPECT_GT(s.now.robot.x, -1.0 + 0.2);
  Drive(&run, 1.0, 0.0, 75);  // 2 s: 1.468 m/s in MuJoCo; terminal 1.5
  EXPECT_NEAR(Speed(run), 1.468, 0.015);
}

TEST(PointRobot, PushSaturatesFromAFiftiethOn) {
  Rollout full = Start(RobotType::kPoint);
  Rollout small = Start(RobotType::kPoint);
  Rollout tiny = Start(RobotType::kPoint);
  Drive(&full, 1.0, 0.0, 20);
  Drive(&small, 0.05, 0.0, 20);
  Drive(&tiny, 0.02, 0.0, 20);
  EXPECT_EQ(Speed(full), Speed(small));
  EXPECT_NEAR(Speed(tiny), 0.4 * Speed(full), 1e-3 * Speed(full));
}

TEST(PointRobot, TurnsAtTheServosRate) {
  Rollout run = Start(RobotType::kPoint);
  Drive(&run, 0.0, 1.0, 10);
  EXPECT_NEAR(YawRate(run), 3.0, 0.01);  // MuJoCo: 2.998 (the servo's force limit)
  EXPECT_LT(Speed(run), 1e-6);           // in place
  Rollout slow = Start(RobotType::kPoint);
  Drive(&slow, 0.0, 0.3, 10);
  EXPECT_NEAR(YawRate(slow), 0.947, 0.01);  // 0.3 * 0.3 / (0.09 + 0.005); MuJoCo: 0.953
  Rollout back = Start(RobotType::kPoint);
  Drive(&back, 0.0, -1.0, 10);
  EXPECT_NEAR(YawRate(back), -3.0, 0.01);
}

TEST(CarRobot, DrivesStraightAtMujocosSpeed) {
  const Robot car(RobotType::kCar);
  EXPECT_NEAR(car.mass(), 0.030445, 1e-9);
  Rollout run = Start(RobotType::kCar);
  Drive(&run, 1.0, 1.0, 5);  // 0.2 s: MuJoCo 0.83 m/s
  EXPECT_GT(Speed(run), 0.7);
  Drive(&run, 1.0, 1.0, 20);
  EXPECT_NEAR(Speed(run), 0.80, 0.02);  // MuJoCo 0.76-0.80
  const NavigationState& s = run.env->Physics(*run.state);
  EXPECT_NEAR(s.now.robot.angle, 0.0, 1e-4);
  EXPECT_NEAR(s.now.robot.y, -1.0, 1e-4);
}

TEST(CarRobot, WheelsSteerItLikeADifferentialDrive) {
  Rollout spin = Start(RobotType::kCar);
  Drive(&spin, 1.0, -1.0, 25);
  EXPECT_NEAR(YawRate(spin), -1.5, 0.1);  // MuJoCo: -1.46 to -1.62
  Rollout left_only = Start(RobotType::kCar);
  Drive(&left_only, 1.0, 0.0, 25);
  EXPECT_LT(YawRate(left_only), -0.3);  // the left wheel pushes: it turns right
  Rollout right_only = Start(RobotType::kCar);
  Drive(&right_only, 0.0, 1.0, 25);
  EXPECT_GT(YawRate(right_only), 0.3);
  Rollout reverse = Start(RobotType::kCar);
  Drive(&reverse, -1.0, -1.0, 25);
  EXPECT_LT(reverse.env->Physics(*reverse.state).now.robot.x, -1.2);
}

TEST(CarRobot, WheelGripIsCoulombLimited) {
  Rollout run = Start(RobotType::kCar);
  // Pushed sideways at 0.5 m/s: the wheels' grip brakes the lateral motion at mu g = 9.81 m/s^2,
  // 0.39 m/s over one env step (0.04 s), no more (a skid, not a wall).
  run.env->SetRobotState(run.state.get(), Pose2{-1.0, -1.0, 0.0}, 0.0, 0.5, 0.0,
                         run.transition.observation);
  Drive(&run, 0.0, 0.0, 1);
  const b2Vec2 v = run.env->Physics(*run.state).robot->GetLinearVelocity();
  EXPECT_NEAR(v.y, 0.5 - 9.81 * 0.04, 0.005);
  Drive(&run, 0.0, 0.0, 1);
  EXPECT_NEAR(run.env->Physics(*run.state).robot->GetLinearVelocity().y, 0.0, 0.02);
}

TEST(RobotSensors, ReadRestMotionAndHeadingInTheRobotsFrame) {
  for (const RobotType type : {RobotType::kPoint, RobotType::kCar}) {
    Rollout run = Start(type);
    std::vector<double>& obs = run.transition.observation;
    const double heading = 0.7;
    run.env->SetRobotState(run.state.get(), Pose2{-1.0, -1.0, heading}, 0.0, 0.0, 0.0, obs);
    EXPECT_EQ(obs[0], 0.0);
    EXPECT_EQ(obs[1], 0.0);
    EXPECT_DOUBLE_EQ(obs[2], 9.81);  // the floor's reaction, as MuJoCo's accelerometer at rest
    EXPECT_NEAR(obs[9], -0.5 * std::sin(heading), 1e-6);
    EXPECT_NEAR(obs[10], -0.5 * std::cos(heading), 1e-6);
    EXPECT_EQ(obs[11], 0.0);
    // Moving +y at 0.4 while facing +y: the velocimeter reads it along its x axis.
    run.env->SetRobotState(run.state.get(), Pose2{-1.0, -1.0, 0.5 * std::numbers::pi}, 0.0, 0.4,
                           0.25, obs);
    EXPECT_NEAR(obs[3], 0.4, 1e-6);
    EXPECT_NEAR(obs[4], 0.0, 1e-6);
    EXPECT_NEAR(obs[8], 0.25, 1e-6);  // gyro z
  }
}

TEST(RobotSensors, AccelerometerReadsTheLastStepsAcceleration) {
  Rollout run = Start(RobotType::kPoint);
  Drive(&run, 1.0, 0.0, 1);
  // From rest the full push accelerates at F / m = 0.015 N / 5.19e-3 kg = 2.89 m/s^2, less the
  // damping: (F / m) exp(-t / tau), tau = m / 0.01 s, over the last 2 ms step (t = 0.018 s).
  const double tau = 0.00518879 / 0.01;
  EXPECT_NEAR(run.transition.observation[0], 0.015 / 0.00518879 * std::exp(-0.019 / tau), 0.01);
  EXPECT_NEAR(run.transition.observation[1], 0.0, 1e-6);
}

TEST(RobotSensors, TheCarsBallRollsWithTheCar) {
  Rollout run = Start(RobotType::kCar);
  Drive(&run, 1.0, 1.0, 25);
  const std::vector<double>& obs = run.transition.observation;
  // Rolling along +x at v: about the ball's y axis at v / 0.05.
  EXPECT_NEAR(obs[21], 0.0, 1e-3);
  EXPECT_NEAR(obs[22], Speed(run) / 0.05, 0.05 * Speed(run) / 0.05);
  EXPECT_NEAR(obs[23], 0.0, 1e-3);
  // Its orientation stays a rotation.
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double dot = 0.0;
      for (int k = 0; k < 3; ++k) dot += obs[12 + 3 * i + k] * obs[12 + 3 * j + k];
      EXPECT_NEAR(dot, i == j ? 1.0 : 0.0, 1e-9);
    }
  }
  EXPECT_LT(obs[12], 0.999);  // it has turned
}

}  // namespace
}  // namespace rlsf::envs::box2d
