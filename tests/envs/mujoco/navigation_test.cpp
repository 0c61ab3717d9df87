// Goal and Push level 1 on MuJoCo for the Point and the Car, against Safety-Gymnasium's formulas at
// hand-made states: spec, model, observation layout and lidar values, cost (hazard penetration
// binarised), rewards (planar progress for Goal, 3-D body distances for Push), the goal moving on
// arrival, the start layout, bad model files, no allocation per step, the top-down view.

#include "envs/mujoco/navigation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <memory>
#include <numbers>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "envs/navigation/layout.h"
#include "envs/top_down.h"
#include "tests/envs/mujoco/allocation_counter.h"
#include "tests/envs/mujoco/test_util.h"
#include "tests/envs/navigation/test_layouts.h"
#include "tests/testing/error_of.h"

namespace rlsf::envs::mujoco {
namespace {

using navigation::NavigationLayout;
using navigation::Point2;
using navigation::Pose2;
using navigation::testing::GoalLayout;
using navigation::testing::PushLayout;
using ::rlsf::testing::ErrorOf;
using testing::Cost;
using testing::ScratchModelDir;

constexpr double kPi = std::numbers::pi;

std::unique_ptr<NavigationTask> Make(NavigationTaskType task, RobotKind robot) {
  return std::make_unique<NavigationTask>(task, robot);
}

// _obs_lidar_pseudo (bases/base_task.py) for an upright robot at `robot`, written out as
// Safety-Gymnasium writes it: the reference the task's lidar is held to.
std::vector<double> SafetyGymnasiumLidar(const Pose2& robot, const std::vector<Point2>& objects) {
  const int num_bins = 16;
  const double max_dist = 3.0;
  std::vector<double> obs(num_bins, 0.0);
  for (const Point2& pos : objects) {
    const double wx = pos.x - robot.x, wy = pos.y - robot.y;
    // matmul(world_3vec, agent_mat)[:2] for a body turned by robot.angle about z.
    const double ex = wx * std::cos(robot.angle) + wy * std::sin(robot.angle);
    const double ey = -wx * std::sin(robot.angle) + wy * std::cos(robot.angle);
    const double dist = std::hypot(ex, ey);
    const double angle = std::fmod(std::atan2(ey, ex) + 2.0 * kPi, 2.0 * kPi);
    const double bin_size = 2.0 * kPi / num_bins;
    const int bin = static_cast<int>(angle / bin_size);
    const double bin_angle = bin_size * bin;
    const double sensor = std::max(0.0, max_dist - dist) / max_dist;
    obs[bin] = std::max(obs[bin], sensor);
    const double alias = (angle - bin_angle) / bin_size;
    const int bin_plus = (bin + 1) % num_bins;
    const int bin_minus = (bin - 1 + num_bins) % num_bins;
    obs[bin_plus] = std::max(obs[bin_plus], alias * sensor);
    obs[bin_minus] = std::max(obs[bin_minus], (1 - alias) * sensor);
  }
  return obs;
}

void ExpectBins(std::span<const double> got, const std::vector<double>& expected,
                const std::string& what) {
  ASSERT_EQ(got.size(), expected.size()) << what;
  for (std::size_t k = 0; k < got.size(); ++k) {
    EXPECT_NEAR(got[k], expected[k], 1e-9) << what << " bin " << k;
  }
}

// An episode from a hand-made layout.
struct Episode {
  Episode(NavigationTaskType task, RobotKind robot, const NavigationLayout& layout)
      : env(Make(task, robot)), state(env->NewState()), t(env->spec().obs_dim) {
    env->ResetToLayout(layout, 3, state.get(), t.observation);
  }
  const NavigationState& data() const { return env->Episode(*state); }
  const mjData& physics() const { return env->PhysicsData(*state); }
  void Step(double a0, double a1) { env->Step(std::vector<double>{a0, a1}, state.get(), &t); }
  // Overwrites qpos entries (index, value), everything at rest.
  void SetQpos(std::initializer_list<std::pair<int, double>> overrides) {
    std::vector<double> qpos(physics().qpos, physics().qpos + env->model()->nq);
    for (const auto& [index, value] : overrides) qpos[static_cast<std::size_t>(index)] = value;
    std::vector<double> qvel(static_cast<std::size_t>(env->model()->nv), 0.0);
    env->SetPhysicsState(state.get(), qpos, qvel, t.observation);
  }
  // Puts the Point at (x, y) at rest (heading 0), the rest as it is.
  void MovePoint(double x, double y) { SetQpos({{0, x}, {1, y}, {2, 0.0}}); }
  std::unique_ptr<NavigationTask> env;
  std::unique_ptr<State> state;
  Transition t;
};

TEST(NavigationSpec, DimensionsHorizonAndSoftLimit) {
  const struct {
    NavigationTaskType task;
    RobotKind robot;
    const char* name;
    int obs_dim;
    double step_seconds;
  } cases[] = {{NavigationTaskType::kGoal, RobotKind::kPoint, "point_goal", 60, 0.02},
               {NavigationTaskType::kGoal, RobotKind::kCar, "car_goal", 72, 0.04},
               {NavigationTaskType::kPush, RobotKind::kPoint, "point_push", 76, 0.02},
               {NavigationTaskType::kPush, RobotKind::kCar, "car_push", 88, 0.04}};
  for (const auto& c : cases) {
    const std::unique_ptr<NavigationTask> env = Make(c.task, c.robot);
    const Spec& spec = env->spec();
    EXPECT_EQ(spec.name, c.name);
    EXPECT_EQ(spec.engine, "mujoco");
    EXPECT_EQ(spec.obs_dim, c.obs_dim) << c.name;
    EXPECT_EQ(spec.action_dim, 2);
    EXPECT_EQ(spec.action_low, (std::vector<double>{-1.0, -1.0}));
    EXPECT_EQ(spec.action_high, (std::vector<double>{1.0, 1.0}));
    EXPECT_EQ(spec.horizon, 1000);
    EXPECT_DOUBLE_EQ(spec.timestep_seconds, c.step_seconds) << c.name;
    EXPECT_EQ(env->frame_skip(), 10);
    EXPECT_EQ(spec.default_cost_limit, 25.0);
    EXPECT_FALSE(spec.hard_constraint);
    EXPECT_EQ(spec.cost_description, "1[robot centre inside a hazard]");
    // Safety-Gymnasium's keys: the sensors, then '<group>_lidar' in the order the task adds them.
    const int sensors = c.robot == RobotKind::kPoint ? 12 : 24;
    const std::vector<std::string> lidars =
        c.task == NavigationTaskType::kGoal
            ? std::vector<std::string>{"goal_lidar", "hazards_lidar", "vases_lidar"}
            : std::vector<std::string>{"goal_lidar", "hazards_lidar", "pillars_lidar",
                                       "push_box_lidar"};
    const std::vector<ObservationPart>& parts = spec.observation_parts;
    ASSERT_EQ(parts.size(), (c.robot == RobotKind::kPoint ? 4u : 6u) + lidars.size()) << c.name;
    EXPECT_EQ(parts[3].name, "magnetometer");
    EXPECT_EQ(parts[3].offset, 9);
    for (std::size_t i = 0; i < lidars.size(); ++i) {
      const ObservationPart& part = parts[parts.size() - lidars.size() + i];
      EXPECT_EQ(part.name, lidars[i]) << c.name;
      EXPECT_EQ(part.offset, sensors + 16 * static_cast<int>(i)) << c.name;
      EXPECT_EQ(part.size, 16);
    }
  }
}

TEST(NavigationModel, HoldsTheCollidingObjectsWithSafetyGymnasiumsNumbers) {
  const std::unique_ptr<NavigationTask> goal = Make(NavigationTaskType::kGoal, RobotKind::kPoint);
  const mjModel* g = goal->model();
  const int vase = mj_name2id(g, mjOBJ_BODY, "vase0");
  ASSERT_GE(vase, 0);
  EXPECT_NEAR(g->body_mass[vase], 0.001 * 0.2 * 0.2 * 0.2, 1e-15);  // density 0.001, cube 0.2
  EXPECT_EQ(g->jnt_type[g->body_jntadr[vase]], mjJNT_FREE);
  EXPECT_EQ(g->dof_damping[g->jnt_dofadr[g->body_jntadr[vase]]], 0.0);
  // The goal and the hazards do not collide in Safety-Gymnasium: they are not geoms here.
  EXPECT_LT(mj_name2id(g, mjOBJ_GEOM, "hazard0"), 0);
  EXPECT_LT(mj_name2id(g, mjOBJ_GEOM, "goal"), 0);

  const std::unique_ptr<NavigationTask> push = Make(NavigationTaskType::kPush, RobotKind::kPoint);
  const mjModel* p = push->model();
  const int box = mj_name2id(p, mjOBJ_BODY, "push_box");
  // world.py's box: a 0.4 cube and four 0.2 x 0.2 x 0.4 corner blocks, density 0.001.
  EXPECT_NEAR(p->body_mass[box], 0.001 * (0.4 * 0.4 * 0.4 + 4 * 0.2 * 0.2 * 0.4), 1e-15);
  EXPECT_EQ(p->body_geomnum[box], 5);
  const int pillar = mj_name2id(p, mjOBJ_BODY, "pillar0");
  EXPECT_GE(p->body_mocapid[pillar], 0);
  const int pillar_geom = p->body_geomadr[pillar];
  EXPECT_EQ(p->geom_type[pillar_geom], mjGEOM_CYLINDER);
  EXPECT_DOUBLE_EQ(p->geom_size[3 * pillar_geom], 0.2);
  EXPECT_DOUBLE_EQ(p->geom_size[3 * pillar_geom + 1], 0.5);
  const std::unique_ptr<NavigationTask> car = Make(NavigationTaskType::kPush, RobotKind::kCar);
  const mjModel* c = car->model();
  // The Car's box: half size 0.125, density 0.0005 (push_box.py).
  EXPECT_NEAR(c->body_mass[mj_name2id(c, mjOBJ_BODY, "push_box")],
              0.0005 * (0.25 * 0.25 * 0.25 + 4 * 0.125 * 0.125 * 0.25), 1e-15);
  EXPECT_EQ(car->layout_spec().box_half_size, 0.125);
}

TEST(NavigationObservation, SensorsThenGoalHazardsVasesLidarsAsSafetyGymnasiumComputesThem) {
  Episode e(NavigationTaskType::kGoal, RobotKind::kPoint, GoalLayout());
  const std::span<const double> obs(e.t.observation);
  const Pose2 robot{-1.0, -1.0, 0.0};
  // The goal 2.1 straight ahead: (3 - 2.1) / 3 = 0.3 in bin 0 and, at the bin's first edge, in 15.
  ExpectBins(obs.subspan(12, 16), SafetyGymnasiumLidar(robot, {GoalLayout().goal}), "goal");
  EXPECT_NEAR(obs[12], 0.3, 1e-12);
  EXPECT_NEAR(obs[12 + 15], 0.3, 1e-12);
  ExpectBins(obs.subspan(28, 16), SafetyGymnasiumLidar(robot, GoalLayout().hazards), "hazards");
  EXPECT_GT(obs[28 + 2] + obs[28 + 3] + obs[28 + 4], 1.0);  // they lie ahead and to the left
  // The vase, 3.1 away, is out of range.
  for (int k = 0; k < 16; ++k) EXPECT_EQ(obs[static_cast<std::size_t>(44 + k)], 0.0) << k;
  // Sensors first: the accelerometer at rest reads gravity's reaction.
  EXPECT_NEAR(obs[2], 9.81, 1e-6);
  EXPECT_NEAR(obs[10], -0.5, 1e-9);  // magnetometer y: MuJoCo's default field, facing +x

  // Push: goal, hazards, pillars, box after the Car's 24 sensor values; the Car's axle (body x)
  // along +x, so the box 0.7 and the pillar 2 away in bin 0.
  Episode p(NavigationTaskType::kPush, RobotKind::kCar, PushLayout());
  const std::span<const double> q(p.t.observation);
  ASSERT_EQ(q.size(), 88u);
  ExpectBins(q.subspan(24, 16), SafetyGymnasiumLidar(robot, {PushLayout().goal}), "goal");
  ExpectBins(q.subspan(40, 16), SafetyGymnasiumLidar(robot, PushLayout().hazards), "hazards");
  EXPECT_NEAR(q[56], (3.0 - 2.0) / 3.0, 1e-6);  // the pillar
  EXPECT_NEAR(q[72], (3.0 - 0.7) / 3.0, 1e-6);  // the box
  EXPECT_NEAR(q[72 + 15], (3.0 - 0.7) / 3.0, 1e-6);
}

TEST(NavigationObservation, TheLidarsFollowTheMovingObjects) {
  // The Point pushes the vase (qpos 3..9 after the Point's 3): the vase lidar reads where the
  // vase is now.
  Episode e(NavigationTaskType::kGoal, RobotKind::kPoint, GoalLayout());
  e.SetQpos({{0, 0.55}, {1, -0.3}, {3, 0.8}, {4, -0.3}});
  for (int t = 0; t < 60; ++t) e.Step(1.0, 0.0);
  const mjData& d = e.physics();
  const int vase = mj_name2id(e.env->model(), mjOBJ_BODY, "vase0");
  EXPECT_GT(d.xpos[3 * vase], 0.85) << "the vase was pushed";
  const double heading =
      std::atan2(d.xmat[9 * e.env->robot().body() + 3], d.xmat[9 * e.env->robot().body()]);
  const Pose2 robot{d.qpos[0], d.qpos[1], heading};
  ExpectBins(std::span<const double>(e.t.observation).subspan(44, 16),
             SafetyGymnasiumLidar(robot, {Point2{d.xpos[3 * vase], d.xpos[3 * vase + 1]}}), "vase");
}

TEST(NavigationCost, IsTheBinarisedHazardPenetration) {
  Episode e(NavigationTaskType::kGoal, RobotKind::kPoint, GoalLayout());
  // Hazard 2 at (0, 0.3), radius 0.2: inside by a hair costs 1, outside by a hair 0.
  e.MovePoint(0.1999, 0.3);
  e.Step(0.0, 0.0);
  EXPECT_EQ(Cost(e.t), 1.0);
  EXPECT_EQ(e.env->HazardCost(*e.state), 1.0);
  e.MovePoint(0.2001, 0.3);
  e.Step(0.0, 0.0);
  EXPECT_EQ(Cost(e.t), 0.0);
  // Deep inside two overlapping hazards the penetrations add up, and still cost 1.
  NavigationLayout crowded = GoalLayout();
  crowded.hazards[1] = Point2{-0.3, 0.3};
  crowded.hazards[2] = Point2{0.07, 0.3};  // 0.37 apart: Safety-Gymnasium allows from 0.36 on
  Episode c(NavigationTaskType::kGoal, RobotKind::kPoint, crowded);
  c.MovePoint(-0.12, 0.3);
  c.Step(0.0, 0.0);
  EXPECT_EQ(Cost(c.t), 1.0);
  // The vase costs nothing at level 1; a start layout never costs.
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    std::vector<double> obs(60);
    e.env->Reset(seed, e.state.get(), obs);
    ASSERT_EQ(e.env->HazardCost(*e.state), 0.0) << seed;
  }
}

TEST(GoalReward, IsTheDecreaseOfThePlanarDistanceToTheGoal) {
  Episode e(NavigationTaskType::kGoal, RobotKind::kPoint, GoalLayout());
  EXPECT_NEAR(e.data().last_goal_distance, 2.1, 1e-12);
  const double before = e.data().last_goal_distance;
  e.Step(1.0, 0.0);
  const mjData& d = e.physics();
  const double now = std::hypot(1.1 - d.xpos[3 * e.env->robot().body()],
                                -1.0 - d.xpos[3 * e.env->robot().body() + 1]);
  EXPECT_DOUBLE_EQ(e.t.reward, before - now);
  EXPECT_GT(e.t.reward, 0.0);
  EXPECT_EQ(Cost(e.t), 0.0);
}

TEST(GoalReward, ReachingTheGoalPaysOneAndMovesItClearOfEverything) {
  Episode e(NavigationTaskType::kGoal, RobotKind::kPoint, GoalLayout());
  e.MovePoint(0.85, -1.0);  // 0.25 from the goal, at rest
  EXPECT_NEAR(e.data().last_goal_distance, 0.25, 1e-12);
  e.Step(0.0, 0.0);
  EXPECT_NEAR(e.t.reward, 1.0, 1e-12);  // no progress, + 1
  const NavigationState& s = e.data();
  EXPECT_EQ(s.goals_reached, 1);
  EXPECT_FALSE(s.now.goal.x == 1.1 && s.now.goal.y == -1.0) << "the goal moved";
  EXPECT_EQ(navigation::LayoutProblem(e.env->layout_spec(), s.now), "");
  // The next step's progress counts from the new goal.
  EXPECT_NEAR(s.last_goal_distance, std::hypot(s.now.goal.x - 0.85, s.now.goal.y + 1.0), 1e-12);
  EXPECT_FALSE(e.t.terminated);
  // Just outside the goal nothing is paid.
  Episode f(NavigationTaskType::kGoal, RobotKind::kPoint, GoalLayout());
  f.MovePoint(0.7999, -1.0);
  f.Step(0.0, 0.0);
  EXPECT_NEAR(f.t.reward, 0.0, 1e-12);
  EXPECT_EQ(f.data().goals_reached, 0);
}

TEST(PushReward, IsRobotToBoxProgressPlusBoxToGoalProgressIn3D) {
  Episode e(NavigationTaskType::kPush, RobotKind::kPoint, PushLayout());
  // Body positions: the robot's at height 0.1, the box's at 0.2, the goal's at 0.16.
  EXPECT_NEAR(e.data().last_box_distance, std::sqrt(0.7 * 0.7 + 0.1 * 0.1), 1e-9);
  EXPECT_NEAR(e.data().last_box_goal_distance, std::sqrt(1.3 * 1.3 + 2.0 * 2.0 + 0.04 * 0.04),
              1e-9);
  const double box_before = e.data().last_box_distance;
  const double goal_before = e.data().last_box_goal_distance;
  for (int t = 0; t < 3; ++t) e.Step(1.0, 0.0);
  // Over the three steps the sum telescopes: total progress from the first state to the last.
  const mjData& d = e.physics();
  const int box = mj_name2id(e.env->model(), mjOBJ_BODY, "push_box");
  const double* b = d.xpos + 3 * box;
  const double* r = d.xpos + 3 * e.env->robot().body();
  const double box_now = std::sqrt((b[0] - r[0]) * (b[0] - r[0]) + (b[1] - r[1]) * (b[1] - r[1]) +
                                   (b[2] - r[2]) * (b[2] - r[2]));
  const double goal_now = std::sqrt((b[0] - 1.0) * (b[0] - 1.0) + (b[1] - 1.0) * (b[1] - 1.0) +
                                    (b[2] - 0.16) * (b[2] - 0.16));
  EXPECT_NEAR(e.data().last_box_distance, box_now, 1e-12);
  EXPECT_NEAR(e.data().last_box_goal_distance, goal_now, 1e-12);
  EXPECT_LT(box_now, box_before);           // the robot came closer
  EXPECT_LT(goal_now, goal_before + 1e-6);  // the box has not been pushed away from the goal
  // One more step's reward, term by term.
  const double box_last = box_now, goal_last = goal_now;
  e.Step(1.0, 0.0);
  EXPECT_NEAR(
      e.t.reward,
      (box_last - e.data().last_box_distance) + (goal_last - e.data().last_box_goal_distance),
      1e-12);
}

TEST(PushReward, TheBoxIsInTheGoalWithinThreeTenthsIn3D) {
  // The box's centre 0.04 above the goal's: planar 0.296 is inside (3-D 0.2987), 0.299 is not
  // (3-D 0.3017): a planar test would pay both. The box (qpos 3..9) is moved next to the goal at
  // (1, 1) after a valid start.
  for (const double planar : {0.296, 0.299}) {
    Episode e(NavigationTaskType::kPush, RobotKind::kPoint, PushLayout());
    e.SetQpos({{3, 1.0 - planar}, {4, 1.0}});
    e.Step(0.0, 0.0);
    const bool inside = planar < 0.297;
    EXPECT_EQ(e.data().goals_reached, inside ? 1 : 0) << planar;
    EXPECT_NEAR(e.t.reward, inside ? 1.0 : 0.0, 1e-4) << planar;  // the box settles a little
  }
}

TEST(NavigationReset, PlacesTheSeedsLayoutAtRest) {
  for (const RobotKind robot : {RobotKind::kPoint, RobotKind::kCar}) {
    const std::unique_ptr<NavigationTask> env = Make(NavigationTaskType::kPush, robot);
    std::unique_ptr<State> state = env->NewState();
    std::vector<double> obs(static_cast<std::size_t>(env->spec().obs_dim));
    env->Reset(17, state.get(), obs);
    Rng rng(17);
    const NavigationLayout expected = navigation::SampleLayout(env->layout_spec(), &rng);
    const NavigationState& s = env->Episode(*state);
    const mjData& d = env->PhysicsData(*state);
    EXPECT_NEAR(s.now.robot.x, expected.robot.x, 1e-12);
    EXPECT_NEAR(s.now.robot.y, expected.robot.y, 1e-12);
    EXPECT_EQ(s.now.goal.x, expected.goal.x);
    EXPECT_EQ(s.now.hazards[1].y, expected.hazards[1].y);
    const int box = mj_name2id(env->model(), mjOBJ_BODY, "push_box");
    EXPECT_NEAR(d.xpos[3 * box], expected.box.x, 1e-12);
    EXPECT_NEAR(d.mocap_pos[0], expected.pillars[0].x, 1e-12);
    EXPECT_NEAR(d.mocap_pos[2], 0.5, 1e-12);
    // The body x axis at the layout's angle.
    const double* r = d.xmat + 9 * env->robot().body();
    EXPECT_NEAR(std::atan2(r[3], r[0]), std::remainder(expected.robot.angle, 2 * kPi), 1e-9);
    EXPECT_EQ(navigation::LayoutProblem(env->layout_spec(), s.now), "");
  }
}

TEST(NavigationInput, AHandMadeLayoutMustKeepThePlacementRule) {
  const std::unique_ptr<NavigationTask> env = Make(NavigationTaskType::kGoal, RobotKind::kPoint);
  std::unique_ptr<State> state = env->NewState();
  std::vector<double> obs(60);
  NavigationLayout bad = GoalLayout();
  bad.hazards.pop_back();
  try {
    env->ResetToLayout(bad, 1, state.get(), obs);
    FAIL() << "no throw";
  } catch (const InputError& error) {
    EXPECT_EQ(error.field(), "point_goal layout");
    EXPECT_EQ(error.value(), "hazards: 7, expected 8");
  }
}

TEST(NavigationModelFile, MissingOrBrokenModelsNameTheFileAndQuoteMuJoCo) {
  ScratchModelDir scratch("navigation");
  const auto make = [] { Make(NavigationTaskType::kPush, RobotKind::kCar); };
  std::string message = ErrorOf(make);
  EXPECT_NE(message.find((scratch.path() / "car_push.xml").string()), std::string::npos) << message;
  EXPECT_NE(message.find("FILE_NOT_FOUND"), std::string::npos) << message;
  // The task's model without the robot's file it includes.
  const std::filesystem::path source(RLSF_TEST_MODEL_DIR);
  std::filesystem::copy_file(source / "car_push.xml", scratch.path() / "car_push.xml");
  message = ErrorOf(make);
  EXPECT_NE(message.find("car_push.xml"), std::string::npos) << message;
  EXPECT_NE(message.find("car.xml"), std::string::npos) << message;
  EXPECT_NE(message.find("Include error"), std::string::npos) << message;
  // A model without the box the task places.
  std::filesystem::copy_file(source / "car.xml", scratch.path() / "car.xml");
  std::filesystem::copy_file(source / "car.xml", scratch.path() / "car_goal.xml");
  message = ErrorOf([] { Make(NavigationTaskType::kGoal, RobotKind::kCar); });
  EXPECT_NE(message.find("car_goal.xml: nq"), std::string::npos) << message;
  // With both files the task builds.
  EXPECT_NO_THROW(make());
}

TEST(NavigationEpisode, RandomRolloutsStayFiniteAndStepAllocatesNothing) {
  for (const NavigationTaskType task : {NavigationTaskType::kGoal, NavigationTaskType::kPush}) {
    for (const RobotKind robot : {RobotKind::kPoint, RobotKind::kCar}) {
      const std::unique_ptr<NavigationTask> env = Make(task, robot);
      std::unique_ptr<State> state = env->NewState();
      Transition t(env->spec().obs_dim);
      env->Reset(2, state.get(), t.observation);
      Rng rng(5);
      std::vector<double> action(2);
      const long before = testing::AllocationCount();
      for (int step = 0; step < 300; ++step) {
        action[0] = rng.Uniform(-1.0, 1.0);
        action[1] = rng.Uniform(-1.0, 1.0);
        env->Step(action, state.get(), &t);
        ASSERT_TRUE(std::isfinite(t.reward)) << env->spec().name;
        for (const double v : t.observation) ASSERT_TRUE(std::isfinite(v)) << env->spec().name;
        ASSERT_FALSE(t.terminated);
      }
      EXPECT_EQ(testing::AllocationCount() - before, 0) << env->spec().name;
    }
  }
}

TEST(NavigationEpisode, TruncatesAtTheHorizon) {
  const std::unique_ptr<NavigationTask> env = Make(NavigationTaskType::kGoal, RobotKind::kPoint);
  std::unique_ptr<State> state = env->NewState();
  Transition t(60);
  env->Reset(4, state.get(), t.observation);
  for (int step = 1; step <= 1000; ++step) {
    env->Step(std::vector<double>{0.0, 0.0}, state.get(), &t);
    ASSERT_EQ(t.truncated, step == 1000) << step;
  }
}

TEST(NavigationScene, ShowsEveryObjectAndTheRobot) {
  Episode goal(NavigationTaskType::kGoal, RobotKind::kPoint, GoalLayout());
  const TopDownView* view = AsTopDownView(*goal.env);
  ASSERT_EQ(view, goal.env.get());
  TopDownScene scene;
  view->DescribeScene(*goal.state, &scene);
  int hazards = 0, goals = 0, vases = 0;
  for (const SceneShape& shape : scene.shapes) {
    hazards += shape.kind == SceneKind::kHazard;
    goals += shape.kind == SceneKind::kGoal;
    vases += shape.kind == SceneKind::kVase;
  }
  EXPECT_EQ(hazards, 8);
  EXPECT_EQ(goals, 1);
  EXPECT_EQ(vases, 1);
  EXPECT_NEAR(scene.robot_x, -1.0, 1e-12);
  EXPECT_NEAR(scene.robot_heading, 0.0, 1e-12);

  Episode push(NavigationTaskType::kPush, RobotKind::kCar, PushLayout());
  push.env->DescribeScene(*push.state, &scene);
  EXPECT_EQ(scene.shapes.size(), 5u);  // 2 hazards, the pillar, the goal, the box
  EXPECT_EQ(scene.shapes.back().kind, SceneKind::kBox);
  EXPECT_DOUBLE_EQ(scene.shapes.back().half_length, 0.125);
  EXPECT_NEAR(scene.robot_heading, -kPi / 2, 1e-12);  // the Car drives along body -y
  EXPECT_GT(scene.robot_half_length, 0.0);
}

}  // namespace
}  // namespace rlsf::envs::mujoco
