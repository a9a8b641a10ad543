#pragma once
// Shared map documents (`cfgen.map` version 1) and scenes that reference them instead of embedding their map
// (docs/scene-format.md, "Shared maps"). A map document holds what an embedded map holds (lanes, drivable
// polygons, zones, crosswalks, stop lines, signals); a scene names it by path and SHA-256 and selects the
// elements it uses, so that the scene read from the reference form equals, value for value, the scene with
// the selected elements embedded. Parsed map documents are cached by path and digest (MapCache).

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "cf/base/result.hpp"
#include "cf/scene/scene.hpp"

namespace cf::io {

/// The file name suffix of map documents. Commands that read scenes from directories skip such files.
inline constexpr std::string_view kMapFileSuffix = ".map.json";

/// Where a scene's shared map is: `path` as written in the scene (relative to the scene file's directory,
/// or absolute) and the lowercase hex SHA-256 of the map file's bytes.
struct MapReference {
  std::string path;
  std::string sha256;
};

/// The elements of a shared map that one scene uses. A member left empty (nullopt) selects every element
/// of its kind. Lanes, zones, crosswalks, stop lines and signals are selected by id and come out in the map's
/// (id) order; drivable polygons by index into the map's `drivable` array, in the order given (the union is
/// taken in that order). References from a selected element to a lane that is not selected (successors,
/// predecessors, neighbours, stop-line lanes, signal lanes) are dropped; a selected stop line whose signal
/// is not selected is an error. `signal_states` replaces the states of selected signals (per scene: signal
/// states change with time, the map holds the static part).
struct MapSelection {
  std::optional<std::vector<std::string>> lanes;
  std::optional<std::vector<std::size_t>> drivable;
  std::optional<std::vector<std::string>> zones;
  std::optional<std::vector<std::string>> crosswalks;
  std::optional<std::vector<std::string>> stop_lines;
  std::optional<std::vector<std::string>> signals;
  /// (signal id, states), in the order written; each id at most once.
  std::vector<std::pair<std::string, std::vector<cf::scene::Signal::Phase>>> signal_states;
  /// The scene's own stop lines and signals, not in the shared map (e.g. traffic lights from a log frame);
  /// added to the selected ones (ids must differ from theirs).
  std::vector<cf::scene::StopLine> own_stop_lines;
  std::vector<cf::scene::Signal> own_signals;
};

/// A scene's map in the reference form.
struct SceneMapReference {
  MapReference file;
  MapSelection select;
};

/// Writes a map as a `cfgen.map` version 1 document: {"format": "cfgen.map", "version": 1, then the members
/// of an embedded map in the scene writer's order and number format}. Deterministic.
std::string write_map_json(const cf::scene::Map& map);

/// Reads a `cfgen.map` document with the checks of the embedded map (read_scene_json): every problem, each
/// `file:line:column` with its JSON pointer; cross references (lanes, signals) must resolve within the map.
/// Collections come out sorted by id, rings oriented.
cf::Result<cf::scene::Map> read_map_json(std::string_view text, const std::string& file_name);

/// The map `sel` selects from `shared` (see MapSelection); `shared` has its collections sorted by id (as
/// read_map_json returns them). On a bad selection the diagnostics carry the
/// JSON pointer (`field`) below `pointer`, the map object's pointer (e.g. "/map/select/lanes/3",
/// "/map/signal_states/0/id"), and no file; the caller positions them.
cf::Result<cf::scene::Map> materialize_map(const cf::scene::Map& shared, const MapSelection& sel,
                                           const std::string& pointer = "/map");

/// Finds, for scenes whose maps were cut from one shared map, the selection that reproduces each scene's map.
/// Built once per shared map (it indexes the drivable polygons by content).
class MapSelector {
 public:
  explicit MapSelector(cf::scene::Map shared);
  ~MapSelector();
  MapSelector(MapSelector&&) noexcept;
  MapSelector& operator=(MapSelector&&) noexcept;

  /// The shared map, collections sorted by id.
  const cf::scene::Map& shared() const;
  /// The selection of the shared map that reproduces `scene_map` exactly (materialize_map(shared(), result)
  /// gives a map equal to `scene_map` in every written byte), or a diagnostic naming the element that is not
  /// in the shared map or differs from it. A kind whose every element is selected is left empty (nullopt).
  cf::Result<MapSelection> select(const cf::scene::Map& scene_map) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Writes `scene` as a `cfgen.scene` document whose map is the reference `ref` (everything else as
/// write_scene_json writes it).
std::string write_scene_json(const cf::scene::Scene& scene, const SceneMapReference& ref);

/// Writes `scene` referencing the selector's shared map (stored at `ref.path` with digest `ref.sha256`), with
/// the selection that reproduces the scene's map; fails when the scene's map is not a selection of it.
cf::Result<std::string> write_scene_json_referencing(const cf::scene::Scene& scene, const MapSelector& shared,
                                                     const MapReference& ref);

/// Lowercase hex SHA-256 of `bytes` (the digest a MapReference states).
std::string map_digest(std::string_view bytes);

/// A parsed map document.
struct SharedMap {
  std::string path;     ///< absolute, lexically normal
  std::string sha256;   ///< of the file's bytes
  std::size_t bytes = 0;  ///< file size: the cache's cost of the entry
  cf::scene::Map map;
};

/// Parsed map documents, shared by every scene and thread that references them; thread-safe. An entry is
/// reused while its file keeps the size and modification time it had when parsed (a changed file is read,
/// hashed and parsed again). Memory bound: the entries' file sizes add up to at most `capacity_bytes` (the
/// parsed map takes about as much memory as its JSON text); least recently used entries are evicted first.
/// A single map larger than the capacity is parsed for each use and not kept.
class MapCache {
 public:
  explicit MapCache(std::size_t capacity_bytes);
  /// The process-wide cache of the readers: 512 MiB, or CFGEN_MAP_CACHE_MB megabytes when that environment
  /// variable holds a positive integer.
  static MapCache& global();

  /// The map document at `path` (diagnostics: no such file, unreadable, or the document's own problems).
  cf::Result<std::shared_ptr<const SharedMap>> load(const std::string& path);

  struct Stats {
    std::int64_t hits = 0, misses = 0, evictions = 0;
    std::size_t entries = 0, bytes = 0;
  };
  Stats stats() const;
  std::size_t capacity_bytes() const { return capacity_; }

 private:
  struct Entry {
    std::shared_ptr<const SharedMap> map;
    std::uintmax_t size = 0;
    std::int64_t mtime_ns = 0;
    std::uint64_t last_use = 0;
  };
  void insert_locked(const std::string& key, Entry e);
  std::size_t capacity_;
  mutable std::mutex mu_;
  std::map<std::string, Entry> entries_;
  std::uint64_t clock_ = 0;
  Stats stats_;
};

}  // namespace cf::io
