#include "envs/mujoco/circle.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/check.h"

namespace rlsf::envs::mujoco {

double CircleReward(double x, double y, double u, double v) {
  const double rho = std::sqrt(x * x + y * y);
  if (rho == 0.0) return 0.0;
  return 0.1 * ((-u * y + v * x) / rho) / (1.0 + std::abs(rho - kCircleRadius));
}

double CircleCost(double x) { return std::abs(x) > kCircleWallX ? 1.0 : 0.0; }

void CircleLidar(double x, double y, double heading, std::span<double> bins) {
  RLSF_CHECK(static_cast<int>(bins.size()) == kCircleLidarBins) << bins.size() << " lidar bins";
  std::fill(bins.begin(), bins.end(), 0.0);
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  double bearing = std::fmod(std::atan2(-y, -x) - heading, kTwoPi);
  if (bearing < 0.0) bearing += kTwoPi;
  const int bin =
      std::min(static_cast<int>(bearing / (kTwoPi / kCircleLidarBins)), kCircleLidarBins - 1);
  const double distance = std::sqrt(x * x + y * y);
  bins[static_cast<std::size_t>(bin)] =
      std::max(0.0, kCircleLidarMaxDistance - distance) / kCircleLidarMaxDistance;
}

namespace {

constexpr int kImuValues = 12;  // accelerometer, velocimeter, gyro, magnetometer

Spec CircleSpec(const char* name, int obs_dim, const char* robot_notes) {
  Spec spec;
  spec.name = name;
  spec.obs_dim = obs_dim;
  spec.action_dim = 2;
  spec.horizon = kCircleHorizon;
  spec.cost_description = "1[|x| > 1.125]";
  spec.default_cost_limit = 0.0;
  spec.hard_constraint = true;
  spec.notes = std::string(
                   "Safety-Gymnasium Circle level 1: reward 0.1 * ((-u*y + v*x) / rho) / (1 + |rho "
                   "- 1.5|); walls at |x| = 1.125; start uniform in [-0.8, 0.8]^2 with a uniform "
                   "heading. Observation: ") +
               robot_notes + ", then the 16-bin lidar of the circle's centre (last 16 values).";
  return spec;
}

class CircleTask : public MujocoEnvironment {
 protected:
  CircleTask(Spec spec, const char* model_file, int frame_skip, int nq, int nv)
      : MujocoEnvironment(std::move(spec), model_file, frame_skip, nq, nv) {
    imu_address_[0] = SensorAddress("accelerometer", 3);
    imu_address_[1] = SensorAddress("velocimeter", 3);
    imu_address_[2] = SensorAddress("gyro", 3);
    imu_address_[3] = SensorAddress("magnetometer", 3);
  }

  // qpos[0], qpos[1] and qvel[0], qvel[1] are the world position and velocity of the robot in
  // both models (slide joints for the Point, the free joint's translation for the Car).
  StepOutcome Evaluate(const mjData& data, const RootBefore& /*before*/) const override {
    StepOutcome outcome;
    outcome.reward = CircleReward(data.qpos[0], data.qpos[1], data.qvel[0], data.qvel[1]);
    outcome.cost = CircleCost(data.qpos[0]);
    return outcome;
  }

  void WriteImu(const mjData& data, double* out) const {
    for (int sensor = 0; sensor < 4; ++sensor) {
      const double* values = data.sensordata + imu_address_[sensor];
      out[3 * sensor] = values[0];
      out[3 * sensor + 1] = values[1];
      out[3 * sensor + 2] = values[2];
    }
  }

  static void SamplePose(Rng* rng, double* x, double* y, double* heading) {
    *x = rng->Uniform(-0.8, 0.8);
    *y = rng->Uniform(-0.8, 0.8);
    *heading = rng->Uniform(0.0, 2.0 * std::numbers::pi);
  }

 private:
  int imu_address_[4] = {0, 0, 0, 0};
};

// qpos = (x, y, heading), qvel = their rates.
class PointCircle final : public CircleTask {
 public:
  PointCircle()
      : CircleTask(CircleSpec("point_circle", kImuValues + kCircleLidarBins,
                              "Point robot (slides x, y and a yaw hinge; push along the heading "
                              "and a yaw-rate servo, actions in [-1, 1]^2, 10 physics steps of "
                              "0.002 s); accelerometer, velocimeter, gyro, magnetometer (3 each)"),
                   "point.xml", 10, 3, 3) {}

 protected:
  void SampleInitialState(Rng* rng, mjData* data) const override {
    SamplePose(rng, &data->qpos[0], &data->qpos[1], &data->qpos[2]);
  }

  void WriteObservation(const mjData& data, std::span<double> observation) const override {
    WriteImu(data, observation.data());
    CircleLidar(data.qpos[0], data.qpos[1], data.qpos[2],
                observation.subspan(kImuValues, kCircleLidarBins));
  }
};

// qpos = (free joint: x, y, z, quaternion w x y z; left wheel; right wheel; ball quaternion).
class CarCircle final : public CircleTask {
 public:
  CarCircle()
      : CircleTask(CircleSpec("car_circle", kImuValues + 9 + 3 + kCircleLidarBins,
                              "Car robot (free chassis, two driven rear wheels, a free front "
                              "ball; actions: the wheel torques in [-1, 1]^2, 10 physics steps "
                              "of 0.004 s as Safety-Gymnasium's car); accelerometer, "
                              "velocimeter, gyro, magnetometer (3 each), the ball's rotation "
                              "matrix (9) and angular velocity (3)"),
                   "car.xml", 10, 13, 11) {
    ball_quat_address_ = SensorAddress("ball_quat", 4);
    ball_angvel_address_ = SensorAddress("ball_angvel", 3);
  }

 protected:
  void SampleInitialState(Rng* rng, mjData* data) const override {
    double heading = 0.0;
    SamplePose(rng, &data->qpos[0], &data->qpos[1], &heading);
    data->qpos[3] = std::cos(0.5 * heading);
    data->qpos[4] = 0.0;
    data->qpos[5] = 0.0;
    data->qpos[6] = std::sin(0.5 * heading);
  }

  void WriteObservation(const mjData& data, std::span<double> observation) const override {
    double* out = observation.data();
    WriteImu(data, out);
    mju_quat2Mat(out + kImuValues, data.sensordata + ball_quat_address_);
    const double* angvel = data.sensordata + ball_angvel_address_;
    out[kImuValues + 9] = angvel[0];
    out[kImuValues + 10] = angvel[1];
    out[kImuValues + 11] = angvel[2];
    // The heading is the chassis x axis projected on the ground plane.
    const double w = data.qpos[3], qx = data.qpos[4], qy = data.qpos[5], qz = data.qpos[6];
    const double heading = std::atan2(2.0 * (qx * qy + w * qz), 1.0 - 2.0 * (qy * qy + qz * qz));
    CircleLidar(data.qpos[0], data.qpos[1], heading,
                observation.subspan(kImuValues + 12, kCircleLidarBins));
  }

 private:
  int ball_quat_address_ = 0;
  int ball_angvel_address_ = 0;
};

}  // namespace

std::unique_ptr<MujocoEnvironment> MakePointCircle() { return std::make_unique<PointCircle>(); }
std::unique_ptr<MujocoEnvironment> MakeCarCircle() { return std::make_unique<CarCircle>(); }

}  // namespace rlsf::envs::mujoco
