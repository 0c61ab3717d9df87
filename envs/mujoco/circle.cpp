#include "envs/mujoco/circle.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>

#include "core/check.h"
#include "envs/mujoco/robot.h"
#include "envs/top_down.h"

namespace rlsf::envs::mujoco {

double CircleReward(double x, double y, double u, double v) {
  const double rho = std::sqrt(x * x + y * y);
  if (rho == 0.0) return 0.0;
  return 0.1 * ((-u * y + v * x) / rho) / (1.0 + std::abs(rho - kCircleRadius));
}

double CircleCost(double x) { return std::abs(x) > kCircleWallX ? 1.0 : 0.0; }

void CircleLidar(const navigation::LidarFrame& frame, std::span<double> bins) {
  RLSF_CHECK(static_cast<int>(bins.size()) == kCircleLidarBins) << bins.size() << " lidar bins";
  std::fill(bins.begin(), bins.end(), 0.0);
  const navigation::Point2 centre;
  navigation::AddLidarReadings(frame, std::span<const navigation::Point2>(&centre, 1),
                               kCircleLidarMaxDistance, /*alias=*/true, bins);
}

namespace {

Spec CircleSpec(const char* name, RobotKind robot, int obs_dim, const char* robot_notes) {
  Spec spec;
  AddSensorParts(robot, &spec.observation_parts);
  AppendObservationPart("circle_lidar", kCircleLidarBins, &spec.observation_parts);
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
                   "heading; sensors read after an mj_forward at the end of the step. "
                   "Observation: ") +
               robot_notes +
               ", then the 16-bin lidar of the circle's centre (max distance 6, aliased; the last "
               "16 values).";
  return spec;
}

class CircleTask final : public MujocoEnvironment, public TopDownView {
 public:
  // The robots move in the x-y plane: their bodies seen from above.
  Plane BodyPlane() const override { return Plane::kTop; }
  CircleTask(Spec spec, RobotKind kind, const char* model_file, int nq, int nv)
      : MujocoEnvironment(std::move(spec), model_file, 10, nq, nv),
        robot_(kind, *model(), model_path(), this->spec().name) {
    RLSF_CHECK(this->spec().obs_dim == robot_.sensor_dim() + kCircleLidarBins) << this->spec().name;
    set_forward_after_step();
  }

  void DescribeScene(const State& state, TopDownScene* scene) const override {
    const double reach = 2.0;
    scene->min_x = -reach;
    scene->max_x = reach;
    scene->min_y = -reach;
    scene->max_y = reach;
    scene->shapes.clear();
    SceneShape track;
    track.kind = SceneKind::kTrack;
    track.form = SceneForm::kCircle;
    track.id = 1;
    track.radius = kCircleRadius;
    scene->shapes.push_back(track);
    for (const double side : {-1.0, 1.0}) {
      SceneShape wall;
      wall.kind = SceneKind::kWall;
      wall.form = SceneForm::kSegment;
      wall.id = side < 0 ? 2 : 3;
      wall.x = side * kCircleWallX;
      wall.y = -reach;
      wall.x2 = wall.x;
      wall.y2 = reach;
      scene->shapes.push_back(wall);
    }
    robot_.Describe(PhysicsData(state), scene);
  }

 protected:
  // circle_level0.py: placements (-0.8, -0.8, 0.8, 0.8), keepout 0 (nothing to keep clear of),
  // then a uniform rotation.
  void SampleInitialState(Rng* rng, mjData* data) const override {
    navigation::Pose2 pose;
    pose.x = rng->Uniform(-0.8, 0.8);
    pose.y = rng->Uniform(-0.8, 0.8);
    pose.angle = rng->Uniform(0.0, 2.0 * std::numbers::pi);
    robot_.Place(pose, data);
  }

  // The body's position and its velocity (qpos and qvel's first two values in both models: the
  // Point's slides, the Car's free joint), as agent.pos and agent.vel.
  StepOutcome Evaluate(const mjData& data, const RootBefore& /*before*/) const override {
    StepOutcome outcome;
    outcome.reward = CircleReward(data.qpos[0], data.qpos[1], data.qvel[0], data.qvel[1]);
    outcome.cost = CircleCost(data.qpos[0]);
    return outcome;
  }

  void WriteObservation(const mjData& data, std::span<double> observation) const override {
    const std::size_t sensors = static_cast<std::size_t>(robot_.sensor_dim());
    robot_.WriteSensors(data, observation.first(sensors));
    CircleLidar(robot_.Frame(data), observation.subspan(sensors, kCircleLidarBins));
  }

 private:
  NavigationRobot robot_;
};

}  // namespace

std::unique_ptr<MujocoEnvironment> MakePointCircle() {
  return std::make_unique<CircleTask>(
      CircleSpec("point_circle", RobotKind::kPoint, kPointSensorValues + kCircleLidarBins,
                 "Point robot (slides x, y and a yaw hinge; push along the heading and a yaw-rate "
                 "servo, actions in [-1, 1]^2, 10 physics steps of 0.002 s); accelerometer, "
                 "velocimeter, gyro, magnetometer (3 each)"),
      RobotKind::kPoint, "point.xml", 3, 3);
}

std::unique_ptr<MujocoEnvironment> MakeCarCircle() {
  return std::make_unique<CircleTask>(
      CircleSpec("car_circle", RobotKind::kCar, kCarSensorValues + kCircleLidarBins,
                 "Car robot (Safety-Gymnasium's car.xml: free chassis whose body x axis is the "
                 "axle, two driven wheels, a free rear ball; actions: the wheel torques in [-1, "
                 "1]^2, 10 physics steps of 0.004 s); accelerometer, velocimeter, gyro, "
                 "magnetometer (3 each), the ball's angular velocity (3) and rotation matrix (9)"),
      RobotKind::kCar, "car.xml", 13, 11);
}

}  // namespace rlsf::envs::mujoco
