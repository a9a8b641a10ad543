// Thresholds <-> JSON. The field table below is the single list the loader and the canonical writer use;
// schemas/thresholds.schema.json documents the same fields (a unit test keeps the two in step).

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <utility>

#include "cf/rules/serialize.hpp"
#include "field_table.hpp"

namespace cf::rules {
namespace detail {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = std::numbers::pi;

template <auto Group, auto Member>
double* dbl(Thresholds& t) { return &((t.*Group).*Member); }
template <auto Group, auto Member>
std::int64_t* i64(Thresholds& t) { return &((t.*Group).*Member); }
}  // namespace

const std::vector<FieldSpec>& field_table() {
  static const std::vector<FieldSpec> table = {
      {"rollout", "horizon_us", nullptr, &i64<&Thresholds::rollout, &RolloutConfig::horizon_us>, 1, false, kInf},
      {"rollout", "sample_us", nullptr, &i64<&Thresholds::rollout, &RolloutConfig::sample_us>, 1, false, kInf},
      {"rollout", "substep_us", nullptr, &i64<&Thresholds::rollout, &RolloutConfig::substep_us>, 1, false, kInf},
      {"clearance", "min_clearance_m", &dbl<&Thresholds::clearance, &ClearanceConfig::min_clearance_m>, nullptr, 0,
       true, kInf},
      {"clearance", "stationary_speed_mps", &dbl<&Thresholds::clearance, &ClearanceConfig::stationary_speed_mps>,
       nullptr, 0, false, kInf},
      {"ttc", "min_ttc_s", &dbl<&Thresholds::ttc, &TtcConfig::min_ttc_s>, nullptr, 0, false, kInf},
      {"ttc", "step_s", &dbl<&Thresholds::ttc, &TtcConfig::step_s>, nullptr, 0, true, kInf},
      {"ttc", "projection_horizon_s", &dbl<&Thresholds::ttc, &TtcConfig::projection_horizon_s>, nullptr, 0, true,
       kInf},
      {"ttc", "stationary_speed_mps", &dbl<&Thresholds::ttc, &TtcConfig::stationary_speed_mps>, nullptr, 0, false,
       kInf},
      {"ttc", "logged_agents", nullptr, &i64<&Thresholds::ttc, &TtcConfig::logged_agents>, 0, false, 1},
      {"drivable_area", "margin_m", &dbl<&Thresholds::drivable_area, &DrivableAreaConfig::margin_m>, nullptr, 0,
       false, kInf},
      {"solid_boundary", "min_distance_m", &dbl<&Thresholds::solid_boundary, &SolidBoundaryConfig::min_distance_m>,
       nullptr, 0, false, kInf},
      {"wrong_way", "max_distance_m", &dbl<&Thresholds::wrong_way, &WrongWayConfig::max_distance_m>, nullptr, 0,
       false, kInf},
      {"wrong_way", "min_heading_diff_rad", &dbl<&Thresholds::wrong_way, &WrongWayConfig::min_heading_diff_rad>,
       nullptr, 0, true, kPi},
      {"stop_line", "min_stop_distance_m", &dbl<&Thresholds::stop_line, &StopLineConfig::min_stop_distance_m>,
       nullptr, 0, false, kInf},
      {"stop_line", "stopped_speed_mps", &dbl<&Thresholds::stop_line, &StopLineConfig::stopped_speed_mps>, nullptr,
       0, false, kInf},
      {"stop_line", "yellow_comfortable_decel_mps2",
       &dbl<&Thresholds::stop_line, &StopLineConfig::yellow_comfortable_decel_mps2>, nullptr, 0, true, kInf},
      {"stop_line", "stopping_decel_mps2", &dbl<&Thresholds::stop_line, &StopLineConfig::stopping_decel_mps2>,
       nullptr, 0, true, kInf},
      {"blocked_lane", "range_m", &dbl<&Thresholds::blocked_lane, &BlockedLaneConfig::range_m>, nullptr, 0, false,
       kInf},
      {"blocked_lane", "min_lateral_clearance_m",
       &dbl<&Thresholds::blocked_lane, &BlockedLaneConfig::min_lateral_clearance_m>, nullptr, 0, false, kInf},
      {"blocked_lane", "stopped_speed_mps", &dbl<&Thresholds::blocked_lane, &BlockedLaneConfig::stopped_speed_mps>,
       nullptr, 0, false, kInf},
      {"pedestrian_conflict", "max_speed_mps",
       &dbl<&Thresholds::pedestrian_conflict, &PedestrianConflictConfig::max_speed_mps>, nullptr, 0, false, kInf},
      {"pedestrian_conflict", "moving_speed_mps",
       &dbl<&Thresholds::pedestrian_conflict, &PedestrianConflictConfig::moving_speed_mps>, nullptr, 0, false, kInf},
      {"pedestrian_conflict", "crossing_min_angle_rad",
       &dbl<&Thresholds::pedestrian_conflict, &PedestrianConflictConfig::crossing_min_angle_rad>, nullptr, 0, false,
       kPi / 2},
      {"pedestrian_conflict", "crosswalk_buffer_m",
       &dbl<&Thresholds::pedestrian_conflict, &PedestrianConflictConfig::crosswalk_buffer_m>, nullptr, 0, false, kInf},
      {"pedestrian_conflict", "time_buffer_s",
       &dbl<&Thresholds::pedestrian_conflict, &PedestrianConflictConfig::time_buffer_s>, nullptr, 0, false, kInf},
      {"route", "max_heading_deviation_rad", &dbl<&Thresholds::route, &RouteConfig::max_heading_deviation_rad>,
       nullptr, 0, false, kPi},
      {"route", "direction_half_window_m", &dbl<&Thresholds::route, &RouteConfig::direction_half_window_m>, nullptr,
       0, true, kInf},
      {"route", "max_route_distance_m", &dbl<&Thresholds::route, &RouteConfig::max_route_distance_m>, nullptr, 0,
       false, kInf},
      {"reactive", "enabled", nullptr, &i64<&Thresholds::reactive, &ReactiveConfig::enabled>, 0, false, 1},
      {"reactive", "max_follower_decel_mps2", &dbl<&Thresholds::reactive, &ReactiveConfig::max_follower_decel_mps2>,
       nullptr, 0, false, kInf},
      {"reactive", "idm_min_gap_m", &dbl<&Thresholds::reactive, &ReactiveConfig::idm_min_gap_m>, nullptr, 0, true, kInf},
      {"reactive", "idm_headway_s", &dbl<&Thresholds::reactive, &ReactiveConfig::idm_headway_s>, nullptr, 0, false, kInf},
      {"reactive", "idm_accel_mps2", &dbl<&Thresholds::reactive, &ReactiveConfig::idm_accel_mps2>, nullptr, 0, true,
       kInf},
      {"reactive", "idm_decel_mps2", &dbl<&Thresholds::reactive, &ReactiveConfig::idm_decel_mps2>, nullptr, 0, true,
       kInf},
      {"reactive", "idm_exponent", &dbl<&Thresholds::reactive, &ReactiveConfig::idm_exponent>, nullptr, 0, true, kInf},
      {"reactive", "follower_max_heading_diff_rad",
       &dbl<&Thresholds::reactive, &ReactiveConfig::follower_max_heading_diff_rad>, nullptr, 0, false, kPi},
      {"reactive", "stopped_speed_mps", &dbl<&Thresholds::reactive, &ReactiveConfig::stopped_speed_mps>, nullptr, 0,
       false, kInf},
      {"kinematics", "max_accel_mps2", &dbl<&Thresholds::kinematics, &KinematicsConfig::max_accel_mps2>, nullptr, 0, true, kInf},
      {"kinematics", "max_decel_mps2", &dbl<&Thresholds::kinematics, &KinematicsConfig::max_decel_mps2>, nullptr, 0, true, kInf},
      {"kinematics", "max_lateral_accel_mps2", &dbl<&Thresholds::kinematics, &KinematicsConfig::max_lateral_accel_mps2>, nullptr, 0, true, kInf},
      {"kinematics", "wheelbase_m", &dbl<&Thresholds::kinematics, &KinematicsConfig::wheelbase_m>, nullptr, 0, true, kInf},
      {"kinematics", "max_steer_rad", &dbl<&Thresholds::kinematics, &KinematicsConfig::max_steer_rad>, nullptr, 0, true, kPi / 2},
      {"kinematics", "max_sideslip_rad", &dbl<&Thresholds::kinematics, &KinematicsConfig::max_sideslip_rad>, nullptr, 0, true, kPi / 2},
      {"kinematics", "max_speed_mismatch_mps", &dbl<&Thresholds::kinematics, &KinematicsConfig::max_speed_mismatch_mps>, nullptr, 0, true, kInf},
      {"kinematics", "max_reverse_m", &dbl<&Thresholds::kinematics, &KinematicsConfig::max_reverse_m>, nullptr, 0, true, kInf},
      {"kinematics", "min_step_m", &dbl<&Thresholds::kinematics, &KinematicsConfig::min_step_m>, nullptr, 0, true, kInf},
      {"comfort", "max_lon_accel_mps2", &dbl<&Thresholds::comfort, &ComfortConfig::max_lon_accel_mps2>, nullptr, 0, true, kInf},
      {"comfort", "max_lon_decel_mps2", &dbl<&Thresholds::comfort, &ComfortConfig::max_lon_decel_mps2>, nullptr, 0, true, kInf},
      {"comfort", "max_lat_accel_mps2", &dbl<&Thresholds::comfort, &ComfortConfig::max_lat_accel_mps2>, nullptr, 0, true, kInf},
      {"comfort", "max_jerk_mps3", &dbl<&Thresholds::comfort, &ComfortConfig::max_jerk_mps3>, nullptr, 0, true, kInf},
      {"comfort", "max_lon_jerk_mps3", &dbl<&Thresholds::comfort, &ComfortConfig::max_lon_jerk_mps3>, nullptr, 0, true, kInf},
      {"comfort", "max_yaw_rate_radps", &dbl<&Thresholds::comfort, &ComfortConfig::max_yaw_rate_radps>, nullptr, 0, true, kInf},
      {"comfort", "max_yaw_accel_radps2", &dbl<&Thresholds::comfort, &ComfortConfig::max_yaw_accel_radps2>, nullptr, 0, true, kInf},
      {"comfort", "blocking", nullptr, &i64<&Thresholds::comfort, &ComfortConfig::blocking>, 0, false, 1},
      {"tracking", "enabled", nullptr, &i64<&Thresholds::tracking, &TrackingConfig::enabled>, 0, false, 1},
      {"tracking", "blocking", nullptr, &i64<&Thresholds::tracking, &TrackingConfig::blocking>, 0, false, 1},
      {"tracking", "max_lateral_error_m", &dbl<&Thresholds::tracking, &TrackingConfig::max_lateral_error_m>, nullptr, 0, true, kInf},
      {"tracking", "max_longitudinal_error_m", &dbl<&Thresholds::tracking, &TrackingConfig::max_longitudinal_error_m>, nullptr, 0, true, kInf},
      {"tracking", "step_us", nullptr, &i64<&Thresholds::tracking, &TrackingConfig::step_us>, 1, false, 100'000},
      {"tracking", "max_steer_rate_radps", &dbl<&Thresholds::tracking, &TrackingConfig::max_steer_rate_radps>, nullptr, 0, true, kInf},
      {"tracking", "max_jerk_mps3", &dbl<&Thresholds::tracking, &TrackingConfig::max_jerk_mps3>, nullptr, 0, true, kInf},
      {"tracking", "wheelbase_m", &dbl<&Thresholds::tracking, &TrackingConfig::wheelbase_m>, nullptr, 0, true, kInf},
      {"tracking", "max_steer_rad", &dbl<&Thresholds::tracking, &TrackingConfig::max_steer_rad>, nullptr, 0, true, kPi / 2},
      {"tracking", "max_accel_mps2", &dbl<&Thresholds::tracking, &TrackingConfig::max_accel_mps2>, nullptr, 0, true, kInf},
      {"tracking", "max_decel_mps2", &dbl<&Thresholds::tracking, &TrackingConfig::max_decel_mps2>, nullptr, 0, true, kInf},
  };
  return table;
}

}  // namespace detail

namespace {

using nlohmann::json;

cf::Diagnostic make_diag(const std::string& file, const std::string& field, const std::string& message) {
  cf::Diagnostic d;
  d.file = file;
  d.field = field;
  d.message = message;
  return d;
}

std::string type_name(const json& j) {
  if (j.is_number_integer() || j.is_number_unsigned()) return "integer";
  if (j.is_number_float()) return "number";
  return j.type_name();
}

}  // namespace

namespace {

/// Line and column (1-based) of the first number outside strings that overflows a double; (1, 1) if none.
std::pair<int, int> first_overflowing_number(const std::string& text) {
  int line = 1, col = 1;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') ++i, ++col;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '-' || (c >= '0' && c <= '9')) {
      std::size_t j = i;
      while (j < text.size() && std::strchr("+-.eE0123456789", text[j]) != nullptr) ++j;
      if (!std::isfinite(std::strtod(text.substr(i, j - i).c_str(), nullptr))) return {line, col};
      col += static_cast<int>(j - i);
      i = j - 1;
      continue;
    }
    if (c == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return {1, 1};
}

}  // namespace

cf::Result<Thresholds> load_thresholds_json(const std::string& text, const std::string& name) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::parse_error& e) {
    cf::Diagnostic d = make_diag(name, "", std::string("invalid JSON: ") + e.what());
    // Convert the byte offset into line:column (1-based).
    const std::size_t off = e.byte == 0 ? 0 : std::min<std::size_t>(e.byte - 1, text.size());
    int line = 1, col = 1;
    for (std::size_t i = 0; i < off; ++i) {
      if (text[i] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    d.line = line;
    d.column = col;
    return cf::Result<Thresholds>::failure(d);
  } catch (const json::exception& e) {  // out_of_range: a number beyond double (1e999) has no position
    cf::Diagnostic d = make_diag(name, "", std::string("invalid JSON: ") + e.what());
    const auto [line, col] = first_overflowing_number(text);
    d.line = line;
    d.column = col;
    return cf::Result<Thresholds>::failure(d);
  }
  std::vector<cf::Diagnostic> errors;
  Thresholds t;
  if (!root.is_object()) {
    // The root has no pointer to name: give the value's line:column (the first non-blank character).
    cf::Diagnostic d = make_diag(name, "", "expected an object, got " + type_name(root));
    d.line = 1;
    d.column = 1;
    for (const char c : text) {
      if (c == '\n') {
        ++d.line;
        d.column = 1;
      } else if (c == ' ' || c == '\t' || c == '\r') {
        ++d.column;
      } else {
        break;
      }
    }
    errors.push_back(d);
    return errors;
  }
  const auto& table = detail::field_table();
  for (const auto& [group, value] : root.items()) {
    const std::string gptr = "/" + group;
    bool known_group = false;
    for (const auto& f : table) known_group = known_group || group == f.group;
    if (!known_group) {
      errors.push_back(make_diag(name, gptr, "unknown key \"" + group + "\""));
      continue;
    }
    if (!value.is_object()) {
      errors.push_back(make_diag(name, gptr, "expected an object, got " + type_name(value)));
      continue;
    }
    for (const auto& [key, v] : value.items()) {
      const std::string ptr = gptr + "/" + key;
      const detail::FieldSpec* spec = nullptr;
      for (const auto& f : table)
        if (group == f.group && key == f.key) spec = &f;
      if (spec == nullptr) {
        errors.push_back(make_diag(name, ptr, "unknown key \"" + key + "\""));
        continue;
      }
      double x = 0.0;
      if (spec->get_i64 != nullptr) {
        if (!v.is_number_integer() && !v.is_number_unsigned()) {
          errors.push_back(make_diag(name, ptr, "expected integer, got " + type_name(v)));
          continue;
        }
        x = static_cast<double>(v.get<std::int64_t>());
      } else {
        if (!v.is_number()) {
          errors.push_back(make_diag(name, ptr, "expected number, got " + type_name(v)));
          continue;
        }
        x = v.get<double>();
      }
      const bool below = spec->exclusive_min ? !(x > spec->min) : !(x >= spec->min);
      if (below || !(x <= spec->max) || !std::isfinite(x)) {
        std::string range = std::string(spec->exclusive_min ? "> " : ">= ") + format_number(spec->min);
        if (std::isfinite(spec->max)) range += " and <= " + format_number(spec->max);
        errors.push_back(make_diag(name, ptr, "value " + format_number(x) + " out of range (must be " + range + ")"));
        continue;
      }
      if (spec->get_i64 != nullptr)
        *spec->get_i64(t) = v.get<std::int64_t>();
      else
        *spec->get_double(t) = x;
    }
  }
  if (errors.empty()) {
    const auto& r = t.rollout;
    if (r.sample_us % r.substep_us != 0)
      errors.push_back(make_diag(name, "/rollout/substep_us", "substep_us must divide sample_us"));
    if (r.horizon_us % r.sample_us != 0)
      errors.push_back(make_diag(name, "/rollout/sample_us", "sample_us must divide horizon_us"));
    if (r.sample_us % t.tracking.step_us != 0)
      errors.push_back(make_diag(name, "/tracking/step_us", "step_us must divide rollout.sample_us"));
  }
  if (!errors.empty()) return errors;
  return t;
}

cf::Result<Thresholds> load_thresholds_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return cf::Result<Thresholds>::failure(make_diag(path, "", "cannot open file"));
  std::ostringstream ss;
  ss << in.rdbuf();
  return load_thresholds_json(ss.str(), path);
}

std::string format_number(double v) {
  std::string out;
  append_number(out, v);
  return out;
}

void append_number(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out.append("null");
    return;
  }
  if (v == 0.0) {  // also folds -0
    out.push_back('0');
    return;
  }
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, res.ptr);
}

std::string json_string(const std::string& s) {
  std::string out;
  append_json_string(out, s);
  return out;
}

void append_json_string(std::string& out, std::string_view s) {
  out.push_back('"');
  std::size_t plain = 0;  // length of the prefix that needs no escape, appended in one piece
  while (plain < s.size()) {
    const unsigned char c = static_cast<unsigned char>(s[plain]);
    if (c < 0x20 || c == '"' || c == '\\') break;
    ++plain;
  }
  out.append(s.data(), plain);
  for (const char c : s.substr(plain)) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  out.push_back('"');
}

std::string thresholds_json(const Thresholds& t_in) {
  Thresholds t = t_in;  // the accessors take a mutable struct
  std::string out = "{";
  std::string group;
  for (const auto& f : detail::field_table()) {
    if (group != f.group) {
      if (!group.empty()) out += "},";
      group = f.group;
      out += json_string(group) + ":{";
    } else {
      out += ",";
    }
    out += json_string(f.key) + ":";
    out += f.get_i64 != nullptr ? std::to_string(*f.get_i64(t)) : format_number(*f.get_double(t));
  }
  out += "}}";
  return out;
}

std::string thresholds_digest(const Thresholds& t) { return sha256_hex(thresholds_json(t)); }

}  // namespace cf::rules
