// The robots as the navigation tasks see them: the start pose in qpos, the sensors in
// Safety-Gymnasium's order, the body frame of the lidars and the drive direction, and a model
// without the sensors a robot needs.

#include "envs/mujoco/robot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "core/error.h"
#include "envs/mujoco/mujoco_env.h"
#include "tests/envs/mujoco/test_util.h"

namespace rlsf::envs::mujoco {
namespace {

constexpr double kPi = std::numbers::pi;

struct Loaded {
  explicit Loaded(const char* file) : model(LoadModel(file)), data(mj_makeData(model.get())) {}
  std::shared_ptr<const mjModel> model;
  std::unique_ptr<mjData, DataDeleter> data;
};

TEST(NavigationRobot, ThePointsPoseGoesIntoItsSlidesAndHinge) {
  Loaded point("point.xml");
  const NavigationRobot robot(RobotKind::kPoint, *point.model, "point.xml", "test");
  EXPECT_EQ(robot.sensor_dim(), 12);
  robot.Place(navigation::Pose2{0.4, -0.7, 1.2}, point.data.get());
  EXPECT_EQ(point.data->qpos[0], 0.4);
  EXPECT_EQ(point.data->qpos[1], -0.7);
  EXPECT_EQ(point.data->qpos[2], 1.2);
  mj_forward(point.model.get(), point.data.get());
  const navigation::LidarFrame frame = robot.Frame(*point.data);
  EXPECT_NEAR(frame.origin[0], 0.4, 1e-12);
  EXPECT_NEAR(frame.origin[2], 0.1, 1e-12);
  EXPECT_NEAR(frame.rotation[0], std::cos(1.2), 1e-12);
  EXPECT_NEAR(frame.rotation[3], std::sin(1.2), 1e-12);
  EXPECT_NEAR(robot.DriveHeading(*point.data), 1.2, 1e-12);
}

TEST(NavigationRobot, TheCarStandsOnItsWheelsAndDrivesAlongBodyMinusY) {
  Loaded car("car.xml");
  const NavigationRobot robot(RobotKind::kCar, *car.model, "car.xml", "test");
  EXPECT_EQ(robot.sensor_dim(), 24);
  robot.Place(navigation::Pose2{0.4, -0.7, 0.5}, car.data.get());
  const double* q = car.data->qpos;
  EXPECT_EQ(q[2], 0.1);  // the model's own height
  EXPECT_NEAR(q[3], std::cos(0.25), 1e-15);
  EXPECT_NEAR(q[6], std::sin(0.25), 1e-15);
  mj_forward(car.model.get(), car.data.get());
  EXPECT_NEAR(robot.DriveHeading(*car.data), 0.5 - kPi / 2, 1e-12);
  const navigation::Point2 at = robot.Position(*car.data);
  EXPECT_NEAR(at.x, 0.4, 1e-12);
  EXPECT_NEAR(at.y, -0.7, 1e-12);
}

TEST(NavigationRobot, CarSensorsComeInSafetyGymnasiumsOrder) {
  Loaded car("car.xml");
  const NavigationRobot robot(RobotKind::kCar, *car.model, "car.xml", "test");
  robot.Place(navigation::Pose2{}, car.data.get());
  // Spin the ball: its angular velocity (3) comes before its rotation matrix (9).
  const int ball = mj_name2id(car.model.get(), mjOBJ_JOINT, "ball");
  const int dof = car.model->jnt_dofadr[ball];
  const int qadr = car.model->jnt_qposadr[ball];
  car.data->qvel[dof] = 0.25;
  car.data->qvel[dof + 1] = -0.5;
  car.data->qvel[dof + 2] = 0.75;
  const double half = 0.3;  // the ball turned by 0.6 about its x axis
  car.data->qpos[qadr] = std::cos(half);
  car.data->qpos[qadr + 1] = std::sin(half);
  mj_forward(car.model.get(), car.data.get());
  std::vector<double> sensors(24);
  robot.WriteSensors(*car.data, sensors);
  EXPECT_NEAR(sensors[12], 0.25, 1e-12);
  EXPECT_NEAR(sensors[13], -0.5, 1e-12);
  EXPECT_NEAR(sensors[14], 0.75, 1e-12);
  const double c = std::cos(0.6), s = std::sin(0.6);
  const double expected[9] = {1, 0, 0, 0, c, -s, 0, s, c};
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(sensors[15 + i], expected[i], 1e-12) << i;
  EXPECT_NEAR(sensors[10], -0.5, 1e-9);  // magnetometer y: the field along body y at yaw 0
}

TEST(NavigationRobot, AModelWithoutTheRobotsSensorsIsRefusedNamingTheFile) {
  testing::ScratchModelDir scratch("robot");
  std::ofstream(scratch.path() / "bare.xml")
      << "<mujoco><worldbody><body name='robot'><freejoint name='root'/><geom size='0.1'/>"
         "</body></worldbody></mujoco>";
  const std::shared_ptr<const mjModel> model = LoadModel("bare.xml");
  try {
    NavigationRobot robot(RobotKind::kCar, *model, "bare.xml", "car_goal");
    FAIL() << "no throw";
  } catch (const InputError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("bare.xml: sensor 'accelerometer'"), std::string::npos) << message;
    EXPECT_NE(message.find("car_goal"), std::string::npos) << message;
  }
}

}  // namespace
}  // namespace rlsf::envs::mujoco
