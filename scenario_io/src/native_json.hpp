#pragma once
// Private helpers of the native JSON readers/writers: a diagnostic collector that resolves JSON pointers to
// line:column once at the end, typed getters that report wrong types and keep going, and the writer's
// pretty printer.

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cf/base/diagnostic.hpp"
#include "cf/base/pose.hpp"
#include "cf/scene/scene.hpp"

namespace cf::io::detail {

using Json = nlohmann::json;
using KeyTable = std::map<std::string, std::map<std::string, bool>>;

/// Collects problems for one document. Positions are resolved in `finish` (one scan of the text).
class Collector {
 public:
  Collector(std::string_view text, std::string file_name, const KeyTable& keys)
      : text_(text), file_(std::move(file_name)), keys_(keys) {}

  /// Records an error at the value `pointer` (or at its key when `at_key`).
  void error(const std::string& pointer, std::string message, bool at_key = false);
  bool has_errors() const { return !pending_.empty(); }
  std::size_t error_count() const { return pending_.size(); }
  /// Positioned, sorted and capped diagnostics.
  std::vector<Diagnostic> finish() const;

  /// Parses the text; on a syntax error (or a non-finite number) records it and returns nullopt.
  std::optional<Json> parse();

  // ---- typed access (each reports a problem and returns a fallback, so checking can continue) ----

  /// Checks that `j` is an object of type `type` (a key of the key table): reports unknown keys (with a
  /// suggestion) and missing required keys. Returns false when `j` is not an object.
  bool object(const Json& j, const std::string& ptr, const std::string& type);
  /// The member `key` of an object, or nullptr when absent or `j` is not an object.
  static const Json* member(const Json& j, const std::string& key);

  std::optional<double> number(const Json& j, const std::string& ptr);
  std::optional<std::int64_t> integer(const Json& j, const std::string& ptr);
  std::optional<std::string> string(const Json& j, const std::string& ptr);
  std::optional<bool> boolean(const Json& j, const std::string& ptr);
  /// An array; reports a wrong type and returns nullptr.
  const Json* array(const Json& j, const std::string& ptr);
  std::optional<Eigen::Vector2d> point(const Json& j, const std::string& ptr);
  std::optional<Pose2> pose(const Json& j, const std::string& ptr);
  /// A polyline with at least `min_points` points and no zero-length segment.
  std::optional<Polyline2> polyline(const Json& j, const std::string& ptr, std::size_t min_points);
  /// A polygon ring: >= 3 points, not closed, no repeated consecutive points, non-zero area, simple.
  /// Oriented counter-clockwise (`ccw`) or clockwise on return.
  std::optional<Polygon2> ring(const Json& j, const std::string& ptr, bool ccw);
  std::vector<std::string> string_array(const Json& j, const std::string& ptr);

  // Member shortcuts: absent -> fallback (required-ness is checked by `object`).
  double number_or(const Json& obj, const std::string& ptr, const char* key, double fallback);
  std::int64_t integer_or(const Json& obj, const std::string& ptr, const char* key, std::int64_t fallback);
  std::string string_or(const Json& obj, const std::string& ptr, const char* key, std::string fallback);
  bool boolean_or(const Json& obj, const std::string& ptr, const char* key, bool fallback);

  /// Reports `value <= 0` as "must be > 0".
  void require_positive(double value, const std::string& ptr);

 private:
  /// A JSON array of exactly `n` numbers, described as `shape` in the messages ("point [x_m, y_m]").
  std::optional<std::vector<double>> numbers(const Json& j, const std::string& ptr, const char* shape, std::size_t n);
  /// The points of an array, each malformed one reported: `points` holds the well-formed points before the
  /// first malformed one, `complete` whether there was none (false too when `j` is not an array).
  struct PointList {
    std::vector<Eigen::Vector2d> points;
    bool complete = true;
  };
  PointList point_list(const Json& j, const std::string& ptr);

  struct Pending {
    std::string pointer;
    std::string message;
    bool at_key = false;
  };
  std::string_view text_;
  std::string file_;
  const KeyTable& keys_;
  std::vector<Pending> pending_;
  std::optional<Diagnostic> syntax_;  ///< a syntax error already positioned
};

/// `ptr + "/" + escaped(key)`.
std::string child(const std::string& ptr, std::string_view key);
std::string child(const std::string& ptr, std::size_t index);

/// Wraps yaw into (-pi, pi] only when outside (so already wrapped values stay bit-identical).
double normalise_yaw(double yaw_rad);

/// Pretty-prints JSON deterministically: objects one member per line, arrays of scalars on one line,
/// two-space indentation, numbers as nlohmann::json dumps them (shortest round trip), trailing newline.
std::string pretty(const nlohmann::ordered_json& j);

nlohmann::ordered_json point_json(const Eigen::Vector2d& p);
/// The members of an embedded map, in the writer's order (native_scene_writer.cpp).
nlohmann::ordered_json map_json(const cf::scene::Map& m);
nlohmann::ordered_json pose_json(const Pose2& p);

}  // namespace cf::io::detail
