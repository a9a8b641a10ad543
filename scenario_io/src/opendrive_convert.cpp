// cf::io::OpenDriveMap -> cf::scene::Map: curvature-adaptive sampling of lane borders, markings, topology,
// drivable polygons, junction zones, crosswalks, signals and stop lines (see docs/opendrive.md).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <set>

#include "cf/io/opendrive.hpp"
#include "cf/scene/convex_hull.hpp"
#include "opendrive_detail.hpp"

namespace cf::io {

bool lane_travels_forward(const odr::Road& road, const odr::Lane& lane) {
  if (lane.direction == "both") return true;
  bool fwd = road.left_hand_traffic ? lane.id > 0 : lane.id < 0;
  if (lane.direction == "reversed") fwd = !fwd;
  return fwd;
}

namespace {

using odr::ContactPoint;
using scene::MarkingType;

bool is_driving_type(const std::string& t) {
  return t == "driving" || t == "entry" || t == "exit" || t == "onRamp" || t == "offRamp" || t == "connectingRamp";
}

bool is_drivable(const std::string& t, const DrivableLaneSet& d) {
  if (is_driving_type(t)) return true;
  if (t == "bidirectional") return d.bidirectional;
  if (t == "shoulder") return d.shoulder;
  if (t == "parking") return d.parking;
  if (t == "stop") return d.stop;
  if (t == "border") return d.border;
  if (t == "restricted") return d.restricted;
  if (t == "biking") return d.biking;
  return false;
}

scene::LaneType scene_lane_type(const std::string& t) {
  if (is_driving_type(t)) return scene::LaneType::kDriving;
  if (t == "shoulder" || t == "stop") return scene::LaneType::kShoulder;
  if (t == "parking") return scene::LaneType::kParking;
  if (t == "bidirectional") return scene::LaneType::kBidirectional;
  if (t == "biking") return scene::LaneType::kBiking;
  if (t == "sidewalk" || t == "walking") return scene::LaneType::kSidewalk;
  if (t == "restricted") return scene::LaneType::kRestricted;
  return scene::LaneType::kOther;
}

bool is_bidirectional(const odr::Lane& l) { return l.type == "bidirectional" || l.direction == "both"; }

// --- markings ----------------------------------------------------------------------------------------

/// Crossing restrictions of one border, in road terms: from the +t side / from the -t side.
struct BorderRule {
  bool forbid_from_plus = false;
  bool forbid_from_minus = false;
  bool road_edge = false;
  bool double_line = false;
  MarkingType painted = MarkingType::kNone;  ///< for borders that can be crossed both ways
};

/// `owner` is the lane whose roadMark describes this border (0 for the centre line). Double types name their
/// lines from the inside of the road out (centre line: from +t to -t, i.e. left to right along +s).
BorderRule border_rule(const odr::RoadMark& m, int owner) {
  BorderRule r;
  const bool first_on_plus = owner <= 0;
  const std::string& t = m.type;
  auto set_first_second = [&](bool first_solid, bool second_solid) {
    const bool plus_solid = first_on_plus ? first_solid : second_solid;
    const bool minus_solid = first_on_plus ? second_solid : first_solid;
    r.forbid_from_plus = plus_solid;
    r.forbid_from_minus = minus_solid;
  };
  if (t == "solid") {
    set_first_second(true, true);
  } else if (t == "solid solid") {
    set_first_second(true, true);
    r.double_line = true;
  } else if (t == "solid broken") {
    set_first_second(true, false);
  } else if (t == "broken solid") {
    set_first_second(false, true);
  } else if (t == "broken broken") {
    r.painted = MarkingType::kDoubleDashed;
  } else if (t == "broken") {
    r.painted = MarkingType::kDashed;
  } else if (t == "botts dots") {
    r.painted = MarkingType::kBottsDots;
  } else if (t == "curb" || t == "edge" || t == "grass") {
    r.road_edge = true;
    r.forbid_from_plus = r.forbid_from_minus = true;
  }
  // laneChange first (formats doc §4): "increase" allows moving from the lower id (-t side) to the higher.
  if (m.lane_change == "none") r.forbid_from_plus = r.forbid_from_minus = true;
  else if (m.lane_change == "increase") r.forbid_from_plus = true;
  else if (m.lane_change == "decrease") r.forbid_from_minus = true;
  return r;
}

/// Scene marking of a border seen from a lane whose polyline runs along +s (`forward`) or against it.
MarkingType scene_marking(const BorderRule& r, bool forward) {
  if (r.road_edge) return MarkingType::kRoadEdge;
  const bool from_left = forward ? r.forbid_from_plus : r.forbid_from_minus;
  const bool from_right = forward ? r.forbid_from_minus : r.forbid_from_plus;
  if (from_left && from_right) return r.double_line ? MarkingType::kDoubleSolid : MarkingType::kSolid;
  if (from_left) return MarkingType::kSolidDashed;
  if (from_right) return MarkingType::kDashedSolid;
  return r.painted;
}

/// The roadMark covering most of [s0, s1] (scene boundaries carry one marking each).
const odr::RoadMark* dominant_mark(const std::vector<odr::RoadMark>& marks, double s0, double s1) {
  const odr::RoadMark* best = nullptr;
  double best_len = -1.0;
  for (std::size_t i = 0; i < marks.size(); ++i) {
    const double a = std::max(s0, marks[i].s0_m);
    const double b = std::min(s1, i + 1 < marks.size() ? marks[i + 1].s0_m : s1);
    const double len = b - a;
    if (len > best_len + 1e-9) {
      best_len = len;
      best = &marks[i];
    }
  }
  return best;
}

// --- sampling ----------------------------------------------------------------------------------------

struct SectionSamples {
  std::vector<double> s;
  std::vector<odr::RefPoint> ref;
  /// t of every border: index 0 = lane offset; left borders at 1..nl, right borders at nl+1..nl+nr.
  std::map<int, std::vector<double>> t;  // key: lane id (0 = centre line), value: outer border t per sample
};

double max_abs_t(const odr::Road& road, std::size_t si, double s) {
  const auto& sec = road.sections[si];
  double m = std::abs(road.border_t(si, 0, s));
  if (!sec.left.empty()) m = std::max(m, std::abs(road.border_t(si, static_cast<int>(sec.left.size()), s)));
  if (!sec.right.empty()) m = std::max(m, std::abs(road.border_t(si, -static_cast<int>(sec.right.size()), s)));
  return m;
}

double lateral_d2(const odr::Road& road, std::size_t si, double s) {
  const auto& sec = road.sections[si];
  double d2 = odr::eval_piecewise_d2(road.lane_offsets, s);
  double l = 0.0, r = 0.0;
  for (const auto& lane : sec.left) l += odr::eval_piecewise_d2(lane.widths.empty() ? lane.borders : lane.widths, s);
  for (const auto& lane : sec.right) r += odr::eval_piecewise_d2(lane.widths.empty() ? lane.borders : lane.widths, s);
  return d2 + std::max(l, r);
}

std::vector<double> sample_positions(const odr::Road& road, std::size_t si, const OpenDriveOptions& o) {
  const auto& sec = road.sections[si];
  const double s0 = sec.s0_m, s1 = std::max(sec.s1_m, sec.s0_m);
  std::set<double> breaks{s0, s1};
  auto add = [&](double s) {
    if (s > s0 + 1e-6 && s < s1 - 1e-6) breaks.insert(s);
  };
  for (const auto& g : road.plan_view.geometries) add(g.s0_m);
  for (const auto& c : road.lane_offsets) add(c.s0_m);
  for (const auto* side : {&sec.left, &sec.right})
    for (const auto& lane : *side) {
      for (const auto& c : lane.widths) add(c.s0_m);
      for (const auto& c : lane.borders) add(c.s0_m);
    }
  const double e = std::max(o.max_chord_error_m, 1e-6);
  auto step_at = [&](double s, double h_guess) {
    double k = 0.0, speed = 1.0;
    for (double probe : {s, s + 0.5 * h_guess, s + h_guess}) {
      const odr::Shape r = road.plan_view.shape_at(std::min(probe, s1));
      k = std::max(k, std::abs(r.curvature_1pm));
      speed = std::max(speed, r.speed);
    }
    const double tmax = max_abs_t(road, si, s);
    const double k_eff = k / std::max(0.2, 1.0 - k * tmax);  // inner side of a curve bends harder
    const double d2 = std::max(lateral_d2(road, si, s), lateral_d2(road, si, std::min(s + h_guess, s1)));
    const double denom = k_eff + d2;
    // Chord error of a curve with curvature k over an arc of length L is about k L^2 / 8.
    const double h = denom > 0.0 ? std::sqrt(8.0 * e / denom) / speed : o.max_step_m / speed;
    return std::clamp(h, o.min_step_m, o.max_step_m);
  };
  std::vector<double> out{s0};
  for (auto it = breaks.begin(); std::next(it) != breaks.end(); ++it) {
    const double a = *it, b = *std::next(it);
    double s = a;
    double h = o.max_step_m;
    while (true) {
      h = step_at(s, h);
      h = step_at(s, h);  // second pass with the probes inside the actual step
      if (s + h >= b - 1e-9 || s + h >= b - 0.25 * o.min_step_m) {
        out.push_back(b);
        break;
      }
      // Spread the remaining length evenly when the last step would be very short.
      const double remain = b - s;
      const int n = static_cast<int>(std::ceil(remain / h));
      s += remain / n;
      out.push_back(s);
    }
  }
  return out;
}

SectionSamples sample_section(const odr::Road& road, std::size_t si, const OpenDriveOptions& o) {
  SectionSamples ss;
  ss.s = sample_positions(road, si, o);
  const auto& sec = road.sections[si];
  ss.ref = road.plan_view.evaluate_sorted(ss.s);
  ss.t[0].reserve(ss.s.size());
  for (double s : ss.s) ss.t[0].push_back(road.border_t(si, 0, s));
  for (int id = 1; id <= static_cast<int>(sec.left.size()); ++id)
    for (double s : ss.s) ss.t[id].push_back(road.border_t(si, id, s));
  for (int id = -1; id >= -static_cast<int>(sec.right.size()); --id)
    for (double s : ss.s) ss.t[id].push_back(road.border_t(si, id, s));
  return ss;
}

Eigen::Vector2d at(const odr::RefPoint& r, double t) {
  return r.pose.position + t * Eigen::Vector2d(-std::sin(r.pose.yaw_rad), std::cos(r.pose.yaw_rad));
}

double signed_area(const std::vector<Eigen::Vector2d>& ring) {
  double a = 0.0;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const auto& p = ring[i];
    const auto& q = ring[(i + 1) % ring.size()];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;
}

/// Drops consecutive duplicates (and a closing repeat) and orients the ring counter-clockwise.
Polygon2 make_ccw_polygon(std::vector<Eigen::Vector2d> pts) {
  std::vector<Eigen::Vector2d> ring;
  for (const auto& p : pts)
    if (ring.empty() || (ring.back() - p).norm() > 1e-9) ring.push_back(p);
  while (ring.size() > 1 && (ring.front() - ring.back()).norm() <= 1e-9) ring.pop_back();
  if (signed_area(ring) < 0.0) std::reverse(ring.begin(), ring.end());
  return Polygon2{ring};
}

double total_turn(const Polyline2& line) {
  double turn = 0.0;
  for (std::size_t i = 2; i < line.size(); ++i) {
    const Eigen::Vector2d a = line[i - 1] - line[i - 2], b = line[i] - line[i - 1];
    if (a.norm() < 1e-9 || b.norm() < 1e-9) continue;
    turn += std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
  }
  return turn;
}

struct LaneInfo {
  const odr::Road* road = nullptr;
  std::size_t section = 0;
  const odr::Lane* lane = nullptr;
  bool forward = true;
  bool bidir = false;
  std::string id;
};

class Converter {
 public:
  Converter(const OpenDriveMap& m, const OpenDriveOptions& o) : m_(m), o_(o) {}
  scene::Map run();

 private:
  void convert_section(const odr::Road& road, std::size_t si);
  void add_topology();
  void add_zones();
  void add_objects();
  void add_signals();
  std::vector<std::string> signal_lanes(const odr::Road& road, const odr::Signal& s, bool use_orientation = true) const;
  std::vector<std::string> predecessors_of(const std::vector<std::string>& lanes) const;
  std::optional<std::pair<Polyline2, std::vector<std::string>>> line_across(const odr::Road& road, double s,
                                                                            const std::vector<std::string>& lanes) const;

  const OpenDriveMap& m_;
  const OpenDriveOptions& o_;
  scene::Map out_;
  std::map<std::string, scene::Lane> lanes_;  // by id
  std::map<std::string, LaneInfo> info_;
  std::map<std::string, std::vector<Polyline2>> junction_points_;  // junction id -> drivable lane borders
  std::map<std::string, std::set<std::string>> explicit_stop_signals_;
};

void Converter::convert_section(const odr::Road& road, std::size_t si) {
  const auto& sec = road.sections[si];
  if (sec.s1_m - sec.s0_m < 1e-6) return;
  const SectionSamples ss = sample_section(road, si, o_);
  const std::size_t n = ss.s.size();
  auto border_points = [&](int id) {
    Polyline2 pts(n);
    const auto& t = ss.t.at(id);
    for (std::size_t k = 0; k < n; ++k) pts[k] = at(ss.ref[k], t[k]);
    return pts;
  };
  auto mark_of = [&](int owner) -> BorderRule {
    const odr::Lane* l = sec.find(owner);
    const odr::RoadMark* rm = l ? dominant_mark(l->marks, sec.s0_m, sec.s1_m) : nullptr;
    return rm ? border_rule(*rm, owner) : BorderRule{};
  };
  auto included = [&](const odr::Lane& lane) {
    if (o_.skip_none_lanes && lane.type == "none") return false;
    const int inner = lane.id > 0 ? lane.id - 1 : lane.id + 1;
    double wmax = 0.0;
    for (std::size_t k = 0; k < n; ++k) wmax = std::max(wmax, std::abs(ss.t.at(lane.id)[k] - ss.t.at(inner)[k]));
    return wmax >= o_.min_lane_width_m;
  };
  for (const auto* side : {&sec.left, &sec.right}) {
    for (const odr::Lane& lane : *side) {
      if (!included(lane)) continue;
      const int inner_id = lane.id > 0 ? lane.id - 1 : lane.id + 1;
      LaneInfo li{&road, si, &lane, lane_travels_forward(road, lane), is_bidirectional(lane),
                  scene_lane_id(road.id, si, lane.id)};
      scene::Lane sl;
      sl.id = li.id;
      sl.type = scene_lane_type(lane.type);
      sl.bidirectional = li.bidir;
      Polyline2 inner = border_points(inner_id), outer = border_points(lane.id);
      Polyline2 center(n);
      for (std::size_t k = 0; k < n; ++k) center[k] = at(ss.ref[k], 0.5 * (ss.t.at(inner_id)[k] + ss.t.at(lane.id)[k]));
      if (is_drivable(lane.type, o_.drivable)) {
        std::vector<Eigen::Vector2d> ring = inner;
        ring.insert(ring.end(), outer.rbegin(), outer.rend());
        Polygon2 poly = make_ccw_polygon(std::move(ring));
        if (poly.vertices.size() >= 3 && std::abs(signed_area(poly.vertices)) > 1e-6)
          out_.drivable.push_back(PolygonWithHoles2{poly, {}});
        if (road.is_connecting()) {
          junction_points_[road.junction].push_back(inner);
          junction_points_[road.junction].push_back(outer);
        }
      }
      const BorderRule inner_rule = mark_of(inner_id), outer_rule = mark_of(lane.id);
      // The inner border lies on the +t side of right lanes and on the -t side of left lanes.
      const bool inner_on_plus = lane.id < 0;
      const bool left_is_plus = li.forward;
      const bool left_is_inner = inner_on_plus == left_is_plus;
      if (!li.forward) {
        std::reverse(inner.begin(), inner.end());
        std::reverse(outer.begin(), outer.end());
        std::reverse(center.begin(), center.end());
      }
      sl.centerline = std::move(center);
      sl.left.polyline = left_is_inner ? inner : outer;
      sl.right.polyline = left_is_inner ? outer : inner;
      sl.left.marking = scene_marking(left_is_inner ? inner_rule : outer_rule, li.forward);
      sl.right.marking = scene_marking(left_is_inner ? outer_rule : inner_rule, li.forward);
      // Speed: the lane's own <speed>, else the road <type><speed> in force at the section start.
      for (const auto& sp : lane.speeds)
        if (sp.s0_m <= sec.s0_m + 1e-6 || !sl.speed_limit_mps) sl.speed_limit_mps = sp.max_mps;
      if (!sl.speed_limit_mps) {
        for (const auto& rec : road.speeds)
          if (rec.s0_m <= sec.s0_m + 1e-6) sl.speed_limit_mps = rec.max_mps;
      }
      if (road.is_connecting()) {
        sl.junction_id = "junction:" + road.junction;
        if (!li.bidir) {
          const double turn = total_turn(sl.centerline);
          if (std::abs(turn) <= o_.straight_max_rad) sl.turn = "straight";
          else if (std::abs(turn) >= o_.uturn_min_rad) sl.turn = "uturn";
          else sl.turn = turn > 0.0 ? "left" : "right";
        }
      }
      info_[sl.id] = li;
      lanes_[sl.id] = std::move(sl);
    }
  }
  // Neighbours (need all lanes of the section first).
  for (const auto* side : {&sec.left, &sec.right}) {
    for (const odr::Lane& lane : *side) {
      auto it = lanes_.find(scene_lane_id(road.id, si, lane.id));
      if (it == lanes_.end()) continue;
      const bool fwd = info_.at(it->first).forward;
      auto neighbour = [&](bool plus_side) -> std::optional<scene::Neighbor> {
        int nid = plus_side ? lane.id + 1 : lane.id - 1;
        if (nid == 0) nid = plus_side ? 1 : -1;
        const std::string id = scene_lane_id(road.id, si, nid);
        auto jt = info_.find(id);
        if (jt == info_.end() || !lanes_.count(id)) return std::nullopt;
        const bool same = jt->second.forward == fwd && !jt->second.bidir && !info_.at(it->first).bidir;
        return scene::Neighbor{id, same};
      };
      it->second.left_neighbor = neighbour(fwd);
      it->second.right_neighbor = neighbour(!fwd);
    }
  }
}

void Converter::add_topology() {
  std::map<odr::LaneEnd, std::vector<odr::LaneEnd>> adj;
  for (const auto& [a, b] : m_.lane_end_links) {
    adj[a].push_back(b);
    adj[b].push_back(a);
  }
  auto exit_end = [](const LaneInfo& li) { return li.forward ? ContactPoint::kEnd : ContactPoint::kStart; };
  auto entry_end = [](const LaneInfo& li) { return li.forward ? ContactPoint::kStart : ContactPoint::kEnd; };
  for (auto& [id, lane] : lanes_) {
    const LaneInfo& li = info_.at(id);
    std::set<std::string> succ, pred;
    for (const bool is_succ : {true, false}) {
      std::vector<ContactPoint> ends;
      if (li.bidir) ends = {is_succ ? ContactPoint::kEnd : ContactPoint::kStart};
      else ends = {is_succ ? exit_end(li) : entry_end(li)};
      for (const ContactPoint e : ends) {
        auto it = adj.find({li.road->id, li.section, li.lane->id, e});
        if (it == adj.end()) continue;
        for (const odr::LaneEnd& other : it->second) {
          const std::string oid = scene_lane_id(other.road, other.section, other.lane);
          auto ot = info_.find(oid);
          if (ot == info_.end()) continue;
          const ContactPoint want = is_succ ? entry_end(ot->second) : exit_end(ot->second);
          if (!ot->second.bidir && other.end != want) continue;  // opposing direction: not a flow
          (is_succ ? succ : pred).insert(oid);
        }
      }
    }
    lane.successors.assign(succ.begin(), succ.end());
    lane.predecessors.assign(pred.begin(), pred.end());
  }
}

void Converter::add_zones() {
  for (const auto& [jid, lines] : junction_points_) {
    std::vector<Eigen::Vector2d> pts;
    for (const auto& l : lines) pts.insert(pts.end(), l.begin(), l.end());
    Polygon2 hull{scene::convex_hull(std::move(pts), 1e-9)};
    if (hull.vertices.size() < 3) continue;
    out_.zones.push_back({"junction:" + jid, scene::ZoneKind::kJunction, std::move(hull)});
  }
}

/// World points of an object's outline (or its length x width box).
std::vector<Eigen::Vector2d> object_outline(const odr::Road& road, const odr::Object& o) {
  const odr::RefPoint ref = road.plan_view.evaluate(o.s_m);
  const Eigen::Vector2d origin = road.world(o.s_m, o.t_m);
  const double h = ref.pose.yaw_rad + o.hdg_rad;
  const double c = std::cos(h), s = std::sin(h);
  auto local = [&](double u, double v) { return Eigen::Vector2d(origin.x() + c * u - s * v, origin.y() + s * u + c * v); };
  std::vector<Eigen::Vector2d> pts;
  if (!o.corners_local.empty()) {
    for (const auto& p : o.corners_local) pts.push_back(local(p.x(), p.y()));
  } else if (!o.corners_road.empty()) {
    for (const auto& p : o.corners_road) pts.push_back(road.world(p.x(), p.y()));
  } else if (o.length_m > 0.0 && o.width_m > 0.0) {
    const double a = 0.5 * o.length_m, b = 0.5 * o.width_m;
    pts = {local(-a, -b), local(a, -b), local(a, b), local(-a, b)};
  }
  return pts;
}

std::optional<std::pair<Polyline2, std::vector<std::string>>> Converter::line_across(
    const odr::Road& road, double s, const std::vector<std::string>& lanes) const {
  if (lanes.empty()) return std::nullopt;
  double tmin = 1e300, tmax = -1e300;
  for (const auto& id : lanes) {
    const LaneInfo& li = info_.at(id);
    const double ss = std::clamp(s, road.sections[li.section].s0_m, road.sections[li.section].s1_m);
    const auto b = detail::lane_borders(road, li.section, li.lane->id, ss);
    tmin = std::min({tmin, b.inner_t, b.outer_t});
    tmax = std::max({tmax, b.inner_t, b.outer_t});
  }
  return std::make_pair(Polyline2{road.world(s, tmin), road.world(s, tmax)}, lanes);
}

void Converter::add_objects() {
  for (const auto& [rid, road] : m_.roads) {
    for (const odr::Object& o : road.objects) {
      const std::string id = "road:" + rid + "/object:" + o.id;
      std::vector<Eigen::Vector2d> pts = object_outline(road, o);
      if (o.type == "crosswalk") {
        Polygon2 poly = make_ccw_polygon(pts);
        if (poly.vertices.size() >= 3) out_.crosswalks.push_back({id, std::move(poly)});
        continue;
      }
      // CARLA "StopLine": a (zero-width) outline across the approach lanes.
      Polyline2 line;
      for (const auto& p : pts)
        if (line.empty() || (line.back() - p).norm() > 1e-6) line.push_back(p);
      if (line.size() < 2) continue;
      const std::size_t si = road.section_at(o.s_m);
      const odr::RefPoint ref = road.plan_view.evaluate(o.s_m);
      const Eigen::Vector2d nrm(-std::sin(ref.pose.yaw_rad), std::cos(ref.pose.yaw_rad));
      double lo = 1e300, hi = -1e300;
      for (const auto& p : line) {
        const double t = (p - ref.pose.position).dot(nrm);
        lo = std::min(lo, t), hi = std::max(hi, t);
      }
      std::vector<std::string> lane_ids;
      const auto& sec = road.sections[si];
      for (const auto* side : {&sec.left, &sec.right})
        for (const auto& lane : *side) {
          const std::string lid = scene_lane_id(rid, si, lane.id);
          if (!info_.count(lid) || !is_drivable(lane.type, o_.drivable)) continue;
          const auto b = detail::lane_borders(road, si, lane.id, o.s_m);
          const double a = std::min(b.inner_t, b.outer_t), c = std::max(b.inner_t, b.outer_t);
          if (std::min(c, hi) - std::max(a, lo) > 0.25 * (c - a)) lane_ids.push_back(lid);
        }
      if (lane_ids.empty()) continue;
      // Control: a traffic light whose lanes are these lanes or their (next-but-one) successors.
      std::optional<std::string> sig;
      std::set<std::string> reach(lane_ids.begin(), lane_ids.end());
      for (int hop = 0; hop < 2; ++hop) {
        std::set<std::string> next = reach;
        for (const auto& l : reach)
          for (const auto& s2 : lanes_.at(l).successors) next.insert(s2);
        reach = std::move(next);
      }
      for (const auto& signal : out_.signals) {
        for (const auto& cl : signal.controlled_lanes)
          if (reach.count(cl)) sig = signal.id;
        if (sig) break;
      }
      if (!sig) continue;  // a painted stop line with no known control is not a rule input
      explicit_stop_signals_[*sig].insert(id);
      out_.stop_lines.push_back({id, line, lane_ids, scene::StopControl::kSignal, sig});
    }
  }
}

std::vector<std::string> Converter::signal_lanes(const odr::Road& road, const odr::Signal& s, bool use_orientation) const {
  std::vector<std::string> out;
  const std::size_t si = road.section_at(s.s_m);
  const auto& sec = road.sections[si];
  for (const auto* side : {&sec.left, &sec.right})
    for (const auto& lane : *side) {
      const std::string id = scene_lane_id(road.id, si, lane.id);
      auto it = info_.find(id);
      if (it == info_.end()) continue;
      if (!is_driving_type(lane.type) && lane.type != "bidirectional") continue;
      if (!s.validity.empty()) {
        bool ok = false;
        for (const auto& v : s.validity) ok = ok || (lane.id >= v.from_lane && lane.id <= v.to_lane);
        if (!ok) continue;
      }
      if (use_orientation && !it->second.bidir) {
        if (s.orientation == "+" && !it->second.forward) continue;
        if (s.orientation == "-" && it->second.forward) continue;
      }
      out.push_back(id);
    }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::string> Converter::predecessors_of(const std::vector<std::string>& lanes) const {
  std::set<std::string> out;
  for (const auto& l : out_.lanes)
    for (const auto& succ : l.successors)
      if (std::find(lanes.begin(), lanes.end(), succ) != lanes.end()) out.insert(l.id);
  return {out.begin(), out.end()};
}

enum class SignalKind { kLight, kStop, kYield, kOther };

SignalKind signal_kind(const odr::Signal& s) {
  if (s.type == "1000001") return SignalKind::kLight;
  if (s.type == "206") return SignalKind::kStop;
  if (s.type == "205") return SignalKind::kYield;
  if (s.dynamic) return SignalKind::kLight;
  return SignalKind::kOther;
}

void Converter::add_signals() {
  std::map<std::string, const odr::Signal*> originals;
  for (const auto& [rid, road] : m_.roads)
    for (const auto& s : road.signals)
      if (!s.is_reference) originals.emplace(s.id, &s);
  std::map<std::string, scene::Signal> signals;
  struct Derived {
    std::string signal_id;
    SignalKind kind;
    const odr::Road* road;
    double s;
    std::vector<std::string> lanes;
    std::vector<std::string> line_lanes;  // the stop line's lanes (empty: `lanes`)
  };
  std::vector<Derived> derived;
  for (const auto& [rid, road] : m_.roads) {
    for (const auto& s : road.signals) {
      auto ot = originals.find(s.id);
      if (ot == originals.end()) continue;  // dangling reference
      const SignalKind kind = signal_kind(*ot->second);
      if (kind == SignalKind::kOther) continue;
      std::vector<std::string> lanes = signal_lanes(road, s);
      if (lanes.empty() && road.is_connecting()) {
        // CARLA towns: the light's <signal> on the approach road selects no lane (validity 0..0), and its
        // references on the connecting roads name their lanes by validity with an orientation that does not
        // match their travel direction. Such a reference controls the lanes its validity names; they are
        // stopped at their entry (the junction end of the incoming lanes).
        lanes = signal_lanes(road, s, false);
        for (const bool fwd : {true, false}) {
          std::vector<std::string> group;
          for (const auto& id : lanes)
            if (info_.at(id).forward == fwd) group.push_back(id);
          if (group.empty()) continue;
          const auto& sec = road.sections[info_.at(group.front()).section];
          std::vector<std::string> line_lanes = predecessors_of(group);
          line_lanes.insert(line_lanes.end(), group.begin(), group.end());
          std::sort(line_lanes.begin(), line_lanes.end());
          derived.push_back({s.id, kind, &road, fwd ? sec.s0_m : sec.s1_m, group, line_lanes});
        }
        if (kind == SignalKind::kLight) {
          scene::Signal& sig = signals["signal:" + s.id];
          sig.id = "signal:" + s.id;
          sig.controlled_lanes.insert(sig.controlled_lanes.end(), lanes.begin(), lanes.end());
        }
        continue;
      }
      if (kind == SignalKind::kLight) {
        scene::Signal& sig = signals["signal:" + s.id];
        sig.id = "signal:" + s.id;
        sig.controlled_lanes.insert(sig.controlled_lanes.end(), lanes.begin(), lanes.end());
        if (!s.is_reference) {
          const double yaw = road.plan_view.evaluate(s.s_m).pose.yaw_rad + (s.orientation == "-" ? std::numbers::pi : 0.0);
          sig.position = Pose2{road.world(s.s_m, s.t_m), wrap_angle(yaw)};
        }
      }
      if (!lanes.empty()) derived.push_back({s.id, kind, &road, s.s_m, lanes, {}});
    }
  }
  for (auto& [id, sig] : signals) {
    std::sort(sig.controlled_lanes.begin(), sig.controlled_lanes.end());
    sig.controlled_lanes.erase(std::unique(sig.controlled_lanes.begin(), sig.controlled_lanes.end()), sig.controlled_lanes.end());
    out_.signals.push_back(sig);
  }
  // Explicit StopLine objects take the control of the light they precede; the rest are derived below.
  add_objects();
  std::set<std::string> used_ids, entry_keys;
  for (const auto& sl : out_.stop_lines) used_ids.insert(sl.id);
  for (const Derived& d : derived) {
    const std::string sid = "signal:" + d.signal_id;
    if (d.kind == SignalKind::kLight && explicit_stop_signals_.count(sid)) continue;
    auto line = line_across(*d.road, d.s, d.lanes);
    if (!line) continue;
    if (!d.line_lanes.empty()) {
      // One entry line per signal and approach: the connecting roads leaving one incoming lane share it.
      std::string incoming, all;
      for (const auto& l : d.line_lanes) {
        all += l + ",";
        if (!info_.at(l).road->is_connecting()) incoming += l + ",";
      }
      const std::string key = "signal:" + d.signal_id + "|" + (incoming.empty() ? all : incoming);
      if (!entry_keys.insert(key).second) continue;
      line->second = d.line_lanes;
    }
    std::string id = "stop:" + d.signal_id + "/road:" + d.road->id;
    for (int k = 2; used_ids.count(id); ++k) id = "stop:" + d.signal_id + "/road:" + d.road->id + "#" + std::to_string(k);
    used_ids.insert(id);
    scene::StopLine st;
    st.id = id;
    st.line = line->first;
    st.lane_ids = line->second;
    st.control = d.kind == SignalKind::kLight ? scene::StopControl::kSignal
                 : d.kind == SignalKind::kStop ? scene::StopControl::kStopSign
                                               : scene::StopControl::kYield;
    if (d.kind == SignalKind::kLight) st.signal_id = sid;
    out_.stop_lines.push_back(std::move(st));
  }
}

scene::Map Converter::run() {
  out_.name = std::filesystem::path(m_.file).stem().string();
  for (const auto& [rid, road] : m_.roads)
    for (std::size_t si = 0; si < road.sections.size(); ++si) convert_section(road, si);
  add_topology();
  add_zones();
  for (auto& [id, lane] : lanes_) out_.lanes.push_back(std::move(lane));
  lanes_.clear();
  // Lanes moved out: rebuild a light lookup for successors used by add_objects.
  for (const auto& l : out_.lanes) lanes_[l.id].successors = l.successors;
  add_signals();
  auto by_id = [](const auto& a, const auto& b) { return a.id < b.id; };
  std::sort(out_.zones.begin(), out_.zones.end(), by_id);
  std::sort(out_.crosswalks.begin(), out_.crosswalks.end(), by_id);
  std::sort(out_.stop_lines.begin(), out_.stop_lines.end(), by_id);
  std::sort(out_.signals.begin(), out_.signals.end(), by_id);
  return std::move(out_);
}

}  // namespace

scene::Map to_scene_map(const OpenDriveMap& odr, const OpenDriveOptions& options) {
  Converter c(odr, options);
  return c.run();
}

}  // namespace cf::io
