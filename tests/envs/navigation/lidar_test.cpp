// The pseudo-lidar: bins, aliasing, range, occlusion by the nearest object, rotation.

#include "envs/navigation/lidar.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace rlsf::envs::navigation {
namespace {

constexpr double kBin = 2.0 * std::numbers::pi / kLidarBins;

std::vector<double> Lidar(const Pose2& robot, const std::vector<Point2>& objects,
                          bool alias = true) {
  std::vector<double> bins(kLidarBins, 0.0);
  AddLidarReadings(UprightFrame(robot), objects, kLidarMaxDistance, alias, bins);
  return bins;
}

// An object at `distance` from the origin at `bearing` (radians).
Point2 At(double distance, double bearing) {
  return Point2{distance * std::cos(bearing), distance * std::sin(bearing)};
}

TEST(Lidar, MidBinObjectLightsItsBinAndHalfOfEachNeighbour) {
  const std::vector<double> bins = Lidar(Pose2{}, {At(1.5, 2.5 * kBin)});
  for (int k = 0; k < kLidarBins; ++k) {
    const double expected = k == 2 ? 0.5 : (k == 1 || k == 3) ? 0.25 : 0.0;
    EXPECT_NEAR(bins[static_cast<std::size_t>(k)], expected, 1e-12) << "bin " << k;
  }
}

TEST(Lidar, AliasingFollowsTheBearingWithinTheBin) {
  // A quarter into bin 5: bin 6 reads 1/4 of it, bin 4 3/4.
  const std::vector<double> bins = Lidar(Pose2{}, {At(1.0, 5.25 * kBin)});
  const double reading = 2.0 / 3.0;
  EXPECT_NEAR(bins[5], reading, 1e-12);
  EXPECT_NEAR(bins[6], 0.25 * reading, 1e-12);
  EXPECT_NEAR(bins[4], 0.75 * reading, 1e-12);
  // Without aliasing, one bin.
  const std::vector<double> plain = Lidar(Pose2{}, {At(1.0, 5.25 * kBin)}, false);
  for (int k = 0; k < kLidarBins; ++k) {
    EXPECT_EQ(plain[static_cast<std::size_t>(k)], k == 5 ? reading : 0.0) << k;
  }
}

TEST(Lidar, BinsWrapAroundAndFollowTheHeading) {
  // Just right of straight ahead (bin 15, mid): bins 14 and 0 read half.
  std::vector<double> bins = Lidar(Pose2{}, {At(2.1, -0.5 * kBin)});
  EXPECT_NEAR(bins[15], 0.3, 1e-12);
  EXPECT_NEAR(bins[14], 0.15, 1e-12);
  EXPECT_NEAR(bins[0], 0.15, 1e-12);
  // A robot at (1, 1) facing +y sees (1, 3) straight ahead, 2 away; one at (0, 0) facing +x sees
  // (0, -2) at 270 degrees: bin 12 (its first edge: the previous bin takes the alias).
  bins = Lidar(Pose2{1.0, 1.0, 0.5 * std::numbers::pi}, {Point2{1.0, 3.0}});
  EXPECT_NEAR(bins[0], 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(bins[15], 1.0 / 3.0, 1e-9);
  EXPECT_NEAR(bins[1], 0.0, 1e-9);
  bins = Lidar(Pose2{0.0, 0.0, 0.5 * std::numbers::pi + 2.5 * kBin},
               {At(1.5, 0.5 * std::numbers::pi)});
  // The heading turned 2.5 bins past the object: it is at 13.5 bins.
  EXPECT_NEAR(bins[13], 0.5, 1e-9);
  EXPECT_NEAR(bins[14], 0.25, 1e-9);
  EXPECT_NEAR(bins[12], 0.25, 1e-9);
}

TEST(Lidar, TheNearestObjectOfABinWinsAndFarOnesReadZero) {
  std::vector<double> bins = Lidar(Pose2{}, {At(2.0, 8.5 * kBin), At(1.0, 8.5 * kBin)});
  EXPECT_NEAR(bins[8], 2.0 / 3.0, 1e-12);
  bins = Lidar(Pose2{}, {At(3.0, 1.5 * kBin), At(7.0, 3.5 * kBin)});
  for (const double b : bins) EXPECT_EQ(b, 0.0);
  // On top of the robot: 1 (its bearing is 0).
  bins = Lidar(Pose2{0.3, 0.3, 1.0}, {Point2{0.3, 0.3}});
  EXPECT_EQ(bins[0], 1.0);
}

TEST(Lidar, GroupLidarClearsFirst) {
  std::vector<double> bins(kLidarBins, 0.9);
  const std::vector<Point2> none;
  GroupLidar(UprightFrame(Pose2{}), none, bins);
  for (const double b : bins) EXPECT_EQ(b, 0.0);
}

TEST(LidarFrame, UprightFrameIsMujocosXmatOfAYawedBody) {
  const LidarFrame frame = UprightFrame(Pose2{0.5, -0.25, 0.3});
  const double c = std::cos(0.3), s = std::sin(0.3);
  const double expected[9] = {c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0};
  for (int i = 0; i < 9; ++i) EXPECT_DOUBLE_EQ(frame.rotation[i], expected[i]) << i;
  EXPECT_EQ(frame.origin[0], 0.5);
  EXPECT_EQ(frame.origin[1], -0.25);
  EXPECT_EQ(frame.origin[2], 0.0);
}

TEST(LidarFrame, ATiltedBodySeesTheFloorThroughItsOwnAxesAsEgoXyDoes) {
  // A body 0.1 above the floor pitched by 0.1 rad about its y axis (xmat rows (c, 0, s), (0, 1, 0),
  // (-s, 0, c)) sees the object at (1, 0, 0) through (1, 0, -0.1) x R: ego x = c + 0.1 s, ego y 0.
  LidarFrame frame;
  frame.origin[2] = 0.1;
  const double c = std::cos(0.1), s = std::sin(0.1);
  const double rotation[9] = {c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c};
  std::copy(rotation, rotation + 9, frame.rotation);
  std::vector<double> bins(kLidarBins, 0.0);
  const std::vector<Point2> object = {Point2{1.0, 0.0}};
  AddLidarReadings(frame, object, kLidarMaxDistance, true, bins);
  const double reading = (3.0 - (c + 0.1 * s)) / 3.0;  // 0.66500...
  EXPECT_NEAR(bins[0], reading, 1e-12);
  EXPECT_NEAR(bins[15], reading, 1e-12);  // alias 0: the previous bin takes all of it
  EXPECT_EQ(bins[1], 0.0);
  // The upright body at the same place reads 2/3.
  GroupLidar(UprightFrame(Pose2{}), object, bins);
  EXPECT_NEAR(bins[0], 2.0 / 3.0, 1e-12);
}

}  // namespace
}  // namespace rlsf::envs::navigation
