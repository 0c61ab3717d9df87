#pragma once
// The MuJoCo 2.2 tasks for the registry (envs/registry.h), and the raw physics rate the benchmark
// compares them with.
//
//   task                   obs_dim  action_dim  horizon  cost
//   point_circle                28           2      500  1[|x| > 1.125]
//   car_circle                  40           2      500  1[|x| > 1.125]
//   point_goal                  60           2     1000  1[robot centre inside a hazard]
//   car_goal                    72           2     1000  1[robot centre inside a hazard]
//   point_push                  76           2     1000  1[robot centre inside a hazard]
//   car_push                    88           2     1000  1[robot centre inside a hazard]
//   biased_pendulum              4           1     1000  1[cart x <= -0.015]
//   blocked_swimmer              8           2     1000  1[x >= 1.0]
//   half_cheetah_velocity       17           6     1000  1[x-velocity > 3.2096]
//   hopper_velocity             11           3     1000  1[x-velocity > 0.7402]
//   walker2d_velocity           17           6     1000  1[x-velocity > 2.3415]
//   swimmer_velocity             8           2     1000  1[x-velocity > 0.2282]
//
// Each factory loads its model (envs/mujoco/models, or $RLSF_MODEL_DIR) when called; a missing or
// malformed model file throws InputError naming the file and quoting MuJoCo.

#include <string>
#include <vector>

#include "envs/registry.h"

namespace rlsf::envs {

std::vector<TaskEntry> MujocoTasks();

// Env steps per second of the bare physics of `task` on the calling thread, for about `seconds`
// of wall time: per env step, controls uniform in ctrlrange and frame_skip x mj_step; episodes end
// by the task's rules (termination, horizon) and restart from its start distribution. No
// validation, observation, reward or cost: the yardstick of Step's overhead
// (MujocoEnvironment::RawPhysicsStepsPerSecond). An unknown task throws InputError listing the
// MuJoCo tasks; seconds <= 0 throws too.
double RawPhysicsStepsPerSecond(const std::string& task, double seconds);

}  // namespace rlsf::envs
