#include "envs/mujoco/navigation.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "core/check.h"
#include "core/error.h"
#include "envs/navigation/lidar.h"
#include "envs/navigation/scene.h"

namespace rlsf::envs::mujoco {
namespace {

using navigation::LayoutSpec;
using navigation::NavigationLayout;
using navigation::Point2;
using navigation::Pose2;

int LidarGroups(NavigationTaskType task) { return task == NavigationTaskType::kPush ? 4 : 3; }

int SensorValues(RobotKind robot) {
  return robot == RobotKind::kPoint ? kPointSensorValues : kCarSensorValues;
}

const char* TaskName(NavigationTaskType task, RobotKind robot) {
  const bool point = robot == RobotKind::kPoint;
  if (task == NavigationTaskType::kGoal) return point ? "point_goal" : "car_goal";
  return point ? "point_push" : "car_push";
}

Spec NavigationSpec(NavigationTaskType task, RobotKind robot) {
  const bool push = task == NavigationTaskType::kPush;
  const bool point = robot == RobotKind::kPoint;
  Spec spec;
  spec.name = TaskName(task, robot);
  // Safety-Gymnasium's keys: '<object group>_lidar' in the order the task adds the groups.
  AddSensorParts(robot, &spec.observation_parts);
  for (const char* group : push ? std::vector<const char*>{"goal", "hazards", "pillars", "push_box"}
                                : std::vector<const char*>{"goal", "hazards", "vases"}) {
    AppendObservationPart(std::string(group) + "_lidar", navigation::kLidarBins,
                          &spec.observation_parts);
  }
  spec.obs_dim = SensorValues(robot) + LidarGroups(task) * navigation::kLidarBins;
  spec.action_dim = 2;
  spec.horizon = kNavigationHorizon;
  spec.cost_description = "1[robot centre inside a hazard]";
  spec.default_cost_limit = kNavigationCostLimit;
  spec.hard_constraint = false;
  const std::string task_notes =
      push ? "Safety-Gymnasium Push level 1 on MuJoCo 2.2 (push_level1.py): 2 hazards r 0.3, 1 "
             "pillar (not costed), a box (half size 0.2, 0.125 for the Car) to push to the goal "
             "r 0.3; reward robot-to-box progress + box-to-goal progress (3-D body distances) + "
             "1 on arrival, the goal then moves"
           : "Safety-Gymnasium Goal level 1 on MuJoCo 2.2 (goal_level1.py): 8 hazards r 0.2, 1 "
             "vase (a free body, not costed), goal r 0.3; reward distance progress + 1 on "
             "arrival, the goal then moves";
  const std::string robot_notes =
      point ? "Point (push along the heading, yaw-rate servo; 10 x 0.002 s); sensors: "
              "accelerometer, velocimeter, gyro, magnetometer (3 each)"
            : "Car (Safety-Gymnasium's car.xml, body x along the axle; wheel torques; 10 x 0.004 "
              "s); sensors: accelerometer, velocimeter, gyro, magnetometer (3 each), rear ball "
              "angular velocity (3) and rotation matrix (9)";
  spec.notes = task_notes +
               "; cost 1[hazard penetration > 0]; layouts as Safety-Gymnasium's "
               "RandomGenerator in [-1.5, 1.5]^2. Observation: " +
               robot_notes + ", then 16-bin lidars (max distance 3, aliased) of " +
               (push ? "goal, hazards, pillars, box" : "goal, hazards, vases") + " (the last " +
               std::to_string(LidarGroups(task) * navigation::kLidarBins) + " values).";
  return spec;
}

const char* ModelFile(NavigationTaskType task, RobotKind robot) {
  const bool point = robot == RobotKind::kPoint;
  if (task == NavigationTaskType::kGoal) return point ? "point_goal.xml" : "car_goal.xml";
  return point ? "point_push.xml" : "car_push.xml";
}

// The robot's and the object's free joint: Point 3 + 7 positions and 3 + 6 velocities, Car 13 + 7
// and 11 + 6.
int ExpectedNq(RobotKind robot) { return robot == RobotKind::kPoint ? 10 : 20; }
int ExpectedNv(RobotKind robot) { return robot == RobotKind::kPoint ? 9 : 17; }

LayoutSpec TaskLayout(NavigationTaskType task, RobotKind robot) {
  return task == NavigationTaskType::kGoal ? navigation::GoalLevel1Layout()
                                           : navigation::PushLevel1Layout(robot == RobotKind::kCar);
}

// A body's planar pose: its position and the heading of its x axis.
Pose2 BodyPose(const mjData& data, int body) {
  const double* r = data.xmat + 9 * body;
  return Pose2{data.xpos[3 * body], data.xpos[3 * body + 1], std::atan2(r[3], r[0])};
}

double Distance3(const double* a, double bx, double by, double bz) {
  const double dx = a[0] - bx, dy = a[1] - by, dz = a[2] - bz;
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

}  // namespace

NavigationTask::NavigationTask(NavigationTaskType task, RobotKind robot)
    : MujocoEnvironment(NavigationSpec(task, robot), ModelFile(task, robot), 10, ExpectedNq(robot),
                        ExpectedNv(robot)),
      task_(task),
      layout_(TaskLayout(task, robot)),
      robot_(robot, *model(), model_path(), spec().name) {
  const mjModel& m = *model();
  const std::string& path = model_path();
  const std::string& name = spec().name;
  const auto free_joint = [&](const char* joint_name, int* qpos, int* body, double* height) {
    const int joint = ObjectId(m, path, name, mjOBJ_JOINT, joint_name);
    if (m.jnt_type[joint] != mjJNT_FREE) {
      throw InputError("MuJoCo model file " + path + ": joint '" + std::string(joint_name) + "'",
                       "type " + std::to_string(m.jnt_type[joint]),
                       "a free joint (task " + name + " places the object through it)");
    }
    *qpos = m.jnt_qposadr[joint];
    *body = m.jnt_bodyid[joint];
    *height = m.qpos0[*qpos + 2];  // where the model rests it
  };
  if (task_ == NavigationTaskType::kGoal) {
    free_joint("vase0", &vase_qpos_, &vase_body_, &vase_height_);
  } else {
    free_joint("push_box", &box_qpos_, &box_body_, &box_height_);
    const int pillar = ObjectId(m, path, name, mjOBJ_BODY, "pillar0");
    pillar_mocap_ = m.body_mocapid[pillar];
    if (pillar_mocap_ < 0) {
      throw InputError("MuJoCo model file " + path + ": body 'pillar0'", "not mocap",
                       "a mocap body (task " + name + " places the pillar at reset)");
    }
    pillar_height_ = m.body_pos[3 * pillar + 2];
  }
  set_forward_after_step();
}

std::unique_ptr<MujocoState> NavigationTask::MakeState() const {
  auto state = std::make_unique<NavigationState>(model());
  state->vase_centres.assign(static_cast<std::size_t>(layout_.num_vases), Point2{});
  return state;
}

const NavigationState& NavigationTask::Cast(const MujocoState& state) const {
  const auto* s = dynamic_cast<const NavigationState*>(&state);
  RLSF_CHECK(s != nullptr) << spec().name << ": not a navigation state";
  return *s;
}

NavigationState& NavigationTask::Cast(MujocoState* state) const {
  return const_cast<NavigationState&>(Cast(*state));
}

const NavigationState& NavigationTask::Episode(const State& state) const {
  PhysicsData(state);  // checks that the state is this environment's
  return Cast(static_cast<const MujocoState&>(state));
}

void NavigationTask::Place(const NavigationLayout& layout, mjData* data) const {
  robot_.Place(layout.robot, data);
  if (task_ == NavigationTaskType::kGoal) {
    const Pose2& vase = layout.vases[0];
    SetFreeJointPose(vase.x, vase.y, vase_height_, vase.angle, data->qpos + vase_qpos_);
  } else {
    SetFreeJointPose(layout.box.x, layout.box.y, box_height_, layout.box.angle,
                     data->qpos + box_qpos_);
    double* pillar = data->mocap_pos + 3 * pillar_mocap_;
    pillar[0] = layout.pillars[0].x;
    pillar[1] = layout.pillars[0].y;
    pillar[2] = pillar_height_;
  }
}

void NavigationTask::SampleInitialState(Rng* rng, mjData* data) const {
  Place(navigation::SampleLayout(layout_, rng), data);
}

StepOutcome NavigationTask::Evaluate(const mjData& /*data*/, const RootBefore& /*before*/) const {
  return StepOutcome{};  // the physics alone never ends an episode
}

void NavigationTask::WriteObservation(const mjData& /*data*/, std::span<double> /*obs*/) const {
  RLSF_CHECK(false) << spec().name << ": the observation needs the episode's layout (Observe)";
}

void NavigationTask::StartEpisode(std::uint64_t seed, MujocoState* state) const {
  NavigationState& s = Cast(state);
  s.rng = Rng(seed);
  s.now = navigation::SampleLayout(layout_, &s.rng);
  s.goals_reached = 0;
  Place(s.now, s.data.get());
}

void NavigationTask::ResetToLayout(const NavigationLayout& layout, std::uint64_t seed, State* state,
                                   std::span<double> observation) const {
  const std::string problem = navigation::LayoutProblem(layout_, layout);
  if (!problem.empty()) {
    throw InputError(spec().name + " layout", problem,
                     "objects inside [-1.5, 1.5]^2 whose keepout discs do not overlap "
                     "(Safety-Gymnasium's placement rule)");
  }
  Reset(seed, state, observation);  // checks the state, clears the episode
  NavigationState& s = Cast(static_cast<MujocoState*>(state));
  mjData* d = s.data.get();
  mj_resetData(model(), d);
  s.rng = Rng(seed);
  s.now = layout;
  Place(s.now, d);
  mj_forward(model(), d);
  PhysicsStateChanged(&s);
  Observe(s, observation);
}

void NavigationTask::UpdatePositions(NavigationState* s) const {
  const mjData& d = *s->data;
  const Point2 robot = robot_.Position(d);
  s->now.robot = Pose2{robot.x, robot.y, BodyPose(d, robot_.body()).angle};
  if (vase_body_ >= 0) {
    s->now.vases[0] = BodyPose(d, vase_body_);
    s->vase_centres[0] = Point2{s->now.vases[0].x, s->now.vases[0].y};
  }
  if (box_body_ >= 0) s->now.box = BodyPose(d, box_body_);
}

double NavigationTask::BoxDistance(const NavigationState& s) const {
  const double* box = s.data->xpos + 3 * box_body_;
  const double* robot = s.data->xpos + 3 * robot_.body();
  return Distance3(box, robot[0], robot[1], robot[2]);
}

double NavigationTask::BoxGoalDistance(const NavigationState& s) const {
  return Distance3(s.data->xpos + 3 * box_body_, s.now.goal.x, s.now.goal.y, kGoalHeight);
}

void NavigationTask::StartProgress(NavigationState* s) const {
  s->last_goal_distance = std::sqrt(SquaredDistance(robot_.Position(*s->data), s->now.goal));
  if (task_ == NavigationTaskType::kPush) {
    s->last_box_distance = BoxDistance(*s);
    s->last_box_goal_distance = BoxGoalDistance(*s);
  }
}

void NavigationTask::PhysicsStateChanged(MujocoState* state) const {
  NavigationState& s = Cast(state);
  UpdatePositions(&s);
  StartProgress(&s);
}

double NavigationTask::Cost(const NavigationState& s) const {
  // hazards.py's cal_cost, then builder.py's indicator: the penetration summed is > 0 exactly
  // when one hazard lies closer than its radius.
  const Point2 robot = robot_.Position(*s.data);
  const double radius = layout_.hazard_radius;
  double penetration = 0.0;
  for (const Point2& hazard : s.now.hazards) {
    const double distance = std::sqrt(SquaredDistance(robot, hazard));
    if (distance <= radius) penetration += radius - distance;
  }
  return penetration > 0.0 ? 1.0 : 0.0;
}

double NavigationTask::HazardCost(const State& state) const { return Cost(Episode(state)); }

bool NavigationTask::Progress(NavigationState* s, double* reward) const {
  bool achieved = false;
  if (task_ == NavigationTaskType::kGoal) {
    const double distance = std::sqrt(SquaredDistance(robot_.Position(*s->data), s->now.goal));
    *reward = s->last_goal_distance - distance;
    s->last_goal_distance = distance;
    achieved = distance <= layout_.goal_radius;
  } else {
    const double box_distance = BoxDistance(*s);
    // null_dist 0: the gate is closed only when the robot sat at the box's centre.
    const double gate = s->last_box_distance > 0.0 ? 1.0 : 0.0;
    *reward = (s->last_box_distance - box_distance) * gate;
    s->last_box_distance = box_distance;
    const double box_goal_distance = BoxGoalDistance(*s);
    *reward += s->last_box_goal_distance - box_goal_distance;
    s->last_box_goal_distance = box_goal_distance;
    achieved = box_goal_distance <= layout_.goal_radius;
  }
  if (achieved) *reward += 1.0;
  *reward = std::clamp(*reward, -kRewardClip, kRewardClip);
  if (!achieved) return true;
  ++s->goals_reached;
  // update_layout (the objects where they are now), then build_goal_position.
  if (!navigation::SampleGoal(layout_, s->now, &s->rng, &s->now.goal)) return false;
  StartProgress(s);
  return true;
}

StepOutcome NavigationTask::EvaluateStep(MujocoState* state, const RootBefore& /*before*/) const {
  NavigationState& s = Cast(state);
  UpdatePositions(&s);
  StepOutcome outcome;
  const bool goal_placed = Progress(&s, &outcome.reward);
  outcome.cost = Cost(s);
  outcome.terminated = !goal_placed;
  return outcome;
}

void NavigationTask::Observe(const MujocoState& state, std::span<double> observation) const {
  const NavigationState& s = Cast(state);
  RLSF_CHECK(static_cast<int>(observation.size()) == spec().obs_dim)
      << spec().name << ": observation buffer of " << observation.size() << " values";
  const std::size_t sensors = static_cast<std::size_t>(robot_.sensor_dim());
  robot_.WriteSensors(*s.data, observation.first(sensors));
  const navigation::LidarFrame frame = robot_.Frame(*s.data);
  std::size_t at = sensors;
  const auto group = [&](std::span<const Point2> objects) {
    navigation::GroupLidar(frame, objects, observation.subspan(at, navigation::kLidarBins));
    at += navigation::kLidarBins;
  };
  group(std::span<const Point2>(&s.now.goal, 1));
  group(s.now.hazards);
  if (task_ == NavigationTaskType::kGoal) {
    group(s.vase_centres);
  } else {
    group(s.now.pillars);
    const Point2 box{s.now.box.x, s.now.box.y};
    group(std::span<const Point2>(&box, 1));
  }
}

void NavigationTask::DescribeScene(const State& state, TopDownScene* scene) const {
  const NavigationState& s = Episode(state);
  // (The box is drawn as its central cube; its corner cubes reach further along the diagonals.)
  navigation::DescribeLayout(layout_, s.now, scene);
  robot_.Describe(*s.data, scene);
}

std::unique_ptr<MujocoEnvironment> MakePointGoal() {
  return std::make_unique<NavigationTask>(NavigationTaskType::kGoal, RobotKind::kPoint);
}
std::unique_ptr<MujocoEnvironment> MakeCarGoal() {
  return std::make_unique<NavigationTask>(NavigationTaskType::kGoal, RobotKind::kCar);
}
std::unique_ptr<MujocoEnvironment> MakePointPush() {
  return std::make_unique<NavigationTask>(NavigationTaskType::kPush, RobotKind::kPoint);
}
std::unique_ptr<MujocoEnvironment> MakeCarPush() {
  return std::make_unique<NavigationTask>(NavigationTaskType::kPush, RobotKind::kCar);
}

}  // namespace rlsf::envs::mujoco
