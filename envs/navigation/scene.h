#pragma once
// What a top-down picture of a Goal or Push layout shows (envs/top_down.h), for both engines'
// tasks: the hazards and pillars as discs, the goal, the vases and the box as squares, in a region
// 0.3 beyond the placement square. The robot is each task's own to draw.

#include "envs/navigation/layout.h"
#include "envs/top_down.h"

namespace rlsf::envs::navigation {

// Replaces scene's region and shapes with `layout`'s objects (sizes from `spec`); ids 1, 2, ...
// in the order hazards, pillars, goal, vases, box, so that an object keeps its id all episode.
void DescribeLayout(const LayoutSpec& spec, const NavigationLayout& layout, TopDownScene* scene);

}  // namespace rlsf::envs::navigation
