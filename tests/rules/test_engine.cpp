// RuleEngine: isolation of throwing rules, ordering, grid checks; rederive; result JSON.

#include <gtest/gtest.h>

#include <algorithm>

#include <numbers>
#include <thread>

#include <limits>
#include <nlohmann/json.hpp>

#include "cf/rules/engine.hpp"
#include "rule_case.hpp"

namespace cf::rules {
namespace {

class ThrowingRule final : public Rule {
 public:
  std::string_view name() const override { return "aaa.throws"; }
  RuleResult check(const CheckContext&) const override { throw std::runtime_error("boom at (1, 2)"); }
};

test::RuleCase pass_case() {
  return test::load_case(std::filesystem::path(CF_TEST_DATA_DIR) / "rules/safety.clearance/pass.json");
}

TEST(RuleEngine, ThrowingRuleBecomesInternalErrorAndDoesNotSinkTheBatch) {
  const auto c = pass_case();
  Registry reg = builtin_rules(c.thresholds);
  reg.add(std::make_shared<ThrowingRule>());
  const SceneContext geo = SceneContext::build(c.scene, c.thresholds);
  const RuleEngine engine(reg, c.thresholds);
  const CheckReport rep = engine.check(geo, c.scene, c.trajectory, c.intent);
  ASSERT_EQ(rep.results.size(), builtin_rules(c.thresholds).rules().size() + 1);  // every rule, plus the thrower
  EXPECT_EQ(rep.results[0].rule, "aaa.throws");
  EXPECT_TRUE(rep.results[0].internal_error);
  EXPECT_EQ(rep.results[0].verdict, Verdict::kFail);
  EXPECT_NE(rep.results[0].detail.find("boom at (1, 2)"), std::string::npos);
  EXPECT_FALSE(rep.executable);
  for (std::size_t i = 1; i < rep.results.size(); ++i) EXPECT_FALSE(rep.results[i].internal_error);
  // Without the throwing rule the same candidate is executable.
  const CheckReport ok = RuleEngine(builtin_rules(c.thresholds), c.thresholds).check(geo, c.scene, c.trajectory, c.intent);
  EXPECT_TRUE(ok.executable) << results_json(ok.results);
  EXPECT_FALSE(executable_from(rep.results, c.thresholds));
}

TEST(RuleEngine, ResultsAreInNameOrderAndDeterministic) {
  const auto c = pass_case();
  const SceneContext geo = SceneContext::build(c.scene, c.thresholds);
  const RuleEngine engine(builtin_rules(c.thresholds), c.thresholds);
  const CheckReport a = engine.check(geo, c.scene, c.trajectory, c.intent);
  const CheckReport b = engine.check(geo, c.scene, c.trajectory, c.intent);
  ASSERT_EQ(a.results.size(), engine.registry().rules().size());  // one result per registered rule
  ASSERT_GE(a.results.size(), 13u);
  for (std::size_t i = 1; i < a.results.size(); ++i) EXPECT_LT(a.results[i - 1].rule, a.results[i].rule);
  EXPECT_EQ(results_json(a.results), results_json(b.results));
}

TEST(RuleEngine, RejectsAContextBuiltOnAnotherGrid) {
  const auto c = pass_case();
  Thresholds other = c.thresholds;
  other.rollout.substep_us = 50'000;
  const SceneContext geo = SceneContext::build(c.scene, other);
  const RuleEngine engine(builtin_rules(c.thresholds), c.thresholds);
  EXPECT_THROW(engine.check(geo, c.scene, c.trajectory, c.intent), std::invalid_argument);
  EXPECT_THROW(engine.check(geo, c.scene, cf::scene::Trajectory{}, c.intent), std::invalid_argument);
}

TEST(RuleEngine, RolloutCoversTheHorizonOnTheDenseGrid) {
  const auto c = pass_case();
  const RuleEngine engine(builtin_rules(c.thresholds), c.thresholds);
  const auto ro = engine.rollout(c.scene, c.trajectory);
  ASSERT_EQ(ro.states.size(), 41u);
  EXPECT_EQ(ro.states.back().t_us, 4'000'000);
  // Reference point 1.0 m behind the centre: the centre at t = 0 is at x = 1.
  EXPECT_NEAR(ro.states.front().box.center.x(), 1.0, 1e-9);
}

RuleResult recorded(const char* rule, Verdict v, double measured) {
  RuleResult r;
  r.rule = rule;
  r.verdict = v;
  r.measured = measured;
  return r;
}

TEST(Rederive, UsesEachRulesComparator) {
  Thresholds t;
  EXPECT_EQ(rederive(recorded("safety.clearance", Verdict::kPass, 0.5), t), Verdict::kPass);  // >= passes
  EXPECT_EQ(rederive(recorded("safety.clearance", Verdict::kPass, 0.49), t), Verdict::kFail);
  EXPECT_EQ(rederive(recorded("safety.ttc", Verdict::kPass, std::numeric_limits<double>::infinity()), t),
            Verdict::kPass);
  EXPECT_EQ(rederive(recorded("map.solid_boundary", Verdict::kPass, 0.0), t), Verdict::kFail);  // touching fails
  EXPECT_EQ(rederive(recorded("traffic.wrong_way", Verdict::kPass, 5.0), t), Verdict::kPass);    // "more than"
  EXPECT_EQ(rederive(recorded("traffic.wrong_way", Verdict::kPass, 5.01), t), Verdict::kFail);
  EXPECT_EQ(rederive(recorded("vru.pedestrian_conflict", Verdict::kFail, 0.6), t), Verdict::kFail);
  t.pedestrian_conflict.max_speed_mps = 0.7;
  EXPECT_EQ(rederive(recorded("vru.pedestrian_conflict", Verdict::kFail, 0.6), t), Verdict::kPass);
  EXPECT_EQ(rederive(recorded("map.drivable_area", Verdict::kNotApplicable, 0.0), t), Verdict::kNotApplicable);
  const double route_max = Thresholds{}.route.max_heading_deviation_rad;
  EXPECT_DOUBLE_EQ(route_max, std::numbers::pi * 2.0 / 9.0);  // 40 deg
  EXPECT_EQ(rederive(recorded("route.consistency", Verdict::kPass, route_max), Thresholds{}),
            Verdict::kPass);  // "more than"
  EXPECT_EQ(rederive(recorded("route.consistency", Verdict::kPass, route_max + 1e-9), Thresholds{}), Verdict::kFail);
  RuleResult err = recorded("safety.ttc", Verdict::kFail, 0.0);
  err.internal_error = true;
  EXPECT_EQ(rederive(err, Thresholds{}), Verdict::kFail);
}

TEST(Rederive, BlockedLaneUsesTheRecordedBlockers) {
  RuleResult r = recorded("traffic.blocked_lane", Verdict::kPass, 1.2);
  r.evidence = {{5.0, 1.2}, {20.0, -1.0}};
  Thresholds t;
  EXPECT_EQ(rederive(r, t), Verdict::kPass);
  t.blocked_lane.range_m = 25.0;  // the far, blocking car comes into range
  EXPECT_EQ(rederive(r, t), Verdict::kFail);
  t.blocked_lane.range_m = 4.0;   // nothing in range
  EXPECT_EQ(rederive(r, t), Verdict::kNotApplicable);
}

TEST(ResultJson, FixedKeysInfinityAsNull) {
  RuleResult r = recorded("safety.ttc", Verdict::kPass, std::numeric_limits<double>::infinity());
  r.threshold = 1.5;
  r.unit = "s";
  r.ids = {"car \"7\""};
  const std::string s = result_json(r);
  EXPECT_EQ(s,
            "{\"rule\":\"safety.ttc\",\"verdict\":\"pass\",\"measured\":null,\"threshold\":1.5,\"unit\":\"s\","
            "\"first_violation_us\":null,\"ids\":[\"car \\\"7\\\"\"],\"detail\":\"\",\"internal_error\":false,"
            "\"evidence\":[]}");
  const auto j = nlohmann::json::parse(results_json({r, r}));
  EXPECT_EQ(j.size(), 2u);
}

}  // namespace
}  // namespace cf::rules

namespace cf::rules {
namespace {

// Scenes with the same drivable polygons (consecutive frames of a log, crops of one shared map) share one
// DrivableArea (same object) through the process-wide cache, on any thread and after other scenes; polygons
// that differ in one vertex get their own; the checks give exactly what a context built from scratch gives.
TEST(SceneContextDrivableReuse, SharedOnlyForIdenticalPolygonsAndResultsUnchanged) {
  const auto c = test::load_case(std::filesystem::path(CF_TEST_DATA_DIR) / "rules/map.drivable_area/fail.json");
  ASSERT_FALSE(c.scene.map.drivable.empty());
  const SceneContext a = SceneContext::build(c.scene, c.thresholds);
  const SceneContext b = SceneContext::build(c.scene, c.thresholds);
  ASSERT_NE(a.drivable(), nullptr);
  EXPECT_EQ(a.drivable(), b.drivable());

  cf::scene::Scene moved = c.scene;
  moved.map.drivable[0].outer.vertices[0].x() += 0.25;  // one vertex differs: a new area
  const SceneContext m = SceneContext::build(moved, c.thresholds);
  ASSERT_NE(m.drivable(), nullptr);
  EXPECT_NE(m.drivable(), a.drivable());

  // After the other scene, and on another thread, the original polygons get the cached area; every result
  // equals the first run.
  const SceneContext again = SceneContext::build(c.scene, c.thresholds);
  EXPECT_EQ(again.drivable(), a.drivable());
  const cf::geometry::DrivableArea* from_thread = nullptr;
  std::thread([&] { from_thread = SceneContext::build(c.scene, c.thresholds).drivable(); }).join();
  EXPECT_EQ(from_thread, a.drivable());
  const RuleEngine engine(builtin_rules(c.thresholds), c.thresholds);
  const CheckReport r1 = engine.check(a, c.scene, c.trajectory, c.intent);
  const CheckReport r2 = engine.check(again, c.scene, c.trajectory, c.intent);
  EXPECT_EQ(results_json(r1.results), results_json(r2.results));
  const CheckReport rm = engine.check(m, moved, c.trajectory, c.intent);
  const auto da = std::find_if(r1.results.begin(), r1.results.end(), [](const RuleResult& r) { return r.rule == "map.drivable_area"; });
  const auto dm = std::find_if(rm.results.begin(), rm.results.end(), [](const RuleResult& r) { return r.rule == "map.drivable_area"; });
  ASSERT_TRUE(da != r1.results.end() && dm != rm.results.end());
  EXPECT_EQ(da->verdict, Verdict::kFail);
  // The moved vertex changes the area the footprint is measured against (not a stale reuse).
  EXPECT_FALSE(a.drivable()->polygons()[0].outer.vertices == m.drivable()->polygons()[0].outer.vertices);
}

}  // namespace
}  // namespace cf::rules
