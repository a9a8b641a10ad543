// kinematics.feasibility (cfgen's addition for the paper's "trajectory feasibility" check, Figure 2; the
// paper gives no numbers): the candidate's samples from t0 to the horizon are drivable by a passenger car.
//
// Execution model: between consecutive samples the car moves as the rollout moves it (poses linear, yaw along
// the shortest arc, speed linear: geometry/rollout.hpp), i.e. the motion the other rules check. Per interval
// of duration dt, chord d (length ds), heading change dpsi and mean heading psi_m, mean signed speed v_m:
//   accel / decel        (v1 - v0) / dt, its positive and negative parts
//   lateral acceleration (ds / dt) * |dpsi| / dt             (path speed times yaw rate)
//   curvature            |dpsi| / max(ds, min_step_m)        (against tan(max_steer) / wheelbase)
//   sideslip             |angle(d) - psi_m| (pi removed when the step goes backwards), steps >= min_step_m
//   speed mismatch       |+-ds / dt - v_m|                   (sign: direction of motion)
//   reverse              distance of backward steps (>= min_step_m, or v_m < 0), only if reversing is not
//                        part of the intent
// Yaw-rate consistency between headings and path follows from the sideslip bound at both interval ends.
// Measured: the largest ratio value / limit over the quantities (dimensionless, fails above 1); ids[0] names
// that quantity; evidence holds (quantity index, its maximum) for every quantity so rederive re-thresholds
// exactly. Not applicable with fewer than two valid samples in [0, horizon].

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "cf/rules/registry.hpp"
#include "cf/rules/serialize.hpp"
#include "rule_util.hpp"

namespace cf::rules {
namespace detail {

const char* kinematics_quantity_name(std::size_t q) {
  static constexpr const char* kNames[kKinematicsQuantities] = {
      "accel_mps2", "decel_mps2", "lateral_accel_mps2", "curvature_1pm", "sideslip_rad", "speed_mismatch_mps",
      "reverse_m"};
  return q < kKinematicsQuantities ? kNames[q] : "unknown";
}

double kinematics_limit(std::size_t q, const Thresholds& t) {
  const auto& k = t.kinematics;
  switch (q) {
    case 0: return k.max_accel_mps2;
    case 1: return k.max_decel_mps2;
    case 2: return k.max_lateral_accel_mps2;
    case 3: return std::tan(k.max_steer_rad) / k.wheelbase_m;
    case 4: return k.max_sideslip_rad;
    case 5: return k.max_speed_mismatch_mps;
    case 6: return k.max_reverse_m;
    default: return kInf;
  }
}

RatioDecision kinematics_decide(const std::vector<std::pair<double, double>>& evidence, const Thresholds& t) {
  RatioDecision d = largest_ratio(evidence, t, kinematics_limit);
  if (d.quantity >= 0) d.verdict = d.ratio > 1.0 ? Verdict::kFail : Verdict::kPass;
  return d;
}

KinematicsMeasure measure_kinematics(const cf::scene::Trajectory& tr, std::int64_t horizon_us, bool reverse_allowed,
                                     const Thresholds& t) {
  KinematicsMeasure m;
  const double min_step = t.kinematics.min_step_m;
  double reverse_m = 0.0;
  std::size_t prev = tr.size();
  auto note = [&](std::size_t q, double value, std::int64_t t_us) {
    if (value > m.max[q]) m.max[q] = value;
    if (!m.first_violation_us && value > kinematics_limit(q, t)) m.first_violation_us = t_us;
  };
  for (std::size_t i = 0; i < tr.size(); ++i) {
    if (!tr.is_valid(i) || tr.t_us[i] < 0 || tr.t_us[i] > horizon_us) continue;
    const auto& p1 = tr.pose[i];
    if (!std::isfinite(p1.position.x()) || !std::isfinite(p1.position.y()) || !std::isfinite(p1.yaw_rad) ||
        !std::isfinite(tr.speed_mps[i]))
      throw std::invalid_argument("non-finite trajectory sample at t_us " + std::to_string(tr.t_us[i]));
    ++m.samples;
    if (prev == tr.size()) {
      prev = i;
      continue;
    }
    const auto& p0 = tr.pose[prev];
    const double dt = static_cast<double>(tr.t_us[i] - tr.t_us[prev]) * 1e-6;
    if (!(dt > 0.0)) throw std::invalid_argument("trajectory times do not increase at t_us " + std::to_string(tr.t_us[i]));
    const double v0 = tr.speed_mps[prev], v1 = tr.speed_mps[i], vm = 0.5 * (v0 + v1);
    const Eigen::Vector2d d = p1.position - p0.position;
    const double ds = d.norm();
    const double dpsi = cf::wrap_angle(p1.yaw_rad - p0.yaw_rad);
    const double psi_m = p0.yaw_rad + 0.5 * dpsi;
    const double a = (v1 - v0) / dt;
    note(0, a, tr.t_us[i]);
    note(1, -a, tr.t_us[i]);
    note(2, ds / dt * std::abs(dpsi) / dt, tr.t_us[i]);
    note(3, std::abs(dpsi) / std::max(ds, min_step), tr.t_us[i]);
    bool backward = vm < 0.0;
    if (ds >= min_step) {
      double slip = cf::wrap_angle(std::atan2(d.y(), d.x()) - psi_m);
      backward = std::abs(slip) > std::numbers::pi / 2.0;
      if (backward) slip = cf::wrap_angle(slip - std::numbers::pi);
      note(4, std::abs(slip), tr.t_us[i]);
    }
    note(5, std::abs((backward ? -ds : ds) / dt - vm), tr.t_us[i]);
    if (backward && !reverse_allowed) {
      reverse_m += ds;
      note(6, reverse_m, tr.t_us[i]);
    }
    prev = i;
  }
  return m;
}

}  // namespace detail

namespace {

class KinematicsFeasibilityRule final : public Rule {
 public:
  std::string_view name() const override { return detail::kKinematicsFeasibility; }

  RuleResult check(const CheckContext& ctx) const override {
    RuleResult r = detail::make_result(name(), 1.0, "ratio");
    const auto m = detail::measure_kinematics(ctx.trajectory, ctx.thresholds.rollout.horizon_us,
                                              ctx.intent.reverse_allowed, ctx.thresholds);
    if (m.samples < 2) {
      r.detail = "fewer than two samples from t0 to the horizon";
      return r;
    }
    for (std::size_t q = 0; q < detail::kKinematicsQuantities; ++q)
      r.evidence.emplace_back(static_cast<double>(q), m.max[q]);
    const auto dec = detail::kinematics_decide(r.evidence, ctx.thresholds);
    r.verdict = dec.verdict;
    r.measured = dec.ratio;
    const auto q = static_cast<std::size_t>(dec.quantity);
    r.ids.emplace_back(detail::kinematics_quantity_name(q));
    r.detail = std::string(detail::kinematics_quantity_name(q)) + " " + format_number(m.max[q]) +
               (r.verdict == Verdict::kFail ? " above " : " within ") +
               format_number(detail::kinematics_limit(q, ctx.thresholds));
    if (r.verdict == Verdict::kFail) r.first_violation_us = m.first_violation_us;
    return r;
  }
};

}  // namespace

std::shared_ptr<const Rule> make_kinematics_feasibility_rule(const KinematicsConfig&) {
  return std::make_shared<KinematicsFeasibilityRule>();
}

}  // namespace cf::rules
