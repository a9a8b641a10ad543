#pragma once
// Private: the parts of a SUMO .net.xml that scene building needs (static geometry and topology).
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "cf/base/pose.hpp"
#include "cf/base/result.hpp"

namespace cf::synth::detail {

/// A set of SUMO vehicle classes; `all` = every class.
struct ClassSet {
  bool all = false;
  std::set<std::string> classes;
  bool has(const std::string& c) const { return all || classes.count(c) > 0; }
};

struct NetLane {
  std::string id;
  std::string edge_id;
  std::string function;  ///< "" normal, "internal", "crossing", "walkingarea"
  int index = 0;
  ClassSet allowed;
  ClassSet change_left;   ///< classes that may change to the left lane
  ClassSet change_right;
  double speed_mps = 13.89;
  double width_m = 3.2;
  Polyline2 shape;
  double stop_offset_m = 0.0;
  std::optional<std::string> neigh;  ///< opposite-direction neighbour (<neigh lane>)
  std::optional<std::string> orig_id;
};

struct NetEdge {
  std::string id, function, from, to;
  std::vector<std::string> lanes;  ///< by index (0 = rightmost)
};

struct NetJunction {
  std::string id, type;
  Polygon2 shape;  ///< ring without the closing repeat (may be empty)
};

struct NetConnection {
  std::string from_lane, to_lane, via;  ///< lane ids; via empty when none
  std::string tl;                       ///< controlling traffic light ("" none)
  int link_index = -1;
  std::string dir, state;
};

struct SumoNet {
  std::map<std::string, NetLane> lanes;
  std::map<std::string, NetEdge> edges;
  std::map<std::string, NetJunction> junctions;
  std::vector<NetConnection> connections;  ///< file order
  std::set<std::string> tl_ids;
};

/// Parses a .net.xml. `label` names the file in diagnostics (no absolute paths reach outputs).
cf::Result<SumoNet> read_sumo_net(const std::string& path, const std::string& label);

/// Parses a SUMO permission list ("passenger bus" / "all").
ClassSet parse_classes(const std::string& s);
/// Allowed classes from allow/disallow attributes (absent both = all).
ClassSet permissions(const char* allow, const char* disallow);

}  // namespace cf::synth::detail
