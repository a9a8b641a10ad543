#include "cf/export/shard.hpp"

#include <gtest/gtest.h>

#include <map>

#include "cf/export/sha256.hpp"

namespace cf::exporting {
namespace {

TEST(Shard, HashIsFirstEightBytesOfSha256BigEndian) {
  // sha256("abc") = ba7816bf8f01cfea...
  EXPECT_EQ(scene_hash64("abc"), 0xba7816bf8f01cfeaULL);
  EXPECT_EQ(shard_of("abc", 7), static_cast<int>(0xba7816bf8f01cfeaULL % 7));
}

TEST(Shard, EverySceneInExactlyOneShardAndRoughlyBalanced) {
  const int n = 4;
  std::map<int, int> count;
  for (int s = 0; s < 4000; ++s) {
    const std::string id = "Town05_Route" + std::to_string(s);
    int owners = 0;
    for (int i = 0; i < n; ++i) owners += scene_in_shard(id, i, n) ? 1 : 0;
    ASSERT_EQ(owners, 1) << id;
    ++count[shard_of(id, n)];
  }
  for (const auto& [i, c] : count) EXPECT_NEAR(c, 1000, 150) << "shard " << i;
  EXPECT_THROW(scene_in_shard("x", 4, 4), std::invalid_argument);
}

EnvLookup env_of(std::map<std::string, std::string> m) {
  return [m](const std::string& k) -> std::optional<std::string> {
    auto it = m.find(k);
    if (it == m.end()) return std::nullopt;
    return it->second;
  };
}

TEST(Shard, SelectionFromOptionsAndEnvironment) {
  auto r = resolve_shard_selection(2, 4, env_of({{"SLURM_ARRAY_TASK_ID", "1"}}));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(*r->index, 2);
  EXPECT_EQ(r->index_source, "--shard-index");

  r = resolve_shard_selection(std::nullopt, 4, env_of({{"SLURM_ARRAY_TASK_ID", "3"}, {"SLURM_ARRAY_TASK_COUNT", "1"}}));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(*r->index, 3);
  EXPECT_EQ(r->num_shards, 4);  // the explicit count wins over a resubmitted subset's count
  EXPECT_EQ(r->index_source, "SLURM_ARRAY_TASK_ID");

  r = resolve_shard_selection(std::nullopt, std::nullopt,
                              env_of({{"SLURM_ARRAY_TASK_ID", "1"}, {"SLURM_ARRAY_TASK_COUNT", "4"}}));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->num_shards, 4);
  EXPECT_EQ(r->count_source, "SLURM_ARRAY_TASK_COUNT");

  r = resolve_shard_selection(std::nullopt, 3, env_of({{"JOB_COMPLETION_INDEX", "2"}}));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->index_source, "JOB_COMPLETION_INDEX");
  EXPECT_TRUE(r->writes(2));
  EXPECT_FALSE(r->writes(1));

  r = resolve_shard_selection(std::nullopt, std::nullopt, env_of({}));
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->index.has_value());
  EXPECT_EQ(r->num_shards, 1);

  // use_env = false ignores the environment.
  r = resolve_shard_selection(std::nullopt, std::nullopt, env_of({{"SLURM_ARRAY_TASK_ID", "1"}}), false);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->index.has_value());
}

TEST(Shard, SelectionErrorsNameTheSource) {
  auto r = resolve_shard_selection(std::nullopt, std::nullopt, env_of({{"JOB_COMPLETION_INDEX", "2"}}));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.diagnostics()[0].file, "JOB_COMPLETION_INDEX");
  EXPECT_NE(r.diagnostics()[0].message.find("--num-shards"), std::string::npos);

  r = resolve_shard_selection(std::nullopt, std::nullopt, env_of({{"SLURM_ARRAY_TASK_ID", "x1"}}));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.diagnostics()[0].file, "SLURM_ARRAY_TASK_ID");

  r = resolve_shard_selection(std::nullopt, std::nullopt, env_of({{"SLURM_ARRAY_TASK_ID", "2"}, {"SLURM_ARRAY_TASK_COUNT", "1"}}));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.diagnostics()[0].message.find("outside [0, 1)"), std::string::npos);

  r = resolve_shard_selection(0, 0, env_of({}));
  ASSERT_FALSE(r.ok());
}

TEST(Shard, ArrayRanges) {
  EXPECT_EQ(array_ranges({}), "");
  EXPECT_EQ(array_ranges({2}), "2");
  EXPECT_EQ(array_ranges({1, 3, 4}), "1,3-4");
  EXPECT_EQ(array_ranges({8, 1, 3, 5, 4, 4}), "1,3-5,8");
  EXPECT_EQ(shard_number(3), "00003");
  EXPECT_EQ(shard_number(123456), "123456");
}

}  // namespace
}  // namespace cf::exporting
