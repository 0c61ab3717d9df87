#pragma once
// The Point and the Car of Safety-Gymnasium's navigation tasks (Circle, Goal, Push) in our MJCF
// models (models/point.xml, car.xml, and the task models that include them): where a start pose
// goes in qpos, the sensor observation in Safety-Gymnasium's order, the body frame the lidars look
// from, and the robot's outline seen from above.
//
// Sensor observation, in the order of bases/base_agent.py, build_sensor_observation_space (the
// listed sensors, then hinge velocities, ball angular velocities, free-joint sensors, then ball
// quaternions as rotation matrices; the task's lidars follow it):
//   Point (12): accelerometer (3), velocimeter (3), gyro (3), magnetometer (3)
//   Car (24):   the same, then the rear ball's angular velocity (3), then its orientation as a
//               rotation matrix (9, row-major: mju_quat2Mat, as task_utils.quat2mat)
// A pose's angle is that of the body x axis (Safety-Gymnasium's agent_rot). The Point pushes along
// its body x axis; the Car's body x axis is its axle (assets/xmls/car.xml), so it drives along
// body -y and its lidar's bin 0 looks to its left.

#include <mujoco/mujoco.h>

#include <span>
#include <string>
#include <vector>

#include "envs/navigation/geometry.h"
#include "envs/navigation/lidar.h"
#include "envs/top_down.h"

namespace rlsf::envs::mujoco {

enum class RobotKind { kPoint, kCar };

inline constexpr int kPointSensorValues = 12;
inline constexpr int kCarSensorValues = 24;

// The sensor values' parts under Safety-Gymnasium's keys (accelerometer, velocimeter, gyro,
// magnetometer; the Car's ballangvel_rear, ballquat_rear), from offset 0, appended to `parts`.
void AddSensorParts(RobotKind kind, std::vector<ObservationPart>* parts);

// Writes a free joint's 7 qpos values: (x, y, z) and the quaternion of a turn by `yaw` about z
// (world.py's rot2quat).
void SetFreeJointPose(double x, double y, double z, double yaw, double* qpos);

class NavigationRobot {
 public:
  // Finds the robot's body, joints and sensors in `model` (read from `model_path` for `task`); a
  // missing one throws InputError naming the file.
  NavigationRobot(RobotKind kind, const mjModel& model, const std::string& model_path,
                  const std::string& task);

  RobotKind kind() const { return kind_; }
  int sensor_dim() const {
    return kind_ == RobotKind::kPoint ? kPointSensorValues : kCarSensorValues;
  }
  int body() const { return body_; }

  // Puts the robot at `pose` (x, y on the floor; the body x axis at pose.angle), at rest.
  void Place(const navigation::Pose2& pose, mjData* data) const;

  // sensor_dim() values from data.sensordata, in the order above.
  void WriteSensors(const mjData& data, std::span<double> out) const;

  // The body's position and orientation (xpos, xmat), from which the lidars look.
  navigation::LidarFrame Frame(const mjData& data) const;
  // The body's position on the floor (xpos x, y).
  navigation::Point2 Position(const mjData& data) const;
  // The direction it drives in, counter-clockwise from world +x: the Point's body x axis, the
  // Car's body -y axis.
  double DriveHeading(const mjData& data) const;

  // Writes the robot's centre, drive heading and outline into `scene`.
  void Describe(const mjData& data, TopDownScene* scene) const;

 private:
  RobotKind kind_;
  int body_ = 0;
  int pose_address_ = 0;  // Point: qpos of the x, y, heading joints; Car: of the free joint
  double car_height_ = 0.0;
  int sensor_address_[6] = {0, 0, 0, 0, 0, 0};  // the four site sensors, ball angvel, ball quat
};

}  // namespace rlsf::envs::mujoco
