#include <gtest/gtest.h>

#include "cf/io/json_locator.hpp"

using cf::io::JsonLocator;
using cf::io::TextPosition;

namespace {

TextPosition at(int line, int column) { return TextPosition{line, column}; }

}  // namespace

TEST(PositionOfOffset, CountsLinesAndCodePoints) {
  const std::string text = "ab\n\xC3\xA9x\ny";  // "é" is two bytes, one column
  EXPECT_EQ(cf::io::position_of_offset(text, 0), at(1, 1));
  EXPECT_EQ(cf::io::position_of_offset(text, 2), at(1, 3));  // the '\n' itself
  EXPECT_EQ(cf::io::position_of_offset(text, 3), at(2, 1));
  EXPECT_EQ(cf::io::position_of_offset(text, 5), at(2, 2));  // 'x' after the two-byte 'é'
  EXPECT_EQ(cf::io::position_of_offset(text, 7), at(3, 1));
  EXPECT_EQ(cf::io::position_of_offset(text, 100), at(3, 2));  // clamped past the end
}

TEST(JsonPointerEscape, EscapesTildeAndSlash) {
  EXPECT_EQ(cf::io::json_pointer_escape("a/b~c"), "a~1b~0c");
  EXPECT_EQ(cf::io::json_pointer_escape("plain"), "plain");
}

TEST(JsonLocator, FindsValuesAndKeysOfNestedMembers) {
  const std::string text =
      "{\n"
      "  \"ego\": {\"pose\": [1.5, -2, 3e1]},\n"
      "  \"list\": [\n"
      "    true, null,\n"
      "    {\"k\": \"v\"}\n"
      "  ]\n"
      "}\n";
  const JsonLocator loc(text);
  ASSERT_TRUE(loc.complete());
  EXPECT_EQ(loc.value(""), at(1, 1));
  EXPECT_EQ(loc.value("/ego"), at(2, 10));
  EXPECT_EQ(loc.key("/ego"), at(2, 3));
  EXPECT_EQ(loc.value("/ego/pose"), at(2, 19));
  EXPECT_EQ(loc.value("/ego/pose/0"), at(2, 20));
  EXPECT_EQ(loc.value("/ego/pose/1"), at(2, 25));
  EXPECT_EQ(loc.value("/ego/pose/2"), at(2, 29));
  EXPECT_FALSE(loc.key("/ego/pose/2").has_value());  // array elements have no key
  EXPECT_EQ(loc.value("/list/0"), at(4, 5));
  EXPECT_EQ(loc.value("/list/1"), at(4, 11));
  EXPECT_EQ(loc.value("/list/2/k"), at(5, 11));
  EXPECT_EQ(loc.key("/list/2/k"), at(5, 6));
  EXPECT_FALSE(loc.value("/list/3").has_value());
  EXPECT_EQ(loc.size(), 11u);
}

TEST(JsonLocator, NearestFallsBackToTheClosestExistingAncestor) {
  const std::string text = "{\"a\": {\"b\": [0, 1]}}";
  const JsonLocator loc(text);
  EXPECT_EQ(loc.nearest("/a/b/1"), at(1, 17));
  EXPECT_EQ(loc.nearest("/a/missing"), at(1, 7));
  EXPECT_EQ(loc.nearest("/a/b/7/x"), at(1, 13));
  EXPECT_EQ(loc.nearest("/nothing"), at(1, 1));
}

TEST(JsonLocator, DecodesEscapedKeysIntoPointerTokens) {
  // Key "a/b" -> token "a~1b"; key "t~" -> "t~0"; key "\u00e9" -> UTF-8 "é"; a surrogate pair -> U+1F600.
  const std::string text = R"({"a/b": 1, "t~": 2, "\u00e9": 3, "\ud83d\ude00": 4, "q\"x": 5})";
  const JsonLocator loc(text);
  ASSERT_TRUE(loc.complete());
  EXPECT_EQ(loc.value("/a~1b"), at(1, 9));
  EXPECT_EQ(loc.value("/t~0"), at(1, 18));
  EXPECT_EQ(loc.value("/\xC3\xA9"), at(1, 31));
  EXPECT_EQ(loc.value("/\xF0\x9F\x98\x80"), at(1, 50));
  EXPECT_EQ(loc.value("/q\"x"), at(1, 61));
}

TEST(JsonLocator, RepeatedKeysResolveToTheLastOccurrence) {
  const JsonLocator loc(R"({"a": 1, "a": 2})");
  EXPECT_EQ(loc.value("/a"), at(1, 15));
}

TEST(JsonLocator, ReportsNumbersThatOverflowADouble) {
  const std::string text = "[1, 1e400, {\"x\": -2E+999}, 1e300]";
  const JsonLocator loc(text);
  ASSERT_TRUE(loc.complete());
  ASSERT_EQ(loc.non_finite_numbers().size(), 2u);
  auto it = loc.non_finite_numbers().begin();
  EXPECT_EQ(it->second, "/1");
  EXPECT_EQ(loc.number_text(it->first), "1e400");
  EXPECT_EQ(loc.position(it->first), at(1, 5));
  ++it;
  EXPECT_EQ(it->second, "/2/x");
  EXPECT_EQ(loc.number_text(it->first), "-2E+999");
}

TEST(JsonLocator, InvalidTextIsIndexedUpToTheError) {
  const JsonLocator loc("{\"a\": [1, 2,, 3], \"b\": 4}");
  EXPECT_FALSE(loc.complete());
  EXPECT_TRUE(loc.value("/a/1").has_value());
  EXPECT_FALSE(loc.value("/b").has_value());
  EXPECT_FALSE(JsonLocator("{\"a\": 1} trailing").complete());
  EXPECT_FALSE(JsonLocator("").complete());
}

TEST(JsonLocator, SkipsAByteOrderMark) {
  const JsonLocator loc("\xEF\xBB\xBF{\"a\": 1}");
  ASSERT_TRUE(loc.complete());
  EXPECT_EQ(loc.value("/a"), at(1, 8));  // the BOM counts as one column
}
