// `cfgen generate` from Bench2Drive clips (--bench2drive, converted on the fly) and straight to learner
// shards (--format): each must equal the two-step pipeline it replaces (convert + generate, generate + export).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "run_cfgen.hpp"

namespace fs = std::filesystem;
using cf::cli::testing::repo;
using cf::cli::testing::run_cfgen;
using cf::cli::testing::slurp;

namespace {
fs::path tmp(const std::string& name) { return cf::cli::testing::scratch("cfgen_geninputs", name); }
std::vector<nlohmann::json> lines_of(const std::string& text) {
  std::vector<nlohmann::json> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(nlohmann::json::parse(l));
  return out;
}
const std::string kClip = repo("tests/data/bench2drive/Synthetic_Town99_Route7_Weather3");
const std::string kBadClip = repo("tests/data/bench2drive/Bad_Town99_Route8_Weather1");
const std::string kMap = repo("tests/data/bench2drive/Town99.xodr");
}  // namespace

// convert --shared-map: the town once as Town99.map.json, every frame referencing it (its traffic lights as the
// scene's own); the tuples equal those of the embedded frames and of the on-the-fly conversion.
TEST(CmdGenerateBench2Drive, SharedTownMapGivesTheSameTuples) {
  const auto scenes = tmp("b2d_shared"), direct = tmp("shared_direct.jsonl"), shared = tmp("shared.jsonl");
  fs::remove_all(scenes);
  auto c = run_cfgen("convert --bench2drive " + kClip + " --map " + kMap + " --shared-map -o " + scenes.string() + " --json");
  ASSERT_EQ(c.exit_code, 0) << c.err;
  ASSERT_TRUE(fs::exists(scenes / "Town99.map.json"));
  int referencing = 0;
  for (const auto& e : fs::directory_iterator(scenes)) {
    if (e.path().filename() == "Town99.map.json" || e.path().extension() != ".json") continue;
    const auto j = nlohmann::json::parse(slurp(e.path()));
    referencing += j["map"].contains("ref") ? 1 : 0;
  }
  EXPECT_EQ(referencing, 5);
  auto g = run_cfgen("generate " + scenes.string() + " -o " + shared.string() + " -j 2 -q");
  ASSERT_EQ(g.exit_code, 0) << g.err;
  auto d = run_cfgen("generate --bench2drive " + kClip + " --map " + kMap + " -o " + direct.string() + " -j 1 -q");
  ASSERT_EQ(d.exit_code, 0) << d.err;
  const std::string text = slurp(shared);
  ASSERT_FALSE(text.empty());
  EXPECT_TRUE(text == slurp(direct)) << "the shared-map frames label differently";
  EXPECT_EQ(run_cfgen("validate " + scenes.string()).exit_code, 0);
}

TEST(CmdGenerateBench2Drive, EqualsConvertThenGenerate) {
  const auto direct = tmp("direct.jsonl"), direct2 = tmp("direct_j2.jsonl"), two_step = tmp("two_step.jsonl");
  const auto summary = tmp("b2d_summary.json");
  const auto scenes = tmp("b2d_scenes");
  fs::remove_all(scenes);
  auto r = run_cfgen("generate --bench2drive " + kClip + " --map " + kMap + " -o " + direct.string() +
                     " -j 1 -q --summary-json " + summary.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto r2 = run_cfgen("generate --bench2drive " + kClip + " --map " + kMap + " -o " + direct2.string() + " -j 2 -q");
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  auto c = run_cfgen("convert --bench2drive " + kClip + " --map " + kMap + " -o " + scenes.string() + " --json");
  ASSERT_EQ(c.exit_code, 0) << c.err;
  auto g = run_cfgen("generate " + scenes.string() + " -o " + two_step.string() + " -j 1 -q");
  ASSERT_EQ(g.exit_code, 0) << g.err;

  const std::string text = slurp(direct);
  ASSERT_FALSE(text.empty());
  EXPECT_TRUE(text == slurp(direct2)) << "--jobs 2 differs from --jobs 1";
  EXPECT_TRUE(text == slurp(two_step)) << "on-the-fly conversion differs from convert + generate";

  // 60 frames at 10 Hz, 15 frames of history and 40 of future needed: decision frames 15..19.
  const auto conv = nlohmann::json::parse(c.out);
  EXPECT_EQ(conv["converted"], 5);
  const auto sj = nlohmann::json::parse(slurp(summary));
  EXPECT_EQ(sj["scenes_read"], conv["converted"]);
  EXPECT_EQ(sj["skipped_by_reason"]["bench2drive insufficient_history"], 15);
  EXPECT_EQ(sj["skipped_by_reason"]["bench2drive insufficient_future"], 40);
  EXPECT_EQ(sj["scenes_skipped"], 55);
  const auto tuples = lines_of(text);
  EXPECT_EQ(sj["tuples"], tuples.size());
  std::set<std::string> scene_ids;
  int references = 0;
  for (const auto& t : tuples) {
    scene_ids.insert(t["scene_id"].get<std::string>());
    references += t["origin"] == "reference" ? 1 : 0;
    EXPECT_EQ(t["source"], "bench2drive");
  }
  EXPECT_EQ(scene_ids.size(), 5u);
  EXPECT_EQ(references, 5);  // every frame has the expert future
  for (const auto& id : scene_ids) EXPECT_EQ(id.rfind("Synthetic_Town99_Route7_Weather3_", 0), 0u) << id;
}

TEST(CmdGenerateBench2Drive, EveryStrideSelectsDecisionFrames) {
  const auto out = tmp("every5.jsonl");
  const auto summary = tmp("every5.json");
  auto r = run_cfgen("generate --bench2drive " + kClip + " --map " + kMap + " --every 5 -o " + out.string() +
                     " -q --allow-partial --summary-json " + summary.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // --every 5 over frames 0..59 -> 12 decision frames; --allow-partial converts all of them.
  EXPECT_EQ(nlohmann::json::parse(slurp(summary))["scenes_read"], 12);
}

TEST(CmdGenerateBench2Drive, BadFramesAreReportedAndNothingIsWrittenUnlessSkipped) {
  const auto out = tmp("bad.jsonl");
  fs::remove(out);
  auto r = run_cfgen("generate --bench2drive " + kBadClip + " --map " + kMap + " --allow-partial -o " + out.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_NE(r.err.find("00001.json.gz: truncated gzip data"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("00003.json.gz: /bounding_boxes/0/location: missing required key"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("unknown class \"spaceship\""), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("5 error(s) in the clips; nothing written"), std::string::npos) << r.err;

  const auto summary = tmp("bad_summary.json");
  auto s = run_cfgen("generate --bench2drive " + kBadClip + " --map " + kMap + " --allow-partial --skip-invalid -q -o " +
                     out.string() + " --summary-json " + summary.string());
  ASSERT_EQ(s.exit_code, 0) << s.err;
  ASSERT_TRUE(fs::exists(out));
  const auto sj = nlohmann::json::parse(slurp(summary));
  // 7 frames: 00000 and 00006 are good; the 5 bad ones are skipped, each counted under its reason.
  EXPECT_EQ(sj["scenes_read"], 2);
  std::int64_t bad = 0;
  for (const auto& [k, v] : sj["skipped_by_reason"].items())
    if (k.rfind("bench2drive ", 0) == 0) bad += v.get<std::int64_t>();
  EXPECT_EQ(bad, 5);
  EXPECT_EQ(sj["scenes_skipped"], 5);

  // --strict stops at the first bad frame and writes nothing, even with --skip-invalid.
  fs::remove(out);
  auto st = run_cfgen("generate --bench2drive " + kBadClip + " --map " + kMap +
                      " --allow-partial --skip-invalid --strict -q -o " + out.string());
  EXPECT_EQ(st.exit_code, 1);
  EXPECT_FALSE(fs::exists(out));
}

TEST(CmdGenerateBench2Drive, InputErrors) {
  auto both = run_cfgen("generate " + repo("examples/scenes") + " --bench2drive " + kClip + " -o " +
                        tmp("x.jsonl").string());
  EXPECT_EQ(both.exit_code, 1);
  EXPECT_NE(both.err.find("either scene files or --bench2drive"), std::string::npos) << both.err;
  auto none = run_cfgen("generate -o " + tmp("x.jsonl").string());
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.err.find("no inputs"), std::string::npos) << none.err;
  auto not_clip = run_cfgen("generate --bench2drive " + repo("examples") + " -o " + tmp("x.jsonl").string());
  EXPECT_EQ(not_clip.exit_code, 1);
  EXPECT_NE(not_clip.err.find("not a Bench2Drive clip folder"), std::string::npos) << not_clip.err;
  auto bad_map = run_cfgen("generate --bench2drive " + kClip + " --map " + repo("examples/scenes/red_light.json") +
                           " -o " + tmp("x.jsonl").string());
  EXPECT_EQ(bad_map.exit_code, 1);
  EXPECT_NE(bad_map.err.find("red_light.json"), std::string::npos) << bad_map.err;
  EXPECT_FALSE(fs::exists(tmp("x.jsonl")));
}

// The map, routes and map-cache inputs of --bench2drive: bad files get their exact diagnostic and nothing is
// written; the cache is written once, then read, and never changes the output (an unwritable cache is a
// warning only).
TEST(CmdGenerateBench2Drive, MapRoutesAndCacheInputs) {
  const auto out = tmp("maps.jsonl");
  auto write = [](const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; };
  const auto not_xml = tmp("hello.xodr"), not_odr = tmp("scenario.xodr"), bad_routes = tmp("routes.xml");
  write(not_xml, "hello");
  write(not_odr, "<OpenSCENARIO/>");
  write(bad_routes, "<routes><route id=\"1\"");
  fs::remove(out);
  auto r1 = run_cfgen("generate --bench2drive " + kClip + " --map " + not_xml.string() + " -q -o " + out.string());
  EXPECT_EQ(r1.exit_code, 1);
  EXPECT_EQ(r1.err, not_xml.string() + ":1:6: XML parse error: No document element found\n");
  auto r2 = run_cfgen("generate --bench2drive " + kClip + " --map " + not_odr.string() + " -q -o " + out.string());
  EXPECT_EQ(r2.exit_code, 1);
  EXPECT_EQ(r2.err, not_odr.string() + ":1:2: not an OpenDRIVE file: root element is <OpenSCENARIO>\n");
  auto r3 = run_cfgen("generate --bench2drive " + kClip + " --map " + kMap + " --routes " + bad_routes.string() +
                      " -q -o " + out.string());
  EXPECT_EQ(r3.exit_code, 1);
  EXPECT_EQ(r3.err, bad_routes.string() + ":1: invalid XML: Error parsing start element tag\n");
  EXPECT_FALSE(fs::exists(out));

  // Reference without a cache, then a cold and a warm cache: the same bytes.
  const auto plain = tmp("maps_plain.jsonl"), cold = tmp("maps_cold.jsonl"), warm = tmp("maps_warm.jsonl");
  const auto cache = tmp("map_cache");
  fs::remove_all(cache);
  ASSERT_EQ(run_cfgen("generate --bench2drive " + kClip + " --map " + kMap + " -q -o " + plain.string()).exit_code, 0);
  ASSERT_EQ(run_cfgen("generate --bench2drive " + kClip + " --map " + kMap + " --map-cache " + cache.string() +
                      " -q -o " + cold.string())
                .exit_code,
            0);
  std::vector<fs::path> entries;
  for (const auto& e : fs::directory_iterator(cache)) entries.push_back(e.path());
  ASSERT_EQ(entries.size(), 1u);
  EXPECT_EQ(entries[0].extension(), ".cfmap");
  const auto written = fs::last_write_time(entries[0]);
  ASSERT_EQ(run_cfgen("generate --bench2drive " + kClip + " --map " + kMap + " --map-cache " + cache.string() +
                      " -q -o " + warm.string())
                .exit_code,
            0);
  EXPECT_EQ(fs::last_write_time(entries[0]), written);  // read, not rewritten
  EXPECT_TRUE(slurp(cold) == slurp(plain));
  EXPECT_TRUE(slurp(warm) == slurp(plain));

  const auto file_not_dir = tmp("cache_is_a_file");
  write(file_not_dir, "x");
  const auto w = tmp("maps_nocache.jsonl");
  auto r4 = run_cfgen("generate --bench2drive " + kClip + " --map " + kMap + " --map-cache " + file_not_dir.string() +
                      " -q -o " + w.string());
  EXPECT_EQ(r4.exit_code, 0) << r4.err;
  const std::string entry = (file_not_dir / entries[0].filename()).string();
  EXPECT_EQ(r4.err, entry + ": warning: cannot write the map cache: cannot create the lock file " + entry +
                        ".lock: Not a directory\n");
  EXPECT_TRUE(slurp(w) == slurp(plain));
}

#ifdef CF_TEST_HAVE_EXPORT
namespace {
/// Every data file of an export directory (manifests excluded: they fingerprint different inputs).
std::map<std::string, std::string> data_files(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string name = fs::relative(e.path(), dir).string();
    if (name.find("manifest") != std::string::npos || name.find("dataset.json") != std::string::npos) continue;
    out[name] = slurp(e.path());
  }
  return out;
}
}  // namespace

TEST(CmdGenerateFormat, EqualsGenerateThenExportForEveryFormat) {
  const auto tuples = tmp("fmt_tuples.jsonl");
  ASSERT_EQ(run_cfgen("generate " + repo("examples/scenes") + " -o " + tuples.string() + " -q").exit_code, 0);
  for (const std::string fmt : {"internvl", "webdataset", "llava", "jsonl"}) {
    const auto direct = tmp("fmt_direct_" + fmt), two = tmp("fmt_two_" + fmt);
    fs::remove_all(direct);
    fs::remove_all(two);
    auto d = run_cfgen("generate " + repo("examples/scenes") + " --format " + fmt + " -o " + direct.string() +
                       " --num-shards 3 --no-env -q");
    ASSERT_EQ(d.exit_code, 0) << fmt << ": " << d.err;
    auto e = run_cfgen("export " + tuples.string() + " --format " + fmt + " -o " + two.string() +
                       " --num-shards 3 --no-env -q");
    ASSERT_EQ(e.exit_code, 0) << fmt << ": " << e.err;
    const auto a = data_files(direct), b = data_files(two);
    EXPECT_GE(a.size(), 3u) << fmt;
    EXPECT_TRUE(a == b) << fmt << ": generate --format differs from generate + export";
    EXPECT_EQ(run_cfgen("shards verify -q " + direct.string()).exit_code, 0) << fmt;
  }
}

TEST(CmdGenerateFormat, ShardWorkersUnionEqualsOneProcess) {
  const auto workers = tmp("fmt_workers"), single = tmp("fmt_single");
  fs::remove_all(workers);
  fs::remove_all(single);
  std::int64_t other_shards = 0, read = 0;
  for (int k = 0; k < 4; ++k) {
    const auto summary = tmp("fmt_worker_" + std::to_string(k) + ".json");
    auto r = run_cfgen("generate " + repo("examples/scenes") + " --format internvl -o " + workers.string() +
                       " --num-shards 4 --shard-index " + std::to_string(k) + " -q --summary-json " +
                       summary.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto sj = nlohmann::json::parse(slurp(summary));
    other_shards += sj["scenes_other_shards"].get<std::int64_t>();
    read += sj["scenes_read"].get<std::int64_t>();
  }
  // Every scene is generated by exactly one worker and skipped by the three others.
  EXPECT_EQ(read, 6);
  EXPECT_EQ(other_shards, 3 * 6);
  ASSERT_EQ(run_cfgen("generate " + repo("examples/scenes") + " --format internvl -o " + single.string() +
                      " --num-shards 4 --no-env -q")
                .exit_code,
            0);
  ASSERT_EQ(run_cfgen("shards merge -q " + workers.string()).exit_code, 0);
  ASSERT_EQ(run_cfgen("shards merge -q " + single.string()).exit_code, 0);
  EXPECT_TRUE(data_files(workers) == data_files(single));
  // A rerun of a finished worker reuses its verified shard and generates nothing.
  const auto summary = tmp("fmt_rerun.json");
  auto again = run_cfgen("generate " + repo("examples/scenes") + " --format internvl -o " + workers.string() +
                         " --num-shards 4 --shard-index 1 --summary-json " + summary.string());
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.err.find("reused: manifest verified"), std::string::npos) << again.err;
  EXPECT_EQ(nlohmann::json::parse(slurp(summary))["scenes_read"], 0);
}

TEST(CmdGenerateFormat, UnknownFormatIsAnErrorAndWritesNothing) {
  const auto dir = tmp("fmt_bad");
  fs::remove_all(dir);
  auto r = run_cfgen("generate " + repo("examples/scenes") + " --format parquet -o " + dir.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("--format: expected internvl, webdataset, llava or jsonl, got 'parquet'"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir));
}
#endif
