// cf::synth with real SUMO (no mocks): conventions, scene-vs-simulation agreement, the red-light class,
// determinism, and the errors for missing tools, invalid nets and unknown egos.
#include "cf/synth/synth.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>

#include "cf/core/generate.hpp"
#include "cf/io/native_scene.hpp"
#include "cf/synth/probe.hpp"
#include <nlohmann/json.hpp>

namespace {

using cf::scene::SignalState;
namespace fs = std::filesystem;

std::string joined(const std::vector<cf::Diagnostic>& ds) {
  std::string s;
  for (const auto& d : ds) s += cf::format_diagnostic(d) + "\n";
  return s;
}

fs::path scratch(const std::string& name) {
  fs::path p = fs::temp_directory_path() / ("cf_test_synth_" + std::to_string(::getpid()) + "_" + name);
  fs::create_directories(p);
  return p;
}

// ---------------------------------------------------------------------------------------------------------
// Conventions

TEST(SynthConventions, FrontBumperToCenterAndYaw) {
  // Heading east (compass 90): centre is L/2 behind (west of) the front bumper, yaw 0.
  auto p = cf::synth::front_bumper_to_center(10.0, 5.0, 90.0, 4.0);
  EXPECT_NEAR(p.position.x(), 8.0, 1e-12);
  EXPECT_NEAR(p.position.y(), 5.0, 1e-12);
  EXPECT_NEAR(p.yaw_rad, 0.0, 1e-12);
  // Heading north (compass 0): centre south of the front, yaw +pi/2.
  p = cf::synth::front_bumper_to_center(0.0, 0.0, 0.0, 5.0);
  EXPECT_NEAR(p.position.x(), 0.0, 1e-12);
  EXPECT_NEAR(p.position.y(), -2.5, 1e-12);
  EXPECT_NEAR(p.yaw_rad, std::numbers::pi / 2, 1e-12);
  // Heading south-west (compass 225): yaw -3pi/4, centre north-east of the front.
  p = cf::synth::front_bumper_to_center(0.0, 0.0, 225.0, 2.0 * std::sqrt(2.0));
  EXPECT_NEAR(p.position.x(), 1.0, 1e-12);
  EXPECT_NEAR(p.position.y(), 1.0, 1e-12);
  EXPECT_NEAR(p.yaw_rad, -3 * std::numbers::pi / 4, 1e-12);
  // Heading west (compass 270): yaw pi (wrapped into (-pi, pi]).
  p = cf::synth::front_bumper_to_center(0.0, 0.0, 270.0, 2.0);
  EXPECT_NEAR(p.yaw_rad, std::numbers::pi, 1e-12);
  EXPECT_NEAR(p.position.x(), 1.0, 1e-12);
}

TEST(SynthConventions, SignalCharacters) {
  using cf::synth::signal_state_from_sumo;
  EXPECT_EQ(signal_state_from_sumo('G'), SignalState::kGreen);
  EXPECT_EQ(signal_state_from_sumo('g'), SignalState::kGreen);
  EXPECT_EQ(signal_state_from_sumo('y'), SignalState::kYellow);
  EXPECT_EQ(signal_state_from_sumo('Y'), SignalState::kYellow);
  EXPECT_EQ(signal_state_from_sumo('r'), SignalState::kRed);
  EXPECT_EQ(signal_state_from_sumo('u'), SignalState::kRed);
  EXPECT_EQ(signal_state_from_sumo('s'), SignalState::kRed);
  EXPECT_EQ(signal_state_from_sumo('o'), SignalState::kOff);
  EXPECT_EQ(signal_state_from_sumo('O'), SignalState::kOff);
  EXPECT_EQ(signal_state_from_sumo('x'), SignalState::kUnknown);
  using cf::synth::combine_link_states;
  EXPECT_EQ(combine_link_states({SignalState::kGreen, SignalState::kGreen}), SignalState::kGreen);
  EXPECT_EQ(combine_link_states({SignalState::kGreen, SignalState::kRed}), SignalState::kRed);
  EXPECT_EQ(combine_link_states({SignalState::kYellow, SignalState::kGreen}), SignalState::kYellow);
  EXPECT_EQ(combine_link_states({SignalState::kOff, SignalState::kGreen}), SignalState::kOff);
  EXPECT_EQ(combine_link_states({}), SignalState::kUnknown);
}

// ---------------------------------------------------------------------------------------------------------
// End to end on a generated grid

/// What the test itself reads from libsumo at every step of the horizon of each decision time.
struct RawStep {
  std::map<std::string, cf::synth::probe::RawAgent> agents;  // vehicles and persons
  std::map<std::string, std::string> tls_state;
  std::map<std::string, std::vector<std::string>> tls_link_lanes;
};

/// Independent oracle: front bumper + compass angle -> centre and CCW yaw, written out here on purpose.
cf::Pose2 oracle_center(const cf::synth::probe::RawAgent& r) {
  const double th = r.angle_deg * std::numbers::pi / 180.0;
  cf::Pose2 p;
  p.position = {r.x_m - 0.5 * r.length_m * std::sin(th), r.y_m - 0.5 * r.length_m * std::cos(th)};
  p.yaw_rad = std::atan2(std::cos(th), std::sin(th));
  return p;
}

SignalState oracle_state(char c) {
  if (c == 'G' || c == 'g') return SignalState::kGreen;
  if (c == 'y' || c == 'Y') return SignalState::kYellow;
  if (c == 'r' || c == 'u' || c == 's') return SignalState::kRed;
  if (c == 'o' || c == 'O') return SignalState::kOff;
  return SignalState::kUnknown;
}

class SynthGrid : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    opt_.net = cf::synth::NetSource::kGrid;
    opt_.seed = 7;
    opt_.scenes = 24;
    opt_.warmup_s = 30.0;
    opt_.interval_s = 2.0;
    opt_.egos_per_decision = 3;
    opt_.on_step = [](std::int64_t t_us) {
      // Record the raw state over every decision's history and horizon (decisions at warmup + k*interval).
      const std::int64_t warm = 30'000'000, iv = 2'000'000;
      bool wanted = false;
      for (std::int64_t t0 = warm; t0 <= t_us + 1'500'000 && !wanted; t0 += iv)
        wanted = t_us >= t0 - 1'500'000 && t_us <= t0 + 4'000'000;
      if (!wanted) return;
      RawStep& r = raw_[t_us];
      for (const auto& id : cf::synth::probe::vehicle_ids()) r.agents[id] = cf::synth::probe::vehicle(id);
      for (const auto& id : cf::synth::probe::person_ids()) r.agents[id] = cf::synth::probe::person(id);
      for (const auto& t : cf::synth::probe::traffic_light_ids()) {
        r.tls_state[t] = cf::synth::probe::traffic_light_state(t);
        r.tls_link_lanes[t] = cf::synth::probe::traffic_light_link_lanes(t);
      }
    };
    auto res = cf::synth::synthesize(opt_, [](cf::scene::Scene&& s) { scenes_.push_back(std::move(s)); });
    ok_ = res.ok();
    if (ok_) summary_ = *res;
    else diag_ = joined(res.diagnostics());
  }
  static inline cf::synth::SynthOptions opt_;
  static inline std::vector<cf::scene::Scene> scenes_;
  static inline std::map<std::int64_t, RawStep> raw_;
  static inline cf::synth::SynthSummary summary_;
  static inline bool ok_ = false;
  static inline std::string diag_;
};

TEST_F(SynthGrid, ProducesValidScenes) {
  ASSERT_TRUE(ok_) << diag_;
  ASSERT_EQ(scenes_.size(), 24u);
  EXPECT_EQ(summary_.scenes, 24);
  EXPECT_EQ(summary_.decision_times, 8);
  EXPECT_EQ(summary_.traffic_lights, 9);  // the 9 inner junctions of the 3x3 grid, none on the fringe
  EXPECT_GT(summary_.pedestrians, 0);
  EXPECT_GT(summary_.cyclists, 0);
  std::set<std::string> ids;
  for (const auto& s : scenes_) {
    EXPECT_TRUE(ids.insert(s.id).second) << "duplicate scene id " << s.id;
    const std::string text = cf::io::write_scene_json(s);
    auto back = cf::io::read_scene_json(text, s.id + ".json");
    ASSERT_TRUE(back.ok()) << joined(back.diagnostics());
    EXPECT_EQ(cf::io::write_scene_json(*back), text) << s.id;  // already canonical
    EXPECT_EQ(s.source, "sumo");
    ASSERT_EQ(s.ego.history.size(), 4u);
    EXPECT_EQ(s.ego.history.front().t_us, -1'500'000);
    EXPECT_EQ(s.ego.history.back().t_us, 0);
    ASSERT_TRUE(s.ego.expert_future);
    EXPECT_EQ(s.ego.expert_future->t_us.back(), 4'000'000);
    EXPECT_GE(s.route.polyline.size(), 2u);
    ASSERT_FALSE(s.route.lane_ids.empty());
    EXPECT_NE(s.map.find_lane(s.route.lane_ids.front()), nullptr);
    EXPECT_FALSE(s.map.drivable.empty());
    EXPECT_FALSE(s.map.lanes.empty());
    for (const auto& text_str : {s.ego.id}) EXPECT_EQ(s.find_agent(text_str), nullptr) << "ego listed as agent";
    // Nothing absolute from the machine reaches the scene.
    EXPECT_EQ(text.find("/tmp"), std::string::npos);
    EXPECT_EQ(text.find("cfgen-synth-"), std::string::npos);
  }
  // Several classes of agents and map elements appear.
  bool ped = false, cyc = false, cw = false, sig = false;
  for (const auto& s : scenes_) {
    for (const auto& a : s.agents) {
      ped = ped || a.cls == cf::scene::AgentClass::kPedestrian;
      cyc = cyc || a.cls == cf::scene::AgentClass::kCyclist;
    }
    cw = cw || !s.map.crosswalks.empty();
    sig = sig || !s.map.signals.empty();
  }
  EXPECT_TRUE(ped && cyc && cw && sig);
}

TEST_F(SynthGrid, AgentsMatchLibsumoAfterConversion) {
  ASSERT_TRUE(ok_) << diag_;
  int checked = 0;
  for (const auto& s : scenes_) {
    for (std::int64_t t : {0LL, 1'000'000LL, 4'000'000LL}) {
      auto rit = raw_.find(s.t0_us + t);
      ASSERT_NE(rit, raw_.end()) << "no raw record at " << s.t0_us + t;
      const RawStep& raw = rit->second;
      // Ego: current pose (t = 0) and the expert future.
      const auto& er = raw.agents.at(s.ego.id);
      const cf::Pose2 eo = oracle_center(er);
      const cf::Pose2 ep = t == 0 ? s.ego.current().pose : cf::scene::interpolate_pose(*s.ego.expert_future, t);
      EXPECT_LE((ep.position - eo.position).norm(), 0.01) << s.id << " ego at " << t;
      EXPECT_LE(std::abs(cf::wrap_angle(ep.yaw_rad - eo.yaw_rad)), 0.01) << s.id << " ego at " << t;
      EXPECT_DOUBLE_EQ(s.ego.footprint.length_m, er.length_m);
      EXPECT_DOUBLE_EQ(s.ego.footprint.width_m, er.width_m);
      for (const auto& a : s.agents) {
        auto it = raw.agents.find(a.id);
        const std::size_t i = static_cast<std::size_t>(t / 100'000);
        ASSERT_EQ(a.trajectory.t_us[i], t);
        if (it == raw.agents.end()) {
          EXPECT_FALSE(a.trajectory.is_valid(i)) << a.id << " gone at " << t << " but marked valid";
          continue;
        }
        ASSERT_TRUE(a.trajectory.is_valid(i));
        const cf::Pose2 o = oracle_center(it->second);
        EXPECT_LE((a.trajectory.pose[i].position - o.position).norm(), 0.01) << s.id << " " << a.id << " at " << t;
        EXPECT_LE(std::abs(cf::wrap_angle(a.trajectory.pose[i].yaw_rad - o.yaw_rad)), 0.01) << s.id << " " << a.id;
        EXPECT_NEAR(a.trajectory.speed_mps[i], it->second.speed_mps, 1e-9);
        EXPECT_DOUBLE_EQ(a.length_m, it->second.length_m);
        EXPECT_DOUBLE_EQ(a.width_m, it->second.width_m);
        ++checked;
      }
    }
    // The ego history at 2 Hz matches too.
    for (const auto& h : s.ego.history) {
      const cf::Pose2 o = oracle_center(raw_.at(s.t0_us + h.t_us).agents.at(s.ego.id));
      EXPECT_LE((h.pose.position - o.position).norm(), 0.01) << s.id << " history " << h.t_us;
    }
  }
  EXPECT_GT(checked, 500);
}

TEST_F(SynthGrid, SignalStatesMatchLibsumo) {
  ASSERT_TRUE(ok_) << diag_;
  int checked = 0;
  std::set<SignalState> seen;
  for (const auto& s : scenes_) {
    for (const auto& sig : s.map.signals) {
      const std::string tls = sig.id.substr(0, sig.id.find('/'));
      ASSERT_EQ(sig.controlled_lanes.size(), 1u);
      const std::string lane = sig.controlled_lanes.front();
      for (std::int64_t t = -1'500'000; t <= 4'000'000; t += 100'000) {
        // SUMO moves the vehicles from t to t + 0.1 s under the state it switched to at t, which libsumo
        // reports after that step (recorded at t + 0.1 s): the scene's state at t is that one.
        auto rit = raw_.find(s.t0_us + t + 100'000);
        if (rit == raw_.end()) continue;
        const RawStep& raw = rit->second;
        const std::string& st = raw.tls_state.at(tls);
        const auto& links = raw.tls_link_lanes.at(tls);
        SignalState want = SignalState::kUnknown;
        bool any = false;
        for (std::size_t i = 0; i < links.size(); ++i) {
          if (links[i] != lane) continue;
          const SignalState c = oracle_state(st[i]);
          // Most restrictive first: red, yellow, (unknown, off), green.
          auto rank = [](SignalState x) {
            return x == SignalState::kRed ? 4 : x == SignalState::kYellow ? 3 : x == SignalState::kUnknown ? 2
                                                : x == SignalState::kOff  ? 1 : 0;
          };
          if (!any || rank(c) > rank(want)) want = c;
          any = true;
        }
        ASSERT_TRUE(any) << sig.id << ": lane not controlled by " << tls;
        EXPECT_EQ(sig.state_at(t), want) << s.id << " " << sig.id << " at " << t;
        seen.insert(want);
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 1000);
  EXPECT_TRUE(seen.count(SignalState::kRed) && seen.count(SignalState::kGreen) && seen.count(SignalState::kYellow));
}

TEST_F(SynthGrid, RedLightMakesOvertakeNonExecutable) {
  ASSERT_TRUE(ok_) << diag_;
  cf::core::GeneratorOptions go;
  go.tool_version = "test";
  const cf::core::Generator gen(go);
  int red_approaches = 0, overtakes = 0, crossing = 0;
  for (const auto& s : scenes_) {
    // Does the ego approach a red stop line on its route (with --turn-lanes an edge is split 40 m before the
    // junction, and the line is on the last piece)?
    bool red_ahead = false;
    const auto& route = s.route.lane_ids;
    for (const auto& sl : s.map.stop_lines) {
      if (!sl.signal_id || std::find(route.begin(), route.end(), sl.lane_ids.front()) == route.end()) continue;
      const cf::scene::Signal* sig = s.map.find_signal(*sl.signal_id);
      ASSERT_NE(sig, nullptr);
      const Eigen::Vector2d mid = 0.5 * (sl.line[0] + sl.line[1]);
      const double dist = (mid - s.ego.current().pose.position).norm();
      // Moving towards it: overtaking from a standstill keeps the ego where it is (speed 0), which is
      // executable and not what this case is about.
      if (sig->state_at(0) == SignalState::kRed && dist > 8.0 && dist < 45.0 && s.ego.current().speed_mps > 2.0)
        red_ahead = true;
    }
    if (!red_ahead) continue;
    ++red_approaches;
    const cf::core::SceneTuples tuples = gen.run(s);
    for (const auto& t : tuples.tuples) {
      if (t.class_id != "overtake_at_a_red_light") continue;
      ++overtakes;
      // An ego braking hard at t0 (acceleration continuity, docs/planner.md) may not reach the line within the
      // horizon; one that crosses it while red must fail.
      const auto j = nlohmann::json::parse(t.json);
      for (const auto& r : j.at("rules")) {
        if (r.at("rule") != "traffic.stop_line" || !r.at("measured").is_number() || r.at("measured").get<double>() >= 0.0)
          continue;
        ++crossing;
        EXPECT_FALSE(t.executable) << s.id;
        EXPECT_NE(std::find(t.failed_rules.begin(), t.failed_rules.end(), "traffic.stop_line"), t.failed_rules.end())
            << s.id << ": overtaking across a red light must fail traffic.stop_line";
      }
    }
  }
  EXPECT_GT(red_approaches, 0) << "no scene with the ego approaching a red light";
  EXPECT_GT(overtakes, 0) << "no overtake_at_a_red_light tuple generated";
  EXPECT_GT(crossing, 0) << "no overtake_at_a_red_light tuple crosses the red line";
}

// ---------------------------------------------------------------------------------------------------------
// Determinism and sequential runs in one process

TEST(SynthDeterminism, SameSeedSameBytesOtherSeedDiffers) {
  auto run = [](std::uint64_t seed) {
    cf::synth::SynthOptions o;
    o.seed = seed;
    o.scenes = 3;
    o.warmup_s = 20;
    std::vector<std::string> out;
    auto r = cf::synth::synthesize(o, [&](cf::scene::Scene&& s) { out.push_back(cf::io::write_scene_json(s)); });
    EXPECT_TRUE(r.ok()) << joined(r.diagnostics());
    return out;
  };
  const auto a = run(3), b = run(3), c = run(4);
  ASSERT_EQ(a.size(), 3u);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

// ---------------------------------------------------------------------------------------------------------
// Errors

TEST(SynthErrors, MissingSumoTools) {
  cf::synth::SynthOptions o;
  o.sumo_home = "/nonexistent/sumo";
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  ::setenv("PATH", "/nonexistent", 1);
  auto r = cf::synth::synthesize(o, [](cf::scene::Scene&&) {});
  ::setenv("PATH", saved.c_str(), 1);
  ASSERT_FALSE(r.ok());
  const std::string msg = joined(r.diagnostics());
  EXPECT_NE(msg.find("SUMO tool 'netgenerate' not found"), std::string::npos) << msg;
  EXPECT_NE(msg.find("randomTrips.py not found"), std::string::npos) << msg;
  EXPECT_NE(msg.find("sumo-tools"), std::string::npos) << msg;
}

TEST(SynthErrors, MissingAndMalformedNetFile) {
  cf::synth::SynthOptions o;
  o.net = cf::synth::NetSource::kNetFile;
  o.net_file = "/nonexistent/x.net.xml";
  auto r = cf::synth::synthesize(o, [](cf::scene::Scene&&) {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.diagnostics().front().file, "/nonexistent/x.net.xml");
  EXPECT_NE(r.diagnostics().front().message.find("no such network file"), std::string::npos);

  const fs::path dir = scratch("badnet");
  const std::string bad = (dir / "broken.net.xml").string();
  std::ofstream(bad) << "<net>\n  <edge id=\"a\">\n    <lane id=\"a_0\" index=\"0\"\n</net>\n";
  o.net_file = bad;
  r = cf::synth::synthesize(o, [](cf::scene::Scene&&) {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.diagnostics().front().file, bad);
  EXPECT_GT(r.diagnostics().front().line, 1);
  EXPECT_NE(r.diagnostics().front().message.find("XML error"), std::string::npos) << joined(r.diagnostics());

  const std::string noshape = (dir / "noshape.net.xml").string();
  std::ofstream(noshape) << "<net>\n  <edge id=\"a\" from=\"n1\" to=\"n2\">\n    <lane id=\"a_0\" index=\"0\" "
                            "speed=\"13.9\" length=\"100\"/>\n  </edge>\n</net>\n";
  o.net_file = noshape;
  r = cf::synth::synthesize(o, [](cf::scene::Scene&&) {});
  ASSERT_FALSE(r.ok());
  const cf::Diagnostic& d = r.diagnostics().front();
  EXPECT_EQ(d.file, noshape);
  EXPECT_EQ(d.line, 3);
  EXPECT_NE(d.field.find("a_0"), std::string::npos);
  EXPECT_NE(d.message.find("no shape"), std::string::npos) << joined(r.diagnostics());
  fs::remove_all(dir);
}

TEST(SynthErrors, UnknownEgoId) {
  cf::synth::SynthOptions o;
  o.ego_ids = {"no_such_vehicle"};
  o.scenes = 1;
  bool called = false;
  auto r = cf::synth::synthesize(o, [&](cf::scene::Scene&&) { called = true; });
  ASSERT_FALSE(r.ok());
  EXPECT_FALSE(called);
  const std::string msg = joined(r.diagnostics());
  EXPECT_NE(msg.find("unknown ego id 'no_such_vehicle'"), std::string::npos) << msg;
}

TEST(SynthErrors, GivenEgoIsUsed) {
  cf::synth::SynthOptions o;
  o.ego_ids = {"veh10"};
  o.scenes = 1;
  o.warmup_s = 20;
  o.interval_s = 1;
  std::vector<cf::scene::Scene> got;
  auto r = cf::synth::synthesize(o, [&](cf::scene::Scene&& s) { got.push_back(std::move(s)); });
  ASSERT_TRUE(r.ok()) << joined(r.diagnostics());
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].ego.id, "veh10");
  EXPECT_EQ(got[0].meta.at("sumo.ego_choice"), "given");
}

}  // namespace
