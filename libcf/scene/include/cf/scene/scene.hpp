#pragma once
// cf::scene — the source-agnostic scene model. Plain value types, no algorithms beyond lookups.
//
// One Scene = one decision time t0 of one ego vehicle.
//  * Frame: right-handed metric world frame of the source (x east/forward, y north/left), yaw CCW in rad.
//    Readers convert into it (CARLA's left-handed frame: y -> -y, yaw -> -yaw).
//  * Time: std::int64_t microseconds relative to t0 (t_us = 0 is the decision time; history is negative).
//  * Poses of boxes (ego and agents) are the BOX CENTRE unless stated otherwise.
//  * Collections are kept sorted by id (readers sort; `sort_by_id` helps) so outputs are deterministic.

#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "cf/base/pose.hpp"

namespace cf::scene {

inline constexpr std::int64_t kMicrosPerSecond = 1'000'000;
inline constexpr std::int64_t seconds_to_us(double s) { return static_cast<std::int64_t>(s * 1e6 + (s >= 0 ? 0.5 : -0.5)); }
inline constexpr double us_to_seconds(std::int64_t t_us) { return static_cast<double>(t_us) * 1e-6; }

// ---------------------------------------------------------------------------------------------------------
// Trajectories

/// A timestamped sequence of poses and speeds: a struct of aligned arrays (t_us, pose, speed_mps, valid).
/// `t_us` strictly increasing. `speed_mps` is the signed speed along the heading `pose[i].yaw_rad`.
/// `valid[i] == false` marks a gap in a log (the sample is present but must not be used).
struct Trajectory {
  std::vector<std::int64_t> t_us;
  std::vector<Pose2> pose;
  std::vector<double> speed_mps;
  std::vector<bool> valid;  ///< empty means "all valid"

  std::size_t size() const { return t_us.size(); }
  bool empty() const { return t_us.empty(); }
  bool is_valid(std::size_t i) const { return valid.empty() || valid[i]; }
  void push_back(std::int64_t t, const Pose2& p, double v, bool ok = true) {
    if (!valid.empty() || !ok) valid.resize(t_us.size(), true);
    t_us.push_back(t);
    pose.push_back(p);
    speed_mps.push_back(v);
    if (!valid.empty()) valid.push_back(ok);
  }
};

/// Linear interpolation of a trajectory at time t (yaw interpolated along the shortest arc).
/// Clamps to the first/last sample outside the covered interval. Precondition: !traj.empty().
Pose2 interpolate_pose(const Trajectory& traj, std::int64_t t_us);
double interpolate_speed(const Trajectory& traj, std::int64_t t_us);

// ---------------------------------------------------------------------------------------------------------
// Ego

/// Rectangular vehicle footprint. The scene's ego poses are of the REFERENCE POINT (e.g. rear axle or
/// GNSS antenna); the box centre is `ref_to_center_m` metres ahead of it along the heading (0 when the
/// reference point is the centre).
struct Footprint {
  double length_m = 4.8;
  double width_m = 2.0;
  double ref_to_center_m = 0.0;
};

/// One ego state sample.
struct EgoState {
  std::int64_t t_us = 0;
  Pose2 pose;                  ///< reference point
  double speed_mps = 0.0;      ///< along heading
  double accel_mps2 = 0.0;     ///< longitudinal
  double yaw_rate_radps = 0.0;
};

struct Ego {
  std::string id = "ego";
  Footprint footprint;
  /// Oldest first; the last sample is at t_us == 0 (the decision time). At least 4 samples at 2 Hz.
  std::vector<EgoState> history;
  /// Logged expert future of the reference point, t_us > 0, covering up to 4.0 s, when the source has it.
  std::optional<Trajectory> expert_future;

  const EgoState& current() const { return history.back(); }
};

// ---------------------------------------------------------------------------------------------------------
// Route

struct Route {
  Polyline2 polyline;                 ///< world frame, in driving order, starting near the ego
  std::vector<std::string> lane_ids;  ///< lanes along the route, in order, where known (may be empty)
  /// High-level commands along the route (CARLA RoadOption style: "follow", "left", "right", "straight",
  /// "change_left", "change_right"), each with the route arc length (m) where it applies.
  struct Command {
    double s_m = 0.0;
    std::string command;
  };
  std::vector<Command> commands;
};

// ---------------------------------------------------------------------------------------------------------
// Map

/// Painted marking / physical boundary type of a lane boundary.
/// For the mixed types the boundary polyline is taken in the lane's travel direction and the FIRST word is
/// the line on the LEFT of the polyline, the second the line on the RIGHT:
///   kSolidDashed: solid on the left side, dashed on the right side of the boundary polyline.
/// Crossing is forbidden when the line on the side the vehicle starts from is solid (see
/// `crossing_forbidden`).
enum class MarkingType {
  kNone,
  kDashed,
  kSolid,
  kDoubleSolid,
  kDoubleDashed,
  kSolidDashed,
  kDashedSolid,
  kBottsDots,
  kRoadEdge,  ///< curb / edge of the paved road: never crossable
};

/// True when crossing a boundary of `type` from the given side (`from_left`: the vehicle starts on the
/// left of the boundary polyline) is forbidden.
constexpr bool crossing_forbidden(MarkingType type, bool from_left) {
  switch (type) {
    case MarkingType::kSolid:
    case MarkingType::kDoubleSolid:
    case MarkingType::kRoadEdge:
      return true;
    case MarkingType::kSolidDashed:
      return from_left;   // solid line is on the left side
    case MarkingType::kDashedSolid:
      return !from_left;  // solid line is on the right side
    default:
      return false;
  }
}

struct Boundary {
  Polyline2 polyline;  ///< same direction as the lane centreline
  MarkingType marking = MarkingType::kNone;
};

enum class LaneType { kDriving, kShoulder, kParking, kBidirectional, kBiking, kSidewalk, kRestricted, kOther };

/// Neighbour relation: the lane beside this one, and whether it runs in the same direction.
struct Neighbor {
  std::string lane_id;
  bool same_direction = true;
};

/// A lane. The centreline is ordered in the travel direction (for bidirectional lanes: the digitisation
/// direction, with `bidirectional = true`).
struct Lane {
  std::string id;
  LaneType type = LaneType::kDriving;
  Polyline2 centerline;
  Boundary left;   ///< left boundary, looking along the travel direction
  Boundary right;  ///< right boundary
  bool bidirectional = false;
  std::optional<double> speed_limit_mps;
  std::vector<std::string> successors;
  std::vector<std::string> predecessors;
  std::optional<Neighbor> left_neighbor;
  std::optional<Neighbor> right_neighbor;
  std::optional<std::string> junction_id;  ///< set for lanes inside a junction (connecting lanes)
  /// Turn direction of a connecting lane inside a junction, when known: "straight", "left", "right", "uturn".
  std::optional<std::string> turn;
};

enum class ZoneKind { kJunction, kConflict };

/// A junction or other conflict area (where paths of different lanes overlap).
struct ConflictZone {
  std::string id;
  ZoneKind kind = ZoneKind::kJunction;
  Polygon2 polygon;
};

struct Crosswalk {
  std::string id;
  Polygon2 polygon;
};

enum class SignalState { kRed, kYellow, kGreen, kOff, kUnknown };

/// A traffic signal with a piecewise-constant state over time: `states[i].state` holds from
/// `states[i].t_us` until the next entry; before the first entry the state is kUnknown.
struct Signal {
  std::string id;
  struct Phase {
    std::int64_t t_us = 0;
    SignalState state = SignalState::kUnknown;
  };
  std::vector<Phase> states;
  std::vector<std::string> controlled_lanes;
  std::optional<Pose2> position;  ///< where the head stands, when known (informative)

  SignalState state_at(std::int64_t t_us) const;
};

enum class StopControl { kSignal, kStopSign, kYield };

/// A stop line: a segment (or short polyline) across the lane(s) it controls.
struct StopLine {
  std::string id;
  Polyline2 line;
  std::vector<std::string> lane_ids;
  StopControl control = StopControl::kSignal;
  std::optional<std::string> signal_id;  ///< required when control == kSignal
};

struct Map {
  std::string name;  ///< e.g. "Town05"; informative
  std::vector<Lane> lanes;                   ///< sorted by id
  std::vector<PolygonWithHoles2> drivable;   ///< union = drivable area
  std::vector<ConflictZone> zones;           ///< sorted by id
  std::vector<Crosswalk> crosswalks;         ///< sorted by id
  std::vector<StopLine> stop_lines;          ///< sorted by id
  std::vector<Signal> signals;               ///< sorted by id

  const Lane* find_lane(const std::string& id) const;
  const Signal* find_signal(const std::string& id) const;
};

// ---------------------------------------------------------------------------------------------------------
// Agents

enum class AgentClass { kVehicle, kPedestrian, kCyclist, kStaticObstacle };

/// Vulnerable road users: pedestrians and cyclists.
inline bool is_vru(AgentClass c) { return c == AgentClass::kPedestrian || c == AgentClass::kCyclist; }

/// Default of the angle beyond which a VRU's heading crosses the ego's (vru.pedestrian_conflict's
/// `crossing_min_angle_rad`, the cues' `vru_crossing_min_angle_rad`): 30 deg.
inline constexpr double kVruCrossingMinAngle_rad = std::numbers::pi / 6.0;

/// True when `yaw_rad` crosses `ref_yaw_rad`: it differs by more than `min_angle_rad` from both the same and
/// the opposite direction (so the direction of travel along a box axis does not matter).
inline bool crosses_heading(double yaw_rad, double ref_yaw_rad, double min_angle_rad) {
  const double diff = std::abs(wrap_angle(yaw_rad - ref_yaw_rad));
  return diff > min_angle_rad && diff < std::numbers::pi - min_angle_rad;
}

/// Whether a VRU state on a crosswalk takes part in that crosswalk's conflict (docs/rules.md,
/// vru.pedestrian_conflict zone (a), and the planner's crosswalk cue): a pedestrian always; a cyclist only while
/// its heading crosses the ego's heading at t0. A cyclist riding along the carriageway over a crosswalk (beside
/// the ego, or waiting at the stop line next to it) is a road user like a car, not a crosswalk user.
inline bool uses_crosswalk(AgentClass cls, double yaw_rad, double ego_yaw_rad, double min_angle_rad) {
  return cls != AgentClass::kCyclist || crosses_heading(yaw_rad, ego_yaw_rad, min_angle_rad);
}

struct Agent {
  std::string id;
  AgentClass cls = AgentClass::kVehicle;
  double length_m = 4.5;  ///< box extent along the heading
  double width_m = 1.8;
  /// Box-centre trajectory covering at least t = 0 .. 4 s. The first sample is at t_us <= 0.
  Trajectory trajectory;
  /// True when (part of) the trajectory is a prediction rather than observed/logged motion. Readers that
  /// only have a current state fill a constant-velocity prediction and set this.
  bool predicted = false;
};

// ---------------------------------------------------------------------------------------------------------
// Sensors and the scene

/// A reference to a sensor frame (e.g. a camera image) carried through untouched.
struct SensorRef {
  std::string channel;  ///< e.g. "rgb_front"
  std::int64_t t_us = 0;
  std::string path;
};

struct Scene {
  std::string id;                ///< unique within a dataset, e.g. "Town05_Route12_00040"
  std::string source = "native"; ///< "native", "bench2drive", "sumo", "commonroad", ...
  std::int64_t t0_us = 0;        ///< absolute time of the decision in the source's clock (informative)
  Ego ego;
  Route route;
  Map map;
  std::vector<Agent> agents;     ///< sorted by id
  std::vector<SensorRef> sensors;
  std::map<std::string, std::string> meta;  ///< free-form provenance (town, weather, scenario, ...)

  const Agent* find_agent(const std::string& id) const;
};

/// Constant-velocity prediction of an agent from its current state, sampled every `step_us` up to
/// `horizon_us` (inclusive), starting at t = 0.
Trajectory constant_velocity_prediction(const Pose2& pose, double speed_mps, std::int64_t horizon_us,
                                        std::int64_t step_us);

/// Sorts every id-keyed collection of the scene (lanes, zones, crosswalks, stop lines, signals, agents).
void sort_by_id(Scene& scene);

// String names of enums (stable, used by the native format and outputs).
const char* to_string(MarkingType t);
const char* to_string(LaneType t);
const char* to_string(ZoneKind k);
const char* to_string(SignalState s);
const char* to_string(StopControl c);
const char* to_string(AgentClass c);
std::optional<MarkingType> marking_type_from_string(const std::string& s);
std::optional<LaneType> lane_type_from_string(const std::string& s);
std::optional<ZoneKind> zone_kind_from_string(const std::string& s);
std::optional<SignalState> signal_state_from_string(const std::string& s);
std::optional<StopControl> stop_control_from_string(const std::string& s);
std::optional<AgentClass> agent_class_from_string(const std::string& s);

}  // namespace cf::scene
