// Stop-line cue: the first stop line ahead that the route path crosses (lines of lanes on the path, or any
// line the path crosses when the path is not made of lanes), with its signal states over the horizon.
#include <cmath>
#include <set>

#include "cue_steps.hpp"

namespace cf::core::cues {
namespace {

/// Segment intersection parameter along a (0..1), or nullopt.
std::optional<double> segment_intersection(const Eigen::Vector2d& a0, const Eigen::Vector2d& a1,
                                           const Eigen::Vector2d& b0, const Eigen::Vector2d& b1) {
  const Eigen::Vector2d r = a1 - a0, s = b1 - b0;
  const double den = r.x() * s.y() - r.y() * s.x();
  if (std::abs(den) < 1e-12) return std::nullopt;
  const Eigen::Vector2d q = b0 - a0;
  const double t = (q.x() * s.y() - q.y() * s.x()) / den;
  const double u = (q.x() * r.y() - q.y() * r.x()) / den;
  if (t < 0.0 || t > 1.0 || u < 0.0 || u > 1.0) return std::nullopt;
  return t;
}

/// First arc length >= s_from where the path crosses `line`.
std::optional<double> path_crossing_s(const geometry::FrenetFrame& path, const Polyline2& line, double s_from) {
  const Polyline2& pl = path.polyline();
  double s_acc = 0.0;
  std::optional<double> best;
  // Extend the path linearly past its end by a long segment so lines just beyond it are found.
  Polyline2 ext = pl;
  const Eigen::Vector2d dir = (pl.back() - pl[pl.size() - 2]).normalized();
  ext.push_back(pl.back() + 200.0 * dir);
  for (std::size_t i = 0; i + 1 < ext.size(); ++i) {
    const double len = (ext[i + 1] - ext[i]).norm();
    for (std::size_t j = 0; j + 1 < line.size(); ++j) {
      if (auto t = segment_intersection(ext[i], ext[i + 1], line[j], line[j + 1])) {
        const double s = s_acc + *t * len;
        if (s >= s_from && (!best || s < *best)) best = s;
      }
    }
    s_acc += len;
  }
  return best;
}

bool is_red(scene::SignalState st) { return st == scene::SignalState::kRed || st == scene::SignalState::kYellow; }

/// Control of the line: the signal states over the horizon (red/yellow counts as red) and the first green
/// after red, or a stop sign.
void read_control(const CueInputs& in, const scene::StopLine& sl, StopLineAhead& a) {
  const scene::Signal* sig = sl.signal_id ? in.scene.map.find_signal(*sl.signal_id) : nullptr;
  if (sl.control == scene::StopControl::kSignal && sig) {
    bool was_red = false;
    for (std::int64_t t = 0; t <= in.opt.horizon_us; t += in.opt.step_us) {
      const scene::SignalState st = sig->state_at(t);
      a.states.push_back(st);
      if (is_red(st)) a.red_within_horizon = was_red = true;
      if (was_red && st == scene::SignalState::kGreen && !a.green_at_us) a.green_at_us = t;
    }
    a.state_now = sig->state_at(0);
    a.red_now = is_red(a.state_now);
    a.requires_stop = a.red_now;
  } else if (sl.control == scene::StopControl::kStopSign) {
    a.requires_stop = true;
  }
}

}  // namespace

void find_stop_line(const CueInputs& in, SceneCues& c) {
  const double front_s = c.ego_front_s_m();
  const double s_max = c.ego_s_m + in.opt.lookahead_m;
  std::set<std::string> path_ids;
  for (const auto& pl : c.path_lanes) path_ids.insert(pl.lane_id);
  for (const auto& sl : in.scene.map.stop_lines) {
    if (sl.line.size() < 2) continue;
    bool on_path = path_ids.empty();
    for (const auto& id : sl.lane_ids)
      if (path_ids.count(id)) on_path = true;
    if (!on_path) continue;
    const auto s = path_crossing_s(c.route_path, sl.line, c.ego_s_m - c.footprint.length_m);
    if (!s || *s > s_max) continue;
    const double dist = *s - front_s;
    if (dist < -0.5) continue;  // already passed
    if (c.stop_line && c.stop_line->s_m <= *s) continue;
    StopLineAhead a;
    a.stop_line_id = sl.id;
    a.control = sl.control;
    a.signal_id = sl.signal_id;
    a.s_m = *s;
    a.distance_m = dist;
    read_control(in, sl, a);
    c.stop_line = a;
  }
}

}  // namespace cf::core::cues
