#include "native_json.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "cf/io/json_locator.hpp"
#include "json_integer.hpp"
#include "cf/io/native_scene.hpp"

namespace cf::io::detail {

namespace {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string json_quote(std::string_view s) { return Json(std::string(s)).dump(); }

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

int orientation(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const double v = cross(b - a, c - a);
  return (v > 0) - (v < 0);
}

bool on_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
  return std::min(a.x(), b.x()) <= p.x() && p.x() <= std::max(a.x(), b.x()) && std::min(a.y(), b.y()) <= p.y() &&
         p.y() <= std::max(a.y(), b.y());
}

// Closed-segment intersection (touching counts).
bool segments_intersect(const Eigen::Vector2d& p1, const Eigen::Vector2d& p2, const Eigen::Vector2d& q1,
                        const Eigen::Vector2d& q2) {
  const int o1 = orientation(p1, p2, q1), o2 = orientation(p1, p2, q2);
  const int o3 = orientation(q1, q2, p1), o4 = orientation(q1, q2, p2);
  if (o1 != o2 && o3 != o4) return true;
  if (o1 == 0 && on_segment(p1, p2, q1)) return true;
  if (o2 == 0 && on_segment(p1, p2, q2)) return true;
  if (o3 == 0 && on_segment(q1, q2, p1)) return true;
  if (o4 == 0 && on_segment(q1, q2, p2)) return true;
  return false;
}

std::string edge_name(std::size_t i, std::size_t n) {
  return "edge " + std::to_string(i) + "-" + std::to_string((i + 1) % n);
}

// Whether edges i < j of the ring conflict: adjacent edges (sharing a vertex) when they fold back onto each
// other, others when they share a point. The message, or "".
std::string edge_conflict(const std::vector<Eigen::Vector2d>& v, std::size_t i, std::size_t j) {
  const std::size_t n = v.size();
  const Eigen::Vector2d& a1 = v[i];
  const Eigen::Vector2d& a2 = v[(i + 1) % n];
  const Eigen::Vector2d& b1 = v[j];
  const Eigen::Vector2d& b2 = v[(j + 1) % n];
  const bool adjacent_next = j == i + 1;
  const bool adjacent_wrap = i == 0 && j == n - 1;
  if (adjacent_next || adjacent_wrap) {
    // Adjacent edges share one vertex; they only conflict when they fold back onto each other.
    const Eigen::Vector2d s = adjacent_next ? a2 : a1;
    const Eigen::Vector2d a = adjacent_next ? a1 : a2;
    const Eigen::Vector2d b = adjacent_next ? b2 : b1;
    if (cross(a - s, b - s) == 0.0 && (a - s).dot(b - s) > 0.0)
      return "polygon is self-intersecting: " + edge_name(i, n) + " folds back onto " + edge_name(j, n);
    return "";
  }
  if (segments_intersect(a1, a2, b1, b2))
    return "polygon is self-intersecting: " + edge_name(i, n) + " crosses " + edge_name(j, n);
  return "";
}

// First self-intersection of a ring as a message (the conflicting edge pair (i, j), i < j, first in
// lexicographic order), "" when simple. Only edges whose bounding boxes meet can conflict: they are paired by
// a sort-and-sweep along x (O(n log n) plus the pairs whose x-ranges overlap, a few per edge on map shapes).
std::string self_intersection(const std::vector<Eigen::Vector2d>& v) {
  const std::size_t n = v.size();
  struct Box {
    double lox, hix, loy, hiy;
  };
  std::vector<Box> box(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = v[i];
    const Eigen::Vector2d& b = v[(i + 1) % n];
    box[i] = {std::min(a.x(), b.x()), std::max(a.x(), b.x()), std::min(a.y(), b.y()), std::max(a.y(), b.y())};
  }
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return box[x].lox < box[y].lox || (box[x].lox == box[y].lox && x < y);
  });
  std::size_t best_i = n, best_j = n;
  std::string best;
  for (std::size_t p = 0; p < n; ++p) {
    const Box& bp = box[order[p]];
    for (std::size_t q = p + 1; q < n && box[order[q]].lox <= bp.hix; ++q) {
      const Box& bq = box[order[q]];
      if (bq.loy > bp.hiy || bp.loy > bq.hiy) continue;
      const std::size_t i = std::min(order[p], order[q]), j = std::max(order[p], order[q]);
      if (i > best_i || (i == best_i && j >= best_j)) continue;
      std::string why = edge_conflict(v, i, j);
      if (!why.empty()) best_i = i, best_j = j, best = std::move(why);
    }
  }
  return best;
}

double signed_area(const std::vector<Eigen::Vector2d>& v) {
  double a = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) a += cross(v[i], v[(i + 1) % v.size()]);
  return 0.5 * a;
}

void pretty_into(const nlohmann::ordered_json& j, int indent, std::string& out) {
  const std::string pad(static_cast<std::size_t>(indent + 2), ' ');
  if (j.is_object()) {
    if (j.empty()) {
      out += "{}";
      return;
    }
    out += "{\n";
    bool first = true;
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (!first) out += ",\n";
      first = false;
      out += pad + json_quote(it.key()) + ": ";
      pretty_into(it.value(), indent + 2, out);
    }
    out += "\n" + std::string(static_cast<std::size_t>(indent), ' ') + "}";
  } else if (j.is_array()) {
    const bool scalars = std::all_of(j.begin(), j.end(), [](const auto& e) { return e.is_primitive(); });
    if (j.empty() || scalars) {
      out += "[";
      for (std::size_t k = 0; k < j.size(); ++k) {
        if (k) out += ", ";
        out += j[k].dump();
      }
      out += "]";
      return;
    }
    out += "[\n";
    for (std::size_t k = 0; k < j.size(); ++k) {
      if (k) out += ",\n";
      out += pad;
      pretty_into(j[k], indent + 2, out);
    }
    out += "\n" + std::string(static_cast<std::size_t>(indent), ' ') + "]";
  } else {
    out += j.dump();
  }
}

}  // namespace

std::string child(const std::string& ptr, std::string_view key) { return ptr + "/" + json_pointer_escape(key); }
std::string child(const std::string& ptr, std::size_t index) { return ptr + "/" + std::to_string(index); }

double normalise_yaw(double yaw_rad) {
  if (yaw_rad > std::numbers::pi || yaw_rad <= -std::numbers::pi) return wrap_angle(yaw_rad);
  return yaw_rad;
}

void Collector::error(const std::string& pointer, std::string message, bool at_key) {
  pending_.push_back(Pending{pointer, std::move(message), at_key});
}

std::vector<Diagnostic> Collector::finish() const {
  if (syntax_) return {*syntax_};
  const JsonLocator loc(text_);
  std::vector<Diagnostic> out;
  out.reserve(pending_.size());
  for (const auto& p : pending_) {
    std::optional<TextPosition> pos = p.at_key ? loc.key(p.pointer) : loc.value(p.pointer);
    const TextPosition at = pos ? *pos : loc.nearest(p.pointer);
    Diagnostic d;
    d.file = file_;
    d.line = at.line;
    d.column = at.column;
    d.field = p.pointer;
    d.message = p.message;
    out.push_back(std::move(d));
  }
  std::stable_sort(out.begin(), out.end(), [](const Diagnostic& a, const Diagnostic& b) {
    return a.line != b.line ? a.line < b.line : a.column < b.column;
  });
  if (out.size() > kMaxDiagnosticsPerFile) {
    const std::size_t more = out.size() - kMaxDiagnosticsPerFile;
    out.resize(kMaxDiagnosticsPerFile);
    Diagnostic note;
    note.severity = Severity::kNote;
    note.file = file_;
    note.message = "too many errors; " + std::to_string(more) + " more not shown";
    out.push_back(std::move(note));
  }
  return out;
}

std::optional<Json> Collector::parse() {
  try {
    return Json::parse(text_);
  } catch (const Json::parse_error& e) {
    std::string msg = e.what();
    const std::size_t col = msg.find(", column ");
    const std::size_t colon = col == std::string::npos ? std::string::npos : msg.find(": ", col);
    if (colon != std::string::npos) {
      msg = msg.substr(colon + 2);
    } else if (msg.rfind("[json.exception.", 0) == 0 && msg.find("] ") != std::string::npos) {
      msg = msg.substr(msg.find("] ") + 2);
    }
    const std::size_t offset = std::min(e.byte > 0 ? e.byte - 1 : 0, text_.size());
    const std::string_view rest = text_.substr(offset);
    for (std::string_view word : {"NaN", "Infinity"}) {
      if (rest.substr(0, word.size()) == word) {
        msg = "non-finite number " + std::string(word) + " is not valid JSON (" + msg + ")";
        break;
      }
    }
    const TextPosition pos = position_of_offset(text_, offset);
    Diagnostic d;
    d.file = file_;
    d.line = pos.line;
    d.column = pos.column;
    d.message = "JSON syntax error: " + msg;
    syntax_ = d;
    pending_.push_back(Pending{"", d.message, false});
    return std::nullopt;
  } catch (const Json::out_of_range& e) {
    // nlohmann::json refuses numbers that overflow a double (e.g. 1e400) without a position.
    const JsonLocator loc(text_);
    for (const auto& [offset, pointer] : loc.non_finite_numbers())
      error(pointer, "number " + loc.number_text(offset) + " is not finite (it overflows a double)");
    if (!has_errors()) error("", std::string("JSON number out of range: ") + e.what());
    return std::nullopt;
  }
}

bool Collector::object(const Json& j, const std::string& ptr, const std::string& type) {
  if (!j.is_object()) {
    error(ptr, std::string("expected object, got ") + j.type_name());
    return false;
  }
  const auto& keys = keys_.at(type);
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (keys.count(it.key())) continue;
    std::string best;
    std::size_t best_d = 3;
    for (const auto& [k, required] : keys) {
      const std::size_t d = edit_distance(it.key(), k);
      if (d < best_d) {
        best_d = d;
        best = k;
      }
    }
    std::string msg = "unknown key " + json_quote(it.key());
    if (!best.empty()) {
      msg += " (did you mean " + json_quote(best) + "?)";
    } else {
      msg += " (allowed:";
      bool first = true;
      for (const auto& [k, required] : keys) {
        msg += (first ? " " : ", ") + k;
        first = false;
      }
      msg += ")";
    }
    error(child(ptr, it.key()), msg, true);
  }
  for (const auto& [k, required] : keys)
    if (required && !j.contains(k)) error(child(ptr, k), "missing required key " + json_quote(k));
  return true;
}

const Json* Collector::member(const Json& j, const std::string& key) {
  if (!j.is_object()) return nullptr;
  const auto it = j.find(key);
  return it == j.end() ? nullptr : &*it;
}

std::optional<double> Collector::number(const Json& j, const std::string& ptr) {
  if (!j.is_number()) {
    error(ptr, std::string("expected number, got ") + j.type_name());
    return std::nullopt;
  }
  const double v = j.get<double>();
  if (!std::isfinite(v)) {
    error(ptr, "number is not finite");
    return std::nullopt;
  }
  return v;
}

std::optional<std::int64_t> Collector::integer(const Json& j, const std::string& ptr) {
  if (j.is_number_integer()) {
    const auto v = integer_in(j, INT64_MIN, INT64_MAX);
    if (!v) error(ptr, "integer " + j.dump() + " is out of range");
    return v;
  }
  if (j.is_number_float()) {
    error(ptr, "expected integer, got non-integer number " + j.dump());
    return std::nullopt;
  }
  error(ptr, std::string("expected integer, got ") + j.type_name());
  return std::nullopt;
}

std::optional<std::string> Collector::string(const Json& j, const std::string& ptr) {
  if (!j.is_string()) {
    error(ptr, std::string("expected string, got ") + j.type_name());
    return std::nullopt;
  }
  return j.get<std::string>();
}

std::optional<bool> Collector::boolean(const Json& j, const std::string& ptr) {
  if (!j.is_boolean()) {
    error(ptr, std::string("expected boolean, got ") + j.type_name());
    return std::nullopt;
  }
  return j.get<bool>();
}

const Json* Collector::array(const Json& j, const std::string& ptr) {
  if (!j.is_array()) {
    error(ptr, std::string("expected array, got ") + j.type_name());
    return nullptr;
  }
  return &j;
}

std::optional<std::vector<double>> Collector::numbers(const Json& j, const std::string& ptr, const char* shape,
                                                     std::size_t n) {
  if (!j.is_array()) {
    error(ptr, std::string("expected ") + shape + ", got " + j.type_name());
    return std::nullopt;
  }
  if (j.size() != n) {
    error(ptr, std::string("expected ") + shape + " with " + std::to_string(n) + " numbers, got " +
                   std::to_string(j.size()));
    return std::nullopt;
  }
  std::vector<double> out;
  for (std::size_t k = 0; k < n; ++k)
    if (const auto x = number(j[k], child(ptr, k))) out.push_back(*x);
  if (out.size() != n) return std::nullopt;
  return out;
}

std::optional<Eigen::Vector2d> Collector::point(const Json& j, const std::string& ptr) {
  const auto v = numbers(j, ptr, "point [x_m, y_m]", 2);
  if (!v) return std::nullopt;
  return Eigen::Vector2d((*v)[0], (*v)[1]);
}

std::optional<Pose2> Collector::pose(const Json& j, const std::string& ptr) {
  const auto v = numbers(j, ptr, "pose [x_m, y_m, yaw_rad]", 3);
  if (!v) return std::nullopt;
  Pose2 p;
  p.position = Eigen::Vector2d((*v)[0], (*v)[1]);
  p.yaw_rad = normalise_yaw((*v)[2]);
  return p;
}

Collector::PointList Collector::point_list(const Json& j, const std::string& ptr) {
  PointList out;
  if (!array(j, ptr)) {
    out.complete = false;
    return out;
  }
  for (std::size_t k = 0; k < j.size(); ++k) {
    const auto p = point(j[k], child(ptr, k));
    if (!p) out.complete = false;
    else if (out.complete) out.points.push_back(*p);
  }
  return out;
}

std::optional<Polyline2> Collector::polyline(const Json& j, const std::string& ptr, std::size_t min_points) {
  PointList pl = point_list(j, ptr);
  Polyline2& out = pl.points;
  for (std::size_t k = 1; k < out.size(); ++k)
    if (out[k] == out[k - 1]) {
      error(child(ptr, k), "point " + std::to_string(k) + " repeats point " + std::to_string(k - 1) +
                               " (zero-length segment)");
      return std::nullopt;
    }
  if (!pl.complete) return std::nullopt;
  if (out.size() < min_points) {
    error(ptr, "polyline needs at least " + std::to_string(min_points) + " points, got " + std::to_string(out.size()));
    return std::nullopt;
  }
  return std::move(out);
}

std::optional<Polygon2> Collector::ring(const Json& j, const std::string& ptr, bool ccw) {
  PointList pl = point_list(j, ptr);
  if (!pl.complete) return std::nullopt;
  Polygon2 poly{std::move(pl.points)};
  auto& v = poly.vertices;
  if (v.size() < 3) {
    error(ptr, "polygon needs at least 3 points, got " + std::to_string(v.size()));
    return std::nullopt;
  }
  if (v.back() == v.front()) {
    error(child(ptr, v.size() - 1), "polygon ring is closed (the last point repeats the first); omit the repeat");
    return std::nullopt;
  }
  for (std::size_t k = 1; k < v.size(); ++k) {
    if (v[k] == v[k - 1]) {
      error(child(ptr, k), "point " + std::to_string(k) + " repeats point " + std::to_string(k - 1) +
                               " (zero-length edge)");
      return std::nullopt;
    }
  }
  const std::string crossing = self_intersection(v);
  if (!crossing.empty()) {
    error(ptr, crossing);
    return std::nullopt;
  }
  const double area = signed_area(v);
  if (std::abs(area) < 1e-9) {
    error(ptr, "polygon has zero area");
    return std::nullopt;
  }
  if ((area > 0) != ccw) std::reverse(v.begin(), v.end());
  return poly;
}

std::vector<std::string> Collector::string_array(const Json& j, const std::string& ptr) {
  std::vector<std::string> out;
  if (!array(j, ptr)) return out;
  for (std::size_t k = 0; k < j.size(); ++k)
    if (auto s = string(j[k], child(ptr, k))) out.push_back(*s);
  return out;
}

double Collector::number_or(const Json& obj, const std::string& ptr, const char* key, double fallback) {
  const Json* m = member(obj, key);
  if (!m) return fallback;
  return number(*m, child(ptr, key)).value_or(fallback);
}

std::int64_t Collector::integer_or(const Json& obj, const std::string& ptr, const char* key, std::int64_t fallback) {
  const Json* m = member(obj, key);
  if (!m) return fallback;
  return integer(*m, child(ptr, key)).value_or(fallback);
}

std::string Collector::string_or(const Json& obj, const std::string& ptr, const char* key, std::string fallback) {
  const Json* m = member(obj, key);
  if (!m) return fallback;
  return string(*m, child(ptr, key)).value_or(std::move(fallback));
}

bool Collector::boolean_or(const Json& obj, const std::string& ptr, const char* key, bool fallback) {
  const Json* m = member(obj, key);
  if (!m) return fallback;
  return boolean(*m, child(ptr, key)).value_or(fallback);
}

void Collector::require_positive(double value, const std::string& ptr) {
  if (!(value > 0.0)) error(ptr, "must be > 0 (got " + Json(value).dump() + ")");
}

std::string pretty(const nlohmann::ordered_json& j) {
  std::string out;
  pretty_into(j, 0, out);
  out += "\n";
  return out;
}

nlohmann::ordered_json point_json(const Eigen::Vector2d& p) { return nlohmann::ordered_json::array({p.x(), p.y()}); }
nlohmann::ordered_json pose_json(const Pose2& p) {
  return nlohmann::ordered_json::array({p.position.x(), p.position.y(), p.yaw_rad});
}

}  // namespace cf::io::detail
