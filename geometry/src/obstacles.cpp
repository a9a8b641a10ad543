// Ego rollout vs moving obstacle tracks: exact minimum distance over the dense states, swept first contact
// between them, and constant-velocity time to collision.
#include "cf/geometry/obstacles.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "cf/geometry/error.hpp"
#include "cf/geometry/polygon.hpp"
#include "internal.hpp"
#include "sweep.hpp"

namespace cf::geometry {

namespace {
double max_sagitta(const std::vector<OrientedBox>& boxes) {
  double s = 0.0;
  for (std::size_t k = 0; k + 1 < boxes.size(); ++k) {
    const double r = std::max(detail::half_diagonal(boxes[k]), detail::half_diagonal(boxes[k + 1]));
    s = std::max(s, r * (1.0 - std::cos(0.5 * std::abs(wrap_angle(boxes[k + 1].yaw_rad - boxes[k].yaw_rad)))));
  }
  return s;
}
}  // namespace

struct ObstacleField::Impl {
  std::vector<BoxTrack> tracks;
  std::int64_t substep_us = 0;
  // Broad phase, per track: bounding disk radii per state, AABB of each interval's swept disks, total AABB.
  std::vector<std::vector<double>> radius;
  std::vector<std::vector<detail::Aabb>> interval_aabb;
  std::vector<detail::Aabb> total_aabb;
  // Per track and state: the box with its axes evaluated once (exact distance / overlap tests reuse them).
  std::vector<std::vector<detail::BoxFrame>> frames;
  std::vector<double> slack;  // per track: sweep_slack_m
};

ObstacleField::ObstacleField(std::vector<BoxTrack> tracks, std::int64_t substep_us) : impl_(std::make_unique<Impl>()) {
  if (substep_us <= 0) throw GeometryError("ObstacleField: substep_us must be > 0, got " + std::to_string(substep_us));
  impl_->substep_us = substep_us;
  impl_->tracks = std::move(tracks);
  const std::size_t m = impl_->tracks.size();
  impl_->radius.resize(m);
  impl_->interval_aabb.resize(m);
  impl_->total_aabb.resize(m);
  impl_->frames.resize(m);
  impl_->slack.resize(m);
  for (std::size_t i = 0; i < m; ++i) {
    const auto& boxes = impl_->tracks[i].boxes;
    auto& r = impl_->radius[i];
    r.reserve(boxes.size());
    for (std::size_t k = 0; k < boxes.size(); ++k) {
      const auto& b = boxes[k];
      if (!b.center.allFinite() || !std::isfinite(b.yaw_rad) || !(b.half_length_m >= 0.0) || !(b.half_width_m >= 0.0))
        throw GeometryError("ObstacleField: track " + std::to_string(i) + " state " + std::to_string(k) + ": bad box " +
                            detail::fmt_box(b));
      r.push_back(detail::half_diagonal(b));
      impl_->frames[i].emplace_back(b);
      impl_->total_aabb[i].add_disk(b.center, r.back());
    }
    impl_->slack[i] = max_sagitta(boxes);
    auto& ia = impl_->interval_aabb[i];
    for (std::size_t k = 0; k + 1 < boxes.size(); ++k) {
      detail::Aabb a;
      a.add_disk(boxes[k].center, r[k]);
      a.add_disk(boxes[k + 1].center, r[k + 1]);
      ia.push_back(a);
    }
  }
}

ObstacleField::~ObstacleField() = default;
ObstacleField::ObstacleField(ObstacleField&&) noexcept = default;
ObstacleField& ObstacleField::operator=(ObstacleField&&) noexcept = default;

std::size_t ObstacleField::size() const { return impl_->tracks.size(); }
const BoxTrack& ObstacleField::track(std::size_t i) const { return impl_->tracks.at(i); }

namespace {

void check_ego(const Rollout& ego, const std::vector<char>* mask, std::int64_t substep_us, std::size_t ntracks,
               const char* fn) {
  if (ego.substep_us != substep_us)
    throw GeometryError(std::string("ObstacleField::") + fn + ": ego substep_us " + std::to_string(ego.substep_us) +
                        " differs from the field's " + std::to_string(substep_us));
  if (mask && mask->size() != ntracks)
    throw GeometryError(std::string("ObstacleField::") + fn + ": mask size " + std::to_string(mask->size()) +
                        " != track count " + std::to_string(ntracks));
}

/// Distance of the boxes interpolated at fraction f of one dense interval (interpolate_box on both).
struct IntervalPair {
  const OrientedBox &e0, &e1, &a0, &a1;
  double lipschitz = 0.0;  // |d(f) - d(g)| <= lipschitz |f - g| (relative centre motion + corner arcs)
  IntervalPair(const OrientedBox& e0_, const OrientedBox& e1_, const OrientedBox& a0_, const OrientedBox& a1_)
      : e0(e0_), e1(e1_), a0(a0_), a1(a1_) {
    lipschitz = ((e1.center - e0.center) - (a1.center - a0.center)).norm() +
                std::max(detail::half_diagonal(e0), detail::half_diagonal(e1)) * std::abs(wrap_angle(e1.yaw_rad - e0.yaw_rad)) +
                std::max(detail::half_diagonal(a0), detail::half_diagonal(a1)) * std::abs(wrap_angle(a1.yaw_rad - a0.yaw_rad));
  }
  double at(double f) const {
    return detail::distance(detail::BoxFrame(interpolate_box(e0, e1, f)), detail::BoxFrame(interpolate_box(a0, a1, f)));
  }
  /// Lower bound of the distance centre-disks apart over the whole interval (centres move linearly).
  double disk_bound() const {
    const Eigen::Vector2d u0 = e0.center - a0.center, u1 = e1.center - a1.center;
    return point_segment_distance(Eigen::Vector2d::Zero(), u0, u1) -
           std::max(detail::half_diagonal(e0), detail::half_diagonal(e1)) -
           std::max(detail::half_diagonal(a0), detail::half_diagonal(a1));
  }
};

/// Branch and bound for the minimum of p.at(f) over [0, 1] (d0 = p.at(0), d1 = p.at(1)), lowering `best` (and
/// `best_f`) wherever an attained distance is below it: a sub-interval [f0, f1] is dropped when the Lipschitz
/// bound (d(f0) + d(f1) - L (f1 - f0)) / 2 is within `accuracy_m` of `best` (of min(best, stop_below) for an
/// "any value below stop_below" query, which returns as soon as one is found). Returns best < stop_below.
bool interval_search(const IntervalPair& p, double d0, double d1, double accuracy_m, double stop_below, double& best,
                     double& best_f) {
  struct Node {
    double f0, d0, f1, d1;
  };
  const bool query = stop_below > -std::numeric_limits<double>::infinity();
  Node stack[64];
  int top = 0;
  stack[top++] = {0.0, d0, 1.0, d1};
  constexpr double kMinWidth = 1e-9;  // of the interval: far below any time resolution (0.1 ns per 0.1 s)
  while (top > 0) {
    const Node nd = stack[--top];
    const double lower = 0.5 * (nd.d0 + nd.d1 - p.lipschitz * (nd.f1 - nd.f0));
    if (lower >= (query ? std::min(best, stop_below) : best) - accuracy_m || nd.f1 - nd.f0 < kMinWidth) continue;
    const double fm = 0.5 * (nd.f0 + nd.f1);
    const double dm = p.at(fm);
    if (dm < best) {
      best = dm;
      best_f = fm;
      if (best < stop_below) return true;
    }
    if (top + 2 > 64) continue;  // depth bound (never reached at kMinWidth: 2^-30 > 1e-9)
    // Depth first, the half with the smaller end value on top (visited first).
    const Node lo{nd.f0, nd.d0, fm, dm}, hi{fm, dm, nd.f1, nd.d1};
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

/// Golden-section polish of a minimum found at f (within +-w): only ever lowers best, so the value stays an
/// attained distance; it makes the result independent of which branch-and-bound node found the basin.
void polish(const IntervalPair& p, double w, double& best, double& best_f) {
  constexpr double kG = 0.6180339887498949;
  double lo = std::max(0.0, best_f - w), hi = std::min(1.0, best_f + w);
  double x1 = hi - kG * (hi - lo), x2 = lo + kG * (hi - lo);
  double y1 = p.at(x1), y2 = p.at(x2);
  for (int it = 0; it < 60 && hi - lo > 1e-12; ++it) {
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

/// Both boxes translate without turning over the interval (equal extents at both ends): the distance is
/// convex in f and its minimum is, exactly, the distance from a0 to the hull swept by e relative to a (a box
/// translating along a segment sweeps the convex hull of its two end positions). 0 when they meet.
bool is_translation(const IntervalPair& p) {
  return p.e0.yaw_rad == p.e1.yaw_rad && p.a0.yaw_rad == p.a1.yaw_rad && p.e0.half_length_m == p.e1.half_length_m &&
         p.e0.half_width_m == p.e1.half_width_m && p.a0.half_length_m == p.a1.half_length_m &&
         p.a0.half_width_m == p.a1.half_width_m;
}
double translation_min(const IntervalPair& p) {
  OrientedBox rel = p.e1;
  rel.center = p.e1.center - (p.a1.center - p.a0.center);
  const detail::SweptHull h = detail::swept_hull(p.e0, rel);  // sagitta 0: no turn
  detail::SweptHull a;
  const auto ca = p.a0.corners();
  for (int i = 0; i < 4; ++i) a.v[i] = ca[i];
  a.n = 4;
  if (detail::may_intersect(h, a)) return 0.0;  // SAT over both edge sets: exact for convex polygons
  double d = std::numeric_limits<double>::infinity();
  for (int i = 0; i < h.n; ++i)
    for (int j = 0; j < 4; ++j) {
      d = std::min(d, point_segment_distance(h.v[i], ca[j], ca[(j + 1) % 4]));
      d = std::min(d, point_segment_distance(ca[j], h.v[i], h.v[(i + 1) % h.n]));
    }
  return d;
}

/// Golden-section argmin of p.at over [0, 1] (a convex function: the translation case), for the time of a
/// minimum whose value translation_min gave exactly.
double translation_argmin(const IntervalPair& p) {
  constexpr double kG = 0.6180339887498949;
  double lo = 0.0, hi = 1.0, x1 = hi - kG, x2 = lo + kG, y1 = p.at(x1), y2 = p.at(x2);
  for (int it = 0; it < 50 && hi - lo > 1e-9; ++it) {
    if (y1 <= y2) {
      hi = x2, x2 = x1, y2 = y1, x1 = hi - kG * (hi - lo), y1 = p.at(x1);
    } else {
      lo = x1, x1 = x2, y1 = y2, x2 = lo + kG * (hi - lo), y2 = p.at(x2);
    }
  }
  const double d0 = p.at(0.0), d1 = p.at(1.0), dm = std::min(y1, y2);
  return d0 <= dm && d0 <= d1 ? 0.0 : d1 < dm ? 1.0 : (y1 <= y2 ? x1 : x2);
}

}  // namespace

/// The ego side of a query on the first `ne` dense states: bounding radius, AABB and box frames.
struct ObstacleField::EgoView {
  const std::vector<RolloutState>& es;
  std::size_t ne = 0;
  const std::vector<detail::BoxFrame>& ef;
  double re = 0.0;  // bounding-disk radius of the ego footprint (constant along a rollout_footprint result)
  detail::Aabb aabb;
  EgoView(const std::vector<RolloutState>& states, std::size_t n, const std::vector<detail::BoxFrame>& frames)
      : es(states), ne(n), ef(frames) {
    for (std::size_t k = 0; k < ne; ++k) re = std::max(re, detail::half_diagonal(es[k].box));
    for (std::size_t k = 0; k < ne; ++k) aabb.add_disk(es[k].box.center, re);
  }
};

void ObstacleField::min_distance(const EgoView& ego, const std::vector<char>* mask, ClearanceResult& res,
                                 std::vector<double>* memo) const {
  const Impl& f = *impl_;
  const auto& es = ego.es;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < f.tracks.size(); ++i) {
    if (mask && (*mask)[i] == 0) continue;
    const auto& boxes = f.tracks[i].boxes;
    const std::size_t n = std::min(ego.ne, boxes.size());
    if (n == 0) continue;
    if (!(ego.aabb.distance(f.total_aabb[i]) < best)) continue;
    const auto& ra = f.radius[i];
    const auto& fr = f.frames[i];
    for (std::size_t k = 0; k < n; ++k) {
      const double lb = (es[k].box.center - boxes[k].center).norm() - ego.re - ra[k];
      if (lb >= best) continue;
      double d;
      if (memo) {  // distance is a pure function of (track, state): memoised across prefix evaluations
        double& m = (*memo)[i * ego.es.size() + k];
        if (m < 0.0) m = detail::distance(ego.ef[k], fr[k]);
        d = m;
      } else {
        d = detail::distance(ego.ef[k], fr[k]);
      }
      if (d < best) {
        best = d;
        res.min_distance_m = d;
        res.track = static_cast<int>(i);
        res.t_us = es[k].t_us;
      }
    }
  }
}

void ObstacleField::min_between_states(const EgoView& ego, const std::vector<char>* mask, ClearanceResult& res) const {
  const Impl& f = *impl_;
  const auto& es = ego.es;
  double best = res.min_distance_m;
  int best_track = -1;
  std::size_t best_k = 0;
  double best_f = 0.0;
  for (std::size_t i = 0; i < f.tracks.size(); ++i) {
    if (mask && (*mask)[i] == 0) continue;
    const auto& boxes = f.tracks[i].boxes;
    const std::size_t n = std::min(ego.ne, boxes.size());
    if (n < 2 || !(ego.aabb.distance(f.total_aabb[i]) < best)) continue;  // the disks cover every interval
    for (std::size_t k = 0; k + 1 < n; ++k) {
      const IntervalPair p(es[k].box, es[k + 1].box, boxes[k], boxes[k + 1]);
      if (p.disk_bound() >= best - tolerance::kContinuousMin_m) continue;
      if (is_translation(p)) {
        const double m = translation_min(p);
        if (m < best) {
          best = m;
          best_track = static_cast<int>(i);
          best_k = k;
          best_f = -1.0;  // exact value; its time is found below
        }
        continue;
      }
      const double d0 = detail::distance(ego.ef[k], f.frames[i][k]);
      const double d1 = detail::distance(ego.ef[k + 1], f.frames[i][k + 1]);
      double fk = 0.0;
      const double before = best;
      interval_search(p, d0, d1, tolerance::kContinuousMin_m, -std::numeric_limits<double>::infinity(), best, fk);
      if (best < before) {
        best_track = static_cast<int>(i);
        best_k = k;
        best_f = fk;
      }
    }
  }
  if (best_track < 0) return;
  const std::size_t i = static_cast<std::size_t>(best_track);
  const IntervalPair p(es[best_k].box, es[best_k + 1].box, f.tracks[i].boxes[best_k], f.tracks[i].boxes[best_k + 1]);
  if (best_f < 0.0) {
    best_f = translation_argmin(p);
  } else {
    // Polish around the branch-and-bound node that found the minimum (a few node widths).
    const double w = p.lipschitz > 0.0 ? std::min(0.5, 4.0 * tolerance::kContinuousMin_m / p.lipschitz) : 0.5;
    polish(p, w, best, best_f);
  }
  res.min_distance_m = best;
  res.track = best_track;
  res.t_us = es[best_k].t_us + static_cast<std::int64_t>(std::llround(best_f * static_cast<double>(es[best_k + 1].t_us - es[best_k].t_us)));
}

ClearanceResult ObstacleField::clearance(const Rollout& ego, const std::vector<char>* mask) const {
  ClearanceResult res;
  const Impl& f = *impl_;
  const auto& es = ego.states;
  if (es.empty()) return res;
  check_ego(ego, mask, f.substep_us, f.tracks.size(), "clearance");
  const std::size_t ne = es.size();
  std::vector<detail::BoxFrame> ef;  // ego frames, evaluated once per call
  ef.reserve(ne);
  for (const auto& s : es) ef.emplace_back(s.box);
  const EgoView view(es, ne, ef);
  const double re = view.re;
  const detail::Aabb& ego_aabb = view.aabb;

  // The minimum distance and the first contact are independent searches (each track's distance scan only
  // reads and lowers the distance bound, its contact scan only the contact bound).
  min_distance(view, mask, res);
  min_between_states(view, mask, res);

  std::int64_t best_contact = std::numeric_limits<std::int64_t>::max();
  for (std::size_t i = 0; i < f.tracks.size(); ++i) {
    if (mask && (*mask)[i] == 0) continue;
    const auto& boxes = f.tracks[i].boxes;
    const std::size_t n = std::min(ne, boxes.size());
    if (n == 0) continue;
    const auto& fr = f.frames[i];
    const bool need_contact = best_contact > 0 && ego_aabb.overlaps(f.total_aabb[i]);
    if (!need_contact) continue;
    if (detail::overlaps(ef[0], fr[0])) {
      best_contact = es[0].t_us;
      res.first_contact_us = best_contact;
      res.contact_track = static_cast<int>(i);
      continue;
    }
    for (std::size_t k = 0; k + 1 < n; ++k) {
      if (es[k].t_us >= best_contact) break;
      detail::Aabb ea;
      ea.add_disk(es[k].box.center, re);
      ea.add_disk(es[k + 1].box.center, re);
      if (!ea.overlaps(f.interval_aabb[i][k])) continue;
      const OrientedBox &e0 = es[k].box, &e1 = es[k + 1].box, &a0 = boxes[k], &a1 = boxes[k + 1];
      auto may_hit = [&](double f0, double f1) {
        const auto he = detail::swept_hull(detail::lerp_box(e0, e1, f0), detail::lerp_box(e0, e1, f1));
        const auto ha = detail::swept_hull(detail::lerp_box(a0, a1, f0), detail::lerp_box(a0, a1, f1));
        return detail::may_intersect(he, ha);
      };
      if (auto t = detail::refine_contact(es[k].t_us, es[k + 1].t_us, may_hit)) {
        if (*t < best_contact) {
          best_contact = *t;
          res.first_contact_us = *t;
          res.contact_track = static_cast<int>(i);
        }
        break;
      }
    }
  }
  return res;
}

std::size_t ObstacleField::first_prefix_below(const Rollout& ego, double threshold_m,
                                              const std::vector<char>* mask) const {
  const Impl& f = *impl_;
  const auto& es = ego.states;
  if (es.empty()) return 0;
  check_ego(ego, mask, f.substep_us, f.tracks.size(), "first_prefix_below");
  bool finite = true;
  double re = 0.0;  // bounding radius of every ego state (>= that of any prefix: a weaker, still valid bound)
  for (const auto& st : es) {
    const auto& b = st.box;
    if (!b.center.allFinite() || !std::isfinite(b.yaw_rad) || !std::isfinite(b.half_length_m) ||
        !std::isfinite(b.half_width_m))
      finite = false;
    re = std::max(re, detail::half_diagonal(b));
  }
  if (finite) {
    // The clearance of the first n states is < threshold iff some (masked) track is at a distance below the
    // threshold at some dense state k < n (the prefix minimum is the exact minimum of those distances), so
    // the shortest such prefix is 1 + the first such k: scan the states in order. A pair whose lower bound
    // (centre distance minus both bounding radii) clears the threshold by more than any rounding cannot be
    // below it and is skipped.
    constexpr double kPruneSlack_m = 1e-6;
    for (std::size_t k = 0; k < es.size(); ++k) {
      // The interval (k-1, k) between dense states first: a value below the threshold there also makes the
      // clearance of the first k + 1 states fall below it.
      for (std::size_t i = 0; k > 0 && i < f.tracks.size(); ++i) {
        if (mask && (*mask)[i] == 0) continue;
        const auto& boxes = f.tracks[i].boxes;
        if (k >= boxes.size()) continue;
        const IntervalPair p(es[k - 1].box, es[k].box, boxes[k - 1], boxes[k]);
        if (p.disk_bound() >= threshold_m) continue;
        if (is_translation(p)) {
          if (translation_min(p) < threshold_m) return k + 1;
          continue;
        }
        const double d0 = detail::distance(detail::BoxFrame(es[k - 1].box), f.frames[i][k - 1]);
        const double d1 = detail::distance(detail::BoxFrame(es[k].box), f.frames[i][k]);
        double best = std::min(d0, d1), bf = 0.0;
        if (interval_search(p, d0, d1, tolerance::kContinuousMin_m, threshold_m, best, bf)) return k + 1;
      }
      bool have_frame = false;
      detail::BoxFrame ek;
      for (std::size_t i = 0; i < f.tracks.size(); ++i) {
        if (mask && (*mask)[i] == 0) continue;
        const auto& boxes = f.tracks[i].boxes;
        if (k >= boxes.size()) continue;
        const double lb = (es[k].box.center - boxes[k].center).norm() - re - f.radius[i][k];
        if (lb >= threshold_m + kPruneSlack_m) continue;
        if (!have_frame) {
          ek = detail::BoxFrame(es[k].box);
          have_frame = true;
        }
        if (detail::distance(ek, f.frames[i][k]) < threshold_m) return k + 1;
      }
    }
    return 0;
  }
  std::vector<detail::BoxFrame> ef;
  ef.reserve(es.size());
  for (const auto& s : es) ef.emplace_back(s.box);
  std::vector<double> memo(f.tracks.size() * es.size(), -1.0);  // -1: not computed yet
  auto below = [&](std::size_t n) {
    ClearanceResult r;
    min_distance(EgoView(es, n, ef), mask, r, &memo);
    return r.min_distance_m < threshold_m;
  };
  // below() is monotone in n; bisection never evaluates n = states, so that one is checked last.
  std::size_t lo = 1, hi = es.size();
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (below(mid))
      hi = mid;
    else
      lo = mid + 1;
  }
  if (lo == es.size() && !below(lo)) return 0;
  return lo;
}

double ObstacleField::sweep_slack_m(std::size_t track) const { return impl_->slack.at(track); }

double sweep_slack_m(const Rollout& ego) {
  std::vector<OrientedBox> boxes;
  boxes.reserve(ego.states.size());
  for (const auto& s : ego.states) boxes.push_back(s.box);
  return max_sagitta(boxes);
}

std::optional<double> time_to_collision(const OrientedBox& ego, const Eigen::Vector2d& ego_velocity_mps,
                                        const OrientedBox& other, const Eigen::Vector2d& other_velocity_mps,
                                        double horizon_s, double step_s) {
  if (!(step_s > 0.0) || !std::isfinite(step_s) || !std::isfinite(horizon_s))
    throw GeometryError("time_to_collision: step_s must be > 0 and finite, got step_s=" + detail::fmt_double(step_s) +
                        " horizon_s=" + detail::fmt_double(horizon_s));
  // The axes are evaluated once (the same values axis_x() / axis_y() return each time).
  // Touching counts, within tolerance::kOnBoundary_m: boxes that touch exactly at a grid time in one frame
  // must not miss that time by rounding in a rotated or translated one.
  constexpr double tol = tolerance::kOnBoundary_m;
  detail::BoxFrame fe(ego), fo(other);
  if (detail::overlaps_within(fe, fo, tol)) return 0.0;
  // Relative motion is a pure translation, so the overlap times form one interval [t_in, t_out], found by
  // clipping against each of the four separating axes (continuous SAT).
  const Eigen::Vector2d v = other_velocity_mps - ego_velocity_mps;
  const Eigen::Vector2d d = other.center - ego.center;
  const Eigen::Vector2d axes[4] = {fe.ax, fe.ay, fo.ax, fo.ay};
  double t_in = 0.0, t_out = horizon_s;
  for (const auto& n : axes) {
    const double ra = ego.half_length_m * std::abs(fe.ax.dot(n)) + ego.half_width_m * std::abs(fe.ay.dot(n));
    const double rb = other.half_length_m * std::abs(fo.ax.dot(n)) + other.half_width_m * std::abs(fo.ay.dot(n));
    const double c = d.dot(n), w = v.dot(n), r = ra + rb + tol;
    // Need |c + w t| <= r.
    if (w == 0.0) {
      if (std::abs(c) > r) return std::nullopt;
      continue;
    }
    double t0 = (-r - c) / w, t1 = (r - c) / w;
    if (t0 > t1) std::swap(t0, t1);
    t_in = std::max(t_in, t0);
    t_out = std::min(t_out, t1);
    if (t_in > t_out) return std::nullopt;
  }
  // First grid time k*step in [t_in, t_out]; confirm with the discrete test (robust to rounding).
  const auto kmax = static_cast<long long>(std::floor(horizon_s / step_s + 1e-9));
  long long k = std::max(0LL, static_cast<long long>(std::ceil(t_in / step_s - 1e-9)));
  for (; k <= kmax && static_cast<double>(k) * step_s <= t_out + step_s; ++k) {
    const double t = static_cast<double>(k) * step_s;
    detail::BoxFrame a = fe, b = fo;
    a.center = ego.center + ego_velocity_mps * t;
    b.center = other.center + other_velocity_mps * t;
    if (detail::overlaps_within(a, b, tol)) return t;
  }
  return std::nullopt;
}

}  // namespace cf::geometry
