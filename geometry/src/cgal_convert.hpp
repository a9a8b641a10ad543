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

/// The double nearest to the exact value (ties to even): a function of the exact number only, unlike
/// CGAL::to_double, whose result depends on how precise the lazy approximation happens to be (which filtered
/// predicates forced the exact value during a sweep).
double correctly_rounded(const Epeck::FT& v);

}  // namespace cf::geometry::detail
