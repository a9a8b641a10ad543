// cfgen export: canonical tuple JSONL -> learner shards (InternVL, WebDataset, LLaVA, JSONL); one shard per
// worker (--shard-index/--num-shards or SLURM_ARRAY_TASK_ID, JOB_COMPLETION_INDEX, ...) or all shards.
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cf/export/exporter.hpp"
#include "cf/export/shard.hpp"
#include "commands.hpp"
#include "export_inputs.hpp"
#include "inputs.hpp"

namespace cf::cli {
namespace {

struct ExportArgs {
  std::vector<std::string> inputs;
  std::string output;
  ExportCliArgs ex;
  bool quiet = false;
};

void print_diagnostics(const std::vector<Diagnostic>& ds) {
  for (const auto& d : ds) std::cerr << format_diagnostic(d) << "\n";
}

int run_export(const ExportArgs& a) {
  auto opt = make_export_options(a.ex, "cfgen export", a.output, {});
  if (!opt) return 1;
  const ExpandedInputs in = expand_inputs(a.inputs, {".jsonl"});
  for (const auto& m : in.missing) std::cerr << m << ": error: no such file or directory\n";
  if (!in.missing.empty()) return 1;
  if (in.files.empty()) {
    std::cerr << "cfgen export: no tuple files (*.jsonl) in the inputs\n";
    return 1;
  }
  auto fps = exporting::fingerprint_inputs(in.files);
  if (!fps) {
    print_diagnostics(fps.diagnostics());
    return 1;
  }
  opt->inputs = *fps;
  auto ex = exporting::Exporter::create(*opt);
  if (!ex) {
    print_diagnostics(ex.diagnostics());
    return 1;
  }
  exporting::Exporter& exporter = **ex;
  if (!exporter.pending_shards().empty()) {
    for (const auto& f : in.files) {
      std::ifstream is(f, std::ios::binary);
      if (!is) {
        std::cerr << f << ": error: cannot read file\n";
        return 1;
      }
      std::string line;
      int n = 0;
      while (std::getline(is, line)) exporter.add(line, f, ++n);
    }
  }
  auto sum = exporter.finish();
  print_diagnostics(sum.diagnostics());
  if (!sum) {
    std::cerr << "cfgen export: nothing written (" << sum.diagnostics().size() << " problem(s))\n";
    return 1;
  }
  if (!a.quiet) print_export_summary(*opt, *sum, a.ex.format, a.output);
  return 0;
}

}  // namespace

void add_export_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* sub = app.add_subcommand(
      "export",
      "Export canonical tuples (schemas/tuple.schema.json) as learner shards: InternVL meta + JSONL, WebDataset "
      "ustar, LLaVA JSON or filtered JSONL (docs/export.md). Resumable: shards whose manifest verifies are kept.");
  sub->add_option("tuples", args->inputs, "Tuple files (.jsonl) or directories (searched recursively)")->required();
  sub->add_option("-o,--output", args->output, "Output directory")->required();
  add_export_options(sub, args->ex, "internvl | webdataset | llava | jsonl (default internvl)");
  sub->add_flag("-q,--quiet", args->quiet, "No summary on stderr");
  sub->callback([args, &exit_code] { exit_code = run_export(*args); });
}

}  // namespace cf::cli
