#include <gtest/gtest.h>

#include "cf/base/diagnostic.hpp"
#include "cf/base/result.hpp"

TEST(Diagnostic, CompilerStyleFormatting) {
  cf::Diagnostic d{cf::Severity::kError, "logs/run7.json", 42, 17, "/agents/3/pose", "expected array, got string"};
  EXPECT_EQ(cf::format_diagnostic(d), "logs/run7.json:42:17: /agents/3/pose: expected array, got string");
  d.column = 0;
  d.field.clear();
  d.severity = cf::Severity::kWarning;
  EXPECT_EQ(cf::format_diagnostic(d), "logs/run7.json:42: warning: expected array, got string");
  d.line = 0;
  d.file.clear();
  EXPECT_EQ(cf::format_diagnostic(d), "<input>: warning: expected array, got string");
}

TEST(Result, HoldsValueOrErrors) {
  cf::Result<int> ok(5);
  EXPECT_TRUE(ok.ok());
  EXPECT_EQ(*ok, 5);
  auto bad = cf::Result<int>::failure({cf::Severity::kError, "f", 1, 2, "/x", "bad"});
  EXPECT_FALSE(bad.ok());
  ASSERT_EQ(bad.diagnostics().size(), 1u);
  EXPECT_TRUE(cf::has_errors(bad.diagnostics()));
  EXPECT_THROW((void)bad.value(), std::logic_error);
}
