// Scene size limits (scene_limits.hpp): counts only, O(size of the scene).
#include "cf/core/scene_limits.hpp"

namespace cf::core {

namespace {

struct LimitCheck {
  const std::string& file;
  std::vector<Diagnostic>& out;
  /// An error when `count` exceeds `limit` (0: no limit). `what` names the part ("lane 'x' centreline").
  void check(std::size_t count, std::size_t limit, const char* option, const std::string& field,
             const std::string& what, const char* unit) {
    if (limit == 0 || count <= limit) return;
    Diagnostic d;
    d.file = file;
    d.field = field;
    d.message = "scene too large: " + what + " has " + std::to_string(count) + " " + unit + ", more than the limit " +
                std::to_string(limit) + " (" + option + ")";
    out.push_back(std::move(d));
  }
};

}  // namespace

std::vector<Diagnostic> check_scene_limits(const cf::scene::Scene& scene, const SceneLimits& limits,
                                           const std::string& file) {
  std::vector<Diagnostic> out;
  LimitCheck c{file, out};
  const auto& map = scene.map;
  constexpr const char* kPoly = "--max-polygon-vertices";
  std::size_t drivable = 0;
  for (std::size_t i = 0; i < map.drivable.size(); ++i) {
    const auto& pw = map.drivable[i];
    const std::string at = "/map/drivable/" + std::to_string(i);
    drivable += pw.outer.vertices.size();
    c.check(pw.outer.vertices.size(), limits.max_polygon_vertices, kPoly, at + "/outer",
            "drivable polygon " + std::to_string(i) + " outer ring", "vertices");
    for (std::size_t h = 0; h < pw.holes.size(); ++h) {
      drivable += pw.holes[h].vertices.size();
      c.check(pw.holes[h].vertices.size(), limits.max_polygon_vertices, kPoly, at + "/holes/" + std::to_string(h),
              "drivable polygon " + std::to_string(i) + " hole " + std::to_string(h), "vertices");
    }
  }
  c.check(drivable, limits.max_drivable_vertices, "--max-drivable-vertices", "/map/drivable", "the drivable area",
          "vertices");
  c.check(map.lanes.size(), limits.max_lanes, "--max-lanes", "/map/lanes", "the map", "lanes");
  // Lanes, crosswalks, zones and stop lines are sorted by id after reading: named by id, not by file index.
  for (const auto& l : map.lanes) {
    c.check(l.centerline.size(), limits.max_polygon_vertices, kPoly, "/map/lanes", "lane '" + l.id + "' centerline", "vertices");
    c.check(l.left.polyline.size(), limits.max_polygon_vertices, kPoly, "/map/lanes", "lane '" + l.id + "' left boundary", "vertices");
    c.check(l.right.polyline.size(), limits.max_polygon_vertices, kPoly, "/map/lanes", "lane '" + l.id + "' right boundary", "vertices");
  }
  for (const auto& w : map.crosswalks)
    c.check(w.polygon.vertices.size(), limits.max_polygon_vertices, kPoly, "/map/crosswalks", "crosswalk '" + w.id + "'", "vertices");
  for (const auto& z : map.zones)
    c.check(z.polygon.vertices.size(), limits.max_polygon_vertices, kPoly, "/map/zones", "zone '" + z.id + "'", "vertices");
  for (const auto& s : map.stop_lines)
    c.check(s.line.size(), limits.max_polygon_vertices, kPoly, "/map/stop_lines", "stop line '" + s.id + "'", "vertices");
  c.check(scene.agents.size(), limits.max_agents, "--max-agents", "/agents", "the scene", "agents");
  return out;
}

}  // namespace cf::core
