#include "cf/export/ustar.hpp"

#include <gtest/gtest.h>

namespace cf::exporting {
namespace {

unsigned checksum_of(const std::string& h) {
  unsigned sum = 0;
  for (std::size_t i = 0; i < 512; ++i) sum += (i >= 148 && i < 156) ? ' ' : static_cast<unsigned char>(h[i]);
  return sum;
}

TEST(Ustar, HeaderFieldsAndChecksum) {
  const std::string h = ustar_header("abc.json", 1234);
  ASSERT_EQ(h.size(), 512u);
  EXPECT_EQ(h.substr(0, 8), "abc.json");
  EXPECT_EQ(h.substr(100, 8), std::string("0000644\0", 8));
  EXPECT_EQ(h.substr(124, 12), std::string("00000002322\0", 12));  // 1234 = 02322
  EXPECT_EQ(h.substr(136, 12), std::string("00000000000\0", 12));  // mtime 0
  EXPECT_EQ(h[156], '0');
  EXPECT_EQ(h.substr(257, 8), std::string("ustar\0" "00", 8));
  const unsigned stored = static_cast<unsigned>(std::stoul(h.substr(148, 6), nullptr, 8));
  EXPECT_EQ(stored, checksum_of(h));
  EXPECT_EQ(h[154], '\0');
  EXPECT_EQ(h[155], ' ');
}

TEST(Ustar, LongNamesSplitIntoPrefix) {
  const std::string dir(120, 'd');
  const std::string name = dir + "/file.json";
  ASSERT_TRUE(ustar_name_ok(name));
  const std::string h = ustar_header(name, 0);
  EXPECT_EQ(std::string(h.c_str()), "file.json");
  EXPECT_EQ(std::string(h.c_str() + 345), dir);
  EXPECT_FALSE(ustar_name_ok(std::string(101, 'x')));   // no '/' to split at
  EXPECT_FALSE(ustar_name_ok("a/../b"));
  EXPECT_FALSE(ustar_name_ok("/abs"));
  EXPECT_THROW(ustar_header(std::string(101, 'x'), 0), std::invalid_argument);
  EXPECT_THROW(ustar_header("a", kUstarMaxSize + 1), std::invalid_argument);
}

TEST(Ustar, PaddingAndSizes) {
  EXPECT_EQ(ustar_padding(0).size(), 0u);
  EXPECT_EQ(ustar_padding(1).size(), 511u);
  EXPECT_EQ(ustar_padding(512).size(), 0u);
  EXPECT_EQ(ustar_member_bytes(0), 512u);
  EXPECT_EQ(ustar_member_bytes(513), 512u + 1024u);
  EXPECT_EQ(ustar_end(), std::string(1024, '\0'));
}

}  // namespace
}  // namespace cf::exporting
