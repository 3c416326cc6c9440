#include <cpsm/plan/roadmap.hpp>

#include <cpsm/geometry/limits.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <tbb/parallel_for.h>

namespace cpsm {

void RoadmapParams::validate() const {
  if (!(spacing >= 0) || !std::isfinite(spacing)) throw std::invalid_argument("RoadmapParams.spacing must be >= 0");
  if (max_lattice_nodes < 16) throw std::invalid_argument("RoadmapParams.max_lattice_nodes must be >= 16");
}

namespace {

/// The cell of a grid map: the largest g such that every obstacle (and boundary) vertex lies on
/// a multiple of g from the bounds' corner, found as the smallest gap between distinct
/// coordinates and checked on all of them. 0 when the map is not a grid (circles, off-grid
/// vertices, no obstacles).
double grid_cell(const Workspace& ws) {
  std::vector<double> xs, ys;
  auto add = [&](Vec2 p) {
    xs.push_back(p.x - ws.bounds.min.x);
    ys.push_back(p.y - ws.bounds.min.y);
  };
  for (const Shape& s : ws.obstacles) {
    if (std::holds_alternative<CircleShape>(s)) return 0.0;
    if (const auto* r = std::get_if<RectangleShape>(&s)) {
      add(r->min);
      add(r->max);
    } else {
      for (Vec2 p : std::get<PolygonShape>(s).points) add(p);
    }
  }
  if (ws.boundary) {
    for (Vec2 p : *ws.boundary) add(p);
  }
  if (xs.empty()) return 0.0;
  double gap = INFINITY;
  for (auto* v : {&xs, &ys}) {
    std::sort(v->begin(), v->end());
    for (std::size_t k = 0; k + 1 < v->size(); ++k) {
      const double d = (*v)[k + 1] - (*v)[k];
      if (d > 1e-9 * std::max(1.0, std::abs((*v)[k + 1]))) gap = std::min(gap, d);
    }
    if (!v->empty() && std::abs(v->front()) > 1e-12) gap = std::min(gap, std::abs(v->front()));
  }
  if (!std::isfinite(gap) || gap <= 0) return 0.0;
  for (const auto* v : {&xs, &ys}) {
    for (double c : *v) {
      const double k = c / gap;
      if (std::abs(k - std::round(k)) > 1e-6) return 0.0;
    }
  }
  return gap;
}

}  // namespace

Lattice roadmap_lattice(const Workspace& ws, const Box& region, double radius, const RoadmapParams& params) {
  const Box b{{std::max(region.min.x, ws.bounds.min.x), std::max(region.min.y, ws.bounds.min.y)},
              {std::min(region.max.x, ws.bounds.max.x), std::min(region.max.y, ws.bounds.max.y)}};
  const double extent = std::max({b.width(), b.height(), 0.0});
  double h = params.spacing;
  bool aligned = false;
  double cell = 0;
  if (!(h > 0)) {
    h = std::max(2.05 * radius, extent / 128.0);
    // A scene of one point: any spacing will do.
    if (!(h > 0)) h = 1e-3 * std::max({1.0, ws.bounds.width(), ws.bounds.height()});
    cell = grid_cell(ws);
    // A grid map: the lattice on the cells' centres (or on an integer subdivision of a cell);
    // where robots span many cells (a ROS map at 5 cm, robots of 25 cm), on every k-th centre,
    // k the whole number of cells nearest below the spacing robots of this size need.
    if (cell > 0 && extent / cell <= 4096) {
      if (cell >= h) {
        h = cell / std::max(1.0, std::floor(cell / h));
      } else {
        h = cell * std::floor(h / cell);
      }
      aligned = true;
    }
  }
  // Within the node budget.
  const double cells = (std::max(b.width(), 0.0) / h + 1) * (std::max(b.height(), 0.0) / h + 1);
  if (cells > static_cast<double>(params.max_lattice_nodes)) {
    const double grow = std::sqrt(cells / static_cast<double>(params.max_lattice_nodes));
    h *= aligned ? std::ceil(grow) : grow;
  }
  // The origin on the bounds' lattice (cells' centres on grid maps), at or before the region.
  const Vec2 first = ws.bounds.min + Vec2{h / 2, h / 2};
  const Vec2 origin{first.x + std::max(0.0, std::floor((b.min.x - first.x) / h)) * h,
                    first.y + std::max(0.0, std::floor((b.min.y - first.y) / h)) * h};
  Lattice out{h, origin, false};
  // Odd multiples of half a cell are the cells' centres when h is the cell.
  out.covers_grid = aligned && h == cell && 2 * radius < cell * (1 - 1e-9);
  return out;
}

std::size_t Roadmap::edge_count() const {
  std::size_t n = 0;
  for (const auto& a : adjacency_) n += a.size();
  return n;
}

void Roadmap::index_buckets() {
  Box box{origin_, origin_};
  for (Vec2 p : nodes_) {
    box.min = {std::min(box.min.x, p.x), std::min(box.min.y, p.y)};
    box.max = {std::max(box.max.x, p.x), std::max(box.max.y, p.y)};
  }
  origin_ = box.min;
  // Buckets of the lattice's spacing, but at most 1024 along a side (corners may lie far from
  // a small lattice).
  bucket_ = std::max({spacing_, (box.max.x - box.min.x) / 1024, (box.max.y - box.min.y) / 1024});
  bx_ = limits::clamped_count((box.max.x - box.min.x) / bucket_ + 1, 1, 1025);
  by_ = limits::clamped_count((box.max.y - box.min.y) / bucket_ + 1, 1, 1025);
  std::vector<std::uint32_t> count(static_cast<std::size_t>(bx_) * by_ + 1, 0);
  auto cell_of = [&](Vec2 p) {
    const int cx = std::clamp(static_cast<int>((p.x - origin_.x) / bucket_), 0, bx_ - 1);
    const int cy = std::clamp(static_cast<int>((p.y - origin_.y) / bucket_), 0, by_ - 1);
    return static_cast<std::size_t>(cy) * bx_ + cx;
  };
  for (Vec2 p : nodes_) ++count[cell_of(p) + 1];
  for (std::size_t k = 1; k < count.size(); ++k) count[k] += count[k - 1];
  bucket_start_ = count;
  bucket_nodes_.assign(nodes_.size(), 0);
  for (std::size_t k = 0; k < nodes_.size(); ++k) bucket_nodes_[count[cell_of(nodes_[k])]++] = static_cast<std::uint32_t>(k);
}

template <class F>
void Roadmap::for_each_near(Vec2 p, double radius, F&& f) const {
  if (nodes_.empty()) return;
  auto cell = [&](double v, double o, int n) {
    return std::clamp(static_cast<int>(std::floor(std::clamp((v - o) / bucket_, -1.0, 1e7))), 0, n - 1);
  };
  const int x0 = cell(p.x - radius, origin_.x, bx_), x1 = cell(p.x + radius, origin_.x, bx_);
  const int y0 = cell(p.y - radius, origin_.y, by_), y1 = cell(p.y + radius, origin_.y, by_);
  for (int cy = y0; cy <= y1; ++cy) {
    for (int cx = x0; cx <= x1; ++cx) {
      const std::size_t c = static_cast<std::size_t>(cy) * bx_ + cx;
      for (std::uint32_t k = bucket_start_[c]; k < bucket_start_[c + 1]; ++k) {
        const std::uint32_t v = bucket_nodes_[k];
        if (distance(nodes_[v], p) <= radius) f(v);
      }
    }
  }
}

Roadmap Roadmap::build(const Environment& env, const Workspace& ws, const Box& region, const RoadmapParams& params,
                       const Termination& termination) {
  params.validate();
  Roadmap map;
  const Lattice lattice = roadmap_lattice(ws, region, env.radius(), params);
  const double h = lattice.spacing;
  const Vec2 origin = lattice.origin;
  map.spacing_ = h;
  const Box b{{std::max(region.min.x, ws.bounds.min.x), std::max(region.min.y, ws.bounds.min.y)},
              {std::min(region.max.x, ws.bounds.max.x), std::min(region.max.y, ws.bounds.max.y)}};
  const int nx = limits::clamped_count((b.max.x - origin.x) / h + 1, 1, 1 << 20), ny = limits::clamped_count((b.max.y - origin.y) / h + 1, 1, 1 << 20);
  // Lattice vertices: the free lattice points, row by row (rows in parallel, kept in order).
  std::vector<std::vector<std::int32_t>> free_in_row(static_cast<std::size_t>(ny));
  tbb::parallel_for(0, ny, [&](int y) {
    if (termination.should_stop()) return;
    for (int x = 0; x < nx; ++x) {
      const Vec2 p = origin + Vec2{x * h, y * h};
      if (b.contains(p) && env.point_free(p)) free_in_row[static_cast<std::size_t>(y)].push_back(x);
    }
  });
  std::vector<std::int32_t> id(static_cast<std::size_t>(nx) * ny, -1);
  for (int y = 0; y < ny; ++y) {
    for (std::int32_t x : free_in_row[static_cast<std::size_t>(y)]) {
      id[static_cast<std::size_t>(y) * nx + x] = static_cast<std::int32_t>(map.nodes_.size());
      map.nodes_.push_back(origin + Vec2{x * h, y * h});
    }
  }
  map.lattice_count_ = map.nodes_.size();
  // Corners of the inflated obstacles (those inside the bounds).
  const std::vector<Corner>& corners = env.corners();
  std::vector<std::int64_t> corner_node(corners.size(), -1);
  for (std::size_t c = 0; c < corners.size() && !lattice.covers_grid; ++c) {
    if (!b.contains(corners[c].point)) continue;
    corner_node[c] = static_cast<std::int64_t>(map.nodes_.size());
    map.nodes_.push_back(corners[c].point);
  }
  map.adjacency_.assign(map.nodes_.size(), {});
  map.index_buckets();
  // Lattice edges (each vertex's own, found in parallel; both directions are tested, so each
  // list is complete without writes to another's).
  static constexpr int kOffsets[16][2] = {{1, 0},  {0, 1},  {-1, 0}, {0, -1}, {1, 1},   {-1, 1},  {-1, -1}, {1, -1},
                                          {2, 1},  {1, 2},  {-1, 2}, {-2, 1}, {-2, -1}, {-1, -2}, {1, -2},  {2, -1}};
  tbb::parallel_for(0, ny, [&](int y) {
    if (termination.should_stop()) return;
    for (std::int32_t x : free_in_row[static_cast<std::size_t>(y)]) {
      const std::int32_t self = id[static_cast<std::size_t>(y) * nx + x];
      for (const auto& o : kOffsets) {
        const int qx = x + o[0], qy = y + o[1];
        if (qx < 0 || qy < 0 || qx >= nx || qy >= ny) continue;
        const std::int32_t other = id[static_cast<std::size_t>(qy) * nx + qx];
        if (other < 0) continue;
        const Vec2 a = map.nodes_[static_cast<std::size_t>(self)], c = map.nodes_[static_cast<std::size_t>(other)];
        if (env.segment_free(a, c)) map.adjacency_[static_cast<std::size_t>(self)].push_back({static_cast<std::uint32_t>(other), distance(a, c)});
      }
    }
  });
  // Corner edges: to every vertex within 2.3 spacings that it sees, and (few corners) along
  // the reduced visibility graph. Each corner's list in parallel; the lattice vertices' lists
  // gain the reverse edges afterwards, in corner order.
  const bool visibility = corners.size() <= params.max_visibility_corners;
  const std::size_t first_corner = map.lattice_count_;
  std::vector<std::vector<RoadmapEdge>> corner_edges(map.nodes_.size() - first_corner);
  tbb::parallel_for(std::size_t{0}, corners.size(), [&](std::size_t c) {
    if (corner_node[c] < 0 || termination.should_stop()) return;
    const auto self = static_cast<std::uint32_t>(corner_node[c]);
    const Vec2 p = map.nodes_[self];
    std::vector<RoadmapEdge>& out = corner_edges[self - first_corner];
    map.for_each_near(p, 2.3 * h, [&](std::uint32_t v) {
      if (v == self) return;
      // Corner-corner pairs near each other are tested once from each side; keep both.
      if (env.segment_free(p, map.nodes_[v])) out.push_back({v, distance(p, map.nodes_[v])});
    });
    if (visibility) {
      for (std::uint32_t j : env.corner_neighbours(c)) {
        if (corner_node[j] < 0) continue;
        const auto v = static_cast<std::uint32_t>(corner_node[j]);
        if (distance(p, map.nodes_[v]) <= 2.3 * h) continue;  // already there
        out.push_back({v, distance(p, map.nodes_[v])});
      }
    }
  });
  for (std::size_t k = 0; k < corner_edges.size(); ++k) {
    const auto self = static_cast<std::uint32_t>(first_corner + k);
    for (const RoadmapEdge& e : corner_edges[k]) {
      map.adjacency_[self].push_back(e);
      // The reverse edge: lattice vertices have no corner edges of their own, corners add
      // their own both ways (the visibility graph is symmetric, and so is "near and free").
      if (e.to < first_corner) map.adjacency_[e.to].push_back({self, e.length});
    }
  }
  for (auto& a : map.adjacency_) {
    std::sort(a.begin(), a.end(), [](const RoadmapEdge& x, const RoadmapEdge& y) { return x.to < y.to; });
    a.erase(std::unique(a.begin(), a.end(), [](const RoadmapEdge& x, const RoadmapEdge& y) { return x.to == y.to; }),
            a.end());
    // Zero-length edges (a corner on a lattice point) carry nothing.
    a.erase(std::remove_if(a.begin(), a.end(), [](const RoadmapEdge& e) { return !(e.length > 0); }), a.end());
  }
  map.complete_ = !termination.should_stop();
  return map;
}

std::vector<RoadmapEdge> Roadmap::attach(Vec2 p, const Environment& env) const {
  std::vector<RoadmapEdge> out;
  const double tol = env.tolerance() * 10;
  std::int64_t same = -1;
  for_each_near(p, tol, [&](std::uint32_t v) {
    if (same < 0) same = v;
  });
  if (same >= 0) return {{static_cast<std::uint32_t>(same), 0.0}};
  for_each_near(p, 2.3 * spacing_, [&](std::uint32_t v) {
    if (env.segment_free(p, nodes_[v])) out.push_back({v, distance(p, nodes_[v])});
  });
  if (out.empty()) {
    // A point in a passage narrower than the lattice: the nearest vertices it sees.
    std::vector<std::pair<double, std::uint32_t>> near;
    for (double r = 4 * spacing_; near.size() < 96 && r < 64 * spacing_; r *= 2) {
      near.clear();
      for_each_near(p, r, [&](std::uint32_t v) { near.push_back({distance(p, nodes_[v]), v}); });
    }
    std::sort(near.begin(), near.end());
    if (near.size() > 96) near.resize(96);
    for (const auto& [d, v] : near) {
      if (env.segment_free(p, nodes_[v])) out.push_back({v, d});
    }
  }
  std::sort(out.begin(), out.end(), [](const RoadmapEdge& x, const RoadmapEdge& y) { return x.to < y.to; });
  return out;
}

}  // namespace cpsm
