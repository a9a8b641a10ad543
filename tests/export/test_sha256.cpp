#include "cf/export/sha256.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace cf::exporting {
namespace {

TEST(Sha256, Fips180Vectors) {
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Sha256, IncrementalEqualsOneShotForEverySplit) {
  std::string data;
  for (int i = 0; i < 300; ++i) data += static_cast<char>((i * 37) & 0xff);
  const std::string whole = sha256_hex(data);
  for (std::size_t cut = 0; cut <= data.size(); cut += 7) {
    Sha256 h;
    h.update(std::string_view(data).substr(0, cut));
    h.update(std::string_view(data).substr(cut));
    EXPECT_EQ(h.hex_digest(), whole) << "cut " << cut;
  }
}

TEST(Sha256, MillionA) {
  Sha256 h;
  const std::string chunk(1000, 'a');
  for (int i = 0; i < 1000; ++i) h.update(chunk);
  EXPECT_EQ(h.hex_digest(), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, HashFile) {
  const auto p = std::filesystem::temp_directory_path() / "cf_export_hash_file.bin";
  { std::ofstream(p, std::ios::binary) << "abc"; }
  FileDigest d;
  ASSERT_TRUE(hash_file(p.string(), d));
  EXPECT_EQ(d.bytes, 3u);
  EXPECT_EQ(d.sha256, sha256_hex("abc"));
  std::filesystem::remove(p);
  EXPECT_FALSE(hash_file(p.string(), d));
}

}  // namespace
}  // namespace cf::exporting
