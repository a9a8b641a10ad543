// LabelQuality: the reading of one tuple (fallback_safe over the fallback's rules, the stationary-hold
// bound), counts against a brute-force recount on random tuples, merge == adding everything in order,
// and the ranking of the worst scenes.
#include "cf/core/label_quality.hpp"

#include <gtest/gtest.h>

#include <random>

namespace cf::core {
namespace {

using rules::RuleResult;
using rules::Verdict;

RuleResult result(const std::string& rule, Verdict v, double measured = 0.0) {
  RuleResult r;
  r.rule = rule;
  r.verdict = v;
  r.measured = measured;
  r.threshold = 0.5;
  r.unit = "m";
  return r;
}

TupleRecord rejected(const std::string& scene, std::vector<RuleResult> fallback_rules) {
  TupleRecord t;
  t.scene_id = scene;
  t.tuple_id = scene + "#1";
  t.class_id = "merge_left";
  t.fallback_used = true;
  t.fallback_executable = true;
  t.fallback_rules = std::move(fallback_rules);
  t.candidate.speed.fill(5.0);
  return t;
}

TEST(LabelQuality, RecordedFallbackSafeWinsOverTheFallbackRules) {
  TupleRecord t = rejected("s", {result("safety.clearance", Verdict::kFail, 0.1)});
  ASSERT_TRUE(has_rejected_fallback(t));
  EXPECT_TRUE(fallback_unsafe(t));
  t.fallback_safe = true;
  EXPECT_FALSE(fallback_unsafe(t));
  t.fallback_rules = {result("safety.clearance", Verdict::kPass, 1.0)};
  EXPECT_FALSE(fallback_unsafe(t));
  t.fallback_safe = false;
  EXPECT_TRUE(fallback_unsafe(t));
  // Not-applicable and passing fallback rules are safe; an executable or reference tuple has no rejected fallback.
  t.fallback_safe.reset();
  t.fallback_rules = {result("traffic.stop_line", Verdict::kNotApplicable)};
  EXPECT_FALSE(fallback_unsafe(t));
  t.executable = true;
  EXPECT_FALSE(has_rejected_fallback(t));
  t.executable = false;
  t.reference = true;
  EXPECT_FALSE(has_rejected_fallback(t));
}

TEST(LabelQuality, StationaryHoldIsBelowTheBoundInMagnitude) {
  TupleRecord t = rejected("s", {});
  t.class_id = "stop";
  t.candidate.speed.fill(0.0);
  EXPECT_TRUE(is_stationary_hold(t));
  t.candidate.speed[7] = -0.049;
  EXPECT_TRUE(is_stationary_hold(t));
  t.candidate.speed[7] = kStationarySpeedMps;
  EXPECT_FALSE(is_stationary_hold(t));
  t.candidate.speed[7] = -kStationarySpeedMps;
  EXPECT_FALSE(is_stationary_hold(t));
  t.candidate.speed.fill(0.0);
  for (const char* c : {"stop_and_wait", "yield", "follow_the_route_and_wait"}) {
    t.class_id = c;
    EXPECT_TRUE(is_stationary_hold(t)) << c;
  }
  t.class_id = "decelerate";
  EXPECT_FALSE(is_stationary_hold(t));
}

/// Random tuples over a few scenes and rules (seeded).
std::vector<std::pair<TupleRecord, std::string>> random_tuples(std::uint64_t seed, int n) {
  std::mt19937_64 rng(seed);
  auto pick = [&](int k) { return static_cast<int>(rng() % static_cast<std::uint64_t>(k)); };
  const std::vector<std::string> names = {"safety.clearance", "safety.ttc", "traffic.blocked_lane", "traffic.stop_line"};
  const std::vector<std::string> classes = {"stop", "yield", "merge_left", "follow_the_route"};
  auto random_rules = [&] {
    std::vector<RuleResult> rs;
    for (const auto& name : names)
      if (pick(2)) rs.push_back(result(name, pick(3) == 0 ? Verdict::kFail : Verdict::kPass, pick(100) * 0.01));
    return rs;
  };
  std::vector<std::pair<TupleRecord, std::string>> out;
  for (int i = 0; i < n; ++i) {
    TupleRecord t;
    t.scene_id = "scene" + std::to_string(pick(7));
    t.tuple_id = t.scene_id + "#" + std::to_string(i);
    t.class_id = classes[pick(4)];
    t.reference = pick(4) == 0;
    t.executable = t.reference || pick(2);
    t.fallback_used = !t.executable;
    t.rules = random_rules();
    if (!t.executable) {
      t.fallback_executable = pick(2);
      t.fallback_rules = random_rules();
      if (pick(3) == 0) t.fallback_safe = pick(2) == 0;
    }
    t.candidate.speed.fill(pick(2) ? 0.0 : 3.0);
    out.emplace_back(std::move(t), pick(2) ? "a.jsonl" : "b.jsonl");
  }
  return out;
}

TEST(LabelQuality, CountsMatchABruteForceRecount) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const auto tuples = random_tuples(seed, 60);
    LabelQuality q;
    for (const auto& [t, g] : tuples) q.add(t, g);
    std::int64_t experts = 0, flagged = 0, rejected_n = 0, unsafe = 0, holds_blocked = 0;
    std::map<std::string, std::int64_t> fb_rules;
    std::set<std::string> scenes, flagged_scenes;
    for (const auto& [t, g] : tuples) {
      scenes.insert(t.scene_id);
      bool any_fail = false;
      for (const auto& r : t.rules) any_fail = any_fail || r.verdict == Verdict::kFail;
      bool blocked = false;
      for (const auto& r : t.rules) blocked = blocked || (r.rule == "traffic.blocked_lane" && r.verdict == Verdict::kFail);
      if (t.reference) {
        ++experts;
        if (any_fail) {
          ++flagged;
          flagged_scenes.insert(t.scene_id);
        }
      } else if (!t.executable) {
        ++rejected_n;
        bool fb_fail = false;
        for (const auto& r : t.fallback_rules) fb_fail = fb_fail || r.verdict == Verdict::kFail;
        if (t.fallback_safe ? !*t.fallback_safe : fb_fail) {
          ++unsafe;
          for (const auto& r : t.fallback_rules)
            if (r.verdict == Verdict::kFail) ++fb_rules[r.rule];
        }
      }
      const bool hold = (t.class_id == "stop" || t.class_id == "yield") && t.candidate.speed[0] == 0.0;
      if (hold && blocked) ++holds_blocked;
    }
    const QualityCounts& c = q.totals();
    EXPECT_EQ(c.tuples, 60) << seed;
    EXPECT_EQ(c.scenes, static_cast<std::int64_t>(scenes.size())) << seed;
    EXPECT_EQ(c.experts, experts) << seed;
    EXPECT_EQ(c.experts_flagged, flagged) << seed;
    EXPECT_EQ(c.scenes_with_flagged_expert, static_cast<std::int64_t>(flagged_scenes.size())) << seed;
    EXPECT_EQ(c.rejected, rejected_n) << seed;
    EXPECT_EQ(c.unsafe_fallbacks, unsafe) << seed;
    EXPECT_EQ(c.fallback_rules, fb_rules) << seed;
    EXPECT_EQ(c.holds_rejected_by_blocked_lane, holds_blocked) << seed;
    std::int64_t group_tuples = 0;
    for (const auto& [g, gc] : q.groups()) group_tuples += gc.tuples;
    EXPECT_EQ(group_tuples, 60) << seed;
  }
}

TEST(LabelQuality, MergeEqualsAddingEverythingInOrder) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const auto tuples = random_tuples(seed, 50);
    LabelQuality all, first, second;
    for (std::size_t i = 0; i < tuples.size(); ++i) {
      all.add(tuples[i].first, tuples[i].second);
      (i < 23 ? first : second).add(tuples[i].first, tuples[i].second);
    }
    first.merge(second);
    EXPECT_EQ(first.to_json(0), all.to_json(0)) << seed;
    EXPECT_EQ(first.to_text(0), all.to_text(0)) << seed;
  }
}

TEST(LabelQuality, WorstScenesRankByScoreThenHoldsThenId) {
  LabelQuality q;
  auto expert = [](const std::string& scene) {
    TupleRecord t;
    t.scene_id = scene;
    t.tuple_id = scene + "#0";
    t.class_id = "follow_the_route";
    t.reference = t.executable = true;
    t.rules = {result("safety.ttc", Verdict::kFail, 0.7)};
    t.candidate.speed.fill(5.0);
    return t;
  };
  TupleRecord hold = rejected("c", {});
  hold.class_id = "stop";
  hold.candidate.speed.fill(0.0);
  hold.rules = {result("traffic.blocked_lane", Verdict::kFail, 0.1)};
  q.add(expert("d"));
  q.add(expert("b"));
  q.add(rejected("b", {result("safety.clearance", Verdict::kFail, 0.2)}));
  q.add(expert("a"));
  q.add(hold);  // c: score 0, one hold
  q.add(rejected("e", {result("safety.clearance", Verdict::kPass, 0.9)}));  // nothing to report
  std::vector<std::string> order;
  for (const auto* s : q.worst_scenes()) order.push_back(s->scene_id);
  EXPECT_EQ(order, (std::vector<std::string>{"b", "a", "d", "c"}));
  const std::string text = q.to_text(2);
  EXPECT_NE(text.find("... 2 more"), std::string::npos) << text;
}

}  // namespace
}  // namespace cf::core
