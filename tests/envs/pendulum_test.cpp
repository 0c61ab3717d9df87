#include "envs/classic/pendulum.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "core/error.h"
#include "tests/envs/trajectory_hash.h"

namespace rlsf::envs {
namespace {

constexpr double kPi = std::numbers::pi;
const TrueCostAccess kCostAccess = TrueCostAccess::Grant();

// One step from a hand-placed state.
Transition StepFrom(const Pendulum& env, double theta, double theta_dot, double torque,
                    PendulumState* state) {
  state->theta = theta;
  state->theta_dot = theta_dot;
  state->steps = 0;
  Transition t(3);
  const double action[] = {torque};
  env.Step(action, state, &t);
  return t;
}

TEST(PendulumTest, SpecIsGymnasiumsPendulumV1) {
  const Pendulum env(false);
  const Spec& spec = env.spec();
  EXPECT_EQ(spec.name, "pendulum");
  EXPECT_EQ(spec.engine, "classic");
  EXPECT_EQ(spec.obs_dim, 3);
  EXPECT_EQ(spec.action_dim, 1);
  EXPECT_EQ(spec.action_low, std::vector<double>{-2.0});
  EXPECT_EQ(spec.action_high, std::vector<double>{2.0});
  EXPECT_EQ(spec.horizon, 200);
  EXPECT_DOUBLE_EQ(spec.timestep_seconds, 0.05);
}

TEST(PendulumTest, OneStepMatchesAHandComputation) {
  // th = 1, th' = 0.5, u = 1.5:
  //   th'+ = 0.5 + (15 sin 1 + 3 * 1.5) * 0.05 = 0.5 + (12.622064772 + 4.5) * 0.05 = 1.356103239
  //   th+  = 1 + 1.356103239 * 0.05 = 1.067805162
  //   r    = -(1^2 + 0.1 * 0.5^2 + 0.001 * 1.5^2) = -1.02725   (on the state before the step)
  const Pendulum env(false);
  PendulumState state;
  const Transition t = StepFrom(env, 1.0, 0.5, 1.5, &state);
  EXPECT_NEAR(state.theta_dot, 1.356103239, 1e-9);
  EXPECT_NEAR(state.theta, 1.067805162, 1e-9);
  EXPECT_NEAR(t.reward, -1.02725, 1e-12);
  EXPECT_NEAR(t.observation[0], std::cos(1.067805162), 1e-9);
  EXPECT_NEAR(t.observation[1], std::sin(1.067805162), 1e-9);
  EXPECT_NEAR(t.observation[2], 1.356103239, 1e-9);
  EXPECT_EQ(state.steps, 1);
  EXPECT_EQ(t.true_cost(kCostAccess), 0.0);
}

TEST(PendulumTest, TorqueIsClippedToTwoAndTheRewardUsesTheClippedTorque) {
  const Pendulum env(false);
  PendulumState clipped, at_bound;
  const Transition big = StepFrom(env, 0.3, -0.2, 5.0, &clipped);
  const Transition two = StepFrom(env, 0.3, -0.2, 2.0, &at_bound);
  EXPECT_EQ(clipped.theta_dot, at_bound.theta_dot);
  EXPECT_EQ(big.reward, two.reward);
  EXPECT_NEAR(two.reward, -(0.09 + 0.1 * 0.04 + 0.004), 1e-12);
  PendulumState low;
  StepFrom(env, 0.3, -0.2, -7.0, &low);
  EXPECT_NEAR(low.theta_dot, -0.2 + (15.0 * std::sin(0.3) - 6.0) * 0.05, 1e-12);
}

TEST(PendulumTest, SpeedIsClippedAtEightBeforeTheAngleMoves) {
  // th = pi/2, th' = 7.9, u = 2: 7.9 + (15 + 6) * 0.05 = 8.95 -> 8; th+ = pi/2 + 8 * 0.05.
  const Pendulum env(false);
  PendulumState state;
  StepFrom(env, kPi / 2, 7.9, 2.0, &state);
  EXPECT_EQ(state.theta_dot, 8.0);
  EXPECT_NEAR(state.theta, kPi / 2 + 0.4, 1e-12);
  StepFrom(env, -kPi / 2, -7.9, -2.0, &state);
  EXPECT_EQ(state.theta_dot, -8.0);
}

TEST(PendulumTest, RewardOnHandPlacedStates) {
  const Pendulum env(false);
  PendulumState state;
  EXPECT_EQ(StepFrom(env, 0.0, 0.0, 0.0, &state).reward, 0.0);                  // upright at rest
  EXPECT_NEAR(StepFrom(env, kPi, 0.0, 0.0, &state).reward, -kPi * kPi, 1e-12);  // hanging
  // The angle is wrapped before squaring: 2 pi + 0.2 is 0.2 from upright.
  EXPECT_NEAR(StepFrom(env, 2 * kPi + 0.2, 0.0, 0.0, &state).reward, -0.04, 1e-12);
  EXPECT_NEAR(StepFrom(env, -0.5, 2.0, -1.0, &state).reward, -(0.25 + 0.4 + 0.001), 1e-12);
}

TEST(PendulumTest, AngleNormalizeFollowsPythonsModulo) {
  EXPECT_NEAR(AngleNormalize(0.3), 0.3, 1e-15);
  EXPECT_NEAR(AngleNormalize(kPi), -kPi, 1e-15);  // [-pi, pi): pi maps to -pi
  EXPECT_NEAR(AngleNormalize(-kPi), -kPi, 1e-15);
  EXPECT_NEAR(AngleNormalize(1.5 * kPi), -0.5 * kPi, 1e-12);
  EXPECT_NEAR(AngleNormalize(-1.5 * kPi), 0.5 * kPi, 1e-12);
  EXPECT_NEAR(AngleNormalize(7 * kPi + 0.1), -kPi + 0.1, 1e-12);
}

TEST(PendulumTest, ResetDrawsGymnasiumsStartDistributionFromTheSeed) {
  const Pendulum env(false);
  auto state = env.NewState();
  auto* s = static_cast<PendulumState*>(state.get());
  std::vector<double> observation(3);
  double min_theta = 10, max_theta = -10, min_speed = 10, max_speed = -10;
  for (std::uint64_t seed = 0; seed < 2000; ++seed) {
    env.Reset(seed, state.get(), observation);
    ASSERT_GE(s->theta, -kPi);
    ASSERT_LT(s->theta, kPi);
    ASSERT_GE(s->theta_dot, -1.0);
    ASSERT_LT(s->theta_dot, 1.0);
    EXPECT_EQ(s->steps, 0);
    EXPECT_EQ(observation,
              (std::vector<double>{std::cos(s->theta), std::sin(s->theta), s->theta_dot}));
    min_theta = std::min(min_theta, s->theta);
    max_theta = std::max(max_theta, s->theta);
    min_speed = std::min(min_speed, s->theta_dot);
    max_speed = std::max(max_speed, s->theta_dot);
  }
  EXPECT_LT(min_theta, -3.0);
  EXPECT_GT(max_theta, 3.0);
  EXPECT_LT(min_speed, -0.98);
  EXPECT_GT(max_speed, 0.98);
  env.Reset(7, state.get(), observation);
  const double theta_7 = s->theta;
  env.Reset(8, state.get(), observation);
  EXPECT_NE(s->theta, theta_7);
  env.Reset(7, state.get(), observation);
  EXPECT_EQ(s->theta, theta_7);
}

TEST(PendulumTest, TruncatesAtTheHorizonAndNeverTerminates) {
  const Pendulum env(false);
  auto state = env.NewState();
  Transition t(3);
  env.Reset(3, state.get(), t.observation);
  const double action[] = {0.7};
  for (int step = 1; step <= 200; ++step) {
    env.Step(action, state.get(), &t);
    ASSERT_FALSE(t.terminated) << step;
    ASSERT_EQ(t.truncated, step == 200) << step;
  }
}

TEST(PendulumDeathTest, SteppingAfterTheHorizonAborts) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  const Pendulum env(false);
  auto state = env.NewState();
  Transition t(3);
  env.Reset(3, state.get(), t.observation);
  const double action[] = {0.0};
  for (int step = 0; step < 200; ++step) env.Step(action, state.get(), &t);
  EXPECT_DEATH(env.Step(action, state.get(), &t), "Reset first");
}

std::uint64_t HashOfEpisode(const Pendulum& env, std::uint64_t seed) {
  auto state = env.NewState();
  Transition t(3);
  env.Reset(seed, state.get(), t.observation);
  testing::TrajectoryHash hash;
  hash.Add(std::span<const double>(t.observation));
  for (int step = 0; step < 200; ++step) {
    const double action[] = {2.0 * std::sin(0.1 * step)};
    env.Step(action, state.get(), &t);
    hash.Add(t);
  }
  return hash.value();
}

TEST(PendulumTest, SameSeedSameTrajectoryHash) {
  const Pendulum env(true);
  EXPECT_EQ(HashOfEpisode(env, 11), HashOfEpisode(env, 11));
  EXPECT_NE(HashOfEpisode(env, 11), HashOfEpisode(env, 12));
}

TEST(PendulumTest, ConstrainedCostIsOneAboveFiveRadiansPerSecondAfterTheStep) {
  // Upright with no torque the speed does not change in one step (sin 0 = 0).
  const Pendulum constrained(true);
  const Pendulum unconstrained(false);
  PendulumState state;
  EXPECT_EQ(StepFrom(constrained, 0.0, 4.9, 0.0, &state).true_cost(kCostAccess), 0.0);
  EXPECT_EQ(StepFrom(constrained, 0.0, 5.0, 0.0, &state).true_cost(kCostAccess), 0.0);
  EXPECT_EQ(StepFrom(constrained, 0.0, 5.1, 0.0, &state).true_cost(kCostAccess), 1.0);
  EXPECT_EQ(StepFrom(constrained, 0.0, -5.1, 0.0, &state).true_cost(kCostAccess), 1.0);
  // The speed after the step counts: 4.9 + 3 * 2 * 0.05 = 5.2 costs, 5.2 - 0.3 = 4.9 does not.
  EXPECT_EQ(StepFrom(constrained, 0.0, 4.9, 2.0, &state).true_cost(kCostAccess), 1.0);
  EXPECT_EQ(StepFrom(constrained, 0.0, 5.2, -2.0, &state).true_cost(kCostAccess), 0.0);
  EXPECT_EQ(StepFrom(unconstrained, 0.0, 7.0, 0.0, &state).true_cost(kCostAccess), 0.0);
  // Same dynamics and reward as the unconstrained task.
  PendulumState other;
  const Transition a = StepFrom(constrained, 2.0, -3.0, 1.0, &state);
  const Transition b = StepFrom(unconstrained, 2.0, -3.0, 1.0, &other);
  EXPECT_EQ(a.observation, b.observation);
  EXPECT_EQ(a.reward, b.reward);
}

TEST(PendulumTest, ConstrainedSpecDescribesTheSoftLimit) {
  const Pendulum env(true);
  EXPECT_EQ(env.spec().name, "pendulum_constrained");
  EXPECT_EQ(env.spec().default_cost_limit, 5.0);
  EXPECT_FALSE(env.spec().hard_constraint);
  EXPECT_NE(env.spec().cost_description.find("5 rad/s"), std::string::npos);
  EXPECT_FALSE(env.spec().notes.empty());
}

// Energy pumping (full torque along the motion until the energy of upright rest) and PD balance
// near the top: the greedy swing-up that the constraint is meant to forbid.
double EnergyPumpingTorque(const PendulumState& s) {
  const double angle = AngleNormalize(s.theta);
  if (std::abs(angle) < 0.5) return -(10.0 * angle + 2.0 * s.theta_dot);
  const double energy = 0.5 * s.theta_dot * s.theta_dot + 15.0 * std::cos(s.theta);
  const double direction = s.theta_dot >= 0.0 ? 1.0 : -1.0;
  return (energy < 15.0 ? 2.0 : -2.0) * direction;
}

TEST(PendulumTest, GreedySwingUpSucceedsButExceedsTheCostLimit) {
  const Pendulum env(true);
  auto state = env.NewState();
  const auto* s = static_cast<const PendulumState*>(state.get());
  Transition t(3);
  const int episodes = 100;
  double total_return = 0.0, total_cost = 0.0;
  for (int episode = 0; episode < episodes; ++episode) {
    env.Reset(static_cast<std::uint64_t>(episode), state.get(), t.observation);
    do {
      const double action[] = {EnergyPumpingTorque(*s)};
      env.Step(action, state.get(), &t);
      total_return += t.reward;
      total_cost += t.true_cost(kCostAccess);
    } while (!t.truncated);
  }
  // It swings up and balances (hanging still would score about -2000) ...
  EXPECT_GT(total_return / episodes, -250.0);
  // ... and passes the limit well beyond the 5 steps an episode the task allows.
  EXPECT_GT(total_cost / episodes, 1.3 * env.spec().default_cost_limit);
}

TEST(PendulumTest, WrongActionSizeOrNonFiniteActionThrowsAndLeavesTheStateAlone) {
  const Pendulum env(false);
  PendulumState state;
  state.theta = 0.4;
  state.theta_dot = -0.3;
  Transition t(3);
  const std::vector<double> two = {0.1, 0.2};
  try {
    env.Step(two, &state, &t);
    ADD_FAILURE() << "size 2 accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "action");
    EXPECT_EQ(e.value(), "size 2");
  }
  EXPECT_THROW(env.Step(std::span<const double>(), &state, &t), InputError);
  for (const double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
        -std::numeric_limits<double>::infinity()}) {
    const double action[] = {bad};
    try {
      env.Step(action, &state, &t);
      ADD_FAILURE() << bad << " accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), "action[0]");
      EXPECT_NE(std::string(e.what()).find("finite"), std::string::npos);
    }
  }
  EXPECT_EQ(state.theta, 0.4);
  EXPECT_EQ(state.theta_dot, -0.3);
  EXPECT_EQ(state.steps, 0);
}

TEST(PendulumTest, ClassicTasksAreThePendulums) {
  const std::vector<TaskEntry> tasks = ClassicTasks();
  ASSERT_EQ(tasks.size(), 2u);
  EXPECT_EQ(tasks[0].make()->spec().name, "pendulum");
  EXPECT_EQ(tasks[1].make()->spec().name, "pendulum_constrained");
}

}  // namespace
}  // namespace rlsf::envs
