// Oriented boxes: separating-axis overlap, exact distance and penetration depth, swept hulls.
#include "cf/geometry/box.hpp"

#include <algorithm>
#include <cmath>

#include "internal.hpp"

namespace cf::geometry {

OrientedBox footprint_box(const Pose2& ref_pose, double length_m, double width_m, double ref_to_center_m) {
  OrientedBox b;
  b.yaw_rad = wrap_angle(ref_pose.yaw_rad);
  const auto [c, s] = cos_sin(b.yaw_rad);
  b.center = ref_pose.position + ref_to_center_m * Eigen::Vector2d(c, s);
  b.half_length_m = 0.5 * length_m;
  b.half_width_m = 0.5 * width_m;
  return b;
}

namespace {

// Per-axis overlap of the two projections along the four box axes; returns the smallest overlap (negative
// when some axis separates the boxes, then it is minus the largest gap found along an axis).
double min_axis_overlap(const detail::BoxFrame& a, const detail::BoxFrame& b) {
  const Eigen::Vector2d &ax = a.ax, &ay = a.ay, &bx = b.ax, &by = b.ay;
  const Eigen::Vector2d d = b.center - a.center;
  const double cxx = std::abs(ax.dot(bx)), cxy = std::abs(ax.dot(by));
  const double cyx = std::abs(ay.dot(bx)), cyy = std::abs(ay.dot(by));
  double m = std::numeric_limits<double>::infinity();
  // Axis a.x
  m = std::min(m, a.hl + b.hl * cxx + b.hw * cxy - std::abs(d.dot(ax)));
  // Axis a.y
  m = std::min(m, a.hw + b.hl * cyx + b.hw * cyy - std::abs(d.dot(ay)));
  // Axis b.x
  m = std::min(m, b.hl + a.hl * cxx + a.hw * cyx - std::abs(d.dot(bx)));
  // Axis b.y
  m = std::min(m, b.hw + a.hl * cxy + a.hw * cyy - std::abs(d.dot(by)));
  return m;
}

// Minimum over the corners of `p` of their SQUARED distance to box `q` (computed in q's frame). The square
// root is taken once by the caller: sqrt is monotone and correctly rounded, so sqrt(min x) == min sqrt(x).
double corners_to_box2(const detail::BoxFrame& p, const detail::BoxFrame& q) {
  const Eigen::Vector2d &qx = q.ax, &qy = q.ay;
  double m = std::numeric_limits<double>::infinity();
  for (const auto& c : p.corners()) {
    const Eigen::Vector2d r = c - q.center;
    const double dx = std::max(std::abs(r.dot(qx)) - q.hl, 0.0);
    const double dy = std::max(std::abs(r.dot(qy)) - q.hw, 0.0);
    m = std::min(m, dx * dx + dy * dy);
  }
  return m;
}

}  // namespace

namespace detail {
bool overlaps(const BoxFrame& a, const BoxFrame& b) { return min_axis_overlap(a, b) >= 0.0; }
bool overlaps_within(const BoxFrame& a, const BoxFrame& b, double tol_m) { return min_axis_overlap(a, b) >= -tol_m; }
double distance(const BoxFrame& a, const BoxFrame& b) {
  if (overlaps(a, b)) return 0.0;
  // Disjoint convex polygons: the closest pair always involves a vertex of one of them.
  return std::sqrt(std::min(corners_to_box2(a, b), corners_to_box2(b, a)));
}
double distance_below(const BoxFrame& a, const BoxFrame& b, double limit_m) {
  const double m = min_axis_overlap(a, b);
  if (m >= 0.0) return 0.0;
  // -m is the largest gap along a box axis, at most the distance (up to rounding far below kGapSlack_m).
  if (-m >= limit_m + kGapSlack_m) return -m;
  return std::sqrt(std::min(corners_to_box2(a, b), corners_to_box2(b, a)));
}
}  // namespace detail

bool overlaps(const OrientedBox& a, const OrientedBox& b) { return detail::overlaps(detail::BoxFrame(a), detail::BoxFrame(b)); }

double distance(const OrientedBox& a, const OrientedBox& b) { return detail::distance(detail::BoxFrame(a), detail::BoxFrame(b)); }

double signed_distance(const OrientedBox& a, const OrientedBox& b) {
  const detail::BoxFrame fa(a), fb(b);
  const double m = min_axis_overlap(fa, fb);
  if (m < 0.0) return std::sqrt(std::min(corners_to_box2(fa, fb), corners_to_box2(fb, fa)));
  // For convex polygons the minimum translation is along one of the edge normals (here the four axes).
  return -m;
}

namespace detail {

double local_segment_rect_distance2(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double hl, double hw) {
  // Liang-Barsky clip: does the segment enter the rectangle?
  const Eigen::Vector2d d = b - a;
  double t0 = 0.0, t1 = 1.0;
  bool inside = true;
  const double p[4] = {-d.x(), d.x(), -d.y(), d.y()};
  const double q[4] = {a.x() + hl, hl - a.x(), a.y() + hw, hw - a.y()};
  for (int i = 0; i < 4 && inside; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) inside = false;
    } else {
      const double r = q[i] / p[i];
      if (p[i] < 0.0) {
        if (r > t1) inside = false;
        else if (r > t0) t0 = r;
      } else {
        if (r < t0) inside = false;
        else if (r < t1) t1 = r;
      }
    }
  }
  if (inside) return 0.0;
  auto pr2 = [&](const Eigen::Vector2d& v) {
    const double dx = std::max(std::abs(v.x()) - hl, 0.0), dy = std::max(std::abs(v.y()) - hw, 0.0);
    return dx * dx + dy * dy;
  };
  double m = std::min(pr2(a), pr2(b));
  const double len2 = d.squaredNorm();
  if (len2 > 0.0) {
    // Disjoint: the closest pair is an endpoint vs the rectangle or a rectangle corner vs the segment.
    const Eigen::Vector2d cs[4] = {{hl, hw}, {-hl, hw}, {-hl, -hw}, {hl, -hw}};
    for (const auto& c : cs) {
      const double t = std::clamp((c - a).dot(d) / len2, 0.0, 1.0);
      m = std::min(m, (a + t * d - c).squaredNorm());
    }
  }
  return m;
}

double local_segment_rect_distance(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double hl, double hw) {
  return std::sqrt(local_segment_rect_distance2(a, b, hl, hw));
}

double segment_box_distance(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const BoxFrame& box) {
  const Eigen::Vector2d &ax = box.ax, &ay = box.ay;
  const Eigen::Vector2d ra = a - box.center, rb = b - box.center;
  return local_segment_rect_distance({ra.dot(ax), ra.dot(ay)}, {rb.dot(ax), rb.dot(ay)}, box.hl, box.hw);
}

double segment_box_distance(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const OrientedBox& box) {
  return segment_box_distance(a, b, BoxFrame(box));
}

OrientedBox lerp_box(const OrientedBox& a, const OrientedBox& b, double f) {
  OrientedBox r;
  r.center = a.center + f * (b.center - a.center);
  r.yaw_rad = wrap_angle(a.yaw_rad + f * wrap_angle(b.yaw_rad - a.yaw_rad));
  r.half_length_m = a.half_length_m + f * (b.half_length_m - a.half_length_m);
  r.half_width_m = a.half_width_m + f * (b.half_width_m - a.half_width_m);
  return r;
}

int convex_hull8(std::array<Eigen::Vector2d, 8> pts, std::array<Eigen::Vector2d, 8>& hull) {
  std::sort(pts.begin(), pts.end(),
            [](const Eigen::Vector2d& p, const Eigen::Vector2d& q) { return p.x() < q.x() || (p.x() == q.x() && p.y() < q.y()); });
  // Andrew's monotone chain.
  std::array<Eigen::Vector2d, 17> h;
  int k = 0;
  for (int i = 0; i < 8; ++i) {
    while (k >= 2 && cross2(h[k - 1] - h[k - 2], pts[i] - h[k - 2]) <= 0.0) --k;
    h[k++] = pts[i];
  }
  for (int i = 6, t = k + 1; i >= 0; --i) {
    while (k >= t && cross2(h[k - 1] - h[k - 2], pts[i] - h[k - 2]) <= 0.0) --k;
    h[k++] = pts[i];
  }
  const int n = std::min(std::max(1, k - 1), 8);
  for (int i = 0; i < n; ++i) hull[i] = h[i];
  return n;
}

SweptHull swept_hull(const OrientedBox& a, const OrientedBox& b) {
  std::array<Eigen::Vector2d, 8> pts;
  const auto ca = a.corners(), cb = b.corners();
  for (int i = 0; i < 4; ++i) {
    pts[i] = ca[i];
    pts[4 + i] = cb[i];
  }
  SweptHull s;
  s.n = convex_hull8(pts, s.v);
  // A corner at distance r from the centre travels on an arc; the arc leaves the chord by its sagitta.
  const double r = std::max(half_diagonal(a), half_diagonal(b));
  const double dyaw = std::abs(wrap_angle(b.yaw_rad - a.yaw_rad));
  s.radius_m = r * (1.0 - std::cos(0.5 * dyaw));
  return s;
}

namespace {

// True when an outward edge normal of `p` separates p from the vertex set `qv` by more than `gap`.
bool edge_separates(const SweptHull& p, const Eigen::Vector2d* qv, int qn, double gap) {
  if (p.n < 2) return false;
  for (int i = 0; i < p.n; ++i) {
    const Eigen::Vector2d e = p.v[(i + 1) % p.n] - p.v[i];
    const double len = e.norm();
    if (len <= 0.0) continue;
    const Eigen::Vector2d n(e.y() / len, -e.x() / len);  // outward for a CCW ring
    double pmax = -std::numeric_limits<double>::infinity();
    for (int j = 0; j < p.n; ++j) pmax = std::max(pmax, p.v[j].dot(n));
    double qmin = std::numeric_limits<double>::infinity();
    for (int j = 0; j < qn; ++j) qmin = std::min(qmin, qv[j].dot(n));
    if (qmin - pmax > gap) return true;
  }
  return false;
}

bool centroid_axis_separates(const Eigen::Vector2d* pv, int pn, const Eigen::Vector2d* qv, int qn, double gap) {
  Eigen::Vector2d cp = Eigen::Vector2d::Zero(), cq = Eigen::Vector2d::Zero();
  for (int i = 0; i < pn; ++i) cp += pv[i];
  for (int i = 0; i < qn; ++i) cq += qv[i];
  Eigen::Vector2d n = cq / qn - cp / pn;
  const double len = n.norm();
  if (len <= 0.0) return false;
  n /= len;
  double pmax = -std::numeric_limits<double>::infinity(), qmin = std::numeric_limits<double>::infinity();
  for (int i = 0; i < pn; ++i) pmax = std::max(pmax, pv[i].dot(n));
  for (int i = 0; i < qn; ++i) qmin = std::min(qmin, qv[i].dot(n));
  return qmin - pmax > gap;
}

}  // namespace

bool may_intersect(const SweptHull& p, const SweptHull& q) {
  const double gap = p.radius_m + q.radius_m;
  if (centroid_axis_separates(p.v.data(), p.n, q.v.data(), q.n, gap)) return false;
  if (edge_separates(p, q.v.data(), q.n, gap)) return false;
  if (edge_separates(q, p.v.data(), p.n, gap)) return false;
  return true;
}

bool may_intersect(const SweptHull& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  SweptHull s;
  s.v[0] = a;
  s.v[1] = b;
  s.n = (a == b) ? 1 : 2;
  return may_intersect(p, s);
}

bool segments_intersect(const Eigen::Vector2d& p1, const Eigen::Vector2d& p2, const Eigen::Vector2d& q1,
                        const Eigen::Vector2d& q2) {
  auto orient = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
    const double v = cross2(b - a, c - a);
    return (v > 0.0) - (v < 0.0);
  };
  auto on_seg = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
    return std::min(a.x(), b.x()) <= c.x() && c.x() <= std::max(a.x(), b.x()) && std::min(a.y(), b.y()) <= c.y() &&
           c.y() <= std::max(a.y(), b.y());
  };
  const int o1 = orient(p1, p2, q1), o2 = orient(p1, p2, q2), o3 = orient(q1, q2, p1), o4 = orient(q1, q2, p2);
  if (o1 != o2 && o3 != o4) return true;
  if (o1 == 0 && on_seg(p1, p2, q1)) return true;
  if (o2 == 0 && on_seg(p1, p2, q2)) return true;
  if (o3 == 0 && on_seg(q1, q2, p1)) return true;
  if (o4 == 0 && on_seg(q1, q2, p2)) return true;
  return false;
}

}  // namespace detail
}  // namespace cf::geometry
