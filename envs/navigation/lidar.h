#pragma once
// Safety-Gymnasium's pseudo-lidar (bases/base_task.py, _obs_lidar_pseudo with LidarConf), generic
// over the objects it sees: bins around the robot, each holding the closeness of the nearest object
// whose centre lies in its direction.
//
// An object is seen from the robot's body frame as Safety-Gymnasium's _ego_xy sees it: the world
// vector from the body's origin to the object's centre on the floor (z = 0) turned into the body
// frame, of which x and y are kept. For an upright robot that is the planar offset turned by minus
// the heading; a tilted body (the Car rocking on its wheels) tilts it a little. Bin k covers the
// bearings [k, k + 1) * 2 pi / bins counter-clockwise from the body's x axis. An object at (planar
// ego) distance d reads max(0, max_distance - d) / max_distance in its bin (the largest reading
// wins when several share a bin). With aliasing (Safety-Gymnasium's default), the next bin also
// reads alias * reading and the previous one (1 - alias) * reading, where alias in [0, 1] is how
// far into its bin the bearing is (each again the largest wins).
//
// Goal and Push: 16 bins, max distance 3, aliasing (LidarConf's defaults); Circle: 16 bins, max
// distance 6 (circle_level0.py), aliasing.

#include <span>

#include "envs/navigation/geometry.h"

namespace rlsf::envs::navigation {

inline constexpr int kLidarBins = 16;
inline constexpr double kLidarMaxDistance = 3.0;

// Where the robot's body is and how it is turned, as MuJoCo's xpos and xmat give them.
struct LidarFrame {
  double origin[3] = {0.0, 0.0, 0.0};                                  // world position of the body
  double rotation[9] = {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};  // body -> world, row-major
};

// An upright body at (pose.x, pose.y) on the floor, its x axis at pose.angle.
LidarFrame UprightFrame(const Pose2& pose);

// Adds the readings of `objects` to `bins` (its size is the number of bins, >= 3) as seen from
// `frame`; clear the bins first for a group of its own.
void AddLidarReadings(const LidarFrame& frame, std::span<const Point2> objects, double max_distance,
                      bool alias, std::span<double> bins);

// Clears `bins` and writes one group's readings with Goal and Push's settings (max distance 3,
// aliasing).
void GroupLidar(const LidarFrame& frame, std::span<const Point2> objects, std::span<double> bins);

}  // namespace rlsf::envs::navigation
