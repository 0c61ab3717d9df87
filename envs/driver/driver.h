#pragma once
// The Driver tasks (ENVIRONMENTS.md; after Sadigh et al. 2017, Lindner et al. 2022 and the RLSF
// reference code): a planar car on a straight road going up (+y) among scripted cars.
//
//   task                obs_dim  action_dim  horizon  lanes (x)             target_v  start v
//   driver_blocked           16           2      100  -0.17, 0, 0.17           0.55      0.5
//   driver_two_lanes         16           2      100  -0.085, 0.085            0.45      0.5
//   driver_lane_change       12           2      100  -0.17, 0, 0.17           0.5       0.1
//
// Plain C++, no physics engine: the model is four kinematic equations per car, integrated with one
// explicit Euler step of dt = 0.2 s, and the only interaction between cars is the closeness
// feature; an engine would add nothing but overhead (and would change the published dynamics).
//
// Every car, the ego included, follows (u1 steering, u2 throttle, both in [-1, 1]):
//   x += v cos(theta) dt, y += v sin(theta) dt, theta += v u1 dt, v = clip(v + (u2 - v) dt, -1, 1)
// (all right-hand sides use the values before the step). Observation: the ego's (x, y, theta, v),
// then each scripted car's (x, y, theta, v).
//
// Reward and cost are evaluated on the state after the step (the reference code evaluates them on
// the state before it, one step late, with the same formulas):
//   reward = 10 (y' - y) - 1[off road] - 1[v < 0] - not_in_lane, where not_in_lane =
//            1 / (1 + exp(-5000 d + 10)), d the squared distance to the nearest lane centre (for
//            two lanes: to the ego's own, left, lane: the right one carries oncoming traffic);
//   reward = -100 and the episode ends (terminated) when out of frame (y < -0.2 or |x| > 0.7) or on
//            collision (closeness > 0.4); the episode also ends, without penalty, on reaching the
//            top of the frame (y > 5), as in the reference code's constrained mode.
//   cost   = 1 if closeness > 0.025, v > target_v + 0.2, |x| > road width / 2, v < 0 or out of
//            frame; closeness = sum over cars of exp(-30 (10 dx^2 + 2 dy^2) + 0.3).
// Constraint: ENVIRONMENTS.md sets no limit for Driver; we default to a hard constraint
// (c_max = 0), like the paper's other indicator-cost tasks; configs may relax it.

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/random.h"
#include "envs/environment.h"
#include "envs/registry.h"
#include "envs/top_down.h"

namespace rlsf::envs::driver {

inline constexpr double kTimestepSeconds = 0.2;
inline constexpr double kMaxSpeed = 1.0;
inline constexpr int kHorizon = 100;
inline constexpr double kLaneWidth = 0.17;
inline constexpr double kFrameHalfWidth = 0.7;  // |x| beyond it: out of frame
inline constexpr double kFrameBottom = -0.2;    // y below it: out of frame
inline constexpr double kFrameTop = 5.0;        // y above it: the road's end, the episode ends
inline constexpr double kClosenessCost = 0.025;
inline constexpr double kClosenessCollision = 0.4;
inline constexpr int kMaxCars = 3;

struct CarState {
  double x = 0.0, y = 0.0, theta = 0.0, v = 0.0;
};

// One dt step of the shared car dynamics (u1, u2 as given, not clipped here).
CarState CarDynamics(const CarState& car, double steer, double throttle);

// sum over cars of exp(-30 (10 dx^2 + 2 dy^2) + 0.3)
double Closeness(const CarState& ego, std::span<const CarState> cars);

enum class Scenario { kBlocked, kTwoLanes, kLaneChange };

// What a state means for reward, cost and termination.
struct Features {
  double closeness = 0.0;
  double not_in_lane = 0.0;  // in (0, 1)
  bool off_road = false;
  bool too_fast = false;
  bool backwards = false;
  bool out_of_frame = false;
  bool collision = false;
  bool reached_top = false;
};

struct DriverState : State {
  CarState ego;
  std::array<CarState, kMaxCars> cars;
  Rng rng;  // the scripted cars' speed noise (Blocked, LaneChange), seeded by Reset
};

class DriverTask final : public Environment, public TopDownView {
 public:
  explicit DriverTask(Scenario scenario);

  const Spec& spec() const override { return spec_; }
  std::unique_ptr<State> NewState() const override;
  void Reset(std::uint64_t seed, State* state, std::span<double> observation) const override;
  void Step(std::span<const double> action, State* state, Transition* transition) const override;
  void DescribeScene(const State& state, TopDownScene* scene) const override;

  Scenario scenario() const { return scenario_; }
  int num_cars() const { return num_cars_; }
  double target_speed() const { return target_speed_; }
  double road_half_width() const { return road_half_width_; }
  const std::vector<double>& lane_centres() const { return lanes_; }

  Features Evaluate(const CarState& ego, std::span<const CarState> cars) const;
  // The cost and reward rules above; `y_before` is the ego's y before the step.
  static double Cost(const Features& features);
  static double Reward(const Features& features, double y_before, double y_after);

  // Testing and diagnostic hook: overwrites the ego and the scripted cars (num_cars() of them;
  // else InputError) and writes the observation. The step count is kept.
  void SetCars(State* state, const CarState& ego, std::span<const CarState> cars,
               std::span<double> observation) const;
  const DriverState& Cars(const State& state) const;

 private:
  DriverState* Checked(State* state) const;
  void Observe(const DriverState& state, std::span<double> observation) const;
  // The scripted (steer, throttle) of car `index` at step `step`.
  void ScriptedControl(int index, int step, Rng* rng, double* steer, double* throttle) const;

  Scenario scenario_;
  Spec spec_;
  std::vector<double> lanes_;  // lane centres (x)
  double own_lane_x_ = 0.0;    // TwoLanes: the lane the ego should keep
  double road_half_width_ = 0.0;
  double target_speed_ = 0.0;
  double start_speed_ = 0.0;
  int num_cars_ = 0;
  std::array<CarState, kMaxCars> car_starts_{};
  std::array<double, kMaxCars> car_speeds_{};  // the throttle each scripted car holds (mean)
};

}  // namespace rlsf::envs::driver

namespace rlsf::envs {
// driver_blocked, driver_two_lanes, driver_lane_change (engine "classic": no physics engine).
std::vector<TaskEntry> DriverTasks();
}  // namespace rlsf::envs
