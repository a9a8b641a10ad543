#pragma once
// Private helpers of the CommonRoad reader: one parse context per file (line numbers from pugixml byte
// offsets, element paths, strict number parsing, unknown-element counting) and the per-concern parsers.

#include <pugixml.hpp>

#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cf/io/commonroad.hpp"

namespace cf::io::detail {

/// Diagnostics and typed access for one CommonRoad document.
class CrContext {
 public:
  CrContext(std::string file, std::string_view text);

  const std::string& file() const { return file_; }
  int line_of(const pugi::xml_node& n) const;
  /// "/commonRoad/lanelet[@id=3]/leftBound/point[2]": id attributes where present, else a 1-based index
  /// among same-named siblings when there are several.
  std::string path_of(const pugi::xml_node& n) const;
  CrSource source_of(const pugi::xml_node& n) const { return {line_of(n), path_of(n)}; }

  void error(const pugi::xml_node& n, const std::string& message);
  void warning(const pugi::xml_node& n, const std::string& message);
  /// Counts one element of `kind` (reported once per kind by `finish`).
  void unsupported(const pugi::xml_node& n, const std::string& kind);
  /// Counts every child element of `n` whose name is not in `known` as "unknown element <c> in <n>".
  void check_children(const pugi::xml_node& n, std::initializer_list<std::string_view> known);

  bool has_errors() const { return errors_ > 0; }
  /// Errors, or (on success) the one-per-kind warnings, in document order.
  std::vector<Diagnostic> finish(std::map<std::string, CrUnsupported>& unsupported) const;

  // ---- typed access: each reports a problem (error) and returns nullopt, so checking can go on ----
  /// Text of the child element `name` as a finite number; `required` reports a missing child.
  std::optional<double> number(const pugi::xml_node& parent, const char* name, bool required = true);
  std::optional<double> number_text(const pugi::xml_node& n);
  std::optional<std::int64_t> integer_text(const pugi::xml_node& n);
  /// Integer attribute (ids, refs).
  std::optional<std::int64_t> int_attr(const pugi::xml_node& n, const char* attr);
  /// <name><exact>v</exact></name>; an interval (<intervalStart>/<intervalEnd>) gives its midpoint and is
  /// counted as unsupported when `interval_ok` is false.
  std::optional<double> exact_value(const pugi::xml_node& parent, const char* name, bool required,
                                    bool interval_ok = false);
  /// An interval or exact value: (start, end).
  std::optional<std::pair<double, double>> interval_value(const pugi::xml_node& parent, const char* name);
  /// <point><x/><y/>[<z/>]</point>
  std::optional<Eigen::Vector2d> point(const pugi::xml_node& p);
  /// Every <point> child of `parent`.
  std::optional<Polyline2> points(const pugi::xml_node& parent);
  /// <rectangle>, <circle>, <polygon> children of `parent` (a <shape> or a goal <position>).
  std::vector<CrShape> shapes(const pugi::xml_node& parent);
  /// A state (obstacle states, the planning problem's initial state): position point, orientation, time,
  /// optional velocity, acceleration, yawRate.
  std::optional<CrState> state(const pugi::xml_node& s);

 private:
  std::string file_;
  std::vector<std::size_t> newlines_;  // byte offsets of '\n'
  std::vector<std::pair<std::ptrdiff_t, Diagnostic>> diags_;  // (offset, diagnostic)
  std::map<std::string, std::pair<std::ptrdiff_t, CrUnsupported>> unsupported_;
  int errors_ = 0;
};

// Per-concern parsers (commonroad_lanelets.cpp, commonroad_obstacles.cpp, commonroad_traffic.cpp).
CrLanelet parse_lanelet(CrContext& c, const pugi::xml_node& n, bool v2018b);
std::optional<CrObstacle> parse_obstacle(CrContext& c, const pugi::xml_node& n, bool v2018b);
CrPlanningProblem parse_planning_problem(CrContext& c, const pugi::xml_node& n);
CrTrafficSign parse_traffic_sign(CrContext& c, const pugi::xml_node& n);
CrTrafficLight parse_traffic_light(CrContext& c, const pugi::xml_node& n);
CrIntersection parse_intersection(CrContext& c, const pugi::xml_node& n);

// ---- conversion helpers shared by commonroad_convert.cpp ----

/// Lanelet centreline: midpoints of point pairs when both bounds have the same count, else both bounds
/// resampled by arc-length fraction to the larger count; consecutive duplicates dropped.
Polyline2 lanelet_centerline(const CrLanelet& l);
/// Lanelet surface ring (left bound + reversed right bound), duplicates dropped, counter-clockwise; empty
/// when it has fewer than 3 distinct points, zero area or crosses itself. The left / right bound is first
/// moved outwards by `widen_left_m` / `widen_right_m` and both bounds are lengthened at the start / end by
/// `extend_back_m` / `extend_ahead_m` along their end tangents (to close the centimetre gaps between
/// digitised neighbours and the notches at widened joints, see docs/commonroad.md).
std::vector<Eigen::Vector2d> lanelet_ring(const CrLanelet& l, double widen_left_m = 0.0, double widen_right_m = 0.0,
                                          double extend_back_m = 0.0, double extend_ahead_m = 0.0);
/// How far a lanelet's surface is widened towards an adjacent lanelet for the drivable area (m).
inline constexpr double kNeighbourGapCloseM = 0.05;
/// Consecutive duplicates dropped.
Polyline2 dedupe(const Polyline2& p);
/// Speed limit (m/s) of a traffic sign for the scenario's country, if it has one.
std::optional<double> sign_speed_limit_mps(const CrTrafficSign& s, const std::string& country);
/// "stop", "yield" or "" for a sign.
std::string sign_stop_kind(const CrTrafficSign& s, const std::string& country);
/// Box (centre offset in the local frame, length, width) that bounds the union of an obstacle's shapes.
struct LocalBox {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double length_m = 0.0, width_m = 0.0;
};
LocalBox bounding_box(const std::vector<CrShape>& shapes);

}  // namespace cf::io::detail
