// Bench2Drive clip conversion: history/future assembly on the 60-frame synthetic clip
// (tests/data/bench2drive/make_clips.py), malformed frames, maps, routes and the shared synthetic frames.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "cf/io/bench2drive.hpp"
#include "cf/io/native_scene.hpp"
#include "cf/io/opendrive.hpp"

namespace {

using cf::io::Bench2DriveConverter;
using cf::io::Bench2DriveOptions;
using cf::scene::Scene;
constexpr double kDeg = std::numbers::pi / 180.0;

const std::string kData = std::string(CF_TEST_DATA_DIR) + "/bench2drive/";
const std::string kGood = kData + "Synthetic_Town99_Route7_Weather3";
const std::string kBad = kData + "Bad_Town99_Route8_Weather1";
const std::string kShared = std::string(CF_SHARED_DIR) + "/data/bench2drive-synthetic";

struct ClipRun {
  std::vector<Scene> scenes;
  std::vector<cf::Diagnostic> diags;
  bool ok = false;
  cf::io::Bench2DriveStats stats;
};

ClipRun run(const std::string& clip, Bench2DriveOptions opt = {}, const cf::scene::Map* map = nullptr,
        std::map<std::string, cf::io::LeaderboardRoute> routes = {}) {
  Bench2DriveConverter conv(opt);
  if (map) conv.add_map(map->name, *map);
  if (!routes.empty()) conv.set_routes(std::move(routes));
  ClipRun r;
  r.ok = conv.convert_clip(
      clip, [&](Scene&& s) { r.scenes.push_back(std::move(s)); return true; },
      [&](const cf::Diagnostic& d) { r.diags.push_back(d); });
  r.stats = conv.stats();
  return r;
}

std::vector<cf::Diagnostic> errors_of(const ClipRun& r) {
  std::vector<cf::Diagnostic> out;
  for (const auto& d : r.diags)
    if (d.severity == cf::Severity::kError) out.push_back(d);
  return out;
}

const cf::scene::Agent& agent(const Scene& s, const std::string& id) {
  const auto* a = s.find_agent(id);
  if (!a) throw std::runtime_error("no agent " + id);
  return *a;
}

// Ego actor origin of make_clips.py at frame i (scene frame).
Eigen::Vector2d ego_origin(int i) {
  const double t = 0.1 * i, s = 8.0 * t - 0.25 * t * t;
  return {190.0 + s * std::cos(0.12 * kDeg), -(201.76 + s * std::sin(0.12 * kDeg))};
}

// A hand-built map of road 12 (scene frame): lanes -1/-2 travel +x, lane 1 travels -x, plus a far lane.
cf::scene::Lane straight_lane(const std::string& id, double y_center, bool forward, double x0 = 100, double x1 = 300) {
  cf::scene::Lane l;
  l.id = id;
  const double a = forward ? x0 : x1, b = forward ? x1 : x0, s = forward ? 1.0 : -1.0;
  l.centerline = {{a, y_center}, {b, y_center}};
  l.left.polyline = {{a, y_center + 1.75 * s}, {b, y_center + 1.75 * s}};
  l.right.polyline = {{a, y_center - 1.75 * s}, {b, y_center - 1.75 * s}};
  return l;
}

cf::scene::Map road12_map() {
  cf::scene::Map m;
  m.name = "Town99";
  m.lanes.push_back(straight_lane("l-1", -201.75, true));
  m.lanes.push_back(straight_lane("l-2", -205.25, true));
  m.lanes.push_back(straight_lane("l1", -198.25, false));
  m.lanes.push_back(straight_lane("far", -201.75, true, 1000, 1200));
  m.lanes[0].successors = {"far"};
  m.lanes[0].right_neighbor = cf::scene::Neighbor{"l-2", true};
  return m;
}

// ---------------------------------------------------------------------------------------------------------

TEST(Bench2DriveClip, ParsesClipNames) {
  auto n = cf::io::parse_bench2drive_clip_name("/data/Accident_Town03_Route24816_Weather25/");
  ASSERT_TRUE(n);
  EXPECT_EQ(n->scenario, "Accident");
  EXPECT_EQ(n->town, "Town03");
  EXPECT_EQ(n->route_id, "24816");
  EXPECT_EQ(n->weather_id, "25");
  auto u = cf::io::parse_bench2drive_clip_name("Parking_Exit_Town10HD_Route3_Weather1");
  ASSERT_TRUE(u);
  EXPECT_EQ(u->scenario, "Parking_Exit");
  EXPECT_EQ(u->town, "Town10HD");
  EXPECT_FALSE(cf::io::parse_bench2drive_clip_name("Accident_Town03_Route24816"));
}

TEST(Bench2DriveClip, DecisionFramesNeedFullHistoryAndFuture) {
  const ClipRun r = run(kGood);
  EXPECT_TRUE(r.ok);
  EXPECT_EQ(r.stats.frames_read, 60);
  EXPECT_EQ(r.stats.decision_frames, 60);
  // History needs frame d-15, the future frame d+40: d in 15..19.
  ASSERT_EQ(r.scenes.size(), 5u);
  EXPECT_EQ(r.stats.converted, 5);
  EXPECT_EQ(r.stats.skipped.at("insufficient_history"), 15);
  EXPECT_EQ(r.stats.skipped.at("insufficient_future"), 40);
  EXPECT_EQ(r.scenes.front().id, "Synthetic_Town99_Route7_Weather3_00015");
  EXPECT_EQ(r.scenes.back().id, "Synthetic_Town99_Route7_Weather3_00019");
  EXPECT_TRUE(errors_of(r).empty());
}

TEST(Bench2DriveClip, EveryNFrames) {
  Bench2DriveOptions opt;
  opt.every_n_frames = 5;
  const ClipRun r = run(kGood, opt);
  EXPECT_EQ(r.stats.decision_frames, 12);
  ASSERT_EQ(r.scenes.size(), 1u);
  EXPECT_EQ(r.scenes[0].meta.at("frame"), "15");
}

TEST(Bench2DriveClip, EgoHistoryAndExpertFuture) {
  const ClipRun r = run(kGood);
  ASSERT_FALSE(r.scenes.empty());
  const Scene& s = r.scenes.front();  // d = 15
  EXPECT_EQ(s.source, "bench2drive");
  EXPECT_EQ(s.t0_us, 1'500'000);
  ASSERT_EQ(s.ego.history.size(), 4u);
  const std::int64_t expect_t[4] = {-1'500'000, -1'000'000, -500'000, 0};
  for (int k = 0; k < 4; ++k) {
    const auto& h = s.ego.history[static_cast<std::size_t>(k)];
    EXPECT_EQ(h.t_us, expect_t[k]);
    const Eigen::Vector2d p = ego_origin(5 * k);
    EXPECT_NEAR(h.pose.position.x(), p.x(), 2e-6);
    EXPECT_NEAR(h.pose.position.y(), p.y(), 2e-6);
    EXPECT_NEAR(h.pose.yaw_rad, -0.12 * kDeg, 1e-9);
    EXPECT_NEAR(h.speed_mps, 8.0 - 0.5 * 0.5 * k, 1e-6);
    EXPECT_NEAR(h.accel_mps2, -0.5, 1e-12);       // IMU x
    EXPECT_NEAR(h.yaw_rate_radps, 0.01, 1e-12);   // IMU z negated
  }
  EXPECT_NEAR(s.ego.footprint.length_m, 4.8924, 1e-12);
  EXPECT_NEAR(s.ego.footprint.width_m, 1.8368, 1e-12);
  EXPECT_NEAR(s.ego.footprint.ref_to_center_m, -0.0063, 1e-12);
  ASSERT_TRUE(s.ego.expert_future);
  const auto& fut = *s.ego.expert_future;
  ASSERT_EQ(fut.size(), 40u);  // kept at 10 Hz
  EXPECT_EQ(fut.t_us.front(), 100'000);
  EXPECT_EQ(fut.t_us.back(), 4'000'000);
  EXPECT_NEAR(fut.pose.back().position.x(), ego_origin(55).x(), 2e-6);
  EXPECT_NEAR(fut.speed_mps.back(), 8.0 - 0.5 * 5.5, 1e-6);
  // Sensors: one rgb_front per history frame, relative to the clip folder.
  ASSERT_EQ(s.sensors.size(), 4u);
  EXPECT_EQ(s.sensors[0].channel, "rgb_front");
  EXPECT_EQ(s.sensors[0].path, "camera/rgb_front/00000.jpg");
  EXPECT_EQ(s.sensors[0].t_us, -1'500'000);
  EXPECT_EQ(s.sensors[3].path, "camera/rgb_front/00015.jpg");
  EXPECT_EQ(s.meta.at("town"), "Town99");
  EXPECT_EQ(s.meta.at("route_id"), "7");
  EXPECT_EQ(s.meta.at("map"), "none");
  EXPECT_TRUE(s.map.lanes.empty());
}

TEST(Bench2DriveClip, AgentsFromLaterFramesById) {
  const ClipRun r = run(kGood);
  ASSERT_FALSE(r.scenes.empty());
  const Scene& s = r.scenes.front();  // d = 15
  ASSERT_EQ(s.agents.size(), 5u);
  EXPECT_EQ(s.agents[0].id, "118");
  EXPECT_EQ(s.agents[4].id, "300");
  // 241: observed over the whole window (brake NaN is irrelevant to the track).
  const auto& lead = agent(s, "241");
  EXPECT_FALSE(lead.predicted);
  EXPECT_EQ(lead.cls, cf::scene::AgentClass::kVehicle);
  EXPECT_EQ(lead.trajectory.t_us.front(), -1'500'000);
  EXPECT_EQ(lead.trajectory.t_us.back(), 4'000'000);
  EXPECT_EQ(lead.trajectory.size(), 44u);  // 4 history samples (incl. t0) + 40 future
  EXPECT_NEAR(lead.trajectory.speed_mps.back(), 7.0, 1e-9);
  EXPECT_NEAR(lead.length_m, 4.18, 1e-12);
  // 242 leaves after frame 39 (t = 2.4 s): constant-velocity prediction to 4.0 s, flagged.
  const auto& gone = agent(s, "242");
  EXPECT_TRUE(gone.predicted);
  EXPECT_EQ(gone.trajectory.t_us.back(), 4'000'000);
  const auto observed = std::find(gone.trajectory.t_us.begin(), gone.trajectory.t_us.end(), 2'400'000) -
                        gone.trajectory.t_us.begin();
  ASSERT_LT(static_cast<std::size_t>(observed), gone.trajectory.size());
  const auto& p_obs = gone.trajectory.pose[static_cast<std::size_t>(observed)];
  const auto& p_end = gone.trajectory.pose.back();
  const Eigen::Vector2d dir(std::cos(p_obs.yaw_rad), std::sin(p_obs.yaw_rad));
  EXPECT_NEAR((p_end.position - p_obs.position - 9.5 * 1.6 * dir).norm(), 0.0, 1e-6);
  for (std::size_t i = 1; i < gone.trajectory.size(); ++i) EXPECT_LT(gone.trajectory.t_us[i - 1], gone.trajectory.t_us[i]);
  // Walker 252 appears at frame 10: history only from t = -0.5 s; speed 1.3 m/s by finite differences.
  const auto& walker = agent(s, "252");
  EXPECT_EQ(walker.cls, cf::scene::AgentClass::kPedestrian);
  EXPECT_EQ(walker.trajectory.t_us.front(), -500'000);
  EXPECT_NEAR(walker.trajectory.speed_mps.front(), 1.3, 1e-4);  // first frame of the track: forward difference
  for (double v : walker.trajectory.speed_mps) EXPECT_NEAR(v, 1.3, 1e-4);
  EXPECT_FALSE(walker.predicted);
  // Static vehicle 118: stationary, yaw from world2vehicle (0.3 deg CARLA -> -0.3 deg).
  const auto& parked = agent(s, "118");
  EXPECT_EQ(parked.cls, cf::scene::AgentClass::kStaticObstacle);
  for (double v : parked.trajectory.speed_mps) EXPECT_EQ(v, 0.0);
  EXPECT_NEAR(parked.trajectory.pose.front().yaw_rad, -0.3 * kDeg, 1e-7);  // matrix rounded to 1e-6
  EXPECT_EQ(parked.trajectory.pose.front().position, parked.trajectory.pose.back().position);
  EXPECT_EQ(agent(s, "300").cls, cf::scene::AgentClass::kStaticObstacle);  // cone prop
}

TEST(Bench2DriveClip, SignalsStopLinesAndRoute) {
  const ClipRun r = run(kGood);
  ASSERT_FALSE(r.scenes.empty());
  const Scene& s = r.scenes.front();  // d = 15; the light turns green at frame 30 (t = +1.5 s)
  const auto* sig = s.map.find_signal("tl:261");
  ASSERT_NE(sig, nullptr);
  ASSERT_EQ(sig->states.size(), 2u);
  EXPECT_EQ(sig->states[0].t_us, -1'500'000);
  EXPECT_EQ(sig->states[0].state, cf::scene::SignalState::kRed);
  EXPECT_EQ(sig->states[1].t_us, 1'500'000);
  EXPECT_EQ(sig->states[1].state, cf::scene::SignalState::kGreen);
  EXPECT_EQ(sig->state_at(0), cf::scene::SignalState::kRed);
  ASSERT_EQ(s.map.stop_lines.size(), 2u);
  const auto& proxy = s.map.stop_lines[1];  // sorted: "sign:271/stop" < "tl:261/stop"
  EXPECT_EQ(proxy.id, "tl:261/stop");
  EXPECT_EQ(proxy.control, cf::scene::StopControl::kSignal);
  EXPECT_EQ(proxy.signal_id, "tl:261");
  ASSERT_EQ(proxy.line.size(), 2u);
  // Downstream edge (x = 248) of the trigger volume, across both right lanes.
  EXPECT_NEAR(proxy.line[0].x(), 248.0, 1e-9);
  EXPECT_NEAR(proxy.line[1].x(), 248.0, 1e-9);
  EXPECT_NEAR(std::min(proxy.line[0].y(), proxy.line[1].y()), -206.9, 1e-9);
  EXPECT_NEAR(std::max(proxy.line[0].y(), proxy.line[1].y()), -200.1, 1e-9);
  const auto& stop = s.map.stop_lines[0];
  EXPECT_EQ(stop.id, "sign:271/stop");
  EXPECT_EQ(stop.control, cf::scene::StopControl::kStopSign);
  EXPECT_FALSE(stop.signal_id);
  EXPECT_NEAR(std::abs(stop.line[0].x() - stop.line[1].x()), 3.2, 1e-9);  // across the side-road lane
  // Route from the anno nodes: ego -> near (220, 201.75) -> far (250, 201.75), CARLA y flipped.
  ASSERT_EQ(s.route.polyline.size(), 3u);
  EXPECT_NEAR((s.route.polyline[0] - ego_origin(15)).norm(), 0.0, 1e-6);
  EXPECT_NEAR(s.route.polyline[2].x(), 250.0, 1e-12);
  EXPECT_NEAR(s.route.polyline[2].y(), -201.75, 1e-12);
  ASSERT_EQ(s.route.commands.size(), 2u);
  EXPECT_EQ(s.route.commands[0].command, "follow");
  EXPECT_NEAR(s.route.commands[0].s_m, (Eigen::Vector2d(220, -201.75) - ego_origin(15)).norm(), 1e-6);
  EXPECT_EQ(s.route.commands[1].command, "straight");
  EXPECT_EQ(s.meta.at("route_source"), "anno_commands");
}

TEST(Bench2DriveClip, PartialModeExtendsAgentsAtTheClipEnd) {
  Bench2DriveOptions opt;
  opt.require_full_history = false;
  opt.require_full_future = false;
  const ClipRun r = run(kGood, opt);
  ASSERT_EQ(r.scenes.size(), 60u);
  const Scene& last = r.scenes.back();  // d = 59: no future frames at all
  EXPECT_FALSE(last.ego.expert_future);
  EXPECT_EQ(last.meta.at("future_complete"), "false");
  const auto& lead = agent(last, "241");
  EXPECT_TRUE(lead.predicted);
  EXPECT_EQ(lead.trajectory.t_us.back(), 4'000'000);
  const std::size_t t0 = static_cast<std::size_t>(
      std::find(lead.trajectory.t_us.begin(), lead.trajectory.t_us.end(), 0) - lead.trajectory.t_us.begin());
  EXPECT_NEAR(lead.trajectory.pose.back().position.x() - lead.trajectory.pose[t0].position.x(), 7.0 * 4.0 * std::cos(0.05 * kDeg),
              1e-6);
  const Scene& first = r.scenes.front();  // d = 0: only the t0 history sample
  ASSERT_EQ(first.ego.history.size(), 1u);
  EXPECT_EQ(first.ego.history[0].t_us, 0);
  EXPECT_EQ(first.meta.at("history_samples"), "1");
}

TEST(Bench2DriveClip, MalformedFramesAreSkippedAndCounted) {
  Bench2DriveOptions opt;
  opt.require_full_history = false;
  opt.require_full_future = false;
  const ClipRun r = run(kBad, opt);
  EXPECT_TRUE(r.ok);
  ASSERT_EQ(r.scenes.size(), 2u);
  EXPECT_EQ(r.scenes[0].meta.at("frame"), "0");
  EXPECT_EQ(r.scenes[1].meta.at("frame"), "6");
  EXPECT_EQ(r.scenes[1].meta.at("anno"), "anno/00006.json");
  EXPECT_EQ(r.stats.frames_read, 7);
  EXPECT_EQ(r.stats.skipped.at("gzip"), 1);
  EXPECT_EQ(r.stats.skipped.at("json"), 1);
  EXPECT_EQ(r.stats.skipped.at("schema"), 2);
  EXPECT_EQ(r.stats.skipped.at("unknown_class"), 1);
  EXPECT_EQ(r.stats.bad_frames.at("schema"), 2);
  const auto errs = errors_of(r);
  ASSERT_EQ(errs.size(), 5u);
  const std::string anno = kBad + "/anno/";
  const auto gz_size = std::filesystem::file_size(anno + "00001.json.gz");
  EXPECT_EQ(cf::format_diagnostic(errs[0]), anno + "00001.json.gz: truncated gzip data: stream ends after " +
                                                std::to_string(gz_size) + " compressed bytes without its end marker");
  EXPECT_EQ(errs[1].file, anno + "00002.json.gz");
  EXPECT_EQ(errs[1].line, 419);  // the closing brace after the trailing comma (last line)
  EXPECT_EQ(errs[1].column, 1);
  EXPECT_EQ(errs[1].message,
            "invalid JSON: syntax error while parsing object key - unexpected '}'; expected string literal");
  EXPECT_EQ(cf::format_diagnostic(errs[2]), anno + "00003.json.gz: /bounding_boxes/0/location: missing required key");
  EXPECT_EQ(cf::format_diagnostic(errs[3]), anno + "00004.json.gz: /bounding_boxes/1/speed: expected number, got string");
  EXPECT_EQ(cf::format_diagnostic(errs[4]),
            anno + "00005.json.gz: /bounding_boxes/3/class: unknown class \"spaceship\" (expected ego_vehicle, "
                   "vehicle, walker, traffic_light or traffic_sign)");
}

TEST(Bench2DriveClip, StrictStopsAtTheFirstError) {
  Bench2DriveOptions opt;
  opt.require_full_history = false;
  opt.require_full_future = false;
  opt.strict = true;
  const ClipRun r = run(kBad, opt);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.scenes.empty());  // frame 0 needs frame 1 as its future, which is broken
  EXPECT_EQ(errors_of(r).size(), 1u);
}

TEST(Bench2DriveClip, MissingAnnoFolderIsAnError) {
  const ClipRun r = run(kData + "NoSuch_Town01_Route1_Weather1");
  EXPECT_FALSE(r.ok);
  ASSERT_EQ(errors_of(r).size(), 1u);
  EXPECT_EQ(errors_of(r)[0].message, "missing anno folder (not a Bench2Drive clip)");
}

TEST(Bench2DriveClip, MapIsCroppedAndLinked) {
  const cf::scene::Map m = road12_map();
  const ClipRun r = run(kGood, {}, &m);
  ASSERT_EQ(r.scenes.size(), 5u);
  const Scene& s = r.scenes.front();
  EXPECT_EQ(s.meta.at("map"), "Town99");
  ASSERT_EQ(s.map.lanes.size(), 3u);  // "far" is beyond 60 m
  EXPECT_EQ(s.map.lanes[0].id, "l-1");
  EXPECT_TRUE(s.map.lanes[0].successors.empty());  // the reference to the dropped lane is removed
  ASSERT_TRUE(s.map.lanes[0].right_neighbor);
  // The light's stop-line proxy now knows the lanes it crosses (both +x lanes, not the oncoming one).
  const cf::scene::StopLine* proxy = nullptr;
  for (const auto& sl : s.map.stop_lines)
    if (sl.id == "tl:261/stop") proxy = &sl;
  ASSERT_NE(proxy, nullptr);
  EXPECT_EQ(proxy->lane_ids, (std::vector<std::string>{"l-1", "l-2"}));
  EXPECT_EQ(s.map.find_signal("tl:261")->controlled_lanes, (std::vector<std::string>{"l-1", "l-2"}));
}

TEST(Bench2DriveClip, MapStopLineInsideTheTriggerVolumeIsUsed) {
  cf::scene::Map m = road12_map();
  cf::scene::StopLine sl;
  sl.id = "stop:5/road:12";
  sl.line = {{247.8, -200.0}, {247.8, -207.0}};
  sl.lane_ids = {"l-1", "l-2"};
  sl.signal_id = "signal:5";
  m.stop_lines.push_back(sl);
  cf::scene::Signal sig;
  sig.id = "signal:5";
  sig.controlled_lanes = {"l-1"};
  m.signals.push_back(sig);
  const ClipRun r = run(kGood, {}, &m);
  ASSERT_FALSE(r.scenes.empty());
  const Scene& s = r.scenes.front();
  EXPECT_EQ(s.map.find_signal("tl:261"), nullptr);
  const auto* mapped = s.map.find_signal("signal:5");
  ASSERT_NE(mapped, nullptr);
  ASSERT_EQ(mapped->states.size(), 2u);
  EXPECT_EQ(mapped->states[1].state, cf::scene::SignalState::kGreen);
  for (const auto& x : s.map.stop_lines) EXPECT_NE(x.id, "tl:261/stop");
}

TEST(Bench2DriveClip, EgoOutsideEveryLaneIsAnError) {
  cf::scene::Map m;
  m.name = "Town99";
  m.lanes.push_back(straight_lane("elsewhere", 50.0, true));
  const ClipRun r = run(kGood, {}, &m);
  EXPECT_TRUE(r.scenes.empty());
  EXPECT_EQ(r.stats.skipped.at("off_map"), 5);
  const auto errs = errors_of(r);
  ASSERT_EQ(errs.size(), 5u);
  // Box centre = origin (201.4375, -201.7840) + R * bbx_loc (-0.0063, 0, 0.7488) with pitch -0.3 deg: x 201.4351.
  EXPECT_EQ(cf::format_diagnostic(errs[0]),
            kGood + "/anno/00015.json.gz: /bounding_boxes/0/center: ego box centre (201.44, -201.79) (scene frame) "
                    "is outside every lane of map Town99");
}

TEST(Bench2DriveClip, RouteFromLeaderboardXml) {
  const std::string xml = ::testing::TempDir() + "/b2d_routes.xml";
  std::ofstream(xml) << "<routes>\n  <route id=\"7\" town=\"Town99\">\n    <waypoints>\n"
                        "      <position x=\"150.0\" y=\"201.75\" z=\"0\"/>\n"
                        "      <position x=\"260.0\" y=\"201.75\" z=\"0\"/>\n"
                        "      <position x=\"260.0\" y=\"150.0\" z=\"0\"/>\n    </waypoints>\n  </route>\n</routes>\n";
  auto routes = cf::io::read_leaderboard_routes(xml);
  ASSERT_TRUE(routes.ok());
  ASSERT_EQ(routes.value().count("7"), 1u);
  EXPECT_NEAR(routes.value().at("7").waypoints[2].y(), -150.0, 1e-12);
  const ClipRun r = run(kGood, {}, nullptr, routes.value());
  ASSERT_FALSE(r.scenes.empty());
  const Scene& s = r.scenes.front();
  EXPECT_EQ(s.meta.at("route_source"), "leaderboard_xml");
  ASSERT_EQ(s.route.polyline.size(), 3u);
  EXPECT_NEAR(s.route.polyline[0].x(), ego_origin(15).x(), 1e-6);  // projection of the ego onto the route
  EXPECT_NEAR(s.route.polyline[0].y(), -201.75, 1e-12);
  EXPECT_NEAR(s.route.polyline[2].y(), -150.0, 1e-12);

  const std::string bad = ::testing::TempDir() + "/b2d_routes_bad.xml";
  std::ofstream(bad) << "<routes>\n  <route id=\"7\">\n    <waypoints>\n      <position x=\"1\"\n";
  auto b = cf::io::read_leaderboard_routes(bad);
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.diagnostics()[0].file, bad);
  EXPECT_GE(b.diagnostics()[0].line, 4);
  EXPECT_EQ(b.diagnostics()[0].message.rfind("invalid XML: ", 0), 0u);
}

TEST(Bench2DriveClip, EveryFrameOfTheSharedSyntheticClipConverts) {
  // The shared folder is not named like a clip; copy its anno into a clip-named temp folder.
  const std::string clip = ::testing::TempDir() + "/Synthetic_Town05_Route1_Weather0";
  std::filesystem::create_directories(clip + "/anno");
  for (const auto& e : std::filesystem::directory_iterator(kShared + "/anno"))
    std::filesystem::copy_file(e.path(), clip + "/anno/" + e.path().filename().string(),
                               std::filesystem::copy_options::overwrite_existing);
  const ClipRun strict_defaults = run(clip);
  EXPECT_TRUE(strict_defaults.scenes.empty());
  EXPECT_EQ(strict_defaults.stats.skipped.at("insufficient_history"), 3);
  Bench2DriveOptions opt;
  opt.require_full_history = false;
  opt.require_full_future = false;
  const ClipRun r = run(clip, opt);
  EXPECT_TRUE(r.ok);
  ASSERT_EQ(r.scenes.size(), 3u);
  EXPECT_TRUE(errors_of(r).empty());
  const Scene& s0 = r.scenes[0];
  EXPECT_NEAR(s0.ego.current().pose.position.x(), 190.0, 1e-9);
  EXPECT_NEAR(s0.ego.current().pose.position.y(), -201.76, 1e-9);
  EXPECT_NEAR(s0.ego.current().pose.yaw_rad, -0.0020944, 1e-7);
  EXPECT_DOUBLE_EQ(s0.ego.current().speed_mps, 8.0);
  ASSERT_TRUE(s0.ego.expert_future);
  EXPECT_EQ(s0.ego.expert_future->t_us, (std::vector<std::int64_t>{100'000, 200'000}));
  EXPECT_NEAR(agent(s0, "252").trajectory.speed_mps.front(), 1.3, 1e-4);
  EXPECT_NEAR(agent(r.scenes[2], "252").trajectory.speed_mps.front(), 1.3, 1e-4);
  EXPECT_TRUE(agent(s0, "243").predicted);  // the clip ends at 0.2 s
  // brake NaN of vehicle 243 in each of the 3 frames -> 3 warnings, frames still load.
  int nan_warnings = 0;
  for (const auto& d : r.diags) nan_warnings += d.field == "/bounding_boxes/3/brake" ? 1 : 0;
  EXPECT_EQ(nan_warnings, 3);
}

TEST(Bench2DriveClip, ScenesAreValidNativeScenes) {
  // Every converted scene (with and without a map, full and partial windows) passes the native reader's
  // validation and survives write -> read -> write byte for byte.
  const cf::scene::Map m = road12_map();
  Bench2DriveOptions partial;
  partial.require_full_history = false;
  partial.require_full_future = false;
  std::vector<Scene> all = run(kGood, {}, &m).scenes;
  for (auto& s : run(kGood, partial).scenes) all.push_back(std::move(s));
  ASSERT_EQ(all.size(), 65u);
  for (const auto& s : all) {
    const std::string text = cf::io::write_scene_json(s);
    auto back = cf::io::read_scene_json(text, s.id + ".json");
    ASSERT_TRUE(back.ok()) << s.id << ": " << cf::format_diagnostic(back.diagnostics().front());
    EXPECT_EQ(cf::io::write_scene_json(back.value()), text) << s.id;
  }
}

TEST(Bench2DriveClip, OpenDriveMapOfTheTown) {
  // Town99.xodr is road 12 of make_clips.py in OpenDRIVE coordinates (CARLA y = -OpenDRIVE y): the ego
  // converted from CARLA must land in lane -1 of the OpenDRIVE map without any further transform.
  auto odr = cf::io::read_opendrive_file(kData + "Town99.xodr", cf::io::OpenDriveOptions{});
  ASSERT_TRUE(odr.ok()) << cf::format_diagnostic(odr.diagnostics().front());
  const cf::scene::Map m = cf::io::to_scene_map(odr.value(), cf::io::OpenDriveOptions{});
  Bench2DriveConverter conv;
  conv.add_map("Town99", m);
  std::vector<Scene> scenes;
  std::vector<cf::Diagnostic> errs;
  EXPECT_TRUE(conv.convert_clip(
      kGood, [&](Scene&& s) { scenes.push_back(std::move(s)); return true; },
      [&](const cf::Diagnostic& d) { if (d.severity == cf::Severity::kError) errs.push_back(d); }));
  EXPECT_TRUE(errs.empty());
  ASSERT_EQ(scenes.size(), 5u);
  const Scene& s = scenes.front();
  EXPECT_EQ(s.meta.at("map"), "Town99");
  const std::string lane_m1 = cf::io::scene_lane_id("12", 0, -1), lane_m2 = cf::io::scene_lane_id("12", 0, -2);
  const auto* l = s.map.find_lane(lane_m1);
  ASSERT_NE(l, nullptr);
  EXPECT_NEAR(l->centerline.front().y(), -201.75, 1e-9);
  const cf::scene::StopLine* proxy = nullptr;
  for (const auto& sl : s.map.stop_lines)
    if (sl.id == "tl:261/stop") proxy = &sl;
  ASSERT_NE(proxy, nullptr);
  EXPECT_EQ(proxy->lane_ids, (std::vector<std::string>{lane_m1, lane_m2}));
  // The light head (CARLA yaw -90 deg) faces +90 deg in the scene frame.
  ASSERT_TRUE(s.map.find_signal("tl:261")->position);
  EXPECT_NEAR(s.map.find_signal("tl:261")->position->yaw_rad, std::numbers::pi / 2, 1e-12);
}

TEST(Bench2DriveClip, PlainAndGzipFramesOfOneIndex) {
  const std::string clip = ::testing::TempDir() + "/Dup_Town99_Route7_Weather3";
  std::filesystem::create_directories(clip + "/anno");
  const std::string src = kGood + "/anno/00000.json.gz";
  std::filesystem::copy_file(src, clip + "/anno/00000.json.gz", std::filesystem::copy_options::overwrite_existing);
  std::ofstream(clip + "/anno/00000.json") << "{ this would not parse";
  std::ofstream(clip + "/anno/notes.txt") << "ignored";
  Bench2DriveOptions opt;
  opt.require_full_history = false;
  opt.require_full_future = false;
  const ClipRun r = run(clip, opt);
  EXPECT_TRUE(errors_of(r).empty());
  EXPECT_EQ(r.stats.frames_read, 1);
  ASSERT_EQ(r.scenes.size(), 1u);
  EXPECT_EQ(r.scenes[0].meta.at("anno"), "anno/00000.json.gz");
  ASSERT_FALSE(r.diags.empty());
  EXPECT_EQ(cf::format_diagnostic(r.diags[0]), clip + "/anno/00000.json: warning: ignored: 00000.json.gz has the same index");
}

}  // namespace
