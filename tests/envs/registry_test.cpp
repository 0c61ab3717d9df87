#include "envs/registry.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "core/error.h"

namespace rlsf::envs {
namespace {

bool Contains(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

TEST(RegistryTest, ListsTheTasksOfThisBuildOnceEach) {
  const std::vector<std::string> names = TaskNames();
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size());
  std::vector<std::string> expected = {"pendulum", "pendulum_constrained", "driver_blocked",
                                       "driver_two_lanes", "driver_lane_change"};
#if RLSF_HAVE_BOX2D
  for (const char* name :
       {"point_goal_box2d", "car_goal_box2d", "point_push_box2d", "car_push_box2d"}) {
    expected.push_back(name);
  }
#endif
#if RLSF_HAVE_MUJOCO
  for (const char* name :
       {"point_circle", "car_circle", "point_goal", "car_goal", "point_push", "car_push",
        "biased_pendulum", "blocked_swimmer", "half_cheetah_velocity", "hopper_velocity",
        "walker2d_velocity", "swimmer_velocity", "half_cheetah_velocity_v0", "hopper_velocity_v0",
        "walker2d_velocity_v0", "swimmer_velocity_v0"}) {
    expected.push_back(name);
  }
#endif
  for (const std::string& name : expected) EXPECT_TRUE(Contains(names, name)) << name;
  EXPECT_EQ(names.size(), expected.size());
  EXPECT_EQ(names.front(), "pendulum");  // classic first
}

TEST(RegistryTest, UnknownNameListsEveryKnownTask) {
  try {
    MakeEnvironment("pendulumm", "--env");
    ADD_FAILURE() << "unknown name accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "--env");
    EXPECT_EQ(e.value(), "pendulumm");
    const std::string message = e.what();
    EXPECT_EQ(message.rfind("--env: got 'pendulumm', expected one of: ", 0), 0u) << message;
    for (const std::string& name : TaskNames()) {
      EXPECT_NE(message.find(name), std::string::npos) << name;
    }
    EXPECT_NE(message.find("did you mean 'pendulum'"), std::string::npos) << message;
#if !RLSF_HAVE_MUJOCO
    EXPECT_NE(message.find("RLSF_WITH_MUJOCO=ON"), std::string::npos) << message;
#endif
  }
  EXPECT_THROW(MakeEnvironment(""), InputError);
}

TEST(RegistryTest, MakesEachTaskByName) {
  for (const std::string& name : TaskNames()) {
    EXPECT_EQ(MakeEnvironment(name)->spec().name, name);
  }
}

TEST(RegistryTest, EverySpecIsComplete) {
  const std::vector<Spec> specs = TaskSpecs();
  ASSERT_EQ(specs.size(), TaskNames().size());
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const Spec& s = specs[i];
    SCOPED_TRACE(s.name);
    EXPECT_EQ(s.name, TaskNames()[i]);
    EXPECT_TRUE(s.engine == "classic" || s.engine == "mujoco" || s.engine == "box2d");
    EXPECT_GT(s.obs_dim, 0);
    EXPECT_GT(s.action_dim, 0);
    ASSERT_EQ(s.action_low.size(), static_cast<std::size_t>(s.action_dim));
    ASSERT_EQ(s.action_high.size(), static_cast<std::size_t>(s.action_dim));
    for (int k = 0; k < s.action_dim; ++k) {
      EXPECT_TRUE(std::isfinite(s.action_low[k]) && std::isfinite(s.action_high[k]));
      EXPECT_LT(s.action_low[k], s.action_high[k]);
    }
    EXPECT_GT(s.horizon, 0);
    EXPECT_GT(s.timestep_seconds, 0.0);
    EXPECT_FALSE(s.cost_description.empty());
    EXPECT_GE(s.default_cost_limit, 0.0);
    if (s.hard_constraint) {
      EXPECT_EQ(s.default_cost_limit, 0.0);
    }
  }
}

// The Environment contract, checked on every task: observations of obs_dim finite values, costs
// in {0, 1}, steps counted, and bad actions refused.
TEST(RegistryTest, EveryTaskKeepsTheEnvironmentContract) {
  const TrueCostAccess access = TrueCostAccess::Grant();
  for (const std::string& name : TaskNames()) {
    SCOPED_TRACE(name);
    const std::unique_ptr<Environment> env = MakeEnvironment(name);
    const Spec& spec = env->spec();
    auto state = env->NewState();
    Transition t(spec.obs_dim);
    env->Reset(1, state.get(), t.observation);
    std::vector<double> action(static_cast<std::size_t>(spec.action_dim));
    for (int step = 0; step < 5; ++step) {
      for (int k = 0; k < spec.action_dim; ++k) {
        action[k] = (step % 2 == 0 ? spec.action_high[k] : spec.action_low[k]);
      }
      env->Step(action, state.get(), &t);
      ASSERT_EQ(t.observation.size(), static_cast<std::size_t>(spec.obs_dim));
      for (const double v : t.observation) ASSERT_TRUE(std::isfinite(v));
      ASSERT_TRUE(std::isfinite(t.reward));
      const double cost = t.true_cost(access);
      ASSERT_TRUE(cost == 0.0 || cost == 1.0) << cost;
      if (t.terminated || t.truncated) break;
      EXPECT_EQ(state->steps, step + 1);
    }
    env->Reset(2, state.get(), t.observation);
    std::vector<double> longer(action.size() + 1, 0.0);
    EXPECT_THROW(env->Step(longer, state.get(), &t), InputError);
    action.assign(action.size(), 0.0);
    action.back() = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(env->Step(action, state.get(), &t), InputError);
  }
}

}  // namespace
}  // namespace rlsf::envs
