// The verifier cannot be talked into a collision, malformed plans are refused, geometry holds
// at every scale: the probes that once fooled cpsm, each as a test, and seeded families of them.
#include <cpsm/geometry/environment.hpp>
#include <cpsm/io/plan_file.hpp>
#include <cpsm/plan/assemble.hpp>
#include <cpsm/plan/planner.hpp>
#include <cpsm/render/charts.hpp>
#include <cpsm/render/png.hpp>
#include <cpsm/render/svg.hpp>
#include <cpsm/schedule/project.hpp>
#include <cpsm/verify/verify.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <functional>
#include <numbers>
#include <random>

#include "scenes.hpp"
#include "sampled_check.hpp"

namespace cpsm {
namespace {

PlanRobot robot(const std::string& name, double radius, Trajectory t) {
  return scenes::plan_robot(name, radius, std::move(t), 1e6);
}

PlanFile plan_in(Box bounds) {
  PlanFile p;
  p.workspace.bounds = bounds;
  return p;
}

std::vector<Violation> of_kind(const VerifyReport& r, ViolationKind kind) {
  std::vector<Violation> out;
  for (const Violation& v : r.violations) {
    if (v.kind == kind) out.push_back(v);
  }
  return out;
}

double deepest(const VerifyReport& r, ViolationKind kind) {
  double d = 0;
  for (const Violation& v : of_kind(r, kind)) d = std::max(d, v.amount);
  return d;
}

TEST(Trust, PointRobotThroughTwoObstaclesFailsWithTheTrueDepth) {
  PlanFile p = plan_in({{0, 0}, {100, 100}});
  p.workspace.obstacles.push_back(RectangleShape{{40, 0}, {60, 100}});
  p.workspace.obstacles.push_back(PolygonShape{{{70, 0}, {80, 0}, {80, 100}, {70, 100}}});
  p.robots.push_back(robot("r1", 0, {{0, {10, 50}}, {80, {90, 50}}}));
  VerifyReport r = verify_plan(p);
  const auto hits = of_kind(r, ViolationKind::kObstacle);
  ASSERT_EQ(hits.size(), 2u);
  EXPECT_NEAR(hits[0].amount, 10, 1e-9);  // the centre 10 deep in the 20-wide rectangle
  EXPECT_NEAR(hits[0].where.x, 50, 1e-6);
  EXPECT_NEAR(hits[0].time, 40, 1e-6);
  EXPECT_NEAR(hits[1].amount, 5, 1e-9);
  EXPECT_NE(hits[1].message.find("obstacles[1]"), std::string::npos) << hits[1].message;
  EXPECT_NEAR(r.min_obstacle_clearance, -10, 1e-9);
  // A disc is deeper by its radius.
  p.robots[0].radius = 0.5;
  r = verify_plan(p);
  EXPECT_NEAR(deepest(r, ViolationKind::kObstacle), 10.5, 1e-9);
}

TEST(Trust, DepthMatchesAnIndependentDenseCheckOnRandomPolygons) {
  // Random star-shaped polygons (convex and not) crossed by random segments: the verifier's
  // depth (exact by branch and bound) is at least the deepest of 20,001 samples and exceeds it
  // by no more than the sample spacing.
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(0, 1);
  int crossing = 0;
  for (int trial = 0; trial < 150; ++trial) {
    const Vec2 c{50 + 10 * u(rng), 50 + 10 * u(rng)};
    const int sides = 3 + static_cast<int>(u(rng) * 9);
    Ring ring;
    for (int k = 0; k < sides; ++k) {
      const double a = 2 * M_PI * (k + 0.8 * u(rng)) / sides, rad = 8 + 22 * u(rng);
      ring.push_back(c + Vec2{std::cos(a), std::sin(a)} * rad);
    }
    PlanFile p = plan_in({{0, 0}, {100, 100}});
    p.workspace.obstacles.push_back(PolygonShape{ring});
    const Vec2 a{100 * u(rng), 100 * u(rng)}, b{100 * u(rng), 100 * u(rng)};
    const double radius = trial % 3 == 0 ? 0.0 : 2 * u(rng);
    p.robots.push_back(robot("x", radius, {{0, a}, {1, b}}));
    const VerifyReport r = verify_plan(p);
    ASSERT_FALSE(of_kind(r, ViolationKind::kMalformed).size()) << r.violations.front().message;
    // The test's own signed distance (the fuzz targets' plain formula).
    auto signed_distance = [&](Vec2 q) { return fuzz::ring_signed_distance(q, ring); };
    const int samples = 20000;
    double least = 1e300;
    for (int k = 0; k <= samples; ++k) least = std::min(least, signed_distance(lerp(a, b, double(k) / samples)));
    const double spacing = distance(a, b) / samples;
    EXPECT_LE(r.min_obstacle_clearance, least - radius + 1e-9) << "trial " << trial;
    EXPECT_GE(r.min_obstacle_clearance, least - radius - spacing - 1e-9) << "trial " << trial;
    const bool overlaps = least - radius < -1e-6;
    EXPECT_EQ(!of_kind(r, ViolationKind::kObstacle).empty(), overlaps || r.min_obstacle_clearance < -r.tolerance)
        << "trial " << trial;
    if (overlaps) {
      ++crossing;
      EXPECT_FALSE(r.ok()) << "trial " << trial;
    }
  }
  EXPECT_GT(crossing, 30);  // the family does cross its polygons
}

TEST(Trust, TouchingObstaclesAreOneObstacle) {
  // A wall across the map made of two rectangles that share an edge: a point robot along the
  // shared edge goes through the wall.
  Workspace ws;
  ws.bounds = {{0, 0}, {100, 100}};
  ws.obstacles.push_back(RectangleShape{{-10, 40}, {50, 60}});
  ws.obstacles.push_back(RectangleShape{{50, 40}, {110, 60}});
  const Environment env(ws, 0.0);
  EXPECT_FALSE(env.segment_free({50, 30}, {50, 70}));
  EXPECT_FALSE(env.point_free({50, 50}));
  EXPECT_TRUE(env.point_free({50, 40}));  // on the wall's face: touching
  EXPECT_TRUE(env.segment_free({0, 40}, {100, 40}));
  PlanFile p = plan_in(ws.bounds);
  p.workspace = ws;
  p.robots.push_back(robot("r1", 0, {{0, {50, 10}}, {90, {50, 90}}}));
  const VerifyReport r = verify_plan(p);
  ASSERT_FALSE(r.ok());
  EXPECT_NEAR(deepest(r, ViolationKind::kObstacle), 10, 1e-9);
  EXPECT_NE(of_kind(r, ViolationKind::kObstacle)[0].message.find("touching"), std::string::npos);
  // The same family at other widths, splits and orientations (the wall along x instead of y).
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 40; ++trial) {
    const double split = 10 + 80 * u(rng), lo = 20 + 40 * u(rng), width = 0.5 + 20 * u(rng);
    const bool vertical = trial % 2 == 0;
    auto xy = [&](double along, double across) { return vertical ? Vec2{across, along} : Vec2{along, across}; };
    Workspace w;
    w.bounds = {{0, 0}, {100, 100}};
    auto rect = [&](Vec2 a, Vec2 b) {
      return RectangleShape{{std::min(a.x, b.x), std::min(a.y, b.y)}, {std::max(a.x, b.x), std::max(a.y, b.y)}};
    };
    w.obstacles.push_back(rect(xy(-10, lo), xy(split, lo + width)));
    w.obstacles.push_back(rect(xy(split, lo), xy(110, lo + width)));
    const Environment e(w, 0.0);
    EXPECT_FALSE(e.segment_free(xy(split, lo - 5), xy(split, lo + width + 5))) << trial;
    PlanFile q = plan_in(w.bounds);
    q.workspace = w;
    q.robots.push_back(robot("r", 0, {{0, xy(split, lo - 5)}, {1, xy(split, lo + width + 5)}}));
    const VerifyReport rq = verify_plan(q);
    EXPECT_NEAR(deepest(rq, ViolationKind::kObstacle), width / 2, 1e-9) << trial;
  }
}

// An oracle that shares no code with the verifier: the signed distance from p to a simple
// polygon (negative inside), by its edges and the crossing number.
double signed_distance(Vec2 p, const Ring& ring) {
  double best = INFINITY;
  bool inside = false;
  for (std::size_t i = 0, n = ring.size(); i < n; ++i) {
    const Vec2 a = ring[i], b = ring[(i + 1) % n], d = b - a;
    const double t = std::clamp(dot(p - a, d) / dot(d, d), 0.0, 1.0);
    best = std::min(best, distance(p, a + d * t));
    if ((a.y > p.y) != (b.y > p.y) && a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y) > p.x) inside = !inside;
  }
  return inside ? -best : best;
}

TEST(Trust, DegenerateContactsCannotHideAnObstacle) {
  // Found by fuzzing: a triangle whose vertex lies on a rectangle's edge and whose edge runs
  // along another rectangle's made Boost.Geometry's union drop the triangle, and a disc
  // overlapping it by 0.13 passed. Every part is now checked as well as the union.
  {
    PlanFile p = plan_in({{0, 0}, {100, 100}});
    p.workspace.obstacles.push_back(PolygonShape{{{87.43572137026017, 34.885175860227356}, {10.855268177309835, 100.0}, {100.0, 100.0}}});
    p.workspace.obstacles.push_back(RectangleShape{{100.0, 99.79705500877394}, {128.21177996490425, 133.87220569161516}});
    p.workspace.obstacles.push_back(RectangleShape{{60.1556420233463, 100.0}, {100.1556420233463, 140.0}});
    p.robots.push_back(robot("r1", 10, {{5, {100.0, 47.93011367971313}}}));
    const VerifyReport r = verify_plan(p);
    ASSERT_FALSE(r.ok());
    EXPECT_NEAR(deepest(r, ViolationKind::kObstacle), 0.134789, 1e-5);
  }
  // The family: parts on a coarse lattice (so that vertices fall on edges and edges run along
  // edges), stationary discs at random; a disc fails exactly when the oracle says it overlaps
  // some part (cases within 1e-6 of touching are not judged).
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int> lattice(0, 10);
  std::uniform_real_distribution<double> u(0, 1);
  int overlapping = 0, clear = 0;
  for (int trial = 0; trial < 150; ++trial) {
    PlanFile p = plan_in({{-20, -20}, {120, 120}});
    std::vector<Ring> parts;
    const int count = 2 + trial % 4;
    for (int k = 0; k < count; ++k) {
      auto at = [&] { return 10.0 * lattice(rng); };
      if (k % 2 == 0) {
        double x0 = at(), x1 = at(), y0 = at(), y1 = at();
        if (x0 == x1) x1 = x0 + 10;
        if (y0 == y1) y1 = y0 + 10;
        const RectangleShape rect{{std::min(x0, x1), std::min(y0, y1)}, {std::max(x0, x1), std::max(y0, y1)}};
        p.workspace.obstacles.push_back(rect);
        parts.push_back(shape_ring(rect, 4));
      } else {
        Ring tri;
        do {
          tri.clear();
          for (int v = 0; v < 3; ++v) {
            const double x = at();
            tri.push_back({x, at()});
          }
        } while (std::abs(cross(tri[1] - tri[0], tri[2] - tri[0])) < 1);
        p.workspace.obstacles.push_back(PolygonShape{tri});
        parts.push_back(tri);
      }
    }
    std::vector<bool> expect;
    for (int i = 0; i < 8; ++i) {
      const Vec2 c{-10 + 120 * u(rng), -10 + 120 * u(rng)};
      const double radius = 0.1 + 8 * u(rng);
      double nearest = INFINITY;
      for (const Ring& ring : parts) nearest = std::min(nearest, signed_distance(c, ring));
      if (std::abs(nearest - radius) < 1e-6) continue;
      expect.push_back(nearest < radius);
      p.robots.push_back(robot(fmt::format("r{}", p.robots.size()), radius, {{0, c}}));
    }
    if (p.robots.empty()) continue;
    const VerifyReport r = verify_plan(p);
    ASSERT_TRUE(of_kind(r, ViolationKind::kMalformed).empty()) << plan_to_json(p);
    for (std::size_t i = 0; i < p.robots.size(); ++i) {
      bool failed = false;
      for (const Violation& v : of_kind(r, ViolationKind::kObstacle)) failed |= v.robots[0] == p.robots[i].name;
      EXPECT_EQ(failed, expect[i]) << "trial " << trial << " " << p.robots[i].name << "\n" << plan_to_json(p);
      (expect[i] ? overlapping : clear)++;
    }
  }
  EXPECT_GT(overlapping, 100);
  EXPECT_GT(clear, 100);
}

TEST(Trust, LeavingTheBoundaryFailsWithTheDistanceOutside) {
  PlanFile p = plan_in({{-50, -50}, {150, 150}});
  p.workspace.boundary = Ring{{0, 0}, {100, 0}, {100, 100}, {0, 100}};
  p.robots.push_back(robot("r1", 0, {{0, {50, 50}}, {1, {120, 50}}}));
  VerifyReport r = verify_plan(p);
  EXPECT_NEAR(deepest(r, ViolationKind::kBoundary), 20, 1e-9);
  p.robots[0].radius = 1;
  r = verify_plan(p);
  EXPECT_NEAR(deepest(r, ViolationKind::kBoundary), 21, 1e-9);
  // Inside, 1 from the wall with radius 1: touching, fine.
  p.robots[0].trajectory = {{0, {50, 50}}, {1, {99, 50}}};
  p.robots[0].goal = {99, 50};
  EXPECT_TRUE(verify_plan(p).ok());
}

TEST(Trust, MalformedPlansAreRefusedNotVerified) {
  auto good = [] {
    PlanFile p = plan_in({{0, 0}, {100, 100}});
    p.robots.push_back(robot("a", 1, {{0, {10, 10}}, {10, {20, 10}}}));
    return p;
  };
  struct Case {
    const char* name;
    std::function<void(PlanFile&)> spoil;
    std::string field;
  };
  const std::vector<Case> cases = {
      {"negative radius", [](PlanFile& p) { p.robots[0].radius = -1; }, "robots[0].radius"},
      {"nan radius", [](PlanFile& p) { p.robots[0].radius = NAN; }, "robots[0].radius"},
      {"zero speed", [](PlanFile& p) { p.robots[0].max_speed = 0; }, "robots[0].max_speed"},
      {"infinite time", [](PlanFile& p) { p.robots[0].trajectory[1].t = INFINITY; }, "robots[0].trajectory[1][0]"},
      {"time back", [](PlanFile& p) { p.robots[0].trajectory[1].t = -1; }, "robots[0].trajectory[1][0]"},
      {"no robots", [](PlanFile& p) { p.robots.clear(); }, "robots"},
      {"empty trajectory", [](PlanFile& p) { p.robots[0].trajectory.clear(); }, "robots[0].trajectory"},
      {"empty boundary", [](PlanFile& p) { p.workspace.boundary = Ring{}; }, "boundary"},
      {"self-intersecting boundary",
       [](PlanFile& p) { p.workspace.boundary = Ring{{0, 0}, {100, 100}, {100, 0}, {0, 100}}; }, "boundary"},
      {"empty polygon", [](PlanFile& p) { p.workspace.obstacles.push_back(PolygonShape{}); }, "obstacles[0].points"},
      {"bow-tie obstacle",
       [](PlanFile& p) { p.workspace.obstacles.push_back(PolygonShape{{{40, 40}, {60, 60}, {60, 40}, {40, 60}}}); },
       "obstacles[0].points"},
      {"zero circle", [](PlanFile& p) { p.workspace.obstacles.push_back(CircleShape{{50, 50}, 0}); }, "obstacles[0].radius"},
      {"inverted rectangle", [](PlanFile& p) { p.workspace.obstacles.push_back(RectangleShape{{60, 60}, {40, 40}}); },
       "obstacles[0]"},
      {"huge bounds", [](PlanFile& p) { p.workspace.bounds.max.x = 1e12; }, "bounds.max[0]"},
      {"inverted bounds", [](PlanFile& p) { p.workspace.bounds.max.x = -5; }, "bounds"},
      {"same names", [](PlanFile& p) { p.robots.push_back(p.robots[0]); }, "robots[1].name"},
      {"control character", [](PlanFile& p) { p.robots[0].name = "a\x01"; }, "robots[0].name"},
      {"invalid utf-8", [](PlanFile& p) { p.robots[0].name = "a\xff"; }, "robots[0].name"},
  };
  for (const Case& c : cases) {
    PlanFile p = good();
    c.spoil(p);
    const auto problems = plan_problems(p);
    ASSERT_FALSE(problems.empty()) << c.name;
    EXPECT_EQ(problems.front().field, c.field) << c.name << ": " << problems.front().message;
    const VerifyReport r = verify_plan(p);
    EXPECT_FALSE(r.ok()) << c.name;
    EXPECT_EQ(r.violations.front().kind, ViolationKind::kMalformed) << c.name;
    EXPECT_EQ(r.arrival.size(), p.robots.size()) << c.name;
  }
  EXPECT_TRUE(plan_problems(good()).empty());
}

TEST(Trust, SpeedIsCheckedWithoutDividingByTinySteps) {
  PlanFile p = plan_in({{0, 0}, {200, 200}});
  p.robots.push_back(robot("r1", 0, {{0, {1, 1}}, {5e-324, {114, 1}}}));
  p.robots[0].max_speed = 1;
  const VerifyReport r = verify_plan(p);
  EXPECT_FALSE(of_kind(r, ViolationKind::kSpeed).empty());
}

TEST(Trust, ToleranceFollowsTheSceneNotTheBounds) {
  // Discs overlapping by 10 in a corner of a map 1e9 wide: the tolerance is 1e-9 of what the
  // plan holds, not of the map.
  PlanFile p = plan_in({{0, 0}, {1e9, 1e9}});
  p.robots.push_back(robot("a", 10, {{0, {100, 100}}}));
  p.robots.push_back(robot("b", 10, {{0, {110, 100}}}));
  const VerifyReport r = verify_plan(p);
  ASSERT_FALSE(of_kind(r, ViolationKind::kRobotOverlap).empty());
  EXPECT_NEAR(r.closest_pair->gap, -10, 1e-9);
  EXPECT_LT(r.tolerance, 1e-6);
}

// ---------------------------------------------------------------------------------------------
// Geometry at every scale: the same scene translated and scaled gives the same path up to scale.

Vec2 transform(Vec2 p, double scale, Vec2 shift) { return p * scale + shift; }

Scenario transformed(const Scenario& s, double scale, Vec2 shift) {
  Scenario out = s;
  auto map = [&](Vec2 p) { return transform(p, scale, shift); };
  out.workspace.bounds = {map(s.workspace.bounds.min), map(s.workspace.bounds.max)};
  out.workspace.obstacles.clear();
  for (const Shape& shape : s.workspace.obstacles) {
    Ring ring = std::get<PolygonShape>(shape).points;
    for (Vec2& p : ring) p = map(p);
    out.workspace.obstacles.push_back(PolygonShape{ring});
  }
  for (Robot& r : out.robots) {
    r.start = map(r.start);
    r.goal = map(r.goal);
    r.radius *= scale;
    r.max_speed *= scale;
  }
  return out;
}

/// The test's own exact check: no path segment comes nearer than the radius to any polygon
/// (segment-to-edge distances), and no segment lies inside one (crossing number at its ends and
/// middle).
double least_clearance(const std::vector<Vec2>& path, double radius, const std::vector<Shape>& obstacles) {
  double least = 1e300;
  for (const Shape& shape : obstacles) {
    const Ring& ring = std::get<PolygonShape>(shape).points;
    for (std::size_t k = 0; k + 1 < path.size(); ++k) {
      const Vec2 a = path[k], b = path[k + 1];
      for (std::size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
        const Vec2 c = ring[j], d = ring[i];
        const bool cross_ab = cross(b - a, c - a) * cross(b - a, d - a) < 0;
        const bool cross_cd = cross(d - c, a - c) * cross(d - c, b - c) < 0;
        const double dist = cross_ab && cross_cd ? 0.0
                                                 : std::min({point_segment_distance(a, c, d), point_segment_distance(b, c, d),
                                                             point_segment_distance(c, a, b), point_segment_distance(d, a, b)});
        least = std::min(least, dist - radius);
      }
      for (const Vec2 q : {a, b, lerp(a, b, 0.5)}) {
        if (locate(q, ring, 0.0) == Side::kInside) least = std::min(least, -radius);
      }
    }
  }
  return least;
}

TEST(Scale, SameSceneTranslatedAndScaledGivesTheSamePathVerified) {
  PlannerOptions options;
  options.method = PlannerMethod::kVisibility;
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    scenes::ClutterParams params;
    params.robot_radius = 1.5;
    const Scenario base = scenes::random_cluttered_scene(seed, params);
    const std::vector<RobotPath> reference = plan_paths(base, options);
    ASSERT_TRUE(has_path(reference[0].status));
    for (const double scale : {1e-3, 0.1, 1.0, 10.0, 1e4}) {
      for (const Vec2 shift : {Vec2{0, 0}, Vec2{1e6, 1e6}, Vec2{-1e6, 3e5}}) {
        const Scenario s = transformed(base, scale, shift);
        ASSERT_NO_THROW(validate(s)) << "scale " << scale;
        const std::vector<RobotPath> paths = plan_paths(s, options);
        ASSERT_TRUE(has_path(paths[0].status)) << "seed " << seed << " scale " << scale << " shift " << shift.x;
        const auto& got = paths[0].path;
        const auto& want = reference[0].path;
        ASSERT_EQ(got.size(), want.size()) << "seed " << seed << " scale " << scale << " shift " << shift.x;
        for (std::size_t k = 0; k < got.size(); ++k) {
          EXPECT_LT(distance(got[k], transform(want[k], scale, shift)), 1e-6 * 300 * scale)
              << "seed " << seed << " scale " << scale << " shift " << shift.x << " vertex " << k;
        }
        EXPECT_NEAR(paths[0].length, reference[0].length * scale, 1e-7 * reference[0].length * scale);
        const Trajectory straight = [&] {
          Trajectory t;
          double time = 0;
          for (std::size_t k = 0; k < got.size(); ++k) {
            if (k > 0) time += distance(got[k - 1], got[k]) / s.robots[0].max_speed;
            t.push_back({time, got[k]});
          }
          return t;
        }();
        const PlanFile plan = timed_plan(s, paths, {straight}, "test", "one robot at full speed");
        const VerifyReport report = verify_plan(plan);
        EXPECT_TRUE(report.ok()) << "seed " << seed << " scale " << scale << " shift " << shift.x << ": "
                                 << (report.violations.empty() ? "" : report.violations.front().message);
        EXPECT_GE(least_clearance(got, s.robots[0].radius, s.workspace.obstacles), -1e-7 * 300 * scale)
            << "seed " << seed << " scale " << scale << " shift " << shift.x;
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Names that would break the outputs: every SVG stays well-formed XML (librsvg's strict XML
// parser reads it back), whatever a library user puts in a name.

TEST(Trust, EverySvgIsWellFormedWhateverTheNames) {
  const std::vector<std::string> names = {"<!--<script>", "</script>", "a\x01" "b\x1f", "]]>", "&amp;<b>",
                                          "\xff\xfe bad bytes", "quote\"'"};
  const PlanFile plan = scenes::plan_with_names(names, 120, /*crossing=*/true);
  const ProjectDiagram project = build_project(plan);
  SvgOptions options;
  options.title = "title \x02 <!-- \xc3";
  std::vector<std::string> names_list(names.begin(), names.end());
  for (const std::string& svg : {render_plan_svg(plan, options), render_project_svg(project, names_list),
                                 render_schedule_svg(plan, project, {})}) {
    EXPECT_NO_THROW(svg_to_png(svg));
    EXPECT_EQ(svg.find('\x01'), std::string::npos);
    EXPECT_EQ(svg.find("<!--<script>"), std::string::npos);
  }
}

TEST(Trust, NoPathThroughAWallOfTouchingPieces) {
  // A wall across the map cut into 2..5 pieces that touch (shared edges at random places): the
  // map is split in two, for a point robot as for a disc, whatever the planner.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 12; ++trial) {
    Scenario s;
    s.workspace.bounds = {{0, 0}, {100, 100}};
    const int pieces = 2 + trial % 4;
    std::vector<double> cuts{-10};
    for (int k = 1; k < pieces; ++k) cuts.push_back(110.0 * k / pieces - 5 + 6 * u(rng));
    cuts.push_back(110);
    const double lo = 30 + 30 * u(rng), width = 0.5 + 10 * u(rng);
    for (int k = 0; k < pieces; ++k) s.workspace.obstacles.push_back(RectangleShape{{cuts[k], lo}, {cuts[k + 1], lo + width}});
    Robot r;
    r.name = "r1";
    r.start = {20 + 60 * u(rng), 10};
    r.goal = {20 + 60 * u(rng), 95};
    r.radius = trial % 2 == 0 ? 0.0 : 0.5;
    s.robots.push_back(r);
    validate(s);
    for (const PlannerMethod method : {PlannerMethod::kVisibility, PlannerMethod::kPso}) {
      PlannerOptions options;
      options.method = method;
      options.pso.pso.particles = 20;
      options.pso.pso.iterations = 40;
      options.pso.m_min = 2;
      options.pso.m_max = 6;
      const std::vector<RobotPath> paths = plan_paths(s, options);
      EXPECT_FALSE(has_path(paths[0].status)) << "trial " << trial << " " << to_string(method) << ": a path through the wall";
    }
  }
}

TEST(Trust, BroadPhaseFindsWhatEveryPairFinds) {
  // The R-tree broad phase against checking every pair: the same overlaps and the same closest
  // pair, on random teams of random sizes (point robots included) with crossing, waiting and
  // parked robots.
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 40; ++trial) {
    PlanFile p = plan_in({{0, 0}, {200, 200}});
    const int robots = 2 + trial;
    for (int i = 0; i < robots; ++i) {
      Trajectory t;
      double time = 0;
      const int knots = 1 + static_cast<int>(u(rng) * 4);
      for (int k = 0; k < knots; ++k) {
        t.push_back({time, {200 * u(rng), 200 * u(rng)}});
        time += 5 + 100 * u(rng);
      }
      p.robots.push_back(robot(fmt::format("r{}", i), trial % 5 == 0 ? 0.0 : 3 * u(rng), t));
    }
    VerifyOptions every;
    every.all_pairs = true;
    const VerifyReport fast = verify_plan(p), full = verify_plan(p, every);
    ASSERT_TRUE(fast.closest_pair && full.closest_pair);
    EXPECT_EQ(fast.closest_pair->gap, full.closest_pair->gap) << trial;
    EXPECT_EQ(fast.closest_pair->a, full.closest_pair->a) << trial;
    EXPECT_EQ(fast.closest_pair->b, full.closest_pair->b) << trial;
    EXPECT_EQ(of_kind(fast, ViolationKind::kRobotOverlap).size(), of_kind(full, ViolationKind::kRobotOverlap).size())
        << trial;
    double least = 1e300;
    for (const PairGap& g : full.pair_gaps) least = std::min(least, g.gap);
    EXPECT_EQ(least, full.closest_pair->gap);
  }
}

TEST(ExactValidation, StartsAsCloseAsTheRadiusAreAcceptedAndPlanned) {
  // A start (and in half the cases a goal) at f x radius from a wall: a rotated rectangle's
  // side, a circle, or the boundary. f = 1 exactly and 1.0045 (inside the planners' inflation
  // margin, clear in truth) are accepted and planned, and the plan verifies; 0.999 is refused
  // naming the field.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  int planned = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const double radius = std::vector<double>{0.1, 0.4, 1.0, 2.5, 10.0}[trial % 5];
    const double f = std::vector<double>{1.0, 1.0045, 0.999}[(trial / 5) % 3];
    const int kind = trial % 3;  // 0 rotated rectangle, 1 circle, 2 boundary
    Scenario s;
    s.workspace.bounds = {{0, 0}, {200, 200}};
    Vec2 wall_point, normal;
    if (kind == 0) {
      const double a = u(rng) * M_PI;
      const Vec2 c{100, 100}, e{std::cos(a), std::sin(a)}, n{-std::sin(a), std::cos(a)};
      s.workspace.obstacles.push_back(PolygonShape{{c - e * 30 - n * 5, c + e * 30 - n * 5, c + e * 30 + n * 5, c - e * 30 + n * 5}});
      wall_point = c + n * 5 + e * (20 * u(rng) - 10);
      normal = n;
    } else if (kind == 1) {
      const double a = 2 * M_PI * u(rng);
      s.workspace.obstacles.push_back(CircleShape{{100, 100}, 20});
      normal = {std::cos(a), std::sin(a)};
      wall_point = Vec2{100, 100} + normal * 20;
    } else {
      s.workspace.boundary = Ring{{0, 0}, {200, 0}, {200, 200}, {0, 200}};
      wall_point = {0, 50 + 100 * u(rng)};
      normal = {1, 0};
    }
    Robot r;
    r.name = "r1";
    r.radius = radius;
    r.start = wall_point + normal * (f * radius);
    r.goal = trial % 2 == 0 ? Vec2{180, 180} - Vec2{radius, radius} * 2 : r.start + normal * (40 + radius);
    if (kind == 2) r.goal = {150, 20 + radius * 2};
    s.robots.push_back(r);
    if (f < 1) {
      try {
        validate(s);
        ADD_FAILURE() << "trial " << trial << ": a start overlapping the wall by 0.1% of the radius was accepted";
      } catch (const ScenarioError& e) {
        EXPECT_EQ(e.field(), "robots[0].start") << e.what();
      }
      continue;
    }
    ASSERT_NO_THROW(validate(s)) << "trial " << trial << " f " << f << " radius " << radius;
    PlannerOptions options;
    const std::vector<RobotPath> paths = plan_paths(s, options);
    ASSERT_TRUE(has_path(paths[0].status)) << "trial " << trial << " f " << f << " radius " << radius;
    EXPECT_EQ(paths[0].path.front(), r.start);
    EXPECT_EQ(paths[0].path.back(), r.goal);
    const PlanFile plan = sequential_plan(s, paths);
    const VerifyReport report = verify_plan(plan);
    EXPECT_TRUE(report.ok()) << "trial " << trial << ": " << (report.ok() ? "" : report.violations.front().message);
    ++planned;
  }
  EXPECT_EQ(planned, 40);
}

// A comb of fine teeth (a polygon of thousands of vertices): inflated in tiles and simplified
// outward, it must still block every centre closer than the radius to the comb (never less
// than the exact Minkowski sum) and free every centre farther than the documented excess
// (0.5% for the joins, 0.4% for the simplification) beyond it. The family varies the tooth
// width and gap against the radius, the vertex count (across the tiling threshold) and the
// scale of the map.
TEST(Trust, FineDetailInflatedInTilesIsNeverSmallerAndBarelyLarger) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(0, 1);
  int blocked = 0, free = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const double scale = trial % 3 == 0 ? 1.0 : (trial % 3 == 1 ? 0.01 : 250.0);
    const int teeth = trial < 3 ? 600 : 1400;  // 2,404 and 5,604 vertices: below and above tiling
    const double radius = scale * (0.3 + 1.5 * u(rng));
    const double x0 = 0, x1 = 900 * scale, top = 700 * scale, spine = 680 * scale, tip = 300 * scale;
    const double w = (x1 - x0) / teeth, fill = 0.3 + 0.5 * u(rng);
    Ring comb{{x0, top}, {x1, top}};
    for (int k = teeth - 1; k >= 0; --k) {
      const double a = x0 + k * w, b = a + w;
      comb.insert(comb.end(), {{b, spine}, {b, tip}, {a + (1 - fill) * w, tip}, {a + (1 - fill) * w, spine}});
    }
    Workspace ws;
    ws.bounds = {{-50 * scale, -50 * scale}, {950 * scale, 1000 * scale}};
    ws.obstacles.push_back(PolygonShape{comb});
    const Environment env(ws, radius);
    const double excess = (0.005 + 0.004) * radius + 1e-6 * scale;
    // Points near the comb's outline, where the inflation is decided: below the tips, beside
    // the end teeth, in the gaps' mouths.
    for (int k = 0; k < 1500; ++k) {
      Vec2 p;
      switch (k % 3) {
        case 0: p = {x0 + (x1 - x0) * u(rng), tip - 2 * radius * u(rng) - 0.2 * radius}; break;
        case 1: p = {u(rng) < 0.5 ? x0 - 2 * radius * u(rng) : x1 + 2 * radius * u(rng), tip + (top - tip) * u(rng)}; break;
        default: p = {x0 + (x1 - x0) * u(rng), top + 2 * radius * u(rng)}; break;
      }
      const double d = signed_distance(p, comb);
      if (d < radius) {
        ++blocked;
        EXPECT_FALSE(env.point_free(p)) << "trial " << trial << " at distance " << d / radius << " r";
      } else if (d > radius + excess) {
        ++free;
        EXPECT_TRUE(env.point_free(p)) << "trial " << trial << " at distance " << d / radius << " r";
      }
    }
  }
  EXPECT_GT(blocked, 1500);
  EXPECT_GT(free, 1500);
}

// Early exit of segment_free (settled cell by cell) against the full sweep: in a field of
// overlapping slivers, a segment is free exactly when nothing of it is blocked.
TEST(Trust, SegmentFreeAgreesWithTheFullSweepAmongSlivers) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  for (const double radius : {0.0, 0.05, 0.4}) {
    Workspace ws;
    ws.bounds = {{0, 0}, {200, 200}};
    for (int k = 0; k < 300; ++k) {
      const Vec2 c{20 + 160 * u(rng), 20 + 160 * u(rng)};
      const double a = std::numbers::pi * u(rng), len = 5 + 30 * u(rng), wid = 0.1 + 0.5 * u(rng);
      const Vec2 d{std::cos(a) * len / 2, std::sin(a) * len / 2}, nrm{-std::sin(a) * wid / 2, std::cos(a) * wid / 2};
      ws.obstacles.push_back(PolygonShape{{c - d, c + d + nrm, c + d - nrm}});
    }
    const Environment env(ws, radius);
    int free = 0, blocked = 0;
    // Random segments, and segments between corners (which graze the obstacles they leave).
    const auto& corners = env.corners();
    for (int k = 0; k < 3000; ++k) {
      Vec2 a, b;
      if (k % 2 == 0 || corners.size() < 2) {
        a = {200 * u(rng), 200 * u(rng)};
        b = a + Vec2{40 * (u(rng) - 0.5), 40 * (u(rng) - 0.5)};
      } else {
        a = corners[rng() % corners.size()].point;
        b = corners[rng() % corners.size()].point;
      }
      const bool is_free = env.segment_free(a, b);
      EXPECT_EQ(is_free, env.blocked_length(a, b) == 0.0) << "radius " << radius << " segment " << k;
      (is_free ? free : blocked)++;
    }
    EXPECT_GT(free, 300);
    EXPECT_GT(blocked, 300);
  }
}

// Groups of many touching parts: without point robots the verifier checks the parts alone
// (no union of a thousand slivers); with one, the group is united. Either way a robot through
// the wall fails, and a point robot along the seam between two parts fails.
TEST(Trust, LargeTouchingGroupsStillFailEveryCrossing) {
  for (const int parts : {10, 100, 400}) {
    PlanFile p = plan_in({{0, 0}, {100, 100}});
    // A wall x in [40, 60] made of `parts` strips stacked along y, each touching the next.
    for (int k = 0; k < parts; ++k) {
      const double y0 = 100.0 * k / parts, y1 = 100.0 * (k + 1) / parts;
      p.workspace.obstacles.push_back(RectangleShape{{40, y0}, {60, y1}});
    }
    {
      PlanFile disc = p;
      disc.robots.push_back(robot("r1", 0.5, {{0, {10, 50.3}}, {80, {90, 50.3}}}));
      const VerifyReport r = verify_plan(disc);
      EXPECT_FALSE(r.ok()) << parts;
      EXPECT_GE(deepest(r, ViolationKind::kObstacle), 0.5 - 1e-9) << parts;
    }
    {
      // Exactly along the seam y = 50 (a part's top edge and the next one's bottom edge).
      PlanFile point = p;
      const double seam = 100.0 * (parts / 2) / parts;
      point.robots.push_back(robot("r1", 0, {{0, {10, seam}}, {80, {90, seam}}}));
      EXPECT_FALSE(verify_plan(point).ok()) << parts;
    }
  }
}

TEST(Trust, ClearanceAmongThousandsOfWallPartsMatchesEveryPartChecked) {
  // Maze-like walls of hundreds to thousands of unit parts (touching rows and columns, more than
  // are united), robots of radius 0-0.5 on long random walks between and into them: the smallest
  // clearance is the one found by checking every segment against every part with the test's own
  // segment-rectangle distance, and overlaps are reported exactly when it is negative.
  auto segment_distance = [](Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
    auto point_segment = [](Vec2 p, Vec2 q, Vec2 r) {
      const Vec2 qr = r - q;
      const double l2 = dot(qr, qr);
      const double s = l2 > 0 ? std::clamp(dot(p - q, qr) / l2, 0.0, 1.0) : 0.0;
      return distance(p, q + qr * s);
    };
    auto side = [](Vec2 o, Vec2 p, Vec2 q) { return cross(p - o, q - o); };
    if (side(a, b, c) * side(a, b, d) < 0 && side(c, d, a) * side(c, d, b) < 0) return 0.0;
    return std::min({point_segment(a, c, d), point_segment(b, c, d), point_segment(c, a, b), point_segment(d, a, b)});
  };
  std::mt19937_64 rng(33);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 12; ++trial) {
    PlanFile p = plan_in({{0, 0}, {64, 64}});
    std::vector<std::pair<Vec2, Vec2>> parts;
    const int walls = 20 + 30 * trial;
    for (int w = 0; w < walls; ++w) {
      const int x = static_cast<int>(u(rng) * 60), y = static_cast<int>(u(rng) * 60);
      const bool along_x = u(rng) < 0.5;
      const int length = 4 + static_cast<int>(u(rng) * 12);
      for (int k = 0; k < length; ++k) {
        const Vec2 lo{double(x + (along_x ? k : 0)), double(y + (along_x ? 0 : k))};
        if (lo.x > 63 || lo.y > 63) break;
        parts.push_back({lo, lo + Vec2{1, 1}});
        p.workspace.obstacles.push_back(RectangleShape{lo, lo + Vec2{1, 1}});
      }
    }
    // The clearance of one segment by the test's own distance, and random walks of clear
    // segments (rejection-sampled); every third trial ends each walk with an unchecked one.
    auto clearance = [&](Vec2 a, Vec2 b, double radius) {
      double d = 1e300;
      for (const auto& [lo, hi] : parts) {
        const Vec2 c[4] = {lo, {hi.x, lo.y}, hi, {lo.x, hi.y}};
        if (a.x >= lo.x && a.x <= hi.x && a.y >= lo.y && a.y <= hi.y) d = 0;
        for (int e = 0; e < 4; ++e) d = std::min(d, segment_distance(a, b, c[e], c[(e + 1) % 4]));
      }
      return d - radius;
    };
    double least = 1e300;
    for (int i = 0; i < 3; ++i) {
      const double radius = (i + trial % 2) * 0.25;
      Vec2 at{64 * u(rng), 64 * u(rng)};
      for (int tries = 0; tries < 100 && clearance(at, at, radius) <= 0.01; ++tries) at = {64 * u(rng), 64 * u(rng)};
      Trajectory t{{0, at}};
      for (int k = 0; k < 60; ++k) {
        const bool last_unchecked = trial % 3 == 2 && k == 59;
        for (int tries = 0; tries < 50; ++tries) {
          const Vec2 next{std::clamp(at.x + 12 * (u(rng) - 0.5), 0.0, 64.0), std::clamp(at.y + 12 * (u(rng) - 0.5), 0.0, 64.0)};
          if (last_unchecked || clearance(at, next, radius) > 0.01) {
            t.push_back({t.back().t + 20, next});
            at = next;
            break;
          }
        }
      }
      for (std::size_t k = 0; k < t.size(); ++k) {
        least = std::min(least, clearance(t[k == 0 ? 0 : k - 1].p, t[k].p, radius));
      }
      p.robots.push_back(robot(fmt::format("r{}", i), radius, t));
    }
    const VerifyReport r = verify_plan(p);
    ASSERT_GT(p.workspace.obstacles.size(), 64u) << trial;
    if (least > 1e-9) {
      EXPECT_NEAR(r.min_obstacle_clearance, least, 1e-9) << trial;
      EXPECT_TRUE(of_kind(r, ViolationKind::kObstacle).empty()) << trial;
    } else {
      EXPECT_LE(r.min_obstacle_clearance, least + 1e-9) << trial;
      EXPECT_FALSE(of_kind(r, ViolationKind::kObstacle).empty()) << trial;
    }
  }
}

// The shared visibility lists leave out a segment that runs along an edge through a corner
// (it is the two shorter graph edges joined), so that a row of equal obstacles, whose inflated
// bottoms are collinear, is a chain and not a complete graph. Pinned against the definition: a
// pair is listed exactly when the segment is free, tangent at both ends and holds no other
// corner strictly inside; and every free tangent pair left out holds a corner inside. Rows of
// squares at several spacings and radii, with random squares around them.
TEST(Trust, VisibilityListsSkipOnlySegmentsThroughACorner) {
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> u(0, 1);
  int listed = 0, through = 0;
  for (int trial = 0; trial < 4; ++trial) {
    Workspace ws;
    ws.bounds = {{0, 0}, {200, 100}};
    const double spacing = 3 + 2 * trial, radius = 0.3 + 0.2 * trial;
    for (double x = 20; x + 1 < 180; x += spacing) ws.obstacles.push_back(RectangleShape{{x, 40}, {x + 1.5, 41.5}});
    for (int k = 0; k < 10; ++k) {
      const Vec2 c{10 + 180 * u(rng), 10 + 80 * u(rng)};
      if (std::abs(c.y - 40.75) < 6) continue;
      ws.obstacles.push_back(RectangleShape{c, c + Vec2{2, 2}});
    }
    const Environment env(ws, radius);
    const auto& corners = env.corners();
    const double tol = 1e-7;
    auto holds_a_corner = [&](Vec2 a, Vec2 b) {
      const Vec2 d = b - a;
      const double len = std::sqrt(dot(d, d));
      for (const Corner& c : corners) {
        const double t = dot(c.point - a, d) / (len * len);
        if (t > 1e-9 && t < 1 - 1e-9 && std::abs(cross(d, c.point - a)) / len <= tol) return true;
      }
      return false;
    };
    for (int sample = 0; sample < 300; ++sample) {
      const std::size_t k = rng() % corners.size();
      const auto& list = env.corner_neighbours(k);
      for (std::size_t j = 0; j < corners.size(); ++j) {
        if (j == k || !env.tangent_at(corners[k].point, corners[j]) || !env.tangent_at(corners[j].point, corners[k])) continue;
        if (!env.segment_free(corners[k].point, corners[j].point)) {
          EXPECT_FALSE(std::binary_search(list.begin(), list.end(), j));
          continue;
        }
        const bool in_list = std::binary_search(list.begin(), list.end(), static_cast<std::uint32_t>(j));
        const bool inside = holds_a_corner(corners[k].point, corners[j].point);
        if (in_list) {
          ++listed;
          EXPECT_FALSE(inside) << "trial " << trial << ": a listed segment holds a corner";
        } else {
          ++through;
          EXPECT_TRUE(inside) << "trial " << trial << ": a free tangent pair left out holds no corner";
        }
      }
    }
  }
  EXPECT_GT(listed, 1000);
  EXPECT_GT(through, 100);
}

/// Samples `samples` corners of env and checks each one's visibility list, pair by pair,
/// against the definition (corner_pair_listed); adds to `pairs` the corners checked and to
/// `listed` the entries expected.
void expect_lists_match_definition(const Environment& env, std::mt19937_64& rng, int samples, const std::string& what,
                                   std::size_t& pairs, std::size_t& listed) {
  const std::size_t n = env.corners().size();
  ASSERT_GT(n, 10u) << what;
  for (int sample = 0; sample < samples; ++sample) {
    const std::size_t k = rng() % n;
    const auto& list = env.corner_neighbours(k);
    std::vector<std::uint32_t> expected;
    for (std::size_t j = 0; j < n; ++j) {
      if (env.corner_pair_listed(k, j)) expected.push_back(static_cast<std::uint32_t>(j));
    }
    ++pairs;
    listed += expected.size();
    ASSERT_EQ(list, expected) << what << " corner " << k;
  }
}

TEST(Trust, VisibilityFloodListsWhatScanningEveryCornerLists) {
  // Where solid cells hide most of the map, each corner's list comes from a flood that skips
  // hidden cells: it must list exactly the pairs the definition does, on every map family, robot
  // size and map scale.
  std::mt19937_64 rng(7);
  std::size_t pairs = 0, listed = 0;
  for (const auto family : {scenes::MapFamily::kMaze, scenes::MapFamily::kRoom, scenes::MapFamily::kWarehouse,
                            scenes::MapFamily::kRandom}) {
    for (const double radius : {0.0, 0.25, 0.45}) {
      for (const double scale : {1.0, 37.0}) {
        scenes::MapfParams p;
        p.robots = 2;
        p.maze_loops = family == scenes::MapFamily::kMaze ? 0.1 : 0.0;
        Scenario s = scenes::mapf_scene(family, p);
        Workspace ws = s.workspace;
        auto scaled = [&](Vec2 q) { return Vec2{q.x * scale, q.y * scale}; };
        ws.bounds = {scaled(ws.bounds.min), scaled(ws.bounds.max)};
        for (Shape& shape : ws.obstacles) {
          if (auto* r = std::get_if<RectangleShape>(&shape)) *r = RectangleShape{scaled(r->min), scaled(r->max)};
          if (auto* poly = std::get_if<PolygonShape>(&shape)) {
            for (Vec2& q : poly->points) q = scaled(q);
          }
        }
        const Environment env(ws, radius * scale);
        expect_lists_match_definition(env, rng, 40,
                                      fmt::format("{} radius {} scale {}", scenes::to_string(family), radius, scale),
                                      pairs, listed);
      }
    }
  }
  EXPECT_GT(listed, pairs);  // lists are not empty on the whole
}

TEST(Trust, VisibilityFloodListsWhatScanningListsAtAnyAngle) {
  // The flood leaves out the directions in which a segment cannot be tangent at the corner it
  // leaves (the corner's edges' double wedge): on maps of large rotated polygons (solid cells,
  // so the flood is used) with corners at every angle, acute and obtuse, convex and not, for
  // every robot size, the lists are still exactly the definition's.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  std::size_t pairs = 0, listed = 0;
  for (int trial = 0; trial < 6; ++trial) {
    Workspace ws;
    ws.bounds = {{0, 0}, {200, 200}};
    for (int k = 0; k < 14; ++k) {
      const Vec2 c{20 + 160 * u(rng), 20 + 160 * u(rng)};
      const double turn = 2 * std::numbers::pi * u(rng), size = 8 + 14 * u(rng);
      const int sides = 3 + static_cast<int>(rng() % 6);
      Ring ring;
      for (int q = 0; q < sides; ++q) {
        // Every other vertex pulled in on some polygons: reflex corners too.
        const double r = (trial % 2 == 1 && q % 2 == 1) ? size * (0.35 + 0.3 * u(rng)) : size * (0.8 + 0.2 * u(rng));
        const double a = turn + 2 * std::numbers::pi * q / sides;
        ring.push_back({c.x + r * std::cos(a), c.y + r * std::sin(a)});
      }
      ws.obstacles.push_back(PolygonShape{ring});
    }
    for (const double radius : {0.0, 0.3, 1.7}) {
      const Environment env(ws, radius);
      expect_lists_match_definition(env, rng, 40, fmt::format("trial {} radius {}", trial, radius), pairs, listed);
    }
  }
  EXPECT_GT(listed, pairs);
}

}  // namespace
}  // namespace cpsm
