// Turn cues: the turns of the route path through junctions (or announced by route commands when the lanes
// do not tell), and the options at the next junction.
#include <algorithm>

#include "cf/geometry/polygon.hpp"
#include "cue_steps.hpp"

namespace cf::core::cues {
namespace {

/// The successors of the path lane before path lane `i` (the junction's entry), each with its own path:
/// the route path up to the junction, that lane, then its successors.
void add_junction_options(const CueInputs& in, SceneCues& c, std::size_t i) {
  const scene::Map& map = in.scene.map;
  const scene::Lane* before = map.find_lane(c.path_lanes[i - 1].lane_id);
  std::vector<std::string> succ = before ? before->successors : std::vector<std::string>{};
  std::sort(succ.begin(), succ.end());
  for (const auto& sid : succ) {
    const scene::Lane* s = map.find_lane(sid);
    if (!s) continue;
    JunctionOption jo{sid, s->turn.value_or(""), sid == c.path_lanes[i].lane_id, c.path_lanes[i].s_begin_m - c.ego_s_m, {}};
    std::vector<std::string> ids;
    for (std::size_t k = 0; k < i; ++k) ids.push_back(c.path_lanes[k].lane_id);
    for (const auto& id : follow_successors(in.scene, sid, in.opt.path_min_length_m, s->turn)) ids.push_back(id);
    jo.path = chain_centerlines(in.scene, ids);
    c.junction_options.push_back(std::move(jo));
  }
}

/// Turning connecting lanes of the path not yet behind the ego, and the options at the first junction.
void turns_from_lanes(const CueInputs& in, SceneCues& c) {
  for (std::size_t i = 0; i < c.path_lanes.size(); ++i) {
    const scene::Lane* l = in.scene.map.find_lane(c.path_lanes[i].lane_id);
    if (!l || !l->junction_id) continue;
    if (c.path_lanes[i].s_end_m < c.ego_s_m) continue;
    const std::string turn = l->turn.value_or("");
    if (turn == "left" || turn == "right" || turn == "uturn")
      c.turns.push_back(Turn{turn, c.path_lanes[i].s_begin_m, c.path_lanes[i].s_begin_m - c.ego_s_m, l->id, l->junction_id});
    if (c.junction_options.empty() && i > 0) add_junction_options(in, c, i);
  }
}

/// Route commands (arc length along the route polyline) not more than 5 m behind the ego, placed on the
/// route path.
void turns_from_route_commands(const CueInputs& in, SceneCues& c) {
  const Polyline2 rp = geometry::dedupe_polyline(in.scene.route.polyline);
  if (rp.size() < 2) return;
  const geometry::FrenetFrame rf(rp);
  const double ego_route_s = rf.project(c.ego_pose.position).s_m;
  for (const auto& cmd : in.scene.route.commands) {
    if (cmd.command != "left" && cmd.command != "right") continue;
    if (cmd.s_m < ego_route_s - 5.0) continue;
    const double s_on_path = c.route_path.project(rf.point_at(cmd.s_m)).s_m;
    c.turns.push_back(Turn{cmd.command, s_on_path, s_on_path - c.ego_s_m, std::nullopt, std::nullopt});
  }
}

}  // namespace

void find_turns(const CueInputs& in, SceneCues& c) {
  turns_from_lanes(in, c);
  if (c.turns.empty() && in.scene.route.polyline.size() >= 2) turns_from_route_commands(in, c);
  std::sort(c.turns.begin(), c.turns.end(), [](const Turn& a, const Turn& b) { return a.s_m < b.s_m; });
}

}  // namespace cf::core::cues
