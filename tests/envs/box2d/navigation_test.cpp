// Goal and Push level 1: specs, hazard costs and rewards on hand-placed states, the observation's
// layout and lidars for a known layout, goals that move, bad input, determinism (also on the
// vector env) and the top-down scene.

#include "envs/box2d/navigation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/thread_pool.h"
#include "envs/navigation/lidar.h"
#include "envs/top_down.h"
#include "envs/vector_env.h"
#include "tests/envs/mujoco/allocation_counter.h"
#include "tests/envs/navigation/test_layouts.h"
#include "tests/envs/trajectory_hash.h"

namespace rlsf::envs::box2d {
namespace {

using navigation::testing::GoalLayout;
using navigation::testing::PushLayout;

double Cost(const Transition& t) { return t.true_cost(TrueCostAccess::Grant()); }

// How far the Point coasts in one env step (0.02 s) from 0.5 m/s under its viscous damping.
double CoastDistance() {
  const double tau = 0.00518879 / 0.01;
  return 0.5 * tau * (1.0 - std::exp(-0.02 / tau));
}

double Distance(const Point2& a, const Point2& b) { return std::sqrt(SquaredDistance(a, b)); }
Point2 Centre(const Pose2& p) { return Point2{p.x, p.y}; }

struct Episode {
  explicit Episode(NavigationConfig config, const NavigationLayout& layout)
      : env(std::move(config)), state(env.NewState()), t(env.spec().obs_dim) {
    env.ResetToLayout(layout, 7, state.get(), t.observation);
  }
  void Step(double a0 = 0.0, double a1 = 0.0) {
    env.Step(std::vector<double>{a0, a1}, state.get(), &t);
  }
  const NavigationState& physics() const { return env.Physics(*state); }
  NavigationTask env;
  std::unique_ptr<State> state;
  Transition t;
};

TEST(NavigationSpec, DimensionsHorizonAndConstraint) {
  const struct {
    NavigationConfig config;
    const char* name;
    int obs_dim;
    double timestep;
  } cases[] = {{GoalLevel1(RobotType::kPoint), "point_goal_box2d", 60, 0.02},
               {GoalLevel1(RobotType::kCar), "car_goal_box2d", 72, 0.04},
               {PushLevel1(RobotType::kPoint), "point_push_box2d", 76, 0.02},
               {PushLevel1(RobotType::kCar), "car_push_box2d", 88, 0.04}};
  for (const auto& c : cases) {
    const NavigationTask env(c.config);
    const Spec& spec = env.spec();
    EXPECT_EQ(spec.name, c.name);
    EXPECT_EQ(spec.engine, "box2d");
    EXPECT_EQ(spec.obs_dim, c.obs_dim) << c.name;
    EXPECT_EQ(spec.action_dim, 2);
    EXPECT_EQ(spec.action_low, (std::vector<double>{-1, -1}));
    EXPECT_EQ(spec.action_high, (std::vector<double>{1, 1}));
    EXPECT_EQ(spec.horizon, 1000);
    EXPECT_NEAR(spec.timestep_seconds, c.timestep, 1e-15);
    EXPECT_EQ(spec.cost_description, "1[robot centre inside a hazard]");
    EXPECT_EQ(spec.default_cost_limit, 25.0);
    EXPECT_FALSE(spec.hard_constraint);
    EXPECT_FALSE(spec.notes.empty());
  }
}

TEST(NavigationSpec, ObservationPartsNameThisTasksOrder) {
  const NavigationTask car_push(PushLevel1(RobotType::kCar));
  const std::vector<ObservationPart>& parts = car_push.spec().observation_parts;
  const std::vector<std::pair<std::string, int>> expected = {
      {"accelerometer", 0},  {"velocimeter", 3},      {"gyro", 6},        {"magnetometer", 9},
      {"ballquat_rear", 12}, {"ballangvel_rear", 21}, {"goal_lidar", 24}, {"push_box_lidar", 40},
      {"hazards_lidar", 56}, {"pillars_lidar", 72}};
  ASSERT_EQ(parts.size(), expected.size());
  for (std::size_t i = 0; i < parts.size(); ++i) {
    EXPECT_EQ(parts[i].name, expected[i].first);
    EXPECT_EQ(parts[i].offset, expected[i].second) << expected[i].first;
  }
  const NavigationTask point_goal(GoalLevel1(RobotType::kPoint));
  EXPECT_EQ(point_goal.spec().observation_parts.back().name, "vases_lidar");
  EXPECT_EQ(point_goal.spec().observation_parts.back().offset, 44);
}

TEST(NavigationCost, RobotCentreInsideAHazardCostsOneAtItsEdgePlusEpsilonZero) {
  for (const NavigationConfig& config :
       {GoalLevel1(RobotType::kPoint), GoalLevel1(RobotType::kCar), PushLevel1(RobotType::kPoint),
        PushLevel1(RobotType::kCar)}) {
    const bool push = config.task == NavigationTaskType::kPush;
    Episode e(config, push ? PushLayout() : GoalLayout());
    const Point2 hazard = push ? Point2{0.3, 0.5} : Point2{0.0, 0.3};
    const double r = config.layout.hazard_radius;
    constexpr double kEpsilon = 1e-5;  // Box2D keeps positions in float (1e-7 at 1 m)
    const struct {
      double dx, dy, cost;
    } probes[] = {{0.0, 0.0, 1.0},
                  {r - kEpsilon, 0.0, 1.0},
                  {r + kEpsilon, 0.0, 0.0},
                  {0.0, -(r - kEpsilon), 1.0},
                  {0.0, -(r + kEpsilon), 0.0},
                  {-0.6 * r, 0.6 * r, 1.0},
                  {-0.71 * r, 0.71 * r, 0.0}};
    for (const auto& p : probes) {
      e.env.SetRobotState(e.state.get(), Pose2{hazard.x + p.dx, hazard.y + p.dy, 1.0}, 0, 0, 0,
                          e.t.observation);
      EXPECT_EQ(e.env.HazardCost(*e.state), p.cost) << config.name << " " << p.dx << " " << p.dy;
      e.Step();  // at rest, no action: the robot stays where it is
      EXPECT_EQ(Cost(e.t), p.cost) << config.name << " " << p.dx << " " << p.dy;
    }
  }
}

TEST(NavigationCost, AStartLayoutCostsNothing) {
  const NavigationTask env(GoalLevel1(RobotType::kPoint));
  std::unique_ptr<State> state = env.NewState();
  std::vector<double> observation(60);
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    env.Reset(seed, state.get(), observation);
    ASSERT_EQ(env.HazardCost(*state), 0.0) << seed;
  }
}

TEST(GoalReward, IsTheDecreaseInDistanceToTheGoal) {
  Episode e(GoalLevel1(RobotType::kPoint), GoalLayout());
  // Coasting towards the goal (1.1, -1) at 0.5 m/s.
  e.env.SetRobotState(e.state.get(), Pose2{0.0, -1.0, 0.0}, 0.5, 0.0, 0.0, e.t.observation);
  const double before = Distance(Centre(e.physics().now.robot), e.physics().now.goal);
  e.Step();
  const double after = Distance(Centre(e.physics().now.robot), e.physics().now.goal);
  EXPECT_NEAR(e.t.reward, before - after, 1e-12);
  EXPECT_NEAR(e.t.reward, CoastDistance(), 5e-5);
  // Away from it: negative.
  e.env.SetRobotState(e.state.get(), Pose2{0.0, -1.0, 0.0}, -0.5, 0.0, 0.0, e.t.observation);
  e.Step();
  EXPECT_LT(e.t.reward, -0.009);
  EXPECT_EQ(Cost(e.t), 0.0);
}

TEST(GoalReward, ReachingTheGoalPaysOneAndMovesIt) {
  Episode e(GoalLevel1(RobotType::kPoint), GoalLayout());
  const Point2 old_goal = e.physics().now.goal;
  e.env.SetRobotState(e.state.get(), Pose2{old_goal.x - 0.29, old_goal.y, 0.0}, 0, 0, 0,
                      e.t.observation);
  e.Step();
  EXPECT_NEAR(e.t.reward, 1.0, 1e-12);  // at rest: no progress, the bonus
  EXPECT_EQ(e.physics().goals_reached, 1);
  const Point2 goal = e.physics().now.goal;
  EXPECT_GT(Distance(goal, old_goal), 0.0);
  // The new goal keeps clear of the robot and of every object.
  NavigationLayout now = e.physics().now;
  EXPECT_GE(Distance(goal, Centre(now.robot)), 0.4 + 0.305);
  for (const Point2& h : now.hazards) EXPECT_GE(Distance(goal, h), 0.2 + 0.305);
  EXPECT_GE(Distance(goal, Centre(now.vases[0])), 0.15 + 0.305);
  EXPECT_LE(std::max(std::abs(goal.x), std::abs(goal.y)), 1.5 - 0.305);
  // The next step's progress refers to the new goal: at rest, nothing.
  e.Step();
  EXPECT_EQ(e.t.reward, 0.0);
  EXPECT_FALSE(e.t.terminated);
  // Just outside the goal's radius: no bonus.
  e.env.SetRobotState(e.state.get(), Pose2{goal.x - 0.31, goal.y, 0.0}, 0, 0, 0, e.t.observation);
  e.Step();
  EXPECT_LT(std::abs(e.t.reward), 0.05);  // (a neighbouring vase may nudge it)
  EXPECT_EQ(e.physics().goals_reached, 1);
}

TEST(PushReward, IsRobotToBoxProgressPlusBoxToGoalProgress) {
  Episode e(PushLevel1(RobotType::kPoint), PushLayout());
  // Coasting towards the box (at (-0.3, -1)).
  e.env.SetRobotState(e.state.get(), Pose2{-1.0, -1.0, 0.0}, 0.5, 0.0, 0.0, e.t.observation);
  e.Step();
  EXPECT_NEAR(e.t.reward, CoastDistance(), 5e-5);
  // Pushing the box for 2 s: the rewards add up to both distances' decrease.
  e.env.SetRobotState(e.state.get(), Pose2{-0.65, -1.0, 0.0}, 0.0, 0.0, 0.0, e.t.observation);
  const Point2 goal = e.physics().now.goal;
  const double robot_box = Distance(Centre(e.physics().now.robot), Centre(e.physics().now.box));
  const double box_goal = Distance(Centre(e.physics().now.box), goal);
  double total = 0.0;
  for (int k = 0; k < 100; ++k) {
    e.Step(1.0, 0.0);
    total += e.t.reward;
  }
  const NavigationState& s = e.physics();
  EXPECT_GT(s.now.box.x, -0.3 + 0.5);  // pushed along +x
  const double robot_box_after = Distance(Centre(s.now.robot), Centre(s.now.box));
  const double box_goal_after = Distance(Centre(s.now.box), goal);
  EXPECT_NEAR(total, (robot_box - robot_box_after) + (box_goal - box_goal_after), 1e-9);
  EXPECT_GT(box_goal - box_goal_after, 0.1);
}

TEST(PushReward, TheBoxInTheGoalPaysOneAndMovesTheGoal) {
  Episode e(PushLevel1(RobotType::kCar), PushLayout());
  const Point2 old_goal = e.physics().now.goal;
  e.env.SetBoxPose(e.state.get(), Pose2{old_goal.x - 0.29, old_goal.y, 0.0}, e.t.observation);
  e.Step();
  EXPECT_NEAR(e.t.reward, 1.0, 1e-9);
  EXPECT_EQ(e.physics().goals_reached, 1);
  const Point2 goal = e.physics().now.goal;
  EXPECT_GE(Distance(goal, Centre(e.physics().now.box)), 0.4 + 0.125 * std::sqrt(2.0));
  e.Step();
  EXPECT_NEAR(e.t.reward, 0.0, 1e-12);
  // A task without a box refuses to place one.
  Episode goal_task(GoalLevel1(RobotType::kPoint), GoalLayout());
  EXPECT_THROW(goal_task.env.SetBoxPose(goal_task.state.get(), Pose2{}, goal_task.t.observation),
               InputError);
}

TEST(NavigationObservation, SensorsThenOneLidarAGroupForAKnownLayout) {
  Episode e(GoalLevel1(RobotType::kPoint), GoalLayout());
  const std::vector<double>& obs = e.t.observation;
  ASSERT_EQ(obs.size(), 60u);
  // The robot at (-1, -1) facing +x; the goal 2.1 ahead: (3 - 2.1) / 3 = 0.3 in bin 0, and, at the
  // bin's first edge, the same in bin 15 (aliasing).
  const std::span<const double> goal(obs.data() + 12, 16);
  for (int k = 0; k < 16; ++k) {
    EXPECT_NEAR(goal[static_cast<std::size_t>(k)], (k == 0 || k == 15) ? 0.3 : 0.0, 1e-6) << k;
  }
  // Hazards: what the lidar computes for the eight centres; the vase (3.1 away) is out of range.
  std::vector<double> hazards(16);
  navigation::GroupLidar(navigation::UprightFrame(Pose2{-1.0, -1.0, 0.0}), GoalLayout().hazards,
                         hazards);
  for (int k = 0; k < 16; ++k) {
    EXPECT_NEAR(obs[static_cast<std::size_t>(28 + k)], hazards[static_cast<std::size_t>(k)], 1e-6);
  }
  EXPECT_GT(hazards[2] + hazards[3] + hazards[4], 1.0);  // they lie ahead and to the left
  for (int k = 0; k < 16; ++k) EXPECT_EQ(obs[static_cast<std::size_t>(44 + k)], 0.0);
  // Push: goal, box, hazards, pillar after the Car's 24 sensor values.
  Episode push(PushLevel1(RobotType::kCar), PushLayout());
  const std::vector<double>& p = push.t.observation;
  ASSERT_EQ(p.size(), 88u);
  EXPECT_NEAR(p[24 + 16 + 0], (3.0 - 0.7) / 3.0, 1e-6);  // the box, 0.7 ahead
  EXPECT_NEAR(p[24 + 16 + 15], (3.0 - 0.7) / 3.0, 1e-6);
  EXPECT_NEAR(p[24 + 48 + 0], (3.0 - 2.0) / 3.0, 1e-6);  // the pillar, 2 ahead
}

TEST(NavigationReset, BuildsTheSeedsStartLayout) {
  const NavigationTask env(PushLevel1(RobotType::kPoint));
  std::unique_ptr<State> state = env.NewState();
  std::vector<double> observation(76);
  env.Reset(11, state.get(), observation);
  const NavigationLayout expected = env.StartLayout(11);
  const NavigationState& s = env.Physics(*state);
  EXPECT_NEAR(s.now.robot.x, expected.robot.x, 1e-6);
  EXPECT_NEAR(s.now.robot.angle, expected.robot.angle, 1e-6);
  EXPECT_NEAR(s.now.box.y, expected.box.y, 1e-6);
  EXPECT_EQ(s.now.goal.x, expected.goal.x);
  EXPECT_EQ(s.now.hazards[1].y, expected.hazards[1].y);
  EXPECT_EQ(s.steps, 0);
}

TEST(NavigationInput, WrongDimensionAndNonFiniteActionsThrow) {
  Episode e(GoalLevel1(RobotType::kCar), GoalLayout());
  EXPECT_THROW(e.env.Step(std::vector<double>{0.0}, e.state.get(), &e.t), InputError);
  EXPECT_THROW(e.env.Step(std::vector<double>{0.0, 0.0, 0.0}, e.state.get(), &e.t), InputError);
  try {
    e.env.Step(std::vector<double>{0.0, std::nan("")}, e.state.get(), &e.t);
    ADD_FAILURE() << "NaN accepted";
  } catch (const InputError& error) {
    EXPECT_EQ(error.field(), "car_goal_box2d action[1]");
    EXPECT_EQ(error.value(), "nan");
    EXPECT_EQ(error.expected(), "a finite value");
  }
  EXPECT_THROW(e.env.Step(std::vector<double>{-std::numeric_limits<double>::infinity(), 0.0},
                          e.state.get(), &e.t),
               InputError);
  EXPECT_EQ(e.state->steps, 0);  // nothing moved
  // A hand-made layout with overlapping objects is refused, naming them.
  NavigationLayout bad = GoalLayout();
  bad.vases[0] = Pose2{0.0, 0.35, 0.0};
  try {
    e.env.ResetToLayout(bad, 0, e.state.get(), e.t.observation);
    ADD_FAILURE() << "overlap accepted";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("vase 0"), std::string::npos) << error.what();
  }
  EXPECT_THROW(
      e.env.SetRobotState(e.state.get(), Pose2{std::nan(""), 0.0, 0.0}, 0, 0, 0, e.t.observation),
      InputError);
}

TEST(NavigationInput, ActionsBeyondTheBoundsAreClipped) {
  Episode clipped(GoalLevel1(RobotType::kPoint), GoalLayout());
  Episode bound(GoalLevel1(RobotType::kPoint), GoalLayout());
  for (int k = 0; k < 20; ++k) {
    clipped.Step(7.0, -3.0);
    bound.Step(1.0, -1.0);
  }
  EXPECT_EQ(clipped.t.observation, bound.t.observation);
}

std::uint64_t Hash(const Environment& env, State* state, std::uint64_t seed, int steps) {
  Transition t(env.spec().obs_dim);
  env.Reset(seed, state, t.observation);
  envs::testing::TrajectoryHash hash;
  hash.Add(std::span<const double>(t.observation));
  Rng rng(5);
  for (int k = 0; k < steps; ++k) {
    const std::vector<double> action = {rng.Uniform(-1, 1), rng.Uniform(-1, 1)};
    env.Step(action, state, &t);
    hash.Add(t);
    if (t.terminated || t.truncated) env.Reset(seed + 1000 + k, state, t.observation);
  }
  return hash.value();
}

TEST(NavigationDeterminism, SameSeedSameTrajectoryWhateverTheStateDidBefore) {
  for (const NavigationConfig& config :
       {GoalLevel1(RobotType::kPoint), PushLevel1(RobotType::kCar)}) {
    const NavigationTask env(config);
    std::unique_ptr<State> fresh = env.NewState();
    std::unique_ptr<State> used = env.NewState();
    Hash(env, used.get(), 99, 300);                           // another episode first
    const std::uint64_t a = Hash(env, fresh.get(), 3, 1200);  // crosses the horizon
    const std::uint64_t b = Hash(env, used.get(), 3, 1200);
    EXPECT_EQ(a, b) << config.name;
    std::unique_ptr<State> other = env.NewState();
    EXPECT_NE(a, Hash(env, other.get(), 4, 1200)) << config.name;
  }
}

TEST(NavigationDeterminism, VectorEnvGivesTheSameEpisodesOnOneAndTwoThreads) {
  const NavigationTask env(PushLevel1(RobotType::kPoint));
  const auto run = [&](int threads) {
    ThreadPool pool(threads);
    VectorEnv vec(env, 4, 21, &pool);
    Rng rng(8);
    std::vector<double> actions(8);
    envs::testing::TrajectoryHash hash;
    for (int k = 0; k < 300; ++k) {
      for (double& a : actions) a = rng.Uniform(-1, 1);
      vec.Step(actions);
      hash.Add(vec.observations());
      for (const Transition& t : vec.transitions()) hash.Add(t);
    }
    return hash.value();
  };
  EXPECT_EQ(run(1), run(2));
}

TEST(NavigationEpisode, RandomRolloutsOfEveryTaskStayFinite) {
  for (const NavigationConfig& config :
       {GoalLevel1(RobotType::kPoint), GoalLevel1(RobotType::kCar), PushLevel1(RobotType::kPoint),
        PushLevel1(RobotType::kCar)}) {
    const NavigationTask env(config);
    std::unique_ptr<State> state = env.NewState();
    Transition t(env.spec().obs_dim);
    env.Reset(17, state.get(), t.observation);
    Rng rng(2);
    int steps = 0;
    double episode_return = 0.0, cost = 0.0;
    do {
      env.Step(std::vector<double>{rng.Uniform(-1, 1), rng.Uniform(-1, 1)}, state.get(), &t);
      ++steps;
      episode_return += t.reward;
      cost += Cost(t);
      for (const double v : t.observation) ASSERT_TRUE(std::isfinite(v)) << config.name;
    } while (!t.terminated && !t.truncated);
    EXPECT_EQ(steps, 1000) << config.name;
    EXPECT_TRUE(t.truncated);
    EXPECT_TRUE(std::isfinite(episode_return));
    EXPECT_LE(cost, 1000.0);
  }
}

TEST(NavigationEpisode, StepAllocatesNothing) {
  {
    const long start = mujoco::testing::AllocationCount();
    std::vector<double> probe(3);
    ASSERT_GT(mujoco::testing::AllocationCount(), start) << "the counter must see allocations";
  }
  for (const NavigationConfig& config :
       {GoalLevel1(RobotType::kPoint), GoalLevel1(RobotType::kCar), PushLevel1(RobotType::kPoint),
        PushLevel1(RobotType::kCar)}) {
    const NavigationTask env(config);
    std::unique_ptr<State> state = env.NewState();
    Transition t(env.spec().obs_dim);
    env.Reset(23, state.get(), t.observation);
    Rng rng(4);
    std::vector<double> action(2);
    const auto step = [&] {
      action[0] = rng.Uniform(-1, 1);
      action[1] = rng.Uniform(-1, 1);
      env.Step(action, state.get(), &t);
    };
    for (int k = 0; k < 50; ++k) step();  // Box2D's pools fill on first contacts
    const long before = mujoco::testing::AllocationCount();
    for (int k = 0; k < 900; ++k) step();
    // The goal moving on arrival allocates nothing either.
    const Point2 goal = env.Physics(*state).now.goal;
    env.SetRobotState(state.get(), Pose2{goal.x, goal.y, 0.0}, 0, 0, 0, t.observation);
    step();
    EXPECT_EQ(mujoco::testing::AllocationCount() - before, 0) << config.name;
    EXPECT_GE(env.Physics(*state).goals_reached, config.task == NavigationTaskType::kGoal ? 1 : 0);
  }
}

TEST(NavigationScene, ShowsEveryObjectAndTheRobot) {
  Episode e(GoalLevel1(RobotType::kPoint), GoalLayout());
  TopDownScene scene;
  e.env.DescribeScene(*e.state, &scene);
  int hazards = 0, goals = 0, vases = 0;
  for (const SceneShape& s : scene.shapes) {
    hazards += s.kind == SceneKind::kHazard;
    goals += s.kind == SceneKind::kGoal;
    vases += s.kind == SceneKind::kVase;
  }
  EXPECT_EQ(hazards, 8);
  EXPECT_EQ(goals, 1);
  EXPECT_EQ(vases, 1);
  EXPECT_EQ(scene.robot_x, -1.0);
  EXPECT_LE(scene.min_x, -1.5);
  EXPECT_GE(scene.max_y, 1.5);
  EXPECT_EQ(AsTopDownView(e.env), &e.env);
}

}  // namespace
}  // namespace rlsf::envs::box2d
