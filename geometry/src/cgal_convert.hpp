#pragma once
// The only place where cf value types meet CGAL types. Included by cgal_polygon.cpp only (CGAL headers cost
// ~45 s per translation unit).

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Polygon_with_holes_2.h>

#include "cf/base/pose.hpp"

namespace cf::geometry::detail {

/// Predicates only (simplicity checks): inexact constructions are enough.
using Epick = CGAL::Exact_predicates_inexact_constructions_kernel;
/// Boolean set operations construct intersection points that later feed predicates: exact constructions.
using Epeck = CGAL::Exact_predicates_exact_constructions_kernel;

template <typename K>
CGAL::Polygon_2<K> to_cgal(const Polygon2& p) {
  CGAL::Polygon_2<K> r;
  for (const auto& v : p.vertices) r.push_back(typename K::Point_2(v.x(), v.y()));
  return r;
}

template <typename K>
Polygon2 from_cgal(const CGAL::Polygon_2<K>& p) {
  Polygon2 r;
  r.vertices.reserve(p.size());
  for (auto it = p.vertices_begin(); it != p.vertices_end(); ++it)
    r.vertices.emplace_back(CGAL::to_double(it->x()), CGAL::to_double(it->y()));
  return r;
}

template <typename K>
PolygonWithHoles2 from_cgal(const CGAL::Polygon_with_holes_2<K>& p) {
  PolygonWithHoles2 r;
  r.outer = from_cgal(p.outer_boundary());
  for (auto h = p.holes_begin(); h != p.holes_end(); ++h) r.holes.push_back(from_cgal(*h));
  return r;
}

}  // namespace cf::geometry::detail
