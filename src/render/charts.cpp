#include <cpsm/render/charts.hpp>

#include <cpsm/plan/timing.hpp>

#include <algorithm>
#include <cmath>
#include <map>

#include "svg_util.hpp"

namespace cpsm {

using svg::colour;
using svg::escape;

namespace {

std::string arrow_marker(const std::string& id, const std::string& fill) {
  return fmt::format("<marker id=\"{}\" viewBox=\"0 0 10 10\" refX=\"10\" refY=\"5\" markerWidth=\"11\" "
                     "markerHeight=\"11\" markerUnits=\"userSpaceOnUse\" orient=\"auto-start-reverse\"><path d=\"M0,0 L10,5 L0,10 z\" "
                     "fill=\"{}\"/></marker>",
                     id, fill);
}

/// Ticks along a time axis from 0 to `span`, at pixel x = X(t), below y.
template <class F>
std::string time_axis(double span, double y, F X, double grid_top) {
  std::string s = "<g class=\"axis\" font-size=\"10\" fill=\"#333\">\n";
  const double step = svg::tick_step(std::max(span, 1e-9), 10);
  for (double v = 0; v <= span + 1e-9; v += step) {
    s += fmt::format("<line x1=\"{0:.1f}\" x2=\"{0:.1f}\" y1=\"{1:.1f}\" y2=\"{2:.1f}\" stroke=\"#e4e4e4\"/>"
                     "<text x=\"{0:.1f}\" y=\"{3:.1f}\" text-anchor=\"middle\">{4:g}</text>\n",
                     X(v), grid_top, y, y + 13, v);
  }
  return s + "</g>\n";
}

}  // namespace

std::string render_project_svg(const ProjectDiagram& d, const std::vector<std::string>& names) {
  const std::size_t robots = names.size();
  const double lane = 70, L = 80, R = 90, T = 70, node_r = 15;
  const std::size_t legend_rows = (std::min<std::size_t>(robots, 40) + 7) / 8;
  const double B = 60 + 14.0 * static_cast<double>(legend_rows);  // the time axis, then the legend
  const double pw = std::max(700.0, 120.0 * std::sqrt(static_cast<double>(d.nodes.size())) * 2.5);
  const double W = L + pw + R, H = T + lane * std::max<std::size_t>(robots, 1) + B;
  const double span = std::max(d.project_time, 1e-9);
  auto X = [&](double t) { return L + t / span * pw; };
  std::vector<double> nx(d.nodes.size()), ny(d.nodes.size());
  for (std::size_t v = 0; v < d.nodes.size(); ++v) {
    double sum = 0;
    for (std::size_t r : d.nodes[v].robots) sum += static_cast<double>(r);
    const double mean = d.nodes[v].robots.empty() ? 0.0 : sum / d.nodes[v].robots.size();
    nx[v] = X(d.nodes[v].et);
    ny[v] = T + lane * (mean + 0.5);
  }
  // Nodes at nearly the same time and lane would hide each other: push such pairs apart
  // vertically, a few relaxation sweeps.
  for (int sweep = 0; sweep < 50; ++sweep) {
    bool moved = false;
    for (std::size_t a = 0; a < d.nodes.size(); ++a) {
      for (std::size_t b = a + 1; b < d.nodes.size(); ++b) {
        const double dx = nx[b] - nx[a], dy = ny[b] - ny[a];
        const double need = 2.6 * node_r;
        if (std::abs(dx) >= need || std::abs(dy) >= need) continue;
        const double push = (need - std::abs(dy)) / 2 + 0.5;
        const double sign = dy > 0 || (dy == 0 && b > a) ? 1.0 : -1.0;
        ny[a] -= sign * push;
        ny[b] += sign * push;
        moved = true;
      }
    }
    if (!moved) break;
  }
  const double sx = L - 55, fx = L + pw + 55, mid = T + lane * robots / 2.0;
  std::vector<char> critical_pair(d.activities.size(), 0);
  for (std::size_t k = 0; k < d.activities.size(); ++k) {
    const Activity& a = d.activities[k];
    for (std::size_t q = 0; q + 1 < d.critical_path.size(); ++q) {
      if (d.critical_path[q] == a.from && d.critical_path[q + 1] == a.to) critical_pair[k] = 1;
    }
  }
  std::string s = svg::header(W, H);
  s += "<defs>" + arrow_marker("arrow", "#555") + arrow_marker("arrow-critical", "#000");
  for (std::size_t r = 0; r < robots; ++r) s += arrow_marker(fmt::format("arrow{}", r), colour(r));
  s += "</defs>\n";
  const bool events = d.kind == ProjectKind::kEvents;
  s += svg::title(L - 60, fmt::format("{}: project time {:.2f}, critical path {}",
                                      events ? "Event network of the schedule (Fig. 7 on its events)"
                                             : "Project diagram (the paper's Fig. 7)",
                                      d.project_time, [&] {
                                        std::string p;
                                        for (std::size_t v : d.critical_path) p += (p.empty() ? "" : "-") + d.nodes[v].name;
                                        return p;
                                      }()));
  s += fmt::format("<text x=\"{:.1f}\" y=\"44\" font-size=\"11\" fill=\"#444\">{} at their early time ET "
                   "(axis); arcs: duration{} | total float TF; heavy: critical path{}</text>\n",
                   L - 60, events ? "events (a robot at a node)" : "nodes", events ? " + wait" : "",
                   events ? "; dashed: passing orders (the next robot at a node, lag after the one before)"
                          : (d.case5_corrected ? " (Case 5 correction applied)" : ""));
  s += time_axis(span, H - B + 10, X, T - 10);
  // Dummy activities: the start to every S, every G to the finish.
  s += "<g id=\"dummies\" stroke=\"#888\" stroke-dasharray=\"4,3\" fill=\"none\">\n";
  for (std::size_t v = 0; v < d.nodes.size(); ++v) {
    const std::string& n = d.nodes[v].name;
    if (n.rfind("S", 0) == 0 && d.nodes[v].robots.size() == 1 && d.nodes[v].et == 0) {
      s += fmt::format("<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" marker-end=\"url(#arrow)\"/>\n",
                       sx + node_r, mid, nx[v] - node_r, ny[v]);
    }
  }
  for (const Activity& a : d.activities) {
    const bool last = std::none_of(d.activities.begin(), d.activities.end(), [&](const Activity& b) {
      return b.robot == a.robot && b.from == a.to;
    });
    if (last) {
      s += fmt::format("<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" marker-end=\"url(#arrow)\"/>\n",
                       nx[a.to] + node_r, ny[a.to], fx - node_r, mid);
    }
  }
  s += "</g>\n<g id=\"activities\" font-size=\"10\">\n";
  for (std::size_t k = 0; k < d.activities.size(); ++k) {
    const Activity& a = d.activities[k];
    const double x1 = nx[a.from], y1 = ny[a.from], x2 = nx[a.to], y2 = ny[a.to];
    const double len = std::hypot(x2 - x1, y2 - y1);
    if (len < 1e-9) continue;
    const double ux = (x2 - x1) / len, uy = (y2 - y1) / len;
    const bool crit = critical_pair[k];
    s += fmt::format("<g class=\"activity\" data-robot=\"{}\"><line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" "
                     "y2=\"{:.1f}\" stroke=\"{}\" stroke-width=\"{}\" marker-end=\"url(#{})\"/>",
                     escape(names[a.robot]), x1 + ux * node_r, y1 + uy * node_r, x2 - ux * node_r,
                     y2 - uy * node_r, colour(a.robot), crit ? 4 : 1.8,
                     fmt::format("arrow{}", a.robot));
    const double angle = std::atan2(y2 - y1, x2 - x1) * 180 / M_PI;
    const double mx = (x1 + x2) / 2, my = (y1 + y2) / 2;
    s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\" fill=\"{}\" "
                     "transform=\"rotate({:.1f} {:.1f} {:.1f})\" stroke=\"white\" stroke-width=\"3\" "
                     "paint-order=\"stroke\">{} | TF {:.1f}</text></g>\n",
                     mx, my - 5, colour(a.robot), std::abs(angle) > 90 ? angle + 180 : angle, mx, my,
                     events && a.wait > 1e-9 ? fmt::format("{:.1f} + {:.1f}", a.duration, a.wait)
                                             : fmt::format("{:.1f}", a.duration),
                     a.total_float);
  }
  if (events) {
    s += "</g>\n<g id=\"orders\" font-size=\"9\" fill=\"#555\">\n";
    std::vector<char> on_path(d.nodes.size(), 0);
    for (std::size_t v : d.critical_path) on_path[v] = 1;
    for (const OrderArc& o : d.orders) {
      const double x1 = nx[o.from], y1 = ny[o.from], x2 = nx[o.to], y2 = ny[o.to];
      const double len = std::hypot(x2 - x1, y2 - y1);
      if (len < 1e-9) continue;
      const double ux = (x2 - x1) / len, uy = (y2 - y1) / len;
      const bool crit = on_path[o.from] && on_path[o.to];
      s += fmt::format("<g class=\"order\"><line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" "
                       "stroke=\"{}\" stroke-width=\"{}\" stroke-dasharray=\"5,3\" marker-end=\"url(#{})\"/>"
                       "<text x=\"{:.1f}\" y=\"{:.1f}\" stroke=\"white\" stroke-width=\"3\" paint-order=\"stroke\">"
                       "{:.1f}</text></g>\n",
                       x1 + ux * node_r, y1 + uy * node_r, x2 - ux * node_r, y2 - uy * node_r, crit ? "#000" : "#777",
                       crit ? 3 : 1.2, crit ? "arrow-critical" : "arrow", (x1 + x2) / 2 + 4, (y1 + y2) / 2, o.lag);
    }
  }
  s += "</g>\n<g id=\"nodes\">\n";
  auto node = [&](double x, double y, const std::string& name, const std::string& sub, bool shared) {
    return fmt::format("<g class=\"node\" data-node=\"{0}\"><circle cx=\"{1:.1f}\" cy=\"{2:.1f}\" r=\"{3}\" "
                       "fill=\"{4}\" stroke=\"#000\" stroke-width=\"1.5\"/><text x=\"{1:.1f}\" y=\"{5:.1f}\" "
                       "text-anchor=\"middle\" font-weight=\"bold\">{0}</text><text x=\"{1:.1f}\" y=\"{6:.1f}\" "
                       "text-anchor=\"middle\" font-size=\"9\" fill=\"#333\" stroke=\"white\" stroke-width=\"3\" "
                       "paint-order=\"stroke\">{7}</text></g>\n",
                       escape(name), x, y, node_r, shared ? "#fff3c4" : "white", y + 4, y + node_r + 11, sub);
  };
  s += node(sx, mid, "S", "start", false);
  s += node(fx, mid, "F", fmt::format("{:.1f}", d.project_time), false);
  for (std::size_t v = 0; v < d.nodes.size(); ++v) {
    const ProjectNode& n = d.nodes[v];
    s += node(nx[v], ny[v], n.name, fmt::format("{:.1f} / {:.1f}", n.et, n.lt), n.robots.size() > 1);
  }
  s += "</g>\n<g id=\"legend\" font-size=\"11\">\n";
  for (std::size_t r = 0; r < robots && r < 40; ++r) {
    const double lx = L + 80.0 * static_cast<double>(r % 8),
                 ly = H - 14.0 * static_cast<double>(legend_rows) + 14.0 * static_cast<double>(r / 8);
    s += fmt::format("<line x1=\"{0:.1f}\" x2=\"{1:.1f}\" y1=\"{2:.1f}\" y2=\"{2:.1f}\" stroke=\"{3}\" "
                     "stroke-width=\"3\"/><text x=\"{4:.1f}\" y=\"{5:.1f}\">{6}</text>\n",
                     lx, lx + 16, ly, colour(r), lx + 20, ly + 4, escape(names[r]));
  }
  s += "</g>\n</svg>\n";
  return s;
}

std::string render_schedule_svg(const PlanFile& plan, const ProjectDiagram& d,
                                const ScheduleChartOptions& options) {
  const std::size_t robots = plan.robots.size();
  const double row = 46, L = 90, R = 30, T = 80, B = 70, pw = 900;
  const double W = L + pw + R, H = T + row * std::max<std::size_t>(robots, 1) + B;
  const double span = std::max(plan.makespan, 1e-9);
  auto X = [&](double t) { return L + t / span * pw; };
  auto Y = [&](std::size_t r) { return T + row * r; };  // top of robot r's row
  std::string s = svg::header(W, H);
  s += "<defs><pattern id=\"hatch\" width=\"6\" height=\"6\" patternUnits=\"userSpaceOnUse\" "
       "patternTransform=\"rotate(45)\"><rect width=\"6\" height=\"6\" fill=\"#eee\"/><line x1=\"0\" y1=\"0\" "
       "x2=\"0\" y2=\"6\" stroke=\"#999\" stroke-width=\"2\"/></pattern></defs>\n";
  s += svg::title(10, fmt::format("Schedule: makespan {:.2f}{}", plan.makespan,
                                  options.safe_time ? fmt::format(", ST = {:g}", *options.safe_time) : ""));
  s += "<text x=\"10\" y=\"42\" font-size=\"11\" fill=\"#444\">bars: moving (colour), waiting (hatched); "
       "diamonds: passing a shared node; thin bars below: the paper's Step 4 window for that pass;</text>\n"
       "<text x=\"10\" y=\"56\" font-size=\"11\" fill=\"#444\">dotted: the time between consecutive robots "
       "passing a node (red where shorter than ST)</text>\n";
  s += time_axis(span, H - B + 8, X, T - 6);
  s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">time</text>\n", L + pw / 2, H - B + 36);
  // Rows: moving and waiting stretches.
  s += "<g id=\"rows\">\n";
  for (std::size_t r = 0; r < robots; ++r) {
    const PlanRobot& pr = plan.robots[r];
    const double y = Y(r) + 8, h = 16;
    s += fmt::format("<g class=\"row\" data-robot=\"{0}\"><text x=\"{1:.1f}\" y=\"{2:.1f}\" text-anchor=\"end\" "
                     "font-weight=\"bold\" fill=\"{3}\">{0}</text>\n",
                     escape(pr.name), L - 8, y + 12, colour(r));
    const Trajectory& k = pr.trajectory;
    if (!k.empty() && k.front().t > 0) {
      s += fmt::format("<rect class=\"wait\" x=\"{:.2f}\" y=\"{:.1f}\" width=\"{:.2f}\" height=\"{}\" "
                       "fill=\"url(#hatch)\"/>\n",
                       X(0), y, X(k.front().t) - X(0), h);
    }
    for (std::size_t q = 1; q < k.size(); ++q) {
      const double t0 = k[q - 1].t, t1 = k[q].t;
      if (t1 <= t0) continue;
      const bool waiting = k[q - 1].p == k[q].p;
      s += fmt::format("<rect class=\"{}\" x=\"{:.2f}\" y=\"{:.1f}\" width=\"{:.2f}\" height=\"{}\" fill=\"{}\" "
                       "fill-opacity=\"{}\"/>\n",
                       waiting ? "wait" : "move", X(t0), y, std::max(0.3, X(t1) - X(t0)), h,
                       waiting ? "url(#hatch)" : colour(r), waiting ? 1.0 : 0.75);
      if (waiting && X(t1) - X(t0) > 44) {
        s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"9\" text-anchor=\"middle\">wait {:.1f}</text>\n",
                         (X(t0) + X(t1)) / 2, y + 11, t1 - t0);
      }
    }
    s += "</g>\n";
  }
  s += "</g>\n";
  // Node passes, windows and gaps.
  std::map<std::size_t, std::vector<std::pair<double, std::size_t>>> passes;  // node -> (time, robot)
  std::map<std::size_t, std::string> place_name;
  const std::vector<MeetingPlace> places = meeting_places(d);
  for (const MeetingPlace& place : places) {
    for (std::size_t k : place.arriving) {
      const Activity& a = d.activities[k];
      if (a.robot >= robots) continue;
      // One key per place: its first arriving activity's node.
      const std::size_t key = d.activities[place.arriving.front()].to;
      place_name[key] = place.name;
      passes[key].push_back({time_reaching(plan.robots[a.robot].trajectory, a.to_s), a.robot});
    }
  }
  // The paper's Step 4 windows exist on its node diagram only.
  std::optional<NodeSchedule> windows;
  if (d.acyclic && d.kind == ProjectKind::kNodes) windows = schedule_nodes(d, robots, options.safe_time.value_or(0.0));
  s += "<g id=\"passes\" font-size=\"10\">\n";
  for (auto& [v, list] : passes) {
    std::sort(list.begin(), list.end());
    for (const auto& [t, r] : list) {
      const double x = X(t), y = Y(r) + 16;
      s += fmt::format("<g class=\"pass\" data-node=\"{0}\"><path d=\"M{1:.1f},{2:.1f} l6,6 l-6,6 l-6,-6 z\" "
                       "fill=\"white\" stroke=\"#000\"/><text x=\"{1:.1f}\" y=\"{3:.1f}\" text-anchor=\"middle\" "
                       "font-weight=\"bold\">{0}</text></g>\n",
                       escape(place_name[v]), x, y - 6, y - 8);
      if (windows) {
        if (const NodePass* p = windows->find(r, v)) {
          const double wy = Y(r) + 30;
          s += fmt::format("<g class=\"window\"><line x1=\"{0:.1f}\" x2=\"{1:.1f}\" y1=\"{2:.1f}\" y2=\"{2:.1f}\" "
                           "stroke=\"{3}\" stroke-width=\"3\" stroke-opacity=\"0.5\"/><line x1=\"{0:.1f}\" "
                           "x2=\"{0:.1f}\" y1=\"{4:.1f}\" y2=\"{5:.1f}\" stroke=\"{3}\"/><line x1=\"{1:.1f}\" "
                           "x2=\"{1:.1f}\" y1=\"{4:.1f}\" y2=\"{5:.1f}\" stroke=\"{3}\"/><title>{6}: pass {7} "
                           "between {8:.2f} and {9:.2f}</title></g>\n",
                           X(p->earliest), std::max(X(p->latest), X(p->earliest) + 1), wy, colour(r), wy - 3, wy + 3,
                           escape(plan.robots[r].name), escape(d.nodes[v].name), p->earliest, p->latest);
        }
      }
    }
    for (std::size_t q = 1; q < list.size(); ++q) {
      const auto [ta, ra] = list[q - 1];
      const auto [tb, rb] = list[q];
      const double gap = tb - ta;
      const bool short_gap = options.safe_time && gap < *options.safe_time - 1e-6;
      const double ya = Y(ra) + 16, yb = Y(rb) + 16;
      s += fmt::format("<g class=\"gap\"><path d=\"M{:.1f},{:.1f} L{:.1f},{:.1f}\" stroke=\"{}\" stroke-dasharray=\"2,2\" "
                       "fill=\"none\"/><text x=\"{:.1f}\" y=\"{:.1f}\" fill=\"{}\">{}{:.1f}</text></g>\n",
                       X(ta), ya, X(tb), yb, short_gap ? "#d00" : "#555", (X(ta) + X(tb)) / 2 + 3, (ya + yb) / 2,
                       short_gap ? "#d00" : "#555", short_gap ? "&lt; ST: " : "Δ ", gap);
    }
  }
  s += "</g>\n</svg>\n";
  return s;
}

}  // namespace cpsm
