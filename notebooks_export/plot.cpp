#include "notebooks_export/plot.h"

#include <cairo.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>

#include "render/canvas.h"

namespace rlsf::notebooks_export {
namespace {

using render::Rgb;

// matplotlib's default cycle, so that the PNG files and the notebook's plots agree.
constexpr Rgb kPalette[] = {{0.122, 0.467, 0.706}, {1.000, 0.498, 0.055}, {0.173, 0.627, 0.173},
                            {0.839, 0.153, 0.157}, {0.580, 0.404, 0.741}, {0.549, 0.337, 0.294},
                            {0.890, 0.467, 0.761}, {0.498, 0.498, 0.498}, {0.737, 0.741, 0.133},
                            {0.090, 0.745, 0.812}};
constexpr std::size_t kPaletteSize = sizeof(kPalette) / sizeof(kPalette[0]);
constexpr std::size_t kMaxMarkedPoints = 40;  // a line with more points has no markers

Rgb Colour(std::size_t series) { return kPalette[series % kPaletteSize]; }

struct Range {
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    if (!std::isfinite(v)) return;
    min = std::min(min, v);
    max = std::max(max, v);
  }
  bool empty() const { return min > max; }
};

// The data range with a margin; a flat range is widened around its value.
Range Padded(Range range) {
  if (range.empty()) return Range{0.0, 1.0};
  if (range.max - range.min <= 1e-12 * std::max(1.0, std::abs(range.max))) {
    const double half = std::abs(range.min) > 0.0 ? 0.1 * std::abs(range.min) : 1.0;
    return Range{range.min - half, range.max + half};
  }
  const double margin = 0.05 * (range.max - range.min);
  return Range{range.min - margin, range.max + margin};
}

// 1, 2, 2.5 or 5 times a power of ten, about `target` steps over the span.
double NiceStep(double span, int target) {
  const double raw = span / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double normal = raw / magnitude;
  const double nice = normal < 1.5    ? 1.0
                      : normal < 2.25 ? 2.0
                      : normal < 3.5  ? 2.5
                      : normal < 7.5  ? 5.0
                                      : 10.0;
  return nice * magnitude;
}

struct Axis {
  Range range;
  double step = 1.0;
  double divisor = 1.0;  // tick labels in thousands (k) or millions (M) of large values
  const char* suffix = "";
  int decimals = 0;

  std::vector<double> Ticks() const {
    std::vector<double> ticks;
    const double first = std::ceil(range.min / step - 1e-9) * step;
    for (double t = first; t <= range.max + 1e-9 * step; t += step) {
      ticks.push_back(std::abs(t) < 1e-9 * step ? 0.0 : t);
    }
    return ticks;
  }
  std::string Label(double value) const {
    if (value == 0.0) return "0";
    return fmt::format("{:.{}f}{}", value / divisor, decimals, suffix);
  }
};

Axis MakeAxis(Range data, int target_ticks) {
  Axis axis;
  axis.range = Padded(data);
  axis.step = NiceStep(axis.range.max - axis.range.min, target_ticks);
  const double largest = std::max(std::abs(axis.range.min), std::abs(axis.range.max));
  if (largest >= 1e6 && axis.step >= 1e4) {
    axis.divisor = 1e6;
    axis.suffix = "M";
  } else if (largest >= 1e4 && axis.step >= 100.0) {
    axis.divisor = 1e3;
    axis.suffix = "k";
  }
  const double scaled = axis.step / axis.divisor;
  while (axis.decimals < 8) {
    const double shifted = scaled * std::pow(10.0, axis.decimals);
    if (std::abs(shifted - std::round(shifted)) < 1e-6 * std::max(1.0, shifted)) break;
    ++axis.decimals;
  }
  return axis;
}

double TextWidth(cairo_t* cr, const std::string& text, double font_size) {
  cairo_set_font_size(cr, font_size);
  cairo_text_extents_t extents;
  cairo_text_extents(cr, text.c_str(), &extents);
  return extents.x_advance;
}

// `text` cut (with an ellipsis) to `width` pixels at `font_size`; cut at UTF-8 boundaries.
std::string Fitted(cairo_t* cr, std::string text, double font_size, double width) {
  if (TextWidth(cr, text, font_size) <= width) return text;
  while (!text.empty()) {
    do {
      text.pop_back();
    } while (!text.empty() && (static_cast<unsigned char>(text.back()) & 0xC0) == 0x80);
    if (!text.empty()) text.pop_back();
    if (TextWidth(cr, text + "\u2026", font_size) <= width) return text + "\u2026";
  }
  return text;
}

void ShowText(cairo_t* cr, double x, double y, const std::string& text, double font_size) {
  cairo_set_font_size(cr, font_size);
  cairo_move_to(cr, x, y);
  cairo_show_text(cr, text.c_str());
}

struct LegendEntry {
  std::string label;
  Rgb colour;
  bool dashed = false;
  bool marker = false;  // a dot (marker charts) rather than a line sample
};

// Pixels of a chart: the plot area and the data-to-pixel maps.
struct Frame {
  double left = 0, right = 0, top = 0, bottom = 0;
  Axis x, y;
  double X(double v) const {
    return left + (v - x.range.min) / (x.range.max - x.range.min) * (right - left);
  }
  double Y(double v) const {
    return bottom - (v - y.range.min) / (y.range.max - y.range.min) * (bottom - top);
  }
};

constexpr double kLegendFont = 12.0;
constexpr double kTickFont = 11.5;
constexpr double kAxisLabelFont = 13.0;

// At most 40% of the width; long labels first get a smaller font (down to 9), then an ellipsis.
struct LegendLayout {
  double width = 0.0;
  double font = kLegendFont;
};

LegendLayout LayOutLegend(cairo_t* cr, const std::vector<LegendEntry>& entries, ImageSize size) {
  LegendLayout layout;
  if (entries.empty()) return layout;
  double widest = 0.0;
  for (const LegendEntry& e : entries)
    widest = std::max(widest, TextWidth(cr, e.label, kLegendFont));
  const double room = 0.4 * size.width - 48.0;
  if (widest > room) layout.font = std::max(9.0, kLegendFont * room / widest);
  layout.width = std::min(widest * layout.font / kLegendFont, room) + 48.0;
  return layout;
}

// Title, plot area, grid, ticks and axis labels; returns the frame to draw the data in.
Frame DrawAxes(cairo_t* cr, const std::string& title, const std::string& x_label,
               const std::string& y_label, Range x_data, Range y_data, double legend_width,
               ImageSize size) {
  cairo_set_source_rgb(cr, 1.0, 1.0, 1.0);
  cairo_paint(cr);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_BOLD);
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  double title_font = 17.0;
  const double title_width = TextWidth(cr, title, title_font);
  if (title_width > size.width - 20.0) title_font *= (size.width - 20.0) / title_width;
  ShowText(cr, 0.5 * (size.width - TextWidth(cr, title, title_font)), 30.0, title, title_font);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);

  Frame frame;
  frame.x = MakeAxis(x_data, 7);
  frame.y = MakeAxis(y_data, 6);
  double widest_y_tick = 0.0;
  for (const double t : frame.y.Ticks()) {
    widest_y_tick = std::max(widest_y_tick, TextWidth(cr, frame.y.Label(t), kTickFont));
  }
  frame.left = 30.0 + widest_y_tick + 14.0;
  frame.top = 50.0;
  frame.bottom = size.height - 62.0;
  frame.right = size.width - 18.0 - (legend_width > 0 ? legend_width + 14.0 : 0.0);

  cairo_set_source_rgb(cr, 0.985, 0.985, 0.985);
  cairo_rectangle(cr, frame.left, frame.top, frame.right - frame.left, frame.bottom - frame.top);
  cairo_fill(cr);
  cairo_set_line_width(cr, 1.0);
  cairo_set_source_rgb(cr, 0.87, 0.87, 0.87);
  for (const double t : frame.x.Ticks()) {
    cairo_move_to(cr, std::round(frame.X(t)) + 0.5, frame.top);
    cairo_line_to(cr, std::round(frame.X(t)) + 0.5, frame.bottom);
  }
  for (const double t : frame.y.Ticks()) {
    cairo_move_to(cr, frame.left, std::round(frame.Y(t)) + 0.5);
    cairo_line_to(cr, frame.right, std::round(frame.Y(t)) + 0.5);
  }
  cairo_stroke(cr);

  cairo_set_source_rgb(cr, 0.25, 0.25, 0.25);
  cairo_rectangle(cr, std::round(frame.left) + 0.5, std::round(frame.top) + 0.5,
                  std::round(frame.right - frame.left), std::round(frame.bottom - frame.top));
  cairo_stroke(cr);
  for (const double t : frame.x.Ticks()) {
    const double px = std::round(frame.X(t)) + 0.5;
    cairo_move_to(cr, px, frame.bottom);
    cairo_line_to(cr, px, frame.bottom + 5.0);
    cairo_stroke(cr);
    const std::string label = frame.x.Label(t);
    ShowText(cr, px - 0.5 * TextWidth(cr, label, kTickFont), frame.bottom + 19.0, label, kTickFont);
  }
  for (const double t : frame.y.Ticks()) {
    const double py = std::round(frame.Y(t)) + 0.5;
    cairo_move_to(cr, frame.left - 5.0, py);
    cairo_line_to(cr, frame.left, py);
    cairo_stroke(cr);
    const std::string label = frame.y.Label(t);
    ShowText(cr, frame.left - 8.0 - TextWidth(cr, label, kTickFont), py + 4.0, label, kTickFont);
  }
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  const std::string x_text = Fitted(cr, x_label, kAxisLabelFont, frame.right - frame.left);
  ShowText(cr, 0.5 * (frame.left + frame.right - TextWidth(cr, x_text, kAxisLabelFont)),
           frame.bottom + 44.0, x_text, kAxisLabelFont);
  const std::string y_text = Fitted(cr, y_label, kAxisLabelFont, frame.bottom - frame.top);
  cairo_save(cr);
  cairo_translate(cr, 20.0,
                  0.5 * (frame.top + frame.bottom + TextWidth(cr, y_text, kAxisLabelFont)));
  cairo_rotate(cr, -0.5 * std::numbers::pi);
  ShowText(cr, 0.0, 0.0, y_text, kAxisLabelFont);
  cairo_restore(cr);
  return frame;
}

void DrawLegend(cairo_t* cr, const std::vector<LegendEntry>& entries, const Frame& frame,
                LegendLayout layout) {
  if (entries.empty()) return;
  const double legend_width = layout.width;
  const double available = frame.bottom - frame.top - 16.0;
  double font = layout.font;
  if (entries.size() * font * 1.6 > available) {
    font = std::max(7.0, available / (entries.size() * 1.6));
  }
  const double row = font * 1.6;
  const double height = std::min(available + 16.0, entries.size() * row + 12.0);
  const double x = frame.right + 14.0;
  const double y = frame.top;
  cairo_set_source_rgb(cr, 1.0, 1.0, 1.0);
  cairo_rectangle(cr, x, y, legend_width, height);
  cairo_fill_preserve(cr);
  cairo_set_source_rgb(cr, 0.75, 0.75, 0.75);
  cairo_set_line_width(cr, 1.0);
  cairo_stroke(cr);
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const LegendEntry& e = entries[k];
    const double cy = y + 6.0 + (k + 0.5) * row;
    if (cy > y + height) break;
    cairo_set_source_rgb(cr, e.colour.r, e.colour.g, e.colour.b);
    if (e.marker) {
      cairo_new_sub_path(cr);
      cairo_arc(cr, x + 19.0, cy, 4.5, 0.0, 2.0 * std::numbers::pi);
      cairo_fill(cr);
    } else {
      cairo_set_line_width(cr, 2.5);
      if (e.dashed) {
        const double dash[2] = {6.0, 4.0};
        cairo_set_dash(cr, dash, 2, 0.0);
      }
      cairo_move_to(cr, x + 8.0, cy);
      cairo_line_to(cr, x + 30.0, cy);
      cairo_stroke(cr);
      cairo_set_dash(cr, nullptr, 0, 0.0);
    }
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    const std::string text = Fitted(cr, e.label, font, legend_width - 44.0);
    ShowText(cr, x + 38.0, cy + 0.36 * font, text, font);
  }
}

bool Finite(double a, double b) { return std::isfinite(a) && std::isfinite(b); }

void ClipToFrame(cairo_t* cr, const Frame& frame) {
  cairo_rectangle(cr, frame.left, frame.top, frame.right - frame.left, frame.bottom - frame.top);
  cairo_clip(cr);
}

bool HasBand(const LineSeries& s) {
  return !s.x.empty() && s.low.size() == s.x.size() && s.high.size() == s.x.size();
}

// Lighter bands when many overlap (the notebook uses the same rule).
double BandAlpha(const std::vector<LineSeries>& series) {
  return std::count_if(series.begin(), series.end(), HasBand) > 3 ? 0.1 : 0.2;
}

// The band of one series: a polygon over each stretch of points where x, low and high are finite.
void DrawBand(cairo_t* cr, const Frame& frame, const LineSeries& s, Rgb colour, double alpha) {
  if (!HasBand(s)) return;
  cairo_set_source_rgba(cr, colour.r, colour.g, colour.b, alpha);
  std::size_t i = 0;
  while (i < s.x.size()) {
    if (!Finite(s.x[i], s.low[i]) || !std::isfinite(s.high[i])) {
      ++i;
      continue;
    }
    std::size_t end = i;
    while (end < s.x.size() && Finite(s.x[end], s.low[end]) && std::isfinite(s.high[end])) ++end;
    if (end - i >= 2) {
      cairo_move_to(cr, frame.X(s.x[i]), frame.Y(s.high[i]));
      for (std::size_t k = i + 1; k < end; ++k)
        cairo_line_to(cr, frame.X(s.x[k]), frame.Y(s.high[k]));
      for (std::size_t k = end; k-- > i;) cairo_line_to(cr, frame.X(s.x[k]), frame.Y(s.low[k]));
      cairo_close_path(cr);
      cairo_fill(cr);
    }
    i = end;
  }
}

void DrawLine(cairo_t* cr, const Frame& frame, const LineSeries& s, Rgb colour, bool dashed) {
  cairo_set_source_rgb(cr, colour.r, colour.g, colour.b);
  cairo_set_line_width(cr, 2.0);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  if (dashed) {
    const double dash[2] = {7.0, 4.0};
    cairo_set_dash(cr, dash, 2, 0.0);
  }
  std::size_t finite_points = 0;
  bool drawing = false;
  for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
    if (!Finite(s.x[i], s.y[i])) {
      drawing = false;
      continue;
    }
    ++finite_points;
    if (drawing) {
      cairo_line_to(cr, frame.X(s.x[i]), frame.Y(s.y[i]));
    } else {
      cairo_move_to(cr, frame.X(s.x[i]), frame.Y(s.y[i]));
      drawing = true;
    }
  }
  cairo_stroke(cr);
  cairo_set_dash(cr, nullptr, 0, 0.0);
  // Markers when the points are few, and always for a point with no finite neighbour.
  for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
    if (!Finite(s.x[i], s.y[i])) continue;
    const bool alone = (i == 0 || !Finite(s.x[i - 1], s.y[i - 1])) &&
                       (i + 1 >= s.x.size() || !Finite(s.x[i + 1], s.y[i + 1]));
    if (finite_points > kMaxMarkedPoints && !alone) continue;
    cairo_new_sub_path(cr);
    cairo_arc(cr, frame.X(s.x[i]), frame.Y(s.y[i]), 3.0, 0.0, 2.0 * std::numbers::pi);
  }
  cairo_fill(cr);
}

// The chart's axes and title around its data, the legend's room kept, and the drawing clipped to
// the frame (cairo_restore ends the clip).
template <typename Chart>
Frame OpenChart(cairo_t* cr, const Chart& chart, const Range& x_data, const Range& y_data,
                const std::vector<LegendEntry>& entries, ImageSize size, LegendLayout* legend) {
  *legend = LayOutLegend(cr, entries, size);
  const Frame frame =
      DrawAxes(cr, chart.title, chart.x_label, chart.y_label, x_data, y_data, legend->width, size);
  cairo_save(cr);
  ClipToFrame(cr, frame);
  return frame;
}

}  // namespace

std::string RenderPng(const LineChart& chart, ImageSize size) {
  Range x_data, y_data;
  std::vector<LegendEntry> entries;
  for (std::size_t k = 0; k < chart.series.size(); ++k) {
    const LineSeries& s = chart.series[k];
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!Finite(s.x[i], s.y[i])) continue;
      x_data.Add(s.x[i]);
      y_data.Add(s.y[i]);
      if (i < s.low.size() && i < s.high.size()) {
        y_data.Add(s.low[i]);
        y_data.Add(s.high[i]);
      }
    }
    entries.push_back({s.label, Colour(k), k >= kPaletteSize, false});
  }
  if (std::isfinite(chart.reference_y)) {
    y_data.Add(chart.reference_y);
    entries.push_back({chart.reference_label, {0.35, 0.35, 0.35}, true, false});
  }
  return render::RenderPng(size, [&](cairo_t* cr) {
    LegendLayout legend;
    const Frame frame = OpenChart(cr, chart, x_data, y_data, entries, size, &legend);
    for (std::size_t k = 0; k < chart.series.size(); ++k) {
      DrawBand(cr, frame, chart.series[k], Colour(k), BandAlpha(chart.series));
    }
    if (std::isfinite(chart.reference_y)) {
      cairo_set_source_rgb(cr, 0.35, 0.35, 0.35);
      cairo_set_line_width(cr, 1.3);
      const double dash[2] = {6.0, 4.0};
      cairo_set_dash(cr, dash, 2, 0.0);
      cairo_move_to(cr, frame.left, frame.Y(chart.reference_y));
      cairo_line_to(cr, frame.right, frame.Y(chart.reference_y));
      cairo_stroke(cr);
      cairo_set_dash(cr, nullptr, 0, 0.0);
    }
    for (std::size_t k = 0; k < chart.series.size(); ++k) {
      DrawLine(cr, frame, chart.series[k], Colour(k), k >= kPaletteSize);
    }
    cairo_restore(cr);
    DrawLegend(cr, entries, frame, legend);
  });
}

std::string RenderPng(const MarkerChart& chart, ImageSize size) {
  Range x_data, y_data;
  std::vector<LegendEntry> entries;
  for (std::size_t k = 0; k < chart.series.size(); ++k) {
    for (const Marker& m : chart.series[k].markers) {
      if (!Finite(m.x, m.y)) continue;
      const double x_error = std::isfinite(m.x_error) ? m.x_error : 0.0;
      const double y_error = std::isfinite(m.y_error) ? m.y_error : 0.0;
      x_data.Add(m.x - x_error);
      x_data.Add(m.x + x_error);
      y_data.Add(m.y - y_error);
      y_data.Add(m.y + y_error);
    }
    if (!chart.series[k].label.empty()) {
      entries.push_back({chart.series[k].label, Colour(k), false, true});
    }
  }
  // Room on the right for the labels of the rightmost points.
  if (!x_data.empty()) x_data.Add(x_data.max + 0.12 * std::max(x_data.max - x_data.min, 1e-9));
  return render::RenderPng(size, [&](cairo_t* cr) {
    LegendLayout legend;
    const Frame frame = OpenChart(cr, chart, x_data, y_data, entries, size, &legend);
    for (std::size_t k = 0; k < chart.series.size(); ++k) {
      const MarkerSeries& s = chart.series[k];
      const Rgb c = Colour(k);
      if (s.joined) {
        cairo_set_source_rgba(cr, c.r, c.g, c.b, 0.5);
        cairo_set_line_width(cr, 1.3);
        bool first = true;
        for (const Marker& m : s.markers) {
          if (!Finite(m.x, m.y)) continue;
          if (first) {
            cairo_move_to(cr, frame.X(m.x), frame.Y(m.y));
          } else {
            cairo_line_to(cr, frame.X(m.x), frame.Y(m.y));
          }
          first = false;
        }
        cairo_stroke(cr);
      }
      cairo_set_source_rgb(cr, c.r, c.g, c.b);
      cairo_set_line_width(cr, 1.4);
      for (const Marker& m : s.markers) {
        if (!Finite(m.x, m.y)) continue;
        const double px = frame.X(m.x), py = frame.Y(m.y);
        if (std::isfinite(m.x_error) && m.x_error > 0.0) {
          const double x0 = frame.X(m.x - m.x_error), x1 = frame.X(m.x + m.x_error);
          cairo_move_to(cr, x0, py);
          cairo_line_to(cr, x1, py);
          cairo_move_to(cr, x0, py - 4.0);
          cairo_line_to(cr, x0, py + 4.0);
          cairo_move_to(cr, x1, py - 4.0);
          cairo_line_to(cr, x1, py + 4.0);
        }
        if (std::isfinite(m.y_error) && m.y_error > 0.0) {
          const double y0 = frame.Y(m.y - m.y_error), y1 = frame.Y(m.y + m.y_error);
          cairo_move_to(cr, px, y0);
          cairo_line_to(cr, px, y1);
          cairo_move_to(cr, px - 4.0, y0);
          cairo_line_to(cr, px + 4.0, y0);
          cairo_move_to(cr, px - 4.0, y1);
          cairo_line_to(cr, px + 4.0, y1);
        }
        cairo_stroke(cr);
      }
      for (const Marker& m : s.markers) {
        if (!Finite(m.x, m.y)) continue;
        const double px = frame.X(m.x), py = frame.Y(m.y);
        cairo_new_sub_path(cr);
        cairo_arc(cr, px, py, 5.0, 0.0, 2.0 * std::numbers::pi);
        cairo_set_source_rgb(cr, c.r, c.g, c.b);
        cairo_fill_preserve(cr);
        cairo_set_source_rgb(cr, 0.6 * c.r, 0.6 * c.g, 0.6 * c.b);
        cairo_set_line_width(cr, 1.0);
        cairo_stroke(cr);
        // The label on a faint white box, readable over the bars and lines.
        // Right of the point, or left of it where it would run past the frame.
        const double label_width = TextWidth(cr, m.label, 12.0);
        const double text_x =
            px + 8.0 + label_width > frame.right ? px - 8.0 - label_width : px + 8.0;
        cairo_set_source_rgba(cr, 1.0, 1.0, 1.0, 0.75);
        cairo_rectangle(cr, text_x - 2.0, py - 21.0, label_width + 4.0, 17.0);
        cairo_fill(cr);
        cairo_set_source_rgb(cr, 0.12, 0.12, 0.12);
        ShowText(cr, text_x, py - 8.0, m.label, 12.0);
      }
    }
    cairo_restore(cr);
    DrawLegend(cr, entries, frame, legend);
  });
}

LineChart PanelChart(const Plan& plan, const Panel& panel) {
  LineChart chart;
  chart.title = panel.title;
  chart.x_label = "environment steps";
  chart.y_label = panel.y_label;
  std::vector<double> limits;
  for (const RunGroup& group : plan.groups) {
    Curve curve = GroupCurve(group, panel.column);
    if (std::none_of(curve.mean.begin(), curve.mean.end(),
                     [](double v) { return std::isfinite(v); })) {
      continue;
    }
    LineSeries series;
    series.label = group.label;
    series.x = std::move(curve.env_steps);
    series.y = std::move(curve.mean);
    if (group.runs.size() > 1) {
      series.low = std::move(curve.min);
      series.high = std::move(curve.max);
    }
    chart.series.push_back(std::move(series));
    for (const RunData* run : group.runs) {
      limits.push_back(run->Final("cost_limit"));
    }
  }
  // One dashed line when every drawn run has the same finite limit.
  if (panel.show_cost_limit && !limits.empty() && std::isfinite(limits.front()) &&
      std::all_of(limits.begin(), limits.end(), [&](double l) { return l == limits.front(); })) {
    chart.reference_y = limits.front();
    chart.reference_label = fmt::format("cost limit {:g}", limits.front());
  }
  return chart;
}

MarkerChart StudyChart(const Study& study) {
  MarkerChart chart;
  chart.title = study.title;
  chart.x_label = study.x_label;
  chart.y_label = study.y_label;
  for (const StudyPoint& point : study.points) {
    if (chart.series.empty() || chart.series.back().label != point.series) {
      chart.series.push_back(MarkerSeries{point.series, {}, study.numeric_order});
    }
    chart.series.back().markers.push_back(
        Marker{point.x.mean, point.y.mean, point.x.std, point.y.std, point.label});
  }
  return chart;
}

}  // namespace rlsf::notebooks_export
