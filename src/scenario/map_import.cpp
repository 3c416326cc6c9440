// Map import: ROS map_server grids and MovingAI files as cpsm obstacles (see the header).
#include <cpsm/geometry/limits.hpp>
#include <cpsm/scenario/map_import.hpp>

#include "yaml_strict.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <png.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

namespace cpsm {

namespace fs = std::filesystem;

Vec2 OccupancyGrid::to_world(double column, double row) const {
  const double x = column * resolution, y = row * resolution;
  if (yaw == 0.0) return {origin.x + x, origin.y + y};
  const double c = std::cos(yaw), s = std::sin(yaw);
  return {origin.x + c * x - s * y, origin.y + s * x + c * y};
}

namespace {

constexpr int kMaxCells = 1 << 26;  // 67 M cells (8192 x 8192): more is refused, not swapped

std::string read_file(const std::string& path, const std::string& field_for_errors, const std::string& from) {
  std::string text, why;
  if (!limits::read_input(path, text, why)) throw ScenarioError(from, field_for_errors, 0, why);
  return text;
}

void check_size(const std::string& file, const std::string& field, long long width, long long height) {
  if (width < 1 || height < 1) throw ScenarioError(file, field, 0, "the map has no cells");
  if (width * height > kMaxCells) {
    throw ScenarioError(file, field, 0,
                        fmt::format("{} x {} cells: at most {} cells are accepted", width, height, kMaxCells));
  }
}

/// A grey image (0 black .. 255 white) and, where it has one, its alpha (255 opaque).
struct GreyImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> grey, alpha;  // row 0 at the top, as stored
};

/// PGM, plain (P2) or raw (P5), 8 or 16 bits, scaled to 0..255.
GreyImage read_pgm(const std::string& path, const std::string& yaml, const std::string& text) {
  auto fail = [&](const std::string& why) { throw ScenarioError(yaml, "image", 0, path + ": " + why); };
  std::size_t pos = 0;
  auto skip = [&] {
    while (pos < text.size()) {
      if (std::isspace(static_cast<unsigned char>(text[pos]))) {
        ++pos;
      } else if (text[pos] == '#') {
        while (pos < text.size() && text[pos] != '\n') ++pos;
      } else {
        break;
      }
    }
  };
  auto integer = [&](const char* what) {
    skip();
    long long v = 0;
    int digits = 0;
    while (pos < text.size() && std::isdigit(static_cast<unsigned char>(text[pos])) && digits < 12) {
      v = v * 10 + (text[pos++] - '0');
      ++digits;
    }
    if (digits == 0) fail(fmt::format("expected the {} (a number)", what));
    return v;
  };
  if (text.size() < 2 || text[0] != 'P' || (text[1] != '2' && text[1] != '5')) {
    fail("not a PGM image (expected P2 or P5)");
  }
  const bool raw = text[1] == '5';
  pos = 2;
  const long long w = integer("width"), h = integer("height"), maxval = integer("maximum value");
  check_size(yaml, "image", w, h);
  if (maxval < 1 || maxval > 65535) fail("the maximum value must be in [1, 65535]");
  GreyImage img;
  img.width = static_cast<int>(w);
  img.height = static_cast<int>(h);
  const std::size_t n = static_cast<std::size_t>(w * h);
  img.grey.resize(n);
  auto scaled = [&](long long v) {
    if (v > maxval) fail(fmt::format("a pixel value {} exceeds the maximum value {}", v, maxval));
    return static_cast<std::uint8_t>(std::lround(255.0 * static_cast<double>(v) / static_cast<double>(maxval)));
  };
  if (raw) {
    ++pos;  // the single whitespace after the maximum value
    const std::size_t bytes = maxval > 255 ? 2 : 1;
    if (text.size() < pos + n * bytes) fail("the image data is shorter than width x height");
    for (std::size_t i = 0; i < n; ++i) {
      const auto b0 = static_cast<unsigned char>(text[pos + i * bytes]);
      const long long v = bytes == 1 ? b0 : (b0 << 8) | static_cast<unsigned char>(text[pos + i * bytes + 1]);
      img.grey[i] = scaled(v);
    }
  } else {
    for (std::size_t i = 0; i < n; ++i) img.grey[i] = scaled(integer("pixel values (fewer than width x height)"));
  }
  return img;
}

GreyImage read_png(const std::string& path, const std::string& yaml) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&image, path.c_str())) {
    throw ScenarioError(yaml, "image", 0, fmt::format("{}: not a readable PNG image ({})", path, image.message));
  }
  check_size(yaml, "image", image.width, image.height);
  const bool has_alpha = (image.format & PNG_FORMAT_FLAG_ALPHA) != 0;
  image.format = PNG_FORMAT_RGBA;
  std::vector<std::uint8_t> rgba(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, rgba.data(), 0, nullptr)) {
    const std::string why = image.message;
    png_image_free(&image);
    throw ScenarioError(yaml, "image", 0, fmt::format("{}: {}", path, why));
  }
  GreyImage img;
  img.width = static_cast<int>(image.width);
  img.height = static_cast<int>(image.height);
  const std::size_t n = static_cast<std::size_t>(img.width) * img.height;
  img.grey.resize(n);
  if (has_alpha) img.alpha.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    // map_server: the average of the colour channels; alpha apart.
    img.grey[i] = static_cast<std::uint8_t>((rgba[4 * i] + rgba[4 * i + 1] + rgba[4 * i + 2]) / 3);
    if (has_alpha) img.alpha[i] = rgba[4 * i + 3];
  }
  return img;
}

double yaml_number(const YAML::Node& node, const std::string& file, const std::string& field) {
  if (!node.IsScalar()) throw ScenarioError(file, field, node.Mark().line + 1, "expected a number");
  if (detail::quoted(node)) {
    throw ScenarioError(file, field, node.Mark().line + 1, fmt::format("expected a number, got the string \"{}\"",
                                                                       limits::printable(node.Scalar())));
  }
  double v = 0;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    throw ScenarioError(file, field, node.Mark().line + 1, "expected a number");
  }
  if (!std::isfinite(v)) throw ScenarioError(file, field, node.Mark().line + 1, "expected a finite number");
  return v;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

}  // namespace

namespace {

OccupancyGrid read_ros_map(const std::string& yaml_path);

/// A string field of the map's YAML, refused naming the field where it is not one.
std::string yaml_string(const YAML::Node& node, const std::string& file, const std::string& field) {
  if (!node.IsScalar()) throw ScenarioError(file, field, node.Mark().line + 1, "expected a string");
  return node.Scalar();
}

}  // namespace

OccupancyGrid load_ros_map(const std::string& yaml_path) {
  // Whatever yaml-cpp refuses on its own is bad input too, named by the map file.
  try {
    return read_ros_map(yaml_path);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(yaml_path, "", e.mark.line >= 0 ? e.mark.line + 1 : 0, e.msg);
  }
}

namespace {

OccupancyGrid read_ros_map(const std::string& yaml_path) {
  const std::string text = read_file(yaml_path, "", yaml_path);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(yaml_path, "", e.mark.line + 1, "YAML syntax error: " + e.msg);
  }
  if (!root.IsMap()) throw ScenarioError(yaml_path, "", 0, "expected a ROS map_server map (image, resolution, origin)");
  detail::reject_duplicate_keys(root, "", yaml_path);
  for (const auto& item : root) {
    static const char* known[] = {"image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode"};
    const std::string key = yaml_string(item.first, yaml_path, "(a key)");
    if (std::find(std::begin(known), std::end(known), key) == std::end(known)) {
      throw ScenarioError(yaml_path, limits::printable(key), item.first.Mark().line + 1,
                          "unknown field (expected image, resolution, origin, negate, occupied_thresh, free_thresh, mode)");
    }
  }
  for (const char* required : {"image", "resolution", "origin"}) {
    if (!root[required]) throw ScenarioError(yaml_path, required, 0, "missing field");
  }
  OccupancyGrid grid;
  grid.resolution = yaml_number(root["resolution"], yaml_path, "resolution");
  if (!(grid.resolution > 0 && grid.resolution <= limits::kMaxCoordinate)) {
    throw ScenarioError(yaml_path, "resolution", root["resolution"].Mark().line + 1, "must be > 0");
  }
  const YAML::Node origin = root["origin"];
  if (!origin.IsSequence() || (origin.size() != 3 && origin.size() != 2)) {
    throw ScenarioError(yaml_path, "origin", origin.Mark().line + 1, "expected [x, y, yaw]");
  }
  grid.origin = {yaml_number(origin[0], yaml_path, "origin[0]"), yaml_number(origin[1], yaml_path, "origin[1]")};
  if (origin.size() == 3) grid.yaw = yaml_number(origin[2], yaml_path, "origin[2]");
  if (std::abs(grid.origin.x) > limits::kMaxCoordinate || std::abs(grid.origin.y) > limits::kMaxCoordinate) {
    throw ScenarioError(yaml_path, "origin", origin.Mark().line + 1,
                        fmt::format("expected finite numbers within +-{:g}", limits::kMaxCoordinate));
  }
  bool negate = false;
  if (const YAML::Node n = root["negate"]) {
    const double v = yaml_number(n, yaml_path, "negate");
    if (v != 0 && v != 1) throw ScenarioError(yaml_path, "negate", n.Mark().line + 1, "expected 0 or 1");
    negate = v == 1;
  }
  const double occupied = root["occupied_thresh"] ? yaml_number(root["occupied_thresh"], yaml_path, "occupied_thresh") : 0.65;
  const double free = root["free_thresh"] ? yaml_number(root["free_thresh"], yaml_path, "free_thresh") : 0.196;
  if (!(occupied >= 0 && occupied <= 1)) throw ScenarioError(yaml_path, "occupied_thresh", 0, "must be in [0, 1]");
  if (!(free >= 0 && free <= 1)) throw ScenarioError(yaml_path, "free_thresh", 0, "must be in [0, 1]");
  if (!(free <= occupied)) throw ScenarioError(yaml_path, "free_thresh", 0, "must not exceed occupied_thresh");
  std::string mode = "trinary";
  if (const YAML::Node m = root["mode"]) {
    mode = lower(yaml_string(m, yaml_path, "mode"));
    if (mode != "trinary" && mode != "scale" && mode != "raw") {
      throw ScenarioError(yaml_path, "mode", m.Mark().line + 1, "expected trinary, scale or raw");
    }
  }
  const std::string image_name = yaml_string(root["image"], yaml_path, "image");
  fs::path image_path = image_name;
  if (image_path.is_relative()) image_path = fs::path(yaml_path).parent_path() / image_path;
  const std::string image_file = image_path.string();
  const std::string ext = lower(image_path.extension().string());
  GreyImage img;
  if (ext == ".png") {
    if (!fs::is_regular_file(image_path)) throw ScenarioError(yaml_path, "image", 0, image_file + ": no such file");
    img = read_png(image_file, yaml_path);
  } else if (ext == ".pgm" || ext == ".pnm") {
    img = read_pgm(image_file, yaml_path, read_file(image_file, "image", yaml_path));
  } else {
    throw ScenarioError(yaml_path, "image", 0,
                        fmt::format("{}: cpsm reads PGM and PNG map images (convert it to one of them)", image_file));
  }
  grid.width = img.width;
  grid.height = img.height;
  grid.cells.resize(img.grey.size());
  for (int r = 0; r < img.height; ++r) {
    for (int c = 0; c < img.width; ++c) {
      const std::size_t src = static_cast<std::size_t>(img.height - 1 - r) * img.width + c;  // image row 0 = top
      const double value = img.grey[src];
      Cell cell;
      if (mode == "raw") {
        // The pixel is the occupancy value itself: 0 free .. 100 occupied, others unknown.
        cell = value > 100 ? Cell::kUnknown
               : value > 100.0 * occupied ? Cell::kOccupied
               : value < 100.0 * free     ? Cell::kFree
                                          : Cell::kUnknown;
      } else {
        const double occ = negate ? value / 255.0 : (255.0 - value) / 255.0;
        const bool transparent = mode == "scale" && !img.alpha.empty() && img.alpha[src] < 255;
        cell = transparent ? Cell::kUnknown
               : occ > occupied ? Cell::kOccupied
               : occ < free     ? Cell::kFree
                                : Cell::kUnknown;  // trinary: unknown; scale: partly occupied
      }
      grid.cells[static_cast<std::size_t>(r) * img.width + c] = cell;
    }
  }
  grid.files = {yaml_path, image_file};
  return grid;
}

}  // namespace

OccupancyGrid load_movingai_map(const std::string& path, double cell_size) {
  if (!(cell_size > 0 && cell_size <= limits::kMaxCoordinate)) {
    throw ScenarioError(path, "cell_size", 0, "must be > 0");
  }
  const std::string text = read_file(path, "", path);
  std::istringstream in(text);
  std::string line;
  int number = 0;
  long long width = -1, height = -1;
  bool header_done = false;
  while (!header_done && std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string key;
    words >> key;
    key = lower(key);
    if (key.empty()) continue;
    if (key == "type") continue;  // octile, the only type in use
    if (key == "height" || key == "width") {
      long long& field = key == "height" ? height : width;
      if (field >= 0) throw ScenarioError(path, key, number, "the key appears twice in the header");
      long long v = -1;
      std::string rest;
      if (!(words >> v) || v < 0 || (words >> rest)) throw ScenarioError(path, key, number, "expected a whole number");
      field = v;
    } else if (key == "map") {
      header_done = true;
    } else {
      // The line itself is not echoed: the file may be anything a .scen names.
      throw ScenarioError(path, "header", number,
                          "not a MovingAI map header line (expected type, height, width, map): is this a MovingAI .map file?");
    }
  }
  if (!header_done) throw ScenarioError(path, "map", number, "missing the line 'map' before the grid");
  if (width < 0) throw ScenarioError(path, "width", 0, "missing field");
  if (height < 0) throw ScenarioError(path, "height", 0, "missing field");
  check_size(path, "width", width, height);
  OccupancyGrid grid;
  grid.width = static_cast<int>(width);
  grid.height = static_cast<int>(height);
  grid.resolution = cell_size;
  grid.cells.resize(static_cast<std::size_t>(width * height));
  for (int row = 0; row < grid.height; ++row) {
    if (!std::getline(in, line)) {
      throw ScenarioError(path, "map", number + 1, fmt::format("{} rows of the grid, expected {}", row, height));
    }
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (static_cast<long long>(line.size()) != width) {
      throw ScenarioError(path, "map", number, fmt::format("a row of {} cells, expected {}", line.size(), width));
    }
    const int r = grid.height - 1 - row;  // the file's first row is the top
    for (int c = 0; c < grid.width; ++c) {
      Cell cell;
      switch (line[static_cast<std::size_t>(c)]) {
        case '.': case 'G': case 'S': cell = Cell::kFree; break;
        case '@': case 'O': case 'T': case 'W': cell = Cell::kOccupied; break;
        default:
          throw ScenarioError(path, "map", number,
                              fmt::format("column {}: '{}' is no MovingAI terrain (. G S free, @ O T W blocked)", c + 1,
                                          limits::printable(line.substr(static_cast<std::size_t>(c), 1))));
      }
      grid.cells[static_cast<std::size_t>(r) * grid.width + c] = cell;
    }
  }
  grid.files = {path};
  return grid;
}

OccupancyGrid load_map(const std::string& path, double cell_size) {
  const std::string ext = lower(fs::path(path).extension().string());
  if (ext == ".map") return load_movingai_map(path, cell_size);
  if (ext == ".yaml" || ext == ".yml") return load_ros_map(path);
  throw ScenarioError(path, "map", 0, "expected a ROS map_server YAML (.yaml) or a MovingAI map (.map)");
}

Ring grid_outline(const OccupancyGrid& grid) {
  return {grid.to_world(0, 0), grid.to_world(grid.width, 0), grid.to_world(grid.width, grid.height),
          grid.to_world(0, grid.height)};
}

std::vector<Shape> trace_obstacles(const OccupancyGrid& grid, const MapImportOptions& options) {
  if (!(options.tolerance >= 0)) throw std::invalid_argument("trace_obstacles: the tolerance must be >= 0");
  // Blocks of `k` x `k` cells (the last ones in a row or column may be smaller).
  const double cells_per_tolerance = options.tolerance / grid.resolution;
  const int k = cells_per_tolerance >= grid.width + grid.height ? grid.width + grid.height
                                                                 : static_cast<int>(std::floor(cells_per_tolerance)) + 1;
  const int bw = (grid.width + k - 1) / k, bh = (grid.height + k - 1) / k;
  std::vector<std::uint8_t> blocked(static_cast<std::size_t>(bw) * bh, 0);
  for (int r = 0; r < grid.height; ++r) {
    for (int c = 0; c < grid.width; ++c) {
      const Cell cell = grid.at(c, r);
      if (cell == Cell::kOccupied || (cell == Cell::kUnknown && options.unknown == UnknownCells::kObstacle)) {
        blocked[static_cast<std::size_t>(r / k) * bw + c / k] = 1;
      }
    }
  }
  // Runs of blocked blocks per row, stacked while the next row has the same run.
  struct Open {
    int first_row;
  };
  std::vector<Shape> shapes;
  auto emit = [&](int c0, int c1, int r0, int r1) {  // block columns [c0, c1), rows [r0, r1)
    const double x0 = c0 * k, x1 = std::min(c1 * k, grid.width), y0 = r0 * k, y1 = std::min(r1 * k, grid.height);
    if (grid.yaw == 0.0) {
      shapes.push_back(RectangleShape{grid.to_world(x0, y0), grid.to_world(x1, y1)});
    } else {
      shapes.push_back(PolygonShape{{grid.to_world(x0, y0), grid.to_world(x1, y0), grid.to_world(x1, y1), grid.to_world(x0, y1)}});
    }
  };
  std::map<std::pair<int, int>, Open> open;  // run [c0, c1) -> where it started
  for (int r = 0; r <= bh; ++r) {
    std::map<std::pair<int, int>, Open> next;
    if (r < bh) {
      for (int c = 0; c < bw;) {
        if (!blocked[static_cast<std::size_t>(r) * bw + c]) {
          ++c;
          continue;
        }
        int e = c;
        while (e < bw && blocked[static_cast<std::size_t>(r) * bw + e]) ++e;
        const auto run = std::pair{c, e};
        const auto it = open.find(run);
        next[run] = it != open.end() ? it->second : Open{r};
        if (it != open.end()) open.erase(it);
        c = e;
      }
    }
    for (const auto& [run, o] : open) emit(run.first, run.second, o.first_row, r);
    open = std::move(next);
  }
  // A stable order (by row, then column) for byte-identical scenario files.
  return shapes;
}

std::vector<ScenAgent> load_movingai_scen(const std::string& path) {
  const std::string text = read_file(path, "", path);
  std::istringstream in(text);
  std::string line;
  int number = 0;
  std::vector<ScenAgent> agents;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    if (number == 1 && lower(line).rfind("version", 0) == 0) continue;
    // bucket, map, width, height, start x, start y, goal x, goal y, optimal length (tabs)
    std::vector<std::string> fields;
    std::string field;
    std::istringstream cols(line);
    while (std::getline(cols, field, '\t')) fields.push_back(field);
    if (fields.size() != 9) {
      // Some files separate by spaces; the map's name has none.
      fields.clear();
      std::istringstream words(line);
      while (words >> field) fields.push_back(field);
    }
    if (fields.size() != 9) {
      throw ScenarioError(path, fmt::format("agent {}", agents.size() + 1), number,
                          "expected 9 fields: bucket, map, width, height, start x, start y, goal x, goal y, optimal length");
    }
    ScenAgent a;
    auto integer = [&](std::size_t i, const char* what) {
      try {
        std::size_t used = 0;
        const long long v = std::stoll(fields[i], &used);
        if (used != fields[i].size() || v < 0 || v > (1 << 20)) throw std::invalid_argument(what);
        return static_cast<int>(v);
      } catch (const std::exception&) {
        throw ScenarioError(path, fmt::format("agent {}.{}", agents.size() + 1, what), number,
                            fmt::format("expected a cell index, got '{}'", fields[i]));
      }
    };
    a.bucket = integer(0, "bucket");
    a.map = fields[1];
    a.map_width = integer(2, "width");
    a.map_height = integer(3, "height");
    a.start_x = integer(4, "start_x");
    a.start_y = integer(5, "start_y");
    a.goal_x = integer(6, "goal_x");
    a.goal_y = integer(7, "goal_y");
    try {
      a.optimal_length = std::stod(fields[8]);
    } catch (const std::exception&) {
      throw ScenarioError(path, fmt::format("agent {}.optimal_length", agents.size() + 1), number, "expected a number");
    }
    agents.push_back(a);
  }
  if (agents.empty()) throw ScenarioError(path, "", 0, "no agents in the scenario file");
  return agents;
}

Scenario scenario_from_scen(const std::string& scen_path, const ScenImportOptions& options) {
  const std::vector<ScenAgent> all = load_movingai_scen(scen_path);
  const std::size_t count = options.agents == 0 ? all.size() : options.agents;
  if (count > all.size()) {
    throw ScenarioError(scen_path, "agents", 0, fmt::format("{} agents asked for, the file has {}", count, all.size()));
  }
  std::string map_path = options.map_path;
  if (map_path.empty()) {
    fs::path p = all.front().map;
    if (p.is_relative()) p = fs::path(scen_path).parent_path() / p;
    if (!fs::exists(p)) {  // files are often kept as maps/X.map and scens/X-random-1.scen
      const fs::path beside = fs::path(scen_path).parent_path() / fs::path(all.front().map).filename();
      if (fs::exists(beside)) p = beside;
    }
    map_path = p.string();
  }
  const OccupancyGrid grid = load_movingai_map(map_path, options.cell_size);
  const double s = options.cell_size;
  const double radius = options.radius.value_or(0.4 * s);
  if (!(radius >= 0 && radius < 0.5 * s)) {
    throw ScenarioError(scen_path, "radius", 0,
                        fmt::format("{:g} does not fit a cell of {:g} (at most half of it, exclusive)", radius, s));
  }
  Scenario scenario;
  scenario.source = scen_path;
  scenario.workspace.bounds = {grid.to_world(0, 0), grid.to_world(grid.width, grid.height)};
  scenario.workspace.boundary = grid_outline(grid);
  scenario.workspace.obstacles = trace_obstacles(grid);
  for (std::size_t i = 0; i < count; ++i) {
    const ScenAgent& a = all[i];
    const std::string field = fmt::format("agent {}", i + 1);
    if (a.map_width != grid.width || a.map_height != grid.height) {
      throw ScenarioError(scen_path, field, 0,
                          fmt::format("the agent's map is {} x {}, the map {} is {} x {}", a.map_width, a.map_height,
                                      map_path, grid.width, grid.height));
    }
    auto cell = [&](int x, int y, const char* which) {
      if (x >= grid.width || y >= grid.height) {
        throw ScenarioError(scen_path, fmt::format("{}.{}", field, which), 0,
                            fmt::format("cell ({}, {}) is outside the {} x {} map", x, y, grid.width, grid.height));
      }
      const int row = grid.height - 1 - y;  // y counts from the top
      if (grid.at(x, row) != Cell::kFree) {
        throw ScenarioError(scen_path, fmt::format("{}.{}", field, which), 0,
                            fmt::format("cell ({}, {}) is blocked on the map", x, y));
      }
      return grid.cell_centre(x, row);
    };
    Robot robot;
    robot.name = fmt::format("a{}", i);
    robot.start = cell(a.start_x, a.start_y, "start");
    robot.goal = cell(a.goal_x, a.goal_y, "goal");
    robot.radius = radius;
    robot.max_speed = s;  // one cell per time unit, as the benchmark's optimal lengths count
    scenario.robots.push_back(std::move(robot));
  }
  validate(scenario);
  scenario.input_files = {scen_path};
  scenario.input_files.insert(scenario.input_files.end(), grid.files.begin(), grid.files.end());
  return scenario;
}

namespace {

std::string num(double v) { return fmt::format("{}", v); }
std::string point(Vec2 p) { return fmt::format("[{}, {}]", num(p.x), num(p.y)); }

}  // namespace

std::string scenario_to_yaml(const Scenario& s, const std::string& comment) {
  std::string out;
  if (!comment.empty()) {
    std::istringstream lines(comment);
    std::string line;
    while (std::getline(lines, line)) out += "# " + line + "\n";
  }
  const Box& b = s.workspace.bounds;
  out += fmt::format("bounds: [{}, {}, {}, {}]\n", num(b.min.x), num(b.min.y), num(b.max.x), num(b.max.y));
  auto ring = [](const Ring& r) {
    std::string t = "[";
    for (std::size_t i = 0; i < r.size(); ++i) t += (i ? ", " : "") + point(r[i]);
    return t + "]";
  };
  if (s.workspace.boundary) out += "boundary: " + ring(*s.workspace.boundary) + "\n";
  out += s.workspace.obstacles.empty() ? "obstacles: []\n" : "obstacles:\n";
  for (const Shape& shape : s.workspace.obstacles) {
    if (const auto* r = std::get_if<RectangleShape>(&shape)) {
      out += fmt::format("  - rectangle: {{min: {}, max: {}}}\n", point(r->min), point(r->max));
    } else if (const auto* c = std::get_if<CircleShape>(&shape)) {
      out += fmt::format("  - circle: {{center: {}, radius: {}}}\n", point(c->center), num(c->radius));
    } else {
      out += "  - polygon: " + ring(std::get<PolygonShape>(shape).points) + "\n";
    }
  }
  out += s.robots.empty() ? "robots: []  # add robots: - {name: r1, start: [x, y], goal: [x, y], radius: 0.3}\n"
                          : "robots:\n";
  for (const Robot& r : s.robots) {
    out += fmt::format("  - {{name: {}, start: {}, goal: {}, radius: {}, max_speed: {}", nlohmann::json(r.name).dump(),
                       point(r.start), point(r.goal), num(r.radius), num(r.max_speed));
    if (r.max_accel) out += fmt::format(", max_accel: {}", num(*r.max_accel));
    if (r.path) out += ", path: " + ring(*r.path);
    out += "}\n";
  }
  const PlannerSettings& p = s.planner;
  out += fmt::format(
      "planner:\n  method: {}\n  particles: {}\n  iterations: {}\n  m: [{}, {}]\n  seed: {}\n  inertia: {}\n"
      "  cognitive: {}\n  social: {}\n  stall_iterations: {}\n",
      to_string(p.method), p.particles, p.iterations, p.m_min, p.m_max, p.seed, num(p.inertia), num(p.cognitive),
      num(p.social), p.stall_iterations);
  if (p.time_limit) out += fmt::format("  time_limit: {}\n", num(*p.time_limit));
  out += fmt::format("schedule:\n  method: {}\n", to_string(s.schedule.method));
  if (s.schedule.safe_time) out += fmt::format("  safe_time: {}\n", num(*s.schedule.safe_time));
  return out;
}

}  // namespace cpsm
