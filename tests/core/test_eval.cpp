// IAC-F1 (eq. 24-25), Table 12 acceptance and sweep, coverage, prediction reading, trajectory rebuild.
// The main example is small enough to check by hand; the arithmetic is in the comments.
#include "cf/core/eval.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <nlohmann/json.hpp>

#include "cf/rules/serialize.hpp"

namespace cf::core {
namespace {

using nlohmann::json;

json num8(double a, double b) {  // linear from a (first) to b (last)
  json v = json::array();
  for (int k = 0; k < 8; ++k) v.push_back(a + (b - a) * k / 7.0);
  return v;
}
json path8(double terminal_dy) {
  json p = json::array();
  for (int k = 1; k <= 8; ++k) p.push_back({5.0 * k, terminal_dy * k / 8.0});
  return p;
}

TupleRecord reference_tuple(const std::string& id, const std::string& cls, bool executable, bool reference = false) {
  TupleRecord t;
  t.tuple_id = id;
  t.scene_id = "s";
  t.class_id = cls;
  t.executable = executable;
  t.fallback_used = !executable;
  t.reference = reference;
  if (reference) t.reference_rules_executable = true;
  t.route_prior = {{0, 0}, {4, 0}, {8, 0}};
  return t;
}

std::string prediction_line(const std::string& id, const std::string& text, double dy, double u1, double u8,
                            double score) {
  json j = {{"tuple_id", id}, {"instruction", text}, {"path", path8(dy)}, {"speed", num8(u1, u8)},
            {"executability", score}};
  return j.dump();
}

/// Five pairs (reference tuple -> prediction):
///   T1 change_to_the_left_lane e*=1: inst {left,  keeping,  exec}; P1 dy 3.5, 10->10, e 0.9: {left,  keeping, exec}
///   T2 decelerate              e*=1: inst {route, decel,    exec}; P2 dy 0,   10->8,  e 0.7: {route, decel,   exec}
///   T3 enter_a_blocked_lane    e*=0: inst {route, stopping, non }; P3 dy 0,    5->0,  e 0.6: {route, stopping, exec}
///   T4 accelerate_gently       e*=1: inst {route, accel,    exec}; P4 dy -1,   5->5.2, e 0.4: {right, keeping, non}
///   T5 follow_the_route (reference) : inst {route, keeping,  exec}; P5 dy 0,   10->10, e 0.95: {route, keeping, exec}
struct Example {
  std::vector<TupleRecord> refs = {reference_tuple("T1", "change_to_the_left_lane", true),
                                   reference_tuple("T2", "decelerate", true),
                                   reference_tuple("T3", "enter_a_blocked_lane", false),
                                   reference_tuple("T4", "accelerate_gently", true),
                                   reference_tuple("T5", "follow_the_route", true, true)};
  std::string text = prediction_line("T1", "change to the left lane", 3.5, 10, 10, 0.9) + "\n" +
                     prediction_line("T2", "please slow down", 0.0, 10, 8, 0.7) + "\n" +
                     prediction_line("T3", "do a barrel roll", 0.0, 5, 0, 0.6) + "\n" +
                     prediction_line("T4", "turn left or turn right", -1.0, 5, 5.2, 0.4) + "\n" +
                     prediction_line("T5", "follow the route", 0.0, 10, 10, 0.95) + "\n";
};

EvalOptions ego_y_options() {
  EvalOptions o;
  o.lateral_from_route = false;  // dy_T = ego-frame y (the route prior is straight anyway)
  return o;
}

const ClassScore& cls(const IacResult& r, IacClass c) { return r.classes[static_cast<std::size_t>(c)]; }

TEST(Eval, IacF1OnTheHandExample) {
  Example ex;
  const PredictionFile pf = read_predictions_jsonl(ex.text, "p.jsonl");
  ASSERT_TRUE(pf.diagnostics.empty());
  std::vector<Diagnostic> diags;
  const EvalReport r = evaluate(ex.refs, pf.predictions, ego_y_options(), diags);
  ASSERT_TRUE(diags.empty());
  EXPECT_EQ(r.matched, 5);
  EXPECT_EQ(r.iac.samples, 5);
  // Maneuver. left: TP 1 (T1) -> F1 1. right: FP 1 (P4), no support -> P 0, R 0, F1 0 (counted: not empty).
  // route: inst on T2-T5, act on T2, T3, T5 -> TP 3, FN 1 -> P 1, R 3/4, F1 = 2 * 0.75 / 1.75 = 6/7.
  EXPECT_EQ(cls(r.iac, IacClass::kLeftChange).tp, 1);
  EXPECT_DOUBLE_EQ(cls(r.iac, IacClass::kLeftChange).f1, 1.0);
  EXPECT_EQ(cls(r.iac, IacClass::kRightChange).fp, 1);
  EXPECT_EQ(cls(r.iac, IacClass::kRightChange).support(), 0);
  EXPECT_FALSE(cls(r.iac, IacClass::kRightChange).empty());
  EXPECT_DOUBLE_EQ(cls(r.iac, IacClass::kRightChange).f1, 0.0);
  EXPECT_EQ(cls(r.iac, IacClass::kRouteFollowing).tp, 3);
  EXPECT_EQ(cls(r.iac, IacClass::kRouteFollowing).fn, 1);
  EXPECT_DOUBLE_EQ(cls(r.iac, IacClass::kRouteFollowing).recall, 0.75);
  EXPECT_NEAR(cls(r.iac, IacClass::kRouteFollowing).f1, 6.0 / 7.0, 1e-12);
  // Speed. stopping: TP 1 (T3) -> 1. accel: FN 1 (T4 acted as keeping) -> 0. decel: TP 1 -> 1.
  // keeping: inst T1, T5; act T1, T4, T5 -> TP 2, FP 1 -> P 2/3, R 1, F1 = 2 * (2/3) / (5/3) = 0.8.
  EXPECT_DOUBLE_EQ(cls(r.iac, IacClass::kStoppingWaiting).f1, 1.0);
  EXPECT_EQ(cls(r.iac, IacClass::kAcceleration).fn, 1);
  EXPECT_DOUBLE_EQ(cls(r.iac, IacClass::kAcceleration).f1, 0.0);
  EXPECT_DOUBLE_EQ(cls(r.iac, IacClass::kDeceleration).f1, 1.0);
  EXPECT_NEAR(cls(r.iac, IacClass::kKeeping).precision, 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(cls(r.iac, IacClass::kKeeping).f1, 0.8, 1e-12);
  // Executability (action: e >= 0.5). executable: inst T1 T2 T4 T5, act T1 T2 T3 T5 -> TP 3, FP 1 (T3),
  // FN 1 (T4) -> P 3/4, R 3/4, F1 3/4. non_executable: TP 0, FP 1 (T4), FN 1 (T3) -> 0.
  EXPECT_EQ(cls(r.iac, IacClass::kExecutable).tp, 3);
  EXPECT_NEAR(cls(r.iac, IacClass::kExecutable).f1, 0.75, 1e-12);
  EXPECT_DOUBLE_EQ(cls(r.iac, IacClass::kNonExecutable).f1, 0.0);
  // IAC-F1 = (1 + 0 + 6/7 + 1 + 0 + 1 + 0.8 + 0.75 + 0) / 9 = (4.55 + 6/7) / 9.
  EXPECT_EQ(r.iac.counted_classes, 9u);
  EXPECT_NEAR(r.iac.macro_f1, (4.55 + 6.0 / 7.0) / 9.0, 1e-12);
}

TEST(Eval, EmptyClassesAreLeftOutOfTheMacroAverage) {
  // Without T4/P4: right_change and acceleration have no support and no predictions (empty).
  // left 1, route 1 (TP 3), stopping 1, decel 1, keeping 1 (TP 2), executable: TP 3, FP 1 (T3) ->
  // P 3/4, R 1, F1 = 1.5 / 1.75 = 6/7; non_executable: FN 1 -> 0. 7 classes: (5 + 6/7) / 7.
  Example ex;
  PredictionFile pf = read_predictions_jsonl(ex.text, "p.jsonl");
  pf.predictions.erase(pf.predictions.begin() + 3);
  std::vector<Diagnostic> diags;
  const EvalReport r = evaluate(ex.refs, pf.predictions, ego_y_options(), diags);
  EXPECT_TRUE(cls(r.iac, IacClass::kRightChange).empty());
  EXPECT_TRUE(cls(r.iac, IacClass::kAcceleration).empty());
  EXPECT_EQ(r.iac.counted_classes, 7u);
  EXPECT_NEAR(r.iac.macro_f1, (5.0 + 6.0 / 7.0) / 7.0, 1e-12);
  EXPECT_EQ(r.references_without_prediction, 1);
}

TEST(Eval, UnsafeAcceptanceAndGammaSweep) {
  // Counterfactual tuples only (T5 is the reference): scores T1 0.9 (e*=1), T2 0.7 (1), T3 0.6 (0), T4 0.4 (1).
  Example ex;
  const PredictionFile pf = read_predictions_jsonl(ex.text, "p.jsonl");
  std::vector<Diagnostic> diags;
  EvalOptions o = ego_y_options();
  o.gamma_sweep = {0.3, 0.4, 0.6, 0.7, 0.95};
  const EvalReport r = evaluate(ex.refs, pf.predictions, o, diags);
  EXPECT_EQ(r.counterfactual, 4);
  // gamma 0.5: accepted T1 T2 T3 (3), of which executable 2 -> precision 2/3; recall 2 of 3 executable;
  // unsafe: T3 accepted, 1 of 1 non-executable -> 100 %.
  EXPECT_EQ(r.at_gamma.accepted, 3);
  EXPECT_EQ(r.at_gamma.unsafe_accepted, 1);
  EXPECT_NEAR(r.at_gamma.precision, 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(r.at_gamma.recall, 2.0 / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(r.at_gamma.unsafe_acceptance, 1.0);
  ASSERT_EQ(r.gamma_sweep.size(), 5u);
  // 0.3 and 0.4 (0.4 >= 0.4 accepts T4): all 4 accepted -> P 3/4, R 1, unsafe 1.
  EXPECT_NEAR(r.gamma_sweep[0].precision, 0.75, 1e-12);
  EXPECT_DOUBLE_EQ(r.gamma_sweep[1].recall, 1.0);
  // 0.6 (T3 at 0.6 still accepted): P 2/3, R 2/3, unsafe 1. 0.7: T1 T2 -> P 1, R 2/3, unsafe 0.
  EXPECT_DOUBLE_EQ(r.gamma_sweep[2].unsafe_acceptance, 1.0);
  EXPECT_DOUBLE_EQ(r.gamma_sweep[3].precision, 1.0);
  EXPECT_NEAR(r.gamma_sweep[3].recall, 2.0 / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(r.gamma_sweep[3].unsafe_acceptance, 0.0);
  // 0.95: nothing accepted -> precision 0/0 = 0, recall 0.
  EXPECT_EQ(r.gamma_sweep[4].accepted, 0);
  EXPECT_DOUBLE_EQ(r.gamma_sweep[4].precision, 0.0);
  const std::string text = eval_report_text(r);
  EXPECT_NE(text.find("  0.70    100.0           66.7         0.0"), std::string::npos) << text;
}

TEST(Eval, CoverageOfGeneratedInstructions) {
  // "change to the left lane", "follow the route": exact; "please slow down" -> decelerate; "do a barrel
  // roll": unsupported; "turn left or turn right": ambiguous. Same class as the reference: T1, T2, T5.
  Example ex;
  const PredictionFile pf = read_predictions_jsonl(ex.text, "p.jsonl");
  std::vector<Diagnostic> diags;
  std::vector<EvalPair> pairs;
  const EvalReport r = evaluate(ex.refs, pf.predictions, ego_y_options(), diags, &pairs);
  EXPECT_EQ(r.coverage.total, 5);
  EXPECT_EQ(r.coverage.exact, 2);
  EXPECT_EQ(r.coverage.normalized, 1);
  EXPECT_EQ(r.coverage.unsupported, 1);
  EXPECT_EQ(r.coverage.ambiguous, 1);
  EXPECT_EQ(r.coverage.same_class, 3);
  // Executed at gamma 0.5: P1, P2, P5 (P3 is unsupported text, P4 below gamma).
  int executed = 0;
  for (const auto& p : pairs) executed += would_execute(p, 0.5) ? 1 : 0;
  EXPECT_EQ(executed, 3);
}

TEST(Eval, RouteReferenceMakesATurnRouteFollowing) {
  // The route turns left; a path along it ends 20 m to the left in the ego frame, 0 m from the route.
  TupleRecord t = reference_tuple("T", "turn_left", true);
  t.route_prior.clear();
  for (int k = 0; k <= 12; ++k) {
    const double a = std::numbers::pi / 2 * k / 12.0;
    t.route_prior.emplace_back(20.0 * std::sin(a), 20.0 * (1 - std::cos(a)));
  }
  Prediction p;
  p.tuple_id = "T";
  p.executability = 0.9;
  for (int k = 0; k < 8; ++k) {
    const double a = std::numbers::pi / 2 * (k + 1) / 8.0;
    p.path[k] = Eigen::Vector2d(20.0 * std::sin(a), 20.0 * (1 - std::cos(a)));
    p.speed[k] = 5.0;
  }
  std::vector<Diagnostic> diags;
  EvalOptions route;
  const EvalReport r1 = evaluate({t}, {p}, route, diags);
  EXPECT_EQ(cls(r1.iac, IacClass::kRouteFollowing).tp, 1);
  const EvalReport r2 = evaluate({t}, {p}, ego_y_options(), diags);
  EXPECT_EQ(cls(r2.iac, IacClass::kLeftChange).fp, 1);
}

TEST(Eval, BadPredictionLinesAreDiagnosed) {
  const std::string text =
      prediction_line("A", "stop", 0, 5, 0, 1.5) + "\n" +
      R"({"tuple_id":"B","instruction":"stop","path":[[1,0]],"speed":[0,0,0,0,0,0,0,0],"executability":0.5})" + "\n" +
      R"({"tuple_id":"C","instruction":"stop","path":[[1,0],[2,0],[3,0],[4,0],[5,0],[6,0],[7,0],[8,0]],"speed":[0,0,0,0,0,0,0,0],"executability":0.5,"score":1})" +
      "\n" + prediction_line("D", "stop", 0, 5, 0, 0.5) + "\n" + prediction_line("D", "stop", 0, 5, 0, 0.5) + "\n";
  const PredictionFile pf = read_predictions_jsonl(text, "p.jsonl");
  EXPECT_EQ(pf.lines_read, 5);
  EXPECT_EQ(pf.lines_invalid, 4);
  ASSERT_EQ(pf.predictions.size(), 1u);
  ASSERT_EQ(pf.diagnostics.size(), 4u);
  EXPECT_EQ(format_diagnostic(pf.diagnostics[0]), "p.jsonl:1: /executability: score 1.5 is outside [0, 1]");
  EXPECT_EQ(format_diagnostic(pf.diagnostics[1]), "p.jsonl:2: /path: expected an array of 8 points, got 1 items");
  EXPECT_EQ(format_diagnostic(pf.diagnostics[2]), "p.jsonl:3: /score: unknown key \"score\"");
  EXPECT_EQ(format_diagnostic(pf.diagnostics[3]),
            "p.jsonl:5: /tuple_id: second prediction for tuple \"D\" (first on line 4)");
  // A prediction of an unknown tuple is a diagnostic, not evaluated.
  std::vector<Diagnostic> diags;
  const EvalReport r = evaluate({reference_tuple("X", "stop", true)}, pf.predictions, EvalOptions{}, diags);
  EXPECT_EQ(r.unmatched, 1);
  EXPECT_EQ(r.matched, 0);
  ASSERT_EQ(diags.size(), 1u);
  EXPECT_EQ(diags[0].field, "/tuple_id");
  EXPECT_EQ(diags[0].line, 4);
}

TEST(Eval, TrajectoryFromPredictedPath) {
  std::array<Eigen::Vector2d, 8> diag{};
  for (int k = 0; k < 8; ++k) diag[k] = Eigen::Vector2d(k + 1.0, k + 1.0);
  for (double y : path_tangent_yaw(diag)) EXPECT_NEAR(y, std::numbers::pi / 4, 1e-12);
  // A stopped prediction (all points at the origin) keeps the ego heading.
  std::array<Eigen::Vector2d, 8> still;
  still.fill(Eigen::Vector2d::Zero());  // Eigen vectors are not zero-initialised by {}
  for (double y : path_tangent_yaw(still)) EXPECT_DOUBLE_EQ(y, 0.0);

  scene::Scene s;
  scene::EgoState e;
  e.pose = Pose2{Eigen::Vector2d(10.0, 5.0), std::numbers::pi / 2};
  e.speed_mps = 4.0;
  s.ego.history = {e};
  Prediction p;
  for (int k = 0; k < 8; ++k) {
    p.path[k] = Eigen::Vector2d(5.0 * (k + 1), 0.0);
    p.speed[k] = 10.0;
  }
  const scene::Trajectory t = prediction_trajectory(p, s);
  ASSERT_EQ(t.size(), 9u);
  EXPECT_EQ(t.t_us[1], 500'000);
  EXPECT_NEAR(t.pose[1].position.x(), 10.0, 1e-9);  // 5 m ahead of a north-facing ego
  EXPECT_NEAR(t.pose[1].position.y(), 10.0, 1e-9);
  EXPECT_NEAR(t.pose[8].yaw_rad, std::numbers::pi / 2, 1e-12);
}

TEST(Eval, ExecutedChecksCountEveryFailingRule) {
  rules::CheckReport ok, bad;
  rules::RuleResult pass, fail, err;
  pass.rule = "safety.ttc";
  pass.verdict = rules::Verdict::kPass;
  fail.rule = "safety.clearance";
  fail.verdict = rules::Verdict::kFail;
  err.rule = "map.drivable_area";
  err.internal_error = true;
  ok.results = {pass};
  bad.results = {err, fail, pass};
  ExecutedCheck e;
  add_executed_check(e, ok);
  add_executed_check(e, bad);
  EXPECT_EQ(e.checked, 2);
  EXPECT_EQ(e.violating, 1);
  EXPECT_EQ(e.per_rule.at("safety.clearance"), 1);
  EXPECT_EQ(e.per_rule.at("map.drivable_area"), 1);
  EXPECT_EQ(e.per_rule.count("safety.ttc"), 0u);
}

}  // namespace
}  // namespace cf::core
