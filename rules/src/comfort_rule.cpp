// comfort.nuplan: nuPlan's / NAVSIM's ego comfort metrics (nuplan-devkit ego_is_comfortable; NAVSIM PDM scorer
// pdm_comfort_metrics.py) with their fixed bounds: longitudinal acceleration in [-4.05, 2.40] m/s^2,
// |lateral acceleration| <= 4.89 m/s^2, |jerk| <= 8.37 m/s^3, |longitudinal jerk| <= 4.13 m/s^3,
// |yaw rate| <= 0.95 rad/s, |yaw acceleration| <= 1.93 rad/s^2. Informative: its failure does not make a
// candidate non-executable unless thresholds.comfort.blocking = 1 (engine.hpp blocks_executable).
//
// Derivatives are finite differences of the valid samples in [0, horizon] as given (no filter; nuPlan smooths
// 0.1 s states with a Savitzky-Golay filter first, so values on noisy dense logs come out larger here): per
// interval the longitudinal acceleration dv/dt, yaw rate dpsi/dt and lateral acceleration (chord / dt) * yaw
// rate; between consecutive intervals the longitudinal and lateral jerk, |jerk| = their Euclidean norm, and the
// yaw acceleration. Measured: the largest value / bound (fails above 1), ids[0] names the quantity, evidence
// holds (quantity index, maximum) for rederive. Not applicable with fewer than two samples.

#include <cmath>

#include "cf/rules/registry.hpp"
#include "cf/rules/serialize.hpp"
#include "rule_util.hpp"

namespace cf::rules {
namespace detail {

const char* comfort_quantity_name(std::size_t q) {
  static constexpr const char* kNames[kComfortQuantities] = {
      "lon_accel_mps2", "lon_decel_mps2", "lat_accel_mps2", "jerk_mps3", "lon_jerk_mps3", "yaw_rate_radps",
      "yaw_accel_radps2"};
  return q < kComfortQuantities ? kNames[q] : "unknown";
}

double comfort_limit(std::size_t q, const Thresholds& t) {
  const auto& c = t.comfort;
  switch (q) {
    case 0: return c.max_lon_accel_mps2;
    case 1: return c.max_lon_decel_mps2;
    case 2: return c.max_lat_accel_mps2;
    case 3: return c.max_jerk_mps3;
    case 4: return c.max_lon_jerk_mps3;
    case 5: return c.max_yaw_rate_radps;
    case 6: return c.max_yaw_accel_radps2;
    default: return kInf;
  }
}

RatioDecision comfort_decide(const std::vector<std::pair<double, double>>& evidence, const Thresholds& t) {
  RatioDecision d = largest_ratio(evidence, t, comfort_limit);
  // Informative unless comfort.blocking: beyond the bound it warns, and only a blocking comfort rule fails.
  if (d.quantity >= 0) d.verdict = d.ratio > 1.0 ? (t.comfort.blocking ? Verdict::kFail : Verdict::kWarn) : Verdict::kPass;
  return d;
}

ComfortMeasure measure_comfort(const cf::scene::Trajectory& tr, std::int64_t horizon_us) {
  ComfortMeasure m;
  std::size_t prev = tr.size();
  bool have_interval = false;
  double a_prev = 0, lat_prev = 0, w_prev = 0, dt_prev = 0;
  auto note = [&](std::size_t q, double v) { m.max[q] = std::max(m.max[q], v); };
  for (std::size_t i = 0; i < tr.size(); ++i) {
    if (!tr.is_valid(i) || tr.t_us[i] < 0 || tr.t_us[i] > horizon_us) continue;
    ++m.samples;
    if (prev == tr.size()) {
      prev = i;
      continue;
    }
    const double dt = static_cast<double>(tr.t_us[i] - tr.t_us[prev]) * 1e-6;
    if (!(dt > 0.0)) throw std::invalid_argument("trajectory times do not increase at t_us " + std::to_string(tr.t_us[i]));
    const double a = (tr.speed_mps[i] - tr.speed_mps[prev]) / dt;
    const double w = cf::wrap_angle(tr.pose[i].yaw_rad - tr.pose[prev].yaw_rad) / dt;
    const double lat = (tr.pose[i].position - tr.pose[prev].position).norm() / dt * w;
    note(0, a);
    note(1, -a);
    note(2, std::abs(lat));
    note(5, std::abs(w));
    if (have_interval) {
      const double h = 0.5 * (dt + dt_prev);
      const double jl = (a - a_prev) / h, jt = (lat - lat_prev) / h;
      note(3, std::hypot(jl, jt));
      note(4, std::abs(jl));
      note(6, std::abs(w - w_prev) / h);
    }
    have_interval = true;
    a_prev = a;
    lat_prev = lat;
    w_prev = w;
    dt_prev = dt;
    prev = i;
  }
  return m;
}

}  // namespace detail

namespace {

class ComfortRule final : public Rule {
 public:
  std::string_view name() const override { return detail::kComfort; }

  RuleResult check(const CheckContext& ctx) const override {
    RuleResult r = detail::make_result(name(), 1.0, "ratio");
    const auto m = detail::measure_comfort(ctx.trajectory, ctx.thresholds.rollout.horizon_us);
    if (m.samples < 2) {
      r.detail = "fewer than two samples from t0 to the horizon";
      return r;
    }
    for (std::size_t q = 0; q < detail::kComfortQuantities; ++q) r.evidence.emplace_back(static_cast<double>(q), m.max[q]);
    const auto dec = detail::comfort_decide(r.evidence, ctx.thresholds);
    r.verdict = dec.verdict;
    r.measured = dec.ratio;
    const auto q = static_cast<std::size_t>(dec.quantity);
    r.ids.emplace_back(detail::comfort_quantity_name(q));
    r.detail = std::string(detail::comfort_quantity_name(q)) + " " + format_number(m.max[q]) +
               (r.verdict == Verdict::kFail || r.verdict == Verdict::kWarn ? " above " : " within ") + format_number(detail::comfort_limit(q, ctx.thresholds)) +
               (ctx.thresholds.comfort.blocking ? "" : " (informative)");
    return r;
  }
};

}  // namespace

std::shared_ptr<const Rule> make_comfort_rule(const ComfortConfig&) { return std::make_shared<ComfortRule>(); }

}  // namespace cf::rules
