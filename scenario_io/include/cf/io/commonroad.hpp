#pragma once
// cf::io — CommonRoad XML scenarios (format versions 2018b and 2020a) -> cf::scene::Scene, one scene per
// ego and decision time, streamed. Format reference: ../shared/formats/commonroad.md; decisions:
// docs/commonroad.md.
//
// Two stages:
//  1. `parse_commonroad` / `read_commonroad_file`: the XML into `CommonRoadScenario` (plain structs, the
//     file's own frame and integer time steps). Malformed input is an error naming file:line and the
//     element path (`/commonRoad/lanelet[@id=3]/leftBound/point[2]/x`); elements the reader does not know or
//     does not convert are counted per kind and reported once per kind as a warning (never dropped silently).
//  2. `CommonRoadConverter::convert_file`: the parsed scenario into native scenes.
//     * Frame: CommonRoad's plane is right-handed metres, orientation CCW from +x: used as is.
//     * Time: step k is at k * timeStepSize; a scene's t0_us is its decision step's time.
//     * Egos (`CommonRoadOptions::ego`): by default each planning problem's initial state, with the recorded
//       track of the dynamic obstacle that stands at that state (when one does); when no planning problem
//       yields a decision time, every dynamic obstacle in turn (a note says so). `kAll`: every dynamic
//       obstacle; `kIds`: the listed obstacles / planning problems.
//     * Decision steps: multiples of `every_n_steps` where the ego's track holds 1.5 s of history and 4.0 s
//       of future (both can be lifted with require_full_history/future = false).
//     * Ego history: t = -1.5, -1.0, -0.5, 0 s (2 Hz, linear interpolation between steps when 0.5 s is not a
//       whole number of steps); expert future: every recorded state in (0, 4.0 s].
//     * Agents: every other obstacle present at t0, box-centre states from -1.5 s to 4.0 s at the file's
//       rate; tracks ending early are extended by a constant-velocity prediction (`predicted`).
//     * Map: lanelets -> lanes (markings, topology, neighbours with direction, speed limits from signs),
//       drivable polygons (every lanelet but sidewalks, crosswalks and bicycle lanes), crosswalk lanelets ->
//       crosswalks, stop lines (points, or the lanelet end), signals with their states over the window,
//       intersections -> junction zones and turn directions; cropped to `map_radius_m` around the ego.
//     * Route: the lanelets the ego's recorded future traverses (see docs/commonroad.md).

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cf/base/diagnostic.hpp"
#include "cf/base/pose.hpp"
#include "cf/base/result.hpp"
#include "cf/scene/scene.hpp"

namespace cf::io {

// ---------------------------------------------------------------------------------------------------------
// Parsed scenario (the file's frame, integer time steps, ids as in the file)

/// Where an element was found, for diagnostics after parsing.
struct CrSource {
  int line = 0;
  std::string path;  ///< element path, e.g. /commonRoad/lanelet[@id=3]
};

/// A lanelet bound: points in the driving direction, with its line marking ("" when absent).
struct CrBound {
  Polyline2 points;
  std::string marking;  ///< dashed, solid, broad_dashed, broad_solid, no_marking, unknown, ... or ""
};

struct CrAdjacent {
  std::int64_t ref = 0;
  bool same_direction = true;
};

struct CrStopLine {
  Polyline2 points;  ///< 0 or 2 points; empty = at the lanelet end (last left and last right bound points)
  std::string marking;
  std::vector<std::int64_t> sign_refs;
  std::vector<std::int64_t> light_refs;
};

struct CrLanelet {
  std::int64_t id = 0;
  CrBound left, right;
  std::vector<std::int64_t> predecessors, successors;
  std::optional<CrAdjacent> adjacent_left, adjacent_right;
  std::optional<CrStopLine> stop_line;
  std::vector<std::string> types;               ///< laneletType values (2020a); empty in 2018b
  std::vector<std::string> user_one_way, user_bidirectional;
  std::vector<std::int64_t> sign_refs, light_refs;
  std::optional<double> speed_limit_mps;        ///< 2018b <speedLimit>
  CrSource source;

  bool has_type(std::string_view t) const;
};

struct CrTrafficSignElement {
  std::string sign_id;  ///< country code, e.g. "R2-1" (US speed limit), "206" (DE stop)
  std::vector<std::string> additional_values;
};

struct CrTrafficSign {
  std::int64_t id = 0;
  std::vector<CrTrafficSignElement> elements;
  std::optional<Eigen::Vector2d> position;
  bool is_virtual = false;
  CrSource source;
};

struct CrCycleElement {
  std::int64_t duration_steps = 0;
  std::string color;  ///< red, redYellow, green, yellow, inactive
};

struct CrTrafficLight {
  std::int64_t id = 0;
  std::vector<CrCycleElement> cycle;
  std::int64_t time_offset_steps = 0;
  std::optional<Eigen::Vector2d> position;
  std::string direction = "all";
  bool active = true;
  CrSource source;
};

/// State of a traffic light at step k, as commonroad-io's `get_state_at_time_step`: p = (k - offset) mod
/// (sum of durations), non-negative; the cycle element whose cumulative interval contains p. Colours:
/// green -> kGreen, yellow -> kYellow, red and redYellow -> kRed (redYellow still forbids entering),
/// inactive -> kOff; an inactive light (`active` false) is kOff at every step.
scene::SignalState traffic_light_state(const CrTrafficLight& light, std::int64_t step);

struct CrIncoming {
  std::int64_t id = 0;
  std::vector<std::int64_t> incoming_lanelets, successors_right, successors_straight, successors_left;
  std::optional<std::int64_t> is_left_of;
};

struct CrIntersection {
  std::int64_t id = 0;
  std::vector<CrIncoming> incomings;
  std::vector<std::int64_t> crossing_lanelets;
  CrSource source;
};

/// One shape of an obstacle, in the obstacle's local frame (x along its orientation).
struct CrShape {
  enum class Kind { kRectangle, kCircle, kPolygon };
  Kind kind = Kind::kRectangle;
  double length_m = 0.0, width_m = 0.0;  ///< rectangle: full sizes
  double orientation_rad = 0.0;          ///< rectangle: rotation in the local frame
  double radius_m = 0.0;                 ///< circle
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  std::vector<Eigen::Vector2d> vertices;  ///< polygon
};

/// An exact state (obstacle states, the planning problem's initial state).
struct CrState {
  std::int64_t step = 0;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  double orientation_rad = 0.0;
  std::optional<double> velocity_mps, acceleration_mps2, yaw_rate_radps;
};

struct CrObstacle {
  std::int64_t id = 0;
  bool is_dynamic = true;
  std::string type;               ///< car, truck, pedestrian, parkedVehicle, ...
  std::vector<CrShape> shapes;    ///< union
  std::vector<CrState> states;    ///< initial state first, then the trajectory; steps strictly increasing
  CrSource source;

  std::int64_t first_step() const { return states.front().step; }
  std::int64_t last_step() const { return states.back().step; }
};

struct CrGoal {
  std::optional<std::int64_t> time_start, time_end;  ///< steps
  std::vector<std::int64_t> lanelets;                ///< <position><lanelet ref>
  std::vector<CrShape> shapes;                       ///< <position> shapes, in the WORLD frame (centre = position)
};

struct CrPlanningProblem {
  std::int64_t id = 0;
  CrState initial;
  std::vector<CrGoal> goals;
  CrSource source;
};

/// Elements counted per kind ("unknown element <foo> in <lanelet>", "occupancySet (not converted)", ...).
struct CrUnsupported {
  std::int64_t count = 0;
  int first_line = 0;
  std::string first_path;
};

struct CommonRoadScenario {
  std::string file;
  std::string version;        ///< "2018b" or "2020a"
  std::string benchmark_id;
  std::string country;        ///< from the benchmark id ("USA", "DEU", ...), "" when unknown
  double time_step_s = 0.1;
  std::int64_t step_us = 100'000;  ///< round(timeStepSize * 1e6)
  std::vector<std::string> tags;
  std::vector<CrLanelet> lanelets;           ///< sorted by id
  std::vector<CrTrafficSign> signs;          ///< sorted by id
  std::vector<CrTrafficLight> lights;        ///< sorted by id
  std::vector<CrIntersection> intersections; ///< sorted by id
  std::vector<CrObstacle> obstacles;         ///< sorted by id
  std::vector<CrPlanningProblem> planning_problems;  ///< sorted by id
  std::map<std::string, CrUnsupported> unsupported;  ///< by kind

  const CrLanelet* find_lanelet(std::int64_t id) const;
  const CrObstacle* find_obstacle(std::int64_t id) const;
  /// First and last time step of any obstacle state or planning problem (0, 0 when none).
  std::pair<std::int64_t, std::int64_t> step_span() const;
};

/// Parses CommonRoad XML text. Errors (all of them, up to a cap) name `file`, the line and the element
/// path; on success the diagnostics hold one warning per unsupported kind.
Result<CommonRoadScenario> parse_commonroad(std::string_view text, const std::string& file);
/// Reads and parses a file ("cannot open file" when it cannot be read).
Result<CommonRoadScenario> read_commonroad_file(const std::string& path);
/// True when the file's first element is <commonRoad> (a cheap sniff of the first bytes).
bool looks_like_commonroad_file(const std::string& path);

// ---------------------------------------------------------------------------------------------------------
// Conversion

/// The whole lanelet network as a native map (no crop, signals without states); stop-line and signal ids
/// as in the scenes. Conversion notes (bounds that cannot be used, ...) go to `notes`.
scene::Map commonroad_map(const CommonRoadScenario& sc, std::vector<Diagnostic>* notes = nullptr);

struct CommonRoadOptions {
  enum class EgoMode {
    kAuto,  ///< planning problems; every dynamic obstacle when they give no decision time
    kAll,   ///< every dynamic obstacle
    kIds,   ///< `ego_ids` (dynamic obstacle or planning problem ids)
  };
  EgoMode ego = EgoMode::kAuto;
  std::vector<std::int64_t> ego_ids;
  /// A decision time at every step that is a multiple of this. >= 1.
  int every_n_steps = 1;
  bool require_full_history = true;  ///< 1.5 s of the ego's track before t0, else "insufficient_history"
  bool require_full_future = true;   ///< 4.0 s after t0, else "insufficient_future"
  double map_radius_m = 150.0;       ///< crop radius around the ego centre
  /// Footprint of a planning-problem ego without a matching obstacle (CommonRoad vehicle model 2, BMW 320i).
  double default_ego_length_m = 4.508;
  double default_ego_width_m = 1.610;
  /// A dynamic obstacle "is" the planning problem's ego when it stands within these of its initial state.
  double ego_match_distance_m = 1.0;
  double ego_match_heading_rad = 0.35;
  bool strict = false;  ///< stop at the first error
};

struct CommonRoadStats {
  std::int64_t files = 0;
  std::int64_t egos = 0;            ///< ego tracks considered
  std::int64_t decision_steps = 0;  ///< candidate steps (multiples of every_n_steps on an ego's track)
  std::int64_t converted = 0;
  std::int64_t errors = 0;
  std::int64_t warnings = 0;
  std::int64_t ego_fallbacks = 0;   ///< files where kAuto fell back to every dynamic obstacle
  std::map<std::string, std::int64_t> skipped;  ///< insufficient_history, insufficient_future
};

using CommonRoadSceneSink = std::function<bool(scene::Scene&&)>;
using CommonRoadDiagnosticSink = std::function<void(const Diagnostic&)>;

/// Converts CommonRoad files into scenes, one file at a time (nothing is kept across files).
class CommonRoadConverter {
 public:
  explicit CommonRoadConverter(CommonRoadOptions options = {});
  ~CommonRoadConverter();
  CommonRoadConverter(const CommonRoadConverter&) = delete;
  CommonRoadConverter& operator=(const CommonRoadConverter&) = delete;

  /// Reads, parses and converts one file. Scenes come in the order of their file names
  /// (`commonroad_scene_file_name`); return false from `on_scene` to stop. Returns false when the file
  /// could not be parsed or an error stopped it.
  bool convert_file(const std::string& path, const CommonRoadSceneSink& on_scene,
                    const CommonRoadDiagnosticSink& on_diagnostic);
  /// The same on an already parsed scenario.
  bool convert(const CommonRoadScenario& sc, const CommonRoadSceneSink& on_scene,
               const CommonRoadDiagnosticSink& on_diagnostic);

  const CommonRoadStats& stats() const;
  const CommonRoadOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Scene id of ego `ego_id` at step `step` of a file whose name stem is `stem`: "<stem>_<ego>_<NNNNN>".
std::string commonroad_scene_id(const std::string& stem, const std::string& ego_id, std::int64_t step);
/// Relative output path of that scene for `cfgen convert`: "<stem>/<ego>_<NNNNN>.json". Sorting these
/// paths as strings gives the converter's emission order (files by "<stem>/", then scenes by name).
std::string commonroad_scene_file_name(const std::string& stem, const std::string& ego_id, std::int64_t step);

}  // namespace cf::io
