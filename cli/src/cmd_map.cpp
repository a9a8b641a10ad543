// `cfgen map info FILE.xodr [--json] [--cache DIR]`: counts and timing of an OpenDRIVE town.
#include <cmath>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cf/io/opendrive.hpp"
#include "cf/io/opendrive_cache.hpp"
#include "commands.hpp"

namespace cf::cli {
namespace {

struct MapInfoArgs {
  std::string file;
  bool json = false;
  std::string cache_dir;
  double chord_error_m = 0.02;
};

double polyline_length(const cf::Polyline2& l) {
  double s = 0.0;
  for (std::size_t i = 1; i < l.size(); ++i) s += (l[i] - l[i - 1]).norm();
  return s;
}

int run_map_info(const MapInfoArgs& a) {
  cf::io::OpenDriveOptions opt;
  opt.max_chord_error_m = a.chord_error_m;
  auto loaded = cf::io::load_opendrive_cached(a.file, opt, a.cache_dir);
  for (const auto& d : loaded.diagnostics())
    if (d.severity != cf::Severity::kNote || !a.json) std::cerr << cf::format_diagnostic(d) << "\n";
  if (!loaded) return 1;
  const auto& cm = loaded->converted;
  const auto& s = cm.summary;
  std::map<std::string, int> scene_lanes;
  double length_all = 0.0, length_driving = 0.0;
  for (const auto& l : cm.map.lanes) {
    ++scene_lanes[cf::scene::to_string(l.type)];
    const double len = polyline_length(l.centerline);
    length_all += len;
    if (l.type == cf::scene::LaneType::kDriving) length_driving += len;
  }
  const double parse_ms = loaded->parse_us / 1000.0, convert_ms = loaded->convert_us / 1000.0;
  if (a.json) {
    nlohmann::ordered_json j;
    j["file"] = a.file;
    j["name"] = cm.map.name;
    j["sha256"] = cm.sha256;
    j["roads"] = s.roads;
    j["connecting_roads"] = s.connecting_roads;
    j["junctions"] = s.junctions;
    j["lane_sections"] = s.lane_sections;
    j["geometries_by_type"] = s.geometries_by_type;
    j["opendrive_lanes_by_type"] = s.lanes_by_type;
    j["scene_lanes_by_type"] = scene_lanes;
    j["scene_lanes"] = cm.map.lanes.size();
    j["signals_by_type"] = s.signals_by_type;
    j["signal_references"] = s.signal_references;
    j["scene_signals"] = cm.map.signals.size();
    j["crosswalks"] = cm.map.crosswalks.size();
    j["stop_lines"] = cm.map.stop_lines.size();
    j["junction_zones"] = cm.map.zones.size();
    j["drivable_polygons"] = cm.map.drivable.size();
    j["centerline_length_m"] = std::round(length_all * 1000.0) / 1000.0;
    j["driving_centerline_length_m"] = std::round(length_driving * 1000.0) / 1000.0;
    j["cache"] = a.cache_dir.empty() ? "off" : (loaded->cache_hit ? "hit" : "miss");
    j["timing_ms"] = {{"parse", parse_ms}, {"convert", convert_ms}, {"cache_read", loaded->cache_read_us / 1000.0}};
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  auto join = [](const std::map<std::string, int>& m) {
    std::ostringstream os;
    bool first = true;
    for (const auto& [k, v] : m) {
      os << (first ? "" : ", ") << k << " " << v;
      first = false;
    }
    return first ? std::string("none") : os.str();
  };
  std::ostringstream os;
  os << std::fixed << std::setprecision(1);
  os << "map:                " << cm.map.name << " (" << a.file << ")\n"
     << "sha256:             " << cm.sha256 << "\n"
     << "roads:              " << s.roads << " (" << s.connecting_roads << " connecting)\n"
     << "junctions:          " << s.junctions << "\n"
     << "lane sections:      " << s.lane_sections << "\n"
     << "geometries:         " << join(s.geometries_by_type) << "\n"
     << "OpenDRIVE lanes:    " << join(s.lanes_by_type) << "\n"
     << "scene lanes:        " << cm.map.lanes.size() << " (" << join(scene_lanes) << ")\n"
     << "signals:            " << join(s.signals_by_type) << "; " << s.signal_references << " references\n"
     << "crosswalks:         " << cm.map.crosswalks.size() << "\n"
     << "stop lines:         " << cm.map.stop_lines.size() << "\n"
     << "junction zones:     " << cm.map.zones.size() << "\n"
     << "drivable polygons:  " << cm.map.drivable.size() << "\n"
     << "centreline length:  " << length_all << " m (driving " << length_driving << " m)\n";
  os << std::setprecision(2);
  if (loaded->cache_hit)
    os << "timing:             cache hit, read " << loaded->cache_read_us / 1000.0 << " ms (" << loaded->cache_file << ")\n";
  else
    os << "timing:             parse " << parse_ms << " ms, convert " << convert_ms << " ms"
       << (a.cache_dir.empty() ? "" : " (cache miss, written to " + loaded->cache_file + ")") << "\n";
  std::cout << os.str();
  return 0;
}

}  // namespace

void add_map_command(CLI::App& app, int& exit_code) {
  CLI::App* map = app.add_subcommand("map", "OpenDRIVE map tools");
  map->require_subcommand(1);
  auto args = std::make_shared<MapInfoArgs>();
  CLI::App* info = map->add_subcommand("info", "Print counts (roads, junctions, lanes by type, signals, crosswalks, "
                                               "centreline length) and parse/convert timing of an .xodr file");
  info->add_option("file", args->file, "OpenDRIVE file (.xodr)")->required()->check(CLI::ExistingFile);
  info->add_flag("--json", args->json, "Print JSON instead of text");
  info->add_option("--cache", args->cache_dir,
                   "Cache directory: the converted map is stored under the file's sha256 and reused");
  info->add_option("--chord-error", args->chord_error_m, "Maximum sampling chord error (m)")
      ->check(CLI::PositiveNumber)
      ->default_val(0.02);
  info->callback([args, &exit_code]() { exit_code = run_map_info(*args); });
}

}  // namespace cf::cli
