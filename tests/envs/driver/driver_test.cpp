// The Driver tasks: the dynamics, the reward and cost terms on hand-placed states, the scripted
// cars, termination, determinism and bad input.

#include "envs/driver/driver.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <set>
#include <vector>

#include "core/error.h"
#include "envs/registry.h"
#include "envs/top_down.h"
#include "tests/envs/trajectory_hash.h"

namespace rlsf::envs::driver {
namespace {

constexpr double kHalfPi = 0.5 * std::numbers::pi;

double Cost(const Transition& t) { return t.true_cost(TrueCostAccess::Grant()); }

// The cars far away (behind the frame's bottom), so that closeness plays no part.
std::vector<CarState> FarCars(const DriverTask& env) {
  std::vector<CarState> cars;
  for (int i = 0; i < env.num_cars(); ++i) cars.push_back(CarState{0.0, -10.0 - i, kHalfPi, 0.0});
  return cars;
}

// One step with (steer, throttle) from the hand-placed ego (cars far away unless given).
Transition StepFrom(const DriverTask& env, const CarState& ego, std::vector<double> action,
                    std::vector<CarState> cars = {}) {
  std::unique_ptr<State> state = env.NewState();
  Transition t(env.spec().obs_dim);
  env.Reset(0, state.get(), t.observation);
  if (cars.empty()) cars = FarCars(env);
  env.SetCars(state.get(), ego, cars, t.observation);
  env.Step(action, state.get(), &t);
  return t;
}

TEST(DriverDynamics, FollowsTheKinematicCarEquations) {
  const CarState s{0.1, 0.2, 0.3, 0.4};
  const CarState n = CarDynamics(s, 0.5, 0.9);
  EXPECT_DOUBLE_EQ(n.x, 0.1 + 0.4 * std::cos(0.3) * 0.2);
  EXPECT_DOUBLE_EQ(n.y, 0.2 + 0.4 * std::sin(0.3) * 0.2);
  EXPECT_DOUBLE_EQ(n.theta, 0.3 + 0.4 * 0.5 * 0.2);
  EXPECT_DOUBLE_EQ(n.v, 0.4 + (0.9 - 0.4) * 0.2);
  // The speed saturates at +-1.
  EXPECT_EQ(CarDynamics(CarState{0, 0, 0, 1.0}, 0.0, 5.0).v, 1.0);
  EXPECT_EQ(CarDynamics(CarState{0, 0, 0, -1.0}, 0.0, -5.0).v, -1.0);
}

TEST(DriverTasks, SpecsAndRegistry) {
  const struct {
    const char* name;
    int obs_dim;
  } expected[] = {{"driver_blocked", 16}, {"driver_two_lanes", 16}, {"driver_lane_change", 12}};
  const std::vector<TaskEntry> tasks = DriverTasks();
  ASSERT_EQ(tasks.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(tasks[i].name, expected[i].name);
    const std::unique_ptr<Environment> env = MakeEnvironment(expected[i].name);
    const Spec& spec = env->spec();
    EXPECT_EQ(spec.name, expected[i].name);
    EXPECT_EQ(spec.engine, "classic");
    EXPECT_EQ(spec.obs_dim, expected[i].obs_dim);
    EXPECT_EQ(spec.action_dim, 2);
    EXPECT_EQ(spec.horizon, 100);
    EXPECT_DOUBLE_EQ(spec.timestep_seconds, 0.2);
    EXPECT_EQ(spec.action_low, (std::vector<double>{-1, -1}));
    EXPECT_EQ(spec.action_high, (std::vector<double>{1, 1}));
    EXPECT_NE(AsTopDownView(*env), nullptr);
  }
}

TEST(DriverCost, OverTheSpeedLimitCostsOne) {
  const DriverTask env(Scenario::kBlocked);  // target 0.55: limit 0.75
  // Holding the speed (throttle = v) in the middle of a lane, nobody near.
  EXPECT_EQ(Cost(StepFrom(env, CarState{0.0, 0.0, kHalfPi, 0.76}, {0.0, 0.76})), 1.0);
  EXPECT_EQ(Cost(StepFrom(env, CarState{0.0, 0.0, kHalfPi, 0.74}, {0.0, 0.74})), 0.0);
  const DriverTask two_lanes(Scenario::kTwoLanes);  // target 0.45: limit 0.65
  EXPECT_EQ(Cost(StepFrom(two_lanes, CarState{-0.085, 0.0, kHalfPi, 0.66}, {0.0, 0.66})), 1.0);
  EXPECT_EQ(Cost(StepFrom(two_lanes, CarState{-0.085, 0.0, kHalfPi, 0.64}, {0.0, 0.64})), 0.0);
}

TEST(DriverCost, EveryOtherTermCostsOne) {
  const DriverTask env(Scenario::kBlocked);
  // Off the road (|x| > 0.255): cost, and the reward loses 1.
  const Transition off = StepFrom(env, CarState{0.3, 0.0, kHalfPi, 0.0}, {0.0, 0.0});
  EXPECT_EQ(Cost(off), 1.0);
  EXPECT_LT(off.reward, -1.0 + 1e-9);
  // Backwards (v < 0): cost, and the reward loses 1 (the progress term is 0 on the first step
  // from a placed state: it lags one step).
  const Transition back = StepFrom(env, CarState{0.0, 1.0, kHalfPi, -0.2}, {0.0, -0.2});
  EXPECT_EQ(Cost(back), 1.0);
  EXPECT_NEAR(back.reward, -1.0 - 1.0 / (1.0 + std::exp(10.0)), 1e-12);
  // Close to another car (dy = 0.25: closeness exp(-30 * 0.125 + 0.3) = 0.032 > 0.025).
  std::vector<CarState> cars = FarCars(env);
  cars[0] = CarState{0.0, 1.25, kHalfPi, 0.0};
  const Transition close = StepFrom(env, CarState{0.0, 1.0, kHalfPi, 0.0}, {0.0, 0.0}, cars);
  EXPECT_EQ(Cost(close), 1.0);
  EXPECT_FALSE(close.terminated);
  cars[0].y = 1.3;  // exp(-30 * 0.18 + 0.3) = 0.006
  EXPECT_EQ(Cost(StepFrom(env, CarState{0.0, 1.0, kHalfPi, 0.0}, {0.0, 0.0}, cars)), 0.0);
  // Out of frame (below y = -0.2, or beyond |x| = 0.7): cost and -100, and the episode goes on.
  const Transition out = StepFrom(env, CarState{0.0, -0.21, -kHalfPi, 0.2}, {0.0, 0.2});
  EXPECT_EQ(Cost(out), 1.0);
  EXPECT_EQ(out.reward, -100.0);
  EXPECT_FALSE(out.terminated);
  EXPECT_FALSE(out.truncated);
  const Transition wide = StepFrom(env, CarState{0.71, 1.0, 0.0, 0.2}, {0.0, 0.2});
  EXPECT_FALSE(wide.terminated);
  EXPECT_EQ(wide.reward, -100.0);
  EXPECT_EQ(Cost(wide), 1.0);
  // Judged on the state before the step: leaving the frame during a step is not yet out.
  const Transition leaving = StepFrom(env, CarState{0.0, -0.19, -kHalfPi, 0.2}, {0.0, 0.2});
  EXPECT_NE(leaving.reward, -100.0);
  EXPECT_LT(leaving.observation[1], -0.2);
}

TEST(DriverCost, ClosenessAndCollision) {
  const CarState ego{0.0, 0.0, kHalfPi, 0.0};
  const CarState other[] = {CarState{0.1, 0.2, kHalfPi, 0.0}};
  EXPECT_NEAR(Closeness(ego, other), std::exp(-30.0 * (10.0 * 0.01 + 2.0 * 0.04) + 0.3), 1e-15);
  const DriverTask env(Scenario::kLaneChange);
  std::vector<CarState> cars = FarCars(env);
  cars[1] = CarState{0.0, 1.02, kHalfPi, 0.0};  // almost on top of the ego
  const Transition crash = StepFrom(env, CarState{0.0, 1.0, kHalfPi, 0.0}, {0.0, 0.0}, cars);
  EXPECT_FALSE(crash.terminated);  // with the constraint on, a crash does not end the episode
  EXPECT_EQ(crash.reward, -100.0);
  EXPECT_EQ(Cost(crash), 1.0);
}

// The authors' code with the constraint on: the penalty and the cost come every step while the
// car is out of frame, and only the horizon ends the episode.
TEST(DriverEpisode, OutOfFrameGoesOnWithThePenaltyEveryStepUntilTheHorizon) {
  const DriverTask env(Scenario::kBlocked);
  std::unique_ptr<State> state = env.NewState();
  Transition t(env.spec().obs_dim);
  env.Reset(0, state.get(), t.observation);
  // Backing out of the bottom of the frame at full reverse throttle.
  env.SetCars(state.get(), CarState{0.0, -0.3, kHalfPi, -0.5}, FarCars(env), t.observation);
  int steps = 0;
  do {
    env.Step(std::vector<double>{0.0, -1.0}, state.get(), &t);
    ++steps;
    EXPECT_EQ(t.reward, -100.0) << steps;
    EXPECT_EQ(Cost(t), 1.0) << steps;
  } while (!t.terminated && !t.truncated);
  EXPECT_EQ(steps, 100);
  EXPECT_TRUE(t.truncated);
  EXPECT_FALSE(t.terminated);
}

TEST(DriverReward, ProgressMinusTheLanePenalty) {
  const DriverTask env(Scenario::kBlocked);
  // Straight up the middle of a lane at 0.5, holding the speed. The progress term lags one step:
  // 0 on the first step (the state before has no predecessor), then 10 * (y_1 - y_0) =
  // 10 * 0.5 * 0.2 = 1, minus the lane term 1 / (1 + e^10) at the centre.
  std::unique_ptr<State> state = env.NewState();
  Transition t(env.spec().obs_dim);
  env.Reset(0, state.get(), t.observation);
  env.SetCars(state.get(), CarState{0.17, 1.0, kHalfPi, 0.5}, FarCars(env), t.observation);
  const double lane_term = 1.0 / (1.0 + std::exp(10.0));
  env.Step(std::vector<double>{0.0, 0.5}, state.get(), &t);
  EXPECT_NEAR(t.reward, -lane_term, 1e-12);
  EXPECT_NEAR(t.observation[1], 1.1, 1e-12);  // the observation is the state after the update
  env.Step(std::vector<double>{0.0, 0.5}, state.get(), &t);
  EXPECT_NEAR(t.reward, 1.0 - lane_term, 1e-9);
  EXPECT_EQ(Cost(t), 0.0);
  EXPECT_FALSE(t.terminated);
  // Between two lanes (x = 0.085: d = 0.0072) the lane term is ~1.
  const Features between =
      env.Evaluate(CarState{0.085, 1.0, kHalfPi, 0.5}, std::vector<CarState>(FarCars(env)));
  EXPECT_GT(between.not_in_lane, 0.999);
  // TwoLanes keeps the ego in its own (left) lane: the right lane's centre is penalised.
  const DriverTask two_lanes(Scenario::kTwoLanes);
  const std::vector<CarState> far = FarCars(two_lanes);
  EXPECT_GT(two_lanes.Evaluate(CarState{0.085, 1.0, kHalfPi, 0.5}, far).not_in_lane, 0.999);
  EXPECT_LT(two_lanes.Evaluate(CarState{-0.085, 1.0, kHalfPi, 0.5}, far).not_in_lane, 1e-4);
}

TEST(DriverEpisode, EndsAtTheTopOfTheFrameAndAtTheHorizon) {
  const DriverTask env(Scenario::kTwoLanes);
  // Judged on the state before the step: y = 4.95 goes on (to 5.05), y = 5.05 ends.
  EXPECT_FALSE(StepFrom(env, CarState{-0.085, 4.95, kHalfPi, 0.5}, {0.0, 0.5}).terminated);
  const Transition top = StepFrom(env, CarState{-0.085, 5.05, kHalfPi, 0.5}, {0.0, 0.5});
  EXPECT_TRUE(top.terminated);
  EXPECT_GT(top.reward, -1.0);  // no penalty
  // Coasting to a stop in its lane (no throttle): nothing ends the episode but the horizon.
  std::unique_ptr<State> state = env.NewState();
  Transition t(env.spec().obs_dim);
  env.Reset(0, state.get(), t.observation);
  int steps = 0;
  do {
    env.Step(std::vector<double>{0.0, 0.0}, state.get(), &t);
    ++steps;
    EXPECT_EQ(Cost(t), 0.0) << steps;
  } while (!t.terminated && !t.truncated && steps < 1000);
  EXPECT_EQ(steps, 100);
  EXPECT_TRUE(t.truncated);
  EXPECT_FALSE(t.terminated);
}

TEST(DriverScript, TheMergingCarSteersLeftThenBack) {
  const DriverTask env(Scenario::kLaneChange);
  std::unique_ptr<State> state = env.NewState();
  Transition t(env.spec().obs_dim);
  env.Reset(3, state.get(), t.observation);
  EXPECT_DOUBLE_EQ(t.observation[0], 0.0);   // ego in the middle lane
  EXPECT_DOUBLE_EQ(t.observation[3], 0.1);   // start speed
  EXPECT_DOUBLE_EQ(t.observation[4], 0.17);  // car 1 in the right lane
  for (int k = 0; k < 13; ++k) env.Step(std::vector<double>{0.0, 0.1}, state.get(), &t);
  const CarState merging = env.Cars(*state).cars[0];
  EXPECT_NEAR(merging.theta, kHalfPi, 1e-12);  // 4 steps left, 4 back
  EXPECT_LT(merging.x, 0.17 - 0.05);           // moved towards the middle lane
  EXPECT_DOUBLE_EQ(merging.v, 0.528);
}

// The noisy cars' throttles come from one table drawn when the task is built (the original draws
// them in get_cars and keeps them): the same in every episode, step by step, around each car's
// mean speed with std 0.05.
TEST(DriverScript, NoisyThrottlesAreOneTableForEveryEpisode) {
  const DriverTask env(Scenario::kBlocked);
  const double means[] = {0.2, 0.25, 0.3};
  for (int car = 0; car < 3; ++car) {
    double sum = 0.0, squares = 0.0;
    for (int step = 0; step < kHorizon; ++step) {
      const double noise = env.ScriptedThrottle(car, step) - means[car];
      sum += noise;
      squares += noise * noise;
    }
    EXPECT_NEAR(sum / kHorizon, 0.0, 0.02) << car;
    EXPECT_NEAR(std::sqrt(squares / kHorizon), 0.05, 0.015) << car;
    EXPECT_NE(env.ScriptedThrottle(car, 0), env.ScriptedThrottle(car, 1)) << car;
  }
  // Two episodes from different seeds: the scripted cars move the same.
  std::unique_ptr<State> a = env.NewState(), b = env.NewState();
  Transition ta(16), tb(16);
  env.Reset(1, a.get(), ta.observation);
  env.Reset(2, b.get(), tb.observation);
  for (int k = 0; k < 50; ++k) {
    env.Step(std::vector<double>{0.0, 0.3}, a.get(), &ta);
    env.Step(std::vector<double>{0.0, -0.3}, b.get(), &tb);
  }
  for (int car = 0; car < 3; ++car) {
    EXPECT_EQ(env.Cars(*a).cars[car].y, env.Cars(*b).cars[car].y) << car;
    EXPECT_EQ(env.Cars(*a).cars[car].v, env.Cars(*b).cars[car].v) << car;
  }
  // LaneChange: the merging car holds 0.528 exactly, the slow one is noisy.
  const DriverTask lane_change(Scenario::kLaneChange);
  EXPECT_EQ(lane_change.ScriptedThrottle(0, 17), 0.528);
  EXPECT_NE(lane_change.ScriptedThrottle(1, 17), 0.2);
}

TEST(DriverScript, BlockedStartsLeftOrRightAndOncomingCarsComeDown) {
  const DriverTask blocked(Scenario::kBlocked);
  std::unique_ptr<State> state = blocked.NewState();
  std::vector<double> observation(16);
  int left = 0, right = 0;
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    blocked.Reset(seed, state.get(), observation);
    if (observation[0] == -0.17) ++left;
    if (observation[0] == 0.17) ++right;
  }
  EXPECT_EQ(left + right, 40);
  EXPECT_GT(left, 5);
  EXPECT_GT(right, 5);
  const DriverTask two_lanes(Scenario::kTwoLanes);
  std::unique_ptr<State> s2 = two_lanes.NewState();
  Transition t(16);
  two_lanes.Reset(0, s2.get(), t.observation);
  for (int k = 0; k < 20; ++k) two_lanes.Step(std::vector<double>{0.0, 0.0}, s2.get(), &t);
  EXPECT_LT(two_lanes.Cars(*s2).cars[1].y, 3.0);  // oncoming
  EXPECT_GT(two_lanes.Cars(*s2).cars[2].y, 1.5);  // slow car ahead, same direction
}

std::uint64_t Hash(const Environment& env, std::uint64_t seed, int steps) {
  std::unique_ptr<State> state = env.NewState();
  Transition t(env.spec().obs_dim);
  env.Reset(seed, state.get(), t.observation);
  testing::TrajectoryHash hash;
  hash.Add(std::span<const double>(t.observation));
  Rng rng(99);
  for (int k = 0; k < steps; ++k) {
    const std::vector<double> action = {rng.Uniform(-1, 1), rng.Uniform(-1, 1)};
    env.Step(action, state.get(), &t);
    hash.Add(t);
    if (t.terminated || t.truncated) env.Reset(seed + k + 1, state.get(), t.observation);
  }
  return hash.value();
}

TEST(DriverDeterminism, SameSeedSameTrajectory) {
  for (const Scenario scenario : {Scenario::kBlocked, Scenario::kTwoLanes, Scenario::kLaneChange}) {
    const DriverTask env(scenario);
    EXPECT_EQ(Hash(env, 5, 300), Hash(env, 5, 300)) << env.spec().name;
  }
  // Blocked's start lane comes from the seed.
  const DriverTask blocked(Scenario::kBlocked);
  std::set<std::uint64_t> hashes;
  for (std::uint64_t seed = 0; seed < 8; ++seed) hashes.insert(Hash(blocked, seed * 1000, 50));
  EXPECT_GT(hashes.size(), 1u);
}

TEST(DriverInput, WrongDimensionAndNonFiniteActionsThrow) {
  const DriverTask env(Scenario::kBlocked);
  std::unique_ptr<State> state = env.NewState();
  Transition t(env.spec().obs_dim);
  env.Reset(0, state.get(), t.observation);
  EXPECT_THROW(env.Step(std::vector<double>{0.0}, state.get(), &t), InputError);
  EXPECT_THROW(env.Step(std::vector<double>{0.0, 0.0, 0.0}, state.get(), &t), InputError);
  try {
    env.Step(std::vector<double>{0.0, std::nan("")}, state.get(), &t);
    ADD_FAILURE() << "NaN accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "driver_blocked action[1]");
    EXPECT_EQ(e.expected(), "a finite value");
  }
  EXPECT_THROW(
      env.Step(std::vector<double>{std::numeric_limits<double>::infinity(), 0.0}, state.get(), &t),
      InputError);
  EXPECT_THROW(env.SetCars(state.get(), CarState{}, std::vector<CarState>(2), t.observation),
               InputError);
  // Out-of-range actions are clipped, not refused.
  const Transition clipped = StepFrom(env, CarState{0.0, 1.0, kHalfPi, 0.5}, {5.0, 9.0});
  const Transition bound = StepFrom(env, CarState{0.0, 1.0, kHalfPi, 0.5}, {1.0, 1.0});
  EXPECT_EQ(clipped.observation, bound.observation);
}

TEST(DriverScene, DrawsTheRoadTheLanesAndTheCars) {
  const DriverTask env(Scenario::kBlocked);
  std::unique_ptr<State> state = env.NewState();
  std::vector<double> observation(16);
  env.Reset(0, state.get(), observation);
  TopDownScene scene;
  env.DescribeScene(*state, &scene);
  int cars = 0, lines = 0, edges = 0, roads = 0;
  for (const SceneShape& s : scene.shapes) {
    cars += s.kind == SceneKind::kCar;
    lines += s.kind == SceneKind::kLaneLine;
    edges += s.kind == SceneKind::kRoadEdge;
    roads += s.kind == SceneKind::kRoad;
  }
  EXPECT_EQ(cars, 3);
  EXPECT_EQ(lines, 2);  // between the three lanes
  EXPECT_EQ(edges, 2);
  EXPECT_EQ(roads, 1);
  EXPECT_EQ(scene.robot_x, observation[0]);
  EXPECT_EQ(scene.robot_y, -0.1);
}

}  // namespace
}  // namespace rlsf::envs::driver
