// `shards verify` detects every single-byte corruption and every truncation of a shard's data file, its
// manifest and the dataset manifest (property test over random positions, fixed seed; docs/reliability.md).
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "cf/export/shards.hpp"
#include "export_test_util.hpp"

namespace cf::exporting {
namespace {

using namespace cf::exporting::test;

// What `cfgen shards verify` reports as a failure (its exit code is this).
bool verify_fails(const std::string& dir) {
  auto st = verify_dataset(dir);
  return !st.ok() || !st->ok() || !st->dataset_manifest_problem.empty();
}

void expect_every_damage_detected(const std::string& dir, const std::string& file, std::mt19937& rng) {
  SCOPED_TRACE(file);
  const std::string path = dir + "/" + file;
  const std::string pristine = read_file(path);
  ASSERT_FALSE(pristine.empty());
  ASSERT_FALSE(verify_fails(dir));
  std::vector<std::size_t> positions = {0, pristine.size() - 1, pristine.size() / 2};
  for (int i = 0; i < 60; ++i) positions.push_back(std::uniform_int_distribution<std::size_t>(0, pristine.size() - 1)(rng));
  for (std::size_t pos : positions) {
    std::string bad = pristine;
    bad[pos] = static_cast<char>(bad[pos] ^ std::uniform_int_distribution<int>(1, 255)(rng));
    write_text(path, bad);
    EXPECT_TRUE(verify_fails(dir)) << "byte " << pos << " changed, verify accepts it";
  }
  std::vector<std::size_t> lengths = {0, pristine.size() - 1};
  for (int i = 0; i < 20; ++i) lengths.push_back(std::uniform_int_distribution<std::size_t>(0, pristine.size() - 1)(rng));
  for (std::size_t len : lengths) {
    write_text(path, pristine.substr(0, len));
    EXPECT_TRUE(verify_fails(dir)) << "truncated to " << len << " bytes, verify accepts it";
  }
  write_text(path, pristine);
  EXPECT_FALSE(verify_fails(dir)) << "restored file not accepted";
}

TEST(ShardsCorruption, EverySingleByteChangeAndTruncationIsDetected) {
  std::mt19937 rng(18);
  for (Format f : {Format::kJsonl, Format::kWebDataset, Format::kInternVl}) {
    TempDir d("corrupt");
    auto r = run_export(options_for(f, d.str(), 2), read_file(tuples_file()));
    ASSERT_TRUE(r.ok()) << format_diagnostic(r.diagnostics().front());
    ASSERT_TRUE(merge_dataset(d.str(), {}).ok());
    const std::string data = f == Format::kWebDataset ? "t-00000-000.tar" : "t-00000.jsonl";
    for (const std::string& file : {data, std::string("t-00000.manifest.json"), std::string("t.dataset.json")})
      expect_every_damage_detected(d.str(), file, rng);
  }
}

// Exhaustive on the sealed files: every byte position of a shard manifest and of the dataset manifest (three
// changes each: flip the lowest bit, flip the case bit, a random non-zero XOR) and every truncation length
// breaks the seal, which verification checks before anything else in those files. (The data files are
// covered through their SHA-256 in the manifest: any change of their bytes changes it.)
TEST(ShardsCorruption, EveryByteAndEveryTruncationOfEverySealedFileBreaksItsSeal) {
  std::mt19937 rng(18);
  for (Format f : {Format::kJsonl, Format::kWebDataset, Format::kInternVl}) {
    TempDir d("seal_all");
    ASSERT_TRUE(run_export(options_for(f, d.str(), 2), read_file(tuples_file())).ok());
    ASSERT_TRUE(merge_dataset(d.str(), {}).ok());
    for (const std::string& file : {std::string("t-00000.manifest.json"), std::string("t-00001.manifest.json"),
                                    std::string("t.dataset.json")}) {
      SCOPED_TRACE(file);
      const std::string pristine = read_file(d.str() + "/" + file);
      ASSERT_FALSE(seal_problem(pristine));
      std::size_t missed = 0;
      for (std::size_t pos = 0; pos < pristine.size(); ++pos) {
        for (const int x : {1, 0x20, std::uniform_int_distribution<int>(1, 255)(rng)}) {
          std::string bad = pristine;
          bad[pos] = static_cast<char>(bad[pos] ^ x);
          if (!seal_problem(bad)) ++missed;
        }
      }
      for (std::size_t len = 0; len < pristine.size(); ++len)
        if (!seal_problem(pristine.substr(0, len))) ++missed;
      EXPECT_EQ(missed, 0u) << pristine.size() << " bytes";
    }
  }
}

TEST(ShardsCorruption, SealProblemNamesTruncationAndDamage) {
  TempDir d("seal");
  ASSERT_TRUE(run_export(options_for(Format::kJsonl, d.str(), 2), read_file(tuples_file())).ok());
  const std::string m = read_file(manifest_path(d.str(), "t", 0));
  EXPECT_FALSE(seal_problem(m));
  EXPECT_NE(seal_problem(m.substr(0, m.size() - 3))->find("truncated"), std::string::npos);
  std::string bad = m;
  bad[10] = static_cast<char>(bad[10] ^ 1);
  EXPECT_NE(seal_problem(bad)->find("do not match"), std::string::npos);
  // A damaged manifest reads as corrupt, with the file named.
  write_text(manifest_path(d.str(), "t", 0), bad);
  auto st = verify_dataset(d.str());
  ASSERT_TRUE(st.ok());
  ASSERT_EQ(st->shards.size(), 2u);
  EXPECT_EQ(st->shards[1].state, ShardStatus::State::kOk);
  EXPECT_EQ(st->shards[0].state, ShardStatus::State::kCorrupt);
  EXPECT_NE(st->shards[0].detail.find("t-00000.manifest.json"), std::string::npos) << st->shards[0].detail;
}

}  // namespace
}  // namespace cf::exporting
