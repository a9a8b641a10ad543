#pragma once
// Private: the steps of compute_scene_cues (scene_cues.cpp), one cue family per file in this folder.
//
// compute_scene_cues runs them in the order declared here; each step reads the scene (through CueInputs)
// and the cues the earlier steps filled in, and fills in its own fields of SceneCues:
//   ego_lane.cpp        ego state, ego lane, route path and the ego's Frenet state on it, lane end / join,
//                       speed limit and nominal speed, path curvature
//   turns.cpp           turns along the route path and the options at the next junction
//   lane_occupants.cpp  leader and obstacles in the ego lane ahead, bypass bands beside the obstacles
//   adjacent_lanes.cpp  the lanes beside the ego lane: reachability, path, transition corridor
//   stop_line.cpp       the first stop line the route path crosses ahead, with its signal states
//   conflicts.cpp       pedestrian / cyclist conflicts and occupied conflict zones on the path ahead

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cf/core/scene_cues.hpp"
#include "cf/geometry/frenet.hpp"
#include "cf/scene/scene.hpp"

namespace cf::core::cues {

/// One sample of an agent's prediction.
struct AgentSample {
  std::int64_t t_us;
  Pose2 pose;
  double speed;
};

/// An agent with its prediction sampled every CueOptions::step_us from 0 to the horizon.
struct AgentTrack {
  const scene::Agent* agent;
  std::vector<AgentSample> samples;  ///< never empty
  double max_speed = 0.0;            ///< largest |speed| over the samples
};

/// What every step reads besides the cues: the scene, the options, the lane frames and the agent tracks.
struct CueInputs {
  const scene::Scene& scene;
  const CueOptions& opt;
  std::map<std::string, geometry::FrenetFrame> lane_frames;  ///< lanes with >= 2 distinct centreline points
  std::vector<AgentTrack> agents;                            ///< scene order; agents without a trajectory left out
};

/// Lane frames and agent tracks of the scene.
CueInputs make_inputs(const scene::Scene& scene, const CueOptions& opt);

// ---- Shared geometry of the steps.
Eigen::Vector2d heading_dir(double yaw);
/// Footprint centre of the ego at t0.
Eigen::Vector2d ego_centre(const SceneCues& c);
/// Lane half width at q from its boundaries (or `fallback` when they are missing or degenerate).
double lane_half_width(const scene::Lane& lane, const Eigen::Vector2d& q, double fallback);
/// A static obstacle, or a vehicle that stays slower than CueOptions::stopped_speed_mps.
bool is_standing_obstacle(const AgentTrack& a, const CueOptions& opt);
/// Half width of the ego lane at the ego (the default when the ego lane is unknown).
double ego_lane_half_width(const SceneCues& c);

// ---- ego_lane.cpp
void read_ego_state(const scene::Scene& scene, SceneCues& c);
void find_ego_lane(const CueInputs& in, SceneCues& c);
void build_route_path(const CueInputs& in, SceneCues& c);
void project_ego_on_path(SceneCues& c);
void find_lane_end(const CueInputs& in, SceneCues& c);
void find_speed_limit(const CueInputs& in, SceneCues& c);
void measure_path_curvature(const CueInputs& in, SceneCues& c);

// ---- turns.cpp
void find_turns(const CueInputs& in, SceneCues& c);

// ---- lane_occupants.cpp
/// Half width of the ego's own lane at route-path arc length s: the path lane covering s (the ego lane or
/// a successor along the path), measured at the path point; the ego lane's half width off the lane chain.
double own_lane_half_width(const CueInputs& in, const SceneCues& c, double s);
void find_leader_and_obstacles(const CueInputs& in, SceneCues& c);
void find_bypass_bands(const CueInputs& in, SceneCues& c);

// ---- adjacent_lanes.cpp
AdjacentLane adjacent_lane(const CueInputs& in, const SceneCues& c, Side side);

// ---- stop_line.cpp
void find_stop_line(const CueInputs& in, SceneCues& c);

// ---- conflicts.cpp
void find_conflicts(const CueInputs& in, SceneCues& c);

}  // namespace cf::core::cues
