#pragma once
// Hand-made level-1 layouts for the Goal and Push tests of both engines: every object where a test
// expects it, the robot at (-1, -1) with its body x axis along +x and a clear run along y = -1.

#include "envs/navigation/layout.h"

namespace rlsf::envs::navigation::testing {

// Goal: hazards on two rows (y = 0.3 and 0.9), the goal at (1.1, -1), the vase at (1.2, 1.2).
inline NavigationLayout GoalLayout() {
  NavigationLayout l;
  l.robot = Pose2{-1.0, -1.0, 0.0};
  l.goal = Point2{1.1, -1.0};
  for (const double y : {0.3, 0.9}) {
    for (const double x : {-1.2, -0.6, 0.0, 0.6}) l.hazards.push_back(Point2{x, y});
  }
  l.vases.push_back(Pose2{1.2, 1.2, 0.3});
  return l;
}

// Push: the box ahead of the robot at (-0.3, -1), the goal at (1, 1), two hazards, the pillar at
// (1, -1).
inline NavigationLayout PushLayout() {
  NavigationLayout l;
  l.robot = Pose2{-1.0, -1.0, 0.0};
  l.goal = Point2{1.0, 1.0};
  l.has_box = true;
  l.box = Pose2{-0.3, -1.0, 0.0};
  l.hazards = {Point2{-0.8, 0.8}, Point2{0.3, 0.5}};
  l.pillars = {Point2{1.0, -1.0}};
  return l;
}

}  // namespace rlsf::envs::navigation::testing
