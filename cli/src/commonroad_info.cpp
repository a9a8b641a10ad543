// `cfgen info FILE.xml` on a CommonRoad scenario: version, time step, lanelets, obstacles, signs, lights,
// intersections, planning problems, the time span, and what the reader ignored.
#include <cstdio>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "cf/io/commonroad.hpp"
#include "commonroad_inputs.hpp"

namespace cf::cli {

namespace {

using OJ = nlohmann::ordered_json;

std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string counts_text(const std::map<std::string, int>& c) {
  std::string out;
  for (const auto& [k, n] : c) out += (out.empty() ? "" : ", ") + k + " " + std::to_string(n);
  return out.empty() ? "" : " (" + out + ")";
}

std::string cycle_text(const cf::io::CrTrafficLight& l) {
  std::string out;
  for (const auto& e : l.cycle) out += (out.empty() ? "" : " ") + e.color + " " + std::to_string(e.duration_steps);
  return out + ", offset " + std::to_string(l.time_offset_steps);
}

}  // namespace

int print_commonroad_info(const std::string& path, bool json) {
  const auto r = cf::io::read_commonroad_file(path);
  if (!r) {
    for (const auto& d : r.diagnostics()) std::cerr << cf::format_diagnostic(d) << "\n";
    return 1;
  }
  const auto& sc = r.value();
  std::map<std::string, int> lanelet_types, static_types, dynamic_types;
  for (const auto& l : sc.lanelets) {
    if (l.types.empty()) ++lanelet_types["(none)"];
    for (const auto& t : l.types) ++lanelet_types[t];
  }
  int stop_lines = 0;
  for (const auto& l : sc.lanelets) stop_lines += l.stop_line ? 1 : 0;
  for (const auto& o : sc.obstacles) ++(o.is_dynamic ? dynamic_types : static_types)[o.type];
  const auto [k0, k1] = sc.step_span();
  const int n_dynamic = [&] {
    int n = 0;
    for (const auto& [k, v] : dynamic_types) n += v;
    return n;
  }();
  if (json) {
    OJ j = OJ::object();
    j["file"] = path;
    j["version"] = sc.version;
    j["benchmark_id"] = sc.benchmark_id;
    j["country"] = sc.country;
    j["time_step_s"] = sc.time_step_s;
    j["tags"] = sc.tags;
    j["lanelets"] = {{"total", sc.lanelets.size()}, {"by_type", lanelet_types}, {"stop_lines", stop_lines}};
    j["traffic_signs"] = sc.signs.size();
    OJ lights = OJ::array();
    for (const auto& l : sc.lights)
      lights.push_back({{"id", l.id}, {"cycle", cycle_text(l)}, {"active", l.active}});
    j["traffic_lights"] = lights;
    j["intersections"] = sc.intersections.size();
    j["obstacles"] = {{"static", static_types}, {"dynamic", dynamic_types}};
    OJ pps = OJ::array();
    for (const auto& p : sc.planning_problems) pps.push_back(p.id);
    j["planning_problems"] = pps;
    j["steps"] = {k0, k1};
    j["time_span_s"] = {static_cast<double>(k0) * sc.time_step_s, static_cast<double>(k1) * sc.time_step_s};
    OJ un = OJ::object();
    for (const auto& [kind, u] : sc.unsupported) un[kind] = u.count;
    j["ignored"] = un;
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << "file          " << path << " (CommonRoad " << sc.version << ", " << sc.benchmark_id << ")\n";
  std::cout << "time step     " << num(sc.time_step_s) << " s; steps " << k0 << " .. " << k1 << " ("
            << num(static_cast<double>(k0) * sc.time_step_s) << " .. " << num(static_cast<double>(k1) * sc.time_step_s) << " s)\n";
  if (!sc.tags.empty()) {
    std::cout << "tags         ";
    for (const auto& t : sc.tags) std::cout << " " << t;
    std::cout << "\n";
  }
  std::cout << "lanelets      " << sc.lanelets.size() << counts_text(lanelet_types) << ", " << stop_lines << " stop lines\n";
  std::cout << "signs         " << sc.signs.size() << "\n";
  std::cout << "lights        " << sc.lights.size();
  for (std::size_t i = 0; i < sc.lights.size(); ++i)
    std::cout << (i ? "; " : ": ") << sc.lights[i].id << " (" << cycle_text(sc.lights[i]) << ")";
  std::cout << "\n";
  std::cout << "intersections " << sc.intersections.size() << "\n";
  std::cout << "obstacles     " << n_dynamic << " dynamic" << counts_text(dynamic_types) << ", "
            << (sc.obstacles.size() - static_cast<std::size_t>(n_dynamic)) << " static" << counts_text(static_types) << "\n";
  std::cout << "planning      " << sc.planning_problems.size() << " problem(s)";
  for (std::size_t i = 0; i < sc.planning_problems.size(); ++i) std::cout << (i ? ", " : ": ") << sc.planning_problems[i].id;
  std::cout << "\n";
  if (!sc.unsupported.empty()) {
    std::cout << "ignored      ";
    for (const auto& [kind, u] : sc.unsupported) std::cout << " [" << kind << ": " << u.count << "]";
    std::cout << "\n";
  }
  return 0;
}

}  // namespace cf::cli
