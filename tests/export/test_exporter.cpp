// Exporter: golden files per format, InternVL invariants, sharded == single-process, resume, bad input.
#include "cf/export/exporter.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "cf/export/shard.hpp"
#include "cf/export/shards.hpp"
#include "export_test_util.hpp"

namespace cf::exporting {
namespace {

using namespace cf::exporting::test;
using nlohmann::json;

std::string golden_dir(const std::string& c) { return std::string(CF_REPO_DIR) + "/tests/golden/export/" + c; }

// Compares every file of `dir` with tests/golden/export/<case>/ byte for byte (CF_UPDATE_GOLDEN=1 rewrites).
void expect_golden(const std::string& dir, const std::string& c) {
  const auto got = tree(dir);
  const std::string g = golden_dir(c);
  const char* upd = std::getenv("CF_UPDATE_GOLDEN");
  if (upd && std::string(upd) == "1") {
    fs::remove_all(g);
    for (const auto& [rel, bytes] : got) write_text(g + "/" + rel, bytes);
    return;
  }
  ASSERT_TRUE(fs::is_directory(g)) << "missing golden " << g << " (run with CF_UPDATE_GOLDEN=1)";
  const auto want = tree(g);
  std::set<std::string> got_names, want_names;
  for (const auto& [k, v] : got) got_names.insert(k);
  for (const auto& [k, v] : want) want_names.insert(k);
  EXPECT_EQ(got_names, want_names);
  for (const auto& [rel, bytes] : want) {
    auto it = got.find(rel);
    if (it != got.end()) {
      EXPECT_TRUE(it->second == bytes) << "differs from golden: " << c << "/" << rel;
    }
  }
}

void export_and_merge(Format f, const std::string& out, int shards) {
  auto s = run_export(options_for(f, out, shards), read_file(tuples_file()), tuples_file());
  ASSERT_TRUE(s.ok()) << format_diagnostic(s.diagnostics().front());
  auto m = merge_dataset(out, {});
  ASSERT_TRUE(m.ok()) << format_diagnostic(m.diagnostics().front());
}

TEST(ExporterGolden, EachFormat) {
  for (Format f : {Format::kInternVl, Format::kLlava, Format::kJsonl, Format::kWebDataset}) {
    TempDir d(std::string("golden_") + std::string(format_name(f)));
    export_and_merge(f, d.str(), 2);
    expect_golden(d.str(), std::string(format_name(f)));
  }
}

TEST(ExporterInternVl, PlaceholdersImagesAndMetaLengths) {
  TempDir d("ivl");
  export_and_merge(Format::kInternVl, d.str(), 3);
  const json meta = json::parse(read_file(d.str("t.meta.json")));
  ASSERT_EQ(meta.size(), 3u);
  std::int64_t total = 0;
  for (const auto& [key, e] : meta.items()) {
    const auto lines = lines_of(read_file(d.str(e["annotation"].get<std::string>())));
    EXPECT_EQ(e["length"].get<std::size_t>(), lines.size()) << key;
    EXPECT_EQ(e["repeat_time"], 1);
    EXPECT_EQ(e["data_augment"], false);
    total += static_cast<std::int64_t>(lines.size());
    for (const auto& l : lines) {
      const json r = json::parse(l);
      const std::string human = r["conversations"][0]["value"];
      std::size_t placeholders = 0;
      for (auto p = human.find("<image>"); p != std::string::npos; p = human.find("<image>", p + 1)) ++placeholders;
      const std::size_t images = !r.contains("image") ? 0 : r["image"].is_string() ? 1 : r["image"].size();
      EXPECT_EQ(placeholders, images) << l;
      EXPECT_EQ(r["conversations"][0]["from"], "human");
      EXPECT_EQ(r["conversations"][1]["from"], "gpt");
      EXPECT_EQ(r["path"].size(), 8u);
      EXPECT_EQ(r["speed"].size(), 8u);
      EXPECT_TRUE(r["executable"].is_boolean());
      // Scenes 0-3 carry four 2 Hz rgb_front frames (the rgb_left frame is not used); 4-5 none.
      const std::string scene = r["scene_id"];
      EXPECT_EQ(images, scene < "Town01_Route04" ? 4u : 0u) << scene;
      EXPECT_EQ(shard_of(scene, 3), std::stoi(key.substr(2))) << "record in the wrong shard";
    }
  }
  EXPECT_EQ(total, 18);
}

TEST(ExporterSharding, WorkersUnionEqualsSingleProcessByteForByte) {
  for (Format f : {Format::kInternVl, Format::kWebDataset, Format::kLlava, Format::kJsonl}) {
    TempDir single("single"), workers("workers");
    export_and_merge(f, single.str(), 3);
    for (int i = 2; i >= 0; --i) {  // any order
      auto s = run_export(options_for(f, workers.str(), 3, i), read_file(tuples_file()), tuples_file());
      ASSERT_TRUE(s.ok());
      ASSERT_EQ(s->shards.size(), 1u);
      EXPECT_EQ(s->shards[0].index, i);
    }
    ASSERT_TRUE(merge_dataset(workers.str(), {}).ok());
    const auto a = tree(single.str()), b = tree(workers.str());
    EXPECT_EQ(a.size(), b.size());
    for (const auto& [rel, bytes] : a) EXPECT_TRUE(b.count(rel) && b.at(rel) == bytes) << format_name(f) << " " << rel;
  }
}

TEST(ExporterSharding, SameRecordsForAnyShardCount) {
  TempDir one("one"), five("five");
  export_and_merge(Format::kJsonl, one.str(), 1);
  export_and_merge(Format::kJsonl, five.str(), 5);
  auto a = lines_of(read_file(one.str("t.jsonl"))), b = lines_of(read_file(five.str("t.jsonl")));
  EXPECT_EQ(a, lines_of(read_file(tuples_file())));  // jsonl passes lines through untouched, input order
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  EXPECT_EQ(a, b);
}

TEST(ExporterResume, ReusesVerifiedShardsAndRedoesCorruptOnes) {
  TempDir d("resume");
  const auto o = options_for(Format::kInternVl, d.str(), 3);
  auto first = run_export(o, read_file(tuples_file()), tuples_file());
  ASSERT_TRUE(first.ok());
  const auto before = tree(d.str());
  auto again = run_export(o, read_file(tuples_file()), tuples_file());
  ASSERT_TRUE(again.ok());
  for (const auto& s : again->shards) EXPECT_TRUE(s.reused) << s.index;
  {
    auto ex = Exporter::create(o);
    ASSERT_TRUE(ex.ok());
    EXPECT_TRUE((*ex)->pending_shards().empty());
  }
  // Corrupt shard 1's annotation: only shard 1 is redone, and the result is what it was.
  write_text(d.str("t-00001.jsonl"), "garbage\n");
  auto third = run_export(o, read_file(tuples_file()), tuples_file());
  ASSERT_TRUE(third.ok());
  for (const auto& s : third->shards) EXPECT_EQ(s.reused, s.index != 1) << s.index;
  EXPECT_EQ(tree(d.str()), before);
  // Changed inputs: nothing is reused.
  auto o2 = o;
  o2.inputs[0].sha256 = std::string(64, '0');
  auto fourth = run_export(o2, read_file(tuples_file()), tuples_file());
  ASSERT_TRUE(fourth.ok());
  for (const auto& s : fourth->shards) EXPECT_FALSE(s.reused);
}

TEST(ExporterResume, RefusesADirectoryWithAnotherLayout) {
  TempDir d("layout");
  ASSERT_TRUE(run_export(options_for(Format::kInternVl, d.str(), 3), read_file(tuples_file())).ok());
  auto ex = Exporter::create(options_for(Format::kInternVl, d.str(), 4));
  ASSERT_FALSE(ex.ok());
  EXPECT_NE(ex.diagnostics()[0].message.find("with 3 shard(s)"), std::string::npos);
}

TEST(ExporterInput, BadLinesAreDiagnosedAndNothingIsWritten) {
  const auto lines = lines_of(read_file(tuples_file()));
  json broken = json::parse(lines[1]);
  broken["path"][3] = {1.0};
  json no_text = json::parse(lines[2]);
  no_text["instruction"].erase("text");
  const std::string text = lines[0] + "\n" + broken.dump() + "\n{not json\n" + no_text.dump() + "\n" + lines[0] + "\n";
  TempDir d("bad");
  auto r = run_export(options_for(Format::kInternVl, d.str(), 1), text, "bad.jsonl");
  ASSERT_FALSE(r.ok());
  std::vector<std::string> got;
  for (const auto& dg : r.diagnostics()) got.push_back(format_diagnostic(dg));
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[0], "bad.jsonl:2: /path/3: expected [x_m, y_m]");
  EXPECT_EQ(got[1].rfind("bad.jsonl:3:3: invalid JSON: syntax error while parsing object key", 0), 0u) << got[1];
  EXPECT_EQ(got[2], "bad.jsonl:4: /instruction/text: required field missing");
  EXPECT_EQ(got[3].rfind("bad.jsonl:5: /tuple_id: duplicate tuple id", 0), 0u) << got[3];
  EXPECT_TRUE(tree(d.str()).empty()) << "partial output left behind";
}

TEST(ExporterInput, MissingImageUnderImageRootIsAnError) {
  TempDir d("noimg"), root("noimg_root");
  auto o = options_for(Format::kInternVl, d.str(), 1);
  o.images.image_root = root.str();
  auto r = run_export(o, lines_of(read_file(tuples_file()))[0], "x.jsonl");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.diagnostics()[0].field, "/sensors/0/path");
  EXPECT_NE(r.diagnostics()[0].message.find("image not found"), std::string::npos);
}

// Random-noise PNG frames for the first four scenes (so tar parts fill up and tiles have content).
void make_frames(const std::string& root, int w, int h) {
  cv::RNG rng(7);
  for (int s = 0; s < 4; ++s)
    for (int i = 0; i < 4; ++i) {
      cv::Mat img(h, w, CV_8UC3);
      rng.fill(img, cv::RNG::UNIFORM, 0, 256);
      char p[160];
      std::snprintf(p, sizeof p, "%s/Town01_Route%02d_00040/camera/rgb_front/%05d.png", root.c_str(), s, i);
      fs::create_directories(fs::path(p).parent_path());
      ASSERT_TRUE(cv::imwrite(p, img));
    }
}

TEST(ExporterInternVl, PreprocessWritesTilesBesideTheJsonl) {
  TempDir d("pre"), root("pre_root");
  make_frames(root.str(), 320, 180);
  auto o = options_for(Format::kInternVl, d.str(), 2);
  o.images.image_root = root.str();
  o.images.preprocess = true;
  auto r = run_export(o, read_file(tuples_file()));
  ASSERT_TRUE(r.ok()) << format_diagnostic(r.diagnostics().front());
  std::int64_t images = 0;
  for (const auto& s : r->shards) images += s.images;
  EXPECT_EQ(images, 4 * 4 * 2);  // 4 scenes x 4 frames x 2 tiles, once each although 3 tuples share them
  ASSERT_TRUE(merge_dataset(d.str(), {}).ok());
  const json meta = json::parse(read_file(d.str("t.meta.json")));
  for (const auto& [key, e] : meta.items()) {
    EXPECT_EQ(e["root"], "");
    EXPECT_EQ(e["max_dynamic_patch"], 1);
    for (const auto& l : lines_of(read_file(d.str(e["annotation"].get<std::string>())))) {
      const json rec = json::parse(l);
      if (!rec.contains("image")) continue;
      ASSERT_EQ(rec["image"].size(), 8u);
      const std::string human = rec["conversations"][0]["value"];
      EXPECT_EQ(human.rfind("Frame-1 left: <image>\nFrame-1 right: <image>\nFrame-2 left:", 0), 0u) << human;
      for (std::size_t i = 0; i < 8; ++i) {
        const std::string p = rec["image"][i];
        EXPECT_EQ(p.rfind(key + "/", 0), 0u) << "tile outside its shard's directory: " << p;
        const cv::Mat t = cv::imread(d.str(p));
        ASSERT_FALSE(t.empty()) << p;
        EXPECT_EQ(t.cols, 448);
        EXPECT_EQ(t.rows, 448);
        EXPECT_EQ(rec["width_list"][i], 448);
      }
    }
  }
  // Every tile is listed (with its checksum) in its shard's manifest.
  auto st = verify_dataset(d.str());
  ASSERT_TRUE(st.ok());
  std::int64_t listed = 0;
  for (const auto& m : st->manifests)
    for (const auto& f : m.files) listed += f.kind == "image";
  EXPECT_EQ(listed, 32);
}

TEST(ExporterInternVl, RawFramesGetSizesFromTheHeaders) {
  TempDir d("raw"), root("raw_root");
  make_frames(root.str(), 64, 36);
  auto o = options_for(Format::kInternVl, d.str(), 1);
  o.images.image_root = root.str();
  ASSERT_TRUE(run_export(o, read_file(tuples_file())).ok());
  const json rec = json::parse(lines_of(read_file(d.str("t-00000.jsonl")))[0]);
  EXPECT_EQ(rec["image"][0], "Town01_Route00_00040/camera/rgb_front/00000.png");
  EXPECT_EQ(rec["width_list"], json({64, 64, 64, 64}));
  EXPECT_EQ(rec["height_list"], json({36, 36, 36, 36}));
}

TEST(ExporterWebDataset, PythonTarfileReadsShardsAndPartsRollOver) {
  TempDir d("wds"), root("wds_root");
  make_frames(root.str(), 320, 320);  // ~300 KB noise PNGs: four frames per sample exceed 1 MiB
  auto o = options_for(Format::kWebDataset, d.str(), 1);
  o.images.image_root = root.str();
  o.wds_shard_bytes = 1u << 20;
  ASSERT_TRUE(run_export(o, read_file(tuples_file())).ok());
  ASSERT_TRUE(merge_dataset(d.str(), {}).ok());
  const json wids = json::parse(read_file(d.str("t.wids.json")));
  EXPECT_EQ(wids["__kind__"], "wids-shard-index-v1");
  std::string args;
  std::int64_t nsamples = 0;
  for (const auto& s : wids["shardlist"]) {
    args += " " + d.str(s["url"].get<std::string>());
    EXPECT_EQ(s["filesize"].get<std::uintmax_t>(), fs::file_size(d.str(s["url"].get<std::string>())));
    nsamples += s["nsamples"].get<std::int64_t>();
  }
  EXPECT_GE(wids["shardlist"].size(), 3u) << "1 MiB target should split 4 image samples over several parts";
  EXPECT_EQ(nsamples, 6);
  int rc = 0;
  const std::string out = run_command(std::string(CF_PYTHON3) + " " + CF_EXPORT_TEST_DIR + "/read_wds.py" + args, rc);
  ASSERT_EQ(rc, 0) << out;
  const json got = json::parse(out);
  std::size_t samples = 0;
  for (const auto& t : got["tars"]) {
    for (const auto& m : t["members"]) {
      EXPECT_EQ(m["mode"], 0644);
      EXPECT_EQ(m["mtime"], 0);
      EXPECT_EQ(m["uid"], 0);
      EXPECT_EQ(m["type"], "0");
      EXPECT_EQ(m["ustar"], true) << m["name"];
    }
    for (const auto& s : t["samples"]) {
      ++samples;
      const std::string key = s["__key__"];
      EXPECT_EQ(key.find('.'), std::string::npos);
      const json& rec = s["json"];
      EXPECT_EQ(rec["tuples"].size(), 3u);
      const bool has_frames = key < "Town01_Route04";
      EXPECT_EQ(s["exts"], has_frames ? json({"json", "f0.png", "f1.png", "f2.png", "f3.png"}) : json({"json"}));
      for (const auto& tup : rec["tuples"]) EXPECT_EQ(tup.value("image", json::array()).size(), has_frames ? 4u : 0u);
    }
  }
  EXPECT_EQ(samples, 6u);
}

}  // namespace
}  // namespace cf::exporting
