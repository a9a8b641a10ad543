// The ego box and one agent box over one dense interval: distance, bounds and the minimum search
// (interval.hpp).
#include "interval.hpp"

#include <algorithm>
#include <cmath>

#include "cf/geometry/polygon.hpp"
#include "cf/geometry/rollout.hpp"

namespace cf::geometry::detail {

IntervalPair::IntervalPair(const OrientedBox& e0_, const OrientedBox& e1_, const OrientedBox& a0_, const OrientedBox& a1_)
    : e0(e0_), e1(e1_), a0(a0_), a1(a1_) {
  const double turn_e = wrap_angle(e1.yaw_rad - e0.yaw_rad);
  const double turn_a = wrap_angle(a1.yaw_rad - a0.yaw_rad);
  rel_motion_ = ((e1.center - e0.center) - (a1.center - a0.center)).norm();
  lipschitz_ = rel_motion_ + std::max(half_diagonal(e0), half_diagonal(e1)) * std::abs(turn_e) +
               std::max(half_diagonal(a0), half_diagonal(a1)) * std::abs(turn_a);
  turn_agent_ = std::abs(turn_a);
  turn_ego_ = std::abs(turn_e);
  turn_relative_ = std::abs(turn_e - turn_a);
  rigid_ego_ = e0.half_length_m == e1.half_length_m && e0.half_width_m == e1.half_width_m;
  rigid_agent_ = a0.half_length_m == a1.half_length_m && a0.half_width_m == a1.half_width_m;
  ego_radius_ = half_diagonal(e0);
  agent_radius_ = half_diagonal(a0);
}

namespace {
/// Distance from the rectangle [-hl, hl] x [-hw, hw] to the convex hull of 8 points (0 when they meet).
double rect_hull_distance(const std::array<Eigen::Vector2d, 8>& pts, double hl, double hw) {
  std::array<Eigen::Vector2d, 8> hull;
  const int n = convex_hull8(pts, hull);
  double d = n == 1 ? local_point_rect_distance(hull[0].x(), hull[0].y(), hl, hw)
                    : std::numeric_limits<double>::infinity();
  for (int i = 0; n > 1 && i < n && d > 0.0; ++i)
    d = std::min(d, local_segment_rect_distance(hull[i], hull[(i + 1) % n], hl, hw));
  if (d > 0.0 && n >= 3) {  // no edge meets the rectangle: it is inside the hull iff its centre is
    bool inside = true;
    for (int i = 0; i < n && inside; ++i)
      inside = cross2(hull[(i + 1) % n] - hull[i], -hull[i]) >= 0.0;
    if (inside) d = 0.0;
  }
  return d;
}

/// The corners of `box` in the frame of `frame` (its centre and axes).
std::array<Eigen::Vector2d, 4> corners_in(const BoxFrame& box, const BoxFrame& frame) {
  std::array<Eigen::Vector2d, 4> out;
  const auto c = box.corners();
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d w = c[i] - frame.center;
    out[i] = Eigen::Vector2d(frame.ax.dot(w), frame.ay.dot(w));
  }
  return out;
}

/// The relative state of the two footprints (frames at the same f).
void fill_relative(const BoxFrame& fe, const BoxFrame& fa, RelativeState& rel) {
  rel.ego_corners = corners_in(fe, fa);
  rel.agent_hl = fa.hl;
  rel.agent_hw = fa.hw;
  rel.agent_corners = corners_in(fa, fe);
  rel.ego_hl = fe.hl;
  rel.ego_hw = fe.hw;
  rel.center_distance = (fe.center - fa.center).norm();
}
}  // namespace

double IntervalPair::at(double f, RelativeState* rel) const {
  const BoxFrame fe(interpolate_box(e0, e1, f)), fa(interpolate_box(a0, a1, f));
  if (rel) fill_relative(fe, fa, *rel);
  return distance(fe, fa);
}

void IntervalPair::relative_at(double f, RelativeState& rel) const {
  fill_relative(BoxFrame(interpolate_box(e0, e1, f)), BoxFrame(interpolate_box(a0, a1, f)), rel);
}

double IntervalPair::disk_bound(const OrientedBox& e0, const OrientedBox& e1, const OrientedBox& a0,
                                const OrientedBox& a1) {
  return disk_bound(e0, e1, a0, a1, std::max(half_diagonal(e0), half_diagonal(e1)),
                    std::max(half_diagonal(a0), half_diagonal(a1)));
}

double IntervalPair::disk_bound(const OrientedBox& e0, const OrientedBox& e1, const OrientedBox& a0,
                                const OrientedBox& a1, double re, double ra) {
  const Eigen::Vector2d u0 = e0.center - a0.center, u1 = e1.center - a1.center;
  return point_segment_distance(Eigen::Vector2d::Zero(), u0, u1) - re - ra;
}

namespace {
/// The 8 corners of one footprint at both ends of a sub-interval (each end in order around its box).
std::array<Eigen::Vector2d, 8> both_ends(const std::array<Eigen::Vector2d, 4>& c0,
                                         const std::array<Eigen::Vector2d, 4>& c1) {
  std::array<Eigen::Vector2d, 8> pts;
  for (int i = 0; i < 4; ++i) {
    pts[i] = c0[i];
    pts[4 + i] = c1[i];
  }
  return pts;
}

/// How far a corner path can sag below its chord over a sub-interval of width h: 1/8 h^2 times its second
/// derivative per unit f. The corners are those of a rectangle at `radius` from its centre seen in the other
/// rectangle's frame, which turns at `frame_turn` around the relative centre (at distance at most `u`: |u| is
/// convex along the interval, so at most its larger end), which moves at `rel_motion`; the rectangle turns in that
/// frame at `turn_relative`.
double corner_sag(double h, double u, double frame_turn, double rel_motion, double turn_relative, double radius) {
  const double curvature =
      2.0 * frame_turn * rel_motion + frame_turn * frame_turn * u + turn_relative * turn_relative * radius;
  return 0.125 * h * h * curvature;
}
}  // namespace

double IntervalPair::hull_bound(double h, const RelativeState& r0, const RelativeState& r1) const {
  if (!rigid_ego_) return -std::numeric_limits<double>::infinity();
  // The agent rectangle at every f of the sub-interval lies in the one with the larger extents of its ends
  // (extents move linearly), so the distance of the ego corners' hull to that one, less their sag, is a lower bound.
  const double d = rect_hull_distance(both_ends(r0.ego_corners, r1.ego_corners), std::max(r0.agent_hl, r1.agent_hl),
                                      std::max(r0.agent_hw, r1.agent_hw));
  return d - ego_corner_sag(h, r0, r1);
}

double IntervalPair::dual_hull_bound(double h, const RelativeState& r0, const RelativeState& r1) const {
  if (!rigid_agent_) return -std::numeric_limits<double>::infinity();
  // As hull_bound with the roles swapped.
  const double d = rect_hull_distance(both_ends(r0.agent_corners, r1.agent_corners), std::max(r0.ego_hl, r1.ego_hl),
                                      std::max(r0.ego_hw, r1.ego_hw));
  return d - agent_corner_sag(h, r0, r1);
}

namespace {
/// Distance from the rectangle [-hl, hl] x [-hw, hw] to the nearest of the 8 points (>= its distance to their hull).
double rect_nearest_point_distance(const std::array<Eigen::Vector2d, 4>& p0, const std::array<Eigen::Vector2d, 4>& p1,
                                   double hl, double hw) {
  double m2 = std::numeric_limits<double>::infinity();
  for (const auto* q : {&p0, &p1})
    for (const auto& p : *q) {
      const double dx = std::max(std::abs(p.x()) - hl, 0.0), dy = std::max(std::abs(p.y()) - hw, 0.0);
      m2 = std::min(m2, dx * dx + dy * dy);
    }
  return std::sqrt(m2);
}
}  // namespace

double IntervalPair::hull_bound_ceiling(double h, const RelativeState& r0, const RelativeState& r1) const {
  if (!rigid_ego_) return -std::numeric_limits<double>::infinity();
  return rect_nearest_point_distance(r0.ego_corners, r1.ego_corners, std::max(r0.agent_hl, r1.agent_hl),
                                     std::max(r0.agent_hw, r1.agent_hw)) -
         ego_corner_sag(h, r0, r1);
}

double IntervalPair::dual_hull_bound_ceiling(double h, const RelativeState& r0, const RelativeState& r1) const {
  if (!rigid_agent_) return -std::numeric_limits<double>::infinity();
  return rect_nearest_point_distance(r0.agent_corners, r1.agent_corners, std::max(r0.ego_hl, r1.ego_hl),
                                     std::max(r0.ego_hw, r1.ego_hw)) -
         agent_corner_sag(h, r0, r1);
}

double IntervalPair::ego_corner_sag(double h, const RelativeState& r0, const RelativeState& r1) const {
  // The ego corners in the agent frame: that frame turns at turn_agent_, the ego in it at turn_relative_.
  return corner_sag(h, std::max(r0.center_distance, r1.center_distance), turn_agent_, rel_motion_, turn_relative_,
                    ego_radius_);
}

double IntervalPair::agent_corner_sag(double h, const RelativeState& r0, const RelativeState& r1) const {
  // The agent corners in the ego frame: that frame turns at turn_ego_, the agent in it at turn_relative_.
  return corner_sag(h, std::max(r0.center_distance, r1.center_distance), turn_ego_, rel_motion_, turn_relative_,
                    agent_radius_);
}

namespace {
/// A lower bound of the distance from the rectangle [-hl, hl] x [-hw, hw] to the hull of the 8 points p0, p1 (two
/// footprints' corners, each in order around its box): the largest gap between them along a direction,
/// over the rectangle's axes and the edge normals of both footprints (separating directions' gaps).
double axis_gap(const std::array<Eigen::Vector2d, 4>& p0, const std::array<Eigen::Vector2d, 4>& p1, double hl,
                double hw) {
  double x0 = p0[0].x(), x1 = x0, y0 = p0[0].y(), y1 = y0;
  for (int i = 0; i < 4; ++i) {
    x0 = std::min({x0, p0[i].x(), p1[i].x()});
    x1 = std::max({x1, p0[i].x(), p1[i].x()});
    y0 = std::min({y0, p0[i].y(), p1[i].y()});
    y1 = std::max({y1, p0[i].y(), p1[i].y()});
  }
  double gap = std::max({x0 - hl, -hl - x1, y0 - hw, -hw - y1});
  // Along each footprint's two edge directions u (unit up to rounding, which the callers' slack covers).
  for (const auto* q : {&p0, &p1}) {
    for (int e = 0; e < 2; ++e) {
      const Eigen::Vector2d d = (*q)[e + 1] - (*q)[e];
      const double len = d.norm();
      if (!(len > 0.0)) continue;
      const Eigen::Vector2d u(-d.y() / len, d.x() / len);
      double lo = u.dot(p0[0]), hi = lo;
      for (int i = 0; i < 4; ++i) {
        const double a = u.dot(p0[i]), b = u.dot(p1[i]);
        lo = std::min({lo, a, b});
        hi = std::max({hi, a, b});
      }
      const double r = hl * std::abs(u.x()) + hw * std::abs(u.y());
      gap = std::max({gap, lo - r, -r - hi});
    }
  }
  return gap;
}
}  // namespace

double IntervalPair::axis_bound(double h, const RelativeState& r0, const RelativeState& r1) const {
  if (!rigid_ego_) return -std::numeric_limits<double>::infinity();
  return axis_gap(r0.ego_corners, r1.ego_corners, std::max(r0.agent_hl, r1.agent_hl),
                  std::max(r0.agent_hw, r1.agent_hw)) -
         ego_corner_sag(h, r0, r1);
}

double IntervalPair::dual_axis_bound(double h, const RelativeState& r0, const RelativeState& r1) const {
  if (!rigid_agent_) return -std::numeric_limits<double>::infinity();
  return axis_gap(r0.agent_corners, r1.agent_corners, std::max(r0.ego_hl, r1.ego_hl), std::max(r0.ego_hw, r1.ego_hw)) -
         agent_corner_sag(h, r0, r1);
}

bool IntervalPair::is_translation() const {
  return e0.yaw_rad == e1.yaw_rad && a0.yaw_rad == a1.yaw_rad && e0.half_length_m == e1.half_length_m &&
         e0.half_width_m == e1.half_width_m && a0.half_length_m == a1.half_length_m &&
         a0.half_width_m == a1.half_width_m;
}

double IntervalPair::translation_min() const {
  OrientedBox rel = e1;
  rel.center = e1.center - (a1.center - a0.center);
  const SweptHull h = swept_hull(e0, rel);  // sagitta 0: no turn
  SweptHull a;
  const auto ca = a0.corners();
  for (int i = 0; i < 4; ++i) a.v[i] = ca[i];
  a.n = 4;
  if (may_intersect(h, a)) return 0.0;  // SAT over both edge sets: exact for convex polygons
  double d = std::numeric_limits<double>::infinity();
  for (int i = 0; i < h.n; ++i)
    for (int j = 0; j < 4; ++j) {
      d = std::min(d, point_segment_distance(h.v[i], ca[j], ca[(j + 1) % 4]));
      d = std::min(d, point_segment_distance(ca[j], h.v[i], h.v[(i + 1) % h.n]));
    }
  return d;
}

double IntervalPair::translation_argmin() const {
  constexpr double kG = 0.6180339887498949;
  double lo = 0.0, hi = 1.0, x1 = hi - kG, x2 = lo + kG, y1 = at(x1), y2 = at(x2);
  for (int it = 0; it < 50 && hi - lo > 1e-9; ++it) {
    if (y1 <= y2) {
      hi = x2, x2 = x1, y2 = y1, x1 = hi - kG * (hi - lo), y1 = at(x1);
    } else {
      lo = x1, x1 = x2, y1 = y2, x2 = lo + kG * (hi - lo), y2 = at(x2);
    }
  }
  const double d0 = at(0.0), d1 = at(1.0), dm = std::min(y1, y2);
  return d0 <= dm && d0 <= d1 ? 0.0 : d1 < dm ? 1.0 : (y1 <= y2 ? x1 : x2);
}

double IntervalPair::translation_axis_gap(const BoxFrame& fe, const Eigen::Vector2d& e1_center, const BoxFrame& fa,
                                         const Eigen::Vector2d& a1_center) {
  const Eigen::Vector2d r0 = fe.center - fa.center, r1 = e1_center - a1_center;
  double gap = -std::numeric_limits<double>::infinity();
  for (const Eigen::Vector2d* u : {&fe.ax, &fe.ay, &fa.ax, &fa.ay}) {
    const double p0 = r0.dot(*u), p1 = r1.dot(*u);
    const double nearest = (p0 > 0.0 && p1 > 0.0) || (p0 < 0.0 && p1 < 0.0) ? std::min(std::abs(p0), std::abs(p1)) : 0.0;
    const double reach = fe.hl * std::abs(fe.ax.dot(*u)) + fe.hw * std::abs(fe.ay.dot(*u)) +
                         fa.hl * std::abs(fa.ax.dot(*u)) + fa.hw * std::abs(fa.ay.dot(*u));
    gap = std::max(gap, nearest - reach);
  }
  return gap;
}

namespace {
/// Margin of the axis bounds and the hull ceilings (which decide as the hulls would): far above the rounding of the
/// distances they are compared with (their coordinates are differences of map coordinates: 1e-10 m at 1e6 m), far
/// below the search accuracy.
constexpr double kExactPrune_m = 1e-8;
}  // namespace

namespace {
/// The polish stops once its bracket holds the basin's minimum to this (m): a tenth of the search accuracy
/// (tolerance::kContinuousMin_m), far below any margin that matters, and ~20 fewer distance evaluations than
/// bracketing the time to 1e-12.
constexpr double kPolish_m = 1e-7;
}  // namespace

bool interval_search(const IntervalPair& p, double d0, double d1, double accuracy_m, double stop_below, double& best,
                     double& best_f) {
  if (best <= 0.0) return best < stop_below;  // distances are >= 0: nothing is lower
  struct Node {
    double f0, d0, f1, d1;
    RelativeState r0, r1;
  };
  const bool query = stop_below > -std::numeric_limits<double>::infinity();
  // The root's Lipschitz test needs no relative states (the loop below would drop the root at once).
  if (0.5 * (d0 + d1 - p.lipschitz()) >= (query ? std::min(best, stop_below) : best) - accuracy_m)
    return best < stop_below;
  Node stack[64];
  int top = 0;
  Node& root = stack[top];
  root.f0 = 0.0, root.d0 = d0, root.f1 = 1.0, root.d1 = d1;
  p.relative_at(0.0, root.r0);  // every field; d0, d1 are the caller's
  p.relative_at(1.0, root.r1);
  ++top;
  constexpr double kMinWidth = 1e-9;  // of the interval: far below any time resolution (0.1 ns per 0.1 s)
  while (top > 0) {
    const Node nd = stack[--top];
    const double w = nd.f1 - nd.f0;
    const double target = query ? std::min(best, stop_below) : best;
    const double limit = target - accuracy_m;
    if (0.5 * (nd.d0 + nd.d1 - p.lipschitz() * w) >= limit || w < kMinWidth) continue;
    // The axis bound is below the hull bound: clearing the limit by more than rounding, it drops exactly the
    // nodes the hull bound would drop, without the hull.
    // The hull bound's ceiling below the limit by more than rounding: the hull bound is below it too (the same
    // decision without the hull).
    // The dual bounds likewise (same tests with the roles swapped): a node whose dual bound is within the
    // accuracy of the target holds no value more than accuracy_m below it. Each test is a function of the node
    // alone and a node is dropped when any holds, so their order changes only the work: the cheap axis forms
    // first, then the hulls.
    if (p.axis_bound(w, nd.r0, nd.r1) >= limit + kExactPrune_m ||
        p.dual_axis_bound(w, nd.r0, nd.r1) >= limit + kExactPrune_m ||
        (!(p.hull_bound_ceiling(w, nd.r0, nd.r1) < limit - kExactPrune_m) && p.hull_bound(w, nd.r0, nd.r1) >= limit) ||
        (!(p.dual_hull_bound_ceiling(w, nd.r0, nd.r1) < limit - kExactPrune_m) &&
         p.dual_hull_bound(w, nd.r0, nd.r1) >= limit))
      continue;
    const double fm = 0.5 * (nd.f0 + nd.f1);
    RelativeState rm;
    const double dm = p.at(fm, &rm);
    if (dm < best) {
      best = dm;
      best_f = fm;
      if (best < stop_below) return true;
      if (best <= 0.0) return false;
    }
    if (top + 2 > 64) continue;  // depth bound (never reached at kMinWidth: 2^-30 > 1e-9)
    // Depth first, the half with the smaller end value on top (visited first).
    const Node lo{nd.f0, nd.d0, fm, dm, nd.r0, rm}, hi{fm, dm, nd.f1, nd.d1, rm, nd.r1};
    if (nd.d0 <= nd.d1) {
      stack[top++] = hi;
      stack[top++] = lo;
    } else {
      stack[top++] = lo;
      stack[top++] = hi;
    }
  }
  return best < stop_below;
}

void polish(const IntervalPair& p, double w, double& best, double& best_f) {
  constexpr double kG = 0.6180339887498949;
  double lo = std::max(0.0, best_f - w), hi = std::min(1.0, best_f + w);
  double x1 = hi - kG * (hi - lo), x2 = lo + kG * (hi - lo);
  double y1 = p.at(x1), y2 = p.at(x2);
  // The minimum of the basin lies in [lo, hi] and d changes by at most lipschitz() per unit f: once the bracket is
  // narrower than kPolish_m / lipschitz(), best is within kPolish_m of it.
  const double stop_width = std::max(1e-12, kPolish_m / std::max(p.lipschitz(), 1e-300));
  for (int it = 0; it < 60 && hi - lo > stop_width; ++it) {
    if (y1 <= y2) {
      hi = x2;
      x2 = x1;
      y2 = y1;
      x1 = hi - kG * (hi - lo);
      y1 = p.at(x1);
    } else {
      lo = x1;
      x1 = x2;
      y1 = y2;
      x2 = lo + kG * (hi - lo);
      y2 = p.at(x2);
    }
    if (y1 < best) {
      best = y1;
      best_f = x1;
    }
    if (y2 < best) {
      best = y2;
      best_f = x2;
    }
  }
}

}  // namespace cf::geometry::detail
