// Ego rollout vs moving obstacle tracks: exact minimum distance over the dense states, swept first contact
// between them, and constant-velocity time to collision.
#include "cf/geometry/obstacles.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "cf/geometry/error.hpp"
#include "cf/geometry/polygon.hpp"
#include "internal.hpp"
#include "interval.hpp"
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

void check_counted(const std::vector<char>* counted, std::size_t nstates, const char* fn) {
  if (counted && counted->size() != nstates)
    throw GeometryError(std::string("ObstacleField::") + fn + ": counted size " + std::to_string(counted->size()) +
                        " != ego state count " + std::to_string(nstates));
}

}  // namespace

/// The ego side of a query on the first `ne` dense states: bounding radius, AABB and box frames.
struct ObstacleField::EgoView {
  const std::vector<RolloutState>& es;
  std::size_t ne = 0;
  const std::vector<detail::BoxFrame>& ef;
  const std::vector<char>* counted = nullptr;  // states the minimum is taken over (all when null)
  double re = 0.0;  // bounding-disk radius of the ego footprint (constant along a rollout_footprint result)
  std::vector<double> radius;  // per state: its half diagonal
  detail::Aabb aabb;
  EgoView(const std::vector<RolloutState>& states, std::size_t n, const std::vector<detail::BoxFrame>& frames,
          const std::vector<char>* counted_states = nullptr)
      : es(states), ne(n), ef(frames), counted(counted_states), radius(n) {
    for (std::size_t k = 0; k < ne; ++k) radius[k] = detail::half_diagonal(es[k].box), re = std::max(re, radius[k]);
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
    auto lower = [&](std::size_t k) { return (es[k].box.center - boxes[k].center).norm() - ego.re - ra[k]; };
    auto counts = [&](std::size_t k) { return !ego.counted || (*ego.counted)[k] != 0; };
    if (memo) {  // distance is a pure function of (track, state): memoised across prefix evaluations
      for (std::size_t k = 0; k < n; ++k) {
        if (!counts(k) || lower(k) >= best) continue;
        double& m = (*memo)[i * ego.es.size() + k];
        if (m < 0.0) m = detail::distance(ego.ef[k], fr[k]);
        if (m < best) {
          best = m;
          res.min_distance_m = m;
          res.track = static_cast<int>(i);
          res.t_us = es[k].t_us;
        }
      }
      continue;
    }
    // The state with the smallest lower bound first (its distance usually bounds the others', whose corner scans
    // distance_below then skips), then the others in time order. The result is the time-order scan's: the first
    // state (ascending) of this track at its minimum, if that is below the earlier tracks' (an earlier state at
    // the same distance replaces a later one; a state is skipped only where its bound exceeds the minimum so
    // far by more than any rounding, so it cannot be at or below it).
    constexpr double kBoundSlack_m = 1e-6;
    std::size_t k_first = n;
    double lb_first = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < n; ++k) {
      if (!counts(k)) continue;
      const double lb = lower(k);
      if (lb < lb_first) lb_first = lb, k_first = k;
    }
    if (k_first == n || !(lb_first < best + kBoundSlack_m)) continue;
    std::size_t best_k = n;  // this track's state at `best`, when it set it
    auto visit = [&](std::size_t k) {
      const double d = detail::distance_below(ego.ef[k], fr[k], best);
      if (d < best || (d == best && best_k != n && k < best_k)) {
        best = d;
        best_k = k;
        res.min_distance_m = d;
        res.track = static_cast<int>(i);
        res.t_us = es[k].t_us;
      }
    };
    visit(k_first);
    for (std::size_t k = 0; k < n; ++k) {
      if (k == k_first || !counts(k) || lower(k) > best + kBoundSlack_m) continue;
      visit(k);
    }
  }
}

void ObstacleField::min_between_states(const EgoView& ego, const std::vector<char>* mask, ClearanceResult& res) const {
  const Impl& f = *impl_;
  const auto& es = ego.es;
  double best = res.min_distance_m;
  if (best <= 0.0) return;  // distances are >= 0: no interval can be lower
  int best_track = -1;
  std::size_t best_k = 0;
  double best_f = 0.0;
  for (std::size_t i = 0; i < f.tracks.size(); ++i) {
    if (mask && (*mask)[i] == 0) continue;
    const auto& boxes = f.tracks[i].boxes;
    const std::size_t n = std::min(ego.ne, boxes.size());
    if (n < 2 || !(ego.aabb.distance(f.total_aabb[i]) < best)) continue;  // the disks cover every interval
    for (std::size_t k = 0; k + 1 < n; ++k) {
      if (ego.counted && (*ego.counted)[k] == 0 && (*ego.counted)[k + 1] == 0) continue;
      const auto& ra = f.radius[i];  // the half diagonals disk_bound would compute
      if (detail::IntervalPair::disk_bound(es[k].box, es[k + 1].box, boxes[k], boxes[k + 1],
                                           std::max(ego.radius[k], ego.radius[k + 1]), std::max(ra[k], ra[k + 1])) >=
          best - tolerance::kContinuousMin_m)
        continue;
      const detail::IntervalPair p(es[k].box, es[k + 1].box, boxes[k], boxes[k + 1]);
      if (p.is_translation()) {
        // The axis gap clearing best by more than rounding: translation_min() >= it is not below best either.
        if (detail::IntervalPair::translation_axis_gap(ego.ef[k], es[k + 1].box.center, f.frames[i][k],
                                                       boxes[k + 1].center) >= best + detail::kGapSlack_m)
          continue;
        const double m = p.translation_min();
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
      detail::interval_search(p, d0, d1, tolerance::kContinuousMin_m, -std::numeric_limits<double>::infinity(), best, fk);
      if (best < before) {
        best_track = static_cast<int>(i);
        best_k = k;
        best_f = fk;
      }
    }
  }
  if (best_track < 0) return;
  const std::size_t i = static_cast<std::size_t>(best_track);
  const detail::IntervalPair p(es[best_k].box, es[best_k + 1].box, f.tracks[i].boxes[best_k], f.tracks[i].boxes[best_k + 1]);
  if (best_f < 0.0) {
    best_f = p.translation_argmin();
  } else {
    // Polish over the whole interval: the branch and bound stops at any value within the accuracy of the
    // minimum, and which one it meets first depends on the frame (rounding); the golden section converges to
    // the interval's minimum (one basin over 0.1 s in practice) whatever the start, so the value does not
    // depend on where the scene lies (test_invariance, 1e-6 m).
    detail::polish(p, 1.0, best, best_f);
  }
  res.min_distance_m = best;
  res.track = best_track;
  res.t_us = es[best_k].t_us + static_cast<std::int64_t>(std::llround(best_f * static_cast<double>(es[best_k + 1].t_us - es[best_k].t_us)));
}

ClearanceResult ObstacleField::clearance(const Rollout& ego, const std::vector<char>* mask,
                                         const std::vector<char>* counted) const {
  ClearanceResult res;
  const Impl& f = *impl_;
  const auto& es = ego.states;
  if (es.empty()) return res;
  check_ego(ego, mask, f.substep_us, f.tracks.size(), "clearance");
  check_counted(counted, es.size(), "clearance");
  const std::size_t ne = es.size();
  std::vector<detail::BoxFrame> ef;  // ego frames, evaluated once per call
  ef.reserve(ne);
  for (const auto& s : es) ef.emplace_back(s.box);
  const EgoView view(es, ne, ef, counted);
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

ClearanceResult ObstacleField::dense_clearance(const Rollout& ego, const std::vector<char>* mask,
                                               const std::vector<char>* counted) const {
  ClearanceResult res;
  const auto& es = ego.states;
  if (es.empty()) return res;
  check_ego(ego, mask, impl_->substep_us, impl_->tracks.size(), "dense_clearance");
  check_counted(counted, es.size(), "dense_clearance");
  std::vector<detail::BoxFrame> ef;
  ef.reserve(es.size());
  for (const auto& s : es) ef.emplace_back(s.box);
  min_distance(EgoView(es, es.size(), ef, counted), mask, res);
  return res;
}

std::size_t ObstacleField::first_prefix_below(const Rollout& ego, double threshold_m, const std::vector<char>* mask,
                                              const std::vector<char>* counted) const {
  const Impl& f = *impl_;
  const auto& es = ego.states;
  if (es.empty()) return 0;
  check_ego(ego, mask, f.substep_us, f.tracks.size(), "first_prefix_below");
  check_counted(counted, es.size(), "first_prefix_below");
  auto counts = [&](std::size_t k) { return !counted || (*counted)[k] != 0; };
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
      for (std::size_t i = 0; k > 0 && (counts(k - 1) || counts(k)) && i < f.tracks.size(); ++i) {
        if (mask && (*mask)[i] == 0) continue;
        const auto& boxes = f.tracks[i].boxes;
        if (k >= boxes.size()) continue;
        if (detail::IntervalPair::disk_bound(es[k - 1].box, es[k].box, boxes[k - 1], boxes[k]) >= threshold_m) continue;
        const detail::IntervalPair p(es[k - 1].box, es[k].box, boxes[k - 1], boxes[k]);
        if (p.is_translation()) {
          if (p.translation_min() < threshold_m) return k + 1;
          continue;
        }
        const double d0 = detail::distance(detail::BoxFrame(es[k - 1].box), f.frames[i][k - 1]);
        const double d1 = detail::distance(detail::BoxFrame(es[k].box), f.frames[i][k]);
        double best = std::min(d0, d1), bf = 0.0;
        if (detail::interval_search(p, d0, d1, tolerance::kContinuousMin_m, threshold_m, best, bf)) return k + 1;
      }
      bool have_frame = false;
      detail::BoxFrame ek;
      for (std::size_t i = 0; counts(k) && i < f.tracks.size(); ++i) {
        if (mask && (*mask)[i] == 0) continue;
        const auto& boxes = f.tracks[i].boxes;
        if (k >= boxes.size()) continue;
        const double lb = (es[k].box.center - boxes[k].center).norm() - re - f.radius[i][k];
        if (lb >= threshold_m + kPruneSlack_m) continue;
        if (!have_frame) {
          ek = detail::BoxFrame(es[k].box);
          have_frame = true;
        }
        if (detail::distance_below(ek, f.frames[i][k], threshold_m) < threshold_m) return k + 1;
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
    min_distance(EgoView(es, n, ef, counted), mask, r, &memo);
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
