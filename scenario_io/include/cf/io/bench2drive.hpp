#pragma once
// cf::io — Bench2Drive clips -> cf::scene::Scene, one scene per decision time, streamed.
//
// A clip is a folder `<Scenario>_<Town>_Route<id>_Weather<id>/anno/NNNNN.json.gz` (or `.json`) at 10 Hz.
// For a decision frame d (every `every_n_frames`-th frame index) the converter assembles (docs/bench2drive.md):
//  * ego history: frames d-15, d-10, d-5, d (4 samples at 2 Hz, t = -1.5 .. 0 s) of bounding_boxes[0];
//    the ego reference point is the ACTOR ORIGIN (`location`), the box centre is `bbx_loc.x` ahead of it;
//  * expert future: the ego actor origin in frames d+1 .. d+40, kept at 10 Hz (t = 0.1 .. 4.0 s);
//  * agents: every vehicle, walker and prop of frame d, box-centre trajectory over the same history frames,
//    t0 and the 10 Hz future, matched by actor id. A track that ends before 4.0 s (clip end, object leaving
//    the 100 m save radius) is extended by a constant-velocity prediction and flagged `predicted`. Walker
//    speed comes from finite differences of `center` (the file's walker speed is always 0); static
//    vehicles and props are stationary;
//  * signals (lights with their states over the window) and stop lines (from the map where the trigger
//    volume covers a map stop line, else a proxy: the trigger rectangle's downstream edge), stop/yield signs;
//  * route from the leaderboard routes XML (when given and the clip's route id is in it), else from the
//    anno route nodes (ego -> near node -> far node) with their RoadOption commands;
//  * the map cropped to `map_radius_m` around the ego (when a town map was added), else no map;
//  * rgb_front sensor references `camera/rgb_front/NNNNN.jpg` (relative to the clip folder) per history frame.
// Streaming: at most ~57 parsed frames of one clip are held at a time; nothing is kept across clips.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cf/base/diagnostic.hpp"
#include "cf/base/pose.hpp"
#include "cf/base/result.hpp"
#include "cf/io/bench2drive_frame.hpp"
#include "cf/scene/scene.hpp"

namespace cf::io {

/// The parts of a clip folder name `<Scenario>_<Town>_Route<id>_Weather<id>`.
struct Bench2DriveClipName {
  std::string scenario;  ///< e.g. "Accident"
  std::string town;      ///< e.g. "Town03"
  std::string route_id;  ///< e.g. "24816"
  std::string weather_id;
};

/// Parses a clip folder name (the last path component); nullopt when it does not follow the pattern.
std::optional<Bench2DriveClipName> parse_bench2drive_clip_name(const std::string& folder_name);

/// One `<route>` of a leaderboard routes file (`leaderboard/data/*.xml`), waypoints in the SCENE frame.
struct LeaderboardRoute {
  std::string id;
  std::string town;
  Polyline2 waypoints;  ///< (x, -y) of the `<position>` elements, in file order
};

/// Reads a leaderboard routes XML file; routes keyed by id. Errors name the file, line and element.
Result<std::map<std::string, LeaderboardRoute>> read_leaderboard_routes(const std::string& path);

/// Options of the converter (defaults follow the paper: 4 history frames at 2 Hz, 4.0 s future).
struct Bench2DriveOptions {
  /// A decision time at every frame whose index is a multiple of this (10 Hz frames; 5 = 2 Hz). >= 1.
  int every_n_frames = 1;
  /// Skip decision frames whose 4 history frames (t = -1.5, -1.0, -0.5, 0 s) are not all readable
  /// (reason "insufficient_history"); when false, the history holds the readable ones (>= the t0 frame).
  bool require_full_history = true;
  /// Skip decision frames whose future frames at 0.5, 1.0, ..., 4.0 s are not all readable (reason
  /// "insufficient_future"); when false the expert future may be shorter (or absent) and agents are
  /// extended by constant-velocity predictions.
  bool require_full_future = true;
  /// Radius (m) of the map crop around the ego box centre.
  double map_radius_m = 60.0;
  /// With a map: a decision frame whose ego box centre lies outside every lane is an error (reason "off_map").
  bool require_ego_on_lane = true;
  /// Route polyline length kept ahead of the ego when the route comes from a routes XML (m).
  double route_ahead_m = 200.0;
  /// Stop the clip (and make convert_clip return false) at the first error.
  bool strict = false;
};

/// Counters of a conversion (summed over clips).
struct Bench2DriveStats {
  std::int64_t clips = 0;
  std::int64_t frames_read = 0;      ///< anno files read (each once)
  std::int64_t decision_frames = 0;  ///< frames selected as decision times (every_n_frames)
  std::int64_t converted = 0;        ///< scenes produced
  std::int64_t warnings = 0;
  std::int64_t errors = 0;
  /// Anno files that could not be used, by reason: gzip, json, schema, unknown_class, missing_file.
  std::map<std::string, std::int64_t> bad_frames;
  /// Decision frames not converted, by reason: the bad-frame reasons of the t0 frame, insufficient_history,
  /// insufficient_future, off_map.
  std::map<std::string, std::int64_t> skipped;
};

/// Receives each converted scene, in clip order and frame order. Return false to stop the clip.
using SceneSink = std::function<bool(cf::scene::Scene&&)>;
/// Receives every diagnostic (errors and warnings) as it is found.
using DiagnosticSink = std::function<void(const Diagnostic&)>;

/// Converts Bench2Drive clips into scenes. Town maps are added once and reused for every frame.
class Bench2DriveConverter {
 public:
  explicit Bench2DriveConverter(Bench2DriveOptions options = {});
  ~Bench2DriveConverter();
  Bench2DriveConverter(const Bench2DriveConverter&) = delete;
  Bench2DriveConverter& operator=(const Bench2DriveConverter&) = delete;

  /// Registers the map of a town (scene frame, e.g. from `to_scene_map`). Clips whose town equals `town`
  /// use it; when only one map is registered it is used for every clip (a warning notes a town mismatch).
  void add_map(const std::string& town, cf::scene::Map map);
  /// Routes from a leaderboard XML (by route id); used for clips whose route id is present.
  void set_routes(std::map<std::string, LeaderboardRoute> routes);

  /// Converts one clip folder, calling `on_scene` for each decision time and `on_diagnostic` for every
  /// problem. Bad frames are skipped and counted; the clip continues unless options.strict. Returns false
  /// when an error stopped the clip (strict mode, or a clip-level error such as a missing anno folder).
  bool convert_clip(const std::string& clip_dir, const SceneSink& on_scene, const DiagnosticSink& on_diagnostic);

  const Bench2DriveStats& stats() const;
  const Bench2DriveOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Classifies the diagnostics of a frame that failed to load into a stats reason
/// ("gzip", "json", "unknown_class", "schema", "missing_file").
std::string bench2drive_failure_reason(const std::vector<Diagnostic>& errors);

}  // namespace cf::io
