// CommonRoad lanelets: parsing (bounds, markings, topology, adjacency with driving direction, stop lines,
// types, users, 2018b speed limits) and lanelet geometry (centreline, surface ring).

#include <algorithm>
#include <cmath>
#include <set>

#include "commonroad_detail.hpp"

namespace cf::io::detail {

namespace {

const std::set<std::string>& known_markings() {
  static const std::set<std::string> k = {"dashed", "solid", "broad_dashed", "broad_solid", "unknown", "no_marking"};
  return k;
}

const std::set<std::string>& known_lanelet_types() {
  static const std::set<std::string> k = {"urban",    "interstate",      "country",   "highway",  "sidewalk",
                                          "crosswalk", "busLane",        "bicycleLane", "exitRamp", "mainCarriageWay",
                                          "accessRamp", "shoulder",      "driveWay",  "busStop",  "unknown",
                                          "parking",  "restricted"};
  return k;
}

CrBound parse_bound(CrContext& c, const pugi::xml_node& lanelet, const char* name) {
  CrBound b;
  const pugi::xml_node n = lanelet.child(name);
  if (!n) {
    c.error(lanelet, std::string("missing <") + name + ">");
    return b;
  }
  c.check_children(n, {"point", "lineMarking"});
  auto pts = c.points(n);
  if (pts) b.points = std::move(*pts);
  if (const pugi::xml_node m = n.child("lineMarking")) {
    b.marking = m.child_value();
    if (!known_markings().count(b.marking)) c.error(m, "unknown lineMarking \"" + b.marking + "\"");
  }
  if (pts && dedupe(b.points).size() < 2) c.error(n, "a bound needs at least 2 distinct points");
  return b;
}

std::optional<CrAdjacent> parse_adjacent(CrContext& c, const pugi::xml_node& lanelet, const char* name) {
  const pugi::xml_node n = lanelet.child(name);
  if (!n) return std::nullopt;
  CrAdjacent a;
  a.ref = c.int_attr(n, "ref").value_or(0);
  const std::string dir = n.attribute("drivingDir").value();
  if (dir == "same" || dir == "opposite") {
    a.same_direction = dir == "same";
  } else {
    c.error(n, "attribute drivingDir must be \"same\" or \"opposite\", got \"" + dir + "\"");
  }
  if (n.next_sibling(name)) c.error(n.next_sibling(name), std::string("more than one <") + name + ">");
  return a;
}

std::vector<std::int64_t> refs(CrContext& c, const pugi::xml_node& parent, const char* name) {
  std::vector<std::int64_t> out;
  for (pugi::xml_node n = parent.child(name); n; n = n.next_sibling(name))
    if (auto r = c.int_attr(n, "ref")) out.push_back(*r);
  return out;
}

std::vector<std::string> texts(const pugi::xml_node& parent, const char* name) {
  std::vector<std::string> out;
  for (pugi::xml_node n = parent.child(name); n; n = n.next_sibling(name)) out.emplace_back(n.child_value());
  return out;
}

}  // namespace

CrLanelet parse_lanelet(CrContext& c, const pugi::xml_node& n, bool v2018b) {
  c.check_children(n, {"leftBound", "rightBound", "predecessor", "successor", "adjacentLeft", "adjacentRight",
                       "stopLine", "laneletType", "userOneWay", "userBidirectional", "trafficSignRef",
                       "trafficLightRef", "speedLimit"});
  CrLanelet l;
  l.source = c.source_of(n);
  l.id = c.int_attr(n, "id").value_or(0);
  l.left = parse_bound(c, n, "leftBound");
  l.right = parse_bound(c, n, "rightBound");
  l.predecessors = refs(c, n, "predecessor");
  l.successors = refs(c, n, "successor");
  l.adjacent_left = parse_adjacent(c, n, "adjacentLeft");
  l.adjacent_right = parse_adjacent(c, n, "adjacentRight");
  l.types = texts(n, "laneletType");
  for (pugi::xml_node t = n.child("laneletType"); t; t = t.next_sibling("laneletType"))
    if (!known_lanelet_types().count(t.child_value())) c.error(t, std::string("unknown laneletType \"") + t.child_value() + "\"");
  l.user_one_way = texts(n, "userOneWay");
  l.user_bidirectional = texts(n, "userBidirectional");
  l.sign_refs = refs(c, n, "trafficSignRef");
  l.light_refs = refs(c, n, "trafficLightRef");
  if (const pugi::xml_node sl = n.child("stopLine")) {
    c.check_children(sl, {"point", "lineMarking", "trafficSignRef", "trafficLightRef"});
    CrStopLine s;
    if (auto pts = c.points(sl)) s.points = std::move(*pts);
    if (!s.points.empty() && s.points.size() != 2)
      c.error(sl, "a stop line has 0 or 2 points, got " + std::to_string(s.points.size()));
    else if (s.points.size() == 2 && s.points[0] == s.points[1])
      c.error(sl, "the two stop-line points coincide");
    if (const pugi::xml_node m = sl.child("lineMarking")) s.marking = m.child_value();
    s.sign_refs = refs(c, sl, "trafficSignRef");
    s.light_refs = refs(c, sl, "trafficLightRef");
    l.stop_line = std::move(s);
  }
  if (const pugi::xml_node sp = n.child("speedLimit")) {
    if (!v2018b) c.warning(sp, "<speedLimit> is a 2018b element (read anyway)");
    if (auto v = c.number_text(sp)) {
      if (*v <= 0) c.error(sp, "speedLimit must be > 0");
      else l.speed_limit_mps = *v;
    }
  }
  if (!v2018b && l.types.empty()) c.warning(n, "no <laneletType> (2020a requires one): taken as a driving lanelet");
  return l;
}

Polyline2 dedupe(const Polyline2& p) {
  Polyline2 out;
  out.reserve(p.size());
  for (const auto& q : p)
    if (out.empty() || q != out.back()) out.push_back(q);
  return out;
}

namespace {

/// The polyline resampled at `n` points evenly spaced in arc length (n >= 2, line with >= 2 points).
Polyline2 resample(const Polyline2& line, std::size_t n) {
  std::vector<double> s(line.size(), 0.0);
  for (std::size_t i = 1; i < line.size(); ++i) s[i] = s[i - 1] + (line[i] - line[i - 1]).norm();
  Polyline2 out;
  std::size_t seg = 1;
  for (std::size_t k = 0; k < n; ++k) {
    const double target = s.back() * static_cast<double>(k) / static_cast<double>(n - 1);
    while (seg + 1 < line.size() && s[seg] < target) ++seg;
    const double len = s[seg] - s[seg - 1];
    const double t = len > 0 ? std::clamp((target - s[seg - 1]) / len, 0.0, 1.0) : 0.0;
    out.push_back(line[seg - 1] + t * (line[seg] - line[seg - 1]));
  }
  return out;
}

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

int orient(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const double v = cross(b - a, c - a);
  return (v > 0) - (v < 0);
}

bool on_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  return std::min(a.x(), b.x()) <= p.x() && p.x() <= std::max(a.x(), b.x()) && std::min(a.y(), b.y()) <= p.y() &&
         p.y() <= std::max(a.y(), b.y());
}

bool segments_touch(const Eigen::Vector2d& p1, const Eigen::Vector2d& p2, const Eigen::Vector2d& q1,
                    const Eigen::Vector2d& q2) {
  const int o1 = orient(p1, p2, q1), o2 = orient(p1, p2, q2), o3 = orient(q1, q2, p1), o4 = orient(q1, q2, p2);
  if (o1 != o2 && o3 != o4) return true;
  return (o1 == 0 && on_segment(p1, p2, q1)) || (o2 == 0 && on_segment(p1, p2, q2)) ||
         (o3 == 0 && on_segment(q1, q2, p1)) || (o4 == 0 && on_segment(q1, q2, p2));
}

/// The same simplicity test as the native scene reader (non-adjacent edges never touch, adjacent edges
/// never fold back), so that every ring we write reads back.
bool is_simple(const std::vector<Eigen::Vector2d>& v) {
  const std::size_t n = v.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const Eigen::Vector2d &a1 = v[i], &a2 = v[(i + 1) % n], &b1 = v[j], &b2 = v[(j + 1) % n];
      const bool next = j == i + 1, wrap = i == 0 && j == n - 1;
      if (next || wrap) {
        const Eigen::Vector2d s = next ? a2 : a1, a = next ? a1 : a2, b = next ? b2 : b1;
        if (cross(a - s, b - s) == 0.0 && (a - s).dot(b - s) > 0.0) return false;
        continue;
      }
      if (segments_touch(a1, a2, b1, b2)) return false;
    }
  }
  return true;
}

}  // namespace

Polyline2 lanelet_centerline(const CrLanelet& l) {
  const Polyline2 left = dedupe(l.left.points), right = dedupe(l.right.points);
  if (left.size() < 2 || right.size() < 2) return {};
  Polyline2 a = l.left.points, b = l.right.points;
  if (a.size() != b.size()) {
    const std::size_t n = std::max(left.size(), right.size());
    a = resample(left, n);
    b = resample(right, n);
  }
  Polyline2 c(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) c[i] = 0.5 * (a[i] + b[i]);
  return dedupe(c);
}

namespace {

/// The polyline moved by `d_m` along its left normal (negative: to the right); tangents of the neighbouring
/// points (one-sided at the ends). Precondition: no repeated consecutive points.
Polyline2 offset_left(const Polyline2& p, double d_m) {
  if (d_m == 0.0 || p.size() < 2) return p;
  Polyline2 out(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d t = (p[std::min(i + 1, p.size() - 1)] - p[i > 0 ? i - 1 : 0]).normalized();
    out[i] = p[i] + d_m * Eigen::Vector2d(-t.y(), t.x());
  }
  return out;
}

/// The polyline with its first / last point moved outwards along the end tangent.
Polyline2 extend_ends(Polyline2 p, double back_m, double ahead_m) {
  if (p.size() < 2) return p;
  p.front() -= back_m * (p[1] - p[0]).normalized();
  p.back() += ahead_m * (p[p.size() - 1] - p[p.size() - 2]).normalized();
  return p;
}

}  // namespace

std::vector<Eigen::Vector2d> lanelet_ring(const CrLanelet& l, double widen_left_m, double widen_right_m,
                                          double extend_back_m, double extend_ahead_m) {
  std::vector<Eigen::Vector2d> ring =
      extend_ends(offset_left(dedupe(l.left.points), widen_left_m), extend_back_m, extend_ahead_m);
  const Polyline2 right = extend_ends(offset_left(dedupe(l.right.points), -widen_right_m), extend_back_m, extend_ahead_m);
  for (auto it = right.rbegin(); it != right.rend(); ++it)
    if (ring.empty() || *it != ring.back()) ring.push_back(*it);
  while (ring.size() > 1 && ring.back() == ring.front()) ring.pop_back();
  if (ring.size() < 3) return {};
  double area = 0.0;
  for (std::size_t i = 0; i < ring.size(); ++i) area += cross(ring[i], ring[(i + 1) % ring.size()]);
  if (std::abs(area) < 2e-9) return {};
  if (area < 0) std::reverse(ring.begin(), ring.end());
  if (!is_simple(ring)) return {};
  return ring;
}

}  // namespace cf::io::detail
