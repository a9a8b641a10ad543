// Rigid motion of a scene: every coordinate through one function.
#include "cf/scene/transform.hpp"

#include <cmath>

namespace cf::scene {

Eigen::Vector2d RigidTransform2::apply(const Eigen::Vector2d& p) const {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  return Eigen::Vector2d(c * p.x() - s * p.y(), s * p.x() + c * p.y()) + translation_m;
}

double RigidTransform2::apply_yaw(double yaw_rad) const { return wrap_angle(yaw_rad + angle_rad); }

namespace {
void move(const RigidTransform2& t, std::vector<Eigen::Vector2d>& pts) {
  for (auto& p : pts) p = t.apply(p);
}
void move(const RigidTransform2& t, Trajectory& tr) {
  for (auto& p : tr.pose) p = t.apply(p);
}
}  // namespace

Scene transformed(const Scene& scene, const RigidTransform2& t) {
  Scene s = scene;
  for (auto& h : s.ego.history) h.pose = t.apply(h.pose);
  if (s.ego.expert_future) move(t, *s.ego.expert_future);
  move(t, s.route.polyline);
  for (auto& l : s.map.lanes) {
    move(t, l.centerline);
    move(t, l.left.polyline);
    move(t, l.right.polyline);
  }
  for (auto& pw : s.map.drivable) {
    move(t, pw.outer.vertices);
    for (auto& h : pw.holes) move(t, h.vertices);
  }
  for (auto& z : s.map.zones) move(t, z.polygon.vertices);
  for (auto& c : s.map.crosswalks) move(t, c.polygon.vertices);
  for (auto& sl : s.map.stop_lines) move(t, sl.line);
  for (auto& sig : s.map.signals)
    if (sig.position) sig.position = t.apply(*sig.position);
  for (auto& a : s.agents) move(t, a.trajectory);
  return s;
}

}  // namespace cf::scene
