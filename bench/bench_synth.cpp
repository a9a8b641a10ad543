// cf::synth throughput: whole `synthesize` runs on the generated grid (netgenerate + randomTrips + libsumo +
// scene assembly). Reports scenes per second; one iteration is one complete run (SUMO runs are sequential).
#include <benchmark/benchmark.h>

#include "cf/synth/synth.hpp"

namespace {

void BM_SynthGrid(benchmark::State& state) {
  cf::synth::SynthOptions o;
  o.seed = 7;
  o.scenes = static_cast<int>(state.range(0));
  o.egos_per_decision = static_cast<int>(state.range(1));
  o.interval_s = 2.0;
  std::int64_t scenes = 0;
  for (auto _ : state) {
    auto r = cf::synth::synthesize(o, [&](cf::scene::Scene&& s) { benchmark::DoNotOptimize(s.agents.size()); });
    if (!r) {
      state.SkipWithError("synthesize failed");
      return;
    }
    scenes += r->scenes;
  }
  state.counters["scenes_per_s"] = benchmark::Counter(static_cast<double>(scenes), benchmark::Counter::kIsRate);
}
// (scenes, egos per decision time)
BENCHMARK(BM_SynthGrid)->Args({10, 1})->Args({40, 4})->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
