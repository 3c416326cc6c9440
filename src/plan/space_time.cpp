#include <cpsm/plan/space_time.hpp>

#include <cpsm/geometry/limits.hpp>
#include <cpsm/seed.hpp>
#include <cpsm/plan/timing.hpp>

#include "lattice.hpp"
#include "motion_overlap.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <future>
#include <map>
#include <numeric>
#include <queue>
#include <random>
#include <stdexcept>
#include <tbb/global_control.h>
#include <tbb/parallel_for_each.h>
#include <unordered_map>

namespace cpsm {

void SpaceTimeParams::validate() const {
  roadmap.validate();
  if (restarts < 0) throw std::invalid_argument("SpaceTimeParams.restarts must be >= 0");
  if (lns_iterations < 0) throw std::invalid_argument("SpaceTimeParams.lns_iterations must be >= 0");
  if (lns_stall < 1) throw std::invalid_argument("SpaceTimeParams.lns_stall must be >= 1");
  if (repair_stall < 0) throw std::invalid_argument("SpaceTimeParams.repair_stall must be >= 0");
  if (!(lns_target >= 0)) throw std::invalid_argument("SpaceTimeParams.lns_target must be >= 0");
  if (!(safe_time >= 0 && std::isfinite(safe_time))) throw std::invalid_argument("SpaceTimeParams.safe_time must be finite and >= 0");
  if (neighbourhood < 1) throw std::invalid_argument("SpaceTimeParams.neighbourhood must be >= 1");
  if (max_expansions < 1000) throw std::invalid_argument("SpaceTimeParams.max_expansions must be >= 1000");
  if (ramp_slices < 1) throw std::invalid_argument("SpaceTimeParams.ramp_slices must be >= 1");
  if (!(lattice_share > 0 && lattice_share <= 1)) throw std::invalid_argument("SpaceTimeParams.lattice_share must be in (0, 1]");
  if (!(lattice_maze_share > 0 && lattice_maze_share <= 1)) throw std::invalid_argument("SpaceTimeParams.lattice_maze_share must be in (0, 1]");
  if (!(prioritized_share > 0 && prioritized_share <= 1)) {
    throw std::invalid_argument("SpaceTimeParams.prioritized_share must be in (0, 1]");
  }
  if (!(lookup_window >= 0) || !std::isfinite(lookup_window)) {
    throw std::invalid_argument("SpaceTimeParams.lookup_window must be finite and >= 0");
  }
}

const char* to_string(SpaceTimeStatus status) {
  switch (status) {
    case SpaceTimeStatus::kSolved: return "solved";
    case SpaceTimeStatus::kNotFound: return "not found";
    case SpaceTimeStatus::kTimeout: return "timeout";
  }
  return "?";
}

namespace {

using detail::Interval;
using detail::Piece;
using detail::Segment;
using detail::unsafe_at;
using detail::unsafe_departures;
constexpr double kInf = detail::kForever;

std::string lattice_outcome(const lattice::Result& r) {
  switch (r.outcome) {
    case lattice::Outcome::kSolved: return "solved";
    case lattice::Outcome::kNotApplicable: return "not applicable: " + r.why;
    case lattice::Outcome::kNotFound: return r.why.empty() ? "not found" : "not found: " + r.why;
    case lattice::Outcome::kTimeout: return "timeout";
  }
  return "?";
}

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::vector<Segment> segments_of(const Trajectory& tr, double radius, std::uint32_t robot) {
  std::vector<Segment> out;
  if (tr.empty()) return out;
  if (tr.front().t > 0) out.push_back({0.0, tr.front().t, tr.front().p, {}, radius, robot});
  for (std::size_t k = 0; k + 1 < tr.size(); ++k) {
    const double dt = tr[k + 1].t - tr[k].t;
    if (!(dt > 0)) continue;
    out.push_back({tr[k].t, tr[k + 1].t, tr[k].p, (tr[k + 1].p - tr[k].p) / dt, radius, robot});
  }
  out.push_back({tr.back().t, kInf, tr.back().p, {}, radius, robot});
  return out;
}

void merge(std::vector<Interval>& v) {
  std::sort(v.begin(), v.end());
  std::size_t w = 0;
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (w > 0 && v[k].first <= v[w - 1].second) {
      v[w - 1].second = std::max(v[w - 1].second, v[k].second);
    } else {
      v[w++] = v[k];
    }
  }
  v.resize(w);
}

/// Every robot's motion, indexed by a uniform grid over the map: each cell lists the segments
/// whose swept disc's box touches it.
class Reservations {
 public:
  Reservations(const Box& bounds, double cell, std::size_t robots) : origin_(bounds.min), of_robot_(robots) {
    nx_ = limits::clamped_count(bounds.width() / cell + 1, 1, 1024);
    ny_ = limits::clamped_count(bounds.height() / cell + 1, 1, 1024);
    cell_x_ = bounds.width() / nx_ + 1e-300;
    cell_y_ = bounds.height() / ny_ + 1e-300;
    if (!(cell_x_ > 0)) cell_x_ = cell;
    if (!(cell_y_ > 0)) cell_y_ = cell;
    cells_.assign(static_cast<std::size_t>(nx_) * ny_, {});
    span_.assign(cells_.size(), 0.0);
  }

  void set(std::uint32_t robot, const std::vector<Segment>& segments) {
    clear(robot);
    for (const Segment& s : segments) {
      const auto id = static_cast<std::uint32_t>(segments_.size());
      segments_.push_back(s);
      alive_.push_back(1);
      of_robot_[robot].push_back(id);
      insert(id);
    }
    if (dead_ > 4096 && dead_ > segments_.size() / 2) rebuild();
  }
  void clear(std::uint32_t robot) {
    for (std::uint32_t id : of_robot_[robot]) {
      alive_[id] = 0;
      ++dead_;
    }
    of_robot_[robot].clear();
  }
  /// Calls f for every live segment whose box meets `box`, once each, skipping robots marked
  /// in `ignore`.
  template <class F>
  void query(const Box& box, const std::vector<char>& ignore, F&& f, double from = -kInf, double to = kInf) const {
    const auto [x0, y0] = cell_of(box.min);
    const auto [x1, y1] = cell_of(box.max);
    ++epoch_;
    if (stamp_.size() < segments_.size()) stamp_.resize(segments_.size(), 0);
    for (int cy = y0; cy <= y1; ++cy) {
      for (int cx = x0; cx <= x1; ++cx) {
        // A cell's entries are sorted by their end time: those over before `from` (most of
        // them, late in a search) are skipped at once.
        const std::size_t c = static_cast<std::size_t>(cy) * nx_ + cx;
        const std::vector<Entry>& cell = cells_[c];
        const auto by_end = [](const Entry& e, double t) { return e.t1 < t; };
        // ... and those ending after `to` plus the cell's longest finite entry begin after
        // `to`: skipped at once to the entries that last for ever (a robot at rest).
        const double stop = to + span_[c];
        for (auto entry = std::lower_bound(cell.begin(), cell.end(), from, by_end); entry != cell.end(); ++entry) {
          if (entry->t1 > stop && std::isfinite(entry->t1)) {
            entry = std::lower_bound(entry, cell.end(), kInf, by_end);
            if (entry == cell.end()) break;
          }
          if (entry->t0 > to) continue;
          const std::uint32_t id = entry->id;
          if (!alive_[id] || stamp_[id] == epoch_) continue;
          const Segment& s = segments_[id];
          stamp_[id] = epoch_;
          if (ignore[s.robot]) continue;
          const Box b = box_of(s);
          if (b.max.x < box.min.x || b.min.x > box.max.x || b.max.y < box.min.y || b.min.y > box.max.y) continue;
          f(s);
        }
      }
    }
  }

 private:
  static Box box_of(const Segment& s) {
    const Vec2 p1 = std::isfinite(s.t1) ? s.p0 + s.v * (s.t1 - s.t0) : s.p0;
    return {{std::min(s.p0.x, p1.x) - s.radius, std::min(s.p0.y, p1.y) - s.radius},
            {std::max(s.p0.x, p1.x) + s.radius, std::max(s.p0.y, p1.y) + s.radius}};
  }
  std::pair<int, int> cell_of(Vec2 p) const {
    const double fx = (p.x - origin_.x) / cell_x_, fy = (p.y - origin_.y) / cell_y_;
    return {std::clamp(static_cast<int>(std::floor(std::clamp(fx, -1.0, 1e7))), 0, nx_ - 1),
            std::clamp(static_cast<int>(std::floor(std::clamp(fy, -1.0, 1e7))), 0, ny_ - 1)};
  }
  void insert(std::uint32_t id) {
    const Segment& s = segments_[id];
    const Box b = box_of(s);
    const auto [x0, y0] = cell_of(b.min);
    const auto [x1, y1] = cell_of(b.max);
    const Vec2 p1 = std::isfinite(s.t1) ? s.p0 + s.v * (s.t1 - s.t0) : s.p0;
    const bool long_one = (x1 - x0 + 1) * (y1 - y0 + 1) > 4;
    for (int cy = y0; cy <= y1; ++cy) {
      for (int cx = x0; cx <= x1; ++cx) {
        if (long_one) {
          // Only the cells the swept disc reaches (a long diagonal move crosses few of its box's).
          const Vec2 c{origin_.x + (cx + 0.5) * cell_x_, origin_.y + (cy + 0.5) * cell_y_};
          const double half = 0.5 * std::hypot(cell_x_, cell_y_);
          if (point_segment_distance(c, s.p0, p1) > s.radius + half) continue;
        }
        const std::size_t c = static_cast<std::size_t>(cy) * nx_ + cx;
        std::vector<Entry>& cell = cells_[c];
        const Entry entry{s.t0, s.t1, id};
        if (std::isfinite(s.t1)) span_[c] = std::max(span_[c], s.t1 - s.t0);
        if (sorted_) {
          cell.insert(std::upper_bound(cell.begin(), cell.end(), entry, [](const Entry& x, const Entry& y) { return x.t1 < y.t1; }), entry);
        } else {
          cell.push_back(entry);
        }
      }
    }
  }
  void rebuild() {
    std::vector<Segment> old;
    old.swap(segments_);
    alive_.clear();
    for (auto& c : cells_) c.clear();
    std::fill(span_.begin(), span_.end(), 0.0);
    sorted_ = false;  // each cell sorted once below
    for (auto& list : of_robot_) {
      std::vector<std::uint32_t> ids;
      for (std::uint32_t id : list) {
        const auto nid = static_cast<std::uint32_t>(segments_.size());
        segments_.push_back(old[id]);
        alive_.push_back(1);
        ids.push_back(nid);
        insert(nid);
      }
      list = std::move(ids);
    }
    for (auto& c : cells_) std::stable_sort(c.begin(), c.end(), [](const Entry& x, const Entry& y) { return x.t1 < y.t1; });
    sorted_ = true;
    dead_ = 0;
    stamp_.assign(segments_.size(), 0);
    epoch_ = 0;
  }

  double cell_x_ = 1, cell_y_ = 1;
  Vec2 origin_;
  int nx_ = 1, ny_ = 1;
  struct Entry {
    double t0, t1;
    std::uint32_t id;
  };
  std::vector<std::vector<Entry>> cells_;  // each sorted by t1 (while sorted_)
  std::vector<double> span_;               // per cell: the longest t1 - t0 of its finite entries
  bool sorted_ = true;
  std::vector<Segment> segments_;
  std::vector<char> alive_;
  std::vector<std::vector<std::uint32_t>> of_robot_;
  std::size_t dead_ = 0;
  mutable std::vector<std::uint32_t> stamp_;
  mutable std::uint32_t epoch_ = 0;
};

/// One robot's graph: its size's roadmap plus its own start and goal (and, for a start or goal
/// inside the inflation's excess, the free point next to it).
struct RobotGraph {
  const Roadmap* roadmap = nullptr;
  std::uint32_t start = 0, goal = 0;
  std::vector<Vec2> extra_points;                     // nodes roadmap.size() + k
  std::vector<std::vector<RoadmapEdge>> extra_edges;  // their edges
  std::unordered_map<std::uint32_t, std::vector<RoadmapEdge>> back_edges;  // roadmap node -> extra nodes
  std::vector<float> to_goal;  // shortest length to the goal, per node (Dijkstra)
  bool ok = false;

  std::size_t size() const { return roadmap->size() + extra_points.size(); }
  Vec2 point(std::uint32_t v) const { return v < roadmap->size() ? roadmap->node(v) : extra_points[v - roadmap->size()]; }
  template <class F>
  void for_each_edge(std::uint32_t v, F&& f) const {
    if (v < roadmap->size()) {
      for (const RoadmapEdge& e : roadmap->edges(v)) f(e);
      if (!back_edges.empty()) {
        const auto it = back_edges.find(v);
        if (it != back_edges.end()) {
          for (const RoadmapEdge& e : it->second) f(e);
        }
      }
    } else {
      for (const RoadmapEdge& e : extra_edges[v - roadmap->size()]) f(e);
    }
  }
  /// The node for point p: a roadmap vertex at p, or a new node joined to the vertices it sees.
  std::optional<std::uint32_t> terminal(Vec2 p, const Environment& env) {
    if (!env.point_free(p)) {
      const std::optional<Vec2> q = env.free_point_near(p);
      if (!q || *q == p) return std::nullopt;
      const std::optional<std::uint32_t> inner = terminal(*q, env);
      if (!inner) return std::nullopt;
      return add(p, {{*inner, distance(p, *q)}});
    }
    std::vector<RoadmapEdge> edges = roadmap->attach(p, env);
    if (edges.empty()) return std::nullopt;
    if (edges.size() == 1 && edges[0].length == 0) return edges[0].to;
    return add(p, std::move(edges));
  }
  /// An edge both ways between two nodes of this graph.
  void link(std::uint32_t a, std::uint32_t b, double length) {
    auto one_way = [&](std::uint32_t from, std::uint32_t to) {
      if (from < roadmap->size()) {
        back_edges[from].push_back({to, length});
      } else {
        extra_edges[from - roadmap->size()].push_back({to, length});
      }
    };
    one_way(a, b);
    one_way(b, a);
  }
  std::uint32_t add(Vec2 p, std::vector<RoadmapEdge> edges) {
    const auto id = static_cast<std::uint32_t>(roadmap->size() + extra_points.size());
    extra_points.push_back(p);
    for (const RoadmapEdge& e : edges) {
      if (e.to < roadmap->size()) {
        back_edges[e.to].push_back({id, e.length});
      } else {
        extra_edges[e.to - roadmap->size()].push_back({id, e.length});
      }
    }
    extra_edges.push_back(std::move(edges));
    return id;
  }
  void shortest_lengths() {
    to_goal.assign(size(), std::numeric_limits<float>::infinity());
    std::vector<double> dist(size(), kInf);
    using Item = std::pair<double, std::uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
    dist[goal] = 0;
    open.push({0.0, goal});
    while (!open.empty()) {
      const double d = open.top().first;
      const std::uint32_t v = open.top().second;
      open.pop();
      if (d > dist[v]) continue;
      for_each_edge(v, [&](const RoadmapEdge& e) {
        const double nd = d + e.length;
        if (nd < dist[e.to]) {
          dist[e.to] = nd;
          open.push({nd, e.to});
        }
      });
    }
    for (std::size_t k = 0; k < dist.size(); ++k) to_goal[k] = static_cast<float>(dist[k]);
  }
};

struct RobotInfo {
  double radius = 0;
  MotionLimits limits;
  RobotGraph graph;
  double lower_bound = 0;  ///< alone on its roadmap's shortest path, rest to rest
};

}  // namespace

struct SpaceTimeMaps::Impl {
  bool built = false;
  std::map<double, Roadmap> roadmaps;  // by radius; the graphs point into it
  std::vector<RobotInfo> robots;
  double spacing = 0;
  std::size_t nodes = 0, edges = 0;
};

namespace {

class Planner {
 public:
  /// Robots whose rest for ever (at the end of their trajectories) the hard search ignores: a
  /// robot parked at its goal that will step aside for the one planned (empty: none).
  std::vector<char> ignore_resting;
  Planner(const std::vector<Vec2>& starts, const std::vector<Vec2>& goals, std::vector<RobotInfo>& robots,
          Reservations& reservations, const SpaceTimeParams& params, double pad)
      : starts_(starts), goals_(goals), robots_(robots), reservations_(reservations), params_(params), pad_(pad),
        ignore_(robots.size(), 0) {}

  /// The earliest-arriving trajectory of robot i against everything reserved (except the
  /// robots marked in `ignore`); nothing when there is none within the search's budget.
  /// With `from` (a vertex of its graph and a time), the trajectory starts there then instead
  /// of at the robot's start at 0. With a `deadline`, nothing where it cannot arrive by then:
  /// the search stops once every open state's estimate (arrival + distance to go at full
  /// speed, consistent, so never above the arrival it leads to) exceeds it, and finds what it
  /// finds without one wherever that arrives in time.
  std::optional<Trajectory> plan(std::uint32_t i, const std::vector<char>& ignore, const Termination& termination,
                                 bool& cut, std::optional<std::pair<std::uint32_t, double>> from = std::nullopt,
                                 double deadline = kInf) {
    RobotInfo& info = robots_[i];
    const RobotGraph& g = info.graph;
    ignore_ = ignore;
    ignore_[i] = 1;
    nodes_.clear();
    states_.clear();
    while (!open_.empty()) open_.pop();
    const double vmax = info.limits.max_speed;
    const auto [v0, t0] = from.value_or(std::pair<std::uint32_t, double>{g.start, 0.0});
    horizon_ = -kInf;
    const std::vector<Interval>& start_iv = intervals(i, v0);
    const auto within = std::find_if(start_iv.begin(), start_iv.end(), [t = t0](const Interval& iv) { return iv.first <= t && t <= iv.second; });
    if (within == start_iv.end()) return std::nullopt;
    push({v0, static_cast<std::uint32_t>(within - start_iv.begin()), t0, t0, kNoParent, 0.0}, t0 + g.to_goal[v0] / vmax);
    std::size_t expansions = 0;
    while (!open_.empty()) {
      if (std::get<0>(open_.top()) > deadline) return std::nullopt;
      if (!another_expansion(expansions, params_.max_expansions, termination, cut)) return std::nullopt;
      const std::uint32_t id = std::get<2>(open_.top());
      horizon_ = std::max(horizon_, std::get<0>(open_.top()));
      open_.pop();
      const State s = states_[id];
      NodeData& nd = nodes_[s.node];
      if (nd.closed[s.interval]) continue;
      nd.closed[s.interval] = 1;
      const Interval here = nd.safe[s.interval];
      if (s.node == g.goal && here.second == kInf) return trajectory(i, id);
      g.for_each_edge(s.node, [&](const RoadmapEdge& e) {
        if (!std::isfinite(g.to_goal[e.to])) return;
        expand(i, id, s, here, e);
      });
    }
    return std::nullopt;
  }

  /// A trajectory of robot i that meets few other robots (those not marked in `ignore`) and
  /// arrives early: safe-interval search with soft constraints (after SIPPS, Li et al., AAAI
  /// 2022), in continuous time. A vertex's time line is cut into its safe intervals and the
  /// stretches between them, each stretch costing the robots that are there then; an edge
  /// costs the robots its departure time meets on the way. States are expanded by arrival +
  /// distance to go + (robots met) x (the robot's trip alone), with dominance on (robots met,
  /// arrival) per vertex interval, so the first goal state reached for ever minimises that sum.
  /// Nothing when more than `max_expansions` states were expanded (or `cut`, the termination).
  std::optional<Trajectory> plan_soft(std::uint32_t i, const std::vector<char>& ignore, const Termination& termination,
                                      bool& cut, std::size_t max_expansions) {
    RobotInfo& info = robots_[i];
    const RobotGraph& g = info.graph;
    ignore_ = ignore;
    ignore_[i] = 1;
    soft_.clear();
    soft_states_.clear();
    while (!soft_open_.empty()) soft_open_.pop();
    const double vmax = info.limits.max_speed;
    // A robot met costs as much as the robot's whole trip alone: a long wait is worth less than
    // a collision, and the search stays an A* search instead of one exhausted per count.
    penalty_ = std::max(info.lower_bound, 1e-9);
    const SoftNode& start = soft_intervals(i, g.start);
    push_soft({g.start, 0, 0.0, 0.0, kNoParent, 0.0}, start.cost[0], g.to_goal[g.start] / vmax);
    std::size_t expansions = 0;
    while (!soft_open_.empty()) {
      if (!another_expansion(expansions, max_expansions, termination, cut)) return std::nullopt;
      const int met = std::get<1>(soft_open_.top());
      const std::uint32_t id = std::get<3>(soft_open_.top());
      soft_open_.pop();
      const State s = soft_states_[id];
      SoftNode& nd = soft_[s.node];
      if (dominated(nd.done[s.interval], met, s.arrival)) continue;
      nd.done[s.interval].push_back({met, s.arrival});
      const Interval here = nd.iv[s.interval];
      if (s.node == g.goal && here.second == kInf) {
        std::vector<State> chain;
        for (std::uint32_t k = id; k != kNoParent; k = soft_states_[k].parent) {
          if (soft_states_[k].parent_length >= 0) chain.push_back(soft_states_[k]);  // not a wait
        }
        std::reverse(chain.begin(), chain.end());
        return trajectory(i, chain);
      }
      // Waiting on into the next stretch of this vertex's time line.
      if (s.interval + 1 < nd.iv.size()) {
        const std::uint32_t next = s.interval + 1;
        const double t = nd.iv[next].first;
        push_soft({s.node, next, t, t, id, -1.0}, met + nd.cost[next], t + g.to_goal[s.node] / vmax);
      }
      g.for_each_edge(s.node, [&](const RoadmapEdge& e) {
        if (!std::isfinite(g.to_goal[e.to])) return;
        expand_soft(i, id, s, met, here, e);
      });
    }
    return std::nullopt;
  }

  /// Whether robot i can reach its goal from vertex v0 at all past the robots that rest from
  /// time 0 for ever (those not planned yet, waiting at their starts; not those marked in
  /// `ignore`), time aside: a search of its graph in which every vertex and edge within reach of
  /// such a rest is closed. Its reach is a hair shorter than the search's (1e-9 relative), so
  /// where this says no, the search around everyone (`plan` with the same `ignore`) finds
  /// nothing either: in a corridor or a maze, where one robot waiting in it cuts every way,
  /// that search would close every state it can reach before it gives up.
  bool reachable_past_resting(std::uint32_t i, const std::vector<char>& ignore, std::uint32_t v0) {
    const RobotInfo& info = robots_[i];
    const RobotGraph& g = info.graph;
    ignore_ = ignore;
    ignore_[i] = 1;
    const double r = info.radius + pad_;
    auto closed_near = [&](Vec2 a, Vec2 b) {
      bool closed = false;
      const Box box{{std::min(a.x, b.x) - r, std::min(a.y, b.y) - r}, {std::max(a.x, b.x) + r, std::max(a.y, b.y) + r}};
      reservations_.query(box, ignore_, [&](const Segment& s) {
        if (closed || s.t0 > 0 || std::isfinite(s.t1) || dot(s.v, s.v) > 0 || resting_ignored(s)) return;
        const double reach = (info.radius + s.radius + pad_) * (1 - 1e-9);
        if (point_segment_distance(s.p0, a, b) < reach) closed = true;
      }, kInf, 0.0);
      return closed;
    };
    std::vector<char> state(g.size(), 0);  // 1 reached, 2 closed
    auto open = [&](std::uint32_t v) {
      if (state[v] == 0) state[v] = closed_near(g.point(v), g.point(v)) ? 2 : 1;
      return state[v] == 1;
    };
    if (!open(v0)) return false;
    std::vector<std::uint32_t> stack{v0};
    std::vector<char> done(g.size(), 0);
    done[v0] = 1;
    while (!stack.empty()) {
      const std::uint32_t v = stack.back();
      stack.pop_back();
      if (v == g.goal) return true;
      g.for_each_edge(v, [&](const RoadmapEdge& e) {
        if (done[e.to] || !std::isfinite(g.to_goal[e.to]) || !open(e.to)) return;
        if (closed_near(g.point(v), g.point(e.to))) return;
        done[e.to] = 1;
        stack.push_back(e.to);
      });
    }
    return false;
  }

  /// The robots (not robot i) whose motion comes within `reach` of robot i's trajectory, for
  /// reach = the two radii plus half the search's margin: the pairs that collide.
  std::vector<std::uint32_t> colliding_with(std::uint32_t i, const Trajectory& t) {
    std::vector<std::uint32_t> out;
    std::fill(ignore_.begin(), ignore_.end(), 0);
    ignore_[i] = 1;
    const double radius = robots_[i].radius;
    for (const Segment& a : segments_of(t, radius, i)) {
      const Vec2 p1 = std::isfinite(a.t1) ? a.p0 + a.v * (a.t1 - a.t0) : a.p0;
      const double r = radius + pad_;
      const Box box{{std::min(a.p0.x, p1.x) - r, std::min(a.p0.y, p1.y) - r}, {std::max(a.p0.x, p1.x) + r, std::max(a.p0.y, p1.y) + r}};
      const double st = params_.safe_time;
      reservations_.query(box, ignore_, [&](const Segment& b) {
        if (ignore_[b.robot]) return;
        if (detail::segments_meet(a, b, radius + b.radius + 0.5 * pad_) ||
            (st > 0 && detail::segments_miss_safe_time(a, b, st, pad_))) {
          out.push_back(b.robot);
          ignore_[b.robot] = 1;  // counted once
        }
      }, a.t0 - st, a.t1 + st);
    }
    std::sort(out.begin(), out.end());
    return out;
  }

 private:
  static constexpr std::uint32_t kNoParent = std::numeric_limits<std::uint32_t>::max();
  bool resting_ignored(const Segment& s) const {
    return !ignore_resting.empty() && ignore_resting[s.robot] && !std::isfinite(s.t1) && s.t0 > 0;
  }
  /// Counts one more expansion of a search: false once `budget` is spent, or (cut) once the
  /// termination fired (asked every 256 expansions).
  static bool another_expansion(std::size_t& expansions, std::size_t budget, const Termination& termination, bool& cut) {
    if ((++expansions & 255) == 0 && termination.should_stop()) {
      cut = true;
      return false;
    }
    return expansions <= budget;
  }
  struct State {
    std::uint32_t node = 0, interval = 0;
    double arrival = 0;
    double depart = 0;  ///< from the parent's node
    std::uint32_t parent = kNoParent;
    double parent_length = 0;  ///< the move's length
    std::uint32_t via = kNoParent;  ///< the first vertex after the parent's (the move's corridor)
  };
  struct NodeData {
    std::vector<Interval> safe;
    std::vector<double> best;
    std::vector<char> closed;
  };

  /// Vertex v's safe intervals for the search under way. Only from the time the search can
  /// still arrive there on: with a consistent estimate (A*), every state made from now on
  /// arrives at v no earlier than the f of the state last expanded minus v's estimate, so the
  /// motions there that end earlier are not weighed (lookup_window 0: every motion from time
  /// 0). What is dropped only merges the intervals that end before then, where no state comes.
  const std::vector<Interval>& intervals(std::uint32_t robot, std::uint32_t v) {
    auto [it, fresh] = nodes_.try_emplace(v);
    NodeData& nd = it->second;
    if (!fresh) return nd.safe;
    const RobotInfo& info = robots_[robot];
    const Vec2 p = robots_[robot].graph.point(v);
    std::vector<Interval> unsafe;
    const double r = info.radius + pad_;
    // (The slack: the estimates are floats, consistent to a few parts in 1e8.)
    const double h = info.graph.to_goal[v] / info.limits.max_speed;
    const double reach_from =
        params_.lookup_window > 0 && horizon_ > -kInf ? horizon_ - h - 1e-6 * (1 + std::abs(horizon_) + h) : -kInf;
    const double st = params_.safe_time;
    reservations_.query(Box{{p.x - r, p.y - r}, {p.x + r, p.y + r}}, ignore_, [&](const Segment& s) {
      if (resting_ignored(s)) return;
      if (auto iv = unsafe_at(p, s, info.radius + s.radius + pad_)) unsafe.push_back(*iv);
      if (st > 0) {
        if (auto iv = detail::safe_time_at(p, s, st, pad_)) unsafe.push_back(*iv);
      }
    }, reach_from - st);
    merge(unsafe);
    double from = 0;
    for (const Interval& u : unsafe) {
      if (u.second < 0) continue;
      if (u.first > from) nd.safe.push_back({from, u.first});
      from = std::max(from, u.second);
    }
    if (from < kInf) nd.safe.push_back({from, kInf});
    // A safe interval of zero length (touching at one instant between two passes) is no place
    // to be: dropped.
    nd.safe.erase(std::remove_if(nd.safe.begin(), nd.safe.end(), [](const Interval& x) { return !(x.second > x.first) && x.first != 0; }),
                  nd.safe.end());
    nd.best.assign(nd.safe.size(), kInf);
    nd.closed.assign(nd.safe.size(), 0);
    return nd.safe;
  }

  /// A move from `from` over the edge to `first`, on through every vertex with exactly two
  /// neighbours (a corridor one robot wide, where no one can pass and waiting at its ends serves
  /// as well) that is not the robot's start or goal, up to 64 of them: the vertices passed, and
  /// the move's pieces relative to its departure. A corridor is one state of the search instead
  /// of one per cell.
  struct Move {
    std::vector<std::uint32_t> vertices;  // first ... last
    std::vector<Piece> pieces;
    double length = 0, duration = 0;
  };
  Move corridor_move(std::uint32_t robot, std::uint32_t from, std::uint32_t first, double first_length) const {
    const RobotInfo& info = robots_[robot];
    const RobotGraph& g = info.graph;
    Move m;
    m.vertices.push_back(first);
    m.length = first_length;
    std::vector<double> lengths{first_length};
    std::uint32_t prev = from, at = first;
    while (m.vertices.size() < 64 && at != g.start && at != g.goal) {
      std::uint32_t next[3];
      double next_length[3];
      int count = 0;
      g.for_each_edge(at, [&](const RoadmapEdge& e) {
        for (int k = 0; k < std::min(count, 3); ++k) {
          if (next[k] == e.to) return;
        }
        if (count < 3) {
          next[count] = e.to;
          next_length[count] = e.length;
        }
        ++count;
      });
      if (count != 2) break;
      const int k = next[0] == prev ? 1 : 0;
      if (next[1 - k] != prev || next[k] == from || !std::isfinite(g.to_goal[next[k]]) || !(next_length[k] > 0)) break;
      prev = at;
      at = next[k];
      m.vertices.push_back(at);
      lengths.push_back(next_length[k]);
      m.length += next_length[k];
    }
    if (!info.limits.max_accel) {
      double t = 0;
      Vec2 a = g.point(from);
      for (std::size_t k = 0; k < m.vertices.size(); ++k) {
        const Vec2 b = g.point(m.vertices[k]);
        const double dt = lengths[k] / info.limits.max_speed;
        m.pieces.push_back({t, t + dt, a, (b - a) / dt});
        t += dt;
        a = b;
      }
    } else {
      Path points{g.point(from)};
      for (std::uint32_t v : m.vertices) points.push_back(g.point(v));
      const Trajectory t = time_path(points, info.limits, 0.0, params_.ramp_slices);
      for (std::size_t k = 0; k + 1 < t.size(); ++k) {
        const double dt = t[k + 1].t - t[k].t;
        if (!(dt > 0)) continue;
        m.pieces.push_back({t[k].t, t[k + 1].t, t[k].p, (t[k + 1].p - t[k].p) / dt});
      }
    }
    m.duration = m.pieces.empty() ? 0.0 : m.pieces.back().tb;
    return m;
  }

  /// The departure times (within [from, to]) at which the move meets another robot, with whose;
  /// each piece is looked up by its own box.
  template <class F>
  void meetings(std::uint32_t robot, const Move& m, double from, double to, F&& f) const {
    const RobotInfo& info = robots_[robot];
    const double r = info.radius + pad_;
    for (const Piece& p : m.pieces) {
      const Vec2 a = p.pa, b = p.pa + p.v * (p.tb - p.ta);
      const Box box{{std::min(a.x, b.x) - r, std::min(a.y, b.y) - r}, {std::max(a.x, b.x) + r, std::max(a.y, b.y) + r}};
      const double st = params_.safe_time;
      reservations_.query(box, ignore_, [&](const Segment& seg) {
        if (resting_ignored(seg)) return;
        if (auto iv = unsafe_departures(p, seg, info.radius + seg.radius + pad_)) f(*iv, seg.robot);
        if (st > 0) {
          if (auto iv = detail::safe_time_departures(p, seg, st, pad_)) f(*iv, seg.robot);
        }
      }, from + p.ta - st, to + p.tb + st);
    }
  }



  void expand(std::uint32_t robot, std::uint32_t id, const State& s, Interval here, const RoadmapEdge& e) {
    const RobotInfo& info = robots_[robot];
    const RobotGraph& g = info.graph;
    const Move m = corridor_move(robot, s.node, e.to, e.length);
    if (m.pieces.empty()) return;
    const std::uint32_t end = m.vertices.back();
    const double duration = m.duration;
    const std::vector<Interval>& target = intervals(robot, end);
    const double leave_by = here.second;
    // Is any target interval reachable at all?
    bool any = false;
    for (const Interval& iv : target) {
      if (iv.second >= s.arrival + duration && iv.first <= leave_by + duration) any = true;
    }
    if (!any) return;
    // The departures that would collide on the way, looked up to the end of the source's safe
    // interval; where that lasts for ever (the vertex's last), from the arrival on in windows
    // that double (lookup_window move durations, twice that, ...) until the departure sought
    // is found: it is nearly always soon, and a lookup to the end weighs every motion near the
    // move until the end of the plan. `bad` holds every unsafe departure that meets
    // [s.arrival, looked_to], so a departure found there is the same as with every motion
    // weighed (lookup_window 0).
    std::vector<Interval> bad;
    double looked_to = s.arrival;
    // (At least a billionth of the time: a window that grows. kInf: to leave_by at once.)
    double width = params_.lookup_window > 0 && leave_by == kInf
                       ? std::max(params_.lookup_window * duration, 1e-9 * std::max(1.0, std::abs(s.arrival)))
                       : kInf;
    bool looked = false;
    auto look_further = [&] {
      const double until = std::max(looked_to, std::min(leave_by, looked_to + width));
      meetings(robot, m, looked_to, until, [&](Interval iv, std::uint32_t) { bad.push_back(iv); });
      merge(bad);
      looked_to = until;
      looked = true;
      width *= 2;
    };
    NodeData& nd = nodes_[end];
    for (std::size_t j = 0; j < target.size(); ++j) {
      const Interval iv = nd.safe[j];
      const double lo = std::max(s.arrival, iv.first - duration), hi = std::min(leave_by, iv.second - duration);
      if (lo > hi || nd.closed[j] || !(lo + duration < nd.best[j])) continue;  // (no earlier than the best: no use)
      double t = lo;
      while (true) {
        while (!looked || (looked_to < t && looked_to < leave_by)) look_further();
        for (const Interval& x : bad) {
          if (x.second < t) continue;
          if (x.first > t) break;
          t = x.second;
        }
        if (t <= looked_to || looked_to >= leave_by || t > hi || t == kInf) break;  // (kInf: a robot at rest for ever)
      }
      if (t > hi) continue;
      const double arrive = t + duration;
      if (!(arrive < nd.best[j])) continue;
      nd.best[j] = arrive;
      push({end, static_cast<std::uint32_t>(j), arrive, t, id, m.length, e.to}, arrive + g.to_goal[end] / info.limits.max_speed);
    }
  }

  /// A vertex's time line for the soft search: its safe intervals and the stretches between
  /// them, each with the number of robots there in it (0 for a safe one); contiguous from 0.
  struct SoftNode {
    std::vector<Interval> iv;
    std::vector<int> cost;
    std::vector<std::vector<std::pair<int, double>>> seen, done;  // (robots met, arrival), per interval
  };

  const SoftNode& soft_intervals(std::uint32_t robot, std::uint32_t v) {
    auto [it, fresh] = soft_.try_emplace(v);
    SoftNode& nd = it->second;
    if (!fresh) return nd;
    const RobotInfo& info = robots_[robot];
    const Vec2 p = info.graph.point(v);
    std::vector<std::pair<Interval, std::uint32_t>> unsafe;
    const double r = info.radius + pad_;
    const double st = params_.safe_time;
    reservations_.query(Box{{p.x - r, p.y - r}, {p.x + r, p.y + r}}, ignore_, [&](const Segment& s) {
      if (auto iv = unsafe_at(p, s, info.radius + s.radius + pad_)) {
        if (iv->second >= 0) unsafe.push_back({*iv, s.robot});
      }
      if (st > 0) {
        if (auto iv = detail::safe_time_at(p, s, st, pad_); iv && iv->second >= 0) unsafe.push_back({*iv, s.robot});
      }
    });
    std::sort(unsafe.begin(), unsafe.end());
    double from = 0;
    std::vector<std::uint32_t> who;
    for (std::size_t k = 0; k < unsafe.size();) {
      // One stretch: the unsafe intervals that overlap or touch, merged.
      Interval stretch{std::max(0.0, unsafe[k].first.first), unsafe[k].first.second};
      who.clear();
      while (k < unsafe.size() && unsafe[k].first.first <= stretch.second) {
        stretch.second = std::max(stretch.second, unsafe[k].first.second);
        who.push_back(unsafe[k].second);
        ++k;
      }
      std::sort(who.begin(), who.end());
      const int count = static_cast<int>(std::unique(who.begin(), who.end()) - who.begin());
      if (stretch.first > from) {
        nd.iv.push_back({from, stretch.first});
        nd.cost.push_back(0);
      }
      nd.iv.push_back(stretch);
      nd.cost.push_back(count);
      from = stretch.second;
    }
    if (from < kInf) {
      nd.iv.push_back({from, kInf});
      nd.cost.push_back(0);
    }
    nd.seen.assign(nd.iv.size(), {});
    nd.done.assign(nd.iv.size(), {});
    return nd;
  }

  static bool dominated(const std::vector<std::pair<int, double>>& labels, int met, double arrival) {
    for (const auto& [m, a] : labels) {
      if (m <= met && a <= arrival) return true;
    }
    return false;
  }

  void expand_soft(std::uint32_t robot, std::uint32_t id, const State& s, int met, Interval here, const RoadmapEdge& e) {
    const RobotInfo& info = robots_[robot];
    const RobotGraph& g = info.graph;
    const Move m = corridor_move(robot, s.node, e.to, e.length);
    if (m.pieces.empty()) return;
    const std::uint32_t end = m.vertices.back();
    const double duration = m.duration;
    const SoftNode& target = soft_intervals(robot, end);
    const double leave_by = here.second;
    // The departures that meet another robot on the way, and whose (sorted by departure).
    std::vector<std::pair<Interval, std::uint32_t>> bad;
    meetings(robot, m, s.arrival, leave_by, [&](Interval iv, std::uint32_t who) { bad.push_back({iv, who}); });
    std::sort(bad.begin(), bad.end());
    std::vector<Interval> merged;
    for (const auto& [iv, who] : bad) merged.push_back(iv);
    merge(merged);
    std::vector<std::uint32_t> who;
    auto met_at = [&](double t) {
      who.clear();
      for (const auto& [iv, w] : bad) {
        if (iv.first > t) break;
        if (t <= iv.second) who.push_back(w);
      }
      std::sort(who.begin(), who.end());
      return static_cast<int>(std::unique(who.begin(), who.end()) - who.begin());
    };
    const double vmax = info.limits.max_speed;
    for (std::size_t j = 0; j < target.iv.size(); ++j) {
      const Interval iv = target.iv[j];
      const double lo = std::max(s.arrival, iv.first - duration), hi = std::min(leave_by, iv.second - duration);
      if (lo > hi) continue;
      const auto k = static_cast<std::uint32_t>(j);
      // The earliest departure, whatever it meets; and the earliest that meets no one.
      const int on_the_way = met_at(lo);
      const double h = g.to_goal[end] / vmax;
      push_soft({end, k, lo + duration, lo, id, m.length, e.to}, met + on_the_way + target.cost[j], lo + duration + h);
      if (on_the_way == 0) continue;
      double t = lo;
      for (const Interval& x : merged) {
        if (x.second < t) continue;
        if (x.first > t) break;
        t = x.second;
      }
      if (t <= hi) push_soft({end, k, t + duration, t, id, m.length, e.to}, met + target.cost[j], t + duration + h);
    }
  }

  void push_soft(const State& s, int met, double f) {
    SoftNode& nd = soft_[s.node];
    auto& labels = nd.seen[s.interval];
    if (dominated(labels, met, s.arrival)) return;
    labels.erase(std::remove_if(labels.begin(), labels.end(),
                                [&](const std::pair<int, double>& l) { return l.first >= met && l.second >= s.arrival; }),
                 labels.end());
    labels.push_back({met, s.arrival});
    const auto id = static_cast<std::uint32_t>(soft_states_.size());
    soft_states_.push_back(s);
    soft_open_.push({f + penalty_ * met, met, -s.arrival, id});
  }


  void push(const State& s, double f) {
    const auto id = static_cast<std::uint32_t>(states_.size());
    states_.push_back(s);
    if (s.parent == kNoParent) {
      NodeData& nd = nodes_[s.node];
      nd.best[s.interval] = s.arrival;
    }
    // Ties: the later arrival (deeper) first, then the order of creation: deterministic.
    open_.push({f, -s.arrival, id});
  }

  Trajectory trajectory(std::uint32_t robot, std::uint32_t id) const {
    std::vector<State> chain;
    for (std::uint32_t k = id; k != kNoParent; k = states_[k].parent) chain.push_back(states_[k]);
    std::reverse(chain.begin(), chain.end());
    return trajectory(robot, chain);
  }
  /// The trajectory along a chain of states from the start (each a move from the one before).
  Trajectory trajectory(std::uint32_t robot, const std::vector<State>& chain) const {
    const RobotInfo& info = robots_[robot];
    Trajectory out;
    out.push_back({chain.front().arrival, info.graph.point(chain.front().node)});
    for (std::size_t c = 1; c < chain.size(); ++c) {
      const State& s = chain[c];
      const State& from = chain[c - 1];
      const Vec2 a = info.graph.point(from.node), b = info.graph.point(s.node);
      if (s.depart > out.back().t) out.push_back({s.depart, a});
      double first_length = s.parent_length;
      info.graph.for_each_edge(from.node, [&](const RoadmapEdge& e) {
        if (e.to == s.via) first_length = e.length;
      });
      const Move m = corridor_move(robot, from.node, s.via, first_length);
      for (const Piece& p : m.pieces) out.push_back({s.depart + p.tb, p.pa + p.v * (p.tb - p.ta)});
      out.back().p = b;  // exactly at the vertex
    }
    // The scenario's own start and goal: the graph's terminals are these points, or roadmap
    // vertices within a hair of them.
    const Vec2 begin = out.front().p, end = out.back().p;
    // (A trajectory that steps aside from the goal begins there.)
    const Vec2 exact_begin = chain.front().node == info.graph.start ? starts_[robot] : goals_[robot];
    for (std::size_t k = 0; k < out.size() && out[k].p == begin; ++k) out[k].p = exact_begin;
    for (std::size_t k = out.size(); k-- > 0 && out[k].p == end;) out[k].p = goals_[robot];
    return out;
  }

  using OpenItem = std::tuple<double, double, std::uint32_t>;
  const std::vector<Vec2>& starts_;
  const std::vector<Vec2>& goals_;
  std::vector<RobotInfo>& robots_;
  Reservations& reservations_;
  const SpaceTimeParams& params_;
  double pad_;
  std::vector<char> ignore_;
  std::unordered_map<std::uint32_t, NodeData> nodes_;
  std::vector<State> states_;
  std::priority_queue<OpenItem, std::vector<OpenItem>, std::greater<>> open_;
  std::unordered_map<std::uint32_t, SoftNode> soft_;
  std::vector<State> soft_states_;  // parent_length < 0: a wait at the same vertex
  double penalty_ = 0;
  double horizon_ = -kInf;  // the largest f the search under way has expanded
  using SoftItem = std::tuple<double, int, double, std::uint32_t>;
  std::priority_queue<SoftItem, std::vector<SoftItem>, std::greater<>> soft_open_;
};

double arrival_of(const Trajectory& t) { return t.empty() ? 0.0 : t.back().t; }

/// MAPF-LNS2's repair (Li et al., AAAI 2022), in continuous time: while robots collide, a group
/// around a colliding one (its component of the collision graph when that is small enough,
/// filled up with robots whose motion runs near theirs; otherwise a random walk in the graph) is
/// replanned, one at a time in a random order, each where it meets the fewest others; the new
/// trajectories are kept unless the pairs that collide grow. Returns a robot that still collides
/// when the termination fires or after `params.repair_stall` groups in a row left the pairs no
/// fewer than their fewest so far (`stalled` then set), nothing once no pair collides.
std::optional<std::uint32_t> repair(Planner& planner, Reservations& reservations, std::vector<Trajectory>& current,
                                    const std::vector<RobotInfo>& robots, const SpaceTimeParams& params, double spacing,
                                    const Termination& termination, const ProgressFn& progress, SpaceTimeResult& result,
                                    bool& stalled) {
  const auto n = static_cast<std::uint32_t>(current.size());
  std::vector<std::vector<std::uint32_t>> partners(n);
  std::size_t pairs = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    for (std::uint32_t j : planner.colliding_with(i, current[i])) {
      if (j <= i) continue;
      partners[i].push_back(j);
      partners[j].push_back(i);
      ++pairs;
    }
  }
  for (auto& p : partners) {
    std::sort(p.begin(), p.end());
    p.erase(std::unique(p.begin(), p.end()), p.end());
  }
  result.colliding_pairs = pairs;
  std::mt19937_64 rng(mix_seed(params.seed, 0x2e9a1));
  const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(std::max(params.neighbourhood, 2)), n);
  const std::vector<char> none(n, 0), everyone(n, 1);
  std::vector<char> in(n, 0);
  std::size_t fewest = pairs, since_fewest = 0;
  stalled = false;
  while (pairs > 0) {
    std::vector<std::uint32_t> colliding;
    for (std::uint32_t i = 0; i < n; ++i) {
      if (!partners[i].empty()) colliding.push_back(i);
    }
    if (termination.should_stop()) return colliding.front();
    if (pairs < fewest) {
      fewest = pairs;
      since_fewest = 0;
    } else if (params.repair_stall > 0 && since_fewest >= static_cast<std::size_t>(params.repair_stall)) {
      stalled = true;
      return colliding.front();
    }
    ++since_fewest;
    if (progress) progress({"repairing", result.colliding_pairs - std::min(pairs, result.colliding_pairs), result.colliding_pairs});
    ++result.repair_iterations;
    // The group.
    std::vector<std::uint32_t> group;
    auto take = [&](std::uint32_t r) {
      if (!in[r] && group.size() < k) {
        in[r] = 1;
        group.push_back(r);
      }
    };
    const std::uint32_t seed = colliding[rng() % colliding.size()];
    std::vector<std::uint32_t> component{seed};
    std::vector<char> reached(n, 0);
    reached[seed] = 1;
    for (std::size_t q = 0; q < component.size() && component.size() <= k; ++q) {
      for (std::uint32_t x : partners[component[q]]) {
        if (!reached[x]) {
          reached[x] = 1;
          component.push_back(x);
        }
      }
    }
    if (component.size() <= k) {
      for (std::uint32_t r : component) take(r);
      // Filled up with robots whose motion runs near a group member's.
      for (std::size_t tries = 0; group.size() < k && tries < 8 * k; ++tries) {
        const std::uint32_t g = group[rng() % group.size()];
        const Trajectory& t = current[g];
        const Vec2 p = t[rng() % t.size()].p;
        const double reach = 2 * robots[g].radius + spacing;
        std::vector<std::uint32_t> around;
        reservations.query(Box{{p.x - reach, p.y - reach}, {p.x + reach, p.y + reach}}, in, [&](const Segment& s) {
          around.push_back(s.robot);
        });
        std::sort(around.begin(), around.end());
        around.erase(std::unique(around.begin(), around.end()), around.end());
        if (!around.empty()) take(around[rng() % around.size()]);
      }
    } else {
      std::uint32_t at = seed;
      take(at);
      for (std::size_t step = 0; group.size() < k && step < 16 * k; ++step) {
        at = partners[at][rng() % partners[at].size()];
        take(at);
      }
    }
    for (std::uint32_t r : group) in[r] = 0;
    std::shuffle(group.begin(), group.end(), rng);
    // The pairs it collides in now.
    std::vector<std::pair<std::uint32_t, std::uint32_t>> old_pairs, new_pairs;
    for (std::uint32_t g : group) {
      for (std::uint32_t x : partners[g]) old_pairs.push_back({std::min(g, x), std::max(g, x)});
    }
    std::sort(old_pairs.begin(), old_pairs.end());
    old_pairs.erase(std::unique(old_pairs.begin(), old_pairs.end()), old_pairs.end());
    std::vector<Trajectory> after;
    for (std::uint32_t r : group) reservations.clear(r);
    bool cut = false, complete = true;
    for (std::uint32_t r : group) {
      // Where the search runs out of states, the robot keeps its trajectory.
      std::optional<Trajectory> t = planner.plan_soft(r, none, termination, cut, params.max_expansions / 4);
      if (!t && !cut) t = current[r];
      if (!t) {
        complete = false;
        break;
      }
      reservations.set(r, segments_of(*t, robots[r].radius, r));
      for (std::uint32_t x : planner.colliding_with(r, *t)) new_pairs.push_back({std::min(r, x), std::max(r, x)});
      after.push_back(std::move(*t));
      if (new_pairs.size() > old_pairs.size()) {
        complete = false;
        break;
      }
    }
    if (complete) {
      ++result.repair_kept;
      for (std::uint32_t g : group) {
        for (std::uint32_t x : partners[g]) {
          auto& back = partners[x];
          back.erase(std::remove(back.begin(), back.end(), g), back.end());
        }
        partners[g].clear();
      }
      for (const auto& [a, b] : new_pairs) {
        partners[a].push_back(b);
        partners[b].push_back(a);
      }
      pairs = pairs - old_pairs.size() + new_pairs.size();
      for (std::size_t g = 0; g < group.size(); ++g) current[group[g]] = std::move(after[g]);
    } else {
      for (std::uint32_t r : group) reservations.set(r, segments_of(current[r], robots[r].radius, r));
    }
    if (cut) return group.front();
  }
  return std::nullopt;
}

/// Builds the roadmaps (one per robot size, in parallel; each in parallel inside) and every
/// robot's graph with its distances to the goal, into `m`; a reason when the time ran out.
const char* build_maps(const Scenario& scenario, const Environments& environments, const SpaceTimeParams& params,
                       const Termination& required, const std::vector<Path>* routes, SpaceTimeMaps::Impl& m) {
  std::map<double, Roadmap>& roadmaps = m.roadmaps;
  const std::size_t n = scenario.robots.size();
  const std::vector<double> radii = environments.radii();
  for (const double radius : radii) roadmaps.emplace(radius, Roadmap{});
  // Where the lattice goes: around the obstacles, the boundary and the robots, with a margin of
  // a quarter of that box's size and of a few robot diameters.
  SceneScale scene = scene_scale(scenario.workspace);
  double largest_radius = 0;
  for (const Robot& r : scenario.robots) {
    scene.add(r.start);
    scene.add(r.goal);
    largest_radius = std::max(largest_radius, r.radius);
  }
  const double margin = 0.25 * std::max(scene.box.width(), scene.box.height()) + 8 * largest_radius;
  const Box region{scene.box.min - Vec2{margin, margin}, scene.box.max + Vec2{margin, margin}};
  tbb::parallel_for_each(radii.begin(), radii.end(), [&](double radius) {
    roadmaps.at(radius) = Roadmap::build(environments.at(radius), scenario.workspace, region, params.roadmap, required);
  });
  m.spacing = 0;
  m.nodes = m.edges = 0;
  for (const auto& [radius, map] : roadmaps) {
    m.nodes += map.size();
    m.edges += map.edge_count();
    m.spacing = std::max(m.spacing, map.spacing());
  }
  if (required.should_stop()) return "the time limit ran out while the roadmaps were built";
  // Each robot's graph and its distances to the goal.
  std::vector<RobotInfo>& robots = m.robots;
  robots.assign(n, RobotInfo{});
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
    if (required.should_stop()) return;
    const Robot& r = scenario.robots[i];
    const Environment& env = environments.at(r.radius);
    RobotInfo& info = robots[i];
    info.radius = r.radius;
    info.limits = {r.max_speed, r.max_accel && *r.max_accel > 0 ? r.max_accel : std::nullopt};
    info.graph.roadmap = &roadmaps.at(r.radius);
    const std::optional<std::uint32_t> s = info.graph.terminal(r.start, env);
    // A robot already at its goal has one terminal: it stays unless others need the place.
    const std::optional<std::uint32_t> g = !s ? std::nullopt : r.goal == r.start ? s : info.graph.terminal(r.goal, env);
    if (!s || !g) return;
    info.graph.start = *s;
    info.graph.goal = *g;
    if (routes && i < routes->size() && (*routes)[i].size() > 2) {
      // The route's inner vertices, joined in order (where the segment is free) and to the
      // roadmap around them.
      const Path& route = (*routes)[i];
      std::uint32_t prev = *s;
      for (std::size_t k = 1; k < route.size(); ++k) {
        const std::optional<std::uint32_t> v = k + 1 == route.size() ? g : info.graph.terminal(route[k], env);
        if (!v) continue;
        const Vec2 a = info.graph.point(prev), b = info.graph.point(*v);
        if (*v != prev && env.segment_free(a, b)) info.graph.link(prev, *v, distance(a, b));
        prev = *v;
      }
    }
    info.graph.shortest_lengths();
    const float d = info.graph.to_goal[*s];
    if (!std::isfinite(d)) return;
    info.graph.ok = true;
    info.lower_bound = travel_time(d, info.limits);
  });
  if (required.should_stop()) return "the time limit ran out while the robots were joined to the roadmaps";
  m.built = true;
  return nullptr;
}

}  // namespace

SpaceTimeMaps::SpaceTimeMaps() : impl_(std::make_unique<Impl>()) {}
SpaceTimeMaps::~SpaceTimeMaps() = default;
SpaceTimeMaps::SpaceTimeMaps(SpaceTimeMaps&&) noexcept = default;
SpaceTimeMaps& SpaceTimeMaps::operator=(SpaceTimeMaps&&) noexcept = default;

SpaceTimeResult plan_space_time(const Scenario& scenario, const Environments& environments,
                                const SpaceTimeParams& params, const Termination& required,
                                const Termination& improvement, const std::vector<Trajectory>* initial,
                                const ProgressFn& progress, const std::vector<Path>* routes, SpaceTimeMaps* maps) {
  params.validate();
  SpaceTimeResult result;
  const std::size_t n = scenario.robots.size();
  result.planned.assign(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    if (scenario.robots[i].path) {
      result.failed_robot = i;
      result.message = "robots with a given path are only scheduled; the space-time planner plans every robot's path";
      return result;
    }
  }
  if (n == 0) {
    result.status = SpaceTimeStatus::kSolved;
    return result;
  }
  // On a lattice (every start and goal on one, wider than the largest robot, no acceleration
  // limits: the MAPF benchmark maps), the lattice planner's plan first (it needs no roadmap),
  // within its share of the time: a fallback where prioritized planning below fails or runs out
  // of its own share (dense rooms, 1,000 robots; perfect mazes), and kept where its sum of
  // arrival times is lower.
  std::optional<lattice::Result> grid;
  bool lattice_cut = false;
  if (!initial && params.lattice && n > 1 && !(params.safe_time > 0)) {
    const auto t_lattice = std::chrono::steady_clock::now();
    // The lattice planner plans on one core; the roadmaps' environments are built on the
    // others meanwhile (on a 128 x 128 maze 0.13 s, which a limit of 1 s cannot spare), unless
    // the solve is held to one thread.
    std::future<void> environments_built;
    const bool built_already = maps && maps->impl().built;
    if (!built_already && tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism) > 1) {
      environments_built = std::async(std::launch::async, [&environments] { environments.all(); });
    }
    lattice::Params lp;
    lp.seed = params.seed;
    lp.lns_iterations = 0;  // improved below only where it is kept
    lp.share = params.lattice_share;
    lp.maze_share = params.lattice_maze_share;
    grid = lattice::plan_pibt(scenario, lp, required);
    result.lattice_seconds = result.lattice_plan_seconds = since(t_lattice);
    if (environments_built.valid()) environments_built.get();
    result.lattice_outcome = lattice_outcome(*grid);
    result.lattice_repair_iterations = grid->repair_iterations;
    lattice_cut = grid->outcome == lattice::Outcome::kTimeout;
    if (grid->outcome != lattice::Outcome::kSolved) grid.reset();
  }
  // Roadmaps, one per robot size, and each robot's graph: built once per SpaceTimeMaps.
  auto t0 = std::chrono::steady_clock::now();
  SpaceTimeMaps own;
  SpaceTimeMaps::Impl& m = maps ? maps->impl() : own.impl();
  auto timed_out = [&](std::size_t robot, std::string what) {
    result.status = SpaceTimeStatus::kTimeout;
    result.failed_robot = robot;
    result.message = std::move(what);
    return result;
  };
  if (lattice_cut && required.should_stop()) return timed_out(0, "the time limit ran out while the lattice planner planned");
  if (!m.built) {
    if (const char* why = build_maps(scenario, environments, params, required, routes, m)) {
      if (!grid) return timed_out(0, why);
      // The lattice plan stands where the roadmaps could not be built in the time left (a
      // maze at a limit of 1 s): solved, not improved.
      result.lattice_plan = true;
      result.planned.assign(n, true);
      result.sum_of_arrivals = result.makespan = 0;
      for (const Trajectory& t : grid->trajectories) {
        result.sum_of_arrivals += arrival_of(t);
        result.makespan = std::max(result.makespan, arrival_of(t));
      }
      result.trajectories = std::move(grid->trajectories);
      result.improvement_cut = true;
      result.status = SpaceTimeStatus::kSolved;
      return result;
    }
  }
  std::map<double, Roadmap>& roadmaps = m.roadmaps;
  std::vector<RobotInfo>& robots = m.robots;
  const double spacing = m.spacing;
  (void)roadmaps;
  result.roadmap_nodes = m.nodes;
  result.roadmap_edges = m.edges;
  result.roadmap_seconds = since(t0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!robots[i].graph.ok) {
      result.failed_robot = i;
      result.message = fmt::format("the roadmap joins no route from {}'s start to its goal", scenario.robots[i].name);
      return result;
    }
  }
  const double pad = std::max(1e-9, 1e-6 * spacing);
  Reservations reservations(scenario.workspace.bounds, std::max(spacing, 1e-9), n);
  std::vector<Vec2> starts, goals;
  for (const Robot& r : scenario.robots) {
    starts.push_back(r.start);
    goals.push_back(r.goal);
  }
  Planner planner(starts, goals, robots, reservations, params, pad);
  std::vector<Trajectory> current(n);
  std::vector<char> none(n, 0), everyone(n, 1);

  // Prioritized planning, unless an initial solution is given.
  t0 = std::chrono::steady_clock::now();
  if (initial) {
    if (initial->size() != n) throw std::invalid_argument("plan_space_time: one initial trajectory per robot");
    current = *initial;
    for (std::size_t i = 0; i < n; ++i) reservations.set(static_cast<std::uint32_t>(i), segments_of(current[i], robots[i].radius, static_cast<std::uint32_t>(i)));
  } else {
    const Termination prioritized_share = grid ? required.within(params.prioritized_share * required.remaining_seconds()) : required;
    auto prioritized = [&](const Termination& required) -> std::optional<SpaceTimeResult> {
      // The priority order: robots whose start lies on many others' shortest paths first (they
      // must leave early), those whose goal does last (parked there, they block the way); then
      // the longer trip first. Paths are the roadmap's shortest, followed from the start downhill.
      std::vector<std::vector<Vec2>> shortest(n);
      for (std::size_t i = 0; i < n; ++i) {
        const RobotGraph& g = robots[i].graph;
        std::uint32_t v = g.start;
        shortest[i].push_back(g.point(v));
        for (std::size_t guard = 0; v != g.goal && guard < g.size(); ++guard) {
          std::uint32_t next = v;
          double best = g.to_goal[v];
          g.for_each_edge(v, [&](const RoadmapEdge& e) {
            const double d = g.to_goal[e.to] + e.length;
            if (d < best - 1e-9 || (d <= best + 1e-9 && next == v && g.to_goal[e.to] < g.to_goal[v])) {
              best = d;
              next = e.to;
            }
          });
          if (next == v) break;
          v = next;
          shortest[i].push_back(g.point(v));
        }
      }
      Reservations paths_index(scenario.workspace.bounds, std::max(2 * spacing, 1e-9), n);
      for (std::size_t i = 0; i < n; ++i) {
        std::vector<Segment> segs;
        for (std::size_t k = 0; k + 1 < shortest[i].size(); ++k) {
          segs.push_back({0.0, 1.0, shortest[i][k], shortest[i][k + 1] - shortest[i][k], robots[i].radius, static_cast<std::uint32_t>(i)});
        }
        if (segs.empty()) segs.push_back({0.0, 1.0, shortest[i][0], {}, robots[i].radius, static_cast<std::uint32_t>(i)});
        paths_index.set(static_cast<std::uint32_t>(i), segs);
      }
      // Who must go before whom: a robot whose route passes another's goal before that one (which
      // parks there for ever), a robot whose start lies on another's route before that one (it
      // must leave first). The order is a topological order of these, cycles broken at the robot
      // with the fewest unmet "before"s; among the free, the one with the most robots after it,
      // then the longer trip.
      std::vector<std::vector<std::uint32_t>> after(n);  // i before each of after[i]
      std::vector<int> before_count(n, 0);
      auto robots_over = [&](std::size_t i, Vec2 p) {
        std::vector<std::uint32_t> out;
        std::vector<char> seen(n, 0);
        const double r = robots[i].radius + pad;
        paths_index.query(Box{{p.x - r, p.y - r}, {p.x + r, p.y + r}}, none, [&](const Segment& seg) {
          if (seg.robot == i || seen[seg.robot]) return;
          if (point_segment_distance(p, seg.p0, seg.p0 + seg.v) < robots[i].radius + seg.radius) {
            seen[seg.robot] = 1;
            out.push_back(seg.robot);
          }
        });
        std::sort(out.begin(), out.end());
        return out;
      };
      for (std::size_t j = 0; j < n; ++j) {
        for (std::uint32_t i : robots_over(j, scenario.robots[j].goal)) after[i].push_back(static_cast<std::uint32_t>(j));
        for (std::uint32_t i : robots_over(j, scenario.robots[j].start)) after[j].push_back(i);
      }
      for (auto& list : after) {
        std::sort(list.begin(), list.end());
        list.erase(std::unique(list.begin(), list.end()), list.end());
        for (std::uint32_t j : list) ++before_count[j];
      }
      std::vector<std::uint32_t> order;
      std::vector<char> placed(n, 0);
      auto better = [&](std::uint32_t a, std::uint32_t b) {
        if (after[a].size() != after[b].size()) return after[a].size() > after[b].size();
        if (robots[a].lower_bound != robots[b].lower_bound) return robots[a].lower_bound > robots[b].lower_bound;
        return a < b;
      };
      while (order.size() < n) {
        std::optional<std::uint32_t> pick;
        for (std::uint32_t i = 0; i < n; ++i) {
          if (placed[i]) continue;
          if (!pick || before_count[i] < before_count[*pick] || (before_count[i] == before_count[*pick] && better(i, *pick))) pick = i;
        }
        placed[*pick] = 1;
        order.push_back(*pick);
        for (std::uint32_t j : after[*pick]) --before_count[j];
      }
      std::mt19937_64 rng(mix_seed(params.seed, 0x5157));
      bool solved = false;
      for (int attempt = 0; attempt <= params.restarts && !solved; ++attempt) {
        if (attempt > 0) ++result.restarts;
        // Robots not planned yet wait at their starts.
        std::vector<char> waiting(n, 1);
        // Robot i is not placed (any more): it waits at its start, for ever as far as the others know.
        auto wait_at_start = [&](std::uint32_t i) {
          waiting[i] = 1;
          reservations.set(i, {{0.0, kInf, scenario.robots[i].start, {}, robots[i].radius, i}});
        };
        for (std::uint32_t i = 0; i < n; ++i) wait_at_start(i);
        std::optional<std::uint32_t> failed;
        std::vector<char> planned_now(n, 0);
        // Making room, where robot i finds no plan around everyone: i is planned as if the robots
        // parked at their goals were not there (and through the waiting robots' starts); each
        // parked robot in its way then steps aside (leaves its goal before i comes, waits where
        // it is out of everyone's way, comes back), or failing that is planned again from its
        // start, around everyone. Corridors, aisles and mazes are full of goals on others' only
        // ways. Where a parked robot cannot make room, nothing changes and i waits at its start
        // again.
        auto make_room = [&](std::uint32_t i, bool& cut) {
          reservations.clear(i);
          waiting[i] = 0;
          planner.ignore_resting = planned_now;
          std::optional<Trajectory> t = planner.plan(i, waiting, required, cut);
          planner.ignore_resting.clear();
          if (!t) {
            wait_at_start(i);
            return false;
          }
          reservations.set(i, segments_of(*t, robots[i].radius, i));
          std::vector<std::uint32_t> parked;
          for (std::uint32_t j : planner.colliding_with(i, *t)) {
            if (planned_now[j]) parked.push_back(j);
          }
          std::vector<std::pair<std::uint32_t, Trajectory>> saved;
          bool ok = true;
          for (std::uint32_t j : parked) {
            saved.push_back({j, current[j]});
            reservations.clear(j);
            const Trajectory& old = current[j];
            const double arrived = old.back().t;
            std::optional<Trajectory> moved;
            // Step aside from the goal at the time it arrived, around everyone (the waiting robots
            // too, then through their starts); failing that, a new trajectory from the start.
            for (const std::vector<char>* skip : {&none, &waiting}) {
              if (moved || cut) break;
              auto tail = planner.plan(j, *skip, required, cut, std::pair{robots[j].graph.goal, arrived});
              if (tail) {
                Trajectory joined(old.begin(), old.end() - 1);
                joined.insert(joined.end(), tail->begin(), tail->end());
                moved = std::move(joined);
              }
            }
            for (const std::vector<char>* skip : {&none, &waiting}) {
              if (moved || cut) break;
              const bool cut_off = skip == &none && !planner.reachable_past_resting(j, none, robots[j].graph.start);
              result.searches_skipped += cut_off;
              if (cut_off && params.skip_cut_off_searches) continue;
              moved = planner.plan(j, *skip, required, cut);
              result.cut_off_but_found += cut_off && moved;
            }
            if (!moved) {
              ok = false;
              break;
            }
            current[j] = std::move(*moved);
            reservations.set(j, segments_of(current[j], robots[j].radius, j));
          }
          if (ok) {
            current[i] = std::move(*t);
            if (!parked.empty()) {
              ++result.made_room;
              result.stepped_aside += parked.size();
            }
            return true;
          }
          for (auto& [j, old] : saved) {
            current[j] = std::move(old);
            reservations.set(j, segments_of(current[j], robots[j].radius, j));
          }
          wait_at_start(i);
          return false;
        };
        auto place = [&](std::uint32_t i, bool& cut) {
          reservations.clear(i);
          waiting[i] = 0;
          std::optional<Trajectory> t;
          const bool cut_off = !planner.reachable_past_resting(i, none, robots[i].graph.start);
          result.searches_skipped += cut_off;
          if (!cut_off || !params.skip_cut_off_searches) {
            t = planner.plan(i, none, required, cut);
            result.cut_off_but_found += cut_off && t;
          }
          if (!t && !cut) t = planner.plan(i, waiting, required, cut);  // through the waiting robots' starts
          if (t) {
            current[i] = std::move(*t);
            reservations.set(i, segments_of(current[i], robots[i].radius, i));
            return true;
          }
          wait_at_start(i);  // not placed
          return false;
        };
        // The planned robots in i's way: parked (for ever) on its route, or running over its start.
        auto in_the_way = [&](std::uint32_t i, const std::vector<char>& planned_now) {
          std::vector<char> hit(n, 0);
          const std::vector<Vec2>& route = shortest[i];
          for (std::size_t q = 0; q < route.size(); ++q) {
            const Vec2 a = route[q], b = q + 1 < route.size() ? route[q + 1] : route[q];
            const double r = robots[i].radius + pad;
            const Box box{{std::min(a.x, b.x) - r, std::min(a.y, b.y) - r}, {std::max(a.x, b.x) + r, std::max(a.y, b.y) + r}};
            reservations.query(box, none, [&](const Segment& seg) {
              if (!planned_now[seg.robot] || hit[seg.robot] || std::isfinite(seg.t1)) return;
              if (point_segment_distance(seg.p0, a, b) < robots[i].radius + seg.radius + pad) hit[seg.robot] = 1;
            });
          }
          const Vec2 p = scenario.robots[i].start;
          const double r = robots[i].radius + pad;
          reservations.query(Box{{p.x - r, p.y - r}, {p.x + r, p.y + r}}, none, [&](const Segment& seg) {
            if (!planned_now[seg.robot] || hit[seg.robot]) return;
            if (unsafe_at(p, seg, robots[i].radius + seg.radius + pad)) hit[seg.robot] = 1;
          });
          std::vector<std::uint32_t> out;
          for (std::uint32_t k = 0; k < n; ++k) {
            if (hit[k]) out.push_back(k);
          }
          return out;
        };
        // Later departures, where robot i cannot leave its start before planned robots run over
        // it (a slow robot beside a fast one, in a corner, against a wall, on the other's way
        // out). Either those robots wait at their starts first, for the time i needs to get
        // clear of them and stop, and are planned from there around everyone but i, and i is
        // placed around them (i steps aside, or goes first); or i waits at its start for the
        // time they need to get clear of it, planned from there around everyone but them, and
        // they are placed again around it (they step aside, and come back). Each with twice,
        // four and eight times those waits where one is not enough. Where none of these lets
        // every robot be placed, everything is as it was.
        auto depart_later = [&](std::uint32_t i, bool& cut) {
          const Vec2 p = scenario.robots[i].start;
          std::vector<std::uint32_t> over;
          std::vector<char> seen(n, 0);
          const double r = robots[i].radius + pad;
          reservations.query(Box{{p.x - r, p.y - r}, {p.x + r, p.y + r}}, none, [&](const Segment& seg) {
            if (!planned_now[seg.robot] || seen[seg.robot] || !std::isfinite(seg.t1)) return;
            if (unsafe_at(p, seg, robots[i].radius + seg.radius + pad)) {
              seen[seg.robot] = 1;
              over.push_back(seg.robot);
            }
          });
          if (over.empty() || over.size() > static_cast<std::size_t>(params.neighbourhood)) return false;
          std::sort(over.begin(), over.end());
          double i_clears = 0, they_clear = 0;
          for (std::uint32_t b : over) {
            const double reach = robots[i].radius + robots[b].radius + pad;
            i_clears = std::max(i_clears, travel_time(reach, robots[i].limits));
            they_clear = std::max(they_clear, travel_time(reach, robots[b].limits));
          }
          std::vector<char> but_i(n, 0), but_them(n, 0);
          but_i[i] = 1;
          for (std::uint32_t b : over) but_them[b] = 1;
          std::vector<Trajectory> saved;
          for (std::uint32_t b : over) saved.push_back(current[b]);
          auto restore = [&] {
            for (std::size_t q = 0; q < over.size(); ++q) {
              current[over[q]] = saved[q];
              waiting[over[q]] = 0;
              reservations.set(over[q], segments_of(saved[q], robots[over[q]].radius, over[q]));
            }
            wait_at_start(i);
          };
          // Robot j from its start, leaving it no earlier than `depart`, around everyone but those
          // marked in `skip`.
          auto plan_from_start_at = [&](std::uint32_t j, double depart, const std::vector<char>& skip) {
            std::optional<Trajectory> t = planner.plan(j, skip, required, cut, std::pair{robots[j].graph.start, depart});
            if (!t) return false;
            t->insert(t->begin(), Knot{0.0, scenario.robots[j].start});
            current[j] = std::move(*t);
            waiting[j] = 0;
            reservations.set(j, segments_of(current[j], robots[j].radius, j));
            return true;
          };
          for (const bool they_wait : {true, false}) {
            for (const double factor : {1.0, 2.0, 4.0, 8.0}) {
              bool ok = true;
              for (std::uint32_t b : over) reservations.clear(b);
              if (they_wait) {
                for (std::size_t q = 0; q < over.size() && ok; ++q) ok = plan_from_start_at(over[q], factor * i_clears, but_i) && !cut;
                ok = ok && place(i, cut);
              } else {
                reservations.clear(i);
                ok = plan_from_start_at(i, factor * they_clear, but_them) && !cut;
                for (std::size_t q = 0; q < over.size() && ok; ++q) ok = place(over[q], cut);
              }
              if (ok && !cut) {
                ++result.departed_later;
                return true;
              }
              restore();
              if (cut) return false;
            }
          }
          return false;
        };
        for (std::size_t k = 0; k < n && !failed; ++k) {
          const std::uint32_t i = order[k];
          if (progress) progress({"space-time", k, n});
          bool cut = false;
          bool ok = place(i, cut);
          if (!ok && !cut) ok = make_room(i, cut);
          if (!ok && !cut) {
            // Priority inversion before a restart: the robots in its way step back, it is placed,
            // and they are placed again after it (they may now wait for it).
            std::vector<std::uint32_t> blockers = in_the_way(i, planned_now);
            if (!blockers.empty() && blockers.size() <= 4 * static_cast<std::size_t>(params.neighbourhood)) {
              std::vector<Trajectory> saved;
              for (std::uint32_t b : blockers) {
                saved.push_back(current[b]);
                planned_now[b] = 0;
                wait_at_start(b);
              }
              ok = place(i, cut);
              for (std::size_t q = 0; ok && !cut && q < blockers.size(); ++q) {
                ok = place(blockers[q], cut);
                if (ok) planned_now[blockers[q]] = 1;
              }
              if (!ok && !cut) {
                // Back as it was, and a restart.
                for (std::size_t q = 0; q < blockers.size(); ++q) {
                  current[blockers[q]] = saved[q];
                  planned_now[blockers[q]] = 1;
                  waiting[blockers[q]] = 0;
                  reservations.set(blockers[q], segments_of(saved[q], robots[blockers[q]].radius, blockers[q]));
                }
                wait_at_start(i);
              }
            }
          }
          if (!ok && !cut) ok = depart_later(i, cut);
          if (!ok && !cut && params.repair_collisions) {
            // Placed where it meets the fewest robots (the waiting ones ignored, as above), or
            // alone on the map when that search runs out of states; repaired below.
            reservations.clear(i);
            waiting[i] = 0;
            std::optional<Trajectory> t = planner.plan_soft(i, waiting, required, cut, params.max_expansions);
            if (!t && !cut) t = planner.plan(i, everyone, required, cut);
            if (t) {
              current[i] = std::move(*t);
              reservations.set(i, segments_of(current[i], robots[i].radius, i));
              ++result.placed_colliding;
              ok = true;
            } else {
              wait_at_start(i);
            }
          }
          if (cut) return timed_out(i, fmt::format("the time limit ran out while prioritized planning placed robot {} of {}", k + 1, n));
          if (!ok) {
            failed = i;
            break;
          }
          planned_now[i] = 1;
        }
        if (!failed && result.placed_colliding > 0) {
          result.planning_seconds = since(t0);
          const auto t_repair = std::chrono::steady_clock::now();
          bool stalled = false;
          const std::optional<std::uint32_t> left =
              repair(planner, reservations, current, robots, params, spacing, required, progress, result, stalled);
          result.repair_seconds = since(t_repair);
          if (left && stalled) {
            // Not the limit's doing: no proof either, but no reason to spin until the limit.
            result.failed_robot = *left;
            result.status = SpaceTimeStatus::kNotFound;
            result.message = fmt::format(
                "no plan found: prioritized planning placed {} robot(s) where they collide, and {} repair(s) in a row "
                "left as many pairs colliding or more ({} among them); this does not prove that no plan exists",
                result.placed_colliding, params.repair_stall, scenario.robots[*left].name);
            return result;
          }
          if (left) {
            return timed_out(*left, fmt::format("no plan found within the time limit: prioritized planning placed {} robot(s) "
                                                "where they collide, and after {} repair(s) robots still collide ({} among them); "
                                                "this does not prove that no plan exists",
                                                result.placed_colliding, result.repair_iterations, scenario.robots[*left].name));
          }
        }
        if (!failed) {
          solved = true;
          break;
        }
        result.failed_robot = *failed;
        // First in the order, it failed with the map to itself (the waiting robots ignored): no
        // order can help. With few robots, no more orders than there are.
        const auto at_front = order.front() == *failed;
        const std::size_t orders = n == 1 ? 1 : n == 2 ? 2 : n == 3 ? 6 : n == 4 ? 24 : std::numeric_limits<std::size_t>::max();
        if (at_front) break;
        if (static_cast<std::size_t>(attempt) + 1 >= orders) break;
        // Again, with the robot that failed first (MAPF's "priority promotion"); when it was first
        // already, the others in a random order behind it.
        const auto at = std::find(order.begin(), order.end(), *failed);
        if (at == order.begin()) {
          std::shuffle(order.begin() + 1, order.end(), rng);
        } else {
          std::rotate(order.begin(), at, at + 1);
        }
      }
      if (result.placed_colliding == 0) result.planning_seconds = since(t0);
      if (!solved) {
        result.status = SpaceTimeStatus::kNotFound;
        result.message = fmt::format(
            "prioritized planning found no plan for {} after {} restart(s) (this does not prove that none exists)",
            scenario.robots[result.failed_robot].name, result.restarts);
        return result;
      }
      return std::nullopt;
    };
    t0 = std::chrono::steady_clock::now();
    std::optional<SpaceTimeResult> failed = prioritized(prioritized_share);
    auto sum_of = [](const std::vector<Trajectory>& ts) {
      return std::accumulate(ts.begin(), ts.end(), 0.0, [](double sum, const Trajectory& t) { return sum + arrival_of(t); });
    };
    if (failed && !grid) return *failed;
    if (grid && (failed || sum_of(grid->trajectories) < sum_of(current))) {
      result.status = SpaceTimeStatus::kNotFound;
      result.message.clear();
      result.failed_robot = 0;
      result.lattice_plan = true;
      if (failed) {
        // Where it stands alone, the lattice plan improved on the lattice first (MAPF-LNS in
        // discrete time: thousands of neighbourhoods where the space-time search does tens),
        // again within the lattice's share of the improvement's time left (an improvement: the
        // rest of the required time lists the plan's conflict zones for its passing orders, 0.3 s
        // on a perfect maze with 100 robots).
        const auto t_lattice = std::chrono::steady_clock::now();
        lattice::Params lp;
        lp.seed = params.seed;
        lp.start_from = &grid->paths;
        lp.share = params.lattice_share;
        lp.maze_share = params.lattice_maze_share;
        lattice::Result better = lattice::plan_pibt(scenario, lp, improvement);
        result.lattice_seconds += since(t_lattice);
        if (better.outcome == lattice::Outcome::kSolved) {
          result.lattice_lns_iterations = better.lns_iterations;
          result.lattice_lns_kept = better.lns_kept;
          grid = std::move(better);
        }
      }
      current = std::move(grid->trajectories);
      // (The reservations serve the improvement below alone: not made where its time is up; a
      // maze's 100 lattice trajectories of thousands of steps take 0.05 s.)
      if (!improvement.should_stop()) {
        for (std::uint32_t i = 0; i < n; ++i) reservations.set(i, segments_of(current[i], robots[i].radius, i));
      }
    }
    result.planned.assign(n, true);
  }

  // Large-neighbourhood search.
  t0 = std::chrono::steady_clock::now();
  auto totals = [&](const std::vector<Trajectory>& t) {
    double soc = 0, makespan = 0;
    for (const Trajectory& x : t) {
      soc += arrival_of(x);
      makespan = std::max(makespan, arrival_of(x));
    }
    return std::pair{soc, makespan};
  };
  auto [soc, makespan] = totals(current);
  double lower_soc = 0, lower_makespan = 0;
  for (const RobotInfo& r : robots) {
    lower_soc += r.lower_bound;
    lower_makespan = std::max(lower_makespan, r.lower_bound);
  }
  int stall = 0;
  std::vector<int> tabu(n, -1000000);
  for (int it = 0; it < params.lns_iterations && n > 1; ++it) {
    if (stall >= params.lns_stall) break;
    if (soc <= lower_soc * (1 + params.lns_target + 1e-9) && makespan <= lower_makespan * (1 + params.lns_target + 1e-9)) break;
    if (improvement.should_stop()) {
      result.improvement_cut = true;
      break;
    }
    if (progress) progress({"improving", static_cast<std::size_t>(it), static_cast<std::size_t>(params.lns_iterations)});
    std::mt19937_64 rng(mix_seed(params.seed, 0x1a5 + static_cast<std::uint64_t>(it)));
    const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(params.neighbourhood), n);
    std::vector<std::uint32_t> group;
    std::vector<char> in(n, 0);
    auto take = [&](std::uint32_t r) {
      if (!in[r] && group.size() < k) {
        in[r] = 1;
        group.push_back(r);
      }
    };
    auto near = [&](Vec2 p, double radius) {
      std::vector<std::uint32_t> out;
      std::vector<char> seen(n, 0);
      reservations.query(Box{{p.x - radius, p.y - radius}, {p.x + radius, p.y + radius}}, none, [&](const Segment& s) {
        if (!seen[s.robot]) {
          seen[s.robot] = 1;
          out.push_back(s.robot);
        }
      });
      std::sort(out.begin(), out.end());
      return out;
    };
    const int strategy = it % 3;
    if (strategy == 0 || strategy == 2) {
      // The most delayed robot not tried lately (or, every third time, the one that arrives
      // last: the makespan), and robots whose trajectories run where it would go.
      std::uint32_t worst = 0;
      double worst_delay = -kInf;
      for (std::size_t i = 0; i < n; ++i) {
        const double delay = strategy == 2 ? arrival_of(current[i]) : arrival_of(current[i]) - robots[i].lower_bound;
        if (it - tabu[i] < static_cast<int>(std::min<std::size_t>(n, 20))) continue;
        if (delay > worst_delay) {
          worst_delay = delay;
          worst = static_cast<std::uint32_t>(i);
        }
      }
      tabu[worst] = it;
      take(worst);
      // Along its shortest route (the graph's downhill walk), the robots whose motion is near.
      const RobotGraph& g = robots[worst].graph;
      std::vector<std::uint32_t> candidates;
      std::uint32_t v = g.start;
      for (std::size_t guard = 0; guard < g.size(); ++guard) {
        for (std::uint32_t r : near(g.point(v), 2 * robots[worst].radius + spacing)) {
          if (r != worst) candidates.push_back(r);
        }
        if (v == g.goal) break;
        std::uint32_t next = v;
        g.for_each_edge(v, [&](const RoadmapEdge& e) {
          if (g.to_goal[e.to] + e.length <= g.to_goal[v] + 1e-9 && g.to_goal[e.to] < g.to_goal[next]) next = e.to;
        });
        if (next == v) break;
        v = next;
      }
      std::sort(candidates.begin(), candidates.end());
      candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
      std::shuffle(candidates.begin(), candidates.end(), rng);
      for (std::uint32_t r : candidates) take(r);
    } else {
      // The robots around one place some robot passes.
      const std::uint32_t who = static_cast<std::uint32_t>(rng() % n);
      const Trajectory& t = current[who];
      const Vec2 p = t[rng() % t.size()].p;
      std::vector<std::uint32_t> around = near(p, 3 * spacing + 2 * robots[who].radius);
      std::shuffle(around.begin(), around.end(), rng);
      take(who);
      for (std::uint32_t r : around) take(r);
    }
    // Random robots fill up the group.
    while (group.size() < k) take(static_cast<std::uint32_t>(rng() % n));
    std::shuffle(group.begin(), group.end(), rng);
    std::vector<Trajectory> before;
    for (std::uint32_t r : group) {
      before.push_back(current[r]);
      reservations.clear(r);
    }
    bool ok = true, cut = false;
    std::vector<Trajectory> after;
    // A neighbourhood is kept only where neither the makespan nor the sum of arrival times
    // grows, so each robot must arrive by the makespan and within what the group's old
    // arrivals leave once the others' new ones (planned, or at least their bounds) are counted:
    // its search stops there (mazes: a robot that cannot pass a parked one no longer exhausts
    // the search's budget), and finds the same trajectory wherever it would be kept.
    double budget = 0;
    for (std::uint32_t r : group) budget += arrival_of(current[r]) - robots[r].lower_bound;
    const double slack = 1e-6 * std::max(1.0, makespan);
    for (std::uint32_t r : group) {
      const double deadline = std::min(makespan, robots[r].lower_bound + budget) + slack;
      std::optional<Trajectory> t = planner.plan(r, none, improvement, cut, std::nullopt, deadline);
      if (!t) {
        ok = false;
        break;
      }
      reservations.set(r, segments_of(*t, robots[r].radius, r));
      budget -= arrival_of(*t) - robots[r].lower_bound;
      after.push_back(std::move(*t));
    }
    ++result.lns_iterations;
    bool keep = false;
    double new_soc = soc, new_makespan = 0;
    if (ok) {
      for (std::size_t g = 0; g < group.size(); ++g) new_soc += arrival_of(after[g]) - arrival_of(current[group[g]]);
      std::vector<char> moved(n, 0);
      for (std::uint32_t r : group) moved[r] = 1;
      for (std::size_t i = 0; i < n; ++i) {
        if (!moved[i]) new_makespan = std::max(new_makespan, arrival_of(current[i]));
      }
      for (const Trajectory& t : after) new_makespan = std::max(new_makespan, arrival_of(t));
      const double eps = 1e-9 * std::max(1.0, makespan);
      keep = (new_soc < soc - eps && new_makespan <= makespan + eps) || (new_makespan < makespan - eps && new_soc <= soc + eps);
    }
    if (keep) {
      for (std::size_t g = 0; g < group.size(); ++g) {
        current[group[g]] = std::move(after[g]);
        result.planned[group[g]] = true;
      }
      soc = new_soc;
      makespan = new_makespan;
      ++result.lns_improvements;
      stall = 0;
    } else {
      for (std::size_t g = 0; g < group.size(); ++g) {
        reservations.set(group[g], segments_of(before[g], robots[group[g]].radius, group[g]));
      }
      ++stall;
    }
    if (cut) {
      result.improvement_cut = true;
      break;
    }
  }
  result.improving_seconds = since(t0);
  std::tie(result.sum_of_arrivals, result.makespan) = totals(current);
  result.trajectories = std::move(current);
  result.status = SpaceTimeStatus::kSolved;
  return result;
}

}  // namespace cpsm
