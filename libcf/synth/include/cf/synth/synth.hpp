#pragma once
// cf::synth — scene synthesis with SUMO (docs/sumo.md). The only module that links libsumo.
//
// One call of `synthesize` = one SUMO run, in-process through libsumo:
//   1. network: netgenerate (grid/spider with traffic lights, turn lanes, sidewalks and crossings), a given
//      .net.xml, or an OpenDRIVE .xodr imported with netconvert (original names kept, see docs/sumo.md);
//   2. demand: randomTrips.py for vehicles, cyclists and pedestrians (seeded);
//   3. simulation at 0.1 s steps; every `interval_s` after `warmup_s` one or more vehicles become ego and a
//      cfgen scene is built from what libsumo reported (box centres, headings, 0-4 s futures, signal states).
// All intermediate files live in a private temporary directory that is removed before returning.
//
// libsumo is one simulation per process (static API): calls of `synthesize` must be strictly sequential
// (each closes its simulation before returning). Calling it from two threads at once is a bug; a second
// concurrent call fails with a diagnostic instead of corrupting the first.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "cf/base/result.hpp"
#include "cf/scene/scene.hpp"

namespace cf::synth {

/// Where the road network comes from.
enum class NetSource {
  kGrid,      ///< netgenerate --grid (3x3 blocks of 150 m, 2 lanes + 1 left-turn lane, signals on inner nodes)
  kSpider,    ///< netgenerate --spider (5 arms, 3 circles, signals on inner nodes)
  kNetFile,   ///< a SUMO .net.xml file
  kOpenDrive  ///< an OpenDRIVE .xodr file, imported with netconvert (--output.original-names)
};

/// Options of one synthesis run. Times in seconds (converted to integer microseconds internally).
struct SynthOptions {
  NetSource net = NetSource::kGrid;
  std::string net_file;            ///< path of the .net.xml / .xodr (kNetFile, kOpenDrive)
  std::uint64_t seed = 1;          ///< seeds netgenerate, randomTrips, SUMO and the ego choice
  int scenes = 10;                 ///< scenes to produce (the run stops once this many were built)
  /// Demand density multiplier: 1.0 = 1.25 vehicles/s, 0.67 pedestrians/s, 0.2 cyclists/s inserted.
  double density = 1.0;
  /// Seconds of demand generated (departures in [0, duration)); 0 = just enough for `scenes`.
  double duration_s = 0.0;
  double warmup_s = 20.0;          ///< first decision time (s of simulation time)
  double interval_s = 5.0;         ///< time between decision times (s), multiple of 0.1 s
  int egos_per_decision = 1;       ///< egos chosen automatically per decision time
  /// Explicit ego vehicle ids (replaces the automatic choice). Each must be a vehicle of the demand.
  std::vector<std::string> ego_ids;
  double crop_radius_m = 80.0;     ///< map elements and agents kept around the ego at t0
  bool pedestrians = true;
  bool cyclists = true;
  /// SUMO_HOME (tools, typemaps). Empty: $SUMO_HOME, else /usr/share/sumo.
  std::string sumo_home;
  /// Python interpreter running randomTrips.py. Empty: /usr/bin/python3.
  std::string python;
  /// Directory for the temporary work directory. Empty: $TMPDIR, else /tmp.
  std::string tmp_root;
  /// Called after every simulation step with the simulation time in microseconds, while the simulation
  /// is live (so `cf::synth::probe` queries may be used). For tests and diagnostics; may be empty.
  std::function<void(std::int64_t sim_time_us)> on_step;
  /// Called once, before the first scene, with the whole network's map: every lane, drivable polygon, zone,
  /// crosswalk, stop line and signal (signals without states), exactly as the per-scene crops copy them, so
  /// that each scene's map is a selection of it (cf::io::MapSelector; `cfgen synth` writes it as the shared
  /// map of the scenes). May be empty.
  std::function<void(const scene::Map& network)> on_network_map;
};

/// Counts of one run (deterministic for a seed).
struct SynthSummary {
  std::string net_name;            ///< e.g. "grid", or the input file's stem
  std::string sumo_version;        ///< libsumo's version string
  int scenes = 0;                  ///< scenes handed to the sink
  int decision_times = 0;
  std::int64_t simulated_us = 0;   ///< simulated time
  int vehicles = 0;                ///< vehicles (incl. cyclists) that took part
  int cyclists = 0;
  int pedestrians = 0;
  int lanes = 0;                   ///< lanes of the whole network
  int traffic_lights = 0;
  int xodr_marked_lanes = 0;       ///< .xodr input: lanes whose markings come from the file's road marks
  int xodr_lane_change_restrictions = 0;  ///< .xodr input: lane sides SUMO may not change across (solid marks)
  std::vector<Diagnostic> warnings;  ///< e.g. fewer scenes than requested
};

/// Receives every scene as soon as it is complete (at t0 + 4 s of simulation time), in order of decision
/// time, then ego id. Throwing from the sink aborts the run (the simulation is closed, the exception
/// propagates).
using SceneSink = std::function<void(scene::Scene&& scene)>;

/// Runs one synthesis. Returns the summary, or diagnostics naming what is wrong: a missing SUMO tool
/// (netgenerate, netconvert, python, randomTrips.py), an unreadable or invalid network file (file, line,
/// column), a failed tool run (its last output lines), an ego id that is not in the demand.
/// Scenes: source "sumo", frame = SUMO's Cartesian x/y (metres, x east, y north), yaw CCW from +x.
cf::Result<SynthSummary> synthesize(const SynthOptions& options, const SceneSink& sink);

// ---------------------------------------------------------------------------------------------------------
// Conventions (exposed for tests and readers; see docs/sumo.md)

/// SUMO reports the FRONT-BUMPER midpoint and a compass angle (degrees, 0 = north, clockwise). Returns the
/// box centre and the scene's yaw (radians, CCW from +x, wrapped to (-pi, pi]) for a box of `length_m`.
Pose2 front_bumper_to_center(double x_m, double y_m, double angle_deg, double length_m);

/// Maps one character of a SUMO traffic-light state string (rRyYgGuosO) to a scene signal state:
/// G/g green (g: green without priority); y/Y yellow; r/R red; u (red+yellow, still stop) red;
/// s (stop, then go like a stop sign) red; o (off, blinking) and O (off) off; anything else unknown.
scene::SignalState signal_state_from_sumo(char c);

/// Combines the states of several links of one lane into the lane's state: the most restrictive wins
/// (red > yellow > unknown > off > green). Empty input gives kUnknown.
scene::SignalState combine_link_states(const std::vector<scene::SignalState>& states);

}  // namespace cf::synth
