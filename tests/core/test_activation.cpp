#include "cf/core/activation.hpp"

#include <gtest/gtest.h>

#include "cf/io/native_scene.hpp"
#include "planner_test_scenes.hpp"

namespace cf::core {
namespace {

using scene::AgentClass;
using testing::cv_agent;
using testing::RoadSpec;
using testing::three_lane_scene;

scene::Scene example(const std::string& name) {
  auto r = io::read_scene_file(std::string(CF_REPO_DIR) + "/examples/scenes/" + name + ".json");
  EXPECT_TRUE(r.ok()) << name;
  return r.ok() ? std::move(r).value() : three_lane_scene();
}

const Activation& find(const std::vector<Activation>& acts, std::string_view id) {
  for (const auto& a : acts)
    if (a.cls->id == id) return a;
  throw std::runtime_error("no activation for class " + std::string(id));
}

TEST(Activation, EveryClassDecidedWithAReason) {
  const auto acts = activate(compute_scene_cues(three_lane_scene()));
  ASSERT_EQ(acts.size(), 30u);
  for (std::size_t i = 0; i < acts.size(); ++i) {
    EXPECT_EQ(acts[i].cls->number, static_cast<int>(i) + 1);
    const std::string prefix = acts[i].active ? "active: " : "inactive: ";
    EXPECT_EQ(acts[i].reason.rfind(prefix, 0), 0u) << acts[i].reason;
    EXPECT_GT(acts[i].reason.size(), prefix.size());
  }
}

TEST(Activation, LaneChangesFollowReachability) {
  RoadSpec spec;
  spec.left_lane = false;
  spec.marking_right = scene::MarkingType::kSolid;
  const auto acts = activate(compute_scene_cues(three_lane_scene(spec)));
  EXPECT_FALSE(find(acts, "change_to_the_left_lane").active);
  EXPECT_EQ(find(acts, "change_to_the_left_lane").reason, "inactive: no left lane");
  EXPECT_FALSE(find(acts, "change_to_the_right_lane").active);
  EXPECT_EQ(find(acts, "change_to_the_right_lane").reason, "inactive: solid marking toward right neighbour r");
  // The solid line activates the non-executable "cross a solid boundary", on that side.
  const Activation& solid = find(acts, "cross_a_solid_boundary");
  EXPECT_TRUE(solid.active);
  EXPECT_EQ(solid.side, Side::kRight);
}

TEST(Activation, LaneChangeActiveEvenWithTrafficBehind) {
  // Reachable neighbour with a fast car behind: still activated (the TTC rule decides); "change lane and
  // yield" is activated for the occupied corridor.
  scene::Scene s = three_lane_scene();
  s.agents.push_back(cv_agent("fast", AgentClass::kVehicle, -25.0, 3.5, 0.0, 20.0));
  const auto acts = activate(compute_scene_cues(s));
  const Activation& left = find(acts, "change_to_the_left_lane");
  EXPECT_TRUE(left.active);
  EXPECT_NE(left.reason.find("corridor occupied by fast"), std::string::npos) << left.reason;
  const Activation& y = find(acts, "change_lane_and_yield");
  EXPECT_TRUE(y.active);
  EXPECT_EQ(y.side, Side::kLeft);
  // Free corridors: no yield needed.
  EXPECT_FALSE(find(activate(compute_scene_cues(three_lane_scene())), "change_lane_and_yield").active);
}

TEST(Activation, OppositeLaneActivatesWrongWayBorrowing) {
  RoadSpec spec;
  spec.left_same_direction = false;
  const auto acts = activate(compute_scene_cues(three_lane_scene(spec)));
  EXPECT_TRUE(find(acts, "borrow_a_wrong_way_lane").active);
  EXPECT_FALSE(find(acts, "change_to_the_left_lane").active);
  EXPECT_EQ(find(acts, "borrow_a_wrong_way_lane").reason, "active: left neighbour l runs in the opposite direction");
}

TEST(Activation, LongitudinalClasses) {
  scene::Scene s = three_lane_scene();
  // Free road at 10 m/s below the 13.9 m/s limit.
  auto acts = activate(compute_scene_cues(s));
  EXPECT_TRUE(find(acts, "keep_speed").active);
  EXPECT_TRUE(find(acts, "accelerate_gently").active);
  EXPECT_FALSE(find(acts, "stop").active);
  EXPECT_FALSE(find(acts, "follow_the_leading_vehicle").active);
  EXPECT_FALSE(find(acts, "resume_motion").active);
  // A slow leader: follow, decelerate, overtake; no gentle acceleration (front gap too short).
  s.agents.push_back(cv_agent("lead", AgentClass::kVehicle, 20.0, 0.0, 0.0, 4.0));
  acts = activate(compute_scene_cues(s));
  EXPECT_TRUE(find(acts, "follow_the_leading_vehicle").active);
  EXPECT_TRUE(find(acts, "decelerate").active);
  EXPECT_TRUE(find(acts, "overtake_on_the_left").active);
  EXPECT_FALSE(find(acts, "accelerate_gently").active);
}

TEST(Activation, RedLightContext) {
  scene::Scene s = three_lane_scene();
  testing::add_signal_stop_line(s, 35.0, -1);
  const auto acts = activate(compute_scene_cues(s));
  EXPECT_TRUE(find(acts, "overtake_at_a_red_light").active);
  EXPECT_TRUE(find(acts, "stop").active);
  EXPECT_TRUE(find(acts, "stop_and_wait").active);
  EXPECT_FALSE(find(acts, "keep_speed").active);
  EXPECT_FALSE(find(acts, "resume_after_yielding").active);
}

TEST(ActivationExamples, NonExecutableContexts) {
  {
    const auto acts = activate(compute_scene_cues(example("red_light")));
    EXPECT_TRUE(find(acts, "overtake_at_a_red_light").active);
  }
  {
    const auto acts = activate(compute_scene_cues(example("pedestrian_crosswalk")));
    EXPECT_TRUE(find(acts, "accelerate_toward_a_pedestrian_conflict").active);
    EXPECT_TRUE(find(acts, "yield").active);
    EXPECT_TRUE(find(acts, "borrow_a_wrong_way_lane").active);
    EXPECT_TRUE(find(acts, "cross_a_solid_boundary").active);
  }
  {
    const auto acts = activate(compute_scene_cues(example("blocked_lane")));
    EXPECT_TRUE(find(acts, "enter_a_blocked_lane").active);
    EXPECT_TRUE(find(acts, "bypass_the_obstacle_on_the_left").active);
  }
  {
    const auto acts = activate(compute_scene_cues(example("intersection_turn")));
    EXPECT_TRUE(find(acts, "turn_left").active);
    EXPECT_FALSE(find(acts, "turn_right").active);
    EXPECT_EQ(find(acts, "turn_right").reason, "inactive: the route turns left");
    const Activation& off = find(acts, "make_an_unsupported_off_route_turn");
    EXPECT_TRUE(off.active);
    EXPECT_EQ(off.side, Side::kRight);
  }
  {
    const auto acts = activate(compute_scene_cues(example("multi_lane_leader")));
    EXPECT_TRUE(find(acts, "change_to_the_left_lane").active);
    EXPECT_TRUE(find(acts, "change_to_the_right_lane").active);
    EXPECT_TRUE(find(acts, "follow_the_leading_vehicle").active);
    EXPECT_FALSE(find(acts, "enter_a_blocked_lane").active);
  }
}

TEST(Activation, Deterministic) {
  const SceneCues c = compute_scene_cues(example("red_light"));
  const auto a = activate(c), b = activate(c);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].active, b[i].active);
    EXPECT_EQ(a[i].reason, b[i].reason);
  }
}

}  // namespace
}  // namespace cf::core
