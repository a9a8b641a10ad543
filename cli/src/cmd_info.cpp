// `cfgen info SCENE [--json]`: what a native scene holds.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "cf/io/native_scene.hpp"
#include "commands.hpp"
#include "commonroad_inputs.hpp"

namespace cf::cli {

namespace {

namespace sc = cf::scene;
using OJ = nlohmann::ordered_json;

// Fixed, locale-independent number formatting for the text report.
std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

double polyline_length_m(const Polyline2& p) {
  double s = 0.0;
  for (std::size_t k = 1; k < p.size(); ++k) s += (p[k] - p[k - 1]).norm();
  return s;
}

struct Summary {
  std::map<std::string, int> lanes_by_type, zones_by_kind, agents_by_class;
  std::size_t drivable_vertices = 0, drivable_holes = 0;
  std::map<std::string, std::string> signal_state_at_t0;
};

Summary summarise(const sc::Scene& s) {
  Summary m;
  for (const auto& l : s.map.lanes) ++m.lanes_by_type[sc::to_string(l.type)];
  for (const auto& z : s.map.zones) ++m.zones_by_kind[sc::to_string(z.kind)];
  for (const auto& a : s.agents) ++m.agents_by_class[sc::to_string(a.cls)];
  for (const auto& d : s.map.drivable) {
    m.drivable_vertices += d.outer.vertices.size();
    for (const auto& h : d.holes) m.drivable_vertices += h.vertices.size();
    m.drivable_holes += d.holes.size();
  }
  for (const auto& sig : s.map.signals) m.signal_state_at_t0[sig.id] = sc::to_string(sig.state_at(0));
  return m;
}

std::string counts(const std::map<std::string, int>& c) {
  std::string out;
  for (const auto& [k, n] : c) out += (out.empty() ? "" : ", ") + k + " " + std::to_string(n);
  return out.empty() ? "" : " (" + out + ")";
}

OJ counts_json(const std::map<std::string, int>& c) {
  OJ j = OJ::object();
  for (const auto& [k, n] : c) j[k] = n;
  return j;
}

void print_text(const sc::Scene& s, const Summary& m) {
  const auto& cur = s.ego.current();
  std::cout << "scene       " << s.id << " (source " << s.source << ", t0_us " << s.t0_us << ")\n";
  if (!s.meta.empty()) {
    std::cout << "meta       ";
    for (const auto& [k, v] : s.meta) std::cout << " " << k << "=" << v;
    std::cout << "\n";
  }
  std::cout << "ego         " << s.ego.id << ": footprint " << num(s.ego.footprint.length_m) << " x "
            << num(s.ego.footprint.width_m) << " m (reference " << num(s.ego.footprint.ref_to_center_m)
            << " m behind centre), speed " << num(cur.speed_mps) << " m/s, pose (" << num(cur.pose.position.x())
            << ", " << num(cur.pose.position.y()) << ", " << num(cur.pose.yaw_rad) << " rad)\n";
  std::cout << "history     " << s.ego.history.size() << " samples, " << num(sc::us_to_seconds(s.ego.history.front().t_us))
            << " .. " << num(sc::us_to_seconds(cur.t_us)) << " s\n";
  if (s.ego.expert_future && !s.ego.expert_future->empty())
    std::cout << "expert      yes, " << s.ego.expert_future->size() << " samples, "
              << num(sc::us_to_seconds(s.ego.expert_future->t_us.front())) << " .. "
              << num(sc::us_to_seconds(s.ego.expert_future->t_us.back())) << " s\n";
  else
    std::cout << "expert      no\n";
  std::cout << "route       " << num(polyline_length_m(s.route.polyline)) << " m, " << s.route.lane_ids.size()
            << " lanes, commands:";
  if (s.route.commands.empty()) std::cout << " none";
  for (const auto& c : s.route.commands) std::cout << " " << c.command << "@" << num(c.s_m) << "m";
  std::cout << "\n";
  std::cout << "lanes       " << s.map.lanes.size() << counts(m.lanes_by_type) << "\n";
  std::cout << "drivable    " << s.map.drivable.size() << " polygons, " << m.drivable_vertices << " vertices, "
            << m.drivable_holes << " holes\n";
  std::cout << "zones       " << s.map.zones.size() << counts(m.zones_by_kind) << "\n";
  std::cout << "crosswalks  " << s.map.crosswalks.size() << "\n";
  std::cout << "stop lines  " << s.map.stop_lines.size() << "\n";
  std::cout << "signals     " << s.map.signals.size();
  for (const auto& [id, st] : m.signal_state_at_t0) std::cout << (id == m.signal_state_at_t0.begin()->first ? ": " : ", ") << id << " " << st;
  std::cout << "\n";
  std::cout << "agents      " << s.agents.size() << counts(m.agents_by_class) << "\n";
  std::cout << "sensors     " << s.sensors.size();
  for (std::size_t k = 0; k < s.sensors.size(); ++k) std::cout << (k ? ", " : ": ") << s.sensors[k].channel;
  std::cout << "\n";
}

void print_json(const sc::Scene& s, const Summary& m) {
  const auto& cur = s.ego.current();
  OJ j = OJ::object();
  j["id"] = s.id;
  j["source"] = s.source;
  j["t0_us"] = s.t0_us;
  j["meta"] = OJ::object();
  for (const auto& [k, v] : s.meta) j["meta"][k] = v;
  OJ ego = OJ::object();
  ego["id"] = s.ego.id;
  ego["length_m"] = s.ego.footprint.length_m;
  ego["width_m"] = s.ego.footprint.width_m;
  ego["ref_to_center_m"] = s.ego.footprint.ref_to_center_m;
  ego["speed_mps"] = cur.speed_mps;
  ego["pose"] = OJ::array({cur.pose.position.x(), cur.pose.position.y(), cur.pose.yaw_rad});
  ego["history_samples"] = s.ego.history.size();
  ego["history_start_us"] = s.ego.history.front().t_us;
  const bool expert = s.ego.expert_future && !s.ego.expert_future->empty();
  ego["expert_future"] = expert;
  ego["expert_future_samples"] = expert ? s.ego.expert_future->size() : 0;
  ego["expert_future_end_us"] = expert ? s.ego.expert_future->t_us.back() : 0;
  j["ego"] = ego;
  OJ route = OJ::object();
  route["length_m"] = polyline_length_m(s.route.polyline);
  route["lane_ids"] = s.route.lane_ids;
  route["commands"] = OJ::array();
  for (const auto& c : s.route.commands) route["commands"].push_back({{"s_m", c.s_m}, {"command", c.command}});
  j["route"] = route;
  j["lanes"] = {{"total", s.map.lanes.size()}, {"by_type", counts_json(m.lanes_by_type)}};
  j["drivable"] = {{"polygons", s.map.drivable.size()}, {"vertices", m.drivable_vertices}, {"holes", m.drivable_holes}};
  j["zones"] = {{"total", s.map.zones.size()}, {"by_kind", counts_json(m.zones_by_kind)}};
  j["crosswalks"] = s.map.crosswalks.size();
  j["stop_lines"] = s.map.stop_lines.size();
  OJ sig = OJ::object();
  for (const auto& [id, st] : m.signal_state_at_t0) sig[id] = st;
  j["signals"] = {{"total", s.map.signals.size()}, {"state_at_t0", sig}};
  j["agents"] = {{"total", s.agents.size()}, {"by_class", counts_json(m.agents_by_class)}};
  OJ sensors = OJ::array();
  for (const auto& r : s.sensors) sensors.push_back(r.channel);
  j["sensors"] = sensors;
  std::cout << j.dump(2) << "\n";
}

}  // namespace

void add_info_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("info", "Summarise what a native scene file holds (ego, route, map, agents, sensors), "
                                         "or a CommonRoad XML file (lanelets, obstacles, lights, time span)");
  auto path = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  cmd->add_option("scene", *path, "A cfgen.scene JSON file or a CommonRoad XML file")->required();
  cmd->add_flag("--json", *json, "Print the summary as JSON");
  cmd->callback([path, json, &exit_code] {
    if (cf::io::looks_like_commonroad_file(*path)) {
      exit_code = print_commonroad_info(*path, *json);
      return;
    }
    const auto scene = cf::io::read_scene_file(*path);
    if (!scene) {
      for (const auto& d : scene.diagnostics()) std::cerr << cf::format_diagnostic(d) << "\n";
      exit_code = 1;
      return;
    }
    const Summary m = summarise(*scene);
    if (*json)
      print_json(*scene, m);
    else
      print_text(*scene, m);
    exit_code = 0;
  });
}

}  // namespace cf::cli
