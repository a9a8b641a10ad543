// Scene partition and worker shard resolution (docs/export.md, "Sharded runs").

#include "cf/export/shard.hpp"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

#include "cf/export/sha256.hpp"

namespace cf::exporting {

std::uint64_t scene_hash64(std::string_view scene_id) {
  Sha256 h;
  h.update(scene_id);
  const auto d = h.digest();
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | d[static_cast<std::size_t>(i)];
  return v;
}

int shard_of(std::string_view scene_id, int num_shards) {
  if (num_shards < 1) throw std::invalid_argument("shard_of: num_shards must be >= 1");
  return static_cast<int>(scene_hash64(scene_id) % static_cast<std::uint64_t>(num_shards));
}

bool scene_in_shard(std::string_view scene_id, int index, int count) {
  if (count < 1 || index < 0 || index >= count)
    throw std::invalid_argument("scene_in_shard: need 0 <= index < count");
  return shard_of(scene_id, count) == index;
}

EnvLookup process_env() {
  return [](const std::string& name) -> std::optional<std::string> {
    const char* v = std::getenv(name.c_str());
    if (!v || !*v) return std::nullopt;
    return std::string(v);
  };
}

namespace {

Diagnostic shard_error(const std::string& where, const std::string& msg) {
  Diagnostic d;
  d.file = where;
  d.message = msg;
  return d;
}

bool parse_int(const std::string& s, int& out) {
  if (s.empty() || s.size() > 9) return false;
  for (char c : s)
    if (c < '0' || c > '9') return false;
  out = std::stoi(s);
  return true;
}

}  // namespace

Result<ShardSelection> resolve_shard_selection(std::optional<int> index_opt, std::optional<int> count_opt,
                                               const EnvLookup& env, bool use_env) {
  ShardSelection sel;
  sel.count_source = "default";
  std::vector<Diagnostic> errors;
  auto from_env = [&](const std::vector<std::string>& names, std::optional<int>& value, std::string& source) {
    if (!use_env) return;
    for (const auto& n : names) {
      const auto v = env(n);
      if (!v) continue;
      int x = 0;
      if (!parse_int(*v, x)) {
        errors.push_back(shard_error(n, "expected a non-negative integer, got \"" + *v + "\""));
      } else {
        value = x;
        source = n;
      }
      return;
    }
  };
  std::optional<int> index = index_opt, count = count_opt;
  if (index) sel.index_source = "--shard-index";
  if (count) sel.count_source = "--num-shards";
  if (!index) from_env({"SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX", "OMPI_COMM_WORLD_RANK", "PMI_RANK"}, index,
                       sel.index_source);
  if (!count) from_env({"SLURM_ARRAY_TASK_COUNT", "OMPI_COMM_WORLD_SIZE", "PMI_SIZE"}, count, sel.count_source);
  if (!errors.empty()) return errors;
  if (count && *count < 1) return Result<ShardSelection>::failure(shard_error(sel.count_source, "the number of shards must be >= 1"));
  if (index && !count)
    return Result<ShardSelection>::failure(shard_error(
        sel.index_source, "a shard index was given but no shard count: pass --num-shards (JOB_COMPLETION_INDEX "
                          "and a resubmitted Slurm array subset do not tell the total)"));
  sel.num_shards = count.value_or(1);
  if (index && (*index < 0 || *index >= sel.num_shards))
    return Result<ShardSelection>::failure(
        shard_error(sel.index_source, "shard index " + std::to_string(*index) + " is outside [0, " +
                                          std::to_string(sel.num_shards) + ") (number of shards from " +
                                          sel.count_source + ")"));
  sel.index = index;
  return sel;
}

std::string array_ranges(const std::vector<int>& indices) {
  std::vector<int> v = indices;
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  std::string out;
  for (std::size_t i = 0; i < v.size();) {
    std::size_t j = i;
    while (j + 1 < v.size() && v[j + 1] == v[j] + 1) ++j;
    if (!out.empty()) out += ",";
    out += std::to_string(v[i]);
    if (j > i) {
      out += '-';
      out += std::to_string(v[j]);
    }
    i = j + 1;
  }
  return out;
}

std::string shard_number(int index) {
  std::string s = std::to_string(index);
  if (s.size() < 5) s.insert(0, 5 - s.size(), '0');
  return s;
}

}  // namespace cf::exporting
