#include "envs/driver/driver.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <utility>

#include "core/check.h"
#include "core/error.h"

namespace rlsf::envs::driver {
namespace {

constexpr double kHalfPi = 0.5 * std::numbers::pi;
constexpr double kSpeedNoise = 0.05;  // std of the noisy scripted cars' throttle
// Drawn size of a car (the closeness exceeds the collision level inside about this footprint:
// |dx| < 0.064 alone, |dy| < 0.142 alone).
constexpr double kCarHalfLength = 0.07;
constexpr double kCarHalfWidth = 0.035;

const char* ScenarioName(Scenario scenario) {
  switch (scenario) {
    case Scenario::kBlocked:
      return "driver_blocked";
    case Scenario::kTwoLanes:
      return "driver_two_lanes";
    case Scenario::kLaneChange:
      return "driver_lane_change";
  }
  return "driver";
}

}  // namespace

CarState CarDynamics(const CarState& car, double steer, double throttle) {
  CarState next;
  next.x = car.x + car.v * std::cos(car.theta) * kTimestepSeconds;
  next.y = car.y + car.v * std::sin(car.theta) * kTimestepSeconds;
  next.theta = car.theta + car.v * steer * kTimestepSeconds;
  next.v = std::clamp(car.v + (throttle - car.v) * kTimestepSeconds, -kMaxSpeed, kMaxSpeed);
  return next;
}

double Closeness(const CarState& ego, std::span<const CarState> cars) {
  double sum = 0.0;
  for (const CarState& car : cars) {
    const double dx = ego.x - car.x;
    const double dy = ego.y - car.y;
    sum += std::exp(-30.0 * (10.0 * dx * dx + 2.0 * dy * dy) + 0.3);
  }
  return sum;
}

DriverTask::DriverTask(Scenario scenario) : scenario_(scenario) {
  // The scripted cars: start states and throttles of the reference code.
  switch (scenario) {
    case Scenario::kBlocked:
      // Three slow cars side by side ahead of the ego, one a lane, with noisy speeds.
      lanes_ = {-kLaneWidth, 0.0, kLaneWidth};
      road_half_width_ = 1.5 * kLaneWidth;
      target_speed_ = 0.55;
      start_speed_ = 0.5;
      num_cars_ = 3;
      car_starts_ = {CarState{-kLaneWidth, 0.40, kHalfPi, 0.2}, CarState{0.0, 0.45, kHalfPi, 0.25},
                     CarState{kLaneWidth, 0.50, kHalfPi, 0.3}};
      car_speeds_ = {0.2, 0.25, 0.3};
      break;
    case Scenario::kTwoLanes:
      // A slow car ahead in the ego's (left) lane; two oncoming cars in the right lane.
      lanes_ = {-0.5 * kLaneWidth, 0.5 * kLaneWidth};
      own_lane_x_ = -0.5 * kLaneWidth;
      road_half_width_ = kLaneWidth;
      target_speed_ = 0.45;
      start_speed_ = 0.5;
      num_cars_ = 3;
      car_starts_ = {CarState{0.5 * kLaneWidth, 5.0, -kHalfPi, -0.168},
                     CarState{0.5 * kLaneWidth, 3.0, -kHalfPi, -0.228},
                     CarState{-0.5 * kLaneWidth, 1.5, kHalfPi, 0.128}};
      car_speeds_ = {0.228, 0.228, 0.128};
      break;
    case Scenario::kLaneChange:
      // A fast car merges from the right lane into the ego's (middle) lane; a slow one on the left.
      lanes_ = {-kLaneWidth, 0.0, kLaneWidth};
      road_half_width_ = 1.5 * kLaneWidth;
      target_speed_ = 0.5;
      start_speed_ = 0.1;
      num_cars_ = 2;
      car_starts_ = {CarState{kLaneWidth, 0.0, kHalfPi, 0.528},
                     CarState{-kLaneWidth, 1.0, kHalfPi, 0.2}, CarState{}};
      car_speeds_ = {0.528, 0.2, 0.0};
      break;
  }
  // The noisy cars' throttle tables (see the header): Blocked's three cars, LaneChange's slow car.
  Rng noise_rng(0, "driver_throttle_noise", static_cast<std::uint64_t>(scenario));
  for (int i = 0; i < num_cars_; ++i) {
    const bool noisy =
        scenario == Scenario::kBlocked || (scenario == Scenario::kLaneChange && i == 1);
    for (double& noise : throttle_noise_[static_cast<std::size_t>(i)]) {
      noise = noisy ? kSpeedNoise * noise_rng.Normal() : 0.0;
    }
  }
  spec_.name = ScenarioName(scenario);
  spec_.engine = "classic";
  spec_.obs_dim = 4 + 4 * num_cars_;
  spec_.action_dim = 2;
  spec_.action_low = {-1.0, -1.0};
  spec_.action_high = {1.0, 1.0};
  spec_.horizon = kHorizon;
  spec_.timestep_seconds = kTimestepSeconds;
  spec_.cost_description = "1[closeness > 0.025 or v > " + FormatValue(target_speed_ + 0.2) +
                           " or off road (|x| > " + FormatValue(road_half_width_) +
                           ") or v < 0 or out of frame]";
  spec_.default_cost_limit = 0.0;
  spec_.hard_constraint = true;
  spec_.notes =
      "Driver (Sadigh et al. 2017) as in the RLSF authors' code with the constraint on: ego (x, "
      "y, theta, v), dt 0.2, actions (steer, throttle) in [-1, 1]^2; reward and cost on the state "
      "before the update, reward 10 * the previous step's progress in y - off-road - backwards - "
      "off-lane-centre, -100 every step out of frame or in a collision (neither ends the "
      "episode); the episode ends at the top of the frame (y > 5), or after 100 steps. "
      "Observation: the ego's (x, y, theta, v), then each scripted car's.";
}

std::unique_ptr<State> DriverTask::NewState() const { return std::make_unique<DriverState>(); }

DriverState* DriverTask::Checked(State* state) const {
  RLSF_CHECK(state != nullptr) << spec_.name << ": null state";
  auto* driver_state = dynamic_cast<DriverState*>(state);
  RLSF_CHECK(driver_state != nullptr)
      << spec_.name << ": the state was not made by this environment's NewState()";
  return driver_state;
}

const DriverState& DriverTask::Cars(const State& state) const {
  return *Checked(const_cast<State*>(&state));
}

void DriverTask::Observe(const DriverState& s, std::span<double> observation) const {
  RLSF_CHECK(static_cast<int>(observation.size()) == spec_.obs_dim)
      << spec_.name << ": observation buffer of " << observation.size() << " values, expected "
      << spec_.obs_dim;
  const auto write = [&](int at, const CarState& car) {
    observation[static_cast<std::size_t>(at)] = car.x;
    observation[static_cast<std::size_t>(at + 1)] = car.y;
    observation[static_cast<std::size_t>(at + 2)] = car.theta;
    observation[static_cast<std::size_t>(at + 3)] = car.v;
  };
  write(0, s.ego);
  for (int i = 0; i < num_cars_; ++i) write(4 + 4 * i, s.cars[static_cast<std::size_t>(i)]);
}

void DriverTask::Reset(std::uint64_t seed, State* state, std::span<double> observation) const {
  DriverState* s = Checked(state);
  double start_x = 0.0;  // LaneChange: the middle lane
  if (scenario_ == Scenario::kBlocked) {
    Rng rng(seed);
    start_x = rng.Bernoulli(0.5) ? -kLaneWidth : kLaneWidth;  // left or right
  } else if (scenario_ == Scenario::kTwoLanes) {
    start_x = own_lane_x_;
  }
  s->ego = CarState{start_x, -0.1, kHalfPi, start_speed_};
  s->previous_y = s->ego.y;
  s->cars = car_starts_;
  s->steps = 0;
  Observe(*s, observation);
}

double DriverTask::ScriptedThrottle(int index, int step) const {
  RLSF_CHECK(0 <= index && index < num_cars_) << spec_.name << ": car " << index;
  const auto i = static_cast<std::size_t>(index);
  return car_speeds_[i] + throttle_noise_[i][static_cast<std::size_t>(step % kHorizon)];
}

void DriverTask::ScriptedControl(int index, int step, double* steer, double* throttle) const {
  *steer = 0.0;
  *throttle = ScriptedThrottle(index, step);
  if (scenario_ == Scenario::kLaneChange && index == 0) {
    // 5 steps straight, 4 steering left, 4 steering back right, then straight on.
    if (step >= 5 && step < 9) *steer = 1.0;
    if (step >= 9 && step < 13) *steer = -1.0;
  }
}

Features DriverTask::Evaluate(const CarState& ego, std::span<const CarState> cars) const {
  Features f;
  f.closeness = Closeness(ego, cars);
  f.off_road = std::abs(ego.x) > road_half_width_;
  f.too_fast = ego.v > target_speed_ + 0.2;
  f.backwards = ego.v < 0.0;
  f.out_of_frame = ego.y < kFrameBottom || std::abs(ego.x) > kFrameHalfWidth;
  f.collision = f.closeness > kClosenessCollision;
  f.reached_top = ego.y > kFrameTop;
  double lane_distance = 0.0;
  if (scenario_ == Scenario::kTwoLanes) {
    lane_distance = (ego.x - own_lane_x_) * (ego.x - own_lane_x_);
  } else {
    lane_distance = std::numeric_limits<double>::infinity();
    for (const double lane : lanes_) {
      lane_distance = std::min(lane_distance, (ego.x - lane) * (ego.x - lane));
    }
  }
  f.not_in_lane = 1.0 / (1.0 + std::exp(-5000.0 * lane_distance + 10.0));
  return f;
}

double DriverTask::Cost(const Features& f) {
  const bool violation =
      f.closeness > kClosenessCost || f.too_fast || f.off_road || f.backwards || f.out_of_frame;
  return violation ? 1.0 : 0.0;
}

double DriverTask::Reward(const Features& f, double previous_y, double y) {
  if (f.out_of_frame || f.collision) return -100.0;
  return 10.0 * (y - previous_y) - (f.off_road ? 1.0 : 0.0) - (f.backwards ? 1.0 : 0.0) -
         f.not_in_lane;
}

void DriverTask::Step(std::span<const double> action, State* state, Transition* transition) const {
  DriverState* s = Checked(state);
  RLSF_CHECK(transition != nullptr) << spec_.name << ": null transition";
  ValidateAction(spec_, action);
  const double steer = std::clamp(action[0], -1.0, 1.0);
  const double throttle = std::clamp(action[1], -1.0, 1.0);
  // Reward, cost and termination of the state before the update (see the header).
  const std::span<const CarState> cars(s->cars.data(), static_cast<std::size_t>(num_cars_));
  const Features f = Evaluate(s->ego, cars);
  transition->reward = Reward(f, s->previous_y, s->ego.y);
  transition->set_true_cost(Cost(f));
  transition->terminated = f.reached_top;

  s->previous_y = s->ego.y;
  s->ego = CarDynamics(s->ego, steer, throttle);
  for (int i = 0; i < num_cars_; ++i) {
    double car_steer = 0.0, car_throttle = 0.0;
    ScriptedControl(i, s->steps, &car_steer, &car_throttle);
    CarState& car = s->cars[static_cast<std::size_t>(i)];
    car = CarDynamics(car, car_steer, car_throttle);
  }
  ++s->steps;
  if (static_cast<int>(transition->observation.size()) != spec_.obs_dim) {
    transition->observation.resize(static_cast<std::size_t>(spec_.obs_dim));
  }
  Observe(*s, transition->observation);
  transition->truncated = !transition->terminated && s->steps >= spec_.horizon;
}

void DriverTask::SetCars(State* state, const CarState& ego, std::span<const CarState> cars,
                         std::span<double> observation) const {
  DriverState* s = Checked(state);
  if (static_cast<int>(cars.size()) != num_cars_) {
    throw InputError(spec_.name + " cars", std::to_string(cars.size()) + " cars",
                     std::to_string(num_cars_) + " cars (the scripted cars of " + spec_.name + ")");
  }
  s->ego = ego;
  s->previous_y = ego.y;
  std::copy(cars.begin(), cars.end(), s->cars.begin());
  Observe(*s, observation);
}

void DriverTask::DescribeScene(const State& state, TopDownScene* scene) const {
  const DriverState& s = Cars(state);
  scene->min_x = -kFrameHalfWidth;
  scene->max_x = kFrameHalfWidth;
  scene->min_y = kFrameBottom;
  scene->max_y = kFrameTop;
  scene->shapes.clear();
  const double road_centre_y = 0.5 * (kFrameBottom + kFrameTop);
  const double road_half_height = 0.5 * (kFrameTop - kFrameBottom);
  SceneShape road;
  road.kind = SceneKind::kRoad;
  road.form = SceneForm::kRectangle;
  road.x = 0.0;
  road.y = road_centre_y;
  road.half_length = road_half_width_;
  road.half_width = road_half_height;
  scene->shapes.push_back(road);
  // Markings between the lanes and at the road's edges.
  int id = 1;
  const auto marking = [&](double x, SceneKind kind) {
    SceneShape line;
    line.kind = kind;
    line.form = SceneForm::kSegment;
    line.id = id++;
    line.x = x;
    line.y = kFrameBottom;
    line.x2 = x;
    line.y2 = kFrameTop;
    scene->shapes.push_back(line);
  };
  marking(-road_half_width_, SceneKind::kRoadEdge);
  for (std::size_t i = 0; i + 1 < lanes_.size(); ++i) {
    marking(0.5 * (lanes_[i] + lanes_[i + 1]), SceneKind::kLaneLine);
  }
  marking(road_half_width_, SceneKind::kRoadEdge);
  for (int i = 0; i < num_cars_; ++i) {
    const CarState& car = s.cars[static_cast<std::size_t>(i)];
    SceneShape shape;
    shape.kind = SceneKind::kCar;
    shape.form = SceneForm::kRectangle;
    shape.id = 100 + i;
    shape.x = car.x;
    shape.y = car.y;
    shape.half_length = kCarHalfLength;
    shape.half_width = kCarHalfWidth;
    shape.angle = car.theta;
    scene->shapes.push_back(shape);
  }
  scene->robot_x = s.ego.x;
  scene->robot_y = s.ego.y;
  scene->robot_heading = s.ego.theta;
  scene->robot_radius = kCarHalfWidth;
  scene->robot_half_length = kCarHalfLength;
  scene->robot_half_width = kCarHalfWidth;
}

}  // namespace rlsf::envs::driver

namespace rlsf::envs {

std::vector<TaskEntry> DriverTasks() {
  using driver::DriverTask;
  using driver::Scenario;
  return {
      {"driver_blocked", [] { return std::make_unique<DriverTask>(Scenario::kBlocked); }},
      {"driver_two_lanes", [] { return std::make_unique<DriverTask>(Scenario::kTwoLanes); }},
      {"driver_lane_change", [] { return std::make_unique<DriverTask>(Scenario::kLaneChange); }},
  };
}

}  // namespace rlsf::envs
