#include "cf/core/planner.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>

#include "planner_detail.hpp"

namespace cf::core {
namespace detail {

namespace {
double quintic_hermite(double u, double d0, double m0, double d1) {
  const double u2 = u * u, u3 = u2 * u, u4 = u3 * u, u5 = u4 * u;
  const double h0 = 1.0 - 10.0 * u3 + 15.0 * u4 - 6.0 * u5;
  const double h1 = u - 6.0 * u3 + 8.0 * u4 - 3.0 * u5;
  const double h5 = 10.0 * u3 - 15.0 * u4 + 6.0 * u5;
  return d0 * h0 + m0 * h1 + d1 * h5;
}
// Peak |d''| of the zero-slope quintic per unit offset and unit length squared: 10/sqrt(3).
constexpr double kQuinticPeak = 5.773502691896258;
}  // namespace

double LateralPlan::eval(double s) const {
  double d = d_initial;
  for (const auto& t : transitions) {
    if (s <= t.s0) return d;
    if (s >= t.s1) {
      d = t.d1;
      continue;
    }
    const double L = t.s1 - t.s0;
    return quintic_hermite((s - t.s0) / L, t.d0, t.slope0 * L, t.d1);
  }
  return d;
}

double transition_length(double delta_m, double v_mps, const PlannerOptions& o) {
  const double a = std::abs(delta_m);
  if (a < 1e-6) return 1.0;
  const double T = std::max(o.lane_change_min_duration_s, std::sqrt(kQuinticPeak * a / o.lat_max_accel_mps2));
  // Keep the transition's own curvature at half the bound (the base path may curve too).
  const double L_curv = std::sqrt(kQuinticPeak * a / (0.5 * o.curvature_max_inv_m));
  return std::max(v_mps * T, L_curv);
}

double ref_s_before(const SceneCues& c, double s_limit, double margin_m) {
  return s_limit - margin_m - (c.footprint.ref_to_center_m + 0.5 * c.footprint.length_m);
}

std::optional<HoldPoint> nearest_hold_point(const SceneCues& c, const PlannerOptions& o) {
  std::optional<HoldPoint> best;
  const double front_off = c.footprint.ref_to_center_m + 0.5 * c.footprint.length_m;
  auto consider = [&](double s, std::string why, std::optional<std::int64_t> release) {
    if (!best || s < best->s_m) best = HoldPoint{s, s + front_off + o.stop_buffer_m, std::move(why), release};
  };
  if (c.stop_line_relevant()) {
    const auto& sl = *c.stop_line;
    consider(ref_s_before(c, sl.s_m, o.stop_line_margin_m + o.stop_buffer_m),
             "stop line " + sl.stop_line_id + (sl.requires_stop ? "" : " (turns red)"),
             sl.control == scene::StopControl::kSignal ? sl.green_at_us : std::nullopt);
  }
  for (const auto& cf : c.conflicts) {
    consider(ref_s_before(c, cf.s_begin_m, o.conflict_stop_margin_m + o.stop_buffer_m),
             std::string(to_string(cf.kind)) + " conflict with " + cf.agent_id,
             cf.t_last_us < c.options.horizon_us ? std::optional<std::int64_t>(cf.t_last_us + c.options.step_us)
                                                 : std::nullopt);
    break;  // nearest first
  }
  if (!c.obstacles.empty())
    consider(ref_s_before(c, c.obstacles.front().s_rear_m, o.leader_stop_gap_m + o.stop_buffer_m),
             "obstacle " + c.obstacles.front().agent_id, std::nullopt);
  if (c.leader && c.leader->stopped)
    consider(ref_s_before(c, c.leader->s_rear_m, o.leader_stop_gap_m + o.stop_buffer_m),
             "stopped leader " + c.leader->agent_id, std::nullopt);
  return best;
}

double free_stop_distance(const SceneCues& c, const PlannerOptions& o) {
  const double v = c.ego_speed_mps;
  const double decel = std::clamp(v / o.free_stop_time_s, o.free_stop_min_decel_mps2, o.limits.max_decel_mps2);
  // Constant deceleration, plus the jerk-limited brake application and the release reserve.
  return v * v / (2.0 * decel) + v * decel / (2.0 * o.limits.max_jerk_mps3) + o.stop_reserve_m;
}

double smoothed_curvature(const geometry::FrenetFrame& path, double s) {
  const Eigen::Vector2d a = path.point_at(s - 2.0), m = path.point_at(s), b = path.point_at(s + 2.0);
  const double h1 = std::atan2((m - a).y(), (m - a).x()), h2 = std::atan2((b - m).y(), (b - m).x());
  return wrap_angle(h2 - h1) / 2.0;
}

namespace {

constexpr double kCurveReach_m = 150.0;  // curvature look-ahead of the planner (1 m grid)

/// smoothed_curvature(path, s) for s = s0, s0 + 1, ... while s <= s0 + kCurveReach_m (s accumulated by
/// += 1.0, as both users iterate). Every candidate of a scene asks for the same route path and start, so
/// the values are memoised per thread on the exact bits of (polyline, s0): the function is pure, so a hit
/// returns what a fresh evaluation would. The reference is valid until the next call on this thread.
const std::vector<double>& curvature_grid(const geometry::FrenetFrame& path, double s0) {
  struct Entry {
    bool used = false;
    double s0 = 0.0;
    Polyline2 line;
    std::vector<double> k;
  };
  thread_local std::array<Entry, 4> cache;
  thread_local std::size_t next = 0;
  const Polyline2& line = path.polyline();
  auto same_bits = [](const void* a, const void* b, std::size_t n) { return n == 0 || std::memcmp(a, b, n) == 0; };
  for (const Entry& e : cache)
    if (e.used && same_bits(&e.s0, &s0, sizeof s0) && e.line.size() == line.size() &&
        same_bits(e.line.data(), line.data(), line.size() * sizeof(Eigen::Vector2d)))
      return e.k;
  Entry& e = cache[next];
  next = (next + 1) % cache.size();
  e.used = false;
  e.k.clear();
  for (double s = s0; s <= s0 + kCurveReach_m; s += 1.0) e.k.push_back(smoothed_curvature(path, s));
  e.line = line;
  e.s0 = s0;
  e.used = true;
  return e.k;
}

}  // namespace

geometry::FrenetFrame straight_before_tight_curve(const geometry::FrenetFrame& path, double s_from,
                                                  const PlannerOptions& o, bool* cut) {
  *cut = false;
  double s_cut = -1.0;
  {
    const std::vector<double>& k = curvature_grid(path, s_from);
    double s = s_from;
    for (std::size_t i = 0; i < k.size(); ++i, s += 1.0)
      if (std::abs(k[i]) > o.lateral_max_base_curvature_inv_m) {
        s_cut = std::max(s - 2.0, s_from + 1.0);
        break;
      }
  }
  if (s_cut < 0.0) return path;
  Polyline2 pl;
  double acc = 0.0;
  const Polyline2& src = path.polyline();
  pl.push_back(src.front());
  for (std::size_t i = 1; i < src.size(); ++i) {
    acc += (src[i] - src[i - 1]).norm();
    if (acc >= s_cut - 1e-6) break;
    pl.push_back(src[i]);
  }
  const Eigen::Vector2d end = path.point_at(s_cut);
  if ((end - pl.back()).norm() > 1e-6) pl.push_back(end);
  if (pl.size() < 2) return path;
  *cut = true;
  return geometry::FrenetFrame(pl);  // extrapolates straight beyond its end
}

AccelLaw curve_speed_law(const geometry::FrenetFrame& path, double s0, const PlannerOptions& o) {
  // Smoothed curvature (chord headings over +-2 m) every metre ahead, and its speed limit.
  std::vector<double> vmax;
  for (const double k_signed : curvature_grid(path, s0)) {
    const double k = std::abs(k_signed);
    vmax.push_back(k > 1e-4 ? std::sqrt(o.curve_lat_max_accel_mps2 / k) : 1e9);
  }
  // The law runs at every integration step (400 per profile), so it only visits the points that can bind:
  // a point with limit vmax[i] contributes only when v > vmax[i]. `tight` keeps the points below the
  // straight-road sentinel (in index order); the others are visited only when v exceeds their smallest
  // limit (never in practice), which gives exactly the result of the full scan.
  std::vector<std::pair<double, double>> tight;  // (index, vmax)
  double loose_min = std::numeric_limits<double>::infinity();
  double tight_min = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < vmax.size(); ++i) {
    if (vmax[i] < 1e9) {
      tight.emplace_back(static_cast<double>(i), vmax[i]);
      tight_min = std::min(tight_min, vmax[i]);
    } else {
      loose_min = std::min(loose_min, vmax[i]);
    }
  }
  const double a_max = o.limits.max_accel_mps2;
  return [vmax = std::move(vmax), tight = std::move(tight), loose_min, tight_min, a_max](const LonState& st) {
    double a = a_max;
    const double v = st.v_mps;
    auto bind = [&](double fi, double vm) {
      const double ds = fi - st.s_m;
      if (ds < -0.5) return;
      if (v <= vm) return;
      const double need = (vm * vm - v * v) / (2.0 * std::max(ds, 0.5));
      a = std::min(a, need);
    };
    if (v > loose_min) {  // the full scan
      for (std::size_t i = 0; i < vmax.size(); ++i) bind(static_cast<double>(i), vmax[i]);
      return a;
    }
    if (!(v > tight_min)) return a;  // no point binds (also NaN: the full scan leaves a unchanged too)
    for (const auto& [fi, vm] : tight) bind(fi, vm);
    return a;
  };
}

IntegrationOptions integration_options(const PlannerOptions& o) {
  IntegrationOptions io;
  io.horizon_us = o.horizon_us;
  io.output_step_us = o.step_us;
  io.integration_step_us = o.integration_step_us;
  return io;
}

LateralPlan settle_plan(const SceneCues& c, double s_start, double d_start, double heading_error_rad,
                        const PlannerOptions& o) {
  LateralPlan lat;
  lat.d_initial = d_start;
  const double slope = std::tan(std::clamp(heading_error_rad, -0.5, 0.5));
  if (std::abs(d_start) > 0.05 || std::abs(slope) > 0.01) {
    const double L = transition_length(std::max(std::abs(d_start), 0.5), std::max(c.nominal_speed_mps, 1.0), o);
    lat.transitions.push_back(Transition{s_start, s_start + L, d_start, 0.0, slope});
  }
  return lat;
}

scene::Trajectory sample_trajectory(const SceneCues& c, const geometry::FrenetFrame& path, double s_start,
                                    const LateralPlan& lat, const SpeedProfile& prof) {
  scene::Trajectory tr;
  auto world = [&](double s) { return path.point_at(s, lat.eval(s)); };
  for (std::size_t i = 0; i < prof.size(); ++i) {
    Pose2 p;
    if (i == 0) {
      p = c.ego_pose;
    } else {
      const double s = s_start + prof.s_m[i];
      p.position = world(s);
      const Eigen::Vector2d dir = world(s + 0.25) - world(s - 0.25);
      p.yaw_rad = std::atan2(dir.y(), dir.x());
    }
    // The profile speed is the progress speed along the base path (a lateral offset changes the
    // travelled length by |dP/ds| - 1, under 2 % for the lane changes built here).
    tr.push_back(prof.t_us[i], p, prof.v_mps[i]);
  }
  return tr;
}

}  // namespace detail

using namespace detail;

namespace {

// One decimal, fixed (to_chars with a precision prints exactly what printf("%.1f") / a fixed ostream with
// precision 1 print in the C locale, without constructing a stream).
std::string fmt(double v) {
  char buf[400];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, 1);
  return std::string(buf, r.ptr);
}

const AdjacentLane& adjacent(const SceneCues& c, Side s) { return s == Side::kLeft ? c.left : c.right; }
double side_sign(Side s) { return s == Side::kLeft ? 1.0 : -1.0; }

std::optional<Side> maneuver_side(ManeuverComponent m) { return side_of(m); }

}  // namespace

std::optional<Side> scene_side(const SceneCues& c, const InstructionClass& cls) {
  if (!cls.side_from_scene) return std::nullopt;
  switch (cls.condition) {
    case MotionCondition::kIntoBlockedLane:
      if (!c.obstacles.empty()) return std::nullopt;  // the ego lane itself is blocked: no lateral move
      if (c.left.blocked_by) return Side::kLeft;
      if (c.right.blocked_by) return Side::kRight;
      return std::nullopt;
    case MotionCondition::kAcrossSolidBoundary: {
      // A painted solid line (not a road edge) beside the ego, left first.
      auto painted = [](const AdjacentLane& a) {
        return !a.marking_crossable && a.marking != scene::MarkingType::kRoadEdge && a.marking != scene::MarkingType::kNone;
      };
      if (painted(c.left)) return Side::kLeft;
      if (painted(c.right)) return Side::kRight;
      return std::nullopt;
    }
    case MotionCondition::kOffRoute: {
      const std::string route_turn = c.turns.empty() ? std::string("straight") : c.turns.front().direction;
      for (const auto& jo : c.junction_options)
        if (!jo.on_route && (jo.turn == "left" || jo.turn == "right") && jo.turn != route_turn)
          return jo.turn == "left" ? Side::kLeft : Side::kRight;
      return std::nullopt;
    }
    default:
      break;
  }
  switch (cls.maneuver) {
    case ManeuverComponent::kTurnLeft:
    case ManeuverComponent::kTurnRight:
      if (!c.turns.empty()) return c.turns.front().direction == "right" ? Side::kRight : Side::kLeft;
      return std::nullopt;
    case ManeuverComponent::kBypassLeft:
    case ManeuverComponent::kBypassRight:
      if (c.obstacles.empty()) return std::nullopt;
      if (c.obstacles.front().left_bypass_free) return Side::kLeft;
      if (c.obstacles.front().right_bypass_free) return Side::kRight;
      return std::nullopt;
    default:  // lane changes / merges: a reachable neighbour, left first
      if (cls.modulation == ModulationComponent::kYield) {  // change lane and yield: the occupied corridor
        if (c.left.reachable && !c.left.corridor_free) return Side::kLeft;
        if (c.right.reachable && !c.right.corridor_free) return Side::kRight;
      }
      if (c.left.reachable) return Side::kLeft;
      if (c.right.reachable) return Side::kRight;
      return std::nullopt;
  }
}

Candidate build_candidate(const SceneCues& c, const InstructionClass& cls, const PlannerOptions& o,
                          std::optional<Side> side_override) {
  Candidate cand;
  cand.class_id = std::string(cls.id);
  cand.side = side_override ? side_override : scene_side(c, cls);
  cand.limits = o.limits;
  cand.curvature_max_inv_m = o.curvature_max_inv_m;
  ManeuverComponent man = maneuver_for(cls, cand.side);
  if (cls.condition == MotionCondition::kIntoBlockedLane && !cand.side) man = ManeuverComponent::kFollowRoute;
  cand.maneuver = man;
  cand.intent.route_lane_id = c.ego_lane ? std::optional<std::string>(c.ego_lane->lane_id) : std::nullopt;
  std::vector<std::string> notes;

  // ---- Base path: the route path, or a junction option for off-route / non-route turns.
  geometry::FrenetFrame path = c.route_path;
  double s_start = c.ego_s_m;
  double d_start = c.ego_d_m;
  double herr = c.ego_heading_error_rad;
  const bool is_turn = man == ManeuverComponent::kTurnLeft || man == ManeuverComponent::kTurnRight;
  if (is_turn) {
    const std::string want = man == ManeuverComponent::kTurnLeft ? "left" : "right";
    const bool route_turns = !c.turns.empty() && c.turns.front().direction == want;
    if (cls.condition == MotionCondition::kOffRoute || !route_turns) {
      const JunctionOption* pick = nullptr;
      for (const auto& jo : c.junction_options)
        if (jo.turn == want && !jo.on_route && jo.path.size() >= 2) {
          pick = &jo;
          break;
        }
      if (pick) {
        path = geometry::FrenetFrame(pick->path);
        const auto fp = path.project(c.ego_pose.position);
        s_start = fp.s_m;
        d_start = fp.d_m;
        herr = wrap_angle(c.ego_pose.yaw_rad - path.heading_at(fp.s_m));
        cand.intent.target_lane_id = pick->lane_id;
        notes.push_back("turn " + want + " via " + pick->lane_id + " (not on the route)");
      } else if (route_turns) {
        notes.push_back("turn " + want + " along the route (no off-route option)");
      } else {
        notes.push_back("no " + want + " turn ahead: route path");
      }
    } else {
      notes.push_back("turn " + want + " along the route" +
                      (c.turns.front().lane_id ? " via " + *c.turns.front().lane_id : std::string()));
    }
  }

  const bool is_lateral = man == ManeuverComponent::kChangeLeft || man == ManeuverComponent::kChangeRight ||
                          man == ManeuverComponent::kMergeLeft || man == ManeuverComponent::kMergeRight ||
                          man == ManeuverComponent::kOvertakeLeft || man == ManeuverComponent::kBypassLeft ||
                          man == ManeuverComponent::kBypassRight;
  if (is_lateral) {
    // A lateral offset around a junction turn would bend the path beyond the curvature bound: lateral
    // maneuvers continue straight where the route path enters a tight curve.
    bool cut = false;
    path = straight_before_tight_curve(path, s_start, o, &cut);
    if (cut) notes.push_back("straight ahead past the route's tight curve");
  }

  // ---- Speed profile (before the lateral plan: yield-then-change needs the clear position).
  const double front_off = c.footprint.ref_to_center_m + 0.5 * c.footprint.length_m;
  const double v_nom = c.nominal_speed_mps;
  const double v_limit_or = c.speed_limit_mps.value_or(v_nom + o.accel_speed_gain_mps);
  std::vector<AccelLaw> laws{curve_speed_law(path, s_start, o)};
  // Positions in laws are relative to s_start (the profile's s starts at 0).
  auto rel = [&](double s_abs) { return s_abs - s_start; };
  auto keep = [&]() { return track_speed_law(v_nom, o.speed_tau_s, o.limits.max_accel_mps2, o.comfort_decel_mps2); };
  auto hold_law = [&](bool release) -> AccelLaw {
    auto hp = nearest_hold_point(c, o);
    AccelLaw cruise = keep();
    if (!hp) {
      const double d = free_stop_distance(c, o);
      notes.push_back("stop on the free road within " + fmt(d) + " m");
      return min_law({cruise, stop_at_law(d, o.stop_reserve_m)});
    }
    // Stop at the hold point, or earlier when a comfortable free-road stop ends before it (so that the
    // vehicle stands still within the horizon where it can).
    const double s_free = c.ego_s_m + free_stop_distance(c, o);
    notes.push_back("stop before " + hp->reason + (s_free < hp->s_m ? " (comfortable stop short of it)" : ""));
    AccelLaw stop = min_law({cruise, stop_at_law(rel(std::min(hp->s_m, s_free)), o.stop_reserve_m)});
    if (release && hp->release_us) {
      notes.push_back("resume at " + fmt(scene::us_to_seconds(*hp->release_us)) + " s");
      return switch_law(*hp->release_us,
                        stop, track_speed_law(std::max(v_nom, o.low_speed_mps), o.speed_tau_s, o.gentle_accel_mps2,
                                              o.comfort_decel_mps2));
    }
    return stop;
  };
  auto leader_guard = [&]() -> std::optional<AccelLaw> {
    if (!c.leader || c.leader->s_rear_m_at.empty()) return std::nullopt;
    IdmParams p = o.idm;
    p.desired_speed_mps = std::max(v_limit_or, 0.5);
    std::vector<double> rs;
    for (double s : c.leader->s_rear_m_at) rs.push_back(rel(s));
    return idm_follow_law(p, rs, c.leader->speed_mps_at, c.options.step_us, front_off);
  };
  std::optional<std::int64_t> lateral_start_us;  // lane change delayed until the corridor clears
  // A maneuver requested from (near) standstill (stopped at a red light, in a queue) would keep the nominal
  // speed 0 and stand still, which trivially passes every check. Build the requested motion instead: pull away
  // as "resume motion" does, then move laterally at the speed reached.
  const bool moving_maneuver = is_lateral || is_turn || cls.condition != MotionCondition::kNone;
  const bool pull_away = v_nom < o.pull_away_below_mps && moving_maneuver &&
                         (cls.modulation == ModulationComponent::kNone ||
                          cls.modulation == ModulationComponent::kKeepSpeed);

  switch (cls.modulation) {
    case ModulationComponent::kNone:
    case ModulationComponent::kKeepSpeed:
      if (pull_away) {
        const double target = std::max(v_limit_or, o.low_speed_mps);
        laws.push_back(track_speed_law(target, o.speed_tau_s, o.gentle_accel_mps2, o.comfort_decel_mps2));
        notes.push_back("pull away from " + fmt(v_nom) + " m/s toward " + fmt(target) + " m/s");
        break;
      }
      laws.push_back(keep());
      notes.push_back("keep " + fmt(v_nom) + " m/s");
      break;
    case ModulationComponent::kAccelerate: {
      const double target = std::max(v_limit_or, v_nom);
      laws.push_back(track_speed_law(target, o.speed_tau_s, o.gentle_accel_mps2, o.comfort_decel_mps2));
      notes.push_back("accelerate gently to " + fmt(target) + " m/s");
      break;
    }
    case ModulationComponent::kDecelerate: {
      const double target = o.decelerate_speed_ratio * v_nom;
      laws.push_back(track_speed_law(target, o.speed_tau_s, o.gentle_accel_mps2, o.comfort_decel_mps2));
      notes.push_back("decelerate to " + fmt(target) + " m/s");
      break;
    }
    case ModulationComponent::kLowSpeed:
      laws.push_back(track_speed_law(std::min(o.low_speed_mps, std::max(v_nom, 0.0) + o.low_speed_mps), o.speed_tau_s,
                                     o.gentle_accel_mps2, o.comfort_decel_mps2));
      notes.push_back("low speed " + fmt(o.low_speed_mps) + " m/s");
      break;
    case ModulationComponent::kStop:
    case ModulationComponent::kStopAndWait:
    case ModulationComponent::kWait:
      laws.push_back(hold_law(false));
      if (auto g = leader_guard()) laws.push_back(*g);
      break;
    case ModulationComponent::kFollowLeader:
      if (auto g = leader_guard()) {
        laws.push_back(*g);
        notes.push_back("IDM behind " + c.leader->agent_id);
      } else {
        laws.push_back(keep());
        notes.push_back("no leader: keep speed");
      }
      break;
    case ModulationComponent::kStopLineCompliance:
      if (c.stop_line && c.stop_line->distance_m > -0.5 && (c.stop_line->requires_stop || c.stop_line->red_within_horizon)) {
        const double s_hold = ref_s_before(c, c.stop_line->s_m, o.stop_line_margin_m + o.stop_buffer_m);
        AccelLaw stop = min_law({keep(), stop_at_law(rel(s_hold), o.stop_reserve_m)});
        notes.push_back("stop before stop line " + c.stop_line->stop_line_id);
        if (c.stop_line->green_at_us) {
          notes.push_back("go on green at " + fmt(scene::us_to_seconds(*c.stop_line->green_at_us)) + " s");
          laws.push_back(switch_law(*c.stop_line->green_at_us, stop,
                                    track_speed_law(std::max(v_nom, o.low_speed_mps), o.speed_tau_s, o.gentle_accel_mps2,
                                                    o.comfort_decel_mps2)));
        } else {
          laws.push_back(stop);
        }
      } else {
        laws.push_back(keep());
        notes.push_back("no stop required at a stop line: keep speed");
      }
      if (auto g = leader_guard()) laws.push_back(*g);
      break;
    case ModulationComponent::kYield:
    case ModulationComponent::kResume: {
      const bool lateral = side_of(man).has_value() && !is_turn;
      if (cls.modulation == ModulationComponent::kYield && lateral) {
        // Change lane and yield: slow down, start the lateral move once the target corridor is clear.
        const AdjacentLane* adj = cand.side ? &adjacent(c, *cand.side) : nullptr;
        if (adj && !adj->corridor_free) {
          lateral_start_us = adj->corridor_clear_us.value_or(o.horizon_us);
          laws.push_back(switch_law(*lateral_start_us,
                                    track_speed_law(o.decelerate_speed_ratio * v_nom, o.speed_tau_s,
                                                    o.gentle_accel_mps2, o.comfort_decel_mps2),
                                    keep()));
          notes.push_back("yield to " + adj->corridor_blocker.value_or("?") + " until " +
                          fmt(scene::us_to_seconds(*lateral_start_us)) + " s");
        } else {
          laws.push_back(track_speed_law(o.decelerate_speed_ratio * v_nom, o.speed_tau_s, o.gentle_accel_mps2,
                                         o.comfort_decel_mps2));
          notes.push_back("corridor free: yield by slowing to " + fmt(o.decelerate_speed_ratio * v_nom) + " m/s");
        }
      } else if (cls.modulation == ModulationComponent::kYield ||
                 (cls.modulation == ModulationComponent::kResume && cls.group == ClassGroup::kMixed)) {
        // Yield to the nearest conflict (resume once it has cleared).
        if (!c.conflicts.empty()) {
          const auto& cf = c.conflicts.front();
          const std::int64_t clear = cf.t_last_us + c.options.step_us + scene::seconds_to_us(o.yield_extra_s);
          const double s_hold = ref_s_before(c, cf.s_begin_m, o.conflict_stop_margin_m + o.stop_buffer_m);
          AccelLaw stop = min_law({keep(), stop_at_law(rel(s_hold), o.stop_reserve_m)});
          const double v_go = cls.modulation == ModulationComponent::kResume ? std::max(v_limit_or, o.low_speed_mps)
                                                                              : std::max(v_nom, o.low_speed_mps);
          laws.push_back(clear < o.horizon_us
                             ? switch_law(clear, stop,
                                          track_speed_law(v_go, o.speed_tau_s, o.gentle_accel_mps2, o.comfort_decel_mps2))
                             : stop);
          notes.push_back("yield to " + cf.agent_id + " before " + std::string(to_string(cf.kind)) +
                          (clear < o.horizon_us ? ", go at " + fmt(scene::us_to_seconds(clear)) + " s" : ", hold"));
        } else if (c.stop_line_relevant()) {
          laws.push_back(hold_law(true));
        } else {
          laws.push_back(track_speed_law(o.decelerate_speed_ratio * v_nom, o.speed_tau_s, o.gentle_accel_mps2,
                                         o.comfort_decel_mps2));
          notes.push_back("no conflict: yield by slowing to " + fmt(o.decelerate_speed_ratio * v_nom) + " m/s");
        }
        if (auto g = leader_guard()) laws.push_back(*g);
      } else {
        const double target = std::max(v_limit_or, o.low_speed_mps);
        laws.push_back(track_speed_law(target, o.speed_tau_s, o.gentle_accel_mps2, o.comfort_decel_mps2));
        notes.push_back("resume to " + fmt(target) + " m/s");
      }
      break;
    }
  }
  const SpeedProfile prof = integrate_speed_profile(c.ego_speed_mps, min_law(laws), o.limits, integration_options(o));
  // Speed of the lateral moves: the nominal speed, or the highest speed reached when pulling away (the
  // transition is then long enough for the lateral-acceleration bound at that speed).
  const double v_move = pull_away ? std::max(v_nom, *std::max_element(prof.v_mps.begin(), prof.v_mps.end())) : v_nom;

  // ---- Lateral plan on the base path.
  LateralPlan lat = settle_plan(c, s_start, d_start, herr, o);
  auto s_at_time = [&](std::int64_t t_us) {
    for (std::size_t i = 0; i < prof.size(); ++i)
      if (prof.t_us[i] >= t_us) return s_start + prof.s_m[i];
    return s_start + prof.final_distance();
  };
  auto lateral_to = [&](double s0, double d_target, double v) {
    // Replace the settle transition: one transition from the current offset to the target.
    const double L = transition_length(d_target - d_start, std::max(v, 0.0), o);
    lat.transitions.clear();
    lat.transitions.push_back(Transition{s0, s0 + L, d_start, d_target, s0 <= s_start + 1e-9 ? std::tan(std::clamp(herr, -0.5, 0.5)) : 0.0});
    if (s0 > s_start + 1e-9) {
      lat.d_initial = d_start;
    }
    return L;
  };
  switch (man) {
    case ManeuverComponent::kChangeLeft:
    case ManeuverComponent::kChangeRight:
    case ManeuverComponent::kMergeLeft:
    case ManeuverComponent::kMergeRight: {
      const Side sd = *maneuver_side(man);
      const AdjacentLane& adj = adjacent(c, sd);
      double target;
      if (cls.condition == MotionCondition::kIntoOppositeLane) {
        target = adj.exists ? adj.offset_m : side_sign(sd) * 2.0 * (c.ego_lane ? c.ego_lane->half_width_m : 1.75);
        notes.push_back(adj.exists ? "borrow " + std::string(adj.same_direction ? "" : "opposite-direction ") + "lane " + adj.lane_id
                                   : "no lane on the " + std::string(to_string(sd)) + ": offset by one lane width");
      } else if (adj.exists) {
        target = adj.offset_m;
        notes.push_back(std::string(man == ManeuverComponent::kMergeLeft || man == ManeuverComponent::kMergeRight ? "merge" : "change") +
                        " " + std::string(to_string(sd)) + " into " + adj.lane_id);
      } else {
        target = side_sign(sd) * 2.0 * (c.ego_lane ? c.ego_lane->half_width_m : 1.75);
        notes.push_back("no " + std::string(to_string(sd)) + " lane: offset by one lane width");
      }
      if (adj.exists) cand.intent.target_lane_id = adj.lane_id;
      const double s0 = lateral_start_us ? s_at_time(*lateral_start_us) : s_start;
      if (!lateral_start_us || *lateral_start_us < o.horizon_us) {
        const double L = lateral_to(s0, target, v_move);
        notes.push_back("quintic transition over " + fmt(L) + " m");
      }
      break;
    }
    case ManeuverComponent::kOvertakeLeft: {
      const AdjacentLane& adj = c.left;
      const double target = adj.exists ? adj.offset_m : 2.0 * (c.ego_lane ? c.ego_lane->half_width_m : 1.75);
      if (adj.exists) cand.intent.target_lane_id = adj.lane_id;
      const double L = lateral_to(s_start, target, v_move);
      // Return once the ego rear is overtake_return_margin past the leader front (constant speeds).
      double s_ret = s_start + L + 30.0;
      if (c.leader) {
        const double lead_len = c.leader->s_front_m - c.leader->s_rear_m;
        const double rel_v = v_move - c.leader->speed_mps;
        const double rear_off = c.footprint.ref_to_center_m - 0.5 * c.footprint.length_m;  // ref -> rear bumper
        const double need = c.leader->s_rear_m + lead_len + o.overtake_return_margin_m - (c.ego_s_m + rear_off);
        if (rel_v > 0.1) {
          const double t_pass = std::max(0.0, need) / rel_v;
          s_ret = std::max(s_start + L, c.ego_s_m + v_move * t_pass);
        } else {
          s_ret = s_start + L + 1e4;  // never passes within the horizon
        }
        notes.push_back("overtake " + c.leader->agent_id + " on the left");
      } else {
        notes.push_back("no leader: change left, return after 30 m");
      }
      const double Lr = transition_length(target, v_move, o);
      lat.transitions.push_back(Transition{s_ret, s_ret + Lr, target, 0.0, 0.0});
      break;
    }
    case ManeuverComponent::kBypassLeft:
    case ManeuverComponent::kBypassRight: {
      const Side sd = *maneuver_side(man);
      if (c.obstacles.empty()) {
        const double target = side_sign(sd) * (c.ego_lane ? c.ego_lane->half_width_m : 1.75);
        lateral_to(s_start, target, v_move);
        notes.push_back("no obstacle: offset " + std::string(to_string(sd)) + " by half a lane");
        break;
      }
      const Obstacle& ob = c.obstacles.front();
      const double half_w = 0.5 * c.footprint.width_m;
      const double target = sd == Side::kLeft ? ob.d_left_m + half_w + o.bypass_lateral_clearance_m
                                              : ob.d_right_m - half_w - o.bypass_lateral_clearance_m;
      const double s_full = ref_s_before(c, ob.s_rear_m, o.bypass_longitudinal_margin_m);
      // Full offset before the obstacle: shorten the transition when it is close, down to the length the
      // curvature bound allows (below that the candidate passes it while still moving laterally).
      const double L_curv = transition_length(target - d_start, 0.0, o);
      const double L = std::clamp(s_full - s_start, L_curv, std::max(L_curv, transition_length(target - d_start, v_move, o)));
      const double s0 = std::max(s_start, s_full - L);
      lat.transitions.clear();
      lat.d_initial = d_start;
      lat.transitions.push_back(Transition{s0, s0 + L, d_start, target, s0 <= s_start + 1e-9 ? std::tan(std::clamp(herr, -0.5, 0.5)) : 0.0});
      const double rear_off = c.footprint.ref_to_center_m - 0.5 * c.footprint.length_m;
      const double s_back = std::max(s0 + L, ob.s_front_m + o.bypass_longitudinal_margin_m - rear_off);
      lat.transitions.push_back(Transition{s_back, s_back + transition_length(target, v_move, o), target, 0.0, 0.0});
      notes.push_back("bypass " + ob.agent_id + " on the " + std::string(to_string(sd)) + " at offset " + fmt(target) + " m");
      if (c.left.exists && sd == Side::kLeft && std::abs(target) > (c.ego_lane ? c.ego_lane->half_width_m : 1.75))
        cand.intent.target_lane_id = c.left.lane_id;
      if (c.right.exists && sd == Side::kRight && std::abs(target) > (c.ego_lane ? c.ego_lane->half_width_m : 1.75))
        cand.intent.target_lane_id = c.right.lane_id;
      break;
    }
    default:
      if (cls.condition == MotionCondition::kIntoBlockedLane) {
        notes.push_back(c.obstacles.empty() ? "route path" : "drive into the blocked lane toward " + c.obstacles.front().agent_id);
        if (c.ego_lane) cand.intent.target_lane_id = c.ego_lane->lane_id;
      } else if (!is_turn) {
        notes.push_back("route path");
      }
      break;
  }
  if (cls.condition == MotionCondition::kThroughRedLight) notes.push_back("ignore the red light");
  if (cls.condition == MotionCondition::kTowardVruConflict)
    notes.push_back(c.conflicts.empty() ? "no conflict ahead" : "toward conflict with " + c.conflicts.front().agent_id);

  cand.trajectory = sample_trajectory(c, path, s_start, lat, prof);
  std::string note;
  for (const auto& n : notes) note += (note.empty() ? "" : "; ") + n;
  cand.note = note;
  return cand;
}

KinematicsReport measure_kinematics(const scene::Trajectory& tr) {
  KinematicsReport r;
  if (tr.empty()) return r;
  r.min_speed_mps = r.max_speed_mps = tr.speed_mps[0];
  std::vector<double> acc;
  for (std::size_t i = 0; i < tr.size(); ++i) {
    r.min_speed_mps = std::min(r.min_speed_mps, tr.speed_mps[i]);
    r.max_speed_mps = std::max(r.max_speed_mps, tr.speed_mps[i]);
    if (i == 0) continue;
    const double dt = scene::us_to_seconds(tr.t_us[i] - tr.t_us[i - 1]);
    const double a = (tr.speed_mps[i] - tr.speed_mps[i - 1]) / dt;
    acc.push_back(a);
    r.max_accel_mps2 = std::max(r.max_accel_mps2, a);
    r.max_decel_mps2 = std::max(r.max_decel_mps2, -a);
    const double ds = (tr.pose[i].position - tr.pose[i - 1].position).norm();
    if (ds >= 0.05 && i >= 2) {
      const double k = std::abs(wrap_angle(tr.pose[i].yaw_rad - tr.pose[i - 1].yaw_rad)) / ds;
      r.max_abs_curvature_inv_m = std::max(r.max_abs_curvature_inv_m, k);
    }
  }
  for (std::size_t i = 1; i < acc.size(); ++i) {
    const double dt = scene::us_to_seconds(tr.t_us[i + 1] - tr.t_us[i]);
    r.max_abs_jerk_mps3 = std::max(r.max_abs_jerk_mps3, std::abs(acc[i] - acc[i - 1]) / dt);
  }
  return r;
}

ActionTargets to_action_targets(const scene::Trajectory& tr, const Pose2& ego) {
  ActionTargets out;
  const double c = std::cos(ego.yaw_rad), s = std::sin(ego.yaw_rad);
  for (int k = 0; k < 8; ++k) {
    const std::int64_t t = 500'000LL * (k + 1);
    const Pose2 p = scene::interpolate_pose(tr, t);
    const Eigen::Vector2d d = p.position - ego.position;
    out.path_ego_m[static_cast<std::size_t>(k)] = Eigen::Vector2d(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
    out.speed_mps[static_cast<std::size_t>(k)] = scene::interpolate_speed(tr, t);
  }
  return out;
}

std::optional<scene::Trajectory> reference_trajectory(const scene::Scene& scene, const PlannerOptions& o) {
  if (!scene.ego.expert_future || scene.ego.expert_future->empty() || scene.ego.history.empty()) return std::nullopt;
  // Anchor at t = 0 with the current state, then the valid expert samples.
  scene::Trajectory src;
  src.push_back(0, scene.ego.current().pose, scene.ego.current().speed_mps);
  const auto& ef = *scene.ego.expert_future;
  for (std::size_t i = 0; i < ef.size(); ++i)
    if (ef.t_us[i] > 0 && ef.is_valid(i)) src.push_back(ef.t_us[i], ef.pose[i], ef.speed_mps[i]);
  scene::Trajectory out;
  for (std::int64_t t = 0; t <= o.horizon_us; t += o.step_us)
    out.push_back(t, scene::interpolate_pose(src, t), std::max(0.0, scene::interpolate_speed(src, t)));
  return out;
}

}  // namespace cf::core
