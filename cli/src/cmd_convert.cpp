// `cfgen convert --bench2drive CLIP_DIR... -o DIR`: Bench2Drive clips -> native scenes, one per decision time.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cf/base/atomic_file.hpp"
#include "cf/io/bench2drive.hpp"
#include "cf/io/native_scene.hpp"
#include "cf/io/opendrive.hpp"
#include "commands.hpp"

namespace cf::cli {

namespace {

namespace fs = std::filesystem;

struct ConvertArgs {
  std::vector<std::string> clips;
  std::vector<std::string> maps;
  std::string routes;
  std::string out_dir;
  int every = 1;
  double map_radius_m = 60.0;
  bool allow_partial = false;
  bool strict = false;
  bool json = false;
  bool verbose = false;
};

// A clip folder has an anno/ subfolder; any other folder is searched one level down for clip folders.
std::vector<std::string> expand_clips(const std::vector<std::string>& args, std::vector<std::string>& missing) {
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

int run(const ConvertArgs& a) {
  cf::io::Bench2DriveOptions opt;
  opt.every_n_frames = a.every;
  opt.map_radius_m = a.map_radius_m;
  opt.require_full_history = !a.allow_partial;
  opt.require_full_future = !a.allow_partial;
  opt.strict = a.strict;
  cf::io::Bench2DriveConverter conv(opt);

  std::int64_t printed_warnings = 0;
  auto on_diag = [&](const cf::Diagnostic& d) {
    if (d.severity == cf::Severity::kError || a.verbose) {
      std::cerr << cf::format_diagnostic(d) << "\n";
      if (d.severity != cf::Severity::kError) ++printed_warnings;
    }
  };

  // Maps: parsed once per town (the file stem names the town, e.g. Town05.xodr) and reused for every frame.
  for (const auto& m : a.maps) {
    auto odr = cf::io::read_opendrive_file(m, cf::io::OpenDriveOptions{});
    if (!odr) {
      for (const auto& d : odr.diagnostics()) std::cerr << cf::format_diagnostic(d) << "\n";
      return 1;
    }
    cf::scene::Map map = cf::io::to_scene_map(odr.value(), cf::io::OpenDriveOptions{});
    const std::string town = fs::path(m).stem().string();
    if (map.name.empty()) map.name = town;
    conv.add_map(town, std::move(map));
  }
  if (!a.routes.empty()) {
    auto routes = cf::io::read_leaderboard_routes(a.routes);
    if (!routes) {
      for (const auto& d : routes.diagnostics()) std::cerr << cf::format_diagnostic(d) << "\n";
      return 1;
    }
    conv.set_routes(std::move(routes).value());
  }

  std::vector<std::string> missing;
  const std::vector<std::string> clips = expand_clips(a.clips, missing);
  for (const auto& m : missing) std::cerr << m << ": not a Bench2Drive clip folder (no anno/) and contains none\n";
  std::error_code ec;
  fs::create_directories(a.out_dir, ec);
  if (ec) {
    std::cerr << a.out_dir << ": cannot create output directory: " << ec.message() << "\n";
    return 1;
  }
  bool stopped = false;
  std::int64_t clip_failures = 0;
  for (const auto& clip : clips) {
    const bool ok = conv.convert_clip(
        clip,
        [&](cf::scene::Scene&& s) {
          cf::write_file_atomic((fs::path(a.out_dir) / (s.id + ".json")).string(), cf::io::write_scene_json(s));
          return true;
        },
        on_diag);
    if (!ok) {
      ++clip_failures;
      if (a.strict) {
        stopped = true;
        break;
      }
    }
  }
  const auto& st = conv.stats();
  std::int64_t skipped = 0;
  for (const auto& [k, v] : st.skipped) skipped += v;
  if (a.json) {
    nlohmann::ordered_json j = nlohmann::ordered_json::object();
    j["clips"] = st.clips;
    j["frames_read"] = st.frames_read;
    j["decision_frames"] = st.decision_frames;
    j["converted"] = st.converted;
    j["skipped"] = skipped;
    j["skipped_by_reason"] = nlohmann::ordered_json::object();
    for (const auto& [k, v] : st.skipped) j["skipped_by_reason"][k] = v;
    j["bad_frames_by_reason"] = nlohmann::ordered_json::object();
    for (const auto& [k, v] : st.bad_frames) j["bad_frames_by_reason"][k] = v;
    j["errors"] = st.errors;
    j["warnings"] = st.warnings;
    j["stopped"] = stopped;
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "clips: " << st.clips << "  frames read: " << st.frames_read
              << "  decision frames: " << st.decision_frames << "  converted: " << st.converted
              << "  skipped: " << skipped << "\n";
    for (const auto& [k, v] : st.skipped) std::cout << "  skipped " << k << ": " << v << "\n";
    for (const auto& [k, v] : st.bad_frames) std::cout << "  bad frames " << k << ": " << v << "\n";
    std::cout << "errors: " << st.errors << "  warnings: " << st.warnings
              << (a.verbose || st.warnings == 0 ? "" : " (-v prints them)") << "\n";
    if (stopped) std::cout << "stopped at the first error (--strict)\n";
  }
  return (st.errors > 0 || clip_failures > 0 || !missing.empty()) ? 1 : 0;
}

}  // namespace

void add_convert_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "convert",
      "Convert driving logs into native scenes (cfgen.scene), one JSON file per decision time, named "
      "<clip>_<frame>.json. Bench2Drive: see docs/bench2drive.md. Bad frames are reported, skipped and counted; "
      "exit code 1 when any error was reported.");
  auto a = std::make_shared<ConvertArgs>();
  cmd->add_option("--bench2drive", a->clips,
                  "Bench2Drive clip folders (<Scenario>_<Town>_Route<id>_Weather<id> with anno/), or folders of clips")
      ->required();
  cmd->add_option("--map", a->maps, "OpenDRIVE map of a town (file stem = town, e.g. Town05.xodr); repeatable");
  cmd->add_option("--routes", a->routes, "Leaderboard routes XML; the clip's route id selects the route");
  cmd->add_option("--every", a->every, "A decision time every N frames (10 Hz frames; 5 = 2 Hz)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--map-radius", a->map_radius_m, "Map crop radius around the ego (m)")->check(CLI::PositiveNumber);
  cmd->add_flag("--allow-partial", a->allow_partial,
                "Also convert frames without the full 1.5 s history / 4.0 s future (clip start and end)");
  cmd->add_flag("--strict", a->strict, "Stop at the first error");
  cmd->add_option("-o,--output", a->out_dir, "Output folder for the scene files")->required();
  cmd->add_flag("--json", a->json, "Print the summary as JSON");
  cmd->add_flag("-v,--verbose", a->verbose, "Also print warnings");
  cmd->callback([a, &exit_code] { exit_code = run(*a); });
}

}  // namespace cf::cli
