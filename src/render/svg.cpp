#include <cpsm/geometry/environment.hpp>
#include <cpsm/render/svg.hpp>

#include "svg_util.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <set>
#include <sstream>

namespace cpsm {

using svg::colour;
using svg::escape;
using svg::Mapper;
using svg::tick_step;

namespace {

/// What follows S and G at a robot's start and goal: the paper's S1, G1 for a robot named r1,
/// else " name".
std::string endpoint_tag(const std::string& name) {
  const bool numbered = name.size() > 1 && name[0] == 'r' &&
                        name.find_first_not_of("0123456789", 1) == std::string::npos;
  return numbered ? name.substr(1) : " " + name;
}

}  // namespace

std::string render_plan_svg(const PlanFile& plan, const SvgOptions& options) {
  Box world = plan.workspace.bounds;
  if (plan.workspace.boundary) {
    for (const Vec2& p : *plan.workspace.boundary) {
      world.min.x = std::min(world.min.x, p.x);
      world.min.y = std::min(world.min.y, p.y);
      world.max.x = std::max(world.max.x, p.x);
      world.max.y = std::max(world.max.y, p.y);
    }
  }
  // Sizes in pixels from the picture's width alone: text, lines and markers look the same on
  // every map; the scale alone follows the map's extent.
  const double target = std::clamp(options.width, 200.0, 20000.0);
  const double font = std::clamp(target / 75.0, 10.0, 24.0);
  const double line = std::max(1.5, font / 6.0), marker = std::max(2.0, font / 5.0);
  const double margin_left = 4.2 * font, margin_right = 3.0 * font;  // right: room for a label at the edge
  // The notes wrapped to the picture's width (bold text: about 0.66 of the font size a character).
  std::vector<std::string> notes;
  const auto columns_of_text = static_cast<std::size_t>(std::max(20.0, (target - margin_left - margin_right) / (0.66 * font)));
  for (const std::string& note : options.notes) {
    std::string line_text;
    std::istringstream words(note);
    for (std::string w; words >> w;) {
      if (!line_text.empty() && line_text.size() + 1 + w.size() > columns_of_text) {
        notes.push_back(line_text);
        line_text.clear();
      }
      line_text += (line_text.empty() ? "" : " ") + w;
    }
    if (!line_text.empty()) notes.push_back(line_text);
  }
  const double margin_top = (options.title.empty() ? 1.5 * font : 3.2 * font) +
                            1.35 * font * static_cast<double>(notes.size());
  double scale = options.pixels_per_unit;
  if (!(scale > 0)) {
    scale = (target - margin_left - margin_right) / world.width();
    scale = std::min(scale, 1.25 * target / world.height());
  }
  const double map_w = world.width() * scale, map_h = world.height() * scale;
  const double width = std::max(target, margin_left + map_w + margin_right);

  // The legend under the map, every robot, in as many columns as the width holds.
  std::size_t longest_name = 4;
  for (const PlanRobot& r : plan.robots) longest_name = std::max(longest_name, limits::printable(r.name).size());
  const double entry_w = font * (0.62 * static_cast<double>(std::min<std::size_t>(longest_name, 40)) + 7.5);
  const std::size_t columns = std::max<std::size_t>(1, static_cast<std::size_t>((width - margin_left) / entry_w));
  const std::size_t rows = (plan.robots.size() + columns - 1) / columns;
  const double row_h = 1.45 * font;

  // Inflation: one outline per distinct radius, in the colour of the first robot of that radius.
  std::vector<std::pair<double, std::vector<std::size_t>>> radii;  // radius -> robots
  for (std::size_t i = 0; i < plan.robots.size(); ++i) {
    const double r = plan.robots[i].radius;
    if (!(r > 0)) continue;
    auto it = std::find_if(radii.begin(), radii.end(), [&](const auto& e) { return e.first == r; });
    if (it == radii.end()) radii.push_back({r, {i}});
    else it->second.push_back(i);
  }
  std::sort(radii.begin(), radii.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  const bool halos = options.show_inflation && !radii.empty() && radii.size() <= 8;
  const std::size_t halo_rows = options.show_inflation && !radii.empty() ? (halos ? radii.size() : 1) : 0;

  const double axis_h = 2.2 * font;
  const double legend_top = margin_top + map_h + axis_h + 0.6 * font;
  const double height = legend_top + (static_cast<double>(rows + halo_rows)) * row_h + 0.8 * font;
  const Mapper m{world, scale, margin_left, margin_top};
  std::string s = fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0f}\" height=\"{:.0f}\" "
      "viewBox=\"0 0 {:.0f} {:.0f}\" font-family=\"DejaVu Sans, Arial, sans-serif\" "
      "font-size=\"{:.1f}\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
      width, height, width, height, font);
  if (!options.title.empty()) {
    s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"{:.1f}\" font-weight=\"bold\">{}</text>\n",
                     margin_left, 2.0 * font, 1.25 * font, escape(options.title));
  }
  if (!notes.empty()) {
    s += fmt::format("<g id=\"notes\" fill=\"#b00020\" font-weight=\"bold\">\n");
    for (std::size_t k = 0; k < notes.size(); ++k) {
      s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\">{}</text>\n", margin_left,
                       (options.title.empty() ? 1.2 : 3.3) * font + 1.35 * font * static_cast<double>(k),
                       escape(notes[k]));
    }
    s += "</g>\n";
  }
  // Bounds, axes and ticks.
  s += fmt::format(
      "<g id=\"bounds\"><rect x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"{:.2f}\" "
      "fill=\"#fafafa\" stroke=\"#444\" stroke-width=\"1\"/></g>\n",
      m.x(world.min.x), m.y(world.max.y), map_w, map_h);
  const double tick_font = 0.85 * font;
  s += fmt::format("<g id=\"axes\" fill=\"#333\" font-size=\"{:.1f}\">\n", tick_font);
  const double step = tick_step(std::max(world.width(), world.height()), std::max(4.0, std::min(12.0, map_w / (5 * font))));
  for (double v = std::ceil(world.min.x / step) * step; v <= world.max.x + 1e-9 * step; v += step) {
    s += fmt::format("<line x1=\"{0:.2f}\" y1=\"{1:.2f}\" x2=\"{0:.2f}\" y2=\"{2:.2f}\" stroke=\"#333\"/>"
                     "<text x=\"{0:.2f}\" y=\"{3:.2f}\" text-anchor=\"middle\">{4:g}</text>\n",
                     m.x(v), m.y(world.min.y), m.y(world.min.y) + 0.35 * font, m.y(world.min.y) + 1.4 * font, v);
  }
  for (double v = std::ceil(world.min.y / step) * step; v <= world.max.y + 1e-9 * step; v += step) {
    s += fmt::format("<line x1=\"{0:.2f}\" y1=\"{1:.2f}\" x2=\"{2:.2f}\" y2=\"{1:.2f}\" stroke=\"#333\"/>"
                     "<text x=\"{3:.2f}\" y=\"{4:.2f}\" text-anchor=\"end\">{5:g}</text>\n",
                     m.x(world.min.x) - 0.35 * font, m.y(v), m.x(world.min.x), m.x(world.min.x) - 0.5 * font,
                     m.y(v) + 0.3 * font, v);
  }
  s += "</g>\n";
  if (plan.workspace.boundary) {
    s += fmt::format("<g id=\"boundary\"><polygon points=\"{}\" fill=\"white\" stroke=\"#000\" "
                     "stroke-width=\"{:.2f}\"/></g>\n",
                     m.ring(*plan.workspace.boundary), line);
  }
  if (halos) {
    s += fmt::format("<g id=\"inflation\" stroke-width=\"{:.2f}\" stroke-dasharray=\"{:.1f},{:.1f}\">\n", 0.6 * line,
                     2 * line, 1.4 * line);
    for (const auto& [radius, robots] : radii) {
      const Environment env(plan.workspace, radius);
      const std::string c = colour(robots.front());
      s += fmt::format("<g class=\"inflation\" data-radius=\"{:g}\" fill=\"{}\" fill-opacity=\"0.07\" stroke=\"{}\">\n",
                       radius, c, c);
      for (const Region& region : env.inflated_obstacles()) {
        s += fmt::format("<polygon points=\"{}\"/>\n", m.ring(region.outer));
      }
      s += "</g>\n";
    }
    s += "</g>\n";
  }
  s += "<g id=\"obstacles\" fill=\"#333\" stroke=\"none\">\n";
  for (const Shape& shape : plan.workspace.obstacles) {
    if (const auto* c = std::get_if<CircleShape>(&shape)) {
      s += fmt::format("<circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"{:.2f}\"/>\n", m.x(c->center.x),
                       m.y(c->center.y), c->radius * scale);
    } else {
      s += fmt::format("<polygon points=\"{}\"/>\n", m.ring(shape_ring(shape, 64)));
    }
  }
  s += fmt::format("</g>\n<g id=\"paths\" font-size=\"{:.1f}\">\n", 0.9 * font);
  for (std::size_t i = 0; i < plan.robots.size(); ++i) {
    const PlanRobot& r = plan.robots[i];
    const std::string c = colour(i);
    const bool involved = std::find(options.highlight.begin(), options.highlight.end(), r.name) != options.highlight.end();
    std::string pts;
    for (const Vec2& p : r.path) pts += m.pt(p) + " ";
    s += fmt::format("<g class=\"robot{}\" data-robot=\"{}\">\n<polyline class=\"path\" points=\"{}\" "
                     "fill=\"none\" stroke=\"{}\" stroke-width=\"{:.2f}\" stroke-linejoin=\"round\"/>\n",
                     involved ? " involved" : "", escape(r.name), pts, c, involved ? 2.5 * line : line);
    for (std::size_t k = 1; k + 1 < r.path.size(); ++k) {
      s += fmt::format("<circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"{:.2f}\" fill=\"{}\"/>\n", m.x(r.path[k].x),
                       m.y(r.path[k].y), 0.5 * marker, c);
    }
    // The robot's own disc, to scale, at its start and its goal (a marker where it is tiny).
    const double disc = r.radius * scale;
    const double shown = std::max(disc, marker);
    s += fmt::format("<circle class=\"start\" cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"{:.2f}\" fill=\"{}\" fill-opacity=\"0.35\" "
                     "stroke=\"{}\" stroke-width=\"{:.2f}\"/>\n",
                     m.x(r.start.x), m.y(r.start.y), shown, c, c, 0.6 * line);
    s += fmt::format("<circle class=\"goal\" cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"{:.2f}\" fill=\"none\" stroke=\"{}\" "
                     "stroke-width=\"{:.2f}\" stroke-dasharray=\"{:.1f},{:.1f}\"/>\n",
                     m.x(r.goal.x), m.y(r.goal.y), shown, c, line, 1.5 * line, 1.0 * line);
    // Labels only where they fit: at most 60 robots, else the legend names them.
    if (plan.robots.size() <= 60) {
      s += fmt::format("<text x=\"{:.2f}\" y=\"{:.2f}\" fill=\"{}\" font-weight=\"bold\" stroke=\"white\" "
                       "stroke-width=\"{:.1f}\" paint-order=\"stroke\">S{}</text>"
                       "<text x=\"{:.2f}\" y=\"{:.2f}\" fill=\"{}\" font-weight=\"bold\" stroke=\"white\" "
                       "stroke-width=\"{:.1f}\" paint-order=\"stroke\">G{}</text>\n",
                       m.x(r.start.x) + shown + 2, m.y(r.start.y) - shown - 2, c, 0.25 * font,
                       escape(endpoint_tag(r.name)), m.x(r.goal.x) + shown + 2, m.y(r.goal.y) - shown - 2, c,
                       0.25 * font, escape(endpoint_tag(r.name)));
    }
    s += "</g>\n";
  }
  s += "</g>\n";
  if (!options.labels.empty()) {
    s += fmt::format("<g id=\"nodes\" font-weight=\"bold\" font-size=\"{:.1f}\">\n", 1.05 * font);
    const double d = 0.5 * font;
    for (const MapLabel& label : options.labels) {
      const double x = m.x(label.at.x), y = m.y(label.at.y);
      // A diamond: a node is a place, never mistaken for a robot's disc.
      s += fmt::format("<g class=\"node\" data-node=\"{0}\"><polygon points=\"{1:.2f},{2:.2f} {3:.2f},{4:.2f} "
                       "{1:.2f},{5:.2f} {6:.2f},{4:.2f}\" fill=\"white\" stroke=\"#000\" stroke-width=\"{7:.2f}\"/>"
                       "<text x=\"{8:.2f}\" y=\"{9:.2f}\" stroke=\"white\" stroke-width=\"{10:.1f}\" "
                       "paint-order=\"stroke\">{0}</text></g>\n",
                       escape(label.name), x, y - d, x + d, y, y + d, x - d, line, x + d + 2, y - d - 2, 0.25 * font);
    }
    s += "</g>\n";
  }
  if (!options.failures.empty()) {
    s += fmt::format("<g id=\"failures\" font-weight=\"bold\" fill=\"#b00020\">\n");
    const double ring = 1.1 * font;
    for (const MapLabel& f : options.failures) {
      const double x = m.x(f.at.x), y = m.y(f.at.y);
      s += fmt::format("<g class=\"failure\"><circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"{:.2f}\" fill=\"none\" "
                       "stroke=\"#b00020\" stroke-width=\"{:.2f}\"/><text x=\"{:.2f}\" y=\"{:.2f}\" stroke=\"white\" "
                       "stroke-width=\"{:.1f}\" paint-order=\"stroke\">{}</text></g>\n",
                       x, y, ring, 1.5 * line, x + ring + 3, y + ring + font, 0.3 * font, escape(f.name));
    }
    s += "</g>\n";
  }
  s += "<g id=\"legend\">\n";
  for (std::size_t i = 0; i < plan.robots.size(); ++i) {
    const PlanRobot& r = plan.robots[i];
    const double lx = margin_left + static_cast<double>(i / rows) * entry_w;
    const double ly = legend_top + (static_cast<double>(i % rows) + 0.5) * row_h;
    s += fmt::format("<g class=\"legend-entry\"><line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" "
                     "stroke=\"{}\" stroke-width=\"{:.1f}\"/><text x=\"{:.1f}\" y=\"{:.1f}\">{} {:.1f}</text></g>\n",
                     lx, ly, lx + 1.4 * font, ly, colour(i), 1.6 * line, lx + 1.7 * font, ly + 0.35 * font,
                     escape(r.name), r.length);
  }
  if (halo_rows > 0) {
    const double ly0 = legend_top + (static_cast<double>(rows) + 0.5) * row_h;
    if (halos) {
      for (std::size_t k = 0; k < radii.size(); ++k) {
        const auto& [radius, robots] = radii[k];
        std::string names;
        for (std::size_t j = 0; j < robots.size() && j < 6; ++j) names += (j ? ", " : "") + plan.robots[robots[j]].name;
        if (robots.size() > 6) names += fmt::format(" and {} more", robots.size() - 6);
        const double ly = ly0 + static_cast<double>(k) * row_h;
        s += fmt::format("<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"{}\" stroke-width=\"{:.1f}\" "
                         "stroke-dasharray=\"{:.1f},{:.1f}\"/><text x=\"{:.1f}\" y=\"{:.1f}\">obstacles inflated by "
                         "radius {:g}: {}</text>\n",
                         margin_left, ly, margin_left + 1.4 * font, ly, colour(robots.front()), line, 2 * line,
                         1.4 * line, margin_left + 1.7 * font, ly + 0.35 * font, radius, escape(names));
      }
    } else {
      s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\">{} robot radii: each robot's disc is drawn at its start "
                       "(filled) and goal (dashed), inflation outlines left out</text>\n",
                       margin_left, ly0 + 0.35 * font, radii.size());
    }
  }
  s += "</g>\n</svg>\n";
  return s;
}

std::string render_sweep_svg(const PlanFile& plan) {
  double lo = INFINITY, hi = -INFINITY;
  int mlo = 1 << 30, mhi = 0;
  for (const PlanRobot& r : plan.robots) {
    for (const auto& [mm, len] : r.pso_sweep) {
      lo = std::min(lo, len);
      hi = std::max(hi, len);
      mlo = std::min(mlo, mm);
      mhi = std::max(mhi, mm);
    }
  }
  if (mhi == 0) return {};
  if (hi - lo < 1e-9) hi = lo + 1;
  const double pad = 0.05 * (hi - lo);
  lo -= pad;
  hi += pad;
  const double W = 640, H = 400, L = 70, R = 130, T = 40, B = 50;
  const double pw = W - L - R, ph = H - T - B;
  auto X = [&](double mm) { return L + (mhi == mlo ? 0.5 : (mm - mlo) / double(mhi - mlo)) * pw; };
  auto Y = [&](double len) { return T + (hi - len) / (hi - lo) * ph; };
  std::string s = fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" "
      "width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\" font-family=\"DejaVu Sans, Arial, sans-serif\" "
      "font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      "<text x=\"{2}\" y=\"24\" font-size=\"15\" font-weight=\"bold\">Best path length against m "
      "(PSO, the paper's Fig. 2)</text>\n",
      W, H, L);
  s += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#333\"/>\n", L, T, pw, ph);
  for (int mm = mlo; mm <= mhi; ++mm) {
    if ((mm - mlo) % std::max(1, (mhi - mlo) / 10) != 0) continue;
    s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\" font-size=\"10\">{}</text>\n",
                     X(mm), T + ph + 15, mm);
  }
  const double step = tick_step(hi - lo, 6);
  for (double v = std::ceil(lo / step) * step; v <= hi; v += step) {
    s += fmt::format("<line x1=\"{0}\" x2=\"{1}\" y1=\"{2:.1f}\" y2=\"{2:.1f}\" stroke=\"#ddd\"/>"
                     "<text x=\"{3}\" y=\"{4:.1f}\" text-anchor=\"end\" font-size=\"10\">{5:g}</text>\n",
                     L, L + pw, Y(v), L - 5, Y(v) + 3.5, v);
  }
  s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">m (waypoints)</text>\n", L + pw / 2, H - 12);
  s += fmt::format("<text transform=\"translate(18,{:.1f}) rotate(-90)\" text-anchor=\"middle\">path length</text>\n", T + ph / 2);
  for (std::size_t i = 0; i < plan.robots.size(); ++i) {
    const PlanRobot& r = plan.robots[i];
    if (r.pso_sweep.empty()) continue;
    std::string pts;
    for (const auto& [mm, len] : r.pso_sweep) pts += fmt::format("{:.1f},{:.1f} ", X(mm), Y(len));
    s += fmt::format("<g class=\"sweep\" data-robot=\"{}\"><polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"2\"/>",
                     escape(r.name), pts, colour(i));
    for (const auto& [mm, len] : r.pso_sweep) {
      s += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"{}\" fill=\"{}\"/>", X(mm), Y(len),
                       mm == r.best_m ? 5 : 2.5, colour(i));
    }
    const double ly = T + 10 + 16.0 * i;
    s += fmt::format("<line x1=\"{0:.1f}\" x2=\"{1:.1f}\" y1=\"{2:.1f}\" y2=\"{2:.1f}\" stroke=\"{3}\" stroke-width=\"3\"/>"
                     "<text x=\"{4:.1f}\" y=\"{5:.1f}\">{6} (best m={7})</text></g>\n",
                     L + pw + 10, L + pw + 28, ly, colour(i), L + pw + 32, ly + 4, escape(r.name), r.best_m);
  }
  s += "</svg>\n";
  return s;
}

}  // namespace cpsm
