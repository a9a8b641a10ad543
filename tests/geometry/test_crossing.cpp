#include "cf/geometry/crossing.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <numbers>
#include <optional>

#include "cf/geometry/polygon.hpp"
#include "internal.hpp"  // geometry/src: the sweep primitives, for the reference
#include "property.hpp"
#include "sweep.hpp"

namespace cf::geometry {
namespace {

// Ego heading +y from y = 0 at constant speed (reference point = box centre).
Rollout northbound(double speed_mps, double len = 4.0, double wid = 2.0, double x = 0.0) {
  return rollout_footprint({0, 4000000}, {Pose2{{x, 0}, std::numbers::pi / 2}, Pose2{{x, 4 * speed_mps}, std::numbers::pi / 2}},
                           {speed_mps, speed_mps}, len, wid, 0.0);
}

/// polyline_contact's minimum distance and first state within w equal the per-state brute force over the line.
void expect_distances_match_brute_force(const PolylineContact& pc, const Rollout& r, const Polyline2& line, double w) {
  double min_d = std::numeric_limits<double>::infinity();
  std::optional<std::int64_t> first_within;
  for (const auto& s : r.states) {
    const double d = distance(s.box, line);
    min_d = std::min(min_d, d);
    if (!first_within && d <= w) first_within = s.t_us;
  }
  ASSERT_EQ(pc.min_distance_m, min_d);
  ASSERT_EQ(pc.first_within_us, first_within);
}

TEST(Crossing, FirstContactBetweenDenseStates) {
  const Polyline2 stop_line{{-10, 5}, {10, 5}};
  // Front at 2 + 7 t reaches y = 5 at t = 3/7 s = 428.57 ms: first 1 ms grid time is 429 ms.
  const PolylineContact c = polyline_contact(northbound(7.0), stop_line);
  ASSERT_TRUE(c.first_contact_us.has_value());
  EXPECT_EQ(*c.first_contact_us, 429000);
  EXPECT_EQ(c.min_distance_m, 0.0);
  EXPECT_FALSE(c.start_left);  // below a line heading +x: right side
  EXPECT_TRUE(c.centre_crossed);
}

TEST(Crossing, ParallelLineNeverTouched) {
  const Polyline2 marking{{2.5, -10}, {2.5, 100}};
  const PolylineContact c = polyline_contact(northbound(5.0), marking);
  EXPECT_FALSE(c.first_contact_us.has_value());
  EXPECT_DOUBLE_EQ(c.min_distance_m, 1.5);
  EXPECT_TRUE(c.start_left);  // the line heads +y and the box centre is at x = 0 < 2.5: left
  EXPECT_FALSE(c.centre_crossed);
}

TEST(Crossing, SideOf) {
  const Polyline2 l{{0, 0}, {10, 0}, {10, 10}};
  EXPECT_DOUBLE_EQ(side_of(l, {5, 2}), 2.0);
  EXPECT_DOUBLE_EQ(side_of(l, {5, -3}), -3.0);
  EXPECT_DOUBLE_EQ(side_of(l, {12, 5}), -2.0);
  EXPECT_GT(side_of(l, {8, 5}), 0.0);
}

// Property: a small fast box (which can pass a line between two dense states) is never missed: compared with
// a 1 ms brute-force reference, the swept contact exists whenever the reference sees one, and is not later.
TEST(CrossingProperty, SweepMissesNoThinLine) {
  test::Rng rng(0x5eed0501);
  int between = 0, hits = 0;
  for (int c = 0; c < 300; ++c) {
    const double speed = rng.uniform(5, 35), size = rng.uniform(0.2, 1.0);
    const Rollout r = northbound(speed, size, size, rng.uniform(-1, 1));
    const double y = rng.uniform(1, 150), a = rng.uniform(-0.8, 0.8);
    const Polyline2 line{{-3, y - 3 * std::tan(a)}, {0.0, y}, {3, y + rng.uniform(-2, 2)}};
    SCOPED_TRACE("case " + std::to_string(c) + " speed " + test::repr(speed) + " size " + test::repr(size) + " y " + test::repr(y));
    const PolylineContact pc = polyline_contact(r, line);
    std::optional<std::int64_t> brute;
    for (std::int64_t t = 0; t <= 4000000 && !brute; t += 1000) {
      const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(t / 100000), r.states.size() - 2);
      const double f = static_cast<double>(t - r.states[k].t_us) / 100000.0;
      OrientedBox b = r.states[k].box;
      b.center = (1 - f) * r.states[k].box.center + f * r.states[k + 1].box.center;
      if (distance(b, line) == 0.0) brute = t;
    }
    if (brute) {
      ++hits;
      if (pc.min_distance_m > 0.0) ++between;
      ASSERT_TRUE(pc.first_contact_us.has_value());
      EXPECT_LE(*pc.first_contact_us, *brute);
      EXPECT_GE(*pc.first_contact_us, *brute - 1000);
    } else {
      EXPECT_FALSE(pc.first_contact_us.has_value() && pc.min_distance_m > speed * 1e-3);
    }
  }
  EXPECT_GT(hits, 50);
  EXPECT_GT(between, 10);
}


// A random curvy rollout: 9 poses over 4 s (speed, heading and lateral drift random), a car-sized footprint,
// dense states every `substep_us`, around `origin`.
Rollout random_rollout(test::Rng& rng, std::int64_t substep_us = 100000, double max_yaw_rate = 0.6,
                       const Eigen::Vector2d& origin = Eigen::Vector2d::Zero()) {
  std::vector<std::int64_t> t;
  std::vector<Pose2> poses;
  std::vector<double> v;
  Eigen::Vector2d p = origin + Eigen::Vector2d(rng.uniform(-20, 20), rng.uniform(-20, 20));
  double yaw = rng.uniform(-3.1, 3.1);
  const double speed = rng.uniform(0.0, 25.0), yaw_rate = rng.uniform(-max_yaw_rate, max_yaw_rate);
  for (int k = 0; k <= 8; ++k) {
    t.push_back(k * 500000);
    poses.push_back(Pose2{p, yaw});
    v.push_back(speed);
    p += 0.5 * speed * Eigen::Vector2d(std::cos(yaw), std::sin(yaw));
    yaw += 0.5 * yaw_rate;
  }
  RolloutOptions ro;
  ro.substep_us = substep_us;
  return rollout_footprint(t, poses, v, rng.uniform(1.0, 6.0), rng.uniform(0.8, 2.6), rng.uniform(-1.5, 1.5), ro);
}

// A random polyline of 1 to 120 points around the rollout's area (some repeated points, some long segments).
Polyline2 random_line(test::Rng& rng, const Eigen::Vector2d& origin = Eigen::Vector2d::Zero()) {
  const int n = 1 + static_cast<int>(rng.uniform(0, 120));
  Polyline2 l;
  Eigen::Vector2d q = origin + Eigen::Vector2d(rng.uniform(-60, 60), rng.uniform(-60, 60));
  double dir = rng.uniform(-3.1, 3.1);
  for (int i = 0; i < n; ++i) {
    l.push_back(q);
    if (rng.uniform(0, 1) < 0.05) continue;  // a repeated point (zero-length segment)
    dir += rng.uniform(-0.4, 0.4);
    q += rng.uniform(0.2, rng.uniform(0, 1) < 0.1 ? 30.0 : 3.0) * Eigen::Vector2d(std::cos(dir), std::sin(dir));
  }
  return l;
}

// The swept first contact without the index and without skipping any interval: every interval whose
// bounding box meets a segment's is refined against those segments (the algorithm before IndexedPolyline).
std::optional<std::int64_t> reference_first_contact(const Rollout& r, const Polyline2& line) {
  const auto& es = r.states;
  const std::size_t nseg = line.size() == 1 ? 1 : line.size() - 1;
  auto seg_b = [&](std::size_t i) -> const Eigen::Vector2d& { return line.size() == 1 ? line[0] : line[i + 1]; };
  if (distance(es[0].box, line) == 0.0) return es[0].t_us;
  for (std::size_t k = 0; k + 1 < es.size(); ++k) {
    const OrientedBox &e0 = es[k].box, &e1 = es[k + 1].box;
    detail::Aabb ia;
    ia.add_disk(e0.center, detail::half_diagonal(e0));
    ia.add_disk(e1.center, detail::half_diagonal(e1));
    std::vector<std::size_t> near;
    for (std::size_t i = 0; i < nseg; ++i) {
      detail::Aabb sb;
      sb.add(line[i]);
      sb.add(seg_b(i));
      if (ia.overlaps(sb)) near.push_back(i);
    }
    if (near.empty()) continue;
    auto may_hit = [&](double f0, double f1) {
      const auto h = detail::swept_hull(detail::lerp_box(e0, e1, f0), detail::lerp_box(e0, e1, f1));
      for (const std::size_t i : near)
        if (detail::may_intersect(h, line[i], seg_b(i))) return true;
      return false;
    };
    if (auto t = detail::refine_contact(es[k].t_us, es[k + 1].t_us, may_hit)) return t;
  }
  return std::nullopt;
}

// Property: the indexed swept contact equals the reference on short and long dense steps, fast turns and
// map-scale coordinates (UTM-like offsets), where the interval skip and its yaw / sagitta terms matter.
TEST(CrossingProperty, IntervalSkipNeverChangesTheFirstContact) {
  test::Rng rng(0x5eed0503);
  int contacts = 0;
  for (int c = 0; c < 1200; ++c) {
    const std::int64_t substeps[] = {1000, 10000, 100000, 500000};
    const std::int64_t sub = substeps[c % 4];
    const Eigen::Vector2d origin = (c % 3 == 0) ? Eigen::Vector2d(rng.uniform(3e5, 7e5), rng.uniform(4e6, 6e6))
                                                : Eigen::Vector2d::Zero();
    const Rollout r = random_rollout(rng, sub, c % 2 ? 3.0 : 0.6, origin);
    const Polyline2 line = random_line(rng, origin);
    SCOPED_TRACE("case " + std::to_string(c) + " substep " + std::to_string(sub));
    const PolylineContact pc = polyline_contact(r, IndexedPolyline(line));
    ASSERT_EQ(pc.first_contact_us, reference_first_contact(r, line));
    double min_d = std::numeric_limits<double>::infinity();
    for (const auto& s : r.states) min_d = std::min(min_d, distance(s.box, line));
    ASSERT_EQ(pc.min_distance_m, min_d);
    contacts += pc.first_contact_us.has_value();
  }
  EXPECT_GT(contacts, 100);
}

// Property: the indexed queries return exactly what the plain definitions give: side_of bit for bit, the
// minimum distance equal to the minimum of distance(state box, line) over the dense states, first_within_us
// the first state within the distance; the swept first contact equals the reference, and is never later
// than a 1 ms brute force and at most one 1 ms leaf earlier.
TEST(CrossingProperty, IndexedPolylineMatchesPlainDefinitions) {
  test::Rng rng(0x5eed0502);
  int contacts = 0, near_misses = 0, within = 0;
  for (int c = 0; c < 400; ++c) {
    const Rollout r = random_rollout(rng);
    const Polyline2 line = random_line(rng);
    const IndexedPolyline ix(line);
    SCOPED_TRACE("case " + std::to_string(c));
    for (int k = 0; k < 20; ++k) {
      const Eigen::Vector2d q(rng.uniform(-80, 80), rng.uniform(-80, 80));
      ASSERT_EQ(ix.side_of(q), side_of(line, q)) << test::repr(q);
    }
    const double w = rng.uniform(0.0, 3.0);
    const PolylineContact pc = polyline_contact(r, ix, w);
    expect_distances_match_brute_force(pc, r, line, w);
    if (::testing::Test::HasFatalFailure()) return;
    const std::optional<std::int64_t> first_within = pc.first_within_us;
    if (first_within) ++within;
    ASSERT_EQ(pc.start_left, side_of(line, r.states.front().box.center) > 0.0);
    ASSERT_EQ(pc.centre_crossed, (side_of(line, r.states.back().box.center) > 0.0) != pc.start_left);
    // The swept contact equals the unindexed refinement of every interval (no interval skipped).
    ASSERT_EQ(pc.first_contact_us, reference_first_contact(r, line));
    // Swept contact against a 1 ms brute force over the interpolated boxes.
    std::optional<std::int64_t> brute;
    double brute_min = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k + 1 < r.states.size() && !brute; ++k) {
      const OrientedBox &a = r.states[k].box, &b = r.states[k + 1].box;
      const std::int64_t t0 = r.states[k].t_us, t1 = r.states[k + 1].t_us;
      for (std::int64_t t = t0 + (k == 0 ? 0 : 1000); t <= t1 && !brute; t += 1000) {
        const double f = static_cast<double>(t - t0) / static_cast<double>(t1 - t0);
        OrientedBox m = a;
        m.center = a.center + f * (b.center - a.center);
        m.yaw_rad = wrap_angle(a.yaw_rad + f * wrap_angle(b.yaw_rad - a.yaw_rad));
        const double d = distance(m, line);
        brute_min = std::min(brute_min, d);
        if (d == 0.0) brute = t;
      }
    }
    if (brute) {
      ++contacts;
      ASSERT_TRUE(pc.first_contact_us.has_value());
      EXPECT_LE(*pc.first_contact_us, *brute);
      EXPECT_GE(*pc.first_contact_us, *brute - 1000);
    } else if (pc.first_contact_us) {
      // Only a contact within one leaf of travel of the sampled boxes can be reported without being sampled.
      ++near_misses;
      EXPECT_LT(brute_min, 0.05) << "contact reported at " << *pc.first_contact_us << " with the boxes " << brute_min
                                 << " m away";
    }
  }
  EXPECT_GT(contacts, 30);
  EXPECT_GT(within, 40);
  EXPECT_LT(near_misses, 10);
}

// Property: on long, finely sampled lines (a map edge of thousands of vertices, the index's runs of runs of
// segments in play) the indexed queries still equal the plain definitions bit for bit: side_of, the minimum
// distance over the dense states, first_within_us and the swept first contact.
TEST(CrossingProperty, IndexedPolylineOnLongFinelySampledLinesMatchesPlainDefinitions) {
  test::Rng rng(0x5eed0504);
  int contacts = 0;
  for (int c = 0; c < 60; ++c) {
    const Eigen::Vector2d origin = (c % 3 == 0) ? Eigen::Vector2d(rng.uniform(3e5, 7e5), rng.uniform(4e6, 6e6))
                                                : Eigen::Vector2d::Zero();
    // A winding road edge through the rollout's area: 1,000-4,000 vertices 0.05-0.5 m apart.
    const int n = 1000 + static_cast<int>(rng.uniform(0, 3000));
    Polyline2 line;
    Eigen::Vector2d q = origin + Eigen::Vector2d(rng.uniform(-150, -60), rng.uniform(-20, 20));
    double dir = rng.uniform(-0.5, 0.5);
    for (int i = 0; i < n; ++i) {
      line.push_back(q);
      dir += rng.uniform(-0.05, 0.05);
      q += rng.uniform(0.05, 0.5) * Eigen::Vector2d(std::cos(dir), std::sin(dir));
    }
    const Rollout r = random_rollout(rng, 100000, c % 2 ? 3.0 : 0.6, origin);
    const IndexedPolyline ix(line);
    SCOPED_TRACE("case " + std::to_string(c) + ", " + std::to_string(n) + " vertices");
    for (int k = 0; k < 20; ++k) {
      const Eigen::Vector2d p = origin + Eigen::Vector2d(rng.uniform(-160, 160), rng.uniform(-80, 80));
      ASSERT_EQ(ix.side_of(p), side_of(line, p)) << test::repr(p);
    }
    const double w = rng.uniform(0.0, 3.0);
    const PolylineContact pc = polyline_contact(r, ix, w);
    expect_distances_match_brute_force(pc, r, line, w);
    if (::testing::Test::HasFatalFailure()) return;
    ASSERT_EQ(pc.first_contact_us, reference_first_contact(r, line));
    contacts += pc.first_contact_us.has_value();
  }
  EXPECT_GT(contacts, 3);
}

}  // namespace
}  // namespace cf::geometry
