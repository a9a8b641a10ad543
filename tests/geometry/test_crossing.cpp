#include "cf/geometry/crossing.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "cf/geometry/polygon.hpp"
#include "property.hpp"

namespace cf::geometry {
namespace {

// Ego heading +y from y = 0 at constant speed (reference point = box centre).
Rollout northbound(double speed_mps, double len = 4.0, double wid = 2.0, double x = 0.0) {
  return rollout_footprint({0, 4000000}, {Pose2{{x, 0}, std::numbers::pi / 2}, Pose2{{x, 4 * speed_mps}, std::numbers::pi / 2}},
                           {speed_mps, speed_mps}, len, wid, 0.0);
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

}  // namespace
}  // namespace cf::geometry
