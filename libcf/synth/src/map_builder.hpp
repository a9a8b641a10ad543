#pragma once
// Private: SUMO network -> scene map elements (whole network, computed once), then cropped per scene.
#include <map>
#include <string>
#include <vector>

#include "cf/scene/scene.hpp"
#include "sumo_net.hpp"

namespace cf::synth::detail {

/// The signal of one controlled incoming lane: its links in a traffic light's state string.
struct LaneSignal {
  std::string signal_id;  ///< "<tls>/<lane>"
  std::string tls;
  std::string lane;
  std::vector<int> link_indices;
};

struct PreparedMap {
  std::map<std::string, scene::Lane> lanes;                         ///< every road/sidewalk lane
  std::map<std::string, std::vector<PolygonWithHoles2>> lane_drivable;  ///< per passenger lane
  std::map<std::string, PolygonWithHoles2> junction_drivable;        ///< per junction (not dead ends)
  std::map<std::string, scene::ConflictZone> zones;
  std::map<std::string, scene::Crosswalk> crosswalks;
  std::map<std::string, scene::StopLine> stop_lines;                ///< lane_ids.front() = incoming lane
  std::map<std::string, LaneSignal> signals;                        ///< by signal id
  std::map<std::string, std::string> orig_ids;                      ///< lane id -> OpenDRIVE origId
  /// For route building: (from lane) -> connections in file order.
  std::map<std::string, std::vector<const NetConnection*>> out_connections;
};

PreparedMap prepare_map(const SumoNet& net);

/// The map elements within `radius_m` of `center` (whole lanes; references filtered to what is kept).
/// `keep_lanes` are always kept. Signals are listed with their lanes and positions; their states are
/// left empty (the caller fills them from the simulation).
scene::Map crop_map(const PreparedMap& pm, const Eigen::Vector2d& center, double radius_m,
                    const std::vector<std::string>& keep_lanes);

// Geometry helpers (exposed for the builder and tests).
Polyline2 offset_polyline(const Polyline2& line, double offset_m);  ///< + = left, mitred joints
bool is_simple_polygon(const std::vector<Eigen::Vector2d>& ring);
double polyline_distance(const Polyline2& line, const Eigen::Vector2d& p);
Polyline2 dedupe_polyline(const Polyline2& line);

}  // namespace cf::synth::detail
