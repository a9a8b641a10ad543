// Issue 17: per-scene cost against scene size, one axis at a time (scaling_scene.hpp), and the fitted growth
// exponent of each axis. Goals: exponent <= 1.2 per axis; a 100,000-vertex drivable area indexed in < 1 s.
//
//   BM_SceneVsVertices/V   drivable boundary vertices 500 .. 100,000 (100 lanes, 20 agents)
//   BM_SceneVsLanes/L      lanes 10 .. 5,000 (500 vertices, 20 agents)
//   BM_SceneVsAgents/A     agents 10 .. 5,000 (500 vertices, 100 lanes)
//   BM_DrivableIndex/V     the drivable area alone (CGAL union + index) for the strip and the 100 m circle
//
// A scene is cf::core::Generator::run with every class forced (31 candidates, the same set at every size):
// cues, SceneContext (drivable union and index, lane grid, boundary indexes, zones), candidates, rule checks,
// fallback and JSON. Forty variants of each scene take turns (their drivable rings start at different vertices),
// so the drivable-area cache never hides the union and index. After the runs the program prints, per
// family, the least-squares slope of log(time) against log(size): the growth exponent.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "cf/core/generate.hpp"
#include "cf/geometry/drivable.hpp"
#include "scaling_scene.hpp"

namespace {

using cf::bench::ScalingSize;

/// Variants of the scene whose drivable rings start at vertices 0, 1, ..., kVariants - 1 (the same area, different
/// keys): more than the entries of SceneContext's drivable-area cache (32, least recently used first out), so cycling
/// through them misses the cache every time and each scene builds its union and index.
constexpr std::size_t kVariants = 40;
std::vector<cf::scene::Scene> scene_variants(const ScalingSize& z) {
  std::vector<cf::scene::Scene> out(kVariants, cf::bench::make_scaling_scene(z));
  for (std::size_t k = 0; k < kVariants; ++k) {
    auto& v = out[k].map.drivable.front().outer.vertices;
    std::rotate(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k % v.size()), v.end());
  }
  return out;
}

void run_scene(benchmark::State& state, const ScalingSize& z) {
  const auto scenes = scene_variants(z);
  cf::core::GeneratorOptions o;
  o.tool_version = "bench";
  o.all_classes = true;
  const cf::core::Generator gen(o);
  std::size_t i = 0, tuples = 0;
  for (auto _ : state) {
    const auto st = gen.run(scenes[i++ % scenes.size()]);
    tuples += st.tuples.size();
    benchmark::DoNotOptimize(st);
  }
  state.counters["tuples_per_scene"] = static_cast<double>(tuples) / static_cast<double>(state.iterations());
}

void BM_SceneVsVertices(benchmark::State& state) {
  run_scene(state, ScalingSize{static_cast<int>(state.range(0)), 100, 20, false});
}
BENCHMARK(BM_SceneVsVertices)
    ->ArgsProduct({{500, 1000, 2000, 5000, 10000, 20000, 50000, 100000}})
    ->Unit(benchmark::kMillisecond);

void BM_SceneVsLanes(benchmark::State& state) {
  run_scene(state, ScalingSize{500, static_cast<int>(state.range(0)), 20, false});
}
BENCHMARK(BM_SceneVsLanes)->ArgsProduct({{10, 20, 50, 100, 200, 500, 1000, 2000, 5000}})->Unit(benchmark::kMillisecond);

void BM_SceneVsAgents(benchmark::State& state) {
  run_scene(state, ScalingSize{500, 100, static_cast<int>(state.range(0)), false});
}
BENCHMARK(BM_SceneVsAgents)->ArgsProduct({{10, 20, 50, 100, 200, 500, 1000, 2000, 5000}})->Unit(benchmark::kMillisecond);

// The drivable area alone: CGAL union (simplicity check, weld, aggregated join) and the query index.
void BM_DrivableIndex(benchmark::State& state) {
  const ScalingSize z{static_cast<int>(state.range(0)), 100, 0, state.range(1) == 1};
  const auto polys = cf::bench::make_scaling_scene(z).map.drivable;
  for (auto _ : state) {
    const cf::geometry::DrivableArea area(polys);
    benchmark::DoNotOptimize(area.empty());
  }
  state.SetLabel(z.circle ? "circle" : "strip");
}
BENCHMARK(BM_DrivableIndex)
    ->ArgNames({"vertices", "circle"})
    ->ArgsProduct({{500, 2000, 8000, 25000, 100000}, {0}})
    ->ArgsProduct({{500, 2000, 8000, 25000, 100000, 200000}, {1}})
    ->Unit(benchmark::kMillisecond);

/// The console reporter, plus the growth exponent of every family (name up to the first '/', and for
/// BM_DrivableIndex the shape) printed at the end: slope of the least-squares line through (log n, log t), t the
/// CPU time per scene (steadier than wall time on a shared machine), over all sizes and over the upper half.
class ExponentReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const auto& r : runs) {
      if (r.run_type != Run::RT_Iteration || r.error_occurred) continue;
      const std::string name = r.benchmark_name();
      const auto slash = name.find('/');
      if (slash == std::string::npos) continue;
      std::string family = name.substr(0, slash);
      std::string rest = name.substr(slash + 1);
      if (const auto colon = rest.find(':'); colon != std::string::npos) rest = rest.substr(colon + 1);  // "vertices:N/..."
      const double n = std::stod(rest);
      if (const auto c = name.find("circle:"); c != std::string::npos) family += name[c + 7] == '1' ? " (circle)" : " (strip)";
      points_[family].emplace_back(n, r.GetAdjustedCPUTime());
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\nGrowth exponents (least-squares slope of log CPU time vs log size; all sizes, upper half):\n");
    for (const auto& [family, pts] : points_) {
      if (pts.size() < 2) continue;
      const std::vector<std::pair<double, double>> upper(pts.begin() + static_cast<std::ptrdiff_t>(pts.size() / 2), pts.end());
      std::printf("  %-28s %5.2f  %5.2f  (%zu sizes, %g .. %g)\n", family.c_str(), slope(pts), slope(upper), pts.size(),
                  pts.front().first, pts.back().first);
    }
    std::fflush(stdout);
  }

 private:
  static double slope(const std::vector<std::pair<double, double>>& pts) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (const auto& [n, t] : pts) {
      const double x = std::log(n), y = std::log(std::max(t, 1e-12));
      sx += x, sy += y, sxx += x * x, sxy += x * y;
    }
    const double k = static_cast<double>(pts.size());
    return (k * sxy - sx * sy) / (k * sxx - sx * sx);
  }
  std::map<std::string, std::vector<std::pair<double, double>>> points_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  ExponentReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
