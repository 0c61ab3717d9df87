#include "notebooks_export/plot.h"

#include <cairo.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <set>
#include <string>

namespace rlsf::notebooks_export {
namespace {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint32_t> pixels;  // 0x00RRGGBB, row by row

  int Count(std::uint32_t rgb, int tolerance = 3) const {
    int count = 0;
    for (const std::uint32_t p : pixels) {
      const int dr = static_cast<int>((p >> 16) & 0xFF) - static_cast<int>((rgb >> 16) & 0xFF);
      const int dg = static_cast<int>((p >> 8) & 0xFF) - static_cast<int>((rgb >> 8) & 0xFF);
      const int db = static_cast<int>(p & 0xFF) - static_cast<int>(rgb & 0xFF);
      if (std::abs(dr) <= tolerance && std::abs(dg) <= tolerance && std::abs(db) <= tolerance) {
        ++count;
      }
    }
    return count;
  }
  std::size_t Colours() const {
    return std::set<std::uint32_t>(pixels.begin(), pixels.end()).size();
  }
};

struct Reader {
  const std::string* bytes;
  std::size_t offset = 0;
};

cairo_status_t ReadBytes(void* closure, unsigned char* data, unsigned int length) {
  auto* reader = static_cast<Reader*>(closure);
  if (reader->offset + length > reader->bytes->size()) return CAIRO_STATUS_READ_ERROR;
  std::memcpy(data, reader->bytes->data() + reader->offset, length);
  reader->offset += length;
  return CAIRO_STATUS_SUCCESS;
}

// Decodes PNG bytes with cairo's own reader.
Image Decode(const std::string& png) {
  Reader reader{&png};
  cairo_surface_t* surface = cairo_image_surface_create_from_png_stream(ReadBytes, &reader);
  Image image;
  if (cairo_surface_status(surface) == CAIRO_STATUS_SUCCESS) {
    image.width = cairo_image_surface_get_width(surface);
    image.height = cairo_image_surface_get_height(surface);
    const int stride = cairo_image_surface_get_stride(surface);
    const unsigned char* data = cairo_image_surface_get_data(surface);
    for (int y = 0; y < image.height; ++y) {
      const auto* row = reinterpret_cast<const std::uint32_t*>(data + y * stride);
      for (int x = 0; x < image.width; ++x) image.pixels.push_back(row[x] & 0xFFFFFF);
    }
  }
  cairo_surface_destroy(surface);
  return image;
}

constexpr std::uint32_t kFirstColour = 0x1F77B4;   // matplotlib's C0
constexpr std::uint32_t kSecondColour = 0xFF7F0E;  // C1

TEST(Plot, ALineChartIsAPngWithItsSeriesColours) {
  LineChart chart;
  chart.title = "Episode return";
  chart.x_label = "environment steps";
  chart.y_label = "return";
  chart.series.push_back({"run a", {0, 1000, 2000, 3000}, {-900, -800, kNaN, -600}, {}, {}});
  chart.series.push_back({"run b (2 seeds)",
                          {0, 1000, 2000},
                          {-950, -850, -750},
                          {-990, -900, -800},
                          {-910, -800, -700}});
  chart.reference_y = -700.0;
  chart.reference_label = "cost limit -700";
  const std::string png = RenderPng(chart, {640, 400});
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  const Image image = Decode(png);
  EXPECT_EQ(image.width, 640);
  EXPECT_EQ(image.height, 400);
  EXPECT_GT(image.Count(0xFFFFFF), 10000);       // the background
  EXPECT_GT(image.Count(kFirstColour, 2), 100);  // the first line, its markers, its legend entry
  EXPECT_GT(image.Count(kSecondColour, 2), 100);
  EXPECT_GT(image.Colours(), 50u);  // text, grid, band: not a flat image
}

TEST(Plot, NonFinitePointsAreSkippedAndALonePointIsStillDrawn) {
  LineChart chart;
  chart.title = "lambda";
  chart.series.push_back({"only one finite point", {0, 1, 2}, {kNaN, 3.0, kNaN}, {}, {}});
  const Image image = Decode(RenderPng(chart, {400, 300}));
  EXPECT_EQ(image.width, 400);
  EXPECT_GT(image.Count(kFirstColour, 2), 20);  // its marker and the legend's line
}

TEST(Plot, AnEmptyChartStillHasAxes) {
  const Image image = Decode(RenderPng(LineChart{}, {300, 200}));
  EXPECT_EQ(image.height, 200);
  EXPECT_GT(image.Colours(), 2u);
}

TEST(Plot, AMarkerChartDrawsLabelledPointsWithErrorBars) {
  MarkerChart chart;
  chart.title = "Threshold bonus";
  chart.x_label = "violation rate";
  chart.y_label = "return";
  chart.series.push_back(
      {"", {{0.2, -50, kNaN, kNaN, "\u03b4=0"}, {0.05, -80, 0.01, 10, "\u03b4=0.5"}}, true});
  chart.series.push_back({"other", {{0.1, -60, 0.02, 5, "\u03b4=1"}}, false});
  const Image image = Decode(RenderPng(chart));
  EXPECT_EQ(image.width, 960);
  EXPECT_EQ(image.height, 560);
  EXPECT_GT(image.Count(kFirstColour, 2), 60);  // two markers of radius 5 and the error bars
  EXPECT_GT(image.Count(kSecondColour, 2), 30);
}

TEST(Plot, StudyChartsHaveASeriesPerSeriesName) {
  Study study;
  study.title = "t";
  study.numeric_order = true;
  StudyPoint a{"s1", "\u03b4=0", 0.0, {0.1, kNaN, 1}, {-5, kNaN, 1}};
  StudyPoint b{"s1", "\u03b4=1", 1.0, {0.2, 0.01, 2}, {-4, 1.0, 2}};
  StudyPoint c{"s2", "\u03b4=0", 0.0, {0.3, kNaN, 1}, {-3, kNaN, 1}};
  study.points = {a, b, c};
  const MarkerChart chart = StudyChart(study);
  ASSERT_EQ(chart.series.size(), 2u);
  EXPECT_EQ(chart.series[0].markers.size(), 2u);
  EXPECT_TRUE(chart.series[0].joined);
  EXPECT_EQ(chart.series[0].markers[1].y_error, 1.0);
  EXPECT_EQ(chart.series[1].label, "s2");
}

}  // namespace
}  // namespace rlsf::notebooks_export
