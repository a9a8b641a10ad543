// Batch checks; see batch_check.hpp.
#include "batch_check.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>

#include "cf/core/eval.hpp"
#include "cf/core/generate.hpp"
#include "parallel.hpp"

namespace cf::python {

unsigned resolve_jobs(int jobs) {
  if (jobs > 0) return static_cast<unsigned>(jobs);
  return std::max(1u, std::thread::hardware_concurrency());
}

std::int8_t verdict_code(const rules::RuleResult& r) {
  if (r.internal_error) return kCodeError;
  switch (r.verdict) {
    case rules::Verdict::kPass: return kCodePass;
    case rules::Verdict::kFail: return kCodeFail;
    case rules::Verdict::kNotApplicable: return kCodeNotApplicable;
    case rules::Verdict::kWarn: return kCodeWarn;
  }
  return kCodeError;
}

Candidate8 candidate_at(const CandidateBatch& b, std::size_t i) {
  Candidate8 c;
  const double* p = b.paths + i * 2 * kTargets;
  const double* s = b.speeds + i * kTargets;
  for (int k = 0; k < kTargets; ++k) {
    c.path[k] = Eigen::Vector2d(p[2 * k], p[2 * k + 1]);
    c.speed[k] = s[k];
  }
  if (b.yaws) {
    const double* y = b.yaws + i * kTargets;
    for (int k = 0; k < kTargets; ++k) c.yaw[k] = y[k];
  } else {
    c.yaw = core::path_tangent_yaw(c.path);
  }
  return c;
}

const rules::CandidateIntent& intent_at(const CandidateBatch& b, std::size_t i) {
  static const rules::CandidateIntent none;
  if (b.intents.empty()) return none;
  return b.intents.size() == 1 ? b.intents.front() : b.intents.at(i);
}

void validate_batch(const CandidateBatch& b, const scene::Scene& scene) {
  constexpr std::size_t kMaxReported = 20;
  std::vector<Diagnostic> ds;
  auto scan = [&](const double* v, std::size_t per, const char* name, bool pairs) {
    if (!v) return;
    for (std::size_t j = 0; j < b.n * per && ds.size() < kMaxReported; ++j) {
      if (std::isfinite(v[j])) continue;
      const std::size_t i = j / per, k = (j % per) / (pairs ? 2 : 1);
      std::string f = std::string(name) + "[" + std::to_string(i) + "][" + std::to_string(k) + "]";
      if (pairs) f += "[" + std::to_string(j % 2) + "]";
      ds.push_back(argument_diagnostic(f, "not a finite number"));
    }
  };
  scan(b.paths, 2 * kTargets, "paths", true);
  scan(b.speeds, kTargets, "speeds", false);
  scan(b.yaws, kTargets, "yaws", false);
  for (std::size_t i = 0; i < b.intents.size() && ds.size() < kMaxReported; ++i) {
    const auto& lane = b.intents[i].target_lane_id;
    if (lane && scene.map.find_lane(*lane) == nullptr)
      ds.push_back(argument_diagnostic(b.intents.size() == 1 ? "target_lane" : "target_lane[" + std::to_string(i) + "]",
                                       "no lane '" + *lane + "' in scene " + scene.id));
  }
  if (!ds.empty()) throw DiagnosticsError(std::move(ds));
}

scene::Trajectory checked_trajectory(const scene::Scene& scene, const Candidate8& c) {
  const auto& cur = scene.ego.current();
  return core::checked_trajectory(cur.pose, cur.speed_mps, c.path, c.yaw, c.speed);
}

rules::CheckReport check_candidate(const scene::Scene& scene, const CheckSetup& setup, const Candidate8& c,
                                   const rules::CandidateIntent& intent) {
  return setup.engine->check(*setup.geo, scene, checked_trajectory(scene, c), intent);
}

std::shared_ptr<const ThresholdSet> tracking_thresholds(const std::shared_ptr<const ThresholdSet>& t) {
  if (t->values.tracking.blocking == 1) return t;
  rules::Thresholds v = t->values;
  v.tracking.blocking = 1;
  return make_thresholds(std::move(v), t->file);
}

namespace {

/// The check of candidate i, tracked when the outputs ask for the tracking errors.
rules::CheckReport check_one(const scene::Scene& scene, const CheckSetup& setup, const CandidateBatch& b,
                             const BatchOutputs& out, std::size_t i) {
  const Candidate8 c = candidate_at(b, i);
  if (!out.tracking_lateral_error_m) return check_candidate(scene, setup, c, intent_at(b, i));
  auto tc = setup.engine->check_tracked(*setup.geo, scene, checked_trajectory(scene, c), intent_at(b, i));
  // The checked trajectory starts at t0 with 9 finite samples (validate_batch): the tracker accepts it.
  if (!tc) throw std::logic_error("cfgen: cannot track candidate " + std::to_string(i) + ": " +
                                  tc.diagnostics().front().message);
  out.tracking_lateral_error_m[i] = tc->tracking.max_lateral_error_m;
  out.tracking_longitudinal_error_m[i] = tc->tracking.max_longitudinal_error_m;
  return std::move(tc->report);
}

}  // namespace

void check_batch(const scene::Scene& scene, const CheckSetup& setup, const CandidateBatch& b,
                 const BatchOutputs& out, unsigned jobs, bool track) {
  if (track != (out.tracking_lateral_error_m != nullptr && out.tracking_longitudinal_error_m != nullptr))
    throw std::logic_error("cfgen: check_batch(track) needs both tracking outputs, and only then");
  const std::size_t R = setup.rule_names.size();
  parallel_for(b.n, jobs, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const rules::CheckReport rep = check_one(scene, setup, b, out, i);
      if (rep.results.size() != R) throw std::logic_error("cfgen: the engine returned an unexpected number of rules");
      out.executable[i] = rep.executable ? 1 : 0;
      for (std::size_t r = 0; r < R; ++r) {
        const auto& res = rep.results[r];
        const std::size_t j = i * R + r;
        out.verdict[j] = verdict_code(res);
        out.measured[j] = res.measured;
        out.threshold[j] = res.threshold;
        out.first_violation_s[j] = res.first_violation_us ? scene::us_to_seconds(*res.first_violation_us)
                                                          : std::numeric_limits<double>::quiet_NaN();
      }
    }
  });
}

}  // namespace cf::python
