// OpenDRIVE reader: reference-line geometry against closed forms, lanes, markings, topology, signals,
// objects, errors, and the esmini sample maps.
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>

#include "cf/io/opendrive.hpp"

namespace {

using cf::io::OpenDriveMap;
using cf::io::OpenDriveOptions;
using cf::scene::MarkingType;

const std::string kData = std::string(CF_TEST_DATA_DIR) + "/opendrive/";
const std::string kEsmini = std::string(CF_SHARED_DIR) + "/data/esmini/resources/xodr/";

OpenDriveMap read_ok(const std::string& path) {
  auto r = cf::io::read_opendrive_file(path, OpenDriveOptions{});
  if (!r) {
    for (const auto& d : r.diagnostics()) ADD_FAILURE() << cf::format_diagnostic(d);
    throw std::runtime_error("read failed: " + path);
  }
  return std::move(r).value();
}

const cf::scene::Lane& lane(const cf::scene::Map& m, const std::string& id) {
  const auto* l = m.find_lane(id);
  if (!l) throw std::runtime_error("no lane " + id);
  return *l;
}

// Fresnel integrals C(x) = int_0^x cos(pi t^2 / 2) dt, S(x) likewise, by their power series (|x| < 2).
double fresnel_c(double x) {
  double sum = 0.0, fact = 1.0;
  for (int n = 0; n < 30; ++n) {
    if (n > 0) fact *= (2.0 * n - 1) * (2.0 * n);
    sum += std::pow(-1.0, n) * std::pow(std::numbers::pi / 2, 2 * n) * std::pow(x, 4 * n + 1) / (fact * (4 * n + 1));
  }
  return sum;
}
double fresnel_s(double x) {
  double sum = 0.0, fact = 1.0;
  for (int n = 0; n < 30; ++n) {
    fact *= (n == 0) ? 1.0 : (2.0 * n) * (2.0 * n + 1);
    sum += std::pow(-1.0, n) * std::pow(std::numbers::pi / 2, 2 * n + 1) * std::pow(x, 4 * n + 3) / (fact * (4 * n + 3));
  }
  return sum;
}

Eigen::Vector2d rot(double h, double u, double v) { return {std::cos(h) * u - std::sin(h) * v, std::sin(h) * u + std::cos(h) * v}; }

class Geometries : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { map_ = new OpenDriveMap(read_ok(kData + "geometries.xodr")); }
  static void TearDownTestSuite() { delete map_; }
  static const cf::io::odr::Road& road(const std::string& id) { return map_->roads.at(id); }
  static OpenDriveMap* map_;
};
OpenDriveMap* Geometries::map_ = nullptr;

TEST_F(Geometries, LineMatchesClosedForm) {
  for (double s : {0.0, 12.5, 50.0}) {
    const auto r = road("line").plan_view.evaluate(s);
    EXPECT_NEAR((r.pose.position - s * Eigen::Vector2d(std::cos(0.3), std::sin(0.3))).norm(), 0.0, 1e-9);
    EXPECT_NEAR(r.pose.yaw_rad, 0.3, 1e-12);
  }
}

TEST_F(Geometries, ArcMatchesCircle) {
  const Eigen::Vector2d centre(100.0, 20.0);  // start (100, 0), hdg 0, curvature 0.05 -> radius 20 to the left
  for (double s : {0.0, 7.0, 21.3, 40.0}) {
    const auto r = road("arc").plan_view.evaluate(s);
    const double th = 0.05 * s;
    EXPECT_NEAR((r.pose.position - (centre + 20.0 * Eigen::Vector2d(std::sin(th), -std::cos(th)))).norm(), 0.0, 1e-9) << s;
    EXPECT_NEAR(r.pose.yaw_rad, th, 1e-12);
    EXPECT_NEAR(r.curvature_1pm, 0.05, 1e-12);
  }
}

TEST_F(Geometries, SpiralMatchesFresnelIntegrals) {
  const double c = 0.04 / 60.0, h = 0.2;  // curvature rate (1/m^2), start heading
  const double scale = std::sqrt(std::numbers::pi / c);
  for (double s : {0.0, 10.0, 33.3, 60.0}) {
    const auto r = road("spiral").plan_view.evaluate(s);
    const Eigen::Vector2d expect = Eigen::Vector2d(200, 0) + rot(h, scale * fresnel_c(s / scale), scale * fresnel_s(s / scale));
    EXPECT_NEAR((r.pose.position - expect).norm(), 0.0, 1e-7) << "s=" << s;
    EXPECT_NEAR(r.pose.yaw_rad, h + 0.5 * c * s * s, 1e-12);
    EXPECT_NEAR(r.curvature_1pm, c * s, 1e-12);
  }
}

TEST_F(Geometries, Poly3MatchesParabolaArcLength) {
  // v = 0.01 u^2: arc length s(u) = u/2 sqrt(1 + 4c^2u^2) + asinh(2cu) / (4c).
  const double c = 0.01, h = -0.4;
  for (double u : {0.0, 5.0, 17.0, 30.0}) {
    const double s = u / 2 * std::sqrt(1 + 4 * c * c * u * u) + std::asinh(2 * c * u) / (4 * c);
    const auto r = road("poly3").plan_view.evaluate(s);
    EXPECT_NEAR((r.pose.position - (Eigen::Vector2d(300, 0) + rot(h, u, c * u * u))).norm(), 0.0, 1e-7) << "u=" << u;
    EXPECT_NEAR(r.pose.yaw_rad, h + std::atan(2 * c * u), 1e-9);
  }
}

TEST_F(Geometries, ParamPoly3ArcLengthRange) {
  for (double p : {0.0, 11.0, 40.0}) {
    const auto r = road("ppoly_arc").plan_view.evaluate(p);
    const double u = p, v = 0.002 * p * p + 0.0001 * p * p * p;
    EXPECT_NEAR((r.pose.position - (Eigen::Vector2d(400, 0) + rot(0.5, u, v))).norm(), 0.0, 1e-9);
    EXPECT_NEAR(r.pose.yaw_rad, 0.5 + std::atan2(0.004 * p + 0.0003 * p * p, 1.0), 1e-12);
  }
}

TEST_F(Geometries, ParamPoly3NormalizedRange) {
  for (double s : {0.0, 10.25, 41.0}) {
    const double p = s / 41.0;
    const auto r = road("ppoly_norm").plan_view.evaluate(s);
    const double u = 1 + 40 * p, v = 0.5 + 3 * p * p - p * p * p;
    EXPECT_NEAR((r.pose.position - (Eigen::Vector2d(500, 0) + rot(-1.0, u, v))).norm(), 0.0, 1e-9);
    EXPECT_NEAR(r.pose.yaw_rad, -1.0 + std::atan2(6 * p - 3 * p * p, 40.0), 1e-12);
  }
}

double polyline_distance(const cf::Polyline2& l, const Eigen::Vector2d& p) {
  double best = 1e300;
  for (std::size_t i = 1; i < l.size(); ++i) {
    const Eigen::Vector2d ab = l[i] - l[i - 1];
    const double t = std::clamp((p - l[i - 1]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (l[i - 1] + t * ab - p).norm());
  }
  return best;
}

TEST_F(Geometries, SampledBordersStayWithinChordTolerance) {
  const OpenDriveOptions opt;  // 2 cm
  const auto m = cf::io::to_scene_map(*map_, opt);
  for (const auto& [rid, r] : map_->roads) {
    const auto& l1 = lane(m, cf::io::scene_lane_id(rid, 0, 1));    // left lane: t in [0, 3]
    const auto& lm1 = lane(m, cf::io::scene_lane_id(rid, 0, -1));  // right lane: t in [-3.5, 0]
    double worst = 0.0;
    for (double s = 0.0; s <= r.length_m; s += 0.1) {
      worst = std::max(worst, polyline_distance(l1.right.polyline, r.world(s, 3.0)));   // outer border of 1
      worst = std::max(worst, polyline_distance(lm1.right.polyline, r.world(s, -3.5)));  // outer border of -1
      worst = std::max(worst, polyline_distance(lm1.centerline, r.world(s, -1.75)));
    }
    EXPECT_LE(worst, opt.max_chord_error_m + 1e-6) << rid;
  }
  // Adaptive, not dense: the 40 m arc (radius 20 m, borders at radius 17..23.5 m) needs ~25 segments.
  const auto& arc = lane(m, "road:arc/sec:0/lane:-1");
  EXPECT_LT(arc.centerline.size(), 60u);
  EXPECT_GT(arc.centerline.size(), 15u);
  // A straight line takes the maximum step.
  EXPECT_EQ(lane(m, "road:line/sec:0/lane:-1").centerline.size(), 11u);  // 50 m / 5 m + 1
  // Every vertex lies exactly on the lane centre circle.
  for (const auto& p : arc.centerline) EXPECT_NEAR((p - Eigen::Vector2d(100, 20)).norm(), 21.75, 1e-9);
}

TEST_F(Geometries, TighterToleranceSamplesDenser) {
  OpenDriveOptions fine;
  fine.max_chord_error_m = 0.002;
  const auto coarse_n = lane(cf::io::to_scene_map(*map_, OpenDriveOptions{}), "road:spiral/sec:0/lane:1").centerline.size();
  const auto fine_n = lane(cf::io::to_scene_map(*map_, fine), "road:spiral/sec:0/lane:1").centerline.size();
  EXPECT_GT(fine_n, 2 * coarse_n);
}

// ---------------------------------------------------------------------------------------------------------
// links.xodr: sections, a reversed successor road, markings, signals, objects.

class Links : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto r = cf::io::read_opendrive_file(kData + "links.xodr", OpenDriveOptions{});
    ASSERT_TRUE(r.ok());
    diags_ = new std::vector<cf::Diagnostic>(r.diagnostics());
    odr_ = new OpenDriveMap(std::move(r).value());
    map_ = new cf::scene::Map(cf::io::to_scene_map(*odr_, OpenDriveOptions{}));
  }
  static void TearDownTestSuite() {
    delete map_;
    delete odr_;
    delete diags_;
  }
  static OpenDriveMap* odr_;
  static cf::scene::Map* map_;
  static std::vector<cf::Diagnostic>* diags_;
};
OpenDriveMap* Links::odr_ = nullptr;
cf::scene::Map* Links::map_ = nullptr;
std::vector<cf::Diagnostic>* Links::diags_ = nullptr;

TEST_F(Links, LaneIdsAndCounts) {
  std::vector<std::string> ids;
  for (const auto& l : map_->lanes) ids.push_back(l.id);
  const std::vector<std::string> expect = {"road:1/sec:0/lane:-1", "road:1/sec:0/lane:-2", "road:1/sec:0/lane:1",
                                           "road:1/sec:1/lane:-1", "road:1/sec:1/lane:-2", "road:1/sec:1/lane:1",
                                           "road:2/sec:0/lane:-1", "road:2/sec:0/lane:1",  "road:2/sec:0/lane:2"};
  EXPECT_EQ(ids, expect);
  EXPECT_EQ(map_->drivable.size(), 9u);
}

TEST_F(Links, TravelDirectionFollowsLaneIdSign) {
  auto dx = [&](const std::string& id) { return lane(*map_, id).centerline.back().x() - lane(*map_, id).centerline.front().x(); };
  EXPECT_GT(dx("road:1/sec:0/lane:-1"), 0.0);  // right lane: along +s (+x)
  EXPECT_LT(dx("road:1/sec:0/lane:1"), 0.0);   // left lane: against s
  EXPECT_GT(dx("road:2/sec:0/lane:1"), 0.0);   // road 2 runs towards -x, so its left lanes drive +x
  EXPECT_LT(dx("road:2/sec:0/lane:-1"), 0.0);
  // Lateral layout (road 1: lane offset 0.5, lane 1 3.0 m, lane -1 3.5 m, lane -2 1.0 -> 3.5 m).
  const auto& r1 = lane(*map_, "road:1/sec:0/lane:-1");
  EXPECT_NEAR(r1.left.polyline.front().y(), 0.5, 1e-12);
  EXPECT_NEAR(r1.right.polyline.front().y(), -3.0, 1e-12);
  const auto& l1 = lane(*map_, "road:1/sec:0/lane:1");
  EXPECT_NEAR(l1.left.polyline.front().y(), 0.5, 1e-12);   // travelling -x, its left is the centre line
  EXPECT_NEAR(l1.right.polyline.front().y(), 3.5, 1e-12);
  const auto& w = lane(*map_, "road:1/sec:0/lane:-2");
  EXPECT_NEAR(w.right.polyline.front().y(), -4.0, 1e-12);
  EXPECT_NEAR(w.right.polyline.back().y(), -6.5, 1e-12);
}

// Every lane's end meets each successor's start: centreline and both boundaries (< 1 cm).
void expect_closed_topology(const cf::scene::Map& m) {
  int checked = 0;
  for (const auto& l : m.lanes) {
    for (const auto& sid : l.successors) {
      const auto& s = lane(m, sid);
      EXPECT_LT((l.centerline.back() - s.centerline.front()).norm(), 0.01) << l.id << " -> " << sid;
      EXPECT_LT((l.left.polyline.back() - s.left.polyline.front()).norm(), 0.01) << l.id << " -> " << sid;
      EXPECT_LT((l.right.polyline.back() - s.right.polyline.front()).norm(), 0.01) << l.id << " -> " << sid;
      EXPECT_NE(std::find(s.predecessors.begin(), s.predecessors.end(), l.id), s.predecessors.end());
      ++checked;
    }
  }
  EXPECT_GT(checked, 0);
}

TEST_F(Links, SuccessorsAcrossSectionsAndReversedRoad) {
  using V = std::vector<std::string>;
  EXPECT_EQ(lane(*map_, "road:1/sec:0/lane:-1").successors, V{"road:1/sec:1/lane:-1"});
  EXPECT_EQ(lane(*map_, "road:1/sec:1/lane:-1").successors, V{"road:2/sec:0/lane:1"});
  EXPECT_EQ(lane(*map_, "road:1/sec:1/lane:-2").successors, V{"road:2/sec:0/lane:2"});
  EXPECT_EQ(lane(*map_, "road:2/sec:0/lane:-1").successors, V{"road:1/sec:1/lane:1"});
  EXPECT_EQ(lane(*map_, "road:1/sec:1/lane:1").successors, V{"road:1/sec:0/lane:1"});
  EXPECT_EQ(lane(*map_, "road:1/sec:1/lane:1").predecessors, V{"road:2/sec:0/lane:-1"});
  EXPECT_TRUE(lane(*map_, "road:1/sec:0/lane:1").successors.empty());
  expect_closed_topology(*map_);
}

TEST_F(Links, Neighbours) {
  const auto& a = lane(*map_, "road:1/sec:0/lane:-1");
  ASSERT_TRUE(a.left_neighbor && a.right_neighbor);
  EXPECT_EQ(a.left_neighbor->lane_id, "road:1/sec:0/lane:1");
  EXPECT_FALSE(a.left_neighbor->same_direction);
  EXPECT_EQ(a.right_neighbor->lane_id, "road:1/sec:0/lane:-2");
  EXPECT_TRUE(a.right_neighbor->same_direction);
  const auto& b = lane(*map_, "road:1/sec:0/lane:1");
  ASSERT_TRUE(b.left_neighbor);
  EXPECT_EQ(b.left_neighbor->lane_id, "road:1/sec:0/lane:-1");
  EXPECT_FALSE(b.right_neighbor);
}

TEST_F(Links, MarkingTypesAndSides) {
  // Section 0: centre "solid broken" (solid on +t, the lane-1 side); lane -1 border "broken" with
  // laneChange="increase" (only -2 -> -1 allowed); lane -2 "curb"; lane 1 "solid solid".
  const auto& a = lane(*map_, "road:1/sec:0/lane:-1");
  const auto& b = lane(*map_, "road:1/sec:0/lane:1");
  const auto& c = lane(*map_, "road:1/sec:0/lane:-2");
  EXPECT_EQ(a.left.marking, MarkingType::kSolidDashed);
  EXPECT_EQ(b.left.marking, MarkingType::kDashedSolid);
  EXPECT_EQ(a.right.marking, MarkingType::kSolidDashed);
  EXPECT_EQ(c.left.marking, MarkingType::kSolidDashed);
  EXPECT_EQ(c.right.marking, MarkingType::kRoadEdge);
  EXPECT_EQ(b.right.marking, MarkingType::kDoubleSolid);
  // What that means for crossings (a vehicle is right of its left boundary, left of its right boundary).
  EXPECT_FALSE(cf::scene::crossing_forbidden(a.left.marking, false));  // -1 -> 1 over the dashed side
  EXPECT_TRUE(cf::scene::crossing_forbidden(b.left.marking, false));   // 1 -> -1 over the solid side
  EXPECT_TRUE(cf::scene::crossing_forbidden(a.right.marking, true));   // -1 -> -2: laneChange forbids
  EXPECT_FALSE(cf::scene::crossing_forbidden(c.left.marking, false));  // -2 -> -1: allowed
  // Section 1: centre broken (both), lane -1 botts dots, lane -2 edge, lane 1 none.
  EXPECT_EQ(lane(*map_, "road:1/sec:1/lane:-1").left.marking, MarkingType::kDashed);
  EXPECT_EQ(lane(*map_, "road:1/sec:1/lane:1").left.marking, MarkingType::kDashed);
  EXPECT_EQ(lane(*map_, "road:1/sec:1/lane:-1").right.marking, MarkingType::kBottsDots);
  EXPECT_EQ(lane(*map_, "road:1/sec:1/lane:-2").right.marking, MarkingType::kRoadEdge);
  EXPECT_EQ(lane(*map_, "road:1/sec:1/lane:1").right.marking, MarkingType::kNone);
}

TEST_F(Links, SpeedLimits) {
  EXPECT_NEAR(*lane(*map_, "road:1/sec:1/lane:-2").speed_limit_mps, 30 * 0.44704, 1e-12);
  EXPECT_NEAR(*lane(*map_, "road:2/sec:0/lane:1").speed_limit_mps, 50 / 3.6, 1e-12);
  EXPECT_FALSE(lane(*map_, "road:2/sec:0/lane:-1").speed_limit_mps.has_value());
}

TEST_F(Links, DrivablePolygonsAreCounterClockwise) {
  double total = 0.0;
  for (const auto& d : map_->drivable) {
    double a = 0.0;
    const auto& v = d.outer.vertices;
    for (std::size_t i = 0; i < v.size(); ++i) a += v[i].x() * v[(i + 1) % v.size()].y() - v[(i + 1) % v.size()].x() * v[i].y();
    EXPECT_GT(a, 0.0);
    total += 0.5 * a;
  }
  // road 1: 100 m x (3.0 + 3.5) + lane -2 (112.5 + 175); road 2: 100 m x (3.5 + 3.5 + 3.0)
  EXPECT_NEAR(total, 650.0 + 287.5 + 1000.0, 1e-6);
}

TEST_F(Links, CrosswalkFromCornerLocalOutline) {
  ASSERT_EQ(map_->crosswalks.size(), 1u);
  const auto& cw = map_->crosswalks[0];
  EXPECT_EQ(cw.id, "road:1/object:cw1");
  ASSERT_EQ(cw.polygon.vertices.size(), 4u);  // closing repeat dropped
  std::set<std::pair<long, long>> corners;
  for (const auto& p : cw.polygon.vertices) corners.insert({std::lround(p.x() * 10), std::lround(p.y() * 10)});
  EXPECT_EQ(corners, (std::set<std::pair<long, long>>{{180, -65}, {220, -65}, {220, 35}, {180, 35}}));
}

TEST_F(Links, SignalsAndStopLines) {
  ASSERT_EQ(map_->signals.size(), 1u);
  const auto& sig = map_->signals[0];
  EXPECT_EQ(sig.id, "signal:100");
  EXPECT_EQ(sig.controlled_lanes, (std::vector<std::string>{"road:1/sec:1/lane:-1", "road:1/sec:1/lane:-2"}));
  EXPECT_TRUE(sig.states.empty());
  ASSERT_TRUE(sig.position);
  EXPECT_NEAR((sig.position->position - Eigen::Vector2d(90, -7)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(sig.position->yaw_rad, 0.0, 1e-12);
  ASSERT_EQ(map_->stop_lines.size(), 2u);
  const auto& explicit_line = map_->stop_lines[0];  // sorted by id: "road:1/object:sl1" < "stop:200/road:2"
  EXPECT_EQ(explicit_line.id, "road:1/object:sl1");
  EXPECT_EQ(explicit_line.control, cf::scene::StopControl::kSignal);
  EXPECT_EQ(explicit_line.signal_id, std::optional<std::string>("signal:100"));
  EXPECT_EQ(explicit_line.lane_ids, (std::vector<std::string>{"road:1/sec:1/lane:-1", "road:1/sec:1/lane:-2"}));
  EXPECT_NEAR((explicit_line.line.front() - Eigen::Vector2d(88, -6.5)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((explicit_line.line.back() - Eigen::Vector2d(88, 0.5)).norm(), 0.0, 1e-9);
  const auto& stop = map_->stop_lines[1];
  EXPECT_EQ(stop.id, "stop:200/road:2");
  EXPECT_EQ(stop.control, cf::scene::StopControl::kStopSign);
  EXPECT_EQ(stop.lane_ids, (std::vector<std::string>{"road:2/sec:0/lane:-1"}));
  ASSERT_EQ(stop.line.size(), 2u);
  EXPECT_NEAR(stop.line[0].x(), 120.0, 1e-9);
  EXPECT_NEAR(std::min(stop.line[0].y(), stop.line[1].y()), 0.5, 1e-9);
  EXPECT_NEAR(std::max(stop.line[0].y(), stop.line[1].y()), 3.5, 1e-9);
}

TEST_F(Links, IgnoredFeaturesAreNotes) {
  bool pole = false;
  for (const auto& d : *diags_) {
    EXPECT_NE(d.severity, cf::Severity::kError);
    if (d.message.find("objects other than crosswalks and StopLine") != std::string::npos) {
      pole = true;
      EXPECT_EQ(d.severity, cf::Severity::kNote);
      EXPECT_EQ(d.field, "/OpenDRIVE/road[@id='1']/objects/object[@id='pole7']");
    }
  }
  EXPECT_TRUE(pole);
}

// ---------------------------------------------------------------------------------------------------------
// Errors

TEST(OpenDriveErrors, BoundaryGapBetweenLinkedRoads) {
  auto r = cf::io::read_opendrive_file(kData + "gap.xodr", OpenDriveOptions{});
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.diagnostics().size(), 3u);  // lanes -2, -1, 1 of road 1 meet road 2 5 cm off
  const auto& d = r.diagnostics()[0];
  EXPECT_EQ(d.file, kData + "gap.xodr");
  EXPECT_EQ(d.line, 72);  // <lane id="-2"> of the second lane section
  EXPECT_EQ(d.field, "/OpenDRIVE/road[@id='1']/lanes/laneSection[1]/right/lane[@id='-2']");
  EXPECT_NE(d.message.find("lane boundary gap of 0.050 m"), std::string::npos) << d.message;
  EXPECT_NE(d.message.find("road:2/sec:0/lane:2"), std::string::npos) << d.message;
  // A looser tolerance accepts the map.
  OpenDriveOptions loose;
  loose.max_link_gap_m = 0.06;
  EXPECT_TRUE(cf::io::read_opendrive_file(kData + "gap.xodr", loose).ok());
}

TEST(OpenDriveErrors, XmlSyntaxErrorHasLine) {
  const std::string xml = "<OpenDRIVE>\n  <header/>\n  <road id=\"1\" length=\"10\"\n</OpenDRIVE>\n";
  auto r = cf::io::read_opendrive_string(xml, "bad.xodr", OpenDriveOptions{});
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.diagnostics().size(), 1u);
  const auto& d = r.diagnostics()[0];
  EXPECT_EQ(d.file, "bad.xodr");
  EXPECT_EQ(d.line, 4);
  EXPECT_EQ(d.column, 1);
  EXPECT_EQ(d.message.rfind("XML parse error: ", 0), 0u) << d.message;
}

TEST(OpenDriveErrors, NotOpenDrive) {
  auto r = cf::io::read_opendrive_string("<?xml version=\"1.0\"?>\n<foo/>\n", "x.xml", OpenDriveOptions{});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.diagnostics()[0].message, "not an OpenDRIVE file: root element is <foo>");
  EXPECT_EQ(r.diagnostics()[0].line, 2);
}

const char* kRoadHead = R"(<OpenDRIVE>
  <road id="7" length="10" junction="-1">
    <planView>
)";
const char* kRoadTail = R"(    </planView>
    <lanes><laneSection s="0"><center><lane id="0" type="none"/></center>
      <right><lane id="-1" type="driving"><width sOffset="0" a="3" b="0" c="0" d="0"/><link><successor id="-4"/></link></lane></right>
    </laneSection></lanes>
  </road>
</OpenDRIVE>
)";

TEST(OpenDriveErrors, UnsupportedGeometryAndMissingAttributeAreAllReported) {
  const std::string xml = std::string(kRoadHead) +
                          "      <geometry s=\"0\" x=\"0\" y=\"0\" hdg=\"0\" length=\"5\"><clothoidSpline/></geometry>\n"
                          "      <geometry s=\"5\" x=\"5\" y=\"0\" length=\"5\"><line/></geometry>\n" +
                          kRoadTail;
  auto r = cf::io::read_opendrive_string(xml, "u.xodr", OpenDriveOptions{});
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.diagnostics().size(), 2u);
  EXPECT_EQ(r.diagnostics()[0].line, 4);
  EXPECT_EQ(r.diagnostics()[0].field, "/OpenDRIVE/road[@id='7']/planView/geometry[0]/clothoidSpline");
  EXPECT_EQ(r.diagnostics()[0].message, "unsupported geometry type <clothoidSpline> (supported: line, arc, spiral, poly3, paramPoly3)");
  EXPECT_EQ(r.diagnostics()[1].line, 5);
  EXPECT_EQ(r.diagnostics()[1].field, "/OpenDRIVE/road[@id='7']/planView/geometry[1]");
  EXPECT_EQ(r.diagnostics()[1].message, "missing required attribute 'hdg'");
}

TEST(OpenDriveErrors, DanglingLaneLink) {
  const std::string xml = std::string(kRoadHead) +
                          "      <geometry s=\"0\" x=\"0\" y=\"0\" hdg=\"0\" length=\"10\"><line/></geometry>\n" + kRoadTail;
  // The lane's successor -4 is ignored: the road has no successor road. Give it one that lacks lane -4.
  std::string linked = xml;
  linked.replace(linked.find("junction=\"-1\">"), 14,
                 "junction=\"-1\"><link><successor elementType=\"road\" elementId=\"7\" contactPoint=\"start\"/></link>");
  auto r = cf::io::read_opendrive_string(linked, "d.xodr", OpenDriveOptions{});
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.diagnostics().size(), 1u);
  EXPECT_EQ(r.diagnostics()[0].message, "lane successor -4 does not exist at the start of road '7'");
  EXPECT_EQ(r.diagnostics()[0].field, "/OpenDRIVE/road[@id='7']/lanes/laneSection[0]/right/lane[@id='-1']/link/successor");
}

TEST(OpenDriveErrors, DeclaredRoadLengthMustMatchItsGeometries) {
  const std::string geom = "      <geometry s=\"0\" x=\"0\" y=\"0\" hdg=\"0\" length=\"10\"><line/></geometry>\n";
  for (const char* len : {"1e9", "12", "8.5"}) {
    std::string xml = std::string(kRoadHead) + geom + kRoadTail;
    xml.replace(xml.find("length=\"10\" junction"), 11, std::string("length=\"") + len + "\"");
    auto r = cf::io::read_opendrive_string(xml, "len.xodr", OpenDriveOptions{});
    ASSERT_FALSE(r.ok()) << len;
    // 1e9 is also beyond any road (its own error, first); every case names the disagreement.
    const auto it = std::find_if(r.diagnostics().begin(), r.diagnostics().end(), [](const cf::Diagnostic& x) {
      return x.message.find("disagrees with the sum of its <planView> geometry lengths (10 m)") != std::string::npos;
    });
    ASSERT_NE(it, r.diagnostics().end()) << len << ": " << cf::format_diagnostic(r.diagnostics().front());
    EXPECT_EQ(it->file, "len.xodr");
    EXPECT_EQ(it->line, 2);  // the <road> element carrying the attribute
    EXPECT_EQ(it->field, "/OpenDRIVE/road[@id='7']");
    EXPECT_EQ(r.diagnostics().size(), std::string(len) == "1e9" ? 2u : 1u) << len;
  }
  // Within 1 m (maps round their lengths) it is accepted as declared.
  std::string xml = std::string(kRoadHead) + geom + kRoadTail;
  xml.replace(xml.find("length=\"10\" junction"), 11, "length=\"10.4\"");
  const auto near = cf::io::read_opendrive_string(xml, "len.xodr", OpenDriveOptions{});
  for (const auto& d : near.diagnostics()) EXPECT_EQ(d.message.find("disagrees"), std::string::npos) << d.message;
}

TEST(OpenDriveErrors, HugeHeaderRevisionIsAnErrorNotUndefinedBehaviour) {
  // Fuzzer finding (fuzz_opendrive, UBSan): revMinor beyond int was cast to int.
  const std::string xml = "<OpenDRIVE>\n<header revMajor=\"1\" revMinor=\"6.55556e+14\"/>\n" +
                          std::string(kRoadHead).substr(std::string("<OpenDRIVE>\n").size()) +
                          "      <geometry s=\"0\" x=\"0\" y=\"0\" hdg=\"0\" length=\"10\"><line/></geometry>\n" +
                          kRoadTail;
  auto r = cf::io::read_opendrive_string(xml, "rev.xodr", OpenDriveOptions{});
  ASSERT_FALSE(r.ok());
  bool found = false;
  for (const auto& d : r.diagnostics())
    found = found || (d.message == "attribute 'revMinor' must be an integer in [0, 1000]" && d.line == 2);
  EXPECT_TRUE(found) << cf::format_diagnostic(r.diagnostics()[0]);
}

TEST(OpenDriveErrors, MutatedEsminiRoadLengthIsAnErrorNotAMinutesLongRun) {
  std::ifstream in(kEsmini + "fabriksgatan.xodr");
  if (!in) GTEST_SKIP() << "esmini maps not present";
  std::stringstream ss;
  ss << in.rdbuf();
  std::string xml = ss.str();
  const auto road = xml.find("<road ");
  ASSERT_NE(road, std::string::npos);
  const auto k = xml.find(" length=\"", road);
  const auto end = xml.find('"', k + 9);
  xml.replace(k + 9, end - k - 9, "1e9");
  auto r = cf::io::read_opendrive_string(xml, "fabriksgatan.xodr", OpenDriveOptions{});
  ASSERT_FALSE(r.ok());
  bool found = false;
  for (const auto& d : r.diagnostics())
    found = found || (d.message.find("attribute 'length' (1e+09 m) disagrees") != std::string::npos && d.line > 0);
  EXPECT_TRUE(found) << cf::format_diagnostic(r.diagnostics()[0]);
}

// ---------------------------------------------------------------------------------------------------------
// esmini sample maps (counts verified by reading the XML: see the comments).

TEST(OpenDriveEsmini, E6mini) {
  const auto odr = read_ok(kEsmini + "e6mini.xodr");
  EXPECT_EQ(odr.roads.size(), 1u);
  EXPECT_TRUE(odr.junctions.empty());
  const auto& road = odr.roads.at("0");
  int ppoly = 0, line = 0;
  for (const auto& g : road.plan_view.geometries) {
    ppoly += g.kind == cf::io::odr::GeometryKind::kParamPoly3;
    line += g.kind == cf::io::odr::GeometryKind::kLine;
  }
  EXPECT_EQ(ppoly, 16);
  EXPECT_EQ(line, 1);
  // The last geometry (a 10 m line) ends the road: the reference line is continuous at every joint.
  for (std::size_t i = 1; i < road.plan_view.geometries.size(); ++i) {
    const auto& prev = road.plan_view.geometries[i - 1];
    const auto& g = road.plan_view.geometries[i];
    EXPECT_LT((cf::io::odr::evaluate(prev, prev.length_m).pose.position - Eigen::Vector2d(g.x_m, g.y_m)).norm(), 0.01) << i;
  }
  const auto m = cf::io::to_scene_map(odr, OpenDriveOptions{});
  ASSERT_EQ(m.lanes.size(), 14u);  // left 1..7, right -1..-7: 6 driving, 6 border, 2 stop
  std::map<cf::scene::LaneType, int> types;
  for (const auto& l : m.lanes) ++types[l.type];
  EXPECT_EQ(types[cf::scene::LaneType::kDriving], 6);
  EXPECT_EQ(types[cf::scene::LaneType::kOther], 6);
  EXPECT_EQ(types[cf::scene::LaneType::kShoulder], 2);
  EXPECT_EQ(m.drivable.size(), 6u);
  // The road heads north: right lanes drive +y. Their "broken" borders carry laneChange="none".
  const auto& l2 = lane(m, "road:0/sec:0/lane:-2");
  EXPECT_GT(l2.centerline.back().y() - l2.centerline.front().y(), 1000.0);
  EXPECT_EQ(l2.right.marking, MarkingType::kSolid);
  EXPECT_EQ(lane(m, "road:0/sec:0/lane:2").right.marking, MarkingType::kSolid);
  EXPECT_TRUE(m.signals.empty());
  EXPECT_TRUE(m.crosswalks.empty());
}

TEST(OpenDriveEsmini, Fabriksgatan) {
  const auto odr = read_ok(kEsmini + "fabriksgatan.xodr");
  EXPECT_EQ(odr.roads.size(), 16u);  // 4 approach roads (0..3) + 12 connecting roads (5..16)
  ASSERT_EQ(odr.junctions.size(), 1u);
  EXPECT_EQ(odr.junctions.at("4").connections.size(), 12u);
  const auto m = cf::io::to_scene_map(odr, OpenDriveOptions{});
  // 4 x 6 lanes on approach roads, 8 connecting roads with 1 lane, 4 with 3 (driving, border, sidewalk).
  ASSERT_EQ(m.lanes.size(), 44u);
  std::map<cf::scene::LaneType, int> types;
  int in_junction = 0;
  for (const auto& l : m.lanes) {
    ++types[l.type];
    if (l.junction_id) {
      ++in_junction;
      EXPECT_EQ(*l.junction_id, "junction:4");
    }
  }
  EXPECT_EQ(types[cf::scene::LaneType::kDriving], 20);
  EXPECT_EQ(types[cf::scene::LaneType::kSidewalk], 12);
  EXPECT_EQ(types[cf::scene::LaneType::kOther], 12);
  EXPECT_EQ(in_junction, 20);
  ASSERT_EQ(m.zones.size(), 1u);
  EXPECT_EQ(m.zones[0].id, "junction:4");
  // Turns from the heading change: road 5 is a left arc (+0.108 1/m over 14.7 m), road 8 a right arc,
  // road 7 a near-straight paramPoly3.
  EXPECT_EQ(lane(m, "road:5/sec:0/lane:-1").turn, std::optional<std::string>("left"));
  EXPECT_EQ(lane(m, "road:8/sec:0/lane:-1").turn, std::optional<std::string>("right"));
  EXPECT_EQ(lane(m, "road:7/sec:0/lane:-1").turn, std::optional<std::string>("straight"));
  // Road 1 lane 1 drives towards the junction at road 1's start: three movements leave it.
  EXPECT_EQ(lane(m, "road:1/sec:0/lane:1").successors,
            (std::vector<std::string>{"road:5/sec:0/lane:-1", "road:6/sec:0/lane:-1", "road:7/sec:0/lane:-1"}));
  EXPECT_EQ(lane(m, "road:5/sec:0/lane:-1").successors, (std::vector<std::string>{"road:0/sec:0/lane:-1"}));
  EXPECT_EQ(lane(m, "road:13/sec:0/lane:-1").successors, (std::vector<std::string>{"road:2/sec:0/lane:1"}));
  expect_closed_topology(m);
}

}  // namespace

// The CARLA town light pattern: the <signal> selects no lane, its <signalReference> on the connecting road
// names lane 1 with an orientation against its travel; the light controls that lane and stops it at its entry.
TEST(OpenDriveSignals, CarlaReferenceOnConnectingRoadGivesEntryStopLine) {
  const auto m = cf::io::to_scene_map(read_ok(kData + "carla_signal_refs.xodr"), OpenDriveOptions{});
  ASSERT_EQ(m.signals.size(), 1u);
  EXPECT_EQ(m.signals[0].id, "signal:7");
  EXPECT_EQ(m.signals[0].controlled_lanes, (std::vector<std::string>{"road:2/sec:0/lane:1"}));
  ASSERT_EQ(m.stop_lines.size(), 1u);
  const auto& sl = m.stop_lines[0];
  EXPECT_EQ(sl.id, "stop:7/road:2");
  EXPECT_EQ(sl.control, cf::scene::StopControl::kSignal);
  EXPECT_EQ(sl.signal_id, std::optional<std::string>("signal:7"));
  // The approach lane (so the stop-line rule sees the ego coming) and the connecting lane it enters.
  EXPECT_EQ(sl.lane_ids, (std::vector<std::string>{"road:1/sec:0/lane:-1", "road:2/sec:0/lane:1"}));
  ASSERT_EQ(sl.line.size(), 2u);
  EXPECT_NEAR(sl.line[0].x(), 50.0, 1e-9);  // the entry of road 2's lane 1 (its end in s: it travels -s)
  EXPECT_NEAR(sl.line[1].x(), 50.0, 1e-9);
  EXPECT_NEAR(std::min(sl.line[0].y(), sl.line[1].y()), -3.5, 1e-9);
  EXPECT_NEAR(std::max(sl.line[0].y(), sl.line[1].y()), 0.0, 1e-9);
}
