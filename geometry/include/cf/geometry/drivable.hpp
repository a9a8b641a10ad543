#pragma once
// Drivable-area containment of footprints.

#include <limits>
#include <memory>
#include <vector>

#include "cf/base/pose.hpp"
#include "cf/geometry/box.hpp"

namespace cf::geometry {

/// The union of the drivable polygons (CGAL Boolean set operations), indexed for fast per-pose queries.
/// Built once per scene. Throws GeometryError on a self-intersecting polygon.
class DrivableArea {
 public:
  explicit DrivableArea(const std::vector<PolygonWithHoles2>& polygons);
  ~DrivableArea();
  DrivableArea(DrivableArea&&) noexcept;
  DrivableArea& operator=(DrivableArea&&) noexcept;

  bool empty() const;
  /// Signed clearance of the whole footprint to the boundary of the drivable area (m):
  /// >= 0: the box lies inside, and the value is its minimum distance to the boundary;
  /// <  0: part of the box is outside, and the value is minus the largest distance of a box point
  ///       (corners, edge and interior samples at <= 0.1 m) from the area.
  /// A box lies inside the area shrunk (eroded) by margin m iff inset_clearance(box) >= m.
  ///
  /// `floor`: only a clearance below it is wanted (e.g. the minimum over earlier footprints). The result is
  /// exact when the clearance is below `floor`, and otherwise some value >= floor (so the minimum of the
  /// results over several boxes, each queried with the minimum so far, is exact). Boxes farther outside
  /// than -floor are the only ones whose excursion is searched in full.
  double inset_clearance(const OrientedBox& box,
                         double floor = std::numeric_limits<double>::infinity()) const;
  /// The union's rings (outer CCW, holes CW), e.g. for rendering.
  const std::vector<PolygonWithHoles2>& polygons() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cf::geometry
