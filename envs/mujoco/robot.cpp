#include "envs/mujoco/robot.h"

#include <cmath>
#include <numbers>

#include "core/check.h"
#include "core/error.h"
#include "envs/mujoco/mujoco_env.h"

namespace rlsf::envs::mujoco {
namespace {

int JointQposAddress(const mjModel& model, const std::string& model_path, const std::string& task,
                     const char* name, int type) {
  const int joint = ObjectId(model, model_path, task, mjOBJ_JOINT, name);
  if (model.jnt_type[joint] != type) {
    throw InputError("MuJoCo model file " + model_path + ": joint '" + std::string(name) + "'",
                     "type " + std::to_string(model.jnt_type[joint]),
                     "type " + std::to_string(type) + " (the robot task " + task + " reads)");
  }
  return model.jnt_qposadr[joint];
}

}  // namespace

void SetFreeJointPose(double x, double y, double z, double yaw, double* qpos) {
  qpos[0] = x;
  qpos[1] = y;
  qpos[2] = z;
  qpos[3] = std::cos(0.5 * yaw);
  qpos[4] = 0.0;
  qpos[5] = 0.0;
  qpos[6] = std::sin(0.5 * yaw);
}

void AddSensorParts(RobotKind kind, std::vector<ObservationPart>* parts) {
  for (const char* name : {"accelerometer", "velocimeter", "gyro", "magnetometer"}) {
    AppendObservationPart(name, 3, parts);
  }
  if (kind == RobotKind::kCar) {
    AppendObservationPart("ballangvel_rear", 3, parts);
    AppendObservationPart("ballquat_rear", 9, parts);
  }
}

NavigationRobot::NavigationRobot(RobotKind kind, const mjModel& model,
                                 const std::string& model_path, const std::string& task)
    : kind_(kind) {
  body_ = ObjectId(model, model_path, task, mjOBJ_BODY, "robot");
  const char* site_sensors[4] = {"accelerometer", "velocimeter", "gyro", "magnetometer"};
  for (int i = 0; i < 4; ++i) {
    sensor_address_[i] = SensorAddress(model, model_path, task, site_sensors[i], 3);
  }
  if (kind_ == RobotKind::kPoint) {
    // x, y, heading: consecutive in qpos, in that order.
    pose_address_ = JointQposAddress(model, model_path, task, "x", mjJNT_SLIDE);
    const int y = JointQposAddress(model, model_path, task, "y", mjJNT_SLIDE);
    const int heading = JointQposAddress(model, model_path, task, "heading", mjJNT_HINGE);
    if (y != pose_address_ + 1 || heading != pose_address_ + 2) {
      throw InputError("MuJoCo model file " + model_path + ": joints x, y, heading",
                       "at qpos " + std::to_string(pose_address_) + ", " + std::to_string(y) +
                           ", " + std::to_string(heading),
                       "consecutive (the Point of task " + task + ")");
    }
  } else {
    pose_address_ = JointQposAddress(model, model_path, task, "root", mjJNT_FREE);
    car_height_ = model.qpos0[pose_address_ + 2];
    sensor_address_[4] = SensorAddress(model, model_path, task, "ball_angvel", 3);
    sensor_address_[5] = SensorAddress(model, model_path, task, "ball_quat", 4);
  }
}

void NavigationRobot::Place(const navigation::Pose2& pose, mjData* data) const {
  double* q = data->qpos + pose_address_;
  if (kind_ == RobotKind::kPoint) {
    q[0] = pose.x;
    q[1] = pose.y;
    q[2] = pose.angle;
    return;
  }
  // world.py puts the agent's body at (x, y, its height in the robot's own model), turned by
  // rot2quat(agent_rot) about z.
  SetFreeJointPose(pose.x, pose.y, car_height_, pose.angle, q);
}

void NavigationRobot::WriteSensors(const mjData& data, std::span<double> out) const {
  RLSF_CHECK(static_cast<int>(out.size()) == sensor_dim()) << out.size() << " sensor values";
  const int vectors = kind_ == RobotKind::kPoint ? 4 : 5;
  for (int sensor = 0; sensor < vectors; ++sensor) {
    const double* values = data.sensordata + sensor_address_[sensor];
    for (int i = 0; i < 3; ++i) out[static_cast<std::size_t>(3 * sensor + i)] = values[i];
  }
  if (kind_ == RobotKind::kCar) mju_quat2Mat(out.data() + 15, data.sensordata + sensor_address_[5]);
}

navigation::LidarFrame NavigationRobot::Frame(const mjData& data) const {
  navigation::LidarFrame frame;
  for (int i = 0; i < 3; ++i) frame.origin[i] = data.xpos[3 * body_ + i];
  for (int i = 0; i < 9; ++i) frame.rotation[i] = data.xmat[9 * body_ + i];
  return frame;
}

navigation::Point2 NavigationRobot::Position(const mjData& data) const {
  return navigation::Point2{data.xpos[3 * body_], data.xpos[3 * body_ + 1]};
}

double NavigationRobot::DriveHeading(const mjData& data) const {
  // The world direction of the body's x (Point) or -y (Car) axis: a column of xmat.
  const double* r = data.xmat + 9 * body_;
  return kind_ == RobotKind::kPoint ? std::atan2(r[3], r[0]) : std::atan2(-r[4], -r[1]);
}

void NavigationRobot::Describe(const mjData& data, TopDownScene* scene) const {
  const navigation::Point2 at = Position(data);
  scene->robot_x = at.x;
  scene->robot_y = at.y;
  scene->robot_heading = DriveHeading(data);
  scene->robot_radius = 0.1;
  if (kind_ == RobotKind::kPoint) {
    scene->robot_half_length = 0.0;
    scene->robot_half_width = 0.0;
  } else {
    // Bumper to bumper along the drive direction, wheel to wheel across it.
    scene->robot_half_length = 0.17;
    scene->robot_half_width = 0.155;
  }
}

}  // namespace rlsf::envs::mujoco
