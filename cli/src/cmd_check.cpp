// `cfgen check SCENE --trajectory TRAJ.json`: runs the rule engine on one candidate and prints the rule table
// (or JSON with the thresholds and their digest). Exit 0 whether executable or not; 3 with
// --fail-if-not-executable when it is not; 1 on input diagnostics; 2 on internal errors.
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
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
  bool track = false;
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

/// `"tracking":{...}` of --track --json: the errors, per sample, and the tracked motion on the sample grid (a
/// cfgen.trajectory document, world frame).
std::string tracking_json(const cf::rules::TrackedCheck& tc) {
  using cf::rules::format_number;
  const auto& t = tc.tracking;
  std::string s = "{\"max_lateral_error_m\":" + format_number(t.max_lateral_error_m) +
                  ",\"max_longitudinal_error_m\":" + format_number(t.max_longitudinal_error_m) +
                  ",\"max_heading_error_rad\":" + format_number(t.max_heading_error_rad) + ",\"samples\":[";
  for (std::size_t i = 0; i < t.errors.size(); ++i) {
    const auto& e = t.errors[i];
    s += (i ? ",{" : "{") + std::string("\"t_us\":") + std::to_string(e.t_us) + ",\"lateral_m\":" +
         format_number(e.lateral_m) + ",\"longitudinal_m\":" + format_number(e.longitudinal_m) +
         ",\"heading_rad\":" + format_number(e.heading_rad) + "}";
  }
  std::string tracked = cf::io::write_trajectory_json(tc.tracked);
  while (!tracked.empty() && (tracked.back() == '\n' || tracked.back() == ' ')) tracked.pop_back();
  return s + "],\"tracked\":" + tracked + "}";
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
  if (o.track) thresholds.tracking.blocking = 1;  // under --track an untrackable motion is infeasible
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
  if (traj->size() < 2) {  // one pose cannot be rolled out: no motion to check (the engine would hold it still)
    cf::Diagnostic d;
    d.file = o.trajectory;
    d.field = "/t_us";
    d.message = "cfgen check needs a trajectory of at least two samples (t0 and one after it), got " +
                std::to_string(traj->size());
    print_diagnostics({d});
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
  std::optional<cf::rules::TrackedCheck> tracked;
  if (o.track) {
    auto tc = engine.check_tracked(geo, scene.value(), traj.value(), intent);
    if (!tc) {
      auto ds = tc.diagnostics();
      for (auto& d : ds) d.file = o.trajectory;
      print_diagnostics(ds);
      return 1;
    }
    tracked = std::move(tc).value();
  }
  const auto rep = tracked ? tracked->report : engine.check(geo, scene.value(), traj.value(), intent);
  if (o.json) {
    std::cout << "{\"format\":\"cfgen.check\",\"version\":1,\"scene\":" << cf::rules::json_string(scene->id)
              << ",\"executable\":" << (rep.executable ? "true" : "false")
              << ",\"thresholds\":" << cf::rules::thresholds_json(thresholds)
              << ",\"thresholds_digest\":" << cf::rules::json_string(cf::rules::thresholds_digest(thresholds))
              << ",\"results\":" << cf::rules::results_json(rep.results);
    if (tracked) std::cout << ",\"tracking\":" << tracking_json(*tracked);
    std::cout << "}\n";
  } else {
    print_table(rep, scene->id);
    if (tracked)
      std::cout << "tracked (kinematic bicycle, LQR/PI, " << fixed(cf::scene::us_to_seconds(thresholds.tracking.step_us), 1)
                << " s): max lateral error " << fixed(tracked->tracking.max_lateral_error_m, 3)
                << " m, max longitudinal error " << fixed(tracked->tracking.max_longitudinal_error_m, 3)
                << " m; the rules above checked the tracked motion\n";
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
  cmd->add_flag("--track", opts->track,
                "Track the trajectory with the embedded tracker (kinematic bicycle, LQR/PI) and check the tracked "
                "motion; report the tracking error (docs/planner.md)");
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
