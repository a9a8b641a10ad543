// OpenDRIVE XML -> cf::io::OpenDriveMap, with lane-link resolution and the geometry-closure check.
// Every problem becomes a cf::Diagnostic (file, XML line:column, element path); nothing is thrown.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>

#include <pugixml.hpp>

#include "cf/io/opendrive.hpp"
#include "opendrive_detail.hpp"

namespace cf::io {
namespace odr {

double eval_piecewise(const std::vector<Cubic>& entries, double s_m) {
  if (entries.empty()) return 0.0;
  auto it = std::upper_bound(entries.begin(), entries.end(), s_m,
                             [](double s, const Cubic& c) { return s < c.s0_m; });
  const Cubic& c = (it == entries.begin()) ? entries.front() : *(it - 1);
  return c.value(s_m);
}

double eval_piecewise_d2(const std::vector<Cubic>& entries, double s_m) {
  if (entries.empty()) return 0.0;
  auto it = std::upper_bound(entries.begin(), entries.end(), s_m,
                             [](double s, const Cubic& c) { return s < c.s0_m; });
  const Cubic& c = (it == entries.begin()) ? entries.front() : *(it - 1);
  return std::abs(c.second_derivative(s_m));
}

const Lane* LaneSection::find(int lane_id) const {
  if (lane_id == 0) return &center;
  const auto& side = lane_id > 0 ? left : right;
  const std::size_t idx = static_cast<std::size_t>(std::abs(lane_id)) - 1;
  if (idx < side.size() && side[idx].id == lane_id) return &side[idx];
  return nullptr;
}

double Road::border_t(std::size_t sec, int lane_id, double s_m) const {
  const double offset = eval_piecewise(lane_offsets, s_m);
  if (lane_id == 0) return offset;
  const LaneSection& ls = sections[sec];
  const auto& side = lane_id > 0 ? ls.left : ls.right;
  const double sign = lane_id > 0 ? 1.0 : -1.0;
  const int n = std::abs(lane_id);
  const Lane& outer = side[static_cast<std::size_t>(n) - 1];
  if (outer.widths.empty() && !outer.borders.empty()) return offset + sign * eval_piecewise(outer.borders, s_m);
  double t = offset;
  for (int j = 0; j < n; ++j) {
    const Lane& l = side[static_cast<std::size_t>(j)];
    if (l.widths.empty() && !l.borders.empty()) {
      t = offset + sign * eval_piecewise(l.borders, s_m);
    } else {
      t += sign * eval_piecewise(l.widths, s_m);
    }
  }
  return t;
}

Eigen::Vector2d Road::world(double s_m, double t_m) const {
  const RefPoint r = plan_view.evaluate(s_m);
  return r.pose.position + t_m * Eigen::Vector2d(-std::sin(r.pose.yaw_rad), std::cos(r.pose.yaw_rad));
}

std::size_t Road::section_at(double s_m) const {
  auto it = std::upper_bound(sections.begin(), sections.end(), s_m,
                             [](double s, const LaneSection& ls) { return s < ls.s0_m; });
  if (it == sections.begin()) return 0;
  return static_cast<std::size_t>(it - sections.begin()) - 1;
}

}  // namespace odr

namespace detail {

LaneBorders lane_borders(const odr::Road& road, std::size_t sec, int lane_id, double s_m) {
  const int inner = lane_id > 0 ? lane_id - 1 : lane_id + 1;
  return {road.border_t(sec, inner, s_m), road.border_t(sec, lane_id, s_m)};
}

double end_s(const odr::Road& road, std::size_t sec, odr::ContactPoint end) {
  return end == odr::ContactPoint::kStart ? road.sections[sec].s0_m : road.sections[sec].s1_m;
}

double lane_end_gap(const OpenDriveMap& map, const odr::LaneEnd& a, const odr::LaneEnd& b) {
  const odr::Road& ra = map.roads.at(a.road);
  const odr::Road& rb = map.roads.at(b.road);
  const double sa = end_s(ra, a.section, a.end);
  const double sb = end_s(rb, b.section, b.end);
  const LaneBorders ba = lane_borders(ra, a.section, a.lane, sa);
  const LaneBorders bb = lane_borders(rb, b.section, b.lane, sb);
  const Eigen::Vector2d ai = ra.world(sa, ba.inner_t), ao = ra.world(sa, ba.outer_t);
  const Eigen::Vector2d bi = rb.world(sb, bb.inner_t), bo = rb.world(sb, bb.outer_t);
  const double straight = std::max((ai - bi).norm(), (ao - bo).norm());
  const double crossed = std::max((ai - bo).norm(), (ao - bi).norm());
  return std::min(straight, crossed);
}

}  // namespace detail

namespace {

using odr::ContactPoint;

constexpr std::size_t kMaxErrors = 100;
/// The longest road or geometry accepted (1,000 km): longer is a damaged number, not a road (a 60-byte
/// `length="1e12"` would otherwise be sampled for hours). Within it every loop of the conversion is bounded
/// (at most 2e7 sample steps per lane section at the 0.05 m minimum step).
constexpr double kMaxRoadLengthM = 1e6;

std::string too_long(const char* what, double length_m) {
  std::ostringstream msg;
  msg << "attribute 'length' (" << length_m << " m) is beyond any " << what << " (at most " << kMaxRoadLengthM
      << " m)";
  return msg.str();
}

class Parser {
 public:
  Parser(const std::string& text, std::string file, const OpenDriveOptions& options)
      : text_(text), file_(std::move(file)), options_(options) {
    line_starts_.push_back(0);
    for (std::size_t i = 0; i < text_.size(); ++i)
      if (text_[i] == '\n') line_starts_.push_back(i + 1);
  }

  cf::Result<OpenDriveMap> run();

 private:
  // -- diagnostics ------------------------------------------------------------------------------------
  std::pair<int, int> line_col(std::ptrdiff_t offset) const {
    if (offset < 0) return {0, 0};
    auto it = std::upper_bound(line_starts_.begin(), line_starts_.end(), static_cast<std::size_t>(offset));
    const std::size_t line = static_cast<std::size_t>(it - line_starts_.begin());
    const std::size_t col = static_cast<std::size_t>(offset) - line_starts_[line - 1] + 1;
    return {static_cast<int>(line), static_cast<int>(col)};
  }
  int line_of(const pugi::xml_node& n) const { return line_col(n.offset_debug()).first; }

  void report(Severity sev, const pugi::xml_node& n, const std::string& path, const std::string& msg) {
    if (sev == Severity::kError && errors_ >= kMaxErrors) return;
    Diagnostic d;
    d.severity = sev;
    d.file = file_;
    if (n) std::tie(d.line, d.column) = line_col(n.offset_debug());
    d.field = path;
    d.message = msg;
    if (sev == Severity::kError) ++errors_;
    diags_.push_back(std::move(d));
  }
  void error(const pugi::xml_node& n, const std::string& path, const std::string& msg) {
    report(Severity::kError, n, path, msg);
  }
  void ignored(const pugi::xml_node& n, const std::string& path, const std::string& what) {
    if (!ignored_seen_.insert(what).second) return;
    Diagnostic d;
    d.severity = Severity::kNote;
    d.file = file_;
    d.line = line_of(n);
    d.field = path;
    d.message = "ignored: " + what + " (not needed for the 2-D map; first occurrence)";
    ignored_.push_back(d);
  }

  // -- attributes -------------------------------------------------------------------------------------
  static bool parse_number(const char* s, double& out) {
    while (*s == ' ' || *s == '\t' || *s == '\n' || *s == '\r') ++s;
    if (*s == '\0') return false;
    char* end = nullptr;
    errno = 0;
    out = std::strtod(s, &end);
    while (*end == ' ' || *end == '\t' || *end == '\n' || *end == '\r') ++end;
    return *end == '\0' && errno != ERANGE && std::isfinite(out);
  }
  std::optional<double> req_double(const pugi::xml_node& n, const char* name, const std::string& path) {
    const pugi::xml_attribute a = n.attribute(name);
    if (!a) {
      error(n, path, std::string("missing required attribute '") + name + "'");
      return std::nullopt;
    }
    double v = 0.0;
    if (!parse_number(a.value(), v)) {
      error(n, path, std::string("attribute '") + name + "' is not a finite number: '" + a.value() + "'");
      return std::nullopt;
    }
    return v;
  }
  double opt_double(const pugi::xml_node& n, const char* name, const std::string& path, double def) {
    const pugi::xml_attribute a = n.attribute(name);
    if (!a) return def;
    double v = 0.0;
    if (!parse_number(a.value(), v)) {
      error(n, path, std::string("attribute '") + name + "' is not a finite number: '" + a.value() + "'");
      return def;
    }
    return v;
  }
  std::optional<int> req_int(const pugi::xml_node& n, const char* name, const std::string& path) {
    const auto v = req_double(n, name, path);
    if (!v) return std::nullopt;
    if (*v != std::floor(*v) || std::abs(*v) > 1e6) {
      error(n, path, std::string("attribute '") + name + "' must be an integer, got '" + n.attribute(name).value() + "'");
      return std::nullopt;
    }
    return static_cast<int>(*v);
  }
  std::optional<std::string> req_string(const pugi::xml_node& n, const char* name, const std::string& path) {
    const pugi::xml_attribute a = n.attribute(name);
    if (!a) {
      error(n, path, std::string("missing required attribute '") + name + "'");
      return std::nullopt;
    }
    return std::string(a.value());
  }
  std::optional<ContactPoint> contact(const pugi::xml_node& n, const char* name, const std::string& path,
                                      bool required) {
    const pugi::xml_attribute a = n.attribute(name);
    if (!a) {
      if (required) error(n, path, std::string("missing required attribute '") + name + "'");
      return std::nullopt;
    }
    const std::string v = a.value();
    if (v == "start") return ContactPoint::kStart;
    if (v == "end") return ContactPoint::kEnd;
    error(n, path, std::string("attribute '") + name + "' must be 'start' or 'end', got '" + v + "'");
    return std::nullopt;
  }
  std::optional<double> speed_mps(const pugi::xml_node& n, const std::string& path) {
    const pugi::xml_attribute a = n.attribute("max");
    if (!a) {
      error(n, path, "missing required attribute 'max'");
      return std::nullopt;
    }
    const std::string v = a.value();
    if (v == "no limit" || v == "undefined") return std::nullopt;
    double x = 0.0;
    if (!parse_number(a.value(), x) || x < 0.0) {
      error(n, path, "attribute 'max' must be a non-negative number, 'no limit' or 'undefined', got '" + v + "'");
      return std::nullopt;
    }
    const std::string unit = n.attribute("unit") ? n.attribute("unit").value() : "m/s";
    if (unit == "m/s") return x;
    if (unit == "km/h") return x / 3.6;
    if (unit == "mph") return x * 0.44704;
    error(n, path, "unsupported speed unit '" + unit + "' (expected m/s, km/h or mph)");
    return std::nullopt;
  }

  // -- elements ---------------------------------------------------------------------------------------
  void parse_road(const pugi::xml_node& rn);
  void check_declared_length(const pugi::xml_node& n, const std::string& path, const odr::Road& road);
  void check_turn(const pugi::xml_node& n, const std::string& path, const odr::Geometry& g);
  void parse_plan_view(const pugi::xml_node& pv, const std::string& path, odr::Road& road);
  void parse_lanes(const pugi::xml_node& lanes, const std::string& path, odr::Road& road);
  bool parse_lane(const pugi::xml_node& ln, const std::string& path, double sec_s, odr::Lane& lane);
  void parse_objects(const pugi::xml_node& objs, const std::string& path, odr::Road& road);
  void parse_signals(const pugi::xml_node& sigs, const std::string& path, odr::Road& road);
  void parse_junction(const pugi::xml_node& jn);
  std::optional<odr::RoadLink> parse_road_link(const pugi::xml_node& n, const std::string& path);
  std::vector<odr::Validity> parse_validity(const pugi::xml_node& n, const std::string& path);

  // -- topology ---------------------------------------------------------------------------------------
  void resolve_links();
  void check_gaps();
  void add_link(const odr::LaneEnd& a, const odr::LaneEnd& b) {
    if (b < a) links_.insert({b, a});
    else links_.insert({a, b});
  }

  const std::string& text_;
  std::string file_;
  const OpenDriveOptions& options_;
  std::vector<std::size_t> line_starts_;
  std::vector<Diagnostic> diags_;
  std::vector<Diagnostic> ignored_;
  std::set<std::string> ignored_seen_;
  std::size_t errors_ = 0;
  OpenDriveMap map_;
  std::map<std::string, pugi::xml_node> road_nodes_;
  std::map<std::string, pugi::xml_node> junction_nodes_;
  std::set<std::pair<odr::LaneEnd, odr::LaneEnd>> links_;
};

std::string attr_path(const std::string& parent, const char* elem, const std::string& id) {
  return parent + "/" + elem + "[@id='" + id + "']";
}

cf::Result<OpenDriveMap> Parser::run() {
  pugi::xml_document doc;
  const pugi::xml_parse_result pr = doc.load_buffer(text_.data(), text_.size(), pugi::parse_default, pugi::encoding_utf8);
  if (!pr) {
    Diagnostic d;
    d.file = file_;
    std::tie(d.line, d.column) = line_col(pr.offset);
    d.message = std::string("XML parse error: ") + pr.description();
    return cf::Result<OpenDriveMap>::failure(d);
  }
  const pugi::xml_node root = doc.document_element();
  if (std::string(root.name()) != "OpenDRIVE") {
    Diagnostic d;
    d.file = file_;
    std::tie(d.line, d.column) = line_col(root ? root.offset_debug() : 0);
    d.message = std::string("not an OpenDRIVE file: root element is <") + root.name() + ">";
    return cf::Result<OpenDriveMap>::failure(d);
  }
  map_.file = file_;
  if (const pugi::xml_node h = root.child("header")) {
    // Range-checked before the cast (a fuzzed revMinor="655556e9" made the cast undefined).
    auto revision = [&](const char* key, double fallback) {
      const double v = opt_double(h, key, "/OpenDRIVE/header", fallback);
      if (v >= 0.0 && v <= 1000.0 && v == std::floor(v)) return static_cast<int>(v);
      error(h, "/OpenDRIVE/header", std::string("attribute '") + key + "' must be an integer in [0, 1000]");
      return -1;
    };
    map_.rev_major = revision("revMajor", 1);
    map_.rev_minor = revision("revMinor", 4);
    if (const pugi::xml_node g = h.child("geoReference")) map_.geo_reference = g.text().get();
    if (map_.rev_major != 1) error(h, "/OpenDRIVE/header", "unsupported OpenDRIVE revision " +
                                                              std::to_string(map_.rev_major) + "." +
                                                              std::to_string(map_.rev_minor) + " (expected 1.x)");
  }
  for (const pugi::xml_node& n : root.children()) {
    const std::string name = n.name();
    if (name == "road") parse_road(n);
    else if (name == "junction") parse_junction(n);
    else if (name == "controller") ignored(n, "/OpenDRIVE/controller", "<controller> (light phases come from logs)");
  }
  if (!has_errors(diags_)) resolve_links();
  if (!has_errors(diags_)) check_gaps();
  if (has_errors(diags_)) {
    std::vector<Diagnostic> errs;
    for (auto& d : diags_)
      if (d.severity == Severity::kError) errs.push_back(std::move(d));
    return cf::Result<OpenDriveMap>(std::move(errs));
  }
  map_.lane_end_links.assign(links_.begin(), links_.end());
  map_.ignored = ignored_;
  cf::Result<OpenDriveMap> result(std::move(map_));
  for (auto& d : diags_) result.add_warning(std::move(d));
  for (const auto& d : ignored_) result.add_warning(d);
  return result;
}

std::optional<odr::RoadLink> Parser::parse_road_link(const pugi::xml_node& n, const std::string& path) {
  odr::RoadLink link;
  link.line = line_of(n);
  const auto type = req_string(n, "elementType", path);
  const auto id = req_string(n, "elementId", path);
  if (!type || !id) return std::nullopt;
  if (*type == "road") {
    link.type = odr::RoadLink::Type::kRoad;
    link.contact = contact(n, "contactPoint", path, true);
    if (!link.contact) return std::nullopt;
  } else if (*type == "junction") {
    link.type = odr::RoadLink::Type::kJunction;
  } else {
    error(n, path, "attribute 'elementType' must be 'road' or 'junction', got '" + *type + "'");
    return std::nullopt;
  }
  link.element_id = *id;
  return link;
}

void Parser::parse_road(const pugi::xml_node& rn) {
  const auto id = req_string(rn, "id", "/OpenDRIVE/road");
  if (!id) return;
  const std::string path = attr_path("/OpenDRIVE", "road", *id);
  if (map_.roads.count(*id)) {
    error(rn, path, "duplicate road id '" + *id + "'");
    return;
  }
  odr::Road road;
  road.id = *id;
  road.line = line_of(rn);
  road.name = rn.attribute("name").value();
  const auto length = req_double(rn, "length", path);
  road.length_m = length.value_or(0.0);
  if (length && *length <= 0.0) error(rn, path, "attribute 'length' must be > 0");
  if (length && *length > kMaxRoadLengthM) error(rn, path, too_long("road", *length));
  road.junction = rn.attribute("junction") ? rn.attribute("junction").value() : "-1";
  if (const pugi::xml_attribute rule = rn.attribute("rule")) {
    const std::string r = rule.value();
    if (r == "LHT") road.left_hand_traffic = true;
    else if (r != "RHT") error(rn, path, "attribute 'rule' must be 'RHT' or 'LHT', got '" + r + "'");
  }
  if (const pugi::xml_node link = rn.child("link")) {
    if (const pugi::xml_node p = link.child("predecessor")) road.predecessor = parse_road_link(p, path + "/link/predecessor");
    if (const pugi::xml_node s = link.child("successor")) road.successor = parse_road_link(s, path + "/link/successor");
  }
  for (const pugi::xml_node& t : rn.children("type")) {
    const std::string tp = path + "/type";
    const auto s = req_double(t, "s", tp);
    if (!s) continue;
    odr::SpeedRecord rec;
    rec.s0_m = *s;
    if (const pugi::xml_node sp = t.child("speed")) rec.max_mps = speed_mps(sp, tp + "/speed");
    road.speeds.push_back(rec);
  }
  std::stable_sort(road.speeds.begin(), road.speeds.end(), [](const auto& a, const auto& b) { return a.s0_m < b.s0_m; });
  const pugi::xml_node pv = rn.child("planView");
  if (!pv) error(rn, path, "road has no <planView>");
  else parse_plan_view(pv, path + "/planView", road);
  if (length && *length > 0.0) check_declared_length(rn, path, road);
  if (const pugi::xml_node e = rn.child("elevationProfile"); e && e.first_child())
    ignored(e, path + "/elevationProfile", "<elevationProfile>");
  if (const pugi::xml_node e = rn.child("lateralProfile"); e && e.first_child())
    ignored(e, path + "/lateralProfile", "<lateralProfile> (superelevation, crossfall, shape)");
  const pugi::xml_node lanes = rn.child("lanes");
  if (!lanes) error(rn, path, "road has no <lanes>");
  else parse_lanes(lanes, path + "/lanes", road);
  if (const pugi::xml_node o = rn.child("objects")) parse_objects(o, path + "/objects", road);
  if (const pugi::xml_node s = rn.child("signals")) parse_signals(s, path + "/signals", road);
  road_nodes_[road.id] = rn;
  map_.roads.emplace(road.id, std::move(road));
}

// The declared road length must agree with the plan view it summarises: everything along the road (lane
// sections, sampling, lookups) is bounded by it, so a wrong length (1e9 m over 304 m of geometry) must not
// reach them. Tolerance: 1 m or 1 % (maps round lengths; CARLA's differ by centimetres).
void Parser::check_declared_length(const pugi::xml_node& n, const std::string& path, const odr::Road& road) {
  if (road.plan_view.geometries.empty()) return;
  double sum = 0.0;
  for (const auto& g : road.plan_view.geometries) sum += g.length_m;
  if (std::abs(road.length_m - sum) <= std::max(1.0, 0.01 * sum)) return;
  std::ostringstream msg;
  msg << "attribute 'length' (" << road.length_m << " m) disagrees with the sum of its <planView> geometry lengths ("
      << sum << " m)";
  error(n, path, msg.str());
}

// A geometry's declared curvature against its length: no road turns through more than a full circle per 10 m
// (a mean radius under 1.6 m; hairpins and roundabouts stay above 5 m), so a geometry that does carries a
// damaged number (a fuzzer's spiral with curvStart="8" over 60 m turns 241 rad). Its sampling would follow
// the turn (steps of sqrt(8 e / k), quadrature panels of 0.1 rad), so it is rejected here, before any of it.
void Parser::check_turn(const pugi::xml_node& n, const std::string& path, const odr::Geometry& g) {
  const double len = g.length_m;
  double turn = 0.0;  // the integral of |curvature| over the geometry
  std::ostringstream what;
  if (g.kind == odr::GeometryKind::kArc) {
    turn = std::abs(g.curvature_1pm) * len;
    what << "<arc> (curvature " << g.curvature_1pm << " 1/m)";
  } else if (g.kind == odr::GeometryKind::kSpiral) {
    const double a = std::abs(g.curv_start_1pm), b = std::abs(g.curv_end_1pm);
    const bool crosses = (g.curv_start_1pm < 0.0) != (g.curv_end_1pm < 0.0) && a + b > 0.0;
    turn = crosses ? len * (a * a + b * b) / (2.0 * (a + b)) : len * (a + b) / 2.0;
    what << "<spiral> (curvStart " << g.curv_start_1pm << ", curvEnd " << g.curv_end_1pm << " 1/m)";
  } else {
    return;
  }
  const double bound = 2.0 * std::numbers::pi * std::max(1.0, len / 10.0);
  if (turn <= bound) return;
  std::ostringstream msg;
  msg << what.str() << " turns through " << turn << " rad over its " << len
      << " m: more than a full circle per 10 m of length (at most " << bound << " rad here); no road bends like that";
  error(n, path, msg.str());
}

void Parser::parse_plan_view(const pugi::xml_node& pv, const std::string& path, odr::Road& road) {
  int idx = 0;
  for (const pugi::xml_node& gn : pv.children("geometry")) {
    const std::string gp = path + "/geometry[" + std::to_string(idx++) + "]";
    odr::Geometry g;
    const auto s = req_double(gn, "s", gp), x = req_double(gn, "x", gp), y = req_double(gn, "y", gp);
    const auto hdg = req_double(gn, "hdg", gp), len = req_double(gn, "length", gp);
    if (!s || !x || !y || !hdg || !len) continue;
    g.s0_m = *s;
    g.x_m = *x;
    g.y_m = *y;
    g.hdg_rad = *hdg;
    g.length_m = *len;
    if (*len < 0.0) error(gn, gp, "attribute 'length' must be >= 0");
    if (*len > kMaxRoadLengthM) {
      error(gn, gp, too_long("geometry", *len));
      continue;
    }
    pugi::xml_node kind;
    for (const pugi::xml_node& c : gn.children())
      if (c.type() == pugi::node_element && std::string(c.name()) != "userData") {
        kind = c;
        break;
      }
    if (!kind) {
      error(gn, gp, "geometry has no shape element (expected line, arc, spiral, poly3 or paramPoly3)");
      continue;
    }
    const std::string k = kind.name();
    const std::string kp = gp + "/" + k;
    bool ok = true;
    auto need = [&](const char* a, double& out) {
      const auto v = req_double(kind, a, kp);
      if (v) out = *v;
      else ok = false;
    };
    if (k == "line") {
      g.kind = odr::GeometryKind::kLine;
    } else if (k == "arc") {
      g.kind = odr::GeometryKind::kArc;
      need("curvature", g.curvature_1pm);
    } else if (k == "spiral") {
      g.kind = odr::GeometryKind::kSpiral;
      need("curvStart", g.curv_start_1pm);
      need("curvEnd", g.curv_end_1pm);
    } else if (k == "poly3") {
      g.kind = odr::GeometryKind::kPoly3;
      need("a", g.a), need("b", g.b), need("c", g.c), need("d", g.d);
    } else if (k == "paramPoly3") {
      g.kind = odr::GeometryKind::kParamPoly3;
      need("aU", g.au), need("bU", g.bu), need("cU", g.cu), need("dU", g.du);
      need("aV", g.av), need("bV", g.bv), need("cV", g.cv), need("dV", g.dv);
      const std::string range = kind.attribute("pRange") ? kind.attribute("pRange").value() : "normalized";
      if (range == "normalized") g.normalized = true;
      else if (range == "arcLength") g.normalized = false;
      else {
        error(kind, kp, "attribute 'pRange' must be 'arcLength' or 'normalized', got '" + range + "'");
        ok = false;
      }
    } else {
      error(kind, kp, "unsupported geometry type <" + k + "> (supported: line, arc, spiral, poly3, paramPoly3)");
      ok = false;
    }
    if (!ok) continue;
    check_turn(kind, kp, g);
    odr::prepare(g);
    road.plan_view.geometries.push_back(std::move(g));
  }
  if (idx == 0) error(pv, path, "<planView> has no <geometry>");
  std::stable_sort(road.plan_view.geometries.begin(), road.plan_view.geometries.end(),
                   [](const auto& a, const auto& b) { return a.s0_m < b.s0_m; });
}

bool Parser::parse_lane(const pugi::xml_node& ln, const std::string& path, double sec_s, odr::Lane& lane) {
  const auto id = req_int(ln, "id", path);
  const auto type = req_string(ln, "type", path);
  if (!id || !type) return false;
  lane.id = *id;
  lane.type = *type;
  lane.line = line_of(ln);
  lane.direction = ln.attribute("direction").value();
  auto cubics = [&](const char* elem, std::vector<odr::Cubic>& out) {
    for (const pugi::xml_node& w : ln.children(elem)) {
      const std::string wp = path + "/" + elem;
      const auto so = req_double(w, "sOffset", wp), a = req_double(w, "a", wp), b = req_double(w, "b", wp);
      const auto c = req_double(w, "c", wp), d = req_double(w, "d", wp);
      if (so && a && b && c && d) out.push_back({sec_s + *so, *a, *b, *c, *d});
    }
    std::stable_sort(out.begin(), out.end(), [](const auto& x, const auto& y) { return x.s0_m < y.s0_m; });
  };
  cubics("width", lane.widths);
  cubics("border", lane.borders);
  if (!lane.widths.empty()) lane.borders.clear();  // the spec: <width> wins when both are given
  for (const pugi::xml_node& m : ln.children("roadMark")) {
    const std::string mp = path + "/roadMark";
    const auto so = req_double(m, "sOffset", mp);
    const auto t = req_string(m, "type", mp);
    if (!so || !t) continue;
    odr::RoadMark rm;
    rm.s0_m = sec_s + *so;
    rm.type = *t;
    if (m.attribute("color")) rm.color = m.attribute("color").value();
    rm.lane_change = m.attribute("laneChange").value();
    if (!rm.lane_change.empty() && rm.lane_change != "increase" && rm.lane_change != "decrease" &&
        rm.lane_change != "both" && rm.lane_change != "none")
      error(m, mp, "attribute 'laneChange' must be increase, decrease, both or none, got '" + rm.lane_change + "'");
    lane.marks.push_back(rm);
  }
  std::stable_sort(lane.marks.begin(), lane.marks.end(), [](const auto& x, const auto& y) { return x.s0_m < y.s0_m; });
  for (const pugi::xml_node& sp : ln.children("speed")) {
    const std::string p = path + "/speed";
    const auto so = req_double(sp, "sOffset", p);
    const auto v = speed_mps(sp, p);
    if (so && v) lane.speeds.push_back({sec_s + *so, *v});
  }
  if (const pugi::xml_node link = ln.child("link")) {
    if (const pugi::xml_node p = link.child("predecessor")) lane.predecessor = req_int(p, "id", path + "/link/predecessor");
    if (const pugi::xml_node s = link.child("successor")) lane.successor = req_int(s, "id", path + "/link/successor");
  }
  if (const pugi::xml_node h = ln.child("height")) ignored(h, path + "/height", "lane <height>");
  for (const char* e : {"material", "visibility", "access", "rule"})
    if (const pugi::xml_node x = ln.child(e)) ignored(x, path + "/" + e, std::string("lane <") + e + ">");
  return true;
}

void Parser::parse_lanes(const pugi::xml_node& lanes, const std::string& path, odr::Road& road) {
  for (const pugi::xml_node& o : lanes.children("laneOffset")) {
    const std::string op = path + "/laneOffset";
    const auto s = req_double(o, "s", op), a = req_double(o, "a", op), b = req_double(o, "b", op);
    const auto c = req_double(o, "c", op), d = req_double(o, "d", op);
    if (s && a && b && c && d) road.lane_offsets.push_back({*s, *a, *b, *c, *d});
  }
  std::stable_sort(road.lane_offsets.begin(), road.lane_offsets.end(),
                   [](const auto& x, const auto& y) { return x.s0_m < y.s0_m; });
  int idx = 0;
  for (const pugi::xml_node& sn : lanes.children("laneSection")) {
    const std::string sp = path + "/laneSection[" + std::to_string(idx++) + "]";
    const auto s = req_double(sn, "s", sp);
    if (!s) continue;
    odr::LaneSection sec;
    sec.s0_m = *s;
    sec.line = line_of(sn);
    for (const char* side : {"left", "right"}) {
      const bool is_left = std::string(side) == "left";
      auto& lanes_out = is_left ? sec.left : sec.right;
      for (const pugi::xml_node& ln : sn.child(side).children("lane")) {
        const std::string id = ln.attribute("id").value();
        const std::string lp = sp + "/" + side + "/lane[@id='" + id + "']";
        odr::Lane lane;
        if (!parse_lane(ln, lp, sec.s0_m, lane)) continue;
        if ((is_left && lane.id <= 0) || (!is_left && lane.id >= 0)) {
          error(ln, lp, std::string("lane id ") + std::to_string(lane.id) + " is on the wrong side (<" + side +
                            "> lanes have " + (is_left ? "positive" : "negative") + " ids)");
          continue;
        }
        lanes_out.push_back(lane);
      }
      std::sort(lanes_out.begin(), lanes_out.end(),
                [](const odr::Lane& a, const odr::Lane& b) { return std::abs(a.id) < std::abs(b.id); });
      for (std::size_t i = 0; i < lanes_out.size(); ++i) {
        const int expect = static_cast<int>(i + 1) * (is_left ? 1 : -1);
        if (lanes_out[i].id != expect) {
          error(sn.child(side), sp + "/" + side,
                "lane ids must run " + std::string(is_left ? "1, 2, ..." : "-1, -2, ...") + " without gaps; expected " +
                    std::to_string(expect) + ", found " + std::to_string(lanes_out[i].id));
          break;
        }
      }
    }
    if (const pugi::xml_node cl = sn.child("center").child("lane")) {
      parse_lane(cl, sp + "/center/lane[@id='0']", sec.s0_m, sec.center);
    } else {
      error(sn, sp, "lane section has no <center> lane");
    }
    road.sections.push_back(std::move(sec));
  }
  if (road.sections.empty()) error(lanes, path, "<lanes> has no <laneSection>");
  std::stable_sort(road.sections.begin(), road.sections.end(), [](const auto& a, const auto& b) { return a.s0_m < b.s0_m; });
  for (std::size_t i = 0; i < road.sections.size(); ++i)
    road.sections[i].s1_m = i + 1 < road.sections.size() ? road.sections[i + 1].s0_m : road.length_m;
}

void Parser::parse_objects(const pugi::xml_node& objs, const std::string& path, odr::Road& road) {
  for (const pugi::xml_node& on : objs.children("object")) {
    const std::string id = on.attribute("id").value();
    const std::string op = attr_path(path, "object", id);
    odr::Object o;
    const auto rid = req_string(on, "id", op);
    const auto s = req_double(on, "s", op), t = req_double(on, "t", op);
    if (!rid || !s || !t) continue;
    o.id = *rid;
    o.s_m = *s;
    o.t_m = *t;
    o.type = on.attribute("type").value();
    o.name = on.attribute("name").value();
    o.hdg_rad = opt_double(on, "hdg", op, 0.0);
    o.length_m = opt_double(on, "length", op, 0.0);
    o.width_m = opt_double(on, "width", op, 0.0);
    o.line = line_of(on);
    pugi::xml_node outline = on.child("outline");
    if (!outline) outline = on.child("outlines").child("outline");
    for (const pugi::xml_node& c : outline.children()) {
      const std::string cn = c.name();
      if (cn == "cornerLocal") {
        const auto u = req_double(c, "u", op + "/outline/cornerLocal"), v = req_double(c, "v", op + "/outline/cornerLocal");
        if (u && v) o.corners_local.emplace_back(*u, *v);
      } else if (cn == "cornerRoad") {
        const auto cs = req_double(c, "s", op + "/outline/cornerRoad"), ct = req_double(c, "t", op + "/outline/cornerRoad");
        if (cs && ct) o.corners_road.emplace_back(*cs, *ct);
      }
    }
    if (on.child("repeat")) ignored(on.child("repeat"), op + "/repeat", "object <repeat>");
    const bool used = o.type == "crosswalk" || o.name == "StopLine";
    if (!used) ignored(on, op, "objects other than crosswalks and StopLine");
    else road.objects.push_back(std::move(o));
  }
}

std::vector<odr::Validity> Parser::parse_validity(const pugi::xml_node& n, const std::string& path) {
  std::vector<odr::Validity> out;
  for (const pugi::xml_node& v : n.children("validity")) {
    const auto f = req_int(v, "fromLane", path + "/validity"), t = req_int(v, "toLane", path + "/validity");
    if (f && t) out.push_back({std::min(*f, *t), std::max(*f, *t)});
  }
  return out;
}

void Parser::parse_signals(const pugi::xml_node& sigs, const std::string& path, odr::Road& road) {
  for (const pugi::xml_node& sn : sigs.children()) {
    const std::string name = sn.name();
    if (name != "signal" && name != "signalReference") continue;
    const std::string id = sn.attribute("id").value();
    const std::string sp = attr_path(path, name.c_str(), id);
    odr::Signal sig;
    sig.is_reference = name == "signalReference";
    const auto rid = req_string(sn, "id", sp);
    const auto s = req_double(sn, "s", sp), t = req_double(sn, "t", sp);
    const auto orient = req_string(sn, "orientation", sp);
    if (!rid || !s || !t || !orient) continue;
    if (*orient != "+" && *orient != "-" && *orient != "none") {
      error(sn, sp, "attribute 'orientation' must be '+', '-' or 'none', got '" + *orient + "'");
      continue;
    }
    sig.id = *rid;
    sig.s_m = *s;
    sig.t_m = *t;
    sig.orientation = *orient;
    sig.line = line_of(sn);
    if (!sig.is_reference) {
      const std::string dyn = sn.attribute("dynamic").value();
      sig.dynamic = dyn == "yes";
      sig.country = sn.attribute("country").value();
      sig.type = sn.attribute("type").value();
      sig.subtype = sn.attribute("subtype").value();
      sig.name = sn.attribute("name").value();
    }
    sig.validity = parse_validity(sn, sp);
    road.signals.push_back(std::move(sig));
  }
}

void Parser::parse_junction(const pugi::xml_node& jn) {
  const auto id = req_string(jn, "id", "/OpenDRIVE/junction");
  if (!id) return;
  const std::string path = attr_path("/OpenDRIVE", "junction", *id);
  if (map_.junctions.count(*id)) {
    error(jn, path, "duplicate junction id '" + *id + "'");
    return;
  }
  const std::string type = jn.attribute("type").value();
  if (type == "direct" || type == "crossing") {
    error(jn, path, "unsupported junction type '" + type + "' (supported: default, virtual)");
    return;
  }
  odr::Junction j;
  j.id = *id;
  j.name = jn.attribute("name").value();
  j.line = line_of(jn);
  for (const pugi::xml_node& cn : jn.children("connection")) {
    const std::string cp = attr_path(path, "connection", cn.attribute("id").value());
    odr::Connection c;
    const auto cid = req_string(cn, "id", cp), inc = req_string(cn, "incomingRoad", cp);
    const auto con = req_string(cn, "connectingRoad", cp);
    const auto ct = contact(cn, "contactPoint", cp, true);
    if (!cid || !inc || !con || !ct) continue;
    c.id = *cid;
    c.incoming_road = *inc;
    c.connecting_road = *con;
    c.contact = *ct;
    c.line = line_of(cn);
    for (const pugi::xml_node& ll : cn.children("laneLink")) {
      const auto f = req_int(ll, "from", cp + "/laneLink"), t = req_int(ll, "to", cp + "/laneLink");
      if (f && t) c.lane_links.push_back({*f, *t});
    }
    j.connections.push_back(std::move(c));
  }
  junction_nodes_[j.id] = jn;
  map_.junctions.emplace(j.id, std::move(j));
}

void Parser::resolve_links() {
  auto section_for = [](const odr::Road& r, ContactPoint cp) { return cp == ContactPoint::kStart ? 0 : r.sections.size() - 1; };
  for (const auto& entry : map_.roads) {
    // Named references, not a structured binding: lambdas below capture them (clang < 16 cannot capture
    // structured bindings, and the fuzz build uses Debian's clang 14).
    const std::string& rid = entry.first;
    const odr::Road& road = entry.second;
    const std::string rpath = attr_path("/OpenDRIVE", "road", rid);
    const pugi::xml_node rnode = road_nodes_.at(rid);
    for (const auto* link : {&road.predecessor, &road.successor}) {
      if (!link->has_value()) continue;
      const auto& l = **link;
      const bool ok = l.type == odr::RoadLink::Type::kRoad ? map_.roads.count(l.element_id) > 0
                                                            : map_.junctions.count(l.element_id) > 0;
      if (!ok)
        error(rnode, rpath + "/link/" + (link == &road.predecessor ? "predecessor" : "successor"),
              std::string("links to unknown ") + (l.type == odr::RoadLink::Type::kRoad ? "road" : "junction") + " '" +
                  l.element_id + "'");
    }
    for (std::size_t si = 0; si < road.sections.size(); ++si) {
      const odr::LaneSection& sec = road.sections[si];
      for (const auto* side : {&sec.left, &sec.right}) {
        for (const odr::Lane& lane : *side) {
          const std::string lpath = rpath + "/lanes/laneSection[" + std::to_string(si) + "]/" +
                                    (lane.id > 0 ? "left" : "right") + "/lane[@id='" + std::to_string(lane.id) + "']";
          const odr::LaneEnd here_start{rid, si, lane.id, ContactPoint::kStart};
          const odr::LaneEnd here_end{rid, si, lane.id, ContactPoint::kEnd};
          auto target = [&](const std::optional<int>& other, bool is_succ) {
            if (!other) return;
            const odr::LaneEnd& here = is_succ ? here_end : here_start;
            const char* what = is_succ ? "successor" : "predecessor";
            const bool inner = is_succ ? si + 1 < road.sections.size() : si > 0;
            if (inner) {
              const std::size_t osi = is_succ ? si + 1 : si - 1;
              if (!road.sections[osi].find(*other) || *other == 0) {
                error(rnode, lpath + "/link/" + what,
                      "lane " + std::string(what) + " " + std::to_string(*other) + " does not exist in lane section " +
                          std::to_string(osi));
                return;
              }
              add_link(here, {rid, osi, *other, is_succ ? ContactPoint::kStart : ContactPoint::kEnd});
              return;
            }
            const auto& rl = is_succ ? road.successor : road.predecessor;
            if (!rl || rl->type != odr::RoadLink::Type::kRoad) return;  // junction links come from <connection>
            auto it = map_.roads.find(rl->element_id);
            if (it == map_.roads.end()) return;  // reported above
            const std::size_t osi = section_for(it->second, *rl->contact);
            if (!it->second.sections[osi].find(*other) || *other == 0) {
              error(rnode, lpath + "/link/" + what,
                    "lane " + std::string(what) + " " + std::to_string(*other) + " does not exist at the " +
                        (*rl->contact == ContactPoint::kStart ? "start" : "end") + " of road '" + rl->element_id + "'");
              return;
            }
            add_link(here, {rl->element_id, osi, *other, *rl->contact});
          };
          target(lane.successor, true);
          target(lane.predecessor, false);
        }
      }
    }
  }
  for (const auto& [jid, j] : map_.junctions) {
    const std::string jpath = attr_path("/OpenDRIVE", "junction", jid);
    for (const odr::Connection& c : j.connections) {
      const std::string cpath = attr_path(jpath, "connection", c.id);
      const pugi::xml_node cnode = junction_nodes_.at(jid);
      auto inc = map_.roads.find(c.incoming_road);
      auto con = map_.roads.find(c.connecting_road);
      if (inc == map_.roads.end() || con == map_.roads.end()) {
        error(cnode, cpath, "connection refers to unknown road '" +
                                (inc == map_.roads.end() ? c.incoming_road : c.connecting_road) + "'");
        continue;
      }
      // Which end of the incoming road touches the junction: the connecting road's own link says so;
      // otherwise the incoming road's link to this junction.
      std::optional<ContactPoint> inc_end;
      const auto& clink = c.contact == ContactPoint::kStart ? con->second.predecessor : con->second.successor;
      if (clink && clink->type == odr::RoadLink::Type::kRoad && clink->element_id == c.incoming_road) inc_end = clink->contact;
      if (!inc_end) {
        const auto& ir = inc->second;
        if (ir.successor && ir.successor->type == odr::RoadLink::Type::kJunction && ir.successor->element_id == jid)
          inc_end = ContactPoint::kEnd;
        else if (ir.predecessor && ir.predecessor->type == odr::RoadLink::Type::kJunction && ir.predecessor->element_id == jid)
          inc_end = ContactPoint::kStart;
      }
      if (!inc_end) {
        error(cnode, cpath, "cannot tell which end of incoming road '" + c.incoming_road + "' touches junction '" + jid + "'");
        continue;
      }
      const std::size_t isi = section_for(inc->second, *inc_end);
      const std::size_t csi = section_for(con->second, c.contact);
      for (const odr::LaneLink& ll : c.lane_links) {
        if (ll.from_lane == 0 || !inc->second.sections[isi].find(ll.from_lane)) {
          error(cnode, cpath + "/laneLink", "laneLink from=" + std::to_string(ll.from_lane) +
                                                " does not exist on incoming road '" + c.incoming_road + "'");
          continue;
        }
        if (ll.to_lane == 0 || !con->second.sections[csi].find(ll.to_lane)) {
          error(cnode, cpath + "/laneLink", "laneLink to=" + std::to_string(ll.to_lane) +
                                                " does not exist on connecting road '" + c.connecting_road + "'");
          continue;
        }
        add_link({c.incoming_road, isi, ll.from_lane, *inc_end}, {c.connecting_road, csi, ll.to_lane, c.contact});
      }
    }
  }
}

void Parser::check_gaps() {
  for (const auto& [a, b] : links_) {
    const double gap = detail::lane_end_gap(map_, a, b);
    if (gap <= options_.max_link_gap_m) continue;
    const odr::Road& ra = map_.roads.at(a.road);
    const odr::Lane* la = ra.sections[a.section].find(a.lane);
    Diagnostic d;
    d.file = file_;
    d.line = la ? la->line : ra.line;
    d.field = attr_path("/OpenDRIVE", "road", a.road) + "/lanes/laneSection[" + std::to_string(a.section) + "]/" +
              (a.lane > 0 ? "left" : "right") + "/lane[@id='" + std::to_string(a.lane) + "']";
    std::ostringstream os;
    os.precision(3);
    os << std::fixed << "lane boundary gap of " << gap << " m (> " << options_.max_link_gap_m << " m) between "
       << scene_lane_id(a.road, a.section, a.lane) << " (" << (a.end == ContactPoint::kStart ? "start" : "end")
       << ") and " << scene_lane_id(b.road, b.section, b.lane) << " ("
       << (b.end == ContactPoint::kStart ? "start" : "end") << "): the map geometry does not close";
    d.message = os.str();
    if (errors_ < kMaxErrors) {
      ++errors_;
      diags_.push_back(std::move(d));
    }
  }
}

}  // namespace

std::string scene_lane_id(const std::string& road_id, std::size_t section, int lane_id) {
  return "road:" + road_id + "/sec:" + std::to_string(section) + "/lane:" + std::to_string(lane_id);
}

cf::Result<OpenDriveMap> read_opendrive_string(const std::string& xml, const std::string& file_name,
                                               const OpenDriveOptions& options) {
  Parser p(xml, file_name, options);
  return p.run();
}

cf::Result<OpenDriveMap> read_opendrive_file(const std::string& path, const OpenDriveOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    Diagnostic d;
    d.file = path;
    d.message = "cannot open file";
    return cf::Result<OpenDriveMap>::failure(d);
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return read_opendrive_string(ss.str(), path, options);
}

}  // namespace cf::io
