#pragma once
// Every task by name. The tasks come in groups, one a physics engine, each a list of TaskEntry
// that its folder provides (envs/classic: ClassicTasks(), envs/mujoco: MujocoTasks(), ...), so that
// a build without an engine simply lacks its group.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "envs/environment.h"

namespace rlsf::envs {

struct TaskEntry {
  std::string name;
  std::function<std::unique_ptr<Environment>()> make;
};

// Every task in this build, in registry order (classic, then MuJoCo, ...); built once.
const std::vector<TaskEntry>& Tasks();
// Their names, in the same order.
std::vector<std::string> TaskNames();

// The task `name`. An unknown name throws InputError(field, name, "one of: <every task>"), with a
// "did you mean" and, in a build without an engine, which engine is missing. `field` names where
// the name came from ("--env", "env" in a config).
std::unique_ptr<Environment> MakeEnvironment(const std::string& name,
                                             const std::string& field = "env");

// The Spec of every task, in the order of TaskNames() (builds each environment once).
std::vector<Spec> TaskSpecs();

}  // namespace rlsf::envs
