// Ego cues: the ego state, the ego lane, the route path and the ego's Frenet state on it, the lane end or
// join ahead, the speed limit and nominal speed, the path curvature over the reach.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "cf/geometry/polygon.hpp"
#include "cue_steps.hpp"

namespace cf::core::cues {
namespace {

using geometry::dedupe_polyline;

bool usable_polyline(const Polyline2& p) {
  if (p.size() < 2) return false;
  for (std::size_t i = 1; i < p.size(); ++i)
    if ((p[i] - p[i - 1]).norm() <= 1e-9) return false;
  return true;
}

bool is_driving(const scene::Lane& lane) {
  return lane.type == scene::LaneType::kDriving || lane.type == scene::LaneType::kBidirectional;
}

/// The first left/right/straight route command: the preferred turn at junctions of the route path.
std::optional<std::string> first_turn_command(const scene::Route& route) {
  for (const auto& cmd : route.commands)
    if (cmd.command == "left" || cmd.command == "right" || cmd.command == "straight") return cmd.command;
  return std::nullopt;
}

/// The ego lane's centreline chained along its route successors, with each lane's arc-length interval.
/// False (and no path lanes) when the chain is not a usable polyline.
bool route_path_from_lanes(const CueInputs& in, SceneCues& c) {
  const auto seq = follow_successors(in.scene, c.ego_lane->lane_id, c.ego_lane->s_m + in.opt.path_min_length_m,
                                     first_turn_command(in.scene.route));
  Polyline2 chain;
  double acc = 0.0;
  for (const auto& id : seq) {
    const Polyline2 d = dedupe_polyline(in.scene.map.find_lane(id)->centerline);
    PathLane pl{id, acc, acc};
    for (const auto& p : d) {
      if (!chain.empty()) {
        const double step = (p - chain.back()).norm();
        if (step <= 1e-6) continue;
        acc += step;
      }
      chain.push_back(p);
    }
    pl.s_end_m = acc;
    c.path_lanes.push_back(pl);
  }
  if (!usable_polyline(chain)) {
    c.path_lanes.clear();
    return false;
  }
  c.route_path = geometry::FrenetFrame(chain);
  c.route_path_source = "lanes";
  return true;
}

}  // namespace

void read_ego_state(const scene::Scene& scene, SceneCues& c) {
  c.scene_id = scene.id;
  c.footprint = scene.ego.footprint;
  if (scene.ego.history.empty()) return;
  c.ego_pose = scene.ego.current().pose;
  c.ego_speed_mps = std::max(0.0, scene.ego.current().speed_mps);
  c.ego_accel_mps2 = scene.ego.current().accel_mps2;
}

// Footprint centre projected on every usable centreline of a driving lane, heading-consistent, within the
// lane's half width plus the tolerance; the smallest |d| + 0.1 |heading error| wins.
void find_ego_lane(const CueInputs& in, SceneCues& c) {
  const CueOptions& opt = in.opt;
  const Eigen::Vector2d centre = ego_centre(c);
  double best = std::numeric_limits<double>::infinity();
  for (const auto& lane : in.scene.map.lanes) {
    auto it = in.lane_frames.find(lane.id);
    if (it == in.lane_frames.end() || !is_driving(lane)) continue;
    const geometry::FrenetFrame& f = it->second;
    const geometry::FrenetPoint fp = f.project(centre);
    if (fp.s_m < -1.0 || fp.s_m > f.length_m() + 1.0) continue;
    double herr = wrap_angle(c.ego_pose.yaw_rad - f.heading_at(fp.s_m));
    if (lane.bidirectional && std::abs(herr) > std::numbers::pi / 2) herr = wrap_angle(herr + std::numbers::pi);
    if (std::abs(herr) > opt.ego_lane_max_heading_error_rad) continue;
    const double hw = lane_half_width(lane, f.point_at(std::clamp(fp.s_m, 0.0, f.length_m())),
                                      opt.default_lane_half_width_m);
    if (std::abs(fp.d_m) > hw + opt.ego_lane_lateral_tolerance_m) continue;
    const double score = std::abs(fp.d_m) + 0.1 * std::abs(herr);
    if (score < best - 1e-9) {  // lanes iterate in id order: ties keep the smallest id
      best = score;
      c.ego_lane = EgoLane{lane.id, fp.s_m, fp.d_m, herr, hw};
    }
  }
}

// The ego lane chained along route successors; else the route polyline; else a straight line ahead.
void build_route_path(const CueInputs& in, SceneCues& c) {
  if (c.ego_lane && route_path_from_lanes(in, c)) return;
  const Polyline2 rp = dedupe_polyline(in.scene.route.polyline);
  if (rp.size() >= 2) {
    c.route_path = geometry::FrenetFrame(rp);
    c.route_path_source = "route_polyline";
  } else {
    c.route_path = geometry::FrenetFrame(
        Polyline2{c.ego_pose.position, c.ego_pose.position + in.opt.path_min_length_m * heading_dir(c.ego_pose.yaw_rad)});
    c.route_path_source = "ego_heading";
  }
}

void project_ego_on_path(SceneCues& c) {
  const geometry::FrenetPoint fp = c.route_path.project(c.ego_pose.position);
  c.ego_s_m = fp.s_m;
  c.ego_d_m = fp.d_m;
  c.ego_heading_error_rad = wrap_angle(c.ego_pose.yaw_rad - c.route_path.heading_at(fp.s_m));
}

// The lane chain ends (no successor) within the lookahead, or a lane of the chain shares a successor with
// its neighbour's successors (a join): the ego lane at any distance (as before), a later lane of the chain
// when it ends within the lookahead.
void find_lane_end(const CueInputs& in, SceneCues& c) {
  if (c.path_lanes.empty()) return;
  const scene::Map& map = in.scene.map;
  const scene::Lane* last = map.find_lane(c.path_lanes.back().lane_id);
  const double d_end = c.path_lanes.back().s_end_m - c.ego_s_m;
  if (last && last->successors.empty() && d_end <= in.opt.lookahead_m) c.lane_end_distance_m = d_end;
  for (std::size_t i = 0; i < c.path_lanes.size() && !c.lane_end_distance_m; ++i) {
    const PathLane& pl = c.path_lanes[i];
    if (i > 0 && pl.s_end_m - c.ego_s_m > in.opt.lookahead_m) break;
    const scene::Lane* el = map.find_lane(pl.lane_id);
    if (!el) continue;
    for (const auto* nb : {&el->left_neighbor, &el->right_neighbor}) {
      if (!*nb || c.lane_end_distance_m) continue;
      const scene::Lane* nl = map.find_lane((*nb)->lane_id);
      if (!nl) continue;
      for (const auto& s1 : el->successors)
        for (const auto& s2 : nl->successors)
          if (s1 == s2 && !c.lane_end_distance_m) c.lane_end_distance_m = pl.s_end_m - c.ego_s_m;
    }
  }
}

void find_speed_limit(const CueInputs& in, SceneCues& c) {
  if (c.ego_lane) {
    if (const scene::Lane* l = in.scene.map.find_lane(c.ego_lane->lane_id)) c.speed_limit_mps = l->speed_limit_mps;
  }
  c.nominal_speed_mps = c.speed_limit_mps ? std::min(c.ego_speed_mps, *c.speed_limit_mps) : c.ego_speed_mps;
}

// Largest |curvature| of the route path every metre over the reach (nominal speed over the horizon plus
// the turn reach).
void measure_path_curvature(const CueInputs& in, SceneCues& c) {
  const double reach = c.nominal_speed_mps * scene::us_to_seconds(in.opt.horizon_us) + in.opt.turn_reach_extra_m;
  for (double s = c.ego_s_m; s <= c.ego_s_m + reach; s += 1.0)
    c.max_path_curvature_inv_m = std::max(c.max_path_curvature_inv_m, std::abs(c.route_path.curvature_at(s)));
}

}  // namespace cf::core::cues
