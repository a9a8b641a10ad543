// Reference-line evaluation for the five OpenDRIVE geometry records.
#include <algorithm>
#include <array>
#include <cmath>

#include "cf/io/opendrive_geometry.hpp"

namespace cf::io::odr {
namespace {

// 8-point Gauss-Legendre on [-1, 1]: exact for polynomials of degree 15; the integrands here (cos/sin of a
// quadratic, sqrt(1 + cubic'^2)) are smooth, so a few panels give errors far below a micrometre.
constexpr std::array<double, 8> kGlX = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                                        -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                                        0.7966664774136267,  0.9602898564975363};
constexpr std::array<double, 8> kGlW = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                                        0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                                        0.2223810344533745, 0.1012285362903763};

template <typename F>
double integrate(F&& f, double a, double b, int panels) {
  double sum = 0.0;
  const double h = (b - a) / panels;
  for (int p = 0; p < panels; ++p) {
    const double mid = a + (p + 0.5) * h;
    for (std::size_t i = 0; i < kGlX.size(); ++i) sum += kGlW[i] * f(mid + 0.5 * h * kGlX[i]);
  }
  return sum * 0.5 * h;
}

Eigen::Vector2d rotate(double hdg, double u, double v) {
  const double c = std::cos(hdg), s = std::sin(hdg);
  return {c * u - s * v, s * u + c * v};
}

double spiral_rate(const Geometry& g) {
  return g.length_m > 0.0 ? (g.curv_end_1pm - g.curv_start_1pm) / g.length_m : 0.0;
}

/// Displacement of a spiral from ds = a to ds = b (0 <= a <= b): composite Gauss-Legendre with panels of at
/// most 2 m and 0.1 rad of turn (the turn bounded by |k(a)| h + |dk| h^2 / 2 over h = b - a).
Eigen::Vector2d spiral_offset(const Geometry& g, double a, double b) {
  if (b <= a) return Eigen::Vector2d::Zero();
  const double k0 = g.curv_start_1pm;
  const double dk = spiral_rate(g);
  auto theta = [&](double u) { return g.hdg_rad + k0 * u + 0.5 * dk * u * u; };
  const double h = b - a;
  const double turn = std::abs(k0 + dk * a) * h + 0.5 * std::abs(dk) * h * h;
  const int panels = std::max({1, static_cast<int>(std::ceil(h / 2.0)), static_cast<int>(std::ceil(turn / 0.1))});
  const double x = integrate([&](double u) { return std::cos(theta(u)); }, a, b, panels);
  const double y = integrate([&](double u) { return std::sin(theta(u)); }, a, b, panels);
  return {x, y};
}

/// The spiral's point at ds whose displacement from the geometry's start is `offset`.
RefPoint spiral_point(const Geometry& g, double ds, const Eigen::Vector2d& offset) {
  const double k0 = g.curv_start_1pm;
  const double dk = spiral_rate(g);
  RefPoint r;
  r.pose.position = {g.x_m + offset.x(), g.y_m + offset.y()};
  r.pose.yaw_rad = wrap_angle(g.hdg_rad + k0 * ds + 0.5 * dk * ds * ds);
  r.curvature_1pm = k0 + dk * ds;
  return r;
}

double poly3_slope(const Geometry& g, double u) { return g.b + u * (2.0 * g.c + 3.0 * g.d * u); }
double poly3_speed(const Geometry& g, double u) {
  const double dv = poly3_slope(g, u);
  return std::sqrt(1.0 + dv * dv);
}

/// Arc length of a poly3 from u = 0 to u >= 0: the table's entry at or below u plus panels of at most
/// kPoly3ArcStepM over the rest (without a table, from u = 0).
double poly3_arc(const Geometry& g, double u) {
  if (u <= 0.0) return 0.0;
  std::size_t k = 0;
  if (!g.poly3_arc_m.empty())
    k = std::min(g.poly3_arc_m.size() - 1, static_cast<std::size_t>(std::floor(u / kPoly3ArcStepM)));
  const double u0 = static_cast<double>(k) * kPoly3ArcStepM;
  const double base = g.poly3_arc_m.empty() ? 0.0 : g.poly3_arc_m[k];
  if (u <= u0) return base;
  const int panels = std::max(1, static_cast<int>(std::ceil((u - u0) / kPoly3ArcStepM)));
  return base + integrate([&](double x) { return poly3_speed(g, x); }, u0, u, panels);
}

RefPoint eval_poly3(const Geometry& g, double ds) {
  auto dv = [&](double u) { return poly3_slope(g, u); };
  auto ddv = [&](double u) { return 2.0 * g.c + 6.0 * g.d * u; };
  auto speed = [&](double u) { return poly3_speed(g, u); };
  auto arc = [&](double u) { return poly3_arc(g, u); };
  // Newton on arc(u) = ds; arc is increasing with derivative >= 1, so u <= ds and the iteration converges.
  double u = ds;
  for (int it = 0; it < 50; ++it) {
    const double f = arc(u) - ds;
    const double step = f / speed(u);
    u -= step;
    if (u < 0.0) u = 0.0;
    if (std::abs(step) < 1e-12) break;
  }
  const double v = g.a + u * (g.b + u * (g.c + u * g.d));
  RefPoint r;
  r.pose.position = Eigen::Vector2d(g.x_m, g.y_m) + rotate(g.hdg_rad, u, v);
  r.pose.yaw_rad = wrap_angle(g.hdg_rad + std::atan(dv(u)));
  const double sp = speed(u);
  r.curvature_1pm = ddv(u) / (sp * sp * sp);
  return r;
}

RefPoint eval_param_poly3(const Geometry& g, double ds) {
  const double p = g.normalized ? (g.length_m > 0.0 ? ds / g.length_m : 0.0) : ds;
  const double u = g.au + p * (g.bu + p * (g.cu + p * g.du));
  const double v = g.av + p * (g.bv + p * (g.cv + p * g.dv));
  const double du = g.bu + p * (2.0 * g.cu + 3.0 * g.du * p);
  const double dv = g.bv + p * (2.0 * g.cv + 3.0 * g.dv * p);
  const double ddu = 2.0 * g.cu + 6.0 * g.du * p;
  const double ddv = 2.0 * g.cv + 6.0 * g.dv * p;
  RefPoint r;
  r.pose.position = Eigen::Vector2d(g.x_m, g.y_m) + rotate(g.hdg_rad, u, v);
  r.pose.yaw_rad = wrap_angle(g.hdg_rad + std::atan2(dv, du));
  const double sp2 = du * du + dv * dv;
  r.curvature_1pm = sp2 > 0.0 ? (du * ddv - dv * ddu) / (sp2 * std::sqrt(sp2)) : 0.0;
  r.speed = std::sqrt(sp2) * (g.normalized ? (g.length_m > 0.0 ? 1.0 / g.length_m : 0.0) : 1.0);
  return r;
}

}  // namespace

void prepare(Geometry& g) {
  g.poly3_arc_m.clear();
  if (g.kind != GeometryKind::kPoly3 || !(g.length_m > 0.0)) return;
  // u <= ds <= length (the arc length grows at least as fast as u), so entries up to u = length suffice.
  const auto n = static_cast<std::size_t>(std::floor(g.length_m / kPoly3ArcStepM)) + 1;
  g.poly3_arc_m.resize(n);
  g.poly3_arc_m[0] = 0.0;
  for (std::size_t k = 1; k < n; ++k) {
    const double u0 = static_cast<double>(k - 1) * kPoly3ArcStepM;
    g.poly3_arc_m[k] = g.poly3_arc_m[k - 1] +
                       integrate([&](double x) { return poly3_speed(g, x); }, u0, u0 + kPoly3ArcStepM, 1);
  }
}

RefPoint evaluate(const Geometry& g, double ds_m) {
  const double ds = std::clamp(ds_m, 0.0, g.length_m);
  RefPoint r;
  switch (g.kind) {
    case GeometryKind::kLine:
      r.pose.position = Eigen::Vector2d(g.x_m, g.y_m) + ds * Eigen::Vector2d(std::cos(g.hdg_rad), std::sin(g.hdg_rad));
      r.pose.yaw_rad = wrap_angle(g.hdg_rad);
      return r;
    case GeometryKind::kArc: {
      const double k = g.curvature_1pm;
      const double th = g.hdg_rad + k * ds;
      if (std::abs(k) < 1e-12) {
        r.pose.position = Eigen::Vector2d(g.x_m, g.y_m) + ds * Eigen::Vector2d(std::cos(g.hdg_rad), std::sin(g.hdg_rad));
      } else {
        r.pose.position = {g.x_m + (std::sin(th) - std::sin(g.hdg_rad)) / k,
                           g.y_m - (std::cos(th) - std::cos(g.hdg_rad)) / k};
      }
      r.pose.yaw_rad = wrap_angle(th);
      r.curvature_1pm = k;
      return r;
    }
    case GeometryKind::kSpiral:
      return spiral_point(g, ds, spiral_offset(g, 0.0, ds));
    case GeometryKind::kPoly3:
      return eval_poly3(g, ds);
    case GeometryKind::kParamPoly3:
      return eval_param_poly3(g, ds);
  }
  return r;
}

std::size_t PlanView::index_at(double s_m) const {
  auto it = std::upper_bound(geometries.begin(), geometries.end(), s_m,
                             [](double s, const Geometry& g) { return s < g.s0_m; });
  if (it == geometries.begin()) return 0;
  return static_cast<std::size_t>(it - geometries.begin()) - 1;
}

RefPoint PlanView::evaluate(double s_m) const {
  const Geometry& g = geometries[index_at(s_m)];
  return odr::evaluate(g, s_m - g.s0_m);
}

Shape shape_at(const Geometry& g, double ds_m) {
  switch (g.kind) {
    case GeometryKind::kLine:
      return {};
    case GeometryKind::kArc:
      return {g.curvature_1pm, 1.0};
    case GeometryKind::kSpiral:
      return {g.curv_start_1pm + spiral_rate(g) * std::clamp(ds_m, 0.0, g.length_m), 1.0};
    case GeometryKind::kPoly3:
    case GeometryKind::kParamPoly3:
      break;
  }
  const RefPoint r = odr::evaluate(g, ds_m);
  return {r.curvature_1pm, r.speed};
}

Shape PlanView::shape_at(double s_m) const {
  const Geometry& g = geometries[index_at(s_m)];
  return odr::shape_at(g, s_m - g.s0_m);
}

std::vector<RefPoint> PlanView::evaluate_sorted(const std::vector<double>& s_m) const {
  std::vector<RefPoint> out;
  out.reserve(s_m.size());
  std::size_t spiral = geometries.size();  // the spiral being walked, if any
  double walked = 0.0;                      // its ds reached so far
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();
  for (const double s : s_m) {
    const std::size_t i = index_at(s);
    const Geometry& g = geometries[i];
    if (g.kind != GeometryKind::kSpiral) {
      out.push_back(odr::evaluate(g, s - g.s0_m));
      continue;
    }
    const double ds = std::clamp(s - g.s0_m, 0.0, g.length_m);
    if (i != spiral || ds < walked) {  // a new spiral (or s going back): start from its beginning
      spiral = i;
      walked = 0.0;
      offset.setZero();
    }
    offset += spiral_offset(g, walked, ds);
    walked = ds;
    out.push_back(spiral_point(g, ds, offset));
  }
  return out;
}

}  // namespace cf::io::odr
