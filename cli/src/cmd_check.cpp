// `cfgen check SCENE --trajectory TRAJ.json`: runs the rule engine on one candidate and prints the rule table
// (or JSON with the thresholds and their digest). Exit 0 whether executable or not; 3 with
// --fail-if-not-executable when it is not; 1 on input diagnostics; 2 on internal errors.
#include <cmath>
#include <cstdio>
#include <memory>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "cf/io/native_scene.hpp"
#include "cf/io/native_trajectory.hpp"
#include "cf/rules/engine.hpp"
#include "cf/rules/serialize.hpp"
#include "commands.hpp"

namespace cf::cli {

namespace {

struct CheckOptions {
  std::string scene;
  std::string trajectory;
  std::string thresholds;
  std::vector<std::string> rules;
  std::string target_lane;
  bool json = false;
  bool fail_if_not_executable = false;
};

void print_diagnostics(const std::vector<cf::Diagnostic>& ds) {
  for (const auto& d : ds) std::cerr << cf::format_diagnostic(d) << "\n";
}

std::string fixed(double v, int digits) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

void print_table(const cf::rules::CheckReport& rep, const std::string& scene_id) {
  std::vector<std::vector<std::string>> rows = {
      {"rule", "verdict", "measured", "threshold", "unit", "first violation [s]", "ids"}};
  for (const auto& r : rep.results) {
    std::string ids;
    for (const auto& id : r.ids) ids += (ids.empty() ? "" : ",") + id;
    std::string verdict = cf::rules::to_string(r.verdict);
    if (r.internal_error) verdict = "ERROR";
    rows.push_back({r.rule, verdict, r.verdict == cf::rules::Verdict::kNotApplicable ? "-" : fixed(r.measured, 3),
                    fixed(r.threshold, 3), r.unit,
                    r.first_violation_us ? fixed(cf::scene::us_to_seconds(*r.first_violation_us), 3) : "-", ids});
  }
  std::vector<std::size_t> w(rows[0].size(), 0);
  for (const auto& row : rows)
    for (std::size_t i = 0; i < row.size(); ++i) w[i] = std::max(w[i], row[i].size());
  std::cout << "scene " << scene_id << "\n";
  for (const auto& row : rows) {
    std::string line;
    for (std::size_t i = 0; i < row.size(); ++i) {
      line += row[i];
      if (i + 1 < row.size()) line += std::string(w[i] - row[i].size() + 2, ' ');
    }
    std::cout << line << "\n";
  }
  for (const auto& r : rep.results)
    if (r.internal_error) std::cout << r.rule << ": " << r.detail << "\n";
  std::cout << "executable: " << (rep.executable ? "yes" : "no") << "\n";
}

int run_check(const CheckOptions& o) {
  cf::rules::Thresholds thresholds;
  if (!o.thresholds.empty()) {
    auto t = cf::rules::load_thresholds_file(o.thresholds);
    if (!t) {
      print_diagnostics(t.diagnostics());
      return 1;
    }
    thresholds = t.value();
  }
  auto registry = cf::rules::builtin_rules(thresholds).select(o.rules);
  if (!registry) {
    print_diagnostics(registry.diagnostics());
    return 1;
  }
  auto scene = cf::io::read_scene_file(o.scene);
  if (!scene) {
    print_diagnostics(scene.diagnostics());
    return 1;
  }
  auto traj = cf::io::read_trajectory_file(o.trajectory, scene.value());
  if (!traj) {
    print_diagnostics(traj.diagnostics());
    return 1;
  }
  cf::rules::CandidateIntent intent;
  if (!o.target_lane.empty()) {
    if (scene->map.find_lane(o.target_lane) == nullptr) {
      cf::Diagnostic d;
      d.field = "--target-lane";
      d.message = "no lane '" + o.target_lane + "' in scene " + scene->id;
      print_diagnostics({d});
      return 1;
    }
    intent.target_lane_id = o.target_lane;
  }
  const auto geo = cf::rules::SceneContext::build(scene.value(), thresholds);
  const cf::rules::RuleEngine engine(std::move(registry).value(), thresholds);
  const auto rep = engine.check(geo, scene.value(), traj.value(), intent);
  if (o.json) {
    std::cout << "{\"format\":\"cfgen.check\",\"version\":1,\"scene\":" << cf::rules::json_string(scene->id)
              << ",\"executable\":" << (rep.executable ? "true" : "false")
              << ",\"thresholds\":" << cf::rules::thresholds_json(thresholds)
              << ",\"thresholds_digest\":" << cf::rules::json_string(cf::rules::thresholds_digest(thresholds))
              << ",\"results\":" << cf::rules::results_json(rep.results) << "}\n";
  } else {
    print_table(rep, scene->id);
  }
  return o.fail_if_not_executable && !rep.executable ? 3 : 0;
}

}  // namespace

void add_check_command(CLI::App& app, int& exit_code) {
  auto opts = std::make_shared<CheckOptions>();
  CLI::App* cmd = app.add_subcommand("check", "Check one candidate trajectory against the rules (Algorithm 1)");
  cmd->add_option("scene", opts->scene, "Native scene file (cfgen.scene)")->required();
  cmd->add_option("--trajectory", opts->trajectory, "Ego reference-point trajectory (cfgen.trajectory)")->required();
  cmd->add_option("--thresholds", opts->thresholds, "Thresholds JSON (schemas/thresholds.schema.json)");
  cmd->add_option("--rules", opts->rules, "Rule names or prefixes ending in '.' (default: all)");
  cmd->add_option("--target-lane", opts->target_lane, "Lane the candidate moves into (for lane changes)");
  cmd->add_flag("--json", opts->json, "Print JSON instead of a table");
  cmd->add_flag("--fail-if-not-executable", opts->fail_if_not_executable, "Exit 3 when the candidate is not executable");
  cmd->callback([opts, &exit_code]() {
    try {
      exit_code = run_check(*opts);
    } catch (const std::exception& e) {
      std::cerr << "cfgen check: internal error: " << e.what() << "\n";
      exit_code = 2;
    }
  });
}

}  // namespace cf::cli
