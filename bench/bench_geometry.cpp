// cf_geometry per-candidate cost: one 4 s candidate (dense 0.1 s) vs 50 moving agents (clearance + swept
// contact) and a 500-vertex drivable polygon (containment of all 41 footprints). Goal: <= 20 us per candidate.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <random>

#include "cf/geometry/drivable.hpp"
#include "cf/geometry/obstacles.hpp"
#include "cf/geometry/rollout.hpp"

namespace {

using namespace cf;
using namespace cf::geometry;

double road_y(double x) { return 3 * std::sin(x / 8); }

// 250 vertices per side: a wiggly 8 m wide road, 200 m long.
std::vector<PolygonWithHoles2> road() {
  Polygon2 p;
  for (int i = 0; i < 250; ++i) p.vertices.emplace_back(200.0 * i / 249, road_y(200.0 * i / 249) - 4);
  for (int i = 249; i >= 0; --i) p.vertices.emplace_back(200.0 * i / 249, road_y(200.0 * i / 249) + 4 + 0.3 * std::sin(i));
  return {PolygonWithHoles2{p, {}}};
}

double unit(std::mt19937_64& e) { return static_cast<double>(e() >> 11) * (1.0 / 9007199254740992.0); }

struct Fixture {
  DrivableArea area{road()};
  ObstacleField field{{}, 100000};
  std::vector<Rollout> candidates;
  Fixture() {
    std::mt19937_64 eng(42);
    std::vector<BoxTrack> tracks;
    for (int i = 0; i < 50; ++i) {
      const double x0 = 20 + 160 * unit(eng), y0 = road_y(x0) + 6 * (unit(eng) - 0.5) * 2;
      const Eigen::Vector2d v(20 * (unit(eng) - 0.5), 4 * (unit(eng) - 0.5));
      BoxTrack tr;
      for (int k = 0; k < 41; ++k) {
        OrientedBox b{Eigen::Vector2d(x0, y0) + v * (0.1 * k), std::atan2(v.y(), v.x()), 2.3, 0.95};
        tr.boxes.push_back(b);
        tr.velocity_mps.push_back(v);
      }
      tracks.push_back(std::move(tr));
    }
    field = ObstacleField(std::move(tracks), 100000);
    for (int c = 0; c < 16; ++c) {
      const double speed = 6 + c, lateral = -1.5 + 0.2 * c, x0 = 10 + 5 * c;
      std::vector<std::int64_t> t;
      std::vector<Pose2> p;
      std::vector<double> v;
      for (int k = 0; k <= 8; ++k) {
        const double x = x0 + speed * 0.5 * k;
        t.push_back(500000LL * k);
        p.push_back(Pose2{{x, road_y(x) + lateral}, std::atan(3.0 / 8 * std::cos(x / 8))});
        v.push_back(speed);
      }
      candidates.push_back(rollout_footprint(t, p, v, 4.8, 2.0, 1.4));
    }
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_CandidateChecks(benchmark::State& state) {
  Fixture& f = fixture();
  std::size_t c = 0;
  for (auto _ : state) {
    const Rollout& r = f.candidates[c++ % f.candidates.size()];
    const ClearanceResult cr = f.field.clearance(r);
    double inset = std::numeric_limits<double>::infinity();
    for (const auto& s : r.states) inset = std::min(inset, f.area.inset_clearance(s.box));
    benchmark::DoNotOptimize(cr);
    benchmark::DoNotOptimize(inset);
  }
}
BENCHMARK(BM_CandidateChecks)->Unit(benchmark::kMicrosecond);

void BM_Clearance50Agents(benchmark::State& state) {
  Fixture& f = fixture();
  std::size_t c = 0;
  for (auto _ : state) benchmark::DoNotOptimize(f.field.clearance(f.candidates[c++ % f.candidates.size()]));
}
BENCHMARK(BM_Clearance50Agents)->Unit(benchmark::kMicrosecond);

void BM_Containment41States(benchmark::State& state) {
  Fixture& f = fixture();
  std::size_t c = 0;
  for (auto _ : state) {
    const Rollout& r = f.candidates[c++ % f.candidates.size()];
    double inset = std::numeric_limits<double>::infinity();
    for (const auto& s : r.states) inset = std::min(inset, f.area.inset_clearance(s.box));
    benchmark::DoNotOptimize(inset);
  }
}
BENCHMARK(BM_Containment41States)->Unit(benchmark::kMicrosecond);

void BM_Rollout(benchmark::State& state) {
  std::vector<std::int64_t> t;
  std::vector<Pose2> p;
  std::vector<double> v;
  for (int k = 0; k <= 8; ++k) {
    t.push_back(500000LL * k);
    p.push_back(Pose2{{5.0 * k, 0.1 * k}, 0.02 * k});
    v.push_back(10);
  }
  for (auto _ : state) benchmark::DoNotOptimize(rollout_footprint(t, p, v, 4.8, 2.0, 1.4));
}
BENCHMARK(BM_Rollout)->Unit(benchmark::kMicrosecond);

void BM_DrivableBuild(benchmark::State& state) {
  const auto polys = road();
  for (auto _ : state) benchmark::DoNotOptimize(DrivableArea(polys));
}
BENCHMARK(BM_DrivableBuild)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
