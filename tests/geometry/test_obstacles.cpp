#include "cf/geometry/obstacles.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "cf/geometry/error.hpp"
#include "property.hpp"

namespace cf::geometry {
namespace {

using test::repr;

Rollout straight_ego(double x0, double y0, double yaw, double speed, double len = 4.0, double wid = 2.0) {
  std::vector<std::int64_t> t{0, 4000000};
  const Eigen::Vector2d dir(std::cos(yaw), std::sin(yaw));
  std::vector<Pose2> p{Pose2{{x0, y0}, yaw}, Pose2{Eigen::Vector2d(x0, y0) + 4.0 * speed * dir, yaw}};
  return rollout_footprint(t, p, {speed, speed}, len, wid, 0.0);
}

BoxTrack linear_track(const OrientedBox& b0, const Eigen::Vector2d& vel, int n, std::int64_t substep_us = 100000) {
  BoxTrack tr;
  for (int k = 0; k < n; ++k) {
    OrientedBox b = b0;
    b.center += vel * (k * substep_us * 1e-6);
    tr.boxes.push_back(b);
    tr.velocity_mps.push_back(vel);
  }
  return tr;
}

TEST(Obstacles, StaticAgentBesideThePath) {
  const Rollout ego = straight_ego(0, 0, 0, 10.0);  // centre x = 10 t, half length 2, half width 1
  std::vector<BoxTrack> tracks;
  tracks.push_back(linear_track(OrientedBox{{100, 50}, 0, 1, 1}, {0, 0}, 41));  // far away
  tracks.push_back(linear_track(OrientedBox{{20, 3}, 0, 0.5, 0.5}, {0, 0}, 41));
  const ObstacleField field(std::move(tracks), 100000);
  const ClearanceResult r = field.clearance(ego);
  EXPECT_DOUBLE_EQ(r.min_distance_m, 1.5);
  EXPECT_EQ(r.track, 1);
  EXPECT_EQ(r.t_us, 1800000);  // first dense time with overlapping x-ranges: 10 t + 2 >= 19.5
  EXPECT_FALSE(r.first_contact_us.has_value());
  // Masked out: only the far agent remains.
  const std::vector<char> mask{1, 0};
  const ClearanceResult m = field.clearance(ego, &mask);
  EXPECT_EQ(m.track, 0);
  EXPECT_GT(m.min_distance_m, 40.0);
}

TEST(Obstacles, RejectsMismatchedGrid) {
  const ObstacleField field({linear_track(OrientedBox{{0, 0}, 0, 1, 1}, {0, 0}, 3, 50000)}, 50000);
  EXPECT_THROW(field.clearance(straight_ego(0, 0, 0, 1)), GeometryError);
}

TEST(Obstacles, PedestrianCrossingBetweenDenseStatesIsCaught) {
  // Ego at 10 m/s along x; a 0.5 m pedestrian-size box crosses at 30 m/s (3 m per 0.1 s, more than the
  // 2 m + 0.5 m it would need to overlap at a dense state).
  const Rollout ego = straight_ego(0, 0, 0, 10.0);
  // At t = 1.05 s the pedestrian is at y = 0 and x = 11.5 (ego centre at 10.5, front at 12.5).
  const OrientedBox ped{{11.5, -31.5}, std::numbers::pi / 2, 0.25, 0.25};
  const ObstacleField field({linear_track(ped, {0, 30}, 41)}, 100000);
  const ClearanceResult r = field.clearance(ego);
  EXPECT_GT(r.min_distance_m, 0.0);  // no dense state overlaps...
  ASSERT_TRUE(r.first_contact_us.has_value());  // ...but the sweep finds the contact
  // Contact starts when the pedestrian's far edge reaches y = -1: -31.5 + 0.25 + 30 t = -1 -> t = 1.0083 s.
  EXPECT_EQ(*r.first_contact_us, 1009000);
  EXPECT_EQ(r.contact_track, 0);
}

// Motion between dense states, as documented: centre linearly, yaw along the shortest arc.
OrientedBox lerp(const OrientedBox& a, const OrientedBox& b, double f) {
  OrientedBox r = a;
  r.center = (1.0 - f) * a.center + f * b.center;
  r.yaw_rad = wrap_angle(a.yaw_rad + f * wrap_angle(b.yaw_rad - a.yaw_rad));
  return r;
}

// Brute-force reference: interpolate the dense states every 1 ms and test the boxes for overlap.
std::optional<std::int64_t> brute_contact(const Rollout& ego, const BoxTrack& tr) {
  const std::size_t n = std::min(ego.states.size(), tr.boxes.size());
  if (n > 0 && overlaps(ego.states[0].box, tr.boxes[0])) return 0;
  for (std::size_t k = 0; k + 1 < n; ++k)
    for (std::int64_t t = 1000; t <= ego.substep_us; t += 1000) {
      const double f = static_cast<double>(t) / ego.substep_us;
      if (overlaps(lerp(ego.states[k].box, ego.states[k + 1].box, f),
                   lerp(tr.boxes[k], tr.boxes[k + 1], f)))
        return ego.states[k].t_us + t;
    }
  return std::nullopt;
}

// Property: the sweep misses no collision of fast crossing agents that the 1 ms brute force sees, reports
// no later time, and a reported contact is real up to the motion within one 1 ms leaf.
TEST(ObstaclesProperty, SweepMissesNoFastCrossing) {
  test::Rng rng(0x5eed0201);
  int brute_hits = 0, between_dense = 0;
  for (int c = 0; c < 400; ++c) {
    const double yaw = rng.uniform(-0.4, 0.4);
    const Rollout ego = straight_ego(0, 0, yaw, rng.uniform(0, 15));
    const double tc = rng.uniform(0.2, 3.8);  // time the pedestrian crosses the ego's path
    const double speed = rng.uniform(20, 35);
    const double dir = rng.uniform(0.8, 2.3) * (rng.bits() % 2 ? 1 : -1);
    const double size = rng.uniform(0.2, 0.6);
    const Eigen::Vector2d vel = speed * Eigen::Vector2d(std::cos(dir), std::sin(dir));
    const Eigen::Vector2d cross_at = ego.states[0].box.center +
                                     rng.uniform(-3, 3) * Eigen::Vector2d(1, 0) +
                                     (tc * ego.states.back().speed_mps) * Eigen::Vector2d(std::cos(yaw), std::sin(yaw)) +
                                     Eigen::Vector2d(0, rng.uniform(-1.5, 1.5));
    const OrientedBox ped{cross_at - tc * vel, rng.uniform(-3, 3), size, size};
    const BoxTrack tr = linear_track(ped, vel, 41);
    const ObstacleField field({tr}, 100000);
    const ClearanceResult r = field.clearance(ego);
    const auto brute = brute_contact(ego, tr);
    SCOPED_TRACE("case " + std::to_string(c) + ": ego yaw " + repr(yaw) + " speed " + repr(ego.states[0].speed_mps) +
                 ", ped " + repr(ped) + " vel " + repr(vel));
    if (brute) {
      ++brute_hits;
      if (r.min_distance_m > 0.0) ++between_dense;
      ASSERT_TRUE(r.first_contact_us.has_value());
      EXPECT_LE(*r.first_contact_us, *brute);
    }
    if (r.first_contact_us) {
      const std::int64_t t = *r.first_contact_us;
      const std::size_t k = static_cast<std::size_t>(std::max<std::int64_t>(0, (t - 1) / 100000));
      const double f = static_cast<double>(t - ego.states[k].t_us) / 100000.0;
      const double d = distance(lerp(ego.states[k].box, ego.states[k + 1].box, f),
                                lerp(tr.boxes[k], tr.boxes[k + 1], f));
      EXPECT_LE(d, (speed + 15.0) * 1e-3 + 1e-9);
    }
  }
  EXPECT_GT(brute_hits, 100);
  EXPECT_GT(between_dense, 20);  // collisions the dense states alone would miss
}

// Property: the clearance is the exact minimum over all tracks and dense states (brute force), and the
// closest track / time are the first ones in (track, time) order.
TEST(ObstaclesProperty, ClearanceEqualsBruteForceMinimum) {
  test::Rng rng(0x5eed0202);
  for (int c = 0; c < 200; ++c) {
    const Rollout ego = straight_ego(rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-3, 3), rng.uniform(0, 12));
    std::vector<BoxTrack> tracks;
    const int m = 1 + static_cast<int>(rng.bits() % 30);
    for (int i = 0; i < m; ++i)
      tracks.push_back(linear_track(test::random_box(rng, 40, 2.5), {rng.uniform(-10, 10), rng.uniform(-10, 10)},
                                    30 + static_cast<int>(rng.bits() % 15)));
    std::vector<char> mask(tracks.size());
    for (auto& x : mask) x = rng.bits() % 4 != 0;
    double best = std::numeric_limits<double>::infinity();
    int bt = -1;
    std::int64_t btime = 0;
    for (std::size_t i = 0; i < tracks.size(); ++i) {
      if (!mask[i]) continue;
      for (std::size_t k = 0; k < std::min(ego.states.size(), tracks[i].boxes.size()); ++k) {
        const double d = distance(ego.states[k].box, tracks[i].boxes[k]);
        if (d < best) best = d, bt = static_cast<int>(i), btime = ego.states[k].t_us;
      }
    }
    const ObstacleField field(tracks, 100000);
    const ClearanceResult r = field.clearance(ego, &mask);
    SCOPED_TRACE("case " + std::to_string(c));
    EXPECT_EQ(r.min_distance_m, best);
    EXPECT_EQ(r.track, bt);
    if (bt >= 0) EXPECT_EQ(r.t_us, btime);
    // Invariance under a common rigid motion.
    const Eigen::Rotation2Dd R(0.7);
    const Eigen::Vector2d T(123.4, -56.7);
    auto move = [&](OrientedBox b) {
      b.center = R * b.center + T;
      b.yaw_rad = wrap_angle(b.yaw_rad + 0.7);
      return b;
    };
    Rollout ego2 = ego;
    for (auto& s : ego2.states) s.box = move(s.box);
    auto tracks2 = tracks;
    for (auto& tr : tracks2)
      for (auto& b : tr.boxes) b = move(b);
    const ClearanceResult r2 = ObstacleField(tracks2, 100000).clearance(ego2, &mask);
    if (bt >= 0) EXPECT_NEAR(r2.min_distance_m, r.min_distance_m, 1e-9);
    else EXPECT_EQ(r2.min_distance_m, std::numeric_limits<double>::infinity());
  }
}

TEST(Ttc, HeadOnKnownValue) {
  const OrientedBox ego{{0, 0}, 0, 2, 1}, other{{30, 0.5}, 0, 2, 1};
  const auto ttc = time_to_collision(ego, {10, 0}, other, {0, 0}, 4.0, 0.1);
  ASSERT_TRUE(ttc.has_value());
  EXPECT_NEAR(*ttc, 2.6, 1e-9);  // gap 26 m closed at 10 m/s
  EXPECT_FALSE(time_to_collision(ego, {10, 0}, other, {0, 0}, 2.5, 0.1).has_value());  // beyond the horizon
  EXPECT_EQ(time_to_collision(ego, {0, 0}, OrientedBox{{1, 0}, 0, 2, 1}, {0, 0}, 4.0, 0.1), 0.0);
  EXPECT_THROW(time_to_collision(ego, {0, 0}, other, {0, 0}, 4.0, 0.0), GeometryError);
}

// Brute-force definition of TTC: translate in steps of step_s and test for overlap.
std::optional<double> brute_ttc(const OrientedBox& a, const Eigen::Vector2d& va, const OrientedBox& b,
                                const Eigen::Vector2d& vb, double horizon_s, double step_s) {
  for (long long k = 0; static_cast<double>(k) * step_s <= horizon_s + 1e-9; ++k) {
    const double t = static_cast<double>(k) * step_s;
    OrientedBox x = a, y = b;
    x.center += va * t;
    y.center += vb * t;
    if (overlaps(x, y)) return t;
  }
  return std::nullopt;
}

// Property: TTC equals the brute-force stepping definition, and is infinite for objects moving apart (the
// relative velocity has a positive component along an axis that separates them).
TEST(TtcProperty, MatchesSteppingAndInfiniteWhenMovingApart) {
  test::Rng rng(0x5eed0203);
  int finite = 0, apart = 0;
  for (int c = 0; c < 1000; ++c) {
    const OrientedBox a = test::random_box(rng, 15, 2.5), b = test::random_box(rng, 15, 2.5);
    const Eigen::Vector2d va(rng.uniform(-15, 15), rng.uniform(-15, 15)), vb(rng.uniform(-15, 15), rng.uniform(-15, 15));
    SCOPED_TRACE("a = " + repr(a) + " va = " + repr(va) + ", b = " + repr(b) + " vb = " + repr(vb));
    const auto ttc = time_to_collision(a, va, b, vb, 4.0, 0.1);
    const auto brute = brute_ttc(a, va, b, vb, 4.0, 0.1);
    ASSERT_EQ(ttc.has_value(), brute.has_value());
    if (ttc) {
      ++finite;
      EXPECT_EQ(*ttc, *brute);
    }
    if (overlaps(a, b)) continue;
    // Separating axis n (from a towards b): moving b away along n never closes the gap.
    for (const Eigen::Vector2d& n0 : {a.axis_x(), a.axis_y(), b.axis_x(), b.axis_y()}) {
      auto proj = [&](const OrientedBox& x, const Eigen::Vector2d& n) {
        double lo = 1e300, hi = -1e300;
        for (const auto& p : x.corners()) lo = std::min(lo, p.dot(n)), hi = std::max(hi, p.dot(n));
        return std::pair{lo, hi};
      };
      Eigen::Vector2d n = n0;
      if ((b.center - a.center).dot(n) < 0) n = -n;
      if (proj(b, n).first <= proj(a, n).second) continue;
      const Eigen::Vector2d tangent(-n.y(), n.x());
      const Eigen::Vector2d rel = rng.uniform(0.01, 20) * n + rng.uniform(-30, 30) * tangent;
      EXPECT_FALSE(time_to_collision(a, va, b, va + rel, 10.0, 0.05).has_value());
      ++apart;
      break;
    }
  }
  EXPECT_GT(finite, 100);
  EXPECT_GT(apart, 500);
}

}  // namespace
}  // namespace cf::geometry
