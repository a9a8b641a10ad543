// SUMO network -> scene map (rules of docs/sumo.md "Map", after ../shared/formats/sumo.md section 4).
#include "map_builder.hpp"

#include <algorithm>
#include <cmath>
#include <set>

namespace cf::synth::detail {
namespace {

using scene::LaneType;
using scene::MarkingType;

Eigen::Vector2d left_normal(const Eigen::Vector2d& d) { return Eigen::Vector2d(-d.y(), d.x()); }

double signed_area(const std::vector<Eigen::Vector2d>& r) {
  double a = 0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    const auto& p = r[i];
    const auto& q = r[(i + 1) % r.size()];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;
}

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

bool segments_intersect(const Eigen::Vector2d& p1, const Eigen::Vector2d& p2, const Eigen::Vector2d& q1,
                        const Eigen::Vector2d& q2) {
  const double d1 = cross(p2 - p1, q1 - p1), d2 = cross(p2 - p1, q2 - p1);
  const double d3 = cross(q2 - q1, p1 - q1), d4 = cross(q2 - q1, p2 - q1);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  auto on = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p, double d) {
    return std::abs(d) < 1e-12 && p.x() >= std::min(a.x(), b.x()) - 1e-12 && p.x() <= std::max(a.x(), b.x()) + 1e-12 &&
           p.y() >= std::min(a.y(), b.y()) - 1e-12 && p.y() <= std::max(a.y(), b.y()) + 1e-12;
  };
  return on(p1, p2, q1, d1) || on(p1, p2, q2, d2) || on(q1, q2, p1, d3) || on(q1, q2, p2, d4);
}

LaneType lane_type(const NetLane& l) {
  if (l.allowed.has("passenger")) return LaneType::kDriving;
  if (!l.allowed.all && l.allowed.classes.empty()) return LaneType::kRestricted;
  if (!l.allowed.all && l.allowed.classes == std::set<std::string>{"pedestrian"}) return LaneType::kSidewalk;
  if (!l.allowed.all && l.allowed.classes == std::set<std::string>{"bicycle"}) return LaneType::kBiking;
  return LaneType::kOther;
}

bool pedestrian_only(const NetLane& l) { return lane_type(l) == LaneType::kSidewalk; }

/// Marking between lanes a (right, index i-1) and b (left, index i) of one edge: sumo-gui's rule.
MarkingType marking_between(const NetLane& a, const NetLane& b) {
  if (pedestrian_only(a) != pedestrian_only(b)) return MarkingType::kRoadEdge;  // curb
  if (a.allowed.has("passenger") != b.allowed.has("passenger")) return MarkingType::kSolid;
  const bool cl = a.change_left.has("passenger");   // a may move left into b
  const bool cr = b.change_right.has("passenger");  // b may move right into a
  if (cl && cr) return MarkingType::kDashed;
  if (!cl && !cr) return MarkingType::kSolid;
  // The boundary polyline runs in travel direction; a is on its right, b on its left. The dashed line is on
  // the side that may cross.
  return cl ? MarkingType::kSolidDashed : MarkingType::kDashedSolid;
}

std::string junction_of_internal(const std::string& edge_id) {
  std::string s = edge_id.substr(edge_id.rfind(':') == 0 ? 1 : 0);
  const auto u = s.rfind('_');
  return u == std::string::npos ? s : s.substr(0, u);
}

std::string turn_of(const std::string& dir) {
  if (dir == "s") return "straight";
  if (dir == "l" || dir == "L") return "left";
  if (dir == "r" || dir == "R") return "right";
  if (dir == "t") return "uturn";
  return "";
}

/// Outer rings counter-clockwise (the scene convention; the native reader would otherwise reorient them).
std::vector<Eigen::Vector2d> ccw(std::vector<Eigen::Vector2d> r) {
  if (signed_area(r) < 0) std::reverse(r.begin(), r.end());
  return r;
}

std::vector<PolygonWithHoles2> lane_polygons(const scene::Lane& lane) {
  std::vector<PolygonWithHoles2> out;
  std::vector<Eigen::Vector2d> ring = lane.left.polyline;
  ring.insert(ring.end(), lane.right.polyline.rbegin(), lane.right.polyline.rend());
  if (std::abs(signed_area(ring)) > 1e-6 && is_simple_polygon(ring)) {
    out.push_back(PolygonWithHoles2{Polygon2{ccw(ring)}, {}});
    return out;
  }
  // Sharp turns fold the mitred offsets: fall back to one rectangle per centreline segment.
  const Polyline2& c = lane.centerline;
  const double hw = 0.5 * (lane.left.polyline.front() - lane.right.polyline.front()).norm();
  for (std::size_t i = 0; i + 1 < c.size(); ++i) {
    const Eigen::Vector2d d = (c[i + 1] - c[i]).normalized();
    const Eigen::Vector2d n = left_normal(d) * hw;
    std::vector<Eigen::Vector2d> r{c[i] - n, c[i + 1] - n, c[i + 1] + n, c[i] + n};
    if (std::abs(signed_area(r)) > 1e-6) out.push_back(PolygonWithHoles2{Polygon2{ccw(r)}, {}});
  }
  return out;
}

bool usable_ring(const std::vector<Eigen::Vector2d>& r) {
  return r.size() >= 3 && std::abs(signed_area(r)) > 1e-6 && is_simple_polygon(r);
}

double ring_distance(const std::vector<Eigen::Vector2d>& r, const Eigen::Vector2d& p) {
  Polyline2 closed = r;
  if (!r.empty()) closed.push_back(r.front());
  return polyline_distance(closed, p);
}

}  // namespace

Polyline2 dedupe_polyline(const Polyline2& line) {
  Polyline2 out;
  for (const auto& p : line)
    if (out.empty() || (p - out.back()).norm() > 1e-6) out.push_back(p);
  return out;
}

Polyline2 offset_polyline(const Polyline2& line, double offset_m) {
  Polyline2 out;
  const std::size_t n = line.size();
  if (n < 2) return line;
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector2d nrm;
    if (i == 0) {
      nrm = left_normal((line[1] - line[0]).normalized());
    } else if (i + 1 == n) {
      nrm = left_normal((line[i] - line[i - 1]).normalized());
    } else {
      const Eigen::Vector2d n1 = left_normal((line[i] - line[i - 1]).normalized());
      const Eigen::Vector2d n2 = left_normal((line[i + 1] - line[i]).normalized());
      Eigen::Vector2d b = n1 + n2;
      if (b.norm() < 1e-9) {
        nrm = n1;
      } else {
        b.normalize();
        const double c = std::max(b.dot(n1), 0.25);  // limit the mitre to 4x at very sharp corners
        nrm = b / c;
      }
    }
    out.push_back(line[i] + offset_m * nrm);
  }
  return out;
}

bool is_simple_polygon(const std::vector<Eigen::Vector2d>& r) {
  const std::size_t n = r.size();
  if (n < 3) return false;
  for (std::size_t i = 0; i < n; ++i) {
    if ((r[i] - r[(i + 1) % n]).norm() < 1e-9) return false;
    for (std::size_t j = i + 1; j < n; ++j) {
      if (j == i + 1 || (i == 0 && j == n - 1)) continue;  // adjacent edges share a vertex
      if (segments_intersect(r[i], r[(i + 1) % n], r[j], r[(j + 1) % n])) return false;
    }
  }
  return true;
}

double polyline_distance(const Polyline2& line, const Eigen::Vector2d& p) {
  if (line.empty()) return std::numeric_limits<double>::infinity();
  double best = (line.front() - p).norm();
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Eigen::Vector2d d = line[i + 1] - line[i];
    const double l2 = d.squaredNorm();
    const double t = l2 > 0 ? std::clamp((p - line[i]).dot(d) / l2, 0.0, 1.0) : 0.0;
    best = std::min(best, (line[i] + t * d - p).norm());
  }
  return best;
}

PreparedMap prepare_map(const SumoNet& net) {
  PreparedMap pm;
  auto is_scene_lane = [&](const NetLane& l) { return l.function.empty() || l.function == "internal"; };

  // Lanes: centreline, boundaries, type, speed.
  for (const auto& [id, nl] : net.lanes) {
    if (!is_scene_lane(nl)) continue;
    scene::Lane lane;
    lane.id = id;
    lane.type = lane_type(nl);
    lane.centerline = dedupe_polyline(nl.shape);
    if (lane.centerline.size() < 2) continue;
    lane.left.polyline = offset_polyline(lane.centerline, 0.5 * nl.width_m);
    lane.right.polyline = offset_polyline(lane.centerline, -0.5 * nl.width_m);
    lane.speed_limit_mps = nl.speed_mps;
    if (nl.function == "internal") {
      lane.junction_id = junction_of_internal(nl.edge_id);
      // Lanes of one internal edge can overlap: their borders are virtual, never markings.
      lane.left.marking = MarkingType::kNone;
      lane.right.marking = MarkingType::kNone;
    }
    if (nl.orig_id) pm.orig_ids[id] = *nl.orig_id;
    pm.lanes[id] = std::move(lane);
  }

  // Markings and neighbours on normal edges.
  for (const auto& [eid, edge] : net.edges) {
    if (!edge.function.empty() && edge.function != "internal") continue;
    const bool normal = edge.function.empty();
    const NetEdge* opposite = nullptr;
    if (normal)
      for (const auto& [oid, oe] : net.edges)
        if (oe.function.empty() && oe.from == edge.to && oe.to == edge.from) opposite = &oe;
    for (std::size_t i = 0; i < edge.lanes.size(); ++i) {
      auto it = pm.lanes.find(edge.lanes[i]);
      if (it == pm.lanes.end()) continue;
      scene::Lane& lane = it->second;
      const NetLane& nl = net.lanes.at(lane.id);
      if (i > 0 && pm.lanes.count(edge.lanes[i - 1]))
        lane.right_neighbor = scene::Neighbor{edge.lanes[i - 1], true};
      if (i + 1 < edge.lanes.size() && pm.lanes.count(edge.lanes[i + 1]))
        lane.left_neighbor = scene::Neighbor{edge.lanes[i + 1], true};
      else if (nl.neigh && pm.lanes.count(*nl.neigh))
        lane.left_neighbor = scene::Neighbor{*nl.neigh, false};
      if (!normal) continue;
      if (i == 0) {
        lane.right.marking = MarkingType::kRoadEdge;
      } else {
        lane.right.marking = marking_between(net.lanes.at(edge.lanes[i - 1]), nl);
      }
      if (i + 1 < edge.lanes.size()) {
        lane.left.marking = marking_between(nl, net.lanes.at(edge.lanes[i + 1]));
      } else {
        // Leftmost lane: a centre line when it touches the opposing leftmost lane (within 0.2 m over most of
        // its length), otherwise the edge of the road (e.g. a painted median).
        lane.left.marking = MarkingType::kRoadEdge;
        if (opposite && !opposite->lanes.empty() && !pedestrian_only(nl)) {
          auto ot = pm.lanes.find(opposite->lanes.back());
          if (ot != pm.lanes.end()) {
            int near = 0;
            for (const auto& p : lane.left.polyline)
              if (polyline_distance(ot->second.left.polyline, p) <= 0.2) ++near;
            if (2 * near > static_cast<int>(lane.left.polyline.size())) lane.left.marking = MarkingType::kSolid;
          }
        }
      }
    }
  }

  // Successors / predecessors / turns from connections.
  for (const auto& c : net.connections) {
    pm.out_connections[c.from_lane].push_back(&c);
    const std::string next = c.via.empty() ? c.to_lane : c.via;
    auto f = pm.lanes.find(c.from_lane);
    auto t = pm.lanes.find(next);
    if (f == pm.lanes.end() || t == pm.lanes.end()) continue;
    f->second.successors.push_back(next);
    t->second.predecessors.push_back(c.from_lane);
    if (!c.via.empty() && !t->second.turn) {
      const std::string tr = turn_of(c.dir);
      if (!tr.empty()) t->second.turn = tr;
    }
  }
  for (auto& [id, lane] : pm.lanes) {
    for (auto* v : {&lane.successors, &lane.predecessors}) {
      std::sort(v->begin(), v->end());
      v->erase(std::unique(v->begin(), v->end()), v->end());
    }
    if (lane.type == LaneType::kDriving) pm.lane_drivable[id] = lane_polygons(lane);
  }

  // Junctions: zones and drivable area (dead ends excluded).
  for (const auto& [jid, j] : net.junctions) {
    if (j.type == "internal" || j.type == "dead_end") continue;
    if (!usable_ring(j.shape.vertices)) continue;
    const Polygon2 shape{ccw(j.shape.vertices)};
    pm.zones[jid] = scene::ConflictZone{jid, scene::ZoneKind::kJunction, shape};
    pm.junction_drivable[jid] = PolygonWithHoles2{shape, {}};
  }

  // Crossings: pedestrian conflict zones.
  for (const auto& [id, nl] : net.lanes) {
    if (nl.function != "crossing") continue;
    const Polyline2 c = dedupe_polyline(nl.shape);
    if (c.size() < 2) continue;
    std::vector<Eigen::Vector2d> ring = offset_polyline(c, 0.5 * nl.width_m);
    const Polyline2 r = offset_polyline(c, -0.5 * nl.width_m);
    ring.insert(ring.end(), r.rbegin(), r.rend());
    if (!usable_ring(ring)) {
      const Eigen::Vector2d n = left_normal((c.back() - c.front()).normalized()) * (0.5 * nl.width_m);
      ring = {c.front() - n, c.back() - n, c.back() + n, c.front() + n};
      if (!usable_ring(ring)) continue;
    }
    pm.crosswalks[id] = scene::Crosswalk{id, Polygon2{ccw(ring)}};
  }

  // Stop lines and signals at controlled ends of normal vehicle lanes.
  for (const auto& [lane_id, conns] : pm.out_connections) {
    auto lit = pm.lanes.find(lane_id);
    if (lit == pm.lanes.end() || lit->second.junction_id || lit->second.type == LaneType::kSidewalk) continue;
    const NetLane& nl = net.lanes.at(lane_id);
    std::string tls;
    std::vector<int> links;
    bool stop = false, yield = false;
    for (const NetConnection* c : conns) {
      if (c->via.empty()) continue;
      if (!c->tl.empty() && c->link_index >= 0) {
        tls = c->tl;
        links.push_back(c->link_index);
      }
      if (c->state == "s" || c->state == "w") stop = true;
      if (c->state == "m" || c->state == "=") yield = true;
    }
    if (tls.empty() && !stop && !yield) continue;
    const Polyline2& cl = lit->second.centerline;
    const Eigen::Vector2d d = (cl.back() - cl[cl.size() - 2]).normalized();
    const Eigen::Vector2d p = cl.back() - d * nl.stop_offset_m;
    const Eigen::Vector2d n = left_normal(d) * (0.5 * nl.width_m);
    scene::StopLine sl;
    sl.id = "stop/" + lane_id;
    sl.line = {p + n, p - n};
    sl.lane_ids = {lane_id};
    if (!tls.empty()) {
      sl.control = scene::StopControl::kSignal;
      LaneSignal ls{tls + "/" + lane_id, tls, lane_id, links};
      std::sort(ls.link_indices.begin(), ls.link_indices.end());
      sl.signal_id = ls.signal_id;
      pm.signals[ls.signal_id] = ls;
    } else {
      sl.control = stop ? scene::StopControl::kStopSign : scene::StopControl::kYield;
    }
    pm.stop_lines[sl.id] = sl;
  }
  return pm;
}

scene::Map crop_map(const PreparedMap& pm, const Eigen::Vector2d& center, double radius_m,
                    const std::vector<std::string>& keep_lanes) {
  scene::Map m;
  std::set<std::string> kept(keep_lanes.begin(), keep_lanes.end());
  for (const auto& [id, lane] : pm.lanes)
    if (polyline_distance(lane.centerline, center) <= radius_m) kept.insert(id);
  for (const auto& id : kept) {
    auto it = pm.lanes.find(id);
    if (it == pm.lanes.end()) continue;
    scene::Lane lane = it->second;
    auto filter = [&](std::vector<std::string>& v) {
      v.erase(std::remove_if(v.begin(), v.end(), [&](const std::string& s) { return !kept.count(s); }), v.end());
    };
    filter(lane.successors);
    filter(lane.predecessors);
    if (lane.left_neighbor && !kept.count(lane.left_neighbor->lane_id)) lane.left_neighbor.reset();
    if (lane.right_neighbor && !kept.count(lane.right_neighbor->lane_id)) lane.right_neighbor.reset();
    m.lanes.push_back(std::move(lane));
    auto dr = pm.lane_drivable.find(id);
    if (dr != pm.lane_drivable.end()) m.drivable.insert(m.drivable.end(), dr->second.begin(), dr->second.end());
  }
  for (const auto& [id, z] : pm.zones) {
    if (ring_distance(z.polygon.vertices, center) > radius_m) continue;
    m.zones.push_back(z);
    m.drivable.push_back(pm.junction_drivable.at(id));
  }
  for (const auto& [id, cw] : pm.crosswalks)
    if (ring_distance(cw.polygon.vertices, center) <= radius_m) m.crosswalks.push_back(cw);
  for (const auto& [id, sl] : pm.stop_lines) {
    if (!kept.count(sl.lane_ids.front())) continue;
    m.stop_lines.push_back(sl);
    if (!sl.signal_id) continue;
    const LaneSignal& ls = pm.signals.at(*sl.signal_id);
    scene::Signal sig;
    sig.id = ls.signal_id;
    sig.controlled_lanes = {ls.lane};
    const Eigen::Vector2d mid = 0.5 * (sl.line[0] + sl.line[1]);
    const Eigen::Vector2d across = sl.line[1] - sl.line[0];  // left -> right of the lane
    sig.position = Pose2{mid, std::atan2(across.x(), -across.y())};  // lane heading
    m.signals.push_back(std::move(sig));
  }
  std::sort(m.signals.begin(), m.signals.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return m;
}

}  // namespace cf::synth::detail
