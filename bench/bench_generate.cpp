// End-to-end generator throughput: parsed scenes -> serialised tuples (cues, activation, candidates, rule
// checks, fallback, JSON). Two workloads per scene set: the cue-activated classes (~10-13 tuples per scene)
// and every class forced (`GeneratorOptions::all_classes`, `generate --all-classes`: 31 tuples per scene),
// which is issue 4's "about 30 candidates" goal of 300 scenes/s per core. One core (the Generator is
// single-threaded per scene; `cfgen generate --jobs N` scales across scenes).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "cf/base/atomic_file.hpp"
#include "cf/core/generate.hpp"
#include "cf/io/bench2drive.hpp"
#include "cf/io/native_scene.hpp"
#include "cf/io/opendrive.hpp"

namespace {

std::vector<cf::scene::Scene> load_examples() {
  std::vector<cf::scene::Scene> out;
  for (const char* n : {"blocked_lane", "intersection_turn", "lane_change_traffic", "multi_lane_leader",
                        "pedestrian_crosswalk", "red_light"}) {
    auto r = cf::io::read_scene_file(std::string(CF_REPO_DIR) + "/examples/scenes/" + n + ".json");
    if (!r) throw std::runtime_error(std::string("cannot read example scene ") + n);
    out.push_back(*r);
  }
  return out;
}

/// Generates the scenes round-robin; counters: scenes/s, tuples per scene, CPU time per tuple (planning,
/// rule checks, JSON; the scene's share of cues, SceneContext and the fallback included), output bytes.
/// With `write_file`, every tuple line is also written to a file the way `cfgen generate` writes it
/// (cf::AtomicFile: buffered writes, fsync and rename at the end), so the figure runs "to written tuples".
void run_generator(benchmark::State& state, const std::vector<cf::scene::Scene>& scenes, bool all_classes,
                   bool write_file = false) {
  cf::core::GeneratorOptions o;
  o.tool_version = "bench";
  o.all_classes = all_classes;
  const cf::core::Generator gen(o);
  const std::string path =
      (std::filesystem::temp_directory_path() / ("cfgen_bench_generate." + std::to_string(::getpid()) + ".jsonl")).string();
  std::unique_ptr<cf::AtomicFile> out;
  if (write_file) out = std::make_unique<cf::AtomicFile>(path);
  std::size_t i = 0, tuples = 0, bytes = 0;
  for (auto _ : state) {
    const auto st = gen.run(scenes[i++ % scenes.size()]);
    tuples += st.tuples.size();
    for (const auto& t : st.tuples) {
      bytes += t.json.size() + 1;
      if (out) {
        out->write(t.json);
        out->write("\n");
      }
    }
    benchmark::DoNotOptimize(st);
  }
  if (out) {
    out->commit();
    std::filesystem::remove(path);
  }
  state.counters["scenes_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["tuples_per_scene"] = static_cast<double>(tuples) / static_cast<double>(state.iterations());
  state.counters["time_per_tuple"] =
      benchmark::Counter(static_cast<double>(tuples), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetBytesProcessed(static_cast<std::int64_t>(bytes));
}

// The example scenes activate ~10 classes each; with all classes forced, 31 tuples each.
void BM_GenerateExampleScene(benchmark::State& state) {
  static const auto scenes = load_examples();
  run_generator(state, scenes, false);
}
BENCHMARK(BM_GenerateExampleScene)->Unit(benchmark::kMicrosecond);
void BM_GenerateExampleSceneAllClasses(benchmark::State& state) {
  static const auto scenes = load_examples();
  run_generator(state, scenes, true);
}
BENCHMARK(BM_GenerateExampleSceneAllClasses)->Unit(benchmark::kMicrosecond);

// The same on the decision frames of a Bench2Drive-format clip converted with its OpenDRIVE town (the paper's
// kind of data; tests/data/bench2drive, synthetic): the map crop (60 m) carries the sampled lane geometry, so
// scene context, lane projections and boundary checks cost more than on the hand-made examples.
std::vector<cf::scene::Scene> load_bench2drive() {
  const std::string dir = std::string(CF_REPO_DIR) + "/tests/data/bench2drive/";
  auto odr = cf::io::read_opendrive_file(dir + "Town99.xodr", cf::io::OpenDriveOptions{});
  if (!odr) throw std::runtime_error("cannot read Town99.xodr");
  cf::io::Bench2DriveConverter conv;
  conv.add_map("Town99", cf::io::to_scene_map(odr.value(), cf::io::OpenDriveOptions{}));
  std::vector<cf::scene::Scene> out;
  conv.convert_clip(
      dir + "Synthetic_Town99_Route7_Weather3",
      [&](cf::scene::Scene&& s) {
        out.push_back(std::move(s));
        return true;
      },
      [](const cf::Diagnostic&) {});
  if (out.empty()) throw std::runtime_error("the Bench2Drive clip gave no scene");
  return out;
}

void BM_GenerateBench2DriveFrame(benchmark::State& state) {
  static const auto scenes = load_bench2drive();
  run_generator(state, scenes, false);
}
BENCHMARK(BM_GenerateBench2DriveFrame)->Unit(benchmark::kMicrosecond);
void BM_GenerateBench2DriveFrameAllClasses(benchmark::State& state) {
  static const auto scenes = load_bench2drive();
  run_generator(state, scenes, true);
}
BENCHMARK(BM_GenerateBench2DriveFrameAllClasses)->Unit(benchmark::kMicrosecond);
void BM_GenerateBench2DriveFrameAllClassesWritten(benchmark::State& state) {
  static const auto scenes = load_bench2drive();
  run_generator(state, scenes, true, true);
}
BENCHMARK(BM_GenerateBench2DriveFrameAllClassesWritten)->Unit(benchmark::kMicrosecond)->UseRealTime();

/// Every scene of a set once per iteration, all classes forced: the same work as the round-robin benchmarks
/// above over a whole number of passes, so that an instruction count of one iteration (callgrind, which
/// stops Google Benchmark after its first iteration) covers every scene instead of only the first.
void run_pass(benchmark::State& state, const std::vector<cf::scene::Scene>& scenes) {
  cf::core::GeneratorOptions o;
  o.tool_version = "bench";
  o.all_classes = true;
  const cf::core::Generator gen(o);
  std::size_t tuples = 0;
  for (auto _ : state) {
    for (const auto& sc : scenes) {
      const auto st = gen.run(sc);
      tuples += st.tuples.size();
      benchmark::DoNotOptimize(st);
    }
  }
  const auto n = static_cast<double>(state.iterations() * scenes.size());
  state.counters["scenes_per_s"] = benchmark::Counter(n, benchmark::Counter::kIsRate);
  state.counters["tuples_per_scene"] = static_cast<double>(tuples) / n;
}
void BM_GenerateExampleScenesPassAllClasses(benchmark::State& state) {
  static const auto scenes = load_examples();
  run_pass(state, scenes);
}
BENCHMARK(BM_GenerateExampleScenesPassAllClasses)->Unit(benchmark::kMillisecond);
void BM_GenerateBench2DrivePassAllClasses(benchmark::State& state) {
  static const auto scenes = load_bench2drive();
  run_pass(state, scenes);
}
BENCHMARK(BM_GenerateBench2DrivePassAllClasses)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
