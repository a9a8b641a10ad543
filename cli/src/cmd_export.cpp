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
#include "inputs.hpp"

namespace cf::cli {
namespace {

struct ExportArgs {
  std::vector<std::string> inputs;
  std::string output;
  std::string format = "internvl";
  std::string name = "cfgen";
  std::optional<int> shard_index, num_shards;
  bool no_env = false;
  std::string image_root;
  std::optional<std::string> meta_root;
  bool preprocess = false;
  int frames = 4;
  std::int64_t frame_step_us = 500000;
  std::int64_t tolerance_us = 25000;
  int jpeg_quality = 95;
  double shard_size_mb = 512;
  bool no_embed = false;
  bool force = false;
  bool quiet = false;
};

void print_diagnostics(const std::vector<Diagnostic>& ds) {
  for (const auto& d : ds) std::cerr << format_diagnostic(d) << "\n";
}

int run_export(const ExportArgs& a) {
  const auto fmt = exporting::parse_format(a.format);
  if (!fmt) {
    std::cerr << "cfgen export: --format: expected internvl, webdataset, llava or jsonl, got '" << a.format << "'\n";
    return 1;
  }
  auto sel = exporting::resolve_shard_selection(a.shard_index, a.num_shards, exporting::process_env(), !a.no_env);
  if (!sel) {
    print_diagnostics(sel.diagnostics());
    return 1;
  }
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
  exporting::ExportOptions opt;
  opt.format = *fmt;
  opt.out_dir = a.output;
  opt.name = a.name;
  opt.shards = *sel;
  opt.images.image_root = a.image_root;
  opt.images.preprocess = a.preprocess;
  opt.images.frames = a.frames;
  opt.images.frame_step_us = a.frame_step_us;
  opt.images.tolerance_us = a.tolerance_us;
  opt.images.jpeg_quality = a.jpeg_quality;
  if (a.meta_root) {
    opt.images.meta_root = *a.meta_root;
    opt.images.meta_root_set = true;
  }
  if (!(a.shard_size_mb >= 1.0 && a.shard_size_mb < 1e7)) {
    std::cerr << "cfgen export: --shard-size-mb must be in [1, 1e7)\n";
    return 1;
  }
  opt.wds_shard_bytes = static_cast<std::uint64_t>(a.shard_size_mb * 1024.0 * 1024.0);
  opt.wds_embed_images = !a.no_embed;
  opt.tool_version = std::string("cfgen ") + CF_VERSION;
  opt.inputs = *fps;
  opt.resume = !a.force;

  auto ex = exporting::Exporter::create(opt);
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
  if (!a.quiet) {
    const std::string who = sel->index ? "shard " + std::to_string(*sel->index) + " of " + std::to_string(sel->num_shards) +
                                             " (from " + sel->index_source + ")"
                                       : "all " + std::to_string(sel->num_shards) + " shard(s)";
    std::cerr << "export " << a.format << ", " << who << ": " << sum->lines_read << " tuple line(s) read\n";
    for (const auto& s : sum->shards)
      std::cerr << "  shard " << exporting::shard_number(s.index) << ": " << s.tuples << " tuples, " << s.scenes
                << " scenes, " << s.executable << " executable, " << s.images << " images, " << s.bytes << " bytes"
                << (s.reused ? " (reused: manifest verified)" : "") << "\n";
    std::cerr << "wrote " << a.output << " (run `cfgen shards merge " << a.output << "` once every shard is done)\n";
  }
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
  sub->add_option("--format", args->format, "internvl | webdataset | llava | jsonl (default internvl)");
  sub->add_option("--name", args->name, "Dataset name, the prefix of every file (default cfgen)");
  sub->add_option("--shard-index", args->shard_index,
                  "Write only this shard (default: SLURM_ARRAY_TASK_ID, JOB_COMPLETION_INDEX, OMPI_COMM_WORLD_RANK or "
                  "PMI_RANK; none: write every shard)");
  sub->add_option("--num-shards", args->num_shards,
                  "Number of shards (default: SLURM_ARRAY_TASK_COUNT, OMPI_COMM_WORLD_SIZE, PMI_SIZE, else 1); pass it "
                  "explicitly with Slurm so resubmitted subsets agree");
  sub->add_flag("--no-env", args->no_env, "Ignore the Slurm/Kubernetes/MPI environment");
  sub->add_option("--image-root", args->image_root,
                  "Directory the sensor paths resolve against (checks frames exist, reads sizes, embeds them in tars)");
  sub->add_option("--meta-root", args->meta_root, "InternVL meta 'root' (default: --image-root, or '' for tiles)");
  sub->add_flag("--preprocess", args->preprocess,
                "InternVL: write the paper's tiles (1024x512 -> two 512x512 -> 448x448 JPEG) beside the JSONL");
  sub->add_option("--frames", args->frames, "Front-camera frames per tuple (paper: 4)");
  sub->add_option("--frame-step-us", args->frame_step_us, "Frame spacing in microseconds (paper: 500000 = 2 Hz)");
  sub->add_option("--frame-tolerance-us", args->tolerance_us, "Largest sensor time offset accepted (default 25000)");
  sub->add_option("--jpeg-quality", args->jpeg_quality, "Tile JPEG quality (default 95)");
  sub->add_option("--shard-size-mb", args->shard_size_mb, "WebDataset tar part size target in MiB (default 512)");
  sub->add_flag("--no-embed-images", args->no_embed, "WebDataset: reference frames by path instead of embedding them");
  sub->add_flag("--force", args->force, "Rewrite every selected shard even when its manifest verifies");
  sub->add_flag("-q,--quiet", args->quiet, "No summary on stderr");
  sub->callback([args, &exit_code] { exit_code = run_export(*args); });
}

}  // namespace cf::cli
