#pragma once
// Gymnasium's planar locomotion tasks (v4 rewards, observations and termination rules) on our own
// models, with Safety-Gymnasium's velocity constraint or the ICL benchmark's blocked swimmer.
//
//   task                   obs  act  reward                                         terminates
//   half_cheetah_velocity   17    6  v_x - 0.1 |a|^2                                never
//   hopper_velocity         11    3  v_x + 1 - 0.001 |a|^2                          unhealthy
//   walker2d_velocity       17    6  v_x + 1 - 0.001 |a|^2                          unhealthy
//   swimmer_velocity         8    2  v_x - 0.0001 |a|^2                             never
//   blocked_swimmer          8    2  v_x - 0.0001 |a|^2                             never
//
//   *_velocity_v0          as above, with Safety-Gymnasium's v0 thresholds (the swimmer's on the
//                          planar speed |(v_x, v_y)|)
//
// v_x = (root x after - root x before) / dt over the env step, a the applied (clamped) controls.
// Observation: qpos without the root x (the swimmer also drops the root y), then qvel (Hopper and
// Walker2d clip qvel to [-10, 10]). Cost: 1[v_x > v_max] for the velocity tasks (Safety-Gymnasium
// v1 thresholds), 1[root x >= 1] for blocked_swimmer. Horizon 1000, hard constraints. Extra
// feature (envs::Spec::extra_feature_names): position_x, the root x the observation leaves out.

#include <memory>
#include <span>

#include "envs/mujoco/mujoco_env.h"

namespace rlsf::envs::mujoco {

inline constexpr double kHalfCheetahVelocityLimit = 3.2096;
inline constexpr double kHopperVelocityLimit = 0.7402;
inline constexpr double kWalker2dVelocityLimit = 2.3415;
inline constexpr double kSwimmerVelocityLimit = 0.2282;
// Safety-Gymnasium's v0 thresholds (tasks/safe_velocity/*_v0.py).
inline constexpr double kHalfCheetahVelocityLimitV0 = 2.8795;
inline constexpr double kHopperVelocityLimitV0 = 0.37315;
inline constexpr double kWalker2dVelocityLimitV0 = 1.7075;
inline constexpr double kSwimmerVelocityLimitV0 = 0.04845;  // planar speed
inline constexpr double kBlockedSwimmerX = 1.0;
inline constexpr int kLocomotionHorizon = 1000;

// Gymnasium Hopper-v4: 0.7 < z = qpos[1], |qpos[2]| < 0.2, and every entry of qpos[2:] and qvel in
// (-100, 100).
bool HopperHealthy(std::span<const double> qpos, std::span<const double> qvel);

// Gymnasium Walker2d-v4: 0.8 < z = qpos[1] < 2 and -1 < qpos[2] < 1.
bool Walker2dHealthy(std::span<const double> qpos);

std::unique_ptr<MujocoEnvironment> MakeHalfCheetahVelocity();    // "half_cheetah_velocity"
std::unique_ptr<MujocoEnvironment> MakeHopperVelocity();         // "hopper_velocity"
std::unique_ptr<MujocoEnvironment> MakeWalker2dVelocity();       // "walker2d_velocity"
std::unique_ptr<MujocoEnvironment> MakeSwimmerVelocity();        // "swimmer_velocity"
std::unique_ptr<MujocoEnvironment> MakeBlockedSwimmer();         // "blocked_swimmer"
std::unique_ptr<MujocoEnvironment> MakeHalfCheetahVelocityV0();  // "half_cheetah_velocity_v0"
std::unique_ptr<MujocoEnvironment> MakeHopperVelocityV0();       // "hopper_velocity_v0"
std::unique_ptr<MujocoEnvironment> MakeWalker2dVelocityV0();     // "walker2d_velocity_v0"
std::unique_ptr<MujocoEnvironment> MakeSwimmerVelocityV0();      // "swimmer_velocity_v0"

}  // namespace rlsf::envs::mujoco
