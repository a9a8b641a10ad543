#pragma once
// OpenDRIVE (.xodr, ASAM OpenDRIVE 1.4-1.6 as written by CARLA/RoadRunner, esmini and similar tools) reader.
// See docs/opendrive.md for what is supported and ../shared/formats/opendrive.md for the format notes.
//
// Two steps:
//   1. `read_opendrive_file` parses the XML into an `OpenDriveMap` (the road network as OpenDRIVE describes
//      it: roads, reference lines, lane sections, links, signals, objects), resolves every lane link to a
//      concrete lane end and validates the geometry (lane-boundary gaps between linked lanes). All problems
//      are collected as diagnostics naming the file, the XML line and the element path.
//   2. `to_scene_map` samples that network into a `cf::scene::Map` (lanes with centrelines and boundaries,
//      topology, drivable polygons, junction zones, crosswalks, stop lines, signals). It cannot fail.
//
// Frame: OpenDRIVE's inertial frame is our right-handed world frame (x east, y north, yaw CCW, metres,
// radians). CARLA's left-handed world is OpenDRIVE with y negated; that flip belongs to the CARLA reader.
//
// Stable ids written into the scene map:
//   lane         "road:<roadId>/sec:<sectionIndex>/lane:<laneId>"   (section index 0-based in s order)
//   junction     "junction:<junctionId>"                             (ConflictZone id and Lane::junction_id)
//   crosswalk    "road:<roadId>/object:<objectId>"
//   signal       "signal:<signalId>"
//   stop line    "stop:<signalId>/road:<roadId>" (derived at a signal) or "road:<roadId>/object:<objectId>"

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "cf/base/diagnostic.hpp"
#include "cf/base/result.hpp"
#include "cf/io/opendrive_geometry.hpp"
#include "cf/scene/scene.hpp"

namespace cf::io {

/// Which OpenDRIVE lane types contribute polygons to `Map::drivable`. driving, entry, exit, onRamp, offRamp
/// and connectingRamp lanes always do; the rest is a choice of the threshold file / caller.
struct DrivableLaneSet {
  bool shoulder = false;
  bool parking = false;
  bool bidirectional = true;
  bool stop = false;  ///< OpenDRIVE "stop" = hard shoulder / emergency lane
  bool border = false;
  bool restricted = false;
  bool biking = false;
};

/// Options of the reader and the converter (a struct, never a row of bool parameters).
struct OpenDriveOptions {
  /// Maximum chord error of sampled polylines w.r.t. the exact lane border curves (m). The step adapts to
  /// the reference-line curvature and to the lateral-offset polynomials.
  double max_chord_error_m = 0.02;
  /// Upper bound of the sampling step along s (m), whatever the curvature.
  double max_step_m = 5.0;
  /// Lower bound of the sampling step along s (m).
  double min_step_m = 0.05;
  /// Linked lanes whose boundaries at the shared end are further apart than this are an error (m).
  double max_link_gap_m = 0.01;
  /// Lanes narrower than this over their whole section are dropped from the scene map (m).
  double min_lane_width_m = 0.01;
  /// Lanes of type "none" are not written to the scene map (they carry no surface).
  bool skip_none_lanes = true;
  DrivableLaneSet drivable;
  /// Turn classification of connecting lanes from their total heading change along the centreline:
  /// |change| <= straight_max_rad -> "straight", >= uturn_min_rad -> "uturn", else "left" (> 0) / "right".
  double straight_max_rad = 0.5235987755982988;  // 30 deg; not from the paper (a geometric convention)
  double uturn_min_rad = 2.356194490192345;      // 135 deg; not from the paper
};

namespace odr {

/// Cubic polynomial in ds = s - s0_m: a + b ds + c ds^2 + d ds^3 (laneOffset, width, border).
struct Cubic {
  double s0_m = 0.0;  ///< absolute road s where this entry starts (section start + sOffset for widths)
  double a = 0.0, b = 0.0, c = 0.0, d = 0.0;
  double value(double s_m) const {
    const double ds = s_m - s0_m;
    return a + ds * (b + ds * (c + ds * d));
  }
  double second_derivative(double s_m) const { return 2.0 * c + 6.0 * d * (s_m - s0_m); }
};

/// Evaluates a piecewise cubic (entries sorted by s0_m, each valid until the next); 0 when empty.
double eval_piecewise(const std::vector<Cubic>& entries, double s_m);
/// |second derivative| of the piecewise cubic at s.
double eval_piecewise_d2(const std::vector<Cubic>& entries, double s_m);

/// A `<roadMark>`: describes the lane's OUTER border from s0_m (absolute road s) until the next entry.
struct RoadMark {
  double s0_m = 0.0;
  std::string type = "none";  ///< OpenDRIVE keyword: none, solid, broken, "solid broken", curb, ...
  std::string color = "standard";
  std::string lane_change;    ///< increase | decrease | both | none; empty = attribute absent
};

struct LaneSpeed {
  double s0_m = 0.0;
  double max_mps = 0.0;
};

struct Lane {
  int id = 0;
  std::string type = "none";  ///< OpenDRIVE lane type keyword (driving, shoulder, sidewalk, ...)
  std::vector<Cubic> widths;  ///< `<width>` entries (s0_m absolute)
  std::vector<Cubic> borders; ///< `<border>` entries, used only when there is no `<width>`
  std::vector<RoadMark> marks;
  std::vector<LaneSpeed> speeds;
  std::optional<int> predecessor;  ///< lane `<link><predecessor id>` (lane in the previous section/road)
  std::optional<int> successor;
  std::string direction;  ///< OpenDRIVE 1.8 @direction: "", standard, reversed, both
  int line = 0;           ///< XML line of the `<lane>` element
};

/// A lane section: [s0_m, s1_m) of its road. `left` holds ids 1, 2, ... (outward), `right` -1, -2, ...
struct LaneSection {
  double s0_m = 0.0;
  double s1_m = 0.0;
  std::vector<Lane> left;
  std::vector<Lane> right;
  Lane center;  ///< id 0: only its road marks matter (the line between left and right lanes)
  int line = 0;

  /// The lane with this id (0 = center), or nullptr.
  const Lane* find(int lane_id) const;
};

enum class ContactPoint { kStart, kEnd };

/// A road's `<predecessor>`/`<successor>` link.
struct RoadLink {
  enum class Type { kRoad, kJunction };
  Type type = Type::kRoad;
  std::string element_id;
  std::optional<ContactPoint> contact;  ///< required for roads, absent for junctions
  int line = 0;
};

struct SpeedRecord {
  double s0_m = 0.0;
  std::optional<double> max_mps;  ///< empty for "no limit" / "undefined"
};

struct Validity {
  int from_lane = 0;
  int to_lane = 0;
};

/// A `<signal>` or a `<signalReference>` (then `is_reference` and `id` is the referenced signal).
struct Signal {
  std::string id;
  bool is_reference = false;
  double s_m = 0.0;
  double t_m = 0.0;
  std::string orientation = "none";  ///< "+", "-", "none"
  bool dynamic = false;
  std::string country;
  std::string type;
  std::string subtype;
  std::string name;
  std::vector<Validity> validity;
  int line = 0;
};

/// An `<object>` (only crosswalks and CARLA "StopLine" objects are converted).
struct Object {
  std::string id;
  std::string type;
  std::string name;
  double s_m = 0.0;
  double t_m = 0.0;
  double hdg_rad = 0.0;  ///< w.r.t. the road reference line heading at s
  double length_m = 0.0;
  double width_m = 0.0;
  std::vector<Eigen::Vector2d> corners_local;  ///< `<cornerLocal u v>` (m, object frame)
  std::vector<Eigen::Vector2d> corners_road;   ///< `<cornerRoad s t>` (m, road frame)
  int line = 0;
};

struct Road {
  std::string id;
  std::string name;
  double length_m = 0.0;
  std::string junction = "-1";  ///< "-1" or the id of the junction this connecting road belongs to
  bool left_hand_traffic = false;  ///< rule="LHT"
  std::optional<RoadLink> predecessor;
  std::optional<RoadLink> successor;
  std::vector<SpeedRecord> speeds;  ///< from `<type><speed>`
  PlanView plan_view;
  std::vector<Cubic> lane_offsets;
  std::vector<LaneSection> sections;
  std::vector<Signal> signals;
  std::vector<Object> objects;
  int line = 0;

  bool is_connecting() const { return junction != "-1"; }
  /// Lateral position t (m, left of the reference line) of the OUTER border of `lane_id` at s inside
  /// section `sec` (lane_id 0 = the lane-offset line). Precondition: the lane exists in that section.
  double border_t(std::size_t sec, int lane_id, double s_m) const;
  /// World point at road coordinates (s, t).
  Eigen::Vector2d world(double s_m, double t_m) const;
  /// Index of the section containing s.
  std::size_t section_at(double s_m) const;
};

struct LaneLink {
  int from_lane = 0;
  int to_lane = 0;
};

struct Connection {
  std::string id;
  std::string incoming_road;
  std::string connecting_road;
  ContactPoint contact = ContactPoint::kStart;
  std::vector<LaneLink> lane_links;
  int line = 0;
};

struct Junction {
  std::string id;
  std::string name;
  std::vector<Connection> connections;
  int line = 0;
};

/// One end of one lane: (road, section index, lane id, which s end).
struct LaneEnd {
  std::string road;
  std::size_t section = 0;
  int lane = 0;
  ContactPoint end = ContactPoint::kStart;
  auto operator<=>(const LaneEnd&) const = default;
};

}  // namespace odr

/// The parsed road network. Roads and junctions are keyed by their OpenDRIVE id.
struct OpenDriveMap {
  std::string file;  ///< path it was read from (for diagnostics and the map name)
  int rev_major = 1;
  int rev_minor = 4;
  std::string geo_reference;
  std::map<std::string, odr::Road> roads;
  std::map<std::string, odr::Junction> junctions;
  /// Resolved lane connectivity: pairs of lane ends that touch (each pair stored once, first < second),
  /// from lane links between sections, road links and junction laneLinks.
  std::vector<std::pair<odr::LaneEnd, odr::LaneEnd>> lane_end_links;
  /// Elements that were read but ignored (e.g. elevation, lane height), as notes.
  std::vector<Diagnostic> ignored;
};

/// Parses and validates an OpenDRIVE file. On failure the result holds every error found (XML syntax with
/// line:column, "not an OpenDRIVE file", missing/invalid attributes, unsupported geometry types, dangling
/// links, boundary gaps > options.max_link_gap_m between linked lanes). On success its diagnostics hold
/// warnings and notes (ignored features).
cf::Result<OpenDriveMap> read_opendrive_file(const std::string& path, const OpenDriveOptions& options);

/// Same, from an in-memory document; `file_name` is only used in diagnostics.
cf::Result<OpenDriveMap> read_opendrive_string(const std::string& xml, const std::string& file_name,
                                               const OpenDriveOptions& options);

/// Samples the network into a scene map (see the id scheme above). Lanes, zones, crosswalks, stop lines
/// and signals are sorted by id; drivable polygons (one CCW polygon per drivable lane and section) follow
/// lane order. Signal states are left empty (unknown): states come from logs.
cf::scene::Map to_scene_map(const OpenDriveMap& odr, const OpenDriveOptions& options);

/// Travel direction of an OpenDRIVE lane: true when it drives along +s (right lanes in right-hand traffic,
/// left lanes in LHT; 1.8 @direction="reversed" flips it).
bool lane_travels_forward(const odr::Road& road, const odr::Lane& lane);

/// The scene id of a lane: "road:<roadId>/sec:<section>/lane:<laneId>".
std::string scene_lane_id(const std::string& road_id, std::size_t section, int lane_id);

}  // namespace cf::io
