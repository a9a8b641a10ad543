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

  /// The boundary near an axis-aligned region, for many queries of boxes inside it with floors up to a reach
  /// (e.g. the footprints of one rollout after the first): the index leaves that can hold a segment within
  /// the reach of the region, found once.
  struct NearBoundary {
    double lo_x = 0.0, lo_y = 0.0, hi_x = -1.0, hi_y = -1.0;  ///< the region (empty: serves no query)
    double reach_m = -1.0;  ///< floors in (0, reach_m] are served
    double slack_m = 0.0;   ///< the largest pruning slack the leaves were collected with
    std::vector<int> leaves;
  };
  NearBoundary near_boundary(double lo_x, double lo_y, double hi_x, double hi_y, double reach_m) const;
  /// inset_clearance(box, floor) with the boundary search over `near`'s leaves only, where that gives the
  /// same result (floor in (0, near.reach_m], the box inside near's region): the same double when the
  /// clearance is below `floor`, otherwise some value >= floor, as above. Other queries search the whole index.
  double inset_clearance(const OrientedBox& box, double floor, const NearBoundary& near) const;
  /// The union's rings (outer CCW, holes CW), e.g. for rendering.
  const std::vector<PolygonWithHoles2>& polygons() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cf::geometry
