#pragma once
// Welding of adjacent polygons before their union (no CGAL here).

#include <vector>

#include "cf/base/pose.hpp"

namespace cf::geometry::detail {

/// The polygons with every vertex that lies within `tol_m` of a vertex of another polygon moved onto the
/// first such vertex (in input order: polygon, ring, vertex), and every vertex within `tol_m` of an edge of
/// another polygon inserted into that edge, so that adjacent polygons share their common edges bit for bit
/// (then their union has no sliver gap, whatever rounding a rigid motion of the map introduced). Consecutive
/// repeated vertices are dropped. Rings keep their orientation; simplicity is the caller's to re-check.
std::vector<PolygonWithHoles2> weld_polygons(const std::vector<PolygonWithHoles2>& polygons, double tol_m);

}  // namespace cf::geometry::detail
