#pragma once
// A converted-town cache: a town is parsed and sampled once, then reused. One file per town and options,
// `<dir>/<sha256 of the .xodr bytes>-<options hash>.cfmap`: a one-line JSON header (format "cfgen.mapcache"
// version 2, sha256, the options, the network summary, last "self_sha256"), a newline, then the converted
// cf::scene::Map as a binary payload (little-endian doubles copied bit for bit, so a hit reproduces the map
// exactly). "self_sha256" is the SHA-256 of the whole entry with its own 64 digits written as '0' (the seal of
// the shard manifests): a damaged or truncated entry is a miss, never a wrong map.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "cf/base/result.hpp"
#include "cf/io/opendrive.hpp"
#include "cf/scene/scene.hpp"

namespace cf::io {

/// Lowercase hex SHA-256 of `bytes` (FIPS 180-4).
std::string sha256_hex(std::string_view bytes);

/// Counts of the OpenDRIVE network (what `cfgen map info` prints besides the scene map itself).
struct OpenDriveSummary {
  int roads = 0;
  int connecting_roads = 0;
  int junctions = 0;
  int lane_sections = 0;
  std::map<std::string, int> lanes_by_type;  ///< OpenDRIVE lane type -> count (centre lanes excluded)
  std::map<std::string, int> signals_by_type;  ///< "traffic_light", "stop", "yield", "other" (<signal> only)
  int signal_references = 0;
  int crosswalks = 0;  ///< crosswalk objects
  int stop_line_objects = 0;
  std::map<std::string, int> geometries_by_type;  ///< line, arc, spiral, poly3, paramPoly3
};

OpenDriveSummary summarize(const OpenDriveMap& map);

/// A converted map with its provenance.
struct ConvertedMap {
  scene::Map map;
  OpenDriveSummary summary;
  std::string sha256;  ///< of the .xodr file bytes
};

/// Cache key for a file hash and the options that shape the conversion.
std::string map_cache_key(const std::string& sha256, const OpenDriveOptions& options);

/// Serialises / parses the cache document. `parse_map_cache` rejects (with a diagnostic naming the header's
/// JSON pointer, or the map element being decoded) documents of another format/version, made with other
/// options, or truncated.
std::string serialize_map_cache(const ConvertedMap& m, const OpenDriveOptions& options);
cf::Result<ConvertedMap> parse_map_cache(const std::string& json, const std::string& file_name,
                                         const OpenDriveOptions& options);

/// Outcome of `load_opendrive_cached`.
struct CachedLoad {
  ConvertedMap converted;
  bool cache_hit = false;
  std::string cache_file;  ///< empty when no cache directory was given
  /// Wall-clock durations (informative only, e.g. for `cfgen map info`; never part of any output data).
  std::int64_t parse_us = 0;
  std::int64_t convert_us = 0;
  std::int64_t cache_read_us = 0;
};

/// Reads `xodr_path`; with a non-empty `cache_dir`, returns the cached conversion when its key (file sha256 +
/// options) matches, else parses, converts and writes the cache (cf::AtomicFile: temporary, fsync, rename;
/// under the entry's lock `<entry>.lock`, whose holder removes temporaries of killed writers; a writer that
/// finds the lock held skips the write, the holder writes the same bytes). An unreadable, damaged or stale
/// cache entry is a miss, not an error; a cache that cannot be written (full disk) is a warning.
cf::Result<CachedLoad> load_opendrive_cached(const std::string& xodr_path, const OpenDriveOptions& options,
                                             const std::string& cache_dir);

}  // namespace cf::io
