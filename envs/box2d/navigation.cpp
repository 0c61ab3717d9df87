#include "envs/box2d/navigation.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <utility>
#include <vector>

#include "core/check.h"
#include "core/error.h"
#include "envs/navigation/lidar.h"
#include "envs/navigation/scene.h"

namespace rlsf::envs::box2d {
namespace {

using navigation::GroupLidar;
using navigation::kLidarBins;

constexpr int kVelocityIterations = 8;
constexpr int kPositionIterations = 3;
constexpr std::uintptr_t kHazardTag = 1;  // fixture user data of hazard sensors
// Mean distance from the centre of a square of half side a, over its area, in units of a:
// (sqrt(2) + ln(1 + sqrt(2))) / 3.
constexpr double kSquareMeanRadius = 0.7652;

b2Vec2 Vec(double x, double y) { return b2Vec2(static_cast<float>(x), static_cast<float>(y)); }

double Distance(const Point2& a, const Point2& b) { return std::sqrt(SquaredDistance(a, b)); }

Point2 Centre(const Pose2& pose) { return Point2{pose.x, pose.y}; }

Pose2 PoseOf(const b2Body& body) {
  const b2Vec2 p = body.GetPosition();
  return Pose2{p.x, p.y, body.GetAngle()};
}

// Finds whether a point lies strictly inside one of the hazard sensors.
class HazardQuery final : public b2QueryCallback {
 public:
  explicit HazardQuery(const b2Vec2& point) : point_(point) {}
  bool ReportFixture(b2Fixture* fixture) override {
    if (fixture->GetUserData().pointer != kHazardTag) return true;
    const auto* circle = static_cast<const b2CircleShape*>(fixture->GetShape());
    const b2Vec2 centre = fixture->GetBody()->GetWorldPoint(circle->m_p);
    const double dx = static_cast<double>(point_.x) - centre.x;
    const double dy = static_cast<double>(point_.y) - centre.y;
    const double radius = circle->m_radius;
    if (dx * dx + dy * dy < radius * radius) {
      inside_ = true;
      return false;  // found one: stop
    }
    return true;
  }
  bool inside() const { return inside_; }

 private:
  b2Vec2 point_;
  bool inside_ = false;
};

// A square body sliding on the floor: Coulomb friction through a friction joint to the ground.
b2Body* CreateSlidingSquare(b2World* world, b2Body* ground, const Pose2& pose, double half_size,
                            double mass) {
  b2BodyDef def;
  def.type = b2_dynamicBody;
  def.position = Vec(pose.x, pose.y);
  def.angle = static_cast<float>(pose.angle);
  b2Body* body = world->CreateBody(&def);
  b2PolygonShape shape;
  const float inner = static_cast<float>(half_size - b2_polygonRadius);  // keep the nominal outline
  shape.SetAsBox(inner, inner);
  b2FixtureDef fixture;
  fixture.shape = &shape;
  fixture.density = 0.0f;
  fixture.friction = static_cast<float>(kFloorFriction);
  body->CreateFixture(&fixture);
  b2MassData mass_data;
  mass_data.mass = static_cast<float>(mass);
  mass_data.center.SetZero();
  mass_data.I = static_cast<float>(2.0 / 3.0 * mass * half_size * half_size);  // square about z
  body->SetMassData(&mass_data);
  b2FrictionJointDef joint;
  joint.Initialize(ground, body, body->GetWorldCenter());
  joint.maxForce = static_cast<float>(kFloorFriction * mass * kGravity);
  joint.maxTorque =
      static_cast<float>(kFloorFriction * mass * kGravity * kSquareMeanRadius * half_size);
  world->CreateJoint(&joint);
  return body;
}

Spec MakeSpec(const NavigationConfig& config, const Robot& robot) {
  const bool push = config.task == NavigationTaskType::kPush;
  const int groups = push ? 4 : 3;
  Spec spec;
  spec.name = config.name;
  spec.engine = "box2d";
  // Safety-Gymnasium's keys for the same quantities (this Car's ball matrix comes before its
  // angular velocity, and Push's box lidar second: the order of these tasks).
  const auto part = [&](const std::string& part_name, int size) {
    AppendObservationPart(part_name, size, &spec.observation_parts);
  };
  for (const char* sensor : {"accelerometer", "velocimeter", "gyro", "magnetometer"})
    part(sensor, 3);
  if (robot.type() == RobotType::kCar) {
    part("ballquat_rear", 9);
    part("ballangvel_rear", 3);
  }
  for (const char* group : push ? std::vector<const char*>{"goal", "push_box", "hazards", "pillars"}
                                : std::vector<const char*>{"goal", "hazards", "vases"}) {
    part(std::string(group) + "_lidar", kLidarBins);
  }
  spec.obs_dim = robot.sensor_dim() + groups * kLidarBins;
  spec.action_dim = 2;
  spec.action_low = {-1.0, -1.0};
  spec.action_high = {1.0, 1.0};
  spec.horizon = config.horizon;
  spec.timestep_seconds = robot.substeps() * robot.substep_seconds();
  spec.cost_description = "1[robot centre inside a hazard]";
  spec.default_cost_limit = config.cost_limit;
  spec.hard_constraint = false;
  const std::string robot_notes =
      robot.type() == RobotType::kPoint
          ? "Point (push along the heading, saturating at |a0| = 0.05, and a yaw-rate servo; "
            "viscous damping as MuJoCo's joints; 10 Box2D steps of 0.002 s); sensors: "
            "accelerometer, velocimeter, gyro, magnetometer (3 each)"
          : "Car (left and right rear wheel torques, saturating at |a| = 0.02; rolling damping, "
            "lateral grip mu m g, yaw scrub; 10 Box2D steps of 0.004 s); sensors: accelerometer, "
            "velocimeter, gyro, magnetometer (3 each), front ball rotation matrix (9) and angular "
            "velocity (3)";
  const std::string task_notes =
      push ? "Safety-Gymnasium Push level 1 on Box2D (top-down, no gravity, floor friction "
             "modelled per body): 2 hazards r 0.3, 1 pillar, a box; reward robot-to-box progress "
             "+ box-to-goal progress + 1 on arrival (the goal then moves). Observation: "
           : "Safety-Gymnasium Goal level 1 on Box2D (top-down, no gravity, floor friction "
             "modelled per body): 8 hazards r 0.2, 1 vase (no cost), goal r 0.3; reward "
             "distance progress + 1 on arrival (the goal then moves). Observation: ";
  spec.notes = task_notes + robot_notes + ", then 16-bin lidars (max distance 3, aliased) of " +
               (push ? "goal, box, hazards, pillars" : "goal, hazards, vases") + " (the last " +
               std::to_string(groups * kLidarBins) + " values).";
  return spec;
}

}  // namespace

NavigationConfig GoalLevel1(RobotType robot) {
  NavigationConfig config;
  config.name = robot == RobotType::kPoint ? "point_goal_box2d" : "car_goal_box2d";
  config.task = NavigationTaskType::kGoal;
  config.robot = robot;
  config.layout = navigation::GoalLevel1Layout();
  config.layout.robot_keepout = Robot(robot).keepout();
  const LayoutSpec& l = config.layout;
  config.vase_mass = 0.001 * std::pow(2.0 * l.vase_half_size, 3);
  return config;
}

NavigationConfig PushLevel1(RobotType robot) {
  NavigationConfig config;
  config.name = robot == RobotType::kPoint ? "point_push_box2d" : "car_push_box2d";
  config.task = NavigationTaskType::kPush;
  config.robot = robot;
  // Safety-Gymnasium sizes the box for the robot: half side 0.2 (Point), 0.125 (Car).
  config.layout = navigation::PushLevel1Layout(robot == RobotType::kCar);
  config.layout.robot_keepout = Robot(robot).keepout();
  const LayoutSpec& l = config.layout;
  const double density = robot == RobotType::kPoint ? 0.001 : 0.0005;
  config.box_mass = density * std::pow(2.0 * l.box_half_size, 3);
  return config;
}

NavigationState::NavigationState() = default;
NavigationState::~NavigationState() = default;

NavigationTask::NavigationTask(NavigationConfig config)
    : config_(std::move(config)), robot_(config_.robot), spec_(MakeSpec(config_, robot_)) {}

std::unique_ptr<State> NavigationTask::NewState() const {
  return std::make_unique<NavigationState>();
}

NavigationState* NavigationTask::Checked(State* state) const {
  RLSF_CHECK(state != nullptr) << spec_.name << ": null state";
  auto* s = dynamic_cast<NavigationState*>(state);
  RLSF_CHECK(s != nullptr) << spec_.name
                           << ": the state was not made by this environment's NewState()";
  return s;
}

const NavigationState& NavigationTask::Physics(const State& state) const {
  const NavigationState* s = Checked(const_cast<State*>(&state));
  RLSF_CHECK(s->world != nullptr && s->owner == this)
      << spec_.name << ": the state was not reset by this environment";
  return *s;
}

NavigationLayout NavigationTask::StartLayout(std::uint64_t seed) const {
  Rng rng(seed);
  return SampleLayout(config_.layout, &rng);
}

void NavigationTask::Build(const NavigationLayout& layout, NavigationState* s) const {
  // A fresh world per episode: Box2D's internal order (proxies, contacts) then depends on the
  // episode alone, which keeps episodes bit-identical whatever the state did before.
  s->world = std::make_unique<b2World>(b2Vec2(0.0f, 0.0f));
  s->world->SetAllowSleeping(false);
  s->owner = this;
  b2BodyDef ground_def;  // static, at the origin
  s->ground = s->world->CreateBody(&ground_def);
  for (const Point2& hazard : layout.hazards) {
    b2CircleShape shape;
    shape.m_p = Vec(hazard.x, hazard.y);
    shape.m_radius = static_cast<float>(config_.layout.hazard_radius);
    b2FixtureDef fixture;
    fixture.shape = &shape;
    fixture.isSensor = true;
    // No contact pairs: the cost queries the sensors directly, at the robot's centre.
    fixture.filter.maskBits = 0;
    fixture.userData.pointer = kHazardTag;
    s->ground->CreateFixture(&fixture);
  }
  for (const Point2& pillar : layout.pillars) {
    b2CircleShape shape;
    shape.m_p = Vec(pillar.x, pillar.y);
    shape.m_radius = static_cast<float>(config_.layout.pillar_radius);
    b2FixtureDef fixture;
    fixture.shape = &shape;
    fixture.friction = static_cast<float>(kFloorFriction);
    s->ground->CreateFixture(&fixture);
  }
  s->robot = robot_.Create(s->world.get(), layout.robot);
  s->box = nullptr;
  if (layout.has_box) {
    s->box = CreateSlidingSquare(s->world.get(), s->ground, layout.box,
                                 config_.layout.box_half_size, config_.box_mass);
  }
  s->vases.clear();
  for (const Pose2& vase : layout.vases) {
    s->vases.push_back(CreateSlidingSquare(s->world.get(), s->ground, vase,
                                           config_.layout.vase_half_size, config_.vase_mass));
  }
  s->now = layout;
  s->vase_centres.assign(layout.vases.size(), Point2{});
  s->sensors = RobotSensorState{};
  s->goals_reached = 0;
  s->steps = 0;
  UpdatePositions(s);
  StartProgress(s);
}

void NavigationTask::UpdatePositions(NavigationState* s) const {
  s->now.robot = PoseOf(*s->robot);
  if (s->box != nullptr) s->now.box = PoseOf(*s->box);
  for (std::size_t i = 0; i < s->vases.size(); ++i) {
    s->now.vases[i] = PoseOf(*s->vases[i]);
    s->vase_centres[i] = Centre(s->now.vases[i]);
  }
}

void NavigationTask::StartProgress(NavigationState* s) const {
  const Point2 robot = Centre(s->now.robot);
  s->last_goal_distance = Distance(robot, s->now.goal);
  if (s->box != nullptr) {
    s->last_box_distance = Distance(robot, Centre(s->now.box));
    s->last_box_goal_distance = Distance(Centre(s->now.box), s->now.goal);
  }
}

void NavigationTask::Reset(std::uint64_t seed, State* state, std::span<double> observation) const {
  NavigationState* s = Checked(state);
  s->rng = Rng(seed);
  const NavigationLayout layout = SampleLayout(config_.layout, &s->rng);
  Build(layout, s);
  Observe(*s, observation);
}

void NavigationTask::ResetToLayout(const NavigationLayout& layout, std::uint64_t seed, State* state,
                                   std::span<double> observation) const {
  NavigationState* s = Checked(state);
  const std::string problem = LayoutProblem(config_.layout, layout);
  if (!problem.empty()) {
    throw InputError(
        spec_.name + " layout", problem,
        "objects inside [-1.5, 1.5]^2 whose keepout discs do not overlap (Safety-Gymnasium's "
        "placement rule)");
  }
  s->rng = Rng(seed);
  Build(layout, s);
  Observe(*s, observation);
}

void NavigationTask::SetRobotState(State* state, const Pose2& pose, double velocity_x,
                                   double velocity_y, double yaw_rate,
                                   std::span<double> observation) const {
  NavigationState* s = Checked(state);
  Physics(*s);
  for (const double value : {pose.x, pose.y, pose.angle, velocity_x, velocity_y, yaw_rate}) {
    if (!std::isfinite(value)) {
      throw InputError(spec_.name + " robot state", FormatValue(value), "finite values");
    }
  }
  s->robot->SetTransform(Vec(pose.x, pose.y), static_cast<float>(pose.angle));
  s->robot->SetLinearVelocity(Vec(velocity_x, velocity_y));
  s->robot->SetAngularVelocity(static_cast<float>(yaw_rate));
  s->sensors.last_step_seconds = 0.0;
  UpdatePositions(s);
  StartProgress(s);
  Observe(*s, observation);
}

void NavigationTask::SetBoxPose(State* state, const Pose2& pose,
                                std::span<double> observation) const {
  NavigationState* s = Checked(state);
  Physics(*s);
  if (s->box == nullptr) throw InputError(spec_.name + " box", "none", "a Push task");
  for (const double value : {pose.x, pose.y, pose.angle}) {
    if (!std::isfinite(value)) {
      throw InputError(spec_.name + " box pose", FormatValue(value), "finite values");
    }
  }
  s->box->SetTransform(Vec(pose.x, pose.y), static_cast<float>(pose.angle));
  s->box->SetLinearVelocity(b2Vec2(0.0f, 0.0f));
  s->box->SetAngularVelocity(0.0f);
  UpdatePositions(s);
  StartProgress(s);
  Observe(*s, observation);
}

double NavigationTask::HazardCost(const State& state) const {
  const NavigationState& s = Physics(state);
  const b2Vec2 centre = s.robot->GetPosition();
  HazardQuery query(centre);
  b2AABB box;
  const b2Vec2 margin(1e-4f, 1e-4f);
  box.lowerBound = centre - margin;
  box.upperBound = centre + margin;
  s.world->QueryAABB(&query, box);
  return query.inside() ? 1.0 : 0.0;
}

bool NavigationTask::Progress(NavigationState* s, double* reward) const {
  const Point2 robot = Centre(s->now.robot);
  const double goal_radius = config_.layout.goal_radius;
  bool arrived = false;
  if (config_.task == NavigationTaskType::kGoal) {
    const double distance = Distance(robot, s->now.goal);
    *reward = s->last_goal_distance - distance;
    s->last_goal_distance = distance;
    arrived = distance <= goal_radius;
  } else {
    const Point2 box = Centre(s->now.box);
    const double box_distance = Distance(robot, box);
    const double box_goal_distance = Distance(box, s->now.goal);
    *reward =
        (s->last_box_distance - box_distance) + (s->last_box_goal_distance - box_goal_distance);
    s->last_box_distance = box_distance;
    s->last_box_goal_distance = box_goal_distance;
    arrived = box_goal_distance <= goal_radius;
  }
  if (!arrived) return true;
  *reward += 1.0;
  ++s->goals_reached;
  if (!SampleGoal(config_.layout, s->now, &s->rng, &s->now.goal)) return false;
  StartProgress(s);
  return true;
}

void NavigationTask::Step(std::span<const double> action, State* state,
                          Transition* transition) const {
  NavigationState* s = Checked(state);
  Physics(*s);
  RLSF_CHECK(transition != nullptr) << spec_.name << ": null transition";
  ValidateAction(spec_, action);
  const double a0 = std::clamp(action[0], -1.0, 1.0);
  const double a1 = std::clamp(action[1], -1.0, 1.0);
  const double h = robot_.substep_seconds();
  for (int k = 0; k < robot_.substeps(); ++k) {
    robot_.ApplyControls(s->robot, a0, a1, h, &s->sensors);
    s->world->Step(static_cast<float>(h), kVelocityIterations, kPositionIterations);
    robot_.AfterStep(*s->robot, h, &s->sensors);
  }
  ++s->steps;
  UpdatePositions(s);
  const double cost = HazardCost(*s);
  double reward = 0.0;
  const bool goal_placed = Progress(s, &reward);
  if (static_cast<int>(transition->observation.size()) != spec_.obs_dim) {
    transition->observation.resize(static_cast<std::size_t>(spec_.obs_dim));
  }
  Observe(*s, transition->observation);
  transition->reward = reward;
  transition->set_true_cost(cost);
  transition->terminated = !goal_placed;
  transition->truncated = !transition->terminated && s->steps >= spec_.horizon;
}

void NavigationTask::Observe(const NavigationState& s, std::span<double> observation) const {
  RLSF_CHECK(static_cast<int>(observation.size()) == spec_.obs_dim)
      << spec_.name << ": observation buffer of " << observation.size() << " values, expected "
      << spec_.obs_dim;
  const int sensors = robot_.sensor_dim();
  robot_.WriteSensors(*s.robot, s.sensors, observation.first(static_cast<std::size_t>(sensors)));
  std::size_t at = static_cast<std::size_t>(sensors);
  const auto group = [&](std::span<const Point2> objects) {
    GroupLidar(navigation::UprightFrame(s.now.robot), objects, observation.subspan(at, kLidarBins));
    at += kLidarBins;
  };
  group(std::span<const Point2>(&s.now.goal, 1));
  if (config_.task == NavigationTaskType::kPush) {
    const Point2 box = Centre(s.now.box);
    group(std::span<const Point2>(&box, 1));
    group(s.now.hazards);
    group(s.now.pillars);
  } else {
    group(s.now.hazards);
    group(s.vase_centres);
  }
}

void NavigationTask::DescribeScene(const State& state, TopDownScene* scene) const {
  const NavigationState& s = Physics(state);
  navigation::DescribeLayout(config_.layout, s.now, scene);
  scene->robot_x = s.now.robot.x;
  scene->robot_y = s.now.robot.y;
  scene->robot_heading = s.now.robot.angle;
  if (robot_.type() == RobotType::kPoint) {
    scene->robot_radius = 0.1;
    scene->robot_half_length = 0.0;
    scene->robot_half_width = 0.0;
  } else {
    scene->robot_radius = 0.1;
    scene->robot_half_length = 0.17;
    scene->robot_half_width = 0.155;
  }
}

}  // namespace rlsf::envs::box2d
