// Issue 13, point 5: what trajectory feasibility and the embedded tracker cost per candidate (one core).
// Goals: kinematics.feasibility <= 3 us per candidate, tracking <= 20 us per candidate.
//  * BM_RuleAlone: one rule's check() on a prepared CheckContext (the rollout built outside the loop), i.e. what
//    the rule adds to a candidate's check beyond the engine's shared work (rollout, lanes, followers).
//  * BM_Track: cf::track::track alone (0.1 s steps over 4 s) on a lane change and on a stop profile.
//  * BM_CheckTrackedOverCheck: RuleEngine::check_tracked against check, all rules (what --track costs).
// The candidates are bench_rules' (10 m/s, 8 targets at 0.5 s) plus a 3 m/s^2 stop from 10 m/s.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdint>
#include <string>

#include "bench_rules_scene.hpp"
#include "cf/rules/engine.hpp"
#include "cf/track/tracker.hpp"

namespace {

using cf::bench::make_candidate;
using cf::bench::make_scene;

/// Braking from 10 m/s at 3 m/s^2 to a standstill (3.33 s), then standing: the planner's stop profiles' shape.
cf::scene::Trajectory make_stop() {
  cf::scene::Trajectory t;
  const double y0 = 5.5 * cf::bench::kLaneWidth, v0 = 10.0, a = 3.0, t_stop = v0 / a;
  for (int k = 0; k <= 8; ++k) {
    const double ts = std::min(0.5 * k, t_stop);
    cf::Pose2 p;
    p.position = {v0 * ts - 0.5 * a * ts * ts, y0};
    t.push_back(static_cast<std::int64_t>(k) * 500'000, p, std::max(0.0, v0 - a * 0.5 * k));
  }
  return t;
}

const cf::scene::Trajectory& candidate(std::int64_t which) {
  static const cf::scene::Trajectory change = make_candidate(true), stop = make_stop();
  return which == 0 ? change : stop;
}

const char* candidate_name(std::int64_t which) { return which == 0 ? "lane change" : "stop"; }

void BM_RuleAlone(benchmark::State& state) {
  static const char* kRules[] = {"kinematics.feasibility", "comfort.nuplan", "kinematics.tracking"};
  const std::string name = kRules[state.range(0)];
  const cf::scene::Scene scene = make_scene();
  const cf::rules::Thresholds th;
  const auto geo = cf::rules::SceneContext::build(scene, th);
  const auto registry = cf::rules::builtin_rules(th).select({name}).value();
  const cf::rules::RuleEngine engine(registry, th);
  const auto& traj = candidate(state.range(1));
  const auto rollout = engine.rollout(scene, traj);
  const cf::rules::CandidateIntent intent;
  const cf::rules::CheckContext ctx{scene, geo, rollout, traj, intent, th};
  const auto rule = registry.rules().front();  // a copy of the pointer (the registry is a local)
  for (auto _ : state) benchmark::DoNotOptimize(rule->check(ctx));
  state.SetLabel(name + ", " + candidate_name(state.range(1)));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RuleAlone)
    ->ArgNames({"rule", "candidate"})
    ->ArgsProduct({{0, 1, 2}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);

void BM_Track(benchmark::State& state) {
  const cf::rules::Thresholds th;
  const auto config = cf::rules::tracker_config(th);
  const auto& traj = candidate(state.range(0));
  double err = 0.0;
  for (auto _ : state) {
    auto r = cf::track::track(traj, config);
    err = r.value().max_lateral_error_m;
    benchmark::DoNotOptimize(r);
  }
  state.counters["max_lateral_error_m"] = err;
  state.SetLabel(candidate_name(state.range(0)));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Track)->ArgName("candidate")->DenseRange(0, 1)->Unit(benchmark::kMicrosecond);

void BM_CheckTrackedOverCheck(benchmark::State& state) {
  const cf::scene::Scene scene = make_scene();
  const cf::rules::Thresholds th;
  const auto geo = cf::rules::SceneContext::build(scene, th);
  const cf::rules::RuleEngine engine(cf::rules::builtin_rules(th), th);
  const auto& traj = candidate(state.range(1));
  cf::rules::CandidateIntent intent;
  if (state.range(1) == 0) intent.target_lane_id = "lane06";
  const bool tracked = state.range(0) == 1;
  for (auto _ : state) {
    if (tracked) benchmark::DoNotOptimize(engine.check_tracked(geo, scene, traj, intent));
    else benchmark::DoNotOptimize(engine.check(geo, scene, traj, intent));
  }
  state.SetLabel(std::string(tracked ? "check_tracked, " : "check, ") + candidate_name(state.range(1)));
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CheckTrackedOverCheck)
    ->ArgNames({"tracked", "candidate"})
    ->ArgsProduct({{0, 1}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
