// cfgen audit: re-derive every tuple's label from its recorded measurements and (with --scenes) by re-running
// the rules in its scene; threshold-sensitivity sweeps (Table 14 layout); with --quality, the label-quality
// report instead (experts flagged, unsafe fallbacks, holds rejected by traffic.blocked_lane; docs/label-quality.md).
// Exit codes: 0 ok, 1 input diagnostics, 2 internal error, 3 more disagreements than --max-disagree.
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "cf/core/audit.hpp"
#include "cf/core/label_quality.hpp"
#include "cf/rules/registry.hpp"
#include "cf/rules/serialize.hpp"
#include "commands.hpp"
#include "tuple_inputs.hpp"

namespace cf::cli {
namespace {

struct AuditArgs {
  std::vector<std::string> inputs;
  std::string scenes;
  std::string thresholds;
  bool json = false;
  std::int64_t max_disagree = 0;
  std::string render_dir;
  std::vector<std::string> sweeps;
  std::size_t max_listed = 50;
  bool quality = false;
};

/// `--quality`: the label-quality report over recorded labels (no thresholds, digest or version needed).
/// Any refused line means no report (a rate over part of the input would read as the whole input's).
int run_quality(const AuditArgs& a) {
  core::TupleFile tf;
  if (!load_tuple_files(a.inputs, {}, tf)) return 1;
  if (tf.lines_invalid > 0) {
    std::cerr << "cfgen audit: " << tf.lines_invalid
              << " tuple line(s) refused (see the diagnostics above); no quality report\n";
    return 1;
  }
  core::LabelQuality q;
  for (const auto& t : tf.tuples) q.add(t, t.file);
  std::cout << (a.json ? q.to_json(a.max_listed) + "\n" : q.to_text(a.max_listed));
  return 0;
}

int run_audit(const AuditArgs& a) {
  const std::optional<rules::Thresholds> loaded = load_thresholds_option(a.thresholds);
  if (!loaded) return 1;
  const rules::Thresholds& th = *loaded;
  std::vector<core::SweepSpec> sweeps;
  for (const auto& s : a.sweeps) {
    auto sp = core::parse_sweep(s);
    if (!sp) {
      for (const auto& d : sp.diagnostics()) std::cerr << "cfgen audit: " << d.field << ": " << d.message << "\n";
      return 1;
    }
    sweeps.push_back(*sp);
  }
  if (!a.render_dir.empty() && a.scenes.empty()) {
    std::cerr << "cfgen audit: --render needs --scenes (the disagreeing tuples are drawn in their scenes)\n";
    return 1;
  }

  core::TupleReadOptions ro;
  ro.expected_digest = rules::thresholds_digest(th);
  ro.expected_tool_version = std::string("cfgen ") + CF_VERSION;
  core::TupleFile tf;
  if (!load_tuple_files(a.inputs, ro, tf)) return 1;

  core::AuditReport report;
  report.lines_read = tf.lines_read;
  report.lines_invalid = tf.lines_invalid;
  report.scenes_given = !a.scenes.empty();

  SceneIndex scenes;
  if (!a.scenes.empty()) {
    std::set<std::string> wanted;
    for (const auto& t : tf.tuples) wanted.insert(t.scene_id);
    if (!load_scene_dir(a.scenes, wanted, scenes)) return 1;
  }
  const rules::RuleEngine engine(rules::builtin_rules(th), th);
  // Tuples of one scene are contiguous in generator output; the scene context is rebuilt on a change.
  std::string ctx_scene;
  std::optional<rules::SceneContext> ctx;
  std::map<std::string, const core::TupleRecord*> by_id;
  for (const auto& t : tf.tuples) {
    core::TupleAudit audit = core::audit_measurements(t, th);
    if (!a.scenes.empty()) {
      auto it = scenes.scenes.find(t.scene_id);
      if (it == scenes.scenes.end()) {
        ++report.scene_missing;
      } else {
        if (ctx_scene != t.scene_id || !ctx) {
          ctx.reset();
          ctx.emplace(rules::SceneContext::build(it->second, th));
          ctx_scene = t.scene_id;
        }
        core::audit_in_scene(audit, t, it->second, *ctx, engine);
      }
    }
    by_id[t.tuple_id] = &t;
    report.add(std::move(audit));
  }

  if (!a.render_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(a.render_dir, ec);
    if (ec) {
      std::cerr << a.render_dir << ": error: cannot create directory: " << ec.message() << "\n";
      return 1;
    }
    std::set<std::string> used;  // tuple ids that differ only in unsafe characters get a ~N suffix
    for (const auto& d : report.disagreeing) {
      auto it = scenes.scenes.find(d.scene_id);
      if (it == scenes.scenes.end()) continue;
      const core::TupleRecord* t = by_id.at(d.tuple_id);
      render::RenderOptions opt;
      opt.title = d.tuple_id + " (disagreement)";
      std::string name = safe_file_name(d.tuple_id);
      for (int k = 2; used.count(name); ++k) name = safe_file_name(d.tuple_id) + "~" + std::to_string(k);
      used.insert(name);
      if (!write_png_checked((std::filesystem::path(a.render_dir) / (name + ".png")).string(),
                             render::render_scene(it->second, tuple_overlays({t}), opt)))
        return 1;
    }
  }

  std::vector<core::SweepResult> sweep_results;
  for (const auto& s : sweeps) {
    auto r = core::run_sweep(tf.tuples, s, th);
    if (!r) {
      for (const auto& d : r.diagnostics()) std::cerr << "cfgen audit: " << d.field << ": " << d.message << "\n";
      return 1;
    }
    sweep_results.push_back(*r);
  }

  if (a.json) {
    std::cout << "{\"audit\":" << core::audit_report_json(report)
              << ",\"sweeps\":" << core::sweep_json(sweep_results) << "}\n";
  } else {
    std::cout << core::audit_report_text(report, a.max_listed);
    if (!sweep_results.empty()) std::cout << "threshold sensitivity (recorded measurements only):\n"
                                          << core::sweep_table_text(sweep_results);
  }
  if (report.disagreeing_tuples > a.max_disagree) {
    std::cerr << "cfgen audit: " << report.disagreeing_tuples << " disagreeing tuple(s) exceed --max-disagree "
              << a.max_disagree << "\n";
    return 3;
  }
  if (tf.lines_invalid > 0) {
    std::cerr << "cfgen audit: " << tf.lines_invalid << " tuple line(s) refused with diagnostics (not audited)\n";
    return 1;
  }
  return 0;
}

}  // namespace

void add_audit_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<AuditArgs>();
  CLI::App* sub = app.add_subcommand(
      "audit",
      "Re-derive every tuple's executability label from its recorded rule measurements and, with --scenes, by "
      "re-running the rules in its scene; report disagreements (exit 3 above --max-disagree) and threshold "
      "sensitivity (--sweep). With --quality: the label-quality report instead (docs/label-quality.md).");
  sub->add_option("tuples", args->inputs, "Tuple files (.jsonl) or directories")->required();
  sub->add_option("--scenes", args->scenes, "Directory of native scenes (matched by scene id) to re-run the checks in");
  sub->add_option("--thresholds", args->thresholds,
                  "Thresholds JSON the tuples were made with (default: paper values); tuples with another digest are refused");
  sub->add_flag("--json", args->json, "Print the report as JSON");
  sub->add_option("--max-disagree", args->max_disagree, "Disagreeing tuples tolerated before exit code 3 (default 0)");
  sub->add_option("--render", args->render_dir, "Draw every disagreeing tuple into this directory (needs --scenes)");
  sub->add_option("--sweep", args->sweeps,
                  "NAME=LO:HI:STEP or NAME=V1,V2: label flips per value of one decision threshold (repeatable), e.g. "
                  "clearance.min_clearance_m=0.3:0.7:0.1");
  sub->add_option("--max-listed", args->max_listed,
                  "Disagreeing tuples listed in the text report; with --quality, worst scenes listed in the text and "
                  "JSON (0 = all; default 50)");
  sub->add_flag("--quality", args->quality,
                "Label-quality report instead of the audit: expert tuples with a failing rule, non-executable tuples "
                "whose fallback is unsafe (per rule and per file), stationary holds rejected by traffic.blocked_lane, "
                "the worst scenes (--max-listed of them); recorded labels only (docs/label-quality.md)");
  sub->callback([args, sub, &exit_code] {
    if (args->quality) {
      for (const char* o : {"--scenes", "--thresholds", "--max-disagree", "--render", "--sweep"}) {
        if (sub->count(o) == 0) continue;
        std::cerr << "cfgen audit: --quality reads the recorded labels only; it does not take " << o << "\n";
        exit_code = 1;
        return;
      }
      exit_code = run_quality(*args);
      return;
    }
    exit_code = run_audit(*args);
  });
}

}  // namespace cf::cli
