// Footprint rollout vs a polyline: minimum distance over the dense states and swept first contact.
#include "cf/geometry/crossing.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "cf/geometry/polygon.hpp"
#include "internal.hpp"
#include "sweep.hpp"

namespace cf::geometry {

double side_of(const Polyline2& line, const Eigen::Vector2d& q) {
  double best = std::numeric_limits<double>::infinity();
  double sign = 0.0;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Eigen::Vector2d d = line[i + 1] - line[i];
    if (d.squaredNorm() == 0.0) continue;
    const double dist = point_segment_distance(q, line[i], line[i + 1]);
    if (dist < best) {
      best = dist;
      const double c = detail::cross2(d, q - line[i]);
      sign = (c > 0.0) - (c < 0.0);
    }
  }
  return sign == 0.0 ? 0.0 : sign * best;
}

PolylineContact polyline_contact(const Rollout& ego, const Polyline2& line) {
  PolylineContact res;
  const auto& es = ego.states;
  if (es.empty() || line.empty()) return res;
  const std::size_t nseg = line.size() == 1 ? 1 : line.size() - 1;
  auto seg_b = [&](std::size_t i) -> const Eigen::Vector2d& { return line.size() == 1 ? line[0] : line[i + 1]; };
  detail::Aabb line_box;
  for (const auto& p : line) line_box.add(p);

  // Segment bounding boxes: a segment whose box is farther from the state's bounding disk than the minimum
  // found so far (plus a slack far above rounding) cannot lower it, so it is skipped; the minimum is exact.
  constexpr double kPruneSlack_m = 1e-6;
  std::vector<detail::Aabb> seg_box(nseg);
  for (std::size_t i = 0; i < nseg; ++i) {
    seg_box[i].add(line[i]);
    seg_box[i].add(seg_b(i));
  }
  for (const auto& s : es) {
    detail::Aabb q;
    const double r = detail::half_diagonal(s.box);
    q.add_disk(s.box.center, r);
    if (q.distance(line_box) >= res.min_distance_m) continue;
    const detail::BoxFrame fr(s.box);
    for (std::size_t i = 0; i < nseg && res.min_distance_m > 0.0; ++i) {
      if (q.distance(seg_box[i]) > res.min_distance_m + kPruneSlack_m) continue;
      // The segment in the box frame, exactly as segment_box_distance computes it; its local bounding box is a
      // lower bound of the distance, so one farther than the minimum plus the slack cannot lower it.
      const Eigen::Vector2d ra = line[i] - fr.center, rb = seg_b(i) - fr.center;
      const Eigen::Vector2d la(ra.dot(fr.ax), ra.dot(fr.ay)), lb(rb.dot(fr.ax), rb.dot(fr.ay));
      const double lim = res.min_distance_m + kPruneSlack_m;
      if (detail::local_segment_bbox_rect_distance2(la, lb, fr.hl, fr.hw) > lim * lim) continue;
      res.min_distance_m = std::min(res.min_distance_m, detail::local_segment_rect_distance(la, lb, fr.hl, fr.hw));
    }
  }

  if (detail::segment_box_distance(line[0], seg_b(0), es[0].box) == 0.0 || distance(es[0].box, line) == 0.0) {
    res.first_contact_us = es[0].t_us;
  } else {
    std::vector<std::size_t> near;  // segments whose box meets the interval's box (the only ones tested)
    for (std::size_t k = 0; k + 1 < es.size() && !res.first_contact_us; ++k) {
      const OrientedBox &e0 = es[k].box, &e1 = es[k + 1].box;
      detail::Aabb ia;
      ia.add_disk(e0.center, detail::half_diagonal(e0));
      ia.add_disk(e1.center, detail::half_diagonal(e1));
      if (!ia.overlaps(line_box)) continue;
      near.clear();
      for (std::size_t i = 0; i < nseg; ++i)
        if (ia.overlaps(seg_box[i])) near.push_back(i);
      if (near.empty()) continue;  // may_hit would be false on the whole interval: no contact in it
      auto may_hit = [&](double f0, double f1) {
        const auto h = detail::swept_hull(detail::lerp_box(e0, e1, f0), detail::lerp_box(e0, e1, f1));
        for (const std::size_t i : near)
          if (detail::may_intersect(h, line[i], seg_b(i))) return true;
        return false;
      };
      res.first_contact_us = detail::refine_contact(es[k].t_us, es[k + 1].t_us, may_hit);
    }
  }
  res.start_left = side_of(line, es.front().box.center) > 0.0;
  res.centre_crossed = (side_of(line, es.back().box.center) > 0.0) != res.start_left;
  return res;
}

}  // namespace cf::geometry
