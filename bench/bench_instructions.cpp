// Instruction normalisation and action labelling throughput (cf_core library part).
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "cf/core/action_labels.hpp"
#include "cf/core/normalize.hpp"

namespace {

const std::vector<std::string> kTexts = {
    "follow the route", "Could you please switch to the left lane now?", "come to a stop", "speed up a little",
    "go around the obstacle on the left", "change lanes", "do a backflip", "merge right and slow down",
    "change lanes while giving way", "turn left and accelerate", "slow down or stop", "drive in the oncoming lane"};

void BM_NormalizeMixed(benchmark::State& state) {
  std::size_t i = 0;
  for (auto _ : state) {
    auto r = cf::core::normalize_instruction(kTexts[i++ % kTexts.size()]);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
BENCHMARK(BM_NormalizeMixed);

void BM_NormalizeLongText(benchmark::State& state) {
  std::string text;
  for (int k = 0; k < state.range(0); ++k) text += "please keep going and ";
  text += "stop";
  for (auto _ : state) {
    auto r = cf::core::normalize_instruction(text);
    benchmark::DoNotOptimize(r);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * text.size()));
}
BENCHMARK(BM_NormalizeLongText)->Arg(4)->Arg(64)->Arg(1024);

void BM_LabelAction(benchmark::State& state) {
  cf::core::ActionTarget t;
  for (int i = 1; i <= 8; ++i) {
    t.path_ego_m.emplace_back(2.5 * i, 0.4 * i);
    t.speed_mps.push_back(6.0 - 0.2 * i);
  }
  t.executability = 0.8;
  for (auto _ : state) {
    auto r = cf::core::label_action(t);
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_LabelAction);

}  // namespace

BENCHMARK_MAIN();
