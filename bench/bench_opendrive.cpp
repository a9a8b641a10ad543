// Parse + convert of the esmini fabriksgatan town (16 roads, 1 junction), and lane lookup on it.
#include <benchmark/benchmark.h>

#include <fstream>
#include <sstream>

#include "cf/io/opendrive.hpp"
#include "cf/io/opendrive_lookup.hpp"

namespace {

std::string fabriksgatan() {
  std::ifstream in(std::string(CF_SHARED_DIR) + "/data/esmini/resources/xodr/fabriksgatan.xodr", std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void BM_OpenDriveParse(benchmark::State& state) {
  const std::string xml = fabriksgatan();
  const cf::io::OpenDriveOptions opt;
  for (auto _ : state) {
    auto r = cf::io::read_opendrive_string(xml, "fabriksgatan.xodr", opt);
    if (!r) state.SkipWithError("parse failed");
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_OpenDriveParse)->Unit(benchmark::kMillisecond);

void BM_OpenDriveParseAndConvert(benchmark::State& state) {
  const std::string xml = fabriksgatan();
  const cf::io::OpenDriveOptions opt;
  std::size_t lanes = 0;
  for (auto _ : state) {
    auto r = cf::io::read_opendrive_string(xml, "fabriksgatan.xodr", opt);
    if (!r) {
      state.SkipWithError("parse failed");
      break;
    }
    const auto m = cf::io::to_scene_map(*r, opt);
    lanes = m.lanes.size();
    benchmark::DoNotOptimize(m);
  }
  state.counters["lanes"] = static_cast<double>(lanes);
}
BENCHMARK(BM_OpenDriveParseAndConvert)->Unit(benchmark::kMillisecond);

void BM_LaneLocate(benchmark::State& state) {
  const cf::io::OpenDriveOptions opt;
  auto r = cf::io::read_opendrive_string(fabriksgatan(), "fabriksgatan.xodr", opt);
  if (!r) {
    state.SkipWithError("parse failed");
    return;
  }
  const auto m = cf::io::to_scene_map(*r, opt);
  const cf::io::LaneLocator loc(m);
  double x = -50.0;
  for (auto _ : state) {
    x = x > 50.0 ? -50.0 : x + 0.37;
    benchmark::DoNotOptimize(loc.locate(cf::Pose2{{x, -3.0}, 0.1}));
  }
}
BENCHMARK(BM_LaneLocate);

}  // namespace

BENCHMARK_MAIN();
