// Bench2Drive annotation frames: Python-JSON tokenising, schema checks and the CARLA -> scene conversion.
//
// Python's json module writes NaN and +-inf as the bare tokens NaN, Infinity, -Infinity, which strict
// parsers (nlohmann) reject. A small tokenizer replaces exactly those tokens (outside strings, delimited)
// with sentinel strings before nlohmann parses, and keeps a replacement table so parse-error offsets still
// map to line:column of the original text. Everything else stays strict.

#include <zlib.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "bench2drive_detail.hpp"
#include "cf/io/bench2drive_frame.hpp"
#include "json_integer.hpp"

namespace cf::io {

// ---------------------------------------------------------------------------------------------------------
// Conventions

Eigen::Vector3d carla_to_scene_point(const Eigen::Vector3d& p) { return {p.x(), -p.y(), p.z()}; }

EulerRad carla_to_scene_rotation(const Eigen::Vector3d& prs) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  EulerRad e;
  e.pitch_rad = wrap_angle(-prs[0] * kDeg);
  e.roll_rad = wrap_angle(prs[1] * kDeg);
  e.yaw_rad = wrap_angle(-prs[2] * kDeg);
  return e;
}

Eigen::Matrix4d carla_actor_matrix(const Eigen::Vector3d& loc, const Eigen::Vector3d& prs) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  const double p = prs[0] * kDeg, r = prs[1] * kDeg, y = prs[2] * kDeg;
  const double cp = std::cos(p), sp = std::sin(p), cr = std::cos(r), sr = std::sin(r), cy = std::cos(y),
               sy = std::sin(y);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 0) = cp * cy;
  m(0, 1) = cy * sp * sr - sy * cr;
  m(0, 2) = -cy * sp * cr - sy * sr;
  m(1, 0) = sy * cp;
  m(1, 1) = sy * sp * sr + cy * cr;
  m(1, 2) = -sy * sp * cr + cy * sr;
  m(2, 0) = sp;
  m(2, 1) = -cp * sr;
  m(2, 2) = cp * cr;
  m.block<3, 1>(0, 3) = loc;
  return m;
}

Eigen::Matrix4d carla_to_scene_transform(const Eigen::Matrix4d& t) {
  const Eigen::Vector4d l(1.0, -1.0, 1.0, 1.0);
  return l.asDiagonal() * t * l.asDiagonal();
}

Eigen::Matrix3d scene_rotation_matrix(const EulerRad& e) {
  const double cr = std::cos(e.roll_rad), sr = std::sin(e.roll_rad);
  const double cp = std::cos(e.pitch_rad), sp = std::sin(e.pitch_rad);
  const double cy = std::cos(e.yaw_rad), sy = std::sin(e.yaw_rad);
  Eigen::Matrix3d rz, ry, rx;
  rz << cy, -sy, 0, sy, cy, 0, 0, 0, 1;
  ry << cp, 0, sp, 0, 1, 0, -sp, 0, cp;
  rx << 1, 0, 0, 0, cr, -sr, 0, sr, cr;
  return rz * ry * rx;
}

double theta_to_scene_yaw(double theta_rad) { return wrap_angle(std::numbers::pi / 2.0 - theta_rad); }

double scene_yaw_from_world2actor(const Eigen::Matrix4d& w2a) {
  // inv(world2actor) has rotation R^T; its yaw (CARLA) is atan2(R^T(1,0), R^T(0,0)) = atan2(w2a(0,1), w2a(0,0)).
  return wrap_angle(-std::atan2(w2a(0, 1), w2a(0, 0)));
}

Eigen::Vector2d gnss_to_actor_origin(const Eigen::Vector2d& gnss, double yaw_rad) {
  return gnss + kBench2DriveGnssBackM * Eigen::Vector2d(std::cos(yaw_rad), std::sin(yaw_rad));
}

Polygon2 box_footprint(const Eigen::Vector2d& c, double yaw_rad, const Eigen::Vector2d& h) {
  const Eigen::Vector2d f(std::cos(yaw_rad), std::sin(yaw_rad));
  const Eigen::Vector2d l(-f.y(), f.x());
  // Counter-clockwise: front-right, front-left, rear-left, rear-right.
  return Polygon2{{c + h.x() * f - h.y() * l, c + h.x() * f + h.y() * l, c - h.x() * f + h.y() * l,
                   c - h.x() * f - h.y() * l}};
}

std::optional<std::string> road_option_to_command(int o) {
  switch (o) {
    case 1: return "left";
    case 2: return "right";
    case 3: return "straight";
    case 4: return "follow";
    case 5: return "change_left";
    case 6: return "change_right";
    default: return std::nullopt;
  }
}

// ---------------------------------------------------------------------------------------------------------
// Python JSON

namespace detail {
namespace {

constexpr std::string_view kNanSentinel = "\"\\u0000NaN\"";
constexpr std::string_view kInfSentinel = "\"\\u0000Infinity\"";
constexpr std::string_view kNegInfSentinel = "\"\\u0000-Infinity\"";

bool is_word_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '.' ||
         c == '+' || c == '-';
}

struct Replacement {
  std::size_t sanitized_begin;  // offset of the sentinel in the sanitized text
  std::size_t sanitized_end;
  std::size_t original_begin;   // offset of the token in the original text
  std::size_t original_end;
};

std::size_t to_original(const std::vector<Replacement>& reps, std::size_t p) {
  std::size_t shift_from_s = 0, shift_from_o = 0;
  for (const auto& r : reps) {
    if (p < r.sanitized_begin) break;
    if (p < r.sanitized_end) return r.original_begin;  // inside a sentinel: point at the token
    shift_from_s = r.sanitized_end;
    shift_from_o = r.original_end;
  }
  return shift_from_o + (p - shift_from_s);
}

}  // namespace

void line_column(std::string_view text, std::size_t offset, int& line, int& column) {
  line = 1;
  column = 1;
  offset = std::min(offset, text.size());
  for (std::size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
}

Result<nlohmann::json> parse_python_json(std::string_view text, const std::string& file) {
  std::string out;
  out.reserve(text.size() + 64);
  std::vector<Replacement> reps;
  auto fail_at = [&](std::size_t offset, const std::string& msg) {
    Diagnostic d;
    d.file = file;
    line_column(text, offset, d.line, d.column);
    d.message = msg;
    return Result<nlohmann::json>::failure(std::move(d));
  };
  const std::size_t n = text.size();
  std::size_t i = 0;
  while (i < n) {
    const char c = text[i];
    if (c == '"') {
      // Copy the string literal verbatim (escapes included); nlohmann validates it.
      const std::size_t start = i;
      if (text.compare(i + 1, 6, "\\u0000") == 0)
        return fail_at(i, "string starting with \\u0000 is not supported in Bench2Drive files");
      ++i;
      while (i < n && text[i] != '"') {
        if (text[i] == '\\' && i + 1 < n) ++i;
        ++i;
      }
      if (i < n) ++i;
      out.append(text.substr(start, i - start));
      continue;
    }
    std::string_view token, sentinel;
    if (c == 'N' && text.compare(i, 3, "NaN") == 0) {
      token = text.substr(i, 3);
      sentinel = kNanSentinel;
    } else if (c == 'I' && text.compare(i, 8, "Infinity") == 0) {
      token = text.substr(i, 8);
      sentinel = kInfSentinel;
    } else if (c == '-' && text.compare(i, 9, "-Infinity") == 0) {
      token = text.substr(i, 9);
      sentinel = kNegInfSentinel;
    }
    if (!token.empty()) {
      const bool delimited_before = i == 0 || !is_word_char(text[i - 1]);
      const bool delimited_after = i + token.size() >= n || !is_word_char(text[i + token.size()]);
      if (delimited_before && delimited_after) {
        reps.push_back({out.size(), out.size() + sentinel.size(), i, i + token.size()});
        out.append(sentinel);
        i += token.size();
        continue;
      }
    }
    out.push_back(c);
    ++i;
  }
  try {
    return nlohmann::json::parse(out);
  } catch (const nlohmann::json::parse_error& e) {
    // e.byte is the 1-based index of the last character read.
    const std::size_t sanitized = e.byte > 0 ? e.byte - 1 : 0;
    std::string msg = e.what();
    const auto pe = msg.find("parse error");
    if (pe != std::string::npos) {
      const auto colon = msg.find(": ", pe);
      if (colon != std::string::npos) msg = msg.substr(colon + 2);
    }
    // Keep the sentinel spelling out of the message.
    for (auto [s, t] : {std::pair{std::string("\"\\u0000NaN\""), std::string("NaN")},
                        std::pair{std::string("\"\\u0000Infinity\""), std::string("Infinity")},
                        std::pair{std::string("\"\\u0000-Infinity\""), std::string("-Infinity")}}) {
      for (auto p = msg.find(s); p != std::string::npos; p = msg.find(s)) msg.replace(p, s.size(), t);
    }
    return fail_at(to_original(reps, sanitized), "invalid JSON: " + msg);
  } catch (const nlohmann::json::out_of_range& e) {
    // A number beyond double (fuzz_bench2drive_frame finding: "11e9309993" escaped as an exception). The
    // message names the token; its first occurrence in the text is the location.
    const std::string msg = e.what();
    const auto q = msg.find('\'');
    const auto q2 = q == std::string::npos ? q : msg.find('\'', q + 1);
    const std::string token = q2 == std::string::npos ? std::string() : msg.substr(q + 1, q2 - q - 1);
    const std::size_t at = token.empty() ? std::string_view::npos : text.find(token);
    return fail_at(at == std::string_view::npos ? 0 : at,
                   "invalid JSON: number out of range" + (token.empty() ? std::string() : " '" + token + "'"));
  }
}

std::optional<double> sentinel_value(const nlohmann::json& j) {
  if (!j.is_string()) return std::nullopt;
  const auto& s = j.get_ref<const std::string&>();
  if (s.empty() || s[0] != '\0') return std::nullopt;
  if (s == std::string_view("\0NaN", 4)) return std::numeric_limits<double>::quiet_NaN();
  if (s == std::string_view("\0Infinity", 9)) return std::numeric_limits<double>::infinity();
  if (s == std::string_view("\0-Infinity", 10)) return -std::numeric_limits<double>::infinity();
  return std::nullopt;
}

// ---------------------------------------------------------------------------------------------------------
// gzip

Result<std::string> gunzip(std::string_view data, const std::string& file) {
  auto fail = [&](const std::string& msg) {
    Diagnostic d;
    d.file = file;
    d.message = msg;
    return Result<std::string>::failure(std::move(d));
  };
  std::string out;
  z_stream zs;
  std::memset(&zs, 0, sizeof(zs));
  if (inflateInit2(&zs, 16 + MAX_WBITS) != Z_OK) return fail("cannot initialise zlib");
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  zs.avail_in = static_cast<uInt>(data.size());
  char buf[65536];
  int rc = Z_OK;
  for (;;) {
    zs.next_out = reinterpret_cast<Bytef*>(buf);
    zs.avail_out = sizeof(buf);
    rc = inflate(&zs, Z_NO_FLUSH);
    out.append(buf, sizeof(buf) - zs.avail_out);
    if (rc == Z_STREAM_END) {
      // Concatenated gzip members are legal; continue with the next one if bytes remain.
      if (zs.avail_in == 0) break;
      if (inflateReset(&zs) != Z_OK) break;
      continue;
    }
    if (rc == Z_OK) continue;
    if (rc == Z_BUF_ERROR && zs.avail_in == 0) {
      inflateEnd(&zs);
      return fail("truncated gzip data: stream ends after " + std::to_string(data.size()) +
                  " compressed bytes without its end marker");
    }
    const std::string why = zs.msg ? zs.msg : "error " + std::to_string(rc);
    inflateEnd(&zs);
    return fail("corrupt gzip data: " + why);
  }
  inflateEnd(&zs);
  return out;
}

}  // namespace detail

Result<std::string> read_maybe_gzip_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Result<std::string>::failure(Diagnostic{Severity::kError, path, 0, 0, "", "cannot open file"});
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const bool gz_magic = data.size() >= 2 && static_cast<unsigned char>(data[0]) == 0x1f &&
                        static_cast<unsigned char>(data[1]) == 0x8b;
  const bool gz_name = path.size() >= 3 && path.compare(path.size() - 3, 3, ".gz") == 0;
  if (gz_magic) return detail::gunzip(data, path);
  if (gz_name) {
    return Result<std::string>::failure(Diagnostic{Severity::kError, path, 0, 0, "",
                                                   data.empty() ? "empty file (expected gzip data)"
                                                                : "not gzip data (missing the 1f 8b magic bytes)"});
  }
  return data;
}

// ---------------------------------------------------------------------------------------------------------
// Schema

namespace {

using nlohmann::json;

const char* type_name(const json& j) {
  if (detail::sentinel_value(j)) return "NaN/Infinity";
  return j.type_name();
}

/// Collects errors and warnings of one frame with the file name and JSON pointers.
class Checker {
 public:
  explicit Checker(std::string file) : file_(std::move(file)) {}
  void error(const std::string& ptr, const std::string& msg) {
    errors_.push_back(Diagnostic{Severity::kError, file_, 0, 0, ptr, msg});
  }
  void warn(const std::string& ptr, const std::string& msg) {
    warnings_.push_back(Diagnostic{Severity::kWarning, file_, 0, 0, ptr, msg});
  }
  bool ok() const { return errors_.empty(); }
  std::vector<Diagnostic>& errors() { return errors_; }
  std::vector<Diagnostic>& warnings() { return warnings_; }

  const json* member(const json& obj, const std::string& ptr, const char* key, bool required) {
    auto it = obj.find(key);
    if (it == obj.end()) {
      if (required) error(ptr + "/" + key, "missing required key");
      return nullptr;
    }
    return &*it;
  }

  enum class Num { kFinite, kOptional };
  /// kFinite: must be a finite number. kOptional: null/NaN -> missing (NaN/inf with a warning).
  std::optional<double> number(const json& j, const std::string& ptr, Num mode) {
    if (j.is_number()) return j.get<double>();
    if (auto s = detail::sentinel_value(j)) {
      if (mode == Num::kFinite) {
        error(ptr, std::string("expected a finite number, got ") + (std::isnan(*s) ? "NaN" : "Infinity"));
      } else {
        warn(ptr, std::string(std::isnan(*s) ? "NaN" : "Infinity") + " treated as missing");
      }
      return std::nullopt;
    }
    if (j.is_null() && mode == Num::kOptional) return std::nullopt;
    error(ptr, std::string("expected number, got ") + type_name(j));
    return std::nullopt;
  }
  std::optional<double> number(const json& obj, const std::string& ptr, const char* key, Num mode,
                               bool required = true) {
    const json* m = member(obj, ptr, key, required);
    if (!m) return std::nullopt;
    return number(*m, ptr + "/" + key, mode);
  }
  std::optional<Eigen::Vector3d> vec3(const json& obj, const std::string& ptr, const char* key,
                                      bool required = true) {
    const json* m = member(obj, ptr, key, required);
    if (!m) return std::nullopt;
    const std::string p = ptr + "/" + key;
    if (!m->is_array() || m->size() != 3) {
      error(p, std::string("expected an array of 3 numbers, got ") +
                   (m->is_array() ? "an array of " + std::to_string(m->size()) : std::string(type_name(*m))));
      return std::nullopt;
    }
    Eigen::Vector3d v;
    bool good = true;
    for (int k = 0; k < 3; ++k) {
      auto x = number((*m)[static_cast<std::size_t>(k)], p + "/" + std::to_string(k), Num::kFinite);
      if (!x) good = false; else v[k] = *x;
    }
    return good ? std::optional(v) : std::nullopt;
  }
  std::optional<Eigen::Matrix4d> mat4(const json& obj, const std::string& ptr, const char* key) {
    const json* m = member(obj, ptr, key, true);
    if (!m) return std::nullopt;
    const std::string p = ptr + "/" + key;
    if (!m->is_array() || m->size() != 4) {
      error(p, std::string("expected a 4x4 array of numbers, got ") + type_name(*m));
      return std::nullopt;
    }
    Eigen::Matrix4d out;
    for (std::size_t r = 0; r < 4; ++r) {
      const json& row = (*m)[r];
      const std::string pr = p + "/" + std::to_string(r);
      if (!row.is_array() || row.size() != 4) {
        error(pr, std::string("expected an array of 4 numbers, got ") + type_name(row));
        return std::nullopt;
      }
      for (std::size_t c = 0; c < 4; ++c) {
        auto x = number(row[c], pr + "/" + std::to_string(c), Num::kFinite);
        if (!x) return std::nullopt;
        out(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = *x;
      }
    }
    return out;
  }
  std::optional<std::string> string(const json& obj, const std::string& ptr, const char* key, bool required) {
    const json* m = member(obj, ptr, key, required);
    if (!m) return std::nullopt;
    if (!m->is_string() || detail::sentinel_value(*m)) {
      error(ptr + "/" + key, std::string("expected string, got ") + type_name(*m));
      return std::nullopt;
    }
    return m->get<std::string>();
  }
  std::optional<int> integer(const json& obj, const std::string& ptr, const char* key, bool required) {
    const json* m = member(obj, ptr, key, required);
    if (!m) return std::nullopt;
    if (!m->is_number_integer()) {
      error(ptr + "/" + key, std::string("expected integer, got ") + type_name(*m));
      return std::nullopt;
    }
    const auto v = detail::integer_in(*m, INT_MIN, INT_MAX);
    if (!v) {
      error(ptr + "/" + key, "integer out of range: " + m->dump());
      return std::nullopt;
    }
    return static_cast<int>(*v);
  }
  std::optional<bool> boolean(const json& obj, const std::string& ptr, const char* key, bool required) {
    const json* m = member(obj, ptr, key, required);
    if (!m) return std::nullopt;
    if (!m->is_boolean()) {
      error(ptr + "/" + key, std::string("expected boolean, got ") + type_name(*m));
      return std::nullopt;
    }
    return m->get<bool>();
  }

 private:
  std::string file_;
  std::vector<Diagnostic> errors_, warnings_;
};

using Num = Checker::Num;

void parse_box_geometry(Checker& ck, const json& b, const std::string& p, Bench2DriveObject& o, bool need_bbx) {
  auto loc = ck.vec3(b, p, "location");
  auto rot = ck.vec3(b, p, "rotation");
  auto ext = ck.vec3(b, p, "extent");
  auto center = ck.vec3(b, p, "center");
  std::optional<Eigen::Vector3d> bbx;
  if (need_bbx) bbx = ck.vec3(b, p, "bbx_loc");
  if (loc) o.location = carla_to_scene_point(*loc);
  if (rot) {
    o.rotation = carla_to_scene_rotation(*rot);
    o.yaw_rad = o.rotation.yaw_rad;
  }
  if (ext) {
    o.half_extent_m = ext->cwiseAbs();
    if ((*ext)[0] < 0 || (*ext)[1] < 0) ck.error(p + "/extent", "half extents must be >= 0");
  }
  if (center) o.center = carla_to_scene_point(*center);
  if (bbx) o.bbx_loc_m = carla_to_scene_point(*bbx);  // actor frame: y right -> y left
}

std::optional<Bench2DriveTrigger> parse_trigger(Checker& ck, const json& b, const std::string& p) {
  auto loc = ck.vec3(b, p, "trigger_volume_location");
  auto rot = ck.vec3(b, p, "trigger_volume_rotation");
  auto ext = ck.vec3(b, p, "trigger_volume_extent");
  if (!loc || !rot || !ext) return std::nullopt;
  Bench2DriveTrigger t;
  t.center = carla_to_scene_point(*loc).head<2>();
  t.yaw_rad = carla_to_scene_rotation(*rot).yaw_rad;
  t.half_extent_m = ext->head<2>().cwiseAbs();
  t.polygon = box_footprint(t.center, t.yaw_rad, t.half_extent_m);
  return t;
}

void parse_object(Checker& ck, const json& b, const std::string& p, std::size_t index, Bench2DriveObject& o) {
  if (!b.is_object()) {
    ck.error(p, std::string("expected object, got ") + type_name(b));
    return;
  }
  o.pointer = p;
  auto cls = ck.string(b, p, "class", true);
  auto id = ck.string(b, p, "id", true);
  if (id) o.id = *id;
  if (!cls) return;
  if (index == 0 && *cls != "ego_vehicle") {
    ck.error(p + "/class", "expected \"ego_vehicle\" (element 0 is the ego), got \"" + *cls + "\"");
    return;
  }
  if (index != 0 && *cls == "ego_vehicle") {
    ck.error(p + "/class", "\"ego_vehicle\" must only be element 0");
    return;
  }
  if (auto t = ck.string(b, p, "type_id", *cls == "traffic_sign")) o.type_id = *t;
  if (auto it = b.find("base_type"); it != b.end() && it->is_string()) o.base_type = it->get<std::string>();
  if (*cls == "ego_vehicle" || *cls == "vehicle" || *cls == "walker") {
    if (*cls == "ego_vehicle") {
      o.kind = Bench2DriveKind::kEgo;
    } else if (*cls == "walker") {
      o.kind = Bench2DriveKind::kWalker;
    } else {
      auto state = ck.string(b, p, "state", true);
      if (state && *state == "dynamic") {
        o.kind = Bench2DriveKind::kVehicle;
      } else if (state && *state == "static") {
        o.kind = Bench2DriveKind::kStaticVehicle;
      } else if (state) {
        ck.error(p + "/state", "unknown vehicle state \"" + *state + "\" (expected \"dynamic\" or \"static\")");
      }
    }
    parse_box_geometry(ck, b, p, o, o.kind == Bench2DriveKind::kEgo);
    if (o.kind == Bench2DriveKind::kStaticVehicle) {
      if (auto w2v = ck.mat4(b, p, "world2vehicle")) o.yaw_rad = scene_yaw_from_world2actor(*w2v);
    }
    // Walker speed is always written as 0 (quirk Q4) and static-vehicle speed is not trusted (Q5).
    const bool speed_meaningful = o.kind == Bench2DriveKind::kEgo || o.kind == Bench2DriveKind::kVehicle;
    if (const json* s = ck.member(b, p, "speed", false); s && speed_meaningful)
      o.speed_mps = ck.number(*s, p + "/speed", Num::kOptional);
    if (o.kind != Bench2DriveKind::kWalker) {
      if (const json* br = ck.member(b, p, "brake", false)) o.brake = ck.number(*br, p + "/brake", Num::kOptional);
    }
    return;
  }
  if (*cls == "traffic_light") {
    o.kind = Bench2DriveKind::kTrafficLight;
    if (auto loc = ck.vec3(b, p, "location")) o.location = o.center = carla_to_scene_point(*loc);
    if (auto rot = ck.vec3(b, p, "rotation", false)) {
      o.rotation = carla_to_scene_rotation(*rot);
      o.yaw_rad = o.rotation.yaw_rad;
    }
    if (auto st = ck.integer(b, p, "state", true)) {
      switch (*st) {
        case 0: o.light_state = scene::SignalState::kRed; break;
        case 1: o.light_state = scene::SignalState::kYellow; break;
        case 2: o.light_state = scene::SignalState::kGreen; break;
        case 3: o.light_state = scene::SignalState::kOff; break;
        case 4: o.light_state = scene::SignalState::kUnknown; break;
        default: ck.error(p + "/state", "unknown traffic light state " + std::to_string(*st) + " (expected 0..4)");
      }
    }
    if (auto a = ck.boolean(b, p, "affects_ego", false)) o.affects_ego = *a;
    o.trigger = parse_trigger(ck, b, p);
    return;
  }
  if (*cls == "traffic_sign") {
    if (auto a = ck.boolean(b, p, "affects_ego", false)) o.affects_ego = *a;
    const bool has_trigger = b.contains("trigger_volume_location");
    if (has_trigger) {
      o.kind = Bench2DriveKind::kTrafficSign;
      // Stop signs painted on the ground have no plausible level box (quirk Q7): only the position counts.
      if (auto loc = ck.vec3(b, p, "location")) o.location = o.center = carla_to_scene_point(*loc);
      o.trigger = parse_trigger(ck, b, p);
    } else {
      o.kind = Bench2DriveKind::kProp;
      parse_box_geometry(ck, b, p, o, false);
    }
    return;
  }
  ck.error(p + "/class", "unknown class \"" + *cls +
                             "\" (expected ego_vehicle, vehicle, walker, traffic_light or traffic_sign)");
}

std::optional<Bench2DriveRouteNode> route_node(Checker& ck, const json& j, const char* x, const char* y,
                                               const char* cmd) {
  auto xv = ck.number(j, "", x, Num::kFinite);
  auto yv = ck.number(j, "", y, Num::kFinite);
  auto c = ck.integer(j, "", cmd, true);
  if (!xv || !yv || !c) return std::nullopt;
  return Bench2DriveRouteNode{Eigen::Vector2d(*xv, -*yv), *c};
}

}  // namespace

Result<Bench2DriveFrame> parse_bench2drive_frame(std::string_view text, const std::string& file, int index) {
  auto parsed = detail::parse_python_json(text, file);
  if (!parsed) return parsed.diagnostics();
  const json& j = parsed.value();
  Checker ck(file);
  if (!j.is_object()) {
    // The root has the empty pointer: locate the value by its first character instead (fuzz finding).
    Diagnostic d{Severity::kError, file, 0, 0, "", std::string("expected a JSON object at the top level, got ") + type_name(j)};
    const auto first = text.find_first_not_of(" \t\r\n");
    detail::line_column(text, first == std::string_view::npos ? 0 : first, d.line, d.column);
    return Result<Bench2DriveFrame>::failure(std::move(d));
  }
  Bench2DriveFrame f;
  f.index = index;
  f.t_us = static_cast<std::int64_t>(index) * kBench2DriveFrameUs;
  auto gx = ck.number(j, "", "x", Num::kFinite);
  auto gy = ck.number(j, "", "y", Num::kFinite);
  if (gx && gy) f.gnss_xy = Eigen::Vector2d(*gx, -*gy);
  if (const json* t = ck.member(j, "", "theta", false)) f.theta_rad = ck.number(*t, "/theta", Num::kOptional);
  if (const json* s = ck.member(j, "", "speed", false)) f.speed_mps = ck.number(*s, "/speed", Num::kOptional);
  if (auto n = route_node(ck, j, "x_command_near", "y_command_near", "command_near")) f.command_near = *n;
  if (auto n = route_node(ck, j, "x_command_far", "y_command_far", "command_far")) f.command_far = *n;
  if (auto a = ck.vec3(j, "", "acceleration", false)) f.acceleration_mps2 = Eigen::Vector3d(a->x(), -a->y(), a->z());
  if (auto w = ck.vec3(j, "", "angular_velocity", false))
    f.angular_velocity_radps = Eigen::Vector3d(-w->x(), w->y(), -w->z());
  const json* boxes = ck.member(j, "", "bounding_boxes", true);
  if (boxes && !boxes->is_array()) {
    ck.error("/bounding_boxes", std::string("expected array, got ") + type_name(*boxes));
  } else if (boxes && boxes->empty()) {
    ck.error("/bounding_boxes", "empty array (element 0 must be the ego)");
  } else if (boxes) {
    f.objects.resize(boxes->size());
    for (std::size_t k = 0; k < boxes->size(); ++k)
      parse_object(ck, (*boxes)[k], "/bounding_boxes/" + std::to_string(k), k, f.objects[k]);
    // Ids must be unique within a frame: they key the tracks across frames.
    std::vector<std::pair<std::string, std::size_t>> ids;
    for (std::size_t k = 0; k < f.objects.size(); ++k) ids.emplace_back(f.objects[k].id, k);
    std::sort(ids.begin(), ids.end());
    for (std::size_t k = 1; k < ids.size(); ++k)
      if (ids[k].first == ids[k - 1].first && !ids[k].first.empty())
        ck.error("/bounding_boxes/" + std::to_string(ids[k].second) + "/id",
                 "duplicate id \"" + ids[k].first + "\" (also at /bounding_boxes/" +
                     std::to_string(ids[k - 1].second) + ")");
  }
  if (!ck.ok()) {
    // Report at most kMaxFrameErrors per frame, then one note with the remainder.
    constexpr std::size_t kMaxFrameErrors = 20;
    auto& errs = ck.errors();
    if (errs.size() > kMaxFrameErrors) {
      const std::size_t more = errs.size() - kMaxFrameErrors;
      errs.resize(kMaxFrameErrors);
      errs.push_back(Diagnostic{Severity::kNote, file, 0, 0, "", std::to_string(more) + " more errors in this frame"});
    }
    return errs;
  }
  Result<Bench2DriveFrame> out(std::move(f));
  for (auto& w : ck.warnings()) out.add_warning(std::move(w));
  return out;
}

Result<Bench2DriveFrame> read_bench2drive_frame_file(const std::string& path, int index) {
  auto text = read_maybe_gzip_file(path);
  if (!text) return text.diagnostics();
  return parse_bench2drive_frame(text.value(), path, index);
}

}  // namespace cf::io
