#include "envs/registry.h"

#include <set>
#include <utility>

#include "core/check.h"
#include "core/error.h"
#include "envs/classic/pendulum.h"
#include "envs/driver/driver.h"

#ifndef RLSF_HAVE_MUJOCO
#error "RLSF_HAVE_MUJOCO must be defined to 0 or 1 by envs/CMakeLists.txt"
#endif
#if RLSF_HAVE_MUJOCO
#include "envs/mujoco/tasks.h"
#endif
#ifndef RLSF_HAVE_BOX2D
#error "RLSF_HAVE_BOX2D must be defined to 0 or 1 by envs/CMakeLists.txt"
#endif
#if RLSF_HAVE_BOX2D
#include "envs/box2d/tasks.h"
#endif

namespace rlsf::envs {
namespace {

void Append(std::vector<TaskEntry> group, std::vector<TaskEntry>* tasks) {
  for (TaskEntry& entry : group) tasks->push_back(std::move(entry));
}

std::vector<TaskEntry> AllTasks() {
  std::vector<TaskEntry> tasks;
  Append(ClassicTasks(), &tasks);
  Append(DriverTasks(), &tasks);
#if RLSF_HAVE_MUJOCO
  Append(MujocoTasks(), &tasks);
#endif
#if RLSF_HAVE_BOX2D
  Append(Box2dTasks(), &tasks);
#endif
  std::set<std::string> names;
  for (const TaskEntry& entry : tasks) {
    RLSF_CHECK(names.insert(entry.name).second) << "task '" << entry.name << "' registered twice";
    RLSF_CHECK(static_cast<bool>(entry.make)) << "task '" << entry.name << "' has no factory";
  }
  return tasks;
}

// What a build without some engines lacks, for the unknown-name message.
std::string MissingEngines() {
  std::string missing;
  if (!RLSF_HAVE_MUJOCO) {
    missing +=
        "; the MuJoCo tasks (point_circle, point_goal, half_cheetah_velocity, ...) are not in this "
        "build: configure with -DRLSF_WITH_MUJOCO=ON";
  }
  if (!RLSF_HAVE_BOX2D) {
    missing +=
        "; the Box2D tasks (point_goal_box2d, car_goal_box2d, point_push_box2d, car_push_box2d) "
        "are not in this build: "
        "configure with -DRLSF_WITH_BOX2D=ON";
  }
  return missing;
}

}  // namespace

const std::vector<TaskEntry>& Tasks() {
  static const std::vector<TaskEntry> tasks = AllTasks();
  return tasks;
}

std::vector<std::string> TaskNames() {
  std::vector<std::string> names;
  for (const TaskEntry& entry : Tasks()) names.push_back(entry.name);
  return names;
}

std::unique_ptr<Environment> MakeEnvironment(const std::string& name, const std::string& field) {
  for (const TaskEntry& entry : Tasks()) {
    if (entry.name != name) continue;
    std::unique_ptr<Environment> env = entry.make();
    RLSF_CHECK(env != nullptr && env->spec().name == name)
        << "task '" << name << "' made an environment named '"
        << (env ? env->spec().name : "(null)") << "'";
    return env;
  }
  const std::vector<std::string> names = TaskNames();
  throw InputError(field, name,
                   "one of: " + JoinNames(names) + " (did you mean '" + NearestName(name, names) +
                       "'?)" + MissingEngines());
}

std::vector<Spec> TaskSpecs() {
  std::vector<Spec> specs;
  for (const TaskEntry& entry : Tasks()) specs.push_back(MakeEnvironment(entry.name)->spec());
  return specs;
}

}  // namespace rlsf::envs
