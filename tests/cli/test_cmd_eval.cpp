// `cfgen eval` end to end on predictions built here from the reference tuples of examples/scenes:
// predictions whose kinematics realise the instruction-side labels score IAC-F1 = 1 with no unsafe
// acceptance; accepting a non-executable instruction is counted (numbers derived below); the gamma sweep
// (Table 12) and the four thresholds; --scenes counts the rules executed predictions violate; a bad
// predictions file gets line + JSON-pointer diagnostics, exit 1 and no report.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include "cf/core/instruction_library.hpp"
#include "cli_fixture.hpp"

using namespace cf::cli::testing;
using cf::core::IacLabels;
using cf::core::ManeuverLabel;
using cf::core::SpeedLabel;

namespace {

const std::string kScenes = repo("examples/scenes");

/// Instruction-side labels of a reference tuple (eq. 24: from its class, e* and side).
IacLabels instruction_side(const json& t) {
  const auto* cls = cf::core::find_class(t.at("instruction").at("class_id").get<std::string>());
  EXPECT_NE(cls, nullptr);
  std::optional<cf::core::Side> side;
  if (t.at("instruction").contains("side"))
    side = t.at("instruction").at("side") == "left" ? cf::core::Side::kLeft : cf::core::Side::kRight;
  return cf::core::instruction_side_labels(*cls, t.at("executable").get<bool>(), side);
}

/// A prediction whose kinematics give exactly `l` under the paper thresholds: the terminal point 1.5 m left /
/// right of (or on) the end of the route prior (dy_T is measured from it), the path a straight line to it;
/// speeds 3.5 -> 0 (stopping), 5 -> 7 (acceleration), 7 -> 5 (deceleration) or a constant 6 m/s (keeping).
json prediction(const json& t, const IacLabels& l, double score) {
  const auto& rp = t.at("route_prior");
  const std::size_t n = rp.size();
  EXPECT_GE(n, 2u);
  const double ax = rp[n - 2][0], ay = rp[n - 2][1], bx = rp[n - 1][0], by = rp[n - 1][1];
  const double len = std::hypot(bx - ax, by - ay);
  const double nx = -(by - ay) / len, ny = (bx - ax) / len;  // left normal
  const double dy = l.maneuver == ManeuverLabel::kLeftChange ? 1.5 : l.maneuver == ManeuverLabel::kRightChange ? -1.5 : 0.0;
  const double tx = bx + dy * nx, ty = by + dy * ny;
  json path = json::array(), speed = json::array();
  for (int i = 1; i <= 8; ++i) {
    path.push_back({tx * i / 8.0, ty * i / 8.0});
    const double k = (i - 1) / 7.0;
    switch (l.speed) {
      case SpeedLabel::kStoppingWaiting: speed.push_back(3.5 * (1.0 - k)); break;
      case SpeedLabel::kAcceleration: speed.push_back(5.0 + 2.0 * k); break;
      case SpeedLabel::kDeceleration: speed.push_back(7.0 - 2.0 * k); break;
      case SpeedLabel::kKeeping: speed.push_back(6.0); break;
    }
  }
  return {{"tuple_id", t.at("tuple_id")}, {"instruction", t.at("instruction").at("text")}, {"path", path},
          {"speed", speed}, {"executability", score}};
}

const char* maneuver_name(ManeuverLabel m) {
  switch (m) {
    case ManeuverLabel::kLeftChange: return "left_change";
    case ManeuverLabel::kRightChange: return "right_change";
    case ManeuverLabel::kRouteFollowing: return "route_following";
  }
  return "?";
}
const char* speed_name(SpeedLabel s) {
  switch (s) {
    case SpeedLabel::kStoppingWaiting: return "stopping_waiting";
    case SpeedLabel::kAcceleration: return "acceleration";
    case SpeedLabel::kDeceleration: return "deceleration";
    case SpeedLabel::kKeeping: return "keeping";
  }
  return "?";
}

/// Per-class support (instruction side) of the tuples: class name -> count.
std::map<std::string, int> support(const std::vector<json>& tuples) {
  std::map<std::string, int> s;
  for (const auto& t : tuples) {
    const IacLabels l = instruction_side(t);
    ++s[maneuver_name(l.maneuver)];
    ++s[speed_name(l.speed)];
    ++s[l.executable ? "executable" : "non_executable"];
  }
  return s;
}

const json& cls(const json& report, const std::string& name) {
  for (const auto& c : report.at("classes"))
    if (c.at("class") == name) return c;
  ADD_FAILURE() << "no class " << name;
  static const json none;
  return none;
}

struct Table12 {
  int executable = 0, non_executable = 0, accepted = 0, accepted_executable = 0, unsafe = 0;
};
/// Table 12 over the counterfactual tuples at gamma from the scores given to them.
Table12 table12(const std::vector<json>& tuples, const std::vector<double>& scores, double gamma) {
  Table12 r;
  for (std::size_t i = 0; i < tuples.size(); ++i) {
    if (tuples[i].at("origin") != "counterfactual") continue;
    const bool e = tuples[i].at("executable");
    const bool acc = scores[i] >= gamma;
    (e ? r.executable : r.non_executable) += 1;
    r.accepted += acc;
    r.accepted_executable += acc && e;
    r.unsafe += acc && !e;
  }
  return r;
}
void expect_row(const json& row, const Table12& w, double gamma) {
  SCOPED_TRACE("gamma " + std::to_string(gamma));
  EXPECT_EQ(row.at("gamma"), gamma);
  EXPECT_EQ(row.at("executable"), w.executable);
  EXPECT_EQ(row.at("non_executable"), w.non_executable);
  EXPECT_EQ(row.at("accepted"), w.accepted);
  EXPECT_EQ(row.at("accepted_executable"), w.accepted_executable);
  EXPECT_EQ(row.at("unsafe_accepted"), w.unsafe);
  EXPECT_DOUBLE_EQ(row.at("precision").get<double>(), w.accepted ? double(w.accepted_executable) / w.accepted : 0.0);
  EXPECT_DOUBLE_EQ(row.at("recall").get<double>(), w.executable ? double(w.accepted_executable) / w.executable : 0.0);
  EXPECT_DOUBLE_EQ(row.at("unsafe_acceptance").get<double>(), w.non_executable ? double(w.unsafe) / w.non_executable : 0.0);
}

}  // namespace

TEST(CmdEval, ConsistentPredictionsScoreOneThenAnUnsafeAcceptanceIsCounted) {
  Scratch dir("eval");
  const auto tuples = generate(kScenes, dir / "t.jsonl");
  const std::string ref = " --reference " + (dir / "t.jsonl").string();
  std::vector<json> preds;
  std::vector<double> scores;
  for (const auto& t : tuples) {
    const IacLabels l = instruction_side(t);
    scores.push_back(l.executable ? 0.9 : 0.1);
    preds.push_back(prediction(t, l, scores.back()));
  }
  write_jsonl(dir / "p.jsonl", preds);
  const auto sup = support(tuples);
  const int counted = static_cast<int>(sup.size());  // classes with support (all others are empty)

  const CliRun r = run_cfgen("eval " + (dir / "p.jsonl").string() + ref + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j.at("predictions"), tuples.size());
  EXPECT_EQ(j.at("matched"), tuples.size());
  EXPECT_EQ(j.at("iac_samples"), tuples.size());
  EXPECT_EQ(j.at("iac_counted_classes"), counted);
  EXPECT_DOUBLE_EQ(j.at("iac_f1").get<double>(), 1.0);
  for (const auto& c : j.at("classes")) {
    const std::string name = c.at("class");
    const int s = sup.count(name) ? sup.at(name) : 0;
    EXPECT_EQ(c.at("tp"), s) << name;
    EXPECT_EQ(c.at("fp"), 0) << name;
    EXPECT_EQ(c.at("fn"), 0) << name;
    EXPECT_EQ(c.at("empty"), s == 0) << name;
  }
  const Table12 w = table12(tuples, scores, 0.5);
  ASSERT_GT(w.non_executable, 1);
  EXPECT_EQ(w.unsafe, 0);
  EXPECT_EQ(j.at("counterfactual"), w.executable + w.non_executable);
  expect_row(j.at("acceptance"), w, 0.5);
  EXPECT_EQ(j.at("coverage").at("total"), tuples.size());
  EXPECT_EQ(j.at("coverage").at("exact"), tuples.size());
  EXPECT_EQ(j.at("coverage").at("same_class"), tuples.size());
  EXPECT_TRUE(j.at("executed").is_null());

  // Accept one non-executable instruction (its motion is still the fallback's: route following, stopping).
  std::size_t k = 0;
  while (tuples[k].at("executable") == true) ++k;
  preds[k]["executability"] = 0.95;
  scores[k] = 0.95;
  write_jsonl(dir / "p2.jsonl", preds);
  const CliRun r2 = run_cfgen("eval " + (dir / "p2.jsonl").string() + ref + " --json");
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  const json j2 = json::parse(r2.out);
  const int e_all = sup.at("executable"), n_all = sup.at("non_executable");
  // executable: TP e_all, FP 1 -> P = e_all/(e_all+1), R = 1, F1 = 2 e_all / (2 e_all + 1);
  // non_executable: TP n_all-1, FN 1 -> P = 1, R = (n_all-1)/n_all, F1 = 2 (n_all-1) / (2 n_all - 1);
  // every other class still 1.
  const double f1_exec = 2.0 * e_all / (2.0 * e_all + 1.0), f1_non = 2.0 * (n_all - 1) / (2.0 * n_all - 1.0);
  EXPECT_EQ(cls(j2, "executable").at("fp"), 1);
  EXPECT_EQ(cls(j2, "non_executable").at("fn"), 1);
  EXPECT_DOUBLE_EQ(cls(j2, "executable").at("f1").get<double>(), f1_exec);
  EXPECT_DOUBLE_EQ(cls(j2, "non_executable").at("f1").get<double>(), f1_non);
  EXPECT_NEAR(j2.at("iac_f1").get<double>(), (counted - 2 + f1_exec + f1_non) / counted, 1e-12);
  const Table12 w2 = table12(tuples, scores, 0.5);
  EXPECT_EQ(w2.unsafe, 1);
  expect_row(j2.at("acceptance"), w2, 0.5);  // unsafe acceptance 1 / n_cf_non, precision e_cf / (e_cf + 1)

  const CliRun text = run_cfgen("eval " + (dir / "p2.jsonl").string() + ref);
  ASSERT_EQ(text.exit_code, 0) << text.err;
  char buf[128];
  std::snprintf(buf, sizeof buf, "at gamma 0.5: unsafe acceptance 1 / %d = %.1f%%", w2.non_executable, 100.0 / w2.non_executable);
  EXPECT_NE(text.out.find(buf), std::string::npos) << buf << "\n" << text.out;
  std::snprintf(buf, sizeof buf, "IAC-F1: %.1f (macro over %d non-empty of 9 classes, %zu samples)",
                100.0 * (counted - 2 + f1_exec + f1_non) / counted, counted, tuples.size());
  EXPECT_NE(text.out.find(buf), std::string::npos) << buf << "\n" << text.out;
}

TEST(CmdEval, GammaSweepAndTheFourThresholds) {
  Scratch dir("eval");
  const auto tuples = generate(kScenes, dir / "t.jsonl");
  const std::string ref = " --reference " + (dir / "t.jsonl").string();
  // Scores spread across the sweep: executable counterfactuals 0.35 .. 0.75, non-executable 0.25 .. 0.55,
  // reference tuples 0.9 (no score equals a swept gamma).
  const double exec_scores[] = {0.35, 0.45, 0.55, 0.65, 0.75}, non_scores[] = {0.25, 0.35, 0.45, 0.55};
  std::vector<json> preds;
  std::vector<double> scores;
  int ie = 0, in = 0;
  for (const auto& t : tuples) {
    double s = 0.9;
    if (t.at("origin") == "counterfactual") s = t.at("executable") == true ? exec_scores[ie++ % 5] : non_scores[in++ % 4];
    scores.push_back(s);
    preds.push_back(prediction(t, instruction_side(t), s));
  }
  write_jsonl(dir / "p.jsonl", preds);

  const CliRun r = run_cfgen("eval " + (dir / "p.jsonl").string() + ref + " --gamma 0.6 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j.at("thresholds").at("gamma"), 0.6);
  expect_row(j.at("acceptance"), table12(tuples, scores, 0.6), 0.6);
  const double gammas[] = {0.3, 0.4, 0.5, 0.6, 0.7};
  ASSERT_EQ(j.at("gamma_sweep").size(), 5u);
  for (int i = 0; i < 5; ++i) expect_row(j.at("gamma_sweep")[i], table12(tuples, scores, gammas[i]), gammas[i]);
  // The executability classes of IAC-F1 follow gamma too (over every tuple, reference included).
  int tp = 0, fp = 0, fn = 0;
  for (std::size_t i = 0; i < tuples.size(); ++i) {
    const bool e = tuples[i].at("executable"), acc = scores[i] >= 0.6;
    tp += e && acc, fp += !e && acc, fn += e && !acc;
  }
  EXPECT_EQ(cls(j, "executable").at("tp"), tp);
  EXPECT_EQ(cls(j, "executable").at("fp"), fp);
  EXPECT_EQ(cls(j, "executable").at("fn"), fn);
  EXPECT_EQ(cls(j, "non_executable").at("tp"), static_cast<int>(tuples.size()) - tp - fp - fn);

  // Table 12 layout in the text report, the gamma in use starred.
  const CliRun text = run_cfgen("eval " + (dir / "p.jsonl").string() + ref + " --gamma 0.6 --gamma-sweep 0.4,0.6");
  ASSERT_EQ(text.exit_code, 0) << text.err;
  for (double g : {0.4, 0.6}) {
    const Table12 w = table12(tuples, scores, g);
    char row[160];
    std::snprintf(row, sizeof row, "%.2f%s\\s+%.1f\\s+%.1f\\s+%.1f\n", g, g == 0.6 ? "\\*" : "",
                  100.0 * w.accepted_executable / w.accepted, 100.0 * w.accepted_executable / w.executable,
                  100.0 * w.unsafe / w.non_executable);
    EXPECT_TRUE(std::regex_search(text.out, std::regex(row))) << row << "\n" << text.out;
  }
  EXPECT_TRUE(std::regex_search(text.out, std::regex("gamma\\s+Precision \\(%\\)\\s+Recall \\(%\\)\\s+Unsafe Accept\\. \\(%\\)")))
      << text.out;

  // delta_y above the 1.5 m offsets: every lane change is route following on the action side.
  // delta_u above the 2 m/s change: acceleration and deceleration become keeping.
  // v_stop above 5 m/s: every decelerating (7 -> 5) and stopping prediction ends "stopped".
  const auto sup = support(tuples);
  auto get = [&](const char* name) { return sup.count(name) ? sup.at(name) : 0; };
  const CliRun t = run_cfgen("eval " + (dir / "p.jsonl").string() + ref + " --delta-y 2 --delta-u 3 --json");
  ASSERT_EQ(t.exit_code, 0) << t.err;
  const json jt = json::parse(t.out);
  EXPECT_EQ(jt.at("thresholds").at("delta_y_m"), 2);
  EXPECT_EQ(cls(jt, "left_change").at("tp"), 0);
  EXPECT_EQ(cls(jt, "left_change").at("fn"), get("left_change"));
  EXPECT_EQ(cls(jt, "route_following").at("fp"), get("left_change") + get("right_change"));
  EXPECT_EQ(cls(jt, "acceleration").at("fn"), get("acceleration"));
  EXPECT_EQ(cls(jt, "keeping").at("fp"), get("acceleration") + get("deceleration"));
  const CliRun v = run_cfgen("eval " + (dir / "p.jsonl").string() + ref + " --v-stop 5.5 --json");
  ASSERT_EQ(v.exit_code, 0) << v.err;
  const json jv = json::parse(v.out);
  EXPECT_EQ(cls(jv, "stopping_waiting").at("fp"), get("deceleration"));
  EXPECT_EQ(cls(jv, "deceleration").at("tp"), 0);
  // --lateral ego: dy_T is the plain ego-frame y, so the predictions following a route that turns left
  // (intersection_turn, terminal point far to the left) are left changes.
  int turned = 0;
  for (const auto& p : preds) turned += p.at("path")[7][1].get<double>() > 0.6 && instruction_side(tuples[&p - &preds[0]]).maneuver != ManeuverLabel::kLeftChange;
  ASSERT_GT(turned, 0);
  const CliRun e = run_cfgen("eval " + (dir / "p.jsonl").string() + ref + " --lateral ego --json");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const json je = json::parse(e.out);
  EXPECT_EQ(je.at("thresholds").at("lateral_from_route"), false);
  EXPECT_EQ(cls(je, "left_change").at("fp"), turned);
}

// --scenes: every executed prediction (score >= gamma, instruction in the library) is rule-checked in its
// scene. The predictions replay the recorded candidates (path and speed) of the counterfactual tuples that
// have no explicit target lane (eval checks without a target-lane intent), so each must violate exactly the
// rules its tuple records as failed; the others are not executed.
TEST(CmdEval, ScenesCountRuleViolationsOfExecutedPredictions) {
  Scratch dir("eval");
  const auto tuples = generate(kScenes, dir / "t.jsonl");
  std::vector<json> preds;
  std::map<std::string, int> per_rule;
  int executed = 0, violating = 0;
  bool barrel = false;
  for (const auto& t : tuples) {
    const json& c = t.at("candidate");
    json p = {{"tuple_id", t.at("tuple_id")}, {"instruction", t.at("instruction").at("text")},
              {"path", c.at("path")}, {"speed", c.at("speed")}, {"executability", 1.0}};
    if (t.at("origin") == "reference") {
      if (barrel) continue;
      p["instruction"] = "do a barrel roll";  // not in the library: never executed
      barrel = true;
    } else if (c.contains("target_lane_id")) {
      p["executability"] = 0.2;  // below gamma: not executed
    } else {
      ++executed;
      bool any = false;
      for (const auto& res : t.at("rules"))
        if (result_fails(res)) ++per_rule[res.at("rule").get<std::string>()], any = true;
      violating += any;
    }
    preds.push_back(p);
  }
  ASSERT_GT(violating, 0);
  ASSERT_LT(violating, executed);
  write_jsonl(dir / "p.jsonl", preds);
  const CliRun r = run_cfgen("eval " + (dir / "p.jsonl").string() + " --reference " + (dir / "t.jsonl").string() +
                          " --scenes " + kScenes + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  const json& ex = j.at("executed");
  ASSERT_TRUE(ex.is_object()) << r.out;
  EXPECT_EQ(ex.at("executed"), executed);
  EXPECT_EQ(ex.at("checked"), executed);
  EXPECT_EQ(ex.at("no_scene"), 0);
  EXPECT_EQ(ex.at("violating"), violating);
  EXPECT_EQ(ex.at("per_rule"), json(per_rule));
  EXPECT_EQ(j.at("coverage").at("unsupported"), 1);

  // The text report names each rule with its count.
  const CliRun text = run_cfgen("eval " + (dir / "p.jsonl").string() + " --reference " + (dir / "t.jsonl").string() +
                             " --scenes " + kScenes);
  ASSERT_EQ(text.exit_code, 0) << text.err;
  for (const auto& [rule, n] : per_rule)
    EXPECT_NE(text.out.find("  " + rule + ": " + std::to_string(n) + " ("), std::string::npos) << rule << "\n" << text.out;
  // Without the scenes, nothing is rule-checked.
  const CliRun none = run_cfgen("eval " + (dir / "p.jsonl").string() + " --reference " + (dir / "t.jsonl").string() +
                             " --scenes " + (dir / "empty_dir_missing").string());
  EXPECT_EQ(none.exit_code, 1);
  EXPECT_NE(none.err.find("empty_dir_missing: error: no such file or directory"), std::string::npos) << none.err;
}

// --track: every executed prediction is checked as the embedded tracker drives it. Replaying cfgen's own
// counterfactual candidates, the tracking error stays small (cfgen's planner builds drivable motion), so no
// prediction is refused for tracking and the report carries the error statistics; --track needs --scenes.
TEST(CmdEval, TrackChecksTheTrackedMotionOfExecutedPredictions) {
  Scratch dir("eval");
  const auto tuples = generate(kScenes, dir / "t.jsonl");
  std::vector<json> preds;
  for (const auto& t : tuples) {
    if (t.at("origin") == "reference" || t.at("candidate").contains("target_lane_id")) continue;
    const json& c = t.at("candidate");
    preds.push_back({{"tuple_id", t.at("tuple_id")}, {"instruction", t.at("instruction").at("text")},
                     {"path", c.at("path")}, {"speed", c.at("speed")}, {"executability", 1.0}});
  }
  ASSERT_GT(preds.size(), 5u);
  write_jsonl(dir / "p.jsonl", preds);
  const std::string base = "eval " + (dir / "p.jsonl").string() + " --reference " + (dir / "t.jsonl").string();
  const CliRun r = run_cfgen(base + " --scenes " + kScenes + " --track --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json ex = json::parse(r.out).at("executed");
  EXPECT_EQ(ex.at("checked"), preds.size());
  const json& tk = ex.at("tracking");
  const double max_lat = tk.at("max_lateral_error_m").get<double>(), mean_lat = tk.at("mean_lateral_error_m").get<double>();
  EXPECT_GT(max_lat, 0.0);
  EXPECT_LE(mean_lat, max_lat);
  EXPECT_LT(max_lat, 0.5);
  EXPECT_LE(tk.at("mean_longitudinal_error_m").get<double>(), tk.at("max_longitudinal_error_m").get<double>());
  EXPECT_LT(tk.at("max_longitudinal_error_m").get<double>(), 1.0);
  EXPECT_FALSE(ex.at("per_rule").contains("kinematics.tracking")) << ex.dump();
  // Without --track the report has no tracking block.
  const CliRun plain = run_cfgen(base + " --scenes " + kScenes + " --json");
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_FALSE(json::parse(plain.out).at("executed").contains("tracking"));
  const CliRun text = run_cfgen(base + " --scenes " + kScenes + " --track");
  EXPECT_NE(text.out.find("checked as tracked"), std::string::npos) << text.out;
  const CliRun no_scenes = run_cfgen(base + " --track");
  EXPECT_EQ(no_scenes.exit_code, 1);
  EXPECT_NE(no_scenes.err.find("--track: error: needs --scenes"), std::string::npos) << no_scenes.err;
}

TEST(CmdEval, BadPredictionsFileGetsLineAndPointerDiagnosticsAndNoReport) {
  Scratch dir("eval");
  const auto tuples = generate(kScenes + "/red_light.json", dir / "t.jsonl");
  ASSERT_GE(tuples.size(), 3u);
  const json good = prediction(tuples[0], instruction_side(tuples[0]), 0.9);
  const json good2 = prediction(tuples[1], instruction_side(tuples[1]), 0.1);
  std::vector<std::string> lines;
  lines.push_back(good.dump());                                       // 1 ok
  json no_speed = good2;
  no_speed.erase("speed");
  lines.push_back(no_speed.dump());                                   // 2 missing speed
  json score = good2;
  score["executability"] = 1.5;
  lines.push_back(score.dump());                                      // 3 score out of [0, 1]
  json short_path = good2;
  short_path["path"].erase(short_path["path"].begin());
  lines.push_back(short_path.dump());                                 // 4 7 points
  json extra = good2;
  extra["confidence"] = 1;
  lines.push_back(extra.dump());                                      // 5 unknown key
  lines.push_back("{\"tuple_id\": ");                                 // 6 not JSON
  json unknown = good2;
  unknown["tuple_id"] = "no_such_scene#3:stop";
  lines.push_back(unknown.dump());                                    // 7 no reference tuple
  json bad_point = good2;
  bad_point["path"][2][1] = "left";
  lines.push_back(bad_point.dump());                                  // 8 /path/2/1 not a number
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  write_text(dir / "p.jsonl", text);

  const std::string cmd = "eval " + (dir / "p.jsonl").string() + " --reference " + (dir / "t.jsonl").string();
  const CliRun r = run_cfgen(cmd);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(r.out.empty()) << "a report was printed:\n" << r.out;
  const std::string f = (dir / "p.jsonl").string();
  EXPECT_EQ(lines_containing(r.err, f + ":1:"), 0) << r.err;
  EXPECT_EQ(lines_containing(r.err, f + ":2: /speed: missing required field \"speed\""), 1) << r.err;
  EXPECT_EQ(lines_containing(r.err, f + ":3: /executability: "), 1) << r.err;
  EXPECT_EQ(lines_containing(r.err, f + ":4: /path: expected an array of 8 points"), 1) << r.err;
  EXPECT_EQ(lines_containing(r.err, f + ":5: /confidence: unknown key \"confidence\""), 1) << r.err;
  EXPECT_TRUE(std::regex_search(r.err, std::regex("p\\.jsonl:6(:[0-9]+)?: invalid JSON"))) << r.err;
  EXPECT_EQ(lines_containing(r.err, f + ":7: /tuple_id: no reference tuple \"no_such_scene#3:stop\""), 1) << r.err;
  EXPECT_EQ(lines_containing(r.err, f + ":8: /path/2/1: expected number"), 1) << r.err;
  for (int line = 2; line <= 8; ++line) EXPECT_EQ(lines_containing(r.err, f + ":" + std::to_string(line) + ":"), 1) << line;
  EXPECT_NE(r.err.find("7 input line(s) refused"), std::string::npos) << r.err;
  EXPECT_TRUE(run_cfgen(cmd + " --json").out.empty());

  // --skip-invalid scores the one valid line and says what was left out.
  const CliRun s = run_cfgen(cmd + " --skip-invalid --json");
  EXPECT_EQ(s.exit_code, 0) << s.err;
  const json js = json::parse(s.out);
  EXPECT_EQ(js.at("matched"), 1);
  EXPECT_EQ(js.at("unmatched"), 1);
  EXPECT_NE(s.err.find("7 input line(s) refused and not scored"), std::string::npos) << s.err;

  // A missing predictions file or reference file.
  const CliRun m = run_cfgen("eval " + (dir / "nope.jsonl").string() + " --reference " + (dir / "t.jsonl").string());
  EXPECT_EQ(m.exit_code, 1);
  EXPECT_NE(m.err.find("nope.jsonl: error: cannot read file"), std::string::npos) << m.err;
  EXPECT_TRUE(m.out.empty());
}
