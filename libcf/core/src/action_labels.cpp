// Section 4.1 kinematic action labels and the expert-future -> reference-class mapping.
#include "cf/core/action_labels.hpp"

#include <cmath>
#include <limits>

namespace cf::core {
namespace {

Diagnostic target_error(std::string field, std::string message) {
  Diagnostic d;
  d.file = "<action target>";
  d.field = std::move(field);
  d.message = std::move(message);
  return d;
}

/// Signed lateral offset (+ = left) of p from the polyline; the first and last segments extend to infinity.
double signed_offset(const std::vector<Eigen::Vector2d>& line, const Eigen::Vector2d& p) {
  double best_dist = std::numeric_limits<double>::infinity();
  double best_signed = 0.0;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Eigen::Vector2d a = line[i];
    const Eigen::Vector2d d = line[i + 1] - a;
    const double len2 = d.squaredNorm();
    if (len2 <= 0.0) continue;
    double t = (p - a).dot(d) / len2;
    if (i > 0) t = std::max(t, 0.0);
    if (i + 2 < line.size()) t = std::min(t, 1.0);
    const Eigen::Vector2d q = a + t * d;
    const double dist = (p - q).norm();
    if (dist < best_dist) {
      best_dist = dist;
      const double cross = d.x() * (p - a).y() - d.y() * (p - a).x();
      best_signed = cross >= 0.0 ? dist : -dist;
    }
  }
  return best_signed;
}

}  // namespace

Result<ActionLabels> label_action(const ActionTarget& target, const ActionLabelOptions& options,
                                  const std::vector<Eigen::Vector2d>* reference_path_ego_m) {
  std::vector<Diagnostic> errors;
  if (target.path_ego_m.empty()) errors.push_back(target_error("/path_ego_m", "path is empty"));
  if (target.speed_mps.empty()) errors.push_back(target_error("/speed_mps", "speed sequence is empty"));
  for (std::size_t i = 0; i < target.path_ego_m.size(); ++i)
    for (int k = 0; k < 2; ++k)
      if (!std::isfinite(target.path_ego_m[i][k]))
        errors.push_back(target_error("/path_ego_m/" + std::to_string(i) + "/" + std::to_string(k),
                                      "path coordinate is not finite"));
  for (std::size_t i = 0; i < target.speed_mps.size(); ++i)
    if (!std::isfinite(target.speed_mps[i]))
      errors.push_back(target_error("/speed_mps/" + std::to_string(i), "speed is not finite"));
  if (target.executability && !(*target.executability >= 0.0 && *target.executability <= 1.0))
    errors.push_back(target_error("/executability", "executability score must be in [0, 1]"));
  if (reference_path_ego_m) {
    bool degenerate = reference_path_ego_m->size() < 2;
    for (const auto& q : *reference_path_ego_m) degenerate = degenerate || !q.allFinite();
    if (!degenerate) {
      degenerate = true;
      for (std::size_t i = 0; i + 1 < reference_path_ego_m->size(); ++i)
        if ((*reference_path_ego_m)[i + 1] != (*reference_path_ego_m)[i]) degenerate = false;
    }
    if (degenerate)
      errors.push_back(target_error("/reference_path_ego_m",
                                    "reference path needs >= 2 finite points with non-zero length"));
  }
  if (!errors.empty()) return errors;

  ActionLabels out;
  const Eigen::Vector2d terminal = target.path_ego_m.back();
  out.terminal_lateral_m = reference_path_ego_m ? signed_offset(*reference_path_ego_m, terminal) : terminal.y();
  out.terminal_speed_mps = target.speed_mps.back();
  out.speed_change_mps = target.speed_mps.back() - target.speed_mps.front();

  if (out.terminal_lateral_m > options.lateral_change_threshold_m) {
    out.maneuver = ManeuverLabel::kLeftChange;
  } else if (out.terminal_lateral_m < -options.lateral_change_threshold_m) {
    out.maneuver = ManeuverLabel::kRightChange;
  } else {
    out.maneuver = ManeuverLabel::kRouteFollowing;
  }

  if (out.terminal_speed_mps < options.stop_speed_threshold_mps) {
    out.speed = SpeedLabel::kStoppingWaiting;
  } else if (out.speed_change_mps > options.speed_change_threshold_mps) {
    out.speed = SpeedLabel::kAcceleration;
  } else if (out.speed_change_mps < -options.speed_change_threshold_mps) {
    out.speed = SpeedLabel::kDeceleration;
  } else {
    out.speed = SpeedLabel::kKeeping;
  }

  if (target.executability) out.executable = !(*target.executability < options.executability_threshold);
  return out;
}

IacLabels to_iac_labels(const ActionLabels& labels) {
  return {labels.maneuver, labels.speed, labels.executable.value_or(true)};
}

ReferenceClass reference_class(const ActionLabels& labels, double heading_change_rad, const ReferenceHints& h,
                               const ReferenceOptions& options) {
  auto pick = [](std::string_view id, std::optional<Side> side, std::string reason) {
    return ReferenceClass{find_class(id), side, std::move(reason)};
  };
  const SpeedLabel sp = labels.speed;
  const bool slowing = sp == SpeedLabel::kDeceleration || sp == SpeedLabel::kStoppingWaiting;

  // 1. A turn that the route takes and the expert heading follows.
  if (h.route_turn) {
    const bool towards = *h.route_turn == Side::kLeft ? heading_change_rad >= options.turn_heading_threshold_rad
                                                      : heading_change_rad <= -options.turn_heading_threshold_rad;
    if (towards) {
      if (sp == SpeedLabel::kStoppingWaiting && h.stop_line_ahead)
        return pick("turn_with_stop_line_compliance", h.route_turn, "route turn, stopping at a stop line");
      return pick(*h.route_turn == Side::kLeft ? "turn_left" : "turn_right", std::nullopt,
                  "route turn followed by the heading change");
    }
  }

  // 2. Lateral changes.
  if (labels.maneuver != ManeuverLabel::kRouteFollowing) {
    const bool left = labels.maneuver == ManeuverLabel::kLeftChange;
    const Side side = left ? Side::kLeft : Side::kRight;
    if (h.obstacle_ahead) {
      if (slowing) return pick("bypass_with_low_speed", side, "lateral move around an obstacle while slowing");
      return pick(left ? "bypass_the_obstacle_on_the_left" : "bypass_the_obstacle_on_the_right", std::nullopt,
                  "lateral move around an obstacle");
    }
    if (h.lane_ends) {
      if (sp == SpeedLabel::kDeceleration) return pick("merge_with_deceleration", side, "merge while decelerating");
      return pick(left ? "merge_left" : "merge_right", std::nullopt, "ego lane ends");
    }
    if (h.yield_target && slowing) return pick("change_lane_and_yield", side, "lane change while yielding");
    if (left && h.leader_present && (sp == SpeedLabel::kKeeping || sp == SpeedLabel::kAcceleration))
      return pick("overtake_on_the_left", std::nullopt, "left change past a leader without slowing");
    return pick(left ? "change_to_the_left_lane" : "change_to_the_right_lane", std::nullopt, "lateral change");
  }

  // 3. Route following: the speed label decides.
  switch (sp) {
    case SpeedLabel::kStoppingWaiting:
      if (h.was_stopped) return pick("stop_and_wait", std::nullopt, "stopped and stays stopped");
      if (h.stop_line_ahead) return pick("follow_the_route_and_wait", std::nullopt, "stops at the holding point");
      return pick("stop", std::nullopt, "comes to a stop");
    case SpeedLabel::kAcceleration:
      if (h.was_stopped && h.yield_target) return pick("resume_after_yielding", std::nullopt, "pulls away after yielding");
      if (h.was_stopped) return pick("resume_motion", std::nullopt, "pulls away from standstill");
      return pick("accelerate_gently", std::nullopt, "speeds up");
    case SpeedLabel::kDeceleration:
      if (h.yield_target) return pick("yield", std::nullopt, "slows for a road user with priority");
      if (h.leader_present) return pick("follow_the_leading_vehicle", std::nullopt, "slows behind a leader");
      return pick("decelerate", std::nullopt, "slows down");
    case SpeedLabel::kKeeping:
      break;
  }
  if (h.leader_present) return pick("follow_the_leading_vehicle", std::nullopt, "keeps speed behind a leader");
  return pick("follow_the_route", std::nullopt, "route following at nominal speed");
}

}  // namespace cf::core
