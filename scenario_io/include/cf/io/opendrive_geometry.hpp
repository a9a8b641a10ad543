#pragma once
// OpenDRIVE reference-line geometry (ASAM OpenDRIVE "Geometries", see ../shared/formats/opendrive.md §2).
//
// Frame: the OpenDRIVE inertial frame, which is our right-handed world frame (x east, y north, heading CCW
// in radians from +x). s is the road's reference-line coordinate in metres.

#include <vector>

#include "cf/base/pose.hpp"

namespace cf::io::odr {

enum class GeometryKind { kLine, kArc, kSpiral, kPoly3, kParamPoly3 };

/// One `<geometry>` record of a `<planView>`: covers road s in [s0_m, s0_m + length_m).
struct Geometry {
  GeometryKind kind = GeometryKind::kLine;
  double s0_m = 0.0;
  double x_m = 0.0;
  double y_m = 0.0;
  double hdg_rad = 0.0;
  double length_m = 0.0;
  // arc
  double curvature_1pm = 0.0;
  // spiral (clothoid): curvature varies linearly from curv_start to curv_end over length_m
  double curv_start_1pm = 0.0;
  double curv_end_1pm = 0.0;
  // poly3 (deprecated): local v = a + b u + c u^2 + d u^3, u along hdg
  double a = 0.0, b = 0.0, c = 0.0, d = 0.0;
  /// poly3: arc length (m) from u = 0 to u = k * kPoly3ArcStepM, k = 0, 1, ... (prepare_poly3). Empty: the
  /// arc length is integrated from u = 0 at every evaluation (the same numbers, quadratic on a long road).
  std::vector<double> poly3_arc_m;
  // paramPoly3: u(p) = aU + bU p + cU p^2 + dU p^3, v(p) likewise
  double au = 0.0, bu = 0.0, cu = 0.0, du = 0.0;
  double av = 0.0, bv = 0.0, cv = 0.0, dv = 0.0;
  bool normalized = false;  ///< paramPoly3 pRange="normalized" (p = ds/length) instead of "arcLength" (p = ds)
};

/// Pose and curvature of the reference line at one s.
struct RefPoint {
  Pose2 pose;                ///< position (m) and heading (rad) of the reference line
  double curvature_1pm = 0;  ///< signed curvature, > 0 turns left
  /// |d position / d s|: 1 except for a paramPoly3 whose parameter is not its true arc length.
  double speed = 1.0;
};

/// Spacing in u of a poly3's arc-length table: one Gauss-Legendre panel per entry, the panel width the
/// pointwise evaluation uses.
inline constexpr double kPoly3ArcStepM = 2.0;

/// Fills a poly3's arc-length table (`poly3_arc_m`, about 4 bytes per metre of road) so that each evaluation
/// integrates at most one panel from the nearest entry: linear conversion of a long poly3. A no-op for the
/// other kinds. The reader calls it for every geometry it reads.
void prepare(Geometry& g);

/// Evaluates `g` at ds = s - g.s0_m (clamped to [0, length]). Spirals are integrated numerically with
/// composite Gauss-Legendre quadrature (error far below 1e-9 m for road-sized segments); poly3 inverts its
/// arc length with Newton's method on the same quadrature (from the nearest entry of its table, `prepare`).
RefPoint evaluate(const Geometry& g, double ds_m);

/// Curvature and speed of a geometry at one ds, as `evaluate` gives them (bit for bit), without a spiral's
/// position integral: what the sampler's step control probes several times per sample.
struct Shape {
  double curvature_1pm = 0;
  double speed = 1.0;
};
Shape shape_at(const Geometry& g, double ds_m);

/// A road's plan view: geometries sorted by s0_m. `evaluate(s)` picks the geometry containing s
/// (the last one for s past the end) and evaluates it. Precondition: !geometries.empty().
struct PlanView {
  std::vector<Geometry> geometries;
  RefPoint evaluate(double s_m) const;
  /// `evaluate(s)` of every s of a non-decreasing sequence in one pass: a spiral's position is integrated
  /// from the previous s on the same spiral instead of from the spiral's start, so the cost is linear in the
  /// samples and the turn (per-sample `evaluate` is quadratic on a long, tightly turning spiral). Differs from
  /// `evaluate` by the rounding of the summed panels only (below 1e-9 m on road-sized spirals:
  /// `OpenDriveGeometry.EvaluateSortedMatchesPointwiseEvaluation`). A decreasing s restarts the walk.
  std::vector<RefPoint> evaluate_sorted(const std::vector<double>& s_m) const;
  Shape shape_at(double s_m) const;
  /// Index of the geometry covering s (the last one with s0_m <= s; 0 for s below the first).
  std::size_t index_at(double s_m) const;
};

}  // namespace cf::io::odr
