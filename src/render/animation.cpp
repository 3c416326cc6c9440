#include <cpsm/render/animation.hpp>

#include <cpsm/plan/timing.hpp>

#include <nlohmann/json.hpp>

#include "svg_util.hpp"

namespace cpsm {

namespace {

// The player. Plain ES2017 and SVG DOM, no libraries, so the page works offline.
constexpr const char* kPlayer = R"JS(
(function () {
  const plan = JSON.parse(document.getElementById('plan-data').textContent);
  const nodes = JSON.parse(document.getElementById('node-data').textContent);
  const NS = 'http://www.w3.org/2000/svg';
  const b = plan.bounds;  // [minx, miny, maxx, maxy]
  let minx = b[0], miny = b[1], maxx = b[2], maxy = b[3];
  if (plan.boundary) for (const p of plan.boundary) {
    minx = Math.min(minx, p[0]); miny = Math.min(miny, p[1]);
    maxx = Math.max(maxx, p[0]); maxy = Math.max(maxy, p[1]);
  }
  const pad = 20, scale = Math.min(900 / (maxx - minx), 600 / (maxy - miny));
  const W = (maxx - minx) * scale + 2 * pad, H = (maxy - miny) * scale + 2 * pad;
  const px = x => pad + (x - minx) * scale, py = y => pad + (maxy - y) * scale;
  const wx = X => (X - pad) / scale + minx, wy = Y => maxy - (Y - pad) / scale;
  const svg = document.getElementById('map');
  svg.setAttribute('width', W); svg.setAttribute('height', H);
  svg.setAttribute('viewBox', `0 0 ${W} ${H}`);
  function el(name, attrs, parent) {
    const e = document.createElementNS(NS, name);
    for (const k in attrs) e.setAttribute(k, attrs[k]);
    (parent || svg).appendChild(e);
    return e;
  }
  const pts = ring => ring.map(p => `${px(p[0]).toFixed(2)},${py(p[1]).toFixed(2)}`).join(' ');
  el('rect', {x: px(b[0]), y: py(b[3]), width: (b[2] - b[0]) * scale, height: (b[3] - b[1]) * scale,
              fill: '#fafafa', stroke: '#444'});
  if (plan.boundary) el('polygon', {points: pts(plan.boundary), fill: 'white', stroke: '#000', 'stroke-width': 2});
  for (const o of plan.obstacles) {
    if (o.type === 'circle') el('circle', {cx: px(o.center[0]), cy: py(o.center[1]), r: o.radius * scale, fill: '#333'});
    else if (o.type === 'rectangle') el('rect', {x: px(o.min[0]), y: py(o.max[1]), width: (o.max[0] - o.min[0]) * scale,
                                                height: (o.max[1] - o.min[1]) * scale, fill: '#333'});
    else el('polygon', {points: pts(o.points), fill: '#333'});
  }
  const colours = JSON.parse(document.getElementById('style-data').textContent).colours;
  const robots = plan.robots;
  robots.forEach((r, i) => {
    r.colour = colours[i];
    el('polyline', {points: pts(r.path), fill: 'none', stroke: r.colour, 'stroke-width': 1.5, 'stroke-opacity': 0.6});
    el('rect', {x: px(r.goal[0]) - 4, y: py(r.goal[1]) - 4, width: 8, height: 8, fill: 'none', stroke: r.colour});
  });
  // Nodes are diamonds (places), robots discs: a lit node keeps its shape and takes the passing
  // robot's colour on its outline only.
  const diamond = (x, y, d) => `${x},${y - d} ${x + d},${y} ${x},${y + d} ${x - d},${y}`;
  const nodeEls = nodes.map(n => {
    const g = el('g', {class: 'node', 'data-node': n.name});
    const c = el('polygon', {points: diamond(px(n.at[0]), py(n.at[1]), 6), fill: 'white', stroke: '#000',
                             'stroke-width': 1.5}, g);
    const t = el('text', {x: px(n.at[0]) + 8, y: py(n.at[1]) - 8, 'font-size': 13, 'font-weight': 'bold'}, g);
    t.textContent = n.name;
    return c;
  });
  const discs = robots.map((r, i) => {
    const c = el('circle', {class: 'robot', 'data-robot': r.name, r: Math.max(r.radius * scale, 2),
                            fill: r.colour, 'fill-opacity': 0.75, stroke: '#000', 'stroke-width': 0.8});
    el('title', {}, c).textContent = r.name;  // hover
    return c;
  });
  // Names beside the robots while they fit; beyond 60 robots hovering names them.
  const labels = robots.length <= 60 ? robots.map(r => {
    const t = el('text', {class: 'robot-label', 'font-size': 11, 'font-weight': 'bold', fill: r.colour,
                          stroke: 'white', 'stroke-width': 3, 'paint-order': 'stroke'});
    t.textContent = r.name;
    return t;
  }) : [];
  const makespan = plan.makespan;
  function position(traj, t) {
    if (t <= traj[0][0]) return [traj[0][1], traj[0][2]];
    let lo = 0, hi = traj.length - 1;
    if (t >= traj[hi][0]) return [traj[hi][1], traj[hi][2]];
    while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (traj[mid][0] <= t) lo = mid; else hi = mid; }
    const a = traj[lo], c = traj[hi], span = c[0] - a[0];
    const u = span > 0 ? (t - a[0]) / span : 1;
    return [a[1] + u * (c[1] - a[1]), a[2] + u * (c[2] - a[2])];
  }
  const slider = document.getElementById('slider'), clock = document.getElementById('clock');
  const closest = document.getElementById('closest'), playButton = document.getElementById('play');
  const speedSelect = document.getElementById('speed');
  slider.max = makespan;
  slider.step = Math.max(makespan / 2000, 1e-6);
  let now = 0, playing = false, last = null;
  function draw(t) {
    now = Math.min(Math.max(t, 0), makespan);
    const at = robots.map(r => position(r.trajectory, now));
    at.forEach((p, i) => {
      discs[i].setAttribute('cx', px(p[0])); discs[i].setAttribute('cy', py(p[1]));
      if (labels.length) {
        const d = Math.max(robots[i].radius * scale, 2);
        labels[i].setAttribute('x', px(p[0]) + d + 2); labels[i].setAttribute('y', py(p[1]) - d - 2);
      }
    });
    nodes.forEach((n, k) => {
      let passing = null, passed = 0;
      for (const p of n.passes) {
        const r = robots[p.robot];
        const window = (r.radius + 1) / r.max_speed;
        if (Math.abs(now - p.t) <= window) passing = r;
        if (p.t <= now) passed++;
      }
      nodeEls[k].setAttribute('fill', passed === n.passes.length ? '#bbb' : 'white');
      nodeEls[k].setAttribute('stroke', passing ? passing.colour : '#000');
      nodeEls[k].setAttribute('stroke-width', passing ? 4 : 1.5);
    });
    let best = null;
    if (robots.length <= 400) {
      for (let i = 0; i < robots.length; i++) for (let j = i + 1; j < robots.length; j++) {
        const gap = Math.hypot(at[i][0] - at[j][0], at[i][1] - at[j][1]) - robots[i].radius - robots[j].radius;
        if (!best || gap < best.gap) best = {a: robots[i].name, b: robots[j].name, gap};
      }
    }
    clock.textContent = `t = ${now.toFixed(2)} / ${makespan.toFixed(2)}`;
    closest.textContent = best ? `closest pair: ${best.a} and ${best.b}, gap ${best.gap.toFixed(3)}` : '';
    slider.value = now;
  }
  function frame(ts) {
    if (!playing) return;
    if (last !== null) draw(now + (ts - last) / 1000 * Number(speedSelect.value));
    last = ts;
    if (now >= makespan) { pause(); return; }
    requestAnimationFrame(frame);
  }
  function play() {
    if (now >= makespan) now = 0;
    playing = true; last = null; playButton.textContent = 'pause'; requestAnimationFrame(frame);
  }
  function pause() { playing = false; playButton.textContent = 'play'; }
  playButton.addEventListener('click', () => playing ? pause() : play());
  slider.addEventListener('input', () => { pause(); draw(Number(slider.value)); });
  function state() {
    return {t: now, robots: robots.map((r, i) => ({name: r.name,
      x: wx(Number(discs[i].getAttribute('cx'))), y: wy(Number(discs[i].getAttribute('cy')))}))};
  }
  window.cpsmAnimation = {setTime: t => { pause(); draw(t); }, pause, play, state};
  const m = /[#&]t=([0-9.eE+-]+)/.exec(location.hash);
  if (m) {
    draw(Number(m[1]));
    document.getElementById('state').textContent = JSON.stringify(state());
  } else {
    draw(0);
    play();
  }
})();
)JS";

/// JSON inside a <script> element: "</script", "<!--" and "<script" would change how the HTML
/// parser reads the element (a name like "<!--<script>" keeps it open to the end of the page).
/// JSON has '<', '>' and '&' only inside strings, where \u escapes mean the same characters.
std::string script_safe(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '<': out += "\\u003c"; break;
      case '>': out += "\\u003e"; break;
      case '&': out += "\\u0026"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace

std::string render_animation_html(const PlanFile& plan, const ProjectDiagram& diagram, const std::string& title) {
  nlohmann::json nodes = nlohmann::json::array();
  for (const MeetingPlace& place : meeting_places(diagram)) {
    nlohmann::json passes = nlohmann::json::array();
    for (std::size_t k : place.arriving) {
      const Activity& a = diagram.activities[k];
      if (a.robot >= plan.robots.size()) continue;
      passes.push_back({{"robot", a.robot}, {"t", time_reaching(plan.robots[a.robot].trajectory, a.to_s)}});
    }
    nodes.push_back({{"name", place.name}, {"at", {place.where.x, place.where.y}}, {"passes", passes}});
  }
  const std::string heading = title.empty() ? "cpsm plan" : title;
  std::string html = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>" +
                     svg::escape(heading) + "</title>\n";
  html += R"(<style>
body { font-family: "DejaVu Sans", Arial, sans-serif; margin: 16px; color: #222; }
#controls { display: flex; gap: 12px; align-items: center; margin: 8px 0; }
#slider { width: 480px; }
#clock { font-variant-numeric: tabular-nums; min-width: 180px; }
#state { display: none; }
</style></head><body>
)";
  html += "<h3>" + svg::escape(heading) + "</h3>\n";
  html += R"(<div id="controls"><button id="play">play</button>
<label>speed <select id="speed"><option value="1">1x</option><option value="5">5x</option>
<option value="10">10x</option><option value="20" selected>20x</option><option value="50">50x</option>
<option value="100">100x</option></select></label>
<input id="slider" type="range" min="0" value="0"><span id="clock"></span></div>
<div id="closest"></div>
<svg id="map" xmlns="http://www.w3.org/2000/svg" font-family="DejaVu Sans, Arial, sans-serif"></svg>
<pre id="state"></pre>
)";
  html += "<script type=\"application/json\" id=\"plan-data\">" + script_safe(plan_to_json(plan)) + "</script>\n";
  html += "<script type=\"application/json\" id=\"node-data\">" + script_safe(nodes.dump()) + "</script>\n";
  html += "<script type=\"application/json\" id=\"style-data\">" +
          script_safe(nlohmann::json{{"colours", svg::colours(plan.robots.size())}}.dump()) + "</script>\n";
  html += std::string("<script>") + kPlayer + "</script>\n</body></html>\n";
  return html;
}

std::string render_failure_html(const std::string& svg, const std::string& title, const std::vector<std::string>& notes) {
  const std::string heading = title.empty() ? "cpsm: no plan" : title + ": no plan";
  std::string html = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>" +
                     svg::escape(heading) + "</title>\n<style>body { font-family: \"DejaVu Sans\", Arial, sans-serif; "
                     "margin: 16px; color: #222; } .why { color: #b00020; font-weight: bold; }</style></head><body>\n";
  html += "<h3>" + svg::escape(heading) + "</h3>\n";
  for (const std::string& n : notes) html += "<p class=\"why\">" + svg::escape(n) + "</p>\n";
  // The SVG inline, without its XML declaration.
  const auto start = svg.find("<svg");
  html += start == std::string::npos ? svg : svg.substr(start);
  html += "</body></html>\n";
  return html;
}

}  // namespace cpsm
