// Reader of the SUMO network parts that scene building needs (pugixml; data only, no libsumo).
#include "sumo_net.hpp"

#include <pugixml.hpp>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>

namespace cf::synth::detail {
namespace {

// SUMO 1.15 vehicle classes (src/utils/common/SUMOVehicleClass.cpp); used to complement `disallow`.
const char* const kAllClasses[] = {"private",   "emergency", "authority", "army",       "vip",        "pedestrian",
                                   "passenger", "hov",       "taxi",      "bus",        "coach",      "delivery",
                                   "truck",     "trailer",   "motorcycle", "moped",     "bicycle",    "evehicle",
                                   "tram",      "rail_urban", "rail",     "rail_electric", "rail_fast", "ship",
                                   "custom1",   "custom2"};

std::vector<std::string> split_ws(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream is(s);
  std::string w;
  while (is >> w) out.push_back(w);
  return out;
}

struct LineCol {
  int line = 0, column = 0;
};
LineCol line_col(const std::string& text, std::ptrdiff_t offset) {
  LineCol lc{1, 1};
  for (std::ptrdiff_t i = 0; i < offset && i < static_cast<std::ptrdiff_t>(text.size()); ++i) {
    if (text[static_cast<std::size_t>(i)] == '\n') {
      ++lc.line;
      lc.column = 1;
    } else {
      ++lc.column;
    }
  }
  return lc;
}

bool parse_shape(const char* s, Polyline2& out) {
  out.clear();
  for (const auto& tok : split_ws(s ? s : "")) {
    const auto c1 = tok.find(',');
    if (c1 == std::string::npos) return false;
    char* end = nullptr;
    const double x = std::strtod(tok.c_str(), &end);
    if (end != tok.c_str() + c1) return false;
    const char* ys = tok.c_str() + c1 + 1;
    const double y = std::strtod(ys, &end);
    if (end == ys || (*end != '\0' && *end != ',')) return false;
    out.emplace_back(x, y);
  }
  return true;
}

}  // namespace

ClassSet parse_classes(const std::string& s) {
  ClassSet c;
  for (const auto& w : split_ws(s)) {
    if (w == "all") c.all = true;
    c.classes.insert(w);
  }
  return c;
}

ClassSet permissions(const char* allow, const char* disallow) {
  if (allow && *allow) return parse_classes(allow);
  ClassSet c;
  if (!disallow || !*disallow) {
    c.all = true;
    return c;
  }
  const ClassSet d = parse_classes(disallow);
  if (d.all) return c;  // nothing allowed
  for (const char* k : kAllClasses)
    if (!d.classes.count(k)) c.classes.insert(k);
  return c;
}

cf::Result<SumoNet> read_sumo_net(const std::string& path, const std::string& label) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return cf::Result<SumoNet>::failure(Diagnostic{Severity::kError, label, 0, 0, "", "cannot open network file"});
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  pugi::xml_document doc;
  const pugi::xml_parse_result pr = doc.load_buffer(text.data(), text.size());
  if (!pr) {
    const LineCol lc = line_col(text, pr.offset);
    return cf::Result<SumoNet>::failure(
        Diagnostic{Severity::kError, label, lc.line, lc.column, "", std::string("XML error: ") + pr.description()});
  }
  const pugi::xml_node net = doc.child("net");
  std::vector<Diagnostic> errs;
  auto err = [&](const pugi::xml_node& n, const std::string& field, const std::string& msg) {
    const LineCol lc = line_col(text, n.offset_debug());
    if (errs.size() < 50) errs.push_back(Diagnostic{Severity::kError, label, lc.line, lc.column, field, msg});
  };
  if (!net) {
    err(doc.first_child(), "", "not a SUMO network: the root element must be <net>");
    return errs;
  }
  SumoNet out;
  for (const pugi::xml_node e : net.children("edge")) {
    NetEdge edge;
    edge.id = e.attribute("id").as_string();
    edge.function = e.attribute("function").as_string();
    edge.from = e.attribute("from").as_string();
    edge.to = e.attribute("to").as_string();
    if (edge.id.empty()) err(e, "/net/edge", "edge without id");
    // An edge's n lanes are numbered 0..n-1 by their index, each once; a declared index outside that is an
    // error, not an allocation of index + 1 slots (a fuzzed index="7777...0" asked for 2^31).
    const auto lane_nodes = e.children("lane");
    const auto lane_count = static_cast<std::size_t>(std::distance(lane_nodes.begin(), lane_nodes.end()));
    edge.lanes.resize(lane_count);
    for (const pugi::xml_node l : lane_nodes) {
      NetLane lane;
      lane.id = l.attribute("id").as_string();
      lane.edge_id = edge.id;
      lane.function = edge.function;
      lane.index = l.attribute("index").as_int(0);
      const std::string field = "/net/edge[@id='" + edge.id + "']/lane[@id='" + lane.id + "']";
      if (lane.id.empty()) err(l, field, "lane without id");
      lane.allowed = permissions(l.attribute("allow").as_string(nullptr), l.attribute("disallow").as_string(nullptr));
      lane.change_left = l.attribute("changeLeft") ? parse_classes(l.attribute("changeLeft").as_string()) : ClassSet{true, {}};
      lane.change_right = l.attribute("changeRight") ? parse_classes(l.attribute("changeRight").as_string()) : ClassSet{true, {}};
      lane.speed_mps = l.attribute("speed").as_double(13.89);
      lane.width_m = l.attribute("width").as_double(3.2);
      if (!(lane.width_m > 0)) err(l, field + "/@width", "lane width must be positive");
      if (!l.attribute("shape")) {
        err(l, field, "lane has no shape attribute");
      } else if (!parse_shape(l.attribute("shape").as_string(), lane.shape) || lane.shape.size() < 2) {
        err(l, field + "/@shape", "lane shape must be at least two 'x,y' points");
      }
      for (const pugi::xml_node so : l.children("stopOffset")) {
        const std::string vc = so.attribute("vClasses").as_string("all");
        const std::string ex = so.attribute("exceptions").as_string("");
        const bool applies = (vc == "all" || parse_classes(vc).has("passenger")) && !parse_classes(ex).has("passenger");
        if (applies) lane.stop_offset_m = so.attribute("value").as_double(0.0);
      }
      if (const pugi::xml_node ng = l.child("neigh")) lane.neigh = ng.attribute("lane").as_string();
      for (const pugi::xml_node p : l.children("param"))
        if (std::string(p.attribute("key").as_string()) == "origId") lane.orig_id = p.attribute("value").as_string();
      if (lane.index < 0 || static_cast<std::size_t>(lane.index) >= lane_count)
        err(l, field + "/@index", "lane index '" + std::string(l.attribute("index").value()) + "' is outside 0.." +
                                     std::to_string(lane_count - 1) + " (the edge has " + std::to_string(lane_count) +
                                     (lane_count == 1 ? " lane)" : " lanes)"));
      else if (!edge.lanes[static_cast<std::size_t>(lane.index)].empty())
        err(l, field + "/@index", "lane index " + std::to_string(lane.index) + " is also lane '" +
                                     edge.lanes[static_cast<std::size_t>(lane.index)] + "' of the edge");
      else edge.lanes[static_cast<std::size_t>(lane.index)] = lane.id;
      out.lanes[lane.id] = std::move(lane);
    }
    out.edges[edge.id] = std::move(edge);
  }
  for (const pugi::xml_node j : net.children("junction")) {
    NetJunction jn;
    jn.id = j.attribute("id").as_string();
    jn.type = j.attribute("type").as_string();
    Polyline2 ring;
    if (!parse_shape(j.attribute("shape").as_string(), ring))
      err(j, "/net/junction[@id='" + jn.id + "']/@shape", "junction shape must be 'x,y' points");
    if (ring.size() >= 2 && (ring.front() - ring.back()).norm() < 1e-9) ring.pop_back();
    jn.shape.vertices = std::move(ring);
    out.junctions[jn.id] = std::move(jn);
  }
  for (const pugi::xml_node c : net.children("connection")) {
    NetConnection cn;
    const std::string from = c.attribute("from").as_string(), to = c.attribute("to").as_string();
    cn.from_lane = from + "_" + c.attribute("fromLane").as_string();
    cn.to_lane = to + "_" + c.attribute("toLane").as_string();
    if (c.attribute("via")) cn.via = c.attribute("via").as_string();
    cn.tl = c.attribute("tl").as_string();
    cn.link_index = c.attribute("linkIndex").as_int(-1);
    cn.dir = c.attribute("dir").as_string();
    cn.state = c.attribute("state").as_string();
    if (!out.lanes.count(cn.from_lane) || !out.lanes.count(cn.to_lane)) {
      err(c, "/net/connection", "connection " + cn.from_lane + " -> " + cn.to_lane + " names an unknown lane");
      continue;
    }
    out.connections.push_back(std::move(cn));
  }
  for (const pugi::xml_node t : net.children("tlLogic")) out.tl_ids.insert(t.attribute("id").as_string());
  if (out.lanes.empty() && errs.empty()) err(net, "/net", "network has no lanes");
  if (!errs.empty()) return errs;
  return out;
}

}  // namespace cf::synth::detail
