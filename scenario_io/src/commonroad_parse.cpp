// CommonRoad XML -> CommonRoadScenario: the parse context (line numbers, element paths, strict numbers,
// unknown-element counting), the root element and its dispatch, states, shapes and planning problems.
// Lanelets, obstacles and road furniture have their own files.

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include "commonroad_detail.hpp"

namespace cf::io {

bool CrLanelet::has_type(std::string_view t) const {
  return std::find(types.begin(), types.end(), t) != types.end();
}

const CrLanelet* CommonRoadScenario::find_lanelet(std::int64_t id) const {
  auto it = std::lower_bound(lanelets.begin(), lanelets.end(), id, [](const CrLanelet& l, std::int64_t v) { return l.id < v; });
  return (it != lanelets.end() && it->id == id) ? &*it : nullptr;
}

const CrObstacle* CommonRoadScenario::find_obstacle(std::int64_t id) const {
  auto it = std::lower_bound(obstacles.begin(), obstacles.end(), id, [](const CrObstacle& o, std::int64_t v) { return o.id < v; });
  return (it != obstacles.end() && it->id == id) ? &*it : nullptr;
}

std::pair<std::int64_t, std::int64_t> CommonRoadScenario::step_span() const {
  bool any = false;
  std::int64_t lo = 0, hi = 0;
  auto add = [&](std::int64_t k) {
    lo = any ? std::min(lo, k) : k;
    hi = any ? std::max(hi, k) : k;
    any = true;
  };
  for (const auto& o : obstacles)
    if (!o.states.empty()) {
      add(o.first_step());
      add(o.last_step());
    }
  for (const auto& p : planning_problems) add(p.initial.step);
  return {lo, hi};
}

namespace detail {

namespace {
std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}
}  // namespace

CrContext::CrContext(std::string file, std::string_view text) : file_(std::move(file)) {
  for (std::size_t i = 0; i < text.size(); ++i)
    if (text[i] == '\n') newlines_.push_back(i);
}

int CrContext::line_of(const pugi::xml_node& n) const {
  if (!n) return 0;
  const std::ptrdiff_t off = n.offset_debug();
  if (off < 0) return 0;
  const auto it = std::lower_bound(newlines_.begin(), newlines_.end(), static_cast<std::size_t>(off));
  return static_cast<int>(it - newlines_.begin()) + 1;
}

std::string CrContext::path_of(const pugi::xml_node& n) const {
  std::vector<std::string> parts;
  for (pugi::xml_node x = n; x && x.type() == pugi::node_element; x = x.parent()) {
    std::string part = x.name();
    if (const pugi::xml_attribute id = x.attribute("id")) {
      part += std::string("[@id=") + id.value() + "]";
    } else if (x.parent()) {
      int index = 0, total = 0;
      for (pugi::xml_node s = x.parent().child(x.name()); s; s = s.next_sibling(x.name())) {
        ++total;
        if (s == x) index = total;
      }
      if (total > 1) part += "[" + std::to_string(index) + "]";
    }
    parts.push_back(std::move(part));
  }
  std::string out;
  for (auto it = parts.rbegin(); it != parts.rend(); ++it) out += "/" + *it;
  return out.empty() ? "/" : out;
}

void CrContext::error(const pugi::xml_node& n, const std::string& message) {
  ++errors_;
  diags_.push_back({n ? n.offset_debug() : 0, Diagnostic{Severity::kError, file_, line_of(n), 0, path_of(n), message}});
}

void CrContext::warning(const pugi::xml_node& n, const std::string& message) {
  diags_.push_back({n ? n.offset_debug() : 0, Diagnostic{Severity::kWarning, file_, line_of(n), 0, path_of(n), message}});
}

void CrContext::unsupported(const pugi::xml_node& n, const std::string& kind) {
  auto [it, inserted] = unsupported_.try_emplace(kind);
  if (inserted) {
    it->second.first = n.offset_debug();
    it->second.second.first_line = line_of(n);
    it->second.second.first_path = path_of(n);
  }
  ++it->second.second.count;
}

void CrContext::check_children(const pugi::xml_node& n, std::initializer_list<std::string_view> known) {
  for (pugi::xml_node c = n.first_child(); c; c = c.next_sibling()) {
    if (c.type() != pugi::node_element) continue;
    const std::string_view name = c.name();
    if (std::find(known.begin(), known.end(), name) == known.end())
      unsupported(c, "unknown element <" + std::string(name) + "> in <" + n.name() + ">");
  }
}

std::vector<Diagnostic> CrContext::finish(std::map<std::string, CrUnsupported>& unsupported) const {
  std::vector<std::pair<std::ptrdiff_t, Diagnostic>> all;
  for (const auto& d : diags_)
    if (errors_ == 0 || d.second.severity == Severity::kError) all.push_back(d);
  unsupported.clear();
  for (const auto& [kind, v] : unsupported_) {
    unsupported[kind] = v.second;
    if (errors_ > 0) continue;
    all.push_back({v.first, Diagnostic{Severity::kWarning, file_, v.second.first_line, 0, v.second.first_path,
                                       kind + ": " + std::to_string(v.second.count) + " ignored (reported once)"}});
  }
  std::stable_sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  constexpr std::size_t kCap = 100;
  std::vector<Diagnostic> out;
  for (const auto& d : all) {
    if (out.size() == kCap) {
      out.push_back({Severity::kNote, file_, 0, 0, "", "more problems not shown (" + std::to_string(all.size() - kCap) + ")"});
      break;
    }
    out.push_back(d.second);
  }
  return out;
}

std::optional<double> CrContext::number_text(const pugi::xml_node& n) {
  const std::string_view s = trim(n.child_value());
  double v = 0.0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v)) {
    error(n, "expected a number, got \"" + std::string(s) + "\"");
    return std::nullopt;
  }
  return v;
}

std::optional<std::int64_t> CrContext::integer_text(const pugi::xml_node& n) {
  const std::string_view s = trim(n.child_value());
  std::int64_t v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size()) {
    error(n, "expected an integer, got \"" + std::string(s) + "\"");
    return std::nullopt;
  }
  return v;
}

std::optional<std::int64_t> CrContext::int_attr(const pugi::xml_node& n, const char* attr) {
  const pugi::xml_attribute a = n.attribute(attr);
  if (!a) {
    error(n, std::string("missing attribute ") + attr);
    return std::nullopt;
  }
  const std::string_view s = trim(a.value());
  std::int64_t v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size()) {
    error(n, std::string("attribute ") + attr + ": expected an integer, got \"" + std::string(s) + "\"");
    return std::nullopt;
  }
  return v;
}

std::optional<double> CrContext::number(const pugi::xml_node& parent, const char* name, bool required) {
  const pugi::xml_node c = parent.child(name);
  if (!c) {
    if (required) error(parent, std::string("missing <") + name + ">");
    return std::nullopt;
  }
  return number_text(c);
}

std::optional<double> CrContext::exact_value(const pugi::xml_node& parent, const char* name, bool required,
                                             bool interval_ok) {
  const pugi::xml_node c = parent.child(name);
  if (!c) {
    if (required) error(parent, std::string("missing <") + name + ">");
    return std::nullopt;
  }
  if (c.child("exact")) return number(c, "exact");
  if (c.child("intervalStart") || c.child("intervalEnd")) {
    const auto a = number(c, "intervalStart"), b = number(c, "intervalEnd");
    if (!a || !b) return std::nullopt;
    if (!interval_ok) unsupported(c, "interval value in an obstacle state (midpoint used)");
    return 0.5 * (*a + *b);
  }
  error(c, std::string("<") + name + "> needs <exact> or <intervalStart>/<intervalEnd>");
  return std::nullopt;
}

std::optional<std::pair<double, double>> CrContext::interval_value(const pugi::xml_node& parent, const char* name) {
  const pugi::xml_node c = parent.child(name);
  if (!c) return std::nullopt;
  if (c.child("exact")) {
    const auto v = number(c, "exact");
    if (!v) return std::nullopt;
    return std::make_pair(*v, *v);
  }
  const auto a = number(c, "intervalStart"), b = number(c, "intervalEnd");
  if (!a || !b) return std::nullopt;
  if (*b < *a) {
    error(c, "intervalEnd is below intervalStart");
    return std::nullopt;
  }
  return std::make_pair(*a, *b);
}

std::optional<Eigen::Vector2d> CrContext::point(const pugi::xml_node& p) {
  check_children(p, {"x", "y", "z"});
  const auto x = number(p, "x"), y = number(p, "y");
  if (!x || !y) return std::nullopt;
  return Eigen::Vector2d(*x, *y);
}

std::optional<Polyline2> CrContext::points(const pugi::xml_node& parent) {
  Polyline2 out;
  bool ok = true;
  for (pugi::xml_node p = parent.child("point"); p; p = p.next_sibling("point")) {
    const auto v = point(p);
    if (!v) {
      ok = false;
      continue;
    }
    out.push_back(*v);
  }
  if (!ok) return std::nullopt;
  return out;
}

std::vector<CrShape> CrContext::shapes(const pugi::xml_node& parent) {
  std::vector<CrShape> out;
  for (pugi::xml_node s = parent.first_child(); s; s = s.next_sibling()) {
    if (s.type() != pugi::node_element) continue;
    const std::string_view name = s.name();
    CrShape sh;
    if (name == "rectangle") {
      check_children(s, {"length", "width", "orientation", "center"});
      sh.kind = CrShape::Kind::kRectangle;
      const auto l = number(s, "length"), w = number(s, "width");
      if (!l || !w) continue;
      if (*l <= 0 || *w <= 0) {
        error(s, "rectangle length and width must be > 0");
        continue;
      }
      sh.length_m = *l;
      sh.width_m = *w;
      sh.orientation_rad = number(s, "orientation", false).value_or(0.0);
      if (const pugi::xml_node c = s.child("center")) sh.center = point(c).value_or(Eigen::Vector2d::Zero());
    } else if (name == "circle") {
      check_children(s, {"radius", "center"});
      sh.kind = CrShape::Kind::kCircle;
      const auto r = number(s, "radius");
      if (!r) continue;
      if (*r <= 0) {
        error(s, "circle radius must be > 0");
        continue;
      }
      sh.radius_m = *r;
      if (const pugi::xml_node c = s.child("center")) sh.center = point(c).value_or(Eigen::Vector2d::Zero());
    } else if (name == "polygon") {
      check_children(s, {"point"});
      sh.kind = CrShape::Kind::kPolygon;
      auto pts = points(s);
      if (!pts) continue;
      if (pts->size() < 3) {
        error(s, "polygon needs at least 3 points, got " + std::to_string(pts->size()));
        continue;
      }
      sh.vertices = std::move(*pts);
    } else {
      continue;  // siblings such as <lanelet> in a goal position are handled by the caller
    }
    out.push_back(std::move(sh));
  }
  return out;
}

std::optional<CrState> CrContext::state(const pugi::xml_node& s) {
  check_children(s, {"position", "orientation", "time", "velocity", "acceleration", "yawRate", "slipAngle",
                     "steeringAngle", "rollAngle", "rollRate", "pitchAngle", "pitchRate", "velocityY",
                     "positionZ", "velocityZ", "rollAngleFront", "rollRateFront", "velocityYFront",
                     "positionZFront", "velocityZFront", "rollAngleRear", "rollRateRear", "velocityYRear",
                     "positionZRear", "velocityZRear", "leftFrontWheelAngularSpeed", "rightFrontWheelAngularSpeed",
                     "leftRearWheelAngularSpeed", "rightRearWheelAngularSpeed", "deltaYf", "deltaYr",
                     "curvature", "curvatureChange", "jerk", "jounce"});
  CrState st;
  bool ok = true;
  const pugi::xml_node pos = s.child("position");
  if (!pos) {
    error(s, "missing <position>");
    ok = false;
  } else if (const pugi::xml_node p = pos.child("point")) {
    if (auto v = point(p)) st.position = *v;
    else ok = false;
  } else {
    error(pos, "only an exact position (<point>) is supported in a state, not a set (shapes or lanelets)");
    ok = false;
  }
  const auto yaw = exact_value(s, "orientation", true);
  const pugi::xml_node t = s.child("time");
  std::optional<std::int64_t> step;
  if (!t) {
    error(s, "missing <time>");
  } else if (const pugi::xml_node e = t.child("exact")) {
    step = integer_text(e);
  } else {
    error(t, "the time of a state must be <exact>");
  }
  if (!yaw || !step || !ok) return std::nullopt;
  st.orientation_rad = *yaw;
  st.step = *step;
  st.velocity_mps = exact_value(s, "velocity", false);
  st.acceleration_mps2 = exact_value(s, "acceleration", false);
  st.yaw_rate_radps = exact_value(s, "yawRate", false);
  return st;
}

CrPlanningProblem parse_planning_problem(CrContext& c, const pugi::xml_node& n) {
  c.check_children(n, {"initialState", "goalState"});
  CrPlanningProblem pp;
  pp.source = c.source_of(n);
  pp.id = c.int_attr(n, "id").value_or(0);
  const pugi::xml_node init = n.child("initialState");
  if (!init) {
    c.error(n, "missing <initialState>");
  } else if (auto st = c.state(init)) {
    pp.initial = *st;
  }
  for (pugi::xml_node g = n.child("goalState"); g; g = g.next_sibling("goalState")) {
    c.check_children(g, {"position", "orientation", "time", "velocity"});
    CrGoal goal;
    if (auto t = c.interval_value(g, "time")) {
      goal.time_start = static_cast<std::int64_t>(std::llround(t->first));
      goal.time_end = static_cast<std::int64_t>(std::llround(t->second));
    } else if (!g.child("time")) {
      c.error(g, "missing <time> (a goal state needs a time interval)");
    }
    if (const pugi::xml_node pos = g.child("position")) {
      c.check_children(pos, {"rectangle", "circle", "polygon", "lanelet", "point"});
      goal.shapes = c.shapes(pos);
      for (pugi::xml_node l = pos.child("lanelet"); l; l = l.next_sibling("lanelet"))
        if (auto ref = c.int_attr(l, "ref")) goal.lanelets.push_back(*ref);
      if (const pugi::xml_node p = pos.child("point")) {
        if (auto v = c.point(p)) {
          CrShape s;
          s.kind = CrShape::Kind::kCircle;
          s.radius_m = 0.5;
          s.center = *v;
          goal.shapes.push_back(s);
        }
      }
    }
    if (g.child("orientation") || g.child("velocity")) c.unsupported(g, "goal orientation/velocity (not used)");
    pp.goals.push_back(std::move(goal));
  }
  if (pp.goals.empty()) c.error(n, "a planning problem needs at least one <goalState>");
  return pp;
}

}  // namespace detail

namespace {

using detail::CrContext;

std::string country_of(const std::string& benchmark_id) {
  std::string b = benchmark_id;
  if (b.rfind("C-", 0) == 0) b = b.substr(2);
  if (b.size() >= 3 && std::isupper(static_cast<unsigned char>(b[0])) && std::isupper(static_cast<unsigned char>(b[1])) &&
      std::isupper(static_cast<unsigned char>(b[2])))
    return b.substr(0, 3);
  return "";
}

void read_root(CrContext& c, const pugi::xml_node& root, CommonRoadScenario& sc) {
  sc.version = root.attribute("commonRoadVersion").value();
  if (sc.version != "2018b" && sc.version != "2020a") {
    c.error(root, sc.version.empty() ? std::string("missing attribute commonRoadVersion")
                                     : "unsupported commonRoadVersion \"" + sc.version + "\" (this reader supports 2018b and 2020a)");
  }
  sc.benchmark_id = root.attribute("benchmarkID").value();
  sc.country = country_of(sc.benchmark_id);
  const pugi::xml_attribute ts = root.attribute("timeStepSize");
  if (!ts) {
    c.error(root, "missing attribute timeStepSize");
  } else {
    const std::string v = ts.value();
    double d = 0.0;
    const auto r = std::from_chars(v.data(), v.data() + v.size(), d);
    if (r.ec != std::errc() || r.ptr != v.data() + v.size() || !(d > 0.0) || !std::isfinite(d)) {
      c.error(root, "attribute timeStepSize: expected a number > 0, got \"" + v + "\"");
    } else {
      sc.time_step_s = d;
      sc.step_us = std::llround(d * 1e6);
      if (sc.step_us <= 0) c.error(root, "attribute timeStepSize: below 1 microsecond");
    }
  }
  if (const pugi::xml_attribute tags = root.attribute("tags")) {  // 2018b: space-separated
    std::istringstream is(tags.value());
    for (std::string t; is >> t;) sc.tags.push_back(t);
  }
  for (pugi::xml_node t = root.child("scenarioTags").first_child(); t; t = t.next_sibling())
    if (t.type() == pugi::node_element) sc.tags.push_back(t.name());
}

template <typename T>
void check_unique_and_sort(CrContext& c, std::vector<T>& items, std::set<std::int64_t>& ids,
                           std::map<std::int64_t, pugi::xml_node>& where, const std::vector<pugi::xml_node>& nodes) {
  for (std::size_t k = 0; k < items.size(); ++k) {
    if (!ids.insert(items[k].id).second)
      c.error(nodes[k], "duplicate id " + std::to_string(items[k].id) + " (ids are unique across all elements)");
    where[items[k].id] = nodes[k];
  }
  std::stable_sort(items.begin(), items.end(), [](const T& a, const T& b) { return a.id < b.id; });
}

/// Every reference must resolve: lanelet topology, sign and light refs, intersections, goals. Walks the
/// XML again so that each diagnostic points at the offending reference element.
void check_refs(CrContext& c, const CommonRoadScenario& sc, const pugi::xml_node& root) {
  std::set<std::int64_t> lanelets, signs, lights, incomings;
  for (const auto& l : sc.lanelets) lanelets.insert(l.id);
  for (const auto& s : sc.signs) signs.insert(s.id);
  for (const auto& l : sc.lights) lights.insert(l.id);
  for (const auto& i : sc.intersections)
    for (const auto& in : i.incomings) incomings.insert(in.id);
  const std::map<std::string_view, std::pair<const std::set<std::int64_t>*, const char*>> kinds = {
      {"predecessor", {&lanelets, "lanelet"}},     {"successor", {&lanelets, "lanelet"}},
      {"adjacentLeft", {&lanelets, "lanelet"}},    {"adjacentRight", {&lanelets, "lanelet"}},
      {"trafficSignRef", {&signs, "traffic sign"}}, {"trafficLightRef", {&lights, "traffic light"}},
      {"incomingLanelet", {&lanelets, "lanelet"}}, {"successorsRight", {&lanelets, "lanelet"}},
      {"successorsStraight", {&lanelets, "lanelet"}}, {"successorsLeft", {&lanelets, "lanelet"}},
      {"crossingLanelet", {&lanelets, "lanelet"}}, {"isLeftOf", {&incomings, "incoming"}},
      {"lanelet", {&lanelets, "lanelet"}}};
  auto visit = [&](auto&& self, const pugi::xml_node& n) -> void {
    for (pugi::xml_node ch = n.first_child(); ch; ch = ch.next_sibling()) {
      if (ch.type() != pugi::node_element) continue;
      auto it = kinds.find(ch.name());
      if (it != kinds.end() && ch.attribute("ref")) {
        const std::string_view v = ch.attribute("ref").value();
        std::int64_t ref = 0;
        const auto r = std::from_chars(v.data(), v.data() + v.size(), ref);
        if (r.ec != std::errc() || r.ptr != v.data() + v.size()) continue;  // reported by the element's parser
        if (!it->second.first->count(ref))
          c.error(ch, std::string("reference to ") + it->second.second + " " + std::to_string(ref) + ", which does not exist");
        continue;
      }
      self(self, ch);
    }
  };
  for (pugi::xml_node n = root.first_child(); n; n = n.next_sibling()) {
    const std::string_view name = n.name();
    if (name == "lanelet" || name == "intersection" || name == "planningProblem") visit(visit, n);
  }
}

}  // namespace

Result<CommonRoadScenario> parse_commonroad(std::string_view text, const std::string& file) {
  using R = Result<CommonRoadScenario>;
  pugi::xml_document doc;
  const pugi::xml_parse_result pr = doc.load_buffer(text.data(), text.size());
  CrContext c(file, text);
  if (!pr) {
    Diagnostic d{Severity::kError, file, 0, 0, "", std::string("invalid XML: ") + pr.description()};
    int line = 1;
    for (std::ptrdiff_t i = 0; i < pr.offset && i < static_cast<std::ptrdiff_t>(text.size()); ++i)
      if (text[static_cast<std::size_t>(i)] == '\n') ++line;
    d.line = line;
    return R::failure(std::move(d));
  }
  const pugi::xml_node root = doc.document_element();
  if (std::string_view(root.name()) != "commonRoad")
    return R::failure({Severity::kError, file, c.line_of(root), 0, c.path_of(root),
                       "root element is <" + std::string(root.name()) + ">, expected <commonRoad>"});
  CommonRoadScenario sc;
  sc.file = file;
  read_root(c, root, sc);
  const bool v2018b = sc.version == "2018b";
  c.check_children(root, {"location", "scenarioTags", "lanelet", "trafficSign", "trafficLight", "intersection",
                          "obstacle", "staticObstacle", "dynamicObstacle", "planningProblem",
                          "environmentObstacle", "phantomObstacle"});
  std::vector<pugi::xml_node> ln, sn, tn, in, on, pn;
  for (pugi::xml_node n = root.first_child(); n; n = n.next_sibling()) {
    if (n.type() != pugi::node_element) continue;
    const std::string_view name = n.name();
    if (name == "lanelet") {
      sc.lanelets.push_back(detail::parse_lanelet(c, n, v2018b));
      ln.push_back(n);
    } else if (name == "trafficSign") {
      sc.signs.push_back(detail::parse_traffic_sign(c, n));
      sn.push_back(n);
    } else if (name == "trafficLight") {
      sc.lights.push_back(detail::parse_traffic_light(c, n));
      tn.push_back(n);
    } else if (name == "intersection") {
      sc.intersections.push_back(detail::parse_intersection(c, n));
      in.push_back(n);
    } else if (name == "obstacle" || name == "staticObstacle" || name == "dynamicObstacle") {
      if ((name == "obstacle") != v2018b)
        c.warning(n, "<" + std::string(name) + "> in a " + sc.version + " file (read anyway)");
      if (auto o = detail::parse_obstacle(c, n, name == "obstacle")) {
        if (name == "staticObstacle") o->is_dynamic = false;
        if (name == "dynamicObstacle") o->is_dynamic = true;
        sc.obstacles.push_back(std::move(*o));
        on.push_back(n);
      }
    } else if (name == "planningProblem") {
      sc.planning_problems.push_back(detail::parse_planning_problem(c, n));
      pn.push_back(n);
    } else if (name == "environmentObstacle" || name == "phantomObstacle") {
      c.unsupported(n, "<" + std::string(name) + "> (not converted)");
    } else if (name == "location") {
      c.check_children(n, {"geoNameId", "gpsLatitude", "gpsLongitude", "geoTransformation", "environment"});
    }
  }
  if (sc.lanelets.empty()) c.error(root, "a scenario needs at least one <lanelet>");
  std::set<std::int64_t> ids;
  std::map<std::int64_t, pugi::xml_node> others;
  check_unique_and_sort(c, sc.lanelets, ids, others, ln);
  check_unique_and_sort(c, sc.signs, ids, others, sn);
  check_unique_and_sort(c, sc.lights, ids, others, tn);
  check_unique_and_sort(c, sc.intersections, ids, others, in);
  check_unique_and_sort(c, sc.obstacles, ids, others, on);
  check_unique_and_sort(c, sc.planning_problems, ids, others, pn);
  check_refs(c, sc, root);
  std::vector<Diagnostic> diags = c.finish(sc.unsupported);
  if (c.has_errors()) return R(std::move(diags));
  R out(std::move(sc));
  for (auto& d : diags) out.add_warning(std::move(d));
  return out;
}

Result<CommonRoadScenario> read_commonroad_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Result<CommonRoadScenario>::failure({Severity::kError, path, 0, 0, "", "cannot open file"});
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  return parse_commonroad(text, path);
}

bool looks_like_commonroad_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  char buf[4096];
  in.read(buf, sizeof buf);
  const std::string head(buf, static_cast<std::size_t>(in.gcount()));
  // The first element after the XML declaration, comments and processing instructions.
  std::size_t i = 0;
  while ((i = head.find('<', i)) != std::string::npos) {
    if (head.compare(i, 2, "<?") == 0 || head.compare(i, 4, "<!--") == 0 || head.compare(i, 2, "<!") == 0) {
      ++i;
      continue;
    }
    return head.compare(i, 11, "<commonRoad") == 0;
  }
  return false;
}

}  // namespace cf::io
