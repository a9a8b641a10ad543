// Section 4.1 kinematic action labels at and around each threshold, and the reverse class mapping.
#include "cf/core/action_labels.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

namespace cf::core {
namespace {

constexpr double kEps = 1e-9;

/// 8 path points at 0.5 s, straight ahead at 5 m/s, with lateral offset ramping linearly to `terminal_y_m`.
ActionTarget target_with(double terminal_y_m, double u_first_mps, double u_last_mps,
                         std::optional<double> score = std::nullopt) {
  ActionTarget t;
  for (int i = 1; i <= 8; ++i) {
    t.path_ego_m.emplace_back(2.5 * i, terminal_y_m * i / 8.0);
    t.speed_mps.push_back(u_first_mps + (u_last_mps - u_first_mps) * (i - 1) / 7.0);
  }
  t.speed_mps.back() = u_last_mps;  // exactly, so threshold tests are not off by rounding
  t.executability = score;
  return t;
}

ActionLabels labels_of(const ActionTarget& t, const ActionLabelOptions& o = {}) {
  const auto r = label_action(t, o);
  EXPECT_TRUE(r.ok());
  return r.value();
}

TEST(ActionLabels, DefaultsAreThePaperValues) {
  const ActionLabelOptions o;
  EXPECT_DOUBLE_EQ(o.lateral_change_threshold_m, 0.6);
  EXPECT_DOUBLE_EQ(o.stop_speed_threshold_mps, 0.3);
  EXPECT_DOUBLE_EQ(o.speed_change_threshold_mps, 0.5);
  EXPECT_DOUBLE_EQ(o.executability_threshold, 0.5);
}

TEST(ActionLabels, LateralThresholdIsStrict) {
  EXPECT_EQ(labels_of(target_with(0.6 + kEps, 5, 5)).maneuver, ManeuverLabel::kLeftChange);
  EXPECT_EQ(labels_of(target_with(0.6, 5, 5)).maneuver, ManeuverLabel::kRouteFollowing);
  EXPECT_EQ(labels_of(target_with(0.6 - kEps, 5, 5)).maneuver, ManeuverLabel::kRouteFollowing);
  EXPECT_EQ(labels_of(target_with(-0.6 - kEps, 5, 5)).maneuver, ManeuverLabel::kRightChange);
  EXPECT_EQ(labels_of(target_with(-0.6, 5, 5)).maneuver, ManeuverLabel::kRouteFollowing);
  EXPECT_EQ(labels_of(target_with(0.0, 5, 5)).maneuver, ManeuverLabel::kRouteFollowing);
  EXPECT_EQ(labels_of(target_with(3.5, 5, 5)).maneuver, ManeuverLabel::kLeftChange);
  EXPECT_DOUBLE_EQ(labels_of(target_with(-3.5, 5, 5)).terminal_lateral_m, -3.5);
}

TEST(ActionLabels, OnlyTheTerminalLateralDisplacementCounts) {
  ActionTarget t = target_with(0.0, 5, 5);
  t.path_ego_m[4].y() = 2.0;  // a swerve that comes back
  EXPECT_EQ(labels_of(t).maneuver, ManeuverLabel::kRouteFollowing);
}

TEST(ActionLabels, StopThresholdIsStrictAndTakesPrecedence) {
  // Terminal speed just below v_stop -> stopping, even though the speed change is a large deceleration.
  const auto below = labels_of(target_with(0, 5.0, 0.3 - kEps));
  EXPECT_EQ(below.speed, SpeedLabel::kStoppingWaiting);
  EXPECT_NEAR(below.speed_change_mps, -4.7, 1e-6);
  EXPECT_EQ(labels_of(target_with(0, 5.0, 0.3)).speed, SpeedLabel::kDeceleration);
  EXPECT_EQ(labels_of(target_with(0, 0.0, 0.0)).speed, SpeedLabel::kStoppingWaiting);
  EXPECT_EQ(labels_of(target_with(0, 0.3, 0.3)).speed, SpeedLabel::kKeeping) << "rolling at exactly v_stop";
}

TEST(ActionLabels, SpeedChangeThresholdIsStrict) {
  EXPECT_EQ(labels_of(target_with(0, 4.0, 4.5 + 1e-6)).speed, SpeedLabel::kAcceleration);
  EXPECT_EQ(labels_of(target_with(0, 4.0, 4.5)).speed, SpeedLabel::kKeeping);
  EXPECT_EQ(labels_of(target_with(0, 4.0, 4.4)).speed, SpeedLabel::kKeeping);
  EXPECT_EQ(labels_of(target_with(0, 4.0, 3.5 - 1e-6)).speed, SpeedLabel::kDeceleration);
  EXPECT_EQ(labels_of(target_with(0, 4.0, 3.5)).speed, SpeedLabel::kKeeping);
  EXPECT_EQ(labels_of(target_with(0, 0.0, 2.0)).speed, SpeedLabel::kAcceleration) << "resuming from standstill";
}

TEST(ActionLabels, OnlyFirstAndLastSpeedsCount) {
  ActionTarget t = target_with(0, 5, 5);
  t.speed_mps[3] = 0.0;  // a dip in the middle does not make it a stop
  EXPECT_EQ(labels_of(t).speed, SpeedLabel::kKeeping);
}

TEST(ActionLabels, ExecutabilityThreshold) {
  EXPECT_EQ(labels_of(target_with(0, 5, 5, 0.5 - kEps)).executable, false);
  EXPECT_EQ(labels_of(target_with(0, 5, 5, 0.5)).executable, true);
  EXPECT_EQ(labels_of(target_with(0, 5, 5, 1.0)).executable, true);
  EXPECT_EQ(labels_of(target_with(0, 5, 5)).executable, std::nullopt);
  EXPECT_TRUE(to_iac_labels(labels_of(target_with(0, 5, 5))).executable);
  EXPECT_FALSE(to_iac_labels(labels_of(target_with(0, 5, 5, 0.1))).executable);
}

TEST(ActionLabels, ThresholdsComeFromTheOptions) {
  ActionLabelOptions o;
  o.lateral_change_threshold_m = 1.0;
  o.stop_speed_threshold_mps = 1.0;
  o.speed_change_threshold_mps = 2.0;
  o.executability_threshold = 0.8;
  const auto l = labels_of(target_with(0.9, 4.0, 5.5, 0.7), o);
  EXPECT_EQ(l.maneuver, ManeuverLabel::kRouteFollowing);
  EXPECT_EQ(l.speed, SpeedLabel::kKeeping);
  EXPECT_EQ(l.executable, false);
  EXPECT_EQ(labels_of(target_with(0, 4.0, 0.9), o).speed, SpeedLabel::kStoppingWaiting);
}

TEST(ActionLabels, ReferencePathMakesARouteTurnRouteFollowing) {
  // A quarter-circle left turn of radius 10 m: ego-frame terminal y is 10 m (left change by the raw rule), but
  // measured against the route centreline of the same turn it is route following.
  ActionTarget t;
  std::vector<Eigen::Vector2d> route;
  for (int i = 0; i <= 8; ++i) {
    const double a = std::numbers::pi / 2 * i / 8.0;
    const Eigen::Vector2d p(10 * std::sin(a), 10 * (1 - std::cos(a)));
    route.push_back(p);
    if (i > 0) {
      t.path_ego_m.push_back(p);
      t.speed_mps.push_back(4.0);
    }
  }
  EXPECT_EQ(labels_of(t).maneuver, ManeuverLabel::kLeftChange);
  const auto on_route = label_action(t, {}, &route);
  ASSERT_TRUE(on_route.ok());
  EXPECT_EQ(on_route->maneuver, ManeuverLabel::kRouteFollowing);
  EXPECT_NEAR(on_route->terminal_lateral_m, 0.0, 1e-9);
  // The same turn ending one lane further left: the exit heads about +y, so left is -x. The offset is taken
  // from the last chord of the route (heading 84 degrees), hence the loose tolerance.
  t.path_ego_m.back().x() -= 3.5;
  const auto shifted = label_action(t, {}, &route);
  ASSERT_TRUE(shifted.ok());
  EXPECT_NEAR(shifted->terminal_lateral_m, 3.5, 0.05);
  EXPECT_EQ(shifted->maneuver, ManeuverLabel::kLeftChange);
}

TEST(ActionLabels, BadTargetsGetDiagnostics) {
  ActionTarget empty;
  const auto r = label_action(empty);
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.diagnostics().size(), 2u);
  EXPECT_EQ(r.diagnostics()[0].field, "/path_ego_m");
  EXPECT_EQ(r.diagnostics()[1].field, "/speed_mps");

  ActionTarget nan = target_with(0, 5, 5, 1.5);
  nan.path_ego_m[3].y() = std::numeric_limits<double>::quiet_NaN();
  nan.speed_mps[7] = std::numeric_limits<double>::infinity();
  const auto n = label_action(nan);
  ASSERT_FALSE(n.ok());
  ASSERT_EQ(n.diagnostics().size(), 3u);
  EXPECT_EQ(n.diagnostics()[0].field, "/path_ego_m/3/1");
  EXPECT_EQ(n.diagnostics()[1].field, "/speed_mps/7");
  EXPECT_EQ(n.diagnostics()[2].field, "/executability");
  EXPECT_NE(format_diagnostic(n.diagnostics()[0]).find("not finite"), std::string::npos);

  const std::vector<Eigen::Vector2d> one_point{{0, 0}};
  const auto ref = label_action(target_with(0, 5, 5), {}, &one_point);
  ASSERT_FALSE(ref.ok());
  EXPECT_EQ(ref.diagnostics()[0].field, "/reference_path_ego_m");
}

// ---------------------------------------------------------------------------------------------------------
// Reverse mapping

ActionLabels labels(ManeuverLabel m, SpeedLabel s) {
  ActionLabels l;
  l.maneuver = m;
  l.speed = s;
  return l;
}

std::string_view ref_id(ManeuverLabel m, SpeedLabel s, const ReferenceHints& h = {}, double dpsi = 0.0) {
  return reference_class(labels(m, s), dpsi, h).cls->id;
}

using M = ManeuverLabel;
using Sp = SpeedLabel;

TEST(ReferenceClass, RouteFollowingBySpeedLabel) {
  EXPECT_EQ(ref_id(M::kRouteFollowing, Sp::kKeeping), "follow_the_route");
  EXPECT_EQ(ref_id(M::kRouteFollowing, Sp::kStoppingWaiting), "stop");
  EXPECT_EQ(ref_id(M::kRouteFollowing, Sp::kAcceleration), "accelerate_gently");
  EXPECT_EQ(ref_id(M::kRouteFollowing, Sp::kDeceleration), "decelerate");
  ReferenceHints leader;
  leader.leader_present = true;
  EXPECT_EQ(ref_id(M::kRouteFollowing, Sp::kKeeping, leader), "follow_the_leading_vehicle");
  EXPECT_EQ(ref_id(M::kRouteFollowing, Sp::kDeceleration, leader), "follow_the_leading_vehicle");
  ReferenceHints stopped;
  stopped.was_stopped = true;
  EXPECT_EQ(ref_id(M::kRouteFollowing, Sp::kStoppingWaiting, stopped), "stop_and_wait");
  EXPECT_EQ(ref_id(M::kRouteFollowing, Sp::kAcceleration, stopped), "resume_motion");
  stopped.yield_target = true;
  EXPECT_EQ(ref_id(M::kRouteFollowing, Sp::kAcceleration, stopped), "resume_after_yielding");
  ReferenceHints yielding;
  yielding.yield_target = true;
  EXPECT_EQ(ref_id(M::kRouteFollowing, Sp::kDeceleration, yielding), "yield");
  ReferenceHints red;
  red.stop_line_ahead = true;
  EXPECT_EQ(ref_id(M::kRouteFollowing, Sp::kStoppingWaiting, red), "follow_the_route_and_wait");
}

TEST(ReferenceClass, LateralChanges) {
  EXPECT_EQ(ref_id(M::kLeftChange, Sp::kKeeping), "change_to_the_left_lane");
  EXPECT_EQ(ref_id(M::kRightChange, Sp::kAcceleration), "change_to_the_right_lane");
  ReferenceHints obstacle;
  obstacle.obstacle_ahead = true;
  EXPECT_EQ(ref_id(M::kLeftChange, Sp::kKeeping, obstacle), "bypass_the_obstacle_on_the_left");
  EXPECT_EQ(ref_id(M::kRightChange, Sp::kKeeping, obstacle), "bypass_the_obstacle_on_the_right");
  const auto slow = reference_class(labels(M::kRightChange, Sp::kDeceleration), 0.0, obstacle);
  EXPECT_EQ(slow.cls->id, "bypass_with_low_speed");
  EXPECT_EQ(slow.side, Side::kRight);
  ReferenceHints ends;
  ends.lane_ends = true;
  EXPECT_EQ(ref_id(M::kRightChange, Sp::kKeeping, ends), "merge_right");
  const auto merge = reference_class(labels(M::kLeftChange, Sp::kDeceleration), 0.0, ends);
  EXPECT_EQ(merge.cls->id, "merge_with_deceleration");
  EXPECT_EQ(merge.side, Side::kLeft);
  ReferenceHints leader;
  leader.leader_present = true;
  EXPECT_EQ(ref_id(M::kLeftChange, Sp::kAcceleration, leader), "overtake_on_the_left");
  EXPECT_EQ(ref_id(M::kRightChange, Sp::kKeeping, leader), "change_to_the_right_lane") << "no right overtaking";
  EXPECT_EQ(ref_id(M::kLeftChange, Sp::kDeceleration, leader), "change_to_the_left_lane");
  ReferenceHints yielding;
  yielding.yield_target = true;
  const auto cy = reference_class(labels(M::kRightChange, Sp::kDeceleration), 0.0, yielding);
  EXPECT_EQ(cy.cls->id, "change_lane_and_yield");
  EXPECT_EQ(cy.side, Side::kRight);
}

TEST(ReferenceClass, TurnsNeedTheRouteTurnAndTheHeadingChange) {
  const double thr = ReferenceOptions{}.turn_heading_threshold_rad;
  ReferenceHints left_turn;
  left_turn.route_turn = Side::kLeft;
  EXPECT_EQ(ref_id(M::kLeftChange, Sp::kKeeping, left_turn, std::numbers::pi / 2), "turn_left");
  EXPECT_EQ(ref_id(M::kLeftChange, Sp::kKeeping, left_turn, thr), "turn_left") << "at the threshold";
  EXPECT_EQ(ref_id(M::kLeftChange, Sp::kKeeping, left_turn, thr - 1e-6), "change_to_the_left_lane");
  EXPECT_EQ(ref_id(M::kRouteFollowing, Sp::kKeeping, left_turn, -std::numbers::pi / 2), "follow_the_route")
      << "heading goes right while the route turns left";
  EXPECT_EQ(ref_id(M::kLeftChange, Sp::kKeeping, {}, std::numbers::pi / 2), "change_to_the_left_lane")
      << "no route turn";
  ReferenceHints right_turn;
  right_turn.route_turn = Side::kRight;
  EXPECT_EQ(ref_id(M::kRightChange, Sp::kKeeping, right_turn, -1.2), "turn_right");
  right_turn.stop_line_ahead = true;
  const auto stl = reference_class(labels(M::kRightChange, Sp::kStoppingWaiting), -1.2, right_turn);
  EXPECT_EQ(stl.cls->id, "turn_with_stop_line_compliance");
  EXPECT_EQ(stl.side, Side::kRight);
  EXPECT_FALSE(stl.reason.empty());
}

TEST(ReferenceClass, EndToEndFromAKinematicTarget) {
  // Expert drifts 3.4 m to the left at constant speed with a leader ahead and a free left lane.
  const auto l = label_action(target_with(3.4, 6.0, 6.2));
  ASSERT_TRUE(l.ok());
  ReferenceHints h;
  h.leader_present = true;
  const auto ref = reference_class(*l, 0.05, h);
  EXPECT_EQ(ref.cls->id, "overtake_on_the_left");
  // Its instruction-side labels agree with the action-side labels (IAC true positive on both axes).
  const IacLabels want = instruction_side_labels(*ref.cls, true, ref.side);
  EXPECT_EQ(want.maneuver, l->maneuver);
  EXPECT_EQ(want.speed, l->speed);
}

}  // namespace
}  // namespace cf::core
