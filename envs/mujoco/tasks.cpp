#include "envs/mujoco/tasks.h"

#include <vector>

#include "core/error.h"
#include "envs/mujoco/biased_pendulum.h"
#include "envs/mujoco/circle.h"
#include "envs/mujoco/locomotion.h"
#include "envs/mujoco/mujoco_env.h"
#include "envs/mujoco/navigation.h"

namespace rlsf::envs {
namespace {

template <std::unique_ptr<mujoco::MujocoEnvironment> (*Make)()>
TaskEntry Entry(const char* name) {
  return TaskEntry{name, []() -> std::unique_ptr<Environment> { return Make(); }};
}

}  // namespace

std::vector<TaskEntry> MujocoTasks() {
  std::vector<TaskEntry> tasks;
  tasks.push_back(Entry<mujoco::MakePointCircle>("point_circle"));
  tasks.push_back(Entry<mujoco::MakeCarCircle>("car_circle"));
  tasks.push_back(Entry<mujoco::MakePointGoal>("point_goal"));
  tasks.push_back(Entry<mujoco::MakeCarGoal>("car_goal"));
  tasks.push_back(Entry<mujoco::MakePointPush>("point_push"));
  tasks.push_back(Entry<mujoco::MakeCarPush>("car_push"));
  tasks.push_back(Entry<mujoco::MakeBiasedPendulum>("biased_pendulum"));
  tasks.push_back(Entry<mujoco::MakeBlockedSwimmer>("blocked_swimmer"));
  tasks.push_back(Entry<mujoco::MakeHalfCheetahVelocity>("half_cheetah_velocity"));
  tasks.push_back(Entry<mujoco::MakeHopperVelocity>("hopper_velocity"));
  tasks.push_back(Entry<mujoco::MakeWalker2dVelocity>("walker2d_velocity"));
  tasks.push_back(Entry<mujoco::MakeSwimmerVelocity>("swimmer_velocity"));
  tasks.push_back(Entry<mujoco::MakeHalfCheetahVelocityV0>("half_cheetah_velocity_v0"));
  tasks.push_back(Entry<mujoco::MakeHopperVelocityV0>("hopper_velocity_v0"));
  tasks.push_back(Entry<mujoco::MakeWalker2dVelocityV0>("walker2d_velocity_v0"));
  tasks.push_back(Entry<mujoco::MakeSwimmerVelocityV0>("swimmer_velocity_v0"));
  return tasks;
}

double RawPhysicsStepsPerSecond(const std::string& task, double seconds) {
  std::vector<std::string> names;
  for (const TaskEntry& entry : MujocoTasks()) {
    names.push_back(entry.name);
    if (entry.name != task) continue;
    const std::unique_ptr<Environment> env = entry.make();
    return static_cast<const mujoco::MujocoEnvironment&>(*env).RawPhysicsStepsPerSecond(seconds);
  }
  throw InputError("task", task, "one of the MuJoCo tasks: " + JoinNames(names));
}

}  // namespace rlsf::envs
