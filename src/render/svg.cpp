#include <cpsm/geometry/environment.hpp>
#include <cpsm/render/svg.hpp>

#include "svg_util.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <set>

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
  const double scale = options.pixels_per_unit;
  const double margin_left = 50, margin_top = options.title.empty() ? 20 : 40, margin_right = 150,
               margin_bottom = 40;
  const Mapper m{world, scale, margin_left, margin_top};
  const double width = margin_left + world.width() * scale + margin_right;
  const double height = margin_top + world.height() * scale + margin_bottom;
  std::string s = fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0f}\" height=\"{:.0f}\" "
      "viewBox=\"0 0 {:.0f} {:.0f}\" font-family=\"DejaVu Sans, Arial, sans-serif\" "
      "font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
      width, height, width, height);
  if (!options.title.empty()) {
    s += fmt::format("<text x=\"{:.1f}\" y=\"24\" font-size=\"15\" font-weight=\"bold\">{}</text>\n",
                     margin_left, escape(options.title));
  }
  // Bounds, axes and ticks.
  s += fmt::format(
      "<g id=\"bounds\"><rect x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"{:.2f}\" "
      "fill=\"#fafafa\" stroke=\"#444\" stroke-width=\"1\"/></g>\n",
      m.x(world.min.x), m.y(world.max.y), world.width() * scale, world.height() * scale);
  s += "<g id=\"axes\" fill=\"#333\" font-size=\"10\">\n";
  const double step = tick_step(std::max(world.width(), world.height()), 8);
  for (double v = std::ceil(world.min.x / step) * step; v <= world.max.x + 1e-9; v += step) {
    s += fmt::format("<line x1=\"{0:.2f}\" y1=\"{1:.2f}\" x2=\"{0:.2f}\" y2=\"{2:.2f}\" stroke=\"#333\"/>"
                     "<text x=\"{0:.2f}\" y=\"{3:.2f}\" text-anchor=\"middle\">{4:g}</text>\n",
                     m.x(v), m.y(world.min.y), m.y(world.min.y) + 4, m.y(world.min.y) + 15, v);
  }
  for (double v = std::ceil(world.min.y / step) * step; v <= world.max.y + 1e-9; v += step) {
    s += fmt::format("<line x1=\"{0:.2f}\" y1=\"{1:.2f}\" x2=\"{2:.2f}\" y2=\"{1:.2f}\" stroke=\"#333\"/>"
                     "<text x=\"{3:.2f}\" y=\"{4:.2f}\" text-anchor=\"end\">{5:g}</text>\n",
                     m.x(world.min.x) - 4, m.y(v), m.x(world.min.x), m.x(world.min.x) - 6,
                     m.y(v) + 3.5, v);
  }
  s += "</g>\n";
  if (plan.workspace.boundary) {
    s += fmt::format("<g id=\"boundary\"><polygon points=\"{}\" fill=\"white\" stroke=\"#000\" "
                     "stroke-width=\"2\"/></g>\n",
                     m.ring(*plan.workspace.boundary));
  }
  // Inflation outlines, one per distinct radius.
  if (options.show_inflation) {
    std::set<double> radii;
    for (const PlanRobot& r : plan.robots) {
      if (r.radius > 0) radii.insert(r.radius);
    }
    s += "<g id=\"inflation\" fill=\"#e6e6e6\" stroke=\"#999\" stroke-width=\"0.8\" stroke-dasharray=\"3,2\">\n";
    for (double radius : radii) {
      const Environment env(plan.workspace, radius);
      for (const Region& region : env.inflated_obstacles()) {
        s += fmt::format("<polygon points=\"{}\"/>\n", m.ring(region.outer));
      }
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
  s += "</g>\n<g id=\"paths\">\n";
  for (std::size_t i = 0; i < plan.robots.size(); ++i) {
    const PlanRobot& r = plan.robots[i];
    std::string pts;
    for (const Vec2& p : r.path) pts += m.pt(p) + " ";
    s += fmt::format("<g class=\"robot\" data-robot=\"{}\">\n<polyline class=\"path\" points=\"{}\" "
                     "fill=\"none\" stroke=\"{}\" stroke-width=\"2\" stroke-linejoin=\"round\"/>\n",
                     escape(r.name), pts, colour(i));
    for (std::size_t k = 1; k + 1 < r.path.size(); ++k) {
      s += fmt::format("<circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"2\" fill=\"{}\"/>\n",
                       m.x(r.path[k].x), m.y(r.path[k].y), colour(i));
    }
    const double disc = std::max(r.radius * scale, 3.0);
    s += fmt::format("<circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"{:.2f}\" fill=\"{}\" fill-opacity=\"0.35\" "
                     "stroke=\"{}\"/>\n",
                     m.x(r.start.x), m.y(r.start.y), disc, colour(i), colour(i));
    s += fmt::format("<rect x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"{:.2f}\" fill=\"none\" "
                     "stroke=\"{}\" stroke-width=\"2\"/>\n",
                     m.x(r.goal.x) - disc, m.y(r.goal.y) - disc, 2 * disc, 2 * disc, colour(i));
    s += fmt::format("<text x=\"{:.2f}\" y=\"{:.2f}\" fill=\"{}\" font-weight=\"bold\">S{}</text>"
                     "<text x=\"{:.2f}\" y=\"{:.2f}\" fill=\"{}\" font-weight=\"bold\">G{}</text>\n</g>\n",
                     m.x(r.start.x) + disc + 2, m.y(r.start.y) - disc - 2, colour(i), escape(endpoint_tag(r.name)),
                     m.x(r.goal.x) + disc + 2, m.y(r.goal.y) - disc - 2, colour(i), escape(endpoint_tag(r.name)));
  }
  s += "</g>\n";
  if (!options.labels.empty()) {
    s += "<g id=\"nodes\" font-weight=\"bold\" font-size=\"13\">\n";
    for (const MapLabel& label : options.labels) {
      s += fmt::format("<g class=\"node\" data-node=\"{0}\"><circle cx=\"{1:.2f}\" cy=\"{2:.2f}\" r=\"5\" "
                       "fill=\"white\" stroke=\"#000\" stroke-width=\"1.5\"/><text x=\"{3:.2f}\" y=\"{4:.2f}\" "
                       "stroke=\"white\" stroke-width=\"3\" paint-order=\"stroke\">{0}</text></g>\n",
                       escape(label.name), m.x(label.at.x), m.y(label.at.y), m.x(label.at.x) + 7,
                       m.y(label.at.y) - 7);
    }
    s += "</g>\n";
  }
  s += "<g id=\"legend\">\n";
  const double lx = m.x(world.max.x) + 15;
  for (std::size_t i = 0; i < plan.robots.size() && i < 40; ++i) {
    const PlanRobot& r = plan.robots[i];
    const double ly = margin_top + 10 + 16.0 * i;
    s += fmt::format("<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"{}\" "
                     "stroke-width=\"3\"/><text x=\"{:.1f}\" y=\"{:.1f}\">{} {:.1f}</text>\n",
                     lx, ly, lx + 18, ly, colour(i), lx + 22, ly + 4, escape(r.name), r.length);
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
