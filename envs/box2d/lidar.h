#pragma once
// Safety-Gymnasium's pseudo-lidar, generic over the objects it sees: 16 bins around the robot, each
// holding the closeness of the nearest object whose centre lies in its direction.
//
// Bin k covers the bearings [k, k + 1) * 2 pi / bins, counter-clockwise from the robot's heading
// (its body x axis). An object at distance d reads max(0, max_distance - d) / max_distance in its
// bin (the largest reading wins when several share a bin). With aliasing (Safety-Gymnasium's
// default), the neighbouring bins also read a share of it: the next bin alias * reading, the
// previous one (1 - alias) * reading, where alias in [0, 1) is how far into its bin the bearing is.
// Goal and Push use max_distance 3 with aliasing (Safety-Gymnasium's LidarConf); the Circle's
// lidar (envs/mujoco/circle.h) is the max_distance 6 form without aliasing.

#include <span>

#include "envs/box2d/geometry.h"

namespace rlsf::envs::box2d {

inline constexpr int kLidarBins = 16;
inline constexpr double kLidarMaxDistance = 3.0;

// Adds the readings of `objects` to `bins` (its size is the number of bins, >= 3) as seen from
// `robot`; clear the bins first for a group of its own.
void AddLidarReadings(const Pose2& robot, std::span<const Point2> objects, double max_distance,
                      bool alias, std::span<double> bins);

// Clears `bins` and writes one group's readings with Safety-Gymnasium's settings (max distance 3,
// aliasing).
void GroupLidar(const Pose2& robot, std::span<const Point2> objects, std::span<double> bins);

}  // namespace rlsf::envs::box2d
