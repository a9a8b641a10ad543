#pragma once
// Export options shared by `cfgen export` and `cfgen generate --format`: the learner format, shard
// selection (flags or the Slurm/Kubernetes/MPI environment) and image handling.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "cf/export/exporter.hpp"
#include "cf/export/shard.hpp"

namespace cf::cli {

struct ExportCliArgs {
  std::string format;  ///< empty: not given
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
};

/// `format_help` differs: export defaults to internvl, generate writes JSONL unless --format is given.
inline void add_export_options(CLI::App* sub, ExportCliArgs& a, const std::string& format_help) {
  sub->add_option("--format", a.format, format_help);
  sub->add_option("--name", a.name, "Dataset name, the prefix of every file (default cfgen)");
  sub->add_option("--shard-index", a.shard_index,
                  "Write only this shard (default: SLURM_ARRAY_TASK_ID, JOB_COMPLETION_INDEX, OMPI_COMM_WORLD_RANK or "
                  "PMI_RANK; none: write every shard)");
  sub->add_option("--num-shards", a.num_shards,
                  "Number of shards (default: SLURM_ARRAY_TASK_COUNT, OMPI_COMM_WORLD_SIZE, PMI_SIZE, else 1); pass it "
                  "explicitly with Slurm so resubmitted subsets agree");
  sub->add_flag("--no-env", a.no_env, "Ignore the Slurm/Kubernetes/MPI environment");
  sub->add_option("--image-root", a.image_root,
                  "Directory the sensor paths resolve against (checks frames exist, reads sizes, embeds them in tars)");
  sub->add_option("--meta-root", a.meta_root, "InternVL meta 'root' (default: --image-root, or '' for tiles)");
  sub->add_flag("--preprocess", a.preprocess,
                "InternVL: write the paper's tiles (1024x512 -> two 512x512 -> 448x448 JPEG) beside the JSONL");
  sub->add_option("--frames", a.frames, "Front-camera frames per tuple (paper: 4)");
  sub->add_option("--frame-step-us", a.frame_step_us, "Frame spacing in microseconds (paper: 500000 = 2 Hz)");
  sub->add_option("--frame-tolerance-us", a.tolerance_us, "Largest sensor time offset accepted (default 25000)");
  sub->add_option("--jpeg-quality", a.jpeg_quality, "Tile JPEG quality (default 95)");
  sub->add_option("--shard-size-mb", a.shard_size_mb, "WebDataset tar part size target in MiB (default 512)");
  sub->add_flag("--no-embed-images", a.no_embed, "WebDataset: reference frames by path instead of embedding them");
  sub->add_flag("--force", a.force, "Rewrite every selected shard even when its manifest verifies");
}

/// Builds the exporter options (format, shard selection, images); prints what is wrong and returns nullopt
/// on a bad option. `inputs` are the fingerprints of what the tuples come from.
inline std::optional<exporting::ExportOptions> make_export_options(const ExportCliArgs& a, const std::string& command,
                                                                   const std::string& out_dir,
                                                                   std::vector<exporting::InputFingerprint> inputs) {
  const std::string format = a.format.empty() ? "internvl" : a.format;
  const auto fmt = exporting::parse_format(format);
  if (!fmt) {
    std::cerr << command << ": --format: expected internvl, webdataset, llava or jsonl, got '" << format << "'\n";
    return std::nullopt;
  }
  auto sel = exporting::resolve_shard_selection(a.shard_index, a.num_shards, exporting::process_env(), !a.no_env);
  if (!sel) {
    for (const auto& d : sel.diagnostics()) std::cerr << format_diagnostic(d) << "\n";
    return std::nullopt;
  }
  if (!(a.shard_size_mb >= 1.0 && a.shard_size_mb < 1e7)) {
    std::cerr << command << ": --shard-size-mb must be in [1, 1e7)\n";
    return std::nullopt;
  }
  exporting::ExportOptions opt;
  opt.format = *fmt;
  opt.out_dir = out_dir;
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
  opt.wds_shard_bytes = static_cast<std::uint64_t>(a.shard_size_mb * 1024.0 * 1024.0);
  opt.wds_embed_images = !a.no_embed;
  opt.tool_version = std::string("cfgen ") + CF_VERSION;
  opt.inputs = std::move(inputs);
  opt.resume = !a.force;
  return opt;
}

/// The per-shard lines printed after an export.
inline void print_export_summary(const exporting::ExportOptions& opt, const exporting::ExportSummary& sum,
                                 const std::string& format, const std::string& out_dir) {
  const auto& sel = opt.shards;
  const std::string who = sel.index ? "shard " + std::to_string(*sel.index) + " of " + std::to_string(sel.num_shards) +
                                          " (from " + sel.index_source + ")"
                                    : "all " + std::to_string(sel.num_shards) + " shard(s)";
  std::cerr << "export " << (format.empty() ? "internvl" : format) << ", " << who << ": " << sum.lines_read
            << " tuple line(s) read\n";
  for (const auto& s : sum.shards)
    std::cerr << "  shard " << exporting::shard_number(s.index) << ": " << s.tuples << " tuples, " << s.scenes
              << " scenes, " << s.executable << " executable, " << s.images << " images, " << s.bytes << " bytes"
              << (s.reused ? " (reused: manifest verified)" : "") << "\n";
  std::cerr << "wrote " << out_dir << " (run `cfgen shards merge " << out_dir << "` once every shard is done)\n";
}

}  // namespace cf::cli
