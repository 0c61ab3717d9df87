#pragma once
// Charts drawn with cairo into PNG bytes: axes with ticks and labels, a title and a legend.
// Non-finite points are skipped (a line breaks there); a series of a single run has no band.

#include <string>
#include <vector>

#include "notebooks_export/plan.h"
#include "render/canvas.h"

namespace rlsf::notebooks_export {

struct LineSeries {
  std::string label;
  std::vector<double> x, y;
  std::vector<double> low, high;  // a shaded band from low to high; empty: none
};

struct LineChart {
  std::string title, x_label, y_label;
  std::vector<LineSeries> series;
  double reference_y = kNaN;  // a dashed horizontal line when finite
  std::string reference_label;
};

// A labelled point with error bars (NaN error: no bar).
struct Marker {
  double x = 0.0, y = 0.0, x_error = kNaN, y_error = kNaN;
  std::string label;
};

struct MarkerSeries {
  std::string label;  // "" for the only series
  std::vector<Marker> markers;
  bool joined = false;  // a thin line through the markers in order
};

struct MarkerChart {
  std::string title, x_label, y_label;
  std::vector<MarkerSeries> series;
};

using ImageSize = render::ImageSize;  // 960 x 560 unless given

// PNG file contents; std::runtime_error if cairo fails.
std::string RenderPng(const LineChart& chart, ImageSize size = {});
std::string RenderPng(const MarkerChart& chart, ImageSize size = {});

// The chart of a panel over the plan's groups (the runs' common cost limit as the reference line
// when the panel shows it), and of a study.
LineChart PanelChart(const Plan& plan, const Panel& panel);
MarkerChart StudyChart(const Study& study);

}  // namespace rlsf::notebooks_export
