// SHA-256, the OpenDRIVE network summary and the converted-map cache (JSON, exact doubles).
#include <array>
#include <chrono>
#include <climits>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cf/base/atomic_file.hpp"
#include "cf/base/output_lock.hpp"
#include "cf/base/sha256.hpp"
#include "cf/io/json_locator.hpp"
#include "cf/io/opendrive_cache.hpp"
#include "json_integer.hpp"

namespace cf::io {
namespace {

using json = nlohmann::ordered_json;

// --- binary payload of the scene map ----------------------------------------------------------------------
// Little-endian IEEE doubles copied bit for bit (exact round trip), strings and arrays length-prefixed.

class Out {
 public:
  void u64(std::uint64_t v) { buf_.append(reinterpret_cast<const char*>(&v), sizeof v); }
  void i64(std::int64_t v) { buf_.append(reinterpret_cast<const char*>(&v), sizeof v); }
  void f64(double v) { buf_.append(reinterpret_cast<const char*>(&v), sizeof v); }
  void b(bool v) { buf_.push_back(v ? 1 : 0); }
  void str(const std::string& v) {
    u64(v.size());
    buf_.append(v);
  }
  void strs(const std::vector<std::string>& v) {
    u64(v.size());
    for (const auto& x : v) str(x);
  }
  void pts(const std::vector<Eigen::Vector2d>& v) {
    u64(v.size());
    for (const auto& p : v) f64(p.x()), f64(p.y());
  }
  void opt_str(const std::optional<std::string>& v) {
    b(v.has_value());
    if (v) str(*v);
  }
  std::string buf_;
};

constexpr std::size_t kSealHex = 64;

// Smallest encodings, for In::count: a string is its 8-byte length; a point two doubles.
constexpr std::size_t kStr = sizeof(std::uint64_t);
constexpr std::size_t kPts = sizeof(std::uint64_t);
// A lane: id, type, centreline, left line + marking, right line + marking, two flags, successors,
// predecessors, two neighbour flags, junction and turn flags. Drivable: outer + hole count. Zone: id, kind,
// polygon. Crosswalk: id, polygon. Stop line: id, line, lanes, control, signal flag. Signal: id, lanes,
// state count, position flag. Signal state: time + state.
constexpr std::size_t kLane = 2 * kStr + 3 * kPts + 2 * kStr + 2 + 2 * kStr + 2 + 2;
constexpr std::size_t kDrivable = kPts + sizeof(std::uint64_t);
constexpr std::size_t kZone = 2 * kStr + kPts;
constexpr std::size_t kCrosswalk = kStr + kPts;
constexpr std::size_t kStopLine = kStr + kPts + kStr + kStr + 1;
constexpr std::size_t kSignal = kStr + kStr + sizeof(std::uint64_t) + 1;
constexpr std::size_t kSignalState = sizeof(std::int64_t) + kStr;

class In {
 public:
  In(std::string_view data, std::string& where) : d_(data), where_(where) {}
  template <typename T>
  T raw() {
    if (pos_ + sizeof(T) > d_.size()) throw std::runtime_error("truncated at byte " + std::to_string(pos_));
    T v;
    std::memcpy(&v, d_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  /// A length prefix, checked against the bytes left: each of the `n` elements takes at least `min_bytes`
  /// of them, so a damaged count is an error, never an allocation larger than the data allows.
  std::uint64_t count(std::size_t min_bytes = 1) {
    const auto n = raw<std::uint64_t>();
    if (n > (d_.size() - pos_) / min_bytes) throw std::runtime_error("bad length at byte " + std::to_string(pos_));
    return n;
  }
  bool b() { return raw<char>() != 0; }
  double f64() { return raw<double>(); }
  std::string str() {
    const auto n = count();
    std::string v(d_.substr(pos_, n));
    pos_ += n;
    return v;
  }
  std::vector<std::string> strs() {
    std::vector<std::string> v(count(kStr));
    for (auto& x : v) x = str();
    return v;
  }
  std::vector<Eigen::Vector2d> pts() {
    std::vector<Eigen::Vector2d> v(count(2 * sizeof(double)));
    for (auto& p : v) {
      const double x = f64();
      p = {x, f64()};
    }
    return v;
  }
  std::optional<std::string> opt_str() {
    if (!b()) return std::nullopt;
    return str();
  }
  template <typename E, typename F>
  E en(F&& from) {
    const std::string v = str();
    const auto e = from(v);
    if (!e) throw std::runtime_error("unknown enum value '" + v + "'");
    return *e;
  }
  bool done() const { return pos_ == d_.size(); }
  std::string& where_ref() { return where_; }

 private:
  std::string_view d_;
  std::size_t pos_ = 0;
  std::string& where_;
};

std::string map_to_binary(const scene::Map& m) {
  Out o;
  o.str(m.name);
  o.u64(m.lanes.size());
  for (const auto& l : m.lanes) {
    o.str(l.id);
    o.str(scene::to_string(l.type));
    o.pts(l.centerline);
    o.pts(l.left.polyline);
    o.str(scene::to_string(l.left.marking));
    o.pts(l.right.polyline);
    o.str(scene::to_string(l.right.marking));
    o.b(l.bidirectional);
    o.b(l.speed_limit_mps.has_value());
    if (l.speed_limit_mps) o.f64(*l.speed_limit_mps);
    o.strs(l.successors);
    o.strs(l.predecessors);
    for (const auto* n : {&l.left_neighbor, &l.right_neighbor}) {
      o.b(n->has_value());
      if (*n) o.str((*n)->lane_id), o.b((*n)->same_direction);
    }
    o.opt_str(l.junction_id);
    o.opt_str(l.turn);
  }
  o.u64(m.drivable.size());
  for (const auto& d : m.drivable) {
    o.pts(d.outer.vertices);
    o.u64(d.holes.size());
    for (const auto& h : d.holes) o.pts(h.vertices);
  }
  o.u64(m.zones.size());
  for (const auto& z : m.zones) o.str(z.id), o.str(scene::to_string(z.kind)), o.pts(z.polygon.vertices);
  o.u64(m.crosswalks.size());
  for (const auto& c : m.crosswalks) o.str(c.id), o.pts(c.polygon.vertices);
  o.u64(m.stop_lines.size());
  for (const auto& s : m.stop_lines) {
    o.str(s.id), o.pts(s.line), o.strs(s.lane_ids), o.str(scene::to_string(s.control));
    o.opt_str(s.signal_id);
  }
  o.u64(m.signals.size());
  for (const auto& s : m.signals) {
    o.str(s.id);
    o.strs(s.controlled_lanes);
    o.u64(s.states.size());
    for (const auto& p : s.states) o.i64(p.t_us), o.str(scene::to_string(p.state));
    o.b(s.position.has_value());
    if (s.position) o.f64(s.position->position.x()), o.f64(s.position->position.y()), o.f64(s.position->yaw_rad);
  }
  return std::move(o.buf_);
}

scene::Map map_from_binary(In& in) {
  std::string& where = in.where_ref();
  scene::Map m;
  where = "/map/name";
  m.name = in.str();
  where = "/map/lanes";
  m.lanes.resize(in.count(kLane));
  for (std::size_t i = 0; i < m.lanes.size(); ++i) {
    where = "/map/lanes/" + std::to_string(i);
    auto& l = m.lanes[i];
    l.id = in.str();
    l.type = in.en<scene::LaneType>(scene::lane_type_from_string);
    l.centerline = in.pts();
    l.left.polyline = in.pts();
    l.left.marking = in.en<scene::MarkingType>(scene::marking_type_from_string);
    l.right.polyline = in.pts();
    l.right.marking = in.en<scene::MarkingType>(scene::marking_type_from_string);
    l.bidirectional = in.b();
    if (in.b()) l.speed_limit_mps = in.f64();
    l.successors = in.strs();
    l.predecessors = in.strs();
    for (auto* n : {&l.left_neighbor, &l.right_neighbor})
      if (in.b()) {
        scene::Neighbor nb;
        nb.lane_id = in.str();
        nb.same_direction = in.b();
        *n = nb;
      }
    l.junction_id = in.opt_str();
    l.turn = in.opt_str();
  }
  where = "/map/drivable";
  m.drivable.resize(in.count(kDrivable));
  for (auto& d : m.drivable) {
    d.outer.vertices = in.pts();
    d.holes.resize(in.count(kPts));
    for (auto& h : d.holes) h.vertices = in.pts();
  }
  where = "/map/zones";
  m.zones.resize(in.count(kZone));
  for (auto& z : m.zones) {
    z.id = in.str();
    z.kind = in.en<scene::ZoneKind>(scene::zone_kind_from_string);
    z.polygon.vertices = in.pts();
  }
  where = "/map/crosswalks";
  m.crosswalks.resize(in.count(kCrosswalk));
  for (auto& c : m.crosswalks) {
    c.id = in.str();
    c.polygon.vertices = in.pts();
  }
  where = "/map/stop_lines";
  m.stop_lines.resize(in.count(kStopLine));
  for (auto& s : m.stop_lines) {
    s.id = in.str();
    s.line = in.pts();
    s.lane_ids = in.strs();
    s.control = in.en<scene::StopControl>(scene::stop_control_from_string);
    s.signal_id = in.opt_str();
  }
  where = "/map/signals";
  m.signals.resize(in.count(kSignal));
  for (auto& s : m.signals) {
    s.id = in.str();
    s.controlled_lanes = in.strs();
    s.states.resize(in.count(kSignalState));
    for (auto& p : s.states) {
      p.t_us = in.raw<std::int64_t>();
      p.state = in.en<scene::SignalState>(scene::signal_state_from_string);
    }
    if (in.b()) {
      const double x = in.f64(), y = in.f64();
      s.position = Pose2{{x, y}, in.f64()};
    }
  }
  where = "/map";
  if (!in.done()) throw std::runtime_error("trailing bytes after the map");
  return m;
}

json summary_to_json(const OpenDriveSummary& s) {
  return {{"roads", s.roads},
          {"connecting_roads", s.connecting_roads},
          {"junctions", s.junctions},
          {"lane_sections", s.lane_sections},
          {"lanes_by_type", s.lanes_by_type},
          {"signals_by_type", s.signals_by_type},
          {"signal_references", s.signal_references},
          {"crosswalks", s.crosswalks},
          {"stop_line_objects", s.stop_line_objects},
          {"geometries_by_type", s.geometries_by_type}};
}

/// A summary count: a JSON integer in [0, INT_MAX]. A float or an out-of-range number is an error naming the
/// member (json's get<int> would convert it with undefined behaviour).
int count_from_json(const json& j) {
  if (!j.is_number_integer()) throw std::runtime_error("expected a non-negative integer, got " + j.dump());
  const auto v = detail::integer_in(j, 0, INT_MAX);
  if (!v) throw std::runtime_error("count out of range: " + j.dump());
  return static_cast<int>(*v);
}

int count_member(const json& j, const char* key, std::string& where) {
  where = "/summary/" + std::string(key);
  return count_from_json(j.at(key));
}

std::map<std::string, int> counts_member(const json& j, const char* key, std::string& where) {
  where = "/summary/" + std::string(key);
  const json& o = j.at(key);
  if (!o.is_object()) throw std::runtime_error("expected an object of counts, got " + std::string(o.type_name()));
  std::map<std::string, int> out;
  for (const auto& [k, v] : o.items()) {
    where = "/summary/" + std::string(key) + "/" + json_pointer_escape(k);
    out[k] = count_from_json(v);
  }
  return out;
}

OpenDriveSummary summary_from_json(const json& j, std::string& where) {
  if (!j.is_object()) throw std::runtime_error("expected an object");
  OpenDriveSummary s;
  s.roads = count_member(j, "roads", where);
  s.connecting_roads = count_member(j, "connecting_roads", where);
  s.junctions = count_member(j, "junctions", where);
  s.lane_sections = count_member(j, "lane_sections", where);
  s.lanes_by_type = counts_member(j, "lanes_by_type", where);
  s.signals_by_type = counts_member(j, "signals_by_type", where);
  s.signal_references = count_member(j, "signal_references", where);
  s.crosswalks = count_member(j, "crosswalks", where);
  s.stop_line_objects = count_member(j, "stop_line_objects", where);
  s.geometries_by_type = counts_member(j, "geometries_by_type", where);
  return s;
}

json options_to_json(const OpenDriveOptions& o) {
  return {{"max_chord_error_m", o.max_chord_error_m},
          {"max_step_m", o.max_step_m},
          {"min_step_m", o.min_step_m},
          {"max_link_gap_m", o.max_link_gap_m},
          {"min_lane_width_m", o.min_lane_width_m},
          {"skip_none_lanes", o.skip_none_lanes},
          {"drivable",
           {{"shoulder", o.drivable.shoulder},
            {"parking", o.drivable.parking},
            {"bidirectional", o.drivable.bidirectional},
            {"stop", o.drivable.stop},
            {"border", o.drivable.border},
            {"restricted", o.drivable.restricted},
            {"biking", o.drivable.biking}}},
          {"straight_max_rad", o.straight_max_rad},
          {"uturn_min_rad", o.uturn_min_rad}};
}

std::int64_t elapsed_us(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0).count();
}

/// Writes one cache entry (docs/reliability.md). Safe by construction against a second writer: the name is
/// the content's key, so every writer of it writes the same bytes, each through its own temporary and an
/// atomic rename (cf::AtomicFile). The entry's lock `<entry>.lock` serves the cleanup: its holder removes the
/// temporaries dead writers of the entry left; a writer that finds it held leaves the write to the holder.
/// A failure (full disk, read-only directory) is a warning: the map itself is fine, only not cached.
/// On a hit: temporaries of this entry (a writer killed while another completed the entry) are removed under
/// the entry's lock, when there are any and the lock is free. Best effort: a read-only cache stays as it is.
void remove_stale_entry_temporaries(const std::string& entry) {
  namespace fs = std::filesystem;
  const fs::path path(entry);
  const std::string name = path.filename().string();
  std::error_code ec;
  bool any = false;
  for (const auto& e : fs::directory_iterator(path.parent_path(), ec)) {
    const auto target = temporary_target(e.path().filename().string());
    if (target && *target == name) any = true;
  }
  if (!any) return;
  try {
    const OutputLock lock(entry + ".lock", entry);
    remove_stale_temporaries(path.parent_path().string(), [&](const std::string& t) { return t == name; });
  } catch (const OutputError&) {
    // busy (its holder cleans up) or not writable
  }
}

std::optional<Diagnostic> write_map_cache(const std::string& entry, const std::string& bytes) {
  namespace fs = std::filesystem;
  const fs::path path(entry);
  try {
    std::error_code ec;
    fs::create_directories(path.parent_path(), ec);
    const OutputLock lock(entry + ".lock", entry);
    const std::string name = path.filename().string();
    remove_stale_temporaries(path.parent_path().string(), [&](const std::string& t) { return t == name; });
    write_file_atomic(entry, bytes);
    return std::nullopt;
  } catch (const OutputBusy&) {
    return std::nullopt;  // another process is writing these very bytes
  } catch (const OutputError& e) {
    Diagnostic d;
    d.severity = Severity::kWarning;
    d.file = entry;
    d.message = std::string("cannot write the map cache: ") + e.what();
    return d;
  }
}

constexpr const char* kFormat = "cfgen.mapcache";
constexpr int kVersion = 4;  // 2: sealed ("self_sha256"); 3: spirals integrated in one pass, the turn check;
                              // 4: the poly3 arc-length table, the 1,000 km length bound
                              // (an older entry may hold a map the reader now rejects: a miss)

// The seal: the header's last member `"self_sha256":"<64 hex>"` is the SHA-256 of the whole entry (header,
// newline, payload) with those digits written as '0', so every changed byte and every truncation shows.
constexpr std::string_view kSealKey = "\"self_sha256\":\"";
bool seal_intact(const std::string& text, std::size_t header_end) {
  const std::size_t need = kSealKey.size() + kSealHex + 2;
  if (header_end == std::string::npos || header_end < need) return false;
  const std::size_t at = header_end - kSealHex - 2;
  if (text.compare(at - kSealKey.size(), kSealKey.size(), kSealKey) != 0 || text.compare(at + kSealHex, 2, "\"}") != 0)
    return false;
  std::string zeroed = text;
  zeroed.replace(at, kSealHex, kSealHex, '0');
  return sha256_hex(zeroed) == text.substr(at, kSealHex);
}

}  // namespace

std::string sha256_hex(std::string_view bytes) { return cf::sha256_hex(bytes); }

OpenDriveSummary summarize(const OpenDriveMap& map) {
  OpenDriveSummary s;
  s.roads = static_cast<int>(map.roads.size());
  s.junctions = static_cast<int>(map.junctions.size());
  static const char* kGeom[] = {"line", "arc", "spiral", "poly3", "paramPoly3"};
  for (const auto& [id, r] : map.roads) {
    if (r.is_connecting()) ++s.connecting_roads;
    s.lane_sections += static_cast<int>(r.sections.size());
    for (const auto& g : r.plan_view.geometries) ++s.geometries_by_type[kGeom[static_cast<int>(g.kind)]];
    for (const auto& sec : r.sections)
      for (const auto* side : {&sec.left, &sec.right})
        for (const auto& l : *side) ++s.lanes_by_type[l.type];
    for (const auto& sig : r.signals) {
      if (sig.is_reference) {
        ++s.signal_references;
        continue;
      }
      const char* kind = sig.type == "1000001" ? "traffic_light" : sig.type == "206" ? "stop" : sig.type == "205" ? "yield"
                         : sig.dynamic ? "traffic_light" : "other";
      ++s.signals_by_type[kind];
    }
    for (const auto& o : r.objects) {
      if (o.type == "crosswalk") ++s.crosswalks;
      else if (o.name == "StopLine") ++s.stop_line_objects;
    }
  }
  return s;
}

std::string map_cache_key(const std::string& sha256, const OpenDriveOptions& options) {
  return sha256 + "-" + sha256_hex(options_to_json(options).dump()).substr(0, 12);
}

std::string serialize_map_cache(const ConvertedMap& m, const OpenDriveOptions& options) {
  json j;
  j["format"] = kFormat;
  j["version"] = kVersion;
  j["sha256"] = m.sha256;
  j["options"] = options_to_json(options);
  j["summary"] = summary_to_json(m.summary);
  j["self_sha256"] = std::string(kSealHex, '0');
  std::string doc = j.dump();
  const std::size_t at = doc.size() - kSealHex - 2;  // the header ends with `"self_sha256":"<hex>"}`
  doc += "\n" + map_to_binary(m.map);
  doc.replace(at, kSealHex, sha256_hex(doc));
  return doc;
}

cf::Result<ConvertedMap> parse_map_cache(const std::string& text, const std::string& file_name,
                                         const OpenDriveOptions& options) {
  Diagnostic d;
  d.file = file_name;
  const std::size_t nl = text.find('\n');
  json j;
  try {
    j = json::parse(text.substr(0, nl));
  } catch (const json::exception& e) {  // parse_error, and out_of_range for a number beyond double (1e999)
    d.line = 1;
    d.message = std::string("cache header is not valid JSON: ") + e.what();
    return cf::Result<ConvertedMap>::failure(d);
  }
  std::string where;
  try {
    where = "/format";
    // Compared as JSON values: value<int>() of a float version (1e123) would be undefined behaviour.
    if (!j.is_object() || !j.contains("format") || j["format"] != kFormat || !j.contains("version") ||
        j["version"] != kVersion)
      throw std::runtime_error(std::string("not a ") + kFormat + " version " + std::to_string(kVersion) + " document");
    where = "/options";
    if (j.at("options") != options_to_json(options)) throw std::runtime_error("made with other conversion options");
    ConvertedMap m;
    where = "/sha256";
    m.sha256 = j.at("sha256").get<std::string>();
    where = "/summary";
    m.summary = summary_from_json(j.at("summary"), where);
    where = "/map";
    if (nl == std::string::npos) throw std::runtime_error("no map payload");
    In in(std::string_view(text).substr(nl + 1), where);
    m.map = map_from_binary(in);
    where = "/self_sha256";
    if (!seal_intact(text, nl)) throw std::runtime_error("the entry does not match its \"self_sha256\" seal (damaged)");
    return m;
  } catch (const std::exception& e) {
    d.field = where;
    d.message = std::string("invalid map cache: ") + e.what();
    return cf::Result<ConvertedMap>::failure(d);
  }
}

cf::Result<CachedLoad> load_opendrive_cached(const std::string& xodr_path, const OpenDriveOptions& options,
                                             const std::string& cache_dir) {
  std::ifstream in(xodr_path, std::ios::binary);
  if (!in) {
    Diagnostic d;
    d.file = xodr_path;
    d.message = "cannot open file";
    return cf::Result<CachedLoad>::failure(d);
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string bytes = ss.str();
  CachedLoad out;
  out.converted.sha256 = sha256_hex(bytes);
  if (!cache_dir.empty()) {
    out.cache_file = (std::filesystem::path(cache_dir) / (map_cache_key(out.converted.sha256, options) + ".cfmap")).string();
    const auto t0 = std::chrono::steady_clock::now();
    std::ifstream cf(out.cache_file, std::ios::binary);
    if (cf) {
      std::ostringstream cs;
      cs << cf.rdbuf();
      auto cached = parse_map_cache(cs.str(), out.cache_file, options);
      if (cached && cached->sha256 == out.converted.sha256) {
        out.converted = std::move(cached).value();
        out.cache_hit = true;
        out.cache_read_us = elapsed_us(t0);
        remove_stale_entry_temporaries(out.cache_file);
        return out;
      }
    }
  }
  const auto t1 = std::chrono::steady_clock::now();
  auto parsed = read_opendrive_string(bytes, xodr_path, options);
  if (!parsed) return cf::Result<CachedLoad>(parsed.diagnostics());
  out.parse_us = elapsed_us(t1);
  const auto t2 = std::chrono::steady_clock::now();
  out.converted.summary = summarize(*parsed);
  out.converted.map = to_scene_map(*parsed, options);
  out.convert_us = elapsed_us(t2);
  std::vector<Diagnostic> warnings = parsed.diagnostics();
  if (!out.cache_file.empty())
    if (auto w = write_map_cache(out.cache_file, serialize_map_cache(out.converted, options))) warnings.push_back(*w);
  cf::Result<CachedLoad> result(std::move(out));
  for (auto& w : warnings) result.add_warning(std::move(w));
  return result;
}

}  // namespace cf::io
