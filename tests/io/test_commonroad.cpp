// CommonRoad reader: parsing of every element kind (hand-made files of tests/data/commonroad, written by
// make_scenarios.py), malformed files with their exact diagnostics, traffic-light states against a brute-force
// timeline, the converted map and scenes (egos, decision steps, history, future, agents, signals, stop
// lines, route), and the shared US101 sample end to end.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "cf/io/commonroad.hpp"
#include "cf/io/native_scene.hpp"

namespace {

using cf::io::CommonRoadConverter;
using cf::io::CommonRoadOptions;
using cf::scene::Scene;
using cf::scene::SignalState;
using cf::Polyline2;

const std::string kData = std::string(CF_TEST_DATA_DIR) + "/commonroad/";

cf::io::CommonRoadScenario parse_ok(const std::string& name) {
  auto r = cf::io::read_commonroad_file(kData + name);
  EXPECT_TRUE(r.ok()) << (r.diagnostics().empty() ? "" : cf::format_diagnostic(r.diagnostics().front()));
  return r.ok() ? r.value() : cf::io::CommonRoadScenario{};
}

struct ConvRun {
  std::vector<Scene> scenes;
  std::vector<cf::Diagnostic> diags;
  cf::io::CommonRoadStats stats;
  bool ok = false;
};

ConvRun convert(const std::string& name, CommonRoadOptions opt = {}) {
  CommonRoadConverter conv(opt);
  ConvRun r;
  r.ok = conv.convert_file(
      kData + name, [&](Scene&& s) { r.scenes.push_back(std::move(s)); return true; },
      [&](const cf::Diagnostic& d) { r.diags.push_back(d); });
  r.stats = conv.stats();
  return r;
}

ConvRun convert_parsed(const cf::io::CommonRoadScenario& sc, CommonRoadOptions opt = {}) {
  CommonRoadConverter conv(opt);
  ConvRun r;
  r.ok = conv.convert(
      sc, [&](Scene&& s) { r.scenes.push_back(std::move(s)); return true; },
      [&](const cf::Diagnostic& d) { r.diags.push_back(d); });
  r.stats = conv.stats();
  return r;
}

const Scene& scene(const ConvRun& r, const std::string& id) {
  for (const auto& s : r.scenes)
    if (s.id == id) return s;
  throw std::runtime_error("no scene " + id);
}

const cf::scene::Lane& lane(const cf::scene::Map& m, const std::string& id) {
  const auto* l = m.find_lane(id);
  if (!l) throw std::runtime_error("no lane " + id);
  return *l;
}

// ---------------------------------------------------------------------------------------------------------
// Parsing

TEST(CommonRoadParse, Urban2020aHoldsEveryElementKind) {
  auto r = cf::io::read_commonroad_file(kData + "urban_2020a.xml");
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r.diagnostics().empty()) << cf::format_diagnostic(r.diagnostics().front());
  const auto& sc = r.value();
  EXPECT_EQ(sc.version, "2020a");
  EXPECT_EQ(sc.country, "DEU");
  EXPECT_EQ(sc.step_us, 100000);
  EXPECT_EQ(sc.tags, (std::vector<std::string>{"urban", "intersection"}));
  ASSERT_EQ(sc.lanelets.size(), 9u);
  const auto* l2 = sc.find_lanelet(2);
  ASSERT_TRUE(l2 && l2->adjacent_left && l2->adjacent_right);
  EXPECT_EQ(l2->adjacent_left->ref, 3);
  EXPECT_FALSE(l2->adjacent_left->same_direction);  // opposite-direction neighbour
  EXPECT_TRUE(l2->adjacent_right->same_direction);
  EXPECT_EQ(l2->left.marking, "broad_solid");
  const auto* l4 = sc.find_lanelet(4);
  ASSERT_TRUE(l4 && l4->stop_line);
  EXPECT_TRUE(l4->stop_line->points.empty());  // a stop line without points
  EXPECT_EQ(l4->stop_line->light_refs, (std::vector<std::int64_t>{200}));
  const auto* l5 = sc.find_lanelet(5);
  ASSERT_TRUE(l5 && l5->stop_line);
  ASSERT_EQ(l5->stop_line->points.size(), 2u);
  EXPECT_EQ(l5->stop_line->points[0], Eigen::Vector2d(148, 3.5));
  EXPECT_TRUE(sc.find_lanelet(6)->has_type("sidewalk"));
  EXPECT_TRUE(sc.find_lanelet(7)->has_type("crosswalk"));
  ASSERT_EQ(sc.signs.size(), 2u);
  EXPECT_EQ(sc.signs[1].elements[0].sign_id, "274");
  EXPECT_EQ(sc.signs[1].elements[0].additional_values, (std::vector<std::string>{"13.89"}));
  ASSERT_EQ(sc.lights.size(), 1u);
  EXPECT_EQ(sc.lights[0].time_offset_steps, 7);
  ASSERT_EQ(sc.lights[0].cycle.size(), 3u);
  EXPECT_EQ(sc.lights[0].cycle[1].color, "green");
  EXPECT_EQ(sc.lights[0].cycle[1].duration_steps, 30);
  ASSERT_EQ(sc.intersections.size(), 1u);
  EXPECT_EQ(sc.intersections[0].incomings[0].successors_straight, (std::vector<std::int64_t>{8}));
  EXPECT_EQ(sc.intersections[0].crossing_lanelets, (std::vector<std::int64_t>{7}));
  ASSERT_EQ(sc.obstacles.size(), 4u);
  const auto* car = sc.find_obstacle(100);
  ASSERT_TRUE(car);
  EXPECT_TRUE(car->is_dynamic);
  EXPECT_EQ(car->states.size(), 81u);  // initial state at step 0 + 80 trajectory states
  EXPECT_EQ(car->first_step(), 0);
  EXPECT_EQ(car->last_step(), 80);
  EXPECT_DOUBLE_EQ(*car->states[5].velocity_mps, 10.0);
  const auto* ped = sc.find_obstacle(102);
  ASSERT_TRUE(ped);
  EXPECT_EQ(ped->shapes[0].kind, cf::io::CrShape::Kind::kCircle);
  EXPECT_EQ(ped->first_step(), 10);
  EXPECT_FALSE(sc.find_obstacle(110)->is_dynamic);
  ASSERT_EQ(sc.planning_problems.size(), 1u);
  EXPECT_EQ(sc.planning_problems[0].goals[0].lanelets, (std::vector<std::int64_t>{5}));
  EXPECT_EQ(*sc.planning_problems[0].goals[0].time_start, 60);
  EXPECT_EQ(sc.step_span(), (std::pair<std::int64_t, std::int64_t>{0, 80}));
}

TEST(CommonRoadParse, Version2018bObstaclesWithRoleAndSpeedLimits) {
  const auto sc = parse_ok("highway_2018b.xml");
  EXPECT_EQ(sc.version, "2018b");
  EXPECT_EQ(sc.tags, (std::vector<std::string>{"highway", "multi_lane"}));  // root tags attribute
  EXPECT_DOUBLE_EQ(*sc.find_lanelet(10)->speed_limit_mps, 30.0);
  ASSERT_EQ(sc.obstacles.size(), 3u);
  EXPECT_TRUE(sc.find_obstacle(20)->is_dynamic);
  EXPECT_FALSE(sc.find_obstacle(21)->is_dynamic);  // <role>static</role>
  EXPECT_EQ(sc.find_obstacle(21)->states.size(), 1u);
  // No <initialState>: the trajectory's first state (step 0) is the initial one.
  EXPECT_EQ(sc.find_obstacle(22)->first_step(), 0);
  EXPECT_EQ(sc.find_obstacle(22)->states.size(), 51u);
  EXPECT_EQ(sc.find_obstacle(22)->shapes[0].center, Eigen::Vector2d(0.5, 0.0));
  EXPECT_TRUE(sc.planning_problems.empty());
}

TEST(CommonRoadParse, UnknownElementsAreCountedAndReportedOncePerKind) {
  auto r = cf::io::read_commonroad_file(kData + "unknown_elements.xml");
  ASSERT_TRUE(r.ok());
  const auto& d = r.diagnostics();
  ASSERT_EQ(d.size(), 3u);
  for (const auto& x : d) EXPECT_EQ(x.severity, cf::Severity::kWarning);
  // In document order: the first <fooBar> (lanelet 1), <bazQux> (lanelet 2), <occupancySet>.
  EXPECT_EQ(d[0].message, "unknown element <fooBar> in <lanelet>: 2 ignored (reported once)");
  EXPECT_EQ(d[0].field, "/commonRoad/lanelet[@id=1]/fooBar");
  EXPECT_EQ(d[0].line, 34);
  EXPECT_EQ(d[1].message, "unknown element <bazQux> in <lanelet>: 1 ignored (reported once)");
  EXPECT_NE(d[2].message.find("occupancySet"), std::string::npos);
  EXPECT_EQ(r.value().unsupported.at("unknown element <fooBar> in <lanelet>").count, 2);
}

struct BadCase {
  const char* file;
  int line;
  const char* field;
  const char* message;
};

class CommonRoadMalformed : public ::testing::TestWithParam<BadCase> {};

TEST_P(CommonRoadMalformed, ExactDiagnostic) {
  const BadCase& c = GetParam();
  auto r = cf::io::read_commonroad_file(kData + c.file);
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.diagnostics().size(), 1u) << cf::format_diagnostic(r.diagnostics()[1]);
  const auto& d = r.diagnostics().front();
  EXPECT_EQ(d.severity, cf::Severity::kError);
  EXPECT_EQ(d.file, kData + c.file);
  EXPECT_EQ(d.line, c.line);
  EXPECT_EQ(d.field, c.field);
  EXPECT_EQ(d.message, c.message);
}

INSTANTIATE_TEST_SUITE_P(
    Files, CommonRoadMalformed,
    ::testing::Values(
        BadCase{"bad_number.xml", 10, "/commonRoad/lanelet[@id=1]/leftBound/point[2]/x", "expected a number, got \"abc\""},
        BadCase{"bad_ref.xml", 34, "/commonRoad/lanelet[@id=1]/successor",
                "reference to lanelet 99, which does not exist"},
        BadCase{"bad_xml.xml", 33, "", "invalid XML: Start-end tags mismatch"},
        BadCase{"bad_version.xml", 2, "/commonRoad",
                "unsupported commonRoadVersion \"2025z\" (this reader supports 2018b and 2020a)"},
        BadCase{"bad_trajectory.xml", 79, "/commonRoad/dynamicObstacle[@id=31]/trajectory/state[2]",
                "time step 1 does not follow 2 (states must be in increasing time)"},
        BadCase{"bad_duplicate_id.xml", 36, "/commonRoad/lanelet[@id=1]",
                "duplicate id 1 (ids are unique across all elements)"}),
    [](const ::testing::TestParamInfo<BadCase>& i) {
      std::string n = i.param.file;
      return n.substr(0, n.find('.'));
    });

TEST(CommonRoadParse, MissingFileAndWrongRoot) {
  auto r = cf::io::read_commonroad_file(kData + "does_not_exist.xml");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.diagnostics().front().message, "cannot open file");
  auto w = cf::io::parse_commonroad("<?xml version=\"1.0\"?>\n<OpenDRIVE/>\n", "x.xml");
  ASSERT_FALSE(w.ok());
  EXPECT_EQ(w.diagnostics().front().line, 2);
  EXPECT_EQ(w.diagnostics().front().message, "root element is <OpenDRIVE>, expected <commonRoad>");
  EXPECT_TRUE(cf::io::looks_like_commonroad_file(kData + "urban_2020a.xml"));
  EXPECT_FALSE(cf::io::looks_like_commonroad_file(std::string(CF_TEST_DATA_DIR) + "/bench2drive/Town99.xodr"));
}

// ---------------------------------------------------------------------------------------------------------
// Traffic lights

TEST(CommonRoadTrafficLight, OffsetCycleByHand) {
  const auto sc = parse_ok("urban_2020a.xml");
  const auto& tl = sc.lights[0];  // red 20, green 30, yellow 5, offset 7 (period 55)
  EXPECT_EQ(cf::io::traffic_light_state(tl, 7), SignalState::kRed);
  EXPECT_EQ(cf::io::traffic_light_state(tl, 26), SignalState::kRed);
  EXPECT_EQ(cf::io::traffic_light_state(tl, 27), SignalState::kGreen);
  EXPECT_EQ(cf::io::traffic_light_state(tl, 56), SignalState::kGreen);
  EXPECT_EQ(cf::io::traffic_light_state(tl, 57), SignalState::kYellow);
  EXPECT_EQ(cf::io::traffic_light_state(tl, 62), SignalState::kRed);
  EXPECT_EQ(cf::io::traffic_light_state(tl, 6), SignalState::kYellow);  // before the offset: the previous cycle
  EXPECT_EQ(cf::io::traffic_light_state(tl, 0), SignalState::kGreen);   // (0 - 7) mod 55 = 48
  cf::io::CrTrafficLight off = tl;
  off.active = false;
  EXPECT_EQ(cf::io::traffic_light_state(off, 30), SignalState::kOff);
}

// Property: the state equals a brute-force timeline that lays the cycle out again and again from the offset,
// backwards and forwards.
TEST(CommonRoadTrafficLight, MatchesBruteForceTimeline) {
  std::mt19937_64 rng(15);
  const char* colors[] = {"red", "redYellow", "green", "yellow"};
  const SignalState expect_of[] = {SignalState::kRed, SignalState::kRed, SignalState::kGreen, SignalState::kYellow};
  for (int trial = 0; trial < 200; ++trial) {
    cf::io::CrTrafficLight l;
    const int n = 1 + static_cast<int>(rng() % 4);
    std::vector<SignalState> one;
    for (int k = 0; k < n; ++k) {
      const int c = static_cast<int>(rng() % 4);
      const std::int64_t dur = 1 + static_cast<std::int64_t>(rng() % 40);
      l.cycle.push_back({dur, colors[c]});
      for (std::int64_t s = 0; s < dur; ++s) one.push_back(expect_of[c]);
    }
    l.time_offset_steps = static_cast<std::int64_t>(rng() % 300) - 150;
    const auto period = static_cast<std::int64_t>(one.size());
    for (std::int64_t step = -400; step <= 400; step += 3) {
      // Walk from the offset to the step one step at a time.
      std::int64_t pos = 0;
      for (std::int64_t k = l.time_offset_steps; k < step; ++k) pos = (pos + 1) % period;
      for (std::int64_t k = l.time_offset_steps; k > step; --k) pos = (pos + period - 1) % period;
      ASSERT_EQ(cf::io::traffic_light_state(l, step), one[static_cast<std::size_t>(pos)])
          << "trial " << trial << " step " << step << " offset " << l.time_offset_steps;
    }
  }
}

// ---------------------------------------------------------------------------------------------------------
// Map

TEST(CommonRoadMap, LanesMarkingsNeighboursAndSurfaces) {
  const auto sc = parse_ok("urban_2020a.xml");
  std::vector<cf::Diagnostic> notes;
  const cf::scene::Map m = cf::io::commonroad_map(sc, &notes);
  EXPECT_TRUE(notes.empty());
  EXPECT_EQ(m.name, "DEU_Test-1_1_T-1");
  ASSERT_EQ(m.lanes.size(), 8u);  // 9 lanelets, the crosswalk is not a lane
  const auto& l1 = lane(m, "1");
  EXPECT_EQ(l1.centerline, (Polyline2{{0, -1.75}, {50, -1.75}, {100, -1.75}}));
  EXPECT_EQ(l1.left.marking, cf::scene::MarkingType::kDashed);
  EXPECT_EQ(l1.right.marking, cf::scene::MarkingType::kSolid);
  EXPECT_EQ(l1.successors, (std::vector<std::string>{"4"}));
  EXPECT_DOUBLE_EQ(*l1.speed_limit_mps, 13.89);  // sign 301 (DE 274)
  const auto& l2 = lane(m, "2");
  ASSERT_TRUE(l2.left_neighbor);
  EXPECT_EQ(l2.left_neighbor->lane_id, "3");
  EXPECT_FALSE(l2.left_neighbor->same_direction);
  EXPECT_EQ(l2.left.marking, cf::scene::MarkingType::kSolid);  // broad_solid
  // The opposite lane runs -x; its left bound is lane 2's left bound reversed.
  const auto& l3 = lane(m, "3");
  EXPECT_EQ(l3.centerline.front(), Eigen::Vector2d(100, 5.25));
  EXPECT_EQ(l3.centerline.back(), Eigen::Vector2d(0, 5.25));
  EXPECT_EQ(l3.left.polyline.front(), l2.left.polyline.back());
  EXPECT_EQ(lane(m, "6").type, cf::scene::LaneType::kSidewalk);
  EXPECT_EQ(lane(m, "9").type, cf::scene::LaneType::kBiking);
  // No marking and no neighbour: a road edge (not permitted).
  EXPECT_EQ(lane(m, "9").left.marking, cf::scene::MarkingType::kRoadEdge);
  EXPECT_EQ(lane(m, "8").junction_id, std::optional<std::string>("intersection:400"));
  EXPECT_EQ(lane(m, "8").turn, std::optional<std::string>("straight"));
  ASSERT_EQ(m.zones.size(), 1u);
  EXPECT_EQ(m.zones[0].id, "intersection:400");
  ASSERT_EQ(m.crosswalks.size(), 1u);
  EXPECT_EQ(m.crosswalks[0].id, "crosswalk:7");
  // Drivable: lanelets 1, 2, 3, 4, 5, 8 (not the sidewalk, crosswalk or bicycle lane).
  ASSERT_EQ(m.drivable.size(), 6u);
  // Lanelet 1 (0..100 x -3.5..0) is widened 5 cm towards its left neighbour and lengthened 5 cm towards lanelet 4.
  double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9, area = 0;
  for (const auto& d : m.drivable) {
    bool in1 = true;
    for (const auto& v : d.outer.vertices) in1 = in1 && v.x() < 100.1 && v.y() < 0.1 && v.y() > -3.6 && v.x() < 101;
    if (!in1) continue;
    const auto& v = d.outer.vertices;
    for (std::size_t i = 0; i < v.size(); ++i) {
      xmin = std::min(xmin, v[i].x()), xmax = std::max(xmax, v[i].x()), ymin = std::min(ymin, v[i].y()), ymax = std::max(ymax, v[i].y());
      area += v[i].x() * v[(i + 1) % v.size()].y() - v[(i + 1) % v.size()].x() * v[i].y();
    }
  }
  EXPECT_DOUBLE_EQ(xmin, 0.0);
  EXPECT_NEAR(xmax, 100.05, 1e-12);
  EXPECT_NEAR(ymax, 0.05, 1e-12);
  EXPECT_DOUBLE_EQ(ymin, -3.5);
  EXPECT_GT(area, 0.0);  // counter-clockwise
  // Stop lines: without points at the lanelet end (light 200), with points (stop sign 300).
  ASSERT_EQ(m.stop_lines.size(), 2u);
  EXPECT_EQ(m.stop_lines[0].id, "stop:4");
  EXPECT_EQ(m.stop_lines[0].line, (Polyline2{{150, 0}, {150, -3.5}}));
  EXPECT_EQ(m.stop_lines[0].control, cf::scene::StopControl::kSignal);
  EXPECT_EQ(m.stop_lines[0].signal_id, std::optional<std::string>("tl:200"));
  EXPECT_EQ(m.stop_lines[1].line, (Polyline2{{148, 3.5}, {148, 0}}));
  EXPECT_EQ(m.stop_lines[1].control, cf::scene::StopControl::kStopSign);
  ASSERT_EQ(m.signals.size(), 1u);
  EXPECT_EQ(m.signals[0].controlled_lanes, (std::vector<std::string>{"4"}));
}

// Unequal point counts: the centreline is the mean of both bounds resampled at equal arc-length fractions.
TEST(CommonRoadMap, CentrelineOfBoundsWithUnequalPointCounts) {
  std::string text =
      "<?xml version=\"1.0\"?>\n<commonRoad commonRoadVersion=\"2020a\" benchmarkID=\"ZAM_T-1_1_T-1\" timeStepSize=\"0.1\">\n"
      "<lanelet id=\"1\"><leftBound>"
      "<point><x>0</x><y>2</y></point><point><x>10</x><y>2</y></point><point><x>20</x><y>2</y></point>"
      "<point><x>40</x><y>2</y></point><lineMarking>solid</lineMarking></leftBound><rightBound>"
      "<point><x>0</x><y>0</y></point><point><x>40</x><y>0</y></point><lineMarking>solid</lineMarking></rightBound>"
      "<laneletType>urban</laneletType></lanelet>\n</commonRoad>\n";
  auto r = cf::io::parse_commonroad(text, "unequal.xml");
  ASSERT_TRUE(r.ok());
  const auto m = cf::io::commonroad_map(r.value());
  const auto& cl = lane(m, "1").centerline;
  ASSERT_EQ(cl.size(), 4u);
  for (std::size_t i = 0; i < cl.size(); ++i) {
    EXPECT_NEAR(cl[i].x(), 40.0 * static_cast<double>(i) / 3.0, 1e-12);
    EXPECT_NEAR(cl[i].y(), 1.0, 1e-12);
  }
}

// ---------------------------------------------------------------------------------------------------------
// Scenes

TEST(CommonRoadConvert, PlanningProblemEgoUsesTheMatchingObstacleTrack) {
  const ConvRun r = convert("urban_2020a.xml");
  ASSERT_TRUE(r.ok);
  // Obstacle 100 stands at the planning problem's initial state: steps 15..40 have 1.5 s / 4.0 s.
  ASSERT_EQ(r.scenes.size(), 26u);
  EXPECT_EQ(r.stats.egos, 1);
  EXPECT_EQ(r.stats.decision_steps, 81);
  EXPECT_EQ(r.stats.skipped.at("insufficient_history"), 15);
  EXPECT_EQ(r.stats.skipped.at("insufficient_future"), 40);
  EXPECT_EQ(r.scenes.front().id, "urban_2020a_500_00015");
  EXPECT_EQ(r.scenes.back().id, "urban_2020a_500_00040");
  const Scene& s = scene(r, "urban_2020a_500_00020");
  EXPECT_EQ(s.source, "commonroad");
  EXPECT_EQ(s.t0_us, 2'000'000);
  EXPECT_EQ(s.meta.at("planning_problem_id"), "500");
  EXPECT_EQ(s.meta.at("ego_obstacle_id"), "100");
  EXPECT_DOUBLE_EQ(s.ego.footprint.length_m, 4.5);
  EXPECT_DOUBLE_EQ(s.ego.footprint.width_m, 1.8);
  // History at -1.5, -1.0, -0.5, 0 s: steps 5, 10, 15, 20 (x = 10 + k).
  ASSERT_EQ(s.ego.history.size(), 4u);
  const std::int64_t times[] = {-1'500'000, -1'000'000, -500'000, 0};
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(s.ego.history[k].t_us, times[k]);
    EXPECT_DOUBLE_EQ(s.ego.history[k].pose.position.x(), 10.0 + 5.0 + 5.0 * k);
    EXPECT_DOUBLE_EQ(s.ego.history[k].speed_mps, 10.0);
  }
  ASSERT_TRUE(s.ego.expert_future);
  ASSERT_EQ(s.ego.expert_future->size(), 40u);  // 0.1 .. 4.0 s at the file's rate
  EXPECT_EQ(s.ego.expert_future->t_us.back(), 4'000'000);
  EXPECT_DOUBLE_EQ(s.ego.expert_future->pose.back().position.x(), 70.0);
  EXPECT_DOUBLE_EQ(s.ego.expert_future->pose.back().position.y(), 1.75);  // after the lane change
  // Agents: the ego's obstacle is not one; the pedestrian is present at step 20; the static car always.
  EXPECT_EQ(s.find_agent("100"), nullptr);
  ASSERT_NE(s.find_agent("101"), nullptr);
  ASSERT_NE(s.find_agent("102"), nullptr);
  const auto& ped = *s.find_agent("102");
  EXPECT_EQ(ped.cls, cf::scene::AgentClass::kPedestrian);
  EXPECT_DOUBLE_EQ(ped.length_m, 0.6);  // the circle's bounding box
  EXPECT_EQ(ped.trajectory.t_us.front(), -1'000'000);  // its track starts at step 10
  EXPECT_TRUE(ped.predicted);                          // and ends at step 30: extended to 4.0 s
  EXPECT_EQ(ped.trajectory.t_us.back(), 4'000'000);
  const auto& truck = *s.find_agent("101");
  EXPECT_FALSE(truck.predicted);
  EXPECT_EQ(truck.trajectory.t_us.front(), -1'500'000);
  EXPECT_EQ(truck.trajectory.size(), 56u);
  EXPECT_DOUBLE_EQ(truck.trajectory.pose[15].position.x(), 40.0 + 0.8 * 20);
  EXPECT_EQ(s.find_agent("110")->cls, cf::scene::AgentClass::kStaticObstacle);
  // Signal states over the window (offset 7): yellow at step 5, red from 7, green from 27, yellow from 57.
  ASSERT_EQ(s.map.signals.size(), 1u);
  const auto& ph = s.map.signals[0].states;
  ASSERT_EQ(ph.size(), 4u);
  EXPECT_EQ(ph[0].t_us, -1'500'000);
  EXPECT_EQ(ph[0].state, SignalState::kYellow);
  EXPECT_EQ(ph[1].t_us, -1'300'000);
  EXPECT_EQ(ph[1].state, SignalState::kRed);
  EXPECT_EQ(ph[2].t_us, 700'000);
  EXPECT_EQ(ph[2].state, SignalState::kGreen);
  EXPECT_EQ(ph[3].t_us, 3'700'000);
  EXPECT_EQ(ph[3].state, SignalState::kYellow);
  // Route: the lanelets of the recorded future, the lane change as a command.
  EXPECT_EQ(s.route.lane_ids, (std::vector<std::string>{"1", "2"}));
  ASSERT_EQ(s.route.commands.size(), 1u);
  EXPECT_EQ(s.route.commands[0].command, "change_left");
  EXPECT_EQ(s.meta.at("route_source"), "recorded_future");
  EXPECT_EQ(s.route.polyline.front(), s.ego.current().pose.position);
  // Past the end of the track (x = 90, lanelet 2) the route follows lanelet 2's centreline to its end.
  EXPECT_EQ(s.route.polyline.back(), Eigen::Vector2d(100, 1.75));
}

TEST(CommonRoadConvert, EgoAllEveryStrideAndOrder) {
  CommonRoadOptions opt;
  opt.ego = CommonRoadOptions::EgoMode::kAll;
  opt.every_n_steps = 5;
  const ConvRun r = convert("urban_2020a.xml", opt);
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.stats.egos, 3);  // 100, 101, 102 (110 is static)
  std::vector<std::string> ids;
  for (const auto& s : r.scenes) ids.push_back(s.id);
  // 100: steps 15..40 every 5; 101 (steps 0..60): 15, 20; 102 (10..30): none.
  EXPECT_EQ(ids, (std::vector<std::string>{"urban_2020a_100_00015", "urban_2020a_100_00020", "urban_2020a_100_00025",
                                           "urban_2020a_100_00030", "urban_2020a_100_00035", "urban_2020a_100_00040",
                                           "urban_2020a_101_00015", "urban_2020a_101_00020"}));
  const Scene& s = scene(r, "urban_2020a_101_00015");
  EXPECT_DOUBLE_EQ(s.ego.footprint.length_m, 8.0);
  ASSERT_NE(s.find_agent("100"), nullptr);  // the other car is an agent now
  EXPECT_EQ(s.find_agent("101"), nullptr);
}

TEST(CommonRoadConvert, FallbackWithoutPlanningProblemAndShapeOffset) {
  const ConvRun r = convert("highway_2018b.xml");
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.stats.ego_fallbacks, 1);
  bool noted = false;
  for (const auto& d : r.diags) noted = noted || (d.severity == cf::Severity::kNote && d.message.find("every dynamic obstacle") != std::string::npos);
  EXPECT_TRUE(noted);
  // Obstacle 20 (steps 0..60) gives steps 15..20; obstacle 22 (0..50) none.
  ASSERT_EQ(r.scenes.size(), 6u);
  const Scene& s = scene(r, "highway_2018b_20_00015");
  EXPECT_DOUBLE_EQ(*lane(s.map, "10").speed_limit_mps, 30.0);
  // Obstacle 22's rectangle is centred 0.5 m ahead of its state position.
  const auto& a = *s.find_agent("22");
  EXPECT_DOUBLE_EQ(a.trajectory.pose[15].position.x(), 30.0 + 1.5 * 15 + 0.5);
  EXPECT_EQ(s.find_agent("21")->cls, cf::scene::AgentClass::kStaticObstacle);
}

TEST(CommonRoadConvert, PlanningProblemWithoutTrackInPartialMode) {
  auto sc = parse_ok("urban_2020a.xml");
  sc.planning_problems[0].initial.position = Eigen::Vector2d(5.0, 1.75);  // no obstacle stands there
  CommonRoadOptions strict_opt;
  strict_opt.ego = CommonRoadOptions::EgoMode::kIds;
  strict_opt.ego_ids = {500};
  EXPECT_TRUE(convert_parsed(sc, strict_opt).scenes.empty());  // no history, no future
  CommonRoadOptions opt = strict_opt;
  opt.require_full_history = false;
  opt.require_full_future = false;
  const ConvRun r = convert_parsed(sc, opt);
  ASSERT_EQ(r.scenes.size(), 1u);
  const Scene& s = r.scenes[0];
  EXPECT_EQ(s.id, "urban_2020a_500_00000");
  EXPECT_EQ(s.ego.history.size(), 1u);
  EXPECT_FALSE(s.ego.expert_future);
  EXPECT_DOUBLE_EQ(s.ego.footprint.length_m, 4.508);
  EXPECT_EQ(s.meta.at("route_source"), "planning_problem");
  EXPECT_EQ(s.meta.at("future_complete"), "false");
  EXPECT_NE(std::find(s.route.lane_ids.begin(), s.route.lane_ids.end(), "5"), s.route.lane_ids.end());  // goal lanelet
  ASSERT_NE(s.find_agent("100"), nullptr);
}

// 0.04 s steps (highD rate): 1.5 s is 37.5 steps, so the first decision step is 38 and the history sample at
// -1.5 s is interpolated between steps 0 and 1; users and a yield sign.
TEST(CommonRoadConvert, FortyMillisecondStepsUsersAndYield) {
  const ConvRun r = convert("misc_0p04.xml");
  ASSERT_TRUE(r.ok);
  ASSERT_EQ(r.scenes.size(), 13u);  // steps 38..50 (150 - 100 = 50: 4.0 s of future)
  const Scene& s = r.scenes.front();
  EXPECT_EQ(s.id, "misc_0p04_40_00038");
  EXPECT_EQ(s.t0_us, 1'520'000);
  ASSERT_EQ(s.ego.history.size(), 4u);
  const double x[] = {0.2, 5.2, 10.2, 15.2};  // 10 m/s from x = 0
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(s.ego.history[k].pose.position.x(), x[k], 1e-12) << k;
  ASSERT_TRUE(s.ego.expert_future);
  EXPECT_EQ(s.ego.expert_future->size(), 100u);
  EXPECT_EQ(s.ego.expert_future->t_us.front(), 40'000);
  const auto& l1 = lane(s.map, "1");
  EXPECT_TRUE(l1.bidirectional);
  EXPECT_EQ(l1.type, cf::scene::LaneType::kBidirectional);
  EXPECT_EQ(lane(s.map, "2").type, cf::scene::LaneType::kBiking);  // userOneWay bicycle only
  EXPECT_EQ(s.map.drivable.size(), 2u);                            // lanelets 1 and 3
  ASSERT_EQ(s.map.stop_lines.size(), 1u);
  EXPECT_EQ(s.map.stop_lines[0].control, cf::scene::StopControl::kYield);
  EXPECT_EQ(s.map.stop_lines[0].line, (Polyline2{{130, 0}, {130, -3.5}}));
}

TEST(CommonRoadConvert, UnknownEgoIdIsAnError) {
  CommonRoadOptions opt;
  opt.ego = CommonRoadOptions::EgoMode::kIds;
  opt.ego_ids = {110, 100};  // 110 is static
  const ConvRun r = convert("urban_2020a.xml", opt);
  EXPECT_EQ(r.stats.errors, 1);
  ASSERT_FALSE(r.diags.empty());
  EXPECT_EQ(r.diags[0].message, "--ego 110: no dynamic obstacle or planning problem with this id");
  EXPECT_EQ(r.scenes.size(), 26u);
}

// Every converted scene is valid native input and reads back equal (the convert -> generate pipeline).
TEST(CommonRoadConvert, ScenesRoundTripThroughTheNativeFormat) {
  for (const char* f : {"urban_2020a.xml", "highway_2018b.xml", "USA_US101-4_1_T-1.xml"}) {
    CommonRoadOptions opt;
    opt.every_n_steps = 5;
    const ConvRun r = convert(f, opt);
    ASSERT_FALSE(r.scenes.empty()) << f;
    for (const auto& s : r.scenes) {
      const std::string json = cf::io::write_scene_json(s);
      auto back = cf::io::read_scene_json(json, s.id + ".json");
      ASSERT_TRUE(back.ok()) << s.id << ": " << cf::format_diagnostic(back.diagnostics().front());
      EXPECT_EQ(cf::io::write_scene_json(back.value()), json) << s.id;
    }
  }
}

TEST(CommonRoadConvert, SharedSampleEndToEnd) {
  const ConvRun r = convert("USA_US101-4_1_T-1.xml");
  ASSERT_TRUE(r.ok);
  // Planning problem 458 has no recorded track (its vehicle was removed): every car is an ego in turn.
  EXPECT_EQ(r.stats.ego_fallbacks, 1);
  EXPECT_EQ(r.stats.egos, 22);
  EXPECT_EQ(r.stats.converted, 347);
  EXPECT_EQ(r.scenes.size(), 347u);
  EXPECT_EQ(r.stats.errors, 0);
  for (const auto& s : r.scenes) {
    ASSERT_EQ(s.ego.history.size(), 4u) << s.id;
    ASSERT_TRUE(s.ego.expert_future) << s.id;
    EXPECT_EQ(s.ego.expert_future->t_us.back(), 4'000'000) << s.id;
    EXPECT_EQ(s.map.lanes.size(), 12u) << s.id;  // the 150 m crop keeps the whole section
    EXPECT_FALSE(s.route.lane_ids.empty()) << s.id;
    for (const auto& a : s.agents) EXPECT_LE(a.trajectory.t_us.front(), 0) << s.id << " " << a.id;
  }
  const auto sc = parse_ok("USA_US101-4_1_T-1.xml");
  EXPECT_EQ(sc.lanelets.size(), 12u);
  EXPECT_EQ(sc.obstacles.size(), 22u);
}

// fuzz_commonroad finding (docs/reliability.md): a bound point at x = 501e9 made the lane index of the
// conversion list 10^16 grid cells (a hang). The converter now finishes; the regression input is the fuzzer's.
TEST(CommonRoadFuzzRegression, BoundPointFarAwayDoesNotHangTheConversion) {
  const std::string file = std::string(CF_TEST_DATA_DIR) + "/fuzz/fuzz_commonroad/lanelet_bound_501e9_hang.xml";
  auto sc = cf::io::read_commonroad_file(file);
  ASSERT_TRUE(sc.ok()) << cf::format_diagnostic(sc.diagnostics().front());
  const auto r = convert_parsed(*sc);
  for (const auto& d : r.diags)
    if (d.severity == cf::Severity::kError) EXPECT_FALSE(d.message.empty());
  EXPECT_GT(r.stats.egos, 0);
}

// fuzz_commonroad finding: an obstacle whose states jump from time step 25 to 58 (36 s at timeStepSize 1.1)
// covers the decision times in that gap but has no state within [-1.5 s, 4 s] of them; the converter read the
// first time of the empty window (UBSan: reference binding to a null pointer; a crash in Release). Such an agent
// now starts from its interpolated state at t0 and is extended at constant velocity.
TEST(CommonRoadFuzzRegression, AStateGapAroundTheDecisionTimeStartsFromTheInterpolatedState) {
  const std::string file =
      std::string(CF_TEST_DATA_DIR) + "/fuzz/fuzz_commonroad/dynamic_obstacle_gap_around_t0_empty_window.xml";
  auto sc = cf::io::read_commonroad_file(file);
  ASSERT_TRUE(sc.ok()) << cf::format_diagnostic(sc.diagnostics().front());
  const auto r = convert_parsed(*sc);
  ASSERT_FALSE(r.scenes.empty());
  bool gap_agent_seen = false;
  for (const auto& s : r.scenes)
    for (const auto& a : s.agents) {
      ASSERT_FALSE(a.trajectory.t_us.empty()) << s.id << " agent " << a.id;
      EXPECT_LE(a.trajectory.t_us.front(), 0) << s.id << " agent " << a.id;
      EXPECT_GE(a.trajectory.t_us.back(), 4'000'000) << s.id << " agent " << a.id;
      if (a.predicted && a.trajectory.t_us.front() == 0 && a.trajectory.size() > 1 &&
          a.trajectory.t_us[1] - a.trajectory.t_us[0] == sc->step_us)
        gap_agent_seen = true;
    }
  EXPECT_TRUE(gap_agent_seen);
}

}  // namespace
