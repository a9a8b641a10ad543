// OpenDRIVE reference-line sampling (issue 18): the one-pass evaluation of sorted sample positions against
// pointwise evaluation (brute force), the sampler's curvature probes against `evaluate`, the declared-turn
// guard, and the fuzz_opendrive spiral timeout.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

#include "cf/io/opendrive.hpp"

namespace {

using cf::io::OpenDriveOptions;
using cf::io::odr::Geometry;
using cf::io::odr::GeometryKind;
using cf::io::odr::PlanView;

// A plan view of `n` random geometries: lines, arcs and spirals (curvatures up to 0.3 1/m, some to 1.2 1/m: up to
// the reader's bound of one full turn per 10 m and beyond), with a poly3 and a paramPoly3 now and then.
PlanView random_plan_view(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> len(0.5, 150.0), k(-0.3, 0.3), tight(-1.2, 1.2), pos(-500.0, 500.0),
      hdg(-3.2, 3.2), coef(-0.01, 0.01);
  std::uniform_int_distribution<int> kind(0, 9);
  PlanView pv;
  double s = 0.0;
  for (int i = 0; i < n; ++i) {
    Geometry g;
    g.s0_m = s;
    g.x_m = pos(rng);
    g.y_m = pos(rng);
    g.hdg_rad = hdg(rng);
    g.length_m = len(rng);
    switch (kind(rng)) {
      case 0:
        g.kind = GeometryKind::kLine;
        break;
      case 1:
        g.kind = GeometryKind::kArc;
        g.curvature_1pm = k(rng);
        break;
      case 2:
        g.kind = GeometryKind::kPoly3;
        g.b = coef(rng), g.c = coef(rng), g.d = 0.01 * coef(rng);
        break;
      case 3:
        g.kind = GeometryKind::kParamPoly3;
        g.normalized = true;
        g.bu = g.length_m, g.cv = 10.0 * coef(rng), g.dv = coef(rng);
        break;
      case 4:  // a tight spiral (turn near the bound: 1.2 1/m over up to 150 m is ~90 rad)
        g.kind = GeometryKind::kSpiral;
        g.curv_start_1pm = tight(rng);
        g.curv_end_1pm = tight(rng);
        break;
      default:
        g.kind = GeometryKind::kSpiral;
        g.curv_start_1pm = k(rng);
        g.curv_end_1pm = k(rng);
        break;
    }
    cf::io::odr::prepare(g);  // as the reader does: a poly3 evaluates from its arc-length table
    pv.geometries.push_back(g);
    s += g.length_m;
  }
  return pv;
}

// Sorted sample positions over [-1, total + 1]: random ones, every geometry boundary, repeats.
std::vector<double> random_sorted_s(std::mt19937& rng, const PlanView& pv, int n) {
  const auto& last = pv.geometries.back();
  const double total = last.s0_m + last.length_m;
  std::uniform_real_distribution<double> u(-1.0, total + 1.0);
  std::vector<double> s;
  for (int i = 0; i < n; ++i) s.push_back(u(rng));
  for (const auto& g : pv.geometries) s.push_back(g.s0_m);
  s.push_back(total);
  s.push_back(s[static_cast<std::size_t>(n / 2)]);  // a repeat
  std::sort(s.begin(), s.end());
  return s;
}

TEST(OpenDriveGeometry, EvaluateSortedMatchesPointwiseEvaluation) {
  std::mt19937 rng(18);
  double worst = 0.0;
  int spiral_points = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const PlanView pv = random_plan_view(rng, 1 + trial % 7);
    const std::vector<double> s = random_sorted_s(rng, pv, 400);
    const auto walked = pv.evaluate_sorted(s);
    ASSERT_EQ(walked.size(), s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
      const auto pointwise = pv.evaluate(s[i]);  // brute force: integrated from the geometry's start
      const double d = (walked[i].pose.position - pointwise.pose.position).norm();
      worst = std::max(worst, d);
      ASSERT_LE(d, 1e-9) << "trial " << trial << " s=" << s[i];
      // Heading, curvature and speed are closed forms of ds: equal bit for bit.
      ASSERT_EQ(walked[i].pose.yaw_rad, pointwise.pose.yaw_rad) << "trial " << trial << " s=" << s[i];
      ASSERT_EQ(walked[i].curvature_1pm, pointwise.curvature_1pm);
      ASSERT_EQ(walked[i].speed, pointwise.speed);
      spiral_points += pv.geometries[pv.index_at(s[i])].kind == GeometryKind::kSpiral;
    }
  }
  EXPECT_GT(spiral_points, 10000);  // the property was exercised on spirals, not only on closed forms
  RecordProperty("worst_position_difference_m", std::to_string(worst));
}

// A poly3's arc-length table (prepare) against the brute force it replaces, integrating from u = 0 at every
// evaluation (an unprepared copy): long and short, gentle and steep, positions to 1e-9 m, heading and
// curvature to rounding. The 8 km case also against the parabola's closed-form arc length.
TEST(OpenDriveGeometry, Poly3ArcLengthTableMatchesIntegrationFromTheStart) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> len(0.1, 3000.0), coef(-0.01, 0.01), ds01(0.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 40; ++trial) {
    Geometry raw;
    raw.kind = GeometryKind::kPoly3;
    raw.hdg_rad = 0.3 * trial;
    raw.length_m = trial == 0 ? 8000.0 : len(rng);
    raw.a = coef(rng), raw.b = 10.0 * coef(rng), raw.c = trial == 0 ? 1e-4 : 0.1 * coef(rng);
    raw.d = trial == 0 ? 0.0 : 1e-4 * coef(rng);
    Geometry prepared = raw;
    cf::io::odr::prepare(prepared);
    ASSERT_EQ(prepared.poly3_arc_m.size(), static_cast<std::size_t>(raw.length_m / 2.0) + 1);
    ASSERT_TRUE(raw.poly3_arc_m.empty());
    std::vector<double> ds = {0.0, raw.length_m, 2.0, std::min(raw.length_m, 4.0)};
    for (int i = 0; i < 60; ++i) ds.push_back(ds01(rng) * raw.length_m);
    for (const double d : ds) {
      const auto a = cf::io::odr::evaluate(prepared, d);
      const auto b = cf::io::odr::evaluate(raw, d);
      const double e = (a.pose.position - b.pose.position).norm();
      worst = std::max(worst, e);
      ASSERT_LE(e, 1e-9) << "trial " << trial << " length " << raw.length_m << " ds " << d;
      ASSERT_NEAR(a.pose.yaw_rad, b.pose.yaw_rad, 1e-12);
      ASSERT_NEAR(a.curvature_1pm, b.curvature_1pm, 1e-12);
    }
  }
  // v = c u^2 over 8 km: s(u) = u/2 sqrt(1 + 4c^2u^2) + asinh(2cu) / (4c); the point at s is (u, c u^2).
  Geometry g;
  g.kind = GeometryKind::kPoly3;
  g.length_m = 8000.0;
  g.c = 1e-4;
  cf::io::odr::prepare(g);
  for (const double u : {1.0, 999.0, 2500.5, 4000.0}) {
    const double s = u / 2 * std::sqrt(1 + 4 * g.c * g.c * u * u) + std::asinh(2 * g.c * u) / (4 * g.c);
    const auto r = cf::io::odr::evaluate(g, s);
    EXPECT_NEAR((r.pose.position - Eigen::Vector2d(u, g.c * u * u)).norm(), 0.0, 1e-6) << "u=" << u;
  }
  // Other kinds carry no table.
  Geometry spiral;
  spiral.kind = GeometryKind::kSpiral;
  spiral.length_m = 100.0;
  cf::io::odr::prepare(spiral);
  EXPECT_TRUE(spiral.poly3_arc_m.empty());
  std::ostringstream w;
  w << std::scientific << worst;
  RecordProperty("worst_position_difference_m", w.str());
}

TEST(OpenDriveGeometry, EvaluateSortedRestartsWhenSGoesBack) {
  std::mt19937 rng(7);
  const PlanView pv = random_plan_view(rng, 5);
  std::vector<double> s = random_sorted_s(rng, pv, 50);
  std::vector<double> twice = s;
  twice.insert(twice.end(), s.begin(), s.end());  // up, then from the start again
  const auto a = pv.evaluate_sorted(s);
  const auto b = pv.evaluate_sorted(twice);
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_EQ(b[i].pose.position, a[i].pose.position);
    EXPECT_EQ(b[s.size() + i].pose.position, a[i].pose.position);
  }
}

TEST(OpenDriveGeometry, ShapeAtIsTheCurvatureAndSpeedOfEvaluateBitForBit) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 40; ++trial) {
    const PlanView pv = random_plan_view(rng, 6);
    for (const double s : random_sorted_s(rng, pv, 200)) {
      const auto shape = pv.shape_at(s);
      const auto full = pv.evaluate(s);
      ASSERT_EQ(shape.curvature_1pm, full.curvature_1pm) << s;
      ASSERT_EQ(shape.speed, full.speed) << s;
    }
  }
}

// One road with one geometry (the road's length is the geometry's).
std::string one_geometry_road(const std::string& length, const std::string& shape) {
  return "<OpenDRIVE>\n"
         "  <road id=\"r\" length=\"" + length + "\" junction=\"-1\">\n"
         "    <planView>\n"
         "      <geometry s=\"0\" x=\"0\" y=\"0\" hdg=\"0\" length=\"" + length + "\">" + shape + "</geometry>\n"
         "    </planView>\n"
         "    <lanes><laneSection s=\"0\"><center><lane id=\"0\" type=\"none\"/></center>\n"
         "      <left><lane id=\"1\" type=\"driving\"><width sOffset=\"0\" a=\"3\" b=\"0\" c=\"0\" d=\"0\"/></lane></left>\n"
         "      <right><lane id=\"-1\" type=\"driving\"><width sOffset=\"0\" a=\"3\" b=\"0\" c=\"0\" d=\"0\"/></lane></right>\n"
         "    </laneSection></lanes>\n"
         "  </road>\n"
         "</OpenDRIVE>\n";
}

const cf::Diagnostic* find_turn_error(const cf::Result<cf::io::OpenDriveMap>& r) {
  for (const auto& d : r.diagnostics())
    if (d.message.find("more than a full circle per 10 m") != std::string::npos) return &d;
  return nullptr;
}

TEST(OpenDriveErrors, GeometryTurningBeyondAnyRoadIsAnError) {
  struct Case {
    std::string length, shape, kind;
    double turn;  // integral of |curvature|
  };
  // Beyond one full turn per 10 m of length (2 pi for geometries up to 10 m): rejected.
  for (const Case& c : {Case{"20", "<arc curvature=\"-1\"/>", "arc", 20.0},
                        Case{"5", "<arc curvature=\"1.3\"/>", "arc", 6.5},
                        Case{"10", "<spiral curvStart=\"-10\" curvEnd=\"10\"/>", "spiral", 50.0},  // crosses 0
                        Case{"60", "<spiral curvStart=\"8\" curvEnd=\"0.04\"/>", "spiral", 241.2}}) {
    const auto r = cf::io::read_opendrive_string(one_geometry_road(c.length, c.shape), "turn.xodr", OpenDriveOptions{});
    ASSERT_FALSE(r.ok()) << c.shape;
    const cf::Diagnostic* d = find_turn_error(r);
    ASSERT_NE(d, nullptr) << c.shape << ": " << cf::format_diagnostic(r.diagnostics().front());
    EXPECT_EQ(d->severity, cf::Severity::kError);
    EXPECT_EQ(d->file, "turn.xodr");
    EXPECT_EQ(d->line, 4);  // the <geometry> line
    EXPECT_EQ(d->field, "/OpenDRIVE/road[@id='r']/planView/geometry[0]/" + c.kind);
    std::ostringstream turn;
    turn << " turns through " << c.turn << " rad over its " << c.length << " m";
    EXPECT_NE(d->message.find(turn.str()), std::string::npos) << d->message;
  }
  // Within the bound (the tightest real roads are far inside it): accepted.
  for (const Case& c : {Case{"20", "<arc curvature=\"0.6\"/>", "arc", 12.0},
                        Case{"5", "<arc curvature=\"-1.2\"/>", "arc", 6.0},
                        Case{"10", "<spiral curvStart=\"0\" curvEnd=\"1.25\"/>", "spiral", 6.25},
                        Case{"60", "<spiral curvStart=\"1.2\" curvEnd=\"0.04\"/>", "spiral", 37.2}}) {
    const auto r = cf::io::read_opendrive_string(one_geometry_road(c.length, c.shape), "turn.xodr", OpenDriveOptions{});
    EXPECT_EQ(find_turn_error(r), nullptr) << c.shape;
    EXPECT_TRUE(r.ok()) << c.shape << ": " << cf::format_diagnostic(r.diagnostics().front());
  }
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// fuzz_opendrive finding (sixth session, a timeout over 10 s): a spiral mutated to curvStart="8" over 60 m
// (241 rad of turn) made to_scene_map quadratic: every sample integrated the spiral from its start with a
// panel per 0.1 rad. The reader now rejects the geometry as a declared size beyond any road (file, line,
// geometry); the conversion integrates each geometry once along its sorted samples.
TEST(OpenDriveFuzzRegression, SpiralTurning241RadIsADeclaredSizeErrorNamingTheGeometry) {
  const std::string file = std::string(CF_TEST_DATA_DIR) + "/fuzz/fuzz_opendrive/spiral_sampling_timeout.xodr";
  const auto r = cf::io::read_opendrive_file(file, OpenDriveOptions{});
  ASSERT_FALSE(r.ok());
  const cf::Diagnostic* d = find_turn_error(r);
  ASSERT_NE(d, nullptr) << cf::format_diagnostic(r.diagnostics().front());
  EXPECT_EQ(d->file, file);
  EXPECT_EQ(d->line, 21);
  EXPECT_EQ(d->field, "/OpenDRIVE/road[@id='aliprs']/planView/geometry[0]/spiral");
  EXPECT_NE(d->message.find("<spiral> (curvStart 8, curvEnd 0.04 1/m) turns through 241.2 rad over its 60 m"),
            std::string::npos)
      << d->message;
}

// A declared length beyond any road (found reading the readers for float-to-int casts, eighth session): a
// road and its one poly3 of length 1e12 m ran for hours (the sampler's steps; the poly3's arc-length table
// would need 4 TB; the last step's count overflowed int). Both the road and the geometry are errors naming
// the line; 1,000 km is the bound, and a road at the bound converts (0.6-0.7 s Release for a line, a poly3
// or a spiral).
TEST(OpenDriveFuzzRegression, ALengthBeyondAnyRoadIsAnErrorNamingRoadAndGeometry) {
  const std::string file = std::string(CF_TEST_DATA_DIR) + "/fuzz/fuzz_opendrive/road_length_1e12.xodr";
  const auto r = cf::io::read_opendrive_file(file, OpenDriveOptions{});
  ASSERT_FALSE(r.ok());
  std::vector<std::pair<int, std::string>> got;
  for (const auto& d : r.diagnostics())
    if (d.message.find("is beyond any") != std::string::npos) got.emplace_back(d.line, d.field);
  const std::vector<std::pair<int, std::string>> want = {{2, "/OpenDRIVE/road[@id='r']"},
                                                         {3, "/OpenDRIVE/road[@id='r']/planView/geometry[0]"}};
  EXPECT_EQ(got, want);
  EXPECT_NE(r.diagnostics().front().message.find("attribute 'length' (1e+12 m) is beyond any road (at most 1e+06 m)"),
            std::string::npos)
      << r.diagnostics().front().message;
  // At the bound: accepted, and the poly3 gets its table (500,001 entries).
  std::string xml = read_text(file);
  for (std::size_t k; (k = xml.find("1e12")) != std::string::npos;) xml.replace(k, 4, "1e6");
  const auto ok = cf::io::read_opendrive_string(xml, "long.xodr", OpenDriveOptions{});
  ASSERT_TRUE(ok.ok()) << cf::format_diagnostic(ok.diagnostics().front());
  EXPECT_EQ(ok->roads.at("r").plan_view.geometries.at(0).poly3_arc_m.size(), 500001u);
}

// The same map with the spiral's curvStart just inside the bound (1.2 1/m: 37.2 rad over 60 m, bound 37.7)
// converts, and its outer border lies within the chord tolerance of the pointwise reference line. The
// sampler's step takes the border's curvature as k / max(0.2, 1 - k |t|), about k (1 + k |t|) on real roads;
// here k |t| = 4.2 (a radius of 0.83 m under a 3.5 m lane), where it is 5 k instead of 5.2 k: 4 % over 2 cm.
TEST(OpenDriveFuzzRegression, TheSpiralJustInsideTheBoundConvertsWithinTheChordTolerance) {
  std::string xml = read_text(std::string(CF_TEST_DATA_DIR) + "/fuzz/fuzz_opendrive/spiral_sampling_timeout.xodr");
  const auto k = xml.find("curvStart=\"8\"");
  ASSERT_NE(k, std::string::npos);
  xml.replace(k, 13, "curvStart=\"1.2\"");
  const auto r = cf::io::read_opendrive_string(xml, "spiral.xodr", OpenDriveOptions{});
  ASSERT_TRUE(r.ok()) << cf::format_diagnostic(r.diagnostics().front());
  const OpenDriveOptions opt;
  const auto m = cf::io::to_scene_map(*r, opt);
  const auto& road = r->roads.at("aliprs");
  const auto* right = m.find_lane(cf::io::scene_lane_id("aliprs", 0, -1));
  ASSERT_NE(right, nullptr);
  const auto& line = right->right.polyline;  // the outer border of lane -1, t = -3.5 m (the outer side)
  ASSERT_GT(line.size(), 100u);
  auto distance = [&](const Eigen::Vector2d& p) {
    double best = 1e300;
    for (std::size_t i = 1; i < line.size(); ++i) {
      const Eigen::Vector2d ab = line[i] - line[i - 1];
      const double t = std::clamp((p - line[i - 1]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
      best = std::min(best, (line[i - 1] + t * ab - p).norm());
    }
    return best;
  };
  double worst = 0.0;
  for (double s = 0.0; s <= 60.0; s += 0.05) worst = std::max(worst, distance(road.world(s, -3.5)));
  EXPECT_LE(worst, 1.04 * opt.max_chord_error_m + 1e-6);
}

}  // namespace
