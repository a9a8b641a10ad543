// Lane lookup (spatial index vs brute force) and map cropping on OpenDRIVE-derived maps.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "cf/io/opendrive.hpp"
#include "cf/io/opendrive_lookup.hpp"

namespace {

const std::string kData = std::string(CF_TEST_DATA_DIR) + "/opendrive/";
const std::string kEsmini = std::string(CF_SHARED_DIR) + "/data/esmini/resources/xodr/";

cf::scene::Map load(const std::string& path) {
  auto r = cf::io::read_opendrive_file(path, cf::io::OpenDriveOptions{});
  if (!r) throw std::runtime_error("cannot read " + path);
  return cf::io::to_scene_map(*r, cf::io::OpenDriveOptions{});
}

bool inside(const cf::scene::Lane& l, const Eigen::Vector2d& p) {
  std::vector<Eigen::Vector2d> ring = l.left.polyline;
  ring.insert(ring.end(), l.right.polyline.rbegin(), l.right.polyline.rend());
  bool in = false;
  for (std::size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++)
    if ((ring[i].y() > p.y()) != (ring[j].y() > p.y()) &&
        p.x() < (ring[j].x() - ring[i].x()) * (p.y() - ring[i].y()) / (ring[j].y() - ring[i].y()) + ring[i].x())
      in = !in;
  return in;
}

TEST(LaneLocator, FindsLanesOnKnownPoints) {
  const auto m = load(kData + "links.xodr");
  const cf::io::LaneLocator loc(m);
  EXPECT_EQ(loc.lanes_at({25, -1}), (std::vector<std::string>{"road:1/sec:0/lane:-1"}));
  EXPECT_EQ(loc.lanes_at({75, 2}), (std::vector<std::string>{"road:1/sec:1/lane:1"}));
  EXPECT_EQ(loc.lanes_at({150, 2}), (std::vector<std::string>{"road:2/sec:0/lane:-1"}));
  EXPECT_EQ(loc.lanes_at({150, -5}), (std::vector<std::string>{"road:2/sec:0/lane:2"}));
  EXPECT_TRUE(loc.lanes_at({25, 10}).empty());
  EXPECT_EQ(loc.locate(cf::Pose2{{25, -1}, 0.1}), std::optional<std::string>("road:1/sec:0/lane:-1"));
  EXPECT_FALSE(loc.locate(cf::Pose2{{25, 10}, 0.0}).has_value());
  EXPECT_NEAR(*loc.heading_error("road:1/sec:0/lane:1", cf::Pose2{{25, 2}, 0.0}), 3.14159265358979, 1e-9);
  EXPECT_FALSE(loc.heading_error("nope", cf::Pose2{}).has_value());
}

TEST(LaneLocator, MatchesBruteForceOnFabriksgatan) {
  const auto m = load(kEsmini + "fabriksgatan.xodr");
  const cf::io::LaneLocator loc(m, 7.0);
  std::mt19937_64 rng(42);
  auto uni = [&](double lo, double hi) { return lo + (hi - lo) * static_cast<double>(rng() >> 11) / 9007199254740992.0; };
  int hits = 0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector2d p(uni(-60, 60), uni(-60, 60));
    std::vector<std::string> expect;
    for (const auto& l : m.lanes)
      if (inside(l, p)) expect.push_back(l.id);
    ASSERT_EQ(loc.lanes_at(p), expect) << "p = (" << p.x() << ", " << p.y() << ")";
    hits += !expect.empty();
  }
  EXPECT_GT(hits, 100);  // the sample really exercises lanes
}

// A lane spanning 1e9 m (or with a coordinate of 1e300) once made the grid list 10^16 cells (found by
// fuzz_commonroad: a CommonRoad bound point x = 501e9 hung the conversion). Such lanes are kept outside the
// grid and tested on every query: the index is bounded by the data, and the answers still equal brute force.
TEST(LaneLocator, HugeAndFarLanesAreBoundedAndStillMatchBruteForce) {
  auto m = load(kEsmini + "fabriksgatan.xodr");
  auto add = [&](const std::string& id, std::vector<Eigen::Vector2d> left, std::vector<Eigen::Vector2d> right) {
    cf::scene::Lane l;
    l.id = id;
    l.left.polyline = std::move(left);
    l.right.polyline = std::move(right);
    l.centerline = {(l.left.polyline.front() + l.right.polyline.front()) / 2,
                    (l.left.polyline.back() + l.right.polyline.back()) / 2};
    m.lanes.push_back(std::move(l));
  };
  add("zz/long", {{0, 0}, {501e9, 0}}, {{0, -3.5}, {501e9, -3.5}});
  add("zz/far", {{1e300, 0}, {1e300 + 1e290, 0}}, {{1e300, -1}, {1e300 + 1e290, -1}});
  add("zz/wide", {{-30, 40}, {30, 40}}, {{-30, -40}, {30, -40}});
  const cf::io::LaneLocator loc(m, 0.5);  // small cells: "wide" spans 19,200 of them
  std::mt19937_64 rng(18);
  auto uni = [&](double lo, double hi) { return lo + (hi - lo) * static_cast<double>(rng() >> 11) / 9007199254740992.0; };
  int long_hits = 0;
  for (int i = 0; i < 3000; ++i) {
    Eigen::Vector2d p(uni(-60, 60), uni(-60, 60));
    if (i % 10 == 0) p = {uni(0, 1e12), uni(-4, 1)};
    if (i == 1) p = {1e300, -0.5};
    if (i == 2) p = {std::nan(""), 0};
    std::vector<std::string> expect;
    for (const auto& l : m.lanes)
      if (inside(l, p)) expect.push_back(l.id);
    std::sort(expect.begin(), expect.end());
    ASSERT_EQ(loc.lanes_at(p), expect) << "p = (" << p.x() << ", " << p.y() << ")";
    long_hits += std::count(expect.begin(), expect.end(), "zz/long") > 0;
  }
  EXPECT_GT(long_hits, 10);
}

const cf::scene::Lane& lane_of(const cf::scene::Map& m, const std::string& id) {
  const auto* l = m.find_lane(id);
  if (!l) throw std::runtime_error("no lane " + id);
  return *l;
}

TEST(CropMap, KeepsNearbyLanesAndResolvesReferences) {
  const auto m = load(kEsmini + "fabriksgatan.xodr");
  const Eigen::Vector2d c(25.0, -3.0);  // the junction
  const auto cropped = cf::io::crop_map(m, c, 25.0);
  std::set<std::string> ids;
  for (const auto& l : cropped.lanes) ids.insert(l.id);
  int junction_lanes = 0;
  for (const auto& l : cropped.lanes) {
    junction_lanes += l.junction_id.has_value();
    for (const auto& s : l.successors) EXPECT_TRUE(ids.count(s)) << s;
    for (const auto& s : l.predecessors) EXPECT_TRUE(ids.count(s)) << s;
    if (l.left_neighbor) {
      EXPECT_TRUE(ids.count(l.left_neighbor->lane_id));
    }
    if (l.right_neighbor) {
      EXPECT_TRUE(ids.count(l.right_neighbor->lane_id));
    }
  }
  EXPECT_EQ(junction_lanes, 20);
  // Far lanes (every vertex > 25 m away) are dropped, near ones kept whole.
  for (const auto& l : m.lanes) {
    double d = 1e300;
    for (const auto* line : {&l.centerline, &l.left.polyline, &l.right.polyline})
      for (const auto& p : *line) d = std::min(d, (p - c).norm());
    if (d <= 25.0) {
      EXPECT_TRUE(ids.count(l.id)) << l.id;
    }
  }
  ASSERT_EQ(cropped.zones.size(), 1u);
  // Far up road 2 (it starts at (-34.5, 303.4) and heads south): only road 2's six lanes remain, with
  // their links into the junction removed.
  const auto far = cf::io::crop_map(m, {-30.0, 280.0}, 15.0);
  ASSERT_EQ(far.lanes.size(), 6u);
  for (const auto& l : far.lanes) {
    EXPECT_EQ(l.id.rfind("road:2/", 0), 0u) << l.id;
    EXPECT_TRUE(l.successors.empty() && l.predecessors.empty()) << l.id;
  }
  EXPECT_FALSE(lane_of(m, "road:2/sec:0/lane:-1").successors.empty());
  EXPECT_TRUE(far.zones.empty());
  const auto none = cf::io::crop_map(m, {1000, 1000}, 10.0);
  EXPECT_TRUE(none.lanes.empty());
  EXPECT_TRUE(none.zones.empty());
}

TEST(CropMap, DropsSignalLanesOutsideAndKeepsStopLineSignals) {
  const auto m = load(kData + "links.xodr");
  const auto cropped = cf::io::crop_map(m, {88, -3}, 5.0);  // around the stop line on road 1, section 1
  ASSERT_EQ(cropped.stop_lines.size(), 1u);
  EXPECT_EQ(cropped.stop_lines[0].id, "road:1/object:sl1");
  ASSERT_EQ(cropped.signals.size(), 1u);
  EXPECT_EQ(cropped.signals[0].id, "signal:100");
  for (const auto& l : cropped.lanes) EXPECT_EQ(l.id.rfind("road:1/sec:1/", 0), 0u) << l.id;
}

}  // namespace
