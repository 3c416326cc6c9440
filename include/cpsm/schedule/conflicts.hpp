#pragma once
// Where two robots' paths come too close: conflict zones in the pair's coordination space
// (arc length along each path; O'Donnell & Lozano-Perez 1989). A zone is a connected set of
// position pairs (s_i, s_j) at which the two discs would overlap if both robots were there at
// once. It stands for the paper's node (a crossing, touching, a shared stretch, a near pass) and
// is cut into slices so that a passing order can be stated exactly enough that a robot may
// follow another along a shared stretch a disc-width behind it.
#include <cpsm/plan/path.hpp>
#include <cpsm/plan/progress.hpp>
#include <cpsm/plan/termination.hpp>

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace cpsm {

/// One slice of a zone, seen from robot `self`, the one that passes first: the other does not
/// reach `other_from` before self has reached `to`. (The slice is the part of self's extent
/// ending at `to`; `other_from` is where the other's positions near it begin. Where each slice
/// begins and the other's range ends are implied by the neighbouring slices and the zone's
/// extent, and are not kept: a fleet holds millions of slices.)
struct ZoneSlice {
  double to = 0;
  double other_from = 0;
};

class ConflictZones;

/// 88 bytes: a fleet of 1,000 crossing robots has 376,000 of them.
struct ConflictZone {
  std::uint32_t i = 0, j = 0;        ///< robots, i < j
  double ai = 0, bi = 0, aj = 0, bj = 0;  ///< the zone's extent along each path
  double ci = 0, cj = 0;             ///< where the paths are closest (the crossing point)
  Vec2 where() const;  ///< filled by find_conflicts: midpoint of the two closest points
  Vec2 point;
  /// For "i passes first": the slices of i's extent, in order along i's path, each with the
  /// other's range, less those implied by a later one (one that ends no later and whose other
  /// range starts no earlier: its order constraint holds whenever the later one's does). Both
  /// views are into the storage of the ConflictZones that holds the zone, valid as long as it.
  std::span<const ZoneSlice> i_slices() const { return {slices_, i_count_}; }
  /// For "j passes first", likewise along j's path.
  std::span<const ZoneSlice> j_slices() const { return {slices_ + i_count_, j_count_}; }

 private:
  friend class ConflictZones;
  const ZoneSlice* slices_ = nullptr;  // i's slices, then j's (ConflictZones' storage)
  std::uint16_t i_count_ = 0, j_count_ = 0;

 public:
  /// "i first" is impossible when i ends inside the zone or j starts inside it (that robot
  /// would hold the zone forever, or from the start); likewise for j.
  bool i_first_possible = true;
  bool j_first_possible = true;
};

/// The conflict zones of a team, in a deterministic order, with the slices of all of them in
/// one array: a fleet of 1,000 crossing robots has 376,000 zones and 2.6 M slices, and a heap
/// block per zone and side cost more than finding them. A sequence like std::vector: copies
/// copy the slices and point the zones at the copies; moves keep them where they are.
class ConflictZones {
 public:
  ConflictZones() = default;
  ConflictZones(const ConflictZones& other);
  ConflictZones& operator=(const ConflictZones& other);
  ConflictZones(ConflictZones&&) noexcept = default;
  ConflictZones& operator=(ConflictZones&&) noexcept = default;

  std::size_t size() const { return zones_.size(); }
  bool empty() const { return zones_.empty(); }
  const ConflictZone& operator[](std::size_t z) const { return zones_[z]; }
  /// The zone's fields may be changed; its slice views are to be left as they are.
  ConflictZone& operator[](std::size_t z) { return zones_[z]; }
  const ConflictZone& back() const { return zones_.back(); }
  auto begin() const { return zones_.cbegin(); }
  auto end() const { return zones_.cend(); }
  auto begin() { return zones_.begin(); }
  auto end() { return zones_.end(); }
  /// Every slice, zone after zone (each zone's i slices, then its j slices).
  std::span<const ZoneSlice> slices() const { return slices_; }

  void clear();
  /// Room for this many zones and slices (address space: memory is touched as they come).
  void reserve(std::size_t zones, std::size_t slices);
  std::size_t slice_capacity() const { return slices_.capacity(); }
  std::size_t capacity() const { return zones_.capacity(); }
  /// Appends a copy of `zone` whose slices are copies of `i` and `j` (which may be views into
  /// this list).
  void push_back(const ConflictZone& zone, std::span<const ZoneSlice> i, std::span<const ZoneSlice> j);
  /// Appends a copy of `zone` with copies of its own slices.
  void push_back(const ConflictZone& zone) { push_back(zone, zone.i_slices(), zone.j_slices()); }

 private:
  std::vector<ConflictZone> zones_;
  std::vector<ZoneSlice> slices_;
  /// Room for this many zones and slices, written now (`populate`) or as they come.
  void grow(std::size_t zones, std::size_t slices, bool populate);
  /// Points every zone's views, which were into `old_base`, into slices_.
  void rebase(const ZoneSlice* old_base);
};

struct ConflictParams {
  /// Extra separation on top of touching discs, absolute; also keeps point robots apart by
  /// at least this much. > 0.
  double margin = 1e-7;
  int max_slices = 16;  ///< per zone and side, 1..kMaxSlices
  /// The longest slice, as a share of the pair's distance apart (their radii and the margin),
  /// in (0, 1]: where a plan lets one robot follow another closer than two such distances (a
  /// lattice planner's robots, one cell behind), only slices shorter than the gap less that
  /// distance state its order (`simulate` refines where the default cannot).
  double slice_length = 1.0;
  static constexpr int kMaxSlices = 65535;
};

/// Every conflict zone of every pair of robots, in a deterministic order. When `termination`
/// fires the list is incomplete: the caller must check it (schedule_paths reports kTimeout).
/// `progress` hears of the robots done ("scheduling").
ConflictZones find_conflicts(const std::vector<PathGeometry>& robots,
                                         const ConflictParams& params = {}, const Termination& termination = {},
                                         const ProgressFn& progress = {});

}  // namespace cpsm
