// Data-driven rule cases (tests/data/rules/<rule>/<case>.json, written by make_cases.py) and the
// re-thresholding property test over the same scenes.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <set>

#include "cf/rules/engine.hpp"
#include "rule_case.hpp"

namespace cf::rules::test {
namespace {

const RuleResult* find_result(const CheckReport& rep, const std::string& rule) {
  for (const auto& r : rep.results)
    if (r.rule == rule) return &r;
  return nullptr;
}

Verdict verdict_from(const std::string& s) {
  if (s == "pass") return Verdict::kPass;
  if (s == "fail") return Verdict::kFail;
  if (s == "not_applicable") return Verdict::kNotApplicable;
  if (s == "warn") return Verdict::kWarn;
  throw std::runtime_error("bad verdict " + s);
}

CheckReport run(const RuleCase& c, const Thresholds& t) {
  const SceneContext geo = SceneContext::build(c.scene, t);
  const RuleEngine engine(builtin_rules(t), t);
  return engine.check(geo, c.scene, c.trajectory, c.intent);
}

class RuleCaseTest : public ::testing::TestWithParam<std::filesystem::path> {};

TEST_P(RuleCaseTest, MatchesExpected) {
  const RuleCase c = load_case(GetParam());
  const auto& exp = c.doc.at("expected");
  const CheckReport rep = run(c, c.thresholds);
  const RuleResult* r = find_result(rep, exp.at("rule").get<std::string>());
  ASSERT_NE(r, nullptr) << c.name;
  SCOPED_TRACE(c.name + ": " + result_json(*r));
  EXPECT_FALSE(r->internal_error);
  EXPECT_EQ(to_string(r->verdict), exp.at("verdict").get<std::string>());
  if (exp.contains("measured")) {
    if (exp["measured"].is_null()) {
      EXPECT_TRUE(std::isinf(r->measured) && r->measured > 0) << r->measured;
    } else {
      EXPECT_NEAR(r->measured, exp["measured"].get<double>(), exp.value("tolerance", 1e-6));
    }
  }
  if (exp.contains("first_violation_us")) {
    if (exp["first_violation_us"].is_null()) {
      EXPECT_FALSE(r->first_violation_us.has_value());
    } else {
      ASSERT_TRUE(r->first_violation_us.has_value());
      const double tol = exp.value("first_violation_tolerance_us", 0.0);
      EXPECT_NEAR(static_cast<double>(*r->first_violation_us), exp["first_violation_us"].get<double>(), tol);
    }
  }
  // The executable flag is the conjunction over applicable rules, comfort.nuplan only when it is blocking.
  bool all_ok = true;
  for (const auto& x : rep.results)
    if (x.rule != "comfort.nuplan" || c.thresholds.comfort.blocking)
      all_ok = all_ok && x.verdict != Verdict::kFail && !x.internal_error;
  EXPECT_EQ(rep.executable, all_ok);
}

std::string case_name(const ::testing::TestParamInfo<std::filesystem::path>& info) {
  std::string s = info.param.parent_path().filename().string() + "_" + info.param.stem().string();
  for (char& ch : s)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return s;
}

INSTANTIATE_TEST_SUITE_P(Cases, RuleCaseTest, ::testing::ValuesIn(case_files()), case_name);

TEST(RuleCases, EveryRuleHasPassFailBoundaryAndNotApplicableCases) {
  std::map<std::string, std::set<std::string>> seen;
  for (const auto& p : case_files()) seen[p.parent_path().filename().string()].insert(p.stem().string());
  const Registry reg = builtin_rules(Thresholds{});
  for (const auto& name : reg.names()) {
    SCOPED_TRACE(name);
    for (const char* required : {"pass", "fail", "just_inside", "just_outside", "not_applicable"})
      EXPECT_TRUE(seen[name].count(required)) << "missing case " << required;
  }
}

// Our own mapping of engine output to [lo, hi) (std distributions differ between standard libraries).
double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
}

Thresholds random_decision_thresholds(std::mt19937_64& rng, Thresholds t) {
  t.clearance.min_clearance_m = uniform(rng, 0.01, 2.0);
  t.ttc.min_ttc_s = uniform(rng, 0.0, t.ttc.projection_horizon_s);
  t.drivable_area.margin_m = uniform(rng, 0.0, 1.0);
  t.solid_boundary.min_distance_m = uniform(rng, 0.0, 1.0);
  t.wrong_way.max_distance_m = uniform(rng, 0.0, 20.0);
  t.stop_line.min_stop_distance_m = uniform(rng, 0.0, 5.0);
  t.blocked_lane.range_m = uniform(rng, 0.0, 40.0);
  t.blocked_lane.min_lateral_clearance_m = uniform(rng, 0.0, 2.0);
  t.pedestrian_conflict.max_speed_mps = uniform(rng, 0.0, 12.0);
  t.route.max_heading_deviation_rad = uniform(rng, 0.0, 3.2);
  t.reactive.max_follower_decel_mps2 = uniform(rng, 0.0, 10.0);
  t.kinematics.max_accel_mps2 = uniform(rng, 0.5, 10.0);
  t.kinematics.max_decel_mps2 = uniform(rng, 0.5, 15.0);
  t.kinematics.max_lateral_accel_mps2 = uniform(rng, 0.5, 12.0);
  t.kinematics.wheelbase_m = uniform(rng, 1.5, 4.0);
  t.kinematics.max_steer_rad = uniform(rng, 0.1, 1.2);
  t.kinematics.max_sideslip_rad = uniform(rng, 0.05, 1.0);
  t.kinematics.max_speed_mismatch_mps = uniform(rng, 0.1, 5.0);
  t.kinematics.max_reverse_m = uniform(rng, 0.1, 10.0);
  t.comfort.max_lon_accel_mps2 = uniform(rng, 0.2, 5.0);
  t.comfort.max_lon_decel_mps2 = uniform(rng, 0.2, 10.0);
  t.comfort.max_lat_accel_mps2 = uniform(rng, 0.2, 10.0);
  t.comfort.max_jerk_mps3 = uniform(rng, 0.5, 20.0);
  t.comfort.max_lon_jerk_mps3 = uniform(rng, 0.5, 20.0);
  t.comfort.max_yaw_rate_radps = uniform(rng, 0.05, 2.0);
  t.comfort.max_yaw_accel_radps2 = uniform(rng, 0.05, 5.0);
  t.comfort.blocking = static_cast<std::int64_t>(rng() & 1);
  return t;
}

TEST(RuleCases, RethresholdingRecordedResultsEqualsFreshRun) {
  std::mt19937_64 rng(20240611);
  int compared = 0, flips = 0;
  for (const auto& path : case_files()) {
    const RuleCase c = load_case(path);
    const SceneContext geo = SceneContext::build(c.scene, c.thresholds);  // structural fields fixed per case
    const CheckReport recorded = RuleEngine(builtin_rules(c.thresholds), c.thresholds)
                                     .check(geo, c.scene, c.trajectory, c.intent);
    for (int trial = 0; trial < 25; ++trial) {
      const Thresholds t = random_decision_thresholds(rng, c.thresholds);
      const CheckReport fresh = RuleEngine(builtin_rules(t), t).check(geo, c.scene, c.trajectory, c.intent);
      ASSERT_EQ(fresh.results.size(), recorded.results.size());
      for (std::size_t i = 0; i < fresh.results.size(); ++i) {
        const auto& rec = recorded.results[i];
        ASSERT_EQ(rec.rule, fresh.results[i].rule);
        EXPECT_EQ(rederive(rec, t), fresh.results[i].verdict)
            << c.name << " " << rec.rule << " under " << thresholds_json(t) << "\nrecorded " << result_json(rec)
            << "\nfresh " << result_json(fresh.results[i]);
        flips += rec.verdict != fresh.results[i].verdict;
        ++compared;
      }
      EXPECT_EQ(executable_from(recorded.results, t), fresh.executable) << c.name;
    }
  }
  EXPECT_GT(compared, 1000);
  EXPECT_GT(flips, 50);  // the random thresholds do change verdicts, so the comparison is not vacuous
}

}  // namespace
}  // namespace cf::rules::test
