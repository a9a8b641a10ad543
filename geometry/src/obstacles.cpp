// Ego rollout vs moving obstacle tracks: exact minimum distance over the dense states, swept first contact
// between them, and constant-velocity time to collision.
#include "cf/geometry/obstacles.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "cf/geometry/error.hpp"
#include "internal.hpp"
#include "sweep.hpp"

namespace cf::geometry {

struct ObstacleField::Impl {
  std::vector<BoxTrack> tracks;
  std::int64_t substep_us = 0;
  // Broad phase, per track: bounding disk radii per state, AABB of each interval's swept disks, total AABB.
  std::vector<std::vector<double>> radius;
  std::vector<std::vector<detail::Aabb>> interval_aabb;
  std::vector<detail::Aabb> total_aabb;
};

ObstacleField::ObstacleField(std::vector<BoxTrack> tracks, std::int64_t substep_us) : impl_(std::make_unique<Impl>()) {
  if (substep_us <= 0) throw GeometryError("ObstacleField: substep_us must be > 0, got " + std::to_string(substep_us));
  impl_->substep_us = substep_us;
  impl_->tracks = std::move(tracks);
  const std::size_t m = impl_->tracks.size();
  impl_->radius.resize(m);
  impl_->interval_aabb.resize(m);
  impl_->total_aabb.resize(m);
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
      impl_->total_aabb[i].add_disk(b.center, r.back());
    }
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

ClearanceResult ObstacleField::clearance(const Rollout& ego, const std::vector<char>* mask) const {
  ClearanceResult res;
  const Impl& f = *impl_;
  const auto& es = ego.states;
  if (es.empty()) return res;
  if (ego.substep_us != f.substep_us)
    throw GeometryError("ObstacleField::clearance: ego substep_us " + std::to_string(ego.substep_us) +
                        " differs from the field's " + std::to_string(f.substep_us));
  if (mask && mask->size() != f.tracks.size())
    throw GeometryError("ObstacleField::clearance: mask size " + std::to_string(mask->size()) + " != track count " +
                        std::to_string(f.tracks.size()));
  const std::size_t ne = es.size();
  double re = 0.0;  // bounding-disk radius of the ego footprint (constant along a rollout_footprint result)
  for (const auto& s : es) re = std::max(re, detail::half_diagonal(s.box));
  detail::Aabb ego_aabb;
  for (const auto& s : es) ego_aabb.add_disk(s.box.center, re);

  double best = std::numeric_limits<double>::infinity();
  std::int64_t best_contact = std::numeric_limits<std::int64_t>::max();
  for (std::size_t i = 0; i < f.tracks.size(); ++i) {
    if (mask && (*mask)[i] == 0) continue;
    const auto& boxes = f.tracks[i].boxes;
    const std::size_t n = std::min(ne, boxes.size());
    if (n == 0) continue;
    const auto& ra = f.radius[i];
    const bool need_clear = ego_aabb.distance(f.total_aabb[i]) < best;
    const bool need_contact = best_contact > 0 && ego_aabb.overlaps(f.total_aabb[i]);
    if (!need_clear && !need_contact) continue;
    if (need_clear) {
      for (std::size_t k = 0; k < n; ++k) {
        const double lb = (es[k].box.center - boxes[k].center).norm() - re - ra[k];
        if (lb >= best) continue;
        const double d = distance(es[k].box, boxes[k]);
        if (d < best) {
          best = d;
          res.min_distance_m = d;
          res.track = static_cast<int>(i);
          res.t_us = es[k].t_us;
        }
      }
    }
    if (!need_contact) continue;
    if (overlaps(es[0].box, boxes[0])) {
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

std::optional<double> time_to_collision(const OrientedBox& ego, const Eigen::Vector2d& ego_velocity_mps,
                                        const OrientedBox& other, const Eigen::Vector2d& other_velocity_mps,
                                        double horizon_s, double step_s) {
  if (!(step_s > 0.0) || !std::isfinite(step_s) || !std::isfinite(horizon_s))
    throw GeometryError("time_to_collision: step_s must be > 0 and finite, got step_s=" + detail::fmt_double(step_s) +
                        " horizon_s=" + detail::fmt_double(horizon_s));
  if (overlaps(ego, other)) return 0.0;
  // Relative motion is a pure translation, so the overlap times form one interval [t_in, t_out], found by
  // clipping against each of the four separating axes (continuous SAT).
  const Eigen::Vector2d v = other_velocity_mps - ego_velocity_mps;
  const Eigen::Vector2d d = other.center - ego.center;
  const Eigen::Vector2d axes[4] = {ego.axis_x(), ego.axis_y(), other.axis_x(), other.axis_y()};
  double t_in = 0.0, t_out = horizon_s;
  for (const auto& n : axes) {
    const double ra = ego.half_length_m * std::abs(ego.axis_x().dot(n)) + ego.half_width_m * std::abs(ego.axis_y().dot(n));
    const double rb =
        other.half_length_m * std::abs(other.axis_x().dot(n)) + other.half_width_m * std::abs(other.axis_y().dot(n));
    const double c = d.dot(n), w = v.dot(n), r = ra + rb;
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
    OrientedBox a = ego, b = other;
    a.center += ego_velocity_mps * t;
    b.center += other_velocity_mps * t;
    if (overlaps(a, b)) return t;
  }
  return std::nullopt;
}

}  // namespace cf::geometry
