// Algorithm 1 orchestration for one scene; see generate.hpp. Output is a pure function of the scene and the
// options: no clocks, no unordered iteration, numbers printed shortest-round-trip.
#include "cf/core/generate.hpp"

#include <optional>
#include <cmath>
#include <string_view>
#include <stdexcept>

#include "cf/base/format.hpp"
#include "cf/core/action_labels.hpp"
#include "cf/core/activation.hpp"
#include "cf/core/fallback.hpp"
#include "cf/geometry/frenet.hpp"
#include "cf/rules/registry.hpp"
#include "cf/rules/scene_context.hpp"
#include "cf/rules/serialize.hpp"

namespace cf::core {
namespace {

using rules::format_number;
using rules::json_string;

constexpr int kTargets = 8;
constexpr std::int64_t kTargetStep_us = 500'000;  // paper: 8 targets at 0.5 s

struct Target8 {
  std::array<Eigen::Vector2d, 8> path;
  std::array<double, 8> yaw{};
  std::array<double, 8> speed{};
};

Target8 sample_targets(const scene::Trajectory& traj, const Pose2& origin) {
  Target8 t;
  for (int k = 0; k < kTargets; ++k) {
    const std::int64_t tt = (k + 1) * kTargetStep_us;
    const Pose2 p = to_ego_frame(origin, scene::interpolate_pose(traj, tt));
    t.path[k] = p.position;
    t.yaw[k] = p.yaw_rad;
    t.speed[k] = std::max(0.0, scene::interpolate_speed(traj, tt));
  }
  return t;
}

using rules::append_json_string;
using rules::append_number;

void append_point_json(std::string& s, const Eigen::Vector2d& p) {
  s.push_back('[');
  append_number(s, p.x());
  s.push_back(',');
  append_number(s, p.y());
  s.push_back(']');
}

void append_path_json(std::string& s, const std::array<Eigen::Vector2d, 8>& path) {
  s.push_back('[');
  for (int k = 0; k < kTargets; ++k) {
    if (k) s.push_back(',');
    append_point_json(s, path[k]);
  }
  s.push_back(']');
}
void append_numbers_json(std::string& s, const std::array<double, 8>& v) {
  s.push_back('[');
  for (int k = 0; k < kTargets; ++k) {
    if (k) s.push_back(',');
    append_number(s, v[k]);
  }
  s.push_back(']');
}

/// Short DriveLM-style planning prompt from the cues (deterministic text).
std::string planning_prompt(const SceneCues& c) {
  std::string s = "Ego speed " + cf::fixed1(c.ego_speed_mps) + " m/s";
  if (c.speed_limit_mps) s += ", limit " + cf::fixed1(*c.speed_limit_mps) + " m/s";
  s += ".";
  if (!c.turns.empty()) s += " Route: " + c.turns.front().direction + " turn in " + cf::fixed1(std::max(0.0, c.turns.front().distance_m)) + " m.";
  else s += " Route: straight ahead.";
  if (c.leader) s += " Leading vehicle " + cf::fixed1(c.leader->gap_m) + " m ahead at " + cf::fixed1(c.leader->speed_mps) + " m/s.";
  if (!c.obstacles.empty()) s += " Obstacle in lane " + cf::fixed1(c.obstacles.front().gap_m) + " m ahead.";
  if (c.stop_line) {
    s += " ";
    s += c.stop_line->control == scene::StopControl::kSignal
             ? std::string("Traffic light ") + scene::to_string(c.stop_line->state_now)
             : std::string(c.stop_line->control == scene::StopControl::kStopSign ? "Stop sign" : "Yield line");
    s += ", stop line " + cf::fixed1(std::max(0.0, c.stop_line->distance_m)) + " m ahead.";
  }
  if (c.has_pedestrian_conflict()) s += " Pedestrian or cyclist crossing ahead.";
  auto lane_text = [](const AdjacentLane& a, const char* side) -> std::string {
    if (!a.exists) return std::string(" No ") + side + " lane.";
    return std::string(" ") + (side[0] == 'l' ? "Left" : "Right") + " lane " +
           (a.same_direction ? "same direction" : "oncoming") + (a.corridor_free ? ", free." : ", occupied.");
  };
  s += lane_text(c.left, "left");
  s += lane_text(c.right, "right");
  s += " What should the ego vehicle do next?";
  return s;
}

std::string ego_history_json(const scene::Scene& sc, const Pose2& origin) {
  std::string s = "[";
  bool first = true;
  for (const auto& h : sc.ego.history) {
    const Pose2 p = to_ego_frame(origin, h.pose);
    s += first ? "" : ",";
    first = false;
    s += "{\"t_us\":" + std::to_string(h.t_us) + ",\"pose\":[" + format_number(p.position.x()) + "," +
         format_number(p.position.y()) + "," + format_number(p.yaw_rad) + "],\"speed_mps\":" +
         format_number(h.speed_mps) + ",\"accel_mps2\":" + format_number(h.accel_mps2) +
         ",\"yaw_rate_radps\":" + format_number(h.yaw_rate_radps) + "}";
  }
  return s + "]";
}

/// Route ahead in the ego frame: every 4 m from the ego's projection, up to 60 m (16 points).
std::string route_prior_json(const scene::Scene& sc, const Pose2& origin) {
  Polyline2 line;
  for (const auto& p : sc.route.polyline)
    if (line.empty() || (p - line.back()).norm() > 1e-9) line.push_back(p);
  if (line.size() < 2) return "[]";
  const geometry::FrenetFrame f(line);
  const double s0 = std::clamp(f.project(origin.position).s_m, 0.0, f.length_m());
  std::string s = "[";
  for (int k = 0; k < 16; ++k) {
    const double sk = s0 + 4.0 * k;
    if (sk > f.length_m() + 1e-9) break;
    const Pose2 p = to_ego_frame(origin, Pose2{f.point_at(sk), 0.0});
    if (k) s.push_back(',');
    append_point_json(s, p.position);
  }
  return s + "]";
}

void append_kinematics_json(std::string& s, const KinematicsReport& k, const Candidate& c) {
  auto field = [&](const char* key_with_prefix, double v) {
    s.append(key_with_prefix);
    append_number(s, v);
  };
  field("{\"min_speed_mps\":", k.min_speed_mps);
  field(",\"max_speed_mps\":", k.max_speed_mps);
  field(",\"max_accel_mps2\":", k.max_accel_mps2);
  field(",\"max_decel_mps2\":", k.max_decel_mps2);
  field(",\"max_abs_jerk_mps3\":", k.max_abs_jerk_mps3);
  field(",\"max_abs_curvature_inv_m\":", k.max_abs_curvature_inv_m);
  field(",\"bounds\":{\"max_accel_mps2\":", c.limits.max_accel_mps2);
  field(",\"max_decel_mps2\":", c.limits.max_decel_mps2);
  field(",\"max_jerk_mps3\":", c.limits.max_jerk_mps3);
  field(",\"max_curvature_inv_m\":", c.curvature_max_inv_m);
  s.append("}}");
}

/// `,"tracking":{...}`: the embedded tracker's error as kinematics.tracking recorded it (its evidence), nothing
/// when the rule did not apply (tracking.enabled = 0).
void append_tracking_json(std::string& s, const rules::CheckReport& rep) {
  for (const auto& r : rep.results) {
    if (r.rule != "kinematics.tracking" || r.evidence.size() != 2) continue;
    s.append(",\"tracking\":{\"max_lateral_error_m\":");
    append_number(s, r.evidence[0].second);
    s.append(",\"max_longitudinal_error_m\":");
    append_number(s, r.evidence[1].second);
    s.push_back('}');
  }
}

/// The rules that make a candidate non-executable (an informative comfort.nuplan failure is not one).
std::vector<std::string> failed_rules(const std::vector<rules::RuleResult>& rs, const rules::Thresholds& t) {
  std::vector<std::string> out;
  for (const auto& r : rs)
    if (rules::blocks_executable(r, r.verdict, t)) out.push_back(r.rule);
  return out;
}

struct Checked {
  Target8 target;
  rules::CheckReport report;
};

}  // namespace

Pose2 to_ego_frame(const Pose2& origin, const Pose2& p) {
  const double c = std::cos(origin.yaw_rad), s = std::sin(origin.yaw_rad);
  const Eigen::Vector2d d = p.position - origin.position;
  return Pose2{Eigen::Vector2d(c * d.x() + s * d.y(), -s * d.x() + c * d.y()), wrap_angle(p.yaw_rad - origin.yaw_rad)};
}

Pose2 to_world_frame(const Pose2& origin, const Pose2& q) {
  const double c = std::cos(origin.yaw_rad), s = std::sin(origin.yaw_rad);
  const Eigen::Vector2d d(c * q.position.x() - s * q.position.y(), s * q.position.x() + c * q.position.y());
  return Pose2{origin.position + d, wrap_angle(q.yaw_rad + origin.yaw_rad)};
}

scene::Trajectory checked_trajectory(const Pose2& ego_pose_t0, double ego_speed_t0,
                                     const std::array<Eigen::Vector2d, 8>& path_ego,
                                     const std::array<double, 8>& yaw_ego, const std::array<double, 8>& speed) {
  scene::Trajectory t;
  t.push_back(0, ego_pose_t0, std::max(0.0, ego_speed_t0));
  for (int k = 0; k < kTargets; ++k)
    t.push_back((k + 1) * kTargetStep_us, to_world_frame(ego_pose_t0, Pose2{path_ego[k], yaw_ego[k]}), speed[k]);
  return t;
}

Generator::Generator(GeneratorOptions options)
    : options_(std::move(options)),
      engine_(rules::builtin_rules(options_.thresholds), options_.thresholds),
      digest_(rules::thresholds_digest(options_.thresholds)) {}

SceneTuples Generator::run(const scene::Scene& sc) const {
  if (sc.ego.history.empty()) throw std::invalid_argument("scene " + sc.id + ": ego has no history");
  SceneTuples out;
  out.scene_id = sc.id;
  const auto& cur = sc.ego.current();
  const Pose2 origin = cur.pose;
  const SceneCues cues = compute_scene_cues(sc, options_.cues);
  const rules::SceneContext geo = rules::SceneContext::build(sc, options_.thresholds);

  auto check = [&](const scene::Trajectory& traj, const rules::CandidateIntent& intent) {
    Checked c;
    c.target = sample_targets(traj, origin);
    const scene::Trajectory checked = checked_trajectory(origin, cur.speed_mps, c.target.path, c.target.yaw, c.target.speed);
    c.report = engine_.check(geo, sc, checked, intent);
    return c;
  };

  // Common context of every tuple of this scene.
  std::string sensors = "[";
  for (std::size_t i = 0; i < sc.sensors.size(); ++i)
    sensors += (i ? "," : "") + std::string("{\"channel\":") + json_string(sc.sensors[i].channel) +
               ",\"t_us\":" + std::to_string(sc.sensors[i].t_us) + ",\"path\":" + json_string(sc.sensors[i].path) + "}";
  sensors += "]";
  const std::string common = ",\"scene_id\":" + json_string(sc.id) + ",\"source\":" + json_string(sc.source) +
                             ",\"t0_us\":" + std::to_string(sc.t0_us) + ",\"sensors\":" + sensors +
                             ",\"ego_history\":" + ego_history_json(sc, origin) +
                             ",\"route_prior\":" + route_prior_json(sc, origin) +
                             ",\"prompt\":" + json_string(planning_prompt(cues));
  const std::string tail = ",\"thresholds_digest\":" + json_string(digest_) + ",\"tool_version\":" +
                           json_string(options_.tool_version) + "}";

  // The conservative fallback, shared by every rejected tuple of the scene: the first option of the search
  // (fallback.hpp) that passes every rule; when none does, the paper's nearest safe stop, marked unsafe.
  const std::vector<Fallback> fb_options = fallback_options(cues, options_.planner);
  std::size_t kept = 0;
  std::optional<Checked> fb_first;
  std::optional<Checked> fb_kept;
  for (std::size_t i = 0; i < fb_options.size(); ++i) {
    Checked c = check(fb_options[i].candidate.trajectory, fb_options[i].candidate.intent);
    const bool ok = c.report.executable;
    if (i == 0) fb_first = c;
    if (ok) {
      kept = i;
      fb_kept = std::move(c);
      break;
    }
  }
  if (!fb_kept) fb_kept = std::move(fb_first);
  const Fallback& fallback = fb_options[kept];
  const Candidate& fb = fallback.candidate;
  const Checked& fb_checked = *fb_kept;
  out.fallback_executable = fb_checked.report.executable;
  out.fallback_option = to_string(fallback.option);
  const std::vector<std::string> fb_failed = failed_rules(fb_checked.report.results, engine_.thresholds());
  for (std::size_t i = 0; i < fb_failed.size(); ++i) out.fallback_failures += (i ? "," : "") + fb_failed[i];
  std::string fallback_block = "{\"executable\":" + std::string(fb_checked.report.executable ? "true" : "false") +
                               ",\"option\":" + json_string(out.fallback_option) + ",\"options_tried\":" +
                               std::to_string(fb_checked.report.executable ? kept + 1 : fb_options.size()) +
                               ",\"failing_rules\":[";
  for (std::size_t i = 0; i < fb_failed.size(); ++i) fallback_block += (i ? "," : "") + json_string(fb_failed[i]);
  fallback_block += "],\"note\":" + json_string(fb.note + "; stops for " + fallback.stop_reason);
  append_tracking_json(fallback_block, fb_checked.report);
  fallback_block += ",\"rules\":" + rules::results_json(fb_checked.report.results) + "}";

  int index = 0;
  auto emit = [&](const InstructionClass& cls, const Candidate& cand, const Checked& c, bool reference,
                  const std::string& activation, bool forced) {
    GeneratedTuple t;
    t.class_id = std::string(cls.id);
    t.reference = reference;
    t.forced = forced;
    t.executable = reference || c.report.executable;
    t.fallback_used = !t.executable;
    t.failed_rules = failed_rules(c.report.results, engine_.thresholds());
    if (t.fallback_used) t.fallback_failed_rules = fb_failed;
    const Target8& tgt = t.fallback_used ? fb_checked.target : c.target;
    // Appended piece by piece into one buffer (no temporaries); the text is the same as concatenating
    // json_string / format_number results.
    std::string j;
    j.reserve(common.size() + tail.size() + (t.fallback_used ? fallback_block.size() : 0) + 8192);
    j += "{\"format\":\"cfgen.tuple\",\"version\":4,\"tuple_id\":";
    append_json_string(j, sc.id + "#" + std::to_string(index) + ":" + t.class_id);
    j += common;
    j += ",\"instruction\":{\"text\":";
    append_json_string(j, cls.text);
    j += ",\"class_id\":";
    append_json_string(j, t.class_id);
    j += ",\"class_no\":";
    j += std::to_string(cls.number);
    j += ",\"group\":";
    append_json_string(j, to_string(cls.group));
    j += ",\"maneuver\":";
    append_json_string(j, to_string(cand.maneuver));
    j += ",\"modulation\":";
    append_json_string(j, to_string(cls.modulation));
    if (cand.side) {
      j += ",\"side\":";
      append_json_string(j, to_string(*cand.side));
    }
    j += "}";
    j += reference ? ",\"origin\":\"reference\"" : ",\"origin\":\"counterfactual\"";
    j += ",\"path\":";
    append_path_json(j, tgt.path);
    j += ",\"speed\":";
    append_numbers_json(j, tgt.speed);
    j += ",\"yaw\":";
    append_numbers_json(j, tgt.yaw);
    j += t.executable ? ",\"executable\":true" : ",\"executable\":false";
    j += t.fallback_used ? ",\"fallback_used\":true" : ",\"fallback_used\":false";
    if (t.fallback_used) j += fb_checked.report.executable ? ",\"fallback_safe\":true" : ",\"fallback_safe\":false";
    j += ",\"activation\":";
    append_json_string(j, activation);
    j += ",\"candidate\":{\"path\":";
    append_path_json(j, c.target.path);
    j += ",\"speed\":";
    append_numbers_json(j, c.target.speed);
    j += ",\"yaw\":";
    append_numbers_json(j, c.target.yaw);
    j += ",\"note\":";
    append_json_string(j, cand.note);
    if (cand.intent.target_lane_id) {
      j += ",\"target_lane_id\":";
      append_json_string(j, *cand.intent.target_lane_id);
    }
    j += ",\"kinematics\":";
    append_kinematics_json(j, measure_kinematics(cand.trajectory), cand);
    append_tracking_json(j, c.report);
    j += "}";
    j += ",\"rules\":";
    rules::append_results_json(j, c.report.results);
    j += ",\"fallback\":";
    j += t.fallback_used ? fallback_block : std::string_view("null");
    if (reference) j += c.report.executable ? ",\"reference_rules_executable\":true" : ",\"reference_rules_executable\":false";
    j += tail;
    t.json = std::move(j);
    out.tuples.push_back(std::move(t));
    ++index;
  };

  // Algorithm 1, line 1: the expert tuple, e* = 1.
  if (options_.include_reference) {
    if (auto ref = reference_trajectory(sc, options_.planner)) {
      const Target8 t8 = sample_targets(*ref, origin);
      ActionTarget at;
      at.path_ego_m.assign(t8.path.begin(), t8.path.end());
      at.speed_mps.assign(t8.speed.begin(), t8.speed.end());
      auto labels = label_action(at);
      if (labels) {
        ReferenceHints hints;
        if (!cues.turns.empty() && cues.turns.front().direction != "uturn")
          hints.route_turn = cues.turns.front().direction == "left" ? Side::kLeft : Side::kRight;
        hints.leader_present = cues.leader.has_value();
        hints.obstacle_ahead = !cues.obstacles.empty();
        hints.stop_line_ahead = cues.stop_line_relevant();
        hints.yield_target = !cues.conflicts.empty();
        hints.was_stopped = cur.speed_mps < ActionLabelOptions{}.stop_speed_threshold_mps;
        const ReferenceClass rc = reference_class(*labels, wrap_angle(t8.yaw[kTargets - 1]), hints);
        Candidate cand;
        cand.class_id = std::string(rc.cls->id);
        cand.side = rc.side;
        cand.maneuver = maneuver_for(*rc.cls, rc.side);
        cand.trajectory = *ref;
        cand.intent.route_lane_id = fb.intent.route_lane_id;
        cand.note = "expert future";
        cand.limits = options_.planner.limits;
        cand.curvature_max_inv_m = options_.planner.curvature_max_inv_m;
        emit(*rc.cls, cand, check(*ref, cand.intent), true, "reference: " + rc.reason, false);
      }
    }
  }

  // Algorithm 1, lines 2-35: activated counterfactual classes, in library order.
  for (const Activation& a : activate(cues)) {
    if (!a.active && !options_.all_classes) continue;
    const InstructionClass& cls = *a.cls;
    if (!options_.classes.empty() && !options_.classes.count(std::string(cls.id))) continue;
    ++out.activated;
    const Candidate cand = build_candidate(cues, cls, options_.planner, a.side);
    emit(cls, cand, check(cand.trajectory, cand.intent), false, a.active ? a.reason : "forced: " + a.reason,
         !a.active);
  }
  return out;
}

void GenerateSummary::add(const SceneTuples& s) {
  ++scenes_read;
  if (!s.fallback_executable) ++fallback_failed_scenes;
  if (!s.fallback_option.empty()) ++fallback_options_kept[s.fallback_option];
  for (const auto& t : s.tuples) {
    ++tuples;
    if (t.reference) {
      ++reference_tuples;
      if (!t.failed_rules.empty()) ++experts_flagged;
      for (const auto& r : t.failed_rules) ++expert_rule_failures[r];
    }
    if (t.fallback_used) {
      ++rejected_tuples;
      if (!t.fallback_failed_rules.empty()) ++unsafe_fallback_tuples;
      for (const auto& r : t.fallback_failed_rules) ++unsafe_fallback_rules[r];
    }
    if (t.forced) ++forced_tuples;
    if (t.executable) ++executable;
    ++per_class[t.class_id];
    if (t.executable) ++per_class_exec[t.class_id];
    if (!t.reference)
      for (const auto& r : t.failed_rules) ++rule_failures[r];
  }
}

std::string GenerateSummary::to_json() const {
  auto map_json = [](const std::map<std::string, std::int64_t>& m) {
    std::string s = "{";
    bool first = true;
    for (const auto& [k, v] : m) {
      s += (first ? "" : ",") + json_string(k) + ":" + std::to_string(v);
      first = false;
    }
    return s + "}";
  };
  return "{\"scenes_read\":" + std::to_string(scenes_read) + ",\"scenes_skipped\":" + std::to_string(scenes_skipped) +
         ",\"scenes_other_shards\":" + std::to_string(scenes_other_shards) +
         ",\"skipped_by_reason\":" + map_json(skipped_by_reason) + ",\"tuples\":" + std::to_string(tuples) +
         ",\"reference_tuples\":" + std::to_string(reference_tuples) +
         ",\"forced_tuples\":" + std::to_string(forced_tuples) + ",\"executable\":" + std::to_string(executable) +
         ",\"executable_ratio\":" + format_number(executable_ratio()) +
         ",\"fallback_failed_scenes\":" + std::to_string(fallback_failed_scenes) +
         ",\"experts_flagged\":" + std::to_string(experts_flagged) +
         ",\"expert_rule_failures\":" + map_json(expert_rule_failures) +
         ",\"rejected_tuples\":" + std::to_string(rejected_tuples) +
         ",\"unsafe_fallback_tuples\":" + std::to_string(unsafe_fallback_tuples) +
         ",\"unsafe_fallback_rules\":" + map_json(unsafe_fallback_rules) +
         ",\"fallback_options_kept\":" + map_json(fallback_options_kept) +
         ",\"per_class\":" + map_json(per_class) + ",\"per_class_executable\":" + map_json(per_class_exec) +
         ",\"rule_failures\":" + map_json(rule_failures) + "}";
}

}  // namespace cf::core
