#pragma once
// cf::rules::SceneContext: the per-scene geometry every rule needs, built once per scene and shared
// (read-only, thread-safe) by all candidates of that scene. This is where cf_rules translates the scene
// model into cf_geometry's value types.

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cf/geometry/crossing.hpp"
#include "cf/geometry/drivable.hpp"
#include "cf/geometry/frenet.hpp"
#include "cf/geometry/obstacles.hpp"
#include "cf/rules/reactive.hpp"
#include "cf/rules/thresholds.hpp"
#include "cf/scene/scene.hpp"

namespace cf::rules {

/// Axis-aligned bounding box (world frame, m), used as a broad phase. An empty box has min > max.
struct Aabb {
  Eigen::Vector2d min{1e300, 1e300};
  Eigen::Vector2d max{-1e300, -1e300};
  void expand(const Eigen::Vector2d& p) { min = min.cwiseMin(p); max = max.cwiseMax(p); }
  /// Grows to hold `o` too (the union of the two boxes).
  void expand(const Aabb& o) {
    expand(o.min);
    expand(o.max);
  }
  bool contains(const Eigen::Vector2d& p) const {
    return p.x() >= min.x() && p.x() <= max.x() && p.y() >= min.y() && p.y() <= max.y();
  }
  /// Euclidean distance between two boxes (0 when they overlap).
  double distance(const Aabb& o) const;
};
Aabb aabb_of(const std::vector<Eigen::Vector2d>& pts);
/// The box's bounding box (inline: several hundred calls per candidate).
inline Aabb aabb_of(const cf::geometry::OrientedBox& box) {
  const auto [cy, sy] = cf::geometry::cos_sin(box.yaw_rad);
  const double c = std::abs(cy), s = std::abs(sy);
  const Eigen::Vector2d ext(c * box.half_length_m + s * box.half_width_m, s * box.half_length_m + c * box.half_width_m);
  Aabb a;
  a.min = box.center - ext;
  a.max = box.center + ext;
  return a;
}
/// The union of boxes (empty for none).
Aabb aabb_of(const std::vector<Aabb>& boxes);
/// One bounding box per window of `per_window` dense steps (boxes k0 .. k0 + per_window inclusive).
std::vector<Aabb> window_aabbs(const std::vector<cf::geometry::OrientedBox>& boxes, std::size_t per_window);

/// A lane prepared for queries: its Frenet frame (centreline) and its area polygon (left boundary followed
/// by the reversed right boundary).
struct LaneGeo {
  std::size_t lane_index = 0;                   ///< into scene.map.lanes
  std::string id;
  bool bidirectional = false;
  std::optional<cf::geometry::FrenetFrame> frame;  ///< nullopt for a degenerate centreline
  Polygon2 area;
  Aabb box;
  std::vector<std::size_t> successors;    ///< indices into SceneContext::lanes() (ids not in the map are dropped)
  std::vector<std::size_t> predecessors;  ///< likewise
};

/// A lane boundary whose crossing is forbidden from at least one side.
struct BoundaryGeo {
  std::string id;                ///< "<lane id>/left" or "<lane id>/right"
  cf::geometry::IndexedPolyline line;  ///< in the lane's travel direction, indexed for the rule's queries
  cf::scene::MarkingType marking = cf::scene::MarkingType::kNone;
  Aabb box;
};

/// A stop line prepared for the stop-line rule: the segment from its first to its last point and the
/// approach direction (unit vector pointing from the approach side across the line, i.e. along the
/// controlled lanes' travel direction).
struct StopLineGeo {
  std::size_t stop_line_index = 0;  ///< into scene.map.stop_lines
  std::string id;
  Eigen::Vector2d a = Eigen::Vector2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  Eigen::Vector2d approach_dir = Eigen::Vector2d::UnitX();
  std::vector<std::size_t> lane_geo;  ///< indices into SceneContext::lanes() of the controlled lanes
};

/// A pedestrian/cyclist conflict zone: the occupied part of a crosswalk or (part of) the swept path of a crossing
/// VRU, active over a time window.
struct VruZone {
  std::string id;        ///< "crosswalk:<id>" or "swept:<agent id>"
  std::string agent_id;  ///< the VRU that makes the zone a conflict (first by id for crosswalks)
  Polygon2 polygon;      ///< convex for swept zones; the occupied part of the crosswalk otherwise
  Aabb box;
  std::int64_t t_from_us = 0;  ///< active from (inclusive; the VRU's time there minus the time buffer)
  std::int64_t t_to_us = 0;    ///< active until (inclusive)
};

/// Per-agent facts at t0.
struct AgentGeo {
  std::size_t agent_index = 0;  ///< into scene.agents
  std::string id;
  cf::scene::AgentClass cls = cf::scene::AgentClass::kVehicle;
  double speed_t0_mps = 0.0;
  cf::geometry::OrientedBox box_t0;
};

/// The agents at one sample time t (safety.ttc's table): per agents() entry, the box centre, the velocity and the
/// bounding radius hypot(half length, half width), one array per quantity so that the rule's broad phase over
/// all agents reads them in order; and the bounding box of the agent's logged boxes over the TTC projection
/// [t, t + ttc.projection_horizon_s], past the track's end swept at constant velocity.
struct AgentSampleRow {
  std::vector<double> cx, cy, vx, vy, radius;
  std::vector<double> span_min_x, span_min_y, span_max_x, span_max_y;
};

/// Precomputed per-scene geometry. Build with `SceneContext::build`; the scene must outlive nothing here
/// (all data is copied), but the context is only meaningful for the scene and thresholds it was built from.
class SceneContext {
 public:
  /// Builds everything. Agents are rolled out on the dense grid of `t.rollout` (t = k * substep_us,
  /// k = 0 .. horizon/substep) by interpolating their box-centre trajectories (clamped at the ends).
  /// Throws cf::geometry::GeometryError on invalid geometry (e.g. a self-intersecting drivable polygon)
  /// and std::invalid_argument on a rollout grid whose substep does not divide the sample step.
  static SceneContext build(const cf::scene::Scene& scene, const Thresholds& t);

  SceneContext(SceneContext&&) noexcept;
  SceneContext& operator=(SceneContext&&) noexcept;
  ~SceneContext();

  std::int64_t substep_us() const { return substep_us_; }
  std::int64_t sample_us() const { return sample_us_; }
  std::int64_t horizon_us() const { return horizon_us_; }

  const std::vector<AgentGeo>& agents() const { return agents_; }
  /// Vehicles, pedestrians and cyclists (any speed). `dynamic_agent(i)` maps track i to agents() index.
  const cf::geometry::ObstacleField& dynamic_field() const { return *dynamic_field_; }
  std::size_t dynamic_agent(std::size_t track) const { return dynamic_agents_[track]; }
  /// Static obstacles (class static_obstacle).
  const cf::geometry::ObstacleField& static_field() const { return *static_field_; }
  std::size_t static_agent(std::size_t track) const { return static_agents_[track]; }
  /// Dense box track of agents()[i] (same grid as the ego rollout).
  const cf::geometry::BoxTrack& agent_track(std::size_t i) const;
  /// Broad phase: for agents()[i], one bounding box per sample interval j (covering the dense boxes at
  /// t = j*sample .. (j+1)*sample inclusive, hence also the swept hull between them).
  const std::vector<Aabb>& agent_window_aabbs(std::size_t i) const { return windows_.at(i); }
  /// The union of agent_window_aabbs(i) (empty without windows): its distance to a box containing a set of
  /// windows is at most every window distance (safety.clearance's broad phase).
  const Aabb& agent_windows_union(std::size_t i) const { return window_unions_.at(i); }
  /// The agents at dense state k (agent_track(i).boxes[min(k, size - 1)], its velocity likewise) for every
  /// sample time k = j * sample / substep of the tracks, or nullptr when k is not one or beyond the tracks.
  /// The same values as read from the tracks (the radius is the same hypot), built once per scene.
  const AgentSampleRow* agent_sample_row(std::size_t k) const {
    const std::size_t per = static_cast<std::size_t>(sample_us_ / substep_us_);
    return k % per == 0 && k / per < sample_rows_.size() ? &sample_rows_[k / per] : nullptr;
  }

  /// nullptr when the scene has no drivable polygons.
  const cf::geometry::DrivableArea* drivable() const { return drivable_.get(); }
  /// Frenet frame of the scene's route polyline (consecutive duplicates removed); nullptr when the route has
  /// fewer than two distinct points or a non-finite one (then `route_error()` says why).
  const cf::geometry::FrenetFrame* route_frame() const { return route_frame_ ? &*route_frame_ : nullptr; }
  const std::string& route_error() const { return route_error_; }

  const std::vector<LaneGeo>& lanes() const { return lanes_; }
  /// Index into lanes() of the lane with this id, or nullopt.
  std::optional<std::size_t> lane_by_id(const std::string& id) const;
  /// Indices into lanes() of the lanes whose area contains q, ascending. Boundary-inclusive whatever the
  /// frame: q within tolerance::kOnBoundary_m of a lane outline is in that lane.
  void lanes_at(const Eigen::Vector2d& q, std::vector<std::size_t>& out) const;
  /// Among lanes containing q, the one whose direction is closest to `yaw_rad` (bidirectional lanes
  /// match either way); ties (directions within 1e-7 rad of the closest: rounding in a moved frame) broken by
  /// lane id. nullopt when q is in no lane.
  std::optional<std::size_t> best_lane_at(const Eigen::Vector2d& q, double yaw_rad) const;

  /// `lanes` (indices into lanes()) plus every lane reachable from them along successors and predecessors
  /// within `max_length_m` of lane length (lane seams: the same physical lane continued), ascending.
  std::vector<std::size_t> lane_chain(const std::vector<std::size_t>& lanes, double max_length_m) const;

  /// Vehicles and cyclists that follow the ego at t0 (reactive.hpp); empty with reactive.enabled = 0.
  const std::vector<FollowerGeo>& followers() const { return followers_; }

  const std::vector<BoundaryGeo>& boundaries() const { return boundaries_; }
  const std::vector<StopLineGeo>& stop_lines() const { return stop_lines_; }
  const std::vector<VruZone>& vru_zones() const { return vru_zones_; }

 private:
  SceneContext();
  std::int64_t substep_us_ = 0;
  std::int64_t sample_us_ = 0;
  std::int64_t horizon_us_ = 0;
  std::vector<AgentGeo> agents_;
  std::vector<cf::geometry::BoxTrack> tracks_;  ///< per agents() entry
  std::vector<std::vector<Aabb>> windows_;      ///< per agents() entry, per sample interval
  std::vector<Aabb> window_unions_;             ///< per agents() entry, the union of its windows
  std::vector<AgentSampleRow> sample_rows_;     ///< per sample time j (dense state j * sample / substep)
  void build_sample_rows(const Thresholds& t);
  std::unique_ptr<cf::geometry::ObstacleField> dynamic_field_;
  std::unique_ptr<cf::geometry::ObstacleField> static_field_;
  std::vector<std::size_t> dynamic_agents_;
  std::vector<std::size_t> static_agents_;
  /// Shared with every other scene (any thread) whose drivable polygons are identical, through a bounded
  /// process-wide cache (scene_context.cpp: 32 areas, 4 million input vertices): the union and its index
  /// are built once per distinct polygon set.
  std::shared_ptr<const cf::geometry::DrivableArea> drivable_;
  std::optional<cf::geometry::FrenetFrame> route_frame_;
  std::string route_error_;
  std::vector<LaneGeo> lanes_;
  std::vector<std::size_t> lane_order_;  ///< lanes_ indices sorted by (id, index), for lane_by_id
  /// Per lane area: its ring edges bucketed by y, so that the crossing-number test of lanes_at only visits
  /// the edges whose y-range can contain the query (the result is the same as point_in_ring's).
  struct RingIndex {
    double y_min = 0.0, y_max = -1.0, inv_h = 0.0;
    int buckets = 0;
    std::vector<int> start;  ///< CSR offsets, size buckets + 1
    std::vector<int> edges;  ///< edge i joins vertices i and i - 1 (n - 1 for i = 0), ascending per bucket
  };
  std::vector<RingIndex> lane_rings_;
  bool lane_contains(std::size_t lane, const Eigen::Vector2d& q) const;
  /// Uniform grid over the union of the lane boxes: per cell, the lanes (ascending) whose box meets the cell,
  /// so that lanes_at only tests those (same result: a lane whose box contains q is listed in q's cell).
  struct LaneGrid {
    bool enabled = false;
    Aabb box;  ///< union of the lane boxes
    int nx = 1, ny = 1;
    double inv_wx = 0.0, inv_wy = 0.0;
    std::vector<int> start;  ///< CSR offsets, size nx * ny + 1
    std::vector<int> lanes;
  };
  LaneGrid lane_grid_;
  void build_lane_grid();
  void build_crosswalk_zones(const cf::scene::Scene& scene, const Thresholds& t);
  void build_swept_path_zones(const cf::scene::Scene& scene, const Thresholds& t);
  std::vector<BoundaryGeo> boundaries_;
  std::vector<FollowerGeo> followers_;
  std::vector<StopLineGeo> stop_lines_;
  std::vector<VruZone> vru_zones_;
};

/// Crossing-number point-in-polygon test (boundary points may go either way; the polygon need not be
/// simple). Used for lane areas, which real maps do not always make simple.
bool point_in_ring(const Polygon2& ring, const Eigen::Vector2d& q);

}  // namespace cf::rules
