#pragma once
// Rigid motions of whole scenes (rotation about the origin, then translation), e.g. to check that labels do
// not depend on where a scene lies (docs/rules.md, "Invariance").

#include "cf/scene/scene.hpp"

namespace cf::scene {

/// p -> R(angle_rad) p + translation_m; headings turn by angle_rad (wrapped to (-pi, pi]).
struct RigidTransform2 {
  double angle_rad = 0.0;
  Eigen::Vector2d translation_m = Eigen::Vector2d::Zero();

  Eigen::Vector2d apply(const Eigen::Vector2d& p) const;
  double apply_yaw(double yaw_rad) const;
  Pose2 apply(const Pose2& p) const { return Pose2{apply(p.position), apply_yaw(p.yaw_rad)}; }
};

/// The scene moved rigidly: every coordinate (ego history and expert future, route, lanes and their
/// boundaries, drivable polygons, zones, crosswalks, stop lines, signal heads, agents). Times, speeds,
/// accelerations, yaw rates, extents, ids and everything else are unchanged.
Scene transformed(const Scene& scene, const RigidTransform2& t);

}  // namespace cf::scene
