// Reactive followers (reactive.hpp): IDM, "only ever slower than its log", exactness when nothing reacts,
// contact classes and log replay's at-fault rule, safety.follower_braking's measurement.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "cf/rules/engine.hpp"
#include "cf/rules/reactive.hpp"
#include "rule_case.hpp"
#include "test_scenes.hpp"

namespace cf::rules {
namespace {

using cf::scene::Agent;
using cf::scene::AgentClass;
using cf::scene::Scene;
using cf::scene::Trajectory;

/// A straight one-lane road along +x, ego reference point at the origin heading +x (box centre 1 m ahead),
/// ego 4.8 x 2.0 m.
Scene road(double ego_v) {
  Scene s;
  s.id = "reactive";
  s.ego.footprint = {4.8, 2.0, 1.0};
  test::constant_speed_history(s, ego_v);
  cf::scene::Lane l;
  l.id = "l1";
  l.centerline = {{-200.0, 0.0}, {300.0, 0.0}};
  l.left.polyline = {{-200.0, 1.75}, {300.0, 1.75}};
  l.right.polyline = {{-200.0, -1.75}, {300.0, -1.75}};
  l.left.marking = l.right.marking = cf::scene::MarkingType::kRoadEdge;
  s.map.lanes.push_back(l);
  return s;
}

/// A vehicle at x (box centre) on y, constant speed v along +x (its log).
Agent car(const std::string& id, double x, double y, double v) {
  Agent a;
  a.id = id;
  a.cls = AgentClass::kVehicle;
  for (std::int64_t t = 0; t <= 4'000'000; t += 100'000)
    a.trajectory.push_back(t, Pose2{Eigen::Vector2d(x + v * static_cast<double>(t) * 1e-6, y), 0.0}, v);
  return a;
}

/// Constant deceleration `a` from v0 (reference point from the origin), on the 0.1 s grid.
Trajectory braking(double v0, double a) {
  Trajectory t;
  for (std::int64_t k = 0; k <= 40; ++k) {
    const double tt = static_cast<double>(k) * 0.1;
    const double te = a > 0 ? std::min(tt, v0 / a) : tt;
    t.push_back(k * 100'000, Pose2{Eigen::Vector2d(v0 * te - 0.5 * a * te * te, 0.0), 0.0}, std::max(0.0, v0 - a * tt));
  }
  return t;
}

struct Checked {
  AgentOverlay overlay;
  CheckReport report;
};

Checked run(const Scene& s, const Trajectory& traj, const Thresholds& t = {}) {
  const SceneContext geo = SceneContext::build(s, t);
  const RuleEngine engine(builtin_rules(t), t);
  Checked c;
  c.overlay = simulate_followers(geo, engine.rollout(s, traj), t);
  c.report = engine.check(geo, s, traj, {});
  return c;
}

const RuleResult& result(const CheckReport& r, std::string_view name) {
  for (const auto& x : r.results)
    if (x.rule == name) return x;
  throw std::runtime_error("no result for " + std::string(name));
}

TEST(Idm, MatchesTheClosedForm) {
  const ReactiveConfig c;  // s0 1, T 1.5, a 1, b 2, delta 4
  // Equal speeds, 20 m gap: s* = 1 + 15 = 16, a = 1 - 1 - (16/20)^2.
  EXPECT_NEAR(idm_accel(10.0, 10.0, 20.0, 10.0, c), -0.64, 1e-12);
  // Closing at 5 m/s: s* = 1 + 15 + 10 * 5 / (2 sqrt 2).
  const double ss = 16.0 + 50.0 / (2.0 * std::sqrt(2.0));
  EXPECT_NEAR(idm_accel(10.0, 20.0, 30.0, 5.0, c), 1.0 - std::pow(0.5, 4) - (ss / 30.0) * (ss / 30.0), 1e-12);
  // Free road: a (1 - (v/v0)^4); the gap is floored at s0.
  EXPECT_NEAR(idm_accel(5.0, 10.0, std::numeric_limits<double>::infinity(), 0.0, c), 1.0 - 0.0625, 1e-12);
  EXPECT_DOUBLE_EQ(idm_accel(0.0, 10.0, 0.2, 0.0, c), idm_accel(0.0, 10.0, 1.0, 0.0, c));
}

TEST(Reactive, FollowerReactsAndIsNeverAheadOfItsLog) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> gap(3.0, 40.0), speed(3.0, 20.0), decel(0.5, 7.5);
  int reacted = 0;
  for (int i = 0; i < 200; ++i) {
    const double v = speed(rng);
    Scene s = road(v);
    const double g = gap(rng);
    // Follower's front bumper g behind the ego's rear bumper (rear at x = -1.4).
    s.agents.push_back(car("f", -1.4 - g - 2.25, 0.0, v));
    const Checked c = run(s, braking(v, decel(rng)));
    const SceneContext geo = SceneContext::build(s, Thresholds{});
    ASSERT_EQ(geo.followers().size(), 1u);
    if (c.overlay.empty()) continue;
    ++reacted;
    const auto& rt = c.overlay.tracks().front();
    const auto& log = geo.agent_track(rt.agent);
    double prev = -1e9;
    for (std::size_t k = 0; k < rt.track.boxes.size(); ++k) {
      const double x = rt.track.boxes[k].center.x();
      EXPECT_LE(x, log.boxes[k].center.x() + 1e-9) << "state " << k;  // never ahead of its log
      EXPECT_GE(x, prev - 1e-9) << "state " << k;                       // never backwards
      EXPECT_NEAR(rt.track.boxes[k].center.y(), 0.0, 1e-9);
      prev = x;
    }
    EXPECT_GE(rt.max_braking_mps2, 0.0);
  }
  EXPECT_GT(reacted, 100);  // most draws make the follower brake
}

// Property: follower_lead_bound is below the exact test wherever the ego is ahead (gap and leader speed), and the
// IDM acceleration taken with it is below the exact step's (free road where the ego is not ahead), for followers
// on straight, curving and wandering logged paths and ego boxes all around them (any position, heading, speed,
// the follower anywhere on its log, stale corner hints). And it is not vacuous: for an ego ahead in the lane it
// holds most of the time, within about the rear corners' lateral offset of the exact gap.
TEST(ReactiveProperty, LeadBoundIsBelowTheExactLead) {
  std::mt19937 rng(0x5eed1407);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto uni = [&](double lo, double hi) { return lo + (hi - lo) * u01(rng); };
  const ReactiveConfig idm;
  int shown = 0, ahead_cases = 0, ahead_shown = 0;
  double slack_sum = 0.0;
  for (int c = 0; c < 60; ++c) {
    Scene s = road(10.0);
    // The follower's log: from behind the ego, heading +x, turning at a random (piecewise constant) rate.
    Agent a;
    a.id = "f";
    a.cls = AgentClass::kVehicle;
    Eigen::Vector2d p(uni(-40.0, -8.0), uni(-1.0, 1.0));
    double yaw = uni(-0.2, 0.2), rate = 0.0;
    const double v = uni(0.0, 18.0), wander = c % 3 == 0 ? 0.0 : c % 3 == 1 ? 0.15 : 0.6;
    for (std::int64_t t = 0; t <= 4'000'000; t += 100'000) {
      a.trajectory.push_back(t, Pose2{p, yaw}, v);
      if (t % 500'000 == 0) rate = uni(-wander, wander);
      yaw += rate * 0.1;
      p += v * 0.1 * Eigen::Vector2d(std::cos(yaw), std::sin(yaw));
    }
    s.agents.push_back(a);
    const SceneContext geo = SceneContext::build(s, Thresholds{});
    if (geo.followers().empty()) continue;
    const FollowerGeo& f = geo.followers().front();
    const auto& line = f.path.polyline();
    for (int k = 0; k < 400; ++k) {
      // An ego box near a random point of the path (or anywhere around it), the follower at a random log state.
      const double s_box = uni(-10.0, f.path.length_m() - 140.0);
      cf::geometry::OrientedBox e;
      const double h = f.path.heading_at(std::max(0.0, s_box));
      e.center = f.path.point_at(s_box, uni(-4.0, 4.0));
      if (k % 5 == 0) e.center = line[0] + Eigen::Vector2d(uni(-60.0, 80.0), uni(-60.0, 60.0));
      e.yaw_rad = cf::wrap_angle(h + (k % 4 == 0 ? uni(-3.14, 3.14) : uni(-0.4, 0.4)));
      e.half_length_m = uni(1.0, 3.0);
      e.half_width_m = uni(0.5, 1.3);
      const double ego_v = uni(-3.0, 20.0);
      const double s_f = f.s_log[static_cast<std::size_t>(uni(0.0, static_cast<double>(f.s_log.size())))];
      std::array<std::size_t, 4> exact_seg{}, bound_seg{};
      for (auto& x : exact_seg) x = cf::geometry::FrenetFrame::kNoSegment;
      for (auto& x : bound_seg)
        x = k % 2 == 0 ? cf::geometry::FrenetFrame::kNoSegment : static_cast<std::size_t>(uni(0.0, static_cast<double>(line.size())));
      const FollowerLead l = follower_lead(f, e, ego_v, s_f, exact_seg);
      const auto b = follower_lead_bound(f, e, ego_v, s_f, bound_seg);
      const bool in_lane = std::abs(wrap_angle(e.yaw_rad - h)) < 0.4 && s_box > s_f + 8.0;
      if (l.ahead && in_lane) ++ahead_cases;
      if (!b) continue;
      ++shown;
      const std::string where = "case " + std::to_string(c) + " draw " + std::to_string(k);
      if (l.ahead) {
        ASSERT_GE(l.gap_m, b->gap_m) << where;
        ASSERT_GE(l.speed_mps, b->speed_mps) << where;
        if (in_lane) ++ahead_shown, slack_sum += l.gap_m - b->gap_m;
      }
      for (const double vf : {0.0, 0.5 * v, v, uni(0.0, 25.0)}) {
        const double v0 = std::max(1.0, 1.3 * uni(vf, 25.0));
        const double exact = l.ahead ? idm_accel(vf, v0, l.gap_m, l.speed_mps, idm)
                                     : idm_accel(vf, v0, std::numeric_limits<double>::infinity(), 0.0, idm);
        ASSERT_LE(idm_accel(vf, v0, b->gap_m, b->speed_mps, idm), exact) << where;
      }
    }
  }
  EXPECT_GT(shown, 3000);
  EXPECT_GT(ahead_shown, ahead_cases * 3 / 4) << ahead_shown << " of " << ahead_cases;
  EXPECT_LT(slack_sum / std::max(1, ahead_shown), 2.5);  // about the rear corners' lateral offset (0-5 m here)
  std::printf("lead bound: %d shown, %d of %d in-lane ahead cases, mean gap slack %.2f m\n", shown, ahead_shown, ahead_cases, slack_sum / std::max(1, ahead_shown));
}

TEST(Reactive, NothingReactsWhenTheEgoDrivesAway) {
  Scene s = road(10.0);
  s.agents.push_back(car("f", -30.0, 0.0, 10.0));
  Trajectory away;
  for (std::int64_t k = 0; k <= 40; ++k) {
    const double t = static_cast<double>(k) * 0.1;
    away.push_back(k * 100'000, Pose2{Eigen::Vector2d(10.0 * t + t * t, 0.0), 0.0}, 10.0 + 2.0 * t);
  }
  const Checked c = run(s, away);
  EXPECT_TRUE(c.overlay.empty());
  EXPECT_EQ(result(c.report, "safety.follower_braking").verdict, Verdict::kNotApplicable);
}

TEST(Reactive, OnlyFollowersReact) {
  // A car ahead, an oncoming car behind in the same lane, a pedestrian behind: none is a follower.
  Scene s = road(10.0);
  s.agents.push_back(car("ahead", 40.0, 0.0, 5.0));
  Agent oncoming = car("oncoming", -30.0, 0.0, 0.0);
  for (auto& p : oncoming.trajectory.pose) p.yaw_rad = M_PI;
  s.agents.push_back(oncoming);
  Agent ped = car("ped", -10.0, 0.0, 1.0);
  ped.cls = AgentClass::kPedestrian;
  s.agents.push_back(ped);
  s.agents.push_back(car("behind", -25.0, 0.0, 10.0));
  const SceneContext geo = SceneContext::build(s, Thresholds{});
  ASSERT_EQ(geo.followers().size(), 1u);
  EXPECT_EQ(geo.agents()[geo.followers().front().agent].id, "behind");
  Thresholds off;
  off.reactive.enabled = 0;
  EXPECT_TRUE(SceneContext::build(s, off).followers().empty());
}

TEST(Reactive, DemonstratedHeadwayAsksNothingOfAFollowerWhenTheEgoDrivesAsLogged) {
  // 0.6 s behind at 15 m/s: IDM's 1.5 s would brake at once, the logged driver's own headway does not.
  Scene s = road(15.0);
  s.agents.push_back(car("f", -1.4 - 10.0 - 2.25, 0.0, 15.0));
  const Checked keep = run(s, braking(15.0, 0.0));
  EXPECT_EQ(result(keep.report, "safety.follower_braking").verdict != Verdict::kFail, true);
  EXPECT_EQ(result(keep.report, "safety.clearance").verdict, Verdict::kPass);
  // An emergency stop in front of it asks too much of it.
  const Checked stop = run(s, braking(15.0, 8.0));
  const RuleResult& fb = result(stop.report, "safety.follower_braking");
  EXPECT_EQ(fb.verdict, Verdict::kFail) << fb.detail;
  EXPECT_GT(fb.measured, 4.05);
  ASSERT_FALSE(fb.ids.empty());
  EXPECT_EQ(fb.ids.front(), "f");
}

TEST(Contacts, LogReplayRearContactIsNotTheEgosFaultButReactiveIsSafe) {
  Scene s = road(10.0);
  s.agents.push_back(car("f", -1.4 - 20.0 - 2.25, 0.0, 10.0));
  // Log replay: the logged follower keeps 10 m/s and runs into the stopping ego.
  Thresholds replay;
  replay.reactive.enabled = 0;
  const Checked lr = run(s, braking(10.0, 4.0), replay);
  const RuleResult& cl = result(lr.report, "safety.clearance");
  ASSERT_EQ(cl.contacts.size(), 1u);
  EXPECT_FALSE(cl.contacts[0].at_fault);
  EXPECT_FALSE(cl.contacts[0].reactive);
  EXPECT_TRUE(cl.contacts[0].type == "active_rear" || cl.contacts[0].type == "stopped_ego") << cl.contacts[0].type;
  EXPECT_EQ(cl.verdict, Verdict::kPass) << cl.detail;
  // Reactive: the follower brakes in time, no contact, no hard braking.
  const Checked re = run(s, braking(10.0, 4.0));
  EXPECT_TRUE(result(re.report, "safety.clearance").contacts.empty());
  EXPECT_EQ(result(re.report, "safety.clearance").verdict, Verdict::kPass);
  EXPECT_EQ(result(re.report, "safety.follower_braking").verdict, Verdict::kPass);
  EXPECT_FALSE(re.overlay.empty());
}

TEST(Contacts, ClassesFollowNuPlan) {
  // Front: the ego at 10 m/s runs into a slower car ahead.
  {
    Scene s = road(10.0);
    s.agents.push_back(car("slow", 20.0, 0.0, 2.0));
    const RuleResult r = result(run(s, braking(10.0, 0.0)).report, "safety.clearance");
    ASSERT_FALSE(r.contacts.empty());
    EXPECT_EQ(r.contacts[0].type, "active_front");
    EXPECT_TRUE(r.contacts[0].at_fault);
  }
  // Stopped track: into a parked car.
  {
    Scene s = road(10.0);
    s.agents.push_back(car("parked", 20.0, 0.0, 0.0));
    const RuleResult r = result(run(s, braking(10.0, 0.0)).report, "safety.clearance");
    ASSERT_FALSE(r.contacts.empty());
    EXPECT_EQ(r.contacts[0].type, "stopped_track");
  }
  // Stopped ego, log replay: a car in another heading (not a follower) drives into the standing ego's side.
  {
    Scene s = road(0.0);
    Agent a = car("crossing", 1.0, -15.0, 0.0);
    a.trajectory = Trajectory{};
    for (std::int64_t t = 0; t <= 4'000'000; t += 100'000)
      a.trajectory.push_back(t, Pose2{Eigen::Vector2d(1.0, -15.0 + 10.0 * static_cast<double>(t) * 1e-6), M_PI / 2}, 10.0);
    s.agents.push_back(a);
    Thresholds replay;
    replay.reactive.enabled = 0;
    const RuleResult r = result(run(s, braking(0.0, 0.0), replay).report, "safety.clearance");
    ASSERT_FALSE(r.contacts.empty());
    EXPECT_EQ(r.contacts[0].type, "stopped_ego");
    EXPECT_FALSE(r.contacts[0].at_fault);
    // With reactive followers (the default) the crossing car is no follower: it is replayed from its log and does
    // not react to the ego, so the same at-fault rule applies (the contact is recorded, it does not count).
    const RuleResult r2 = result(run(s, braking(0.0, 0.0)).report, "safety.clearance");
    ASSERT_FALSE(r2.contacts.empty());
    EXPECT_EQ(r2.contacts[0].type, "stopped_ego");
    EXPECT_FALSE(r2.contacts[0].reactive);
    EXPECT_FALSE(r2.contacts[0].at_fault);
    EXPECT_NE(r2.verdict, Verdict::kFail) << r2.detail;
    // The same car driving into the side of an ego creeping at 0.3 m/s: active_lateral, the ego's business.
    const RuleResult r3 = result(run(s, braking(0.3, 0.0)).report, "safety.clearance");
    ASSERT_FALSE(r3.contacts.empty());
    EXPECT_TRUE(r3.contacts[0].at_fault) << r3.contacts[0].type;
    EXPECT_EQ(r3.verdict, Verdict::kFail);
  }
  // Lateral: a car alongside in the next lane swerves into the moving ego's side.
  {
    Scene s = road(10.0);
    Agent a = car("swerve", 4.0, 3.5, 10.0);
    for (std::size_t i = 0; i < a.trajectory.size(); ++i)
      a.trajectory.pose[i].position.y() = std::max(0.0, 3.5 - 2.0 * static_cast<double>(a.trajectory.t_us[i]) * 1e-6);
    s.agents.push_back(a);
    const RuleResult r = result(run(s, braking(10.0, 0.0)).report, "safety.clearance");
    ASSERT_FALSE(r.contacts.empty());
    EXPECT_EQ(r.contacts[0].type, "active_lateral");
  }
}

}  // namespace
}  // namespace cf::rules
