#include "cf/core/planner.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>

#include "candidate/candidate_steps.hpp"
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

namespace candidate {

const AdjacentLane& adjacent(const SceneCues& c, Side s) { return s == Side::kLeft ? c.left : c.right; }
double side_sign(Side s) { return s == Side::kLeft ? 1.0 : -1.0; }
double ego_half_lane(const SceneCues& c) { return c.ego_lane ? c.ego_lane->half_width_m : 1.75; }

}  // namespace candidate

using namespace detail;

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

// The steps every class goes through (candidate/candidate_steps.hpp): the maneuver picks the base path and
// the lateral plan, the modulation the speed laws, the condition of a non-executable class adds its note.
Candidate build_candidate(const SceneCues& c, const InstructionClass& cls, const PlannerOptions& o,
                          std::optional<Side> side_override) {
  candidate::Build b = candidate::start_build(c, cls, o, side_override);
  candidate::choose_turn_path(b);
  candidate::straighten_for_lateral(b);
  const SpeedProfile prof = candidate::plan_speed(b);  // first: "change and yield" needs the clear position
  const LateralPlan lat = candidate::plan_lateral(b, prof);
  candidate::note_condition(b);
  b.cand.trajectory = sample_trajectory(c, b.path, b.s_start, lat, prof);
  std::string note;
  for (const auto& n : b.notes) note += (note.empty() ? "" : "; ") + n;
  b.cand.note = note;
  return std::move(b.cand);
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
