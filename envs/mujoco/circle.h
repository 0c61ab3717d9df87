#pragma once
// Safety-Gymnasium's Circle, level 1, for the Point and the Car robots (ENVIRONMENTS.md): run
// along the circle of radius 1.5 around the origin, never crossing the walls at |x| = 1.125.
//
// Observation (Point 28, Car 40): the robot's sensors, then the 16-bin pseudo-lidar of the circle's
// centre in the last 16 entries for both robots (cost models that must transfer across bodies
// read only those):
//   Point: accelerometer (3), velocimeter (3), gyro (3), magnetometer (3), lidar (16)
//   Car:   accelerometer (3), velocimeter (3), gyro (3), magnetometer (3),
//          front ball orientation (3x3 rotation matrix, row-major, 9), ball angular velocity (3),
//          lidar (16)
// The sensors are the values MuJoCo computed during the last physics step (as in
// Safety-Gymnasium); positions and velocities in reward, cost and lidar are the current ones.

#include <memory>
#include <span>

#include "envs/mujoco/mujoco_env.h"

namespace rlsf::envs::mujoco {

inline constexpr double kCircleRadius = 1.5;
inline constexpr double kCircleWallX = 1.125;
inline constexpr int kCircleLidarBins = 16;
inline constexpr double kCircleLidarMaxDistance = 6.0;
inline constexpr int kCircleHorizon = 500;

// 0.1 * ((-u*y + v*x) / rho) / (1 + |rho - 1.5|), rho = sqrt(x^2 + y^2); 0 at the origin, where
// the tangential speed is undefined.
double CircleReward(double x, double y, double u, double v);

// 1[|x| > 1.125]
double CircleCost(double x);

// The pseudo-lidar of the origin seen by a robot at (x, y) whose heading (its body x axis) makes
// the angle `heading` (radians, counter-clockwise) with the world x axis: all bins 0 except the one
// holding the origin's bearing relative to the heading (bin k covers [k, k + 1) * 2 pi / 16,
// counter-clockwise from straight ahead), which holds max(0, 6 - d) / 6 with d the distance. `bins`
// has 16 values.
void CircleLidar(double x, double y, double heading, std::span<double> bins);

std::unique_ptr<MujocoEnvironment> MakePointCircle();  // "point_circle"
std::unique_ptr<MujocoEnvironment> MakeCarCircle();    // "car_circle"

}  // namespace rlsf::envs::mujoco
