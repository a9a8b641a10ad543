// Tuple reading, label re-derivation (measurements and scene re-run) and the threshold sweep.
#include "cf/core/audit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "cf/rules/registry.hpp"
#include "cf/rules/serialize.hpp"

namespace cf::core {
namespace {

using nlohmann::json;
using rules::RuleResult;
using rules::Verdict;

RuleResult result(const std::string& rule, Verdict v, double measured, double threshold, const std::string& unit) {
  RuleResult r;
  r.rule = rule;
  r.verdict = v;
  r.measured = measured;
  r.threshold = threshold;
  r.unit = unit;
  return r;
}

/// Passing results of three rules under the default thresholds (clearance measured `clearance_m`).
std::vector<RuleResult> rules_with_clearance(double clearance_m) {
  const rules::Thresholds t;
  return {result("map.drivable_area", Verdict::kPass, 1.0, t.drivable_area.margin_m, "m"),
          result("safety.clearance", clearance_m < t.clearance.min_clearance_m ? Verdict::kFail : Verdict::kPass,
                 clearance_m, t.clearance.min_clearance_m, "m"),
          result("safety.ttc", Verdict::kPass, std::numeric_limits<double>::infinity(), t.ttc.min_ttc_s, "s")};
}

json path8(double dy) {
  json p = json::array();
  for (int k = 1; k <= 8; ++k) p.push_back({5.0 * k, dy * k / 8.0});
  return p;
}
json num8(double v) { return json::array({v, v, v, v, v, v, v, v}); }

/// A schema-complete tuple; `rules` recorded as the rule engine writes them.
json tuple_json(const std::string& id, bool executable, const std::vector<RuleResult>& rs, bool reference = false) {
  json j;
  j["format"] = "cfgen.tuple";
  j["version"] = 1;
  j["tuple_id"] = id;
  j["scene_id"] = "s1";
  j["source"] = "native";
  j["t0_us"] = 0;
  j["sensors"] = json::array();
  j["ego_history"] = json::array();
  j["route_prior"] = json::array({{0.0, 0.0}, {4.0, 0.0}, {8.0, 0.0}});
  j["prompt"] = "p";
  j["instruction"] = {{"text", "decelerate"}, {"class_id", "decelerate"}, {"class_no", 13}, {"group", "modulation"},
                      {"maneuver", "none"}, {"modulation", "decelerate"}};
  j["origin"] = reference ? "reference" : "counterfactual";
  j["path"] = path8(0.0);
  j["speed"] = num8(8.0);
  j["yaw"] = num8(0.0);
  j["executable"] = executable;
  j["fallback_used"] = !executable;
  j["activation"] = "test";
  j["candidate"] = {{"path", path8(0.0)}, {"speed", num8(8.0)}, {"yaw", num8(0.0)}, {"note", "n"}, {"kinematics", json::object()}};
  j["rules"] = json::parse(rules::results_json(rs));
  j["fallback"] = executable ? json(nullptr) : json{{"executable", true}, {"note", "f"}, {"rules", json::array()}};
  if (reference) j["reference_rules_executable"] = rules::executable_from(rs, rules::Thresholds{});
  j["thresholds_digest"] = rules::thresholds_digest(rules::Thresholds{});
  j["tool_version"] = "cfgen test";
  return j;
}

TupleRecord parse_ok(const json& j) {
  auto r = parse_tuple_line(j.dump(), "t.jsonl", 1);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : format_diagnostic(r.diagnostics().front()));
  return r.ok() ? r.value() : TupleRecord{};
}

std::string first_error(const json& j, const TupleReadOptions& o = {}) {
  auto r = parse_tuple_line(j.dump(), "t.jsonl", 7, o);
  if (r.ok()) return "(accepted)";
  return format_diagnostic(r.diagnostics().front());
}

TEST(TupleRead, ReadsTheFieldsAuditUses) {
  json j = tuple_json("s1#1:decelerate", false, rules_with_clearance(0.3));
  j["candidate"]["target_lane_id"] = "l2";
  j["candidate"]["path"][7] = {40.0, 2.5};
  const TupleRecord t = parse_ok(j);
  EXPECT_EQ(t.tuple_id, "s1#1:decelerate");
  EXPECT_EQ(t.class_id, "decelerate");
  EXPECT_FALSE(t.reference);
  EXPECT_FALSE(t.executable);
  EXPECT_TRUE(t.fallback_used);
  ASSERT_TRUE(t.target_lane_id.has_value());
  EXPECT_EQ(*t.target_lane_id, "l2");
  EXPECT_DOUBLE_EQ(t.candidate.path[7].y(), 2.5);
  ASSERT_EQ(t.rules.size(), 3u);
  EXPECT_EQ(t.rules[1].rule, "safety.clearance");
  EXPECT_EQ(t.rules[1].verdict, Verdict::kFail);
  EXPECT_TRUE(std::isinf(t.rules[2].measured));  // null = +infinity
  EXPECT_EQ(deciding_rule(t.rules), "safety.clearance");
  EXPECT_EQ(t.route_prior.size(), 3u);
}

TEST(TupleRead, MissingFieldIsNamedWithFileAndLine) {
  json j = tuple_json("a", true, rules_with_clearance(1.0));
  j.erase("prompt");
  EXPECT_EQ(first_error(j), "t.jsonl:7: /prompt: missing required field \"prompt\"");
}

TEST(TupleRead, BadRuleVerdictPointsIntoTheRules) {
  json j = tuple_json("a", true, rules_with_clearance(1.0));
  j["rules"][1]["verdict"] = "maybe";
  EXPECT_EQ(first_error(j), "t.jsonl:7: /rules/1/verdict: unknown verdict \"maybe\" (expected pass, fail, not_applicable or warn)");
  j = tuple_json("a", true, rules_with_clearance(1.0));
  j["candidate"]["speed"] = num8(1.0);
  j["candidate"]["speed"].erase(0);
  EXPECT_EQ(first_error(j), "t.jsonl:7: /candidate/speed: expected an array of 8 numbers, got 7 items");
  j = tuple_json("a", true, rules_with_clearance(1.0));
  j["instruction"]["class_id"] = "fly";
  EXPECT_EQ(first_error(j), "t.jsonl:7: /instruction/class_id: unknown instruction class \"fly\"");
}

TEST(TupleRead, DigestAndToolVersionMustMatch) {
  const json j = tuple_json("a", true, rules_with_clearance(1.0));
  TupleReadOptions o;
  rules::Thresholds other;
  other.clearance.min_clearance_m = 0.7;
  o.expected_digest = rules::thresholds_digest(other);
  EXPECT_NE(first_error(j, o).find("t.jsonl:7: /thresholds_digest: thresholds digest "), std::string::npos);
  o.expected_digest = rules::thresholds_digest(rules::Thresholds{});
  EXPECT_EQ(first_error(j, o), "(accepted)");
  o.expected_tool_version = "cfgen 9.9.9";
  EXPECT_EQ(first_error(j, o),
            "t.jsonl:7: /tool_version: tuple written by \"cfgen test\", this is \"cfgen 9.9.9\": regenerate the "
            "tuples with this version");
}

TEST(TupleRead, ReferenceTuplesNeedTheirOwnLabel) {
  json j = tuple_json("r", true, rules_with_clearance(0.3), true);
  EXPECT_FALSE(audited_label(parse_ok(j)));  // expert motion failed clearance, retained with e* = 1
  j.erase("reference_rules_executable");
  EXPECT_NE(first_error(j).find("missing required field \"reference_rules_executable\""), std::string::npos);
  j = tuple_json("r", false, rules_with_clearance(0.3), true);
  EXPECT_NE(first_error(j).find("/executable: a reference tuple must be executable"), std::string::npos);
}

TEST(TupleRead, JsonlCountsInvalidAndDuplicateLines) {
  const std::string good1 = tuple_json("a", true, rules_with_clearance(1.0)).dump();
  const std::string good2 = tuple_json("b", false, rules_with_clearance(0.2)).dump();
  const std::string text = good1 + "\n\n{not json\n" + good2 + "\n" + good1 + "\n";
  const TupleFile f = read_tuples_jsonl(text, "x.jsonl");
  EXPECT_EQ(f.lines_read, 4);  // the blank line is skipped
  EXPECT_EQ(f.lines_invalid, 2);
  ASSERT_EQ(f.tuples.size(), 2u);
  EXPECT_EQ(f.tuples[1].line, 4);
  ASSERT_EQ(f.diagnostics.size(), 2u);
  EXPECT_EQ(f.diagnostics[0].line, 3);
  EXPECT_EQ(format_diagnostic(f.diagnostics[1]), "x.jsonl:5: /tuple_id: duplicate tuple id \"a\" (first on line 1)");
}

TEST(AuditMeasurements, ConsistentTupleHasNoDifference) {
  const TupleRecord t = parse_ok(tuple_json("a", false, rules_with_clearance(0.3)));
  const TupleAudit a = audit_measurements(t, rules::Thresholds{});
  EXPECT_FALSE(a.recorded);
  EXPECT_FALSE(a.from_measurements);
  EXPECT_FALSE(a.disagrees());
}

TEST(AuditMeasurements, TamperedVerdictIsReportedWithItsValues) {
  // Recorded as a pass with 0.3 m clearance (< 0.5 m): the label was not derived from the measurement.
  auto rs = rules_with_clearance(0.3);
  rs[1].verdict = Verdict::kPass;
  const TupleRecord t = parse_ok(tuple_json("a", true, rs));
  const TupleAudit a = audit_measurements(t, rules::Thresholds{});
  EXPECT_TRUE(a.recorded);
  EXPECT_FALSE(a.from_measurements);
  ASSERT_EQ(a.measurement_differences.size(), 1u);
  EXPECT_EQ(a.measurement_differences[0].rule, "safety.clearance");
  EXPECT_EQ(a.measurement_differences[0].what, "verdict");
  EXPECT_EQ(a.measurement_differences[0].rederived_verdict, Verdict::kFail);
  AuditReport rep;
  rep.add(a);
  EXPECT_EQ(rep.measured_counterfactual.exec_non, 1);
  EXPECT_EQ(rep.rule_disagreements_measured.at("safety.clearance"), 1);
  EXPECT_EQ(rep.disagreeing_tuples, 1);
  const std::string text = audit_report_text(rep);
  EXPECT_NE(text.find("safety.clearance: recorded pass (0.3 m), re-derived fail (0.3 m)"), std::string::npos) << text;
}

TEST(AuditMeasurements, RecordedThresholdMustBeTheOneInUse) {
  auto rs = rules_with_clearance(1.0);
  rs[1].threshold = 0.4;
  const TupleAudit a = audit_measurements(parse_ok(tuple_json("a", true, rs)), rules::Thresholds{});
  ASSERT_EQ(a.measurement_differences.size(), 1u);
  EXPECT_EQ(a.measurement_differences[0].what, "threshold");
  EXPECT_DOUBLE_EQ(a.measurement_differences[0].recorded_value, 0.4);
  EXPECT_DOUBLE_EQ(a.measurement_differences[0].rederived_value, 0.5);
}

// ---------------------------------------------------------------------------------------------------------
// Scene re-run: a straight two-lane road, ego at the origin heading +x at 8 m/s.

scene::Scene straight_scene(bool with_stopped_car) {
  scene::Scene s;
  s.id = "s1";
  for (int k = -3; k <= 0; ++k) {
    scene::EgoState e;
    e.t_us = k * 500'000;
    e.pose.position = Eigen::Vector2d(4.0 * k, 0.0);
    e.speed_mps = 8.0;
    s.ego.history.push_back(e);
  }
  scene::Lane l;
  l.id = "l1";
  l.centerline = {{-30, 0}, {80, 0}};
  l.left = {{{-30, 1.75}, {80, 1.75}}, scene::MarkingType::kDashed};
  l.right = {{{-30, -1.75}, {80, -1.75}}, scene::MarkingType::kRoadEdge};
  s.map.lanes.push_back(l);
  PolygonWithHoles2 d;
  d.outer.vertices = {{-30, -1.75}, {80, -1.75}, {80, 5.25}, {-30, 5.25}};
  s.map.drivable.push_back(d);
  if (with_stopped_car) {
    scene::Agent a;
    a.id = "car";
    a.trajectory = scene::constant_velocity_prediction(Pose2{Eigen::Vector2d(20.0, 0.0), 0.0}, 0.0, 4'000'000, 100'000);
    s.agents.push_back(a);
  }
  return s;
}

TEST(AuditInScene, RerunReproducesTheRecordAndFindsAChangedScene) {
  const rules::Thresholds th;
  const rules::RuleEngine engine(rules::builtin_rules(th), th);
  const scene::Scene clean = straight_scene(false);
  const rules::SceneContext geo = rules::SceneContext::build(clean, th);
  // Record what the engine says on the clean scene, as the generator would.
  json j = tuple_json("s1#1:decelerate", true, {});
  TupleRecord t = parse_ok(j);
  const rules::CheckReport rep = engine.check(geo, clean, candidate_trajectory(t, clean), {});
  ASSERT_TRUE(rep.executable);
  j["rules"] = json::parse(rules::results_json(rep.results));
  t = parse_ok(j);

  TupleAudit a = audit_measurements(t, th);
  audit_in_scene(a, t, clean, geo, engine);
  ASSERT_TRUE(a.from_scene.has_value());
  EXPECT_TRUE(*a.from_scene);
  EXPECT_TRUE(a.scene_differences.empty());
  EXPECT_FALSE(a.disagrees());

  // The same record audited against a scene with a stopped car 20 m ahead in the ego lane.
  const scene::Scene blocked = straight_scene(true);
  const rules::SceneContext geo2 = rules::SceneContext::build(blocked, th);
  TupleAudit b = audit_measurements(t, th);
  audit_in_scene(b, t, blocked, geo2, engine);
  ASSERT_TRUE(b.from_scene.has_value());
  EXPECT_FALSE(*b.from_scene);
  EXPECT_TRUE(b.label_disagrees());
  bool clearance_differs = false;
  for (const auto& d : b.scene_differences)
    if (d.rule == "safety.clearance" && d.what == "verdict" && d.rederived_verdict == Verdict::kFail)
      clearance_differs = true;
  EXPECT_TRUE(clearance_differs);
}

// ---------------------------------------------------------------------------------------------------------
// Sweep

TEST(Sweep, ParsesNamesAndRanges) {
  auto s = parse_sweep("clearance_m=0.3:0.7:0.1");
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->group, "clearance");
  EXPECT_EQ(s->key, "min_clearance_m");
  EXPECT_EQ(s->values, (std::vector<double>{0.3, 0.4, 0.5, 0.6, 0.7}));
  s = parse_sweep("ttc.min_ttc_s=1,2.5");
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->values, (std::vector<double>{1.0, 2.5}));
  s = parse_sweep("min_lateral_clearance_m=0.5:0.7:0.1");
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->group, "blocked_lane");
  EXPECT_FALSE(parse_sweep("ttc.step_s=0.1:0.2:0.05").ok());  // structural
  EXPECT_FALSE(parse_sweep("stopped_speed_mps=0.1:0.2:0.1").ok());
  EXPECT_FALSE(parse_sweep("min_clearance_m=0.7:0.3:0.1").ok());
  EXPECT_FALSE(parse_sweep("min_clearance_m=0.3:0.7:0").ok());
  EXPECT_FALSE(parse_sweep("min_clearance_m").ok());
  auto amb = parse_sweep("distance_m=1,2");  // min_distance_m, max_distance_m, min_stop_distance_m
  ASSERT_FALSE(amb.ok());
  EXPECT_NE(amb.diagnostics().front().message.find("ambiguous"), std::string::npos);
  // Out of the field's range: clearance must be > 0.
  auto neg = parse_sweep("min_clearance_m=-1,0.5");
  ASSERT_TRUE(neg.ok());
  EXPECT_FALSE(run_sweep({}, *neg, rules::Thresholds{}).ok());
}

TEST(Sweep, CountsFlipsPerValue) {
  // Counterfactual clearances 0.45 (fails at 0.5), 0.55 and 0.65 (pass); one reference at 0.58.
  std::vector<TupleRecord> ts = {parse_ok(tuple_json("a", false, rules_with_clearance(0.45))),
                                 parse_ok(tuple_json("b", true, rules_with_clearance(0.55))),
                                 parse_ok(tuple_json("c", true, rules_with_clearance(0.65))),
                                 parse_ok(tuple_json("r", true, rules_with_clearance(0.58), true))};
  auto spec = parse_sweep("clearance.min_clearance_m=0.3:0.7:0.1");
  ASSERT_TRUE(spec.ok());
  auto r = run_sweep(ts, *spec, rules::Thresholds{});
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->points.size(), 5u);
  EXPECT_EQ(r->counterfactual, 3);
  EXPECT_EQ(r->reference, 1);
  // 0.3 and 0.4: a passes -> 1 flip (non -> exec). 0.5: base, 0 flips. 0.6: b fails -> 1 flip (and the
  // reference at 0.58 fails -> 1 reference flip). 0.7: b and c fail -> 2 flips, reference flips.
  const std::int64_t flips[] = {1, 1, 0, 1, 2};
  const std::int64_t ref_flips[] = {0, 0, 0, 1, 1};
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(r->points[i].flips, flips[i]) << "value " << r->points[i].value;
    EXPECT_EQ(r->points[i].reference_flips, ref_flips[i]) << "value " << r->points[i].value;
  }
  EXPECT_TRUE(r->points[2].is_base);
  EXPECT_EQ(r->points[0].to_executable, 1);
  EXPECT_EQ(r->points[4].to_non_executable, 2);
  EXPECT_EQ(r->points[4].executable, 0);
  const std::string table = sweep_table_text({*r});
  EXPECT_NE(table.find("clearance.min_clearance_m  0.3       1       0.4       1       0.5*      0       0.6       1"),
            std::string::npos)
      << table;
}

}  // namespace
}  // namespace cf::core
