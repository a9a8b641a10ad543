#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <sstream>

#include "cf/io/native_file.hpp"
#include "cf/io/native_scene.hpp"
#include "scene_compare.hpp"

namespace sc = cf::scene;
using cf::io::read_scene_file;
using cf::io::read_scene_json;
using cf::io::write_scene_json;

namespace {

std::string data(const std::string& rel) { return std::string(CF_TEST_DATA_DIR) + "/" + rel; }

std::vector<std::string> formatted(const std::vector<cf::Diagnostic>& ds) {
  std::vector<std::string> out;
  for (const auto& d : ds) out.push_back(cf::format_diagnostic(d));
  return out;
}

// "pointer: message" pairs of a failed read of an in-memory document (positions are tested on files).
std::vector<std::string> problems(const std::string& text) {
  const auto r = read_scene_json(text, "mem.json");
  EXPECT_FALSE(r.ok());
  std::vector<std::string> out;
  for (const auto& d : r.diagnostics()) out.push_back(d.field + ": " + d.message);
  return out;
}

nlohmann::json minimal_json() {
  std::ifstream in(data("scenes/minimal.json"));
  return nlohmann::json::parse(in);
}

double signed_area(const cf::Polygon2& p) {
  double a = 0;
  for (std::size_t k = 0; k < p.vertices.size(); ++k) {
    const auto& u = p.vertices[k];
    const auto& v = p.vertices[(k + 1) % p.vertices.size()];
    a += u.x() * v.y() - u.y() * v.x();
  }
  return a / 2;
}

}  // namespace

TEST(ReadScene, MinimalSceneGetsTheDocumentedDefaults) {
  const auto r = read_scene_file(data("scenes/minimal.json"));
  ASSERT_TRUE(r.ok()) << formatted(r.diagnostics()).front();
  const sc::Scene& s = *r;
  EXPECT_EQ(s.id, "minimal");
  EXPECT_EQ(s.source, "native");
  EXPECT_EQ(s.t0_us, 0);
  EXPECT_TRUE(s.meta.empty());
  EXPECT_EQ(s.ego.id, "ego");
  EXPECT_EQ(s.ego.footprint.ref_to_center_m, 0.0);
  ASSERT_EQ(s.ego.history.size(), 3u);
  EXPECT_EQ(s.ego.history[0].t_us, -1'000'000);
  EXPECT_EQ(s.ego.history[0].pose.position, Eigen::Vector2d(-10.0, 0.0));
  EXPECT_EQ(s.ego.current().accel_mps2, 0.0);
  EXPECT_EQ(s.ego.current().yaw_rate_radps, 0.0);
  EXPECT_FALSE(s.ego.expert_future.has_value());
  EXPECT_TRUE(s.route.lane_ids.empty());
  EXPECT_TRUE(s.route.commands.empty());
  ASSERT_EQ(s.map.lanes.size(), 1u);
  const sc::Lane& l = s.map.lanes[0];
  EXPECT_EQ(l.type, sc::LaneType::kDriving);
  EXPECT_EQ(l.left.marking, sc::MarkingType::kRoadEdge);
  EXPECT_FALSE(l.bidirectional);
  EXPECT_FALSE(l.speed_limit_mps.has_value());
  EXPECT_FALSE(l.left_neighbor.has_value());
  EXPECT_TRUE(s.map.drivable.empty());
  EXPECT_TRUE(s.agents.empty());
  EXPECT_TRUE(s.sensors.empty());
  EXPECT_TRUE(r.diagnostics().empty());
}

TEST(ReadScene, FullSceneIsSortedOrientedWrappedAndPredicted) {
  const auto r = read_scene_file(data("scenes/full.json"));
  ASSERT_TRUE(r.ok()) << formatted(r.diagnostics()).front();
  const sc::Scene& s = *r;
  EXPECT_EQ(s.t0_us, 123456789);
  EXPECT_EQ(s.meta.at("weather"), "clear");
  EXPECT_EQ(s.ego.id, "hero");
  EXPECT_EQ(s.ego.footprint.ref_to_center_m, 1.4);
  EXPECT_EQ(s.ego.current().accel_mps2, -0.5);
  EXPECT_EQ(s.ego.current().yaw_rate_radps, 0.05);
  ASSERT_TRUE(s.ego.expert_future.has_value());
  // 6.5 rad is outside (-pi, pi] and gets wrapped; values inside stay bit-identical.
  EXPECT_NEAR(s.ego.expert_future->pose[1].yaw_rad, 6.5 - 2 * std::numbers::pi, 1e-12);
  EXPECT_EQ(s.ego.current().pose.yaw_rad, 0.1);
  ASSERT_EQ(s.map.lanes.size(), 3u);
  EXPECT_EQ(s.map.lanes[0].id, "l1");
  EXPECT_EQ(s.map.lanes[1].id, "l2");
  EXPECT_EQ(s.map.lanes[2].id, "l3");
  EXPECT_EQ(s.map.lanes[0].speed_limit_mps, 13.9);
  EXPECT_EQ(s.map.lanes[0].left_neighbor->lane_id, "l3");
  EXPECT_FALSE(s.map.lanes[0].left_neighbor->same_direction);
  EXPECT_TRUE(s.map.lanes[2].right_neighbor->same_direction);  // default
  EXPECT_EQ(s.map.lanes[1].left.marking, sc::MarkingType::kSolidDashed);
  EXPECT_EQ(s.map.lanes[1].right.marking, sc::MarkingType::kNone);  // default
  EXPECT_EQ(s.map.lanes[1].junction_id, "j1");
  EXPECT_EQ(s.map.lanes[1].turn, "straight");
  EXPECT_EQ(s.map.lanes[2].type, sc::LaneType::kBidirectional);
  // The file gives the outer ring clockwise and the hole counter-clockwise: both are flipped.
  ASSERT_EQ(s.map.drivable.size(), 1u);
  EXPECT_GT(signed_area(s.map.drivable[0].outer), 0.0);
  EXPECT_NEAR(signed_area(s.map.drivable[0].outer), 80.0 * 7.0, 1e-9);
  ASSERT_EQ(s.map.drivable[0].holes.size(), 1u);
  EXPECT_LT(signed_area(s.map.drivable[0].holes[0]), 0.0);
  ASSERT_EQ(s.map.stop_lines.size(), 2u);
  EXPECT_EQ(s.map.stop_lines[0].id, "s0");
  EXPECT_EQ(s.map.stop_lines[0].control, sc::StopControl::kYield);
  EXPECT_FALSE(s.map.stop_lines[0].signal_id.has_value());
  EXPECT_EQ(s.map.stop_lines[1].signal_id, "tl1");
  ASSERT_EQ(s.map.signals.size(), 1u);
  EXPECT_EQ(s.map.signals[0].state_at(0), sc::SignalState::kGreen);
  EXPECT_EQ(s.map.signals[0].state_at(3'500'000), sc::SignalState::kRed);
  EXPECT_EQ(s.map.signals[0].position->yaw_rad, 3.14159);
  ASSERT_EQ(s.agents.size(), 3u);
  EXPECT_EQ(s.agents[0].id, "car1");
  EXPECT_EQ(s.agents[1].id, "cone");
  EXPECT_EQ(s.agents[2].id, "ped1");
  // car1: a logged trajectory with a gap.
  EXPECT_FALSE(s.agents[0].predicted);
  EXPECT_EQ(s.agents[0].trajectory.valid, (std::vector<bool>{true, false, true}));
  // ped1: a current state becomes an explicit constant-velocity prediction, 0..4 s at 0.1 s.
  const sc::Agent& ped = s.agents[2];
  EXPECT_EQ(ped.cls, sc::AgentClass::kPedestrian);
  EXPECT_TRUE(ped.predicted);
  ASSERT_EQ(ped.trajectory.size(), 41u);
  EXPECT_EQ(ped.trajectory.t_us.front(), 0);
  EXPECT_EQ(ped.trajectory.t_us.back(), 4'000'000);
  EXPECT_NEAR(ped.trajectory.pose.back().position.x(), 16.0, 1e-9);
  EXPECT_NEAR(ped.trajectory.pose.back().position.y(), -3.0 + 1.4 * 4.0, 1e-9);
  ASSERT_EQ(s.sensors.size(), 1u);
  EXPECT_EQ(s.sensors[0].path, "camera/rgb_front/00040.jpg");
}

TEST(WriteScene, RoundTripPreservesTheScene) {
  for (const char* name : {"scenes/minimal.json", "scenes/full.json"}) {
    SCOPED_TRACE(name);
    const auto first = read_scene_file(data(name));
    ASSERT_TRUE(first.ok());
    const std::string text = write_scene_json(*first);
    const auto second = read_scene_json(text, "written.json");
    ASSERT_TRUE(second.ok()) << formatted(second.diagnostics()).front();
    cf::io::testing::expect_same_scene(*first, *second);
    EXPECT_EQ(write_scene_json(*second), text);  // and the bytes are stable
  }
}

TEST(WriteScene, OutputIsIndependentOfCollectionOrder) {
  const auto r = read_scene_file(data("scenes/full.json"));
  ASSERT_TRUE(r.ok());
  sc::Scene shuffled = *r;
  std::reverse(shuffled.agents.begin(), shuffled.agents.end());
  std::reverse(shuffled.map.lanes.begin(), shuffled.map.lanes.end());
  EXPECT_EQ(write_scene_json(shuffled), write_scene_json(*r));
}

TEST(WriteScene, UsesTheDocumentedKeyOrderAndShortestNumbers) {
  const auto r = read_scene_file(data("scenes/full.json"));
  ASSERT_TRUE(r.ok());
  const std::string text = write_scene_json(*r);
  const std::vector<std::string> top{"\"format\"", "\"version\"", "\"id\"",  "\"source\"", "\"t0_us\"", "\"meta\"",
                                     "\"ego\"",    "\"route\"",   "\"map\"", "\"agents\"", "\"sensors\""};
  std::size_t last = 0;
  for (const auto& k : top) {
    const std::size_t at = text.find("\n  " + k + ":");
    ASSERT_NE(at, std::string::npos) << k;
    EXPECT_GT(at, last) << k;
    last = at;
  }
  EXPECT_NE(text.find("\"speed_limit_mps\": 13.9,"), std::string::npos);
  EXPECT_NE(text.find("\"pose\": [0.0, 0.0, 0.1]"), std::string::npos);
  EXPECT_EQ(text.back(), '\n');
}

// ---- every malformed file: the exact diagnostics ----

struct BadCase {
  const char* file;
  std::vector<std::string> expected;  ///< "line:column: pointer: message", the file prefix is added
};

class BadScene : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadScene, ReportsExactDiagnostics) {
  const BadCase& c = GetParam();
  const std::string path = data(std::string("bad/") + c.file);
  const auto r = read_scene_file(path);
  ASSERT_FALSE(r.ok());
  std::vector<std::string> expected;
  for (const auto& e : c.expected) expected.push_back(path + ":" + e);
  EXPECT_EQ(formatted(r.diagnostics()), expected);
}

const std::string kTopKeys = "agents, ego, format, id, map, meta, route, sensors, source, t0_us, version";

INSTANTIATE_TEST_SUITE_P(
    Files, BadScene,
    ::testing::Values(
        BadCase{"syntax_error.json",
                {"4:6: JSON syntax error: syntax error while parsing object - unexpected string literal; expected '}'"}},
        BadCase{"missing_required.json", {"6:18: /ego/footprint/width_m: missing required key \"width_m\""}},
        BadCase{"wrong_type.json", {"9:64: /ego/history/1/speed_mps: expected number, got string"}},
        BadCase{"non_finite.json",
                {"9:64: /ego/history/1/speed_mps: number 1e400 is not finite (it overflows a double)"}},
        BadCase{"unknown_enum.json",
                {"19:72: /map/lanes/0/left/marking: unknown marking \"dotted\" (expected one of: none, dashed, solid, "
                 "double_solid, double_dashed, solid_dashed, dashed_solid, botts_dots, road_edge)"}},
        BadCase{"unknown_key.json",
                {"18:9: /map/lanes/0/bidirectonal: unknown key \"bidirectonal\" (did you mean \"bidirectional\"?)"}},
        BadCase{"polygon_too_few_points.json",
                {"23:28: /map/drivable/0/outer: polygon needs at least 3 points, got 2"}},
        BadCase{"polygon_self_intersecting.json",
                {"23:28: /map/drivable/0/outer: polygon is self-intersecting: edge 0-1 crosses edge 2-3"}},
        BadCase{"timestamps_not_increasing.json",
                {"9:16: /ego/history/1/t_us: timestamps must increase: t_us -1000000 follows -1000000"}},
        BadCase{"non_positive_box.json",
                {"25:52: /agents/0/length_m: must be > 0 (got -4.5)", "25:69: /agents/0/width_m: must be > 0 (got 0.0)"}},
        BadCase{"unknown_reference.json",
                {"13:71: /route/lane_ids/1: unknown lane \"l9\"",
                 "23:126: /map/stop_lines/0/signal_id: unknown signal \"tl9\""}},
        BadCase{"duplicate_ids.json",
                {"23:15: /map/lanes/1/id: duplicate lane id \"l1\" (first defined at /map/lanes/0)"}},
        BadCase{"many_errors.json",
                {"2:13: /format: expected \"cfgen.scene\", got \"cfgen.scenario\"",
                 "3:14: /version: unsupported version 2 (this reader supports version 1)",
                 "5:3: /colour: unknown key \"colour\" (allowed: " + kTopKeys + ")",
                 "9:33: /ego/history/0/pose: expected pose [x_m, y_m, yaw_rad] with 3 numbers, got 2",
                 "10:16: /ego/history/1/t_us: the last history sample must be at t_us = 0 (the decision time), got "
                 "-100000",
                 "13:25: /route/polyline: polyline needs at least 2 points, got 1",
                 "13:76: /route/commands/0/command: unknown route command \"uturn\" (expected one of: follow, left, "
                 "right, straight, change_left, change_right)",
                 "18:17: /map/lanes/0/type: unknown lane type \"highway\" (expected one of: driving, shoulder, "
                 "parking, bidirectional, biking, sidewalk, restricted, other)",
                 "22:24: /map/lanes/0/successors/0: unknown lane \"l2\"",
                 "25:82: /map/crosswalks/0/polygon/3: polygon ring is closed (the last point repeats the first); omit "
                 "the repeat",
                 "28:29: /agents/0/class: unknown agent class \"truck\" (expected one of: vehicle, pedestrian, "
                 "cyclist, static_obstacle)",
                 "29:51: /agents/0/trajectory/poses: expected 2 poses (one per t_us), got 1"}}),
    [](const ::testing::TestParamInfo<BadCase>& info) {
      std::string n = info.param.file;
      n = n.substr(0, n.find('.'));
      return n;
    });

// ---- further checks on in-memory documents (pointer and message) ----

TEST(ReadScene, MissingFileIsOneDiagnostic) {
  const auto r = read_scene_file(data("bad/does_not_exist.json"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(formatted(r.diagnostics()),
            std::vector<std::string>{data("bad/does_not_exist.json") + ": cannot open file: no such file"});
}

TEST(ReadScene, NonFiniteLiteralsAreSyntaxErrorsThatSaySo) {
  auto j = minimal_json().dump();
  j.replace(j.find("10.0"), 4, "NaN");
  const auto r = read_scene_json(j, "mem.json");
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.diagnostics().size(), 1u);
  EXPECT_EQ(r.diagnostics()[0].message.rfind("JSON syntax error: non-finite number NaN is not valid JSON (", 0), 0u)
      << r.diagnostics()[0].message;
  EXPECT_EQ(r.diagnostics()[0].line, 1);
}

TEST(ReadScene, IntegersMustBeIntegers) {
  auto j = minimal_json();
  j["ego"]["history"][0]["t_us"] = -1.5e6;
  j["t0_us"] = "0";
  EXPECT_EQ(problems(j.dump()),
            (std::vector<std::string>{"/ego/history/0/t_us: expected integer, got non-integer number -1500000.0",
                                      "/t0_us: expected integer, got string"}));
}

TEST(ReadScene, AnIntegerBeyondInt64IsOutOfRange) {
  auto j = minimal_json();
  j["t0_us"] = std::numeric_limits<std::uint64_t>::max();
  EXPECT_EQ(problems(j.dump()),
            (std::vector<std::string>{"/t0_us: integer 18446744073709551615 is out of range"}));
}

TEST(ReadScene, StopLineControlledBySignalNeedsASignalId) {
  auto j = minimal_json();
  j["map"]["stop_lines"] = {{{"id", "s1"}, {"line", {{1.0, -1.75}, {1.0, 1.75}}}, {"control", "signal"}}};
  EXPECT_EQ(problems(j.dump()), (std::vector<std::string>{"/map/stop_lines/0/signal_id: missing key \"signal_id\" "
                                                          "(required when control is \"signal\")"}));
}

TEST(ReadScene, AgentNeedsExactlyOneOfTrajectoryAndState) {
  auto j = minimal_json();
  const nlohmann::json state = {{"pose", {1.0, 2.0, 0.0}}, {"speed_mps", 1.0}};
  const nlohmann::json traj = {{"t_us", {0}}, {"poses", {{1.0, 2.0, 0.0}}}, {"speed_mps", {1.0}}};
  j["agents"] = {{{"id", "a"}, {"class", "cyclist"}, {"length_m", 1.8}, {"width_m", 0.6}},
                 {{"id", "b"}, {"class", "cyclist"}, {"length_m", 1.8}, {"width_m", 0.6}, {"state", state},
                  {"trajectory", traj}}};
  EXPECT_EQ(problems(j.dump()),
            (std::vector<std::string>{"/agents/0/trajectory: missing required key \"trajectory\" (or \"state\")",
                                      "/agents/1/state: give either \"trajectory\" or \"state\", not both"}));
}

TEST(ReadScene, AgentTrajectoriesStartAtOrBeforeT0AndExpertFuturesAfter) {
  auto j = minimal_json();
  j["agents"] = {{{"id", "a"}, {"class", "vehicle"}, {"length_m", 4.0}, {"width_m", 2.0},
                  {"trajectory", {{"t_us", {100000}}, {"poses", {{1.0, 2.0, 0.0}}}, {"speed_mps", {1.0}}}}}};
  j["ego"]["expert_future"] = {{"t_us", {0, 500000}}, {"poses", {{0.0, 0.0, 0.0}, {5.0, 0.0, 0.0}}},
                               {"speed_mps", {10.0, 10.0}}};
  EXPECT_EQ(problems(j.dump()),
            (std::vector<std::string>{
                "/agents/0/trajectory/t_us/0: an agent trajectory must start at or before t0 (first t_us <= 0), got "
                "100000",
                "/ego/expert_future/t_us/0: expert_future times must be > 0 (after t0), got 0"}));
}

TEST(ReadScene, DegeneratePolygonsAreRejected) {
  auto j = minimal_json();
  j["map"]["crosswalks"] = {{{"id", "a"}, {"polygon", {{0.0, 0.0}, {1.0, 0.0}, {0.5, 1e-12}}}},
                            {{"id", "b"}, {"polygon", {{0.0, 0.0}, {1.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}}}},
                            {{"id", "c"}, {"polygon", {{0.0, 0.0}, {2.0, 0.0}, {1.0, 0.0}, {1.0, 1.0}}}}};
  EXPECT_EQ(problems(j.dump()),
            (std::vector<std::string>{"/map/crosswalks/0/polygon: polygon has zero area",
                                      "/map/crosswalks/1/polygon/2: point 2 repeats point 1 (zero-length edge)",
                                      "/map/crosswalks/2/polygon: polygon is self-intersecting: edge 0-1 folds back onto "
                                      "edge 1-2"}));
}

TEST(ReadScene, DuplicateIdsAreReportedPerCollectionAndAgainstTheEgo) {
  auto j = minimal_json();
  const nlohmann::json state = {{"pose", {1.0, 2.0, 0.0}}, {"speed_mps", 1.0}};
  j["agents"] = {{{"id", "x"}, {"class", "vehicle"}, {"length_m", 4.0}, {"width_m", 2.0}, {"state", state}},
                 {{"id", "x"}, {"class", "vehicle"}, {"length_m", 4.0}, {"width_m", 2.0}, {"state", state}},
                 {{"id", "ego"}, {"class", "vehicle"}, {"length_m", 4.0}, {"width_m", 2.0}, {"state", state}}};
  // A zone may share an id with an agent: uniqueness is per collection.
  j["map"]["zones"] = {{{"id", "x"}, {"kind", "conflict"}, {"polygon", {{0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}}}}};
  EXPECT_EQ(problems(j.dump()),
            (std::vector<std::string>{"/agents/1/id: duplicate agent id \"x\" (first defined at /agents/0)",
                                      "/agents/2/id: agent id \"ego\" is the ego's id"}));
}

TEST(ReadScene, TooManyErrorsAreCappedWithANote) {
  nlohmann::json j = nlohmann::json::object();
  for (int k = 0; k < 60; ++k) j["unknown_" + std::to_string(100 + k)] = k;
  const auto r = read_scene_json(j.dump(), "mem.json");
  ASSERT_FALSE(r.ok());
  // 60 unknown keys + 6 missing required keys (format, version, id, ego, route, map).
  ASSERT_EQ(r.diagnostics().size(), cf::io::kMaxDiagnosticsPerFile + 1);
  EXPECT_EQ(r.diagnostics().back().severity, cf::Severity::kNote);
  EXPECT_EQ(cf::format_diagnostic(r.diagnostics().back()), "mem.json: note: too many errors; 16 more not shown");
}

TEST(DetectNativeFormat, ReadsTheTopLevelFormatMember) {
  EXPECT_EQ(cf::io::detect_native_format(R"({"format": "cfgen.trajectory"})"), "cfgen.trajectory");
  EXPECT_EQ(cf::io::detect_native_format(R"({"format": 1})"), "");
  EXPECT_EQ(cf::io::detect_native_format("[1, 2]"), "");
  EXPECT_EQ(cf::io::detect_native_format("{not json"), "");
}

// ---- the JSON Schema agrees with the reader ----

namespace {

nlohmann::json load_schema(const std::string& name) {
  std::ifstream in(std::string(CF_REPO_DIR) + "/schemas/" + name);
  EXPECT_TRUE(in.good()) << name;
  return nlohmann::json::parse(in);
}

// Compares one schema object definition with the reader's key table entry.
void expect_schema_matches(const nlohmann::json& def, const std::map<std::string, bool>& keys, const std::string& type) {
  SCOPED_TRACE(type);
  ASSERT_TRUE(def.contains("properties"));
  EXPECT_EQ(def.value("additionalProperties", true), false) << "unknown keys must be errors";
  std::set<std::string> props, required, reader_all, reader_required;
  for (auto it = def["properties"].begin(); it != def["properties"].end(); ++it) {
    props.insert(it.key());
    EXPECT_TRUE(it.value().contains("description")) << it.key() << " has no description";
  }
  for (const auto& r : def.value("required", nlohmann::json::array())) required.insert(r.get<std::string>());
  for (const auto& [k, req] : keys) {
    reader_all.insert(k);
    if (req) reader_required.insert(k);
  }
  EXPECT_EQ(props, reader_all);
  EXPECT_EQ(required, reader_required);
  for (const auto& [k, req] : keys) {
    if (!def["properties"].contains(k)) continue;
    const auto& p = def["properties"][k];
    if (req) {
      EXPECT_FALSE(p.contains("default")) << k << " is required but has a default";
    } else if (!p.contains("default")) {
      EXPECT_NE(p["description"].get<std::string>().find("Optional"), std::string::npos)
          << k << ": an optional key without a default must say \"Optional\" in its description";
    }
  }
}

}  // namespace

TEST(SceneSchema, EveryObjectMatchesTheReadersKeyTable) {
  const nlohmann::json schema = load_schema("scene.schema.json");
  EXPECT_EQ(schema["$schema"], "https://json-schema.org/draft/2020-12/schema");
  for (const auto& [type, keys] : cf::io::native_scene_key_table()) {
    if (type == "Scene")
      expect_schema_matches(schema, keys, type);
    else if (!schema["$defs"].contains(type))
      ADD_FAILURE() << "schema has no $defs/" << type;
    else
      expect_schema_matches(schema["$defs"][type], keys, type);
  }
}

TEST(SceneSchema, EnumsListExactlyTheNamesTheReaderAccepts) {
  const nlohmann::json schema = load_schema("scene.schema.json");
  auto names = [&](const char* def) {
    std::vector<std::string> out;
    for (const auto& e : schema["$defs"][def]["enum"]) out.push_back(e.get<std::string>());
    return out;
  };
  for (const auto& n : names("MarkingType")) EXPECT_TRUE(sc::marking_type_from_string(n).has_value()) << n;
  for (const auto& n : names("LaneType")) EXPECT_TRUE(sc::lane_type_from_string(n).has_value()) << n;
  for (const auto& n : names("SignalState")) EXPECT_TRUE(sc::signal_state_from_string(n).has_value()) << n;
  for (const auto& n : names("AgentClass")) EXPECT_TRUE(sc::agent_class_from_string(n).has_value()) << n;
  EXPECT_EQ(names("MarkingType").size(), 9u);
  EXPECT_EQ(names("LaneType").size(), 8u);
  EXPECT_EQ(names("SignalState").size(), 5u);
  EXPECT_EQ(names("AgentClass").size(), 4u);
}
