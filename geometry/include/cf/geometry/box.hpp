#pragma once
// Oriented rectangles (vehicle footprints, agent boxes).

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <utility>

#include "cf/base/pose.hpp"

namespace cf::geometry {

/// (std::cos(a), std::sin(a)), memoised per thread in a small direct-mapped table keyed on the exact bits of
/// `a`: the values are bit for bit those of the two calls (a pure function, so the memo cannot change a
/// result), but the many boxes of one rollout that every rule and the obstacle / drivable queries turn into
/// axes only pay for the trigonometry once.
inline std::pair<double, double> cos_sin(double a) {
  struct Entry {
    std::uint64_t key;  // the bits of the yaw XOR kKey
    double c, s;
  };
  // The table starts zeroed (constant-initialised: no constructor and no guard variable, whose check cost the
  // Python extension, a shared object, a second thread-local lookup per call). A zero entry has key 0, the yaw
  // whose bits are kKey: a NaN, which never takes the table.
  constexpr std::uint64_t kKey = 0x7FF8'0000'0000'0D1Bull;
  struct Table {
    Entry e[256];
  };
  static thread_local Table table{};
  const auto bits = std::bit_cast<std::uint64_t>(a);
  const std::uint64_t key = bits ^ kKey;
  if (key == 0) return {std::cos(a), std::sin(a)};
  Entry& x = table.e[(bits * 0x9E3779B97F4A7C15ull) >> 56];
  if (x.key != key) x = {key, std::cos(a), std::sin(a)};
  return {x.c, x.s};
}

/// An oriented rectangle: centre, heading (rad, CCW from +x) and half extents along / across the heading.
struct OrientedBox {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double yaw_rad = 0.0;
  double half_length_m = 0.0;
  double half_width_m = 0.0;

  /// Unit vector along the heading.
  Eigen::Vector2d axis_x() const;
  /// Unit vector to the left of the heading.
  Eigen::Vector2d axis_y() const;
  /// Corners, counter-clockwise, starting front-left: FL, RL, RR, FR.
  std::array<Eigen::Vector2d, 4> corners() const;
  double area() const { return 4.0 * half_length_m * half_width_m; }
};

// Inline: called per box by every rule and query, several thousand times per candidate.
inline Eigen::Vector2d OrientedBox::axis_x() const {
  const auto [c, s] = cos_sin(yaw_rad);
  return {c, s};
}
inline Eigen::Vector2d OrientedBox::axis_y() const {
  const auto [c, s] = cos_sin(yaw_rad);
  return {-s, c};
}
inline std::array<Eigen::Vector2d, 4> OrientedBox::corners() const {
  const auto [c, s] = cos_sin(yaw_rad);
  const Eigen::Vector2d ex = Eigen::Vector2d(c, s) * half_length_m;
  const Eigen::Vector2d ey = Eigen::Vector2d(-s, c) * half_width_m;
  return {center + ex + ey, center - ex + ey, center - ex - ey, center + ex - ey};
}

/// The box of a footprint (length, width) whose reference point is at `ref_pose`, the centre lying
/// `ref_to_center_m` ahead of the reference point along the heading.
OrientedBox footprint_box(const Pose2& ref_pose, double length_m, double width_m, double ref_to_center_m);

/// True when the two closed boxes share at least one point (separating-axis test).
bool overlaps(const OrientedBox& a, const OrientedBox& b);

/// Euclidean distance between two boxes; exactly 0 when they overlap. Symmetric, invariant under a common
/// rigid motion.
double distance(const OrientedBox& a, const OrientedBox& b);

/// Signed distance: the distance when disjoint, minus the penetration depth (minimum translation distance)
/// when they overlap.
double signed_distance(const OrientedBox& a, const OrientedBox& b);

}  // namespace cf::geometry
