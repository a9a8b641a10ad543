// Reader of the native scene format (docs/scene-format.md). The walk records every problem and keeps going
// with fallbacks; only a document without problems becomes a Scene.
#include <algorithm>
#include <filesystem>
#include <set>

#include "cf/io/native_file.hpp"
#include "cf/io/native_map.hpp"
#include "cf/io/native_scene.hpp"
#include "native_json.hpp"

namespace cf::io {

namespace {

using detail::child;
using detail::Collector;
using detail::Json;
namespace sc = cf::scene;

constexpr std::int64_t kStatePredictionHorizonUs = 4'000'000;  // docs/scene-format.md: 0..4 s
constexpr std::int64_t kStatePredictionStepUs = 100'000;       // at 0.1 s

template <typename E>
std::string allowed_names(std::initializer_list<E> values) {
  std::string s;
  for (E e : values) s += (s.empty() ? "" : ", ") + std::string(sc::to_string(e));
  return s;
}

const std::string kMarkings = allowed_names(
    {sc::MarkingType::kNone, sc::MarkingType::kDashed, sc::MarkingType::kSolid, sc::MarkingType::kDoubleSolid,
     sc::MarkingType::kDoubleDashed, sc::MarkingType::kSolidDashed, sc::MarkingType::kDashedSolid,
     sc::MarkingType::kBottsDots, sc::MarkingType::kRoadEdge});
const std::string kLaneTypes = allowed_names(
    {sc::LaneType::kDriving, sc::LaneType::kShoulder, sc::LaneType::kParking, sc::LaneType::kBidirectional,
     sc::LaneType::kBiking, sc::LaneType::kSidewalk, sc::LaneType::kRestricted, sc::LaneType::kOther});
const std::string kZoneKinds = allowed_names({sc::ZoneKind::kJunction, sc::ZoneKind::kConflict});
const std::string kSignalStates = allowed_names({sc::SignalState::kRed, sc::SignalState::kYellow,
                                                 sc::SignalState::kGreen, sc::SignalState::kOff,
                                                 sc::SignalState::kUnknown});
const std::string kStopControls =
    allowed_names({sc::StopControl::kSignal, sc::StopControl::kStopSign, sc::StopControl::kYield});
const std::string kAgentClasses = allowed_names({sc::AgentClass::kVehicle, sc::AgentClass::kPedestrian,
                                                 sc::AgentClass::kCyclist, sc::AgentClass::kStaticObstacle});
const std::vector<std::string> kRouteCommands{"follow", "left", "right", "straight", "change_left", "change_right"};
const std::vector<std::string> kTurns{"straight", "left", "right", "uturn"};

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// Reads an enum member; reports unknown names with the allowed list.
template <typename E, typename F>
std::optional<E> enum_member(Collector& c, const Json& obj, const std::string& ptr, const char* key, F from_string,
                             const std::string& allowed, const char* what) {
  const Json* m = Collector::member(obj, key);
  if (!m) return std::nullopt;
  const auto s = c.string(*m, child(ptr, key));
  if (!s) return std::nullopt;
  const std::optional<E> e = from_string(*s);
  if (!e) c.error(child(ptr, key), std::string("unknown ") + what + " " + Json(*s).dump() + " (expected one of: " +
                                       allowed + ")");
  return e;
}

std::optional<std::string> word_member(Collector& c, const Json& obj, const std::string& ptr, const char* key,
                                       const std::vector<std::string>& allowed, const char* what) {
  const Json* m = Collector::member(obj, key);
  if (!m) return std::nullopt;
  const auto s = c.string(*m, child(ptr, key));
  if (!s) return std::nullopt;
  if (std::find(allowed.begin(), allowed.end(), *s) == allowed.end()) {
    c.error(child(ptr, key),
            std::string("unknown ") + what + " " + Json(*s).dump() + " (expected one of: " + join(allowed) + ")");
    return std::nullopt;
  }
  return s;
}

// Each id-keyed collection: id -> pointer of the first definition.
using IdIndex = std::map<std::string, std::string>;

void register_id(Collector& c, IdIndex& index, const std::string& id, const std::string& item_ptr, const char* what) {
  if (id.empty()) {
    c.error(child(item_ptr, "id"), std::string(what) + " id must not be empty");
    return;
  }
  const auto [it, inserted] = index.emplace(id, item_ptr);
  if (!inserted)
    c.error(child(item_ptr, "id"),
            std::string("duplicate ") + what + " id " + Json(id).dump() + " (first defined at " + it->second + ")");
}

// A pending cross reference, checked once all ids are known.
struct Reference {
  std::string id;
  std::string pointer;
};

class SceneReader {
 public:
  /// `file_name`: the scene file's path (a referenced map's relative path is resolved against its directory).
  SceneReader(Collector& c, std::string file_name) : c_(c), file_(std::move(file_name)) {}

  /// Diagnostics of a referenced map document (they name that file, not the scene).
  const std::vector<Diagnostic>& map_file_diagnostics() const { return map_file_diagnostics_; }

  /// A `cfgen.map` document (the root object).
  sc::Map read_map_document(const Json& root) {
    sc::Map map;
    if (!c_.object(root, "", "MapDocument")) return map;
    check_format(root, "cfgen.map");
    read_map(root, "", map, "MapDocument");
    resolve_references();
    sc::Scene holder;
    holder.map = std::move(map);
    sc::sort_by_id(holder);
    return std::move(holder.map);
  }

  sc::Scene read(const Json& root) {
    sc::Scene s;
    if (!c_.object(root, "", "Scene")) return s;
    check_format(root, "cfgen.scene");
    s.id = c_.string_or(root, "", "id", "");
    if (Collector::member(root, "id") && root["id"].is_string() && s.id.empty()) c_.error("/id", "id must not be empty");
    s.source = c_.string_or(root, "", "source", "native");
    s.t0_us = c_.integer_or(root, "", "t0_us", 0);
    if (const Json* m = Collector::member(root, "meta")) read_meta(*m, s.meta);
    if (const Json* e = Collector::member(root, "ego")) read_ego(*e, "/ego", s.ego);
    if (const Json* r = Collector::member(root, "route")) read_route(*r, "/route", s.route);
    if (const Json* m = Collector::member(root, "map")) {
      if (Collector::member(*m, "ref"))
        read_map_reference(*m, "/map", s.map);
      else
        read_map(*m, "/map", s.map, "Map");
    }
    if (const Json* a = Collector::member(root, "agents")) read_agents(*a, "/agents", s);
    if (const Json* a = Collector::member(root, "sensors")) read_sensors(*a, "/sensors", s.sensors);
    resolve_references();
    sc::sort_by_id(s);
    return s;
  }

 private:
  void check_format(const Json& root, const char* format) {
    if (const Json* f = Collector::member(root, "format")) {
      if (auto v = c_.string(*f, "/format"); v && *v != format)
        c_.error("/format", std::string("expected \"") + format + "\", got " + Json(*v).dump());
    }
    if (const Json* v = Collector::member(root, "version")) {
      if (auto n = c_.integer(*v, "/version"); n && *n != 1)
        c_.error("/version", "unsupported version " + std::to_string(*n) + " (this reader supports version 1)");
    }
  }

  void read_meta(const Json& j, std::map<std::string, std::string>& meta) {
    if (!j.is_object()) {
      c_.error("/meta", std::string("expected object, got ") + j.type_name());
      return;
    }
    for (auto it = j.begin(); it != j.end(); ++it)
      if (auto v = c_.string(it.value(), child("/meta", it.key()))) meta[it.key()] = *v;
  }

  // Checks strictly increasing times; `times_ptr(k)` is the pointer of sample k's time.
  // Invalid (already reported) times are skipped so that one bad value does not cascade.
  template <typename PtrOf>
  void check_increasing(const std::vector<std::optional<std::int64_t>>& t, PtrOf times_ptr) {
    for (std::size_t k = 1; k < t.size(); ++k)
      if (t[k] && t[k - 1] && *t[k] <= *t[k - 1])
        c_.error(times_ptr(k), "timestamps must increase: t_us " + std::to_string(*t[k]) + " follows " +
                                   std::to_string(*t[k - 1]));
  }

  void read_ego(const Json& j, const std::string& ptr, sc::Ego& ego) {
    if (!c_.object(j, ptr, "Ego")) return;
    ego.id = c_.string_or(j, ptr, "id", "ego");
    ego_id_ = ego.id;
    if (const Json* f = Collector::member(j, "footprint")) {
      const std::string fp = child(ptr, "footprint");
      if (c_.object(*f, fp, "Footprint")) {
        if (Collector::member(*f, "length_m")) {
          ego.footprint.length_m = c_.number_or(*f, fp, "length_m", 1.0);
          c_.require_positive(ego.footprint.length_m, child(fp, "length_m"));
        }
        if (Collector::member(*f, "width_m")) {
          ego.footprint.width_m = c_.number_or(*f, fp, "width_m", 1.0);
          c_.require_positive(ego.footprint.width_m, child(fp, "width_m"));
        }
        ego.footprint.ref_to_center_m = c_.number_or(*f, fp, "ref_to_center_m", 0.0);
      }
    }
    if (const Json* h = Collector::member(j, "history")) {
      const std::string hp = child(ptr, "history");
      if (c_.array(*h, hp)) {
        if (h->empty()) c_.error(hp, "history needs at least 1 sample (the state at t_us = 0)");
        std::vector<std::optional<std::int64_t>> times;
        for (std::size_t k = 0; k < h->size(); ++k) {
          const std::string sp = child(hp, k);
          const Json& e = (*h)[k];
          if (!c_.object(e, sp, "EgoState")) continue;
          sc::EgoState st;
          std::optional<std::int64_t> t;
          if (const Json* tj = Collector::member(e, "t_us")) t = c_.integer(*tj, child(sp, "t_us"));
          st.t_us = t.value_or(0);
          if (const Json* p = Collector::member(e, "pose"))
            if (auto pose = c_.pose(*p, child(sp, "pose"))) st.pose = *pose;
          st.speed_mps = c_.number_or(e, sp, "speed_mps", 0.0);
          st.accel_mps2 = c_.number_or(e, sp, "accel_mps2", 0.0);
          st.yaw_rate_radps = c_.number_or(e, sp, "yaw_rate_radps", 0.0);
          times.push_back(t);
          ego.history.push_back(st);
        }
        check_increasing(times, [&](std::size_t k) { return child(child(hp, k), "t_us"); });
        if (!times.empty() && times.size() == h->size() && times.back() && *times.back() != 0)
          c_.error(child(child(hp, h->size() - 1), "t_us"),
                   "the last history sample must be at t_us = 0 (the decision time), got " +
                       std::to_string(*times.back()));
      }
    }
    if (const Json* f = Collector::member(j, "expert_future")) {
      const std::string fp = child(ptr, "expert_future");
      sc::Trajectory t = read_trajectory(*f, fp);
      if (!t.empty() && t.t_us.front() <= 0)
        c_.error(child(child(fp, "t_us"), std::size_t{0}),
                 "expert_future times must be > 0 (after t0), got " + std::to_string(t.t_us.front()));
      ego.expert_future = std::move(t);
    }
  }

  sc::Trajectory read_trajectory(const Json& j, const std::string& ptr) {
    sc::Trajectory t;
    if (!c_.object(j, ptr, "Trajectory")) return t;
    std::vector<std::optional<std::int64_t>> times;
    std::vector<Pose2> poses;
    std::vector<double> speeds;
    std::vector<bool> valid;
    if (const Json* a = Collector::member(j, "t_us"); a && c_.array(*a, child(ptr, "t_us")))
      for (std::size_t k = 0; k < a->size(); ++k)
        times.push_back(c_.integer((*a)[k], child(child(ptr, "t_us"), k)));
    if (const Json* a = Collector::member(j, "poses"); a && c_.array(*a, child(ptr, "poses")))
      for (std::size_t k = 0; k < a->size(); ++k)
        poses.push_back(c_.pose((*a)[k], child(child(ptr, "poses"), k)).value_or(Pose2{}));
    if (const Json* a = Collector::member(j, "speed_mps"); a && c_.array(*a, child(ptr, "speed_mps")))
      for (std::size_t k = 0; k < a->size(); ++k)
        speeds.push_back(c_.number((*a)[k], child(child(ptr, "speed_mps"), k)).value_or(0.0));
    const Json* va = Collector::member(j, "valid");
    if (va && c_.array(*va, child(ptr, "valid")))
      for (std::size_t k = 0; k < va->size(); ++k)
        valid.push_back(c_.boolean((*va)[k], child(child(ptr, "valid"), k)).value_or(true));
    if (Collector::member(j, "t_us") && times.empty()) c_.error(child(ptr, "t_us"), "trajectory needs at least 1 sample");
    auto check_len = [&](const char* key, std::size_t n, const char* what) {
      if (Collector::member(j, key) && n != times.size())
        c_.error(child(ptr, key), "expected " + std::to_string(times.size()) + " " + what + " (one per t_us), got " +
                                      std::to_string(n));
    };
    check_len("poses", poses.size(), "poses");
    check_len("speed_mps", speeds.size(), "speeds");
    if (va) check_len("valid", valid.size(), "flags");
    check_increasing(times, [&](std::size_t k) { return child(child(ptr, "t_us"), k); });
    if (poses.size() != times.size() || speeds.size() != times.size() || (va && valid.size() != times.size()))
      return t;
    if (std::find(times.begin(), times.end(), std::nullopt) != times.end()) return t;  // reported already
    for (const auto& x : times) t.t_us.push_back(x.value_or(0));
    t.pose = std::move(poses);
    t.speed_mps = std::move(speeds);
    if (std::find(valid.begin(), valid.end(), false) != valid.end()) t.valid = std::move(valid);
    return t;
  }

  void read_route(const Json& j, const std::string& ptr, sc::Route& r) {
    if (!c_.object(j, ptr, "Route")) return;
    if (const Json* p = Collector::member(j, "polyline"))
      if (auto pl = c_.polyline(*p, child(ptr, "polyline"), 2)) r.polyline = *pl;
    if (const Json* l = Collector::member(j, "lane_ids")) {
      r.lane_ids = c_.string_array(*l, child(ptr, "lane_ids"));
      if (l->is_array())
        for (std::size_t k = 0; k < l->size(); ++k)
          if ((*l)[k].is_string()) lane_refs_.push_back({(*l)[k].get<std::string>(), child(child(ptr, "lane_ids"), k)});
    }
    if (const Json* cm = Collector::member(j, "commands"); cm && c_.array(*cm, child(ptr, "commands"))) {
      for (std::size_t k = 0; k < cm->size(); ++k) {
        const std::string cp = child(child(ptr, "commands"), k);
        if (!c_.object((*cm)[k], cp, "RouteCommand")) continue;
        sc::Route::Command command;
        command.s_m = c_.number_or((*cm)[k], cp, "s_m", 0.0);
        if (command.s_m < 0.0) c_.error(child(cp, "s_m"), "must be >= 0 (got " + Json(command.s_m).dump() + ")");
        command.command = word_member(c_, (*cm)[k], cp, "command", kRouteCommands, "route command").value_or("");
        r.commands.push_back(command);
      }
    }
  }

  void read_boundary(const Json& j, const std::string& ptr, sc::Boundary& b) {
    if (!c_.object(j, ptr, "Boundary")) return;
    if (const Json* p = Collector::member(j, "polyline"))
      if (auto pl = c_.polyline(*p, child(ptr, "polyline"), 2)) b.polyline = *pl;
    b.marking = enum_member<sc::MarkingType>(c_, j, ptr, "marking", sc::marking_type_from_string, kMarkings, "marking")
                    .value_or(sc::MarkingType::kNone);
  }

  std::optional<sc::Neighbor> read_neighbor(const Json& j, const std::string& ptr) {
    if (!c_.object(j, ptr, "Neighbor")) return std::nullopt;
    sc::Neighbor n;
    n.lane_id = c_.string_or(j, ptr, "lane_id", "");
    if (Collector::member(j, "lane_id") && j["lane_id"].is_string()) lane_refs_.push_back({n.lane_id, child(ptr, "lane_id")});
    n.same_direction = c_.boolean_or(j, ptr, "same_direction", true);
    return n;
  }

  void lane_list(const Json& j, const std::string& ptr, const char* key, std::vector<std::string>& out) {
    const Json* m = Collector::member(j, key);
    if (!m) return;
    out = c_.string_array(*m, child(ptr, key));
    if (m->is_array())
      for (std::size_t k = 0; k < m->size(); ++k)
        if ((*m)[k].is_string()) lane_refs_.push_back({(*m)[k].get<std::string>(), child(child(ptr, key), k)});
  }

  void read_lane(const Json& j, const std::string& ptr, sc::Lane& lane) {
    if (!c_.object(j, ptr, "Lane")) return;
    lane.id = c_.string_or(j, ptr, "id", "");
    if (Collector::member(j, "id") && j["id"].is_string()) register_id(c_, lane_ids_, lane.id, ptr, "lane");
    lane.type = enum_member<sc::LaneType>(c_, j, ptr, "type", sc::lane_type_from_string, kLaneTypes, "lane type")
                    .value_or(sc::LaneType::kDriving);
    if (const Json* p = Collector::member(j, "centerline"))
      if (auto pl = c_.polyline(*p, child(ptr, "centerline"), 2)) lane.centerline = *pl;
    if (const Json* b = Collector::member(j, "left")) read_boundary(*b, child(ptr, "left"), lane.left);
    if (const Json* b = Collector::member(j, "right")) read_boundary(*b, child(ptr, "right"), lane.right);
    lane.bidirectional = c_.boolean_or(j, ptr, "bidirectional", false);
    if (const Json* v = Collector::member(j, "speed_limit_mps")) {
      if (auto x = c_.number(*v, child(ptr, "speed_limit_mps"))) {
        c_.require_positive(*x, child(ptr, "speed_limit_mps"));
        lane.speed_limit_mps = *x;
      }
    }
    lane_list(j, ptr, "successors", lane.successors);
    lane_list(j, ptr, "predecessors", lane.predecessors);
    if (const Json* n = Collector::member(j, "left_neighbor")) lane.left_neighbor = read_neighbor(*n, child(ptr, "left_neighbor"));
    if (const Json* n = Collector::member(j, "right_neighbor"))
      lane.right_neighbor = read_neighbor(*n, child(ptr, "right_neighbor"));
    if (const Json* v = Collector::member(j, "junction_id")) lane.junction_id = c_.string(*v, child(ptr, "junction_id"));
    lane.turn = word_member(c_, j, ptr, "turn", kTurns, "turn");
  }

  // Reads `count` items of an array member with `read_item(item, item_ptr)`.
  template <typename F>
  void each(const Json& parent, const std::string& ptr, const char* key, F read_item) {
    const Json* a = Collector::member(parent, key);
    if (!a || !c_.array(*a, child(ptr, key))) return;
    for (std::size_t k = 0; k < a->size(); ++k) read_item((*a)[k], child(child(ptr, key), k));
  }

  void read_map(const Json& j, const std::string& ptr, sc::Map& map, const char* type) {
    if (!c_.object(j, ptr, type)) return;
    map.name = c_.string_or(j, ptr, "name", "");
    each(j, ptr, "lanes", [&](const Json& e, const std::string& p) {
      sc::Lane lane;
      read_lane(e, p, lane);
      map.lanes.push_back(std::move(lane));
    });
    each(j, ptr, "drivable", [&](const Json& e, const std::string& p) {
      if (!c_.object(e, p, "DrivableArea")) return;
      PolygonWithHoles2 area;
      if (const Json* o = Collector::member(e, "outer"))
        if (auto ring = c_.ring(*o, child(p, "outer"), true)) area.outer = *ring;
      each(e, p, "holes", [&](const Json& h, const std::string& hp) {
        if (auto ring = c_.ring(h, hp, false)) area.holes.push_back(*ring);
      });
      map.drivable.push_back(std::move(area));
    });
    each(j, ptr, "zones", [&](const Json& e, const std::string& p) {
      if (!c_.object(e, p, "Zone")) return;
      sc::ConflictZone z;
      z.id = c_.string_or(e, p, "id", "");
      if (Collector::member(e, "id") && e["id"].is_string()) register_id(c_, zone_ids_, z.id, p, "zone");
      z.kind = enum_member<sc::ZoneKind>(c_, e, p, "kind", sc::zone_kind_from_string, kZoneKinds, "zone kind")
                   .value_or(sc::ZoneKind::kJunction);
      if (const Json* g = Collector::member(e, "polygon"))
        if (auto ring = c_.ring(*g, child(p, "polygon"), true)) z.polygon = *ring;
      map.zones.push_back(std::move(z));
    });
    each(j, ptr, "crosswalks", [&](const Json& e, const std::string& p) {
      if (!c_.object(e, p, "Crosswalk")) return;
      sc::Crosswalk cw;
      cw.id = c_.string_or(e, p, "id", "");
      if (Collector::member(e, "id") && e["id"].is_string()) register_id(c_, crosswalk_ids_, cw.id, p, "crosswalk");
      if (const Json* g = Collector::member(e, "polygon"))
        if (auto ring = c_.ring(*g, child(p, "polygon"), true)) cw.polygon = *ring;
      map.crosswalks.push_back(std::move(cw));
    });
    each(j, ptr, "stop_lines", [&](const Json& e, const std::string& p) { read_stop_line(e, p, map.stop_lines); });
    each(j, ptr, "signals", [&](const Json& e, const std::string& p) { read_signal(e, p, map.signals); });
  }

  void read_stop_line(const Json& e, const std::string& p, std::vector<sc::StopLine>& out) {
    if (!c_.object(e, p, "StopLine")) return;
    sc::StopLine sl;
    sl.id = c_.string_or(e, p, "id", "");
    if (Collector::member(e, "id") && e["id"].is_string()) register_id(c_, stop_line_ids_, sl.id, p, "stop line");
    if (const Json* g = Collector::member(e, "line"))
      if (auto pl = c_.polyline(*g, child(p, "line"), 2)) sl.line = *pl;
    lane_list(e, p, "lane_ids", sl.lane_ids);
    const auto control =
        enum_member<sc::StopControl>(c_, e, p, "control", sc::stop_control_from_string, kStopControls, "stop control");
    sl.control = control.value_or(sc::StopControl::kSignal);
    if (const Json* s = Collector::member(e, "signal_id")) {
      sl.signal_id = c_.string(*s, child(p, "signal_id"));
      if (sl.signal_id) signal_refs_.push_back({*sl.signal_id, child(p, "signal_id")});
    } else if (control == sc::StopControl::kSignal) {
      c_.error(child(p, "signal_id"), "missing key \"signal_id\" (required when control is \"signal\")");
    }
    out.push_back(std::move(sl));
  }

  void read_signal(const Json& e, const std::string& p, std::vector<sc::Signal>& out) {
    if (!c_.object(e, p, "Signal")) return;
    sc::Signal sig;
    sig.id = c_.string_or(e, p, "id", "");
    if (Collector::member(e, "id") && e["id"].is_string()) register_id(c_, signal_ids_, sig.id, p, "signal");
    sig.states = read_phases(e, p);
    lane_list(e, p, "controlled_lanes", sig.controlled_lanes);
    if (const Json* g = Collector::member(e, "position")) sig.position = c_.pose(*g, child(p, "position"));
    out.push_back(std::move(sig));
  }

  // The "states" member of a signal (or of a scene's signal_states entry): phases with increasing times.
  std::vector<sc::Signal::Phase> read_phases(const Json& e, const std::string& p) {
    std::vector<sc::Signal::Phase> phases;
    std::vector<std::optional<std::int64_t>> times;
    each(e, p, "states", [&](const Json& s, const std::string& sp) {
      if (!c_.object(s, sp, "SignalPhase")) return;
      sc::Signal::Phase ph;
      std::optional<std::int64_t> t;
      if (const Json* tj = Collector::member(s, "t_us")) t = c_.integer(*tj, child(sp, "t_us"));
      ph.t_us = t.value_or(0);
      ph.state = enum_member<sc::SignalState>(c_, s, sp, "state", sc::signal_state_from_string, kSignalStates,
                                              "signal state")
                     .value_or(sc::SignalState::kUnknown);
      times.push_back(t);
      phases.push_back(ph);
    });
    check_increasing(times, [&](std::size_t k) { return child(child(child(p, "states"), k), "t_us"); });
    return phases;
  }

  // An id list of a selection: strings, no duplicates.
  std::optional<std::vector<std::string>> id_selection(const Json& sel, const std::string& ptr, const char* key) {
    const Json* m = Collector::member(sel, key);
    if (!m) return std::nullopt;
    const std::string p = child(ptr, key);
    std::vector<std::string> ids = c_.string_array(*m, p);
    std::set<std::string> seen;
    if (m->is_array())
      for (std::size_t k = 0; k < m->size(); ++k)
        if ((*m)[k].is_string() && !seen.insert((*m)[k].get<std::string>()).second)
          c_.error(child(p, k), "selected twice: " + (*m)[k].dump());
    return ids;
  }

  MapSelection read_selection(const Json& j, const std::string& ptr) {
    MapSelection sel;
    if (!c_.object(j, ptr, "MapSelection")) return sel;
    sel.lanes = id_selection(j, ptr, "lanes");
    sel.zones = id_selection(j, ptr, "zones");
    sel.crosswalks = id_selection(j, ptr, "crosswalks");
    sel.stop_lines = id_selection(j, ptr, "stop_lines");
    sel.signals = id_selection(j, ptr, "signals");
    if (const Json* d = Collector::member(j, "drivable"); d && c_.array(*d, child(ptr, "drivable"))) {
      sel.drivable.emplace();
      std::set<std::int64_t> seen;
      for (std::size_t k = 0; k < d->size(); ++k) {
        const std::string p = child(child(ptr, "drivable"), k);
        const auto i = c_.integer((*d)[k], p);
        if (!i) continue;
        if (*i < 0) c_.error(p, "a drivable index must be >= 0, got " + std::to_string(*i));
        else if (!seen.insert(*i).second) c_.error(p, "drivable polygon " + std::to_string(*i) + " selected twice");
        else sel.drivable->push_back(static_cast<std::size_t>(*i));
      }
    }
    return sel;
  }

  // The reference form of a scene's map (docs/scene-format.md, "Shared maps"): the map document is loaded
  // through the process-wide cache, its digest checked, and the selection materialised.
  void read_map_reference(const Json& j, const std::string& ptr, sc::Map& map) {
    if (!c_.object(j, ptr, "MapReference")) return;
    const std::size_t errors_before = c_.error_count();
    SceneMapReference ref;
    const std::string rp = child(ptr, "ref");
    const Json& r = j["ref"];
    if (!c_.object(r, rp, "MapFile")) return;
    ref.file.path = c_.string_or(r, rp, "path", "");
    ref.file.sha256 = c_.string_or(r, rp, "sha256", "");
    if (Collector::member(r, "path") && r["path"].is_string() && ref.file.path.empty())
      c_.error(child(rp, "path"), "the map path must not be empty");
    if (Collector::member(r, "sha256") && r["sha256"].is_string()) {
      const bool hex = ref.file.sha256.size() == 64 &&
                       std::all_of(ref.file.sha256.begin(), ref.file.sha256.end(),
                                   [](char ch) { return (ch >= '0' && ch <= '9') || (ch >= 'a' && ch <= 'f'); });
      if (!hex) c_.error(child(rp, "sha256"), "expected 64 lowercase hex digits (the SHA-256 of the map file)");
    }
    if (const Json* s = Collector::member(j, "select")) ref.select = read_selection(*s, child(ptr, "select"));
    each(j, ptr, "signal_states", [&](const Json& e, const std::string& p) {
      if (!c_.object(e, p, "SignalStates")) return;
      std::string id = c_.string_or(e, p, "id", "");
      ref.select.signal_states.emplace_back(std::move(id), read_phases(e, p));
    });
    // The scene's own stop lines and signals (e.g. from a log's traffic lights), beside the selected ones.
    each(j, ptr, "stop_lines", [&](const Json& e, const std::string& p) { read_stop_line(e, p, ref.select.own_stop_lines); });
    each(j, ptr, "signals", [&](const Json& e, const std::string& p) { read_signal(e, p, ref.select.own_signals); });
    map_unknown_ = true;  // until the map is materialised: references into it cannot be checked
    if (c_.error_count() != errors_before) return;

    namespace fs = std::filesystem;
    fs::path path(ref.file.path);
    if (path.is_relative()) path = fs::path(file_).parent_path() / path;
    const std::string shown = path.lexically_normal().string();
    auto loaded = MapCache::global().load(shown);
    if (!loaded) {
      const auto& ds = loaded.diagnostics();
      if (ds.size() == 1 && ds.front().line == 0 && ds.front().field.empty()) {
        c_.error(child(rp, "path"), "cannot read the referenced map " + Json(shown).dump() + ": " +
                                        ds.front().message.substr(ds.front().message.rfind(": ") == std::string::npos
                                                                      ? 0
                                                                      : ds.front().message.rfind(": ") + 2));
      } else {
        c_.error(child(rp, "path"), "the referenced map " + Json(shown).dump() + " is invalid (" +
                                        std::to_string(ds.size()) + " problem(s), listed with that file's name)");
        map_file_diagnostics_ = ds;
      }
      return;
    }
    const SharedMap& shared = **loaded;
    if (shared.sha256 != ref.file.sha256) {
      c_.error(child(rp, "sha256"), "digest mismatch: the map file " + Json(shown).dump() + " has sha256 " +
                                        shared.sha256 + ", the scene expects " + ref.file.sha256 +
                                        " (the map changed after the scene was written)");
      return;
    }
    auto m = materialize_map(shared.map, ref.select, ptr);
    if (!m) {
      for (const auto& d : m.diagnostics()) c_.error(d.field, d.message);
      return;
    }
    map = std::move(m).value();
    map_unknown_ = false;
    for (const auto& lane : map.lanes) lane_ids_.emplace(lane.id, ptr);
    for (const auto& sig : map.signals) signal_ids_.emplace(sig.id, ptr);  // the scene's own are there already
  }

  void read_agents(const Json& j, const std::string& ptr, sc::Scene& s) {
    if (!c_.array(j, ptr)) return;
    for (std::size_t k = 0; k < j.size(); ++k) {
      const std::string p = child(ptr, k);
      const Json& e = j[k];
      if (!c_.object(e, p, "Agent")) continue;
      sc::Agent a;
      a.id = c_.string_or(e, p, "id", "");
      if (Collector::member(e, "id") && e["id"].is_string()) {
        register_id(c_, agent_ids_, a.id, p, "agent");
        if (!a.id.empty() && a.id == ego_id_)
          c_.error(child(p, "id"), "agent id " + Json(a.id).dump() + " is the ego's id");
      }
      a.cls = enum_member<sc::AgentClass>(c_, e, p, "class", sc::agent_class_from_string, kAgentClasses, "agent class")
                  .value_or(sc::AgentClass::kVehicle);
      if (Collector::member(e, "length_m")) {
        a.length_m = c_.number_or(e, p, "length_m", 1.0);
        c_.require_positive(a.length_m, child(p, "length_m"));
      }
      if (Collector::member(e, "width_m")) {
        a.width_m = c_.number_or(e, p, "width_m", 1.0);
        c_.require_positive(a.width_m, child(p, "width_m"));
      }
      a.predicted = c_.boolean_or(e, p, "predicted", false);
      const Json* traj = Collector::member(e, "trajectory");
      const Json* state = Collector::member(e, "state");
      if (traj && state) {
        c_.error(child(p, "state"), "give either \"trajectory\" or \"state\", not both");
      } else if (!traj && !state) {
        c_.error(child(p, "trajectory"), "missing required key \"trajectory\" (or \"state\")");
      } else if (traj) {
        a.trajectory = read_trajectory(*traj, child(p, "trajectory"));
        if (!a.trajectory.empty() && a.trajectory.t_us.front() > 0)
          c_.error(child(child(child(p, "trajectory"), "t_us"), std::size_t{0}),
                   "an agent trajectory must start at or before t0 (first t_us <= 0), got " +
                       std::to_string(a.trajectory.t_us.front()));
      } else {
        const std::string sp = child(p, "state");
        if (c_.object(*state, sp, "AgentState")) {
          Pose2 pose;
          if (const Json* g = Collector::member(*state, "pose")) pose = c_.pose(*g, child(sp, "pose")).value_or(Pose2{});
          const double v = c_.number_or(*state, sp, "speed_mps", 0.0);
          a.trajectory = sc::constant_velocity_prediction(pose, v, kStatePredictionHorizonUs, kStatePredictionStepUs);
          a.predicted = true;
        }
      }
      s.agents.push_back(std::move(a));
    }
  }

  void read_sensors(const Json& j, const std::string& ptr, std::vector<sc::SensorRef>& out) {
    if (!c_.array(j, ptr)) return;
    for (std::size_t k = 0; k < j.size(); ++k) {
      const std::string p = child(ptr, k);
      if (!c_.object(j[k], p, "Sensor")) continue;
      sc::SensorRef r;
      r.channel = c_.string_or(j[k], p, "channel", "");
      r.t_us = c_.integer_or(j[k], p, "t_us", 0);
      r.path = c_.string_or(j[k], p, "path", "");
      out.push_back(std::move(r));
    }
  }

  void resolve_references() {
    if (map_unknown_) return;  // the referenced map could not be read (reported): no lane or signal is known
    for (const auto& r : lane_refs_)
      if (!lane_ids_.count(r.id)) c_.error(r.pointer, "unknown lane " + Json(r.id).dump());
    for (const auto& r : signal_refs_)
      if (!signal_ids_.count(r.id)) c_.error(r.pointer, "unknown signal " + Json(r.id).dump());
  }

  Collector& c_;
  std::string file_;
  std::vector<Diagnostic> map_file_diagnostics_;
  bool map_unknown_ = false;
  std::string ego_id_ = "ego";
  IdIndex lane_ids_, zone_ids_, crosswalk_ids_, stop_line_ids_, signal_ids_, agent_ids_;
  std::vector<Reference> lane_refs_, signal_refs_;
};

}  // namespace

const std::map<std::string, std::map<std::string, bool>>& native_scene_key_table() {
  static const detail::KeyTable table{
      {"Scene",
       {{"format", true}, {"version", true}, {"id", true}, {"source", false}, {"t0_us", false}, {"meta", false},
        {"ego", true}, {"route", true}, {"map", true}, {"agents", false}, {"sensors", false}}},
      {"Ego", {{"id", false}, {"footprint", true}, {"history", true}, {"expert_future", false}}},
      {"Footprint", {{"length_m", true}, {"width_m", true}, {"ref_to_center_m", false}}},
      {"EgoState",
       {{"t_us", true}, {"pose", true}, {"speed_mps", true}, {"accel_mps2", false}, {"yaw_rate_radps", false}}},
      {"Trajectory", {{"t_us", true}, {"poses", true}, {"speed_mps", true}, {"valid", false}}},
      {"Route", {{"polyline", true}, {"lane_ids", false}, {"commands", false}}},
      {"RouteCommand", {{"s_m", true}, {"command", true}}},
      {"Map",
       {{"name", false}, {"lanes", false}, {"drivable", false}, {"zones", false}, {"crosswalks", false},
        {"stop_lines", false}, {"signals", false}}},
      {"MapDocument",
       {{"format", true}, {"version", true}, {"name", false}, {"lanes", false}, {"drivable", false},
        {"zones", false}, {"crosswalks", false}, {"stop_lines", false}, {"signals", false}}},
      {"MapReference", {{"ref", true}, {"select", false}, {"signal_states", false}, {"stop_lines", false}, {"signals", false}}},
      {"MapFile", {{"path", true}, {"sha256", true}}},
      {"MapSelection",
       {{"lanes", false}, {"drivable", false}, {"zones", false}, {"crosswalks", false}, {"stop_lines", false},
        {"signals", false}}},
      {"SignalStates", {{"id", true}, {"states", true}}},
      {"Lane",
       {{"id", true}, {"type", false}, {"centerline", true}, {"left", true}, {"right", true},
        {"bidirectional", false}, {"speed_limit_mps", false}, {"successors", false}, {"predecessors", false},
        {"left_neighbor", false}, {"right_neighbor", false}, {"junction_id", false}, {"turn", false}}},
      {"Boundary", {{"polyline", true}, {"marking", false}}},
      {"Neighbor", {{"lane_id", true}, {"same_direction", false}}},
      {"DrivableArea", {{"outer", true}, {"holes", false}}},
      {"Zone", {{"id", true}, {"kind", true}, {"polygon", true}}},
      {"Crosswalk", {{"id", true}, {"polygon", true}}},
      {"StopLine", {{"id", true}, {"line", true}, {"lane_ids", false}, {"control", true}, {"signal_id", false}}},
      {"Signal", {{"id", true}, {"states", true}, {"controlled_lanes", false}, {"position", false}}},
      {"SignalPhase", {{"t_us", true}, {"state", true}}},
      {"Agent",
       {{"id", true}, {"class", true}, {"length_m", true}, {"width_m", true}, {"trajectory", false},
        {"state", false}, {"predicted", false}}},
      {"AgentState", {{"pose", true}, {"speed_mps", true}}},
      {"Sensor", {{"channel", true}, {"t_us", true}, {"path", true}}},
  };
  return table;
}

cf::Result<cf::scene::Scene> read_scene_json(std::string_view text, const std::string& file_name) {
  Collector c(text, file_name, native_scene_key_table());
  const std::optional<Json> root = c.parse();
  if (!root) return c.finish();
  SceneReader reader(c, file_name);
  sc::Scene scene = reader.read(*root);
  if (c.has_errors()) {
    std::vector<Diagnostic> out = c.finish();
    out.insert(out.end(), reader.map_file_diagnostics().begin(), reader.map_file_diagnostics().end());
    return out;
  }
  return scene;
}

cf::Result<cf::scene::Map> read_map_json(std::string_view text, const std::string& file_name) {
  Collector c(text, file_name, native_scene_key_table());
  const std::optional<Json> root = c.parse();
  if (!root) return c.finish();
  SceneReader reader(c, file_name);
  sc::Map map = reader.read_map_document(*root);
  if (c.has_errors()) return c.finish();
  return map;
}

cf::Result<cf::scene::Scene> read_scene_file(const std::string& path) {
  auto text = read_text_file(path);
  if (!text) return text.diagnostics();
  return read_scene_json(*text, path);
}

}  // namespace cf::io
