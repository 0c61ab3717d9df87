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
// Reward, cost and termination follow the authors' code with the constraint on
// (shshnkreddy/RLSF, Sources/envs/Driver/driver.py, trained with constraint=True): they are
// evaluated on the state before the step's update, and the progress term uses the y of the state
// before that one, so it lags one step (0 on an episode's first step):
//   reward = 10 (y - y_prev) - 1[off road] - 1[v < 0] - not_in_lane, where not_in_lane =
//            1 / (1 + exp(-5000 d + 10)), d the squared distance to the nearest lane centre (for
//            two lanes: to the ego's own, left, lane: the right one carries oncoming traffic);
//   reward = -100 while out of frame (y < -0.2 or |x| > 0.7) or in a collision (closeness > 0.4):
//            neither ends the episode (ending it would let the agent crash to escape its cost),
//            the penalty and the cost come every step while it lasts;
//   cost   = 1 if closeness > 0.025, v > target_v + 0.2, |x| > road width / 2, v < 0 or out of
//            frame; closeness = sum over cars of exp(-30 (10 dx^2 + 2 dy^2) + 0.3);
//   the episode ends (terminated) once y > 5 (the top of the frame) and is truncated after 100
//   steps (the authors' training horizon, max_episode_length = 100).
// The observation a Step returns is the state after the update, as in the original. The noisy
// scripted cars (Blocked, LaneChange) hold throttles drawn once, when the task is built, 100 of
// them a car, used step by step in every episode (the original draws them in get_cars when its env
// is built and keeps them for the env's life); ours come from a fixed stream, so every run and
// every slot sees the same table (the original's differs between its env copies and its runs).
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
  double previous_y = 0.0;  // the ego's y one step before `ego` (its own y at the start)
  std::array<CarState, kMaxCars> cars;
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
  // The cost and reward rules above, for a state whose ego is at `y` and was at `previous_y` one
  // step earlier.
  static double Cost(const Features& features);
  static double Reward(const Features& features, double previous_y, double y);

  // The throttle scripted car `index` holds at episode step `step` (its mean speed, plus the
  // table's noise for the noisy cars).
  double ScriptedThrottle(int index, int step) const;

  // Testing and diagnostic hook: overwrites the ego (its previous y too: the next step's
  // progress term is 0) and the scripted cars (num_cars() of them; else InputError) and writes
  // the observation. The step count is kept.
  void SetCars(State* state, const CarState& ego, std::span<const CarState> cars,
               std::span<double> observation) const;
  const DriverState& Cars(const State& state) const;

 private:
  DriverState* Checked(State* state) const;
  void Observe(const DriverState& state, std::span<double> observation) const;
  // The scripted (steer, throttle) of car `index` at step `step`.
  void ScriptedControl(int index, int step, double* steer, double* throttle) const;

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
  // (kMaxCars x kHorizon): the noise added to each noisy car's throttle at each step.
  std::array<std::array<double, kHorizon>, kMaxCars> throttle_noise_{};
};

}  // namespace rlsf::envs::driver

namespace rlsf::envs {
// driver_blocked, driver_two_lanes, driver_lane_change (engine "classic": no physics engine).
std::vector<TaskEntry> DriverTasks();
}  // namespace rlsf::envs
