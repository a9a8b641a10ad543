// cfgen shards verify|merge: check every shard of an export against its manifest; merge the indexes.
#include <iostream>
#include <memory>
#include <string>

#include "cf/export/shards.hpp"
#include "commands.hpp"

namespace cf::cli {
namespace {

struct ShardsArgs {
  std::string dir;
  std::string name;
  std::string root;
  bool quiet = false;
};

const char* state_name(exporting::ShardStatus::State s) {
  switch (s) {
    case exporting::ShardStatus::State::kOk: return "ok";
    case exporting::ShardStatus::State::kMissing: return "missing";
    case exporting::ShardStatus::State::kCorrupt: return "corrupt";
    case exporting::ShardStatus::State::kStale: return "stale";
  }
  return "?";
}

void print_status(const exporting::DatasetStatus& st, bool quiet) {
  std::cout << "dataset " << st.name << ": " << exporting::format_name(st.format) << ", " << st.num_shards
            << " shard(s)\n";
  for (const auto& s : st.shards)
    if (!quiet || s.state != exporting::ShardStatus::State::kOk)
      std::cout << "  shard " << exporting::shard_number(s.index) << ": " << state_name(s.state)
                << (s.detail.empty() ? "" : " (" + s.detail + ")") << "\n";
  const auto bad = st.bad_indices();
  if (bad.empty()) {
    std::cout << "all " << st.num_shards << " shard(s) verified\n";
  } else {
    std::cout << bad.size() << " shard(s) missing or corrupt; resubmit them with: --array="
              << exporting::array_ranges(bad) << "\n";
  }
}

int run_verify(const ShardsArgs& a) {
  auto st = exporting::verify_dataset(a.dir, a.name);
  if (!st) {
    for (const auto& d : st.diagnostics()) std::cerr << format_diagnostic(d) << "\n";
    return 1;
  }
  print_status(*st, a.quiet);
  if (!st->dataset_manifest_problem.empty()) std::cout << "dataset manifest: " << st->dataset_manifest_problem << "\n";
  return st->ok() && st->dataset_manifest_problem.empty() ? 0 : 1;
}

int run_merge(const ShardsArgs& a) {
  exporting::MergeOptions mo;
  mo.name = a.name;
  mo.root_prefix = a.root;
  auto r = exporting::merge_dataset(a.dir, mo);
  if (!r) {
    for (const auto& d : r.diagnostics()) std::cerr << format_diagnostic(d) << "\n";
    return 1;
  }
  if (!a.quiet) {
    std::cout << "merged " << r->status.num_shards << " shard(s), " << r->tuples << " tuples\n";
    for (const auto& f : r->written) std::cout << "wrote " << f << "\n";
  }
  return 0;
}

}  // namespace

void add_shards_command(CLI::App& app, int& exit_code) {
  CLI::App* sub = app.add_subcommand("shards", "Verify or merge the shards of a `cfgen export` directory");
  sub->require_subcommand(1);
  auto va = std::make_shared<ShardsArgs>();
  CLI::App* v = sub->add_subcommand(
      "verify", "Check every shard's files against its manifest; name missing/corrupt shards as an --array= list");
  v->add_option("dir", va->dir, "Export directory")->required();
  v->add_option("--name", va->name, "Dataset name (default: the only one in the directory)");
  v->add_flag("-q,--quiet", va->quiet, "List only shards that are not ok");
  v->callback([va, &exit_code] { exit_code = run_verify(*va); });
  auto ma = std::make_shared<ShardsArgs>();
  CLI::App* m = sub->add_subcommand(
      "merge", "Verify, then write the dataset manifest and the InternVL meta / wids index / merged file");
  m->add_option("dir", ma->dir, "Export directory")->required();
  m->add_option("--name", ma->name, "Dataset name (default: the only one in the directory)");
  m->add_option("--root", ma->root, "Prefix for InternVL meta annotation paths (default: relative to the directory)");
  m->add_flag("-q,--quiet", ma->quiet, "No output on success");
  m->callback([ma, &exit_code] { exit_code = run_merge(*ma); });
}

}  // namespace cf::cli
