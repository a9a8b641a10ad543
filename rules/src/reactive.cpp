// Reactive followers (see reactive.hpp and docs/rules.md, "Reactive followers").

#include "cf/rules/reactive.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "cf/rules/scene_context.hpp"
#include "rule_util.hpp"

namespace cf::rules {

namespace {

using cf::geometry::BoxTrack;
using cf::geometry::OrientedBox;
using cf::scene::AgentClass;

/// How far the logged path is extended straight ahead of its last point, so that an ego standing beyond
/// the end of the follower's logged motion is still seen ahead of it (IDM's desired gap at 20 m/s towards a
/// standing leader is about 30 m + 140 m dynamic term; 150 m covers the relevant part).
constexpr double kPathExtension_m = 150.0;

/// IDM's desired speed of a follower, as a multiple of the fastest its log still drives (cfgen's choice): its
/// free-road term is then positive at the logged speed (1 - (1/1.3)^4 = 0.65), so a follower at a normal gap
/// keeps exactly to its log, and only an ego that closes the gap below about 1.24 s* slows it.
constexpr double kDesiredSpeedFactor = 1.3;

/// A reactive arc length within this of the logged one counts as on the log (IDM in exact balance rounds either
/// way).
constexpr double kOnLog_m = 1e-6;

/// IDM's desired speed at each of the first n states: kDesiredSpeedFactor times the fastest the log is still going
/// to drive from there (at least 1 m/s), so that IDM's free-road term never holds the follower back by itself (at
/// v = v0 IDM brakes behind any leader); the log caps it instead.
std::vector<double> desired_speeds(const FollowerGeo& f, std::size_t n) {
  std::vector<double> v0(n);
  double v_max_rest = 0.0;
  for (std::size_t k = n; k-- > 0;) {
    v_max_rest = std::max(f.v_log[k], v_max_rest);
    v0[k] = std::max(1.0, kDesiredSpeedFactor * v_max_rest);
  }
  return v0;
}

/// IDM's free-road term 1 - (v / v0)^exponent.
double idm_free_term(double v, double v0, double exponent) { return 1.0 - std::pow(v / v0, exponent); }

/// P(s) on path segment j (s in it), as point_at computes it up to rounding.
Eigen::Vector2d path_point_on_segment(const FollowerGeo& f, std::size_t j, double s) {
  const Polyline2& line = f.path.polyline();
  const double sj = f.path.vertex_s(j);
  return line[j] + ((s - sj) / (f.path.vertex_s(j + 1) - sj)) * (line[j + 1] - line[j]);
}

/// Extends the corridor's bounding box by the box's half diagonal.
void add_point(FollowerGeo& f, const Eigen::Vector2d& p, double r) {
  f.box_min = f.box_min.cwiseMin(p - Eigen::Vector2d(r, r));
  f.box_max = f.box_max.cwiseMax(p + Eigen::Vector2d(r, r));
}

/// Builds the follower's path from its dense centres; nullopt when the path is degenerate.
std::optional<FollowerGeo> make_follower(const BoxTrack& track, std::size_t agent, std::size_t dyn_track,
                                         double idm_exponent) {
  const auto& boxes = track.boxes;
  if (boxes.empty()) return std::nullopt;
  Polyline2 line;
  std::vector<double> s_log;
  s_log.reserve(boxes.size());
  double s = 0.0;
  for (const auto& b : boxes) {
    if (line.empty()) {
      line.push_back(b.center);
    } else if ((b.center - line.back()).norm() > 1e-6) {  // FrenetFrame's distinct-vertex rule (dedupe_polyline)
      s += (b.center - line.back()).norm();
      line.push_back(b.center);
    }
    s_log.push_back(s);
  }
  // Straight extension along the last direction of travel (the last heading when the agent never moved).
  Eigen::Vector2d dir;
  if (line.size() >= 2) {
    dir = (line.back() - line[line.size() - 2]).normalized();
  } else {
    const auto [c, sn] = cf::geometry::cos_sin(boxes.back().yaw_rad);
    dir = Eigen::Vector2d(c, sn);
  }
  line.push_back(line.back() + kPathExtension_m * dir);
  FollowerGeo f{agent, dyn_track, cf::geometry::FrenetFrame(line), std::move(s_log), {}, 0.0, 0.0, {}, {}, {}, {}, {}, {},
                {}, {}, 0.0, {}, {}};
  f.v_log.reserve(boxes.size());
  for (const auto& v : track.velocity_mps) f.v_log.push_back(v.norm());
  f.half_length_m = boxes.front().half_length_m;
  f.half_width_m = boxes.front().half_width_m;
  f.box_min = f.box_max = line.front();
  for (const auto& p : line) add_point(f, p, f.half_width_m);
  const Polyline2& pl = f.path.polyline();  // == line (distinct vertices)
  f.prefix_lo.resize(pl.size());
  f.prefix_hi.resize(pl.size());
  for (std::size_t j = 0; j < pl.size(); ++j) {
    f.prefix_lo[j] = j == 0 ? pl[0] : f.prefix_lo[j - 1].cwiseMin(pl[j]);
    f.prefix_hi[j] = j == 0 ? pl[0] : f.prefix_hi[j - 1].cwiseMax(pl[j]);
  }
  // Segment headings as heading_at() computes them, unwrapped along the path; then suffix minima / maxima.
  const std::size_t ns = f.path.segments();
  std::vector<double> u(ns);
  for (std::size_t i = 0; i < ns; ++i) {
    const Eigen::Vector2d d = pl[i + 1] - pl[i];
    const double h = std::atan2(d.y(), d.x());
    u[i] = i == 0 ? h : u[i - 1] + wrap_angle(h - std::atan2((pl[i] - pl[i - 1]).y(), (pl[i] - pl[i - 1]).x()));
  }
  f.suffix_heading_lo.resize(ns);
  f.suffix_heading_hi.resize(ns);
  for (std::size_t i = ns; i-- > 0;) {
    f.suffix_heading_lo[i] = i + 1 < ns ? std::min(u[i], f.suffix_heading_lo[i + 1]) : u[i];
    f.suffix_heading_hi[i] = i + 1 < ns ? std::max(u[i], f.suffix_heading_hi[i + 1]) : u[i];
  }
  // Per logged state (a rollout as long as the log): what the IDM steps on the log need.
  const std::size_t n = f.s_log.size();
  f.v0_log = desired_speeds(f, n);
  f.free_exponent = idm_exponent;
  f.free_log.resize(n);
  f.seg_log.resize(n);
  f.p_log.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    f.free_log[k] = idm_free_term(f.v_log[k], f.v0_log[k], idm_exponent);
    f.seg_log[k] = f.path.segment_at(f.s_log[k]);
    f.p_log[k] = path_point_on_segment(f, f.seg_log[k], f.s_log[k]);
  }
  return f;
}

/// The path segments of the ego corners' last projections (a start for the next state's, see FrenetFrame).
using CornerSegments = std::array<std::size_t, 4>;
constexpr CornerSegments kNoSegments{cf::geometry::FrenetFrame::kNoSegment, cf::geometry::FrenetFrame::kNoSegment,
                                     cf::geometry::FrenetFrame::kNoSegment, cf::geometry::FrenetFrame::kNoSegment};

using Corners = std::array<Eigen::Vector2d, 4>;

/// follower_lead's cheapest exact rejection: the corners lie within hl + hw (>= the half diagonal) of the centre,
/// so a box that far outside the corridor's bounding box has its corner box outside it too.
bool reach_outside(const FollowerGeo& f, const OrientedBox& ego) {
  const double reach = ego.half_length_m + ego.half_width_m + 1e-9;
  return ego.center.x() + reach < f.box_min.x() || ego.center.x() - reach > f.box_max.x() ||
         ego.center.y() + reach < f.box_min.y() || ego.center.y() - reach > f.box_max.y();
}

/// The next one: the box of the corners (ego.corners()) outside the corridor's bounding box.
bool corners_outside(const FollowerGeo& f, const Corners& corners) {
  Eigen::Vector2d lo = corners[0], hi = corners[0];
  for (const auto& p : corners) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return hi.x() < f.box_min.x() || lo.x() > f.box_max.x() || hi.y() < f.box_min.y() || lo.y() > f.box_max.y();
}

/// follower_lead for an ego box that neither rejection above puts outside the corridor.
FollowerLead lead_near_corridor(const FollowerGeo& f, const OrientedBox& ego, const Corners& corners, double ego_speed,
                                double s_f, CornerSegments& seg) {
  FollowerLead l;
  // Exact cheap rejection: |d| of the nearest projection is the distance to the (extended) path, which is
  // 1-Lipschitz, and a box that touches the strip |d| <= half width has its centre within half width + half
  // diagonal of the path (a straddling box contains a path point). One distance test instead of four
  // projections.
  const double half_diag = std::hypot(ego.half_length_m, ego.half_width_m);
  if (f.path.farther_than(ego.center, f.half_width_m + half_diag + 1e-9)) return l;
  double s_min = detail::kInf, s_max = -detail::kInf, d_min = detail::kInf, d_max = -detail::kInf;
  for (std::size_t i = 0; i < 4; ++i) {
    const auto fp = f.path.project(corners[i], seg[i]);
    s_min = std::min(s_min, fp.s_m);
    s_max = std::max(s_max, fp.s_m);
    d_min = std::min(d_min, fp.d_m);
    d_max = std::max(d_max, fp.d_m);
  }
  // In the corridor: the box spans some of the strip |d| <= half width; ahead: some of it is beyond the
  // follower's centre (an ego beside the follower is "ahead" with a gap <= 0).
  if (!(d_max >= -f.half_width_m && d_min <= f.half_width_m) || !(s_max > s_f)) return l;
  l.ahead = true;
  l.gap_m = s_min - (s_f + f.half_length_m);
  const double h = f.path.heading_at(std::clamp(0.5 * (s_min + s_max), 0.0, f.path.length_m()));
  l.speed_mps = ego_speed * std::cos(ego.yaw_rad - h);
  return l;
}

/// follower_lead_bound on the ego box's corners (any within rounding of ego.corners(): the slack covers it), with
/// j = f.path.segment_at(s_f) and pf = path_point_on_segment(f, j, s_f) (P(s_f) up to rounding).
std::optional<FollowerLead> lead_bound(const FollowerGeo& f, const OrientedBox& ego, const Corners& corners,
                                       double ego_speed, std::size_t j, const Eigen::Vector2d& pf, CornerSegments& seg) {
  // Far above the rounding of every quantity compared (coordinates of 1e4 m: 1e-12 m), far below a gap that matters.
  constexpr double kSlack = 1e-6;
  const Polyline2& line = f.path.polyline();
  // The path up to arc length s_f (segment j holds s_f, s_f >= 0) lies in the backward ray of segment 0 and the box
  // of vertices 0..j+1.
  const Eigen::Vector2d& lo = f.prefix_lo[j + 1];
  const Eigen::Vector2d& hi = f.prefix_hi[j + 1];
  const Eigen::Vector2d o = line[0], d0 = line[1] - line[0];
  const double d0n2 = d0.squaredNorm();
  double chord = detail::kInf;
  // rho >= the distance d_q from q to its projection P(s_q): for the rear corners (1, 2) the distance to a
  // segment, for the front ones that plus the box length (each is 2 hl from a rear corner; |d| is 1-Lipschitz).
  std::array<double, 4> rho{};
  for (const std::size_t i : {std::size_t{1}, std::size_t{2}}) {
    if (seg[i] == cf::geometry::FrenetFrame::kNoSegment) seg[i] = j;
    rho[i] = f.path.descend_distance(corners[i], seg[i]);
  }
  rho[0] = rho[1] + 2.0 * ego.half_length_m + kSlack;
  rho[3] = rho[2] + 2.0 * ego.half_length_m + kSlack;
  for (std::size_t i = 0; i < 4; ++i) {
    const Eigen::Vector2d& q = corners[i];
    // Every point of the path up to s_f is farther from q than rho: the projection lies beyond s_f (s_q > s_f).
    const double bx = std::max({0.0, lo.x() - q.x(), q.x() - hi.x()});
    const double by = std::max({0.0, lo.y() - q.y(), q.y() - hi.y()});
    double prefix = std::sqrt(bx * bx + by * by);
    const double t = (q - o).dot(d0);
    if (t < 0.0) prefix = std::min(prefix, (q - (o + (t / d0n2) * d0)).norm());
    if (!(prefix > rho[i] + kSlack)) return std::nullopt;
    // Then s_q - s_f >= |P(s_q) - P(s_f)| (arc length >= chord) >= |q - P(s_f)| - d_q.
    chord = std::min(chord, (q - pf).norm() - rho[i]);
  }
  // Every corner at least this far beyond s_f along the path (so the mid arc length follower_lead takes the
  // heading at lies in segment j or later).
  if (!(chord > kSlack)) return std::nullopt;
  FollowerLead b;
  b.ahead = true;
  b.gap_m = chord - kSlack - f.half_length_m;
  // speed = ego_speed cos(yaw - h), h a heading of segment j or later: |wrap(yaw - h)| <= delta below, and
  // cos(x) >= max(-1, 1 - x^2 / 2) for every x (no cosine needed; 1e-9 covers the rounding).
  if (ego_speed >= 0.0) {
    const double mid = 0.5 * (f.suffix_heading_lo[j] + f.suffix_heading_hi[j]);
    const double half = 0.5 * (f.suffix_heading_hi[j] - f.suffix_heading_lo[j]);
    const double delta = std::abs(wrap_angle(ego.yaw_rad - mid)) + half + 1e-9;
    b.speed_mps = ego_speed * std::max(-1.0, 1.0 - 0.5 * delta * delta - 1e-9);
  } else {
    b.speed_mps = ego_speed;  // cos <= 1
  }
  return b;
}
}  // namespace

FollowerLead follower_lead(const FollowerGeo& f, const OrientedBox& ego, double ego_speed, double s_f,
                           CornerSegments& seg) {
  if (reach_outside(f, ego)) return {};
  const Corners corners = ego.corners();
  return corners_outside(f, corners) ? FollowerLead{} : lead_near_corridor(f, ego, corners, ego_speed, s_f, seg);
}

std::optional<FollowerLead> follower_lead_bound(const FollowerGeo& f, const OrientedBox& ego, double ego_speed,
                                                double s_f, CornerSegments& seg) {
  const std::size_t j = f.path.segment_at(s_f);
  return lead_bound(f, ego, ego.corners(), ego_speed, j, path_point_on_segment(f, j, s_f), seg);
}

namespace {

/// Logged heading at arc length s (interpolated between the dense states around s).
double logged_yaw_at(const FollowerGeo& f, const BoxTrack& log, double s) {
  const auto& sl = f.s_log;
  const auto it = std::upper_bound(sl.begin(), sl.end(), s);
  const std::size_t j = it == sl.begin() ? 0 : static_cast<std::size_t>(it - sl.begin()) - 1;
  if (j + 1 >= sl.size() || !(sl[j + 1] > sl[j])) return log.boxes[j].yaw_rad;
  const double u = (s - sl[j]) / (sl[j + 1] - sl[j]);
  const double y0 = log.boxes[j].yaw_rad;
  return y0 + u * wrap_angle(log.boxes[j + 1].yaw_rad - y0);
}

/// Whether the IDM step from (s, v) at state k, taken with the lower bounds `b` of the leader's gap and speed,
/// lands on the log at k + 1 at (at least) its logged speed. IDM's acceleration, computed in floating point, is
/// non-decreasing in the gap and the leader's speed (every operation is monotone in them for v >= 0), and the
/// free-road acceleration is above every one behind a leader; the step's speed and arc length are non-decreasing
/// in the acceleration. So the exact step lands on the log as well, with speed min(vn, v_log) = v_log: the same
/// s[k + 1] and v[k + 1], no deviation and no braking to record, whether or not the ego is in fact ahead.
bool keeps_log(const FollowerGeo& f, const ReactiveConfig& idm, double free, double dt, std::size_t k, double s,
               double v, const std::optional<FollowerLead>& b) {
  if (!b) return false;
  const double a = idm_accel_with_free(free, v, b->gap_m, b->speed_mps, idm);
  const double vn = std::max(0.0, v + a * dt);
  const double sn = s + 0.5 * (v + vn) * dt;
  return sn >= f.s_log[k + 1] - kOnLog_m && vn >= f.v_log[k + 1];
}

/// Runs one follower; nullopt when its motion stays exactly as logged.
std::optional<ReactiveTrack> simulate_one(const FollowerGeo& f, const BoxTrack& log, const cf::geometry::Rollout& ego,
                                          const Thresholds& t, std::size_t agent) {
  const auto& rc = t.reactive;
  const std::size_t n = std::min(ego.states.size(), f.s_log.size());
  const double dt = static_cast<double>(ego.substep_us) * 1e-6;
  // Trigger: the first state at which the ego is in the corridor ahead of the logged follower.
  std::size_t k0 = n;
  CornerSegments seg = kNoSegments;
  FollowerLead lead_k0;  // the exact test at k0 (the balance headway and the first IDM step reuse it)
  for (std::size_t k = 0; k < n && k0 == n; ++k) {
    lead_k0 = follower_lead(f, ego.states[k].box, ego.states[k].speed_mps, f.s_log[k], seg);
    if (lead_k0.ahead) k0 = k;
  }
  if (k0 + 1 >= n) return std::nullopt;
  // Desired speeds (desired_speeds) and, on the log, IDM's free-road terms: the follower's tables where the
  // rollout is as long as the log (the same doubles), else computed here.
  const bool whole_log = n == f.s_log.size();
  const std::vector<double> v0_short = whole_log ? std::vector<double>{} : desired_speeds(f, n);
  const std::vector<double>& v0s = whole_log ? f.v0_log : v0_short;
  const bool free_cached = whole_log && f.free_exponent == rc.idm_exponent;
  std::vector<double> s(n), v(n);
  s[k0] = f.s_log[k0];
  v[k0] = f.v_log[k0];
  // A follower already behind the ego at t0 drove at the headway its driver chose in the log: keep that time gap
  // where it is shorter than IDM's (so the expert's own motion asks nothing of it). A gap the candidate creates
  // later (a cut-in) is judged with IDM's headway.
  auto desired = [&](std::size_t k) { return v0s[k]; };
  ReactiveConfig idm = rc;
  if (k0 == 0 && v[0] > 0.1) {
    // Headway that puts the logged state in IDM balance at t0 (s* = gap sqrt(free term), acceleration 0), when
    // that is shorter than T.
    const FollowerLead& l0 = lead_k0;  // k0 = 0, s[0] = s_log[0]
    const double free0 = idm_free_term(v[0], desired(0), rc.idm_exponent);
    const double closing = v[0] * (v[0] - l0.speed_mps) / (2.0 * std::sqrt(rc.idm_accel_mps2 * rc.idm_decel_mps2));
    const double t_bal = (std::max(l0.gap_m, rc.idm_min_gap_m) * std::sqrt(std::max(0.0, free0)) - rc.idm_min_gap_m - closing) / v[0];
    idm.idm_headway_s = std::clamp(t_bal, 0.0, rc.idm_headway_s);
  }
  ReactiveTrack out;
  out.agent = agent;
  out.react_from_us = ego.states[k0].t_us;
  bool deviates = false;
  // The bounds are tried on the log only, and after a step they did not decide, only every 4th step (a follower
  // that brakes or drives in IDM balance stays undecided for a while): this only saves work, as either way the
  // step's result is the exact one.
  std::size_t retry = k0 + 1;
  for (std::size_t k = k0; k + 1 < n; ++k) {
    const double v0 = desired(k);
    const OrientedBox& eb = ego.states[k].box;
    const double ego_v = ego.states[k].speed_mps;
    // The exact test's cheapest rejections first: an ego box outside the corridor's bounding box is not ahead (the
    // exact free-road step follows, cheaper than the bounds). The corners are computed once for all tests.
    Corners corners{};
    bool outside = false;
    if (k != k0) {
      outside = reach_outside(f, eb);
      if (!outside) corners = eb.corners(), outside = corners_outside(f, corners);
    }
    if (!outside && k >= retry && s[k] == f.s_log[k] && v[k] == f.v_log[k]) {
      const double free = free_cached ? f.free_log[k] : idm_free_term(v[k], v0, rc.idm_exponent);  // v[k] = v_log[k]
      // s[k] = s_log[k]: the segment holding it and the point at it are the follower's tables (k > k0: corners set).
      if (keeps_log(f, idm, free, dt, k, s[k], v[k], lead_bound(f, eb, corners, ego_v, f.seg_log[k], f.p_log[k], seg))) {
        s[k + 1] = f.s_log[k + 1];  // what the exact step gives (see keeps_log)
        v[k + 1] = f.v_log[k + 1];
        continue;
      }
      retry = k + 4;
    }
    const FollowerLead l = k == k0 ? lead_k0 : outside ? FollowerLead{} : lead_near_corridor(f, eb, corners, ego_v, s[k], seg);
    const double a = l.ahead ? idm_accel(v[k], v0, l.gap_m, l.speed_mps, idm) : idm_accel(v[k], v0, detail::kInf, 0.0, idm);
    double vn = std::max(0.0, v[k] + a * dt);
    double sn = s[k] + 0.5 * (v[k] + vn) * dt;
    if (sn >= f.s_log[k + 1] - kOnLog_m) {
      sn = f.s_log[k + 1];  // never ahead of the log (and on it within a micrometre: rounding is no reaction)
      vn = std::min(vn, f.v_log[k + 1]);
    } else {
      deviates = true;
      const double applied = (vn - v[k]) / dt;
      if (l.ahead && -applied > out.max_braking_mps2) {
        out.max_braking_mps2 = -applied;
        out.max_braking_t_us = ego.states[k].t_us;
      }
    }
    s[k + 1] = sn;
    v[k + 1] = vn;
  }
  if (!deviates) return std::nullopt;
  out.track.boxes.assign(log.boxes.begin(), log.boxes.end());
  out.track.velocity_mps.assign(log.velocity_mps.begin(), log.velocity_mps.end());
  for (std::size_t k = k0 + 1; k < n; ++k) {
    if (s[k] == f.s_log[k]) continue;  // exactly on its log: keep the logged state
    OrientedBox& b = out.track.boxes[k];
    b.center = f.path.point_at(s[k]);
    b.yaw_rad = logged_yaw_at(f, log, s[k]);
    const auto [c, sn] = cf::geometry::cos_sin(b.yaw_rad);
    out.track.velocity_mps[k] = v[k] * Eigen::Vector2d(c, sn);
  }
  return out;
}

}  // namespace

double idm_accel(double v, double v0, double gap_m, double lead_speed, const ReactiveConfig& c) {
  return idm_accel_with_free(idm_free_term(v, v0, c.idm_exponent), v, gap_m, lead_speed, c);
}

double idm_accel_with_free(double free, double v, double gap_m, double lead_speed, const ReactiveConfig& c) {
  if (!std::isfinite(gap_m)) return c.idm_accel_mps2 * free;
  const double s_star =
      c.idm_min_gap_m + std::max(0.0, v * c.idm_headway_s + v * (v - lead_speed) / (2.0 * std::sqrt(c.idm_accel_mps2 * c.idm_decel_mps2)));
  const double gap = std::max(gap_m, c.idm_min_gap_m);
  return c.idm_accel_mps2 * (free - (s_star / gap) * (s_star / gap));
}

std::vector<FollowerGeo> find_followers(const SceneContext& geo, const OrientedBox& ego_box_t0, double ego_speed_t0,
                                        const Thresholds& t) {
  std::vector<FollowerGeo> out;
  if (t.reactive.enabled == 0) return out;
  const double ego_dir = ego_box_t0.yaw_rad + (ego_speed_t0 < 0 ? std::numbers::pi : 0.0);
  const auto [ce, se] = cf::geometry::cos_sin(ego_box_t0.yaw_rad);
  const Eigen::Vector2d ex(ce, se);
  for (std::size_t tr = 0; tr < geo.dynamic_field().size(); ++tr) {
    const std::size_t ai = geo.dynamic_agent(tr);
    const AgentGeo& a = geo.agents()[ai];
    if (a.cls != AgentClass::kVehicle && a.cls != AgentClass::kCyclist) continue;
    if (!((a.box_t0.center - ego_box_t0.center).dot(ex) < 0.0)) continue;  // not behind the ego
    const double dir = a.box_t0.yaw_rad + (a.speed_t0_mps < 0 ? std::numbers::pi : 0.0);
    if (!(std::abs(wrap_angle(dir - ego_dir)) <= t.reactive.follower_max_heading_diff_rad)) continue;
    if (auto f = make_follower(geo.agent_track(ai), ai, tr, t.reactive.idm_exponent)) out.push_back(std::move(*f));
  }
  return out;
}

AgentOverlay::AgentOverlay(std::vector<ReactiveTrack> tracks, std::size_t n_agents, std::int64_t substep_us)
    : tracks_(std::move(tracks)), index_(n_agents, -1) {
  if (tracks_.empty()) return;
  std::vector<BoxTrack> field_tracks;
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    index_.at(tracks_[i].agent) = static_cast<int>(i);
    field_tracks.push_back(tracks_[i].track);
  }
  field_ = std::make_shared<const cf::geometry::ObstacleField>(std::move(field_tracks), substep_us);
}

AgentOverlay simulate_followers(const SceneContext& geo, const cf::geometry::Rollout& ego, const Thresholds& t) {
  std::vector<ReactiveTrack> tracks;
  for (const FollowerGeo& f : geo.followers())
    if (auto r = simulate_one(f, geo.agent_track(f.agent), ego, t, f.agent)) tracks.push_back(std::move(*r));
  return AgentOverlay(std::move(tracks), geo.agents().size(), ego.substep_us);
}

}  // namespace cf::rules
