#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "cf/scene/scene.hpp"

using namespace cf::scene;

TEST(WrapAngle, RangeIsHalfOpen) {
  constexpr double kPi = std::numbers::pi;
  EXPECT_DOUBLE_EQ(cf::wrap_angle(kPi), kPi);
  EXPECT_DOUBLE_EQ(cf::wrap_angle(-kPi), kPi);
  EXPECT_NEAR(cf::wrap_angle(3 * kPi / 2), -kPi / 2, 1e-12);
  EXPECT_NEAR(cf::wrap_angle(-5 * kPi / 2), -kPi / 2, 1e-12);
  EXPECT_DOUBLE_EQ(cf::wrap_angle(0.25), 0.25);
}

TEST(Trajectory, InterpolatesPoseAcrossTheAngleSeam) {
  Trajectory t;
  t.push_back(0, {{0, 0}, 3.1}, 1.0);
  t.push_back(1'000'000, {{10, 0}, -3.1}, 3.0);
  const auto p = interpolate_pose(t, 500'000);
  EXPECT_NEAR(p.position.x(), 5.0, 1e-12);
  // Shortest arc goes through pi, not through 0.
  EXPECT_NEAR(std::abs(p.yaw_rad), std::numbers::pi, 1e-9);
  EXPECT_NEAR(interpolate_speed(t, 250'000), 1.5, 1e-12);
  // Clamped outside.
  EXPECT_NEAR(interpolate_pose(t, -5).position.x(), 0.0, 0.0);
  EXPECT_NEAR(interpolate_speed(t, 9'000'000), 3.0, 0.0);
}

TEST(Trajectory, ValidityMaskIsOnlyMaterialisedWhenNeeded) {
  Trajectory t;
  t.push_back(0, {}, 0.0);
  EXPECT_TRUE(t.valid.empty());
  t.push_back(1, {}, 0.0, false);
  ASSERT_EQ(t.valid.size(), 2u);
  EXPECT_TRUE(t.is_valid(0));
  EXPECT_FALSE(t.is_valid(1));
}

TEST(Signal, StateIsPiecewiseConstant) {
  Signal s;
  s.states = {{-1'000'000, SignalState::kGreen}, {500'000, SignalState::kYellow}, {2'000'000, SignalState::kRed}};
  EXPECT_EQ(s.state_at(-2'000'000), SignalState::kUnknown);
  EXPECT_EQ(s.state_at(0), SignalState::kGreen);
  EXPECT_EQ(s.state_at(500'000), SignalState::kYellow);
  EXPECT_EQ(s.state_at(3'999'999), SignalState::kRed);
}

TEST(Marking, MixedLinesForbidCrossingFromTheSolidSide) {
  EXPECT_TRUE(crossing_forbidden(MarkingType::kSolid, true));
  EXPECT_TRUE(crossing_forbidden(MarkingType::kRoadEdge, false));
  EXPECT_FALSE(crossing_forbidden(MarkingType::kDashed, true));
  EXPECT_TRUE(crossing_forbidden(MarkingType::kSolidDashed, true));
  EXPECT_FALSE(crossing_forbidden(MarkingType::kSolidDashed, false));
  EXPECT_FALSE(crossing_forbidden(MarkingType::kDashedSolid, true));
  EXPECT_TRUE(crossing_forbidden(MarkingType::kDashedSolid, false));
}

TEST(Enums, NamesRoundTrip) {
  for (auto m : {MarkingType::kNone, MarkingType::kDashed, MarkingType::kSolid, MarkingType::kDoubleSolid,
                 MarkingType::kDoubleDashed, MarkingType::kSolidDashed, MarkingType::kDashedSolid,
                 MarkingType::kBottsDots, MarkingType::kRoadEdge})
    EXPECT_EQ(marking_type_from_string(to_string(m)), m);
  for (auto c : {AgentClass::kVehicle, AgentClass::kPedestrian, AgentClass::kCyclist, AgentClass::kStaticObstacle})
    EXPECT_EQ(agent_class_from_string(to_string(c)), c);
  for (auto s : {SignalState::kRed, SignalState::kYellow, SignalState::kGreen, SignalState::kOff, SignalState::kUnknown})
    EXPECT_EQ(signal_state_from_string(to_string(s)), s);
  EXPECT_FALSE(marking_type_from_string("Solid").has_value());
}

TEST(Prediction, ConstantVelocityCoversTheHorizon) {
  const auto t = constant_velocity_prediction({{1, 2}, std::numbers::pi / 2}, 2.0, 4'000'000, 500'000);
  ASSERT_EQ(t.size(), 9u);
  EXPECT_EQ(t.t_us.back(), 4'000'000);
  EXPECT_NEAR(t.pose.back().position.y(), 10.0, 1e-12);
  EXPECT_NEAR(t.pose.back().position.x(), 1.0, 1e-12);
}

TEST(Scene, SortAndFind) {
  Scene s;
  s.agents.push_back({.id = "b"});
  s.agents.push_back({.id = "a"});
  s.map.lanes.push_back({.id = "l2"});
  s.map.lanes.push_back({.id = "l1"});
  sort_by_id(s);
  EXPECT_EQ(s.agents.front().id, "a");
  ASSERT_NE(s.map.find_lane("l2"), nullptr);
  EXPECT_EQ(s.map.find_lane("l2")->id, "l2");
  EXPECT_EQ(s.map.find_lane("nope"), nullptr);
  EXPECT_EQ(s.find_agent("b")->id, "b");
}
