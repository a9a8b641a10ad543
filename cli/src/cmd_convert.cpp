// `cfgen convert --bench2drive CLIP_DIR... -o DIR`: Bench2Drive clips -> native scenes, one per decision time.
// `cfgen convert --commonroad FILE... -o DIR`: CommonRoad scenarios -> DIR/<file stem>/<ego>_<step>.json.
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cf/base/atomic_file.hpp"
#include "cf/base/output_lock.hpp"
#include "cf/io/bench2drive.hpp"
#include "cf/io/native_map.hpp"
#include "cf/io/native_scene.hpp"
#include "bench2drive_inputs.hpp"
#include "commands.hpp"
#include "commonroad_inputs.hpp"

namespace cf::cli {

namespace {

namespace fs = std::filesystem;

struct ConvertArgs {
  Bench2DriveArgs b2d;
  CommonRoadArgs cr;
  std::string out_dir;
  bool json = false;
};

int run_commonroad(const ConvertArgs& a) {
  const CommonRoadArgs& c = a.cr;
  auto conv = make_commonroad_converter(c);
  if (!conv) return 1;
  std::vector<std::string> missing, clashes;
  const std::vector<std::string> files = expand_commonroad_files(c.files, missing, clashes);
  for (const auto& m : missing) std::cerr << m << ": error: no such file or directory\n";
  for (const auto& m : clashes) std::cerr << "cfgen convert: " << m << "\n";
  if (!missing.empty() || !clashes.empty()) return 1;
  auto on_diag = [&](const cf::Diagnostic& d) {
    if (d.severity == cf::Severity::kError || c.verbose) std::cerr << cf::format_diagnostic(d) << "\n";
  };
  std::error_code ec;
  fs::create_directories(a.out_dir, ec);
  if (ec) {
    std::cerr << a.out_dir << ": cannot create output directory: " << ec.message() << "\n";
    return 1;
  }
  std::int64_t failures = 0;
  bool stopped = false;
  for (const auto& f : files) {
    const std::string stem = fs::path(f).stem().string();
    const bool ok = conv->convert_file(
        f,
        [&](cf::scene::Scene&& s) {
          const fs::path out = fs::path(a.out_dir) /
                               cf::io::commonroad_scene_file_name(stem, s.ego.id, std::stoll(s.meta.at("step")));
          fs::create_directories(out.parent_path());
          cf::write_file_atomic(out.string(), cf::io::write_scene_json(s));
          return true;
        },
        on_diag);
    if (!ok) {
      ++failures;
      if (c.strict) {
        stopped = true;
        break;
      }
    }
  }
  const auto& st = conv->stats();
  const std::int64_t skipped = commonroad_skipped(st);
  if (a.json) {
    nlohmann::ordered_json j = nlohmann::ordered_json::object();
    j["files"] = st.files;
    j["egos"] = st.egos;
    j["decision_steps"] = st.decision_steps;
    j["converted"] = st.converted;
    j["skipped"] = skipped;
    j["skipped_by_reason"] = nlohmann::ordered_json::object();
    for (const auto& [k, v] : st.skipped) j["skipped_by_reason"][k] = v;
    j["ego_fallbacks"] = st.ego_fallbacks;
    j["errors"] = st.errors;
    j["warnings"] = st.warnings;
    j["stopped"] = stopped;
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "files: " << st.files << "  egos: " << st.egos << "  decision steps: " << st.decision_steps
              << "  converted: " << st.converted << "  skipped: " << skipped << "\n";
    for (const auto& [k, v] : st.skipped) std::cout << "  skipped " << k << ": " << v << "\n";
    std::cout << "errors: " << st.errors << "  warnings: " << st.warnings
              << (c.verbose || st.warnings == 0 ? "" : " (-v prints them)") << "\n";
    if (stopped) std::cout << "stopped at the first error (--strict)\n";
  }
  return (st.errors > 0 || failures > 0) ? 1 : 0;
}

int run(const ConvertArgs& a) {
  const Bench2DriveArgs& b = a.b2d;
  auto on_diag = [&](const cf::Diagnostic& d) {
    if (d.severity == cf::Severity::kError || b.verbose) std::cerr << cf::format_diagnostic(d) << "\n";
  };
  std::vector<std::pair<std::string, cf::scene::Map>> town_maps;
  auto conv_ptr = make_bench2drive_converter(b, b.shared_map ? &town_maps : nullptr);
  if (!conv_ptr) return 1;
  cf::io::Bench2DriveConverter& conv = *conv_ptr;

  std::vector<std::string> missing;
  const std::vector<std::string> clips = expand_bench2drive_clips(b.clips, missing);
  for (const auto& m : missing) std::cerr << m << ": not a Bench2Drive clip folder (no anno/) and contains none\n";
  std::error_code ec;
  fs::create_directories(a.out_dir, ec);
  if (ec) {
    std::cerr << a.out_dir << ": cannot create output directory: " << ec.message() << "\n";
    return 1;
  }
  // One converter per output directory (".cfgen-convert.lock"); scene temporaries of dead converters go.
  std::unique_ptr<cf::OutputLock> lock;
  try {
    lock = std::make_unique<cf::OutputLock>((fs::path(a.out_dir) / ".cfgen-convert.lock").string(),
                                            "the scene directory " + a.out_dir);
  } catch (const cf::OutputError& e) {
    std::cerr << "cfgen convert: " << e.what() << "\n";
    return 1;
  }
  cf::remove_stale_temporaries(a.out_dir, [](const std::string& t) {
    return t.size() > 5 && t.compare(t.size() - 5, 5, ".json") == 0;
  });
  // --shared-map: each town once as <town>.map.json; a scene whose map is a crop of it references it.
  struct SharedTown {
    cf::io::MapSelector selector;
    cf::io::MapReference ref;
  };
  std::map<std::string, SharedTown> shared;  // by map name
  for (auto& [town, map] : town_maps) {
    const std::string text = cf::io::write_map_json(map);
    cf::io::MapReference ref{town + std::string(cf::io::kMapFileSuffix), cf::io::map_digest(text)};
    cf::write_file_atomic((fs::path(a.out_dir) / ref.path).string(), text);
    const std::string name = map.name;
    shared.emplace(name, SharedTown{cf::io::MapSelector(std::move(map)), std::move(ref)});
  }
  auto scene_text = [&](const cf::scene::Scene& s) {
    if (auto it = shared.find(s.map.name); it != shared.end())
      if (auto text = cf::io::write_scene_json_referencing(s, it->second.selector, it->second.ref)) return std::move(text).value();
    return cf::io::write_scene_json(s);  // no town map (or not a crop of it): embedded
  };
  bool stopped = false;
  std::int64_t clip_failures = 0;
  for (const auto& clip : clips) {
    const bool ok = conv.convert_clip(
        clip,
        [&](cf::scene::Scene&& s) {
          cf::write_file_atomic((fs::path(a.out_dir) / (s.id + ".json")).string(), scene_text(s));
          return true;
        },
        on_diag);
    if (!ok) {
      ++clip_failures;
      if (b.strict) {
        stopped = true;
        break;
      }
    }
  }
  const auto& st = conv.stats();
  const std::int64_t skipped = bench2drive_skipped(st);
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
              << (b.verbose || st.warnings == 0 ? "" : " (-v prints them)") << "\n";
    if (stopped) std::cout << "stopped at the first error (--strict)\n";
  }
  return (st.errors > 0 || clip_failures > 0 || !missing.empty()) ? 1 : 0;
}

}  // namespace

void add_convert_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "convert",
      "Convert driving logs into native scenes (cfgen.scene), one JSON file per decision time, named "
      "<clip>_<frame>.json (Bench2Drive, docs/bench2drive.md) or <file stem>/<ego>_<step>.json (CommonRoad, "
      "docs/commonroad.md). Bad frames are reported, skipped and counted; exit code 1 when any error was reported.");
  auto a = std::make_shared<ConvertArgs>();
  auto* b2d = cmd->add_option("--bench2drive", a->b2d.clips,
                  "Bench2Drive clip folders (<Scenario>_<Town>_Route<id>_Weather<id> with anno/), or folders of clips");
  auto* cr = cmd->add_option("--commonroad", a->cr.files, "CommonRoad XML files (2018b, 2020a) or folders of them");
  b2d->excludes(cr);
  add_bench2drive_options(cmd, a->b2d);
  add_commonroad_options(cmd, a->cr, false);
  cmd->add_option("-o,--output", a->out_dir, "Output folder for the scene files")->required();
  cmd->add_flag("--shared-map", a->b2d.shared_map,
                "Bench2Drive: write each --map town once as <town>.map.json and scenes that reference it (by path and "
                "SHA-256) with their crop as a selection, instead of embedding the crop in every scene (docs/scene-format.md)");
  cmd->add_flag("--json", a->json, "Print the summary as JSON");
  cmd->callback([a, cmd, &exit_code] {
    if (a->b2d.clips.empty() && a->cr.files.empty()) {
      std::cerr << "cfgen convert: give --bench2drive CLIP... or --commonroad FILE...\n";
      exit_code = 1;
      return;
    }
    if (!a->cr.files.empty()) {
      take_shared_options(cmd, a->b2d, a->cr);
      exit_code = run_commonroad(*a);
    } else {
      exit_code = run(*a);
    }
  });
}

}  // namespace cf::cli
