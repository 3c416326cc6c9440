#include <cpsm/render/png.hpp>

#include <cairo.h>
#include <librsvg/rsvg.h>

#include <cmath>
#include <memory>
#include <stdexcept>

namespace cpsm {

namespace {

cairo_status_t append(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

std::runtime_error error_of(GError* error, const char* what) {
  std::string message = std::string(what) + (error ? std::string(": ") + error->message : std::string());
  if (error) g_error_free(error);
  return std::runtime_error(message);
}

}  // namespace

std::string svg_to_png(const std::string& svg, double scale) {
  if (!(scale > 0)) throw std::invalid_argument("svg_to_png: scale must be > 0");
  GError* error = nullptr;
  std::unique_ptr<RsvgHandle, decltype(&g_object_unref)> handle(
      rsvg_handle_new_from_data(reinterpret_cast<const guint8*>(svg.data()), svg.size(), &error), g_object_unref);
  if (!handle) throw error_of(error, "cannot read the SVG");
  double width = 0, height = 0;
  if (!rsvg_handle_get_intrinsic_size_in_pixels(handle.get(), &width, &height)) {
    throw std::runtime_error("the SVG has no size in pixels");
  }
  // Cairo's image surfaces hold at most 32767 pixels a side.
  const double pw = std::ceil(width * scale), ph = std::ceil(height * scale);
  if (!(pw >= 1 && ph >= 1 && pw <= 32767 && ph <= 32767)) {
    throw std::invalid_argument("svg_to_png: the picture must be 1 to 32767 pixels a side");
  }
  const int w = static_cast<int>(pw), h = static_cast<int>(ph);
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> surface(
      cairo_image_surface_create(CAIRO_FORMAT_ARGB32, w, h), cairo_surface_destroy);
  std::unique_ptr<cairo_t, decltype(&cairo_destroy)> cr(cairo_create(surface.get()), cairo_destroy);
  const RsvgRectangle viewport{0, 0, width * scale, height * scale};
  if (!rsvg_handle_render_document(handle.get(), cr.get(), &viewport, &error)) {
    throw error_of(error, "cannot draw the SVG");
  }
  std::string png;
  if (cairo_surface_write_to_png_stream(surface.get(), append, &png) != CAIRO_STATUS_SUCCESS) {
    throw std::runtime_error("cannot encode the PNG");
  }
  return png;
}

}  // namespace cpsm
