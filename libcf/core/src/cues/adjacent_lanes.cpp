// Adjacent-lane cues: the lane beside the ego lane on each side, its reachability, its path (for lane-change
// targets), the stopped obstacle in it, the transition corridor and the faster vehicle approaching from behind.
#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "cf/geometry/polygon.hpp"
#include "cue_steps.hpp"

namespace cf::core::cues {
namespace {

using scene::AgentClass;

/// An opposite-direction neighbour chained against its travel direction (predecessors, each reversed), so
/// the path runs with the ego, to path_min_length beyond the ego's projection `ns` on its frame `nf`.
Polyline2 chain_against_travel(const CueInputs& in, const scene::Lane& l, const geometry::FrenetFrame& nf, double ns) {
  Polyline2 chain;
  std::string cur = l.id;
  std::set<std::string> seen;
  double acc = 0.0;
  while (!cur.empty() && !seen.count(cur) && acc < in.opt.path_min_length_m + (nf.length_m() - ns)) {
    const scene::Lane* pl = in.scene.map.find_lane(cur);
    if (!pl) break;
    seen.insert(cur);
    for (auto it = pl->centerline.rbegin(); it != pl->centerline.rend(); ++it)
      if (chain.empty() || (*it - chain.back()).norm() > 1e-6) chain.push_back(*it);
    for (std::size_t i = 1; i < pl->centerline.size(); ++i) acc += (pl->centerline[i] - pl->centerline[i - 1]).norm();
    std::vector<std::string> pred = pl->predecessors;
    std::sort(pred.begin(), pred.end());
    cur = pred.empty() ? std::string() : pred.front();
  }
  return chain;
}

/// A static obstacle or stopped vehicle in the neighbour lane ahead of the ego front bumper, within the
/// lookahead: the nearest sets `blocked_by`.
void find_lane_blocker(const CueInputs& in, const SceneCues& c, AdjacentLane& adj) {
  const double front_s = c.ego_front_s_m();
  const double s_max = c.ego_s_m + in.opt.lookahead_m;
  double nearest_block = std::numeric_limits<double>::infinity();
  for (const auto& t : in.agents) {
    const geometry::FrenetPoint bp = c.route_path.project(t.samples.front().pose.position);
    if (is_standing_obstacle(t, in.opt) && std::abs(bp.d_m - adj.offset_m) - 0.5 * t.agent->width_m < adj.half_width_m &&
        bp.s_m > front_s && bp.s_m < s_max && bp.s_m < nearest_block) {
      nearest_block = bp.s_m;
      adj.blocked_by = t.agent->id;
    }
  }
}

/// Transition corridor: the neighbour lane band, longitudinally around the ego advancing at nominal speed
/// (plus margins, and a time gap behind for agents coming from the rear). The first agent in it (scene
/// order) is the blocker; the corridor clears one step after the last sample any agent is in it.
void check_corridor(const CueInputs& in, const SceneCues& c, AdjacentLane& adj) {
  const CueOptions& opt = in.opt;
  adj.corridor_free = true;
  std::int64_t last_blocked_us = -1;
  for (const auto& t : in.agents) {
    const scene::Agent& a = *t.agent;
    bool blocked = false;
    for (const auto& smp : t.samples) {
      const geometry::FrenetPoint ap = c.route_path.project(smp.pose.position);
      const double half_across = 0.5 * a.width_m;
      if (std::abs(ap.d_m - adj.offset_m) - half_across > adj.half_width_m) continue;
      const double ego_s_t = c.ego_s_m + c.nominal_speed_mps * scene::us_to_seconds(smp.t_us);
      const double lo = ego_s_t - 0.5 * c.footprint.length_m - 0.5 * a.length_m - opt.corridor_longitudinal_margin_m -
                        opt.corridor_rear_time_gap_s * std::abs(smp.speed);
      const double hi = ego_s_t + c.footprint.ref_to_center_m + 0.5 * c.footprint.length_m + 0.5 * a.length_m +
                        opt.corridor_longitudinal_margin_m;
      if (ap.s_m >= lo && ap.s_m <= hi) {
        blocked = true;
        last_blocked_us = std::max(last_blocked_us, smp.t_us);
      }
    }
    if (blocked && adj.corridor_free) {
      adj.corridor_free = false;
      adj.corridor_blocker = a.id;
    }
  }
  if (!adj.corridor_free && last_blocked_us + opt.step_us <= opt.horizon_us)
    adj.corridor_clear_us = last_blocked_us + opt.step_us;
}

/// The nearest vehicle behind the ego in the neighbour lane at t0 that is faster than the nominal speed.
void find_approaching_from_behind(const CueInputs& in, const SceneCues& c, AdjacentLane& adj) {
  double nearest_behind = std::numeric_limits<double>::infinity();
  for (const auto& t : in.agents) {
    const AgentSample& s0 = t.samples.front();
    const geometry::FrenetPoint ap0 = c.route_path.project(s0.pose.position);
    if (t.agent->cls == AgentClass::kVehicle && std::abs(ap0.d_m - adj.offset_m) < adj.half_width_m &&
        ap0.s_m < c.ego_s_m && s0.speed > c.nominal_speed_mps && c.ego_s_m - ap0.s_m < nearest_behind) {
      nearest_behind = c.ego_s_m - ap0.s_m;
      adj.approaching_from_behind = t.agent->id;
    }
  }
}

/// The lanes of the ego's own lane chain under the ego footprint, in order of preference: the ego lane,
/// the route-path lane its front bumper has reached across the seam, the predecessors (by id) its rear
/// bumper is still on.
std::vector<const scene::Lane*> own_lanes_at_ego(const CueInputs& in, const SceneCues& c, const scene::Lane& ego_lane) {
  std::vector<const scene::Lane*> out{&ego_lane};
  const scene::Map& map = in.scene.map;
  if (c.path_lanes.size() >= 2 && c.ego_front_s_m() > c.path_lanes.front().s_end_m)
    if (const scene::Lane* next = map.find_lane(c.path_lanes[1].lane_id)) out.push_back(next);
  if (c.ego_lane->s_m - 0.5 * c.footprint.length_m < 0.0) {
    std::vector<std::string> pred = ego_lane.predecessors;
    std::sort(pred.begin(), pred.end());
    for (const auto& id : pred)
      if (const scene::Lane* p = map.find_lane(id)) out.push_back(p);
  }
  return out;
}

/// From `lane`, the lane of its own chain beside the ego: while the ego's footprint centre projects beyond
/// its end (before its start), its successor (predecessor) that the centre projects onto, smallest id first.
const scene::Lane* lane_beside_ego(const CueInputs& in, const SceneCues& c, const scene::Lane* lane) {
  const Eigen::Vector2d centre = ego_centre(c);
  std::set<std::string> seen;
  while (seen.insert(lane->id).second) {
    const geometry::FrenetFrame& f = in.lane_frames.at(lane->id);
    const double s = f.project(centre).s_m;
    const bool beyond = s > f.length_m(), before = s < 0.0;
    if (!beyond && !before) return lane;
    std::vector<std::string> next = beyond ? lane->successors : lane->predecessors;
    std::sort(next.begin(), next.end());
    const scene::Lane* found = nullptr;
    for (const auto& id : next) {
      const scene::Lane* l = in.scene.map.find_lane(id);
      auto it = in.lane_frames.find(id);
      if (!l || it == in.lane_frames.end()) continue;
      const double sn = it->second.project(centre).s_m;
      if (sn >= 0.0 && sn <= it->second.length_m()) {
        found = l;
        break;
      }
    }
    if (!found) return lane;
    lane = found;
  }
  return lane;
}

}  // namespace

// The neighbour record on that side of the first lane of the ego's own lane chain under the footprint
// that has one (so a neighbour is found across a lane seam), moved along the neighbour's own chain to the
// lane beside the ego. The marking is the boundary of the lane whose record was used.
AdjacentLane adjacent_lane(const CueInputs& in, const SceneCues& c, Side side) {
  AdjacentLane adj;
  const scene::Lane* ego_lane = c.ego_lane ? in.scene.map.find_lane(c.ego_lane->lane_id) : nullptr;
  if (!ego_lane) return adj;
  const scene::Lane* owner = ego_lane;
  std::optional<scene::Neighbor> nb;
  for (const scene::Lane* own : own_lanes_at_ego(in, c, *ego_lane)) {
    const auto& rec = side == Side::kLeft ? own->left_neighbor : own->right_neighbor;
    if (rec && in.scene.map.find_lane(rec->lane_id) && in.lane_frames.count(rec->lane_id)) {
      owner = own;
      nb = rec;
      break;
    }
  }
  const scene::Boundary& bd = side == Side::kLeft ? owner->left : owner->right;
  adj.marking = bd.marking;
  // The ego lane lies right of its left boundary and left of its right boundary.
  adj.marking_crossable = !scene::crossing_forbidden(bd.marking, side == Side::kRight);
  if (!nb) return adj;
  const scene::Lane* l = lane_beside_ego(in, c, in.scene.map.find_lane(nb->lane_id));
  const geometry::FrenetFrame& nf = in.lane_frames.at(l->id);
  adj.exists = true;
  adj.lane_id = l->id;
  adj.same_direction = nb->same_direction;
  adj.is_driving = l->type == scene::LaneType::kDriving || l->type == scene::LaneType::kBidirectional;
  adj.reachable = adj.same_direction && adj.is_driving && adj.marking_crossable;
  const double ns = nf.project(ego_centre(c)).s_m;
  const Eigen::Vector2d np = nf.point_at(std::clamp(ns, 0.0, nf.length_m()));
  adj.offset_m = c.route_path.project(np).d_m;
  adj.half_width_m = lane_half_width(*l, np, in.opt.default_lane_half_width_m);
  // Same-direction neighbours chain along their successors, opposite ones against their travel direction.
  adj.path = geometry::dedupe_polyline(
      adj.same_direction ? chain_centerlines(in.scene, follow_successors(in.scene, l->id, ns + in.opt.path_min_length_m))
                         : chain_against_travel(in, *l, nf, ns));
  find_lane_blocker(in, c, adj);
  check_corridor(in, c, adj);
  find_approaching_from_behind(in, c, adj);
  return adj;
}

}  // namespace cf::core::cues
