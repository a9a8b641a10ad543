#pragma once
// Private entry points of cgal_polygon.cpp (declared without CGAL types).

#include <vector>

#include "cf/base/pose.hpp"

namespace cf::geometry::detail {

/// How union_polygons computes the exact region (both give the same region, hence the same output).
enum class UnionPath {
  kDirect,   ///< one aggregated union of every welded polygon (always CGAL's: the reference of the tests)
  kGrouped,  ///< a single ring without holes canonicalised as it is (it is its own union); otherwise the welded
             ///< polygons grouped by a fixed world tiling, each group's exact union cached and shared between calls
             ///< and threads, then the aggregated union of the groups' unions
};

/// Lookups of the grouped path's cache of group unions since the process started (for tests and benchmarks).
struct GroupCacheStats {
  std::size_t hits = 0, misses = 0;
};
GroupCacheStats group_cache_stats();

/// Union of polygons with holes (validated: simple rings, orientation fixed; welded, tolerance::kWeld_m). The
/// output is a function of the exact union region only: every ring holds the region's corners (no vertex strictly
/// between its neighbours on one line), each vertex the double nearest the exact one (ties to even), outer rings
/// CCW and holes CW, each starting at its lexicographically smallest vertex, rings in lexicographic order; sliver
/// holes (mean width below the weld tolerance) dropped. Throws GeometryError naming the polygon index and the
/// problem.
std::vector<PolygonWithHoles2> union_polygons(const std::vector<PolygonWithHoles2>& polygons,
                                              UnionPath path = UnionPath::kGrouped);

}  // namespace cf::geometry::detail
