// cf::core::check_scene_limits: one diagnostic per exceeded limit, naming the part, its size, the limit and the
// option; nothing at or below a limit; 0 disables a limit.
#include "cf/core/scene_limits.hpp"

#include <gtest/gtest.h>

namespace cf::core {
namespace {

cf::scene::Scene scene_with(std::size_t ring_vertices, std::size_t lanes, std::size_t agents) {
  cf::scene::Scene s;
  cf::PolygonWithHoles2 pw;
  for (std::size_t k = 0; k < ring_vertices; ++k) pw.outer.vertices.emplace_back(static_cast<double>(k), k % 2 ? 1.0 : 0.0);
  s.map.drivable.push_back(pw);
  for (std::size_t i = 0; i < lanes; ++i) {
    cf::scene::Lane l;
    l.id = std::to_string(i);
    l.id.insert(0, 1, 'l');
    l.centerline = {{0, 0}, {1, 0}};
    s.map.lanes.push_back(l);
  }
  s.agents.resize(agents);
  return s;
}

TEST(SceneLimits, WithinEveryLimitNothingIsReported) {
  const SceneLimits lim{.max_drivable_vertices = 10, .max_polygon_vertices = 10, .max_lanes = 3, .max_agents = 2};
  EXPECT_TRUE(check_scene_limits(scene_with(10, 3, 2), lim, "s.json").empty());
}

TEST(SceneLimits, EachExceededLimitIsOneDiagnosticNamingPartSizeLimitAndOption) {
  const SceneLimits lim{.max_drivable_vertices = 12, .max_polygon_vertices = 10, .max_lanes = 3, .max_agents = 2};
  auto s = scene_with(11, 4, 3);
  s.map.drivable.push_back(s.map.drivable.front());  // 22 vertices in all
  s.map.lanes[1].centerline.resize(11, {5, 5});
  const auto d = check_scene_limits(s, lim, "big.json");
  ASSERT_EQ(d.size(), 6u);
  for (const auto& x : d) {
    EXPECT_EQ(x.file, "big.json");
    EXPECT_EQ(x.severity, Severity::kError);
  }
  EXPECT_EQ(format_diagnostic(d[0]),
            "big.json: /map/drivable/0/outer: scene too large: drivable polygon 0 outer ring has 11 vertices, more than "
            "the limit 10 (--max-polygon-vertices)");
  EXPECT_EQ(d[1].field, "/map/drivable/1/outer");
  EXPECT_EQ(format_diagnostic(d[2]),
            "big.json: /map/drivable: scene too large: the drivable area has 22 vertices, more than the limit 12 "
            "(--max-drivable-vertices)");
  EXPECT_EQ(d[3].message, "scene too large: the map has 4 lanes, more than the limit 3 (--max-lanes)");
  EXPECT_EQ(d[4].message,
            "scene too large: lane 'l1' centerline has 11 vertices, more than the limit 10 (--max-polygon-vertices)");
  EXPECT_EQ(format_diagnostic(d[5]),
            "big.json: /agents: scene too large: the scene has 3 agents, more than the limit 2 (--max-agents)");
}

TEST(SceneLimits, ZeroDisablesALimitAndTheDefaultsAdmitLargeScenes) {
  SceneLimits off;
  off.max_drivable_vertices = off.max_polygon_vertices = off.max_lanes = off.max_agents = 0;
  EXPECT_TRUE(check_scene_limits(scene_with(1000, 100, 100), off, "s.json").empty());
  EXPECT_TRUE(check_scene_limits(scene_with(100'000, 5'000, 5'000), SceneLimits{}, "s.json").empty());
  EXPECT_EQ(check_scene_limits(scene_with(3, 0, 10'001), SceneLimits{}, "s.json").size(), 1u);
}

}  // namespace
}  // namespace cf::core
