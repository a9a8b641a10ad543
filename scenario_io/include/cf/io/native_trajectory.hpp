#pragma once
// The trajectory format `cfgen.trajectory` version 1 (docs/scene-format.md, schemas/trajectory.schema.json):
// an ego reference-point trajectory proposed for a scene, e.g. for `cfgen check`.

#include <map>
#include <string>
#include <string_view>

#include "cf/base/result.hpp"
#include "cf/scene/scene.hpp"

namespace cf::io {

/// Frame a trajectory file's poses are given in.
enum class TrajectoryFrame {
  kWorld,  ///< the scene's world frame
  kEgo,    ///< x forward, y left of the ego reference pose at t0 (the last ego history sample)
};

/// A trajectory file as written: poses in `frame`, times relative to t0 (first t_us == 0).
struct TrajectoryFile {
  TrajectoryFrame frame = TrajectoryFrame::kWorld;
  cf::scene::Trajectory trajectory;  ///< ego reference point; t_us strictly increasing from 0
};

/// Parses and validates a `cfgen.trajectory` document without a scene (same diagnostics conventions as
/// read_scene_json: every problem, `file:line:column: /pointer: message`, no partial result).
cf::Result<TrajectoryFile> read_trajectory_json(std::string_view text, const std::string& file_name);

/// Converts a trajectory file's poses into the scene's world frame. kEgo poses are transformed by the ego
/// reference pose at t0 (`scene.ego.current().pose`): position rotated by its yaw and translated, yaw added
/// and wrapped to (-pi, pi]. Speeds and times are unchanged. Precondition: scene.ego.history is not empty.
cf::scene::Trajectory to_world_frame(const TrajectoryFile& file, const cf::scene::Scene& scene);

/// Reads a `cfgen.trajectory` file and returns the ego reference-point trajectory in the world frame of
/// `scene` (see to_world_frame). A missing or unreadable file is one diagnostic.
cf::Result<cf::scene::Trajectory> read_trajectory_file(const std::string& path, const cf::scene::Scene& scene);

/// Writes a world-frame trajectory as a `cfgen.trajectory` document (frame "world"; deterministic, fixed
/// key order, shortest round-trip numbers). Precondition: the trajectory's first t_us is 0 and times
/// increase (what read_trajectory_json accepts).
std::string write_trajectory_json(const cf::scene::Trajectory& trajectory);

/// The object keys read_trajectory_json accepts ("Trajectory" -> key -> required), mirrored by
/// schemas/trajectory.schema.json.
const std::map<std::string, std::map<std::string, bool>>& native_trajectory_key_table();

}  // namespace cf::io
