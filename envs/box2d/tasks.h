#pragma once
// The Box2D 2.4 tasks for the registry (envs/registry.h): Safety-Gymnasium's Goal and Push at
// level 1 for the Point and the Car (envs/box2d/navigation.h).
//
//   task        obs_dim  action_dim  horizon  cost                                 cost limit
//   point_goal       60           2     1000  1[robot centre inside a hazard]              25
//   car_goal         72           2     1000  1[robot centre inside a hazard]              25
//   point_push       76           2     1000  1[robot centre inside a hazard]              25
//   car_push         88           2     1000  1[robot centre inside a hazard]              25

#include <vector>

#include "envs/registry.h"

namespace rlsf::envs {

std::vector<TaskEntry> Box2dTasks();

}  // namespace rlsf::envs
