// `cfgen convert|generate --commonroad` and `cfgen info` on CommonRoad files: on-the-fly generation equals
// convert then generate byte for byte for any --jobs (several files, given out of order), bad files are
// reported with file:line and nothing is written, and the info summary.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "run_cfgen.hpp"

namespace fs = std::filesystem;
using cf::cli::testing::repo;
using cf::cli::testing::run_cfgen;
using cf::cli::testing::slurp;

namespace {
fs::path tmp(const std::string& name) { return cf::cli::testing::scratch("cfgen_commonroad", name); }
const std::string kDir = repo("tests/data/commonroad/");
const std::string kSample = kDir + "USA_US101-4_1_T-1.xml";
// Out of name order on purpose: the converter orders files by name, as the converted folder sorts.
const std::string kFiles = kDir + "urban_2020a.xml " + kSample + " " + kDir + "highway_2018b.xml";
}  // namespace

TEST(CmdCommonRoad, GenerateEqualsConvertThenGenerate) {
  const auto direct = tmp("direct.jsonl"), direct2 = tmp("direct_j2.jsonl"), two_step = tmp("two_step.jsonl");
  const auto scenes = tmp("scenes"), summary = tmp("summary.json");
  auto r = run_cfgen("generate --commonroad " + kFiles + " --every 5 -o " + direct.string() + " -j 1 -q --summary-json " +
                     summary.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto r2 = run_cfgen("generate --commonroad " + kFiles + " --every 5 -o " + direct2.string() + " -j 2 -q");
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  auto c = run_cfgen("convert --commonroad " + kFiles + " --every 5 -o " + scenes.string() + " --json");
  ASSERT_EQ(c.exit_code, 0) << c.err;
  const auto cj = nlohmann::json::parse(c.out);
  EXPECT_EQ(cj["files"], 3);
  EXPECT_EQ(cj["ego_fallbacks"], 2);  // the sample (planning problem without a track) and the 2018b file
  ASSERT_TRUE(fs::exists(scenes / "urban_2020a" / "500_00015.json"));
  ASSERT_TRUE(fs::exists(scenes / "USA_US101-4_1_T-1"));
  auto g = run_cfgen("generate " + scenes.string() + " -o " + two_step.string() + " -j 2 -q");
  ASSERT_EQ(g.exit_code, 0) << g.err;
  const std::string a = slurp(direct);
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a, slurp(direct2)) << "--jobs changed the output";
  EXPECT_EQ(a, slurp(two_step)) << "on the fly differs from convert + generate";
  const auto sj = nlohmann::json::parse(slurp(summary));
  EXPECT_EQ(sj["scenes_read"], cj["converted"]);
  EXPECT_EQ(sj["skipped_by_reason"]["commonroad insufficient_history"], cj["skipped_by_reason"]["insufficient_history"]);
  std::istringstream in(a);
  std::string first;
  std::getline(in, first);
  const auto t = nlohmann::json::parse(first);
  EXPECT_EQ(t["source"], "commonroad");
  EXPECT_EQ(t["scene_id"].get<std::string>().rfind("USA_US101-4_1_T-1_", 0), 0u);
}

TEST(CmdCommonRoad, BadFilesAreReportedAndNothingIsWritten) {
  const auto out = tmp("bad.jsonl");
  auto r = run_cfgen("generate --commonroad " + kDir + "urban_2020a.xml " + kDir + "bad_ref.xml -o " + out.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_NE(r.err.find("bad_ref.xml:34: /commonRoad/lanelet[@id=1]/successor: reference to lanelet 99, which does not exist"),
            std::string::npos)
      << r.err;
  auto c = run_cfgen("convert --commonroad " + kDir + "bad_xml.xml -o " + tmp("bad_scenes").string());
  EXPECT_EQ(c.exit_code, 1);
  EXPECT_NE(c.err.find("bad_xml.xml:33: invalid XML"), std::string::npos) << c.err;
  auto e = run_cfgen("generate --commonroad " + kSample + " --ego 12x -o " + out.string());
  EXPECT_EQ(e.exit_code, 1);
  EXPECT_NE(e.err.find("--ego: expected integer ids"), std::string::npos) << e.err;
  auto both = run_cfgen("generate --commonroad " + kSample + " --ego 400 --ego-all -o " + out.string());
  EXPECT_EQ(both.exit_code, 1);
  auto none = run_cfgen("convert -o " + tmp("none").string());
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.err.find("--commonroad"), std::string::npos);
}

TEST(CmdCommonRoad, EgoListSelectsTheEgos) {
  const auto out = tmp("ego.jsonl");
  auto r = run_cfgen("generate --commonroad " + kSample + " --ego 427,451 --every 10 -o " + out.string() + " -q");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream in(slurp(out));
  std::set<std::string> egos;
  for (std::string l; std::getline(in, l);) {
    const std::string id = nlohmann::json::parse(l)["scene_id"];
    egos.insert(id.substr(0, id.rfind('_')));
  }
  EXPECT_EQ(egos, (std::set<std::string>{"USA_US101-4_1_T-1_427", "USA_US101-4_1_T-1_451"}));
}

TEST(CmdCommonRoad, InfoOnACommonRoadFile) {
  auto r = run_cfgen("info " + kSample);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("lanelets      12 (urban 12)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("obstacles     22 dynamic (car 22)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("steps 0 .. 100 (0 .. 10 s)"), std::string::npos) << r.out;
  auto j = run_cfgen("info " + kDir + "urban_2020a.xml --json");
  ASSERT_EQ(j.exit_code, 0) << j.err;
  const auto js = nlohmann::json::parse(j.out);
  EXPECT_EQ(js["version"], "2020a");
  EXPECT_EQ(js["lanelets"]["total"], 9);
  EXPECT_EQ(js["lanelets"]["stop_lines"], 2);
  EXPECT_EQ(js["traffic_lights"][0]["cycle"], "red 20 green 30 yellow 5, offset 7");
  EXPECT_EQ(js["obstacles"]["static"]["parkedVehicle"], 1);
  EXPECT_EQ(js["planning_problems"][0], 500);
  auto bad = run_cfgen("info " + kDir + "bad_number.xml");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("bad_number.xml:10: /commonRoad/lanelet[@id=1]/leftBound/point[2]/x: expected a number"),
            std::string::npos)
      << bad.err;
}
