#pragma once
// Convex hull of a point set, shared by the readers (junction zones from lane outlines) and the rules (swept
// VRU paths): cf_io links only cf_scene, so the one implementation lives here.

#include <vector>

#include <Eigen/Core>

namespace cf::scene {

/// Convex hull (Andrew's monotone chain), counter-clockwise, starting at the lowest-x (then lowest-y)
/// point, without collinear or repeated points. Points that are equal, or closer than `merge_m` to their
/// neighbour in (x, y) order, count as one. With fewer than three distinct points, returns those (sorted).
std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> pts, double merge_m = 0.0);

}  // namespace cf::scene
