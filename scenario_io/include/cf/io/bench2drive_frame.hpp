#pragma once
// cf::io — one Bench2Drive annotation frame (`anno/NNNNN.json.gz`), converted to the scene frame.
//
// Conventions (docs/bench2drive.md, ../shared/formats/bench2drive.md §2.1):
//  * CARLA world is left-handed: x east, y SOUTH, z up; angles in degrees, yaw clockwise seen from above.
//  * The scene frame is right-handed: x east, y north, z up; angles in radians, yaw counter-clockwise.
//  * Points: (x, y, z) -> (x, -y, z).  Rotations `[pitch, roll, yaw]` (deg, the writer's order) ->
//    roll_rh = roll, pitch_rh = -pitch, yaw_rh = -yaw (rad).  Any 4x4 transform T -> L*T*L, L = diag(1,-1,1,1).
//  * `extent` holds HALF sizes; `theta` is the compass (0 = north): yaw_rh = pi/2 - theta.
//  * The top-level `x`, `y` are GNSS, mounted 1.4 m behind the ego actor origin.
// Every value in the structs below is already in the scene frame (SI units, radians).

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cf/base/pose.hpp"
#include "cf/base/result.hpp"
#include "cf/scene/scene.hpp"

namespace cf::io {

// ---------------------------------------------------------------------------------------------------------
// Frame conventions (pure functions; each is unit-tested with a hand-computed example)

/// Frame period of Bench2Drive logs: 10 Hz, so t_us = frame index * 100000.
inline constexpr std::int64_t kBench2DriveFrameUs = 100'000;
/// The GNSS antenna sits this far behind the ego actor origin, along the ego x axis (m).
inline constexpr double kBench2DriveGnssBackM = 1.4;

/// Roll, pitch, yaw of a right-handed rotation R = Rz(yaw) * Ry(pitch) * Rx(roll), radians.
struct EulerRad {
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
};

/// CARLA world point (m) -> scene point (m): (x, y, z) -> (x, -y, z).
Eigen::Vector3d carla_to_scene_point(const Eigen::Vector3d& p_carla);

/// CARLA `rotation` array [pitch, roll, yaw] in DEGREES -> scene angles in radians
/// (roll kept, pitch and yaw negated; yaw wrapped to (-pi, pi]).
EulerRad carla_to_scene_rotation(const Eigen::Vector3d& pitch_roll_yaw_deg);

/// CARLA actor-to-world matrix for `location` (m) and `rotation` [pitch, roll, yaw] (deg), in CARLA's
/// left-handed frame (CARLA `Transform.get_matrix()`, Bench2Drive `tools/utils.py get_matrix`).
Eigen::Matrix4d carla_actor_matrix(const Eigen::Vector3d& location_m, const Eigen::Vector3d& pitch_roll_yaw_deg);

/// Any CARLA 4x4 transform (actor->world, world2*, cam2ego, ...) -> the same transform in the scene frame:
/// L * T * L with L = diag(1, -1, 1, 1).
Eigen::Matrix4d carla_to_scene_transform(const Eigen::Matrix4d& t_carla);

/// Right-handed rotation matrix Rz(yaw) * Ry(pitch) * Rx(roll).
Eigen::Matrix3d scene_rotation_matrix(const EulerRad& e);

/// Ego yaw in the scene frame (rad, (-pi, pi]) from the IMU compass `theta` (rad, 0 = north = -y_CARLA):
/// yaw = pi/2 - theta.
double theta_to_scene_yaw(double theta_rad);

/// Yaw (scene frame, rad) of the actor whose `world2*` matrix (CARLA frame, as stored) is given: the yaw of
/// inv(world2actor). Used for static vehicles (quirk Q5), whose `rotation` field is not trusted.
double scene_yaw_from_world2actor(const Eigen::Matrix4d& world2actor_carla);

/// Ego actor origin (scene frame, m) from the GNSS position (scene frame, m) and the ego yaw (scene frame,
/// rad): origin = gnss + 1.4 m * (cos yaw, sin yaw).
Eigen::Vector2d gnss_to_actor_origin(const Eigen::Vector2d& gnss_scene, double yaw_rad);

/// Footprint rectangle (scene frame, counter-clockwise, 4 vertices) of a box with CENTRE `center_scene`
/// (m), heading `yaw_rad` (scene frame) and HALF extents `half_extent_m` (x along the heading, y across).
Polygon2 box_footprint(const Eigen::Vector2d& center_scene, double yaw_rad, const Eigen::Vector2d& half_extent_m);

/// CARLA RoadOption integer -> scene route command ("left", "right", "straight", "follow", "change_left",
/// "change_right"); nullopt for VOID (-1) and unknown values.
std::optional<std::string> road_option_to_command(int road_option);

// ---------------------------------------------------------------------------------------------------------
// Parsed frame

enum class Bench2DriveKind {
  kEgo,            ///< class "ego_vehicle" (always bounding_boxes[0])
  kVehicle,        ///< class "vehicle", state "dynamic"
  kStaticVehicle,  ///< class "vehicle", state "static" (parked props, quirk Q5)
  kWalker,         ///< class "walker"
  kTrafficLight,   ///< class "traffic_light"
  kTrafficSign,    ///< class "traffic_sign" with a trigger volume (stop, yield, speed limit)
  kProp,           ///< class "traffic_sign" without a trigger volume (cones, warning signs, debris)
};

/// A trigger volume (lights, stop/yield signs) in the scene frame.
struct Bench2DriveTrigger {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  ///< m, scene frame
  double yaw_rad = 0.0;                              ///< local x axis (along the controlled lane)
  Eigen::Vector2d half_extent_m = Eigen::Vector2d::Zero();
  Polygon2 polygon;  ///< the rectangle, counter-clockwise
};

/// One element of `bounding_boxes`, converted to the scene frame.
struct Bench2DriveObject {
  std::string id;       ///< actor id, stable across the frames of a clip
  Bench2DriveKind kind = Bench2DriveKind::kVehicle;
  std::string type_id;  ///< blueprint, mesh path (static vehicles) or sign type ("traffic.stop")
  std::string base_type;  ///< "car", "bicycle", ... when present
  Eigen::Vector3d location = Eigen::Vector3d::Zero();  ///< actor origin (lights/signs: level box), m
  Eigen::Vector3d center = Eigen::Vector3d::Zero();    ///< box centre, m
  EulerRad rotation;
  double yaw_rad = 0.0;  ///< heading used for the footprint (static vehicles: from inv(world2vehicle))
  Eigen::Vector3d half_extent_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d bbx_loc_m = Eigen::Vector3d::Zero();  ///< box offset in the actor frame (x fwd, y LEFT)
  std::optional<double> speed_mps;  ///< signed forward speed; missing when null/NaN (walkers: always missing)
  std::optional<double> brake;      ///< [0, 1]; missing when NaN
  // traffic lights / signs
  scene::SignalState light_state = scene::SignalState::kUnknown;
  bool affects_ego = false;
  std::optional<Bench2DriveTrigger> trigger;
  /// JSON pointer of this element (e.g. "/bounding_boxes/3"), for diagnostics.
  std::string pointer;
};

/// A route node of the anno file (`x_command_near`, ...), scene frame.
struct Bench2DriveRouteNode {
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();
  int road_option = -1;  ///< CARLA RoadOption integer
};

/// One annotation frame, everything converted to the scene frame.
struct Bench2DriveFrame {
  int index = 0;             ///< frame number (file name)
  std::int64_t t_us = 0;     ///< index * 100000
  Eigen::Vector2d gnss_xy = Eigen::Vector2d::Zero();  ///< `x`, `y` (GNSS, 1.4 m behind the ego origin)
  std::optional<double> theta_rad;  ///< compass; missing when NaN
  std::optional<double> speed_mps;  ///< speedometer; missing when null/NaN
  Bench2DriveRouteNode command_near;
  Bench2DriveRouteNode command_far;
  std::optional<Eigen::Vector3d> acceleration_mps2;       ///< IMU, converted: (ax, -ay, az)
  std::optional<Eigen::Vector3d> angular_velocity_radps;  ///< IMU, converted: (-wx, wy, -wz)
  std::vector<Bench2DriveObject> objects;                 ///< objects[0] is the ego, then file order

  const Bench2DriveObject& ego() const { return objects.front(); }
};

/// Parses one frame from its (decompressed) text. Accepts exactly the JSON Python's `json.dump` writes,
/// including the bare tokens `NaN`, `Infinity` and `-Infinity` outside strings; everything else that is not
/// strict JSON (single quotes, trailing commas, comments, `nan`, ...) is an error located by line:column.
/// Schema errors name the JSON pointer. NaN/null in optional numeric fields (speed, brake, theta, ...)
/// become "missing" with a warning; NaN in geometry is an error. `file` is only used in diagnostics.
Result<Bench2DriveFrame> parse_bench2drive_frame(std::string_view text, const std::string& file, int index);

/// Reads and parses one frame file: `.json.gz` (gzip, must be complete and pass its CRC) or plain `.json`.
Result<Bench2DriveFrame> read_bench2drive_frame_file(const std::string& path, int index);

/// Reads a whole file, gunzipping it when it starts with the gzip magic bytes (a `.gz` name without them
/// is an error). Truncated or corrupt gzip data is an error naming the file.
Result<std::string> read_maybe_gzip_file(const std::string& path);

}  // namespace cf::io
