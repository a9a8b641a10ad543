#include "cf/geometry/obstacles.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "cf/geometry/error.hpp"
#include "interval.hpp"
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
  for (std::size_t k = 0; k < ego.states.size(); ++k)  // no dense state overlaps...
    EXPECT_FALSE(overlaps(ego.states[k].box, field.track(0).boxes[k]));
  EXPECT_EQ(r.min_distance_m, 0.0);             // ...but the minimum in continuous time is 0
  ASSERT_TRUE(r.first_contact_us.has_value());  // ...and the sweep finds the contact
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
      bool dense_hit = false;
      for (std::size_t k = 0; k < ego.states.size(); ++k) dense_hit = dense_hit || overlaps(ego.states[k].box, tr.boxes[k]);
      if (!dense_hit) ++between_dense;
      EXPECT_EQ(r.min_distance_m, 0.0);  // the continuous minimum sees the overlap too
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

// A turning (or, one time in three, straight: then an agent that does not turn is a pure translation, whose
// minimum is the exact hull distance) ego: reference poses on an arc (yaw rate w), rolled out on the dense grid.
Rollout turning_ego(test::Rng& rng) {
  const double x0 = rng.uniform(-5, 5), y0 = rng.uniform(-5, 5), yaw0 = rng.uniform(-3, 3);
  const double v = rng.uniform(0, 12), w = rng.bits() % 3 == 0 ? 0.0 : rng.uniform(-0.8, 0.8);  // some straight
  std::vector<std::int64_t> t;
  std::vector<Pose2> p;
  std::vector<double> sp;
  Eigen::Vector2d pos(x0, y0);
  double yaw = yaw0;
  for (int k = 0; k <= 8; ++k) {
    t.push_back(k * 500000);
    p.push_back(Pose2{pos, wrap_angle(yaw)});
    sp.push_back(v);
    pos += 0.5 * v * Eigen::Vector2d(std::cos(yaw + 0.25 * w), std::sin(yaw + 0.25 * w));
    yaw += 0.5 * w;
  }
  return rollout_footprint(t, p, sp, 4.0, 2.0, rng.uniform(-1, 1));
}

// A track moving at constant velocity and yaw rate.
BoxTrack turning_track(test::Rng& rng, int n) {
  BoxTrack tr;
  OrientedBox b = test::random_box(rng, 40, 2.5);
  const Eigen::Vector2d vel(rng.uniform(-10, 10), rng.uniform(-10, 10));
  const double w = rng.bits() % 2 ? rng.uniform(-1.5, 1.5) : 0.0;
  for (int k = 0; k < n; ++k) {
    tr.boxes.push_back(b);
    tr.velocity_mps.push_back(vel);
    b.center += 0.1 * vel;
    b.yaw_rad = wrap_angle(b.yaw_rad + 0.1 * w);
  }
  return tr;
}

// Property: the hull bound and the dual hull bound of a sub-interval (interval.hpp) never exceed the distance
// at any f in it (sampled every 1/2000 of the sub-interval, both boxes turning, the agent or the ego changing
// size), and with neither box turning each is the exact minimum (the closed-form translation minimum); their
// axis forms never exceed them.
TEST(ObstaclesProperty, IntervalHullBoundIsALowerBound) {
  test::Rng rng(0x5eed0207);
  int tight = 0, axis_tight = 0, ceiling_tight = 0;
  for (int c = 0; c < 3000; ++c) {
    const bool turn = c % 4 != 0;
    const double ye = rng.uniform(-3.1, 3.1), ya = rng.uniform(-3.1, 3.1);
    const OrientedBox e0{{rng.uniform(-6, 6), rng.uniform(-6, 6)}, ye, rng.uniform(0.5, 3), rng.uniform(0.3, 1.2)};
    OrientedBox e1 = e0;
    e1.center += Eigen::Vector2d(rng.uniform(-3, 3), rng.uniform(-3, 3));
    e1.yaw_rad = turn ? wrap_angle(ye + rng.uniform(-0.6, 0.6)) : ye;
    const OrientedBox a0{{rng.uniform(-6, 6), rng.uniform(-6, 6)}, ya, rng.uniform(0.2, 3), rng.uniform(0.2, 1.2)};
    OrientedBox a1 = a0;
    a1.center += Eigen::Vector2d(rng.uniform(-3, 3), rng.uniform(-3, 3));
    a1.yaw_rad = turn ? wrap_angle(ya + rng.uniform(-0.6, 0.6)) : ya;
    if (turn && c % 3 == 0) a1.half_length_m += rng.uniform(-0.2, 0.2);
    if (turn && c % 5 == 0) e1.half_width_m += rng.uniform(-0.2, 0.2);
    const detail::IntervalPair p(e0, e1, a0, a1);
    const double f0 = turn ? rng.uniform(0, 0.9) : 0.0;
    const double h = turn ? rng.uniform(0.001, 1.0 - f0) : 1.0;
    detail::RelativeState r0, r1;
    p.at(f0, &r0);
    p.at(f0 + h, &r1);
    const double bound = p.hull_bound(h, r0, r1), dual = p.dual_hull_bound(h, r0, r1);
    double sampled = std::numeric_limits<double>::infinity();
    for (int j = 0; j <= 2000; ++j) sampled = std::min(sampled, p.at(f0 + h * j / 2000.0));
    SCOPED_TRACE("case " + std::to_string(c) + ": " + repr(e0) + " " + repr(e1) + " " + repr(a0) + " " + repr(a1) +
                 " f0 " + repr(f0) + " h " + repr(h));
    EXPECT_LE(bound, sampled + 1e-9);
    EXPECT_LE(dual, sampled + 1e-9);
    // The axis forms never exceed the hull forms (so they drop no node the hull bounds would keep).
    EXPECT_LE(p.axis_bound(h, r0, r1), bound + 1e-12);
    EXPECT_LE(p.dual_axis_bound(h, r0, r1), dual + 1e-12);
    axis_tight += p.axis_bound(h, r0, r1) > bound - 1e-9 && bound > 0.0 ? 1 : 0;
    // The ceilings never fall below the hull forms (so a ceiling below a limit shows the bound is below it), and
    // equal them where a hull vertex is the feature nearest the rectangle.
    const double ceil = p.hull_bound_ceiling(h, r0, r1), dual_ceil = p.dual_hull_bound_ceiling(h, r0, r1);
    EXPECT_GE(ceil, bound - 1e-12);
    EXPECT_GE(dual_ceil, dual - 1e-12);
    ceiling_tight += std::isfinite(bound) && ceil < bound + 1e-9 ? 1 : 0;
    if (!turn) {
      ASSERT_TRUE(p.is_translation());
      EXPECT_NEAR(bound, p.translation_min(), 1e-9);
      EXPECT_NEAR(dual, p.translation_min(), 1e-9);
      ++tight;
    }
  }
  EXPECT_GT(tight, 500);
  EXPECT_GT(axis_tight, 100);  // and often equal to them (the closest feature faces a rectangle side)
  EXPECT_GT(ceiling_tight, 300);
}

// Property: for a pair of boxes that only translate, translation_axis_gap (the min_between_states pre-test that
// skips translation_min) never exceeds the distance at any f (sampled every 1/4000) nor translation_min, and it is
// tight where the boxes pass side by side (parallel, apart across their common axis: the gap across it is the
// distance once their centres pass each other).
TEST(ObstaclesProperty, TranslationAxisGapIsBelowTheTranslationMinimum) {
  test::Rng rng(0x5eed0914);
  int side_by_side = 0, positive = 0;
  for (int c = 0; c < 2000; ++c) {
    const bool parallel = c % 3 == 0;
    const double ye = rng.uniform(-3.1, 3.1), ya = parallel ? ye : rng.uniform(-3.1, 3.1);
    const OrientedBox e0{{rng.uniform(-8, 8), rng.uniform(-8, 8)}, ye, rng.uniform(0.5, 3), rng.uniform(0.3, 1.2)};
    OrientedBox a0{{rng.uniform(-8, 8), rng.uniform(-8, 8)}, ya, rng.uniform(0.2, 3), rng.uniform(0.2, 1.2)};
    OrientedBox e1 = e0, a1 = a0;
    e1.center += Eigen::Vector2d(rng.uniform(-4, 4), rng.uniform(-4, 4));
    a1.center += Eigen::Vector2d(rng.uniform(-4, 4), rng.uniform(-4, 4));
    if (parallel) {  // both along the common heading, the agent a lane to the side: a pass side by side
      const Eigen::Vector2d ax = e0.axis_x(), ay = e0.axis_y();
      const double lateral = rng.uniform(-6, 6);
      a0.center = e0.center + rng.uniform(-10, 10) * ax + lateral * ay;
      e1.center = e0.center + rng.uniform(0, 4) * ax;
      a1.center = a0.center + rng.uniform(0, 4) * ax;
      if (c % 2 == 0) std::swap(a0.center, a1.center);  // an oncoming agent
    }
    const detail::IntervalPair p(e0, e1, a0, a1);
    ASSERT_TRUE(p.is_translation());
    const double gap = detail::IntervalPair::translation_axis_gap(detail::BoxFrame(e0), e1.center, detail::BoxFrame(a0),
                                                                   a1.center);
    double sampled = std::numeric_limits<double>::infinity();
    for (int j = 0; j <= 4000; ++j) sampled = std::min(sampled, p.at(j / 4000.0));
    SCOPED_TRACE("case " + std::to_string(c) + ": " + repr(e0) + " " + repr(e1) + " " + repr(a0) + " " + repr(a1));
    const double m = p.translation_min();
    EXPECT_LE(gap, m + 1e-9);
    EXPECT_LE(gap, sampled + 1e-9);
    positive += gap > 0.0 ? 1 : 0;
    if (parallel) {
      // Apart across the lane, and the centres pass each other along it: then the gap across is the minimum.
      const double across = std::abs((a0.center - e0.center).dot(e0.axis_y())) - e0.half_width_m - a0.half_width_m;
      const double along0 = (a0.center - e0.center).dot(e0.axis_x()), along1 = (a1.center - e1.center).dot(e0.axis_x());
      if (across > 0.0 && along0 * along1 < 0.0) {
        EXPECT_NEAR(gap, m, 1e-9);
        ++side_by_side;
      }
    }
  }
  EXPECT_GT(positive, 500);
  EXPECT_GT(side_by_side, 50);
}

// The case the dual bound is for: an agent corner facing the edge of a turning ego. The ego (4 m x 2 m) turns
// from -0.2 to 0.2 rad about its centre; the agent's lowest corner is 0.3 m above the middle of its left edge.
// The hull of the two end footprints then reaches 0.08 m beyond that corner (its chord between the edge ends
// cuts across), so hull_bound is below the minimum by about the chord gap, first order in the sub-interval
// width h; the dual bound (the corner's path in the ego frame is an arc) falls short only by O(h^2).
TEST(ObstaclesProperty, DualHullBoundIsSecondOrderForAnAgentCornerFacingATurningEgoEdge) {
  const OrientedBox e0{{0, 0}, -0.2, 2.0, 1.0}, e1{{0, 0}, 0.2, 2.0, 1.0};
  const OrientedBox a{{0.0, 1.3 + std::sqrt(2.0)}, 0.7853981633974483, 1.0, 1.0};
  const detail::IntervalPair p(e0, e1, a, a);
  double prev_dual_gap = 0.0, prev_hull_gap = 0.0;
  for (const double h : {0.2, 0.1, 0.05, 0.025}) {
    const double f0 = 0.5 - 0.5 * h;
    detail::RelativeState r0, r1;
    p.at(f0, &r0);
    p.at(f0 + h, &r1);
    double sampled = std::numeric_limits<double>::infinity();  // the minimum over the sub-interval
    for (int j = 0; j <= 4000; ++j) sampled = std::min(sampled, p.at(f0 + h * j / 4000.0));
    const double dual_gap = sampled - p.dual_hull_bound(h, r0, r1), hull_gap = sampled - p.hull_bound(h, r0, r1);
    SCOPED_TRACE("h " + repr(h) + " dual gap " + repr(dual_gap) + " hull gap " + repr(hull_gap));
    EXPECT_GE(dual_gap, 0.0);
    EXPECT_GE(hull_gap, 0.0);
    EXPECT_LT(dual_gap, 0.2 * hull_gap);
    if (prev_dual_gap > 0.0) {
      EXPECT_LT(dual_gap, 0.3 * prev_dual_gap);  // about 1/4 per halving of h
      EXPECT_GT(hull_gap, 0.4 * prev_hull_gap);  // about 1/2 per halving
    }
    prev_dual_gap = dual_gap;
    prev_hull_gap = hull_gap;
  }
}

// Property: the clearance is the minimum in continuous time (both boxes moving by interpolate_box between the
// dense states) to tolerance::kContinuousMin_m (1 um): never above a brute force sampled every 0.25 ms by more than that, never below the
// true minimum (the sampled minimum minus the motion within half a sample); never above the dense minimum.
TEST(ObstaclesProperty, ClearanceEqualsContinuousBruteForceMinimum) {
  test::Rng rng(0x5eed0202);
  int between = 0;
  for (int c = 0; c < 80; ++c) {
    const Rollout ego = turning_ego(rng);
    std::vector<BoxTrack> tracks;
    const int m = 1 + static_cast<int>(rng.bits() % 10);
    for (int i = 0; i < m; ++i) tracks.push_back(turning_track(rng, 30 + static_cast<int>(rng.bits() % 15)));
    std::vector<char> mask(tracks.size());
    for (auto& x : mask) x = rng.bits() % 4 != 0;
    double dense = std::numeric_limits<double>::infinity(), brute = dense, slack = 0.0;
    constexpr int kSub = 400;  // 0.25 ms
    for (std::size_t i = 0; i < tracks.size(); ++i) {
      if (!mask[i]) continue;
      const std::size_t n = std::min(ego.states.size(), tracks[i].boxes.size());
      for (std::size_t k = 0; k < n; ++k) dense = std::min(dense, distance(ego.states[k].box, tracks[i].boxes[k]));
      for (std::size_t k = 0; k + 1 < n; ++k) {
        const auto &e0 = ego.states[k].box, &e1 = ego.states[k + 1].box, &a0 = tracks[i].boxes[k], &a1 = tracks[i].boxes[k + 1];
        const double lip = ((e1.center - e0.center) - (a1.center - a0.center)).norm() +
                           std::hypot(e0.half_length_m, e0.half_width_m) * std::abs(wrap_angle(e1.yaw_rad - e0.yaw_rad)) +
                           std::hypot(a0.half_length_m, a0.half_width_m) * std::abs(wrap_angle(a1.yaw_rad - a0.yaw_rad));
        for (int j = 0; j <= kSub; ++j) {
          const double f = static_cast<double>(j) / kSub;
          const double d = distance(interpolate_box(e0, e1, f), interpolate_box(a0, a1, f));
          if (d < brute) brute = d, slack = 0.5 * lip / kSub;
        }
      }
    }
    const ObstacleField field(tracks, 100000);
    const ClearanceResult r = field.clearance(ego, &mask);
    SCOPED_TRACE("case " + std::to_string(c));
    if (!std::isfinite(dense)) {
      EXPECT_EQ(r.min_distance_m, dense);
      continue;
    }
    EXPECT_LE(r.min_distance_m, dense);
    EXPECT_LE(r.min_distance_m, brute + tolerance::kContinuousMin_m + 1e-12);
    EXPECT_GE(r.min_distance_m, brute - slack - 1e-9);
    if (r.min_distance_m < dense - 1e-3) ++between;
    // Invariance under a common rigid motion (UTM-like offset).
    const Eigen::Rotation2Dd R(0.7);
    const Eigen::Vector2d T(5.0e5, 4.3e6);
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
    EXPECT_NEAR(r2.min_distance_m, r.min_distance_m, 1e-6);
  }
  EXPECT_GT(between, 10);  // minima the dense states alone read more than 1 mm high
}

// Property: first_prefix_below agrees with the continuous clearance of the prefixes.
TEST(ObstaclesProperty, FirstPrefixBelowMatchesPrefixClearance) {
  test::Rng rng(0x5eed0203);
  for (int c = 0; c < 60; ++c) {
    const Rollout ego = turning_ego(rng);
    std::vector<BoxTrack> tracks;
    for (int i = 0; i < 6; ++i) tracks.push_back(turning_track(rng, 41));
    const ObstacleField field(tracks, 100000);
    const double thr = rng.uniform(0.2, 6.0);
    const std::size_t n = field.first_prefix_below(ego, thr);
    SCOPED_TRACE("case " + std::to_string(c) + " threshold " + repr(thr));
    auto prefix_min = [&](std::size_t len) {
      Rollout p = ego;
      p.states.resize(len);
      return field.clearance(p).min_distance_m;
    };
    if (n == 0) {
      EXPECT_GE(prefix_min(ego.states.size()), thr - tolerance::kContinuousMin_m);
    } else {
      EXPECT_LT(prefix_min(n), thr + tolerance::kContinuousMin_m);
      if (n > 1) EXPECT_GE(prefix_min(n - 1), thr - tolerance::kContinuousMin_m);
    }
  }
}

// Property: distance_below (the dense minimum's and first_prefix_below's test) is the exact distance, bit for bit,
// wherever that is below the limit, and at least the limit elsewhere (its separating-axis gap is a lower bound),
// also at UTM-size coordinates and for limits right at the distance.
TEST(ObstaclesProperty, DistanceBelowIsTheDistanceWhereItIsBelowTheLimit) {
  test::Rng rng(0x5eed0204);
  int exact = 0, skipped = 0;
  for (int c = 0; c < 4000; ++c) {
    OrientedBox a = test::random_box(rng, 12.0, 3.0), b = test::random_box(rng, 12.0, 3.0);
    if (c % 2 == 1) {  // far from the origin
      const Eigen::Vector2d o(rng.uniform(-6e5, 6e5), rng.uniform(-6e6, 6e6));
      a.center += o;
      b.center += o;
    }
    const detail::BoxFrame fa(a), fb(b);
    const double d = detail::distance(fa, fb);
    const int kind = c % 4;
    const double limit = kind == 0 ? d : kind == 1 ? std::nextafter(d, 0.0) : d * rng.uniform(0.0, 2.0);
    SCOPED_TRACE("a = " + repr(a) + ", b = " + repr(b) + ", limit " + repr(limit));
    const double v = detail::distance_below(fa, fb, limit);
    if (d < limit) {
      EXPECT_EQ(v, d);
      ++exact;
    } else {
      EXPECT_GE(v, limit);
      EXPECT_LE(v, d + 1e-9);  // a lower bound of the distance (or the distance itself)
      skipped += v != d;
    }
    EXPECT_EQ(detail::distance_below(fa, fb, std::numeric_limits<double>::infinity()), d);
  }
  EXPECT_GT(exact, 500);
  EXPECT_GT(skipped, 500);  // the corner scans are skipped
}

// Property: the dense minimum (dense_clearance, the first part of clearance(); it visits the state with the
// smallest centre bound first and skips corner scans by distance_below) equals the plain scan over every track
// and counted state in (track, state) order, bit for bit: value, track and time, ties included (standing egos
// and agents, duplicated tracks: equal distances at many states and on several tracks).
TEST(ObstaclesProperty, DenseClearanceEqualsThePlainScanTiesIncluded) {
  test::Rng rng(0x5eed0205);
  int ties = 0;
  for (int c = 0; c < 300; ++c) {
    Rollout ego = turning_ego(rng);
    const bool standing = c % 3 == 0;
    if (standing)
      for (auto& st : ego.states) st.box = ego.states.front().box;
    std::vector<BoxTrack> tracks;
    const int m = 1 + static_cast<int>(rng.bits() % 6);
    for (int i = 0; i < m; ++i) {
      BoxTrack tr = turning_track(rng, 30 + static_cast<int>(rng.bits() % 15));
      tr.boxes.front().center = ego.states.front().box.center + Eigen::Vector2d(rng.uniform(-12, 12), rng.uniform(-12, 12));
      if (standing || rng.bits() % 3 == 0)
        for (auto& b : tr.boxes) b = tr.boxes.front();
      tracks.push_back(tr);
      if (rng.bits() % 4 == 0) tracks.push_back(tr);  // a duplicate: the lower index wins
    }
    const ObstacleField field(tracks, 100000);
    std::vector<char> counted(ego.states.size(), 1);
    const bool use_counted = c % 2 == 1;
    if (use_counted)
      for (auto& x : counted) x = rng.bits() % 4 != 0;
    std::vector<char> mask(tracks.size(), 1);
    if (c % 5 == 0) mask[rng.bits() % mask.size()] = 0;
    const ClearanceResult got = field.dense_clearance(ego, &mask, use_counted ? &counted : nullptr);
    double best = std::numeric_limits<double>::infinity();
    int track = -1, at_best = 0;
    std::int64_t t_us = 0;
    for (std::size_t i = 0; i < tracks.size(); ++i) {
      if (!mask[i]) continue;
      for (std::size_t k = 0; k < std::min(ego.states.size(), tracks[i].boxes.size()); ++k) {
        if (!counted[k]) continue;
        const double d = distance(ego.states[k].box, tracks[i].boxes[k]);
        if (d == best) ++at_best;
        if (d < best) best = d, track = static_cast<int>(i), t_us = ego.states[k].t_us, at_best = 1;
      }
    }
    SCOPED_TRACE("case " + std::to_string(c));
    ASSERT_EQ(got.min_distance_m, best);
    ASSERT_EQ(got.track, track);
    if (track >= 0) ASSERT_EQ(got.t_us, t_us);
    ties += at_best > 1;
  }
  EXPECT_GT(ties, 60);  // the tie rule is exercised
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
