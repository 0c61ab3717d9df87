#pragma once
// Plain 2-D value types shared by the Box2D tasks (double precision; Box2D itself computes in
// float, so positions read back from a world are float-rounded).

namespace rlsf::envs::box2d {

struct Point2 {
  double x = 0.0;
  double y = 0.0;
};

// A position and a heading (radians, counter-clockwise from +x).
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double angle = 0.0;
};

inline double SquaredDistance(const Point2& a, const Point2& b) {
  return (a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y);
}

}  // namespace rlsf::envs::box2d
