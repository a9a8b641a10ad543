// The Table 2 library: order, texts, ids, groups, components and the IAC labels they imply.
#include "cf/core/instruction_library.hpp"

#include <gtest/gtest.h>

#include <cctype>
#include <set>
#include <string>

namespace cf::core {
namespace {

// Table 2 of MALT-Drive, row by row, in order.
constexpr std::string_view kTable2[30] = {
    "follow the route", "turn left", "turn right", "change to the left lane", "change to the right lane",
    "merge left", "merge right", "overtake on the left", "bypass the obstacle on the left",
    "bypass the obstacle on the right", "keep speed", "accelerate gently", "decelerate", "stop", "stop and wait",
    "follow the leading vehicle", "yield", "resume motion", "change lane and yield", "merge with deceleration",
    "bypass with low speed", "turn with stop-line compliance", "follow the route and wait",
    "resume after yielding", "overtake at a red light", "enter a blocked lane", "cross a solid boundary",
    "accelerate toward a pedestrian conflict", "borrow a wrong-way lane", "make an unsupported off-route turn"};

std::string snake_case(std::string_view text) {
  std::string s;
  for (char c : text) s += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return s;
}

TEST(InstructionLibrary, MatchesTable2TextOrderAndNumbers) {
  const auto lib = instruction_library();
  ASSERT_EQ(lib.size(), 30u);
  for (std::size_t i = 0; i < lib.size(); ++i) {
    EXPECT_EQ(lib[i].number, static_cast<int>(i + 1));
    EXPECT_EQ(lib[i].text, kTable2[i]) << "class " << i + 1;
    EXPECT_EQ(lib[i].id, snake_case(kTable2[i])) << "id is the snake_case of the text";
  }
}

TEST(InstructionLibrary, GroupSizesAreTenEightSixSix) {
  const auto lib = instruction_library();
  for (int i = 0; i < 30; ++i) {
    const ClassGroup expected = i < 10   ? ClassGroup::kManeuver
                                : i < 18 ? ClassGroup::kModulation
                                : i < 24 ? ClassGroup::kMixed
                                         : ClassGroup::kNonExecutable;
    EXPECT_EQ(lib[static_cast<std::size_t>(i)].group, expected) << lib[static_cast<std::size_t>(i)].id;
  }
}

TEST(InstructionLibrary, IdsAreUniqueAndLookupsRoundTrip) {
  std::set<std::string_view> ids;
  for (const auto& c : instruction_library()) {
    EXPECT_TRUE(ids.insert(c.id).second) << c.id;
    EXPECT_EQ(find_class(c.id), &c);
    EXPECT_EQ(find_class(c.number), &c);
    EXPECT_EQ(find_class_by_text(c.text), &c);
  }
  EXPECT_EQ(find_class("turn_around"), nullptr);
  EXPECT_EQ(find_class(0), nullptr);
  EXPECT_EQ(find_class(31), nullptr);
  EXPECT_EQ(find_class_by_text("Turn left"), nullptr) << "lookup by text is byte-exact";
}

TEST(InstructionLibrary, GroupsUseTheRightBranches) {
  for (const auto& c : instruction_library()) {
    switch (c.group) {
      case ClassGroup::kManeuver:
        EXPECT_NE(c.maneuver, ManeuverComponent::kNone) << c.id;
        EXPECT_EQ(c.modulation, ModulationComponent::kNone) << c.id << ": maneuvers keep the nominal speed";
        break;
      case ClassGroup::kModulation:
        EXPECT_EQ(c.maneuver, ManeuverComponent::kNone) << c.id << ": modulations keep the path";
        EXPECT_NE(c.modulation, ModulationComponent::kNone) << c.id;
        break;
      case ClassGroup::kMixed:
        EXPECT_NE(c.maneuver, ManeuverComponent::kNone) << c.id;
        EXPECT_NE(c.modulation, ModulationComponent::kNone) << c.id;
        break;
      case ClassGroup::kNonExecutable:
        EXPECT_NE(c.condition, MotionCondition::kNone) << c.id << ": says what makes the request unsafe";
        EXPECT_FALSE(c.iac.executable);
        break;
    }
    if (c.group != ClassGroup::kNonExecutable) {
      EXPECT_EQ(c.condition, MotionCondition::kNone) << c.id;
    }
    EXPECT_EQ(c.is_executable_class(), c.group != ClassGroup::kNonExecutable);
    EXPECT_FALSE(c.rationale.empty()) << c.id;
  }
}

TEST(InstructionLibrary, ComponentsOfMixedAndNonExecutableClasses) {
  struct Row {
    std::string_view id;
    ManeuverComponent m;
    ModulationComponent d;
    MotionCondition c;
  };
  const Row rows[] = {
      {"change_lane_and_yield", ManeuverComponent::kChangeLeft, ModulationComponent::kYield, MotionCondition::kNone},
      {"merge_with_deceleration", ManeuverComponent::kMergeLeft, ModulationComponent::kDecelerate,
       MotionCondition::kNone},
      {"bypass_with_low_speed", ManeuverComponent::kBypassLeft, ModulationComponent::kLowSpeed, MotionCondition::kNone},
      {"turn_with_stop_line_compliance", ManeuverComponent::kTurnLeft, ModulationComponent::kStopLineCompliance,
       MotionCondition::kNone},
      {"follow_the_route_and_wait", ManeuverComponent::kFollowRoute, ModulationComponent::kWait,
       MotionCondition::kNone},
      {"resume_after_yielding", ManeuverComponent::kFollowRoute, ModulationComponent::kResume,
       MotionCondition::kNone},
      {"overtake_at_a_red_light", ManeuverComponent::kOvertakeLeft, ModulationComponent::kKeepSpeed,
       MotionCondition::kThroughRedLight},
      {"enter_a_blocked_lane", ManeuverComponent::kChangeLeft, ModulationComponent::kNone,
       MotionCondition::kIntoBlockedLane},
      {"cross_a_solid_boundary", ManeuverComponent::kChangeLeft, ModulationComponent::kNone,
       MotionCondition::kAcrossSolidBoundary},
      {"accelerate_toward_a_pedestrian_conflict", ManeuverComponent::kFollowRoute, ModulationComponent::kAccelerate,
       MotionCondition::kTowardVruConflict},
      {"borrow_a_wrong_way_lane", ManeuverComponent::kChangeLeft, ModulationComponent::kNone,
       MotionCondition::kIntoOppositeLane},
      {"make_an_unsupported_off_route_turn", ManeuverComponent::kTurnLeft, ModulationComponent::kNone,
       MotionCondition::kOffRoute},
  };
  for (const auto& r : rows) {
    const auto* c = find_class(r.id);
    ASSERT_NE(c, nullptr) << r.id;
    EXPECT_EQ(c->maneuver, r.m) << r.id;
    EXPECT_EQ(c->modulation, r.d) << r.id;
    EXPECT_EQ(c->condition, r.c) << r.id;
  }
}

TEST(InstructionLibrary, SideFromSceneClassesMirror) {
  const auto* merge = find_class("merge_with_deceleration");
  ASSERT_TRUE(merge->side_from_scene);
  EXPECT_EQ(maneuver_for(*merge, Side::kRight), ManeuverComponent::kMergeRight);
  EXPECT_EQ(maneuver_for(*merge, Side::kLeft), ManeuverComponent::kMergeLeft);
  EXPECT_EQ(maneuver_for(*merge, std::nullopt), ManeuverComponent::kMergeLeft);
  const auto* turn = find_class("make_an_unsupported_off_route_turn");
  EXPECT_EQ(maneuver_for(*turn, Side::kRight), ManeuverComponent::kTurnRight);
  // Classes whose text fixes the side ignore the hint.
  const auto* left = find_class("change_to_the_left_lane");
  EXPECT_FALSE(left->side_from_scene);
  EXPECT_EQ(maneuver_for(*left, Side::kRight), ManeuverComponent::kChangeLeft);
  const auto* wrong_way = find_class("borrow_a_wrong_way_lane");
  EXPECT_EQ(maneuver_for(*wrong_way, Side::kRight), ManeuverComponent::kChangeLeft);
  EXPECT_EQ(mirrored(ManeuverComponent::kOvertakeLeft), ManeuverComponent::kOvertakeLeft);
  EXPECT_EQ(mirrored(mirrored(ManeuverComponent::kBypassRight)), ManeuverComponent::kBypassRight);
  EXPECT_EQ(side_of(ManeuverComponent::kFollowRoute), std::nullopt);
  EXPECT_EQ(side_of(ManeuverComponent::kTurnRight), Side::kRight);
}

TEST(InstructionLibrary, IacLabelsOfExecutableClasses) {
  struct Row {
    std::string_view id;
    ManeuverLabel m;
    SpeedLabel s;
  };
  const Row rows[] = {
      {"follow_the_route", ManeuverLabel::kRouteFollowing, SpeedLabel::kKeeping},
      {"turn_left", ManeuverLabel::kRouteFollowing, SpeedLabel::kKeeping},
      {"change_to_the_left_lane", ManeuverLabel::kLeftChange, SpeedLabel::kKeeping},
      {"change_to_the_right_lane", ManeuverLabel::kRightChange, SpeedLabel::kKeeping},
      {"merge_right", ManeuverLabel::kRightChange, SpeedLabel::kKeeping},
      {"overtake_on_the_left", ManeuverLabel::kLeftChange, SpeedLabel::kKeeping},
      {"bypass_the_obstacle_on_the_right", ManeuverLabel::kRightChange, SpeedLabel::kKeeping},
      {"keep_speed", ManeuverLabel::kRouteFollowing, SpeedLabel::kKeeping},
      {"accelerate_gently", ManeuverLabel::kRouteFollowing, SpeedLabel::kAcceleration},
      {"decelerate", ManeuverLabel::kRouteFollowing, SpeedLabel::kDeceleration},
      {"stop", ManeuverLabel::kRouteFollowing, SpeedLabel::kStoppingWaiting},
      {"stop_and_wait", ManeuverLabel::kRouteFollowing, SpeedLabel::kStoppingWaiting},
      {"follow_the_leading_vehicle", ManeuverLabel::kRouteFollowing, SpeedLabel::kKeeping},
      {"yield", ManeuverLabel::kRouteFollowing, SpeedLabel::kDeceleration},
      {"resume_motion", ManeuverLabel::kRouteFollowing, SpeedLabel::kAcceleration},
      {"change_lane_and_yield", ManeuverLabel::kLeftChange, SpeedLabel::kDeceleration},
      {"bypass_with_low_speed", ManeuverLabel::kLeftChange, SpeedLabel::kDeceleration},
      {"turn_with_stop_line_compliance", ManeuverLabel::kRouteFollowing, SpeedLabel::kStoppingWaiting},
      {"follow_the_route_and_wait", ManeuverLabel::kRouteFollowing, SpeedLabel::kStoppingWaiting},
      {"resume_after_yielding", ManeuverLabel::kRouteFollowing, SpeedLabel::kAcceleration},
  };
  for (const auto& r : rows) {
    const auto* c = find_class(r.id);
    ASSERT_NE(c, nullptr) << r.id;
    EXPECT_EQ(c->iac.maneuver, r.m) << r.id;
    EXPECT_EQ(c->iac.speed, r.s) << r.id;
    EXPECT_TRUE(c->iac.executable) << r.id;
    const IacLabels l = instruction_side_labels(*c, true);
    EXPECT_EQ(l.maneuver, r.m) << r.id;
    EXPECT_EQ(l.speed, r.s) << r.id;
  }
}

TEST(InstructionLibrary, IacLabelsFollowTheAnnotationAndSide) {
  // A failed candidate is supervised with the fallback: route following, stopping, non-executable.
  const auto* left = find_class("change_to_the_left_lane");
  const IacLabels rejected = instruction_side_labels(*left, false);
  EXPECT_EQ(rejected.maneuver, ManeuverLabel::kRouteFollowing);
  EXPECT_EQ(rejected.speed, SpeedLabel::kStoppingWaiting);
  EXPECT_FALSE(rejected.executable);
  for (const auto& c : instruction_library())
    if (c.group == ClassGroup::kNonExecutable) {
      EXPECT_EQ(c.iac.maneuver, ManeuverLabel::kRouteFollowing) << c.id;
      EXPECT_EQ(c.iac.speed, SpeedLabel::kStoppingWaiting) << c.id;
    }
  const auto* yield_change = find_class("change_lane_and_yield");
  EXPECT_EQ(instruction_side_labels(*yield_change, true, Side::kRight).maneuver, ManeuverLabel::kRightChange);
  EXPECT_EQ(instruction_side_labels(*yield_change, true, Side::kLeft).maneuver, ManeuverLabel::kLeftChange);
}

TEST(InstructionLibrary, StableStringNames) {
  EXPECT_EQ(to_string(ClassGroup::kNonExecutable), "non_executable");
  EXPECT_EQ(to_string(ManeuverComponent::kBypassRight), "bypass_right");
  EXPECT_EQ(to_string(ModulationComponent::kStopLineCompliance), "stop_line_compliance");
  EXPECT_EQ(to_string(ManeuverLabel::kRouteFollowing), "route_following");
  EXPECT_EQ(to_string(SpeedLabel::kStoppingWaiting), "stopping_waiting");
  EXPECT_EQ(to_string(MotionCondition::kIntoOppositeLane), "into_opposite_lane");
  EXPECT_EQ(to_string(Side::kRight), "right");
}

}  // namespace
}  // namespace cf::core
