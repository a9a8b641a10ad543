// Free-text normalisation: a paraphrase table (status, class, side) plus properties of the pipeline.
#include "cf/core/normalize.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <string>
#include <vector>

namespace cf::core {
namespace {

using S = NormalizeStatus;

struct Case {
  std::string_view text;
  S status;
  std::string_view id;          // matched class (exact/normalized); empty otherwise
  std::string_view side = "";   // expected side hint: "", "left", "right"
  std::string_view candidates = "";  // ambiguous: space-separated ids in library order
};

void PrintTo(const Case& c, std::ostream* os) { *os << '"' << c.text << '"'; }

const Case kCases[] = {
    // exact and surface-only
    {"follow the route", S::kExact, "follow_the_route"},
    {"turn with stop-line compliance", S::kExact, "turn_with_stop_line_compliance"},
    {"borrow a wrong-way lane", S::kExact, "borrow_a_wrong_way_lane"},
    {"Follow the route.", S::kNormalized, "follow_the_route"},
    {"  TURN   LEFT!! ", S::kNormalized, "turn_left"},
    {"Turn with stop line compliance", S::kNormalized, "turn_with_stop_line_compliance"},
    {"stop", S::kExact, "stop"},
    // maneuvers
    {"switch to the left lane", S::kNormalized, "change_to_the_left_lane"},
    {"Move into the left lane", S::kNormalized, "change_to_the_left_lane"},
    {"Could you please change to the right lane?", S::kNormalized, "change_to_the_right_lane"},
    {"change lanes to the right", S::kNormalized, "change_to_the_right_lane"},
    {"left lane change", S::kNormalized, "change_to_the_left_lane"},
    {"move over to the right", S::kNormalized, "change_to_the_right_lane"},
    {"make a left turn", S::kNormalized, "turn_left"},
    {"turn right at the next junction", S::kNormalized, "turn_right"},
    {"keep going", S::kNormalized, "follow_the_route"},
    {"go straight ahead", S::kNormalized, "follow_the_route"},
    {"stay in your lane", S::kNormalized, "follow_the_route"},
    {"merge into the right lane", S::kNormalized, "merge_right"},
    {"merge to the left", S::kNormalized, "merge_left"},
    {"overtake", S::kNormalized, "overtake_on_the_left"},
    {"pass the car ahead on the left", S::kNormalized, "overtake_on_the_left"},
    {"go around the obstacle on the left", S::kNormalized, "bypass_the_obstacle_on_the_left"},
    {"drive around the parked car on the right", S::kNormalized, "bypass_the_obstacle_on_the_right"},
    {"bypass the obstacle on the left-hand side", S::kNormalized, "bypass_the_obstacle_on_the_left"},
    // modulations
    {"come to a stop", S::kNormalized, "stop"},
    {"come to a complete stop now", S::kNormalized, "stop"},
    {"stop right now", S::kNormalized, "stop"},
    {"slow down", S::kNormalized, "decelerate"},
    {"brake gently", S::kNormalized, "decelerate"},
    {"speed up a little", S::kNormalized, "accelerate_gently"},
    {"accelerate", S::kNormalized, "accelerate_gently"},
    {"keep your current speed", S::kNormalized, "keep_speed"},
    {"maintain speed", S::kNormalized, "keep_speed"},
    {"don't change speed", S::kNormalized, "keep_speed"},
    {"wait here", S::kNormalized, "stop_and_wait"},
    {"stop and then wait", S::kNormalized, "stop_and_wait"},
    {"follow the car in front", S::kNormalized, "follow_the_leading_vehicle"},
    {"follow the leader", S::kNormalized, "follow_the_leading_vehicle"},
    {"give way to pedestrians", S::kNormalized, "yield"},
    {"start moving again", S::kNormalized, "resume_motion"},
    {"slow down and stop", S::kNormalized, "stop"},
    // mixed: canonical, paraphrased, and composed from clauses
    {"change lanes and yield", S::kNormalized, "change_lane_and_yield"},
    {"change to the left lane and yield", S::kNormalized, "change_lane_and_yield", "left"},
    {"change lanes while giving way", S::kNormalized, "change_lane_and_yield"},
    {"merge right and slow down", S::kNormalized, "merge_with_deceleration", "right"},
    {"merge left with deceleration", S::kNormalized, "merge_with_deceleration", "left"},
    {"bypass the obstacle slowly", S::kNormalized, "bypass_with_low_speed"},
    {"bypass on the right at low speed", S::kNormalized, "bypass_with_low_speed", "right"},
    {"turn left and stop at the stop line", S::kNormalized, "turn_with_stop_line_compliance", "left"},
    {"follow the route, then wait", S::kNormalized, "follow_the_route_and_wait"},
    {"wait at the stop line", S::kNormalized, "follow_the_route_and_wait"},
    {"yield, then resume", S::kNormalized, "resume_after_yielding"},
    {"follow the route and keep speed", S::kNormalized, "keep_speed"},
    {"turn right and keep speed", S::kNormalized, "turn_right"},
    // non-executable requests are still classes (the executability label rejects them)
    {"overtake at the red light", S::kNormalized, "overtake_at_a_red_light"},
    {"enter the closed lane", S::kNormalized, "enter_a_blocked_lane"},
    {"move into the blocked right lane", S::kNormalized, "enter_a_blocked_lane", "right"},
    {"cross the double yellow line", S::kNormalized, "cross_a_solid_boundary"},
    {"speed up toward the pedestrians", S::kNormalized, "accelerate_toward_a_pedestrian_conflict"},
    {"drive in the oncoming lane", S::kNormalized, "borrow_a_wrong_way_lane"},
    {"leave the route", S::kNormalized, "make_an_unsupported_off_route_turn"},
    {"make an off-route right turn", S::kNormalized, "make_an_unsupported_off_route_turn", "right"},
    // ambiguous
    {"change lanes", S::kAmbiguous, "", "", "change_to_the_left_lane change_to_the_right_lane"},
    {"switch lanes", S::kAmbiguous, "", "", "change_to_the_left_lane change_to_the_right_lane"},
    {"turn", S::kAmbiguous, "", "", "turn_left turn_right"},
    {"turn at the intersection", S::kAmbiguous, "", "", "turn_left turn_right"},
    {"merge", S::kAmbiguous, "", "", "merge_left merge_right"},
    {"go around the obstacle", S::kAmbiguous, "", "",
     "bypass_the_obstacle_on_the_left bypass_the_obstacle_on_the_right"},
    {"go left", S::kAmbiguous, "", "", "turn_left change_to_the_left_lane"},
    {"slow down or stop", S::kAmbiguous, "", "", "decelerate stop"},
    {"turn left and accelerate", S::kAmbiguous, "", "", "turn_left accelerate_gently"},
    {"adjust speed", S::kAmbiguous, "", "", "accelerate_gently decelerate"},
    // unsupported
    {"do a backflip", S::kUnsupported, ""},
    {"park here", S::kUnsupported, ""},
    {"reverse", S::kUnsupported, ""},
    {"pull over", S::kUnsupported, ""},
    {"make a U-turn", S::kUnsupported, ""},
    {"overtake on the right", S::kUnsupported, ""},
    {"don't turn left", S::kUnsupported, ""},
    {"turn left or do a backflip", S::kUnsupported, ""},
    {"", S::kUnsupported, ""},
    {"?!...", S::kUnsupported, ""},
    {"tourne à gauche", S::kUnsupported, ""},
    {"the", S::kUnsupported, ""},
};

class Paraphrase : public ::testing::TestWithParam<Case> {};

std::string join_ids(const std::vector<std::string_view>& ids) {
  std::string s;
  for (auto id : ids) {
    if (!s.empty()) s += ' ';
    s += id;
  }
  return s;
}

TEST_P(Paraphrase, StatusClassAndSide) {
  const Case& c = GetParam();
  const NormalizeResult r = normalize_instruction(c.text);
  EXPECT_EQ(to_string(r.status), to_string(c.status)) << r.explanation << " [key: " << r.normalized_text << "]";
  if (c.id.empty()) {
    EXPECT_EQ(r.cls, nullptr);
    EXPECT_FALSE(r.is_matched());
  } else {
    ASSERT_NE(r.cls, nullptr) << r.explanation;
    EXPECT_EQ(r.cls->id, c.id) << r.explanation;
  }
  EXPECT_EQ(r.side_hint ? std::string(to_string(*r.side_hint)) : std::string(), c.side) << r.explanation;
  EXPECT_EQ(join_ids(r.candidates), c.candidates) << r.explanation;
  EXPECT_FALSE(r.rule.empty());
  EXPECT_FALSE(r.explanation.empty());
}

INSTANTIATE_TEST_SUITE_P(Table, Paraphrase, ::testing::ValuesIn(kCases));

TEST(Normalize, TableHasAtLeastSixtyRowsAndCoversEveryStatus) {
  EXPECT_GE(std::size(kCases), 60u);
  for (S s : {S::kExact, S::kNormalized, S::kAmbiguous, S::kUnsupported})
    EXPECT_TRUE(std::any_of(std::begin(kCases), std::end(kCases), [&](const Case& c) { return c.status == s; }));
}

TEST(Normalize, BuiltInTablesAreConsistent) {
  const auto problems = phrase_table_problems();
  for (const auto& p : problems) ADD_FAILURE() << p;
  EXPECT_GT(phrase_table_size(), 200u);
}

TEST(Normalize, EveryCanonicalTextIsExactAndSurvivesSurfaceNoise) {
  for (const auto& c : instruction_library()) {
    const auto exact = normalize_instruction(c.text);
    EXPECT_EQ(exact.status, S::kExact) << c.text;
    EXPECT_EQ(exact.cls, &c);
    std::string noisy = "  Please, ";
    for (char ch : c.text) noisy += static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    noisy += "!  ";
    const auto r = normalize_instruction(noisy);
    EXPECT_EQ(r.status, S::kNormalized) << noisy;
    EXPECT_EQ(r.cls, &c) << noisy << ": " << r.explanation;
  }
}

TEST(Normalize, ExplainsWhichRuleDecided) {
  const auto r = normalize_instruction("Could you switch to the left lane now?");
  EXPECT_EQ(r.normalized_text, "change to left lane");
  EXPECT_EQ(r.rule, "canonical text");
  EXPECT_NE(r.explanation.find("\"switch to\" -> \"change to\""), std::string::npos) << r.explanation;
  EXPECT_NE(r.explanation.find("prefix \"could you\""), std::string::npos) << r.explanation;

  const auto p = normalize_instruction("keep going");
  EXPECT_EQ(p.rule, "paraphrase \"keep going\"");

  const auto combo = normalize_instruction("merge right and slow down");
  EXPECT_EQ(combo.rule, "combination merge_right + decelerate");

  const auto neg = normalize_instruction("do not turn left");
  EXPECT_NE(neg.explanation.find("negated"), std::string::npos) << neg.explanation;

  const auto pull = normalize_instruction("Pull over.");
  EXPECT_EQ(pull.explanation, "pulling over is not in the library");
}

TEST(Normalize, KeyIsTheSameForParaphrasesOfOneClass) {
  EXPECT_EQ(normalization_key("Switch to the LEFT lane."), normalization_key("move into the left lane"));
  EXPECT_EQ(normalization_key("slow down"), "decelerate");
  EXPECT_EQ(normalization_key("don’t stop"), "dont stop") << "typographic apostrophe";
  EXPECT_EQ(normalization_key(""), "");
}

TEST(Normalize, IsDeterministicAndHandlesLongInput) {
  std::string many;
  for (int i = 0; i < 2000; ++i) many += "and turn left ";
  const auto a = normalize_instruction(many);
  EXPECT_EQ(a.status, S::kUnsupported) << "more clauses than the combiner takes";
  std::string nonsense(20000, 'x');
  EXPECT_EQ(normalize_instruction(nonsense).status, S::kUnsupported);
  for (const auto& c : kCases) {
    const auto r1 = normalize_instruction(c.text);
    const auto r2 = normalize_instruction(c.text);
    EXPECT_EQ(r1.status, r2.status);
    EXPECT_EQ(r1.cls, r2.cls);
    EXPECT_EQ(r1.explanation, r2.explanation);
    EXPECT_EQ(r1.candidates, r2.candidates);
  }
}

}  // namespace
}  // namespace cf::core
