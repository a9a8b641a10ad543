// The inputs shared by the cue steps (lane frames, agent tracks) and their small geometric helpers.
#include <algorithm>
#include <cmath>

#include "cf/geometry/polygon.hpp"
#include "cue_steps.hpp"

namespace cf::core::cues {
namespace {

std::vector<AgentSample> sample_agent(const scene::Agent& a, std::int64_t horizon_us, std::int64_t step_us) {
  std::vector<AgentSample> out;
  if (a.trajectory.empty()) return out;
  for (std::int64_t t = 0; t <= horizon_us; t += step_us)
    out.push_back({t, scene::interpolate_pose(a.trajectory, t), scene::interpolate_speed(a.trajectory, t)});
  return out;
}

}  // namespace

CueInputs make_inputs(const scene::Scene& scene, const CueOptions& opt) {
  CueInputs in{scene, opt, {}, {}};
  for (const auto& lane : scene.map.lanes) {
    Polyline2 cl = geometry::dedupe_polyline(lane.centerline);
    if (cl.size() >= 2) in.lane_frames.emplace(lane.id, geometry::FrenetFrame(cl));
  }
  for (const auto& a : scene.agents) {
    AgentTrack t{&a, sample_agent(a, opt.horizon_us, opt.step_us), 0.0};
    if (t.samples.empty()) continue;
    for (const auto& s : t.samples) t.max_speed = std::max(t.max_speed, std::abs(s.speed));
    in.agents.push_back(std::move(t));
  }
  return in;
}

Eigen::Vector2d heading_dir(double yaw) { return {std::cos(yaw), std::sin(yaw)}; }

Eigen::Vector2d ego_centre(const SceneCues& c) {
  return c.ego_pose.position + c.footprint.ref_to_center_m * heading_dir(c.ego_pose.yaw_rad);
}

double lane_half_width(const scene::Lane& lane, const Eigen::Vector2d& q, double fallback) {
  if (lane.left.polyline.size() < 2 || lane.right.polyline.size() < 2) return fallback;
  const double w = geometry::point_polyline_distance(q, lane.left.polyline) +
                   geometry::point_polyline_distance(q, lane.right.polyline);
  return w > 0.5 ? 0.5 * w : fallback;
}

bool is_standing_obstacle(const AgentTrack& a, const CueOptions& opt) {
  const bool stopped = a.max_speed < opt.stopped_speed_mps;
  return a.agent->cls == scene::AgentClass::kStaticObstacle || (a.agent->cls == scene::AgentClass::kVehicle && stopped);
}

double ego_lane_half_width(const SceneCues& c) {
  return c.ego_lane ? c.ego_lane->half_width_m : c.options.default_lane_half_width_m;
}

}  // namespace cf::core::cues
