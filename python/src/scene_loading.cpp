// Scene loading; see scene_loading.hpp.
#include "scene_loading.hpp"

#include <algorithm>
#include <filesystem>
#include <optional>

#include "cf/io/bench2drive.hpp"
#include "cf/io/native_scene.hpp"
#include "cf/io/opendrive.hpp"
#include "cf/io/opendrive_cache.hpp"
#include "parallel.hpp"

namespace cf::python {
namespace fs = std::filesystem;

std::vector<std::shared_ptr<SceneHandle>> read_scene_files(const std::vector<std::string>& files, unsigned jobs) {
  std::vector<std::optional<scene::Scene>> scenes(files.size());
  std::vector<std::vector<Diagnostic>> errors(files.size());
  parallel_for(files.size(), jobs, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      auto r = io::read_scene_file(files[i]);
      if (r) scenes[i] = std::move(r).value();
      else errors[i] = r.diagnostics();
    }
  });
  std::vector<Diagnostic> all;
  for (auto& e : errors) all.insert(all.end(), e.begin(), e.end());
  if (!all.empty()) throw DiagnosticsError(std::move(all));
  std::vector<std::shared_ptr<SceneHandle>> out;
  out.reserve(files.size());
  for (std::size_t i = 0; i < files.size(); ++i) out.push_back(std::make_shared<SceneHandle>(std::move(*scenes[i]), files[i]));
  return out;
}

std::shared_ptr<SceneHandle> read_scene_text(const std::string& text, const std::string& name) {
  auto r = io::read_scene_json(text, name);
  if (!r) throw DiagnosticsError(r.diagnostics());
  return std::make_shared<SceneHandle>(std::move(r).value(), "");
}

namespace {

/// Clip folders of the arguments (a folder with anno/, or its sub-folders that have one, sorted), as the CLI
/// expands them; an argument that is neither is a diagnostic.
std::vector<std::string> expand_clips(const std::vector<std::string>& args, std::vector<Diagnostic>& errors) {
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
    if (found.empty()) {
      Diagnostic d;
      d.file = a;
      d.message = "not a Bench2Drive clip folder (no anno/) and contains none";
      errors.push_back(std::move(d));
    }
    out.insert(out.end(), found.begin(), found.end());
  }
  return out;
}

std::unique_ptr<io::Bench2DriveConverter> make_converter(const Bench2DriveLoad& o, std::vector<Diagnostic>& errors) {
  io::Bench2DriveOptions opt;
  opt.every_n_frames = o.every;
  opt.map_radius_m = o.map_radius_m;
  opt.require_full_history = !o.allow_partial;
  opt.require_full_future = !o.allow_partial;
  opt.strict = o.strict;
  auto conv = std::make_unique<io::Bench2DriveConverter>(opt);
  for (const auto& m : o.maps) {
    auto loaded = io::load_opendrive_cached(m, io::OpenDriveOptions{}, o.map_cache);
    if (!loaded) {
      for (const auto& d : loaded.diagnostics())
        if (d.severity == Severity::kError) errors.push_back(d);
      continue;
    }
    scene::Map map = std::move(loaded.value().converted.map);
    const std::string town = fs::path(m).stem().string();
    if (map.name.empty()) map.name = town;
    conv->add_map(town, std::move(map));
  }
  if (!o.routes.empty()) {
    auto routes = io::read_leaderboard_routes(o.routes);
    if (!routes) errors.insert(errors.end(), routes.diagnostics().begin(), routes.diagnostics().end());
    else conv->set_routes(std::move(routes).value());
  }
  return conv;
}

}  // namespace

std::vector<std::shared_ptr<SceneHandle>> load_bench2drive(const Bench2DriveLoad& o) {
  std::vector<Diagnostic> errors;
  if (o.every < 1) errors.push_back(argument_diagnostic("every", "must be >= 1"));
  if (!(o.map_radius_m > 0.0)) errors.push_back(argument_diagnostic("map_radius_m", "must be > 0"));
  const std::vector<std::string> clips = expand_clips(o.clips, errors);
  if (clips.empty() && errors.empty()) errors.push_back(argument_diagnostic("clips", "no Bench2Drive clips given"));
  if (!errors.empty()) throw DiagnosticsError(std::move(errors));
  auto conv = make_converter(o, errors);
  if (!errors.empty()) throw DiagnosticsError(std::move(errors));
  std::vector<std::shared_ptr<SceneHandle>> out;
  for (const auto& clip : clips) {
    const bool ok = conv->convert_clip(
        clip,
        [&](scene::Scene&& sc) {
          out.push_back(std::make_shared<SceneHandle>(std::move(sc), ""));
          return true;
        },
        [&](const Diagnostic& d) {
          if (d.severity == Severity::kError) errors.push_back(d);
        });
    if (!ok && o.strict) break;
  }
  if (!errors.empty() && (!o.skip_invalid || o.strict)) throw DiagnosticsError(std::move(errors));
  return out;
}

}  // namespace cf::python
