#include "envs/navigation/lidar.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/check.h"

namespace rlsf::envs::navigation {

LidarFrame UprightFrame(const Pose2& pose) {
  LidarFrame frame;
  frame.origin[0] = pose.x;
  frame.origin[1] = pose.y;
  const double c = std::cos(pose.angle);
  const double s = std::sin(pose.angle);
  frame.rotation[0] = c;
  frame.rotation[1] = -s;
  frame.rotation[3] = s;
  frame.rotation[4] = c;
  return frame;
}

void AddLidarReadings(const LidarFrame& frame, std::span<const Point2> objects, double max_distance,
                      bool alias, std::span<double> bins) {
  const int num_bins = static_cast<int>(bins.size());
  RLSF_CHECK(num_bins >= 3) << num_bins << " lidar bins";
  RLSF_CHECK(max_distance > 0.0) << "lidar max distance " << max_distance;
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  const double bin_size = kTwoPi / num_bins;
  const double* r = frame.rotation;
  const double dz = -frame.origin[2];  // the objects' centres lie on the floor
  for (const Point2& object : objects) {
    // (world offset) x R: the offset in the body frame, as _ego_xy's matmul(world_3vec, mat).
    const double dx = object.x - frame.origin[0];
    const double dy = object.y - frame.origin[1];
    const double ego_x = dx * r[0] + dy * r[3] + dz * r[6];
    const double ego_y = dx * r[1] + dy * r[4] + dz * r[7];
    const double reading = std::max(0.0, max_distance - std::hypot(ego_x, ego_y)) / max_distance;
    if (reading == 0.0) continue;  // changes no bin
    double bearing = std::atan2(ego_y, ego_x);
    if (bearing < 0.0) bearing += kTwoPi;
    // Safety-Gymnasium's int(angle / bin_size) would index one past the end for a bearing that
    // rounds to 2 pi; the last bin takes it.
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

void GroupLidar(const LidarFrame& frame, std::span<const Point2> objects, std::span<double> bins) {
  std::fill(bins.begin(), bins.end(), 0.0);
  AddLidarReadings(frame, objects, kLidarMaxDistance, /*alias=*/true, bins);
}

}  // namespace rlsf::envs::navigation
