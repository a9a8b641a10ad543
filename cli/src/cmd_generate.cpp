// cfgen generate: scenes -> canonical tuple JSONL (Algorithm 1), streamed, parallel, deterministic.
#include <atomic>
#include <iostream>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "cf/base/atomic_file.hpp"
#include "cf/base/ordered_parallel.hpp"
#include "cf/core/generate.hpp"
#include "cf/core/instruction_library.hpp"
#include "cf/io/native_scene.hpp"
#include "cf/rules/serialize.hpp"
#include "commands.hpp"
#include "inputs.hpp"
#include "progress.hpp"

namespace cf::cli {
namespace {

struct GenerateArgs {
  std::vector<std::string> inputs;
  std::string output;
  unsigned jobs = 0;
  std::string thresholds;
  std::vector<std::string> classes;
  bool no_reference = false;
  bool skip_invalid = false;
  bool quiet = false;
  bool json = false;
  std::string summary_json;
};

/// What a worker hands back for one input: the scene's tuples, or why the scene was skipped.
struct WorkOut {
  std::string file;
  std::optional<core::SceneTuples> tuples;
  std::vector<Diagnostic> diagnostics;
  std::string skip_reason;
};

std::string summary_text(const core::GenerateSummary& s, const std::string& output) {
  std::ostringstream os;
  os << "scenes: " << s.scenes_read << " read, " << s.scenes_skipped << " skipped\n";
  for (const auto& [reason, n] : s.skipped_by_reason) os << "  skipped (" << reason << "): " << n << "\n";
  os << "tuples: " << s.tuples << " (" << s.reference_tuples << " reference, " << (s.tuples - s.reference_tuples)
     << " counterfactual), executable " << s.executable << " ("
     << rules::format_number(std::round(1000.0 * s.executable_ratio()) / 10.0) << "%)\n";
  if (s.fallback_failed_scenes)
    os << "warning: the fallback failed its own checks in " << s.fallback_failed_scenes << " scene(s)\n";
  os << "per class (tuples / executable):\n";
  for (const auto& cls : core::instruction_library()) {
    auto it = s.per_class.find(std::string(cls.id));
    if (it == s.per_class.end()) continue;
    auto ex = s.per_class_exec.find(std::string(cls.id));
    os << "  " << cls.number << ". " << cls.text << ": " << it->second << " / "
       << (ex == s.per_class_exec.end() ? 0 : ex->second) << "\n";
  }
  if (!s.rule_failures.empty()) {
    os << "rule failures (counterfactual candidates):\n";
    for (const auto& [rule, n] : s.rule_failures) os << "  " << rule << ": " << n << "\n";
  }
  if (!output.empty()) os << "wrote " << output << "\n";
  return os.str();
}

int run_generate(const GenerateArgs& a) {
  // Options.
  core::GeneratorOptions opt;
  opt.tool_version = std::string("cfgen ") + CF_VERSION;
  opt.include_reference = !a.no_reference;
  if (!a.thresholds.empty()) {
    auto t = rules::load_thresholds_file(a.thresholds);
    if (!t) {
      for (const auto& d : t.diagnostics()) std::cerr << format_diagnostic(d) << "\n";
      return 1;
    }
    opt.thresholds = *t;
  }
  for (const auto& c : a.classes) {
    const core::InstructionClass* cls = core::find_class(c);
    if (!cls) {
      int n = 0;
      try {
        n = std::stoi(c);
      } catch (...) {
      }
      cls = n ? core::find_class(n) : nullptr;
    }
    if (!cls) {
      std::cerr << "cfgen generate: --classes: unknown class '" << c << "' (see `cfgen library`)\n";
      return 1;
    }
    opt.classes.insert(std::string(cls->id));
  }
  const ExpandedInputs in = expand_inputs(a.inputs, {".json"});
  for (const auto& m : in.missing) std::cerr << m << ": error: no such file or directory\n";
  if (!in.missing.empty()) return 1;
  if (in.files.empty()) {
    std::cerr << "cfgen generate: no scene files (*.json) in the inputs\n";
    return 1;
  }

  const core::Generator gen(opt);
  const unsigned jobs = a.jobs ? a.jobs : std::max(1u, std::thread::hardware_concurrency());
  AtomicFile out(a.output);
  core::GenerateSummary summary;
  Progress progress("generate", static_cast<std::int64_t>(in.files.size()), !a.quiet);
  std::size_t next_index = 0;
  std::int64_t done = 0;
  bool input_errors = false;

  ordered_parallel<std::string, WorkOut>(
      [&]() -> std::optional<std::string> {
        if (next_index >= in.files.size()) return std::nullopt;
        return in.files[next_index++];
      },
      [&](std::string& file) {
        WorkOut w;
        w.file = file;
        auto sc = io::read_scene_file(file);
        if (!sc) {
          w.diagnostics = sc.diagnostics();
          w.skip_reason = "invalid scene file";
          return w;
        }
        w.tuples = gen.run(*sc);
        return w;
      },
      [&](WorkOut& w) {
        ++done;
        if (!w.tuples) {
          for (const auto& d : w.diagnostics) std::cerr << format_diagnostic(d) << "\n";
          ++summary.scenes_skipped;
          ++summary.skipped_by_reason[w.skip_reason];
          input_errors = true;
        } else {
          summary.add(*w.tuples);
          for (const auto& t : w.tuples->tuples) {
            out.write(t.json);
            out.write("\n");
          }
        }
        progress.update(done, std::to_string(summary.tuples) + " tuples");
      },
      jobs);
  progress.finish();

  if (input_errors && !a.skip_invalid) {
    out.abort();
    std::cerr << "cfgen generate: " << summary.scenes_skipped
              << " invalid scene file(s); nothing written (use --skip-invalid to skip and count them)\n";
    return 1;
  }
  out.commit();
  if (!a.summary_json.empty()) write_file_atomic(a.summary_json, summary.to_json() + "\n");
  if (a.json)
    std::cout << summary.to_json() << "\n";
  else if (!a.quiet)
    std::cerr << summary_text(summary, a.output);
  return 0;
}

}  // namespace

void add_generate_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<GenerateArgs>();
  CLI::App* sub = app.add_subcommand(
      "generate",
      "Generate counterfactual, executability-labelled instruction-action tuples (MALT-Drive Algorithm 1) from "
      "scenes, one canonical tuple per JSONL line (schemas/tuple.schema.json).");
  sub->add_option("scenes", args->inputs, "Scene files (cfgen.scene JSON) or directories (searched recursively)")
      ->required();
  sub->add_option("-o,--output", args->output, "Output tuples file (.jsonl), written atomically")->required();
  sub->add_option("-j,--jobs", args->jobs, "Worker threads (default: all cores); output is identical for any value");
  sub->add_option("--thresholds", args->thresholds, "Thresholds JSON (schemas/thresholds.schema.json); default: paper values");
  sub->add_option("--classes", args->classes, "Only these counterfactual classes (ids or numbers 1-30, see `cfgen library`)")
      ->delimiter(',');
  sub->add_flag("--no-reference", args->no_reference, "Do not emit the expert (reference) tuple");
  sub->add_flag("--skip-invalid", args->skip_invalid,
                "Skip invalid scene files (reported and counted) instead of failing without output");
  sub->add_option("--summary-json", args->summary_json, "Also write the summary as JSON to this file");
  sub->add_flag("--json", args->json, "Print the summary as JSON on stdout");
  sub->add_flag("-q,--quiet", args->quiet, "No progress bar and no summary text");
  sub->callback([args, &exit_code] { exit_code = run_generate(*args); });
}

}  // namespace cf::cli
