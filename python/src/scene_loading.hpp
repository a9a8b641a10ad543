#pragma once
// cf::python scene loading: native scene files (in parallel, every problem of every file collected) and
// Bench2Drive clips converted on the fly with a town map, as `cfgen generate --bench2drive` does.

#include <memory>
#include <string>
#include <vector>

#include "scene_handle.hpp"

namespace cf::python {

/// Reads every file (in the given order) on `jobs` threads. Throws DiagnosticsError with the diagnostics
/// of every invalid file (in file order) and nothing else: no partial result.
std::vector<std::shared_ptr<SceneHandle>> read_scene_files(const std::vector<std::string>& files, unsigned jobs);

/// A scene from `cfgen.scene` text; `name` labels the diagnostics.
std::shared_ptr<SceneHandle> read_scene_text(const std::string& text, const std::string& name);

/// Options of load_bench2drive (the `cfgen generate --bench2drive` options of the same names).
struct Bench2DriveLoad {
  std::vector<std::string> clips;  ///< clip folders (with anno/) or folders of clips (one level down)
  std::vector<std::string> maps;   ///< OpenDRIVE town maps (file stem = town)
  std::string routes;              ///< leaderboard routes XML ("" = none)
  std::string map_cache;           ///< converted-map cache directory ("" = none)
  int every = 1;
  double map_radius_m = 60.0;
  bool allow_partial = false;
  bool strict = false;
  bool skip_invalid = false;       ///< keep the scenes of the good frames when some frames have errors
};

/// Converts the clips. Errors (unreadable maps/routes, clips that are not clip folders, bad frames) raise
/// DiagnosticsError with every error found unless skip_invalid (then bad frames are skipped, as
/// `--skip-invalid` does). Frames without the full history/future are skipped, never errors.
std::vector<std::shared_ptr<SceneHandle>> load_bench2drive(const Bench2DriveLoad& o);

}  // namespace cf::python
