// The Box2D group of the registry.

#include "envs/box2d/tasks.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "envs/registry.h"

namespace rlsf::envs {
namespace {

TEST(Box2dTasks, RegistersGoalAndPushForBothRobots) {
  const std::vector<TaskEntry> tasks = Box2dTasks();
  std::vector<std::string> names;
  for (const TaskEntry& t : tasks) names.push_back(t.name);
  EXPECT_EQ(names, (std::vector<std::string>{"point_goal_box2d", "car_goal_box2d",
                                             "point_push_box2d", "car_push_box2d"}));
  for (const std::string& name : names) {
    const std::unique_ptr<Environment> env = MakeEnvironment(name);
    EXPECT_EQ(env->spec().name, name);
    EXPECT_EQ(env->spec().engine, "box2d");
  }
}

}  // namespace
}  // namespace rlsf::envs
