// CommonRoad conversion throughput on the shared US101 sample (tests/data/commonroad/USA_US101-4_1_T-1.xml:
// 12 lanelets, 22 cars, 101 steps; every car an ego in turn, 347 decision steps with 1.5 s history and 4.0 s
// future). `BM_ParseSample` reads and parses the 608 kB XML; `BM_ConvertParsed` assembles the 347 scenes
// from the parsed scenario (map, crops, agents, routes); `BM_ConvertFile` is both, as `cfgen generate
// --commonroad` does per file; write_json=1 also serialises every scene as `cfgen convert` does.
#include <benchmark/benchmark.h>

#include <string>

#include "cf/io/commonroad.hpp"
#include "cf/io/native_scene.hpp"

namespace {

const std::string kSample = std::string(CF_REPO_DIR) + "/tests/data/commonroad/USA_US101-4_1_T-1.xml";

void BM_ParseSample(benchmark::State& state) {
  for (auto _ : state) {
    auto r = cf::io::read_commonroad_file(kSample);
    benchmark::DoNotOptimize(r.ok());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ParseSample)->Unit(benchmark::kMillisecond);

void count(benchmark::State& state, std::int64_t scenes, std::size_t bytes) {
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(scenes), benchmark::Counter::kIsRate);
  if (bytes) state.counters["json_bytes_per_scene"] = static_cast<double>(bytes) / static_cast<double>(scenes);
}

void BM_ConvertParsed(benchmark::State& state) {
  auto parsed = cf::io::read_commonroad_file(kSample);
  if (!parsed) {
    state.SkipWithError("cannot read the sample");
    return;
  }
  std::int64_t scenes = 0;
  for (auto _ : state) {
    cf::io::CommonRoadConverter conv;
    conv.convert(
        parsed.value(),
        [&](cf::scene::Scene&& s) {
          benchmark::DoNotOptimize(s.agents.data());
          ++scenes;
          return true;
        },
        [](const cf::Diagnostic&) {});
  }
  count(state, scenes, 0);
}
BENCHMARK(BM_ConvertParsed)->Unit(benchmark::kMillisecond);

void BM_ConvertFile(benchmark::State& state) {
  const bool write_json = state.range(0) != 0;
  std::int64_t scenes = 0;
  std::size_t bytes = 0;
  for (auto _ : state) {
    cf::io::CommonRoadConverter conv;
    conv.convert_file(
        kSample,
        [&](cf::scene::Scene&& s) {
          if (write_json) bytes += cf::io::write_scene_json(s).size();
          benchmark::DoNotOptimize(s.agents.data());
          ++scenes;
          return true;
        },
        [](const cf::Diagnostic&) {});
  }
  count(state, scenes, bytes);
}
BENCHMARK(BM_ConvertFile)->Arg(0)->Arg(1)->ArgName("write_json")->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
