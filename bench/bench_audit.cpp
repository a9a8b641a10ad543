// Throughput of `cfgen audit` (tuple parsing + re-derivation from measurements) and `cfgen render`.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "cf/core/audit.hpp"
#include "cf/core/eval.hpp"
#include "cf/render/render.hpp"
#include "cf/rules/serialize.hpp"

namespace {

std::string tuple_line(int i) {
  const cf::rules::Thresholds t;
  std::vector<cf::rules::RuleResult> rs;
  for (const char* name : {"map.drivable_area", "map.solid_boundary", "safety.clearance", "safety.ttc",
                           "traffic.blocked_lane", "traffic.stop_line", "traffic.wrong_way", "vru.pedestrian_conflict"}) {
    cf::rules::RuleResult r;
    r.rule = name;
    r.verdict = cf::rules::Verdict::kPass;
    r.measured = 1.0 + 0.01 * i;
    r.threshold = cf::rules::decision_threshold(name, t);
    r.unit = "m";
    rs.push_back(r);
  }
  std::string path = "[", num = "[";
  for (int k = 1; k <= 8; ++k) {
    path += (k > 1 ? "," : "") + std::string("[") + std::to_string(5.0 * k) + ",0.1]";
    num += (k > 1 ? "," : "") + std::string("8.5");
  }
  path += "]";
  num += "]";
  return "{\"format\":\"cfgen.tuple\",\"version\":1,\"tuple_id\":\"s#" + std::to_string(i) +
         ":decelerate\",\"scene_id\":\"s\",\"source\":\"native\",\"t0_us\":0,\"sensors\":[],\"ego_history\":[],"
         "\"route_prior\":[[0,0],[4,0]],\"prompt\":\"p\",\"instruction\":{\"text\":\"decelerate\",\"class_id\":"
         "\"decelerate\",\"class_no\":13,\"group\":\"modulation\",\"maneuver\":\"none\",\"modulation\":\"decelerate\"},"
         "\"origin\":\"counterfactual\",\"path\":" + path + ",\"speed\":" + num + ",\"yaw\":" + num +
         ",\"executable\":true,\"fallback_used\":false,\"activation\":\"a\",\"candidate\":{\"path\":" + path +
         ",\"speed\":" + num + ",\"yaw\":" + num + ",\"note\":\"n\",\"kinematics\":{}},\"rules\":" +
         cf::rules::results_json(rs) + ",\"fallback\":null,\"thresholds_digest\":\"" + cf::rules::thresholds_digest(t) +
         "\",\"tool_version\":\"cfgen bench\"}";
}

void BM_ParseAndRederive(benchmark::State& state) {
  const std::string line = tuple_line(7);
  const cf::rules::Thresholds t;
  for (auto _ : state) {
    auto r = cf::core::parse_tuple_line(line, "bench.jsonl", 1);
    benchmark::DoNotOptimize(cf::core::audit_measurements(r.value(), t).from_measurements);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ParseAndRederive);

void BM_RenderScene(benchmark::State& state) {
  cf::scene::Scene s;
  s.id = "bench";
  s.ego.history.resize(1);
  for (int i = 0; i < 6; ++i) {
    cf::scene::Lane l;
    l.id = "l" + std::to_string(i);
    const double y = 3.5 * i;
    l.centerline = {{-60, y}, {60, y}};
    l.left = {{{-60, y + 1.75}, {60, y + 1.75}}, cf::scene::MarkingType::kDashed};
    l.right = {{{-60, y - 1.75}, {60, y - 1.75}}, cf::scene::MarkingType::kSolid};
    s.map.lanes.push_back(l);
  }
  for (int i = 0; i < 30; ++i) {
    cf::scene::Agent a;
    a.id = "a" + std::to_string(i);
    a.trajectory = cf::scene::constant_velocity_prediction(
        cf::Pose2{Eigen::Vector2d(-40 + 3.0 * i, 3.5 * (i % 6)), 0.0}, 5.0, 4'000'000, 100'000);
    s.agents.push_back(a);
  }
  std::vector<cf::render::PathOverlay> ov(10);
  for (auto& o : ov)
    for (int k = 1; k <= 8; ++k) o.path_ego_m.emplace_back(5.0 * k, 0.3 * k);
  cf::render::RenderOptions opt;
  opt.size_px = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(cf::render::render_scene(s, ov, opt).rgb.data());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RenderScene)->Arg(400)->Arg(800)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
