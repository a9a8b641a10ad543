// Lane lookup (uniform grid + point-in-polygon) and map cropping.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>

#include "cf/io/opendrive_lookup.hpp"

namespace cf::io {
namespace {

long long cell_key(long long ix, long long iy) { return (ix << 32) ^ (iy & 0xffffffffLL); }

bool point_in_ring(const std::vector<Eigen::Vector2d>& ring, const Eigen::Vector2d& p) {
  bool inside = false;
  for (std::size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
    const auto& a = ring[i];
    const auto& b = ring[j];
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const double x = (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x();
      if (p.x() < x) inside = !inside;
    }
  }
  return inside;
}

double segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0.0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

/// Heading of the centreline segment nearest to p.
std::optional<double> nearest_heading(const Polyline2& line, const Eigen::Vector2d& p) {
  double best = 1e300;
  std::optional<double> h;
  for (std::size_t i = 1; i < line.size(); ++i) {
    const Eigen::Vector2d d = line[i] - line[i - 1];
    if (d.norm() < 1e-9) continue;
    const double dist = segment_distance(p, line[i - 1], line[i]);
    if (dist < best) {
      best = dist;
      h = std::atan2(d.y(), d.x());
    }
  }
  return h;
}

double polyline_distance(const Polyline2& line, const Eigen::Vector2d& p) {
  if (line.empty()) return 1e300;
  double best = (line.front() - p).norm();
  for (std::size_t i = 1; i < line.size(); ++i) best = std::min(best, segment_distance(p, line[i - 1], line[i]));
  return best;
}

bool bbox_meets_disc(const std::vector<Eigen::Vector2d>& pts, const Eigen::Vector2d& c, double r) {
  if (pts.empty()) return false;
  Eigen::Vector2d lo = pts.front(), hi = pts.front();
  for (const auto& p : pts) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Eigen::Vector2d q = c.cwiseMax(lo).cwiseMin(hi);
  return (q - c).norm() <= r;
}

}  // namespace

LaneLocator::LaneLocator(const scene::Map& map, double cell_m) : cell_m_(cell_m > 0.0 ? cell_m : 10.0) {
  for (const auto& lane : map.lanes) {
    if (lane.left.polyline.size() < 2 || lane.right.polyline.size() < 2) continue;
    Entry e;
    e.id = lane.id;
    e.ring = lane.left.polyline;
    e.ring.insert(e.ring.end(), lane.right.polyline.rbegin(), lane.right.polyline.rend());
    e.centerline = lane.centerline;
    e.bidirectional = lane.bidirectional;
    e.lo = e.hi = e.ring.front();
    for (const auto& p : e.ring) e.lo = e.lo.cwiseMin(p), e.hi = e.hi.cwiseMax(p);
    entries_.push_back(std::move(e));
  }
  std::sort(entries_.begin(), entries_.end(), [](const Entry& a, const Entry& b) { return a.id < b.id; });
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    if (const auto cells = cells_of(entries_[i].lo, entries_[i].hi)) {
      for (long long key : *cells) grid_.emplace_back(key, i);
    } else {
      wide_.push_back(i);
    }
  }
  std::sort(grid_.begin(), grid_.end());
}

std::optional<std::vector<long long>> LaneLocator::cells_of(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) const {
  constexpr double kMaxIndex = 1 << 30;  // cell_key packs 32 bits per axis
  constexpr double kMaxCellsPerLane = 4096;
  const double fx0 = std::floor(lo.x() / cell_m_), fx1 = std::floor(hi.x() / cell_m_);
  const double fy0 = std::floor(lo.y() / cell_m_), fy1 = std::floor(hi.y() / cell_m_);
  for (const double f : {fx0, fx1, fy0, fy1})
    if (!(std::abs(f) < kMaxIndex)) return std::nullopt;  // also NaN
  if ((fx1 - fx0 + 1) * (fy1 - fy0 + 1) > kMaxCellsPerLane) return std::nullopt;
  std::vector<long long> out;
  for (auto x = static_cast<long long>(fx0); x <= static_cast<long long>(fx1); ++x)
    for (auto y = static_cast<long long>(fy0); y <= static_cast<long long>(fy1); ++y) out.push_back(cell_key(x, y));
  return out;
}

std::vector<std::string> LaneLocator::lanes_at(const Eigen::Vector2d& p) const {
  std::vector<std::string> out;
  auto test = [&](const Entry& e) {
    if (p.x() < e.lo.x() || p.y() < e.lo.y() || p.x() > e.hi.x() || p.y() > e.hi.y()) return;
    if (point_in_ring(e.ring, p)) out.push_back(e.id);
  };
  if (const auto cell = cells_of(p, p)) {
    const long long key = cell->front();
    for (auto it = std::lower_bound(grid_.begin(), grid_.end(), std::make_pair(key, std::size_t{0}));
         it != grid_.end() && it->first == key; ++it)
      test(entries_[it->second]);
  }
  for (const std::size_t i : wide_) test(entries_[i]);
  std::sort(out.begin(), out.end());
  return out;
}

std::optional<double> LaneLocator::heading_error(const std::string& lane_id, const Pose2& pose) const {
  auto it = std::lower_bound(entries_.begin(), entries_.end(), lane_id, [](const Entry& e, const std::string& id) { return e.id < id; });
  if (it == entries_.end() || it->id != lane_id) return std::nullopt;
  const auto h = nearest_heading(it->centerline, pose.position);
  if (!h) return std::nullopt;
  double err = std::abs(wrap_angle(pose.yaw_rad - *h));
  if (it->bidirectional) err = std::min(err, std::numbers::pi - err);
  return err;
}

std::optional<std::string> LaneLocator::locate(const Pose2& pose) const {
  std::optional<std::string> best;
  double best_err = 1e300;
  for (const auto& id : lanes_at(pose.position)) {
    const auto err = heading_error(id, pose);
    if (err && *err < best_err - 1e-12) {
      best_err = *err;
      best = id;
    }
  }
  return best;
}

scene::Map crop_map(const scene::Map& map, const Eigen::Vector2d& center, double radius_m) {
  scene::Map out;
  out.name = map.name;
  std::set<std::string> kept;
  for (const auto& lane : map.lanes) {
    const double d = std::min({polyline_distance(lane.centerline, center), polyline_distance(lane.left.polyline, center),
                               polyline_distance(lane.right.polyline, center)});
    if (d <= radius_m) kept.insert(lane.id);
  }
  auto filter = [&](std::vector<std::string>& ids) {
    ids.erase(std::remove_if(ids.begin(), ids.end(), [&](const std::string& id) { return !kept.count(id); }), ids.end());
  };
  for (const auto& lane : map.lanes) {
    if (!kept.count(lane.id)) continue;
    scene::Lane l = lane;
    filter(l.successors);
    filter(l.predecessors);
    if (l.left_neighbor && !kept.count(l.left_neighbor->lane_id)) l.left_neighbor.reset();
    if (l.right_neighbor && !kept.count(l.right_neighbor->lane_id)) l.right_neighbor.reset();
    out.lanes.push_back(std::move(l));
  }
  for (const auto& d : map.drivable)
    if (bbox_meets_disc(d.outer.vertices, center, radius_m)) out.drivable.push_back(d);
  for (const auto& z : map.zones)
    if (bbox_meets_disc(z.polygon.vertices, center, radius_m)) out.zones.push_back(z);
  for (const auto& c : map.crosswalks)
    if (bbox_meets_disc(c.polygon.vertices, center, radius_m)) out.crosswalks.push_back(c);
  std::set<std::string> needed_signals;
  for (const auto& s : map.stop_lines) {
    scene::StopLine st = s;
    filter(st.lane_ids);
    if (st.lane_ids.empty()) continue;
    if (st.signal_id) needed_signals.insert(*st.signal_id);
    out.stop_lines.push_back(std::move(st));
  }
  for (const auto& s : map.signals) {
    scene::Signal sig = s;
    filter(sig.controlled_lanes);
    const bool near = sig.position && (sig.position->position - center).norm() <= radius_m;
    if (needed_signals.count(sig.id) || !sig.controlled_lanes.empty() || near) out.signals.push_back(std::move(sig));
  }
  return out;
}

}  // namespace cf::io
