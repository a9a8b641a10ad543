// The C++ side of the Python package on the bench_rules scene (bench/bench_rules_scene.hpp): a batch of
// 1,024 candidates checked by cf::python::check_batch on 1 and 2 threads, and the reward of eq. 20 for the
// same batch. Goal (issue 14): >= 20,000 candidates/s on one core. The Python-side figures (overhead per
// batch, ShardDataset throughput) come from python/bench/bench_python.py, which gets the scene from
// `bench_python_batch --write-scene FILE`.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iostream>
#include <vector>

#include "batch_check.hpp"
#include "bench_rules_scene.hpp"
#include "cf/io/native_scene.hpp"
#include "reward.hpp"

namespace {

using cf::python::kTargets;

/// The bench_rules scene with the ego lane's centreline as its route (the native format requires a route;
/// bench_rules has none, so route.consistency is not applicable there and applies here).
cf::scene::Scene scene_with_route() {
  cf::scene::Scene s = cf::bench::make_scene();
  const auto* lane = s.map.find_lane("lane05");
  s.route.polyline = lane->centerline;
  s.route.lane_ids = {"lane05"};
  return s;
}

/// The scene as the Python package sees it: written as cfgen.scene and read back.
std::shared_ptr<cf::python::SceneHandle> bench_scene() {
  const std::string text = cf::io::write_scene_json(scene_with_route());
  auto r = cf::io::read_scene_json(text, "bench_rules.json");
  if (!r) throw std::runtime_error(cf::format_diagnostic(r.diagnostics().front()));
  return std::make_shared<cf::python::SceneHandle>(std::move(r).value(), "");
}

/// Candidate i (the formula of bench_python.py): lateral target dy in [-3.5, 3.5] m reached with a
/// smoothstep over 3 s, constant speed v in [6, 14] m/s, x = v t; headings from the path tangents.
struct Batch {
  std::vector<double> paths, speeds;
  explicit Batch(std::size_t n) : paths(n * 2 * kTargets), speeds(n * kTargets) {
    for (std::size_t i = 0; i < n; ++i) {
      const double dy = -3.5 + 7.0 * static_cast<double>((i * 37) % 64) / 63.0;
      const double v = 6.0 + 8.0 * static_cast<double>((i * 11) % 32) / 31.0;
      for (int k = 0; k < kTargets; ++k) {
        const double t = 0.5 * (k + 1), f = std::min(1.0, t / 3.0);
        paths[(i * kTargets + k) * 2] = v * t;
        paths[(i * kTargets + k) * 2 + 1] = dy * (3 * f * f - 2 * f * f * f);
        speeds[i * kTargets + k] = v;
      }
    }
  }
  cf::python::CandidateBatch view() const {
    cf::python::CandidateBatch b;
    b.n = speeds.size() / kTargets;
    b.paths = paths.data();
    b.speeds = speeds.data();
    return b;
  }
};

void BM_CheckBatch(benchmark::State& state) {
  const auto scene = bench_scene();
  const auto setup = scene->setup(cf::python::default_thresholds(), {});
  const std::size_t n = 1024, r = setup->rule_names.size();
  const Batch batch(n);
  std::vector<std::uint8_t> exec(n);
  std::vector<std::int8_t> verdict(n * r);
  std::vector<double> measured(n * r), threshold(n * r), first(n * r);
  const cf::python::BatchOutputs out{exec.data(), verdict.data(), measured.data(), threshold.data(), first.data()};
  for (auto _ : state) cf::python::check_batch(scene->scene(), *setup, batch.view(), out, static_cast<unsigned>(state.range(0)));
  std::size_t executable = 0;
  for (auto e : exec) executable += e;
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
  state.counters["executable_share"] = static_cast<double>(executable) / static_cast<double>(n);
}
BENCHMARK(BM_CheckBatch)->ArgName("jobs")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RewardBatch(benchmark::State& state) {
  const auto scene = bench_scene();
  const auto t = cf::python::default_thresholds();
  const auto setup = scene->setup(t, {});
  const auto labels = scene->class_labels(t);
  const std::size_t n = 1024;
  const Batch batch(n);
  const std::vector<std::string> texts(n, "change to the left lane");
  const std::vector<double> scores(n, 0.8);
  std::vector<double> d[9];
  for (auto& v : d) v.resize(n);
  std::vector<std::uint8_t> u[5];
  for (auto& v : u) v.resize(n);
  std::vector<std::int8_t> status(n);
  std::vector<std::string> ids;
  const cf::python::RewardOutputs out{d[0].data(), d[1].data(), d[2].data(), d[3].data(), d[4].data(), d[5].data(),
                                      d[6].data(), d[7].data(), d[8].data(), u[0].data(), u[1].data(), u[2].data(),
                                      u[3].data(), u[4].data(), status.data(), &ids};
  const cf::python::RewardWeights w;
  for (auto _ : state)
    cf::python::compute_reward(scene->scene(), *setup, *labels, texts, batch.view(), scores.data(), w, out, 1);
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
}
BENCHMARK(BM_RewardBatch)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::strcmp(argv[1], "--write-scene") == 0) {
    std::ofstream(argv[2], std::ios::binary) << cf::io::write_scene_json(scene_with_route());
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
