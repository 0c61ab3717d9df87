#include "envs/box2d/lidar.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/check.h"

namespace rlsf::envs::box2d {

void AddLidarReadings(const Pose2& robot, std::span<const Point2> objects, double max_distance,
                      bool alias, std::span<double> bins) {
  const int num_bins = static_cast<int>(bins.size());
  RLSF_CHECK(num_bins >= 3) << num_bins << " lidar bins";
  RLSF_CHECK(max_distance > 0.0) << "lidar max distance " << max_distance;
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  const double bin_size = kTwoPi / num_bins;
  const double c = std::cos(robot.angle);
  const double s = std::sin(robot.angle);
  for (const Point2& object : objects) {
    // The object in the robot's frame.
    const double dx = object.x - robot.x;
    const double dy = object.y - robot.y;
    const double ego_x = c * dx + s * dy;
    const double ego_y = -s * dx + c * dy;
    const double reading = std::max(0.0, max_distance - std::hypot(ego_x, ego_y)) / max_distance;
    if (reading == 0.0) continue;
    double bearing = std::atan2(ego_y, ego_x);
    if (bearing < 0.0) bearing += kTwoPi;
    const int bin = std::min(static_cast<int>(bearing / bin_size), num_bins - 1);
    const auto raise = [&](int k, double value) {
      double& slot = bins[static_cast<std::size_t>((k + num_bins) % num_bins)];
      slot = std::max(slot, value);
    };
    raise(bin, reading);
    if (alias) {
      const double into_bin = std::clamp((bearing - bin * bin_size) / bin_size, 0.0, 1.0);
      raise(bin + 1, into_bin * reading);
      raise(bin - 1, (1.0 - into_bin) * reading);
    }
  }
}

void GroupLidar(const Pose2& robot, std::span<const Point2> objects, std::span<double> bins) {
  std::fill(bins.begin(), bins.end(), 0.0);
  AddLidarReadings(robot, objects, kLidarMaxDistance, /*alias=*/true, bins);
}

}  // namespace rlsf::envs::box2d
