#include <cpsm/schedule/project.hpp>

#include <algorithm>
#include <climits>
#include <cstdint>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <numeric>
#include <optional>
#include <unordered_map>

namespace cpsm {

namespace {

std::string letter_name(std::size_t k) {
  std::string s;
  do {
    s.insert(s.begin(), static_cast<char>('A' + k % 26));
    k = k / 26;
  } while (k-- > 0);
  return s;
}

}  // namespace

double ProjectDiagram::modified_late_time(std::size_t robot, std::size_t node) const {
  if (kind == ProjectKind::kEvents) return nodes.at(node).lt;  // an event is one robot's already
  // Along the robot's own chain only, back from the project end.
  double late = project_time;
  for (auto it = activities.rbegin(); it != activities.rend(); ++it) {
    if (it->robot != robot) continue;
    late -= it->duration;
    if (it->from == node) return late;
  }
  return nodes.at(node).lt;
}

std::vector<double> ProjectDiagram::modified_late_times() const {
  if (kind == ProjectKind::kEvents) {
    std::vector<double> out;
    for (const Activity& a : activities) out.push_back(nodes[a.from].lt);
    return out;
  }
  // Back from the project end along each robot's chain; the first activity met (from the back)
  // leaving a node gives that node's MLT for the robot, as modified_late_time finds it.
  std::size_t robots = 0;
  for (const Activity& a : activities) robots = std::max(robots, a.robot + 1);
  std::vector<double> late(robots, project_time), out(activities.size());
  std::unordered_map<std::uint64_t, double> first_seen;
  const std::uint64_t stride = nodes.size() + 1;
  for (std::size_t k = activities.size(); k-- > 0;) {
    const Activity& a = activities[k];
    late[a.robot] -= a.duration;
    first_seen.try_emplace(a.robot * stride + a.from, late[a.robot]);
  }
  for (std::size_t k = 0; k < activities.size(); ++k) {
    out[k] = first_seen.at(activities[k].robot * stride + activities[k].from);
  }
  return out;
}

void compute_times(ProjectDiagram& d, std::size_t robot_count) {
  const std::size_t n = d.nodes.size();
  std::vector<std::vector<std::size_t>> out(n);
  std::vector<std::size_t> indegree(n, 0);
  for (std::size_t a = 0; a < d.activities.size(); ++a) {
    out[d.activities[a].from].push_back(a);
    ++indegree[d.activities[a].to];
  }
  std::vector<std::size_t> order;
  for (std::size_t v = 0; v < n; ++v) {
    if (indegree[v] == 0) order.push_back(v);
  }
  for (std::size_t k = 0; k < order.size(); ++k) {
    for (std::size_t a : out[order[k]]) {
      if (--indegree[d.activities[a].to] == 0) order.push_back(d.activities[a].to);
    }
  }
  // Robot durations (Definition 7 is about each robot's own path).
  std::vector<double> robot_time(robot_count, 0.0);
  for (const Activity& a : d.activities) robot_time[a.robot] += a.duration;
  // Ties: the later robot in scenario order is critical (so in the paper's Case 4, robot 1 yields).
  d.critical_robot = 0;
  for (std::size_t r = 1; r < robot_count; ++r) {
    if (robot_time[r] >= robot_time[d.critical_robot]) d.critical_robot = r;
  }
  d.critical_path.clear();
  for (const Activity& a : d.activities) {
    if (a.robot != d.critical_robot) continue;
    if (d.critical_path.empty()) d.critical_path.push_back(a.from);
    d.critical_path.push_back(a.to);
  }
  d.acyclic = order.size() == n;
  if (!d.acyclic) {
    // Crossed passing orders: no CPM; each robot's own times stand in.
    d.project_time = robot_time[d.critical_robot];
    return;
  }
  for (ProjectNode& v : d.nodes) v.et = 0;
  for (std::size_t v : order) {
    for (std::size_t a : out[v]) {
      Activity& act = d.activities[a];
      d.nodes[act.to].et = std::max(d.nodes[act.to].et, d.nodes[v].et + act.duration);
    }
  }
  double finish = 0;
  for (const ProjectNode& v : d.nodes) finish = std::max(finish, v.et);
  // Case 5: when CPM's longest path mixes robots and is longer than the longest robot's path,
  // the nodes of the critical robot take that robot's own times and the rest follows from them.
  if (finish > robot_time[d.critical_robot] + 1e-9) {
    d.case5_corrected = true;
    for (ProjectNode& v : d.nodes) v.et = 0;
    std::vector<char> pinned(n, 0);
    double t = 0;
    for (const Activity& a : d.activities) {
      if (a.robot != d.critical_robot) continue;
      t += a.duration;
      d.nodes[a.to].et = t;
      pinned[a.to] = 1;
    }
    for (std::size_t v : order) {
      for (std::size_t a : out[v]) {
        Activity& act = d.activities[a];
        if (!pinned[act.to]) d.nodes[act.to].et = std::max(d.nodes[act.to].et, d.nodes[v].et + act.duration);
      }
    }
    finish = robot_time[d.critical_robot];
  }
  d.project_time = finish;
  for (ProjectNode& v : d.nodes) v.lt = finish;
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    for (std::size_t a : out[*it]) {
      const Activity& act = d.activities[a];
      d.nodes[*it].lt = std::min(d.nodes[*it].lt, d.nodes[act.to].lt - act.duration);
    }
  }
  if (d.case5_corrected) {
    for (std::size_t v : d.critical_path) d.nodes[v].lt = d.nodes[v].et;
  }
  for (Activity& a : d.activities) a.total_float = d.nodes[a.to].lt - d.nodes[a.from].et - a.duration;
}

ProjectDiagram build_project(const std::vector<PathGeometry>& robots, const std::vector<MotionLimits>& limits,
                             const ConflictZones& zones) {
  ProjectDiagram d;
  const std::size_t nr = robots.size();
  // Cluster zones into nodes: conflict points closer than the robots' sizes are one place.
  std::vector<std::size_t> parent(zones.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  // Pairs closer than the larger of their sizes, found through a grid of cells as wide as the
  // largest size (a zone meets only zones in its own and the 8 cells around): linear in the
  // zones, where checking every pair took minutes for 1,000 robots' 375,000 zones.
  double largest = 0;
  for (const ConflictZone& z : zones) largest = std::max(largest, robots[z.i].radius + robots[z.j].radius);
  if (largest > 0 && !zones.empty()) {
    auto cell_of = [&](double v) { return static_cast<std::int64_t>(std::clamp(std::floor(v / largest), -4e18, 4e18)); };
    std::unordered_map<std::uint64_t, std::vector<std::size_t>> grid;
    auto key = [](std::int64_t x, std::int64_t y) {
      return static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ull ^ static_cast<std::uint64_t>(y);
    };
    for (std::size_t z = 0; z < zones.size(); ++z) {
      grid[key(cell_of(zones[z].point.x), cell_of(zones[z].point.y))].push_back(z);
    }
    for (std::size_t a = 0; a < zones.size(); ++a) {
      const std::int64_t cx = cell_of(zones[a].point.x), cy = cell_of(zones[a].point.y);
      for (std::int64_t dx = -1; dx <= 1; ++dx) {
        for (std::int64_t dy = -1; dy <= 1; ++dy) {
          const auto it = grid.find(key(cx + dx, cy + dy));
          if (it == grid.end()) continue;
          for (const std::size_t b : it->second) {  // (a hash shared by far cells only adds checks)
            if (b <= a) continue;
            const double size = std::max(robots[zones[a].i].radius + robots[zones[a].j].radius,
                                         robots[zones[b].i].radius + robots[zones[b].j].radius);
            if (distance(zones[a].point, zones[b].point) < size) parent[find(a)] = find(b);
          }
        }
      }
    }
  }
  // Clusters in order of their first zone; each cluster's zones in order.
  std::vector<std::size_t> roots;
  std::vector<std::size_t> cluster_index(zones.size(), SIZE_MAX);
  std::vector<std::vector<std::size_t>> members;
  for (std::size_t z = 0; z < zones.size(); ++z) {
    const std::size_t root = find(z);
    if (cluster_index[root] == SIZE_MAX) {
      cluster_index[root] = roots.size();
      roots.push_back(root);
      members.emplace_back();
    }
    members[cluster_index[root]].push_back(z);
  }
  // Node indices: starts 0..nr-1, goals nr..2nr-1, then the meeting nodes.
  for (std::size_t r = 0; r < nr; ++r) d.nodes.push_back({fmt::format("S{}", r + 1), robots[r].path.front(), {r}});
  for (std::size_t r = 0; r < nr; ++r) d.nodes.push_back({fmt::format("G{}", r + 1), robots[r].path.back(), {r}});
  // Per robot: (arc position, node) of each meeting node it passes.
  std::vector<std::vector<std::pair<double, std::size_t>>> passes(nr);
  std::vector<std::pair<double, int>> at(nr, {0.0, 0});
  std::vector<std::size_t> touched;
  for (std::size_t c = 0; c < roots.size(); ++c) {
    ProjectNode node;
    Vec2 sum{};
    int count = 0;
    touched.clear();
    auto add = [&](std::size_t r, double s) {
      if (at[r].second == 0) touched.push_back(r);
      at[r].first += s;
      ++at[r].second;
    };
    for (const std::size_t z : members[c]) {
      sum += zones[z].point;
      ++count;
      add(zones[z].i, zones[z].ci);
      add(zones[z].j, zones[z].cj);
    }
    node.where = sum / count;
    const std::size_t index = d.nodes.size();
    std::sort(touched.begin(), touched.end());
    for (const std::size_t r : touched) {
      node.robots.push_back(r);
      passes[r].push_back({at[r].first / at[r].second, index});
      at[r] = {0.0, 0};
    }
    d.nodes.push_back(node);
  }
  for (std::size_t r = 0; r < nr; ++r) {
    std::sort(passes[r].begin(), passes[r].end());
    double s = 0;
    std::size_t from = r;
    const double total = robots[r].length();
    auto time_to = [&](double x) { return profile_time_at(x, total, limits[r]); };
    for (const auto& [pos, node] : passes[r]) {
      d.activities.push_back({r, from, node, time_to(pos) - time_to(s), 0, s, pos});
      from = node;
      s = pos;
    }
    d.activities.push_back({r, from, nr + r, time_to(total) - time_to(s), 0, s, total});
  }
  compute_times(d, nr);
  // Name the meeting nodes A, B, C, ... in order of ET (then position).
  std::vector<std::size_t> meeting;
  for (std::size_t v = 2 * nr; v < d.nodes.size(); ++v) meeting.push_back(v);
  std::stable_sort(meeting.begin(), meeting.end(), [&](std::size_t a, std::size_t b) {
    return d.nodes[a].et < d.nodes[b].et;
  });
  for (std::size_t k = 0; k < meeting.size(); ++k) d.nodes[meeting[k]].name = letter_name(k);
  return d;
}

ProjectDiagram schedule_events(const ProjectDiagram& d, const std::vector<Trajectory>& trajectories, double safe_time) {
  const std::size_t nr = trajectories.size();
  ProjectDiagram e;
  e.kind = ProjectKind::kEvents;
  std::vector<double> time;        // per event, when the schedule passes it
  std::vector<std::size_t> depth;  // its place along its robot's chain (start 0)
  auto add_event = [&](ProjectNode node, double t) {
    e.nodes.push_back(std::move(node));
    time.push_back(t);
    depth.push_back(0);
    return e.nodes.size() - 1;
  };
  auto arrival = [&](std::size_t r) { return trajectories[r].empty() ? 0.0 : trajectories[r].back().t; };
  // Starts and goals keep their indices (0..nr-1, nr..2nr-1) and names.
  for (std::size_t r = 0; r < nr && r < d.nodes.size(); ++r) add_event({d.nodes[r].name, d.nodes[r].where, {r}, 0, 0, ""}, 0.0);
  for (std::size_t r = 0; r < nr && nr + r < d.nodes.size(); ++r) {
    add_event({d.nodes[nr + r].name, d.nodes[nr + r].where, {r}, 0, 0, ""}, arrival(r));
  }
  // One event per robot and meeting node it passes; its chain of activities through them.
  std::unordered_map<std::string, int> seen;
  std::vector<std::vector<std::size_t>> at_place(d.nodes.size());
  std::size_t from = 0;
  for (const Activity& a : d.activities) {
    if (a.robot >= nr) continue;
    const std::size_t r = a.robot;
    if (a.from == r) from = r;  // the robot's chain begins at its start
    std::size_t to;
    if (a.to == nr + r) {
      to = nr + r;
    } else {
      const ProjectNode& v = d.nodes[a.to];
      std::string name = fmt::format("{}/{}", v.name, r + 1);
      if (const int k = seen[name]++; k > 0) name += fmt::format("#{}", k + 1);  // a second pass
      to = add_event({name, v.where, {r}, 0, 0, v.name}, time_reaching(trajectories[r], a.to_s));
      at_place[a.to].push_back(to);
    }
    depth[to] = depth[from] + 1;
    const double gap = std::max(0.0, time[to] - time[from]);
    Activity ea = a;
    ea.from = from;
    ea.to = to;
    ea.duration = std::min(a.duration, gap);
    ea.wait = gap - ea.duration;
    e.activities.push_back(ea);
    from = to;
  }
  // Passing orders: at each node, each robot after the one before it. A robot that waited on
  // its way to the node waited for the one before it: the order holds it back by the whole gap.
  // One that did not passes freely: the order asks only for ST (never more than the gap, so
  // that every event's ET stays the time the schedule passes it).
  std::vector<double> wait_before(e.nodes.size(), 0.0);
  for (const Activity& a : e.activities) wait_before[a.to] = a.wait;
  const double waited = 1e-9 * std::max(1.0, time.empty() ? 1.0 : *std::max_element(time.begin(), time.end()));
  for (std::vector<std::size_t>& list : at_place) {
    std::stable_sort(list.begin(), list.end(), [&](std::size_t x, std::size_t y) { return time[x] < time[y]; });
    for (std::size_t k = 1; k < list.size(); ++k) {
      const double gap = time[list[k]] - time[list[k - 1]];
      e.orders.push_back({list[k - 1], list[k], wait_before[list[k]] > waited ? gap : std::min(gap, safe_time)});
    }
  }
  // CPM on the network. Every arc runs forward in time, so the events in order of time (ties
  // by their place along their chains, a goal at the instant of the robot's last node after
  // it) are a topological order; an order arc of length 0 against it joins events at one
  // instant and cannot lengthen a path.
  const std::size_t n = e.nodes.size();
  struct Arc {
    std::size_t from, to;
    double length;
    std::size_t activity;  // SIZE_MAX: an order
  };
  std::vector<Arc> arcs;
  for (std::size_t k = 0; k < e.activities.size(); ++k) {
    const Activity& a = e.activities[k];
    arcs.push_back({a.from, a.to, a.duration + a.wait, k});
  }
  for (const OrderArc& o : e.orders) arcs.push_back({o.from, o.to, o.lag, SIZE_MAX});
  std::vector<std::size_t> order(n), rank(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return time[x] != time[y] ? time[x] < time[y] : depth[x] < depth[y];
  });
  for (std::size_t k = 0; k < n; ++k) rank[order[k]] = k;
  std::vector<std::vector<std::size_t>> out(n), in(n);
  for (std::size_t k = 0; k < arcs.size(); ++k) {
    if (rank[arcs[k].from] >= rank[arcs[k].to]) continue;  // length 0 at one instant
    out[arcs[k].from].push_back(k);
    in[arcs[k].to].push_back(k);
  }
  for (std::size_t v : order) {
    for (std::size_t k : in[v]) e.nodes[v].et = std::max(e.nodes[v].et, e.nodes[arcs[k].from].et + arcs[k].length);
  }
  double finish = 0;
  for (std::size_t r = 0; r < nr; ++r) finish = std::max(finish, e.nodes[nr + r].et);
  e.project_time = finish;
  for (ProjectNode& v : e.nodes) v.lt = finish;
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    for (std::size_t k : out[*it]) e.nodes[*it].lt = std::min(e.nodes[*it].lt, e.nodes[arcs[k].to].lt - arcs[k].length);
  }
  for (Activity& a : e.activities) {
    a.total_float = std::max(0.0, e.nodes[a.to].lt - e.nodes[a.from].et - a.duration - a.wait);
  }
  // The critical path: back from the last arrival along arcs without float, the robot's own
  // chain first, a passing order where the robot waited for another.
  const double eps = 1e-9 * std::max(1.0, finish);
  e.critical_robot = 0;
  for (std::size_t r = 0; r < nr; ++r) {
    if (e.nodes[nr + r].et >= e.nodes[nr + e.critical_robot].et) e.critical_robot = r;
  }
  std::size_t v = nr + e.critical_robot;
  e.critical_path = {v};
  for (std::size_t guard = 0; guard < n; ++guard) {
    // Where the robot waited on its way here, the path goes on through the robot it waited for
    // (the passing order); else along its own activity.
    std::optional<std::size_t> next;
    const bool wait_here = wait_before[v] > waited;
    for (std::size_t k : in[v]) {
      const Arc& arc = arcs[k];
      const bool tight = e.nodes[arc.from].et + arc.length >= e.nodes[v].et - eps &&
                         e.nodes[arc.from].lt - e.nodes[arc.from].et <= eps;
      if (!tight) continue;
      const bool order = arc.activity == SIZE_MAX;
      if (!next || (order == wait_here && (arcs[*next].activity == SIZE_MAX) != wait_here)) next = k;
    }
    if (!next) break;
    v = arcs[*next].from;
    e.critical_path.push_back(v);
  }
  std::reverse(e.critical_path.begin(), e.critical_path.end());
  return e;
}

bool node_diagram_holds(const ProjectDiagram& d, double makespan) {
  if (!d.acyclic) return false;
  const double eps = 1e-6 * std::max(1.0, makespan);
  if (std::abs(d.project_time - makespan) > eps) return false;
  for (const Activity& a : d.activities) {
    if (a.total_float < -eps) return false;
  }
  for (const ProjectNode& v : d.nodes) {
    if (v.lt < v.et - eps) return false;
  }
  return true;
}

ProjectDiagram project_of_schedule(ProjectDiagram nodes, const std::vector<Trajectory>& trajectories,
                                   double safe_time) {
  double makespan = 0;
  for (const Trajectory& t : trajectories) makespan = std::max(makespan, t.empty() ? 0.0 : t.back().t);
  if (node_diagram_holds(nodes, makespan)) return nodes;
  return schedule_events(nodes, trajectories, safe_time);
}

std::vector<MeetingPlace> meeting_places(const ProjectDiagram& d) {
  std::vector<MeetingPlace> places;
  std::unordered_map<std::string, std::size_t> index;
  std::vector<std::size_t> place_of(d.nodes.size(), SIZE_MAX);
  for (std::size_t v = 0; v < d.nodes.size(); ++v) {
    const ProjectNode& n = d.nodes[v];
    const std::string& name = d.kind == ProjectKind::kEvents ? n.place : n.name;
    if (d.kind == ProjectKind::kEvents ? name.empty() : n.robots.size() < 2) continue;
    auto [it, added] = index.try_emplace(name, places.size());
    if (added) places.push_back({name, n.where, {}});
    place_of[v] = it->second;
  }
  for (std::size_t k = 0; k < d.activities.size(); ++k) {
    if (place_of[d.activities[k].to] != SIZE_MAX) places[place_of[d.activities[k].to]].arriving.push_back(k);
  }
  // Events: a place met by one robot alone is no meeting.
  if (d.kind == ProjectKind::kEvents) {
    std::vector<MeetingPlace> shared;
    for (MeetingPlace& p : places) {
      std::vector<std::size_t> robots;
      for (std::size_t k : p.arriving) robots.push_back(d.activities[k].robot);
      std::sort(robots.begin(), robots.end());
      if (std::unique(robots.begin(), robots.end()) - robots.begin() > 1) shared.push_back(std::move(p));
    }
    return shared;
  }
  return places;
}

const NodePass* NodeSchedule::find(std::size_t robot, std::size_t node) const {
  for (const NodePass& p : passes) {
    if (p.robot == robot && p.node == node) return &p;
  }
  return nullptr;
}

NodeSchedule schedule_nodes(const ProjectDiagram& d, std::size_t robot_count, double st) {
  NodeSchedule out;
  out.project_time = d.project_time;
  // Each robot's chain of activities in path order.
  std::vector<std::vector<std::size_t>> chain(robot_count);
  for (std::size_t a = 0; a < d.activities.size(); ++a) chain[d.activities[a].robot].push_back(a);
  std::vector<double> duration(d.activities.size());
  for (std::size_t a = 0; a < d.activities.size(); ++a) duration[a] = d.activities[a].duration;
  // Shared nodes in order of ET; at each, the critical robot first (fixed), then the others.
  std::vector<std::size_t> shared;
  for (std::size_t v = 0; v < d.nodes.size(); ++v) {
    if (d.nodes[v].robots.size() > 1) shared.push_back(v);
  }
  std::stable_sort(shared.begin(), shared.end(), [&](std::size_t a, std::size_t b) { return d.nodes[a].et < d.nodes[b].et; });
  // The pass time fixed so far at the end of each activity (-1: none), per activity rather than
  // per robot and node, so that memory stays linear in the diagram.
  std::vector<double> fixed(d.activities.size(), -1.0);
  auto arrival = [&](std::size_t r, std::size_t node) {  // earliest, after the decisions so far
    double t = 0;
    for (std::size_t a : chain[r]) {
      t += duration[a];
      if (fixed[a] >= 0) t = std::max(t, fixed[a]);
      if (d.activities[a].to == node) return t;
    }
    return t;
  };
  auto latest = [&](std::size_t r, std::size_t node) {  // MLT along the robot's own chain
    double t = out.project_time;
    for (auto it = chain[r].rbegin(); it != chain[r].rend(); ++it) {
      if (d.activities[*it].to == node) return t;
      t -= duration[*it];
    }
    return t;
  };
  for (std::size_t v : shared) {
    std::vector<std::size_t> robots = d.nodes[v].robots;
    std::stable_sort(robots.begin(), robots.end(), [&](std::size_t a, std::size_t b) {
      if ((a == d.critical_robot) != (b == d.critical_robot)) return a == d.critical_robot;
      return arrival(a, v) < arrival(b, v);
    });
    const bool has_critical = robots.front() == d.critical_robot;
    const double critical_time = has_critical ? arrival(d.critical_robot, v) : -1.0;
    double previous = -INFINITY;
    for (std::size_t r : robots) {
      NodePass pass{r, v, 0, 0, 0};
      const double e = arrival(r, v);
      if (r == d.critical_robot) {
        pass = {r, v, e, e, e};
        previous = e;
      } else if (has_critical && e + st <= critical_time) {
        pass = {r, v, e, e, critical_time - st};  // before the critical robot
      } else {
        const double from = std::max(e, previous + st);
        double until = latest(r, v) - st;
        if (until < from) {
          // Case 4: no float left; enlarge the longest activity before the node by what is missing.
          std::size_t longest = chain[r].front();
          for (std::size_t a : chain[r]) {
            if (duration[a] > duration[longest]) longest = a;
            if (d.activities[a].to == v) break;
          }
          const double missing = from - e;
          duration[longest] += missing;
          out.enlarged.push_back(longest);
          out.enlarged_by.push_back(missing);
          double total = 0;
          for (std::size_t a : chain[r]) total += duration[a];
          out.project_time = std::max(out.project_time, total);
          until = from;
        }
        pass = {r, v, from, from, until};
        previous = from;
      }
      for (std::size_t a : chain[r]) {
        if (d.activities[a].to == v) fixed[a] = pass.time;
      }
      out.passes.push_back(pass);
    }
  }
  std::stable_sort(out.passes.begin(), out.passes.end(), [](const NodePass& a, const NodePass& b) { return a.robot < b.robot; });
  return out;
}

std::string format_tables(const ProjectDiagram& d, const std::vector<std::string>& names) {
  if (d.kind == ProjectKind::kEvents) {
    std::string s = "TABLE II  time parameters of events (the solved schedule's event network: one event per robot "
                    "and node it passes)\n  event          ET          LT     robot\n";
    for (const ProjectNode& v : d.nodes) {
      s += fmt::format("  {:<10} {:>10.2f}  {:>10.2f}     {}\n", v.name, v.et, v.lt, v.robots.empty() ? "" : names[v.robots[0]]);
    }
    s += "TABLE III  time parameters of activities\n  activity        robot     duration      wait        TF\n";
    for (const Activity& a : d.activities) {
      s += fmt::format("  {:<14}  {:<8} {:>9.2f} {:>9.2f} {:>9.2f}\n", d.nodes[a.from].name + "-" + d.nodes[a.to].name,
                       names[a.robot], a.duration, a.wait, a.total_float);
    }
    s += "  passing orders (the next robot at a node, this long after the one before it)\n";
    for (const OrderArc& o : d.orders) {
      s += fmt::format("  {:<10} -> {:<10} {:>9.2f}\n", d.nodes[o.from].name, d.nodes[o.to].name, o.lag);
    }
    std::string path;
    for (std::size_t v : d.critical_path) path += (path.empty() ? "" : "-") + d.nodes[v].name;
    s += fmt::format("critical path: {} (ends with {}), project time {:.2f} = the makespan; the paper's node "
                     "diagram does not hold for this schedule (crossed orders, or times it cannot give), so the "
                     "tables are of the schedule's own event network\n",
                     path, names[d.critical_robot], d.project_time);
    return s;
  }
  std::string s = "TABLE II  time parameters of nodes\n  node        ET          LT     robots\n";
  for (const ProjectNode& v : d.nodes) {
    std::string who;
    for (std::size_t r : v.robots) who += (who.empty() ? "" : ",") + names[r];
    s += fmt::format("  {:<6} {:>10.2f}  {:>10.2f}     {}\n", v.name, v.et, v.lt, who);
  }
  s += "TABLE III  time parameters of activities\n  activity      robot     duration        TF\n";
  for (const Activity& a : d.activities) {
    s += fmt::format("  {:<12}  {:<8} {:>9.2f} {:>9.2f}\n", d.nodes[a.from].name + "-" + d.nodes[a.to].name,
                     names[a.robot], a.duration, a.total_float);
  }
  std::string path;
  for (std::size_t v : d.critical_path) path += (path.empty() ? "" : "-") + d.nodes[v].name;
  s += fmt::format("critical path (Definition 7): {} ({}), project time {:.2f}{}{}\n", path,
                   names[d.critical_robot], d.project_time, d.case5_corrected ? ", corrected as in Case 5" : "",
                   d.acyclic ? "" : "; the diagram has crossed orders, so CPM times are each robot's own");
  return s;
}

ProjectDiagram build_project(const PlanFile& plan, const ConflictParams& params) {
  std::vector<PathGeometry> robots;
  std::vector<MotionLimits> limits;
  for (const PlanRobot& r : plan.robots) {
    Path path = r.path.empty() ? traced_path(r.trajectory) : r.path;
    if (path.empty()) path.push_back(r.start);
    robots.push_back(PathGeometry::of(path, r.radius));
    limits.push_back(motion_limits(r));
  }
  std::vector<Trajectory> trajectories;
  for (const PlanRobot& r : plan.robots) trajectories.push_back(r.trajectory);
  return project_of_schedule(build_project(robots, limits, find_conflicts(robots, params)), trajectories,
                             plan.safe_time.value_or(0.0));
}

}  // namespace cpsm
