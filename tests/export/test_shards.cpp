// Shard manifests, verify (missing / corrupt / stale shards named as an --array list) and merge.
#include "cf/export/shards.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cf/export/shard.hpp"
#include "export_test_util.hpp"

namespace cf::exporting {
namespace {

using namespace cf::exporting::test;

void export_shards(const std::string& dir, Format f = Format::kInternVl, int n = 5) {
  auto r = run_export(options_for(f, dir, n), read_file(tuples_file()));
  ASSERT_TRUE(r.ok()) << format_diagnostic(r.diagnostics().front());
}

TEST(Shards, ManifestRoundTrip) {
  TempDir d("manifest");
  export_shards(d.str());
  auto m = read_manifest(manifest_path(d.str(), "t", 2));
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m->shard_index, 2);
  EXPECT_EQ(m->num_shards, 5);
  EXPECT_EQ(m->tool_version, "cfgen test");
  std::string digest;
  for (int i = 0; i < 32; ++i) digest += "3f";
  EXPECT_EQ(m->thresholds_digests, std::vector<std::string>{digest});
  ASSERT_EQ(m->inputs.size(), 1u);
  EXPECT_EQ(m->inputs[0].path, "tests/data/export/tuples.jsonl");
  EXPECT_EQ(manifest_json(*m), read_file(manifest_path(d.str(), "t", 2)));
  EXPECT_TRUE(verify_manifest_files(d.str(), *m).empty());
  std::int64_t tuples = 0;
  for (int i = 0; i < 5; ++i) tuples += read_manifest(manifest_path(d.str(), "t", i))->tuples;
  EXPECT_EQ(tuples, 18);
}

TEST(Shards, VerifyNamesCorruptMissingAndStaleShards) {
  TempDir d("verify");
  export_shards(d.str());
  auto ok = verify_dataset(d.str());
  ASSERT_TRUE(ok.ok());
  EXPECT_TRUE(ok->ok());
  EXPECT_EQ(ok->num_shards, 5);

  // Flip one byte of shard 3's annotation (same size: only the checksum can tell).
  std::string a = read_file(d.str("t-00003.jsonl"));
  ASSERT_FALSE(a.empty());
  a[a.size() / 2] ^= 0x20;
  write_text(d.str("t-00003.jsonl"), a);
  // Shard 1 never finished: no manifest. Shard 4: a manifest from another input.
  fs::remove(manifest_path(d.str(), "t", 1));
  auto m = read_manifest(manifest_path(d.str(), "t", 4));
  ASSERT_TRUE(m.ok());
  ShardManifest stale = *m;
  stale.inputs[0].sha256 = std::string(64, 'a');
  write_text(manifest_path(d.str(), "t", 4), manifest_json(stale));

  auto st = verify_dataset(d.str());
  ASSERT_TRUE(st.ok());
  EXPECT_FALSE(st->ok());
  EXPECT_EQ(st->bad_indices(), (std::vector<int>{1, 3, 4}));
  EXPECT_EQ(array_ranges(st->bad_indices()), "1,3-4");
  EXPECT_EQ(st->shards[3].state, ShardStatus::State::kCorrupt);
  EXPECT_NE(st->shards[3].detail.find("t-00003.jsonl: sha256"), std::string::npos) << st->shards[3].detail;
  EXPECT_EQ(st->shards[1].state, ShardStatus::State::kMissing);
  EXPECT_EQ(st->shards[4].state, ShardStatus::State::kStale);

  auto merged = merge_dataset(d.str(), {});
  ASSERT_FALSE(merged.ok());
  EXPECT_NE(merged.diagnostics().back().message.find("--array=1,3-4"), std::string::npos);
  EXPECT_FALSE(fs::exists(d.str("t.meta.json")));
  EXPECT_FALSE(fs::exists(d.str("t.dataset.json")));

  // A truncated file is caught by its size before hashing.
  fs::resize_file(d.str("t-00000.jsonl"), 3);
  st = verify_dataset(d.str());
  EXPECT_EQ(st->shards[0].state, ShardStatus::State::kCorrupt);
  EXPECT_NE(st->shards[0].detail.find("size 3 bytes"), std::string::npos);
}

TEST(Shards, MalformedManifestIsCorruptWithPointer) {
  TempDir d("badman");
  export_shards(d.str(), Format::kJsonl, 2);
  write_text(manifest_path(d.str(), "t", 1), "{\"format\": \"cfgen.export.shard\", \"version\": 1}\n");
  auto st = verify_dataset(d.str());
  ASSERT_TRUE(st.ok());
  EXPECT_EQ(st->shards[1].state, ShardStatus::State::kCorrupt);
  EXPECT_NE(st->shards[1].detail.find("t-00001.manifest.json: /name: missing"), std::string::npos) << st->shards[1].detail;
}

TEST(Shards, NoDatasetIsADiagnostic) {
  TempDir d("empty");
  auto st = verify_dataset(d.str());
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.diagnostics()[0].message.find("no shard manifests"), std::string::npos);
}

TEST(Shards, MergeDatasetManifestCountsAndOrder) {
  TempDir d("merge");
  export_shards(d.str(), Format::kLlava, 3);
  auto r = merge_dataset(d.str(), {});
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->tuples, 18);
  const auto ds = nlohmann::json::parse(read_file(d.str("t.dataset.json")));
  EXPECT_EQ(ds["counts"]["tuples"], 18);
  EXPECT_EQ(ds["counts"]["scenes"], 6);
  EXPECT_EQ(ds["counts"]["executable"], 12);
  EXPECT_EQ(ds["shards"].size(), 3u);
  const auto all = nlohmann::json::parse(read_file(d.str("t.llava.json")));
  ASSERT_EQ(all.size(), 18u);
  // Order: shard index, then input order within a shard.
  int last_shard = -1;
  for (const auto& rec : all) {
    const int s = shard_of(rec["scene_id"].get<std::string>(), 3);
    EXPECT_GE(s, last_shard);
    last_shard = s;
  }
}

}  // namespace
}  // namespace cf::exporting
