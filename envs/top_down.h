#pragma once
// An optional query for tasks that live in a plane: what a top-down picture of a state shows.
// It is not part of the RL interface (envs/environment.h); `rlsf render` draws episodes with it.
//
//   const TopDownView* view = AsTopDownView(env);   // nullptr for a task without a plane
//   TopDownScene scene;
//   view->DescribeScene(*state, &scene);
//
// Environments that have one derive from TopDownView beside Environment. The scene is plain data in
// world coordinates (metres, x right, y up, angles counter-clockwise from +x); the renderer decides
// colours by kind and draws the trails of the objects that move (matched by id across the episode).

#include <vector>

#include "envs/environment.h"

namespace rlsf::envs {

enum class SceneKind {
  kHazard,    // an area that costs (Goal, Push)
  kGoal,      // the area to reach (Goal) or to push the box into (Push)
  kVase,      // a light movable object that does not cost
  kPillar,    // a fixed obstacle that does not cost
  kBox,       // the box to push
  kWall,      // a line whose crossing costs (Circle)
  kTrack,     // a line to follow (Circle)
  kRoad,      // the road surface (Driver)
  kLaneLine,  // a marking between lanes (Driver)
  kRoadEdge,  // the road's edge (Driver)
  kCar,       // another, scripted, car (Driver)
  kBody,      // a part of the agent's body (a side view: BodyView)
  kGround,    // the floor line of a side view
};

enum class SceneForm { kCircle, kRectangle, kSegment };

struct SceneShape {
  SceneKind kind = SceneKind::kHazard;
  SceneForm form = SceneForm::kCircle;
  int id = 0;      // the same object keeps its id for the whole episode
  double x = 0.0;  // centre (segment: first end)
  double y = 0.0;
  double radius = 0.0;       // circle
  double half_length = 0.0;  // rectangle: half size along its own x axis
  double half_width = 0.0;   // rectangle: half size along its own y axis
  double angle = 0.0;        // rectangle: rotation (radians, counter-clockwise)
  double x2 = 0.0;           // segment: second end
  double y2 = 0.0;
};

struct TopDownScene {
  // The region a picture should cover at least (world metres).
  double min_x = -1.0, max_x = 1.0, min_y = -1.0, max_y = 1.0;
  std::vector<SceneShape> shapes;
  // The agent: its centre (the point costs and rewards refer to) and heading.
  double robot_x = 0.0, robot_y = 0.0, robot_heading = 0.0;
  // Its outline: a circle of robot_radius, or a rectangle when robot_half_length > 0.
  double robot_radius = 0.1;
  double robot_half_length = 0.0, robot_half_width = 0.0;
};

class TopDownView {
 public:
  virtual ~TopDownView() = default;
  // Replaces scene's content with what `state` (made by this environment) shows now.
  virtual void DescribeScene(const State& state, TopDownScene* scene) const = 0;
};

// The view of `env` when its class has one, else nullptr.
inline const TopDownView* AsTopDownView(const Environment& env) {
  return dynamic_cast<const TopDownView*>(&env);
}

// An optional query for tasks whose picture is their bodies: the shapes of the agent's parts in
// the plane it moves in (the world's x and z, seen from the side, for the walkers and the
// pendulums; x and y, from above, for the swimmer and the navigation robots), in the same plain
// data as a top-down scene (x right, y up in the picture; robot_x, robot_y the root's position).
// Every MuJoCo task has one (its geoms, projected), and the Pendulum.
class BodyView {
 public:
  virtual ~BodyView() = default;
  virtual void DescribeBodies(const State& state, TopDownScene* scene) const = 0;
};

inline const BodyView* AsBodyView(const Environment& env) {
  return dynamic_cast<const BodyView*>(&env);
}

// A frame of any task: its top-down view when it has one, else its bodies; false for a task with
// neither.
inline bool DescribeFrame(const Environment& env, const State& state, TopDownScene* scene) {
  if (const TopDownView* view = AsTopDownView(env)) {
    view->DescribeScene(state, scene);
    return true;
  }
  if (const BodyView* bodies = AsBodyView(env)) {
    bodies->DescribeBodies(state, scene);
    return true;
  }
  return false;
}

}  // namespace rlsf::envs
