// cf::PolygonCache (the drivable-area and drivable-group caches): a key is its polygons bit for bit, values are
// built once and shared, the least recently used go first within both bounds, an oversized key is never kept, and
// a build that throws leaves the cache as it was.

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

#include "cf/base/polygon_cache.hpp"

namespace cf {
namespace {

std::vector<PolygonWithHoles2> square(double x, int extra_vertices = 0) {
  PolygonWithHoles2 p;
  p.outer.vertices = {{x, 0.0}, {x + 1.0, 0.0}, {x + 1.0, 1.0}, {x, 1.0}};
  for (int i = 0; i < extra_vertices; ++i) p.outer.vertices.emplace_back(x, 1.0 - 0.5 / (i + 2));
  return {p};
}

struct Counter {
  int builds = 0;
  std::shared_ptr<const int> operator()(int v) {
    ++builds;
    return std::make_shared<const int>(v);
  }
};

TEST(PolygonCache, EqualKeysShareOneValueAndDifferentOnesDoNot) {
  PolygonCache<int> cache(8, 1000);
  Counter c;
  const auto a = cache.get(square(0.0), [&] { return c(1); });
  const auto b = cache.get(square(0.0), [&] { return c(2); });
  EXPECT_EQ(a.get(), b.get());
  EXPECT_EQ(*b, 1);
  auto moved = square(0.0);
  moved[0].outer.vertices[2].x() = std::nextafter(1.0, 2.0);  // one ulp: another key
  EXPECT_EQ(*cache.get(moved, [&] { return c(3); }), 3);
  EXPECT_EQ(c.builds, 2);
  EXPECT_EQ(cache.stats().hits, 1u);
  EXPECT_EQ(cache.stats().misses, 2u);
}

TEST(PolygonCache, TheLeastRecentlyUsedGoesFirstWithinBothBounds) {
  PolygonCache<int> by_entries(2, 1000);
  Counter c;
  by_entries.get(square(0.0), [&] { return c(0); });
  by_entries.get(square(1.0), [&] { return c(1); });
  by_entries.get(square(0.0), [&] { return c(9); });  // a hit: square(1) is now the least recently used
  by_entries.get(square(2.0), [&] { return c(2); });  // evicts square(1)
  EXPECT_EQ(c.builds, 3);
  EXPECT_EQ(*by_entries.get(square(0.0), [&] { return c(9); }), 0);
  EXPECT_EQ(*by_entries.get(square(1.0), [&] { return c(11); }), 11);  // rebuilt
  EXPECT_EQ(c.builds, 4);

  PolygonCache<int> by_vertices(100, 10);  // 4 + 4 vertices fit, a third square does not
  by_vertices.get(square(0.0), [&] { return c(0); });
  by_vertices.get(square(1.0), [&] { return c(1); });
  by_vertices.get(square(2.0), [&] { return c(2); });  // evicts square(0)
  const int before = c.builds;
  EXPECT_EQ(*by_vertices.get(square(1.0), [&] { return c(9); }), 1);
  EXPECT_EQ(*by_vertices.get(square(0.0), [&] { return c(10); }), 10);
  EXPECT_EQ(c.builds, before + 1);
}

TEST(PolygonCache, AnOversizedKeyIsBuiltButNeverKeptAndAThrowingBuildKeepsNothing) {
  PolygonCache<int> cache(8, 10);
  Counter c;
  EXPECT_EQ(*cache.get(square(0.0, 8), [&] { return c(1); }), 1);  // 12 vertices > 10
  EXPECT_EQ(*cache.get(square(0.0, 8), [&] { return c(2); }), 2);
  EXPECT_THROW(cache.get(square(5.0), [&]() -> std::shared_ptr<const int> { throw std::runtime_error("bad"); }),
               std::runtime_error);
  EXPECT_EQ(*cache.get(square(5.0), [&] { return c(3); }), 3);
  EXPECT_EQ(c.builds, 3);
}

TEST(PolygonCache, ThreadsAskingForOneKeyGetOneKeptValue) {
  PolygonCache<int> cache(8, 1000);
  std::atomic<int> builds{0};
  std::vector<std::shared_ptr<const int>> got(8);
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t)
    threads.emplace_back([&, t] {
      got[t] = cache.get(square(0.0), [&] {
        ++builds;
        return std::make_shared<const int>(7);
      });
    });
  for (auto& th : threads) th.join();
  EXPECT_GE(builds.load(), 1);
  const auto kept = cache.get(square(0.0), [] { return std::make_shared<const int>(0); });
  for (const auto& g : got) EXPECT_EQ(*g, 7);
  EXPECT_EQ(*kept, 7);
}

}  // namespace
}  // namespace cf
