#pragma once
// Level-1 layouts of the Goal and Push tasks, drawn from a seed as Safety-Gymnasium draws them:
// the robot first, then the goal, then each group of objects, every centre uniform in the square
// [-1.5, 1.5]^2 shrunk by the object's keepout radius, redrawn while its keepout disc overlaps one
// already placed (up to 100 draws an object, then the whole layout starts again).
//
// A keepout radius here is never smaller than the object's footprint (the radius of its circle, or
// half the diagonal of its square), so that "keepout discs do not overlap" implies "objects do not
// overlap", and every object lies inside the square.

#include <string>
#include <vector>

#include "core/random.h"
#include "envs/box2d/geometry.h"

namespace rlsf::envs::box2d {

inline constexpr double kPlacementExtent = 1.5;

struct LayoutSpec {
  double extent = kPlacementExtent;
  double robot_keepout = 0.4;
  double goal_radius = 0.3;
  double goal_keepout = 0.4;
  int num_hazards = 0;
  double hazard_radius = 0.2;
  double hazard_keepout = 0.4;
  int num_vases = 0;
  double vase_half_size = 0.1;  // vases are squares
  double vase_keepout = 0.15;
  int num_pillars = 0;
  double pillar_radius = 0.2;
  double pillar_keepout = 0.3;
  bool has_box = false;
  double box_half_size = 0.2;  // the box is a square
  double box_keepout = 0.2;
};

// Where everything is (a start layout, or the current positions during an episode).
struct NavigationLayout {
  Pose2 robot;
  Point2 goal;
  std::vector<Point2> hazards;
  std::vector<Pose2> vases;
  std::vector<Point2> pillars;
  bool has_box = false;
  Pose2 box;
};

// max(keepout, footprint) for each object kind (what sampling and checking use).
double EffectiveKeepout(double keepout, double footprint_radius);

// A layout drawn from `rng` (see above). Aborts after 10,000 failed layouts (a spec whose objects
// cannot fit: a programming error, the task specs are fixed).
NavigationLayout SampleLayout(const LayoutSpec& spec, Rng* rng);

// "" when the layout has the spec's object counts, every keepout disc lies inside the square and no
// two overlap; else what is wrong, naming the objects ("hazard 2 overlaps vase 0: ...").
std::string LayoutProblem(const LayoutSpec& spec, const NavigationLayout& layout);

// Draws a new goal centre that keeps clear of the robot and every object of `layout` (its current
// positions; its goal is ignored), as a goal moves on arrival. False when 10,000 draws all failed.
bool SampleGoal(const LayoutSpec& spec, const NavigationLayout& layout, Rng* rng, Point2* goal);

}  // namespace rlsf::envs::box2d
