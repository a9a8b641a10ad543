#pragma once
// Activation (Algorithm 1, line 2): which of the 30 canonical classes are instantiated for a scene, decided
// from its cues, with a recorded reason for both outcomes. Executable-looking classes are activated where
// their context exists (the rule check then decides executability); non-executable classes are activated
// where their unsafe context exists. The exact policy is in docs/planner.md.

#include <optional>
#include <string>
#include <vector>

#include "cf/core/instruction_library.hpp"
#include "cf/core/scene_cues.hpp"

namespace cf::core {

/// Thresholds of the activation policy (this module's choices; the paper gives none).
struct ActivationOptions {
  double moving_speed_mps = 0.5;          ///< "moving" (keep speed, decelerate, stop)
  double resume_speed_mps = 1.0;          ///< "resume motion" only below this speed
  double resume_clear_distance_m = 8.0;   ///< resume needs this free front gap and no hold point nearer
  double free_time_gap_s = 2.0;           ///< forward motion needs front gap >= v * this + free_gap_extra
  double free_gap_extra_m = 5.0;
  double accel_margin_mps = 1.0;          ///< accelerate only when the limit is at least this above nominal
  double slow_leader_margin_mps = 1.0;    ///< a leader this much slower than nominal is "slow"
  double curve_lat_accel_mps2 = 3.0;      ///< curvature caps speed at sqrt(this / kappa)
  double stop_reach_time_s = 6.0;         ///< hold points within nominal * this + 10 m count as "ahead"
};

/// The decision for one class.
struct Activation {
  const InstructionClass* cls = nullptr;
  bool active = false;
  std::optional<Side> side;  ///< for side-from-scene classes: the side the candidate uses
  std::string reason;        ///< "active: ..." or "inactive: ..."
};

/// Decides every class of the library, in library order (30 entries).
std::vector<Activation> activate(const SceneCues& cues, const ActivationOptions& options = {});

/// Decision for a single class.
Activation activate_class(const SceneCues& cues, const InstructionClass& cls, const ActivationOptions& options = {});

}  // namespace cf::core
