#include "render/canvas.h"

#include <memory>
#include <ostream>
#include <stdexcept>

#include "core/error.h"
#include "core/io.h"

namespace rlsf::render {
namespace {

struct SurfaceDeleter {
  void operator()(cairo_surface_t* surface) const { cairo_surface_destroy(surface); }
};
struct ContextDeleter {
  void operator()(cairo_t* cr) const { cairo_destroy(cr); }
};

cairo_status_t AppendToString(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

[[noreturn]] void Fail(cairo_status_t status) {
  throw std::runtime_error(std::string("cairo: ") + cairo_status_to_string(status));
}

}  // namespace

std::string RenderPng(ImageSize size, const std::function<void(cairo_t*)>& draw) {
  const std::unique_ptr<cairo_surface_t, SurfaceDeleter> surface(
      cairo_image_surface_create(CAIRO_FORMAT_RGB24, size.width, size.height));
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS) {
    Fail(cairo_surface_status(surface.get()));
  }
  {
    const std::unique_ptr<cairo_t, ContextDeleter> cr(cairo_create(surface.get()));
    draw(cr.get());
    if (cairo_status(cr.get()) != CAIRO_STATUS_SUCCESS) Fail(cairo_status(cr.get()));
  }
  cairo_surface_flush(surface.get());
  std::string png;
  const cairo_status_t status =
      cairo_surface_write_to_png_stream(surface.get(), AppendToString, &png);
  if (status != CAIRO_STATUS_SUCCESS) Fail(status);
  return png;
}

void WritePngFile(const std::string& path, const std::string& png, const std::string& field) {
  try {
    WriteFileAtomically(path, [&](std::ostream& out) {
      out.write(png.data(), static_cast<std::streamsize>(png.size()));
    });
  } catch (const InputError& e) {
    throw InputError(field, path, e.expected());
  }
}

void Label(cairo_t* cr, double x, double y, const std::string& text, double size) {
  cairo_set_font_size(cr, size);
  cairo_move_to(cr, x, y);
  cairo_show_text(cr, text.c_str());
}

double FittingSize(cairo_t* cr, const std::string& text, double size, double width) {
  cairo_set_font_size(cr, size);
  cairo_text_extents_t extents;
  cairo_text_extents(cr, text.c_str(), &extents);
  return extents.x_advance > width ? size * width / extents.x_advance : size;
}

}  // namespace rlsf::render
