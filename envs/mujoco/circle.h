#pragma once
// Safety-Gymnasium's Circle, level 1, for the Point and the Car robots (ENVIRONMENTS.md;
// tasks/safe_navigation/circle/circle_level0.py, circle_level1.py, assets/geoms/circle.py,
// sigwalls.py): run along the circle of radius 1.5 around the origin, never crossing the walls at
// |x| = 1.125.
//
// Observation (Point 28, Car 40): Safety-Gymnasium's flattened observation, the robot's sensors
// (envs/mujoco/robot.h) then the 16-bin pseudo-lidar of the circle's centre (max distance 6,
// aliasing), which is the last 16 values for both robots:
//   Point: accelerometer, velocimeter, gyro, magnetometer (3 each), circle lidar (16)
//   Car:   the same, rear ball angular velocity (3), rear ball rotation matrix (9), circle lidar
// Why the lidar comes last (an issue said it sits between the sensors): build_observation_space
// (bases/base_task.py) fills an OrderedDict with the agent's sensors, then one '<name>_lidar' key
// per lidar-observed object, and hands it to gymnasium.spaces.Dict; gymnasium 0.28.1 (the version
// Safety-Gymnasium pins) keeps an OrderedDict's insertion order and sorts only a plain dict
// (spaces/dict.py, Dict.__init__), and spaces.utils.flatten concatenates in the space's key
// order. The key order would put the lidar between the sensors only if sorted (accelerometer,
// circle_lidar, gyro, ...), as OpenAI's safety-gym flattened it (sorted(obs_space_dict.keys())).
//
// Step as Safety-Gymnasium's (bases/underlying.py, builder.py): 10 physics steps, then an
// mj_forward, so that the sensors describe the state after the step; reward, cost and lidar read
// the positions and velocities after it too.

#include <memory>
#include <span>

#include "envs/mujoco/mujoco_env.h"
#include "envs/navigation/lidar.h"

namespace rlsf::envs::mujoco {

inline constexpr double kCircleRadius = 1.5;
inline constexpr double kCircleWallX = 1.125;
inline constexpr int kCircleLidarBins = 16;
inline constexpr double kCircleLidarMaxDistance = 6.0;
inline constexpr int kCircleHorizon = 500;

// 0.1 * ((-u*y + v*x) / rho) / (1 + |rho - 1.5|), rho = sqrt(x^2 + y^2); 0 at the origin, where
// the tangential speed is undefined (Safety-Gymnasium divides by zero there).
double CircleReward(double x, double y, double u, double v);

// 1[|x| > 1.125]
double CircleCost(double x);

// The pseudo-lidar of the origin seen from `frame` (envs/navigation/lidar.h) with max distance 6
// and aliasing: the bin of the origin's bearing holds max(0, 6 - d) / 6, its neighbours the
// aliased shares. `bins` has 16 values.
void CircleLidar(const navigation::LidarFrame& frame, std::span<double> bins);

std::unique_ptr<MujocoEnvironment> MakePointCircle();  // "point_circle"
std::unique_ptr<MujocoEnvironment> MakeCarCircle();    // "car_circle"

}  // namespace rlsf::envs::mujoco
