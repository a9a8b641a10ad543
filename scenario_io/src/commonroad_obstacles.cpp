// CommonRoad obstacles: 2018b <obstacle> (with <role>) and 2020a <staticObstacle>/<dynamicObstacle>, their
// shapes and exact states (initial state, then the trajectory), and the local box bounding the shapes.

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "commonroad_detail.hpp"

namespace cf::io::detail {

namespace {

const std::set<std::string>& known_types() {
  static const std::set<std::string> k = {
      "unknown", "car",    "truck",          "bus",           "bicycle",      "pedestrian",  "priorityVehicle",
      "parkedVehicle", "constructionZone", "train", "roadBoundary", "motorcycle", "taxi",    "building",
      "pillar", "median_strip"};
  return k;
}

}  // namespace

std::optional<CrObstacle> parse_obstacle(CrContext& c, const pugi::xml_node& n, bool v2018b) {
  c.check_children(n, {"role", "type", "shape", "initialState", "trajectory", "occupancySet", "initialSignalState",
                       "signalSeries"});
  CrObstacle o;
  o.source = c.source_of(n);
  const auto id = c.int_attr(n, "id");
  if (!id) return std::nullopt;
  o.id = *id;
  if (v2018b) {
    const std::string role = n.child("role").child_value();
    if (role == "dynamic" || role == "static") {
      o.is_dynamic = role == "dynamic";
    } else {
      c.error(n.child("role") ? n.child("role") : n, n.child("role") ? "role must be \"static\" or \"dynamic\", got \"" + role + "\""
                                                                     : std::string("missing <role> (2018b obstacles need one)"));
      return std::nullopt;
    }
  }
  o.type = n.child("type").child_value();
  if (!n.child("type")) {
    c.error(n, "missing <type>");
  } else if (!known_types().count(o.type)) {
    c.warning(n.child("type"), "unknown obstacle type \"" + o.type + "\" (converted as " +
                                   (o.is_dynamic ? "a vehicle" : "a static obstacle") + ")");
  }
  const pugi::xml_node shape = n.child("shape");
  if (!shape) {
    c.error(n, "missing <shape>");
  } else {
    c.check_children(shape, {"rectangle", "circle", "polygon"});
    o.shapes = c.shapes(shape);
    if (o.shapes.empty()) c.error(shape, "a shape needs a <rectangle>, <circle> or <polygon>");
  }
  bool ok = true;
  const pugi::xml_node init = n.child("initialState");
  if (init) {
    if (auto st = c.state(init)) o.states.push_back(*st);
    else ok = false;
  }
  if (const pugi::xml_node tr = n.child("trajectory")) {
    c.check_children(tr, {"state"});
    for (pugi::xml_node s = tr.child("state"); s; s = s.next_sibling("state")) {
      auto st = c.state(s);
      if (!st) {
        ok = false;
        continue;
      }
      if (!o.states.empty() && st->step <= o.states.back().step) {
        c.error(s, "time step " + std::to_string(st->step) + " does not follow " + std::to_string(o.states.back().step) +
                       " (states must be in increasing time)");
        ok = false;
        continue;
      }
      o.states.push_back(*st);
    }
    if (!o.is_dynamic) c.unsupported(tr, "trajectory of a static obstacle (initial state used)");
  }
  if (const pugi::xml_node occ = n.child("occupancySet")) c.unsupported(occ, "occupancySet (obstacle without a trajectory: only its initial state is used)");
  for (const char* sig : {"initialSignalState", "signalSeries"})
    if (const pugi::xml_node s = n.child(sig)) c.unsupported(s, std::string("<") + sig + "> (indicator and brake lights are not converted)");
  if (o.states.empty() && ok) {
    c.error(n, "an obstacle needs an <initialState>");
    return std::nullopt;
  }
  if (!ok || o.shapes.empty()) return std::nullopt;
  if (!o.is_dynamic) o.states.resize(1);
  return o;
}

LocalBox bounding_box(const std::vector<CrShape>& shapes) {
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  auto add = [&](const Eigen::Vector2d& p) {
    x0 = std::min(x0, p.x());
    y0 = std::min(y0, p.y());
    x1 = std::max(x1, p.x());
    y1 = std::max(y1, p.y());
  };
  for (const auto& s : shapes) {
    switch (s.kind) {
      case CrShape::Kind::kRectangle: {
        const Eigen::Vector2d ax(std::cos(s.orientation_rad), std::sin(s.orientation_rad));
        const Eigen::Vector2d ay(-ax.y(), ax.x());
        for (double sx : {-0.5, 0.5})
          for (double sy : {-0.5, 0.5}) add(s.center + sx * s.length_m * ax + sy * s.width_m * ay);
        break;
      }
      case CrShape::Kind::kCircle:
        add(s.center - Eigen::Vector2d(s.radius_m, s.radius_m));
        add(s.center + Eigen::Vector2d(s.radius_m, s.radius_m));
        break;
      case CrShape::Kind::kPolygon:
        for (const auto& v : s.vertices) add(v);
        break;
    }
  }
  LocalBox b;
  if (shapes.empty()) return b;
  b.center = Eigen::Vector2d(0.5 * (x0 + x1), 0.5 * (y0 + y1));
  b.length_m = x1 - x0;
  b.width_m = y1 - y0;
  return b;
}

}  // namespace cf::io::detail
