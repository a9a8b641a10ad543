#pragma once
// Private: the steps of build_candidate (planner.cpp). A class is a maneuver component (the path) times a
// modulation component (the speed) times a motion condition (what makes a non-executable class unsafe), so
// a candidate is built in the same steps for every group: maneuver classes vary the base path and the
// lateral plan, modulation classes the speed laws, mixed classes both, non-executable classes add their
// condition. One file per step family:
//   base_path.cpp     the base path (route path, or the junction option of a turn the route does not
//                     take) and its straight continuation for lateral maneuvers
//   speed_laws.cpp    the speed profile: one function per modulation family (keep / pull away,
//                     accelerate, decelerate, low speed, stop and hold, follow, stop line, yield, resume)
//   lateral_plan.cpp  the lateral plan: one function per maneuver family (lane change / merge / borrow,
//                     overtake, bypass, route path) and the notes of the motion conditions

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "../planner_detail.hpp"
#include "cf/base/format.hpp"
#include "cf/core/planner.hpp"

namespace cf::core::candidate {

/// The state of one candidate under construction; the steps fill it in order.
struct Build {
  Build(const SceneCues& cues, const InstructionClass& klass, const PlannerOptions& options)
      : c(cues), cls(klass), o(options), path(cues.route_path) {}
  const SceneCues& c;
  const InstructionClass& cls;
  const PlannerOptions& o;
  Candidate cand;
  ManeuverComponent man = ManeuverComponent::kNone;  ///< after the side was applied
  std::vector<std::string> notes;                    ///< joined with "; " into Candidate::note

  // Base path (base_path.cpp): where the ego starts on it.
  geometry::FrenetFrame path;
  double s_start = 0.0, d_start = 0.0, herr = 0.0;
  bool is_turn = false;     ///< turn left / right
  bool is_lateral = false;  ///< change, merge, overtake, bypass

  // Speed (speed_laws.cpp).
  double v_nom = 0.0;       ///< nominal speed
  double v_limit_or = 0.0;  ///< speed limit, or nominal + the acceleration gain without one
  std::vector<AccelLaw> laws;  ///< combined by min_law; positions relative to s_start
  std::optional<std::int64_t> lateral_start_us;  ///< lane change delayed until the corridor clears
  bool pull_away = false;   ///< a moving maneuver requested from (near) standstill
};

/// The candidate's identity (class, side, maneuver, intent) and the route path as its base path.
Build start_build(const SceneCues& c, const InstructionClass& cls, const PlannerOptions& o,
                  std::optional<Side> side_override);

// ---- base_path.cpp
void choose_turn_path(Build& b);
void straighten_for_lateral(Build& b);

// ---- speed_laws.cpp
/// The speed laws of the class's modulation, integrated into the profile.
SpeedProfile plan_speed(Build& b);

// ---- lateral_plan.cpp
/// The lateral plan of the class's maneuver on the base path (speed of the moves from `prof`).
detail::LateralPlan plan_lateral(Build& b, const SpeedProfile& prof);
/// Notes of the motion condition of a non-executable class.
void note_condition(Build& b);

// ---- Shared by the steps.
const AdjacentLane& adjacent(const SceneCues& c, Side s);
double side_sign(Side s);
/// The ego lane's half width at the ego, or 1.75 m when the ego lane is unknown.
double ego_half_lane(const SceneCues& c);

}  // namespace cf::core::candidate
