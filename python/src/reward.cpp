// The RFT reward of eq. 20; the definitions are in reward.hpp and docs/python.md.
#include "reward.hpp"

#include <algorithm>
#include <cmath>

#include "cf/core/generate.hpp"
#include "cf/base/pose.hpp"
#include "cf/geometry/frenet.hpp"
#include "parallel.hpp"

namespace cf::python {
namespace {

constexpr double kStep_s = 0.5;                  // paper: targets every 0.5 s
constexpr double kHorizon_s = kStep_s * kTargets;  // 4.0 s

bool starts_with_any(const std::string& name, const std::vector<std::string>& prefixes) {
  for (const auto& p : prefixes)
    if (name.compare(0, p.size(), p) == 0) return true;
  return false;
}

/// r_progress: route progress of the terminal point over the reference distance, clamped to [0, 1].
double progress_term(const scene::Scene& scene, const rules::SceneContext& geo, const Candidate8& c,
                     const RewardWeights& w) {
  const auto& cur = scene.ego.current();
  double ds = c.path[kTargets - 1].x();
  if (const auto* route = geo.route_frame()) {
    const Pose2 end = core::to_world_frame(cur.pose, Pose2{c.path[kTargets - 1], c.yaw[kTargets - 1]});
    ds = route->project(end.position).s_m - route->project(cur.pose.position).s_m;
  }
  const double ref = kHorizon_s * std::max(std::max(0.0, cur.speed_mps), w.progress_min_speed_mps);
  return ref > 0.0 ? std::clamp(ds / ref, 0.0, 1.0) : 0.0;
}

/// r_comfort: the share of the four comfort bounds the decoded motion meets.
double comfort_term(double v0, const Candidate8& c, const RewardWeights& w) {
  double max_acc = 0.0, max_dec = 0.0, max_jerk = 0.0, max_lat = 0.0;
  double u_prev = std::max(0.0, v0), yaw_prev = 0.0, a_prev = 0.0;
  for (int k = 0; k < kTargets; ++k) {
    const double a = (c.speed[k] - u_prev) / kStep_s;
    max_acc = std::max(max_acc, a);
    max_dec = std::max(max_dec, -a);
    if (k > 0) max_jerk = std::max(max_jerk, std::abs(a - a_prev) / kStep_s);
    max_lat = std::max(max_lat, std::abs(c.speed[k] * wrap_angle(c.yaw[k] - yaw_prev) / kStep_s));
    u_prev = c.speed[k];
    yaw_prev = c.yaw[k];
    a_prev = a;
  }
  const int met = (max_acc <= w.max_accel_mps2) + (max_dec <= w.max_decel_mps2) + (max_jerk <= w.max_abs_jerk_mps3) +
                  (max_lat <= w.max_lateral_accel_mps2);
  return met / 4.0;
}

/// r_collision and r_rules: shares of the applicable rules of each group that pass (an internal error fails).
std::pair<double, double> rule_terms(const rules::CheckReport& rep, const RewardWeights& w) {
  int coll_n = 0, coll_ok = 0, other_n = 0, other_ok = 0;
  for (const auto& r : rep.results) {
    if (r.verdict == rules::Verdict::kNotApplicable && !r.internal_error) continue;
    const bool ok = r.verdict == rules::Verdict::kPass && !r.internal_error;
    if (starts_with_any(r.rule, w.collision_prefixes)) {
      ++coll_n;
      coll_ok += ok;
    } else {
      ++other_n;
      other_ok += ok;
    }
  }
  return {coll_n ? static_cast<double>(coll_ok) / coll_n : 1.0, other_n ? static_cast<double>(other_ok) / other_n : 1.0};
}

bool usable_route_prior(const std::vector<Eigen::Vector2d>& prior) {
  for (std::size_t i = 1; i < prior.size(); ++i)
    if (prior[i] != prior[0]) return true;
  return false;
}

/// Instruction-side IAC labels of a sampled text in this scene (see reward.hpp).
core::IacLabels instruction_labels(const core::NormalizeResult& n, const ClassLabels& labels) {
  if (!n.is_matched()) return core::IacLabels{core::ManeuverLabel::kRouteFollowing, core::SpeedLabel::kStoppingWaiting, false};
  bool e_star = n.cls->is_executable_class();
  std::optional<core::Side> side = n.side_hint;
  if (auto it = labels.by_class.find(n.cls->id); it != labels.by_class.end()) {
    e_star = it->second.executable;
    if (!side) side = it->second.side;
  }
  return core::instruction_side_labels(*n.cls, e_star, side);
}

struct AlignTerms {
  bool maneuver = false, speed = false, exec = false;
};

AlignTerms align_terms(const core::IacLabels& inst, const Candidate8& c, double score, const ClassLabels& labels,
                       const RewardWeights& w) {
  core::ActionTarget at;
  at.path_ego_m.assign(c.path.begin(), c.path.end());
  at.speed_mps.assign(c.speed.begin(), c.speed.end());
  at.executability = score;
  const bool use_route = w.lateral_from_route && labels.route_prior.size() >= 2 && usable_route_prior(labels.route_prior);
  auto act = core::label_action(at, w.labels, use_route ? &labels.route_prior : nullptr);
  if (!act) throw DiagnosticsError(act.diagnostics());
  const core::IacLabels a = core::to_iac_labels(*act);
  return AlignTerms{a.maneuver == inst.maneuver, a.speed == inst.speed, a.executable == inst.executable};
}

void check_scores(const double* scores, std::size_t n) {
  std::vector<Diagnostic> ds;
  for (std::size_t i = 0; i < n && ds.size() < 20; ++i)
    if (!(scores[i] >= 0.0 && scores[i] <= 1.0))
      ds.push_back(argument_diagnostic("exec_scores[" + std::to_string(i) + "]", "must be a number in [0, 1]"));
  if (!ds.empty()) throw DiagnosticsError(std::move(ds));
}

}  // namespace

void validate_weights(const RewardWeights& w) {
  std::vector<Diagnostic> ds;
  auto nonneg = [&](const char* name, double v) {
    if (!(std::isfinite(v) && v >= 0.0)) ds.push_back(argument_diagnostic(std::string("weights.") + name, "must be a finite number >= 0"));
  };
  nonneg("w_progress", w.w_progress);
  nonneg("w_collision", w.w_collision);
  nonneg("w_comfort", w.w_comfort);
  nonneg("w_rules", w.w_rules);
  nonneg("eta_align", w.eta_align);
  nonneg("eta_fmt", w.eta_fmt);
  nonneg("eta_unsafe", w.eta_unsafe);
  nonneg("fmt_exact", w.fmt_exact);
  nonneg("fmt_normalized", w.fmt_normalized);
  nonneg("progress_min_speed_mps", w.progress_min_speed_mps);
  nonneg("max_accel_mps2", w.max_accel_mps2);
  nonneg("max_decel_mps2", w.max_decel_mps2);
  nonneg("max_abs_jerk_mps3", w.max_abs_jerk_mps3);
  nonneg("max_lateral_accel_mps2", w.max_lateral_accel_mps2);
  nonneg("delta_y", w.labels.lateral_change_threshold_m);
  nonneg("delta_u", w.labels.speed_change_threshold_mps);
  nonneg("v_stop", w.labels.stop_speed_threshold_mps);
  if (!(w.labels.executability_threshold >= 0.0 && w.labels.executability_threshold <= 1.0))
    ds.push_back(argument_diagnostic("weights.gamma", "must be a number in [0, 1]"));
  if (!(w.progress_min_speed_mps > 0.0))
    ds.push_back(argument_diagnostic("weights.progress_min_speed_mps", "must be > 0 (the progress reference distance)"));
  if (!ds.empty()) throw DiagnosticsError(std::move(ds));
}

void compute_reward(const scene::Scene& scene, const CheckSetup& setup, const ClassLabels& labels,
                    const std::vector<std::string>& texts, const CandidateBatch& motions, const double* scores,
                    const RewardWeights& w, const RewardOutputs& out, unsigned jobs) {
  if (texts.size() != motions.n) throw std::invalid_argument("cfgen.reward: texts and motions differ in length");
  validate_weights(w);
  check_scores(scores, motions.n);
  out.class_id->assign(motions.n, std::string());
  const double v0 = scene.ego.current().speed_mps;
  parallel_for(motions.n, jobs, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const Candidate8 c = candidate_at(motions, i);
      const rules::CheckReport rep = check_candidate(scene, setup, c, intent_at(motions, i));
      const core::NormalizeResult n = core::normalize_instruction(texts[i]);
      const auto [collision, rules_ok] = rule_terms(rep, w);
      const double progress = progress_term(scene, *setup.geo, c, w);
      const double comfort = comfort_term(v0, c, w);
      const AlignTerms al = align_terms(instruction_labels(n, labels), c, scores[i], labels, w);
      const bool accepted = n.is_matched() && scores[i] >= w.labels.executability_threshold;
      const double drive = w.w_progress * progress + w.w_collision * collision + w.w_comfort * comfort + w.w_rules * rules_ok;
      const double align = (al.maneuver + al.speed + al.exec) / 3.0;
      const double fmt = n.status == core::NormalizeStatus::kExact        ? w.fmt_exact
                         : n.status == core::NormalizeStatus::kNormalized ? w.fmt_normalized
                                                                          : 0.0;
      const double unsafe = accepted && !rep.executable ? 1.0 : 0.0;
      out.total[i] = drive + w.eta_align * align + w.eta_fmt * fmt - w.eta_unsafe * unsafe;
      out.drive[i] = drive;
      out.align[i] = align;
      out.fmt[i] = fmt;
      out.unsafe[i] = unsafe;
      out.progress[i] = progress;
      out.collision[i] = collision;
      out.comfort[i] = comfort;
      out.rules[i] = rules_ok;
      out.accepted[i] = accepted;
      out.rules_executable[i] = rep.executable;
      out.maneuver_agree[i] = al.maneuver;
      out.speed_agree[i] = al.speed;
      out.exec_agree[i] = al.exec;
      out.status[i] = static_cast<std::int8_t>(n.status);
      if (n.cls) (*out.class_id)[i] = std::string(n.cls->id);
    }
  });
}

}  // namespace cf::python
