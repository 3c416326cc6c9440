// Map import (ROS map_server, MovingAI) and the exports (CSV, libMultiRobotPlanning YAML), on
// maps made here: images with known rooms, holes, offsets, negation and alpha; random grids of
// every size, resolution and tolerance; small MovingAI maps with their .scen agents.
#include "cli_support.hpp"

#include <cpsm/io/export.hpp>
#include <cpsm/scenario/map_import.hpp>
#include <cpsm/solve.hpp>
#include <cpsm/verify/verify.hpp>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <png.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <functional>
#include <queue>
#include <numbers>
#include <random>

namespace cpsm {
namespace {

using testing_support::read;
using testing_support::temp;
namespace fs = std::filesystem;

/// An image as map_server sees it: row 0 at the top, 0 black (occupied) .. 255 white (free).
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> grey;
  std::uint8_t& at(int x, int y) { return grey[static_cast<std::size_t>(y) * width + x]; }
};

void write_pgm(const fs::path& path, const Image& img, bool plain = false) {
  std::ofstream out(path, std::ios::binary);
  out << (plain ? "P2" : "P5") << "\n# made by cpsm's tests\n" << img.width << " " << img.height << "\n255\n";
  if (plain) {
    for (std::size_t i = 0; i < img.grey.size(); ++i) out << int(img.grey[i]) << ((i + 1) % 16 ? " " : "\n");
  } else {
    out.write(reinterpret_cast<const char*>(img.grey.data()), static_cast<std::streamsize>(img.grey.size()));
  }
}

void write_png(const fs::path& path, const Image& img, const std::vector<std::uint8_t>* alpha = nullptr) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(img.width);
  image.height = static_cast<png_uint_32>(img.height);
  image.format = PNG_FORMAT_RGBA;
  std::vector<std::uint8_t> rgba(img.grey.size() * 4);
  for (std::size_t i = 0; i < img.grey.size(); ++i) {
    rgba[4 * i] = rgba[4 * i + 1] = rgba[4 * i + 2] = img.grey[i];
    rgba[4 * i + 3] = alpha ? (*alpha)[i] : 255;
  }
  ASSERT_TRUE(png_image_write_to_file(&image, path.string().c_str(), 0, rgba.data(), 0, nullptr)) << image.message;
}

void write_ros_yaml(const fs::path& path, const std::string& image, double resolution, Vec2 origin, double yaw = 0,
                    const std::string& extra = "") {
  std::ofstream(path) << fmt::format("image: {}\nresolution: {}\norigin: [{}, {}, {}]\nnegate: 0\n"
                                     "occupied_thresh: 0.65\nfree_thresh: 0.196\n{}",
                                     image, resolution, origin.x, origin.y, yaw, extra);
}

/// Two rooms inside a wall two cells thick (the rooms are a hole of the wall), a dividing wall
/// with a door, a pillar inside the left room, and a patch of unknown cells (grey 205) in the
/// right room's corner.
Image two_rooms() {
  Image img{60, 40, std::vector<std::uint8_t>(60 * 40, 254)};
  for (int y = 0; y < 40; ++y) {
    for (int x = 0; x < 60; ++x) {
      const bool wall = x < 2 || x >= 58 || y < 2 || y >= 38;
      const bool divider = (x == 30 || x == 31) && !(y >= 17 && y < 23);
      const bool pillar = x >= 10 && x < 14 && y >= 10 && y < 14;
      if (wall || divider || pillar) img.at(x, y) = 0;
      if (x >= 50 && x < 56 && y >= 30 && y < 36) img.at(x, y) = 205;
    }
  }
  return img;
}

/// True where some obstacle holds the point.
bool covered(const std::vector<Shape>& shapes, Vec2 p) {
  for (const Shape& s : shapes) {
    if (const auto* r = std::get_if<RectangleShape>(&s)) {
      if (p.x >= r->min.x && p.x <= r->max.x && p.y >= r->min.y && p.y <= r->max.y) return true;
    } else if (const auto* poly = std::get_if<PolygonShape>(&s)) {
      if (locate(p, poly->points, 1e-9) != Side::kOutside) return true;
    }
  }
  return false;
}

bool blocks(Cell c, UnknownCells unknown) {
  return c == Cell::kOccupied || (c == Cell::kUnknown && unknown == UnknownCells::kObstacle);
}

/// The round trip the documentation states: every blocked cell's centre and (just inside) its
/// corners covered; a free cell covered only within `tolerance` (per axis) of a blocked cell.
void expect_round_trip(const OccupancyGrid& grid, const MapImportOptions& options, const std::string& what) {
  const std::vector<Shape> shapes = trace_obstacles(grid, options);
  const int reach = static_cast<int>(std::floor(options.tolerance / grid.resolution + 1e-9));
  for (int r = 0; r < grid.height; ++r) {
    for (int c = 0; c < grid.width; ++c) {
      const bool blocked = blocks(grid.at(c, r), options.unknown);
      const Vec2 centre = grid.cell_centre(c, r);
      if (blocked) {
        ASSERT_TRUE(covered(shapes, centre)) << what << ": blocked cell " << c << "," << r << " not covered";
        for (const auto& [du, dv] : {std::pair{0.01, 0.01}, {0.99, 0.01}, {0.01, 0.99}, {0.99, 0.99}}) {
          ASSERT_TRUE(covered(shapes, grid.to_world(c + du, r + dv))) << what << ": corner of " << c << "," << r;
        }
        continue;
      }
      if (!covered(shapes, centre)) continue;
      bool near = false;
      for (int dr = -reach; dr <= reach && !near; ++dr) {
        for (int dc = -reach; dc <= reach && !near; ++dc) {
          const int rr = r + dr, cc = c + dc;
          near = rr >= 0 && cc >= 0 && rr < grid.height && cc < grid.width && blocks(grid.at(cc, rr), options.unknown);
        }
      }
      ASSERT_TRUE(near) << what << ": free cell " << c << "," << r << " covered beyond the tolerance "
                        << options.tolerance;
    }
  }
}

TEST(Maps, RosPgmWithHolesAndAnOffsetOriginRoundTrips) {
  const fs::path yaml = temp("rooms.yaml"), pgm = temp("rooms.pgm");
  write_pgm(pgm, two_rooms());
  write_ros_yaml(yaml, "rooms.pgm", 0.05, {-1.5, 2.25});
  const OccupancyGrid grid = load_ros_map(yaml.string());
  ASSERT_EQ(grid.width, 60);
  ASSERT_EQ(grid.height, 40);
  // Image row 0 is the top: the pillar (image rows 10..13) lies in grid rows 26..29.
  EXPECT_EQ(grid.at(11, 27), Cell::kOccupied);
  EXPECT_EQ(grid.at(11, 12), Cell::kFree);
  EXPECT_EQ(grid.at(52, 6), Cell::kUnknown);
  const Vec2 first = grid.cell_centre(0, 0);
  EXPECT_NEAR(first.x, -1.5 + 0.025, 1e-12);
  EXPECT_NEAR(first.y, 2.25 + 0.025, 1e-12);
  for (const UnknownCells unknown : {UnknownCells::kObstacle, UnknownCells::kFree}) {
    for (const double tolerance : {0.0, 0.05, 0.12, 0.3}) {
      expect_round_trip(grid, {.unknown = unknown, .tolerance = tolerance},
                        fmt::format("rooms unknown={} tol={}", int(unknown), tolerance));
    }
  }
  // The rooms are holes of the wall: their middle is free.
  const std::vector<Shape> shapes = trace_obstacles(grid);
  EXPECT_FALSE(covered(shapes, grid.cell_centre(20, 20)));
  EXPECT_FALSE(covered(shapes, grid.cell_centre(45, 20)));
  EXPECT_TRUE(covered(shapes, grid.cell_centre(53, 6)));  // unknown: an obstacle by default
  EXPECT_FALSE(covered(trace_obstacles(grid, {.unknown = UnknownCells::kFree}), grid.cell_centre(53, 6)));
}

TEST(Maps, NegatedPlainPgmAndPngWithAlphaReadAsTheSameGrid) {
  const Image img = two_rooms();
  write_pgm(temp("a.pgm"), img);
  write_ros_yaml(temp("a.yaml"), "a.pgm", 0.1, {0, 0});
  Image inverted = img;
  for (auto& v : inverted.grey) v = static_cast<std::uint8_t>(255 - v);
  write_pgm(temp("b.pgm"), inverted, /*plain=*/true);
  std::ofstream(temp("b.yaml")) << "image: b.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 1\n"
                                   "occupied_thresh: 0.65\nfree_thresh: 0.196\n";
  write_png(temp("c.png"), img);
  write_ros_yaml(temp("c.yaml"), "c.png", 0.1, {0, 0});
  const OccupancyGrid a = load_ros_map(temp("a.yaml").string());
  EXPECT_EQ(load_ros_map(temp("b.yaml").string()).cells, a.cells);
  EXPECT_EQ(load_ros_map(temp("c.yaml").string()).cells, a.cells);
  // Scale mode: a transparent pixel is unknown; trinary ignores alpha.
  std::vector<std::uint8_t> alpha(img.grey.size(), 255);
  alpha[static_cast<std::size_t>(20) * 60 + 20] = 0;  // image (20, 20): free and transparent
  write_png(temp("d.png"), img, &alpha);
  write_ros_yaml(temp("d.yaml"), "d.png", 0.1, {0, 0}, 0, "mode: scale\n");
  write_ros_yaml(temp("e.yaml"), "d.png", 0.1, {0, 0}, 0, "mode: trinary\n");
  EXPECT_EQ(load_ros_map(temp("d.yaml").string()).at(20, 19), Cell::kUnknown);
  EXPECT_EQ(load_ros_map(temp("e.yaml").string()).at(20, 19), Cell::kFree);
  // Raw mode: the pixel is the occupancy value (0 free, 100 occupied, 255 unknown).
  Image raw{3, 1, {0, 100, 255}};
  write_pgm(temp("raw.pgm"), raw);
  write_ros_yaml(temp("raw.yaml"), "raw.pgm", 1, {0, 0}, 0, "mode: raw\n");
  const OccupancyGrid r = load_ros_map(temp("raw.yaml").string());
  EXPECT_EQ(r.cells, (std::vector<Cell>{Cell::kFree, Cell::kOccupied, Cell::kUnknown}));
}

TEST(Maps, TracingRoundTripsOnRandomGridsOfEverySizeResolutionAndTolerance) {
  std::mt19937_64 rng(20261217);
  for (int trial = 0; trial < 60; ++trial) {
    OccupancyGrid grid;
    grid.width = 1 + static_cast<int>(rng() % 40);
    grid.height = 1 + static_cast<int>(rng() % 40);
    grid.resolution = std::array{0.05, 1.0, 37.5}[trial % 3];
    grid.origin = {std::uniform_real_distribution<double>(-100, 100)(rng), std::uniform_real_distribution<double>(-100, 100)(rng)};
    grid.yaw = trial % 5 == 4 ? std::uniform_real_distribution<double>(-3, 3)(rng) : 0.0;
    const double density = std::uniform_real_distribution<double>(0, 1)(rng);
    for (int i = 0; i < grid.width * grid.height; ++i) {
      const double u = std::uniform_real_distribution<double>(0, 1)(rng);
      grid.cells.push_back(u < density * 0.8 ? Cell::kOccupied : u < density ? Cell::kUnknown : Cell::kFree);
    }
    const double tolerance = grid.resolution * std::array{0.0, 0.5, 1.0, 2.7}[trial % 4];
    for (const UnknownCells unknown : {UnknownCells::kObstacle, UnknownCells::kFree}) {
      expect_round_trip(grid, {.unknown = unknown, .tolerance = tolerance},
                        fmt::format("trial {} ({}x{}, res {}, yaw {}, tol {})", trial, grid.width, grid.height,
                                    grid.resolution, grid.yaw, tolerance));
    }
  }
}

TEST(Maps, ARotatedMapPutsItsCellsWhereTheYawSays) {
  const fs::path yaml = temp("rot.yaml");
  write_pgm(temp("rot.pgm"), two_rooms());
  write_ros_yaml(yaml, "rot.pgm", 0.5, {10, -4}, std::numbers::pi / 2);
  const OccupancyGrid grid = load_ros_map(yaml.string());
  const Vec2 c = grid.cell_centre(3, 1);  // grid (1.75, 0.75) m, turned a quarter to the left
  EXPECT_NEAR(c.x, 10 - 0.75, 1e-9);
  EXPECT_NEAR(c.y, -4 + 1.75, 1e-9);
  expect_round_trip(grid, {}, "rotated");
}

TEST(Maps, AScenarioOnARosMapSolvesThroughTheDoor) {
  write_pgm(temp("door.pgm"), two_rooms());
  write_ros_yaml(temp("door.yaml"), "door.pgm", 0.05, {-1.5, 2.25});
  // Two robots of radius 0.1 m swap rooms through the door 0.3 m wide; the map's outline is the
  // boundary, its extent the bounds.
  const std::string text =
      "map: door.yaml\nrobots:\n"
      "  - {name: left, start: [-0.5, 3.0], goal: [0.8, 3.0], radius: 0.1}\n"
      "  - {name: right, start: [0.8, 3.6], goal: [-0.5, 3.6], radius: 0.1}\n"
      "planner: {time_limit: 30}\n";
  std::ofstream(temp("door_scenario.yaml")) << text;
  const Scenario s = load_scenario(temp("door_scenario.yaml").string());
  EXPECT_NEAR(s.workspace.bounds.min.x, -1.5, 1e-12);
  EXPECT_NEAR(s.workspace.bounds.max.y, 2.25 + 2.0, 1e-12);
  ASSERT_TRUE(s.workspace.boundary.has_value());
  const SolveResult r = solve(s);
  ASSERT_EQ(r.status, SolveStatus::kSolved) << r.message;
  EXPECT_TRUE(verify_plan(*r.plan).ok());
  // A start inside the wall is refused, naming the robot.
  std::string bad = text;
  bad.replace(bad.find("[-0.5, 3.0]"), 11, "[-1.45, 3.0]");
  std::ofstream(temp("door_bad.yaml")) << bad;
  try {
    load_scenario(temp("door_bad.yaml").string());
    FAIL() << "a start in the wall was accepted";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.field(), "robots[0].start") << e.what();
  }
}

TEST(Maps, RosMapErrorsNameTheFileAndTheField) {
  write_pgm(temp("ok.pgm"), two_rooms());
  auto error_of = [](const std::string& yaml_text) -> std::pair<std::string, std::string> {
    const fs::path p = temp("err.yaml");
    std::ofstream(p) << yaml_text;
    try {
      load_ros_map(p.string());
    } catch (const ScenarioError& e) {
      return {e.field(), e.what()};
    }
    return {"", "(accepted)"};
  };
  EXPECT_EQ(error_of("image: ok.pgm\norigin: [0, 0, 0]\n").first, "resolution");
  EXPECT_EQ(error_of("image: ok.pgm\nresolution: 0\norigin: [0, 0, 0]\n").first, "resolution");
  EXPECT_EQ(error_of("image: ok.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 2\n").first, "negate");
  EXPECT_EQ(error_of("image: ok.pgm\nresolution: 0.1\norigin: [0, 0, 0]\noccupied_thresh: 1.5\n").first, "occupied_thresh");
  EXPECT_EQ(error_of("image: ok.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nfree_thresh: 0.9\n").first, "free_thresh");
  EXPECT_EQ(error_of("image: ok.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nmode: fancy\n").first, "mode");
  EXPECT_EQ(error_of("image: ok.pgm\nresolution: 0.1\norigin: [0, 0, 0]\ncolour: red\n").first, "colour");
  EXPECT_EQ(error_of("image: none.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n").first, "image");
  // Fields of the wrong kind are bad input, never an internal error.
  EXPECT_EQ(error_of("image: [a, b]\nresolution: 0.1\norigin: [0, 0, 0]\n").first, "image");
  EXPECT_EQ(error_of("image: ok.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nmode: {a: 1}\n").first, "mode");
  EXPECT_EQ(error_of("? [1]\n: 2\nimage: ok.pgm\n").first, "(a key)");
  EXPECT_EQ(error_of("image: ok.pgm\nresolution: [1]\norigin: [0, 0, 0]\n").first, "resolution");
  EXPECT_EQ(error_of("image: ok.pgm\nresolution: 0.1\norigin: [0, 0, 0\n").first, "");  // YAML syntax
  EXPECT_EQ(error_of("image: ok.bmp\nresolution: 0.1\norigin: [0, 0, 0]\n").first, "image");
  std::ofstream(temp("short.pgm"), std::ios::binary) << "P5\n10 10\n255\n" << std::string(20, 'x');
  EXPECT_EQ(error_of("image: short.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n").first, "image");
  // A ROS map given where a scenario belongs says what it is.
  std::ofstream(temp("as_scenario.yaml")) << "image: ok.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n";
  try {
    load_scenario(temp("as_scenario.yaml").string());
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("ROS map_server map"), std::string::npos) << e.what();
  }
}

/// A small MovingAI map: a wall with one gap, trees and water; and agents on it.
void write_movingai(const fs::path& map, const fs::path& scen, const std::string& map_name) {
  std::ofstream(map) << "type octile\nheight 6\nwidth 8\nmap\n"
                        "........\n"
                        ".@@@.@@.\n"
                        "....T...\n"
                        ".W......\n"
                        "..GS..O.\n"
                        "........\n";
  std::ofstream(scen) << "version 1\n"
                         "0\t" << map_name << "\t8\t6\t0\t0\t7\t5\t8.24264069\n"
                         "0\t" << map_name << "\t8\t6\t7\t0\t0\t5\t8.24264069\n"
                         "0\t" << map_name << "\t8\t6\t0\t5\t7\t0\t8.24264069\n"
                         "0\t" << map_name << "\t8\t6\t3\t2\t3\t4\t2.82842712\n";
}

/// The MovingAI benchmark's optimal length: Dijkstra over 8-connected free cells, a diagonal
/// move only where both cells beside it are free (no corner cutting), in cells.
double octile_distance(const OccupancyGrid& grid, const ScenAgent& a) {
  auto free = [&](int x, int y) {  // x, y counted from the top, as the .scen does
    return x >= 0 && y >= 0 && x < grid.width && y < grid.height && grid.at(x, grid.height - 1 - y) == Cell::kFree;
  };
  std::vector<double> dist(static_cast<std::size_t>(grid.width) * grid.height, 1e18);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  dist[static_cast<std::size_t>(a.start_y) * grid.width + a.start_x] = 0;
  open.push({0.0, a.start_y * grid.width + a.start_x});
  while (!open.empty()) {
    const auto [d, v] = open.top();
    open.pop();
    if (d > dist[static_cast<std::size_t>(v)]) continue;
    const int x = v % grid.width, y = v / grid.width;
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        if ((dx == 0 && dy == 0) || !free(x + dx, y + dy)) continue;
        if (dx != 0 && dy != 0 && (!free(x + dx, y) || !free(x, y + dy))) continue;
        const double nd = d + (dx != 0 && dy != 0 ? std::numbers::sqrt2 : 1.0);
        const int w = (y + dy) * grid.width + x + dx;
        if (nd < dist[static_cast<std::size_t>(w)]) {
          dist[static_cast<std::size_t>(w)] = nd;
          open.push({nd, w});
        }
      }
    }
  }
  return dist[static_cast<std::size_t>(a.goal_y) * grid.width + a.goal_x];
}

TEST(Maps, MovingAiMapAndScenAgentsAtCellCentres) {
  write_movingai(temp("tiny.map"), temp("tiny.scen"), "tiny.map");
  const OccupancyGrid grid = load_movingai_map(temp("tiny.map").string(), 2.0);
  EXPECT_EQ(grid.at(1, 4), Cell::kOccupied);  // file row 1 ('@') is grid row 4
  EXPECT_EQ(grid.at(4, 3), Cell::kOccupied);  // 'T'
  EXPECT_EQ(grid.at(1, 2), Cell::kOccupied);  // 'W'
  EXPECT_EQ(grid.at(2, 1), Cell::kFree);      // 'G'
  expect_round_trip(grid, {}, "tiny");
  for (const double cell : {1.0, 2.0}) {
    const Scenario s = scenario_from_scen(temp("tiny.scen").string(), {.agents = 3, .radius = 0.0, .cell_size = cell});
    ASSERT_EQ(s.robots.size(), 3u);
    EXPECT_NEAR(s.robots[0].start.x, 0.5 * cell, 1e-12);  // cell (0, 0) is the top-left one
    EXPECT_NEAR(s.robots[0].start.y, 5.5 * cell, 1e-12);
    EXPECT_NEAR(s.robots[0].max_speed, cell, 1e-12);
    const SolveResult r = solve(s);
    ASSERT_EQ(r.status, SolveStatus::kSolved) << r.message;
    EXPECT_TRUE(verify_plan(*r.plan).ok());
    // Any-angle paths are never longer than the benchmark's optimum (octile moves, no corner
    // cutting) and never shorter than the straight line.
    const std::vector<ScenAgent> agents = load_movingai_scen(temp("tiny.scen").string());
    for (std::size_t i = 0; i < s.robots.size(); ++i) {
      const double octile = octile_distance(grid, agents[i]) * cell;
      EXPECT_LE(r.paths[i].length, octile + 1e-6) << s.robots[i].name;
      EXPECT_GE(r.paths[i].length, distance(s.robots[i].start, s.robots[i].goal) - 1e-9);
    }
  }
  // Robots of radius 0.4 cell (the default), all four agents.
  const Scenario s = scenario_from_scen(temp("tiny.scen").string());
  ASSERT_EQ(s.robots.size(), 4u);
  EXPECT_DOUBLE_EQ(s.robots[3].radius, 0.4);
  const SolveResult r = solve(s);
  ASSERT_EQ(r.status, SolveStatus::kSolved) << r.message;
  EXPECT_TRUE(verify_plan(*r.plan).ok());
}

TEST(Maps, MovingAiErrorsNameTheFileTheAgentAndTheLine) {
  write_movingai(temp("m.map"), temp("m.scen"), "m.map");
  auto field_of = [](const std::function<void()>& f) -> std::string {
    try {
      f();
    } catch (const ScenarioError& e) {
      return e.field() + " @" + std::to_string(e.line());
    }
    return "(accepted)";
  };
  EXPECT_EQ(field_of([] { scenario_from_scen(temp("m.scen").string(), {.agents = 9}); }), "agents @0");
  std::ofstream(temp("blocked.scen")) << "version 1\n0\tm.map\t8\t6\t1\t1\t7\t5\t8\n";
  EXPECT_EQ(field_of([] { scenario_from_scen(temp("blocked.scen").string()); }), "agent 1.start @0");
  std::ofstream(temp("size.scen")) << "version 1\n0\tm.map\t9\t6\t0\t0\t7\t5\t8\n";
  EXPECT_EQ(field_of([] { scenario_from_scen(temp("size.scen").string()); }), "agent 1 @0");
  std::ofstream(temp("fields.scen")) << "version 1\n0\tm.map\t8\t6\t0\t0\t7\n";
  EXPECT_EQ(field_of([] { scenario_from_scen(temp("fields.scen").string()); }), "agent 1 @2");
  std::ofstream(temp("bad.map")) << "type octile\nheight 2\nwidth 3\nmap\n...\n.x.\n";
  EXPECT_EQ(field_of([] { load_movingai_map(temp("bad.map").string()); }), "map @6");
  std::ofstream(temp("short.map")) << "type octile\nheight 3\nwidth 3\nmap\n...\n..\n";
  EXPECT_EQ(field_of([] { load_movingai_map(temp("short.map").string()); }), "map @6");
  EXPECT_EQ(field_of([] { scenario_from_scen(temp("m.scen").string(), {.radius = 0.5}); }), "radius @0");
}

TEST(Maps, ScenarioYamlRoundTripsEveryField) {
  write_movingai(temp("rt.map"), temp("rt.scen"), "rt.map");
  Scenario s = scenario_from_scen(temp("rt.scen").string(), {.radius = 0.3, .cell_size = 0.7});
  s.workspace.obstacles.push_back(CircleShape{{1.25, 1.5}, 0.1});
  s.workspace.obstacles.push_back(PolygonShape{{{4.6, 0.1}, {4.9, 0.1}, {4.75, 0.3}}});
  s.robots[1].max_accel = 0.25;
  s.robots[2].name = "name, with: \"quotes\"";
  s.planner.seed = 42;
  s.planner.time_limit = 12.5;
  s.schedule.safe_time = 0.5;
  s.schedule.method = CoordinationMethod::kSpaceTime;
  const std::string text = scenario_to_yaml(s, "a comment\nover two lines");
  const Scenario back = parse_scenario(text, "roundtrip.yaml");
  EXPECT_EQ(scenario_to_yaml(back, "a comment\nover two lines"), text);
  ASSERT_EQ(back.robots.size(), s.robots.size());
  EXPECT_EQ(back.robots[2].name, s.robots[2].name);
  EXPECT_EQ(back.robots[1].max_accel, s.robots[1].max_accel);
  EXPECT_EQ(back.workspace.obstacles.size(), s.workspace.obstacles.size());
  EXPECT_EQ(back.planner.seed, 42u);
  EXPECT_EQ(back.schedule.method, CoordinationMethod::kSpaceTime);
}

PlanFile hand_plan() {
  PlanFile plan;
  plan.workspace.bounds = {{-1, -1}, {20, 20}};
  PlanRobot a;
  a.name = "a";
  a.start = {0, 0};
  a.goal = {10, 5};
  a.path = {{0, 0}, {10, 0}, {10, 5}};
  a.trajectory = {{0, {0, 0}}, {10, {10, 0}}, {15, {10, 0}}, {20, {10, 5}}};
  PlanRobot b;
  b.name = "b,2";
  b.start = b.goal = {5, 5};
  b.path = {{5, 5}, {5, 5}};
  b.trajectory = {{0, {5, 5}}};
  plan.robots = {a, b};
  plan.makespan = 20;
  return plan;
}

TEST(Exports, CsvSamplesPositionsHeadingsAndSpeeds) {
  const std::string csv = trajectories_csv(hand_plan(), 1.0);
  std::vector<std::string> rows;
  std::istringstream in(csv);
  for (std::string line; std::getline(in, line);) rows.push_back(line);
  ASSERT_EQ(rows.size(), 1u + 21 * 2);
  EXPECT_EQ(rows[0], "time,robot,x,y,heading,speed");
  EXPECT_EQ(rows[1], "0,a,0,0,0,1");
  EXPECT_EQ(rows[2], "0,\"b,2\",5,5,0,0");
  EXPECT_EQ(rows[1 + 2 * 12], "12,a,10,0,0,0");  // waiting: the last heading, speed 0
  const std::string t17 = rows[1 + 2 * 17];
  double t, x, y, heading, speed;
  char name[8];
  ASSERT_EQ(std::sscanf(t17.c_str(), "%lf,%[^,],%lf,%lf,%lf,%lf", &t, name, &x, &y, &heading, &speed), 6) << t17;
  EXPECT_DOUBLE_EQ(x, 10);
  EXPECT_DOUBLE_EQ(y, 2);
  EXPECT_NEAR(heading, std::numbers::pi / 2, 1e-9);
  EXPECT_DOUBLE_EQ(speed, 1);
  EXPECT_EQ(rows.back(), "20,\"b,2\",5,5,0,0");
  // A step that does not divide the makespan still ends at it; too fine a step is refused.
  const std::string c3 = trajectories_csv(hand_plan(), 3.0);
  EXPECT_NE(c3.find("\n20,a,10,5,"), std::string::npos) << c3;
  EXPECT_THROW(trajectories_csv(hand_plan(), 1e-9), std::invalid_argument);
  EXPECT_THROW(trajectories_csv(hand_plan(), 0.0), std::invalid_argument);
}

TEST(Exports, LibMultiRobotPlanningScheduleListsEveryKnot) {
  const PlanFile plan = hand_plan();
  const YAML::Node y = YAML::Load(schedule_mrp_yaml(plan, 0.5));
  EXPECT_DOUBLE_EQ(y["statistics"]["cost"].as<double>(), 20.0);
  EXPECT_DOUBLE_EQ(y["statistics"]["makespan"].as<double>(), 20.0);
  const YAML::Node a = y["schedule"]["a"];
  ASSERT_EQ(a.size(), 4u);
  EXPECT_DOUBLE_EQ(a[3]["x"].as<double>(), 10);
  EXPECT_DOUBLE_EQ(a[3]["y"].as<double>(), 5);
  EXPECT_DOUBLE_EQ(a[3]["t"].as<double>(), 20);
  EXPECT_EQ(y["schedule"]["b,2"].size(), 1u);
}

}  // namespace
}  // namespace cpsm
