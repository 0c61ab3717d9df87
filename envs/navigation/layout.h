#pragma once
// Layouts of the Goal and Push tasks, drawn as Safety-Gymnasium's RandomGenerator draws them
// (utils/random_generator.py, build_layout and sample_goal_position, with the placements of
// bases/base_task.py): the robot first, then the objects in the order the task adds them (geoms
// before free geoms: goal, hazards, pillars, then vases, box), each centre uniform in the square
// [-1.5, 1.5]^2 shrunk by its own keepout radius and redrawn while it lies closer than the sum of
// the two keepouts to one already placed (up to 100 draws an object, then the whole layout starts
// again, up to 10,000 times). Then the headings, robot first, uniform in [0, 2 pi). The keepouts
// are Safety-Gymnasium's own, so that some objects that do not collide may overlap (two hazards of
// radius 0.2 with keepout 0.18 may lie 0.36 apart; a goal may touch a hazard).
//
// Reset moves the goal once more (Builder.reset -> update_world -> build_goal_position): the start
// layout's goal is a new draw clear of everything else, as every later goal is (SampleGoal).

#include <string>
#include <vector>

#include "core/random.h"
#include "envs/navigation/geometry.h"

namespace rlsf::envs::navigation {

inline constexpr double kPlacementExtent = 1.5;

struct LayoutSpec {
  double extent = kPlacementExtent;
  double robot_keepout = 0.4;  // Point and Car (BaseAgent's default)
  double goal_radius = 0.3;
  double goal_keepout = 0.4;
  int num_hazards = 0;
  double hazard_radius = 0.2;
  double hazard_keepout = 0.4;
  int num_pillars = 0;
  double pillar_radius = 0.2;
  double pillar_keepout = 0.3;
  int num_vases = 0;
  double vase_half_size = 0.1;  // vases are cubes
  double vase_keepout = 0.15;
  bool has_box = false;
  double box_half_size = 0.2;  // the box's central cube
  double box_keepout = 0.2;
};

// Goal level 1 (goal_level1.py): 8 hazards r 0.2 keepout 0.18, 1 vase (half size 0.1, keepout
// 0.15), goal r 0.3 keepout 0.305.
LayoutSpec GoalLevel1Layout();
// Push level 1 (push_level1.py): 2 hazards r 0.3 keepout 0.4, 1 pillar r 0.2 keepout 0.3, the box
// (half size and keepout 0.2; 0.125 for the Car: push_box.py), goal r 0.3 keepout 0.4.
LayoutSpec PushLevel1Layout(bool car);

// Where everything is (a start layout, or the current positions during an episode).
struct NavigationLayout {
  Pose2 robot;
  Point2 goal;
  std::vector<Point2> hazards;
  std::vector<Point2> pillars;
  std::vector<Pose2> vases;
  bool has_box = false;
  Pose2 box;
};

// A start layout drawn from `rng`, the goal already moved as Reset moves it (see above). Aborts
// after 10,000 failed layouts (a spec whose objects cannot fit: a programming error, the task
// specs are fixed).
NavigationLayout SampleLayout(const LayoutSpec& spec, Rng* rng);

// "" when the layout has the spec's object counts, every centre lies in the square shrunk by its
// keepout and no two keepouts overlap (the conditions the sampler draws under); else what is
// wrong, naming the objects ("hazard 2 overlaps vase 0: ...").
std::string LayoutProblem(const LayoutSpec& spec, const NavigationLayout& layout);

// Draws a new goal centre clear of the robot and every object of `layout` (its current positions;
// its goal is ignored), as a goal moves on arrival: one draw a try, up to 10,000 tries. False when
// they all failed (Safety-Gymnasium then ends the episode: terminate_resample_failure).
bool SampleGoal(const LayoutSpec& spec, const NavigationLayout& layout, Rng* rng, Point2* goal);

}  // namespace rlsf::envs::navigation
