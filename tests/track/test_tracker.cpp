// The embedded tracker: motions the bicycle itself can drive are tracked with small error (property test,
// random seeds); a sideways jump and a turn tighter than the minimum radius are not, with the reported errors
// equal to the tracked-minus-requested offsets; bad input is a located diagnostic.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "cf/track/tracker.hpp"

namespace cf::track {
namespace {

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

/// t0 plus 8 samples at 0.5 s of a motion driven by the bicycle itself (1 ms steps, its own integrator),
/// inside the limits with margin: per 0.5 s interval a random acceleration and a random steering target
/// approached at half the steering-rate limit, the steering also kept below 80 % of the lateral grip.
cf::scene::Trajectory bicycle_motion(std::mt19937_64& rng, const TrackerConfig& cfg) {
  const BicycleLimits& lim = cfg.limits;
  BicycleState s;
  s.pose = Pose2{{uniform(rng, -100, 100), uniform(rng, -100, 100)}, uniform(rng, -3.1, 3.1)};
  s.speed_mps = uniform(rng, 0.0, 20.0);
  cf::scene::Trajectory tr;
  tr.push_back(0, s.pose, s.speed_mps);
  double a = uniform(rng, -0.5, 0.5) * lim.max_decel_mps2;
  s.steer_rad = uniform(rng, -0.3, 0.3);
  for (int interval = 0; interval < 8; ++interval) {
    const double a_target = std::max(uniform(rng, -0.6 * lim.max_decel_mps2, 0.6 * lim.max_accel_mps2),
                                     -s.speed_mps / 0.5);
    const double steer_target = uniform(rng, -0.8, 0.8) * lim.max_steer_rad;
    for (int ms = 0; ms < 500; ++ms) {
      const double dt = 1e-3;
      a += std::clamp(a_target - a, -0.5 * lim.max_jerk_mps3 * dt, 0.5 * lim.max_jerk_mps3 * dt);
      const double grip = 0.8 * 8.8 * lim.wheelbase_m / std::max(s.speed_mps * s.speed_mps, 1e-9);
      const double steer_cap = std::min(lim.max_steer_rad, std::atan(grip));
      double steer = s.steer_rad + std::clamp(steer_target - s.steer_rad, -0.5 * lim.max_steer_rate_radps * dt,
                                              0.5 * lim.max_steer_rate_radps * dt);
      steer = std::clamp(steer, -steer_cap, steer_cap);
      s = step(s, BicycleInput{a, steer}, lim.wheelbase_m, dt);
    }
    tr.push_back((interval + 1) * 500'000, s.pose, s.speed_mps);
  }
  return tr;
}

cf::scene::Trajectory straight(double v) {
  cf::scene::Trajectory tr;
  for (int k = 0; k <= 8; ++k) tr.push_back(k * 500'000, Pose2{{v * 0.5 * k, 0.0}, 0.0}, v);
  return tr;
}

/// The reported errors recomputed from the tracked states: offsets of state_at(t) from each requested sample.
void expect_errors_consistent(const TrackResult& r, const cf::scene::Trajectory& req) {
  double max_lat = 0, max_lon = 0;
  ASSERT_EQ(r.errors.size(), req.size() - 1);
  for (std::size_t i = 1; i < req.size(); ++i) {
    const auto& e = r.errors[i - 1];
    EXPECT_EQ(e.t_us, req.t_us[i]);
    const Eigen::Vector2d d = r.state_at(req.t_us[i]).pose.position - req.pose[i].position;
    const Eigen::Vector2d ahead(std::cos(req.pose[i].yaw_rad), std::sin(req.pose[i].yaw_rad));
    const Eigen::Vector2d left(-ahead.y(), ahead.x());
    EXPECT_NEAR(e.longitudinal_m, d.dot(ahead), 1e-12);
    EXPECT_NEAR(e.lateral_m, d.dot(left), 1e-12);
    max_lat = std::max(max_lat, std::abs(e.lateral_m));
    max_lon = std::max(max_lon, std::abs(e.longitudinal_m));
  }
  EXPECT_EQ(r.max_lateral_error_m, max_lat);
  EXPECT_EQ(r.max_longitudinal_error_m, max_lon);
}

TEST(Tracker, TracksMotionsTheBicycleCanDriveWithSmallError) {
  const TrackerConfig cfg;
  std::mt19937_64 rng(13);
  double worst_lat = 0, worst_lon = 0;
  for (int n = 0; n < 300; ++n) {
    const auto req = bicycle_motion(rng, cfg);
    const auto r = track(req, cfg);
    ASSERT_TRUE(r.ok());
    expect_errors_consistent(r.value(), req);
    worst_lat = std::max(worst_lat, r->max_lateral_error_m);
    worst_lon = std::max(worst_lon, r->max_longitudinal_error_m);
    ASSERT_LT(r->max_lateral_error_m, 0.25) << "motion " << n;
    ASSERT_LT(r->max_longitudinal_error_m, 0.6) << "motion " << n;
  }
  RecordProperty("worst_lateral_m", std::to_string(worst_lat));
  RecordProperty("worst_longitudinal_m", std::to_string(worst_lon));
  std::printf("worst over 300 bicycle motions: lateral %.4f m, longitudinal %.4f m\n", worst_lat, worst_lon);
}

TEST(Tracker, ConstantSpeedStraightLineIsTrackedExactly) {
  const auto req = straight(12.0);
  const auto r = track(req, TrackerConfig{});
  ASSERT_TRUE(r.ok());
  EXPECT_LT(r->max_lateral_error_m, 1e-9);
  EXPECT_LT(r->max_longitudinal_error_m, 1e-9);
  ASSERT_EQ(r->t_us.size(), 41u);  // 0.1 s ticks over 4 s
  const auto grid = r->resampled(500'000);
  ASSERT_EQ(grid.size(), 9u);
  for (std::size_t k = 0; k < grid.size(); ++k) {
    EXPECT_EQ(grid.t_us[k], static_cast<std::int64_t>(k) * 500'000);
    EXPECT_NEAR(grid.pose[k].position.x(), 6.0 * static_cast<double>(k), 1e-9);
    EXPECT_NEAR(grid.speed_mps[k], 12.0, 1e-9);
  }
}

TEST(Tracker, ASidewaysJumpCannotBeTracked) {
  // 10 m/s straight; the sample at 0.5 s is 3 m to the left. Starting straight, the steering angle held over the
  // 0.1 s step ending at t is at most 0.9 rad/s x t <= 0.9 (tau + 0.1) at any time tau within it, and
  // tan(delta) <= 1.073 delta up to 0.45 rad, so the car moves sideways by at most
  // v^2 / L x 1.073 x 0.9 x (T^3 / 6 + 0.1 T^2 / 2) = 100 / 2.7 x 0.966 x 0.0333 = 1.19 m within T = 0.5 s: the
  // error there is at least 1.81 m.
  auto req = straight(10.0);
  req.pose[1].position.y() = 3.0;
  const auto r = track(req, TrackerConfig{});
  ASSERT_TRUE(r.ok());
  expect_errors_consistent(r.value(), req);
  EXPECT_LT(r->errors[0].lateral_m, -1.81);
  EXPECT_GT(r->max_lateral_error_m, 1.81);
  EXPECT_GE(r->max_lateral_error_m, std::abs(r->errors[0].lateral_m));
}

TEST(Tracker, ATurnTighterThanTheMinimumRadiusCannotBeTracked) {
  // A circle of radius 2 m at 3 m/s (the bicycle's tightest is L / tan(0.6) = 3.98 m): a left turn of 0.75 rad
  // per 0.5 s. The car's circle is twice as wide, so it ends up outside (right of) the requested samples.
  cf::scene::Trajectory req;
  const double R = 2.0, v = 3.0;
  for (int k = 0; k <= 8; ++k) {
    const double th = v * 0.5 * k / R;
    req.push_back(k * 500'000, Pose2{{R * std::sin(th), R * (1 - std::cos(th))}, th}, v);
  }
  const auto r = track(req, TrackerConfig{});
  ASSERT_TRUE(r.ok());
  expect_errors_consistent(r.value(), req);
  EXPECT_GT(r->max_lateral_error_m + r->max_longitudinal_error_m, 1.0);
  // The tracked path never turns tighter than the minimum radius: yaw change per metre <= tan(0.6) / 2.7.
  for (std::size_t k = 1; k < r->states.size(); ++k) EXPECT_LE(std::abs(r->states[k].steer_rad), 0.6 + 1e-12);
  // Brought back within the limit (radius 5 m) the same turn is tracked.
  cf::scene::Trajectory ok;
  for (int k = 0; k <= 8; ++k) {
    const double th = v * 0.5 * k / 5.0;
    ok.push_back(k * 500'000, Pose2{{5.0 * std::sin(th), 5.0 * (1 - std::cos(th))}, th}, v);
  }
  const auto r_ok = track(ok, TrackerConfig{});
  ASSERT_TRUE(r_ok.ok());
  EXPECT_LT(r_ok->max_lateral_error_m, 0.25);
  EXPECT_LT(r_ok->max_longitudinal_error_m, 0.25);
}

TEST(Tracker, BadInputIsALocatedDiagnostic) {
  auto req = straight(5.0);
  req.t_us[3] = req.t_us[2];
  auto r = track(req, TrackerConfig{});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.diagnostics().at(0).field, "/t_us/3");

  req = straight(5.0);
  req.pose[4].yaw_rad = std::nan("");
  req.speed_mps[6] = std::numeric_limits<double>::infinity();
  r = track(req, TrackerConfig{});
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.diagnostics().size(), 2u);
  EXPECT_EQ(r.diagnostics()[0].field, "/poses/4");
  EXPECT_EQ(r.diagnostics()[1].field, "/speed_mps/6");

  cf::scene::Trajectory one;
  one.push_back(0, Pose2{}, 3.0);
  r = track(one, TrackerConfig{});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.diagnostics().at(0).field, "/t_us");
  EXPECT_NE(r.diagnostics()[0].message.find("at least two"), std::string::npos);

  cf::scene::Trajectory late;
  late.push_back(100'000, Pose2{}, 3.0);
  late.push_back(600'000, Pose2{{1.5, 0}, 0}, 3.0);
  r = track(late, TrackerConfig{});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.diagnostics().at(0).field, "/t_us/0");
}

TEST(Tracker, IsDeterministicAndTracksOffGridSamples) {
  // Samples every 0.3 s (not on the 0.1 s x 5 grid of the tuple): errors are measured at the samples themselves.
  cf::scene::Trajectory req;
  for (int k = 0; k <= 13; ++k) req.push_back(k * 300'000, Pose2{{8.0 * 0.3 * k, 0.0}, 0.0}, 8.0);
  const auto a = track(req, TrackerConfig{});
  const auto b = track(req, TrackerConfig{});
  ASSERT_TRUE(a.ok());
  ASSERT_EQ(a->errors.size(), 13u);
  EXPECT_EQ(a->errors.back().t_us, 3'900'000);
  EXPECT_EQ(a->t_us.back(), 3'900'000);
  EXPECT_LT(a->max_longitudinal_error_m, 1e-9);
  for (std::size_t k = 0; k < a->states.size(); ++k) EXPECT_EQ(a->states[k].pose.position, b->states[k].pose.position);
  const auto grid = a->resampled(500'000);
  EXPECT_EQ(grid.t_us.back(), 3'900'000);  // the last tick, off the 0.5 s grid
  EXPECT_EQ(grid.size(), 9u);
}

}  // namespace
}  // namespace cf::track

namespace cf::track {
namespace {

/// A planner-style stop: 6 m/s braking to a standstill at ~2.5 s, then standing (samples of the same position).
cf::scene::Trajectory stop_profile() {
  const double x[9] = {0.0, 2.8926875, 5.169105246520331, 6.567735170076489, 7.116548453675321,
                       7.169628481733412, 7.169628481733412, 7.169628481733412, 7.169628481733412};
  const double v[9] = {6.0, 5.3625, 3.6684639870696163, 1.926055707154985, 0.40114742724035357, 0, 0, 0, 0};
  cf::scene::Trajectory tr;
  for (int k = 0; k < 9; ++k) tr.push_back(k * 500'000, Pose2{{x[k], 0.0}, 0.0}, v[k]);
  return tr;
}

// A car that brakes to a stop does not reverse out of its last deceleration (the brakes hold it; before, the
// held -3.3 m/s^2 drove it backwards at up to 0.08 m/s): its speed never goes negative, it ends (nuPlan's
// stopping controller, a = -0.5 v, decays slowly) below 0.1 m/s, and it stays within 0.3 m of the stop.
TEST(Tracker, AStopProfileStopsWithoutReversing) {
  const auto r = track(stop_profile(), TrackerConfig{});
  ASSERT_TRUE(r.ok());
  for (const auto& s : r->states) ASSERT_GE(s.speed_mps, 0.0);
  EXPECT_LT(r->states.back().speed_mps, 0.1);
  EXPECT_LT(r->max_longitudinal_error_m, 0.3);
}

// Rigid-motion invariance (the labels must not depend on where a scene lies, docs/reliability.md): the same
// requested motions rotated and moved to UTM-size coordinates track with the same errors to 1e-7 m (the
// coordinates themselves round by ~5e-10 m at 4.3e6 m; the labels' invariance test allows 1e-6 m), the stop
// profile (standing samples that differ only by rounding there, a reference speed that is 0 only up to rounding)
// included: before the fixes both moved the error by up to 1.2 cm.
TEST(Tracker, ErrorsDoNotDependOnWhereTheMotionLies) {
  std::mt19937_64 rng(7);
  const TrackerConfig cfg;
  std::vector<cf::scene::Trajectory> motions{stop_profile(), straight(8.0)};
  for (int i = 0; i < 20; ++i) motions.push_back(bicycle_motion(rng, cfg));
  for (const auto& m : motions) {
    const auto base = track(m, cfg);
    ASSERT_TRUE(base.ok());
    for (int k = 0; k < 4; ++k) {
      const double a = uniform(rng, -3.1, 3.1), ox = uniform(rng, 4e5, 6e5), oy = uniform(rng, 4.2e6, 4.4e6);
      cf::scene::Trajectory moved = m;
      for (auto& p : moved.pose) {
        const Eigen::Vector2d q = p.position;
        p.position = Eigen::Vector2d(std::cos(a) * q.x() - std::sin(a) * q.y() + ox,
                                     std::sin(a) * q.x() + std::cos(a) * q.y() + oy);
        p.yaw_rad = wrap_angle(p.yaw_rad + a);
      }
      const auto r = track(moved, cfg);
      ASSERT_TRUE(r.ok());
      ASSERT_EQ(r->errors.size(), base->errors.size());
      for (std::size_t j = 0; j < r->errors.size(); ++j) {
        EXPECT_NEAR(r->errors[j].lateral_m, base->errors[j].lateral_m, 1e-7);
        EXPECT_NEAR(r->errors[j].longitudinal_m, base->errors[j].longitudinal_m, 1e-7);
      }
    }
  }
}

}  // namespace
}  // namespace cf::track
