// cfgen eval: IAC-F1 (MALT-Drive eq. 24-25), Table 12 executability-threshold analysis, Section 4.4
// controlled-space coverage and, with --scenes, rule violations of executed predictions.
// Exit codes: 0 ok, 1 input diagnostics (no report: a score over part of the input would look like the whole
// input's; --skip-invalid scores the valid lines and exits 0), 2 internal error.
#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "cf/core/eval.hpp"
#include "cf/rules/registry.hpp"
#include "cf/rules/serialize.hpp"
#include "commands.hpp"
#include "tuple_inputs.hpp"

namespace cf::cli {
namespace {

struct EvalArgs {
  std::string predictions;
  std::vector<std::string> references;
  double gamma = 0.5, delta_y = 0.6, delta_u = 0.5, v_stop = 0.3;
  std::vector<double> gamma_sweep = {0.3, 0.4, 0.5, 0.6, 0.7};
  std::string lateral = "route";
  bool json = false;
  std::string scenes;
  std::string thresholds;
  bool skip_invalid = false;
  bool track = false;
};

int run_eval(const EvalArgs& a) {
  core::EvalOptions opt;
  opt.labels.executability_threshold = a.gamma;
  opt.labels.lateral_change_threshold_m = a.delta_y;
  opt.labels.speed_change_threshold_mps = a.delta_u;
  opt.labels.stop_speed_threshold_mps = a.v_stop;
  opt.gamma_sweep = a.gamma_sweep;
  opt.lateral_from_route = a.lateral == "route";
  std::optional<rules::Thresholds> loaded = load_thresholds_option(a.thresholds);
  if (!loaded) return 1;
  if (a.track) loaded->tracking.blocking = 1;  // under --track an untrackable motion is infeasible
  const rules::Thresholds& th = *loaded;
  if (a.track && a.scenes.empty()) {
    std::cerr << "--track: error: needs --scenes (the executed predictions are tracked in their scenes)\n";
    return 1;
  }

  std::string text;
  if (!read_text_file(a.predictions, text)) {
    std::cerr << a.predictions << ": error: cannot read file\n";
    return 1;
  }
  core::PredictionFile pf = core::read_predictions_jsonl(text, a.predictions);
  for (const auto& d : pf.diagnostics) std::cerr << format_diagnostic(d) << "\n";

  core::TupleReadOptions ro;  // labels are taken as recorded: no digest check; same tool version required
  ro.expected_tool_version = std::string("cfgen ") + CF_VERSION;
  core::TupleFile tf;
  if (!load_tuple_files(a.references, ro, tf)) return 1;

  std::vector<Diagnostic> diags;
  std::vector<core::EvalPair> pairs;
  core::EvalReport rep = core::evaluate(tf.tuples, pf.predictions, opt, diags, &pairs);
  for (const auto& d : diags) std::cerr << format_diagnostic(d) << "\n";
  const std::int64_t refused = pf.lines_invalid + tf.lines_invalid + static_cast<std::int64_t>(diags.size());
  if (refused > 0 && !a.skip_invalid) {
    std::cerr << "cfgen eval: " << refused
              << " input line(s) refused (see the diagnostics above); no report (fix the inputs, or pass "
                 "--skip-invalid to score the valid lines only)\n";
    return 1;
  }

  if (!a.scenes.empty()) {
    std::set<std::string> wanted;
    for (const auto& p : pairs)
      if (core::would_execute(p, a.gamma)) wanted.insert(p.reference->scene_id);
    SceneIndex scenes;
    if (!load_scene_dir(a.scenes, wanted, scenes)) return 1;
    const rules::RuleEngine engine(rules::builtin_rules(th), th);
    core::ExecutedCheck ex;
    // Group executed predictions by scene so that each scene context is built once.
    std::map<std::string, std::vector<const core::EvalPair*>> by_scene;
    for (const auto& p : pairs) {
      if (!core::would_execute(p, a.gamma)) continue;
      ++ex.executed;
      by_scene[p.reference->scene_id].push_back(&p);
    }
    for (const auto& [id, ps] : by_scene) {
      auto it = scenes.scenes.find(id);
      if (it == scenes.scenes.end()) {
        ex.no_scene += static_cast<std::int64_t>(ps.size());
        continue;
      }
      const rules::SceneContext geo = rules::SceneContext::build(it->second, th);
      for (const auto* p : ps) {
        const scene::Trajectory traj = core::prediction_trajectory(*p->prediction, it->second);
        if (!a.track) {
          core::add_executed_check(ex, engine.check(geo, it->second, traj, {}));
          continue;
        }
        auto tc = engine.check_tracked(geo, it->second, traj, {});
        if (!tc) {  // readers refuse non-finite actions, so this is a bug, not input
          std::cerr << "cfgen eval: internal error: " << p->prediction->file << ":" << p->prediction->line
                    << ": cannot track the prediction: " << tc.diagnostics().front().message << "\n";
          return 2;
        }
        core::add_executed_check(ex, tc.value());
      }
    }
    rep.executed = ex;
  }

  if (a.json)
    std::cout << core::eval_report_json(rep) << "\n";
  else
    std::cout << core::eval_report_text(rep);
  if (refused > 0)
    std::cerr << "cfgen eval: " << refused << " input line(s) refused and not scored (--skip-invalid)\n";
  return 0;
}

}  // namespace

void add_eval_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* sub = app.add_subcommand(
      "eval",
      "Score predictions against reference tuples: IAC-F1 (MALT-Drive eq. 24-25), unsafe acceptance and the gamma "
      "sweep (Table 12), controlled-space coverage (Sec. 4.4); with --scenes, rule violations of executed predictions.");
  sub->add_option("predictions", args->predictions, "Predictions (.jsonl, schemas/predictions.schema.json)")->required();
  sub->add_option("--reference", args->references, "Reference tuple files (.jsonl) or directories")->required();
  sub->add_option("--gamma", args->gamma, "Executability threshold gamma (default 0.5)")->check(CLI::Range(0.0, 1.0));
  sub->add_option("--delta-y", args->delta_y, "Lateral-change threshold delta_y, m (default 0.6)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--delta-u", args->delta_u, "Speed-change threshold delta_u, m/s (default 0.5)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--v-stop", args->v_stop, "Stop-speed threshold v_stop, m/s (default 0.3)")->check(CLI::NonNegativeNumber);
  sub->add_option("--gamma-sweep", args->gamma_sweep, "Gamma values of the Table 12 sweep (default 0.3,0.4,0.5,0.6,0.7)")
      ->delimiter(',')
      ->check(CLI::Range(0.0, 1.0));
  sub->add_option("--lateral", args->lateral,
                  "How dy_T is measured: route (offset from the reference tuple's route prior, default) or ego (ego-frame y)")
      ->check(CLI::IsMember({"route", "ego"}));
  sub->add_flag("--json", args->json, "Print the report as JSON");
  sub->add_option("--scenes", args->scenes, "Directory of native scenes: rule-check every executed prediction");
  sub->add_option("--thresholds", args->thresholds, "Rule thresholds for --scenes (default: paper values)");
  sub->add_flag("--track", args->track,
                "With --scenes: check each executed prediction as tracked by the embedded tracker (kinematic bicycle, "
                "LQR/PI) and report the tracking error (docs/planner.md)");
  sub->add_flag("--skip-invalid", args->skip_invalid,
                "Score the valid lines when some are refused (diagnostics are still printed; exit 0); default: "
                "no report and exit 1");
  sub->callback([args, &exit_code] { exit_code = run_eval(*args); });
}

}  // namespace cf::cli
