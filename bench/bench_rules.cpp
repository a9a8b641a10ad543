// All eight rules on one candidate vs 50 agents, a 500-vertex drivable polygon and 20 lanes.
// Goal: >= 20,000 candidates/s on one core (<= 50 us per candidate), SceneContext built once outside the loop.

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>

#include "cf/rules/engine.hpp"

namespace {

using cf::scene::Scene;

constexpr int kLanes = 20;
constexpr double kLaneWidth = 3.5;
constexpr double kLength = 400.0;

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
}

Scene make_scene() {
  Scene s;
  s.id = "bench_rules";
  s.ego.footprint = {4.8, 2.0, 1.0};
  for (int i = 0; i < 4; ++i) {
    cf::scene::EgoState e;
    e.t_us = (i - 3) * 500'000;
    e.pose.position = {10.0 * (i - 3) * 0.5, 5 * kLaneWidth + 0.5 * kLaneWidth};
    e.speed_mps = 10.0;
    s.ego.history.push_back(e);
  }
  // 20 parallel lanes, alternating markings; the outermost boundaries are road edges.
  for (int l = 0; l < kLanes; ++l) {
    cf::scene::Lane lane;
    char id[16];
    std::snprintf(id, sizeof id, "lane%02d", l);
    lane.id = id;
    const double y = (l + 0.5) * kLaneWidth;
    const bool forward = l < kLanes / 2;
    const double x0 = forward ? -50.0 : kLength, x1 = forward ? kLength : -50.0;
    const double side = forward ? 1.0 : -1.0;
    for (int k = 0; k <= 20; ++k) {
      const double x = x0 + (x1 - x0) * k / 20.0;
      lane.centerline.emplace_back(x, y);
      lane.left.polyline.emplace_back(x, y + side * 0.5 * kLaneWidth);
      lane.right.polyline.emplace_back(x, y - side * 0.5 * kLaneWidth);
    }
    lane.left.marking = (l == kLanes - 1 || l == kLanes / 2 - 1) ? cf::scene::MarkingType::kDoubleSolid
                                                                  : cf::scene::MarkingType::kDashed;
    lane.right.marking = (l == 0 || l == kLanes - 1) ? cf::scene::MarkingType::kRoadEdge : cf::scene::MarkingType::kDashed;
    s.map.lanes.push_back(lane);
  }
  // 500-vertex drivable polygon: the road rectangle with 125 vertices per side and a slight wiggle.
  cf::PolygonWithHoles2 area;
  const double ymax = kLanes * kLaneWidth;
  auto wig = [](int k) { return 0.05 * ((k % 2) ? 1.0 : -1.0); };
  for (int k = 0; k < 125; ++k) area.outer.vertices.emplace_back(-50.0 + (kLength + 50.0) * k / 125.0, wig(k) - 0.1);
  for (int k = 0; k < 125; ++k) area.outer.vertices.emplace_back(kLength + wig(k) + 0.1, ymax * k / 125.0);
  for (int k = 0; k < 125; ++k) area.outer.vertices.emplace_back(kLength - (kLength + 50.0) * k / 125.0, ymax + wig(k) + 0.1);
  for (int k = 0; k < 125; ++k) area.outer.vertices.emplace_back(-50.0 + wig(k) - 0.1, ymax - ymax * k / 125.0);
  s.map.drivable.push_back(area);
  // A signalised stop line across the forward lanes, a crosswalk behind it.
  cf::scene::StopLine sl;
  sl.id = "sl1";
  sl.line = {{120.0, 0.0}, {120.0, ymax / 2}};
  sl.lane_ids = {"lane05"};
  sl.signal_id = "tl1";
  s.map.stop_lines.push_back(sl);
  cf::scene::Signal sig;
  sig.id = "tl1";
  sig.states = {{-1'000'000, cf::scene::SignalState::kGreen}};
  sig.controlled_lanes = {"lane05"};
  s.map.signals.push_back(sig);
  s.map.crosswalks.push_back({"cw1", cf::Polygon2{{{125.0, 0.0}, {129.0, 0.0}, {129.0, ymax}, {125.0, ymax}}}});
  // 50 agents: 44 vehicles in the lanes, 4 pedestrians, 2 cones.
  std::mt19937_64 rng(7);
  for (int i = 0; i < 50; ++i) {
    cf::scene::Agent a;
    char id[16];
    std::snprintf(id, sizeof id, "a%02d", i);
    a.id = id;
    double x, y, yaw, v;
    if (i < 44) {
      const int l = static_cast<int>(uniform(rng, 0, kLanes));
      y = (l + 0.5) * kLaneWidth;
      x = uniform(rng, -40.0, 300.0);
      if (l == 5 && x > -20 && x < 60) x += 80;  // keep the ego lane ahead clear for the candidate
      yaw = l < kLanes / 2 ? 0.0 : M_PI;
      v = uniform(rng, 0.0, 14.0);
    } else if (i < 48) {
      a.cls = cf::scene::AgentClass::kPedestrian;
      a.length_m = a.width_m = 0.6;
      x = uniform(rng, 124.0, 130.0);
      y = uniform(rng, ymax * 0.6, ymax);
      yaw = -M_PI / 2;
      v = 1.3;
    } else {
      a.cls = cf::scene::AgentClass::kStaticObstacle;
      a.length_m = a.width_m = 0.5;
      x = uniform(rng, 150.0, 250.0);
      y = uniform(rng, 0.5, ymax - 0.5);
      yaw = 0.0;
      v = 0.0;
    }
    cf::Pose2 p;
    p.position = {x, y};
    p.yaw_rad = yaw;
    a.trajectory = cf::scene::constant_velocity_prediction(p, v, 4'000'000, 100'000);
    a.predicted = true;
    s.agents.push_back(a);
  }
  cf::scene::sort_by_id(s);
  return s;
}

// Lane change from lane05 into lane06 over 4 s at 10 m/s, sampled at 0.5 s (or, with change = false, keeping
// lane05, whose 40 m ahead are clear: an executable candidate).
cf::scene::Trajectory make_candidate(bool change = true) {
  cf::scene::Trajectory t;
  const double y0 = 5.5 * kLaneWidth;
  for (int k = 0; k <= 8; ++k) {
    const double ts = 0.5 * k;
    const double f = std::min(1.0, ts / 3.0);
    const double y = y0 + (change ? kLaneWidth * (3 * f * f - 2 * f * f * f) : 0.0);
    const double dy = change && ts < 3.0 ? kLaneWidth * (6 * f - 6 * f * f) / 3.0 : 0.0;
    cf::Pose2 p;
    p.position = {10.0 * ts, y};
    p.yaw_rad = std::atan2(dy, 10.0);
    t.push_back(static_cast<std::int64_t>(k) * 500'000, p, 10.0);
  }
  return t;
}

void BM_CheckCandidateAllRules(benchmark::State& state) {
  const Scene scene = make_scene();
  const cf::rules::Thresholds th;
  const auto geo = cf::rules::SceneContext::build(scene, th);
  // range(1) == 1: the eight rules of Algorithm 1 only (the benchmark), without route.consistency.
  auto rules = cf::rules::builtin_rules(th);
  if (state.range(1) == 1) {
    std::vector<std::string> eight;
    for (const auto& n : rules.names())
      if (n != "route.consistency") eight.push_back(n);
    rules = rules.select(eight).value();
  }
  const cf::rules::RuleEngine engine(std::move(rules), th);
  const bool change = state.range(0) == 1;
  const auto traj = make_candidate(change);
  cf::rules::CandidateIntent intent;
  if (change) intent.target_lane_id = "lane06";
  // The candidate's verdict, computed once outside the timed loop (it is the same every iteration): the lane
  // change (arg 1) meets a21 in lane06, so safety.clearance and safety.ttc fail and their first-violation
  // searches are part of what is timed; keeping the lane (arg 0) passes every rule.
  const auto once = engine.check(geo, scene, traj, intent);
  std::string failed;
  for (const auto& r : once.results)
    if (r.verdict == cf::rules::Verdict::kFail) failed += (failed.empty() ? "" : ",") + r.rule;
  for (auto _ : state) {
    auto rep = engine.check(geo, scene, traj, intent);
    benchmark::DoNotOptimize(rep);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["executable"] = once.executable ? 1.0 : 0.0;
  state.SetLabel("fails: " + (failed.empty() ? std::string("none") : failed));
}
BENCHMARK(BM_CheckCandidateAllRules)
    ->ArgNames({"lane_change", "paper_rules_only"})
    ->Args({1, 0})
    ->Args({0, 0})
    ->Args({1, 1})
    ->Args({0, 1})
    ->Unit(benchmark::kMicrosecond);

// Per-rule cost on the same candidate.
void BM_SingleRule(benchmark::State& state) {
  const Scene scene = make_scene();
  const cf::rules::Thresholds th;
  const auto geo = cf::rules::SceneContext::build(scene, th);
  const auto names = cf::rules::builtin_rules(th).names();
  const std::string name = names.at(static_cast<std::size_t>(state.range(0)));
  const cf::rules::RuleEngine engine(cf::rules::builtin_rules(th).select({name}).value(), th);
  const auto traj = make_candidate();
  cf::rules::CandidateIntent intent;
  intent.target_lane_id = "lane06";
  for (auto _ : state) benchmark::DoNotOptimize(engine.check(geo, scene, traj, intent));
  state.SetLabel(name);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SingleRule)->DenseRange(0, 11)->Unit(benchmark::kMicrosecond);  // the twelve built-in rules

void BM_BuildSceneContext(benchmark::State& state) {
  const Scene scene = make_scene();
  const cf::rules::Thresholds th;
  for (auto _ : state) benchmark::DoNotOptimize(cf::rules::SceneContext::build(scene, th));
}
BENCHMARK(BM_BuildSceneContext)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
