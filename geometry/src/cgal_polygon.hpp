#pragma once
// Private entry points of cgal_polygon.cpp (declared without CGAL types).

#include <vector>

#include "cf/base/pose.hpp"

namespace cf::geometry::detail {

/// Union of polygons with holes (validated: simple rings, orientation fixed). Output rings: outer CCW,
/// holes CW, sorted deterministically. Throws GeometryError naming the polygon index and the problem.
std::vector<PolygonWithHoles2> union_polygons(const std::vector<PolygonWithHoles2>& polygons);

}  // namespace cf::geometry::detail
