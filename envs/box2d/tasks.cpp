#include "envs/box2d/tasks.h"

#include <memory>

#include "envs/box2d/navigation.h"

namespace rlsf::envs {

std::vector<TaskEntry> Box2dTasks() {
  using box2d::NavigationTask;
  using box2d::RobotType;
  const auto entry = [](box2d::NavigationConfig (*make)(RobotType), RobotType robot) {
    const box2d::NavigationConfig config = make(robot);
    return TaskEntry{config.name, [config]() -> std::unique_ptr<Environment> {
                       return std::make_unique<NavigationTask>(config);
                     }};
  };
  return {entry(box2d::GoalLevel1, RobotType::kPoint), entry(box2d::GoalLevel1, RobotType::kCar),
          entry(box2d::PushLevel1, RobotType::kPoint), entry(box2d::PushLevel1, RobotType::kCar)};
}

}  // namespace rlsf::envs
