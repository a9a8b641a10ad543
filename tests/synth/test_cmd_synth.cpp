// `cfgen synth` end to end through the built binary: byte-identical reruns, valid scenes, --then-generate,
// --json, --help and exit codes.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "run_cfgen.hpp"

namespace {

namespace fs = std::filesystem;

using CmdRun = cf::cli::testing::Run;
using cf::cli::testing::slurp;
CmdRun cfgen(const std::string& args) { return cf::cli::testing::run_cfgen(args); }

std::map<std::string, std::string> read_dir(const fs::path& d) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::directory_iterator(d)) {
    std::ifstream in(e.path(), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    out[e.path().filename().string()] = ss.str();
  }
  return out;
}

class CmdSynth : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cf_test_cmd_synth_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(CmdSynth, RerunIsByteIdenticalAndScenesValidate) {
  const std::string common = "synth --net grid --seed 11 --scenes 4 --egos-per-time 2 --json -q";
  const CmdRun a = cfgen(common + " -o \"" + (dir_ / "a").string() + "\" --then-generate \"" + (dir_ / "a.jsonl").string() + "\"");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const CmdRun b = cfgen(common + " -o \"" + (dir_ / "b").string() + "\" --then-generate \"" + (dir_ / "b.jsonl").string() + "\"");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const auto fa = read_dir(dir_ / "a"), fb = read_dir(dir_ / "b");
  ASSERT_EQ(fa.size(), 5u);  // 4 scenes and the network's shared map
  ASSERT_TRUE(fa.count("grid.map.json"));
  EXPECT_EQ(fa, fb);
  const std::string ta = slurp(dir_ / "a.jsonl");
  EXPECT_FALSE(ta.empty());
  EXPECT_EQ(ta, slurp(dir_ / "b.jsonl"));

  const auto j = nlohmann::json::parse(a.out);
  EXPECT_EQ(j.at("scenes").get<int>(), 4);
  EXPECT_EQ(j.at("net").get<std::string>(), "grid");
  EXPECT_EQ(j.at("traffic_lights").get<int>(), 9);
  // Every tuple line belongs to one of the written scenes; the generator saw all of them.
  EXPECT_EQ(j.at("generate").at("scenes_read").get<int>(), 4);
  std::istringstream lines(ta);
  int n = 0;
  for (std::string l; std::getline(lines, l); ++n) {
    const auto t = nlohmann::json::parse(l);
    ASSERT_TRUE(t.contains("scene_id")) << l.substr(0, 200);
    EXPECT_TRUE(fa.count(t.at("scene_id").get<std::string>() + ".json")) << t.at("scene_id");
  }
  EXPECT_EQ(n, j.at("generate").at("tuples").get<int>());

  const CmdRun v = cfgen("validate \"" + (dir_ / "a").string() + "\"");
  EXPECT_EQ(v.exit_code, 0) << v.out << v.err;
}

TEST_F(CmdSynth, HelpAndErrors) {
  const CmdRun h = cfgen("synth --help");
  EXPECT_EQ(h.exit_code, 0);
  EXPECT_NE(h.out.find("--then-generate"), std::string::npos);
  EXPECT_NE(h.out.find("--net"), std::string::npos);

  const CmdRun bad = cfgen("synth --net nowhere.txt -o \"" + (dir_ / "x").string() + "\"");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("expected grid, spider, FILE.net.xml or FILE.xodr"), std::string::npos) << bad.err;

  const CmdRun missing = cfgen("synth --net \"" + (dir_ / "none.net.xml").string() + "\" -o \"" + (dir_ / "x").string() + "\"");
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("none.net.xml: no such network file"), std::string::npos) << missing.err;

  const CmdRun forced = cfgen("synth --net grid --scenes 1 --all-classes -q -o \"" + (dir_ / "f").string() + "\"");
  EXPECT_EQ(forced.exit_code, 1);
  EXPECT_NE(forced.err.find("--all-classes needs --then-generate"), std::string::npos) << forced.err;

  const CmdRun ego = cfgen("synth --net grid --scenes 1 --ego nobody -q -o \"" + (dir_ / "e").string() + "\"");
  EXPECT_EQ(ego.exit_code, 1);
  EXPECT_NE(ego.err.find("unknown ego id 'nobody'"), std::string::npos) << ego.err;
  EXPECT_TRUE(!fs::exists(dir_ / "e") || fs::is_empty(dir_ / "e"));  // no partial output
}

// fuzz_sumo_net finding (seventh session, ASan out of memory): a lane's index="7777...0" (pugixml saturates it
// to INT_MAX) made cfgen's SUMO network reader resize the edge's lane list to 2^31 names (68 GB). An index
// outside the edge's lanes is now an error naming the file, line and lane, and nothing is written.
TEST_F(CmdSynth, ALaneIndexOutsideTheEdgesLanesIsAnErrorNotAHugeAllocation) {
  const std::string net = std::string(CF_TEST_DATA_DIR) + "/fuzz/fuzz_sumo_net/lane_index_beyond_int_oom.net.xml";
  const CmdRun r = cfgen("synth --net \"" + net + "\" --scenes 1 -q -o \"" + (dir_ / "o").string() + "\"");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("lane_index_beyond_int_oom.net.xml:132:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("/net/edge[@id=':B3_9']/lane[@id=':B3_9_0']/@index: lane index '7777"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("' is outside 0..0 (the edge has 1 lane)"), std::string::npos) << r.err;
  EXPECT_TRUE(!fs::exists(dir_ / "o") || fs::is_empty(dir_ / "o"));  // no partial output
}

// --then-generate --all-classes: every scene gets the reference and all 30 classes, the forced ones counted.
TEST_F(CmdSynth, ThenGenerateAllClassesForcesEveryClass) {
  const CmdRun r = cfgen("synth --net grid --seed 11 --scenes 2 --json -q -o \"" + (dir_ / "s").string() +
                         "\" --then-generate \"" + (dir_ / "s.jsonl").string() + "\" --all-classes");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto g = nlohmann::json::parse(r.out).at("generate");
  EXPECT_EQ(g.at("scenes_read").get<int>(), 2);
  EXPECT_EQ(g.at("tuples").get<int>(), 2 * 31 - (2 - g.at("reference_tuples").get<int>()));
  EXPECT_GT(g.at("forced_tuples").get<int>(), 0);
}

// Every kind of network the command takes: generated spider, a SUMO .net.xml (../shared/data/sumo-grid) and
// OpenDRIVE maps imported with netconvert (the esmini samples; e6mini is a road whose every edge is a fringe
// edge, where randomTrips needs --allow-fringe). The scenes validate and generate labels them.
TEST_F(CmdSynth, EveryNetworkKindGivesValidScenes) {
  const std::string shared = CF_SHARED_DIR;
  const std::vector<std::pair<std::string, std::string>> nets{
      {"spider", "spider"},
      {"sumo_grid", shared + "/data/sumo-grid/grid.net.xml"},
      {"fabriksgatan", shared + "/data/esmini/resources/xodr/fabriksgatan.xodr"},
      {"e6mini", shared + "/data/esmini/resources/xodr/e6mini.xodr"}};
  for (const auto& [name, net] : nets) {
    const fs::path out = dir_ / name;
    const CmdRun r = cfgen("synth --net \"" + net + "\" --seed 5 --scenes 2 --json -q -o \"" + out.string() +
                           "\" --then-generate \"" + (dir_ / (name + ".jsonl")).string() + "\"");
    ASSERT_EQ(r.exit_code, 0) << name << ": " << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j.at("scenes").get<int>(), 2) << name;
    EXPECT_EQ(read_dir(out).size(), 3u) << name;  // 2 scenes and the shared map
    EXPECT_EQ(j.at("generate").at("scenes_read").get<int>(), 2) << name;
    EXPECT_GT(j.at("generate").at("tuples").get<int>(), 2) << name;  // more than the reference tuples
    const CmdRun v = cfgen("validate \"" + out.string() + "\"");
    EXPECT_EQ(v.exit_code, 0) << name << ": " << v.out << v.err;
    const bool from_xodr = net.size() > 5 && net.substr(net.size() - 5) == ".xodr";
    EXPECT_EQ(j.at("xodr_marked_lanes").get<int>() > 0, from_xodr) << name;
  }
}

// netconvert drops OpenDRIVE road marks; synth joins them back by origId. fabriksgatan's roads have a
// "broken" centre-lane road mark between driving lanes 1 and -1 (and no mark elsewhere), so the left
// boundary of every imported driving lane is dashed - SUMO's own rule (opposite edges) would say solid.
TEST_F(CmdSynth, OpenDriveRoadMarksAreJoinedByOriginalId) {
  const std::string xodr = std::string(CF_SHARED_DIR) + "/data/esmini/resources/xodr/fabriksgatan.xodr";
  const CmdRun r = cfgen("synth --net \"" + xodr + "\" --seed 2 --scenes 1 -q --embed-map -o \"" + (dir_ / "f").string() + "\"");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto files = read_dir(dir_ / "f");
  ASSERT_EQ(files.size(), 1u);
  const auto sc = nlohmann::json::parse(files.begin()->second);
  // lane id -> origId, from the scene's meta.
  std::map<std::string, std::string> orig;
  std::istringstream m(sc.at("meta").at("sumo.orig_ids").get<std::string>());
  for (std::string kv; std::getline(m, kv, ';');) orig[kv.substr(0, kv.find('='))] = kv.substr(kv.find('=') + 1);
  int driving = 0;
  for (const auto& l : sc.at("map").at("lanes")) {
    const std::string id = l.at("id");
    if (id[0] == ':' || l.at("type") != "driving") continue;
    ASSERT_TRUE(orig.count(id)) << id;
    const std::string o = orig[id];
    EXPECT_TRUE(o.size() > 2 && (o.substr(o.size() - 2) == "_1" || o.substr(o.size() - 3) == "_-1")) << id << "=" << o;
    EXPECT_EQ(l.at("left").at("marking"), "dashed") << id << "=" << o;
    EXPECT_EQ(l.at("right").at("marking"), "road_edge") << id << "=" << o;  // the curb to the sidewalk
    ++driving;
  }
  EXPECT_GT(driving, 0);
}

// netgenerate's turnarounds are left out (--no-turnarounds, docs/sumo.md): SUMO drove them at 8-10 m/s on a
// 3-4 m radius. The generated networks' maps have no U-turn lane; every turn is still there.
TEST_F(CmdSynth, GeneratedNetworksHaveNoTurnarounds) {
  for (const std::string net : {"grid", "spider"}) {
    const CmdRun r = cfgen("synth --net " + net + " --seed 3 --scenes 1 -q -o \"" + (dir_ / net).string() + "\"");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::ifstream in(dir_ / net / (net + ".map.json"));
    ASSERT_TRUE(in.good()) << net;
    const auto map = nlohmann::json::parse(in);
    std::map<std::string, int> turns;
    for (const auto& l : map.at("lanes"))
      if (l.contains("turn") && !l.at("turn").is_null()) ++turns[l.at("turn").get<std::string>()];
    EXPECT_EQ(turns.count("uturn"), 0u) << net;
    EXPECT_GT(turns["left"], 0) << net;
    EXPECT_GT(turns["right"], 0) << net;
    EXPECT_GT(turns["straight"], 0) << net;
  }
}

// netconvert imports no lane-change restriction from OpenDRIVE road marks, so synth writes them from the joined
// marks: e6mini's solid lane lines become changeLeft/changeRight restrictions, and SUMO's cars no longer change
// lanes across them. Seed 1 with the label corpus's options gave 2 expert tuples failing map.solid_boundary (SUMO
// overtaking across a solid line) before the restrictions were written; now every expert passes it.
TEST_F(CmdSynth, OpenDriveSolidMarksBecomeLaneChangeRestrictions) {
  const std::string xodr = std::string(CF_SHARED_DIR) + "/data/esmini/resources/xodr/e6mini.xodr";
  const CmdRun r = cfgen("synth --net \"" + xodr + "\" --seed 1 --scenes 8 --density 3 --warmup 40 --interval 4 "
                         "--egos-per-time 2 --json -q -o \"" + (dir_ / "e").string() + "\" --then-generate \"" +
                         (dir_ / "e.jsonl").string() + "\"");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto sum = nlohmann::json::parse(r.out);
  EXPECT_GT(sum.at("xodr_lane_change_restrictions").get<int>(), 0) << r.out;
  std::ifstream in(dir_ / "e.jsonl");
  int experts = 0;
  for (std::string line; std::getline(in, line);) {
    const auto t = nlohmann::json::parse(line);
    if (t.at("origin") != "reference") continue;
    ++experts;
    for (const auto& rule : t.at("rules"))
      if (rule.at("rule") == "map.solid_boundary") EXPECT_NE(rule.at("verdict"), "fail") << t.at("tuple_id") << rule.dump();
  }
  EXPECT_EQ(experts, 8);
}

// Issue 17: the shared-map form (default) and --embed-map give byte-identical tuples; the reference form is
// smaller; a missing map file or a changed map is a diagnostic naming the scene file, the pointer and the map
// path, exit 1, and with --skip-invalid the scene is skipped and counted.
TEST_F(CmdSynth, SharedMapScenesLabelLikeEmbeddedOnesAndBadReferencesAreReported) {
  const std::string common = "synth --net grid --seed 11 --scenes 6 --egos-per-time 2 --density 2 -q";
  ASSERT_EQ(cfgen(common + " -o \"" + (dir_ / "ref").string() + "\"").exit_code, 0);
  ASSERT_EQ(cfgen(common + " --embed-map -o \"" + (dir_ / "emb").string() + "\"").exit_code, 0);
  const auto ref = read_dir(dir_ / "ref"), emb = read_dir(dir_ / "emb");
  ASSERT_EQ(ref.size(), 7u);
  ASSERT_EQ(emb.size(), 6u);
  std::size_t ref_bytes = 0, emb_bytes = 0;
  for (const auto& [name, text] : emb) {
    ASSERT_TRUE(ref.count(name)) << name;
    emb_bytes += text.size();
    ref_bytes += ref.at(name).size();
    EXPECT_NE(ref.at(name).find("\"ref\": {"), std::string::npos) << name;
  }
  EXPECT_LT(ref_bytes, emb_bytes);
  const CmdRun gr = cfgen("generate \"" + (dir_ / "ref").string() + "\" -q -j 2 -o \"" + (dir_ / "ref.jsonl").string() + "\"");
  ASSERT_EQ(gr.exit_code, 0) << gr.err;  // the map file in the directory is not taken for a scene
  const CmdRun ge = cfgen("generate \"" + (dir_ / "emb").string() + "\" -q -j 1 -o \"" + (dir_ / "emb.jsonl").string() + "\"");
  ASSERT_EQ(ge.exit_code, 0) << ge.err;
  const std::string tuples = slurp(dir_ / "ref.jsonl");
  EXPECT_FALSE(tuples.empty());
  EXPECT_EQ(tuples, slurp(dir_ / "emb.jsonl"));
  EXPECT_EQ(cfgen("validate \"" + (dir_ / "ref").string() + "\"").exit_code, 0);

  // A changed map: every scene fails its digest check.
  const fs::path map = dir_ / "ref" / "grid.map.json";
  { std::ofstream(map, std::ios::app) << "\n"; }
  const CmdRun changed = cfgen("generate \"" + (dir_ / "ref").string() + "\" -q -o \"" + (dir_ / "x.jsonl").string() + "\"");
  EXPECT_EQ(changed.exit_code, 1);
  EXPECT_NE(changed.err.find(".json:"), std::string::npos) << changed.err;
  EXPECT_NE(changed.err.find("/map/ref/sha256: digest mismatch"), std::string::npos) << changed.err;
  EXPECT_NE(changed.err.find("grid.map.json"), std::string::npos) << changed.err;
  EXPECT_FALSE(fs::exists(dir_ / "x.jsonl"));  // no partial output
  // A missing map: with --skip-invalid every scene is skipped and counted.
  fs::remove(map);
  const CmdRun missing = cfgen("generate \"" + (dir_ / "ref").string() + "\" --skip-invalid --json -q -o \"" +
                               (dir_ / "y.jsonl").string() + "\"");
  EXPECT_EQ(missing.exit_code, 0) << missing.err;
  EXPECT_NE(missing.err.find("/map/ref/path: cannot read the referenced map"), std::string::npos) << missing.err;
  EXPECT_NE(missing.err.find(map.lexically_normal().string()), std::string::npos) << missing.err;
  const auto j = nlohmann::json::parse(missing.out);
  EXPECT_EQ(j.at("scenes_skipped").get<int>(), 6) << missing.out;
}

}  // namespace
