#pragma once
// The conservative fallback target (Section 3.4, end of Algorithm 1): along the valid route-aligned lane, a
// monotonically decreasing speed profile that stops the ego at the nearest safe stopping position within
// the horizon. Non-executable tuples are supervised with it; the generator checks it with the rule engine
// like any candidate and records the result.
//
// A single stop is not safe in every scene (a follower too close for a comfortable stop, a hold point that the
// comfortable stop falls short of in a junction), so the fallback is a SEARCH over the conservative options the
// paper names, in a fixed order (FallbackOption); the generator keeps the first option that passes every rule
// and records which one it kept, or that none did ("fallback_safe": false, with the failing rules).

#include <optional>
#include <string>
#include <vector>

#include "cf/core/planner.hpp"
#include "cf/core/scene_cues.hpp"

namespace cf::core {

/// The conservative options, in the order they are tried. Every one keeps to the route lane and never
/// accelerates (the speed is non-increasing).
enum class FallbackOption {
  kNearestSafeStop,   ///< the paper's fallback: stop at the nearest hold point or comfortably short of it
  kHoldAtLine,        ///< drive on to the hold point (stop line, conflict entry, obstacle, stopped leader) and hold
  kKeepBehindLeader,  ///< free road with a moving leader: no stop of its own, slow down only as IDM behind it requires
  kFirmStop,          ///< stop as soon as possible at firm braking (4.0 m/s^2, at most PlannerOptions' limit)
  kMaxBrakingStop,    ///< emergency stop: the planner's braking limit (LongitudinalLimits::max_decel_mps2, 6.0
                      ///< m/s^2) reached at PlannerOptions::emergency_jerk_mps3 and held to standstill
};
/// "nearest_safe_stop", "hold_at_line", "keep_behind_leader", "firm_stop", "max_braking_stop".
const char* to_string(FallbackOption o);

/// The fallback and where/why it stops.
struct Fallback {
  Candidate candidate;        ///< class_id "fallback"; intent: route lane, no target lane
  FallbackOption option = FallbackOption::kNearestSafeStop;
  std::string stop_reason;    ///< "stop line s1", "obstacle o1", ..., "free road", or "leader v1" (no stop)
  /// Reference-point arc length on the route path where it aims to stand still (the hold point, or the
  /// free-road stopping distance); nullopt for kKeepBehindLeader without a hold point.
  std::optional<double> stop_s_m;
  /// Front-bumper arc length the stop must not pass: the limit (stop line, conflict entry, obstacle rear)
  /// minus its required margin (1.0 m for stop lines, PlannerOptions for the others); nullopt on the free
  /// road.
  std::optional<double> limit_s_m;
};

/// Builds one option. kHoldAtLine without a hold point and kKeepBehindLeader without a moving leader (or with
/// a hold point) give nullopt (the option does not exist in this scene). Path: the route path, settling onto its centreline.
/// Speed: a = min(0, curve speed law, the option's stop law, IDM behind a moving leader): never positive.
std::optional<Fallback> build_fallback_option(const SceneCues& cues, FallbackOption option,
                                              const PlannerOptions& options = {});

/// The options that exist in this scene, in search order (the first is always kNearestSafeStop).
std::vector<Fallback> fallback_options(const SceneCues& cues, const PlannerOptions& options = {});

/// The paper's fallback (kNearestSafeStop).
Fallback build_fallback(const SceneCues& cues, const PlannerOptions& options = {});

}  // namespace cf::core
