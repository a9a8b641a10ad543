// Bench2Drive conversion throughput: frames (decision times) converted per second from the 60-frame synthetic
// clip of tests/data/bench2drive, without a map and with the Town99 OpenDRIVE map parsed once and cached.
// Each iteration converts the whole clip (60 anno files read and parsed, 60 scenes assembled); the scenes are
// consumed by a counting sink. `BM_ParseFrame` isolates gunzip + Python-JSON parsing of one frame file.
#include <benchmark/benchmark.h>

#include <string>

#include "cf/io/bench2drive.hpp"
#include "cf/io/native_scene.hpp"
#include "cf/io/opendrive.hpp"

namespace {

const std::string kData = std::string(CF_REPO_DIR) + "/tests/data/bench2drive/";
const std::string kClip = kData + "Synthetic_Town99_Route7_Weather3";

cf::io::Bench2DriveOptions partial() {
  cf::io::Bench2DriveOptions o;
  o.require_full_history = false;  // every frame is a decision time
  o.require_full_future = false;
  return o;
}

void run_clip(benchmark::State& state, cf::io::Bench2DriveConverter& conv, bool write_json) {
  std::int64_t scenes = 0;
  std::size_t bytes = 0;
  for (auto _ : state) {
    conv.convert_clip(
        kClip,
        [&](cf::scene::Scene&& s) {
          if (write_json) bytes += cf::io::write_scene_json(s).size();
          benchmark::DoNotOptimize(s.agents.data());
          ++scenes;
          return true;
        },
        [](const cf::Diagnostic&) {});
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(scenes), benchmark::Counter::kIsRate);
  if (write_json) state.counters["json_bytes_per_scene"] = static_cast<double>(bytes) / static_cast<double>(scenes);
}

void BM_ConvertClipNoMap(benchmark::State& state) {
  cf::io::Bench2DriveConverter conv(partial());
  run_clip(state, conv, false);
}
BENCHMARK(BM_ConvertClipNoMap)->Unit(benchmark::kMillisecond);

void BM_ConvertClipCachedMap(benchmark::State& state) {
  cf::io::Bench2DriveConverter conv(partial());
  auto odr = cf::io::read_opendrive_file(kData + "Town99.xodr", cf::io::OpenDriveOptions{});
  if (!odr) {
    state.SkipWithError("cannot read Town99.xodr");
    return;
  }
  conv.add_map("Town99", cf::io::to_scene_map(odr.value(), cf::io::OpenDriveOptions{}));
  run_clip(state, conv, state.range(0) != 0);
}
BENCHMARK(BM_ConvertClipCachedMap)->Arg(0)->Arg(1)->ArgName("write_json")->Unit(benchmark::kMillisecond);

void BM_ParseFrame(benchmark::State& state) {
  const std::string file = kClip + "/anno/00030.json.gz";
  for (auto _ : state) {
    auto f = cf::io::read_bench2drive_frame_file(file, 30);
    benchmark::DoNotOptimize(f.ok());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ParseFrame)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
