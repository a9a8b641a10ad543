#include "cf/core/scene_cues.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "cf/geometry/polygon.hpp"

namespace cf::core {
namespace {

using scene::AgentClass;
using scene::Scene;

Eigen::Vector2d heading_dir(double yaw) { return {std::cos(yaw), std::sin(yaw)}; }

bool usable_polyline(const Polyline2& p) {
  if (p.size() < 2) return false;
  for (std::size_t i = 1; i < p.size(); ++i)
    if ((p[i] - p[i - 1]).norm() <= 1e-9) return false;
  return true;
}

using geometry::dedupe_polyline;

double lane_half_width(const scene::Lane& lane, const Eigen::Vector2d& q, double fallback) {
  if (lane.left.polyline.size() < 2 || lane.right.polyline.size() < 2) return fallback;
  const double w = geometry::point_polyline_distance(q, lane.left.polyline) +
                   geometry::point_polyline_distance(q, lane.right.polyline);
  return w > 0.5 ? 0.5 * w : fallback;
}

bool is_vru(AgentClass c) { return c == AgentClass::kPedestrian || c == AgentClass::kCyclist; }

/// Segment intersection parameter along a (0..1), or nullopt.
std::optional<double> segment_intersection(const Eigen::Vector2d& a0, const Eigen::Vector2d& a1,
                                           const Eigen::Vector2d& b0, const Eigen::Vector2d& b1) {
  const Eigen::Vector2d r = a1 - a0, s = b1 - b0;
  const double den = r.x() * s.y() - r.y() * s.x();
  if (std::abs(den) < 1e-12) return std::nullopt;
  const Eigen::Vector2d q = b0 - a0;
  const double t = (q.x() * s.y() - q.y() * s.x()) / den;
  const double u = (q.x() * r.y() - q.y() * r.x()) / den;
  if (t < 0.0 || t > 1.0 || u < 0.0 || u > 1.0) return std::nullopt;
  return t;
}

/// First arc length >= s_from where the path crosses `line`.
std::optional<double> path_crossing_s(const geometry::FrenetFrame& path, const Polyline2& line, double s_from) {
  const Polyline2& pl = path.polyline();
  double s_acc = 0.0;
  std::optional<double> best;
  // Extend the path linearly past its end by a long segment so lines just beyond it are found.
  Polyline2 ext = pl;
  const Eigen::Vector2d dir = (pl.back() - pl[pl.size() - 2]).normalized();
  ext.push_back(pl.back() + 200.0 * dir);
  for (std::size_t i = 0; i + 1 < ext.size(); ++i) {
    const double len = (ext[i + 1] - ext[i]).norm();
    for (std::size_t j = 0; j + 1 < line.size(); ++j) {
      if (auto t = segment_intersection(ext[i], ext[i + 1], line[j], line[j + 1])) {
        const double s = s_acc + *t * len;
        if (s >= s_from && (!best || s < *best)) best = s;
      }
    }
    s_acc += len;
  }
  return best;
}

struct AgentSample {
  std::int64_t t_us;
  Pose2 pose;
  double speed;
};

std::vector<AgentSample> sample_agent(const scene::Agent& a, std::int64_t horizon_us, std::int64_t step_us) {
  std::vector<AgentSample> out;
  if (a.trajectory.empty()) return out;
  for (std::int64_t t = 0; t <= horizon_us; t += step_us)
    out.push_back({t, scene::interpolate_pose(a.trajectory, t), scene::interpolate_speed(a.trajectory, t)});
  return out;
}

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

}  // namespace

const char* to_string(ConflictKind k) {
  switch (k) {
    case ConflictKind::kCrosswalk: return "crosswalk";
    case ConflictKind::kVruPath: return "vru_path";
    case ConflictKind::kZone: return "zone";
  }
  return "?";
}

bool SceneCues::has_pedestrian_conflict() const {
  for (const auto& c : conflicts)
    if (c.kind != ConflictKind::kZone) return true;
  return false;
}

bool SceneCues::stop_line_relevant() const {
  return stop_line && stop_line->distance_m > -0.5 && (stop_line->requires_stop || stop_line->red_within_horizon);
}

Polyline2 chain_centerlines(const Scene& scene, const std::vector<std::string>& lane_ids) {
  Polyline2 out;
  for (const auto& id : lane_ids) {
    const scene::Lane* l = scene.map.find_lane(id);
    if (!l) continue;
    for (const auto& p : l->centerline)
      if (out.empty() || (p - out.back()).norm() > 1e-6) out.push_back(p);
  }
  return out;
}

std::vector<std::string> follow_successors(const Scene& scene, const std::string& start_lane, double min_length_m,
                                           const std::optional<std::string>& preferred_turn) {
  std::vector<std::string> seq;
  std::set<std::string> seen;
  const std::set<std::string> route_ids(scene.route.lane_ids.begin(), scene.route.lane_ids.end());
  std::string cur = start_lane;
  double acc = 0.0;
  while (!cur.empty() && !seen.count(cur)) {
    const scene::Lane* lane = scene.map.find_lane(cur);
    if (!lane) break;
    seq.push_back(cur);
    seen.insert(cur);
    for (std::size_t i = 1; i < lane->centerline.size(); ++i) acc += (lane->centerline[i] - lane->centerline[i - 1]).norm();
    if (acc >= min_length_m) break;
    // Choose the successor: route lanes, preferred turn, closest to the route polyline, smallest id.
    std::vector<std::string> succ = lane->successors;
    std::sort(succ.begin(), succ.end());
    std::string next;
    double best_score = std::numeric_limits<double>::infinity();
    for (const auto& sid : succ) {
      const scene::Lane* s = scene.map.find_lane(sid);
      if (!s || s->centerline.size() < 2 || seen.count(sid)) continue;
      double score = 0.0;
      if (!route_ids.empty() && !route_ids.count(sid)) score += 1e6;
      if (preferred_turn && s->junction_id && s->turn.value_or("") != *preferred_turn) score += 1e4;
      if (scene.route.polyline.size() >= 2)
        score += std::min(1e3, geometry::point_polyline_distance(s->centerline.back(), scene.route.polyline));
      if (score < best_score) {
        best_score = score;
        next = sid;
      }
    }
    cur = next;
  }
  return seq;
}

SceneCues compute_scene_cues(const Scene& scene, const CueOptions& opt) {
  SceneCues c;
  c.options = opt;
  c.scene_id = scene.id;
  c.footprint = scene.ego.footprint;
  if (!scene.ego.history.empty()) {
    c.ego_pose = scene.ego.current().pose;
    c.ego_speed_mps = std::max(0.0, scene.ego.current().speed_mps);
    c.ego_accel_mps2 = scene.ego.current().accel_mps2;
  }
  const Eigen::Vector2d ego_dir = heading_dir(c.ego_pose.yaw_rad);
  const Eigen::Vector2d ego_centre = c.ego_pose.position + c.footprint.ref_to_center_m * ego_dir;
  const double ego_half_w = 0.5 * c.footprint.width_m;

  // --- Ego lane: footprint centre projected on every usable centreline, heading-consistent.
  std::map<std::string, geometry::FrenetFrame> lane_frames;
  for (const auto& lane : scene.map.lanes) {
    Polyline2 cl = dedupe_polyline(lane.centerline);
    if (cl.size() >= 2) lane_frames.emplace(lane.id, geometry::FrenetFrame(cl));
  }
  {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& lane : scene.map.lanes) {
      auto it = lane_frames.find(lane.id);
      if (it == lane_frames.end()) continue;
      if (lane.type != scene::LaneType::kDriving && lane.type != scene::LaneType::kBidirectional) continue;
      const geometry::FrenetFrame& f = it->second;
      const geometry::FrenetPoint fp = f.project(ego_centre);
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

  // --- Route path.
  const std::optional<std::string> first_turn_cmd = [&]() -> std::optional<std::string> {
    for (const auto& cmd : scene.route.commands)
      if (cmd.command == "left" || cmd.command == "right" || cmd.command == "straight") return cmd.command;
    return std::nullopt;
  }();
  if (c.ego_lane) {
    const auto seq = follow_successors(scene, c.ego_lane->lane_id,
                                       c.ego_lane->s_m + opt.path_min_length_m, first_turn_cmd);
    Polyline2 chain;
    double acc = 0.0;
    for (const auto& id : seq) {
      const Polyline2& cl = scene.map.find_lane(id)->centerline;
      const Polyline2 d = dedupe_polyline(cl);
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
    if (usable_polyline(chain)) {
      c.route_path = geometry::FrenetFrame(chain);
      c.route_path_source = "lanes";
    } else {
      c.path_lanes.clear();
    }
  }
  if (c.route_path_source.empty()) {
    const Polyline2 rp = dedupe_polyline(scene.route.polyline);
    if (rp.size() >= 2) {
      c.route_path = geometry::FrenetFrame(rp);
      c.route_path_source = "route_polyline";
    } else {
      c.route_path = geometry::FrenetFrame(
          Polyline2{c.ego_pose.position, c.ego_pose.position + opt.path_min_length_m * ego_dir});
      c.route_path_source = "ego_heading";
    }
  }
  const geometry::FrenetFrame& path = c.route_path;
  {
    const geometry::FrenetPoint fp = path.project(c.ego_pose.position);
    c.ego_s_m = fp.s_m;
    c.ego_d_m = fp.d_m;
    c.ego_heading_error_rad = wrap_angle(c.ego_pose.yaw_rad - path.heading_at(fp.s_m));
  }
  const double front_s = c.ego_front_s_m();
  const double s_max = c.ego_s_m + opt.lookahead_m;

  // --- Lane end / join ahead (merge cue).
  if (!c.path_lanes.empty()) {
    const scene::Lane* last = scene.map.find_lane(c.path_lanes.back().lane_id);
    const double d_end = c.path_lanes.back().s_end_m - c.ego_s_m;
    if (last && last->successors.empty() && d_end <= opt.lookahead_m) c.lane_end_distance_m = d_end;
    const scene::Lane* el = scene.map.find_lane(c.path_lanes.front().lane_id);
    for (const auto* nb : {el ? &el->left_neighbor : nullptr, el ? &el->right_neighbor : nullptr}) {
      if (!nb || !*nb || c.lane_end_distance_m) continue;
      const scene::Lane* nl = scene.map.find_lane((*nb)->lane_id);
      if (!nl) continue;
      for (const auto& s1 : el->successors)
        for (const auto& s2 : nl->successors)
          if (s1 == s2 && !c.lane_end_distance_m) c.lane_end_distance_m = c.path_lanes.front().s_end_m - c.ego_s_m;
    }
  }

  // --- Speed limit and nominal speed.
  if (c.ego_lane) {
    if (const scene::Lane* l = scene.map.find_lane(c.ego_lane->lane_id)) c.speed_limit_mps = l->speed_limit_mps;
  }
  c.nominal_speed_mps = c.speed_limit_mps ? std::min(c.ego_speed_mps, *c.speed_limit_mps) : c.ego_speed_mps;

  // --- Curvature over the reach.
  const double reach = c.nominal_speed_mps * scene::us_to_seconds(opt.horizon_us) + opt.turn_reach_extra_m;
  for (double s = c.ego_s_m; s <= c.ego_s_m + reach; s += 1.0)
    c.max_path_curvature_inv_m = std::max(c.max_path_curvature_inv_m, std::abs(path.curvature_at(s)));

  // --- Turns along the route path and the options at the next junction.
  for (std::size_t i = 0; i < c.path_lanes.size(); ++i) {
    const scene::Lane* l = scene.map.find_lane(c.path_lanes[i].lane_id);
    if (!l || !l->junction_id) continue;
    if (c.path_lanes[i].s_end_m < c.ego_s_m) continue;
    const std::string turn = l->turn.value_or("");
    if (turn == "left" || turn == "right" || turn == "uturn")
      c.turns.push_back(Turn{turn, c.path_lanes[i].s_begin_m, c.path_lanes[i].s_begin_m - c.ego_s_m, l->id, l->junction_id});
    if (c.junction_options.empty() && i > 0) {
      const scene::Lane* before = scene.map.find_lane(c.path_lanes[i - 1].lane_id);
      std::vector<std::string> succ = before ? before->successors : std::vector<std::string>{};
      std::sort(succ.begin(), succ.end());
      for (const auto& sid : succ) {
        const scene::Lane* s = scene.map.find_lane(sid);
        if (!s) continue;
        JunctionOption jo{sid, s->turn.value_or(""), sid == l->id, c.path_lanes[i].s_begin_m - c.ego_s_m, {}};
        std::vector<std::string> ids;
        for (std::size_t k = 0; k < i; ++k) ids.push_back(c.path_lanes[k].lane_id);
        for (const auto& id : follow_successors(scene, sid, opt.path_min_length_m, s->turn)) ids.push_back(id);
        jo.path = chain_centerlines(scene, ids);
        c.junction_options.push_back(std::move(jo));
      }
    }
  }
  if (c.turns.empty() && scene.route.polyline.size() >= 2) {
    // Route commands (arc length along the route polyline) when the lanes do not tell.
    const Polyline2 rp = dedupe_polyline(scene.route.polyline);
    if (rp.size() >= 2) {
      const geometry::FrenetFrame rf(rp);
      const double ego_route_s = rf.project(c.ego_pose.position).s_m;
      for (const auto& cmd : scene.route.commands) {
        if (cmd.command != "left" && cmd.command != "right") continue;
        if (cmd.s_m < ego_route_s - 5.0) continue;
        const double s_on_path = path.project(rf.point_at(cmd.s_m)).s_m;
        c.turns.push_back(Turn{cmd.command, s_on_path, s_on_path - c.ego_s_m, std::nullopt, std::nullopt});
      }
    }
  }
  std::sort(c.turns.begin(), c.turns.end(), [](const Turn& a, const Turn& b) { return a.s_m < b.s_m; });

  // --- Agent samples (shared by the remaining cues).
  struct AgentInfo {
    const scene::Agent* agent;
    std::vector<AgentSample> samples;
    double max_speed = 0.0;
  };
  std::vector<AgentInfo> agents;
  for (const auto& a : scene.agents) {
    AgentInfo ai{&a, sample_agent(a, opt.horizon_us, opt.step_us), 0.0};
    if (ai.samples.empty()) continue;
    for (const auto& s : ai.samples) ai.max_speed = std::max(ai.max_speed, std::abs(s.speed));
    agents.push_back(std::move(ai));
  }
  const double lane_hw = c.ego_lane ? c.ego_lane->half_width_m : opt.default_lane_half_width_m;

  // --- Obstacles and leader in the ego lane ahead.
  for (const auto& ai : agents) {
    const scene::Agent& a = *ai.agent;
    const AgentSample& s0 = ai.samples.front();
    const geometry::FrenetPoint fp = path.project(s0.pose.position);
    if (fp.s_m < front_s - 0.5 * a.length_m || fp.s_m > s_max) continue;
    const double herr = wrap_angle(s0.pose.yaw_rad - path.heading_at(fp.s_m));
    // Lateral half extent of the agent box across the path.
    const double half_across = 0.5 * (std::abs(std::sin(herr)) * a.length_m + std::abs(std::cos(herr)) * a.width_m);
    const double half_along = 0.5 * (std::abs(std::cos(herr)) * a.length_m + std::abs(std::sin(herr)) * a.width_m);
    const bool in_lane = std::abs(fp.d_m) - half_across < lane_hw;
    if (!in_lane) continue;
    const double s_rear = fp.s_m - half_along;
    if (s_rear < front_s - 0.1) continue;  // overlapping/behind the bumper: not "ahead"
    const double gap = s_rear - front_s;
    c.front_gap_m = std::min(c.front_gap_m, gap);
    const bool stopped = ai.max_speed < opt.stopped_speed_mps;
    if (a.cls == AgentClass::kStaticObstacle || (a.cls == AgentClass::kVehicle && stopped)) {
      Obstacle o;
      o.agent_id = a.id;
      o.cls = a.cls;
      o.s_rear_m = s_rear;
      o.s_front_m = fp.s_m + half_along;
      o.gap_m = gap;
      o.d_left_m = fp.d_m + half_across;
      o.d_right_m = fp.d_m - half_across;
      c.obstacles.push_back(o);
    }
    if ((a.cls == AgentClass::kVehicle || a.cls == AgentClass::kCyclist) && (!c.leader || gap < c.leader->gap_m)) {
      c.leader = Leader{a.id, gap, s0.speed, s_rear, fp.s_m + half_along, stopped, {}, {}};
      for (const auto& smp : ai.samples) {
        const geometry::FrenetPoint p = path.project(smp.pose.position);
        const double he = wrap_angle(smp.pose.yaw_rad - path.heading_at(p.s_m));
        const double ha = 0.5 * (std::abs(std::cos(he)) * a.length_m + std::abs(std::sin(he)) * a.width_m);
        c.leader->s_rear_m_at.push_back(p.s_m - ha);
        c.leader->speed_mps_at.push_back(std::max(0.0, smp.speed * std::cos(he)));
      }
    }
  }
  std::sort(c.obstacles.begin(), c.obstacles.end(),
            [](const Obstacle& a, const Obstacle& b) { return a.gap_m != b.gap_m ? a.gap_m < b.gap_m : a.agent_id < b.agent_id; });

  // --- Adjacent lanes.
  const scene::Lane* ego_lane = c.ego_lane ? scene.map.find_lane(c.ego_lane->lane_id) : nullptr;
  auto fill_adjacent = [&](Side side) {
    AdjacentLane adj;
    if (!ego_lane) return adj;
    const auto& nb = side == Side::kLeft ? ego_lane->left_neighbor : ego_lane->right_neighbor;
    const scene::Boundary& bd = side == Side::kLeft ? ego_lane->left : ego_lane->right;
    adj.marking = bd.marking;
    // The ego lane lies right of its left boundary and left of its right boundary.
    adj.marking_crossable = !scene::crossing_forbidden(bd.marking, side == Side::kRight);
    if (!nb) return adj;
    const scene::Lane* l = scene.map.find_lane(nb->lane_id);
    auto fit = lane_frames.find(nb->lane_id);
    if (!l || fit == lane_frames.end()) return adj;
    adj.exists = true;
    adj.lane_id = l->id;
    adj.same_direction = nb->same_direction;
    adj.is_driving = l->type == scene::LaneType::kDriving || l->type == scene::LaneType::kBidirectional;
    adj.reachable = adj.same_direction && adj.is_driving && adj.marking_crossable;
    const geometry::FrenetFrame& nf = fit->second;
    const double ns = nf.project(ego_centre).s_m;
    const Eigen::Vector2d np = nf.point_at(std::clamp(ns, 0.0, nf.length_m()));
    adj.offset_m = path.project(np).d_m;
    adj.half_width_m = lane_half_width(*l, np, opt.default_lane_half_width_m);
    {
      // Same-direction neighbours chain along their successors; opposite ones against their travel
      // direction (predecessors, each reversed) so the path runs with the ego.
      Polyline2 chain;
      if (adj.same_direction) {
        chain = chain_centerlines(scene, follow_successors(scene, l->id, ns + opt.path_min_length_m));
      } else {
        std::string cur = l->id;
        std::set<std::string> seen;
        double acc = 0.0;
        while (!cur.empty() && !seen.count(cur) && acc < opt.path_min_length_m + (nf.length_m() - ns)) {
          const scene::Lane* pl = scene.map.find_lane(cur);
          if (!pl) break;
          seen.insert(cur);
          for (auto it = pl->centerline.rbegin(); it != pl->centerline.rend(); ++it)
            if (chain.empty() || (*it - chain.back()).norm() > 1e-6) chain.push_back(*it);
          for (std::size_t i = 1; i < pl->centerline.size(); ++i) acc += (pl->centerline[i] - pl->centerline[i - 1]).norm();
          std::vector<std::string> pred = pl->predecessors;
          std::sort(pred.begin(), pred.end());
          cur = pred.empty() ? std::string() : pred.front();
        }
      }
      adj.path = dedupe_polyline(chain);
    }
    // Transition corridor: the neighbour lane band, longitudinally around the ego advancing at nominal speed.
    adj.corridor_free = true;
    double nearest_behind = std::numeric_limits<double>::infinity();
    double nearest_block = std::numeric_limits<double>::infinity();
    std::int64_t last_blocked_us = -1;
    for (const auto& ai : agents) {
      const scene::Agent& a = *ai.agent;
      bool blocked = false;
      {
        // Static obstacle / stopped vehicle in that lane ahead.
        const AgentSample& b0 = ai.samples.front();
        const geometry::FrenetPoint bp = path.project(b0.pose.position);
        const bool stopped = ai.max_speed < opt.stopped_speed_mps;
        if ((a.cls == AgentClass::kStaticObstacle || (a.cls == AgentClass::kVehicle && stopped)) &&
            std::abs(bp.d_m - adj.offset_m) - 0.5 * a.width_m < adj.half_width_m && bp.s_m > front_s &&
            bp.s_m < s_max && bp.s_m < nearest_block) {
          nearest_block = bp.s_m;
          adj.blocked_by = a.id;
        }
      }
      for (const auto& smp : ai.samples) {
        const geometry::FrenetPoint ap = path.project(smp.pose.position);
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
      // A faster vehicle behind in that lane at t0.
      const AgentSample& s0 = ai.samples.front();
      const geometry::FrenetPoint ap0 = path.project(s0.pose.position);
      if (a.cls == AgentClass::kVehicle && std::abs(ap0.d_m - adj.offset_m) < adj.half_width_m &&
          ap0.s_m < c.ego_s_m && s0.speed > c.nominal_speed_mps && c.ego_s_m - ap0.s_m < nearest_behind) {
        nearest_behind = c.ego_s_m - ap0.s_m;
        adj.approaching_from_behind = a.id;
      }
    }
    if (!adj.corridor_free && last_blocked_us + opt.step_us <= opt.horizon_us)
      adj.corridor_clear_us = last_blocked_us + opt.step_us;
    return adj;
  };
  c.left = fill_adjacent(Side::kLeft);
  c.right = fill_adjacent(Side::kRight);

  // --- Bypass bands beside each obstacle.
  for (auto& o : c.obstacles) {
    for (Side side : {Side::kLeft, Side::kRight}) {
      const double sign = side == Side::kLeft ? 1.0 : -1.0;
      const double edge = side == Side::kLeft ? o.d_left_m : o.d_right_m;
      const double band_lo = std::min(edge, edge + sign * (2.0 * ego_half_w + 2.0 * opt.bypass_lateral_clearance_m));
      const double band_hi = std::max(edge, edge + sign * (2.0 * ego_half_w + 2.0 * opt.bypass_lateral_clearance_m));
      // Room: inside the ego lane, or the neighbour lane on that side exists (lane borrowing).
      const AdjacentLane& adj = side == Side::kLeft ? c.left : c.right;
      const double outer = side == Side::kLeft ? band_hi : -band_lo;
      const double room = lane_hw + (adj.exists && adj.is_driving ? 2.0 * adj.half_width_m : 0.0);
      bool free = outer <= room;
      for (const auto& ai : agents) {
        if (!free) break;
        if (ai.agent->id == o.agent_id) continue;
        for (const auto& smp : ai.samples) {
          const geometry::FrenetPoint ap = path.project(smp.pose.position);
          const double ha = 0.5 * std::max(ai.agent->width_m, ai.agent->length_m);
          if (ap.d_m + ha < band_lo || ap.d_m - ha > band_hi) continue;
          if (ap.s_m + ha < o.s_rear_m - opt.bypass_longitudinal_margin_m ||
              ap.s_m - ha > o.s_front_m + opt.bypass_longitudinal_margin_m)
            continue;
          free = false;
          break;
        }
      }
      (side == Side::kLeft ? o.left_bypass_free : o.right_bypass_free) = free;
    }
  }

  // --- Stop line ahead (lines of lanes on the path, or any line the path crosses).
  {
    std::set<std::string> path_ids;
    for (const auto& pl : c.path_lanes) path_ids.insert(pl.lane_id);
    for (const auto& sl : scene.map.stop_lines) {
      if (sl.line.size() < 2) continue;
      bool on_path = path_ids.empty();
      for (const auto& id : sl.lane_ids)
        if (path_ids.count(id)) on_path = true;
      if (!on_path) continue;
      const auto s = path_crossing_s(path, sl.line, c.ego_s_m - c.footprint.length_m);
      if (!s || *s > s_max) continue;
      const double dist = *s - front_s;
      if (dist < -0.5) continue;  // already passed
      if (c.stop_line && c.stop_line->s_m <= *s) continue;
      StopLineAhead a;
      a.stop_line_id = sl.id;
      a.control = sl.control;
      a.signal_id = sl.signal_id;
      a.s_m = *s;
      a.distance_m = dist;
      const scene::Signal* sig = sl.signal_id ? scene.map.find_signal(*sl.signal_id) : nullptr;
      if (sl.control == scene::StopControl::kSignal && sig) {
        bool was_red = false;
        for (std::int64_t t = 0; t <= opt.horizon_us; t += opt.step_us) {
          const scene::SignalState st = sig->state_at(t);
          a.states.push_back(st);
          const bool red = st == scene::SignalState::kRed || st == scene::SignalState::kYellow;
          if (red) a.red_within_horizon = true;
          if (red) was_red = true;
          if (was_red && st == scene::SignalState::kGreen && !a.green_at_us) a.green_at_us = t;
        }
        a.state_now = sig->state_at(0);
        a.red_now = a.state_now == scene::SignalState::kRed || a.state_now == scene::SignalState::kYellow;
        a.requires_stop = a.red_now;
      } else if (sl.control == scene::StopControl::kStopSign) {
        a.requires_stop = true;
      }
      c.stop_line = a;
    }
  }

  // --- Pedestrian / cyclist conflicts and occupied conflict zones on the path ahead.
  {
    const double half_band = ego_half_w + opt.vru_path_margin_m;
    for (const auto& cw : scene.map.crosswalks) {
      const auto iv = path_polygon_interval(path, cw.polygon, c.ego_s_m, s_max, ego_half_w);
      if (!iv) continue;
      for (const auto& ai : agents) {
        if (!is_vru(ai.agent->cls)) continue;
        std::optional<std::int64_t> first, last;
        for (const auto& smp : ai.samples) {
          if (geometry::contains(cw.polygon, smp.pose.position) ||
              geometry::distance(geometry::OrientedBox{smp.pose.position, smp.pose.yaw_rad, 0.5 * ai.agent->length_m,
                                                       0.5 * ai.agent->width_m},
                                 cw.polygon) <= 0.0) {
            if (!first) first = smp.t_us;
            last = smp.t_us;
          }
        }
        if (!first) continue;
        c.conflicts.push_back(Conflict{ConflictKind::kCrosswalk, ai.agent->id, cw.id, ai.agent->cls, iv->first,
                                       iv->second, iv->first - front_s, *first, *last});
      }
    }
    for (const auto& ai : agents) {
      if (!is_vru(ai.agent->cls)) continue;
      bool on_crosswalk = false;
      for (const auto& cf : c.conflicts)
        if (cf.agent_id == ai.agent->id) on_crosswalk = true;
      if (on_crosswalk) continue;
      std::optional<std::int64_t> first, last;
      double s_lo = std::numeric_limits<double>::infinity(), s_hi = -s_lo;
      for (const auto& smp : ai.samples) {
        const geometry::FrenetPoint ap = path.project(smp.pose.position);
        if (ap.s_m < front_s - 1.0 || ap.s_m > s_max) continue;
        if (std::abs(ap.d_m) - 0.5 * ai.agent->width_m > half_band) continue;
        if (!first) first = smp.t_us;
        last = smp.t_us;
        s_lo = std::min(s_lo, ap.s_m - 0.5 * ai.agent->length_m);
        s_hi = std::max(s_hi, ap.s_m + 0.5 * ai.agent->length_m);
      }
      if (!first) continue;
      c.conflicts.push_back(Conflict{ConflictKind::kVruPath, ai.agent->id, "", ai.agent->cls, s_lo, s_hi,
                                     s_lo - front_s, *first, *last});
    }
    for (const auto& z : scene.map.zones) {
      if (z.kind != scene::ZoneKind::kConflict) continue;
      const auto iv = path_polygon_interval(path, z.polygon, c.ego_s_m, s_max, ego_half_w);
      if (!iv) continue;
      for (const auto& ai : agents) {
        if (is_vru(ai.agent->cls) || ai.agent->cls == AgentClass::kStaticObstacle) continue;
        std::optional<std::int64_t> first, last;
        for (const auto& smp : ai.samples)
          if (geometry::contains(z.polygon, smp.pose.position)) {
            if (!first) first = smp.t_us;
            last = smp.t_us;
          }
        if (!first) continue;
        c.conflicts.push_back(Conflict{ConflictKind::kZone, ai.agent->id, z.id, ai.agent->cls, iv->first, iv->second,
                                       iv->first - front_s, *first, *last});
      }
    }
    std::sort(c.conflicts.begin(), c.conflicts.end(), [](const Conflict& a, const Conflict& b) {
      if (a.s_begin_m != b.s_begin_m) return a.s_begin_m < b.s_begin_m;
      return a.agent_id < b.agent_id;
    });
  }
  return c;
}

}  // namespace cf::core
