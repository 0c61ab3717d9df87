#pragma once
// Pictures of the tasks that live in a plane, from what each task declares of its state
// (envs::TopDownView, envs/top_down.h: the task brings its own picture): one episode from above
// (the layout, the trails of what moved, the robot's path, red where a step cost), and the pieces
// other pictures are made of (the world-to-pixel transform, one shape, the colours of the kinds).

#include <cairo.h>

#include <cstdint>
#include <string>
#include <vector>

#include "envs/environment.h"
#include "envs/top_down.h"
#include "render/canvas.h"

namespace rlsf::render {

// One episode as pictures see it.
struct TopDownEpisode {
  std::vector<envs::TopDownScene> scenes;  // (steps + 1): after Reset, then after each step
  std::vector<double> costs;               // (steps): the true cost of each step
  double episode_return = 0.0;
  double total_cost = 0.0;
  bool terminated = false;
};

// The first episode `rlsf rollout --env NAME --seed S --policy random|zero --envs 1` runs: reset
// with EpisodeSeed(seed, 0, 0), actions uniform in the bounds from the stream "rollout_policy" of
// `seed` (random) or zero.
TopDownEpisode RecordEpisode(const envs::Environment& env, const envs::TopDownView& view,
                             std::uint64_t seed, bool random);

// World to pixels: the region fitted into the drawing area, aspect kept, y up.
struct Transform {
  double scale = 1.0, origin_x = 0.0, origin_y = 0.0, min_x = 0.0, max_y = 0.0;
  double X(double x) const { return origin_x + (x - min_x) * scale; }
  double Y(double y) const { return origin_y + (max_y - y) * scale; }
};
// The episode's region (its first scene's, widened to wherever the robot went) in `size` less
// `top` and `bottom` pixels.
Transform FitRegion(const TopDownEpisode& episode, ImageSize size, double top, double bottom);

Rgb KindColour(envs::SceneKind kind);
// Painter order: surfaces (0) first, then lines (1), areas (2), objects (3).
int KindLayer(envs::SceneKind kind);
const char* KindLabel(envs::SceneKind kind);
// One object at one moment; `faded` for the places it left.
void DrawShape(cairo_t* cr, const Transform& t, const envs::SceneShape& s, bool faded);

// The whole picture of `episode`, `title` above it and a legend below.
void DrawEpisode(cairo_t* cr, const TopDownEpisode& episode, const std::string& title,
                 ImageSize size);

// One frame (of any task: envs::DescribeFrame), `caption` above it; `cost`: the background tinted
// red (the step cost).
void DrawFrame(cairo_t* cr, const envs::TopDownScene& scene, ImageSize size,
               const std::string& caption, bool cost);

// The task names whose environments have a top-down view (for messages).
std::vector<std::string> PlanarTaskNames();

}  // namespace rlsf::render
