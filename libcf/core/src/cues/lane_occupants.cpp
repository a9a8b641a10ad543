// Occupants of the ego lane ahead: the leader (nearest vehicle or cyclist), the obstacles (static obstacles
// and stopped vehicles), the front gap, and the bypass bands beside each obstacle.
#include <algorithm>
#include <cmath>

#include "cue_steps.hpp"

namespace cf::core::cues {
namespace {

using scene::AgentClass;

/// Half extents of an agent box along and across the path, for a heading error `herr` to the path.
struct AlongAcross {
  double half_along, half_across;
};
AlongAcross box_extents(const scene::Agent& a, double herr) {
  return {0.5 * (std::abs(std::cos(herr)) * a.length_m + std::abs(std::sin(herr)) * a.width_m),
          0.5 * (std::abs(std::sin(herr)) * a.length_m + std::abs(std::cos(herr)) * a.width_m)};
}

/// The leader's predicted rear-edge arc length and speed along the path at every sample.
Leader make_leader(const geometry::FrenetFrame& path, const AgentTrack& t, double gap, double s_rear, double s_front,
                   bool stopped) {
  const scene::Agent& a = *t.agent;
  Leader l{a.id, gap, t.samples.front().speed, s_rear, s_front, stopped, {}, {}};
  for (const auto& smp : t.samples) {
    const geometry::FrenetPoint p = path.project(smp.pose.position);
    const double he = wrap_angle(smp.pose.yaw_rad - path.heading_at(p.s_m));
    l.s_rear_m_at.push_back(p.s_m - box_extents(a, he).half_along);
    l.speed_mps_at.push_back(std::max(0.0, smp.speed * std::cos(he)));
  }
  return l;
}

/// Whether the band [band_lo, band_hi] across the path, from before the obstacle to after it (the bypass
/// margins), stays free of every other agent over the horizon, and fits in the room on that side.
bool bypass_band_free(const CueInputs& in, const SceneCues& c, const Obstacle& o, Side side) {
  const CueOptions& opt = in.opt;
  const double ego_half_w = 0.5 * c.footprint.width_m;
  const double sign = side == Side::kLeft ? 1.0 : -1.0;
  const double edge = side == Side::kLeft ? o.d_left_m : o.d_right_m;
  const double band_lo = std::min(edge, edge + sign * (2.0 * ego_half_w + 2.0 * opt.bypass_lateral_clearance_m));
  const double band_hi = std::max(edge, edge + sign * (2.0 * ego_half_w + 2.0 * opt.bypass_lateral_clearance_m));
  // Room: inside the ego lane, or the neighbour lane on that side exists (lane borrowing).
  const AdjacentLane& adj = side == Side::kLeft ? c.left : c.right;
  const double outer = side == Side::kLeft ? band_hi : -band_lo;
  const double room = ego_lane_half_width(c) + (adj.exists && adj.is_driving ? 2.0 * adj.half_width_m : 0.0);
  if (!(outer <= room)) return false;
  for (const auto& t : in.agents) {
    if (t.agent->id == o.agent_id) continue;
    for (const auto& smp : t.samples) {
      const geometry::FrenetPoint ap = c.route_path.project(smp.pose.position);
      const double ha = 0.5 * std::max(t.agent->width_m, t.agent->length_m);
      if (ap.d_m + ha < band_lo || ap.d_m - ha > band_hi) continue;
      if (ap.s_m + ha < o.s_rear_m - opt.bypass_longitudinal_margin_m ||
          ap.s_m - ha > o.s_front_m + opt.bypass_longitudinal_margin_m)
        continue;
      return false;
    }
  }
  return true;
}

}  // namespace

double own_lane_half_width(const CueInputs& in, const SceneCues& c, double s) {
  for (const auto& pl : c.path_lanes) {
    if (s < pl.s_begin_m || s > pl.s_end_m) continue;
    if (const scene::Lane* l = in.scene.map.find_lane(pl.lane_id))
      return lane_half_width(*l, c.route_path.point_at(s), ego_lane_half_width(c));
  }
  return ego_lane_half_width(c);
}

// An agent at t0 whose box overlaps the band of the ego's own lane chain (the half width of the path lane
// at the agent: the ego lane or the successor it continues into), with its rear edge ahead of the ego front
// bumper (0.1 m tolerance) and within the lookahead.
void find_leader_and_obstacles(const CueInputs& in, SceneCues& c) {
  const geometry::FrenetFrame& path = c.route_path;
  const double front_s = c.ego_front_s_m();
  const double s_max = c.ego_s_m + in.opt.lookahead_m;
  for (const auto& t : in.agents) {
    const scene::Agent& a = *t.agent;
    const AgentSample& s0 = t.samples.front();
    const geometry::FrenetPoint fp = path.project(s0.pose.position);
    if (fp.s_m < front_s - 0.5 * a.length_m || fp.s_m > s_max) continue;
    const AlongAcross ext = box_extents(a, wrap_angle(s0.pose.yaw_rad - path.heading_at(fp.s_m)));
    const bool in_lane = std::abs(fp.d_m) - ext.half_across < own_lane_half_width(in, c, fp.s_m);
    if (!in_lane) continue;
    const double s_rear = fp.s_m - ext.half_along;
    if (s_rear < front_s - 0.1) continue;  // overlapping/behind the bumper: not "ahead"
    const double gap = s_rear - front_s;
    c.front_gap_m = std::min(c.front_gap_m, gap);
    const bool stopped = t.max_speed < in.opt.stopped_speed_mps;
    if (is_standing_obstacle(t, in.opt)) {
      Obstacle o;
      o.agent_id = a.id;
      o.cls = a.cls;
      o.s_rear_m = s_rear;
      o.s_front_m = fp.s_m + ext.half_along;
      o.gap_m = gap;
      o.d_left_m = fp.d_m + ext.half_across;
      o.d_right_m = fp.d_m - ext.half_across;
      c.obstacles.push_back(o);
    }
    if ((a.cls == AgentClass::kVehicle || a.cls == AgentClass::kCyclist) && (!c.leader || gap < c.leader->gap_m))
      c.leader = make_leader(path, t, gap, s_rear, fp.s_m + ext.half_along, stopped);
  }
  std::sort(c.obstacles.begin(), c.obstacles.end(), [](const Obstacle& a, const Obstacle& b) {
    return a.gap_m != b.gap_m ? a.gap_m < b.gap_m : a.agent_id < b.agent_id;
  });
}

void find_bypass_bands(const CueInputs& in, SceneCues& c) {
  for (auto& o : c.obstacles) {
    o.left_bypass_free = bypass_band_free(in, c, o, Side::kLeft);
    o.right_bypass_free = bypass_band_free(in, c, o, Side::kRight);
  }
}

}  // namespace cf::core::cues
