// Rendered pictures are checked as decoded pixels at known world positions (tolerance below), not as bytes.
#include "cf/render/render.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <numbers>
#include <sstream>

namespace cf::render {
namespace {

// A pixel matches a palette colour when some pixel of the 3x3 block around it is within this many levels
// per channel (anti-aliased line edges blend with what is below).
constexpr int kTolerance = 30;

bool close(const Rgb& a, const Rgb& b) {
  return std::abs(a.r - b.r) <= kTolerance && std::abs(a.g - b.g) <= kTolerance && std::abs(a.b - b.b) <= kTolerance;
}

std::string str(const Rgb& c) {
  std::ostringstream os;
  os << "(" << int(c.r) << "," << int(c.g) << "," << int(c.b) << ")";
  return os.str();
}

/// Whether the image shows `want` at world point `w` (3x3 block), with a message listing what it shows.
::testing::AssertionResult shows(const Image& img, const WorldToPixel& w2p, const Eigen::Vector2d& w, const Rgb& want) {
  const Eigen::Vector2d p = w2p(w);
  const int c0 = static_cast<int>(std::floor(p.x())), r0 = static_cast<int>(std::floor(p.y()));
  std::string seen;
  for (int dr = -1; dr <= 1; ++dr)
    for (int dc = -1; dc <= 1; ++dc) {
      const int c = c0 + dc, r = r0 + dr;
      if (c < 0 || r < 0 || c >= img.width || r >= img.height) continue;
      if (close(img.at(c, r), want)) return ::testing::AssertionSuccess();
      seen += str(img.at(c, r));
    }
  return ::testing::AssertionFailure() << "at world (" << w.x() << ", " << w.y() << ") want " << str(want)
                                       << ", block shows " << seen;
}

scene::Lane lane(const std::string& id, double y, scene::MarkingType left, scene::MarkingType right,
                 scene::LaneType type = scene::LaneType::kDriving) {
  scene::Lane l;
  l.id = id;
  l.type = type;
  l.centerline = {{-50, y}, {50, y}};
  l.left = {{{-50, y + 1.75}, {50, y + 1.75}}, left};
  l.right = {{{-50, y - 1.75}, {50, y - 1.75}}, right};
  return l;
}

/// Ego at the origin heading east; lanes l1 (y 0) and l2 (y 3.5), shoulder l0 (y -3.5); a stopped car at
/// (20, 0); a red-signal stop line at x = 30 across l1.
scene::Scene test_scene() {
  using scene::MarkingType;
  scene::Scene s;
  s.id = "render_test";
  scene::EgoState e;
  e.speed_mps = 8.0;
  s.ego.history = {e};
  s.map.lanes = {lane("l0", -3.5, MarkingType::kSolid, MarkingType::kRoadEdge, scene::LaneType::kShoulder),
                 lane("l1", 0.0, MarkingType::kDashed, MarkingType::kSolid),
                 lane("l2", 3.5, MarkingType::kDoubleSolid, MarkingType::kDashed)};
  PolygonWithHoles2 d;
  d.outer.vertices = {{-50, -5.25}, {50, -5.25}, {50, 5.25}, {-50, 5.25}};
  s.map.drivable = {d};
  scene::Signal sig;
  sig.id = "tl";
  sig.states = {{-1'000'000, scene::SignalState::kRed}};
  s.map.signals = {sig};
  scene::StopLine sl;
  sl.id = "s1";
  sl.line = {{30, -1.75}, {30, 1.75}};
  sl.lane_ids = {"l1"};
  sl.signal_id = "tl";
  s.map.stop_lines = {sl};
  scene::Agent a;
  a.id = "car";
  a.trajectory = scene::constant_velocity_prediction(Pose2{Eigen::Vector2d(20, 0), 0.0}, 0.0, 4'000'000, 100'000);
  s.agents = {a};
  return s;
}

std::vector<PathOverlay> test_overlays() {
  PathOverlay rejected, executable;
  for (int k = 1; k <= 8; ++k) {
    rejected.path_ego_m.emplace_back(5.0 * k, 0.0);                           // straight into the car
    executable.path_ego_m.emplace_back(5.0 * k, 3.5 * std::min(1.0, k / 4.0));  // into l2
  }
  rejected.kind = PathOverlay::Kind::kRejected;
  rejected.label = "#1 keep_speed";
  rejected.deciding_rule = "safety.clearance";
  executable.kind = PathOverlay::Kind::kExecutable;
  executable.label = "#2 change_to_the_left_lane";
  return {rejected, executable};
}

TEST(WorldToPixel, NorthUpAndInvertible) {
  const WorldToPixel w2p(Eigen::Vector2d(100, 50), 80.0, 800);
  EXPECT_DOUBLE_EQ(w2p.pixels_per_metre(), 10.0);
  const Eigen::Vector2d c = w2p(Eigen::Vector2d(100, 50));
  EXPECT_DOUBLE_EQ(c.x(), 400.0);
  EXPECT_DOUBLE_EQ(c.y(), 400.0);
  const Eigen::Vector2d ne = w2p(Eigen::Vector2d(110, 60));  // 10 m east and north: right and up
  EXPECT_DOUBLE_EQ(ne.x(), 500.0);
  EXPECT_DOUBLE_EQ(ne.y(), 300.0);
  const Eigen::Vector2d back = w2p.to_world(ne);
  EXPECT_NEAR(back.x(), 110.0, 1e-12);
  EXPECT_NEAR(back.y(), 60.0, 1e-12);
  EXPECT_THROW(WorldToPixel(Eigen::Vector2d::Zero(), 0.0, 100), std::invalid_argument);
}

TEST(Render, DrawsMapElementsAtTheirWorldPositions) {
  const scene::Scene s = test_scene();
  RenderOptions o;
  const Image img = render_scene(s, test_overlays(), o);
  const WorldToPixel w2p = world_to_pixel(s, o);
  const Palette p;
  EXPECT_EQ(img.width, 800);
  EXPECT_GT(img.height, 800);  // legend panel below the map
  EXPECT_TRUE(shows(img, w2p, {-20, -1.75}, p.marking_white));  // solid l1/l0 boundary
  EXPECT_TRUE(shows(img, w2p, {-20, -5.25}, p.road_edge));      // l0 right edge
  EXPECT_TRUE(shows(img, w2p, {-20, 5.25}, p.marking_yellow));  // double solid
  // Dashed l1/l2 boundary: dashes of 3 m every 6 m from x = -50: on over [-38, -35], off over [-35, -32].
  EXPECT_TRUE(shows(img, w2p, {-36.5, 1.75}, p.marking_white));
  EXPECT_TRUE(shows(img, w2p, {-33.5, 1.75}, p.lane));
  EXPECT_FALSE(shows(img, w2p, {-33.5, 1.75}, p.marking_white));
  EXPECT_TRUE(shows(img, w2p, {-10, 0.9}, p.lane));              // lane surface
  EXPECT_TRUE(shows(img, w2p, {30, -1.0}, p.stop_red));          // red signal stop line
  EXPECT_TRUE(shows(img, w2p, {20, 0.7}, p.vehicle));            // agent box beside the path
  EXPECT_TRUE(shows(img, w2p, {0, 0.6}, p.ego));                 // ego footprint
  EXPECT_TRUE(shows(img, w2p, {10, 0}, p.rejected));             // rejected candidate
  EXPECT_TRUE(shows(img, w2p, {30, 3.5}, p.executable));         // executable candidate in l2
  EXPECT_TRUE(shows(img, w2p, {-30, 20}, p.background));         // off-road
}

TEST(Render, StopLineFollowsTheSignalState) {
  scene::Scene s = test_scene();
  s.map.signals[0].states = {{-1'000'000, scene::SignalState::kRed}, {0, scene::SignalState::kGreen}};
  RenderOptions o;
  o.legend = false;
  const Image img = render_scene(s, {}, o);
  EXPECT_EQ(img.height, 800);
  EXPECT_TRUE(shows(img, world_to_pixel(s, o), {30, -1.0}, Palette{}.stop_green));
}

TEST(Render, DeterministicAndLosslessThroughPng) {
  const scene::Scene s = test_scene();
  RenderOptions o;
  o.size_px = 256;
  o.range_m = 60;
  const Image a = render_scene(s, test_overlays(), o);
  const Image b = render_scene(s, test_overlays(), o);
  EXPECT_EQ(a.rgb, b.rgb);
  const std::string png = encode_png(a);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  const auto d = decode_image(png);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->width, a.width);
  EXPECT_EQ(d->height, a.height);
  EXPECT_EQ(d->rgb, a.rgb);
  EXPECT_FALSE(decode_image("not an image").has_value());
}

TEST(Render, ContactSheetTilesInRows) {
  const scene::Scene s = test_scene();
  RenderOptions o;
  o.size_px = 128;
  o.legend = false;
  const Image t = render_scene(s, {}, o);
  const Image sheet = contact_sheet({t, t, t}, 2, 100);
  // 2 columns x 2 rows of 100 x 100 tiles with 4-pixel gaps: 3 * 4 + 2 * 100.
  EXPECT_EQ(sheet.width, 212);
  EXPECT_EQ(sheet.height, 212);
  EXPECT_THROW(contact_sheet({}, 2, 100), std::invalid_argument);
}

TEST(Render, RejectsBadOptions) {
  RenderOptions o;
  o.size_px = 10;
  EXPECT_THROW(render_scene(test_scene(), {}, o), std::invalid_argument);
  o.size_px = 200;
  o.range_m = -1;
  EXPECT_THROW(render_scene(test_scene(), {}, o), std::invalid_argument);
}

}  // namespace
}  // namespace cf::render
