// CommonRoad road furniture (2020a): traffic signs (speed limits, stop and yield by country code), traffic
// lights (cycles, offsets, the state at a step as commonroad-io computes it) and intersections.

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>

#include "commonroad_detail.hpp"

namespace cf::io {

scene::SignalState traffic_light_state(const CrTrafficLight& light, std::int64_t step) {
  if (!light.active) return scene::SignalState::kOff;
  std::int64_t total = 0;
  for (const auto& e : light.cycle) total += e.duration_steps;
  if (total <= 0) return scene::SignalState::kUnknown;
  std::int64_t p = (step - light.time_offset_steps) % total;
  if (p < 0) p += total;
  for (const auto& e : light.cycle) {
    if (p < e.duration_steps) {
      if (e.color == "green") return scene::SignalState::kGreen;
      if (e.color == "yellow") return scene::SignalState::kYellow;
      if (e.color == "red" || e.color == "redYellow") return scene::SignalState::kRed;
      if (e.color == "inactive") return scene::SignalState::kOff;
      return scene::SignalState::kUnknown;
    }
    p -= e.duration_steps;
  }
  return scene::SignalState::kUnknown;  // unreachable: p < total
}

namespace detail {

namespace {

std::optional<Eigen::Vector2d> position_point(CrContext& c, const pugi::xml_node& n) {
  const pugi::xml_node pos = n.child("position");
  if (!pos) return std::nullopt;
  c.check_children(pos, {"point"});
  if (const pugi::xml_node p = pos.child("point")) return c.point(p);
  c.error(pos, "a <position> needs a <point>");
  return std::nullopt;
}

std::optional<bool> bool_child(CrContext& c, const pugi::xml_node& n, const char* name) {
  const pugi::xml_node b = n.child(name);
  if (!b) return std::nullopt;
  const std::string v = b.child_value();
  if (v == "true") return true;
  if (v == "false") return false;
  c.error(b, std::string("<") + name + "> must be true or false, got \"" + v + "\"");
  return std::nullopt;
}

std::vector<std::int64_t> refs(CrContext& c, const pugi::xml_node& parent, const char* name) {
  std::vector<std::int64_t> out;
  for (pugi::xml_node n = parent.child(name); n; n = n.next_sibling(name))
    if (auto r = c.int_attr(n, "ref")) out.push_back(*r);
  return out;
}

bool is_usa(const std::string& country) { return country == "USA"; }

}  // namespace

CrTrafficSign parse_traffic_sign(CrContext& c, const pugi::xml_node& n) {
  c.check_children(n, {"trafficSignElement", "position", "virtual"});
  CrTrafficSign s;
  s.source = c.source_of(n);
  s.id = c.int_attr(n, "id").value_or(0);
  for (pugi::xml_node e = n.child("trafficSignElement"); e; e = e.next_sibling("trafficSignElement")) {
    c.check_children(e, {"trafficSignID", "additionalValue"});
    CrTrafficSignElement el;
    if (!e.child("trafficSignID")) c.error(e, "missing <trafficSignID>");
    el.sign_id = e.child("trafficSignID").child_value();
    for (pugi::xml_node v = e.child("additionalValue"); v; v = v.next_sibling("additionalValue"))
      el.additional_values.emplace_back(v.child_value());
    s.elements.push_back(std::move(el));
  }
  if (s.elements.empty()) c.error(n, "a traffic sign needs at least one <trafficSignElement>");
  s.position = position_point(c, n);
  s.is_virtual = bool_child(c, n, "virtual").value_or(false);
  return s;
}

CrTrafficLight parse_traffic_light(CrContext& c, const pugi::xml_node& n) {
  c.check_children(n, {"cycle", "position", "direction", "active"});
  CrTrafficLight l;
  l.source = c.source_of(n);
  l.id = c.int_attr(n, "id").value_or(0);
  const pugi::xml_node cyc = n.child("cycle");
  if (!cyc) {
    c.error(n, "missing <cycle>");
  } else {
    c.check_children(cyc, {"cycleElement", "timeOffset"});
    static const std::set<std::string> kColors = {"red", "redYellow", "green", "yellow", "inactive"};
    for (pugi::xml_node e = cyc.child("cycleElement"); e; e = e.next_sibling("cycleElement")) {
      c.check_children(e, {"duration", "color"});
      CrCycleElement ce;
      if (const pugi::xml_node d = e.child("duration")) {
        if (auto v = c.integer_text(d)) {
          if (*v <= 0) c.error(d, "duration must be > 0 time steps");
          ce.duration_steps = *v;
        }
      } else {
        c.error(e, "missing <duration>");
      }
      ce.color = e.child("color").child_value();
      if (!kColors.count(ce.color)) c.error(e.child("color") ? e.child("color") : e, "unknown color \"" + ce.color + "\"");
      l.cycle.push_back(ce);
    }
    if (l.cycle.empty()) c.error(cyc, "a cycle needs at least one <cycleElement>");
    if (const pugi::xml_node off = cyc.child("timeOffset")) l.time_offset_steps = c.integer_text(off).value_or(0);
  }
  l.position = position_point(c, n);
  if (const pugi::xml_node d = n.child("direction")) {
    static const std::set<std::string> kDirs = {"right", "straight", "left", "leftStraight", "straightRight", "leftRight", "all"};
    l.direction = d.child_value();
    if (!kDirs.count(l.direction)) c.error(d, "unknown direction \"" + l.direction + "\"");
    if (l.direction != "all") c.unsupported(d, "traffic light direction other than \"all\" (applied to every direction)");
  }
  l.active = bool_child(c, n, "active").value_or(true);
  return l;
}

CrIntersection parse_intersection(CrContext& c, const pugi::xml_node& n) {
  c.check_children(n, {"incoming", "crossing"});
  CrIntersection x;
  x.source = c.source_of(n);
  x.id = c.int_attr(n, "id").value_or(0);
  for (pugi::xml_node in = n.child("incoming"); in; in = in.next_sibling("incoming")) {
    c.check_children(in, {"incomingLanelet", "successorsRight", "successorsStraight", "successorsLeft", "isLeftOf"});
    CrIncoming inc;
    inc.id = c.int_attr(in, "id").value_or(0);
    inc.incoming_lanelets = refs(c, in, "incomingLanelet");
    inc.successors_right = refs(c, in, "successorsRight");
    inc.successors_straight = refs(c, in, "successorsStraight");
    inc.successors_left = refs(c, in, "successorsLeft");
    if (const pugi::xml_node lo = in.child("isLeftOf")) {
      inc.is_left_of = c.int_attr(lo, "ref");
      c.unsupported(lo, "isLeftOf (right of way between incomings is not modelled)");
    }
    if (inc.incoming_lanelets.empty()) c.error(in, "an incoming needs at least one <incomingLanelet>");
    x.incomings.push_back(std::move(inc));
  }
  if (const pugi::xml_node cr = n.child("crossing")) {
    c.check_children(cr, {"crossingLanelet"});
    x.crossing_lanelets = refs(c, cr, "crossingLanelet");
  }
  return x;
}

std::optional<double> sign_speed_limit_mps(const CrTrafficSign& s, const std::string& country) {
  for (const auto& e : s.elements) {
    const bool limit = is_usa(country) ? e.sign_id == "R2-1" : (e.sign_id == "274" || e.sign_id.rfind("274-", 0) == 0);
    if (!limit || e.additional_values.empty()) continue;
    const std::string& v = e.additional_values.front();
    double d = 0.0;
    const auto r = std::from_chars(v.data(), v.data() + v.size(), d);
    if (r.ec == std::errc() && r.ptr == v.data() + v.size() && d > 0 && std::isfinite(d)) return d;
  }
  return std::nullopt;
}

std::string sign_stop_kind(const CrTrafficSign& s, const std::string& country) {
  for (const auto& e : s.elements) {
    if (e.sign_id == (is_usa(country) ? "R1-1" : "206")) return "stop";
    if (e.sign_id == (is_usa(country) ? "R1-2" : "205")) return "yield";
  }
  return "";
}

}  // namespace detail
}  // namespace cf::io
