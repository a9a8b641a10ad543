#pragma once
// Lookups on a converted map, for readers that place logged poses on an OpenDRIVE town (e.g. Bench2Drive):
// which lane contains a world point (uniform-grid spatial index), and cropping a town to the neighbourhood
// of a scene. World frame, metres, radians.

#include <optional>
#include <string>
#include <vector>

#include "cf/base/pose.hpp"
#include "cf/scene/scene.hpp"

namespace cf::io {

/// Spatial index over lane surfaces. A lane's surface is the ring left boundary + reversed right boundary.
/// The locator copies what it needs: it does not keep a reference to the map.
class LaneLocator {
 public:
  /// `cell_m`: grid cell size (m), > 0. Lanes with fewer than 2 boundary points are not indexed.
  explicit LaneLocator(const scene::Map& map, double cell_m = 10.0);

  /// Ids of every lane whose surface contains `p` (boundary inclusive up to rounding), sorted by id.
  std::vector<std::string> lanes_at(const Eigen::Vector2d& p) const;

  /// The lane containing `pose.position` whose travel heading (of the nearest centreline segment) is closest
  /// to `pose.yaw_rad` (bidirectional lanes match either way); ties broken by id. nullopt when no lane
  /// contains the point.
  std::optional<std::string> locate(const Pose2& pose) const;

  /// |heading difference| (rad, in [0, pi]) between `pose` and the lane `lane_id` at its nearest centreline
  /// segment; nullopt for an unknown lane.
  std::optional<double> heading_error(const std::string& lane_id, const Pose2& pose) const;

 private:
  struct Entry {
    std::string id;
    std::vector<Eigen::Vector2d> ring;
    Polyline2 centerline;
    bool bidirectional = false;
    Eigen::Vector2d lo, hi;  // bounding box
  };
  /// The grid cells of a box; nullopt when it spans more than kMaxCellsPerLane cells or lies beyond the
  /// grid's index range (a lane 1e9 m long, a coordinate of 1e300): such lanes go to `wide_` instead, so the
  /// index stays bounded by the data, never by the coordinates' magnitude.
  std::optional<std::vector<long long>> cells_of(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) const;
  double cell_m_;
  std::vector<Entry> entries_;                         // sorted by id
  std::vector<std::pair<long long, std::size_t>> grid_;  // (cell key, entry index), sorted
  std::vector<std::size_t> wide_;                      // entries not in the grid, tested by every query
};

/// The part of `map` within `radius_m` of `center`: lanes with any centreline or boundary vertex (or segment)
/// within the radius are kept whole; references to dropped lanes (successors, predecessors, neighbours,
/// signal lanes, stop-line lanes) are removed so that every remaining reference resolves. Drivable polygons,
/// zones and crosswalks are kept when their bounding box meets the disc; stop lines when they keep a lane;
/// signals when a kept stop line refers to them, they keep a lane, or their position lies in the disc.
scene::Map crop_map(const scene::Map& map, const Eigen::Vector2d& center, double radius_m);

}  // namespace cf::io
