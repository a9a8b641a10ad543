// kinematics.feasibility: trajectories driven by a kinematic bicycle within the limits pass; each single
// violation (a jump, a too-sharp turn, too-hard braking, sideways motion, reversing) fails on the right
// quantity with the right measured value.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cf/rules/engine.hpp"
#include "rule_case.hpp"

namespace cf::rules {
namespace {

test::RuleCase base_case() {
  return test::load_case(std::filesystem::path(CF_TEST_DATA_DIR) / "rules/kinematics.feasibility/pass.json");
}

RuleResult feasibility(const test::RuleCase& c, const cf::scene::Trajectory& tr, bool reverse_allowed = false) {
  const SceneContext geo = SceneContext::build(c.scene, c.thresholds);
  const RuleEngine engine(builtin_rules(c.thresholds), c.thresholds);
  CandidateIntent intent;
  intent.reverse_allowed = reverse_allowed;
  for (auto& r : engine.check(geo, c.scene, tr, intent).results)
    if (r.rule == "kinematics.feasibility") return r;
  ADD_FAILURE() << "no kinematics.feasibility result";
  return {};
}

double evidence_of(const RuleResult& r, const std::string& quantity) {
  static const char* kNames[] = {"accel_mps2", "decel_mps2", "lateral_accel_mps2", "curvature_1pm",
                                 "sideslip_rad", "speed_mismatch_mps", "reverse_m"};
  for (const auto& [q, v] : r.evidence)
    if (quantity == kNames[static_cast<int>(q)]) return v;
  ADD_FAILURE() << "no evidence for " << quantity;
  return 0.0;
}

/// Straight line at v along +x, samples every 0.5 s from 0 to 4 s.
cf::scene::Trajectory straight(double v) {
  cf::scene::Trajectory tr;
  for (int k = 0; k <= 8; ++k) tr.push_back(k * 500'000, cf::Pose2{{v * 0.5 * k, 0.0}, 0.0}, v);
  return tr;
}

// A kinematic bicycle (reference point = rear axle, wheelbase L) integrated at 1 ms with random acceleration per
// 0.5 s interval and a random steering ramp, kept inside the limits with margin, sampled at 0.5 s.
cf::scene::Trajectory random_bicycle(std::mt19937_64& rng, const KinematicsConfig& k) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double x = 0, y = 0, yaw = u(rng) * 6.28 - 3.14, v = 15.0 * u(rng), delta = 0.0;
  cf::scene::Trajectory tr;
  tr.push_back(0, cf::Pose2{{x, y}, yaw}, v);
  const double dt = 1e-3;
  for (int interval = 0; interval < 8; ++interval) {
    double a = -0.9 * k.max_decel_mps2 + u(rng) * 0.9 * (k.max_accel_mps2 + k.max_decel_mps2);
    a = std::max(a, -v / 0.5);  // never reverses: the speed stays >= 0 at constant acceleration
    const double delta_target = (2.0 * u(rng) - 1.0) * 0.9 * k.max_steer_rad;
    for (int s = 0; s < 500; ++s) {
      delta += std::clamp(delta_target - delta, -0.5 * dt, 0.5 * dt);  // 0.5 rad/s steering rate
      const double v_now = v + a * dt * 0.5;
      // Keep the lateral acceleration v^2 tan(delta) / L inside 90 % of the limit.
      const double tan_max = 0.9 * k.max_lateral_accel_mps2 * k.wheelbase_m / std::max(v_now * v_now, 1e-9);
      const double d = std::clamp(delta, -std::atan(tan_max), std::atan(tan_max));
      x += v_now * std::cos(yaw) * dt;
      y += v_now * std::sin(yaw) * dt;
      yaw += v_now * std::tan(d) / k.wheelbase_m * dt;
      v += a * dt;
    }
    tr.push_back((interval + 1) * 500'000, cf::Pose2{{x, y}, cf::wrap_angle(yaw)}, std::max(v, 0.0));
  }
  return tr;
}

TEST(KinematicsFeasibility, BicycleTrajectoriesWithinTheLimitsPass) {
  const auto c = base_case();
  std::mt19937_64 rng(13);
  int n = 0;
  double worst = 0.0;
  for (; n < 200; ++n) {
    const auto r = feasibility(c, random_bicycle(rng, c.thresholds.kinematics));
    ASSERT_EQ(r.verdict, Verdict::kPass) << n << ": " << r.detail;
    worst = std::max(worst, r.measured);
  }
  EXPECT_GT(worst, 0.7);  // the random motions do come near a limit
}

TEST(KinematicsFeasibility, AStraightConstantSpeedDriveMeasuresZero) {
  const auto r = feasibility(base_case(), straight(10.0));
  EXPECT_EQ(r.verdict, Verdict::kPass);
  EXPECT_NEAR(r.measured, 0.0, 1e-12);
}

TEST(KinematicsFeasibility, ALateralJumpFailsOnSideslip) {
  auto tr = straight(10.0);
  for (std::size_t k = 3; k < tr.size(); ++k) tr.pose[k].position.y() += 3.0;
  const auto r = feasibility(base_case(), tr);
  EXPECT_EQ(r.verdict, Verdict::kFail);
  ASSERT_FALSE(r.ids.empty());
  EXPECT_EQ(r.ids[0], "sideslip_rad");
  EXPECT_NEAR(evidence_of(r, "sideslip_rad"), std::atan2(3.0, 5.0), 1e-12);
  EXPECT_EQ(r.first_violation_us, 1'500'000);
}

TEST(KinematicsFeasibility, SidewaysMotionFailsOnSideslip) {
  auto tr = straight(10.0);
  for (std::size_t k = 0; k < tr.size(); ++k) tr.pose[k].yaw_rad = 0.4;  // heading 0.4 rad, motion along +x
  const auto r = feasibility(base_case(), tr);
  EXPECT_EQ(r.verdict, Verdict::kFail);
  EXPECT_EQ(r.ids.at(0), "sideslip_rad");
  EXPECT_NEAR(evidence_of(r, "sideslip_rad"), 0.4, 1e-12);
  EXPECT_NEAR(r.measured, 0.4 / 0.25, 1e-12);
}

TEST(KinematicsFeasibility, TooHardBrakingFailsOnDeceleration) {
  cf::scene::Trajectory tr;
  double x = 0.0, v = 20.0;
  for (int k = 0; k <= 8; ++k) {
    tr.push_back(k * 500'000, cf::Pose2{{x, 0.0}, 0.0}, v);
    const double a = v >= 6.0 ? 12.0 : v / 0.5;  // 12 m/s^2, then to a stop
    x += v * 0.5 - 0.5 * a * 0.25;
    v -= a * 0.5;
  }
  const auto r = feasibility(base_case(), tr);
  EXPECT_EQ(r.verdict, Verdict::kFail);
  EXPECT_EQ(r.ids.at(0), "decel_mps2");
  EXPECT_NEAR(evidence_of(r, "decel_mps2"), 12.0, 1e-9);
  EXPECT_NEAR(evidence_of(r, "speed_mismatch_mps"), 0.0, 1e-9);
  EXPECT_EQ(r.first_violation_us, 500'000);
}

TEST(KinematicsFeasibility, ATooSharpTurnFailsOnCurvature) {
  // 1 m/s on a 2 m radius circle: curvature 0.5 1/m (limit tan(0.6) / 2.7 = 0.253), lateral 0.5 m/s^2.
  cf::scene::Trajectory tr;
  const double radius = 2.0, v = 1.0;
  for (int k = 0; k <= 8; ++k) {
    const double psi = v * 0.5 * k / radius;
    tr.push_back(k * 500'000, cf::Pose2{{radius * std::sin(psi), radius * (1.0 - std::cos(psi))}, psi}, v);
  }
  const auto r = feasibility(base_case(), tr);
  EXPECT_EQ(r.verdict, Verdict::kFail);
  EXPECT_EQ(r.ids.at(0), "curvature_1pm");
  const double dpsi = v * 0.5 / radius, chord = 2.0 * radius * std::sin(dpsi / 2.0);
  EXPECT_NEAR(evidence_of(r, "curvature_1pm"), dpsi / chord, 1e-12);
  EXPECT_NEAR(evidence_of(r, "sideslip_rad"), 0.0, 1e-12);  // a circular arc has no sideslip
  EXPECT_EQ(r.first_violation_us, 500'000);
}

TEST(KinematicsFeasibility, TurningOnTheSpotFails) {
  cf::scene::Trajectory tr;
  for (int k = 0; k <= 8; ++k) tr.push_back(k * 500'000, cf::Pose2{{0.0, 0.0}, 0.1 * k}, 0.0);
  const auto r = feasibility(base_case(), tr);
  EXPECT_EQ(r.verdict, Verdict::kFail);
  EXPECT_EQ(r.ids.at(0), "curvature_1pm");
  EXPECT_NEAR(evidence_of(r, "curvature_1pm"), 0.1 / 0.2, 1e-12);  // heading change / min_step_m
}

TEST(KinematicsFeasibility, ReversingFailsUnlessTheIntentAllowsIt) {
  cf::scene::Trajectory tr;
  for (int k = 0; k <= 8; ++k) tr.push_back(k * 500'000, cf::Pose2{{-1.0 * k, 0.0}, 0.0}, k == 0 ? -2.0 : -2.0);
  const auto no = feasibility(base_case(), tr);
  EXPECT_EQ(no.verdict, Verdict::kFail);
  EXPECT_EQ(no.ids.at(0), "reverse_m");
  EXPECT_NEAR(evidence_of(no, "reverse_m"), 8.0, 1e-12);
  EXPECT_NEAR(evidence_of(no, "sideslip_rad"), 0.0, 1e-12);
  EXPECT_NEAR(evidence_of(no, "speed_mismatch_mps"), 0.0, 1e-12);
  EXPECT_EQ(feasibility(base_case(), tr, true).verdict, Verdict::kPass);
}

TEST(KinematicsFeasibility, RederiveFollowsTheLimits) {
  const auto c = base_case();
  const auto r = feasibility(c, random_bicycle(*std::make_unique<std::mt19937_64>(7), c.thresholds.kinematics));
  ASSERT_EQ(r.verdict, Verdict::kPass);
  Thresholds tight = c.thresholds;
  const std::string q = r.ids.at(0);
  if (q == "decel_mps2") tight.kinematics.max_decel_mps2 = 0.5 * evidence_of(r, q);
  else if (q == "accel_mps2") tight.kinematics.max_accel_mps2 = 0.5 * evidence_of(r, q);
  else if (q == "lateral_accel_mps2") tight.kinematics.max_lateral_accel_mps2 = 0.5 * evidence_of(r, q);
  else tight.kinematics.wheelbase_m *= 4.0;
  EXPECT_EQ(rederive(r, tight), Verdict::kFail) << q;
  EXPECT_EQ(rederive(r, c.thresholds), Verdict::kPass);
}

TEST(KinematicsFeasibility, ANonFiniteSampleIsAnInternalError) {
  const auto c = base_case();
  auto tr = straight(10.0);
  tr.speed_mps[4] = std::nan("");
  const SceneContext geo = SceneContext::build(c.scene, c.thresholds);
  const RuleEngine engine(builtin_rules(c.thresholds), c.thresholds);
  const auto rep = engine.check(geo, c.scene, tr, CandidateIntent{});
  EXPECT_FALSE(rep.executable);
  bool seen = false;
  for (const auto& r : rep.results)
    if (r.rule == "kinematics.feasibility") seen = r.internal_error && r.detail.find("non-finite") != std::string::npos;
  EXPECT_TRUE(seen);
}

}  // namespace
}  // namespace cf::rules

namespace cf::rules {
namespace {

TEST(KinematicsTracking, CheckTrackedChecksTheTrackedMotionAndReportsTheRequestedTracking) {
  const auto c = test::load_case(std::filesystem::path(CF_TEST_DATA_DIR) / "rules/kinematics.tracking/fail.json");
  const SceneContext geo = SceneContext::build(c.scene, c.thresholds);
  const RuleEngine engine(builtin_rules(c.thresholds), c.thresholds);
  const auto plain = engine.check(geo, c.scene, c.trajectory, c.intent);
  const auto tracked = engine.check_tracked(geo, c.scene, c.trajectory, c.intent);
  ASSERT_TRUE(tracked.ok());
  // The tracked motion is on the 0.5 s grid and is what the other rules saw.
  ASSERT_EQ(tracked->tracked.size(), 9u);
  const auto own = cf::track::track(c.trajectory, tracker_config(c.thresholds));
  ASSERT_TRUE(own.ok());
  const auto grid = own->resampled(c.thresholds.rollout.sample_us);
  for (std::size_t k = 0; k < grid.size(); ++k) EXPECT_EQ(tracked->tracked.pose[k].position, grid.pose[k].position);
  auto find = [](const CheckReport& r, std::string_view name) {
    for (const auto& x : r.results)
      if (x.rule == name) return x;
    ADD_FAILURE() << "no " << name;
    return RuleResult{};
  };
  // kinematics.tracking reports the tracking of the requested jump in both, not the re-tracking of the motion.
  const auto t_plain = find(plain, "kinematics.tracking"), t_tracked = find(tracked->report, "kinematics.tracking");
  EXPECT_EQ(t_plain.verdict, Verdict::kFail);
  EXPECT_EQ(t_tracked.measured, t_plain.measured);
  EXPECT_EQ(t_tracked.evidence, t_plain.evidence);
  EXPECT_DOUBLE_EQ(t_plain.evidence[0].second, tracked->tracking.max_lateral_error_m);
  // The requested jump moves sideways (sideslip); the tracked car does not.
  const auto f_plain = find(plain, "kinematics.feasibility"), f_tracked = find(tracked->report, "kinematics.feasibility");
  EXPECT_EQ(f_plain.verdict, Verdict::kFail);
  EXPECT_LT(evidence_of(f_tracked, "sideslip_rad"), evidence_of(f_plain, "sideslip_rad"));
  EXPECT_LT(evidence_of(f_tracked, "sideslip_rad"), c.thresholds.kinematics.max_sideslip_rad);
}

TEST(KinematicsTracking, CheckTrackedRefusesUntrackableInputWithAPointer) {
  const auto c = test::load_case(std::filesystem::path(CF_TEST_DATA_DIR) / "rules/kinematics.tracking/pass.json");
  const SceneContext geo = SceneContext::build(c.scene, c.thresholds);
  const RuleEngine engine(builtin_rules(c.thresholds), c.thresholds);
  cf::scene::Trajectory one;
  one.push_back(0, c.trajectory.pose[0], 10.0);
  const auto r = engine.check_tracked(geo, c.scene, one, c.intent);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.diagnostics().at(0).field, "/t_us");
}

}  // namespace
}  // namespace cf::rules
