#include <cpsm/plan/timing.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cpsm {

double travel_time(double distance, const MotionLimits& limits) {
  const double v = limits.max_speed;
  if (!limits.max_accel) return distance / v;
  const double a = *limits.max_accel;
  if (distance >= v * v / a) return distance / v + v / a;  // trapezoid
  return 2.0 * std::sqrt(distance / a);                    // triangle
}

namespace {

/// Time at which the rest-to-rest profile over `total` reaches arc length s.
struct Profile {
  double total, v, a, peak, ramp_time, ramp_distance, cruise_time;
  Profile(double total_, const MotionLimits& limits) : total(total_), v(limits.max_speed) {
    a = *limits.max_accel;
    peak = std::min(v, std::sqrt(a * total));
    ramp_time = peak / a;
    ramp_distance = 0.5 * peak * ramp_time;
    cruise_time = (total - 2.0 * ramp_distance) / peak;
  }
  double time_at(double s) const {
    if (s <= ramp_distance) return std::sqrt(2.0 * s / a);
    if (s <= total - ramp_distance) return ramp_time + (s - ramp_distance) / peak;
    const double rest = std::max(0.0, total - s);
    return 2.0 * ramp_time + cruise_time - std::sqrt(2.0 * rest / a);
  }
  double distance_at(double t) const {  // inverse of time_at, used for the ramp slices
    if (t <= ramp_time) return 0.5 * a * t * t;
    if (t <= ramp_time + cruise_time) return ramp_distance + peak * (t - ramp_time);
    const double left = std::max(0.0, 2.0 * ramp_time + cruise_time - t);
    return total - 0.5 * a * left * left;
  }
};

}  // namespace

double profile_time_at(double s, double total, const MotionLimits& limits) {
  if (!limits.max_accel) return s / limits.max_speed;
  if (total <= 0) return 0.0;
  return Profile(total, limits).time_at(std::clamp(s, 0.0, total));
}

Trajectory time_path(const Path& path, const MotionLimits& limits, double start_time,
                     int ramp_slices) {
  if (path.empty()) throw std::invalid_argument("time_path: empty path");
  if (!(limits.max_speed > 0)) throw std::invalid_argument("time_path: max_speed must be > 0");
  if (ramp_slices < 1) throw std::invalid_argument("time_path: ramp_slices must be >= 1");
  std::vector<double> arc{0.0};
  for (std::size_t i = 1; i < path.size(); ++i) arc.push_back(arc.back() + distance(path[i - 1], path[i]));
  const double total = arc.back();
  Trajectory out;
  if (total == 0.0) {
    out.push_back({start_time, path.front()});
    return out;
  }
  if (!limits.max_accel) {
    for (std::size_t i = 0; i < path.size(); ++i) {
      if (i > 0 && arc[i] == arc[i - 1]) continue;  // repeated point
      out.push_back({start_time + arc[i] / limits.max_speed, path[i]});
    }
    return out;
  }
  const Profile profile(total, limits);
  // Arc lengths of all knots: path vertices and ramp slice ends. Cuts closer than a billionth
  // of the path merge (knots that close would make speeds of rounding noise), keeping the
  // vertex where one is among them so that corners stay exact.
  std::vector<std::pair<double, bool>> marks;  // (arc length, is a vertex)
  for (double a : arc) marks.push_back({a, true});
  for (int k = 1; k <= ramp_slices; ++k) {
    const double t = profile.ramp_time * k / ramp_slices;
    marks.push_back({profile.distance_at(t), false});
    marks.push_back({total - profile.distance_at(t), false});
  }
  std::sort(marks.begin(), marks.end());
  std::vector<double> cuts;
  bool last_is_vertex = false;
  for (const auto& [a, vertex] : marks) {
    if (!cuts.empty() && a - cuts.back() <= 1e-9 * total) {
      if (vertex && !last_is_vertex) {
        cuts.back() = a;
        last_is_vertex = true;
      }
      continue;
    }
    cuts.push_back(a);
    last_is_vertex = vertex;
  }
  cuts.front() = 0.0;
  cuts.back() = total;
  std::size_t seg = 0;
  for (const double s : cuts) {
    while (seg + 2 < arc.size() && arc[seg + 1] < s) ++seg;
    const double len = arc[seg + 1] - arc[seg];
    const double u = len > 0 ? std::clamp((s - arc[seg]) / len, 0.0, 1.0) : 0.0;
    // Vertices exactly (a lerp to u = 1 may be off by an ulp).
    const Vec2 p = u == 0.0 ? path[seg] : (u == 1.0 ? path[seg + 1] : lerp(path[seg], path[seg + 1], u));
    out.push_back({start_time + profile.time_at(s), p});
  }
  out.back().p = path.back();
  return out;
}

double time_reaching(const Trajectory& trajectory, double s) { return TrajectoryClock(trajectory).reaching(s); }

double time_leaving(const Trajectory& trajectory, double s) { return TrajectoryClock(trajectory).leaving(s); }

TrajectoryClock::TrajectoryClock(const Trajectory& trajectory) : trajectory_(&trajectory) {
  covered_.reserve(trajectory.size());
  double covered = 0;
  for (std::size_t q = 0; q < trajectory.size(); ++q) {
    if (q > 0) covered += distance(trajectory[q - 1].p, trajectory[q].p);
    covered_.push_back(covered);
  }
}

double TrajectoryClock::reaching(double s) const {
  const Trajectory& tr = *trajectory_;
  if (tr.size() < 2) return tr.empty() ? 0.0 : tr.back().t;
  // The first knot q >= 1 with covered_[q] >= s - 1e-9 (covered_ never decreases).
  const auto it = std::lower_bound(covered_.begin() + 1, covered_.end(), s - 1e-9);
  if (it == covered_.end()) return tr.back().t;
  const std::size_t q = static_cast<std::size_t>(it - covered_.begin());
  const double len = distance(tr[q - 1].p, tr[q].p);
  const double u = len > 0 ? std::clamp((s - covered_[q - 1]) / len, 0.0, 1.0) : 0.0;
  return tr[q - 1].t + u * (tr[q].t - tr[q - 1].t);
}

double TrajectoryClock::leaving(double s) const {
  const Trajectory& tr = *trajectory_;
  if (tr.size() < 2) return tr.empty() ? 0.0 : tr.back().t;
  // The first knot q >= 1 past s + 1e-9 whose piece has a length (waits have none).
  auto it = std::upper_bound(covered_.begin() + 1, covered_.end(), s + 1e-9);
  for (; it != covered_.end(); ++it) {
    const std::size_t q = static_cast<std::size_t>(it - covered_.begin());
    const double len = distance(tr[q - 1].p, tr[q].p);
    if (len > 0) return tr[q - 1].t + std::clamp((s - covered_[q - 1]) / len, 0.0, 1.0) * (tr[q].t - tr[q - 1].t);
  }
  return tr.back().t;
}

Path traced_path(const Trajectory& trajectory) {
  Path path;
  for (const Knot& k : trajectory) {
    if (!path.empty() && path.back() == k.p) continue;
    if (path.size() >= 2) {
      const Vec2 a = path[path.size() - 2], b = path.back();
      const Vec2 ab = b - a, ak = k.p - a;
      const double len = norm(k.p - a);
      // b lies on the segment a-k (within rounding) and between its ends: drop it.
      if (len > 0 && std::abs(cross(ak, ab)) <= 1e-9 * len * std::max(1.0, len) && dot(ab, ak) > 0 &&
          dot(ab, ab) < dot(ak, ak)) {
        path.back() = k.p;
        continue;
      }
    }
    path.push_back(k.p);
  }
  if (path.size() == 1) path.push_back(path.front());
  return path;
}

MotionLimits motion_limits(const PlanRobot& robot) {
  MotionLimits l;
  l.max_speed = robot.max_speed;
  if (robot.max_accel && *robot.max_accel > 0) l.max_accel = robot.max_accel;
  return l;
}

}  // namespace cpsm
