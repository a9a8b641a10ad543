// SceneContext's lane queries in a moved frame: a point on the boundary two parallel lanes share picks the same
// lane whatever rigid motion moved the scene (directions equal in one frame differ by rounding in another).

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cf/rules/scene_context.hpp"
#include "cf/scene/transform.hpp"

namespace cf::rules {
namespace {

using cf::scene::Lane;
using cf::scene::Scene;

Lane straight_lane(const std::string& id, double y_centre, double heading_rad) {
  Lane l;
  l.id = id;
  const Eigen::Vector2d dir(std::cos(heading_rad), std::sin(heading_rad)), left(-dir.y(), dir.x());
  const Eigen::Vector2d c0(0.0, y_centre);
  for (const double s : {0.0, 25.0, 50.0, 75.0, 100.0}) {
    l.centerline.push_back(c0 + s * dir);
    l.left.polyline.push_back(c0 + s * dir + 1.75 * left);
    l.right.polyline.push_back(c0 + s * dir - 1.75 * left);
  }
  return l;
}

Scene two_lanes(double second_heading_rad) {
  Scene s;
  s.id = "lanes";
  s.ego.footprint = {4.8, 2.0, 1.0};
  cf::scene::EgoState st;
  st.pose = Pose2{Eigen::Vector2d::Zero(), 0.0};
  s.ego.history.push_back(st);
  s.map.lanes = {straight_lane("a", 0.0, 0.0), straight_lane("b", 3.5, second_heading_rad)};
  return s;
}

TEST(BestLaneAt, ASharedBoundaryPicksTheLowerIdInEveryFrame) {
  std::mt19937_64 rng(0x5eed1501);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const Thresholds t;
  const Scene base = two_lanes(0.0);
  for (int c = 0; c < 200; ++c) {
    cf::scene::RigidTransform2 tf;
    tf.angle_rad = -3.14159 + 6.28318 * u01(rng);
    tf.translation_m = Eigen::Vector2d(5.0e5 + 1e4 * u01(rng), 4.3e6 + 1e4 * u01(rng));
    const Scene moved = cf::scene::transformed(base, tf);
    const SceneContext geo = SceneContext::build(moved, t);
    for (const double x : {10.0, 37.5, 50.0, 90.0}) {
      const Eigen::Vector2d q = tf.apply(Eigen::Vector2d(x, 1.75));  // on the shared boundary
      const auto best = geo.best_lane_at(q, tf.angle_rad);
      ASSERT_TRUE(best.has_value());
      EXPECT_EQ(geo.lanes()[*best].id, "a") << "case " << c << " x " << x;
    }
  }
}

TEST(BestLaneAt, AClearlyCloserDirectionStillWins) {
  const Thresholds t;
  const SceneContext geo = SceneContext::build(two_lanes(-0.01), t);
  // Lane b turns 0.01 rad towards a; on their overlap the heading decides.
  const Eigen::Vector2d q(10.0, 1.70);
  std::vector<std::size_t> in;
  geo.lanes_at(q, in);
  ASSERT_EQ(in.size(), 2u);
  EXPECT_EQ(geo.lanes()[*geo.best_lane_at(q, -0.01)].id, "b");
  EXPECT_EQ(geo.lanes()[*geo.best_lane_at(q, 0.0)].id, "a");
  EXPECT_FALSE(geo.best_lane_at(Eigen::Vector2d(50.0, 40.0), 0.0).has_value());
}

}  // namespace
}  // namespace cf::rules
