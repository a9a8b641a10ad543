#include <gtest/gtest.h>

#include "cf/rules/engine.hpp"
#include "cf/rules/registry.hpp"

namespace cf::rules {
namespace {

class NamedRule final : public Rule {
 public:
  explicit NamedRule(std::string n) : name_(std::move(n)) {}
  std::string_view name() const override { return name_; }
  RuleResult check(const CheckContext&) const override { return {}; }

 private:
  std::string name_;
};

TEST(Registry, BuiltinRulesAreThePaperChecksRouteConsistencyAndFollowerBrakingInNameOrder) {
  const Registry r = builtin_rules(Thresholds{});
  const std::vector<std::string> expected = {"comfort.nuplan", "kinematics.feasibility", "kinematics.tracking", "map.drivable_area", "map.solid_boundary", "route.consistency",
                                             "safety.clearance",     "safety.follower_braking", "safety.ttc",
                                             "traffic.blocked_lane", "traffic.stop_line",       "traffic.wrong_way",
                                             "vru.pedestrian_conflict"};
  EXPECT_EQ(r.names(), expected);
}

TEST(Registry, RefusesDuplicatesAndEmptyNames) {
  Registry r;
  r.add(std::make_shared<NamedRule>("a.x"));
  EXPECT_THROW(r.add(std::make_shared<NamedRule>("a.x")), std::invalid_argument);
  EXPECT_THROW(r.add(std::make_shared<NamedRule>("")), std::invalid_argument);
  EXPECT_THROW(r.add(nullptr), std::invalid_argument);
  EXPECT_EQ(r.size(), 1u);
}

// rules() (the list the engine walks per check) holds the rules in name order whatever order they were added in,
// also in copies and selections; a rejected duplicate leaves it unchanged.
TEST(Registry, RulesListFollowsNameOrderForAnyInsertionOrder) {
  const std::vector<std::string> names = {"m.b", "a.z", "z.a", "a.a", "m.a", "b.c"};
  Registry r;
  for (const auto& n : names) r.add(std::make_shared<NamedRule>(n));
  EXPECT_THROW(r.add(std::make_shared<NamedRule>("m.b")), std::invalid_argument);
  auto listed = [](const Registry& reg) {
    std::vector<std::string> out;
    for (const auto& rule : reg.rules()) out.emplace_back(rule->name());
    return out;
  };
  const std::vector<std::string> sorted = {"a.a", "a.z", "b.c", "m.a", "m.b", "z.a"};
  EXPECT_EQ(listed(r), sorted);
  EXPECT_EQ(r.names(), sorted);
  const Registry copy = r;
  EXPECT_EQ(listed(copy), sorted);
  auto sel = r.select({"m.", "a.z"});
  ASSERT_TRUE(sel.ok());
  EXPECT_EQ(listed(*sel), (std::vector<std::string>{"a.z", "m.a", "m.b"}));
  EXPECT_EQ(listed(builtin_rules(Thresholds{})), builtin_rules(Thresholds{}).names());
}

TEST(Registry, SelectsByNameAndPrefix) {
  const Registry r = builtin_rules(Thresholds{});
  auto s = r.select({"safety.", "traffic.stop_line"});
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s->names(), (std::vector<std::string>{"safety.clearance", "safety.follower_braking", "safety.ttc", "traffic.stop_line"}));
  auto all = r.select({});
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->size(), 13u);
  // A prefix must end in '.', a partial name is not a prefix.
  EXPECT_FALSE(r.select({"safety"}).ok());
  EXPECT_FALSE(r.select({"traffic.stop"}).ok());
}

TEST(Registry, UnknownSelectorIsADiagnostic) {
  const Registry r = builtin_rules(Thresholds{});
  auto s = r.select({"safety.clearance", "traffic.speeding"});
  ASSERT_FALSE(s.ok());
  ASSERT_EQ(s.diagnostics().size(), 1u);
  EXPECT_EQ(s.diagnostics()[0].field, "--rules");
  EXPECT_NE(s.diagnostics()[0].message.find("'traffic.speeding'"), std::string::npos);
}

}  // namespace
}  // namespace cf::rules
