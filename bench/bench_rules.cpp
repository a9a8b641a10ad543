// All eight rules on one candidate vs 50 agents, a 500-vertex drivable polygon and 20 lanes.
// Goal: >= 20,000 candidates/s on one core (<= 50 us per candidate), SceneContext built once outside the loop.

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <string>

#include "bench_rules_scene.hpp"
#include "cf/rules/engine.hpp"

namespace {

using cf::bench::make_candidate;
using cf::bench::make_scene;
using cf::scene::Scene;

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
BENCHMARK(BM_SingleRule)->DenseRange(0, 12)->Unit(benchmark::kMicrosecond);  // the thirteen built-in rules

void BM_BuildSceneContext(benchmark::State& state) {
  const Scene scene = make_scene();
  const cf::rules::Thresholds th;
  for (auto _ : state) benchmark::DoNotOptimize(cf::rules::SceneContext::build(scene, th));
}
BENCHMARK(BM_BuildSceneContext)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
