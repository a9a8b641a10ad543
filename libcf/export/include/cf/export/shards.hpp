#pragma once
// Shard manifests (the per-shard commit marker), dataset verification and merging (`cfgen shards verify|merge`).
//
// Directory layout of an export with name N and n shards (docs/export.md):
//   N-00000.jsonl | N-00000.json | N-00000-000.tar ...   data files of shard 0 (by format)
//   N-00000/...                                          InternVL tiles of shard 0 (--preprocess)
//   N-00000.manifest.json                                shard 0's manifest, written after its files
//   N.dataset.json, N.meta.json (InternVL), N.wids.json (WebDataset), N.jsonl / N.llava.json   by merge

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cf/base/result.hpp"
#include "cf/export/exporter.hpp"

namespace cf::exporting {

/// One data file of a shard, relative to the export directory.
struct ManifestFile {
  std::string path;
  std::uint64_t bytes = 0;
  std::string sha256;
  std::string kind;          ///< "annotation" (InternVL JSONL), "llava", "tuples", "tar", "image"
  std::int64_t records = 0;  ///< lines / array entries / tar samples; 0 for images
};

/// Everything a shard manifest records (`cfgen.export.shard`, version 1).
struct ShardManifest {
  std::string name;
  Format format = Format::kInternVl;
  int shard_index = 0;
  int num_shards = 1;
  std::string options_json;  ///< canonical compact JSON of the layout-relevant options
  std::string tool_version;
  std::vector<InputFingerprint> inputs;
  std::int64_t tuples = 0, scenes = 0, executable = 0, images = 0;
  std::vector<std::string> thresholds_digests;   ///< sorted, distinct, from the shard's tuples
  std::vector<std::string> tuple_tool_versions;  ///< sorted, distinct
  std::vector<ManifestFile> files;               ///< data files in canonical order
};

/// Why `text` is not an intact sealed JSON file (manifest version 2: ends with a "self_sha256" over the whole
/// text), nullopt when intact.
std::optional<std::string> seal_problem(const std::string& text);
/// "<dir>/<name>-<iiiii>.manifest.json".
std::string manifest_path(const std::string& dir, const std::string& name, int index);
/// The manifest as JSON text (fixed key order, trailing newline).
std::string manifest_json(const ShardManifest& m);
/// Reads and validates a manifest file; diagnostics name the file and JSON pointer.
Result<ShardManifest> read_manifest(const std::string& path);
/// Problems of the files a manifest lists (missing, wrong size, wrong sha256), one message each; empty = ok.
std::vector<std::string> verify_manifest_files(const std::string& dir, const ShardManifest& m);

/// State of one shard of a dataset.
struct ShardStatus {
  enum class State { kOk, kMissing, kCorrupt, kStale };
  int index = 0;
  State state = State::kMissing;
  std::string detail;  ///< why it is not ok
};

struct DatasetStatus {
  std::string name;
  Format format = Format::kInternVl;
  int num_shards = 0;
  std::vector<ShardStatus> shards;   ///< one per index 0..num_shards-1
  std::vector<ShardManifest> manifests;  ///< of the ok shards, by index
  /// Why "<name>.dataset.json" (merge's output) is not valid for these shards; empty when valid or absent.
  /// Not part of ok(): merge rewrites it.
  std::string dataset_manifest_problem;
  /// Indices not ok (ascending); print with array_ranges() for `sbatch --array=`.
  std::vector<int> bad_indices() const;
  bool ok() const { return bad_indices().empty(); }
};

/// Verifies every shard of the dataset `name` in `dir` (name empty: the only name with manifests there).
/// Shards disagreeing with the majority layout (format, shard count, options, inputs, tool version) are
/// stale. Fails (diagnostics) only when no dataset can be identified.
Result<DatasetStatus> verify_dataset(const std::string& dir, const std::string& name = "");

struct MergeOptions {
  std::string name;         ///< empty: the only dataset in dir
  /// Prefix for the InternVL meta `annotation` paths (and `root` of tiled images); default "": paths are
  /// relative to the export directory, i.e. train from there or pass the directory here.
  std::string root_prefix;
};

struct MergeSummary {
  DatasetStatus status;
  std::vector<std::string> written;  ///< files written, relative to dir
  std::int64_t tuples = 0;
};

/// Verifies, then writes the dataset manifest, the InternVL meta (internvl), the wids index (webdataset) and
/// the concatenated N.jsonl (jsonl) or N.llava.json (llava), each atomically. When a shard is missing,
/// corrupt or stale nothing is written and the diagnostics name the shards (message ends with the
/// `--array=` list).
Result<MergeSummary> merge_dataset(const std::string& dir, const MergeOptions& options);

}  // namespace cf::exporting
