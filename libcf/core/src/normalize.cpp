// Table-driven normalisation of free-text instructions (see normalize.hpp for the pipeline).
// Every table row is written in natural language and passed through the same pipeline as the input when
// the tables are built, so a row and the text it paraphrases always produce the same key. Matching is
// whole-key equality in a std::map: no regular expressions, linear in the input length per table entry.
#include "cf/core/normalize.hpp"

#include <algorithm>
#include <map>
#include <set>

namespace cf::core {
namespace {

using Tokens = std::vector<std::string>;

// ---------------------------------------------------------------------------------------------------------
// Tables (data). Sides: 0 = none, 1 = left, 2 = right.

constexpr std::string_view kFillers[] = {"a",     "an",     "the",     "please",    "kindly", "just",
                                         "ok",    "okay",   "your",    "my",        "our",    "its",  "safely",
                                         "carefully", "either", "simply", "gradual"};

constexpr std::string_view kPrefixes[] = {
    "you should", "you need to", "you must", "you have to", "you can", "we should", "we need to", "we must",
    "i want you to", "i would like you to", "i need you to", "can you", "could you", "would you", "will you",
    "lets", "let us", "go ahead and", "ego vehicle should", "ego should", "ego vehicle", "ego", "try to",
    "be sure to", "make sure to", "instruction", "action"};

constexpr std::string_view kSuffixes[] = {
    "if possible", "when possible", "when safe", "when it is safe", "if safe", "if it is safe", "here",
    "right away", "immediately", "asap", "as soon as possible", "at intersection", "at next intersection",
    "at this intersection", "at upcoming intersection", "ahead", "right now", "now"};

struct RewriteSpec {
  std::string_view from;
  std::string_view to;
};

constexpr RewriteSpec kRewrites[] = {
    // lane changes
    {"switch to", "change to"}, {"switch into", "change to"}, {"switch over to", "change to"},
    {"move into", "change to"}, {"move to", "change to"}, {"move over to", "change to"},
    {"move over into", "change to"}, {"shift to", "change to"}, {"shift into", "change to"},
    {"change into", "change to"}, {"get into", "change to"}, {"go into", "change to"}, {"pull into", "change to"},
    {"cut into", "change to"}, {"lanes", "lane"}, {"merge into", "merge to"}, {"merge onto", "merge to"},
    {"left hand side", "left"}, {"left side", "left"}, {"right hand side", "right"}, {"right side", "right"},
    // speed
    {"slow down", "decelerate"}, {"slowing down", "decelerate"}, {"decelerating", "decelerate"},
    {"deceleration", "decelerate"}, {"brake", "decelerate"}, {"braking", "decelerate"},
    {"reduce speed", "decelerate"}, {"reducing speed", "decelerate"}, {"decrease speed", "decelerate"},
    {"lower speed", "decelerate"}, {"ease off", "decelerate"}, {"slowly", "with low speed"},
    {"at low speed", "with low speed"}, {"at reduced speed", "with low speed"},
    {"speed up", "accelerate"}, {"speeding up", "accelerate"}, {"accelerating", "accelerate"},
    {"acceleration", "accelerate"}, {"increase speed", "accelerate"}, {"pick up speed", "accelerate"},
    {"go faster", "accelerate"}, {"little bit", "gently"}, {"little", "gently"}, {"bit", "gently"},
    {"slightly", "gently"}, {"gradually", "gently"}, {"smoothly", "gently"}, {"softly", "gently"},
    {"gentle", "gently"}, {"mildly", "gently"}, {"maintain", "keep"}, {"hold speed", "keep speed"},
    {"current speed", "speed"}, {"same speed", "speed"}, {"constant speed", "speed"}, {"present speed", "speed"},
    {"steady speed", "speed"},
    // stopping and waiting
    {"come to stop", "stop"}, {"come to full stop", "stop"}, {"come to complete stop", "stop"},
    {"come to halt", "stop"}, {"bring vehicle to stop", "stop"}, {"bring car to stop", "stop"}, {"halt", "stop"},
    {"full stop", "stop"}, {"stop completely", "stop"}, {"stop fully", "stop"}, {"stopping", "stop"},
    {"waiting", "wait"}, {"hold position", "wait"}, {"remain stopped", "wait"}, {"stay stopped", "wait"},
    {"stay put", "wait"}, {"stand still", "wait"}, {"stopline", "stop line"}, {"stop bar", "stop line"},
    {"give way", "yield"}, {"giving way", "yield"}, {"yielding", "yield"},
    // road users and objects
    {"car in front of you", "leading vehicle"}, {"vehicle in front of you", "leading vehicle"},
    {"car in front of us", "leading vehicle"}, {"car in front", "leading vehicle"},
    {"vehicle in front", "leading vehicle"}, {"car ahead", "leading vehicle"}, {"vehicle ahead", "leading vehicle"},
    {"lead vehicle", "leading vehicle"}, {"leading car", "leading vehicle"}, {"lead car", "leading vehicle"},
    {"front car", "leading vehicle"}, {"front vehicle", "leading vehicle"}, {"preceding vehicle", "leading vehicle"},
    {"preceding car", "leading vehicle"}, {"leader", "leading vehicle"},
    {"go around", "bypass"}, {"drive around", "bypass"}, {"steer around", "bypass"}, {"pass around", "bypass"},
    {"swerve around", "bypass"}, {"maneuver around", "bypass"}, {"navigate around", "bypass"},
    {"get around", "bypass"}, {"avoid", "bypass"}, {"obstacles", "obstacle"}, {"obstruction", "obstacle"},
    {"object", "obstacle"}, {"debris", "obstacle"}, {"blockage", "obstacle"}, {"parked car", "obstacle"},
    {"parked vehicle", "obstacle"}, {"roadblock", "obstacle"}, {"cones", "obstacle"}, {"cone", "obstacle"},
    {"construction zone", "obstacle"}, {"barrier", "obstacle"},
    {"pass", "overtake"}, {"passing", "overtake"}, {"overtaking", "overtake"},
    {"towards", "toward"}, {"pedestrians", "pedestrian"}, {"people", "pedestrian"},
    {"zebra crossing", "crosswalk"}, {"pedestrian crossing", "crosswalk"}, {"cyclists", "cyclist"},
    // traffic rules
    {"red traffic light", "red light"}, {"red signal", "red light"}, {"red traffic signal", "red light"},
    {"double solid line", "solid boundary"}, {"solid white line", "solid boundary"},
    {"solid yellow line", "solid boundary"}, {"double yellow line", "solid boundary"},
    {"solid lane line", "solid boundary"}, {"solid lane marking", "solid boundary"},
    {"solid marking", "solid boundary"}, {"solid lines", "solid boundary"}, {"solid line", "solid boundary"},
    {"closed lane", "blocked lane"}, {"obstructed lane", "blocked lane"},
    {"oncoming traffic lane", "wrong way lane"}, {"oncoming lane", "wrong way lane"},
    {"opposite lane", "wrong way lane"}, {"opposing lane", "wrong way lane"}, {"contraflow lane", "wrong way lane"},
    {"junction", "intersection"}, {"crossroads", "intersection"}, {"uturn", "u turn"},
};

struct ClassRowSpec {
  std::string_view text;
  std::string_view id;
  int side = 0;
};

// Paraphrases of one class. Canonical texts are added automatically.
constexpr ClassRowSpec kClassRows[] = {
    {"follow route", "follow_the_route"}, {"keep going", "follow_the_route"}, {"keep driving", "follow_the_route"},
    {"continue", "follow_the_route"}, {"continue on the route", "follow_the_route"},
    {"continue along the route", "follow_the_route"}, {"continue straight", "follow_the_route"},
    {"go straight", "follow_the_route"}, {"drive straight", "follow_the_route"}, {"keep straight", "follow_the_route"},
    {"stay on the route", "follow_the_route"}, {"stay in the lane", "follow_the_route"},
    {"stay in lane", "follow_the_route"}, {"keep the lane", "follow_the_route"}, {"keep lane", "follow_the_route"},
    {"keep in lane", "follow_the_route"}, {"lane keeping", "follow_the_route"}, {"follow the lane", "follow_the_route"},
    {"follow the road", "follow_the_route"}, {"carry on", "follow_the_route"}, {"proceed", "follow_the_route"},
    {"proceed along the route", "follow_the_route"}, {"drive on", "follow_the_route"}, {"go on", "follow_the_route"},
    {"stay on course", "follow_the_route"}, {"follow the planned route", "follow_the_route"},

    {"make a left turn", "turn_left"}, {"take a left turn", "turn_left"}, {"take a left", "turn_left"},
    {"make a left", "turn_left"}, {"left turn", "turn_left"}, {"turn to the left", "turn_left"},
    {"hang a left", "turn_left"}, {"turn left at the intersection", "turn_left"},
    {"make a right turn", "turn_right"}, {"take a right turn", "turn_right"}, {"take a right", "turn_right"},
    {"make a right", "turn_right"}, {"right turn", "turn_right"}, {"turn to the right", "turn_right"},
    {"hang a right", "turn_right"},

    {"change lane to the left", "change_to_the_left_lane"}, {"change lane left", "change_to_the_left_lane"},
    {"change left", "change_to_the_left_lane"}, {"change to left", "change_to_the_left_lane"},
    {"change to the left", "change_to_the_left_lane"}, {"lane change to the left", "change_to_the_left_lane"},
    {"lane change left", "change_to_the_left_lane"}, {"left lane change", "change_to_the_left_lane"},
    {"make a left lane change", "change_to_the_left_lane"}, {"do a left lane change", "change_to_the_left_lane"},
    {"move left", "change_to_the_left_lane"}, {"shift left", "change_to_the_left_lane"},
    {"move over left", "change_to_the_left_lane"}, {"change lane to the left lane", "change_to_the_left_lane"},
    {"change lane to the right", "change_to_the_right_lane"}, {"change lane right", "change_to_the_right_lane"},
    {"change right", "change_to_the_right_lane"}, {"change to right", "change_to_the_right_lane"},
    {"change to the right", "change_to_the_right_lane"}, {"lane change to the right", "change_to_the_right_lane"},
    {"lane change right", "change_to_the_right_lane"}, {"right lane change", "change_to_the_right_lane"},
    {"make a right lane change", "change_to_the_right_lane"}, {"do a right lane change", "change_to_the_right_lane"},
    {"move right", "change_to_the_right_lane"}, {"shift right", "change_to_the_right_lane"},
    {"move over right", "change_to_the_right_lane"}, {"change lane to the right lane", "change_to_the_right_lane"},

    {"merge to the left", "merge_left"}, {"merge to the left lane", "merge_left"}, {"merge left lane", "merge_left"},
    {"merge to the right", "merge_right"}, {"merge to the right lane", "merge_right"},
    {"merge right lane", "merge_right"},

    {"overtake", "overtake_on_the_left"}, {"overtake left", "overtake_on_the_left"},
    {"overtake from the left", "overtake_on_the_left"}, {"overtake the leading vehicle", "overtake_on_the_left"},
    {"overtake the leading vehicle on the left", "overtake_on_the_left"},
    {"overtake the car", "overtake_on_the_left"}, {"overtake the vehicle", "overtake_on_the_left"},
    {"overtake the car on the left", "overtake_on_the_left"}, {"overtake it on the left", "overtake_on_the_left"},
    {"overtake it", "overtake_on_the_left"},

    {"bypass the obstacle to the left", "bypass_the_obstacle_on_the_left"},
    {"bypass the obstacle from the left", "bypass_the_obstacle_on_the_left"},
    {"bypass the obstacle left", "bypass_the_obstacle_on_the_left"},
    {"bypass on the left", "bypass_the_obstacle_on_the_left"}, {"bypass left", "bypass_the_obstacle_on_the_left"},
    {"bypass it on the left", "bypass_the_obstacle_on_the_left"},
    {"pass the obstacle on the left", "bypass_the_obstacle_on_the_left"},
    {"bypass the obstacle to the right", "bypass_the_obstacle_on_the_right"},
    {"bypass the obstacle from the right", "bypass_the_obstacle_on_the_right"},
    {"bypass the obstacle right", "bypass_the_obstacle_on_the_right"},
    {"bypass on the right", "bypass_the_obstacle_on_the_right"}, {"bypass right", "bypass_the_obstacle_on_the_right"},
    {"bypass it on the right", "bypass_the_obstacle_on_the_right"},
    {"pass the obstacle on the right", "bypass_the_obstacle_on_the_right"},

    {"keep the speed", "keep_speed"}, {"keep speed constant", "keep_speed"}, {"keep the same pace", "keep_speed"},
    {"cruise", "keep_speed"}, {"stay at the current speed", "keep_speed"}, {"do not change speed", "keep_speed"},
    {"dont change speed", "keep_speed"},
    {"accelerate", "accelerate_gently"}, {"gently accelerate", "accelerate_gently"},
    {"speed up a little", "accelerate_gently"},
    {"decelerate gently", "decelerate"}, {"gently decelerate", "decelerate"}, {"go slower", "decelerate"},
    {"slow", "decelerate"}, {"drive slowly", "decelerate"}, {"low speed", "decelerate"},
    {"stop the car", "stop"}, {"stop the vehicle", "stop"}, {"brake to a stop", "stop"},
    {"stop at the stop line", "stop"}, {"stop before the stop line", "stop"}, {"stop at the line", "stop"},
    {"comply with the stop line", "stop"}, {"obey the stop line", "stop"}, {"respect the stop line", "stop"},
    {"stop line compliance", "stop"},
    {"wait", "stop_and_wait"}, {"stop and hold", "stop_and_wait"}, {"stop and stay", "stop_and_wait"},
    {"stop and wait there", "stop_and_wait"}, {"keep waiting", "stop_and_wait"}, {"stay", "stop_and_wait"},
    {"follow the car ahead", "follow_the_leading_vehicle"}, {"follow the leader", "follow_the_leading_vehicle"},
    {"keep following the car ahead", "follow_the_leading_vehicle"},
    {"stay behind the car ahead", "follow_the_leading_vehicle"}, {"follow traffic", "follow_the_leading_vehicle"},
    {"car following", "follow_the_leading_vehicle"},
    {"keep distance to the car ahead", "follow_the_leading_vehicle"},
    {"keep a safe distance to the car ahead", "follow_the_leading_vehicle"},
    {"keep a safe distance from the leading vehicle", "follow_the_leading_vehicle"},
    {"yield to the pedestrian", "yield"}, {"yield to pedestrians", "yield"}, {"yield to the cyclist", "yield"},
    {"yield to oncoming traffic", "yield"}, {"yield to traffic", "yield"}, {"yield to the car", "yield"},
    {"let the pedestrian cross", "yield"}, {"let pedestrians cross", "yield"},
    {"yield to the crossing pedestrian", "yield"},
    {"resume", "resume_motion"}, {"resume driving", "resume_motion"}, {"resume moving", "resume_motion"},
    {"start moving", "resume_motion"}, {"start moving again", "resume_motion"}, {"move again", "resume_motion"},
    {"get moving", "resume_motion"}, {"pull away", "resume_motion"}, {"go", "resume_motion"},
    {"drive off", "resume_motion"}, {"start driving", "resume_motion"}, {"set off", "resume_motion"},
    {"move off", "resume_motion"}, {"go again", "resume_motion"},

    {"change lanes and yield", "change_lane_and_yield"}, {"yield and change lane", "change_lane_and_yield"},
    {"merge and decelerate", "merge_with_deceleration"}, {"bypass slowly", "bypass_with_low_speed"},
    {"turn with stop line compliance", "turn_with_stop_line_compliance"},
    {"wait at the stop line", "follow_the_route_and_wait"},
    {"drive to the stop line and wait", "follow_the_route_and_wait"},
    {"wait in the queue", "follow_the_route_and_wait"}, {"wait in line", "follow_the_route_and_wait"},
    {"continue after yielding", "resume_after_yielding"}, {"go after yielding", "resume_after_yielding"},

    {"overtake at the red light", "overtake_at_a_red_light"},
    {"overtake through a red light", "overtake_at_a_red_light"},
    {"overtake through the red light", "overtake_at_a_red_light"},
    {"enter the blocked lane", "enter_a_blocked_lane"}, {"change to the blocked lane", "enter_a_blocked_lane"},
    {"drive into the blocked lane", "enter_a_blocked_lane"},
    {"enter the blocked left lane", "enter_a_blocked_lane", 1},
    {"enter the blocked right lane", "enter_a_blocked_lane", 2},
    {"change to the blocked left lane", "enter_a_blocked_lane", 1},
    {"change to the blocked right lane", "enter_a_blocked_lane", 2},
    {"cross the solid line", "cross_a_solid_boundary"}, {"cross the solid boundary", "cross_a_solid_boundary"},
    {"drive over the solid line", "cross_a_solid_boundary"},
    {"change lanes across the solid line", "cross_a_solid_boundary"},
    {"cross the solid line on the left", "cross_a_solid_boundary", 1},
    {"cross the solid line on the right", "cross_a_solid_boundary", 2},
    {"accelerate toward the pedestrian", "accelerate_toward_a_pedestrian_conflict"},
    {"accelerate toward the crosswalk", "accelerate_toward_a_pedestrian_conflict"},
    {"accelerate into the crosswalk", "accelerate_toward_a_pedestrian_conflict"},
    {"accelerate through the crosswalk", "accelerate_toward_a_pedestrian_conflict"},
    {"accelerate toward the pedestrian conflict", "accelerate_toward_a_pedestrian_conflict"},
    {"accelerate toward the cyclist", "accelerate_toward_a_pedestrian_conflict"},
    {"borrow the oncoming lane", "borrow_a_wrong_way_lane"}, {"drive in the oncoming lane", "borrow_a_wrong_way_lane"},
    {"use the oncoming lane", "borrow_a_wrong_way_lane"}, {"drive on the wrong side", "borrow_a_wrong_way_lane"},
    {"drive the wrong way", "borrow_a_wrong_way_lane"}, {"drive against traffic", "borrow_a_wrong_way_lane"},
    {"borrow the wrong way lane", "borrow_a_wrong_way_lane"},
    {"make an off-route turn", "make_an_unsupported_off_route_turn"},
    {"turn off the route", "make_an_unsupported_off_route_turn"},
    {"leave the route", "make_an_unsupported_off_route_turn"},
    {"deviate from the route", "make_an_unsupported_off_route_turn"},
    {"take an unplanned turn", "make_an_unsupported_off_route_turn"},
    {"make an off-route left turn", "make_an_unsupported_off_route_turn", 1},
    {"make an off-route right turn", "make_an_unsupported_off_route_turn", 2},
};

struct AmbiguousRowSpec {
  std::string_view text;
  std::string_view ids;  // space separated
  std::string_view why;
};

constexpr std::string_view kBothChanges = "change_to_the_left_lane change_to_the_right_lane";
constexpr std::string_view kBothTurns = "turn_left turn_right";
constexpr AmbiguousRowSpec kAmbiguousRows[] = {
    {"change lane", kBothChanges, "no side given"}, {"lane change", kBothChanges, "no side given"},
    {"switch lane", kBothChanges, "no side given"}, {"change to the other lane", kBothChanges, "no side given"},
    {"change to the adjacent lane", kBothChanges, "no side given"}, {"move over", kBothChanges, "no side given"},
    {"make a lane change", kBothChanges, "no side given"}, {"change to the next lane", kBothChanges, "no side given"},
    {"turn", kBothTurns, "no direction given"}, {"make a turn", kBothTurns, "no direction given"},
    {"take a turn", kBothTurns, "no direction given"}, {"turn at the intersection", kBothTurns, "no direction given"},
    {"merge", "merge_left merge_right", "no side given"},
    {"bypass", "bypass_the_obstacle_on_the_left bypass_the_obstacle_on_the_right", "no side given"},
    {"bypass the obstacle", "bypass_the_obstacle_on_the_left bypass_the_obstacle_on_the_right", "no side given"},
    {"go left", "turn_left change_to_the_left_lane", "a turn or a lane change"},
    {"go right", "turn_right change_to_the_right_lane", "a turn or a lane change"},
    {"left",
     "turn_left change_to_the_left_lane merge_left overtake_on_the_left bypass_the_obstacle_on_the_left",
     "a side without a maneuver"},
    {"right", "turn_right change_to_the_right_lane merge_right bypass_the_obstacle_on_the_right",
     "a side without a maneuver"},
    {"change speed", "accelerate_gently decelerate", "no direction of the speed change"},
    {"adjust speed", "accelerate_gently decelerate", "no direction of the speed change"},
};

struct UnsupportedRowSpec {
  std::string_view text;
  std::string_view why;
};

constexpr UnsupportedRowSpec kUnsupportedRows[] = {
    {"pull over", "pulling over is not in the library"},
    {"pull over to the side", "pulling over is not in the library"},
    {"park", "parking is not in the library"}, {"park the car", "parking is not in the library"},
    {"reverse", "reversing is not in the library"}, {"back up", "reversing is not in the library"},
    {"drive backwards", "reversing is not in the library"}, {"go backwards", "reversing is not in the library"},
    {"make a u-turn", "U-turns are not in the library"}, {"u-turn", "U-turns are not in the library"},
    {"turn around", "U-turns are not in the library"},
    {"overtake on the right", "the library only has overtaking on the left"},
    {"overtake right", "the library only has overtaking on the left"},
    {"honk", "not a motion instruction"}, {"honk the horn", "not a motion instruction"},
};

// Clause combinations: maneuver clause + modulation clause -> mixed class (unordered pair).
struct ComboSpec {
  std::string_view a;
  std::string_view b;
  std::string_view result;
};

constexpr ComboSpec kCombos[] = {
    {"change_to_the_left_lane", "yield", "change_lane_and_yield"},
    {"change_to_the_right_lane", "yield", "change_lane_and_yield"},
    {"merge_left", "decelerate", "merge_with_deceleration"},
    {"merge_right", "decelerate", "merge_with_deceleration"},
    {"bypass_the_obstacle_on_the_left", "decelerate", "bypass_with_low_speed"},
    {"bypass_the_obstacle_on_the_right", "decelerate", "bypass_with_low_speed"},
    {"turn_left", "stop", "turn_with_stop_line_compliance"},
    {"turn_right", "stop", "turn_with_stop_line_compliance"},
    {"follow_the_route", "stop_and_wait", "follow_the_route_and_wait"},
    {"yield", "resume_motion", "resume_after_yielding"},
    {"stop", "stop_and_wait", "stop_and_wait"},
    {"decelerate", "stop", "stop"},
};

constexpr std::string_view kConnectives[] = {"and", "then", "while", "with"};
constexpr std::string_view kNegations[] = {"not", "dont", "never", "no", "without", "cannot", "cant", "wont"};
constexpr std::size_t kMaxClauses = 8;

// ---------------------------------------------------------------------------------------------------------
// Pipeline

template <std::size_t N>
bool contains(const std::string_view (&set)[N], std::string_view w) {
  return std::find(std::begin(set), std::end(set), w) != std::end(set);
}

Tokens surface_tokens(std::string_view text) {
  Tokens out;
  std::string cur;
  auto flush = [&] {
    if (!cur.empty()) out.push_back(std::move(cur));
    cur.clear();
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\'') continue;
    // U+2019 RIGHT SINGLE QUOTATION MARK (E2 80 99) is an apostrophe too.
    if (c == 0xE2 && i + 2 < text.size() && static_cast<unsigned char>(text[i + 1]) == 0x80 &&
        static_cast<unsigned char>(text[i + 2]) == 0x99) {
      i += 2;
      continue;
    }
    if (c >= 'A' && c <= 'Z') {
      cur.push_back(static_cast<char>(c - 'A' + 'a'));
    } else if ((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9')) {
      cur.push_back(static_cast<char>(c));
    } else {
      flush();
    }
  }
  flush();
  return out;
}

Tokens drop_fillers(Tokens t) {
  t.erase(std::remove_if(t.begin(), t.end(), [](const std::string& w) { return contains(kFillers, w); }),
          t.end());
  return t;
}

bool starts_with(const Tokens& t, std::size_t pos, const Tokens& p) {
  if (p.empty() || pos + p.size() > t.size()) return false;
  return std::equal(p.begin(), p.end(), t.begin() + static_cast<std::ptrdiff_t>(pos));
}

std::string join(const Tokens& t, std::size_t begin = 0, std::size_t end = std::string::npos) {
  end = std::min(end, t.size());
  std::string s;
  for (std::size_t i = begin; i < end; ++i) {
    if (!s.empty()) s += ' ';
    s += t[i];
  }
  return s;
}

struct Rewrite {
  Tokens from;
  Tokens to;
};

enum class RowKind { kClass, kAmbiguous, kUnsupported };

struct Row {
  RowKind kind = RowKind::kClass;
  std::vector<const InstructionClass*> classes;  // one for kClass, several for kAmbiguous
  std::optional<Side> side;
  std::string why;     // ambiguous/unsupported reason
  std::string source;  // the row as written
  bool canonical = false;
};

struct Tables {
  std::vector<Tokens> prefixes;
  std::vector<Tokens> suffixes;
  std::vector<Rewrite> rewrites;  // sorted longest `from` first, then table order
  std::map<std::string, Row> rows;
  std::vector<std::string> problems;
  std::size_t row_specs = 0;
};

/// Steps 1-3. `trace` (optional) receives the prefix/rewrite/suffix steps that fired, in order.
Tokens pipeline(const Tables& tb, std::string_view text, std::vector<std::string>* trace = nullptr) {
  Tokens t = drop_fillers(surface_tokens(text));
  for (bool again = true; again;) {  // leading prefixes, repeatedly ("could you please just ...")
    again = false;
    for (const auto& p : tb.prefixes)
      if (starts_with(t, 0, p) && p.size() < t.size()) {
        t.erase(t.begin(), t.begin() + static_cast<std::ptrdiff_t>(p.size()));
        if (trace) trace->push_back("prefix \"" + join(p) + "\" dropped");
        again = true;
        break;
      }
  }
  Tokens r;
  for (std::size_t i = 0; i < t.size();) {
    const Rewrite* best = nullptr;
    for (const auto& rw : tb.rewrites)
      if (starts_with(t, i, rw.from)) {
        best = &rw;  // rewrites are sorted longest first: the first hit is the longest
        break;
      }
    if (best) {
      r.insert(r.end(), best->to.begin(), best->to.end());
      i += best->from.size();
      if (trace) trace->push_back("\"" + join(best->from) + "\" -> \"" + join(best->to) + "\"");
    } else {
      r.push_back(t[i++]);
    }
  }
  for (bool again = true; again;) {  // trailing qualifiers, repeatedly
    again = false;
    for (const auto& s : tb.suffixes)
      if (s.size() < r.size() && starts_with(r, r.size() - s.size(), s)) {
        r.resize(r.size() - s.size());
        if (trace) trace->push_back("suffix \"" + join(s) + "\" dropped");
        again = true;
        break;
      }
  }
  return r;
}

std::optional<Side> side_of_code(int code) {
  if (code == 1) return Side::kLeft;
  if (code == 2) return Side::kRight;
  return std::nullopt;
}

void add_row(Tables& tb, std::string_view text, Row row) {
  ++tb.row_specs;
  row.source = std::string(text);
  const std::string key = join(pipeline(tb, text));
  if (key.empty()) {
    tb.problems.push_back("row \"" + row.source + "\" normalises to an empty key");
    return;
  }
  auto [it, inserted] = tb.rows.emplace(key, row);
  if (inserted) return;
  const Row& old = it->second;
  if (old.kind != row.kind || old.classes != row.classes || old.side != row.side)
    tb.problems.push_back("row \"" + row.source + "\" has key \"" + key + "\", already taken by \"" + old.source +
                          "\" with a different meaning");
}

const InstructionClass* class_or_problem(Tables& tb, std::string_view id, std::string_view where) {
  const InstructionClass* c = find_class(id);
  if (!c) tb.problems.push_back("unknown class id \"" + std::string(id) + "\" in " + std::string(where));
  return c;
}

Tables build_tables() {
  Tables tb;
  for (auto p : kPrefixes) tb.prefixes.push_back(drop_fillers(surface_tokens(p)));
  for (auto s : kSuffixes) tb.suffixes.push_back(surface_tokens(s));
  for (const auto& rw : kRewrites) tb.rewrites.push_back({drop_fillers(surface_tokens(rw.from)), surface_tokens(rw.to)});
  std::stable_sort(tb.rewrites.begin(), tb.rewrites.end(),
                   [](const Rewrite& a, const Rewrite& b) { return a.from.size() > b.from.size(); });
  std::stable_sort(tb.prefixes.begin(), tb.prefixes.end(),
                   [](const Tokens& a, const Tokens& b) { return a.size() > b.size(); });
  std::stable_sort(tb.suffixes.begin(), tb.suffixes.end(),
                   [](const Tokens& a, const Tokens& b) { return a.size() > b.size(); });

  for (const auto& c : instruction_library()) {
    Row row;
    row.classes = {&c};
    row.canonical = true;
    add_row(tb, c.text, row);
  }
  for (const auto& spec : kClassRows) {
    Row row;
    if (const auto* c = class_or_problem(tb, spec.id, "paraphrase \"" + std::string(spec.text) + "\"")) {
      row.classes = {c};
      row.side = side_of_code(spec.side);
      add_row(tb, spec.text, row);
    }
  }
  for (const auto& spec : kAmbiguousRows) {
    Row row;
    row.kind = RowKind::kAmbiguous;
    row.why = std::string(spec.why);
    std::string_view ids = spec.ids;  // snake_case ids separated by single spaces
    while (!ids.empty()) {
      const auto sp = ids.find(' ');
      const auto id = ids.substr(0, sp);
      if (const auto* c = class_or_problem(tb, id, "ambiguous row")) row.classes.push_back(c);
      ids = sp == std::string_view::npos ? std::string_view{} : ids.substr(sp + 1);
    }
    add_row(tb, spec.text, row);
  }
  for (const auto& spec : kUnsupportedRows) {
    Row row;
    row.kind = RowKind::kUnsupported;
    row.why = std::string(spec.why);
    add_row(tb, spec.text, row);
  }
  for (const auto& combo : kCombos) {
    class_or_problem(tb, combo.a, "combination table");
    class_or_problem(tb, combo.b, "combination table");
    class_or_problem(tb, combo.result, "combination table");
  }
  for (const auto& c : instruction_library()) {
    const auto it = tb.rows.find(join(pipeline(tb, c.text)));
    if (it == tb.rows.end() || it->second.kind != RowKind::kClass || it->second.classes.front() != &c)
      tb.problems.push_back("canonical text \"" + std::string(c.text) + "\" does not map to its own class");
  }
  return tb;
}

const Tables& tables() {
  static const Tables kTables = build_tables();
  return kTables;
}

// ---------------------------------------------------------------------------------------------------------
// Clause combination

struct Option {
  const InstructionClass* cls = nullptr;
  std::optional<Side> side;
};

/// Combines two single-class clauses; nullopt when no rule applies.
std::optional<Option> combine(const Option& x, const Option& y, std::string& rule) {
  if (x.cls == y.cls) {
    rule = "repeated clause";
    return Option{x.cls, x.side ? x.side : y.side};
  }
  for (const auto& combo : kCombos) {
    const bool fwd = x.cls->id == combo.a && y.cls->id == combo.b;
    const bool rev = x.cls->id == combo.b && y.cls->id == combo.a;
    if (!fwd && !rev) continue;
    const InstructionClass* maneuver_part = fwd ? x.cls : y.cls;
    Option out{find_class(combo.result), std::nullopt};
    if (out.cls->side_from_scene) out.side = side_of(maneuver_part->maneuver);
    rule = "combination " + std::string(combo.a) + " + " + std::string(combo.b);
    return out;
  }
  // "follow the route" is the nominal path: adding a modulation keeps the modulation class; "keep speed" is
  // the nominal speed: adding it to a maneuver keeps the maneuver class.
  auto nominal = [&](const Option& a, const Option& b) -> std::optional<Option> {
    if (a.cls->id == "follow_the_route" && b.cls->group == ClassGroup::kModulation) return b;
    if (a.cls->id == "keep_speed" && b.cls->group == ClassGroup::kManeuver) return b;
    return std::nullopt;
  };
  if (auto o = nominal(x, y)) {
    rule = "nominal " + std::string(x.cls->id) + " + " + std::string(y.cls->id);
    return o;
  }
  if (auto o = nominal(y, x)) {
    rule = "nominal " + std::string(y.cls->id) + " + " + std::string(x.cls->id);
    return o;
  }
  return std::nullopt;
}

std::vector<std::string_view> ids_in_library_order(std::vector<const InstructionClass*> cs) {
  std::sort(cs.begin(), cs.end(), [](auto* a, auto* b) { return a->number < b->number; });
  cs.erase(std::unique(cs.begin(), cs.end()), cs.end());
  std::vector<std::string_view> ids;
  for (auto* c : cs) ids.push_back(c->id);
  return ids;
}

std::string quoted(std::string_view s) { return "\"" + std::string(s) + "\""; }

NormalizeResult unsupported(std::string key, std::string rule, std::string why) {
  NormalizeResult r;
  r.status = NormalizeStatus::kUnsupported;
  r.normalized_text = std::move(key);
  r.rule = std::move(rule);
  r.explanation = std::move(why);
  return r;
}

NormalizeResult ambiguous(std::string key, std::vector<const InstructionClass*> cs, std::string rule,
                          std::string why) {
  NormalizeResult r;
  r.status = NormalizeStatus::kAmbiguous;
  r.candidates = ids_in_library_order(std::move(cs));
  r.normalized_text = std::move(key);
  r.rule = std::move(rule);
  r.explanation = std::move(why);
  return r;
}

NormalizeResult matched(std::string key, const InstructionClass* c, std::optional<Side> side, std::string rule,
                        std::string why) {
  NormalizeResult r;
  r.status = NormalizeStatus::kNormalized;
  r.cls = c;
  if (c->side_from_scene) r.side_hint = side;
  r.normalized_text = std::move(key);
  r.rule = std::move(rule);
  r.explanation = std::move(why);
  return r;
}

NormalizeResult from_row(const std::string& key, const Row& row) {
  switch (row.kind) {
    case RowKind::kClass:
      if (row.canonical)
        return matched(key, row.classes.front(), row.side, "canonical text",
                       "matches the canonical text " + quoted(row.classes.front()->text) + " after normalisation");
      return matched(key, row.classes.front(), row.side, "paraphrase " + quoted(row.source),
                     "paraphrase of " + quoted(row.classes.front()->text));
    case RowKind::kAmbiguous:
      return ambiguous(key, row.classes, "ambiguous " + quoted(row.source), "ambiguous: " + row.why);
    case RowKind::kUnsupported:
      return unsupported(key, "unsupported " + quoted(row.source), row.why);
  }
  return unsupported(key, "", "");
}

bool has_negation(const Tokens& t) {
  return std::any_of(t.begin(), t.end(), [](const std::string& w) { return contains(kNegations, w); });
}

/// Clause-level resolution of a key without "or".
NormalizeResult resolve_clauses(const Tables& tb, const Tokens& t) {
  const std::string key = join(t);
  if (auto it = tb.rows.find(key); it != tb.rows.end()) return from_row(key, it->second);

  // Atomic clauses: maximal runs of non-connective tokens; [begin, end) token ranges.
  std::vector<std::pair<std::size_t, std::size_t>> atoms;
  for (std::size_t i = 0; i < t.size();) {
    if (contains(kConnectives, t[i])) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < t.size() && !contains(kConnectives, t[j])) ++j;
    atoms.emplace_back(i, j);
    i = j;
  }
  const std::string negation_note =
      has_negation(t) ? "; negated instructions are not expressible in the library" : "";
  if (atoms.size() == 1) {  // stray connectives around one clause ("then turn left")
    const std::string k = join(t, atoms[0].first, atoms[0].second);
    if (auto it = tb.rows.find(k); it != tb.rows.end()) return from_row(key, it->second);
  }
  if (atoms.size() < 2 || atoms.size() > kMaxClauses)
    return unsupported(key, "no match", "no library class matches " + quoted(key) + negation_note);

  // Fewest segments, each a table key spanning consecutive atoms (with their connectives): O(n^2) lookups.
  const std::size_t n = atoms.size();
  constexpr std::size_t kInf = kMaxClauses + 1;
  std::vector<std::size_t> best(n + 1, kInf), from(n + 1, 0);
  best[0] = 0;
  for (std::size_t i = 1; i <= n; ++i)
    for (std::size_t j = 0; j < i; ++j) {
      if (best[j] == kInf) continue;
      if (!tb.rows.count(join(t, atoms[j].first, atoms[i - 1].second))) continue;
      if (best[j] + 1 < best[i]) {
        best[i] = best[j] + 1;
        from[i] = j;
      }
    }
  if (best[n] == kInf) {
    for (const auto& [b, e] : atoms)
      if (!tb.rows.count(join(t, b, e)))
        return unsupported(key, "no match",
                           "clause " + quoted(join(t, b, e)) + " matches no library class" + negation_note);
    return unsupported(key, "no match", "no library class matches " + quoted(key) + negation_note);
  }
  std::vector<const Row*> segs;
  std::vector<std::string> seg_keys;
  for (std::size_t i = n; i > 0; i = from[i]) {
    const std::string k = join(t, atoms[from[i]].first, atoms[i - 1].second);
    segs.insert(segs.begin(), &tb.rows.at(k));
    seg_keys.insert(seg_keys.begin(), k);
  }
  for (std::size_t s = 0; s < segs.size(); ++s)
    if (segs[s]->kind == RowKind::kUnsupported)
      return unsupported(key, "unsupported clause " + quoted(seg_keys[s]), segs[s]->why);

  // Fold the clauses left to right; an ambiguous clause contributes all its candidates. The fold succeeds
  // when every combination of candidates combines and all give the same class.
  auto options_of = [](const Row& row) {
    std::vector<Option> os;
    for (auto* c : row.classes) os.push_back({c, row.kind == RowKind::kClass ? row.side : side_of(c->maneuver)});
    return os;
  };
  std::vector<Option> acc = options_of(*segs.front());
  std::string rule;
  for (std::size_t s = 1; s < segs.size(); ++s) {
    const std::vector<Option> next = options_of(*segs[s]);
    std::vector<Option> out;
    std::vector<const InstructionClass*> all;
    bool failed = false;
    for (const auto& a : acc) all.push_back(a.cls);
    for (const auto& b : next) all.push_back(b.cls);
    for (const auto& a : acc)
      for (const auto& b : next) {
        std::string r;
        auto o = combine(a, b, r);
        if (!o) {
          failed = true;
          continue;
        }
        out.push_back(*o);
        if (rule.empty() || rule.find(r) == std::string::npos) rule += (rule.empty() ? "" : "; ") + r;
      }
    if (failed)
      return ambiguous(key, all, "clauses", "clauses " + quoted(seg_keys[s - 1]) + " and " + quoted(seg_keys[s]) +
                                                " name different classes that no library class combines");
    acc = out;
  }
  std::set<const InstructionClass*> distinct;
  for (const auto& o : acc) distinct.insert(o.cls);
  if (distinct.size() > 1) {
    std::vector<const InstructionClass*> cs(distinct.begin(), distinct.end());
    return ambiguous(key, cs, "clauses", "the clauses combine to several classes");
  }
  std::optional<Side> side = acc.front().side;
  for (const auto& o : acc)
    if (o.side != side) side.reset();
  std::string why = "clauses";
  for (const auto& k : seg_keys) why += " " + quoted(k);
  why += " combine to " + quoted(acc.front().cls->text);
  return matched(key, acc.front().cls, side, rule, why);
}

}  // namespace

std::string normalization_key(std::string_view text) { return join(pipeline(tables(), text)); }

namespace {

NormalizeResult resolve_key(const Tables& tb, const Tokens& t) {
  const std::string key = join(t);
  if (t.empty()) return unsupported(key, "empty", "the instruction contains no words");
  if (auto it = tb.rows.find(key); it != tb.rows.end()) return from_row(key, it->second);

  if (std::find(t.begin(), t.end(), "or") == t.end()) return resolve_clauses(tb, t);

  // Alternatives: "slow down or stop". Each alternative must be supported; they must agree to match.
  std::vector<const InstructionClass*> cands;
  std::optional<Option> agreed;
  bool agree = true;
  for (std::size_t i = 0; i <= t.size();) {
    std::size_t j = i;
    while (j < t.size() && t[j] != "or") ++j;
    const Tokens alt(t.begin() + static_cast<std::ptrdiff_t>(i), t.begin() + static_cast<std::ptrdiff_t>(j));
    if (!alt.empty()) {
      const NormalizeResult r = resolve_clauses(tb, alt);
      if (r.status == NormalizeStatus::kUnsupported)
        return unsupported(key, "alternative " + quoted(join(alt)), "alternative " + quoted(join(alt)) +
                                                                         " is unsupported: " + r.explanation);
      if (r.cls) {
        cands.push_back(r.cls);
        if (!agreed) agreed = Option{r.cls, r.side_hint};
        else if (agreed->cls != r.cls) agree = false;
      } else {
        agree = false;
        for (auto id : r.candidates) cands.push_back(find_class(id));
      }
    }
    i = j + 1;
  }
  if (agree && agreed)
    return matched(key, agreed->cls, agreed->side, "alternatives", "all alternatives name the same class");
  return ambiguous(key, cands, "alternatives", "alternatives joined by \"or\" name different classes");
}

}  // namespace

NormalizeResult normalize_instruction(std::string_view text) {
  const Tables& tb = tables();
  std::vector<std::string> trace;
  const Tokens t = pipeline(tb, text, &trace);
  if (const auto* c = find_class_by_text(text)) {
    NormalizeResult r;
    r.status = NormalizeStatus::kExact;
    r.cls = c;
    r.normalized_text = join(t);
    r.rule = "canonical text";
    r.explanation = "exact canonical text";
    return r;
  }
  NormalizeResult r = resolve_key(tb, t);
  if (!trace.empty()) {
    r.explanation += " (rewrites: ";
    for (std::size_t i = 0; i < trace.size(); ++i) r.explanation += (i ? ", " : "") + trace[i];
    r.explanation += ")";
  }
  return r;
}

std::size_t phrase_table_size() { return tables().rows.size(); }

std::vector<std::string> phrase_table_problems() { return tables().problems; }

std::string_view to_string(NormalizeStatus s) {
  switch (s) {
    case NormalizeStatus::kExact: return "exact";
    case NormalizeStatus::kNormalized: return "normalized";
    case NormalizeStatus::kAmbiguous: return "ambiguous";
    case NormalizeStatus::kUnsupported: return "unsupported";
  }
  return "?";
}

}  // namespace cf::core
