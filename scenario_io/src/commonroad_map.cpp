// CommonRoad lanelet network -> native map: lanes with markings, topology and neighbours, drivable polygons,
// crosswalks, stop lines and signals (without states: the converter fills them per scene), junction zones
// and turn directions from intersections, speed limits from signs (docs/commonroad.md, "Map").

#include <algorithm>
#include <cmath>
#include <set>

#include "commonroad_detail.hpp"

namespace cf::io {

namespace {

using detail::dedupe;

std::string lane_id(std::int64_t id) { return std::to_string(id); }
std::string light_signal_id(std::int64_t id) { return "tl:" + std::to_string(id); }

bool is_crosswalk(const CrLanelet& l, const std::set<std::int64_t>& crossings) {
  return l.has_type("crosswalk") || crossings.count(l.id);
}

bool has_any(const std::vector<std::string>& v, std::initializer_list<const char*> what) {
  for (const char* w : what)
    if (std::find(v.begin(), v.end(), w) != v.end()) return true;
  return false;
}

scene::LaneType lane_type(const CrLanelet& l) {
  if (l.has_type("sidewalk")) return scene::LaneType::kSidewalk;
  if (l.has_type("bicycleLane")) return scene::LaneType::kBiking;
  if (l.has_type("busLane") || l.has_type("busStop") || l.has_type("restricted")) return scene::LaneType::kRestricted;
  if (l.has_type("parking")) return scene::LaneType::kParking;
  if (l.has_type("shoulder")) return scene::LaneType::kShoulder;
  if (!l.user_one_way.empty() &&
      !has_any(l.user_one_way, {"vehicle", "car", "truck", "bus", "motorcycle", "priorityVehicle", "taxi"})) {
    if (has_any(l.user_one_way, {"bicycle"})) return scene::LaneType::kBiking;
    if (has_any(l.user_one_way, {"pedestrian"})) return scene::LaneType::kSidewalk;
    return scene::LaneType::kRestricted;
  }
  return scene::LaneType::kDriving;
}

bool bidirectional_for_vehicles(const CrLanelet& l) {
  return has_any(l.user_bidirectional, {"vehicle", "car", "truck", "bus", "motorcycle", "priorityVehicle", "taxi"});
}

/// CommonRoad lineMarking -> scene marking. A bound without a usable marking is "unknown, not permitted":
/// a road edge when no lanelet lies beyond it, else solid.
scene::MarkingType marking(const std::string& m, bool has_neighbor) {
  if (m == "dashed" || m == "broad_dashed") return scene::MarkingType::kDashed;
  if (m == "solid" || m == "broad_solid") return scene::MarkingType::kSolid;
  if (m == "no_marking") return scene::MarkingType::kNone;
  return has_neighbor ? scene::MarkingType::kSolid : scene::MarkingType::kRoadEdge;
}

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

/// Convex hull (counter-clockwise, Andrew's monotone chain) of a point set; fewer than 3 points -> empty.
std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return {};
  std::vector<Eigen::Vector2d> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 1] - h[k - 2], p[i] - h[k - 2]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 1] - h[k - 2], p[i] - h[k - 2]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h.size() >= 3 ? h : std::vector<Eigen::Vector2d>{};
}

void note(std::vector<Diagnostic>* notes, const CommonRoadScenario& sc, const CrSource& at, std::string msg) {
  if (notes) notes->push_back({Severity::kWarning, sc.file, at.line, 0, at.path, std::move(msg)});
}

/// The stop line of a lanelet: its points, or the lanelet end (last left and last right bound points).
Polyline2 stop_line_points(const CrLanelet& l) {
  if (l.stop_line && l.stop_line->points.size() == 2) return l.stop_line->points;
  return {l.left.points.back(), l.right.points.back()};
}

void add_stop_lines(const CommonRoadScenario& sc, const std::set<std::string>& lanes, scene::Map& m,
                    std::vector<Diagnostic>* notes) {
  for (const auto& l : sc.lanelets) {
    if (!lanes.count(lane_id(l.id))) continue;
    std::vector<std::int64_t> lights = l.stop_line ? l.stop_line->light_refs : std::vector<std::int64_t>{};
    if (lights.empty()) lights = l.light_refs;
    std::vector<std::int64_t> signs = l.stop_line ? l.stop_line->sign_refs : std::vector<std::int64_t>{};
    if (signs.empty()) signs = l.sign_refs;
    if (!l.stop_line && lights.empty()) continue;  // signs without a stop line: only speed limits are used
    scene::StopLine s;
    s.id = "stop:" + lane_id(l.id);
    s.line = stop_line_points(l);
    s.lane_ids = {lane_id(l.id)};
    if (!lights.empty()) {
      s.control = scene::StopControl::kSignal;
      s.signal_id = light_signal_id(lights.front());
    } else {
      std::string kind;
      for (auto ref : signs) {
        auto it = std::find_if(sc.signs.begin(), sc.signs.end(), [&](const CrTrafficSign& x) { return x.id == ref; });
        if (it != sc.signs.end() && kind.empty()) kind = detail::sign_stop_kind(*it, sc.country);
      }
      if (kind.empty()) {
        note(notes, sc, l.source, "lanelet " + lane_id(l.id) + ": stop line without a traffic light or a stop/yield sign (not converted)");
        continue;
      }
      s.control = kind == "stop" ? scene::StopControl::kStopSign : scene::StopControl::kYield;
    }
    m.stop_lines.push_back(std::move(s));
  }
}

void add_signals(const CommonRoadScenario& sc, scene::Map& m) {
  for (const auto& tl : sc.lights) {
    scene::Signal sig;
    sig.id = light_signal_id(tl.id);
    for (const auto& s : m.stop_lines)
      if (s.signal_id == sig.id)
        for (const auto& id : s.lane_ids) sig.controlled_lanes.push_back(id);
    std::sort(sig.controlled_lanes.begin(), sig.controlled_lanes.end());
    sig.controlled_lanes.erase(std::unique(sig.controlled_lanes.begin(), sig.controlled_lanes.end()), sig.controlled_lanes.end());
    if (tl.position) sig.position = Pose2{*tl.position, 0.0};
    m.signals.push_back(std::move(sig));
  }
}

void add_intersections(const CommonRoadScenario& sc, scene::Map& m) {
  for (const auto& x : sc.intersections) {
    const std::string zid = "intersection:" + std::to_string(x.id);
    std::vector<Eigen::Vector2d> pts;
    for (const auto& inc : x.incomings) {
      const std::pair<const std::vector<std::int64_t>*, const char*> groups[] = {
          {&inc.successors_left, "left"}, {&inc.successors_straight, "straight"}, {&inc.successors_right, "right"}};
      for (const auto& [ids, turn] : groups) {
        for (auto id : *ids) {
          auto it = std::find_if(m.lanes.begin(), m.lanes.end(), [&](const scene::Lane& l) { return l.id == lane_id(id); });
          if (it == m.lanes.end()) continue;
          it->junction_id = zid;
          it->turn = turn;
          pts.insert(pts.end(), it->left.polyline.begin(), it->left.polyline.end());
          pts.insert(pts.end(), it->right.polyline.begin(), it->right.polyline.end());
        }
      }
    }
    std::vector<Eigen::Vector2d> hull = convex_hull(pts);
    if (!hull.empty()) m.zones.push_back(scene::ConflictZone{zid, scene::ZoneKind::kJunction, Polygon2{hull}});
  }
}

}  // namespace

scene::Map commonroad_map(const CommonRoadScenario& sc, std::vector<Diagnostic>* notes) {
  scene::Map m;
  m.name = sc.benchmark_id;
  std::set<std::int64_t> crossings;
  for (const auto& x : sc.intersections) crossings.insert(x.crossing_lanelets.begin(), x.crossing_lanelets.end());
  std::set<std::string> lanes;
  for (const auto& l : sc.lanelets)
    if (!is_crosswalk(l, crossings)) lanes.insert(lane_id(l.id));
  auto kept = [&](const std::vector<std::int64_t>& ids) {
    std::vector<std::string> out;
    for (auto id : ids)
      if (lanes.count(lane_id(id))) out.push_back(lane_id(id));
    return out;
  };
  for (const auto& l : sc.lanelets) {
    if (is_crosswalk(l, crossings)) {
      const std::vector<Eigen::Vector2d> ring = detail::lanelet_ring(l);
      if (ring.empty()) note(notes, sc, l.source, "crosswalk lanelet " + lane_id(l.id) + ": degenerate or self-intersecting surface (not converted)");
      else m.crosswalks.push_back(scene::Crosswalk{"crosswalk:" + lane_id(l.id), Polygon2{ring}});
      continue;
    }
    scene::Lane lane;
    lane.id = lane_id(l.id);
    lane.type = lane_type(l);
    lane.centerline = detail::lanelet_centerline(l);
    lane.left.polyline = dedupe(l.left.points);
    lane.right.polyline = dedupe(l.right.points);
    lane.left.marking = marking(l.left.marking, l.adjacent_left.has_value());
    lane.right.marking = marking(l.right.marking, l.adjacent_right.has_value());
    lane.bidirectional = bidirectional_for_vehicles(l);
    if (lane.bidirectional && lane.type == scene::LaneType::kDriving) lane.type = scene::LaneType::kBidirectional;
    lane.successors = kept(l.successors);
    lane.predecessors = kept(l.predecessors);
    if (l.adjacent_left && lanes.count(lane_id(l.adjacent_left->ref)))
      lane.left_neighbor = scene::Neighbor{lane_id(l.adjacent_left->ref), l.adjacent_left->same_direction};
    if (l.adjacent_right && lanes.count(lane_id(l.adjacent_right->ref)))
      lane.right_neighbor = scene::Neighbor{lane_id(l.adjacent_right->ref), l.adjacent_right->same_direction};
    lane.speed_limit_mps = l.speed_limit_mps;
    for (auto ref : l.sign_refs) {
      auto it = std::find_if(sc.signs.begin(), sc.signs.end(), [&](const CrTrafficSign& s) { return s.id == ref; });
      if (it == sc.signs.end()) continue;
      if (auto v = detail::sign_speed_limit_mps(*it, sc.country))
        lane.speed_limit_mps = lane.speed_limit_mps ? std::min(*lane.speed_limit_mps, *v) : *v;
    }
    const bool drivable = lane.type != scene::LaneType::kSidewalk && lane.type != scene::LaneType::kBiking;
    if (drivable) {
      // Widened towards drivable neighbours only, so that the union has no cracks between them.
      auto widen = [&](const std::optional<CrAdjacent>& adj) {
        const CrLanelet* n = adj ? sc.find_lanelet(adj->ref) : nullptr;
        if (!n || is_crosswalk(*n, crossings) || lane_type(*n) == scene::LaneType::kSidewalk ||
            lane_type(*n) == scene::LaneType::kBiking)
          return 0.0;
        return detail::kNeighbourGapCloseM;
      };
      const double back = l.predecessors.empty() ? 0.0 : detail::kNeighbourGapCloseM;
      const double ahead = l.successors.empty() ? 0.0 : detail::kNeighbourGapCloseM;
      const std::vector<Eigen::Vector2d> ring =
          detail::lanelet_ring(l, widen(l.adjacent_left), widen(l.adjacent_right), back, ahead);
      if (ring.empty())
        note(notes, sc, l.source, "lanelet " + lane.id + ": degenerate or self-intersecting surface (left out of the drivable area)");
      else
        m.drivable.push_back(PolygonWithHoles2{Polygon2{ring}, {}});
    }
    m.lanes.push_back(std::move(lane));
  }
  add_intersections(sc, m);
  add_stop_lines(sc, lanes, m, notes);
  add_signals(sc, m);
  scene::Scene tmp;
  tmp.map = std::move(m);
  scene::sort_by_id(tmp);
  return std::move(tmp.map);
}

}  // namespace cf::io
