#pragma once
// Small pieces shared by the SVG writers (internal).
#include <cpsm/geometry/limits.hpp>
#include <cpsm/geometry/vec2.hpp>
#include <cpsm/geometry/workspace.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <fmt/format.h>
#include <iterator>
#include <string>
#include <vector>

namespace cpsm::svg {

/// Robot i's colour: the ten of the usual categorical palette first, then hues a golden angle
/// apart at three lightnesses and two saturations, so that any number of robots get distinct
/// colours (neighbours in the list differ most).
inline std::string colour(std::size_t i) {
  static const char* colours[] = {"#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e",
                                  "#17becf", "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22"};
  if (i < std::size(colours)) return colours[i];
  const std::size_t k = i - std::size(colours);
  const double hue = std::fmod(17.0 + 137.50776405 * static_cast<double>(k), 360.0);
  const double lightness = std::array{0.42, 0.30, 0.54}[k % 3];
  const double saturation = std::array{0.75, 0.55}[(k / 3) % 2];
  // HSL to RGB.
  const double c = (1 - std::abs(2 * lightness - 1)) * saturation;
  const double h = hue / 60.0;
  const double x = c * (1 - std::abs(std::fmod(h, 2.0) - 1));
  double r = 0, g = 0, b = 0;
  if (h < 1) { r = c; g = x; } else if (h < 2) { r = x; g = c; } else if (h < 3) { g = c; b = x; }
  else if (h < 4) { g = x; b = c; } else if (h < 5) { r = x; b = c; } else { r = c; b = x; }
  const double m = lightness - c / 2;
  auto byte = [&](double v) { return static_cast<int>(std::lround(std::clamp(v + m, 0.0, 1.0) * 255)); };
  return fmt::format("#{:02x}{:02x}{:02x}", byte(r), byte(g), byte(b));
}

/// The colours of `n` robots (for the animation's player).
inline std::vector<std::string> colours(std::size_t n) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < n; ++i) out.push_back(colour(i));
  return out;
}

/// Text for XML content and attributes: markup characters escaped, invalid UTF-8 and control
/// characters (not allowed in XML 1.0) replaced, so that every SVG is well-formed.
inline std::string escape(const std::string& text) {
  const std::string s = limits::printable(text);
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

/// A round tick spacing (1, 2 or 5 times a power of ten) giving about `target` ticks.
inline double tick_step(double span, int target) {
  const double raw = span / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (raw <= m * mag) return m * mag;
  }
  return 10 * mag;
}

/// The opening of a standalone SVG document with a white background.
inline std::string header(double width, double height) {
  return fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0:.0f}\" height=\"{1:.0f}\" "
      "viewBox=\"0 0 {0:.0f} {1:.0f}\" font-family=\"DejaVu Sans, Arial, sans-serif\" "
      "font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
      width, height);
}

inline std::string title(double x, const std::string& text) {
  return fmt::format("<text x=\"{:.1f}\" y=\"24\" font-size=\"15\" font-weight=\"bold\">{}</text>\n", x,
                     escape(text));
}

/// World coordinates (y up) to picture coordinates (y down).
struct Mapper {
  Box world;
  double scale, left, top;
  double x(double wx) const { return left + (wx - world.min.x) * scale; }
  double y(double wy) const { return top + (world.max.y - wy) * scale; }
  std::string pt(Vec2 p) const { return fmt::format("{:.2f},{:.2f}", x(p.x), y(p.y)); }
  std::string ring(const Ring& r) const {
    std::string s;
    for (const Vec2& p : r) s += pt(p) + " ";
    return s;
  }
};

}  // namespace cpsm::svg
