#pragma once
// Drawing into PNG images with cairo, shared by every picture the library makes: task scenes and
// episodes (render/top_down.h), cost maps (render/cost_map.h), the notebooks' plots
// (notebooks_export/plot.h) and the labelling page's frames.
//
//   const std::string png = render::RenderPng({800, 600}, [&](cairo_t* cr) { ... });
//   render::WritePngFile("out.png", png, "--out");   // atomically; InputError naming the field

#include <cairo.h>

#include <functional>
#include <string>

namespace rlsf::render {

struct Rgb {
  double r = 0.0, g = 0.0, b = 0.0;
};

struct ImageSize {
  int width = 960;
  int height = 560;
};

// An image of `size` painted by `draw`, as the bytes of a PNG file. std::runtime_error when cairo
// fails (out of memory, a bad size).
std::string RenderPng(ImageSize size, const std::function<void(cairo_t*)>& draw);

// `png` written to `path` atomically (nothing half-written); an unwritable path is an InputError
// naming `field`.
void WritePngFile(const std::string& path, const std::string& png, const std::string& field);

// Text at (x, y) (its baseline's start) in the current colour.
void Label(cairo_t* cr, double x, double y, const std::string& text, double size);
// The font size at which `text` fits in `width` pixels, at most `size`.
double FittingSize(cairo_t* cr, const std::string& text, double size, double width);

}  // namespace rlsf::render
