// End-to-end tests of `cfgen check` (one trajectory against the rules) and its `--track` mode (issue 13, point 3):
// the tracked motion is what the rules check, the tracking error is reported, and under --track a motion the
// car cannot follow within the bounds is not executable.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "cli_fixture.hpp"

namespace cf::cli::testing {
namespace {

/// Splits a rule case (tests/data/rules/<rule>/<case>.json) into the scene and trajectory files cfgen reads.
struct CaseFiles {
  fs::path scene, trajectory;
  json case_json;
};

CaseFiles split_case(const Scratch& dir, const std::string& rel) {
  CaseFiles f;
  f.case_json = json::parse(slurp(repo("tests/data/rules/" + rel)));
  f.scene = dir / "scene.json";
  f.trajectory = dir / "trajectory.json";
  write_text(f.scene, f.case_json.at("scene").dump());
  write_text(f.trajectory, f.case_json.at("trajectory").dump());
  return f;
}

const json& result_of(const json& check, const std::string& rule) {
  for (const auto& r : check.at("results"))
    if (r.at("rule") == rule) return r;
  ADD_FAILURE() << "no result for " << rule;
  static const json none;
  return none;
}

std::string check_args(const CaseFiles& f, const std::string& extra = "") {
  return "check " + f.scene.string() + " --trajectory " + f.trajectory.string() + " " + extra;
}

// A 1 m lateral step at 10 m/s is feasible sample by sample but leaves the tracker 0.34 m behind. With a 0.30 m
// bound: without --track the tracking error is a warning (the drawn motion is what the rules check, executable);
// with --track the tracked motion is checked, the same error blocks (tracking.blocking = 1 is recorded), and
// --fail-if-not-executable exits 3.
TEST(CmdCheck, TrackMakesAnUntrackableMotionNonExecutableAndReportsTheError) {
  Scratch dir("check");
  const CaseFiles f = split_case(dir, "kinematics.tracking/just_inside.json");
  write_text(dir / "th.json", R"({"tracking":{"max_lateral_error_m":0.3}})");
  const std::string th = " --thresholds " + (dir / "th.json").string();

  const CliRun drawn = run_cfgen(check_args(f, "--json" + th));
  ASSERT_EQ(drawn.exit_code, 0) << drawn.err;
  const json d = json::parse(drawn.out);
  EXPECT_TRUE(d.at("executable").get<bool>()) << drawn.out;
  EXPECT_EQ(result_of(d, "kinematics.tracking").at("verdict"), "warn");
  EXPECT_FALSE(d.contains("tracking"));
  EXPECT_EQ(d.at("thresholds").at("tracking").at("blocking"), 0);

  const CliRun tracked = run_cfgen(check_args(f, "--json --track" + th));
  ASSERT_EQ(tracked.exit_code, 0) << tracked.err;
  const json t = json::parse(tracked.out);
  EXPECT_FALSE(t.at("executable").get<bool>()) << tracked.out;
  const json& tr = result_of(t, "kinematics.tracking");
  EXPECT_EQ(tr.at("verdict"), "fail");
  EXPECT_EQ(t.at("thresholds").at("tracking").at("blocking"), 1);
  EXPECT_NE(t.at("thresholds_digest"), d.at("thresholds_digest"));
  // The reported error is the rule's evidence and the maximum over the per-sample errors.
  const json& tk = t.at("tracking");
  const double lat = tk.at("max_lateral_error_m").get<double>();
  EXPECT_GT(lat, 0.3);
  EXPECT_LT(lat, 0.5);
  EXPECT_DOUBLE_EQ(tr.at("evidence").at(0).at(1).get<double>(), lat);
  EXPECT_DOUBLE_EQ(tr.at("measured").get<double>(), lat / 0.3);
  double max_sample = 0.0;
  ASSERT_EQ(tk.at("samples").size(), 8u);
  for (const auto& s : tk.at("samples")) max_sample = std::max(max_sample, std::abs(s.at("lateral_m").get<double>()));
  EXPECT_DOUBLE_EQ(max_sample, lat);
  // The tracked motion is a cfgen.trajectory on the 0.5 s grid, starting at the requested t0 pose.
  const json& motion = tk.at("tracked");
  EXPECT_EQ(motion.at("format"), "cfgen.trajectory");
  ASSERT_EQ(motion.at("t_us").size(), 9u);
  EXPECT_EQ(motion.at("t_us").at(8), 4000000);
  EXPECT_EQ(motion.at("poses").at(0), f.case_json.at("trajectory").at("poses").at(0));

  EXPECT_EQ(run_cfgen(check_args(f, "--track --fail-if-not-executable" + th)).exit_code, 3);
  EXPECT_EQ(run_cfgen(check_args(f, "--fail-if-not-executable" + th)).exit_code, 0);
  // The table says what was tracked.
  const CliRun table = run_cfgen(check_args(f, "--track" + th));
  EXPECT_NE(table.out.find("max lateral error 0.3"), std::string::npos) << table.out;
}

// A motion the bicycle drives itself (straight at 10 m/s) tracks exactly: --track changes no verdict.
TEST(CmdCheck, TrackOfADrivableMotionChangesNoVerdict) {
  Scratch dir("check");
  const CaseFiles f = split_case(dir, "kinematics.tracking/pass.json");
  const json d = json::parse(run_cfgen(check_args(f, "--json")).out);
  const CliRun tracked = run_cfgen(check_args(f, "--json --track"));
  ASSERT_EQ(tracked.exit_code, 0) << tracked.err;
  const json t = json::parse(tracked.out);
  EXPECT_TRUE(t.at("executable").get<bool>());
  EXPECT_LT(t.at("tracking").at("max_lateral_error_m").get<double>(), 1e-9);
  EXPECT_LT(t.at("tracking").at("max_longitudinal_error_m").get<double>(), 1e-9);
  ASSERT_EQ(t.at("results").size(), d.at("results").size());
  for (std::size_t i = 0; i < d.at("results").size(); ++i)
    EXPECT_EQ(t.at("results")[i].at("verdict"), d.at("results")[i].at("verdict")) << d.at("results")[i].at("rule");
}

// Bad input: a trajectory that does not start at t0 or has a single sample is a diagnostic with the file and JSON
// pointer (exit 1), nothing on stdout, with or without --track.
TEST(CmdCheck, TrackRefusesATrajectoryItCannotTrackWithItsPointer) {
  Scratch dir("check");
  const CaseFiles f = split_case(dir, "kinematics.tracking/pass.json");
  json late = f.case_json.at("trajectory");
  for (auto& t : late.at("t_us")) t = t.get<std::int64_t>() + 100000;
  write_text(f.trajectory, late.dump());
  CliRun r = run_cfgen(check_args(f, "--track --json"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find(f.trajectory.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("/t_us/0"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("t0"), std::string::npos) << r.err;

  json one = f.case_json.at("trajectory");
  for (const char* k : {"t_us", "poses", "speed_mps"}) one[k] = json::array({one[k][0]});
  write_text(f.trajectory, one.dump());
  for (const char* mode : {"--track --json", "--json"}) {
    r = run_cfgen(check_args(f, mode));
    EXPECT_EQ(r.exit_code, 1) << mode;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_NE(r.err.find(f.trajectory.string() + ": /t_us: cfgen check needs a trajectory of at least two samples"),
              std::string::npos) << r.err;
  }
}

}  // namespace
}  // namespace cf::cli::testing
