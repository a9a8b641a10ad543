// Conflict cues: pedestrians / cyclists on a crosswalk the path crosses, VRUs whose prediction meets the
// path band elsewhere, and vehicles occupying a conflict zone the path crosses, nearest first.
#include <algorithm>
#include <cmath>
#include <limits>

#include "cf/geometry/polygon.hpp"
#include "cue_steps.hpp"

namespace cf::core::cues {
namespace {

using scene::AgentClass;

/// Interval of path arc lengths in [s_from, s_to] where a band of half width `half_w` around the path
/// touches the polygon (sampled every 0.5 m), or nullopt.
std::optional<std::pair<double, double>> path_polygon_interval(const geometry::FrenetFrame& path,
                                                               const Polygon2& poly, double s_from,
                                                               double s_to, double half_w) {
  std::optional<std::pair<double, double>> out;
  for (double s = s_from; s <= s_to; s += 0.5) {
    bool hit = false;
    for (double d : {-half_w, 0.0, half_w})
      if (geometry::contains(poly, path.point_at(s, d))) hit = true;
    if (hit) {
      if (!out) out = std::make_pair(s, s);
      out->second = s;
    } else if (out) {
      break;
    }
  }
  return out;
}

/// First and last sampled times at which `inside` holds for the agent.
struct Occupancy {
  std::optional<std::int64_t> first, last;
};
template <class Inside>
Occupancy occupancy(const AgentTrack& t, Inside inside) {
  Occupancy o;
  for (const auto& smp : t.samples)
    if (inside(smp)) {
      if (!o.first) o.first = smp.t_us;
      o.last = smp.t_us;
    }
  return o;
}

/// VRUs on (the box touching) a crosswalk the ego path band crosses ahead.
void crosswalk_conflicts(const CueInputs& in, SceneCues& c) {
  const double ego_half_w = 0.5 * c.footprint.width_m;
  const double s_max = c.ego_s_m + in.opt.lookahead_m;
  for (const auto& cw : in.scene.map.crosswalks) {
    const auto iv = path_polygon_interval(c.route_path, cw.polygon, c.ego_s_m, s_max, ego_half_w);
    if (!iv) continue;
    for (const auto& t : in.agents) {
      if (!is_vru(t.agent->cls)) continue;
      const Occupancy o = occupancy(t, [&](const AgentSample& smp) {
        if (!scene::uses_crosswalk(t.agent->cls, smp.pose.yaw_rad, c.ego_pose.yaw_rad, in.opt.vru_crossing_min_angle_rad))
          return false;
        return geometry::contains(cw.polygon, smp.pose.position) ||
               geometry::distance(geometry::OrientedBox{smp.pose.position, smp.pose.yaw_rad, 0.5 * t.agent->length_m,
                                                        0.5 * t.agent->width_m},
                                  cw.polygon) <= 0.0;
      });
      if (!o.first) continue;
      c.conflicts.push_back(Conflict{ConflictKind::kCrosswalk, t.agent->id, cw.id, t.agent->cls, iv->first,
                                     iv->second, iv->first - c.ego_front_s_m(), *o.first, *o.last});
    }
  }
}

/// VRUs not already on a crosswalk conflict whose prediction enters the path band (ego half width plus the
/// VRU margin) between just behind the front bumper and the lookahead.
void vru_path_conflicts(const CueInputs& in, SceneCues& c) {
  const double half_band = 0.5 * c.footprint.width_m + in.opt.vru_path_margin_m;
  const double front_s = c.ego_front_s_m();
  const double s_max = c.ego_s_m + in.opt.lookahead_m;
  for (const auto& t : in.agents) {
    if (!is_vru(t.agent->cls)) continue;
    bool on_crosswalk = false;
    for (const auto& cf : c.conflicts)
      if (cf.agent_id == t.agent->id) on_crosswalk = true;
    if (on_crosswalk) continue;
    double s_lo = std::numeric_limits<double>::infinity(), s_hi = -s_lo;
    const Occupancy o = occupancy(t, [&](const AgentSample& smp) {
      const geometry::FrenetPoint ap = c.route_path.project(smp.pose.position);
      if (ap.s_m < front_s - 1.0 || ap.s_m > s_max) return false;
      if (std::abs(ap.d_m) - 0.5 * t.agent->width_m > half_band) return false;
      s_lo = std::min(s_lo, ap.s_m - 0.5 * t.agent->length_m);
      s_hi = std::max(s_hi, ap.s_m + 0.5 * t.agent->length_m);
      return true;
    });
    if (!o.first) continue;
    c.conflicts.push_back(Conflict{ConflictKind::kVruPath, t.agent->id, "", t.agent->cls, s_lo, s_hi,
                                   s_lo - front_s, *o.first, *o.last});
  }
}

/// Vehicles (not VRUs, not static obstacles) whose reference point is inside a conflict zone the path
/// band crosses ahead.
void zone_conflicts(const CueInputs& in, SceneCues& c) {
  const double ego_half_w = 0.5 * c.footprint.width_m;
  const double s_max = c.ego_s_m + in.opt.lookahead_m;
  for (const auto& z : in.scene.map.zones) {
    if (z.kind != scene::ZoneKind::kConflict) continue;
    const auto iv = path_polygon_interval(c.route_path, z.polygon, c.ego_s_m, s_max, ego_half_w);
    if (!iv) continue;
    for (const auto& t : in.agents) {
      if (is_vru(t.agent->cls) || t.agent->cls == AgentClass::kStaticObstacle) continue;
      const Occupancy o =
          occupancy(t, [&](const AgentSample& smp) { return geometry::contains(z.polygon, smp.pose.position); });
      if (!o.first) continue;
      c.conflicts.push_back(Conflict{ConflictKind::kZone, t.agent->id, z.id, t.agent->cls, iv->first, iv->second,
                                     iv->first - c.ego_front_s_m(), *o.first, *o.last});
    }
  }
}

}  // namespace

void find_conflicts(const CueInputs& in, SceneCues& c) {
  crosswalk_conflicts(in, c);
  vru_path_conflicts(in, c);
  zone_conflicts(in, c);
  std::sort(c.conflicts.begin(), c.conflicts.end(), [](const Conflict& a, const Conflict& b) {
    if (a.s_begin_m != b.s_begin_m) return a.s_begin_m < b.s_begin_m;
    return a.agent_id < b.agent_id;
  });
}

}  // namespace cf::core::cues
