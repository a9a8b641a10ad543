// Writer of the native scene format: keys in the order of docs/scene-format.md, numbers as nlohmann::json
// dumps them (shortest representation that round-trips), so equal scenes give identical bytes.
#include "cf/io/native_map.hpp"
#include "cf/io/native_scene.hpp"
#include "native_json.hpp"

namespace cf::io {

namespace {

using OJ = nlohmann::ordered_json;
using detail::point_json;
using detail::pose_json;
namespace sc = cf::scene;

OJ points_json(const std::vector<Eigen::Vector2d>& pts) {
  OJ a = OJ::array();
  for (const auto& p : pts) a.push_back(point_json(p));
  return a;
}

OJ strings_json(const std::vector<std::string>& v) {
  OJ a = OJ::array();
  for (const auto& s : v) a.push_back(s);
  return a;
}

OJ trajectory_json(const sc::Trajectory& t) {
  OJ j = OJ::object();
  j["t_us"] = OJ::array();
  j["poses"] = OJ::array();
  j["speed_mps"] = OJ::array();
  for (std::size_t k = 0; k < t.size(); ++k) {
    j["t_us"].push_back(t.t_us[k]);
    j["poses"].push_back(pose_json(t.pose[k]));
    j["speed_mps"].push_back(t.speed_mps[k]);
  }
  if (!t.valid.empty()) {
    j["valid"] = OJ::array();
    for (std::size_t k = 0; k < t.size(); ++k) j["valid"].push_back(t.is_valid(k));
  }
  return j;
}

OJ boundary_json(const sc::Boundary& b) {
  OJ j = OJ::object();
  j["polyline"] = points_json(b.polyline);
  j["marking"] = sc::to_string(b.marking);
  return j;
}

OJ neighbor_json(const sc::Neighbor& n) {
  OJ j = OJ::object();
  j["lane_id"] = n.lane_id;
  j["same_direction"] = n.same_direction;
  return j;
}

OJ lane_json(const sc::Lane& l) {
  OJ j = OJ::object();
  j["id"] = l.id;
  j["type"] = sc::to_string(l.type);
  j["centerline"] = points_json(l.centerline);
  j["left"] = boundary_json(l.left);
  j["right"] = boundary_json(l.right);
  j["bidirectional"] = l.bidirectional;
  if (l.speed_limit_mps) j["speed_limit_mps"] = *l.speed_limit_mps;
  j["successors"] = strings_json(l.successors);
  j["predecessors"] = strings_json(l.predecessors);
  if (l.left_neighbor) j["left_neighbor"] = neighbor_json(*l.left_neighbor);
  if (l.right_neighbor) j["right_neighbor"] = neighbor_json(*l.right_neighbor);
  if (l.junction_id) j["junction_id"] = *l.junction_id;
  if (l.turn) j["turn"] = *l.turn;
  return j;
}

OJ phases_json(const std::vector<sc::Signal::Phase>& states) {
  OJ a = OJ::array();
  for (const auto& ph : states) {
    OJ p = OJ::object();
    p["t_us"] = ph.t_us;
    p["state"] = sc::to_string(ph.state);
    a.push_back(p);
  }
  return a;
}

OJ stop_line_json(const sc::StopLine& s) {
  OJ a = OJ::object();
  a["id"] = s.id;
  a["line"] = points_json(s.line);
  a["lane_ids"] = strings_json(s.lane_ids);
  a["control"] = sc::to_string(s.control);
  if (s.signal_id) a["signal_id"] = *s.signal_id;
  return a;
}

OJ signal_json(const sc::Signal& s) {
  OJ a = OJ::object();
  a["id"] = s.id;
  a["states"] = phases_json(s.states);
  a["controlled_lanes"] = strings_json(s.controlled_lanes);
  if (s.position) a["position"] = pose_json(*s.position);
  return a;
}

}  // namespace

OJ detail::map_json(const sc::Map& m) {
  OJ j = OJ::object();
  j["name"] = m.name;
  j["lanes"] = OJ::array();
  for (const auto& l : m.lanes) j["lanes"].push_back(lane_json(l));
  j["drivable"] = OJ::array();
  for (const auto& d : m.drivable) {
    OJ a = OJ::object();
    a["outer"] = points_json(d.outer.vertices);
    a["holes"] = OJ::array();
    for (const auto& h : d.holes) a["holes"].push_back(points_json(h.vertices));
    j["drivable"].push_back(a);
  }
  j["zones"] = OJ::array();
  for (const auto& z : m.zones) {
    OJ a = OJ::object();
    a["id"] = z.id;
    a["kind"] = sc::to_string(z.kind);
    a["polygon"] = points_json(z.polygon.vertices);
    j["zones"].push_back(a);
  }
  j["crosswalks"] = OJ::array();
  for (const auto& c : m.crosswalks) {
    OJ a = OJ::object();
    a["id"] = c.id;
    a["polygon"] = points_json(c.polygon.vertices);
    j["crosswalks"].push_back(a);
  }
  j["stop_lines"] = OJ::array();
  for (const auto& s : m.stop_lines) j["stop_lines"].push_back(stop_line_json(s));
  j["signals"] = OJ::array();
  for (const auto& s : m.signals) j["signals"].push_back(signal_json(s));
  return j;
}

namespace {

OJ map_reference_json(const SceneMapReference& ref) {
  OJ j = OJ::object();
  j["ref"] = OJ::object();
  j["ref"]["path"] = ref.file.path;
  j["ref"]["sha256"] = ref.file.sha256;
  const MapSelection& sel = ref.select;
  OJ select = OJ::object();
  if (sel.lanes) select["lanes"] = strings_json(*sel.lanes);
  if (sel.drivable) {
    select["drivable"] = OJ::array();
    for (std::size_t i : *sel.drivable) select["drivable"].push_back(i);
  }
  if (sel.zones) select["zones"] = strings_json(*sel.zones);
  if (sel.crosswalks) select["crosswalks"] = strings_json(*sel.crosswalks);
  if (sel.stop_lines) select["stop_lines"] = strings_json(*sel.stop_lines);
  if (sel.signals) select["signals"] = strings_json(*sel.signals);
  if (!select.empty()) j["select"] = select;
  if (!sel.signal_states.empty()) {
    j["signal_states"] = OJ::array();
    for (const auto& [id, states] : sel.signal_states) {
      OJ e = OJ::object();
      e["id"] = id;
      e["states"] = phases_json(states);
      j["signal_states"].push_back(e);
    }
  }
  if (!sel.own_stop_lines.empty()) {
    j["stop_lines"] = OJ::array();
    for (const auto& x : sel.own_stop_lines) j["stop_lines"].push_back(stop_line_json(x));
  }
  if (!sel.own_signals.empty()) {
    j["signals"] = OJ::array();
    for (const auto& x : sel.own_signals) j["signals"].push_back(signal_json(x));
  }
  return j;
}

// The scene document with `map` as the value of "map" (embedded or a reference).
std::string scene_document(const cf::scene::Scene& scene, const OJ* map) {
  sc::Scene s = scene;  // id-keyed collections are written sorted, whatever order the caller built
  sc::sort_by_id(s);
  OJ j = OJ::object();
  j["format"] = "cfgen.scene";
  j["version"] = 1;
  j["id"] = s.id;
  j["source"] = s.source;
  j["t0_us"] = s.t0_us;
  j["meta"] = OJ::object();
  for (const auto& [k, v] : s.meta) j["meta"][k] = v;

  OJ ego = OJ::object();
  ego["id"] = s.ego.id;
  ego["footprint"] = OJ::object();
  ego["footprint"]["length_m"] = s.ego.footprint.length_m;
  ego["footprint"]["width_m"] = s.ego.footprint.width_m;
  ego["footprint"]["ref_to_center_m"] = s.ego.footprint.ref_to_center_m;
  ego["history"] = OJ::array();
  for (const auto& h : s.ego.history) {
    OJ e = OJ::object();
    e["t_us"] = h.t_us;
    e["pose"] = pose_json(h.pose);
    e["speed_mps"] = h.speed_mps;
    e["accel_mps2"] = h.accel_mps2;
    e["yaw_rate_radps"] = h.yaw_rate_radps;
    ego["history"].push_back(e);
  }
  if (s.ego.expert_future) ego["expert_future"] = trajectory_json(*s.ego.expert_future);
  j["ego"] = ego;

  OJ route = OJ::object();
  route["polyline"] = points_json(s.route.polyline);
  route["lane_ids"] = strings_json(s.route.lane_ids);
  route["commands"] = OJ::array();
  for (const auto& c : s.route.commands) {
    OJ e = OJ::object();
    e["s_m"] = c.s_m;
    e["command"] = c.command;
    route["commands"].push_back(e);
  }
  j["route"] = route;
  j["map"] = map ? *map : detail::map_json(s.map);

  j["agents"] = OJ::array();
  for (const auto& a : s.agents) {
    OJ e = OJ::object();
    e["id"] = a.id;
    e["class"] = sc::to_string(a.cls);
    e["length_m"] = a.length_m;
    e["width_m"] = a.width_m;
    e["trajectory"] = trajectory_json(a.trajectory);
    e["predicted"] = a.predicted;
    j["agents"].push_back(e);
  }
  j["sensors"] = OJ::array();
  for (const auto& r : s.sensors) {
    OJ e = OJ::object();
    e["channel"] = r.channel;
    e["t_us"] = r.t_us;
    e["path"] = r.path;
    j["sensors"].push_back(e);
  }
  return detail::pretty(j);
}

}  // namespace

std::string write_scene_json(const cf::scene::Scene& scene) { return scene_document(scene, nullptr); }

std::string write_scene_json(const cf::scene::Scene& scene, const SceneMapReference& ref) {
  const OJ map = map_reference_json(ref);
  return scene_document(scene, &map);
}

std::string write_map_json(const cf::scene::Map& map) {
  sc::Scene holder;  // the map's collections are written sorted by id, as in a scene
  holder.map = map;
  sc::sort_by_id(holder);
  OJ j = OJ::object();
  j["format"] = "cfgen.map";
  j["version"] = 1;
  const OJ members = detail::map_json(holder.map);
  for (auto it = members.begin(); it != members.end(); ++it) j[it.key()] = it.value();
  return detail::pretty(j);
}

}  // namespace cf::io
