// `cfgen audit` end to end: generated tuples audit clean (with and without --scenes); thresholds that flip
// labels give the confusion matrices and per-rule counts derived here from the tuples, and exit code 3
// above --max-disagree; --sweep flips per value (Table 14 layout) derived from the recorded measurements;
// tampered lines are refused one diagnostic each, counted and never audited.
#include <gtest/gtest.h>

#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "cli_fixture.hpp"

using namespace cf::cli::testing;

namespace {

const std::string kScenes = repo("examples/scenes");

struct Counts {
  int exec_exec = 0, exec_non = 0, non_exec = 0, non_non = 0;
  void add(bool recorded, bool rederived) {
    (recorded ? (rederived ? exec_exec : exec_non) : (rederived ? non_exec : non_non)) += 1;
  }
};

void expect_confusion(const json& j, const Counts& c, const std::string& what) {
  EXPECT_EQ(j.at("recorded_exec_rederived_exec"), c.exec_exec) << what;
  EXPECT_EQ(j.at("recorded_exec_rederived_non"), c.exec_non) << what;
  EXPECT_EQ(j.at("recorded_non_rederived_exec"), c.non_exec) << what;
  EXPECT_EQ(j.at("recorded_non_rederived_non"), c.non_non) << what;
}

/// The label of a tuple's recorded rule results when safety.clearance fails below `min_clearance_m` and every
/// other rule keeps its recorded verdict (what re-thresholding clearance alone must give). comfort.nuplan is
/// informative under the default thresholds (comfort.blocking = 0): its failure does not change the label.
bool label_with_clearance(const json& t, double min_clearance_m) {
  for (const auto& r : t.at("rules")) {
    if (r.at("internal_error").get<bool>()) return false;
    if (r.at("rule") == "comfort.nuplan") continue;
    if (r.at("rule") == "safety.clearance") {
      if (r.at("verdict") == "not_applicable") continue;
      if (!r.at("measured").is_null() && r.at("measured").get<double>() < min_clearance_m) return false;
    } else if (r.at("verdict") == "fail") {
      return false;
    }
  }
  return true;
}

}  // namespace

TEST(CmdAudit, GeneratedTuplesAgreeWithAndWithoutScenes) {
  Scratch dir("audit");
  const auto tuples = generate(kScenes, dir / "t.jsonl");
  ASSERT_GT(tuples.size(), 20u);
  Counts cf, ref;
  int n_cf = 0, n_ref = 0;
  for (const auto& t : tuples) {
    const bool is_ref = t.at("origin") == "reference";
    (is_ref ? n_ref : n_cf) += 1;
    (is_ref ? ref : cf).add(audited_label(t), audited_label(t));
  }
  ASSERT_GT(cf.exec_exec, 0);
  ASSERT_GT(cf.non_non, 0);

  const CliRun text = run_cfgen("audit " + (dir / "t.jsonl").string());
  EXPECT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("disagreeing tuples: 0\n"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("tuples: " + std::to_string(tuples.size()) + " read, 0 refused with diagnostics, " +
                          std::to_string(n_cf) + " counterfactual and " + std::to_string(n_ref) + " reference audited"),
            std::string::npos)
      << text.out;

  const CliRun r = run_cfgen("audit " + (dir / "t.jsonl").string() + " --scenes " + kScenes + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  const json& a = j.at("audit");
  EXPECT_EQ(a.at("lines_read"), tuples.size());
  EXPECT_EQ(a.at("lines_invalid"), 0);
  EXPECT_EQ(a.at("counterfactual"), n_cf);
  EXPECT_EQ(a.at("reference"), n_ref);
  expect_confusion(a.at("measured").at("counterfactual"), cf, "measured counterfactual");
  expect_confusion(a.at("measured").at("reference"), ref, "measured reference");
  ASSERT_TRUE(a.at("scene").is_object());
  EXPECT_EQ(a.at("scene").at("checked"), tuples.size());
  EXPECT_EQ(a.at("scene").at("missing"), 0);
  expect_confusion(a.at("scene").at("counterfactual"), cf, "scene counterfactual");
  expect_confusion(a.at("scene").at("reference"), ref, "scene reference");
  EXPECT_TRUE(a.at("rule_disagreements").at("measured").empty());
  EXPECT_TRUE(a.at("rule_disagreements").at("scene").empty());
  EXPECT_EQ(a.at("disagreeing_tuples"), 0);
  EXPECT_TRUE(a.at("disagreeing").empty());
  EXPECT_TRUE(j.at("sweeps").empty());

  // A scenes directory holding only one scene: the others' tuples are counted as without a scene.
  fs::create_directories(dir / "one");
  fs::copy_file(kScenes + "/red_light.json", dir / "one" / "red_light.json");
  int red = 0;
  for (const auto& t : tuples) red += t.at("scene_id") == "red_light" ? 1 : 0;
  ASSERT_GT(red, 0);
  const CliRun r1 = run_cfgen("audit " + (dir / "t.jsonl").string() + " --scenes " + (dir / "one").string() + " --json");
  ASSERT_EQ(r1.exit_code, 0) << r1.err;
  const json s1 = json::parse(r1.out).at("audit").at("scene");
  EXPECT_EQ(s1.at("checked"), red);
  EXPECT_EQ(s1.at("missing"), static_cast<int>(tuples.size()) - red);
}

// The tuples were labelled under the default thresholds but claim (digest) a file with
// clearance.min_clearance_m = 0.9: auditing under that file must flip exactly the labels that the clearance
// measurements decide, in both methods, and report the recorded 0.5 m threshold on every clearance result.
TEST(CmdAudit, ThresholdsThatFlipLabelsAreCountedAndExceedMaxDisagree) {
  Scratch dir("audit");
  constexpr double kClearance = 0.9;
  write_text(dir / "th.json", R"({"clearance": {"min_clearance_m": 0.9}})");
  const auto strict = generate(kScenes + "/red_light.json", dir / "strict.jsonl", "--thresholds " + (dir / "th.json").string());
  ASSERT_FALSE(strict.empty());
  const std::string digest = strict.front().at("thresholds_digest");
  auto tuples = generate(kScenes, dir / "t.jsonl");
  ASSERT_NE(tuples.front().at("thresholds_digest"), digest);
  for (auto& t : tuples) t["thresholds_digest"] = digest;
  write_jsonl(dir / "relabelled.jsonl", tuples);

  Counts cf, ref;
  int with_clearance = 0, clearance_verdict_flips = 0, label_flips = 0;
  std::set<std::string> flipped;
  for (const auto& t : tuples) {
    const bool is_ref = t.at("origin") == "reference";
    const bool now = label_with_clearance(t, kClearance);
    (is_ref ? ref : cf).add(audited_label(t), now);
    if (now != audited_label(t)) ++label_flips, flipped.insert(t.at("tuple_id").get<std::string>());
    if (const json* c = rule_result(t, "safety.clearance")) {
      ++with_clearance;
      if (c->at("verdict") == "pass" && !c->at("measured").is_null() && c->at("measured").get<double>() < kClearance)
        ++clearance_verdict_flips;
    }
  }
  ASSERT_GT(label_flips, 0) << "the example scenes no longer have clearances in [0.5, 0.9) m";
  ASSERT_GT(clearance_verdict_flips, 0);

  const std::string base = "audit " + (dir / "relabelled.jsonl").string() + " --thresholds " + (dir / "th.json").string();
  const CliRun r = run_cfgen(base + " --scenes " + kScenes + " --json");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("exceed --max-disagree 0"), std::string::npos) << r.err;
  const json a = json::parse(r.out).at("audit");
  EXPECT_EQ(a.at("lines_invalid"), 0);
  expect_confusion(a.at("measured").at("counterfactual"), cf, "measured counterfactual");
  expect_confusion(a.at("measured").at("reference"), ref, "measured reference");
  // The re-run uses the same thresholds and reproduces the same measurements: the same labels.
  expect_confusion(a.at("scene").at("counterfactual"), cf, "scene counterfactual");
  expect_confusion(a.at("scene").at("reference"), ref, "scene reference");
  // Per rule (tuples): every recorded clearance result has the 0.5 m threshold, not 0.9 m; in the scene
  // re-run only the verdicts that the new threshold changes differ. No other rule differs.
  EXPECT_EQ(a.at("rule_disagreements").at("measured"), json({{"safety.clearance", with_clearance}}));
  EXPECT_EQ(a.at("rule_disagreements").at("scene"), json({{"safety.clearance", clearance_verdict_flips}}));
  EXPECT_EQ(a.at("disagreeing_tuples"), with_clearance);
  std::set<std::string> label_disagreeing;
  for (const auto& d : a.at("disagreeing")) {
    if (d.at("recorded") != d.at("from_measurements")) label_disagreeing.insert(d.at("tuple_id").get<std::string>());
    for (const auto& m : d.at("measurement_differences")) {
      EXPECT_EQ(m.at("rule"), "safety.clearance");
      if (m.at("what") == "threshold") {
        EXPECT_EQ(m.at("recorded_value"), 0.5);
        EXPECT_EQ(m.at("rederived_value"), kClearance);
      }
    }
  }
  EXPECT_EQ(label_disagreeing, flipped);

  // Text report: the flipped tuple is listed with file:line and both values.
  const CliRun text = run_cfgen(base + " --max-listed 0");
  EXPECT_EQ(text.exit_code, 3);
  for (std::size_t i = 0; i < tuples.size(); ++i) {
    const std::string id = tuples[i].at("tuple_id");
    if (!flipped.count(id)) continue;
    const std::string where = (dir / "relabelled.jsonl").string() + ":" + std::to_string(i + 1) + ": " + id +
                              ": recorded executable, measurements give non-executable";
    EXPECT_NE(text.out.find(where), std::string::npos) << where << "\n" << text.out;
  }
  EXPECT_NE(text.out.find("safety.clearance: recorded threshold 0.5 m, thresholds in use give 0.9 m"), std::string::npos);

  // --max-disagree: exit 3 only above it.
  EXPECT_EQ(run_cfgen(base + " --max-disagree " + std::to_string(with_clearance - 1)).exit_code, 3);
  EXPECT_EQ(run_cfgen(base + " --max-disagree " + std::to_string(with_clearance)).exit_code, 0);

  // The same tuples under their true (default) thresholds are refused: their digest no longer matches.
  const CliRun wrong = run_cfgen("audit " + (dir / "relabelled.jsonl").string() + " --json");
  EXPECT_EQ(wrong.exit_code, 1);
  EXPECT_EQ(json::parse(wrong.out).at("audit").at("lines_invalid"), tuples.size());
  EXPECT_EQ(lines_containing(wrong.err, "/thresholds_digest: thresholds digest " + digest), static_cast<int>(tuples.size()));
}

TEST(CmdAudit, SweepFlipsPerValueFromRecordedMeasurements) {
  Scratch dir("audit");
  const auto tuples = generate(kScenes, dir / "t.jsonl");
  const std::vector<double> values = {0.3, 0.4, 0.5, 0.6, 0.7};
  struct Expected {
    int flips = 0, to_non = 0, to_exec = 0, executable = 0, reference_flips = 0;
  };
  std::vector<Expected> want(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    for (const auto& t : tuples) {
      const bool now = label_with_clearance(t, values[i]);
      const bool rec = audited_label(t);
      if (t.at("origin") == "reference") {
        want[i].reference_flips += now != rec;
        continue;
      }
      want[i].executable += now;
      if (now != rec) ++want[i].flips, ++(rec ? want[i].to_non : want[i].to_exec);
    }
  }
  EXPECT_EQ(want[2].flips, 0) << "0.5 m is the value the tuples were made with";
  int total = 0;
  for (const auto& w : want) total += w.flips;
  ASSERT_GT(total, 0) << "no clearance in [0.3, 0.7] m decides a label any more";

  const std::string file = (dir / "t.jsonl").string();
  const CliRun r = run_cfgen("audit " + file + " --sweep clearance_m=0.3:0.7:0.1 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json sweeps = json::parse(r.out).at("sweeps");
  ASSERT_EQ(sweeps.size(), 1u);
  EXPECT_EQ(sweeps[0].at("threshold"), "clearance.min_clearance_m");
  EXPECT_EQ(sweeps[0].at("base_value"), 0.5);
  const json& pts = sweeps[0].at("points");
  ASSERT_EQ(pts.size(), values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    SCOPED_TRACE("value " + std::to_string(values[i]));
    EXPECT_EQ(pts[i].at("value"), values[i]);
    EXPECT_EQ(pts[i].at("is_base"), i == 2);
    EXPECT_EQ(pts[i].at("flips"), want[i].flips);
    EXPECT_EQ(pts[i].at("to_non_executable"), want[i].to_non);
    EXPECT_EQ(pts[i].at("to_executable"), want[i].to_exec);
    EXPECT_EQ(pts[i].at("executable"), want[i].executable);
    EXPECT_EQ(pts[i].at("reference_flips"), want[i].reference_flips);
  }

  // Table 14 layout: one row, (value, flips) pairs, the value in use starred.
  const CliRun text = run_cfgen("audit " + file + " --sweep clearance.min_clearance_m=0.3:0.7:0.1");
  ASSERT_EQ(text.exit_code, 0) << text.err;
  std::string row_re = "clearance\\.min_clearance_m\\s+";
  const char* shown[] = {"0\\.3", "0\\.4", "0\\.5\\*", "0\\.6", "0\\.7"};
  for (std::size_t i = 0; i < values.size(); ++i) row_re += std::string(shown[i]) + "\\s+" + std::to_string(want[i].flips) + "\\s+";
  EXPECT_TRUE(std::regex_search(text.out, std::regex("Threshold\\s+(Value\\s+Flips\\s+){5}\n")) ) << text.out;
  EXPECT_TRUE(std::regex_search(text.out, std::regex(row_re))) << row_re << "\n" << text.out;

  // A list of values and a second sweep (repeatable): one row each.
  const CliRun two = run_cfgen("audit " + file + " --sweep clearance_m=0.5,0.9 --sweep min_ttc_s=1,1.5,3 --json");
  ASSERT_EQ(two.exit_code, 0) << two.err;
  const json s2 = json::parse(two.out).at("sweeps");
  ASSERT_EQ(s2.size(), 2u);
  EXPECT_EQ(s2[1].at("threshold"), "ttc.min_ttc_s");
  EXPECT_EQ(s2[1].at("points")[1].at("is_base"), true);
  EXPECT_EQ(s2[1].at("points")[1].at("flips"), 0);
  int flips09 = 0;
  for (const auto& t : tuples)
    if (t.at("origin") == "counterfactual") flips09 += label_with_clearance(t, 0.9) != audited_label(t);
  EXPECT_EQ(s2[0].at("points")[1].at("flips"), flips09);
}

TEST(CmdAudit, BadSweepsAreRefused) {
  Scratch dir("audit");
  generate(kScenes + "/red_light.json", dir / "t.jsonl");
  const std::string file = (dir / "t.jsonl").string();
  const CliRun structural = run_cfgen("audit " + file + " --sweep rollout.sample_us=100000,500000");
  EXPECT_EQ(structural.exit_code, 1);
  EXPECT_NE(structural.err.find("unknown or structural threshold \"rollout.sample_us\""), std::string::npos) << structural.err;
  EXPECT_TRUE(structural.out.empty()) << structural.out;
  const CliRun ambiguous = run_cfgen("audit " + file + " --sweep distance_m=1:2:0.5");
  EXPECT_EQ(ambiguous.exit_code, 1);
  EXPECT_NE(ambiguous.err.find("ambiguous threshold \"distance_m\""), std::string::npos) << ambiguous.err;
  const CliRun range = run_cfgen("audit " + file + " --sweep clearance_m=-1:0.5:0.5");
  EXPECT_EQ(range.exit_code, 1);
  EXPECT_NE(range.err.find("clearance.min_clearance_m"), std::string::npos) << range.err;
}

// Tampered lines: one diagnostic each, naming file:line and the JSON pointer; counted; never audited. A
// tampered measurement (a valid line) is audited and disagrees.
TEST(CmdAudit, TamperedTuplesAreRefusedOneDiagnosticPerLine) {
  Scratch dir("audit");
  auto tuples = generate(kScenes, dir / "t.jsonl");
  ASSERT_GT(tuples.size(), 10u);
  // Lines (1-based): 2 missing "rules", 4 another tool version, 6 a digest of other thresholds, 8 not JSON.
  tuples[1].erase("rules");
  tuples[3]["tool_version"] = "cfgen 0.0.1-other";
  tuples[5]["thresholds_digest"] = std::string(64, 'a');
  std::string text;
  for (std::size_t i = 0; i < tuples.size(); ++i) text += (i == 7 ? std::string("{\"format\": \"cfgen.tuple\",") : tuples[i].dump()) + "\n";
  const fs::path file = dir / "tampered.jsonl";
  write_text(file, text);

  const CliRun r = run_cfgen("audit " + file.string() + " --json");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  const std::string f = file.string();
  EXPECT_EQ(lines_containing(r.err, f + ":2: /rules: missing required field \"rules\""), 1) << r.err;
  EXPECT_EQ(lines_containing(r.err, f + ":4: /tool_version: tuple written by \"cfgen 0.0.1-other\""), 1) << r.err;
  EXPECT_EQ(lines_containing(r.err, f + ":6: /thresholds_digest: thresholds digest " + std::string(64, 'a')), 1) << r.err;
  EXPECT_EQ(lines_containing(r.err, "invalid JSON"), 1) << r.err;
  EXPECT_TRUE(std::regex_search(r.err, std::regex("tampered\\.jsonl:8:[0-9]+: invalid JSON"))) << r.err;
  for (int line : {2, 4, 6, 8}) EXPECT_EQ(lines_containing(r.err, f + ":" + std::to_string(line) + ":"), 1) << line;
  for (int line : {1, 3, 5, 7, 9}) EXPECT_EQ(lines_containing(r.err, f + ":" + std::to_string(line) + ":"), 0) << line;
  EXPECT_NE(r.err.find("4 tuple line(s) refused"), std::string::npos) << r.err;
  const json a = json::parse(r.out).at("audit");
  EXPECT_EQ(a.at("lines_read"), tuples.size());
  EXPECT_EQ(a.at("lines_invalid"), 4);
  EXPECT_EQ(a.at("counterfactual").get<int>() + a.at("reference").get<int>(), static_cast<int>(tuples.size()) - 4);
  EXPECT_EQ(a.at("disagreeing_tuples"), 0);

  // Valid lines whose content was edited: a clearance measurement that no longer passes (line 3) and a
  // recorded threshold that is not the digest's (line 10). Both are audited and listed as disagreeing.
  auto edited = generate(kScenes, dir / "t2.jsonl");
  auto set_rule = [](json& t, const std::string& rule, const std::string& key, const json& v) {
    for (auto& res : t["rules"])
      if (res["rule"] == rule) res[key] = v;
  };
  const std::size_t threshold_line = 9;
  std::size_t measured_line = edited.size();
  for (std::size_t i = 0; i < edited.size() && measured_line == edited.size(); ++i) {
    const json* c = rule_result(edited[i], "safety.clearance");
    if (i != threshold_line && edited[i]["origin"] == "counterfactual" && edited[i]["executable"] == true && c &&
        c->at("verdict") == "pass")
      measured_line = i;
  }
  ASSERT_LT(measured_line, edited.size());
  set_rule(edited[measured_line], "safety.clearance", "measured", 0.1);
  set_rule(edited[threshold_line], "map.drivable_area", "threshold", 0.35);
  write_jsonl(dir / "edited.jsonl", edited);
  const CliRun e = run_cfgen("audit " + (dir / "edited.jsonl").string() + " --scenes " + kScenes + " --json");
  EXPECT_EQ(e.exit_code, 3) << e.err;
  const json ea = json::parse(e.out).at("audit");
  ASSERT_EQ(ea.at("disagreeing_tuples"), 2) << e.out;
  std::map<std::string, json> by_id;
  for (const auto& d : ea.at("disagreeing")) by_id[d.at("tuple_id").get<std::string>()] = d;
  ASSERT_EQ(by_id.count(edited[measured_line]["tuple_id"].get<std::string>()), 1u) << e.out;
  ASSERT_EQ(by_id.count(edited[threshold_line]["tuple_id"].get<std::string>()), 1u) << e.out;
  const json& dm = by_id[edited[measured_line]["tuple_id"].get<std::string>()];
  const json& dt = by_id[edited[threshold_line]["tuple_id"].get<std::string>()];
  EXPECT_EQ(dm.at("line"), measured_line + 1);
  EXPECT_EQ(dm.at("recorded"), true);
  EXPECT_EQ(dm.at("from_measurements"), false);
  EXPECT_EQ(dm.at("from_scene"), true);  // the scene still measures the real clearance
  ASSERT_EQ(dm.at("scene_differences").size(), 1u);
  EXPECT_EQ(dm.at("scene_differences")[0].at("what"), "measured");
  EXPECT_EQ(dm.at("scene_differences")[0].at("recorded_value"), 0.1);
  EXPECT_EQ(dt.at("line"), threshold_line + 1);
  ASSERT_EQ(dt.at("measurement_differences").size(), 1u);
  EXPECT_EQ(dt.at("measurement_differences")[0].at("rule"), "map.drivable_area");
  EXPECT_EQ(dt.at("measurement_differences")[0].at("what"), "threshold");
  EXPECT_EQ(dt.at("measurement_differences")[0].at("recorded_value"), 0.35);
  EXPECT_EQ(dt.at("measurement_differences")[0].at("rederived_value"), 0.2);
  EXPECT_EQ(ea.at("measured").at("counterfactual").at("recorded_exec_rederived_non"), 1);
  EXPECT_EQ(ea.at("scene").at("counterfactual").at("recorded_exec_rederived_non"), 0);
  EXPECT_EQ(run_cfgen("audit " + (dir / "edited.jsonl").string() + " --max-disagree 2").exit_code, 0);
}

TEST(CmdAudit, MissingInputsAndRenderWithoutScenesAreErrors) {
  Scratch dir("audit");
  const CliRun missing = run_cfgen("audit " + (dir / "nope.jsonl").string());
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("nope.jsonl: error: no such file or directory"), std::string::npos) << missing.err;
  generate(kScenes + "/red_light.json", dir / "t.jsonl");
  const CliRun render = run_cfgen("audit " + (dir / "t.jsonl").string() + " --render " + (dir / "pics").string());
  EXPECT_EQ(render.exit_code, 1);
  EXPECT_NE(render.err.find("--render needs --scenes"), std::string::npos) << render.err;
  EXPECT_FALSE(fs::exists(dir / "pics"));
  const CliRun scenes = run_cfgen("audit " + (dir / "t.jsonl").string() + " --scenes " + (dir / "no_such_dir").string());
  EXPECT_EQ(scenes.exit_code, 1);
  EXPECT_NE(scenes.err.find("no_such_dir: error: no such file or directory"), std::string::npos) << scenes.err;
}
