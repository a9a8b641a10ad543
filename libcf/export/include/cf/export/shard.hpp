#pragma once
// Deterministic partition of a dataset by scene, and how a worker learns which shard it is.
//
// shard(scene_id) = uint64_be(sha256(scene_id)[0:8]) mod num_shards. It depends only on the scene id, so a
// scene's tuples always land together, every tuple lands in exactly one shard, and the partition does not
// depend on input order, worker count or which engine (Slurm, Kubernetes, MPI, a shell loop) runs the workers.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cf/base/result.hpp"

namespace cf::exporting {

/// First 8 bytes of sha256(scene_id), read big-endian.
std::uint64_t scene_hash64(std::string_view scene_id);

/// The shard [0, num_shards) that owns `scene_id`. Precondition: num_shards >= 1.
int shard_of(std::string_view scene_id, int num_shards);

/// True iff `scene_id` belongs to shard `index` of `count` (what `cfgen generate --shard-index` filters on).
/// Precondition: 0 <= index < count.
bool scene_in_shard(std::string_view scene_id, int index, int count);

/// Which shard(s) a process writes.
struct ShardSelection {
  int num_shards = 1;
  /// The single shard this worker writes, or nullopt: this process writes every shard (single-process run).
  std::optional<int> index;
  /// Where `index` came from: "--shard-index", "SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX",
  /// "OMPI_COMM_WORLD_RANK", "PMI_RANK", or empty when absent.
  std::string index_source;
  /// Where `num_shards` came from: "--num-shards", "SLURM_ARRAY_TASK_COUNT", "OMPI_COMM_WORLD_SIZE",
  /// "PMI_SIZE", or "default" (1).
  std::string count_source;
  /// True when this process must write `shard` (always true for a single-process run).
  bool writes(int shard) const { return !index || *index == shard; }
};

/// Environment lookup (returns nullopt for an unset variable); injectable for tests.
using EnvLookup = std::function<std::optional<std::string>(const std::string&)>;
/// The process environment (std::getenv).
EnvLookup process_env();

/// Resolves the shard selection. Explicit options win. Otherwise the index comes from SLURM_ARRAY_TASK_ID,
/// then JOB_COMPLETION_INDEX (Kubernetes Indexed Job), then OMPI_COMM_WORLD_RANK, then PMI_RANK; the count
/// from SLURM_ARRAY_TASK_COUNT, OMPI_COMM_WORLD_SIZE or PMI_SIZE. Pass --num-shards explicitly with Slurm:
/// a resubmitted subset (`sbatch --array=2`) has SLURM_ARRAY_TASK_COUNT=1. `use_env = false` ignores the
/// environment. Errors (non-integer values, index without a count, index outside [0, count), count < 1) are
/// diagnostics naming the option or variable.
Result<ShardSelection> resolve_shard_selection(std::optional<int> index_opt, std::optional<int> count_opt,
                                               const EnvLookup& env, bool use_env = true);

/// Compact sbatch `--array` list of sorted indices: {1, 3, 4, 5, 8} -> "1,3-5,8". Empty for no indices.
std::string array_ranges(const std::vector<int>& indices);

/// Zero-padded 5-digit shard number ("00003"); wider numbers print in full.
std::string shard_number(int index);

}  // namespace cf::exporting
