// safety.ttc against brute force: its broad phases (the relative motion's bounding box, the closest approach of
// the bounding disks) only skip agents the constant-velocity projection cannot reach, so the measured TTC and the
// agent it names equal the plain minimum of cf::geometry::time_to_collision over every sample and agent.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cf/geometry/obstacles.hpp"
#include "cf/rules/engine.hpp"
#include "test_scenes.hpp"

namespace cf::rules {
namespace {

using cf::scene::Agent;
using cf::scene::AgentClass;
using cf::scene::Scene;
using cf::scene::Trajectory;

TEST(TtcProperty, MeasuredEqualsTheBruteForceMinimum) {
  std::mt19937 rng(0x5eed1408);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto uni = [&](double lo, double hi) { return lo + (hi - lo) * u01(rng); };
  Thresholds t;
  t.reactive.enabled = 0;  // every agent on its log (the brute force below reads the logs)
  const auto rules = builtin_rules(t).select({"safety.ttc"}).value();
  const RuleEngine engine(rules, t);
  int finite = 0;
  for (int c = 0; c < 150; ++c) {
    Scene s;  // no map: the "behind the ego" exclusion is the lateral-overlap test
    s.id = "ttc";
    s.ego.footprint = {4.8, 2.0, 1.0};
    const double v = uni(0.0, 20.0);
    test::constant_speed_history(s, v);
    for (int i = 0; i < 30; ++i) {  // agents anywhere within 80 m, straight at constant speed, any heading
      Agent a;
      a.id = "a" + std::to_string(i);
      a.cls = i % 5 == 0 ? AgentClass::kPedestrian : AgentClass::kVehicle;
      const Eigen::Vector2d p0(uni(-60.0, 80.0), uni(-40.0, 40.0));
      const double h = uni(-3.14, 3.14), va = uni(0.0, 15.0);
      for (std::int64_t tt = 0; tt <= 4'000'000; tt += 100'000)
        a.trajectory.push_back(tt, Pose2{p0 + va * static_cast<double>(tt) * 1e-6 * Eigen::Vector2d(std::cos(h), std::sin(h)), h}, va);
      s.agents.push_back(a);
    }
    Trajectory traj;  // the ego: a random curve at a random (possibly braking) speed
    const double yaw_rate = uni(-0.3, 0.3), acc = uni(-3.0, 1.0);
    Eigen::Vector2d p(0.0, 0.0);
    double yaw = 0.0, sp = v;
    for (std::int64_t k = 0; k <= 40; ++k) {
      traj.push_back(k * 100'000, Pose2{p, yaw}, sp);
      p += 0.1 * sp * Eigen::Vector2d(std::cos(yaw), std::sin(yaw));
      yaw += 0.1 * yaw_rate;
      sp = std::max(0.0, sp + 0.1 * acc);
    }
    const SceneContext geo = SceneContext::build(s, t);
    const auto rep = engine.check(geo, s, traj, {});
    ASSERT_EQ(rep.results.size(), 1u);
    const RuleResult& r = rep.results.front();
    // Brute force: every sample state where the ego moves, every agent not behind it and overlapping it laterally.
    const auto ro = engine.rollout(s, traj);
    double best = std::numeric_limits<double>::infinity();
    std::string best_id;
    for (const auto& st : ro.states) {
      if (st.t_us % t.rollout.sample_us != 0 || std::abs(st.speed_mps) <= t.ttc.stationary_speed_mps) continue;
      const Eigen::Vector2d ex = st.box.axis_x(), ey = st.box.axis_y();
      const std::size_t k = static_cast<std::size_t>(st.t_us / t.rollout.substep_us);
      for (std::size_t i = 0; i < s.agents.size(); ++i) {
        const auto& tr = geo.agent_track(i);
        const auto& b = tr.boxes[std::min(k, tr.boxes.size() - 1)];
        const Eigen::Vector2d rel = b.center - st.box.center;
        if (rel.dot(ex) < 0 && std::abs(rel.dot(ey)) <= st.box.half_width_m + b.half_width_m) continue;
        const auto ttc = cf::geometry::time_to_collision(st.box, st.speed_mps * ex, b,
                                                         tr.velocity_mps[std::min(k, tr.velocity_mps.size() - 1)],
                                                         t.ttc.projection_horizon_s, t.ttc.step_s);
        if (ttc && *ttc < best) best = *ttc, best_id = s.agents[i].id;
      }
    }
    SCOPED_TRACE("case " + std::to_string(c));
    ASSERT_EQ(r.measured, best);
    if (std::isfinite(best)) {
      ++finite;
      ASSERT_FALSE(r.ids.empty());
      ASSERT_EQ(r.ids.front(), best_id);
    }
  }
  EXPECT_GT(finite, 40);  // predicted collisions occur (the broad phases are exercised on both sides)
}

// Wandering agents of random sizes with logs of random length (clamped tracks), a standing ego.
Scene wandering_scene(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  Scene s;
  s.id = "rows";
  s.ego.footprint = {4.8, 2.0, 1.0};
  cf::scene::EgoState st;
  st.pose = Pose2{Eigen::Vector2d::Zero(), 0.0};
  st.speed_mps = 5.0;
  s.ego.history.push_back(st);
  for (int i = 0; i < 12; ++i) {
    Agent a;
    a.id = "a" + std::to_string(i);
    a.length_m = 1.0 + 5.0 * u01(rng);
    a.width_m = 0.5 + 2.0 * u01(rng);
    Eigen::Vector2d p(100.0 * u01(rng) - 50.0, 100.0 * u01(rng) - 50.0);
    double h = 6.28 * u01(rng);
    const std::int64_t end_us = 100'000 * static_cast<std::int64_t>(1 + 45 * u01(rng));
    for (std::int64_t tt = 0; tt <= end_us; tt += 100'000) {
      const double v = 15.0 * u01(rng);
      a.trajectory.push_back(tt, Pose2{p, h}, v);
      p += 0.1 * v * Eigen::Vector2d(std::cos(h), std::sin(h));
      h += 0.4 * (u01(rng) - 0.5);
    }
    s.agents.push_back(a);
  }
  return s;
}

// The scene's table of agent sample states (SceneContext::agent_sample_row, read by safety.ttc) holds, bit for
// bit, what the tracks give at every sample time, with the clamp at the end of shorter tracks; no row elsewhere.
TEST(TtcProperty, AgentSampleRowsEqualTheTracks) {
  const Thresholds t;
  const Scene s = wandering_scene(0x5eed1409);
  const SceneContext geo = SceneContext::build(s, t);
  const std::size_t per = static_cast<std::size_t>(t.rollout.sample_us / t.rollout.substep_us);
  const std::size_t n = geo.agent_track(0).boxes.size();
  int rows = 0;
  for (std::size_t k = 0; k < n + 2 * per; ++k) {
    const AgentSampleRow* row = geo.agent_sample_row(k);
    if (k % per != 0 || k >= n) {
      EXPECT_EQ(row, nullptr) << "k " << k;
      continue;
    }
    ASSERT_NE(row, nullptr) << "k " << k;
    ++rows;
    for (std::size_t i = 0; i < s.agents.size(); ++i) {
      const auto& tr = geo.agent_track(i);
      const auto& b = tr.boxes[std::min(k, tr.boxes.size() - 1)];
      const auto& v = tr.velocity_mps[std::min(k, tr.velocity_mps.size() - 1)];
      EXPECT_EQ(row->cx[i], b.center.x());
      EXPECT_EQ(row->cy[i], b.center.y());
      EXPECT_EQ(row->vx[i], v.x());
      EXPECT_EQ(row->vy[i], v.y());
      EXPECT_EQ(row->radius[i], std::hypot(b.half_length_m, b.half_width_m));
    }
  }
  EXPECT_EQ(rows, static_cast<int>((n - 1) / per + 1));
}

// The union of an agent's windows (safety.clearance's broad phase bounds every window distance by it) contains
// every window and is no larger than their hull.
TEST(SceneContextTables, WindowUnionsAreTheHullOfTheWindows) {
  const Thresholds t;
  const Scene s = wandering_scene(0x5eed140a);
  const SceneContext geo = SceneContext::build(s, t);
  for (std::size_t i = 0; i < s.agents.size(); ++i) {
    const Aabb& u = geo.agent_windows_union(i);
    const auto& ws = geo.agent_window_aabbs(i);
    ASSERT_FALSE(ws.empty());
    Eigen::Vector2d lo = ws.front().min, hi = ws.front().max;
    for (const Aabb& w : ws) {
      EXPECT_TRUE(u.contains(w.min) && u.contains(w.max));
      lo = lo.cwiseMin(w.min);
      hi = hi.cwiseMax(w.max);
    }
    EXPECT_EQ(u.min, lo);
    EXPECT_EQ(u.max, hi);
  }
}

}  // namespace
}  // namespace cf::rules
