#pragma once
// Plain 2-D value types of the navigation tasks (Goal, Push, Circle), shared by the MuJoCo and the
// Box2D versions: positions on the floor in metres, headings in radians counter-clockwise from +x.

namespace rlsf::envs::navigation {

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

}  // namespace rlsf::envs::navigation
