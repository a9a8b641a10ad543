#pragma once
// Bench2Drive inputs shared by `cfgen convert --bench2drive` and `cfgen generate --bench2drive`: the clip
// folder expansion, the options, and a converter with the town maps and routes loaded once.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cf/io/bench2drive.hpp"
#include "cf/io/opendrive.hpp"
#include "cf/io/opendrive_cache.hpp"

namespace cf::cli {

struct Bench2DriveArgs {
  std::vector<std::string> clips;
  std::vector<std::string> maps;
  std::string routes;
  std::string map_cache;
  int every = 1;
  double map_radius_m = 60.0;
  bool allow_partial = false;
  bool strict = false;
  bool verbose = false;
  bool shared_map = false;  ///< convert only: write each town once (<town>.map.json), scenes referencing it
};

/// Adds --map, --routes, --every, --map-radius, --allow-partial, --strict and -v (the clip option itself is
/// added by the command: it is positional-like for convert and optional for generate).
inline void add_bench2drive_options(CLI::App* cmd, Bench2DriveArgs& a) {
  cmd->add_option("--map", a.maps, "OpenDRIVE map of a town (file stem = town, e.g. Town05.xodr); repeatable");
  cmd->add_option("--map-cache", a.map_cache,
                  "Directory of converted-map cache files keyed by the map's SHA-256 (see `cfgen map info --cache`)");
  cmd->add_option("--routes", a.routes, "Leaderboard routes XML; the clip's route id selects the route");
  cmd->add_option("--every", a.every, "A decision time every N frames (Bench2Drive: 10 Hz frames, 5 = 2 Hz; CommonRoad: time steps)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--map-radius", a.map_radius_m, "Map crop radius around the ego (m; default Bench2Drive 60, CommonRoad 150)")->check(CLI::PositiveNumber);
  cmd->add_flag("--allow-partial", a.allow_partial,
                "Also convert frames without the full 1.5 s history / 4.0 s future (clip start and end)");
  cmd->add_flag("--strict", a.strict, "Stop at the first bad frame");
  cmd->add_flag("-v,--verbose", a.verbose, "Also print warnings");
}

/// A clip folder has an anno/ subfolder; any other folder is searched one level down for clip folders
/// (sorted). Arguments that are neither go to `missing`.
inline std::vector<std::string> expand_bench2drive_clips(const std::vector<std::string>& args,
                                                         std::vector<std::string>& missing) {
  namespace fs = std::filesystem;
  std::vector<std::string> out;
  for (const auto& a : args) {
    std::error_code ec;
    if (fs::is_directory(fs::path(a) / "anno", ec)) {
      out.push_back(a);
      continue;
    }
    std::vector<std::string> found;
    if (fs::is_directory(a, ec))
      for (const auto& e : fs::directory_iterator(a, ec))
        if (fs::is_directory(e.path() / "anno", ec)) found.push_back(e.path().string());
    std::sort(found.begin(), found.end());
    if (found.empty()) missing.push_back(a);
    out.insert(out.end(), found.begin(), found.end());
  }
  return out;
}

/// A converter with the options, maps (parsed once per town) and routes of `a`; nullptr after printing
/// the diagnostics of a map or routes file that cannot be read. `town_maps`, when given, receives each
/// town's name (the map file's stem) and map as handed to the converter.
inline std::unique_ptr<cf::io::Bench2DriveConverter> make_bench2drive_converter(
    const Bench2DriveArgs& a, std::vector<std::pair<std::string, cf::scene::Map>>* town_maps = nullptr) {
  namespace fs = std::filesystem;
  cf::io::Bench2DriveOptions opt;
  opt.every_n_frames = a.every;
  opt.map_radius_m = a.map_radius_m;
  opt.require_full_history = !a.allow_partial;
  opt.require_full_future = !a.allow_partial;
  opt.strict = a.strict;
  auto conv = std::make_unique<cf::io::Bench2DriveConverter>(opt);
  for (const auto& m : a.maps) {
    auto loaded = cf::io::load_opendrive_cached(m, cf::io::OpenDriveOptions{}, a.map_cache);
    if (!loaded) {
      for (const auto& d : loaded.diagnostics()) std::cerr << cf::format_diagnostic(d) << "\n";
      return nullptr;
    }
    for (const auto& d : loaded.diagnostics()) std::cerr << cf::format_diagnostic(d) << "\n";  // warnings
    cf::scene::Map map = std::move(loaded.value().converted.map);
    const std::string town = fs::path(m).stem().string();
    if (map.name.empty()) map.name = town;
    if (town_maps) town_maps->emplace_back(town, map);
    conv->add_map(town, std::move(map));
  }
  if (!a.routes.empty()) {
    auto routes = cf::io::read_leaderboard_routes(a.routes);
    if (!routes) {
      for (const auto& d : routes.diagnostics()) std::cerr << cf::format_diagnostic(d) << "\n";
      return nullptr;
    }
    conv->set_routes(std::move(routes).value());
  }
  return conv;
}

/// Total of the per-reason skip counters.
inline std::int64_t bench2drive_skipped(const cf::io::Bench2DriveStats& st) {
  std::int64_t n = 0;
  for (const auto& [k, v] : st.skipped) n += v;
  return n;
}

}  // namespace cf::cli
