#pragma once
// CommonRoad inputs shared by `cfgen convert --commonroad` and `cfgen generate --commonroad`: the file
// expansion (in the order `cfgen convert` output sorts in), the options and the converter.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cf/io/commonroad.hpp"
#include "inputs.hpp"

namespace cf::cli {

struct CommonRoadArgs {
  std::vector<std::string> files;
  std::vector<std::string> ego;  ///< ids
  bool ego_all = false;
  int every = 1;
  double map_radius_m = 150.0;
  bool allow_partial = false;
  bool strict = false;
  bool verbose = false;
};

/// Adds --ego, --ego-all, --every, --map-radius, --allow-partial, --strict, -v (the file option itself is
/// added by the command). `with_shared` = false when Bench2Drive already added --every, --map-radius, ...
inline void add_commonroad_options(CLI::App* cmd, CommonRoadArgs& a, bool with_shared) {
  cmd->add_option("--ego", a.ego,
                  "CommonRoad: these dynamic obstacles / planning problems are the egos (ids, comma-separated)")
      ->delimiter(',');
  cmd->add_flag("--ego-all", a.ego_all, "CommonRoad: every dynamic obstacle is an ego in turn");
  if (!with_shared) return;
  cmd->add_option("--every", a.every, "A decision time every N time steps")->check(CLI::PositiveNumber);
  cmd->add_option("--map-radius", a.map_radius_m, "Map crop radius around the ego (m)")->check(CLI::PositiveNumber);
  cmd->add_flag("--allow-partial", a.allow_partial, "Also convert steps without the full 1.5 s history / 4.0 s future");
  cmd->add_flag("--strict", a.strict, "Stop at the first error");
  cmd->add_flag("-v,--verbose", a.verbose, "Also print warnings");
}

/// Files and directories (searched recursively for *.xml) -> files, ordered by "<name stem>/" (the order
/// in which `cfgen convert` output sorts). Names nothing -> `missing`; two files with one stem -> `clashes`.
inline std::vector<std::string> expand_commonroad_files(const std::vector<std::string>& args, std::vector<std::string>& missing,
                                                        std::vector<std::string>& clashes) {
  namespace fs = std::filesystem;
  const ExpandedInputs in = expand_inputs(args, {".xml"});
  missing = in.missing;
  std::map<std::string, std::string> by_key;
  for (const auto& f : in.files) {
    const std::string key = fs::path(f).stem().string() + "/";
    auto [it, inserted] = by_key.emplace(key, f);
    if (!inserted && it->second != f) clashes.push_back(it->second + " and " + f + " (same file name: scene ids would collide)");
  }
  std::vector<std::string> out;
  for (const auto& [k, f] : by_key) out.push_back(f);
  return out;
}

/// The converter for `a`; nullptr after printing why (a bad --ego id list, --ego with --ego-all).
inline std::unique_ptr<cf::io::CommonRoadConverter> make_commonroad_converter(const CommonRoadArgs& a) {
  cf::io::CommonRoadOptions opt;
  opt.every_n_steps = a.every;
  opt.map_radius_m = a.map_radius_m;
  opt.require_full_history = !a.allow_partial;
  opt.require_full_future = !a.allow_partial;
  opt.strict = a.strict;
  if (a.ego_all && !a.ego.empty()) {
    std::cerr << "cfgen: give either --ego IDS or --ego-all, not both\n";
    return nullptr;
  }
  if (a.ego_all) opt.ego = cf::io::CommonRoadOptions::EgoMode::kAll;
  if (!a.ego.empty()) {
    opt.ego = cf::io::CommonRoadOptions::EgoMode::kIds;
    for (const auto& s : a.ego) {
      try {
        std::size_t used = 0;
        const long long v = std::stoll(s, &used);
        if (used != s.size()) throw std::invalid_argument(s);
        opt.ego_ids.push_back(v);
      } catch (const std::exception&) {
        std::cerr << "cfgen: --ego: expected integer ids, got \"" << s << "\"\n";
        return nullptr;
      }
    }
  }
  return std::make_unique<cf::io::CommonRoadConverter>(opt);
}

/// --every, --allow-partial, --strict, -v and (when given) --map-radius are registered once, by the
/// Bench2Drive options of the same command: copy them over.
template <typename Bench2DriveArgsT>
inline void take_shared_options(const CLI::App* cmd, const Bench2DriveArgsT& b, CommonRoadArgs& c) {
  c.every = b.every;
  c.allow_partial = b.allow_partial;
  c.strict = b.strict;
  c.verbose = b.verbose;
  if (const CLI::Option* r = cmd->get_option_no_throw("--map-radius"); r && r->count() > 0) c.map_radius_m = b.map_radius_m;
}

/// `cfgen info FILE.xml`: what a CommonRoad file holds (lanelets, obstacles, lights, time span); exit code.
int print_commonroad_info(const std::string& path, bool json);

inline std::int64_t commonroad_skipped(const cf::io::CommonRoadStats& st) {
  std::int64_t n = 0;
  for (const auto& [k, v] : st.skipped) n += v;
  return n;
}

}  // namespace cf::cli
