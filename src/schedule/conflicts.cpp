#include <cpsm/schedule/conflicts.hpp>
#include <cpsm/geometry/limits.hpp>

#include "large_arrays.hpp"
#include "near_range.hpp"

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"  // Boost.Geometry's R-tree, GCC 12
#endif

#include <algorithm>
#include <boost/geometry.hpp>
#include <boost/geometry/geometries/box.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/index/rtree.hpp>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <functional>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <stdexcept>
#include <tuple>
#include <numeric>
#include <optional>

namespace cpsm {

Vec2 ConflictZone::where() const { return point; }

static_assert(sizeof(ConflictZone) <= 88, "a fleet holds hundreds of thousands of zones");

ConflictZones::ConflictZones(const ConflictZones& other) : zones_(other.zones_), slices_(other.slices_) {
  rebase(other.slices_.data());
}

ConflictZones& ConflictZones::operator=(const ConflictZones& other) {
  if (this == &other) return *this;
  zones_ = other.zones_;
  slices_ = other.slices_;
  rebase(other.slices_.data());
  return *this;
}

void ConflictZones::clear() {
  zones_.clear();
  slices_.clear();
}

void ConflictZones::reserve(std::size_t zones, std::size_t slices) { grow(zones, slices, false); }

void ConflictZones::grow(std::size_t zones, std::size_t slices, bool populate) {
  detail::reserve_large(zones_, zones, populate);
  const ZoneSlice* old_base = slices_.data();
  detail::reserve_large(slices_, slices, populate);
  if (slices_.data() != old_base) rebase(old_base);
}

void ConflictZones::rebase(const ZoneSlice* old_base) {
  for (ConflictZone& z : zones_) {
    z.slices_ = z.i_count_ + z.j_count_ == 0 ? nullptr : slices_.data() + (z.slices_ - old_base);
  }
}

void ConflictZones::push_back(const ConflictZone& zone, std::span<const ZoneSlice> i, std::span<const ZoneSlice> j) {
  if (i.size() > ConflictParams::kMaxSlices || j.size() > ConflictParams::kMaxSlices) {
    throw std::length_error("conflict zone with more than 65535 slices on a side");
  }
  ConflictZone copy = zone;  // `zone` may be one of ours
  const std::size_t at = slices_.size(), need = at + i.size() + j.size();
  if (need > slices_.capacity() || zones_.size() == zones_.capacity()) {
    // Growing moves the slices: views into them (i, j) are kept as offsets.
    const std::less<const ZoneSlice*> before;
    const ZoneSlice* base = slices_.data();
    auto offset = [&](std::span<const ZoneSlice> v) -> std::ptrdiff_t {
      if (v.empty() || before(v.data(), base) || !before(v.data(), base + at)) return -1;
      return v.data() - base;
    };
    const std::ptrdiff_t io = offset(i), jo = offset(j);
    grow(std::max<std::size_t>(2 * zones_.size(), 16), std::max<std::size_t>(2 * slices_.capacity(), need), false);
    if (io >= 0) i = {slices_.data() + io, i.size()};
    if (jo >= 0) j = {slices_.data() + jo, j.size()};
  }
  slices_.insert(slices_.end(), i.begin(), i.end());
  slices_.insert(slices_.end(), j.begin(), j.end());
  copy.slices_ = i.size() + j.size() == 0 ? nullptr : slices_.data() + at;
  copy.i_count_ = static_cast<std::uint16_t>(i.size());
  copy.j_count_ = static_cast<std::uint16_t>(j.size());
  zones_.push_back(copy);
}

namespace {

namespace bg = boost::geometry;
using BPoint = bg::model::d2::point_xy<double>;
using BBox = bg::model::box<BPoint>;

using detail::near_interval;

struct Piece {  // a conflicting segment pair of robots i and j
  std::size_t si, sj;        // segment indices
  double ai, bi, aj, bj;     // arc ranges
  double ci, cj, gap;        // closest positions and their distance
};

/// Arc range on robot b's segment sb of points within d of the arc range [from, to] of robot a.
bool other_range(const PathGeometry& a, std::size_t sa, double from, double to, const PathGeometry& b,
                 std::size_t sb, double d, double& lo, double& hi) {
  // [from, to] lies on segment sa: interpolate on it (no search along the path). A robot
  // standing still has one point and no segment.
  auto on_segment = [&](double s) {
    if (a.path.size() < 2 || s <= a.arc[sa]) return a.path[sa];
    if (s >= a.arc[sa + 1]) return a.path[sa + 1];
    return lerp(a.path[sa], a.path[sa + 1], (s - a.arc[sa]) / (a.arc[sa + 1] - a.arc[sa]));
  };
  const Vec2 p0 = on_segment(from), p1 = on_segment(to);
  const bool moving = b.path.size() > 1;
  double l, h;
  if (!near_interval(b.path[sb], moving ? b.path[sb + 1] : b.path[sb], p0, p1, d, l, h, nullptr)) return false;
  const double len = moving ? b.arc[sb + 1] - b.arc[sb] : 0.0;
  lo = b.arc[sb] + l * len;
  hi = b.arc[sb] + h * len;
  return true;
}

void make_slices(const PathGeometry& self, const PathGeometry& other, const std::vector<const Piece*>& pieces,
                 bool self_is_i, double lo, double hi, double d, int max_slices, double slice_length,
                 std::vector<ZoneSlice>& out) {
  const int k = limits::clamped_count(std::ceil((hi - lo) / std::max(d * slice_length, 1e-12)), 1, max_slices);
  out.clear();
  // Each piece's pair of straight moves, set up once for all the slices (one square root per
  // slice and piece, where cutting a capsule for each slice took three and eight divisions);
  // a robot standing still, or a segment of no length, is cut as a capsule.
  thread_local std::vector<std::optional<detail::SweptNearRange>> swept;
  swept.clear();
  for (const Piece* p : pieces) {
    const std::size_t ss = self_is_i ? p->si : p->sj, os = self_is_i ? p->sj : p->si;
    const bool moving = self.path.size() > 1 && other.path.size() > 1 && self.arc[ss + 1] > self.arc[ss] &&
                        other.arc[os + 1] > other.arc[os];
    swept.emplace_back();
    if (moving) swept.back().emplace(self.path[ss], self.path[ss + 1], other.path[os], other.path[os + 1], d);
  }
  for (int n = 0; n < k; ++n) {
    const double from = lo + (hi - lo) * n / k, to = n + 1 == k ? hi : lo + (hi - lo) * (n + 1) / k;
    double olo = INFINITY;
    bool near = false;
    for (std::size_t q = 0; q < pieces.size(); ++q) {
      const Piece* p = pieces[q];
      const std::size_t ss = self_is_i ? p->si : p->sj, os = self_is_i ? p->sj : p->si;
      const double sa = self.arc[ss], sb = self.arc[ss + 1];
      const double f = std::max(from, sa), t = std::min(to, sb);
      if (f > t) continue;
      double l, h;
      if (swept[q]) {
        const double len = sb - sa;
        double low;
        if (!swept[q]->lowest(std::clamp((f - sa) / len, 0.0, 1.0), std::clamp((t - sa) / len, 0.0, 1.0), low)) continue;
        l = other.arc[os] + low * (other.arc[os + 1] - other.arc[os]);
      } else if (!other_range(self, ss, f, t, other, os, d, l, h)) {
        continue;
      }
      olo = std::min(olo, l);
      near = true;
    }
    if (near) out.push_back({to, olo});
  }
  // A slice says "the other does not reach other_from before self has reached to". One that
  // ends no later than a later slice whose other_from is no later is implied by it (both robots
  // move forward along their paths), so it is dropped: the constraints mean the same, with fewer
  // points and edges in the timing network (on a crossing fleet, 16% fewer slices and 14% fewer
  // points). Along a shared stretch the other range moves on with self and every slice stays.
  double later_other_from = INFINITY;
  std::size_t kept = out.size();
  for (std::size_t m = out.size(); m-- > 0;) {
    if (out[m].other_from < later_other_from) {
      later_other_from = out[m].other_from;
      out[--kept] = out[m];
    }
  }
  out.erase(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(kept));
}

struct Seg {
  std::uint32_t robot, index;
  Box box;
};

/// The zones of robots ri < rj from their candidate segment pairs candidates[c...] (those with
/// robot rj), advancing c past them.
void settle_pair(const std::vector<PathGeometry>& robots, std::uint32_t ri, std::uint32_t rj,
                 const std::vector<std::pair<std::uint32_t, std::uint32_t>>& candidates, std::size_t& c,
                 const std::vector<Seg>& segs, const ConflictParams& params, ConflictZones& zones) {
  const PathGeometry& gi = robots[ri];
  const PathGeometry& gj = robots[rj];
  const double d = gi.radius + gj.radius + params.margin;
  // Work lists kept per thread (a pair's pieces, their components): no allocation per pair.
  thread_local std::vector<Piece> pieces;
  thread_local std::vector<std::size_t> parent, roots;
  thread_local std::vector<const Piece*> members;
  thread_local std::vector<ZoneSlice> i_slices, j_slices;
  pieces.clear();
  for (; c < candidates.size() && segs[candidates[c].second].robot == rj; ++c) {
    const std::uint32_t si = segs[candidates[c].first].index, sj = segs[candidates[c].second].index;
    const Vec2 a0 = gi.path[si], a1 = gi.path.size() > 1 ? gi.path[si + 1] : a0;
    const Vec2 b0 = gj.path[sj], b1 = gj.path.size() > 1 ? gj.path[sj + 1] : b0;
    double li, hi, ti, lj, hj, tj;
    if (!near_interval(a0, a1, b0, b1, d, li, hi, &ti)) continue;
    if (!near_interval(b0, b1, a0, a1, d, lj, hj, &tj)) continue;
    const double leni = gi.path.size() > 1 ? gi.arc[si + 1] - gi.arc[si] : 0;
    const double lenj = gj.path.size() > 1 ? gj.arc[sj + 1] - gj.arc[sj] : 0;
    Piece p{si, sj, gi.arc[si] + li * leni, gi.arc[si] + hi * leni, gj.arc[sj] + lj * lenj,
            gj.arc[sj] + hj * lenj, gi.arc[si] + ti * leni, gj.arc[sj] + tj * lenj, 0};
    p.gap = distance(gi.at(p.ci), gj.at(p.cj));
    pieces.push_back(p);
  }
  if (pieces.empty()) return;
  // Connected components of overlapping rectangles, by a sweep over the pieces in the order of
  // their start along i: a piece meets only those still open there. Along a shared corridor
  // the pieces of a traced path (hundreds of short segments) lie on a diagonal band, each
  // meeting a few neighbours; comparing all pairs cost seconds per pair of robots in a maze.
  parent.resize(pieces.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  const double eps = params.margin;
  thread_local std::vector<std::size_t> by_start, open;
  by_start.resize(pieces.size());
  std::iota(by_start.begin(), by_start.end(), 0);
  std::sort(by_start.begin(), by_start.end(), [&](std::size_t u, std::size_t v) {
    return pieces[u].ai < pieces[v].ai || (pieces[u].ai == pieces[v].ai && u < v);
  });
  open.clear();
  for (const std::size_t v : by_start) {
    const Piece& q = pieces[v];
    std::size_t kept = 0;
    for (const std::size_t u : open) {
      const Piece& p = pieces[u];
      if (p.bi + eps < q.ai) continue;  // closed before q starts, and before every later piece
      open[kept++] = u;
      if (p.aj <= q.bj + eps && q.aj <= p.bj + eps) parent[find(u)] = find(v);
    }
    open.resize(kept);
    open.push_back(v);
  }
  // The components in the order of their first piece, each piece in its own order.
  thread_local std::vector<std::size_t> component_of;
  component_of.assign(pieces.size(), SIZE_MAX);
  roots.clear();
  for (std::size_t u = 0; u < pieces.size(); ++u) {
    const std::size_t r = find(u);
    if (component_of[r] == SIZE_MAX) {
      component_of[r] = roots.size();
      roots.push_back(r);
    }
  }
  thread_local std::vector<std::size_t> member_start, member_list;
  member_start.assign(roots.size() + 1, 0);
  for (std::size_t u = 0; u < pieces.size(); ++u) ++member_start[component_of[find(u)] + 1];
  for (std::size_t c = 0; c < roots.size(); ++c) member_start[c + 1] += member_start[c];
  member_list.resize(pieces.size());
  {
    thread_local std::vector<std::size_t> cursor;
    cursor.assign(member_start.begin(), member_start.end() - 1);
    for (std::size_t u = 0; u < pieces.size(); ++u) member_list[cursor[component_of[find(u)]]++] = u;
  }
  for (std::size_t c = 0; c < roots.size(); ++c) {
    members.clear();
    ConflictZone z;
    z.i = ri;
    z.j = rj;
    z.ai = z.aj = INFINITY;
    z.bi = z.bj = -INFINITY;
    double best_gap = INFINITY;
    for (std::size_t m = member_start[c]; m < member_start[c + 1]; ++m) {
      const Piece& p = pieces[member_list[m]];
      members.push_back(&p);
      z.ai = std::min(z.ai, p.ai);
      z.bi = std::max(z.bi, p.bi);
      z.aj = std::min(z.aj, p.aj);
      z.bj = std::max(z.bj, p.bj);
      if (p.gap < best_gap) {
        best_gap = p.gap;
        z.ci = p.ci;
        z.cj = p.cj;
      }
    }
    z.point = lerp(gi.at(z.ci), gj.at(z.cj), 0.5);
    make_slices(gi, gj, members, true, z.ai, z.bi, d, params.max_slices, params.slice_length, i_slices);
    make_slices(gj, gi, members, false, z.aj, z.bj, d, params.max_slices, params.slice_length, j_slices);
    // Who holds the zone from the start or for ever after, judged slice by slice (the zone's
    // bounding box would see conflicts at the corners that do not exist).
    auto holds = [&](const std::vector<ZoneSlice>& slices, double self_length) {
      bool self_ends_in = false, other_starts_in = false;
      for (const ZoneSlice& sl : slices) {
        self_ends_in |= sl.to >= self_length;
        other_starts_in |= sl.other_from <= 0.0;
      }
      return !self_ends_in && !other_starts_in;
    };
    z.i_first_possible = holds(i_slices, gi.length());
    z.j_first_possible = holds(j_slices, gj.length());
    zones.push_back(z, i_slices, j_slices);
  }
}

}  // namespace

ConflictZones find_conflicts(const std::vector<PathGeometry>& robots, const ConflictParams& params,
                                         const Termination& termination, const ProgressFn& progress) {
  if (params.max_slices < 1 || params.max_slices > ConflictParams::kMaxSlices) {
    throw std::invalid_argument("ConflictParams.max_slices must be in 1..65535");
  }
  if (!(params.slice_length > 0 && params.slice_length <= 1)) throw std::invalid_argument("ConflictParams.slice_length must be in (0, 1]");
  // Segment boxes, padded below by the largest radius sum.
  double max_r = 0;
  std::vector<Seg> segs;
  for (std::uint32_t r = 0; r < robots.size(); ++r) {
    max_r = std::max(max_r, robots[r].radius);
    const Path& p = robots[r].path;
    for (std::uint32_t k = 0; k + 1 < std::max<std::size_t>(p.size(), 2); ++k) {
      const Vec2 a = p[k], b = p.size() > 1 ? p[k + 1] : p[k];
      Box box{{std::min(a.x, b.x), std::min(a.y, b.y)}, {std::max(a.x, b.x), std::max(a.y, b.y)}};
      segs.push_back({r, k, box});
    }
  }
  ConflictZones zones;
  if (robots.size() < 2) return zones;
  const double pad = 2 * max_r + params.margin;
  // Broad phase: an R-tree of the segment boxes (bulk loaded), queried with each segment's box
  // grown by the largest radius sum; memory linear in the segments, and lanes of robots side by
  // side cost nothing. Each robot's candidates are gathered and settled before the next robot's,
  // pairs in the order (robot i, robot j, segment of i, segment of j).
  namespace bgi = bg::index;
  using Entry = std::pair<BBox, std::uint32_t>;
  std::vector<Entry> entries;
  entries.reserve(segs.size());
  for (std::uint32_t k = 0; k < segs.size(); ++k) {
    entries.push_back({BBox(BPoint(segs[k].box.min.x, segs[k].box.min.y), BPoint(segs[k].box.max.x, segs[k].box.max.y)), k});
  }
  const bgi::rtree<Entry, bgi::rstar<16>> tree(entries.begin(), entries.end());
  // Each robot's zones with the robots after it, found in parallel (both cores), kept in one
  // list per thread (each robot's a range of it) and joined in robot order after each block of
  // robots: the same list whatever the thread count, and the per-thread lists stay one block
  // long (joined only at the end, they and the joined list were twice the zones' memory).
  tbb::enumerable_thread_specific<ConflictZones> lists;
  struct Found {
    const ConflictZones* list = nullptr;
    std::size_t begin = 0, end = 0;
  };
  std::vector<Found> found(robots.size());
  std::vector<std::size_t> first_seg(robots.size() + 1, 0);
  for (const Seg& seg : segs) ++first_seg[seg.robot + 1];
  for (std::size_t r = 0; r < robots.size(); ++r) first_seg[r + 1] += first_seg[r];
  auto settle_robot = [&](std::uint32_t ri) {
    // Kept per thread: fresh lists per robot would be freed and handed back to the system at
    // the top of the heap, and touched anew (page faults) by the next robot.
    thread_local std::vector<std::pair<std::uint32_t, std::uint32_t>> candidates;
    thread_local std::vector<Entry> near;
    candidates.clear();
    for (std::size_t k = first_seg[ri]; k < first_seg[ri + 1]; ++k) {
      const Box& b = segs[k].box;
      near.clear();
      tree.query(bgi::intersects(BBox(BPoint(b.min.x - pad, b.min.y - pad), BPoint(b.max.x + pad, b.max.y + pad))),
                 std::back_inserter(near));
      for (const Entry& e : near) {
        if (segs[e.second].robot > ri) candidates.emplace_back(static_cast<std::uint32_t>(k), e.second);
      }
    }
    // In the order (robot j, segment of i, segment of j). The segments are numbered robot by
    // robot in path order and the candidates come in the order of i's segments, so a stable
    // counting sort by robot j, then each (robot j, segment of i) run by j's segment, gives it
    // without comparing through the segment table (that sort took a fifth of a maze's CPSM).
    {
      thread_local std::vector<std::size_t> count;
      thread_local std::vector<std::pair<std::uint32_t, std::uint32_t>> sorted;
      count.assign(robots.size() + 1, 0);
      for (const auto& c : candidates) ++count[segs[c.second].robot + 1];
      for (std::size_t r = 0; r < robots.size(); ++r) count[r + 1] += count[r];
      sorted.resize(candidates.size());
      for (const auto& c : candidates) sorted[count[segs[c.second].robot]++] = c;
      for (std::size_t a = 0; a < sorted.size();) {
        std::size_t b = a + 1;
        while (b < sorted.size() && sorted[b].first == sorted[a].first && segs[sorted[b].second].robot == segs[sorted[a].second].robot) ++b;
        if (b - a > 1) std::sort(sorted.begin() + static_cast<std::ptrdiff_t>(a), sorted.begin() + static_cast<std::ptrdiff_t>(b));
        a = b;
      }
      candidates.swap(sorted);
    }
    ConflictZones& mine = lists.local();
    found[ri] = {&mine, mine.size(), mine.size()};
    std::size_t c = 0;
    while (c < candidates.size()) {
      // Per pair too: one robot's pairs along a maze of shared corridors take seconds.
      if (termination.should_stop()) return;
      const std::uint32_t rj = segs[candidates[c].second].robot;
      settle_pair(robots, ri, rj, candidates, c, segs, params, mine);
    }
    found[ri].end = mine.size();
  };
  // Blocks of robots, so that progress is heard from this thread between them.
  constexpr std::size_t kBlock = 64;
  for (std::size_t lo = 0; lo < robots.size(); lo += kBlock) {
    if (termination.should_stop()) return zones;
    if (progress) progress({"scheduling", lo, robots.size()});
    const std::size_t hi = std::min(robots.size(), lo + kBlock);
    tbb::parallel_for(lo, hi, [&](std::size_t ri) {
      if (!termination.should_stop()) settle_robot(static_cast<std::uint32_t>(ri));
    });
    std::size_t block_zones = 0, block_slices = 0;
    for (const ConflictZones& list : lists) {
      block_zones += list.size();
      block_slices += list.slices().size();
    }
    if (zones.size() + block_zones > zones.capacity() || zones.slices().size() + block_slices > zones.slice_capacity()) {
      // Room for as many again per robot as so far (the later robots have fewer pairs after
      // them, so this is rarely short): growing by doubling would copy the list and touch
      // fresh memory again and again. Room not used is never touched.
      const double scale = 1.25 * static_cast<double>(robots.size()) / static_cast<double>(hi);
      zones.reserve(static_cast<std::size_t>(scale * static_cast<double>(zones.size() + block_zones)),
                    static_cast<std::size_t>(scale * static_cast<double>(zones.slices().size() + block_slices)));
    }
    for (std::size_t ri = lo; ri < hi; ++ri) {
      const Found& f = found[ri];
      for (std::size_t z = f.begin; z < f.end; ++z) zones.push_back((*f.list)[z]);
    }
    for (ConflictZones& list : lists) list.clear();
  }
  if (progress) progress({"scheduling", robots.size(), robots.size()});
  return zones;
}

}  // namespace cpsm
