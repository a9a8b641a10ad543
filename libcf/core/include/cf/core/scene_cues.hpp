#pragma once
// Scene cues: the per-scene facts that activate instruction classes (Algorithm 1, line 2: route direction,
// adjacent-lane reachability, obstacle layout, front gap, speed limit, traffic-light state, stop lines,
// pedestrian/cyclist conflicts) and that the candidate planner builds on.
//
// Computed once per scene by `compute_scene_cues`, a pure function of the Scene. All positions are in the
// scene's world frame; arc lengths `*_s_m` are along the route path (`SceneCues::route_path`), measured from
// that path's start; gaps are bumper to bumper along the path. Times are microseconds relative to t0.

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "cf/base/pose.hpp"
#include "cf/core/instruction_library.hpp"
#include "cf/geometry/frenet.hpp"
#include "cf/scene/scene.hpp"

namespace cf::core {

/// Options of the cue computation (all defaults are this module's choices; the paper gives none).
struct CueOptions {
  std::int64_t horizon_us = 4'000'000;  ///< paper: 4.0 s rollout horizon
  std::int64_t step_us = 100'000;       ///< sampling of agent predictions for corridor/conflict tests
  double lookahead_m = 80.0;            ///< obstacles, leaders, stop lines, conflicts are searched this far ahead
  double path_min_length_m = 160.0;     ///< the route path is extended along successors to at least this
  double ego_lane_max_heading_error_rad = 1.0472;  ///< 60 deg: heading consistency for the ego lane
  double ego_lane_lateral_tolerance_m = 0.5;       ///< ego centre may lie this far outside the lane half width
  double default_lane_half_width_m = 1.75;         ///< when the boundaries are missing
  double stopped_speed_mps = 0.5;        ///< a vehicle slower than this over the horizon counts as stopped
  double corridor_longitudinal_margin_m = 5.0;     ///< extra length of the transition corridor, front and rear
  double corridor_rear_time_gap_s = 1.0;  ///< corridor extends this time gap times the agent speed behind
  double bypass_lateral_clearance_m = 0.8;         ///< side clearance wanted when passing an obstacle
  double bypass_longitudinal_margin_m = 10.0;      ///< bypass band extends this far before/after the obstacle
  double vru_path_margin_m = 1.0;        ///< a VRU within ego half width + this of the path conflicts
  /// a cyclist on a crosswalk conflicts only while its heading crosses the ego's by more than this
  /// (cf::scene::uses_crosswalk; the rule's pedestrian_conflict.crossing_min_angle_rad)
  double vru_crossing_min_angle_rad = scene::kVruCrossingMinAngle_rad;
  double turn_reach_extra_m = 20.0;      ///< turns are "upcoming" within nominal speed * horizon + this
};

/// The ego lane, from projecting the footprint centre onto lane centrelines.
struct EgoLane {
  std::string lane_id;
  double s_m = 0.0;                ///< arc length on the lane's own centreline
  double d_m = 0.0;                ///< signed lateral offset of the footprint centre (left positive)
  double heading_error_rad = 0.0;  ///< ego yaw minus lane heading, wrapped
  double half_width_m = 1.75;      ///< lane half width at the projection
};

/// One lane of the route path (a chain of centrelines), with its arc-length interval on the path.
struct PathLane {
  std::string lane_id;
  double s_begin_m = 0.0;
  double s_end_m = 0.0;
};

/// A turn of the route path through a junction (or announced by a route command).
struct Turn {
  std::string direction;   ///< "left", "right" or "uturn"
  double s_m = 0.0;        ///< where the turn starts on the route path
  double distance_m = 0.0; ///< from the ego reference point along the path (may be negative: in the turn)
  std::optional<std::string> lane_id;      ///< the connecting lane, when known
  std::optional<std::string> junction_id;
};

/// A connecting lane that leaves the last route lane before the next junction.
struct JunctionOption {
  std::string lane_id;
  std::string turn;       ///< "straight", "left", "right", "uturn" or "" when unknown
  bool on_route = false;  ///< the route path takes it
  double distance_m = 0.0;  ///< from the ego reference point to its start along the path
  /// World path taking this option: the route path up to the junction, this lane, then its successors.
  Polyline2 path;
};

/// The lane beside the ego on one side: the neighbour recorded by the ego lane, or across a lane seam by the
/// path lane the front bumper has reached or a predecessor the rear is still on, followed along its own
/// successors / predecessors to the lane beside the ego centre.
struct AdjacentLane {
  bool exists = false;             ///< a neighbour is recorded and present in the map
  std::string lane_id;
  bool same_direction = true;
  bool is_driving = false;         ///< lane type driving (or bidirectional)
  scene::MarkingType marking = scene::MarkingType::kNone;  ///< boundary on that side of the lane whose record was used
  bool marking_crossable = false;  ///< crossing from the ego lane's side is allowed
  bool reachable = false;          ///< exists, same direction, driving, crossable
  double offset_m = 0.0;           ///< signed lateral offset of its centreline from the route path at the ego
  double half_width_m = 1.75;
  bool corridor_free = false;      ///< no agent predicted in the transition corridor over the horizon
  std::optional<std::string> corridor_blocker;   ///< first agent (by id) found in the corridor
  std::optional<std::string> approaching_from_behind;  ///< nearest faster vehicle behind the ego in that lane
  /// Sampled time after which the corridor stays free (nullopt when it never clears within the horizon or
  /// was free from the start).
  std::optional<std::int64_t> corridor_clear_us;
  /// A static obstacle or stopped vehicle in that lane ahead of the ego (within the lookahead), by gap.
  std::optional<std::string> blocked_by;
  /// The neighbour's centreline chained along its successors (world frame), for lane-change targets.
  Polyline2 path;
};

/// A static obstacle or stopped vehicle occupying the ego lane ahead.
struct Obstacle {
  std::string agent_id;
  scene::AgentClass cls = scene::AgentClass::kStaticObstacle;
  double s_rear_m = 0.0;   ///< path arc length of its rear edge
  double s_front_m = 0.0;  ///< path arc length of its front edge
  double gap_m = 0.0;      ///< ego front bumper to its rear edge
  double d_left_m = 0.0;   ///< lateral extent on the path: left edge offset
  double d_right_m = 0.0;  ///< right edge offset
  bool left_bypass_free = false;   ///< the band to its left (ego width + clearances) is free and drivable
  bool right_bypass_free = false;
};

/// The nearest vehicle or cyclist ahead in the ego lane (its band: the half width of the route-path lane at
/// the agent, so a successor of the ego lane counts with its own width).
struct Leader {
  std::string agent_id;
  double gap_m = 0.0;       ///< ego front bumper to its rear edge, along the path
  double speed_mps = 0.0;   ///< current speed
  double s_rear_m = 0.0;
  double s_front_m = 0.0;
  bool stopped = false;
  /// Predicted rear-edge arc length and speed every CueOptions::step_us from 0 to the horizon.
  std::vector<double> s_rear_m_at;
  std::vector<double> speed_mps_at;
};

/// The first stop line the route path crosses ahead of the ego front bumper.
struct StopLineAhead {
  std::string stop_line_id;
  scene::StopControl control = scene::StopControl::kSignal;
  std::optional<std::string> signal_id;
  double s_m = 0.0;         ///< where the route path crosses the line
  double distance_m = 0.0;  ///< from the ego FRONT BUMPER to the line (negative: the bumper is past it)
  scene::SignalState state_now = scene::SignalState::kUnknown;
  /// Signal state every CueOptions::step_us from 0 to the horizon (empty for stop signs / yield lines).
  std::vector<scene::SignalState> states;
  bool red_now = false;            ///< red or yellow at t0
  bool red_within_horizon = false; ///< red or yellow at any sampled time
  bool requires_stop = false;      ///< red/yellow at t0, or a stop sign
  std::optional<std::int64_t> green_at_us;  ///< first sampled time it is green after being red/yellow
};

enum class ConflictKind { kCrosswalk, kVruPath, kZone };
const char* to_string(ConflictKind k);

/// Another road user whose predicted motion meets the ego path ahead within the horizon.
struct Conflict {
  ConflictKind kind = ConflictKind::kCrosswalk;
  std::string agent_id;
  std::string area_id;       ///< crosswalk or zone id; empty for a bare VRU path
  scene::AgentClass cls = scene::AgentClass::kPedestrian;
  double s_begin_m = 0.0;    ///< where the ego path enters the conflict area
  double s_end_m = 0.0;
  double distance_m = 0.0;   ///< ego front bumper to s_begin_m
  std::int64_t t_first_us = 0;  ///< first sampled time the agent occupies it
  std::int64_t t_last_us = 0;   ///< last sampled time (== horizon when it stays)
};

/// All cues of one scene. Refers to nothing in the scene by pointer: copy freely.
struct SceneCues {
  CueOptions options;
  std::string scene_id;
  Pose2 ego_pose;             ///< reference point at t0
  double ego_speed_mps = 0.0;
  double ego_accel_mps2 = 0.0;
  scene::Footprint footprint;
  std::optional<EgoLane> ego_lane;
  /// The route-consistent path: the ego lane's centreline chained along route successors (or the route
  /// polyline when the ego lane is unknown, or a straight line along the ego heading without a route).
  geometry::FrenetFrame route_path{Polyline2{Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 0)}};
  std::string route_path_source;      ///< "lanes", "route_polyline" or "ego_heading"
  std::vector<PathLane> path_lanes;   ///< empty unless route_path_source == "lanes"
  /// Distance from the ego reference point to the end of the ego lane chain when it ends (no successor)
  /// within the lookahead, or to the end of the first lane of the chain whose successor is shared with its
  /// neighbour's successors (a join): the ego lane at any distance, a later lane when within the lookahead.
  std::optional<double> lane_end_distance_m;
  double ego_s_m = 0.0;       ///< reference point on route_path
  double ego_d_m = 0.0;
  double ego_heading_error_rad = 0.0;  ///< ego yaw minus path heading at ego_s_m
  std::vector<Turn> turns;             ///< ahead (or in progress), nearest first
  std::vector<JunctionOption> junction_options;  ///< at the next junction, by lane id
  AdjacentLane left;
  AdjacentLane right;
  std::vector<Obstacle> obstacles;     ///< ahead in the ego lane, nearest first
  std::optional<Leader> leader;
  double front_gap_m = std::numeric_limits<double>::infinity();  ///< to the nearest agent ahead in lane
  std::optional<double> speed_limit_mps;
  std::optional<StopLineAhead> stop_line;
  std::vector<Conflict> conflicts;     ///< nearest first (by s_begin_m, then agent id)
  double nominal_speed_mps = 0.0;      ///< current speed bounded by the speed limit
  double max_path_curvature_inv_m = 0.0;  ///< |curvature| of route_path over the reach ahead

  /// Path arc length of the ego front bumper at t0.
  double ego_front_s_m() const { return ego_s_m + footprint.ref_to_center_m + 0.5 * footprint.length_m; }
  bool has_pedestrian_conflict() const;
  /// True when the stop line ahead requires stopping within the horizon (red/yellow now or later, stop sign).
  bool stop_line_relevant() const;
};

/// Computes the cues. Never throws on well-formed scenes (as validated by the reader); lanes with fewer than
/// two distinct centreline points are ignored.
SceneCues compute_scene_cues(const scene::Scene& scene, const CueOptions& options = {});

/// Centreline chain of the given lanes (consecutive duplicate joints removed). Unknown ids are skipped.
Polyline2 chain_centerlines(const scene::Scene& scene, const std::vector<std::string>& lane_ids);

/// The lane sequence from `start_lane` following successors: prefers successors listed in the route's
/// lane ids, then those whose turn equals `preferred_turn` (when given), then the one closest to the route
/// polyline, then the smallest id; stops at `min_length_m` of accumulated length, a dead end or a loop.
std::vector<std::string> follow_successors(const scene::Scene& scene, const std::string& start_lane,
                                           double min_length_m,
                                           const std::optional<std::string>& preferred_turn = std::nullopt);

}  // namespace cf::core
