#pragma once
// SVG to PNG in-process (librsvg and cairo), for pictures where an SVG viewer is not at hand.
#include <string>

namespace cpsm {

/// The PNG bytes of an SVG document drawn at `scale` times its own size (> 0). Throws
/// std::runtime_error when the SVG cannot be read or drawn.
std::string svg_to_png(const std::string& svg, double scale = 1.0);

}  // namespace cpsm
