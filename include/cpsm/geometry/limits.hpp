#pragma once
// What cpsm accepts as input, in one place: the ranges of numbers (so that doubles still resolve
// a scene's smallest features and nothing overflows) and what a robot's name may hold. The
// scenario reader and the plan reader refuse anything outside these with the field named.
#include <algorithm>
#include <cmath>
#include <string>
#include <string_view>

namespace cpsm::limits {

/// Every coordinate (bounds, boundary, obstacles, starts, goals, paths, trajectory knots) and
/// every length (radii) has magnitude at most this. At 1e9 a double still resolves 1.2e-7.
inline constexpr double kMaxCoordinate = 1e9;
/// The scene's coordinates (not the bounds) may be at most this many times its extent (the
/// size of the box around its obstacles, boundary, starts, goals and radii): a scene of extent
/// 0.1 may sit at 1e7 from the origin, one of extent 1 at 1e8. Beyond, rounding of the
/// coordinates alone is larger than 1e-7 of the scene and features blur.
inline constexpr double kMaxMagnitudeOverExtent = 1e8;
/// Speeds and accelerations lie in [kMinRate, kMaxRate].
inline constexpr double kMinRate = 1e-9;
inline constexpr double kMaxRate = 1e9;
/// Times (trajectory knots, safe time, delays) have magnitude at most this.
inline constexpr double kMaxTime = 1e15;
/// An input file (scenario, map, image or plan): at most this many bytes (256 MiB), and a
/// regular file (a FIFO, socket, device or directory is refused before it is opened).
inline constexpr std::size_t kMaxInputBytes = std::size_t{256} << 20;
/// A robot's name: at most this many bytes of UTF-8.
inline constexpr std::size_t kMaxNameBytes = 256;

/// Sizes cpsm refuses beyond, up front and with the field named, rather than run for minutes
/// or out of memory (measured on 2 cores, docs/BENCHMARKS.md): robots in a scenario or a plan;
/// vertices of one polygon (inflating one of 50,000 takes half a minute); vertices of all
/// obstacles together (a rectangle counts 4, a circle 32); delays in one simulation (10,000 take
/// 0.7 s, 30,000 5 s: the cost grows with their square).
inline constexpr std::size_t kMaxRobots = 100'000;
inline constexpr std::size_t kMaxPolygonVertices = 50'000;
inline constexpr std::size_t kMaxObstacleVertices = 500'000;
inline constexpr std::size_t kMaxDelays = 10'000;
/// Worker threads a caller may ask for.
inline constexpr int kMaxThreads = 1024;
/// Random delays: the longest as a fraction of the makespan, in [kMinDelayFraction,
/// kMaxDelayFraction].
inline constexpr double kMinDelayFraction = 0.02;
inline constexpr double kMaxDelayFraction = 100.0;
/// A picture's width in pixels.
inline constexpr double kMinPictureWidth = 200.0;
inline constexpr double kMaxPictureWidth = 20000.0;

/// Relative tolerance of "touching": 1e-9 of the scene's extent, plus the rounding of its
/// largest coordinate (16 units in the last place). Used by the planners' geometry; the
/// verifier states its own (the same formula, computed from the plan alone).
inline constexpr double kRelativeTolerance = 1e-9;
/// ... where the extent counts at most this many radii of the robot concerned (for radius > 0):
/// a robot's slack is at most 1e-6 of its radius plus rounding, whatever else the scene holds.
inline constexpr double kExtentPerRadius = 1000;
inline constexpr double kUlpsOfMagnitude = 16;

/// A count from a double, clamped to [lo, hi] before the conversion (converting a double out
/// of int's range is undefined behaviour; NaN gives lo). For counts derived from geometry,
/// where a ratio of lengths may be huge or infinite.
inline int clamped_count(double value, int lo, int hi) {
  if (!(value > lo)) return lo;
  if (!(value < hi)) return hi;
  return static_cast<int>(value);
}

/// Why a name is not acceptable (empty, too long, not UTF-8, a control character), or "" when
/// it is. Names end up in SVG, HTML and JSON, so they must be printable text.
std::string name_problem(std::string_view name);
/// The text with every invalid UTF-8 byte and control character replaced by U+FFFD, for
/// writing text that did not pass name_problem (file names, for one) into XML and HTML.
std::string printable(std::string_view text);

/// Reads a whole input file, at most kMaxInputBytes of it. Returns false with `why` set when
/// it is not a regular file (a FIFO, a device, a directory), cannot be opened or is larger
/// (nothing past the limit is read).
bool read_input(const std::string& path, std::string& text, std::string& why);

}  // namespace cpsm::limits
