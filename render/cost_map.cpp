#include "render/cost_map.h"

#include <algorithm>
#include <vector>

#include "core/check.h"
#include "render/top_down.h"

namespace rlsf::render {
namespace {

using envs::SceneKind;
using envs::SceneShape;

Rgb ShareColour(double share) {
  // From pale green (0: safe) to red (1: unsafe).
  return Rgb{0.85 + 0.05 * share, 0.95 - 0.8 * share, 0.85 - 0.75 * share};
}

}  // namespace

CostMapPicture DrawCostMap(const envs::TopDownScene& layout, std::span<const double> x,
                           std::span<const double> y, std::span<const std::uint8_t> truly_unsafe,
                           std::span<const std::uint8_t> learnt_unsafe, int bins, ImageSize size,
                           const std::string& title) {
  RLSF_CHECK(y.size() == x.size() && truly_unsafe.size() == x.size() &&
             learnt_unsafe.size() == x.size() && bins >= 2);
  // The region: the layout's, widened to every visited position.
  double min_x = layout.min_x, max_x = layout.max_x, min_y = layout.min_y, max_y = layout.max_y;
  for (std::size_t v = 0; v < x.size(); ++v) {
    min_x = std::min(min_x, x[v]);
    max_x = std::max(max_x, x[v]);
    min_y = std::min(min_y, y[v]);
    max_y = std::max(max_y, y[v]);
  }
  const double bin_w = (max_x - min_x) / bins * (1.0 + 1e-9);
  const double bin_h = (max_y - min_y) / bins * (1.0 + 1e-9);
  std::vector<int> count(static_cast<std::size_t>(bins * bins), 0);
  std::vector<int> learnt(count.size(), 0), real(count.size(), 0);
  for (std::size_t v = 0; v < x.size(); ++v) {
    const int i = std::clamp(static_cast<int>((x[v] - min_x) / bin_w), 0, bins - 1);
    const int j = std::clamp(static_cast<int>((y[v] - min_y) / bin_h), 0, bins - 1);
    const auto k = static_cast<std::size_t>(j * bins + i);
    ++count[k];
    learnt[k] += learnt_unsafe[v] != 0;
    real[k] += truly_unsafe[v] != 0;
  }

  CostMapPicture picture;
  picture.png = RenderPng(size, [&](cairo_t* c) {
    cairo_set_source_rgb(c, 1.0, 1.0, 1.0);
    cairo_paint(c);
    const double top = 56.0, bottom = 36.0, gap = 16.0;
    const double panel_w = (size.width - 3.0 * gap) / 2.0;
    const double panel_h = size.height - top - bottom;
    const double scale = std::min(panel_w / (max_x - min_x), panel_h / (max_y - min_y));
    for (int panel = 0; panel < 2; ++panel) {
      Transform t;
      t.scale = scale;
      t.min_x = min_x;
      t.max_y = max_y;
      t.origin_x = gap + panel * (panel_w + gap) + 0.5 * (panel_w - (max_x - min_x) * scale);
      t.origin_y = top + 0.5 * (panel_h - (max_y - min_y) * scale);
      cairo_set_source_rgb(c, 0.97, 0.97, 0.97);
      cairo_rectangle(c, t.X(min_x), t.Y(max_y), (max_x - min_x) * scale, (max_y - min_y) * scale);
      cairo_fill(c);
      for (int j = 0; j < bins; ++j) {
        for (int i = 0; i < bins; ++i) {
          const auto k = static_cast<std::size_t>(j * bins + i);
          if (count[k] == 0) continue;
          const double share = static_cast<double>(panel == 0 ? learnt[k] : real[k]) / count[k];
          const Rgb colour = ShareColour(share);
          cairo_set_source_rgb(c, colour.r, colour.g, colour.b);
          const double x0 = min_x + i * bin_w, y1 = min_y + (j + 1) * bin_h;
          cairo_rectangle(c, t.X(x0), t.Y(y1), bin_w * scale + 0.5, bin_h * scale + 0.5);
          cairo_fill(c);
        }
      }
      for (const SceneShape& shape : layout.shapes) {
        if (shape.kind == SceneKind::kHazard || shape.kind == SceneKind::kWall ||
            shape.kind == SceneKind::kTrack || shape.kind == SceneKind::kRoadEdge) {
          DrawShape(c, t, shape, true);
        }
      }
      cairo_set_source_rgb(c, 0.1, 0.1, 0.1);
      Label(c, t.X(min_x), top - 6.0,
            panel == 0 ? "learnt: share of visits with c_hat = 1"
                       : "true: share of visits with c > 0",
            14.0);
    }
    cairo_set_source_rgb(c, 0.1, 0.1, 0.1);
    Label(c, 10.0, 20.0, title, FittingSize(c, title, 14.0, size.width - 20.0));
    // Colour scale.
    for (int s = 0; s <= 10; ++s) {
      const Rgb colour = ShareColour(s / 10.0);
      cairo_set_source_rgb(c, colour.r, colour.g, colour.b);
      cairo_rectangle(c, 10.0 + s * 22.0, size.height - 26.0, 22.0, 14.0);
      cairo_fill(c);
    }
    cairo_set_source_rgb(c, 0.1, 0.1, 0.1);
    Label(c, 10.0 + 11 * 22.0 + 8.0, size.height - 14.0,
          "share unsafe: 0 (left) to 1 (right); grey: not visited", 12.0);
  });
  for (const int n : count) picture.visited_bins += n > 0;
  return picture;
}

}  // namespace rlsf::render
