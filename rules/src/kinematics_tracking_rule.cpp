// kinematics.tracking (cfgen's addition for the paper's "trajectory feasibility" check, Figure 2, after NAVSIM's
// PDM scorer, which scores a proposal only as tracked by nuPlan's LQR controller on a kinematic bicycle): the
// embedded tracker (libcf/track) follows the candidate's samples within tracking.max_lateral_error_m and
// tracking.max_longitudinal_error_m. Reads tracking.* and kinematics.min_step_m through tracker_config.
// Measured: the larger of max |lateral error| / its limit and max |longitudinal error| / its limit (ratio, fails
// above 1), ids[0] names that quantity; evidence (0, max |lateral|), (1, max |longitudinal|) so that rederive
// re-thresholds exactly; first violation = the first sample beyond a limit. Informative (a warning, the candidate
// stays executable) unless tracking.blocking = 1, which `--track` sets. Not applicable with fewer than two
// valid samples in [0, horizon], without a sample at t0 (the detail names the tracker's diagnostic), or with
// tracking.enabled = 0 (outside check_tracked). Under RuleEngine::check_tracked it reports the
// tracking of the requested trajectory (CheckContext::tracking), not of the tracked motion it is given.

#include <cmath>
#include <optional>

#include "cf/rules/engine.hpp"
#include "cf/rules/registry.hpp"
#include "cf/rules/serialize.hpp"
#include "rule_util.hpp"

namespace cf::rules {
namespace detail {

const char* tracking_quantity_name(std::size_t q) {
  static constexpr const char* kNames[kTrackingQuantities] = {"lateral_error_m", "longitudinal_error_m"};
  return q < kTrackingQuantities ? kNames[q] : "unknown";
}

double tracking_limit(std::size_t q, const Thresholds& t) {
  switch (q) {
    case 0: return t.tracking.max_lateral_error_m;
    case 1: return t.tracking.max_longitudinal_error_m;
    default: return kInf;
  }
}

RatioDecision tracking_decide(const std::vector<std::pair<double, double>>& evidence, const Thresholds& t) {
  RatioDecision d = largest_ratio(evidence, t, tracking_limit);
  // Informative unless tracking.blocking (set by --track): beyond a bound it warns, and only a blocking rule fails.
  if (d.quantity >= 0)
    d.verdict = d.ratio > 1.0 ? (t.tracking.blocking ? Verdict::kFail : Verdict::kWarn) : Verdict::kPass;
  return d;
}

}  // namespace detail

namespace {

std::size_t samples_in_horizon(const cf::scene::Trajectory& tr, std::int64_t horizon_us) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < tr.size(); ++i) n += tr.is_valid(i) && tr.t_us[i] >= 0 && tr.t_us[i] <= horizon_us;
  return n;
}

class KinematicsTrackingRule final : public Rule {
 public:
  std::string_view name() const override { return detail::kTracking; }

  RuleResult check(const CheckContext& ctx) const override {
    RuleResult r = detail::make_result(name(), 1.0, "ratio");
    const Thresholds& t = ctx.thresholds;
    if (t.tracking.enabled == 0 && ctx.tracking == nullptr) {
      r.detail = "tracking disabled (tracking.enabled = 0)";
      return r;
    }
    const cf::track::TrackResult* tracking = ctx.tracking;
    std::optional<cf::track::TrackResult> own;
    if (tracking == nullptr) {
      if (samples_in_horizon(ctx.trajectory, t.rollout.horizon_us) < 2) {
        r.detail = "fewer than two samples from t0 to the horizon";
        return r;
      }
      auto res = cf::track::track(ctx.trajectory, tracker_config(t));
      if (!res) {  // e.g. no sample at t0: nothing to start the car from (--track refuses it as input)
        const auto& d = res.diagnostics().front();
        r.detail = "cannot track: trajectory " + d.field + ": " + d.message;
        return r;
      }
      own = std::move(res).value();
      tracking = &*own;
    }
    const double max[detail::kTrackingQuantities] = {tracking->max_lateral_error_m,
                                                     tracking->max_longitudinal_error_m};
    for (std::size_t q = 0; q < detail::kTrackingQuantities; ++q) r.evidence.emplace_back(static_cast<double>(q), max[q]);
    const auto dec = detail::tracking_decide(r.evidence, t);
    r.verdict = dec.verdict;
    r.measured = dec.ratio;
    const auto q = static_cast<std::size_t>(dec.quantity);
    r.ids.emplace_back(detail::tracking_quantity_name(q));
    r.detail = std::string(detail::tracking_quantity_name(q)) + " " + format_number(max[q]) +
               (r.verdict == Verdict::kPass ? " within " : " above ") + format_number(detail::tracking_limit(q, t)) +
               (t.tracking.blocking ? "" : " (informative)");
    if (r.verdict != Verdict::kPass) {
      for (const auto& e : tracking->errors) {
        if (std::abs(e.lateral_m) > t.tracking.max_lateral_error_m ||
            std::abs(e.longitudinal_m) > t.tracking.max_longitudinal_error_m) {
          r.first_violation_us = e.t_us;
          break;
        }
      }
    }
    return r;
  }
};

}  // namespace

std::shared_ptr<const Rule> make_kinematics_tracking_rule(const TrackingConfig&) {
  return std::make_shared<KinematicsTrackingRule>();
}

}  // namespace cf::rules
