#include "cf/core/scene_cues.hpp"

#include <algorithm>
#include <limits>
#include <set>

#include "cf/geometry/polygon.hpp"
#include "cues/cue_steps.hpp"

namespace cf::core {

using scene::Scene;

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

// The cue families, in dependency order (each step reads what the earlier ones filled in); one file each
// under cues/ (see cues/cue_steps.hpp).
SceneCues compute_scene_cues(const Scene& scene, const CueOptions& opt) {
  SceneCues c;
  c.options = opt;
  cues::read_ego_state(scene, c);
  const cues::CueInputs in = cues::make_inputs(scene, opt);
  cues::find_ego_lane(in, c);
  cues::build_route_path(in, c);
  cues::project_ego_on_path(c);
  cues::find_lane_end(in, c);
  cues::find_speed_limit(in, c);
  cues::measure_path_curvature(in, c);
  cues::find_turns(in, c);
  cues::find_leader_and_obstacles(in, c);
  c.left = cues::adjacent_lane(in, c, Side::kLeft);
  c.right = cues::adjacent_lane(in, c, Side::kRight);
  cues::find_bypass_bands(in, c);
  cues::find_stop_line(in, c);
  cues::find_conflicts(in, c);
  return c;
}

}  // namespace cf::core
