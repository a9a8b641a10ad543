// The speed profile of a candidate: the curve speed law plus the laws of the class's modulation component,
// one function per modulation family.
#include <algorithm>

#include "candidate_steps.hpp"

namespace cf::core::candidate {
namespace {

using detail::free_stop_distance;
using detail::nearest_hold_point;
using detail::ref_s_before;

double rel(const Build& b, double s_abs) { return s_abs - b.s_start; }  // law positions start at s_start

/// Tracks the nominal speed (accelerating up to the hard bound).
AccelLaw keep(const Build& b) {
  return track_speed_law(b.v_nom, b.o.speed_tau_s, b.o.limits.max_accel_mps2, b.o.comfort_decel_mps2);
}

/// Tracks `target` gently (gentle acceleration, comfortable deceleration).
AccelLaw gently_to(const Build& b, double target) {
  return track_speed_law(target, b.o.speed_tau_s, b.o.gentle_accel_mps2, b.o.comfort_decel_mps2);
}

/// Stop at the nearest hold point (or on the free road), released when the hold point says so and
/// `release` is asked for.
AccelLaw hold_law(Build& b, bool release) {
  const SceneCues& c = b.c;
  const PlannerOptions& o = b.o;
  auto hp = nearest_hold_point(c, o);
  AccelLaw cruise = keep(b);
  if (!hp) {
    const double d = free_stop_distance(c, o);
    b.notes.push_back("stop on the free road within " + cf::fixed1(d) + " m");
    return min_law({cruise, stop_at_law(d, o.stop_reserve_m)});
  }
  // Stop at the hold point, or earlier when a comfortable free-road stop ends before it (so that the
  // vehicle stands still within the horizon where it can).
  const double s_free = c.ego_s_m + free_stop_distance(c, o);
  b.notes.push_back("stop before " + hp->reason + (s_free < hp->s_m ? " (comfortable stop short of it)" : ""));
  AccelLaw stop = min_law({cruise, stop_at_law(rel(b, std::min(hp->s_m, s_free)), o.stop_reserve_m)});
  if (release && hp->release_us) {
    b.notes.push_back("resume at " + cf::fixed1(scene::us_to_seconds(*hp->release_us)) + " s");
    return switch_law(*hp->release_us, stop, gently_to(b, std::max(b.v_nom, o.low_speed_mps)));
  }
  return stop;
}

/// IDM behind the leader's predicted rear edge, or nullopt without a leader.
std::optional<AccelLaw> leader_guard(const Build& b) {
  const SceneCues& c = b.c;
  if (!c.leader || c.leader->s_rear_m_at.empty()) return std::nullopt;
  IdmParams p = b.o.idm;
  p.desired_speed_mps = std::max(b.v_limit_or, 0.5);
  std::vector<double> rs;
  for (double s : c.leader->s_rear_m_at) rs.push_back(rel(b, s));
  const double front_off = c.footprint.ref_to_center_m + 0.5 * c.footprint.length_m;
  return idm_follow_law(p, rs, c.leader->speed_mps_at, c.options.step_us, front_off);
}

void add_leader_guard(Build& b) {
  if (auto g = leader_guard(b)) b.laws.push_back(*g);
}

// ---- One function per modulation family.

/// None / keep speed: the nominal speed, or pulling away toward the limit from (near) standstill.
void keep_or_pull_away(Build& b) {
  if (b.pull_away) {
    const double target = std::max(b.v_limit_or, b.o.low_speed_mps);
    b.laws.push_back(gently_to(b, target));
    b.notes.push_back("pull away from " + cf::fixed1(b.v_nom) + " m/s toward " + cf::fixed1(target) + " m/s");
    return;
  }
  b.laws.push_back(keep(b));
  b.notes.push_back("keep " + cf::fixed1(b.v_nom) + " m/s");
}

void accelerate_gently(Build& b) {
  const double target = std::max(b.v_limit_or, b.v_nom);
  b.laws.push_back(gently_to(b, target));
  b.notes.push_back("accelerate gently to " + cf::fixed1(target) + " m/s");
}

void decelerate(Build& b) {
  const double target = b.o.decelerate_speed_ratio * b.v_nom;
  b.laws.push_back(gently_to(b, target));
  b.notes.push_back("decelerate to " + cf::fixed1(target) + " m/s");
}

void low_speed(Build& b) {
  const PlannerOptions& o = b.o;
  b.laws.push_back(gently_to(b, std::min(o.low_speed_mps, std::max(b.v_nom, 0.0) + o.low_speed_mps)));
  b.notes.push_back("low speed " + cf::fixed1(o.low_speed_mps) + " m/s");
}

/// Stop, stop and wait, wait: hold at the nearest hold point, behind the leader.
void stop_and_hold(Build& b) {
  b.laws.push_back(hold_law(b, false));
  add_leader_guard(b);
}

void follow_leader(Build& b) {
  if (auto g = leader_guard(b)) {
    b.laws.push_back(*g);
    b.notes.push_back("IDM behind " + b.c.leader->agent_id);
  } else {
    b.laws.push_back(keep(b));
    b.notes.push_back("no leader: keep speed");
  }
}

/// Stop before a relevant stop line (going on green when it turns green), else keep the speed.
void stop_line_compliance(Build& b) {
  const SceneCues& c = b.c;
  const PlannerOptions& o = b.o;
  if (c.stop_line && c.stop_line->distance_m > -0.5 && (c.stop_line->requires_stop || c.stop_line->red_within_horizon)) {
    const double s_hold = ref_s_before(c, c.stop_line->s_m, o.stop_line_margin_m + o.stop_buffer_m);
    AccelLaw stop = min_law({keep(b), stop_at_law(rel(b, s_hold), o.stop_reserve_m)});
    b.notes.push_back("stop before stop line " + c.stop_line->stop_line_id);
    if (c.stop_line->green_at_us) {
      b.notes.push_back("go on green at " + cf::fixed1(scene::us_to_seconds(*c.stop_line->green_at_us)) + " s");
      b.laws.push_back(switch_law(*c.stop_line->green_at_us, stop, gently_to(b, std::max(b.v_nom, o.low_speed_mps))));
    } else {
      b.laws.push_back(stop);
    }
  } else {
    b.laws.push_back(keep(b));
    b.notes.push_back("no stop required at a stop line: keep speed");
  }
  add_leader_guard(b);
}

/// Change lane and yield: slow down, start the lateral move once the target corridor is clear.
void yield_then_change(Build& b) {
  const PlannerOptions& o = b.o;
  const AdjacentLane* adj = b.cand.side ? &adjacent(b.c, *b.cand.side) : nullptr;
  if (adj && !adj->corridor_free) {
    b.lateral_start_us = adj->corridor_clear_us.value_or(o.horizon_us);
    b.laws.push_back(switch_law(*b.lateral_start_us, gently_to(b, o.decelerate_speed_ratio * b.v_nom), keep(b)));
    b.notes.push_back("yield to " + adj->corridor_blocker.value_or("?") + " until " +
                      cf::fixed1(scene::us_to_seconds(*b.lateral_start_us)) + " s");
  } else {
    b.laws.push_back(gently_to(b, o.decelerate_speed_ratio * b.v_nom));
    b.notes.push_back("corridor free: yield by slowing to " + cf::fixed1(o.decelerate_speed_ratio * b.v_nom) + " m/s");
  }
}

/// Yield (and the mixed "resume after yielding"): stop before the nearest conflict and go once it has
/// cleared; without a conflict, hold at a relevant stop line or slow down.
void yield_to_conflict(Build& b) {
  const SceneCues& c = b.c;
  const PlannerOptions& o = b.o;
  if (!c.conflicts.empty()) {
    const auto& cf = c.conflicts.front();
    const std::int64_t clear = cf.t_last_us + c.options.step_us + scene::seconds_to_us(o.yield_extra_s);
    const double s_hold = ref_s_before(c, cf.s_begin_m, o.conflict_stop_margin_m + o.stop_buffer_m);
    AccelLaw stop = min_law({keep(b), stop_at_law(rel(b, s_hold), o.stop_reserve_m)});
    const double v_go = b.cls.modulation == ModulationComponent::kResume ? std::max(b.v_limit_or, o.low_speed_mps)
                                                                          : std::max(b.v_nom, o.low_speed_mps);
    b.laws.push_back(clear < o.horizon_us ? switch_law(clear, stop, gently_to(b, v_go)) : stop);
    b.notes.push_back("yield to " + cf.agent_id + " before " + std::string(to_string(cf.kind)) +
                      (clear < o.horizon_us ? ", go at " + cf::fixed1(scene::us_to_seconds(clear)) + " s" : ", hold"));
  } else if (c.stop_line_relevant()) {
    b.laws.push_back(hold_law(b, true));
  } else {
    b.laws.push_back(gently_to(b, o.decelerate_speed_ratio * b.v_nom));
    b.notes.push_back("no conflict: yield by slowing to " + cf::fixed1(o.decelerate_speed_ratio * b.v_nom) + " m/s");
  }
  add_leader_guard(b);
}

/// Resume motion: gently to the limit (at least the low speed).
void resume(Build& b) {
  const double target = std::max(b.v_limit_or, b.o.low_speed_mps);
  b.laws.push_back(gently_to(b, target));
  b.notes.push_back("resume to " + cf::fixed1(target) + " m/s");
}

void yield_or_resume(Build& b) {
  const bool lateral = side_of(b.man).has_value() && !b.is_turn;
  const ModulationComponent m = b.cls.modulation;
  if (m == ModulationComponent::kYield && lateral)
    yield_then_change(b);
  else if (m == ModulationComponent::kYield || (m == ModulationComponent::kResume && b.cls.group == ClassGroup::kMixed))
    yield_to_conflict(b);
  else
    resume(b);
}

}  // namespace

SpeedProfile plan_speed(Build& b) {
  const SceneCues& c = b.c;
  const PlannerOptions& o = b.o;
  b.v_nom = c.nominal_speed_mps;
  b.v_limit_or = c.speed_limit_mps.value_or(b.v_nom + o.accel_speed_gain_mps);
  b.laws = {detail::curve_speed_law(b.path, b.s_start, o)};
  // A maneuver requested from (near) standstill (stopped at a red light, in a queue) would keep the nominal
  // speed 0 and stand still, which trivially passes every check. Build the requested motion instead: pull away
  // as "resume motion" does, then move laterally at the speed reached.
  const bool moving_maneuver = b.is_lateral || b.is_turn || b.cls.condition != MotionCondition::kNone;
  b.pull_away = b.v_nom < o.pull_away_below_mps && moving_maneuver &&
                (b.cls.modulation == ModulationComponent::kNone || b.cls.modulation == ModulationComponent::kKeepSpeed);
  switch (b.cls.modulation) {
    case ModulationComponent::kNone:
    case ModulationComponent::kKeepSpeed: keep_or_pull_away(b); break;
    case ModulationComponent::kAccelerate: accelerate_gently(b); break;
    case ModulationComponent::kDecelerate: decelerate(b); break;
    case ModulationComponent::kLowSpeed: low_speed(b); break;
    case ModulationComponent::kStop:
    case ModulationComponent::kStopAndWait:
    case ModulationComponent::kWait: stop_and_hold(b); break;
    case ModulationComponent::kFollowLeader: follow_leader(b); break;
    case ModulationComponent::kStopLineCompliance: stop_line_compliance(b); break;
    case ModulationComponent::kYield:
    case ModulationComponent::kResume: yield_or_resume(b); break;
  }
  return integrate_speed_profile(c.ego_speed_mps, min_law(b.laws), o.limits, detail::integration_options(o),
                                 c.ego_accel_mps2);
}

}  // namespace cf::core::candidate
