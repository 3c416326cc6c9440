// Conflict zones and their slices (src/schedule/conflicts.cpp). A side's slices are order
// constraints "the second does not reach other_from before the first has reached to"; kept
// together they must forbid every placement of the two robots at which their discs overlap,
// whatever slices were dropped as implied by later ones. Checked by brute force over a grid of
// positions in each zone, on seeded random polylines (wide and narrow crossings, near-parallel
// stretches, radius 0 to 1.5) and on robots sharing one lane in the same and opposite directions.
#include <cpsm/schedule/conflicts.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <tbb/global_control.h>
#include <vector>

namespace cpsm {
namespace {

/// Every overlapping placement (s_i, s_j) inside a zone of the pair is forbidden, for each
/// order, by some slice of some zone of the pair; and the slices kept are strictly increasing
/// in both to and other_from (none is implied by a later one). Returns the placements checked.
std::size_t check_slices(const std::vector<PathGeometry>& robots, const ConflictZones& zones,
                         const ConflictParams& params = {}) {
  std::size_t checked = 0;
  for (const ConflictZone& c : zones) {
    for (const std::span<const ZoneSlice> side : {c.i_slices(), c.j_slices()}) {
      EXPECT_FALSE(side.empty());
      for (std::size_t k = 1; k < side.size(); ++k) {
        EXPECT_LT(side[k - 1].to, side[k].to);
        EXPECT_LT(side[k - 1].other_from, side[k].other_from) << "slice " << k - 1 << " is implied by slice " << k;
      }
    }
  }
  for (const ConflictZone& c : zones) {
    const PathGeometry& gi = robots[c.i];
    const PathGeometry& gj = robots[c.j];
    const double d = gi.radius + gj.radius + params.margin;
    auto forbidden = [&](bool i_first, double si, double sj) {
      for (const ConflictZone& o : zones) {
        if (o.i != c.i || o.j != c.j) continue;
        for (const ZoneSlice& sl : i_first ? o.i_slices() : o.j_slices()) {
          const double first = i_first ? si : sj, second = i_first ? sj : si;
          if (first < sl.to && second >= sl.other_from) return true;
        }
      }
      return false;
    };
    constexpr int kSteps = 48;
    for (int a = 0; a <= kSteps; ++a) {
      for (int b = 0; b <= kSteps; ++b) {
        const double si = c.ai + (c.bi - c.ai) * a / kSteps, sj = c.aj + (c.bj - c.aj) * b / kSteps;
        if (distance(gi.at(si), gj.at(sj)) >= d - 1e-6) continue;
        ++checked;
        // An order is checked where it is possible (no robot ends, or the other starts, inside).
        if (c.i_first_possible) {
          EXPECT_TRUE(forbidden(true, si, sj)) << "robots " << c.i << ", " << c.j << " at " << si << ", " << sj << ": i first";
        }
        if (c.j_first_possible) {
          EXPECT_TRUE(forbidden(false, si, sj)) << "robots " << c.i << ", " << c.j << " at " << si << ", " << sj << ": j first";
        }
        if (::testing::Test::HasFailure()) return checked;
      }
    }
  }
  return checked;
}

TEST(Conflicts, SlicesForbidEveryOverlapOnRandomPolylines) {
  std::size_t checked = 0, zones_seen = 0;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> coord(0.0, 20.0), radius(0.0, 1.5), unit(0.0, 1.0);
    std::vector<PathGeometry> robots;
    for (int r = 0; r < 14; ++r) {
      Path p{{coord(rng), coord(rng)}};
      const int bends = 1 + static_cast<int>(rng() % 4);
      for (int k = 0; k < bends; ++k) {
        // Every third robot runs near the x axis's direction: long near-parallel stretches.
        const Vec2 step = r % 3 == 0 ? Vec2{4 + 4 * unit(rng), unit(rng) - 0.5} : Vec2{coord(rng) - 10, coord(rng) - 10};
        p.push_back(p.back() + step);
      }
      robots.push_back(PathGeometry::of(p, r % 5 == 0 ? 0.0 : radius(rng)));
    }
    const ConflictZones zones = find_conflicts(robots);
    zones_seen += zones.size();
    checked += check_slices(robots, zones);
    if (HasFailure()) return;
  }
  EXPECT_GT(zones_seen, 200u);
  EXPECT_GT(checked, 10'000u);
}

TEST(Conflicts, SlicesForbidEveryOverlapAlongASharedLane) {
  // Same direction a little behind, opposite directions head-on, and a lane that turns.
  for (const double r : {0.0, 0.3, 1.0}) {
    std::vector<PathGeometry> robots{
        PathGeometry::of({{0, 0}, {30, 0}}, r),
        PathGeometry::of({{-3, 0.2}, {27, 0.2}}, r),
        PathGeometry::of({{30, -0.1}, {0, -0.1}}, r),
        PathGeometry::of({{5, 0}, {15, 0}, {15, 10}}, r),
    };
    const ConflictZones zones = find_conflicts(robots);
    std::size_t longest = 0;
    for (const ConflictZone& c : zones) longest = std::max({longest, c.i_slices().size(), c.j_slices().size()});
    EXPECT_GT(longest, 3u) << "a shared stretch keeps its slices (radius " << r << ")";
    const std::size_t checked = check_slices(robots, zones);
    if (r > 0) {  // points overlap only where the paths coincide: nothing to sample
      EXPECT_GE(zones.size(), 5u);
      EXPECT_GT(checked, 500u);
    } else {
      EXPECT_GE(zones.size(), 1u);
    }
  }
}

TEST(Conflicts, SliceCountsUpToTheLimitAndNoFurther) {
  // A zone keeps up to 65,535 slices a side (its counts are 16 bits): a shared stretch of point
  // robots asks for more than that at any limit, discs of radius 0.3 for about 17.
  for (const double r : {0.0, 0.3}) {
    std::vector<PathGeometry> robots{PathGeometry::of({{0, 0}, {30, 0}}, r), PathGeometry::of({{5, 0}, {15, 0}, {15, 10}}, r)};
    for (const int limit : {1, 2, 7, 1000, ConflictParams::kMaxSlices}) {
      const ConflictParams params{.max_slices = limit};
      const ConflictZones zones = find_conflicts(robots, params);
      ASSERT_FALSE(zones.empty());
      std::size_t longest = 0;
      for (const ConflictZone& c : zones) {
        EXPECT_LE(c.i_slices().size(), static_cast<std::size_t>(limit));
        EXPECT_LE(c.j_slices().size(), static_cast<std::size_t>(limit));
        longest = std::max({longest, c.i_slices().size(), c.j_slices().size()});
      }
      if (r == 0.0) {
        EXPECT_EQ(longest, static_cast<std::size_t>(limit)) << "limit " << limit;
      }
      check_slices(robots, zones, params);
      if (HasFailure()) return;
    }
  }
  for (const int bad : {0, -3, ConflictParams::kMaxSlices + 1}) {
    const std::vector<PathGeometry> robots{PathGeometry::of({{0, 0}, {10, 0}}, 0.5), PathGeometry::of({{5, -5}, {5, 5}}, 0.5)};
    EXPECT_THROW(find_conflicts(robots, ConflictParams{.max_slices = bad}), std::invalid_argument) << bad;
  }
}

/// A path like a space-time plan's traced off its trajectory: half-cell lattice steps along a
/// corridor 3 wide (x from 0 to 20, east or west), wandering up and down on the way.
Path wandering_path(std::mt19937_64& rng, bool east) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Path p{{east ? 0.0 : 20.0, 0.5 * static_cast<double>(rng() % 7)}};
  while (east ? p.back().x < 20 : p.back().x > 0) {
    Vec2 next = p.back();
    if (unit(rng) < 0.6) {
      next.x += east ? 0.5 : -0.5;
    } else {
      next.y = std::clamp(next.y + (unit(rng) < 0.5 ? -0.5 : 0.5), 0.0, 3.0);
    }
    if (next != p.back()) p.push_back(next);
  }
  return p;
}

TEST(Conflicts, SlicesForbidEveryOverlapOnTracedLatticePaths) {
  // The space-time planner's paths, traced off its trajectories: hundreds of short lattice
  // steps, wandering up and down a corridor 3 wide, robots both ways along it. A pair's pieces
  // then number in the thousands, grouped into zones by the sweep (not by comparing all pairs).
  std::size_t checked = 0, zones_seen = 0, longest = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::vector<PathGeometry> robots;
    for (int r = 0; r < 8; ++r) {
      const Path p = wandering_path(rng, r % 2 == 0);
      robots.push_back(PathGeometry::of(p, r % 4 == 0 ? 0.0 : 0.2 + 0.4 * unit(rng)));
    }
    const ConflictZones zones = find_conflicts(robots);
    zones_seen += zones.size();
    for (const ConflictZone& c : zones) longest = std::max(longest, c.i_slices().size());
    checked += check_slices(robots, zones);
    if (HasFailure()) return;
  }
  EXPECT_GT(zones_seen, 100u);
  EXPECT_GT(longest, 10u);
  EXPECT_GT(checked, 10'000u);
}

TEST(Conflicts, EachPairsZonesAsFoundForThePairAloneInRobotOrder) {
  // The zone list is in robot order (i, then j) and, for each pair, exactly what the two robots
  // alone give (the candidate pairs' order does not depend on the other robots' segments), the
  // same with one thread and two. Paths wandering along a corridor both ways (hundreds of short
  // steps, many zones per pair) and random polylines crossing, robots of radius 0 to 0.6.
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::vector<PathGeometry> robots;
    for (int r = 0; r < 10; ++r) {
      Path p;
      if (r % 2 == 0) {
        p = wandering_path(rng, r % 4 == 0);
      } else {
        for (int k = 0; k < 6; ++k) p.push_back({20 * unit(rng), 3 * unit(rng)});
      }
      robots.push_back(PathGeometry::of(p, r % 5 == 0 ? 0.0 : 0.6 * unit(rng)));
    }
    std::vector<ConflictZones> by_threads;
    for (const int threads : {1, 2}) {
      tbb::global_control c(tbb::global_control::max_allowed_parallelism, threads);
      by_threads.push_back(find_conflicts(robots));
    }
    const ConflictZones& zones = by_threads[0];
    ASSERT_EQ(zones.size(), by_threads[1].size());
    std::size_t at = 0;
    for (std::uint32_t i = 0; i < robots.size(); ++i) {
      for (std::uint32_t j = i + 1; j < robots.size(); ++j) {
        const ConflictZones alone = find_conflicts({robots[i], robots[j]});
        for (const ConflictZone& z : alone) {
          ASSERT_LT(at, zones.size()) << "seed " << seed;
          const ConflictZone& w = zones[at];
          const ConflictZone& v = by_threads[1][at];
          ++at;
          EXPECT_EQ(w.i, i);
          EXPECT_EQ(w.j, j);
          EXPECT_EQ(std::tie(w.ai, w.bi, w.aj, w.bj, w.ci, w.cj), std::tie(z.ai, z.bi, z.aj, z.bj, z.ci, z.cj))
              << "seed " << seed << " robots " << i << ", " << j;
          EXPECT_EQ(w.i_slices().size(), z.i_slices().size());
          EXPECT_EQ(std::tie(w.i, w.j, w.ai, w.bi, w.aj, w.bj), std::tie(v.i, v.j, v.ai, v.bi, v.aj, v.bj));
        }
      }
    }
    EXPECT_EQ(at, zones.size()) << "seed " << seed;
    EXPECT_GT(zones.size(), 30u) << "seed " << seed;
  }
}

TEST(Conflicts, ZoneListsCopyTheirSlicesAndAppendFromThemselves) {
  // Zones hold views into their list's one slice array: a copy must point at its own copy, and
  // appending a zone of the same list while the array grows must copy the right slices.
  std::vector<PathGeometry> robots;
  for (int r = 0; r < 8; ++r) {
    robots.push_back(PathGeometry::of({{0.0, 2.0 * r}, {40.0, 2.0 * r + 1.0}}, 0.6));     // near-parallel lanes
    robots.push_back(PathGeometry::of({{3.0 + 4.0 * r, -2.0}, {3.5 + 4.0 * r, 20.0}}, 0.4));  // crossing them
  }
  auto same = [](const ConflictZone& a, const ConflictZone& b) {
    if (a.i != b.i || a.j != b.j || a.i_slices().size() != b.i_slices().size() || a.j_slices().size() != b.j_slices().size()) return false;
    for (std::size_t k = 0; k < a.i_slices().size(); ++k) {
      if (a.i_slices()[k].to != b.i_slices()[k].to || a.i_slices()[k].other_from != b.i_slices()[k].other_from) return false;
    }
    for (std::size_t k = 0; k < a.j_slices().size(); ++k) {
      if (a.j_slices()[k].to != b.j_slices()[k].to || a.j_slices()[k].other_from != b.j_slices()[k].other_from) return false;
    }
    return true;
  };
  ConflictZones copy;
  {
    const ConflictZones found = find_conflicts(robots);
    ASSERT_GT(found.size(), 40u);
    copy = found;
    const ConflictZones again(found);
    for (std::size_t z = 0; z < found.size(); ++z) {
      EXPECT_TRUE(same(copy[z], found[z])) << z;
      EXPECT_TRUE(same(again[z], found[z])) << z;
      EXPECT_NE(copy[z].i_slices().data(), found[z].i_slices().data()) << "a copy must own its slices";
    }
    std::size_t slices = 0;
    for (const ConflictZone& z : found) slices += z.i_slices().size() + z.j_slices().size();
    EXPECT_EQ(found.slices().size(), slices);
  }
  // The original is gone; the copy still reads its own slices. Append every zone of it to
  // itself, twice over (the slice array grows several times meanwhile).
  const ConflictZones reference = copy;
  const std::size_t n = copy.size();
  for (int round = 0; round < 2; ++round) {
    for (std::size_t z = 0; z < n; ++z) copy.push_back(copy[z]);
  }
  ASSERT_EQ(copy.size(), 3 * n);
  for (std::size_t z = 0; z < copy.size(); ++z) EXPECT_TRUE(same(copy[z], reference[z % n])) << z;
  const ConflictZones moved = std::move(copy);
  for (std::size_t z = 0; z < moved.size(); ++z) EXPECT_TRUE(same(moved[z], reference[z % n])) << z;
}

}  // namespace
}  // namespace cpsm
