// safety.ttc against brute force, in both of its forms. nuPlan's (ttc.logged_agents = 0): its broad phases (the
// relative motion's bounding box, the closest approach of the bounding disks) only skip agents the
// constant-velocity projection cannot reach, so the measured TTC and the agent it names equal the plain minimum of
// cf::geometry::time_to_collision over every sample and agent. NAVSIM's (the default): the window broad phase, the
// bounding discs and the stop at the minimum so far only skip work, so measured, agent and first violation equal
// a step-by-step overlap test of the projected ego against every agent's logged box at every step.

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <random>

#include "cf/geometry/error.hpp"
#include "cf/geometry/obstacles.hpp"
#include "cf/rules/engine.hpp"
#include "test_scenes.hpp"

namespace cf::rules {
namespace {

using cf::scene::Agent;
using cf::scene::AgentClass;
using cf::scene::Scene;
using cf::scene::Trajectory;

// The ego's candidate: from the origin along +x at speed v, turning at yaw_rate, accelerating at acc (never
// backwards), 4 s at 0.1 s.
Trajectory ego_curve(double v, double yaw_rate, double acc) {
  Trajectory traj;
  Eigen::Vector2d p(0.0, 0.0);
  double yaw = 0.0, sp = v;
  for (std::int64_t k = 0; k <= 40; ++k) {
    traj.push_back(k * 100'000, Pose2{p, yaw}, sp);
    p += 0.1 * sp * Eigen::Vector2d(std::cos(yaw), std::sin(yaw));
    yaw += 0.1 * yaw_rate;
    sp = std::max(0.0, sp + 0.1 * acc);
  }
  return traj;
}

// The scene's context, the one rule's result and the ego's rollout for the candidate ego_curve(v, yaw_rate, acc).
struct Checked {
  SceneContext geo;
  RuleResult r;
  cf::geometry::Rollout ro;
};
Checked check_ego_curve(const RuleEngine& engine, const Scene& s, const Thresholds& t, double v, double yaw_rate,
                        double acc) {
  const Trajectory traj = ego_curve(v, yaw_rate, acc);
  SceneContext geo = SceneContext::build(s, t);
  const auto rep = engine.check(geo, s, traj, {});
  EXPECT_EQ(rep.results.size(), 1u);
  RuleResult r = rep.results.empty() ? RuleResult{} : rep.results.front();
  return {std::move(geo), std::move(r), engine.rollout(s, traj)};
}

TEST(TtcProperty, ConstantVelocityMeasuredEqualsTheBruteForceMinimum) {
  std::mt19937 rng(0x5eed1408);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto uni = [&](double lo, double hi) { return lo + (hi - lo) * u01(rng); };
  Thresholds t;
  t.reactive.enabled = 0;  // every agent on its log (the brute force below reads the logs)
  t.ttc.logged_agents = 0;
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
    const double yaw_rate = uni(-0.3, 0.3), acc = uni(-3.0, 1.0);
    const auto [geo, r, ro] = check_ego_curve(engine, s, t, v, yaw_rate, acc);
    // Brute force: every sample state where the ego moves, every agent not behind it and overlapping it laterally.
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

// The agent's box at time tau_us as docs/rules.md states it: its dense state on the grid, interpolated between
// states, and past the last state that state moved on at its velocity.
cf::geometry::OrientedBox logged_box_at(const cf::geometry::BoxTrack& tr, std::int64_t tau_us, std::int64_t sub_us) {
  const std::int64_t last_us = static_cast<std::int64_t>(tr.boxes.size() - 1) * sub_us;
  if (tau_us >= last_us) {
    cf::geometry::OrientedBox b = tr.boxes.back();
    b.center = b.center + tr.velocity_mps.back() * (static_cast<double>(tau_us - last_us) * 1e-6);
    return b;
  }
  const auto i = static_cast<std::size_t>(tau_us / sub_us);
  if (tau_us % sub_us == 0) return tr.boxes[i];
  return cf::geometry::interpolate_box(tr.boxes[i], tr.boxes[i + 1],
                                       static_cast<double>(tau_us % sub_us) / static_cast<double>(sub_us));
}

TEST(TtcProperty, LoggedAgentsMeasuredEqualsTheStepByStepMinimum) {
  std::mt19937 rng(0x5eed140b);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto uni = [&](double lo, double hi) { return lo + (hi - lo) * u01(rng); };
  int finite = 0, failing = 0, beyond_log = 0;
  for (const double step : {0.1, 0.05}) {  // 0.05 s: projection times between the dense states (interpolated)
    Thresholds t;
    t.reactive.enabled = 0;  // every agent on its log
    t.ttc.step_s = step;
    ASSERT_EQ(t.ttc.logged_agents, 1);
    const auto rules = builtin_rules(t).select({"safety.ttc"}).value();
    const RuleEngine engine(rules, t);
    for (int c = 0; c < 120; ++c) {
      Scene s;  // no map: the "behind the ego" exclusion is the lateral-overlap test
      s.id = "ttc";
      s.ego.footprint = {4.8, 2.0, 1.0};
      const double v = uni(0.0, 20.0);
      test::constant_speed_history(s, v);
      for (int i = 0; i < 30; ++i) {  // agents within 80 m on curving logs of varying speed, some ending early
        Agent a;
        a.id = "a" + std::to_string(i);
        a.cls = i % 5 == 0 ? AgentClass::kPedestrian : AgentClass::kVehicle;
        a.length_m = uni(0.5, 6.0);
        a.width_m = uni(0.5, 2.5);
        Eigen::Vector2d p(uni(-60.0, 80.0), uni(-40.0, 40.0));
        double h = uni(-3.14, 3.14), va = uni(0.0, 15.0);
        const double turn = uni(-0.6, 0.6), acc = uni(-4.0, 2.0);
        const std::int64_t end_us = i % 3 == 0 ? 100'000 * static_cast<std::int64_t>(uni(1.0, 40.0)) : 4'000'000;
        for (std::int64_t tt = 0; tt <= end_us; tt += 100'000) {
          a.trajectory.push_back(tt, Pose2{p, h}, va);
          p += 0.1 * va * Eigen::Vector2d(std::cos(h), std::sin(h));
          h += 0.1 * turn;
          va = std::max(0.0, va + 0.1 * acc);
        }
        s.agents.push_back(a);
      }
      const double yaw_rate = uni(-0.3, 0.3), acc = uni(-3.0, 1.0);
      const auto [geo, r, ro] = check_ego_curve(engine, s, t, v, yaw_rate, acc);
      const std::int64_t sub = t.rollout.substep_us, step_us = std::llround(step * 1e6);
      const auto jmax = static_cast<std::int64_t>(std::floor(t.ttc.projection_horizon_s / step + 1e-9));
      double best = std::numeric_limits<double>::infinity();
      std::string best_id;
      std::optional<std::int64_t> first;
      for (const auto& st : ro.states) {
        if (st.t_us % t.rollout.sample_us != 0 || std::abs(st.speed_mps) <= t.ttc.stationary_speed_mps) continue;
        const Eigen::Vector2d ex = st.box.axis_x(), ey = st.box.axis_y(), ve = st.speed_mps * ex;
        for (std::size_t i = 0; i < s.agents.size(); ++i) {
          const auto& tr = geo.agent_track(i);
          const auto b0 = logged_box_at(tr, st.t_us, sub);
          const Eigen::Vector2d rel = b0.center - st.box.center;
          if (rel.dot(ex) < 0 && std::abs(rel.dot(ey)) <= st.box.half_width_m + b0.half_width_m) continue;
          for (std::int64_t j = 0; j <= jmax; ++j) {
            const double d = static_cast<double>(j) * step;
            cf::geometry::OrientedBox e = st.box;
            e.center = st.box.center + ve * d;
            const auto b = logged_box_at(tr, st.t_us + j * step_us, sub);
            // A projection of horizon 0 is the overlap test within the rule's tolerance.
            if (!cf::geometry::time_to_collision(e, {0, 0}, b, {0, 0}, 0.0, step)) continue;
            if (st.t_us + j * step_us > static_cast<std::int64_t>(tr.boxes.size() - 1) * sub) ++beyond_log;
            if (d < best) best = d, best_id = s.agents[i].id;
            if (d < t.ttc.min_ttc_s && !first) first = st.t_us;
            break;
          }
        }
      }
      SCOPED_TRACE("step " + std::to_string(step) + " case " + std::to_string(c));
      ASSERT_EQ(r.measured, best);
      ASSERT_EQ(r.first_violation_us, first);
      if (std::isfinite(best)) {
        ++finite;
        ASSERT_FALSE(r.ids.empty());
        ASSERT_EQ(r.ids.front(), best_id);
      }
      failing += r.verdict == Verdict::kFail;
    }
  }
  EXPECT_GT(finite, 60);      // predicted collisions occur (the broad phases are exercised on both sides)
  EXPECT_GT(failing, 20);     // and some fail the rule, so the first violation is compared
  EXPECT_GT(beyond_log, 10);  // some of them past an agent's last logged state (constant velocity from it)
}

// box_on_track: the dense state on the grid, interpolate_box between states, the first state before 0, and the
// last state at constant velocity past the track.
TEST(BoxOnTrack, GridInterpolationAndConstantVelocityPastTheEnd) {
  cf::geometry::BoxTrack tr;
  for (int k = 0; k <= 3; ++k) {
    tr.boxes.push_back({Eigen::Vector2d(2.0 * k, 0.5 * k * k), 0.1 * k, 2.0, 1.0});
    tr.velocity_mps.emplace_back(20.0, 10.0 * k);
  }
  using cf::geometry::box_on_track;
  for (int k = 0; k <= 3; ++k) {
    const auto b = box_on_track(tr, 100'000 * k, 100'000);
    EXPECT_EQ(b.center, tr.boxes[static_cast<std::size_t>(k)].center);
    EXPECT_EQ(b.yaw_rad, tr.boxes[static_cast<std::size_t>(k)].yaw_rad);
  }
  const auto mid = box_on_track(tr, 125'000, 100'000);
  const auto ref = cf::geometry::interpolate_box(tr.boxes[1], tr.boxes[2], 0.25);
  EXPECT_EQ(mid.center, ref.center);
  EXPECT_EQ(mid.yaw_rad, ref.yaw_rad);
  EXPECT_EQ(box_on_track(tr, -50'000, 100'000).center, tr.boxes[0].center);
  const auto past = box_on_track(tr, 550'000, 100'000);  // 0.25 s past the last state at (20, 30) m/s
  EXPECT_NEAR(past.center.x(), 6.0 + 5.0, 1e-12);
  EXPECT_NEAR(past.center.y(), 4.5 + 7.5, 1e-12);
  EXPECT_EQ(past.yaw_rad, tr.boxes[3].yaw_rad);
  EXPECT_THROW(box_on_track({}, 0, 100'000), cf::geometry::GeometryError);
  EXPECT_THROW(box_on_track(tr, 0, 0), cf::geometry::GeometryError);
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
      // The span holds every corner of every box the logged TTC projection reaches from this sample (past the
      // end of the track too), and is no larger than their hull plus the windows it unites.
      Aabb hull;
      const auto t0 = static_cast<std::int64_t>(k) * t.rollout.substep_us;
      for (std::int64_t tt = t0; tt <= t0 + std::llround(t.ttc.projection_horizon_s * 1e6); tt += t.rollout.substep_us) {
        const auto bb = cf::geometry::box_on_track(tr, tt, t.rollout.substep_us);
        for (const auto& c : bb.corners()) {
          EXPECT_GE(c.x(), row->span_min_x[i] - 1e-9);
          EXPECT_LE(c.x(), row->span_max_x[i] + 1e-9);
          EXPECT_GE(c.y(), row->span_min_y[i] - 1e-9);
          EXPECT_LE(c.y(), row->span_max_y[i] + 1e-9);
          hull.expand(c);
        }
      }
      // Tight: within a window's motion (0.5 s at 15 m/s plus a box) of the hull of the reached boxes.
      EXPECT_LE(hull.min.x() - row->span_min_x[i], 15.0);
      EXPECT_LE(row->span_max_x[i] - hull.max.x(), 15.0);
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
