// `cfgen audit --quality` end to end: a hand-made JSONL with known counts (text and --json), the same
// counts as the reference reading tests/quality/label_quality_reference.py on it and on generated tuples
// (examples/scenes, the Bench2Drive clip), a malformed line (file:line diagnostic, exit 1, no report) and
// options that do not combine with --quality.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "cli_fixture.hpp"

using namespace cf::cli::testing;

namespace {

json rule(const std::string& name, const std::string& verdict, double measured, double threshold,
          const std::string& unit) {
  return {{"rule", name},   {"verdict", verdict},          {"measured", measured}, {"threshold", threshold},
          {"unit", unit},   {"first_violation_us", nullptr}, {"ids", json::array()}, {"detail", ""},
          {"internal_error", false}, {"evidence", json::array()}};
}

json passing(const std::string& name) { return rule(name, "pass", 1.0, 0.5, "m"); }

json fallback_block(bool executable, json rules) {
  return {{"executable", executable}, {"note", "hand-made"}, {"rules", std::move(rules)}};
}

/// A minimal valid tuple (every field the reader requires). Non-executable tuples take `fallback`.
json tuple(const std::string& scene, int index, const std::string& class_id, bool reference, bool executable,
           json rules, json fallback = nullptr, double speed_mps = 5.0) {
  json path = json::array(), speed = json::array(), yaw = json::array();
  for (int i = 1; i <= 8; ++i) {
    path.push_back({speed_mps * 0.5 * i, 0.0});
    speed.push_back(speed_mps);
    yaw.push_back(0.0);
  }
  bool all_pass = true;
  for (const auto& r : rules) all_pass = all_pass && r.at("verdict") != "fail";
  json t = {{"format", "cfgen.tuple"},
            {"version", 1},
            {"tuple_id", scene + "#" + std::to_string(index) + ":" + class_id},
            {"scene_id", scene},
            {"source", "native"},
            {"t0_us", 0},
            {"sensors", json::array()},
            {"ego_history", json::array()},
            {"route_prior", json::array()},
            {"prompt", ""},
            {"instruction", {{"text", class_id}, {"class_id", class_id}}},
            {"origin", reference ? "reference" : "counterfactual"},
            {"path", path},
            {"speed", speed},
            {"yaw", yaw},
            {"executable", executable},
            {"fallback_used", !executable},
            {"activation", ""},
            {"candidate", {{"path", path}, {"speed", speed}, {"yaw", yaw}, {"note", ""}, {"kinematics", json::object()}}},
            {"rules", std::move(rules)},
            {"fallback", std::move(fallback)},
            {"thresholds_digest", "x"},
            {"tool_version", "hand-made"}};
  if (reference) t["reference_rules_executable"] = all_pass;
  return t;
}

/// a.jsonl: scene S1 (flagged expert, two unsafe fallbacks, a flagged-safe one, a hold rejected by
/// blocked lane) and scene S2 (clean expert, a passing hold, a rejected stationary hold, a rejected
/// 0.05 m/s "stop" that is not stationary). b.jsonl: scene S3 with an expert failing the stop line.
struct KnownFiles {
  fs::path a, b;
};

KnownFiles write_known(const Scratch& dir) {
  const json unsafe_clearance = fallback_block(false, {rule("safety.clearance", "fail", 0.1, 0.5, "m"), passing("safety.ttc")});
  const json safe = fallback_block(true, {passing("safety.clearance"), passing("safety.ttc")});
  json s1_flag_safe = tuple("S1", 2, "change_to_the_left_lane", false, false,
                            {rule("safety.ttc", "fail", 0.9, 1.5, "s")}, unsafe_clearance);
  s1_flag_safe["fallback_safe"] = true;  // the recorded flag wins over the fallback's rules
  json s1_flag_unsafe =
      tuple("S1", 3, "merge_left", false, false, {rule("map.solid_boundary", "fail", 1, 0, "")},
            fallback_block(false, {rule("map.drivable_area", "fail", -0.1, 0.2, "m"),
                                   rule("safety.clearance", "fail", 0.3, 0.5, "m")}));
  s1_flag_unsafe["fallback_safe"] = false;
  s1_flag_unsafe["fallback"]["option"] = "route_lane";
  s1_flag_unsafe["fallback"]["failing_rules"] = {"map.drivable_area", "safety.clearance"};
  const json blocked = rule("traffic.blocked_lane", "fail", 0.2, 0.6, "m");
  const std::vector<json> a = {
      tuple("S1", 0, "follow_the_route", true, true,
            {passing("safety.clearance"), rule("safety.ttc", "fail", 0.8, 1.5, "s"), blocked}),
      tuple("S1", 1, "stop", false, false, {passing("safety.clearance"), blocked}, unsafe_clearance, 0.0),
      s1_flag_safe,
      s1_flag_unsafe,
      tuple("S2", 0, "follow_the_route", true, true, {passing("safety.clearance"), passing("safety.ttc")}),
      tuple("S2", 1, "yield", false, true, {passing("traffic.blocked_lane")}, nullptr, 0.0),
      tuple("S2", 2, "stop_and_wait", false, false, {blocked}, safe, 0.04),
      tuple("S2", 3, "stop", false, false, {blocked}, safe, 0.05),
  };
  const std::vector<json> b = {
      tuple("S3", 0, "follow_the_route", true, true, {rule("traffic.stop_line", "fail", 0.4, 1.0, "m")}),
  };
  KnownFiles f{dir / "a.jsonl", dir / "b.jsonl"};
  write_jsonl(f.a, a);
  write_jsonl(f.b, b);
  return f;
}

/// Runs tests/quality/compare_with_reference.py (cfgen vs the reference script on the same files).
CliRun compare_with_reference(const std::vector<fs::path>& files) {
  std::string args = std::string("\"") + CF_PYTHON3 + "\" \"" + repo("tests/quality/compare_with_reference.py") +
                     "\" \"" + CF_CFGEN_BIN + "\"";
  for (const auto& f : files) args += " \"" + f.string() + "\"";
  CliRun r;
  FILE* pipe = ::popen((args + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) r.out.append(buf, n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace

TEST(CmdAuditQuality, KnownCountsJson) {
  Scratch dir("quality");
  const KnownFiles f = write_known(dir);
  const CliRun r = run_cfgen("audit --quality --json " + f.a.string() + " " + f.b.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json q = json::parse(r.out);
  EXPECT_EQ(q.at("tuples"), 9);
  EXPECT_EQ(q.at("scenes"), 3);
  EXPECT_EQ(q.at("experts"), 3);
  EXPECT_EQ(q.at("experts_flagged"), 2);
  EXPECT_EQ(q.at("scenes_with_flagged_expert"), 2);
  EXPECT_DOUBLE_EQ(q.at("expert_flag_rate").get<double>(), 2.0 / 3.0);
  EXPECT_EQ(q.at("rejected"), 5);
  EXPECT_EQ(q.at("unsafe_fallbacks"), 2);
  EXPECT_DOUBLE_EQ(q.at("unsafe_fallback_rate").get<double>(), 0.4);
  EXPECT_EQ(q.at("stationary_holds"), 3);
  EXPECT_EQ(q.at("holds_rejected_by_blocked_lane"), 2);
  EXPECT_EQ(q.at("expert_rules"),
            json::parse(R"({"safety.ttc":{"tuples":1,"rate":0.3333333333333333},)"
                        R"("traffic.blocked_lane":{"tuples":1,"rate":0.3333333333333333},)"
                        R"("traffic.stop_line":{"tuples":1,"rate":0.3333333333333333}})"));
  EXPECT_EQ(q.at("fallback_rules"),
            json::parse(R"({"map.drivable_area":{"tuples":1,"rate":0.2},"safety.clearance":{"tuples":2,"rate":0.4}})"));
  const json& ga = q.at("groups").at(f.a.string());
  EXPECT_EQ(ga.at("scenes"), 2);
  EXPECT_EQ(ga.at("experts_flagged"), 1);
  EXPECT_EQ(ga.at("unsafe_fallbacks"), 2);
  const json& gb = q.at("groups").at(f.b.string());
  EXPECT_EQ(gb.at("scenes"), 1);
  EXPECT_EQ(gb.at("experts_flagged"), 1);
  EXPECT_EQ(gb.at("rejected"), 0);
  EXPECT_EQ(gb.at("unsafe_fallback_rate"), 0);

  // Ranking: S1 (1 + 2), S3 (1 + 0), S2 (0 + 0, one hold rejected).
  EXPECT_EQ(q.at("scenes_with_findings"), 3);
  const json& w = q.at("worst_scenes");
  ASSERT_EQ(w.size(), 3u);
  EXPECT_EQ(w[0].at("scene_id"), "S1");
  EXPECT_EQ(w[1].at("scene_id"), "S3");
  EXPECT_EQ(w[2].at("scene_id"), "S2");
  EXPECT_EQ(w[0].at("experts_flagged"), 1);
  EXPECT_EQ(w[0].at("unsafe_fallbacks"), 2);
  EXPECT_EQ(w[0].at("holds_rejected_by_blocked_lane"), 1);
  ASSERT_EQ(w[0].at("expert_failures").size(), 2u);
  EXPECT_EQ(w[0].at("expert_failures")[0].at("rule"), "safety.ttc");
  EXPECT_EQ(w[0].at("expert_failures")[0].at("measured"), 0.8);
  EXPECT_EQ(w[0].at("expert_failures")[1].at("rule"), "traffic.blocked_lane");
  const json& fc = w[0].at("fallback_failures").at("safety.clearance");
  EXPECT_EQ(fc.at("tuples"), 2);
  EXPECT_EQ(fc.at("measured_min"), 0.1);
  EXPECT_EQ(fc.at("measured_max"), 0.3);
  EXPECT_EQ(w[0].at("fallback_failures").at("map.drivable_area").at("measured_min"), -0.1);
  EXPECT_EQ(w[2].at("holds_rejected_by_blocked_lane"), 1);

  // --max-listed bounds the list, not the counts.
  const CliRun one = run_cfgen("audit --quality --json --max-listed 1 " + f.a.string() + " " + f.b.string());
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const json q1 = json::parse(one.out);
  EXPECT_EQ(q1.at("scenes_listed"), 1);
  EXPECT_EQ(q1.at("worst_scenes").size(), 1u);
  EXPECT_EQ(q1.at("unsafe_fallbacks"), 2);
}

TEST(CmdAuditQuality, KnownCountsText) {
  Scratch dir("quality");
  const KnownFiles f = write_known(dir);
  const CliRun r = run_cfgen("audit --quality " + f.a.string() + " " + f.b.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("label quality: 9 tuples, 3 scenes\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("experts flagged:  2/3 (66.7 %) of expert tuples; 2/3 (66.7 %) of scenes\n"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("unsafe fallbacks: 2/5 (40.0 %) of non-executable tuples\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("stationary holds rejected by traffic.blocked_lane: 2/3 (66.7 %)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  safety.clearance            0/3 (0.0 %)             2/5 (40.0 %)\n"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("    fallback safety.clearance: 0.1 m .. 0.3 m (threshold 0.5 m) in 2 tuple(s)\n"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("    expert traffic.stop_line: 0.4 m (threshold 1 m)\n"), std::string::npos) << r.out;
  // Scenes in rank order; the per-file table names both files.
  EXPECT_LT(r.out.find("  S1 ("), r.out.find("  S3 (")) << r.out;
  EXPECT_LT(r.out.find("  S3 ("), r.out.find("  S2 (")) << r.out;
  EXPECT_NE(r.out.find(f.b.string() + " "), std::string::npos) << r.out;
}

TEST(CmdAuditQuality, MatchesTheReferenceReading) {
  Scratch dir("quality");
  const KnownFiles f = write_known(dir);
  const CliRun known = compare_with_reference({f.a, f.b});
  EXPECT_EQ(known.exit_code, 0) << known.out;
  // Generated tuples: the examples and the Bench2Drive clip.
  generate(repo("examples/scenes"), dir / "examples.jsonl");
  const CliRun b2d = run_cfgen("generate --bench2drive " + repo("tests/data/bench2drive/Synthetic_Town99_Route7_Weather3") +
                               " --map " + repo("tests/data/bench2drive/Town99.xodr") + " -q -o " +
                               (dir / "b2d.jsonl").string());
  ASSERT_EQ(b2d.exit_code, 0) << b2d.err;
  const CliRun gen = compare_with_reference({dir / "examples.jsonl", dir / "b2d.jsonl"});
  EXPECT_EQ(gen.exit_code, 0) << gen.out;
  // The comparison is not vacuous: the generated files have rejected tuples.
  const CliRun q = run_cfgen("audit --quality --json " + (dir / "examples.jsonl").string());
  ASSERT_EQ(q.exit_code, 0) << q.err;
  EXPECT_GT(json::parse(q.out).at("rejected").get<int>(), 0);
}

TEST(CmdAuditQuality, MalformedLineIsRefusedWithoutAReport) {
  Scratch dir("quality");
  const KnownFiles f = write_known(dir);
  std::string text = slurp(f.a);
  const auto first_end = text.find('\n');
  text.insert(first_end + 1, "{\"format\": \"cfgen.tuple\", \"version\": 1\n");  // line 2: truncated
  write_text(dir / "bad.jsonl", text);
  const CliRun r = run_cfgen("audit --quality " + (dir / "bad.jsonl").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find((dir / "bad.jsonl").string() + ":2:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no quality report"), std::string::npos) << r.err;

  // A wrongly typed fallback_safe names its pointer.
  json t = tuple("S9", 0, "stop", false, false, {passing("safety.clearance")},
                 fallback_block(true, {passing("safety.clearance")}));
  t["fallback_safe"] = "yes";
  write_jsonl(dir / "typed.jsonl", {t});
  const CliRun typed = run_cfgen("audit --quality --json " + (dir / "typed.jsonl").string());
  EXPECT_EQ(typed.exit_code, 1);
  EXPECT_EQ(typed.out, "");
  EXPECT_NE(typed.err.find("typed.jsonl:1: /fallback_safe: expected boolean, got string"), std::string::npos)
      << typed.err;
  t["fallback_safe"] = false;
  t["fallback"]["failing_rules"] = {"safety.clearance", 3};
  t["fallback"]["option"] = 2;
  write_jsonl(dir / "typed.jsonl", {t});
  const CliRun fb = run_cfgen("audit --quality " + (dir / "typed.jsonl").string());
  EXPECT_EQ(fb.exit_code, 1);
  EXPECT_EQ(fb.out, "");
  EXPECT_NE(fb.err.find("typed.jsonl:1: /fallback/failing_rules/1: expected string, got integer"), std::string::npos)
      << fb.err;
  EXPECT_NE(fb.err.find("typed.jsonl:1: /fallback/option: expected string, got integer"), std::string::npos) << fb.err;
}

TEST(CmdAuditQuality, RefusesOptionsOfTheAudit) {
  Scratch dir("quality");
  const KnownFiles f = write_known(dir);
  for (const std::string& opt : {"--scenes " + dir.dir().string(), std::string("--sweep min_ttc_s=1:2:0.5"),
                                std::string("--max-disagree 3")}) {
    const CliRun r = run_cfgen("audit --quality " + opt + " " + f.a.string());
    EXPECT_EQ(r.exit_code, 1) << opt;
    EXPECT_EQ(r.out, "") << opt;
    EXPECT_NE(r.err.find("--quality reads the recorded labels only"), std::string::npos) << opt << ": " << r.err;
  }
}
