#pragma once
// cf::exporting::Exporter: canonical tuple JSON lines (schemas/tuple.schema.json) in, learner-ready shards out
// (InternVL meta + JSONL, WebDataset ustar, LLaVA JSON, filtered canonical JSONL). Streamed: tuples are
// handed over one line at a time and only the shard files being written are open. docs/export.md describes
// the directory layout, the record formats and the resume protocol.
//
// Usage (what `cfgen export` and `cfgen generate --format` do):
//   auto ex = Exporter::create(options);            // resolves resume: shards whose manifest verifies are skipped
//   if (!ex) report(ex.diagnostics());
//   for (each tuple line) (*ex)->add(line, file, line_no);
//   auto summary = (*ex)->finish();                  // commits files, then writes each shard's manifest last
// Any error diagnostic from `add` makes `finish` discard every file written in this run (no partial output).

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cf/base/result.hpp"
#include "cf/export/shard.hpp"

namespace cf::exporting {

enum class Format { kInternVl, kWebDataset, kLlava, kJsonl };

/// "internvl", "webdataset", "llava", "jsonl".
std::string_view format_name(Format f);
/// Inverse of format_name; nullopt for an unknown name.
std::optional<Format> parse_format(std::string_view name);

/// What the manifest records about one input file (its path as given, size and SHA-256 of its bytes).
struct InputFingerprint {
  std::string path;
  std::uint64_t bytes = 0;
  std::string sha256;
};

/// Front-camera frames per tuple (MALT-Drive Section 4.1: four frames at 2 Hz; each 1024x512, split into two
/// 512x512 tiles, each resized to 448x448).
struct ImageOptions {
  std::string channel = "rgb_front";     ///< sensor channel used as the front camera
  int frames = 4;                        ///< paper 4.1: four frames
  std::int64_t frame_step_us = 500000;   ///< paper 4.1: 2 Hz
  /// Largest |sensor t_us - wanted t_us| accepted for a frame (not in the paper: a quarter of a 10 Hz frame).
  std::int64_t tolerance_us = 25000;
  /// Directory sensor paths resolve against. Empty: images are referenced by path only (not opened, no
  /// width/height). Set: every selected frame must exist (else an input diagnostic).
  std::string image_root;
  /// Paper preprocessing (InternVL only; requires image_root): tiles written beside the shard's JSONL.
  bool preprocess = false;
  int jpeg_quality = 95;                 ///< tiles (not in the paper)
  /// InternVL meta `root`. Default (empty and !meta_root_set): image_root for raw frames, "" for tiles
  /// (tile paths are relative to the output directory).
  std::string meta_root;
  bool meta_root_set = false;
};

struct ExportOptions {
  Format format = Format::kInternVl;
  std::string out_dir;                    ///< created when missing
  std::string name = "cfgen";             ///< file prefix: <name>-<shard>.jsonl etc.; [A-Za-z0-9_-] only
  ShardSelection shards;                  ///< which shard(s) this process writes
  ImageOptions images;
  /// WebDataset: start a new tar part once a part reaches this size (bytes, >= 1 MiB; learner.md: 0.5-1 GB).
  std::uint64_t wds_shard_bytes = 512ull << 20;
  /// WebDataset: embed the frames' bytes as KEY.f<k>.<ext> (requires image_root); else paths by reference.
  bool wds_embed_images = true;
  std::string tool_version;               ///< recorded in manifests, e.g. "cfgen 0.1.0"
  /// Fingerprints of every input the tuples come from (see fingerprint_inputs); a shard is reused by a rerun
  /// only when they are unchanged.
  std::vector<InputFingerprint> inputs;
  bool resume = true;                     ///< skip shards whose manifest verifies; false: redo every shard
};

/// Fingerprints files (path as given). Returns diagnostics for unreadable files.
Result<std::vector<InputFingerprint>> fingerprint_inputs(const std::vector<std::string>& paths);

/// What one shard ended up as.
struct ShardReport {
  int index = 0;
  bool reused = false;          ///< its manifest verified, nothing was rewritten
  std::int64_t tuples = 0;
  std::int64_t scenes = 0;
  std::int64_t executable = 0;
  std::int64_t images = 0;      ///< image files written (tiles) or embedded
  std::uint64_t bytes = 0;      ///< sum of its data files
  std::vector<std::string> files;  ///< data files, relative to out_dir
};

struct ExportSummary {
  std::int64_t lines_read = 0;       ///< non-empty lines handed to add()
  std::int64_t lines_other_shards = 0;  ///< lines belonging to shards this process does not write
  std::vector<ShardReport> shards;   ///< the shards this process is responsible for, by index
};

class Exporter {
 public:
  /// Validates the options, creates out_dir, checks that out_dir holds no dataset of another layout (name,
  /// format or shard count) and decides which shards are reused. Errors are diagnostics.
  static Result<std::unique_ptr<Exporter>> create(ExportOptions options);
  ~Exporter();
  Exporter(const Exporter&) = delete;
  Exporter& operator=(const Exporter&) = delete;

  /// Shards this process writes that are not reused (ascending). Empty: nothing to do, add() may be skipped.
  const std::vector<int>& pending_shards() const;

  /// One canonical tuple JSON line (no newline; blank lines are ignored). `file`/`line_no` locate it in
  /// diagnostics. A line of a shard this process does not write, or of a reused shard, is skipped without
  /// full validation. Bad lines (invalid JSON, missing or mistyped fields, duplicate tuple id, tuples of a
  /// scene not consecutive, missing image) become error diagnostics; the export then fails in finish().
  void add(std::string_view line, const std::string& file, int line_no);

  /// Diagnostics so far (errors and warnings).
  const std::vector<Diagnostic>& diagnostics() const;

  /// Commits every pending shard (files renamed into place, then its manifest written last). On any error
  /// (earlier input diagnostics, I/O failure) nothing of this run is kept and the errors are returned.
  /// Call once.
  Result<ExportSummary> finish();

 private:
  struct Impl;
  explicit Exporter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace cf::exporting
