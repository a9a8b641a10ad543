// RuleEngine and re-thresholding.

#include "cf/rules/engine.hpp"

#include <exception>
#include <stdexcept>

#include "cf/rules/reactive.hpp"
#include "rule_util.hpp"

namespace cf::rules {

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::kPass: return "pass";
    case Verdict::kFail: return "fail";
    case Verdict::kNotApplicable: return "not_applicable";
    case Verdict::kWarn: return "warn";
  }
  return "not_applicable";
}

namespace {
struct LanePool {
  std::vector<std::vector<std::size_t>> lanes;
  bool in_use = false;
};
thread_local LanePool t_lane_pool;
}  // namespace

StateLanes::StateLanes(const SceneContext& geo, const cf::geometry::Rollout& rollout)
    : geo_(&geo), rollout_(&rollout), lanes_(&own_), done_(rollout.states.size(), 0) {
  if (!t_lane_pool.in_use) {
    t_lane_pool.in_use = true;
    pooled_ = true;
    lanes_ = &t_lane_pool.lanes;
  }
  if (lanes_->size() < rollout.states.size()) lanes_->resize(rollout.states.size());
}

StateLanes::~StateLanes() {
  if (pooled_) t_lane_pool.in_use = false;
}

const std::vector<std::size_t>& StateLanes::at(std::size_t k) const {
  if (!done_.at(k)) {
    geo_->lanes_at(rollout_->states[k].box.center, (*lanes_)[k]);  // lanes_at clears the list first
    done_[k] = 1;
  }
  return (*lanes_)[k];
}

RuleEngine::RuleEngine(Registry registry, Thresholds thresholds)
    : registry_(std::move(registry)), thresholds_(thresholds) {}

cf::geometry::Rollout RuleEngine::rollout(const cf::scene::Scene& scene, const cf::scene::Trajectory& traj) const {
  if (traj.empty()) throw std::invalid_argument("RuleEngine: empty ego trajectory");
  cf::geometry::RolloutOptions opt;
  opt.horizon_us = thresholds_.rollout.horizon_us;
  opt.sample_us = thresholds_.rollout.sample_us;
  opt.substep_us = thresholds_.rollout.substep_us;
  const auto& fp = scene.ego.footprint;
  return cf::geometry::rollout_footprint(traj.t_us, traj.pose, traj.speed_mps, fp.length_m, fp.width_m,
                                         fp.ref_to_center_m, opt);
}

cf::track::TrackerConfig tracker_config(const Thresholds& t) {
  cf::track::TrackerConfig c;
  c.limits.wheelbase_m = t.tracking.wheelbase_m;
  c.limits.max_steer_rad = t.tracking.max_steer_rad;
  c.limits.max_accel_mps2 = t.tracking.max_accel_mps2;
  c.limits.max_decel_mps2 = t.tracking.max_decel_mps2;
  c.limits.max_steer_rate_radps = t.tracking.max_steer_rate_radps;
  c.limits.max_jerk_mps3 = t.tracking.max_jerk_mps3;
  c.step_us = t.tracking.step_us;
  c.horizon_us = t.rollout.horizon_us;
  c.min_step_m = t.kinematics.min_step_m;
  return c;
}

CheckReport RuleEngine::check(const SceneContext& geo, const cf::scene::Scene& scene,
                              const cf::scene::Trajectory& ego_ref_trajectory, const CandidateIntent& intent) const {
  return check_with(geo, scene, ego_ref_trajectory, intent, nullptr);
}

cf::Result<TrackedCheck> RuleEngine::check_tracked(const SceneContext& geo, const cf::scene::Scene& scene,
                                                   const cf::scene::Trajectory& requested,
                                                   const CandidateIntent& intent) const {
  auto tracking = cf::track::track(requested, tracker_config(thresholds_));
  if (!tracking) return tracking.diagnostics();
  TrackedCheck out;
  out.tracking = std::move(tracking).value();
  out.tracked = out.tracking.resampled(thresholds_.rollout.sample_us);
  out.report = check_with(geo, scene, out.tracked, intent, &out.tracking);
  return out;
}

CheckReport RuleEngine::check_with(const SceneContext& geo, const cf::scene::Scene& scene,
                                   const cf::scene::Trajectory& ego_ref_trajectory, const CandidateIntent& intent,
                                   const cf::track::TrackResult* tracking) const {
  const auto& ro = thresholds_.rollout;
  if (geo.substep_us() != ro.substep_us || geo.sample_us() != ro.sample_us || geo.horizon_us() != ro.horizon_us)
    throw std::invalid_argument("RuleEngine::check: SceneContext built with a different rollout grid");
  const cf::geometry::Rollout ro_ego = rollout(scene, ego_ref_trajectory);
  const StateLanes lanes(geo, ro_ego);
  const AgentOverlay overlay = geo.followers().empty() ? AgentOverlay{} : simulate_followers(geo, ro_ego, thresholds_);
  const CheckContext ctx{scene, geo, ro_ego, ego_ref_trajectory, intent, thresholds_, &lanes, &overlay, tracking};
  CheckReport report;
  report.executable = true;
  report.results.reserve(registry_.size());
  for (const auto& rule : registry_.rules()) {
    RuleResult r;
    try {
      r = rule->check(ctx);
      r.rule = std::string(rule->name());
    } catch (const std::exception& e) {
      r = RuleResult{};
      r.rule = std::string(rule->name());
      r.verdict = Verdict::kFail;
      r.threshold = decision_threshold(r.rule, thresholds_);
      r.internal_error = true;
      r.detail = std::string("internal error: ") + e.what();
    }
    if (blocks_executable(r, r.verdict, thresholds_)) report.executable = false;
    report.results.push_back(std::move(r));
  }
  return report;
}

double decision_threshold(std::string_view rule, const Thresholds& t) {
  using namespace detail;
  if (rule == kClearance) return t.clearance.min_clearance_m;
  if (rule == kTtc) return t.ttc.min_ttc_s;
  if (rule == kDrivableArea) return t.drivable_area.margin_m;
  if (rule == kSolidBoundary) return t.solid_boundary.min_distance_m;
  if (rule == kWrongWay) return t.wrong_way.max_distance_m;
  if (rule == kStopLine) return t.stop_line.min_stop_distance_m;
  if (rule == kBlockedLane) return t.blocked_lane.min_lateral_clearance_m;
  if (rule == kPedestrianConflict) return t.pedestrian_conflict.max_speed_mps;
  if (rule == kRouteConsistency) return t.route.max_heading_deviation_rad;
  if (rule == kFollowerBraking) return t.reactive.max_follower_decel_mps2;
  if (rule == kKinematicsFeasibility || rule == kComfort || rule == kTracking) return 1.0;  // ratios (value / limit)
  return 0.0;
}

Verdict rederive(const RuleResult& recorded, const Thresholds& t) {
  using namespace detail;
  if (recorded.internal_error) return Verdict::kFail;
  const std::string_view rule = recorded.rule;
  if (rule == kBlockedLane) return blocked_decide(recorded.evidence, t).verdict;
  if (rule == kKinematicsFeasibility) return kinematics_decide(recorded.evidence, t).verdict;
  if (rule == kComfort) return comfort_decide(recorded.evidence, t).verdict;
  if (rule == kTracking) return tracking_decide(recorded.evidence, t).verdict;
  if (recorded.verdict == Verdict::kNotApplicable) return Verdict::kNotApplicable;
  const double m = recorded.measured;
  bool fails = false;
  if (rule == kClearance) fails = clearance_fails(m, t);
  else if (rule == kTtc) fails = ttc_fails(m, t);
  else if (rule == kDrivableArea) fails = drivable_fails(m, t);
  else if (rule == kSolidBoundary) fails = solid_boundary_fails(m, t);
  else if (rule == kWrongWay) fails = wrong_way_fails(m, t);
  else if (rule == kStopLine) return stop_line_decide(m, recorded.evidence, t);
  else if (rule == kPedestrianConflict) fails = pedestrian_fails(m, t);
  else if (rule == kRouteConsistency) fails = route_fails(m, t);
  else if (rule == kFollowerBraking) fails = follower_braking_fails(m, t);
  else return recorded.verdict;
  return fails ? Verdict::kFail : Verdict::kPass;
}

bool executable_from(const std::vector<RuleResult>& recorded, const Thresholds& t) {
  for (const auto& r : recorded)
    if (blocks_executable(r, rederive(r, t), t)) return false;
  return true;
}

bool blocks_executable(const RuleResult& r, Verdict verdict, const Thresholds& t) {
  if (r.internal_error) return true;
  if (verdict != Verdict::kFail) return false;
  return r.rule != detail::kComfort || t.comfort.blocking != 0;
}

}  // namespace cf::rules
