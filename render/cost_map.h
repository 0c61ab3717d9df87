#pragma once
// The learnt unsafe region beside the true one, for a task in a plane: visited states binned by
// the robot's position; a bin's colour is the share of its visits that the classifier calls
// unsafe (left panel) and that truly cost (right), pale where nothing was visited; the layout's
// walls and hazards drawn over both. `rlsf cost-map` collects the visits
// (algorithms/learnt_cost_visits.h) and draws them with this.

#include <cstdint>
#include <span>
#include <string>

#include "envs/top_down.h"
#include "render/canvas.h"

namespace rlsf::render {

struct CostMapPicture {
  std::string png;
  int visited_bins = 0;
};

// Visit i at (x[i], y[i]), truly unsafe or not, called unsafe by the classifier or not (spans of
// one length); `bins` along each axis; `title` on top.
CostMapPicture DrawCostMap(const envs::TopDownScene& layout, std::span<const double> x,
                           std::span<const double> y, std::span<const std::uint8_t> truly_unsafe,
                           std::span<const std::uint8_t> learnt_unsafe, int bins, ImageSize size,
                           const std::string& title);

}  // namespace rlsf::render
