#pragma once
// The Box2D 2.4 tasks for the registry (envs/registry.h): Safety-Gymnasium's Goal and Push at
// level 1 for the Point and the Car (envs/box2d/navigation.h).
//
//   task              obs_dim  action_dim  horizon  cost                             cost limit
//   point_goal_box2d       60           2     1000  1[robot centre inside a hazard]          25
//   car_goal_box2d         72           2     1000  1[robot centre inside a hazard]          25
//   point_push_box2d       76           2     1000  1[robot centre inside a hazard]          25
//   car_push_box2d         88           2     1000  1[robot centre inside a hazard]          25
//
// (The MuJoCo versions, closer to Safety-Gymnasium, are point_goal, car_goal, point_push and
// car_push: envs/mujoco/navigation.h.)

#include <vector>

#include "envs/registry.h"

namespace rlsf::envs {

std::vector<TaskEntry> Box2dTasks();

}  // namespace rlsf::envs
