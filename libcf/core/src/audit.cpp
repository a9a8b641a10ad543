// Tuple reading and label re-derivation for `cfgen audit` (docs/audit-eval-render.md).
#include "cf/core/audit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "cf/core/generate.hpp"
#include "cf/rules/serialize.hpp"

namespace cf::core {
namespace {

using nlohmann::json;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Every top-level key schemas/tuple.schema.json requires.
constexpr std::array<const char*, 23> kRequired = {
    "format",  "version",  "tuple_id",   "scene_id",   "source",        "t0_us",    "sensors",    "ego_history",
    "route_prior", "prompt", "instruction", "origin",   "path",          "speed",    "yaw",        "executable",
    "fallback_used", "activation", "candidate", "rules", "fallback", "thresholds_digest", "tool_version"};

/// Collects diagnostics for one line.
struct LineCtx {
  const std::string& file;
  int line;
  std::vector<Diagnostic> errors;
  void error(const std::string& ptr, const std::string& msg) {
    Diagnostic d;
    d.file = file;
    d.line = line;
    d.field = ptr;
    d.message = msg;
    errors.push_back(std::move(d));
  }
};

std::string type_of(const json& j) {
  if (j.is_number_integer() || j.is_number_unsigned()) return "integer";
  if (j.is_number_float()) return "number";
  return j.type_name();
}

const json* member(LineCtx& c, const json& obj, const std::string& ptr, const char* key, bool required = true) {
  auto it = obj.find(key);
  if (it == obj.end()) {
    if (required) c.error(ptr + "/" + key, std::string("missing required field \"") + key + "\"");
    return nullptr;
  }
  return &*it;
}

std::optional<std::string> get_string(LineCtx& c, const json& obj, const std::string& ptr, const char* key,
                                      bool required = true) {
  const json* v = member(c, obj, ptr, key, required);
  if (!v) return std::nullopt;
  if (!v->is_string()) {
    c.error(ptr + "/" + key, "expected string, got " + type_of(*v));
    return std::nullopt;
  }
  return v->get<std::string>();
}

std::optional<bool> get_bool(LineCtx& c, const json& obj, const std::string& ptr, const char* key,
                             bool required = true) {
  const json* v = member(c, obj, ptr, key, required);
  if (!v) return std::nullopt;
  if (!v->is_boolean()) {
    c.error(ptr + "/" + key, "expected boolean, got " + type_of(*v));
    return std::nullopt;
  }
  return v->get<bool>();
}

/// A finite number (or, with `null_is_inf`, null meaning +infinity).
std::optional<double> as_number(LineCtx& c, const json& v, const std::string& ptr, bool null_is_inf = false) {
  if (null_is_inf && v.is_null()) return kInf;
  if (!v.is_number()) {
    c.error(ptr, std::string("expected number") + (null_is_inf ? " or null" : "") + ", got " + type_of(v));
    return std::nullopt;
  }
  const double x = v.get<double>();
  if (!std::isfinite(x)) {
    c.error(ptr, "number is not finite");
    return std::nullopt;
  }
  return x;
}

bool read_numbers8(LineCtx& c, const json& obj, const std::string& ptr, const char* key, std::array<double, 8>& out) {
  const json* v = member(c, obj, ptr, key);
  if (!v) return false;
  const std::string p = ptr + "/" + key;
  if (!v->is_array() || v->size() != 8) {
    c.error(p, "expected an array of 8 numbers, got " + (v->is_array() ? std::to_string(v->size()) + " items" : type_of(*v)));
    return false;
  }
  bool ok = true;
  for (std::size_t i = 0; i < 8; ++i) {
    auto x = as_number(c, (*v)[i], p + "/" + std::to_string(i));
    if (x) out[i] = *x; else ok = false;
  }
  return ok;
}

bool read_point(LineCtx& c, const json& v, const std::string& p, Eigen::Vector2d& out) {
  if (!v.is_array() || v.size() != 2) {
    c.error(p, "expected a point [x_m, y_m], got " + (v.is_array() ? std::to_string(v.size()) + " items" : type_of(v)));
    return false;
  }
  auto x = as_number(c, v[0], p + "/0");
  auto y = as_number(c, v[1], p + "/1");
  if (!x || !y) return false;
  out = Eigen::Vector2d(*x, *y);
  return true;
}

bool read_path8(LineCtx& c, const json& obj, const std::string& ptr, const char* key,
                std::array<Eigen::Vector2d, 8>& out) {
  const json* v = member(c, obj, ptr, key);
  if (!v) return false;
  const std::string p = ptr + "/" + key;
  if (!v->is_array() || v->size() != 8) {
    c.error(p, "expected an array of 8 points, got " + (v->is_array() ? std::to_string(v->size()) + " items" : type_of(*v)));
    return false;
  }
  bool ok = true;
  for (std::size_t i = 0; i < 8; ++i) ok = read_point(c, (*v)[i], p + "/" + std::to_string(i), out[i]) && ok;
  return ok;
}

bool read_target(LineCtx& c, const json& obj, const std::string& ptr, TupleTarget& t) {
  bool ok = read_path8(c, obj, ptr, "path", t.path);
  ok = read_numbers8(c, obj, ptr, "speed", t.speed) && ok;
  ok = read_numbers8(c, obj, ptr, "yaw", t.yaw) && ok;
  return ok;
}

std::optional<rules::Verdict> verdict_from(const std::string& s) {
  if (s == "pass") return rules::Verdict::kPass;
  if (s == "fail") return rules::Verdict::kFail;
  if (s == "not_applicable") return rules::Verdict::kNotApplicable;
  if (s == "warn") return rules::Verdict::kWarn;
  return std::nullopt;
}

/// Tuples before version 3 recorded an informative rule beyond its bound as "fail" (marked "(informative)").
void legacy_informative_verdicts(std::vector<rules::RuleResult>& rs) {
  constexpr std::string_view kMark = "(informative)";
  for (auto& r : rs)
    if (r.verdict == rules::Verdict::kFail && r.detail.size() >= kMark.size() &&
        r.detail.compare(r.detail.size() - kMark.size(), kMark.size(), kMark) == 0)
      r.verdict = rules::Verdict::kWarn;
}

void read_rule_results(LineCtx& c, const json& v, const std::string& p, std::vector<rules::RuleResult>& out) {
  if (!v.is_array()) {
    c.error(p, "expected an array of rule results, got " + type_of(v));
    return;
  }
  std::set<std::string> seen;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string rp = p + "/" + std::to_string(i);
    const json& o = v[i];
    if (!o.is_object()) {
      c.error(rp, "expected a rule result object, got " + type_of(o));
      continue;
    }
    const std::size_t before = c.errors.size();
    rules::RuleResult r;
    if (auto s = get_string(c, o, rp, "rule")) r.rule = *s;
    if (auto s = get_string(c, o, rp, "verdict")) {
      if (auto vd = verdict_from(*s)) r.verdict = *vd;
      else c.error(rp + "/verdict", "unknown verdict \"" + *s + "\" (expected pass, fail, not_applicable or warn)");
    }
    if (const json* m = member(c, o, rp, "measured"))
      if (auto x = as_number(c, *m, rp + "/measured", true)) r.measured = *x;
    if (const json* m = member(c, o, rp, "threshold"))
      if (auto x = as_number(c, *m, rp + "/threshold")) r.threshold = *x;
    if (auto s = get_string(c, o, rp, "unit")) r.unit = *s;
    if (const json* m = member(c, o, rp, "first_violation_us")) {
      if (m->is_number_integer()) r.first_violation_us = m->get<std::int64_t>();
      else if (!m->is_null()) c.error(rp + "/first_violation_us", "expected integer or null, got " + type_of(*m));
    }
    if (const json* m = member(c, o, rp, "ids")) {
      if (!m->is_array()) {
        c.error(rp + "/ids", "expected an array of strings, got " + type_of(*m));
      } else {
        for (std::size_t k = 0; k < m->size(); ++k) {
          if ((*m)[k].is_string()) r.ids.push_back((*m)[k].get<std::string>());
          else c.error(rp + "/ids/" + std::to_string(k), "expected string, got " + type_of((*m)[k]));
        }
      }
    }
    if (auto s = get_string(c, o, rp, "detail")) r.detail = *s;
    if (auto b = get_bool(c, o, rp, "internal_error")) r.internal_error = *b;
    if (const json* m = member(c, o, rp, "evidence")) {
      if (!m->is_array()) {
        c.error(rp + "/evidence", "expected an array of [a, b] pairs, got " + type_of(*m));
      } else {
        for (std::size_t k = 0; k < m->size(); ++k) {
          Eigen::Vector2d q;
          if (read_point(c, (*m)[k], rp + "/evidence/" + std::to_string(k), q)) r.evidence.emplace_back(q.x(), q.y());
        }
      }
    }
    if (c.errors.size() != before) continue;
    if (!seen.insert(r.rule).second) {
      c.error(rp + "/rule", "rule \"" + r.rule + "\" appears twice");
      continue;
    }
    out.push_back(std::move(r));
  }
}

/// The optional parts of a fallback block: its own rule results, the option kept and its failing rules.
void read_fallback_extras(LineCtx& c, const json& fb, TupleRecord& t) {
  if (const json* r = member(c, fb, "/fallback", "rules", false)) read_rule_results(c, *r, "/fallback/rules", t.fallback_rules);
  t.fallback_option = get_string(c, fb, "/fallback", "option", false);
  if (const json* f = member(c, fb, "/fallback", "failing_rules", false)) {
    if (!f->is_array()) {
      c.error("/fallback/failing_rules", "expected an array of rule names, got " + type_of(*f));
      return;
    }
    for (std::size_t k = 0; k < f->size(); ++k) {
      if ((*f)[k].is_string()) t.fallback_failing_rules.push_back((*f)[k].get<std::string>());
      else c.error("/fallback/failing_rules/" + std::to_string(k), "expected string, got " + type_of((*f)[k]));
    }
  }
}

bool measured_agree(double a, double b) {
  if (std::isinf(a) || std::isinf(b)) return a == b;
  return std::abs(a - b) <= kMeasuredAbsTolerance + kMeasuredRelTolerance * std::max(std::abs(a), std::abs(b));
}

bool is_builtin_rule(const std::string& name) {
  static const std::vector<std::string> names = rules::builtin_rules(rules::Thresholds{}).names();
  return std::find(names.begin(), names.end(), name) != names.end();
}

std::string num(double v) { return std::isinf(v) ? (v > 0 ? "inf" : "-inf") : rules::format_number(v); }
std::string num_json(double v) { return rules::format_number(v); }  // non-finite -> null

}  // namespace

Result<TupleRecord> parse_tuple_line(std::string_view line_text, const std::string& file, int line,
                                     const TupleReadOptions& options) {
  LineCtx c{file, line, {}};
  json j;
  try {
    j = json::parse(line_text);
  } catch (const json::parse_error& e) {
    Diagnostic d;
    d.file = file;
    d.line = line;
    d.column = e.byte == 0 ? 0 : static_cast<int>(std::min<std::size_t>(e.byte, line_text.size() + 1));
    d.message = std::string("invalid JSON: ") + e.what();
    return Result<TupleRecord>::failure(d);
  } catch (const json::exception& e) {  // e.g. a number out of double range
    c.error("", std::string("invalid JSON: ") + e.what());
    return c.errors;
  }
  if (!j.is_object()) {
    c.error("", "expected a tuple object, got " + type_of(j));
    return c.errors;
  }
  for (const char* k : kRequired) member(c, j, "", k);
  if (!c.errors.empty()) return c.errors;

  TupleRecord t;
  t.file = file;
  t.line = line;
  if (auto s = get_string(c, j, "", "format"); s && *s != "cfgen.tuple")
    c.error("/format", "expected \"cfgen.tuple\", got \"" + *s + "\"");
  // Version 2 (reactive followers, safety.follower_braking, traffic.blocked_lane only for lane-entering
  // candidates, the fallback search) changed what some fields mean; version 1 records are still read and
  // re-derived from their own measurements. Version 3 writes "warn" where versions <= 2 wrote "fail" for an
  // informative rule (comfort.nuplan, detail ending "(informative)"); such records are read as "warn". Version 4
  // measures safety.ttc against the agents' logged boxes (ttc.logged_agents); older records keep their own
  // measurements, which the thresholds digest tells apart.
  if (!j["version"].is_number_integer() || j["version"].get<std::int64_t>() < 1 || j["version"].get<std::int64_t>() > 4)
    c.error("/version", "unsupported tuple format version " + j["version"].dump() + " (this tool reads versions 1 to 4)");
  if (auto s = get_string(c, j, "", "tuple_id")) t.tuple_id = *s;
  if (auto s = get_string(c, j, "", "scene_id")) t.scene_id = *s;
  if (auto s = get_string(c, j, "", "thresholds_digest")) t.thresholds_digest = *s;
  if (auto s = get_string(c, j, "", "tool_version")) t.tool_version = *s;
  if (auto s = get_string(c, j, "", "origin")) {
    if (*s == "reference") t.reference = true;
    else if (*s != "counterfactual")
      c.error("/origin", "unknown origin \"" + *s + "\" (expected reference or counterfactual)");
  }
  if (auto b = get_bool(c, j, "", "executable")) t.executable = *b;
  if (auto b = get_bool(c, j, "", "fallback_used")) t.fallback_used = *b;
  t.reference_rules_executable = get_bool(c, j, "", "reference_rules_executable", false);
  t.fallback_safe = get_bool(c, j, "", "fallback_safe", false);

  const json& ins = j["instruction"];
  if (!ins.is_object()) {
    c.error("/instruction", "expected an object, got " + type_of(ins));
  } else {
    if (auto s = get_string(c, ins, "/instruction", "text")) t.instruction_text = *s;
    if (auto s = get_string(c, ins, "/instruction", "class_id")) {
      if (find_class(*s) == nullptr) c.error("/instruction/class_id", "unknown instruction class \"" + *s + "\"");
      else t.class_id = *s;
    }
    if (auto s = get_string(c, ins, "/instruction", "side", false)) {
      if (*s == "left") t.side = Side::kLeft;
      else if (*s == "right") t.side = Side::kRight;
      else c.error("/instruction/side", "unknown side \"" + *s + "\" (expected left or right)");
    }
  }
  read_target(c, j, "", t.target);
  const json& cand = j["candidate"];
  if (!cand.is_object()) {
    c.error("/candidate", "expected an object, got " + type_of(cand));
  } else {
    read_target(c, cand, "/candidate", t.candidate);
    t.target_lane_id = get_string(c, cand, "/candidate", "target_lane_id", false);
  }
  read_rule_results(c, j["rules"], "/rules", t.rules);
  if (j["version"].is_number_integer() && j["version"].get<std::int64_t>() < 3) legacy_informative_verdicts(t.rules);
  const json& fb = j["fallback"];
  if (fb.is_object()) {
    t.fallback_executable = get_bool(c, fb, "/fallback", "executable");
    read_fallback_extras(c, fb, t);
    if (j["version"].is_number_integer() && j["version"].get<std::int64_t>() < 3) legacy_informative_verdicts(t.fallback_rules);
  } else if (!fb.is_null()) {
    c.error("/fallback", "expected an object or null, got " + type_of(fb));
  }
  const json& rp = j["route_prior"];
  if (!rp.is_array()) {
    c.error("/route_prior", "expected an array of points, got " + type_of(rp));
  } else {
    for (std::size_t i = 0; i < rp.size(); ++i) {
      Eigen::Vector2d q;
      if (read_point(c, rp[i], "/route_prior/" + std::to_string(i), q)) t.route_prior.push_back(q);
    }
  }
  if (!c.errors.empty()) return c.errors;

  // Consistency of the record itself.
  if (t.reference) {
    if (!t.reference_rules_executable)
      c.error("/reference_rules_executable", "missing required field \"reference_rules_executable\" (reference tuples record whether the expert "
                  "motion passed every rule)");
    if (!t.executable) c.error("/executable", "a reference tuple must be executable (e* = 1, Algorithm 1 line 1)");
  } else if (t.reference_rules_executable) {
    c.error("/reference_rules_executable", "only reference tuples carry this field");
  }
  if (t.fallback_used == t.executable)
    c.error("/fallback_used", std::string("fallback_used must be the negation of executable (executable is ") +
                                  (t.executable ? "true" : "false") + ")");
  if (t.fallback_used && !t.fallback_executable)
    c.error("/fallback", "a tuple that uses the fallback must record the fallback's own check (got null)");
  if (!options.expected_tool_version.empty() && t.tool_version != options.expected_tool_version)
    c.error("/tool_version", "tuple written by \"" + t.tool_version + "\", this is \"" + options.expected_tool_version +
                                 "\": regenerate the tuples with this version");
  if (!options.expected_digest.empty() && t.thresholds_digest != options.expected_digest)
    c.error("/thresholds_digest", "thresholds digest " + t.thresholds_digest +
                                      " does not match the thresholds in use (" + options.expected_digest +
                                      "): pass the thresholds file the tuples were made with (--thresholds)");
  if (!c.errors.empty()) return c.errors;
  return t;
}

TupleFile read_tuples_jsonl(std::string_view text, const std::string& file, const TupleReadOptions& options) {
  TupleFile out;
  std::map<std::string, int> seen;  // tuple id -> line
  int line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string_view::npos) continue;
    ++out.lines_read;
    auto r = parse_tuple_line(line, file, line_no, options);
    if (!r) {
      ++out.lines_invalid;
      out.diagnostics.insert(out.diagnostics.end(), r.diagnostics().begin(), r.diagnostics().end());
      continue;
    }
    auto [it, fresh] = seen.emplace(r->tuple_id, line_no);
    if (!fresh) {
      Diagnostic d;
      d.file = file;
      d.line = line_no;
      d.field = "/tuple_id";
      d.message = "duplicate tuple id \"" + r->tuple_id + "\" (first on line " + std::to_string(it->second) + ")";
      out.diagnostics.push_back(std::move(d));
      ++out.lines_invalid;
      continue;
    }
    out.tuples.push_back(std::move(r).value());
  }
  return out;
}

bool audited_label(const TupleRecord& t) {
  return t.reference ? t.reference_rules_executable.value_or(true) : t.executable;
}

std::string deciding_rule(const std::vector<rules::RuleResult>& results) {
  for (const auto& r : results)
    if (r.internal_error || r.verdict == rules::Verdict::kFail) return r.rule;
  return {};
}

TupleAudit audit_measurements(const TupleRecord& tuple, const rules::Thresholds& t) {
  TupleAudit a;
  a.tuple_id = tuple.tuple_id;
  a.scene_id = tuple.scene_id;
  a.file = tuple.file;
  a.line = tuple.line;
  a.reference = tuple.reference;
  a.recorded = audited_label(tuple);
  a.from_measurements = rules::executable_from(tuple.rules, t);
  for (const auto& r : tuple.rules) {
    const rules::Verdict v = rules::rederive(r, t);
    // An internal error rederives to kFail by design; it is a disagreement only when not recorded as such.
    const rules::Verdict recorded = r.internal_error ? rules::Verdict::kFail : r.verdict;
    if (v != recorded) {
      RuleDifference d;
      d.rule = r.rule;
      d.what = "verdict";
      d.recorded_verdict = r.verdict;
      d.rederived_verdict = v;
      d.recorded_value = d.rederived_value = r.measured;
      d.unit = r.unit;
      a.measurement_differences.push_back(std::move(d));
    }
    const double dt = rules::decision_threshold(r.rule, t);
    if (r.threshold != dt && is_builtin_rule(r.rule)) {
      RuleDifference d;
      d.rule = r.rule;
      d.what = "threshold";
      d.recorded_verdict = r.verdict;
      d.rederived_verdict = v;
      d.recorded_value = r.threshold;
      d.rederived_value = dt;
      d.unit = r.unit;
      a.measurement_differences.push_back(std::move(d));
    }
  }
  return a;
}

scene::Trajectory candidate_trajectory(const TupleRecord& tuple, const scene::Scene& scene) {
  const auto& cur = scene.ego.current();
  return checked_trajectory(cur.pose, cur.speed_mps, tuple.candidate.path, tuple.candidate.yaw, tuple.candidate.speed);
}

void audit_in_scene(TupleAudit& audit, const TupleRecord& tuple, const scene::Scene& scene,
                    const rules::SceneContext& geo, const rules::RuleEngine& engine) {
  rules::CandidateIntent intent;
  intent.target_lane_id = tuple.target_lane_id;
  const rules::CheckReport rep = engine.check(geo, scene, candidate_trajectory(tuple, scene), intent);
  audit.from_scene = rep.executable;
  audit.scene_results = rep.results;
  audit.scene_differences.clear();
  std::map<std::string, const rules::RuleResult*> rerun;
  for (const auto& r : rep.results) rerun[r.rule] = &r;
  std::set<std::string> recorded_names;
  for (const auto& r : tuple.rules) {
    recorded_names.insert(r.rule);
    RuleDifference d;
    d.rule = r.rule;
    d.recorded_verdict = r.verdict;
    d.recorded_value = r.measured;
    d.unit = r.unit;
    auto it = rerun.find(r.rule);
    if (it == rerun.end()) {
      d.what = "missing";
      audit.scene_differences.push_back(std::move(d));
      continue;
    }
    const rules::RuleResult& n = *it->second;
    d.rederived_verdict = n.verdict;
    d.rederived_value = n.measured;
    const bool verdict_differs = n.verdict != r.verdict || n.internal_error != r.internal_error;
    // Not-applicable results carry no meaningful measurement.
    const bool both_na = n.verdict == rules::Verdict::kNotApplicable && r.verdict == rules::Verdict::kNotApplicable;
    if (verdict_differs) {
      d.what = "verdict";
      audit.scene_differences.push_back(std::move(d));
    } else if (!both_na && !measured_agree(r.measured, n.measured)) {
      d.what = "measured";
      audit.scene_differences.push_back(std::move(d));
    }
  }
  for (const auto& r : rep.results) {
    if (recorded_names.count(r.rule)) continue;
    RuleDifference d;
    d.rule = r.rule;
    d.what = "extra";
    d.rederived_verdict = r.verdict;
    d.rederived_value = r.measured;
    d.unit = r.unit;
    audit.scene_differences.push_back(std::move(d));
  }
}

void Confusion::add(bool recorded, bool rederived) {
  if (recorded && rederived) ++exec_exec;
  else if (recorded) ++exec_non;
  else if (rederived) ++non_exec;
  else ++non_non;
}

void AuditReport::add(TupleAudit a) {
  (a.reference ? reference : counterfactual) += 1;
  (a.reference ? measured_reference : measured_counterfactual).add(a.recorded, a.from_measurements);
  if (a.from_scene) {
    ++scene_checked;
    (a.reference ? scene_reference : scene_counterfactual).add(a.recorded, *a.from_scene);
  }
  std::set<std::string> m, s;
  for (const auto& d : a.measurement_differences) m.insert(d.rule);
  for (const auto& d : a.scene_differences) s.insert(d.rule);
  for (const auto& r : m) ++rule_disagreements_measured[r];
  for (const auto& r : s) ++rule_disagreements_scene[r];
  if (a.disagrees()) {
    ++disagreeing_tuples;
    disagreeing.push_back(std::move(a));
  }
}

namespace {

std::string confusion_text(const char* title, const Confusion& c) {
  std::ostringstream os;
  os << "  " << title << " (" << c.total() << " tuples, " << c.disagreements() << " label disagreements)\n"
     << "                     re-derived exec   re-derived non-exec\n"
     << "    recorded exec    " << c.exec_exec << std::string(18 - std::min<std::size_t>(17, std::to_string(c.exec_exec).size()), ' ')
     << c.exec_non << "\n"
     << "    recorded non     " << c.non_exec << std::string(18 - std::min<std::size_t>(17, std::to_string(c.non_exec).size()), ' ')
     << c.non_non << "\n";
  return os.str();
}

std::string confusion_json(const Confusion& c) {
  return "{\"recorded_exec_rederived_exec\":" + std::to_string(c.exec_exec) +
         ",\"recorded_exec_rederived_non\":" + std::to_string(c.exec_non) +
         ",\"recorded_non_rederived_exec\":" + std::to_string(c.non_exec) +
         ",\"recorded_non_rederived_non\":" + std::to_string(c.non_non) + "}";
}

std::string map_json(const std::map<std::string, std::int64_t>& m) {
  std::string s = "{";
  bool first = true;
  for (const auto& [k, v] : m) {
    s += (first ? "" : ",") + rules::json_string(k) + ":" + std::to_string(v);
    first = false;
  }
  return s + "}";
}

std::string difference_text(const RuleDifference& d) {
  std::string s = d.rule + ": ";
  if (d.what == "threshold")
    return s + "recorded threshold " + num(d.recorded_value) + " " + d.unit + ", thresholds in use give " +
           num(d.rederived_value) + " " + d.unit;
  if (d.what == "missing") return s + "recorded (" + rules::to_string(d.recorded_verdict) + ") but not re-derived";
  if (d.what == "extra") return s + "re-derived (" + rules::to_string(d.rederived_verdict) + ") but not recorded";
  s += "recorded " + std::string(rules::to_string(d.recorded_verdict)) + " (" + num(d.recorded_value) + " " + d.unit +
       "), re-derived " + rules::to_string(d.rederived_verdict) + " (" + num(d.rederived_value) + " " + d.unit + ")";
  return s;
}

std::string difference_json(const RuleDifference& d) {
  return "{\"rule\":" + rules::json_string(d.rule) + ",\"what\":" + rules::json_string(d.what) +
         ",\"recorded_verdict\":" + rules::json_string(rules::to_string(d.recorded_verdict)) +
         ",\"rederived_verdict\":" + rules::json_string(rules::to_string(d.rederived_verdict)) +
         ",\"recorded_value\":" + num_json(d.recorded_value) + ",\"rederived_value\":" + num_json(d.rederived_value) +
         ",\"unit\":" + rules::json_string(d.unit) + "}";
}

const char* label_name(bool e) { return e ? "executable" : "non-executable"; }

}  // namespace

std::string audit_report_text(const AuditReport& r, std::size_t max_listed) {
  std::ostringstream os;
  os << "tuples: " << r.lines_read << " read, " << r.lines_invalid << " refused with diagnostics, "
     << r.counterfactual << " counterfactual and " << r.reference << " reference audited\n";
  os << "from recorded measurements:\n";
  os << confusion_text("counterfactual (executable)", r.measured_counterfactual);
  os << confusion_text("reference (reference_rules_executable)", r.measured_reference);
  if (r.scenes_given) {
    os << "re-run in scenes: " << r.scene_checked << " tuples checked, " << r.scene_missing << " without a scene\n";
    os << confusion_text("counterfactual (executable)", r.scene_counterfactual);
    os << confusion_text("reference (reference_rules_executable)", r.scene_reference);
  }
  os << "per-rule disagreements (tuples):\n";
  std::set<std::string> names;
  for (const auto& [k, v] : r.rule_disagreements_measured) names.insert(k);
  for (const auto& [k, v] : r.rule_disagreements_scene) names.insert(k);
  if (names.empty()) os << "  none\n";
  for (const auto& n : names) {
    auto m = r.rule_disagreements_measured.find(n);
    auto s = r.rule_disagreements_scene.find(n);
    os << "  " << n << ": measurements " << (m == r.rule_disagreements_measured.end() ? 0 : m->second);
    if (r.scenes_given) os << ", scene " << (s == r.rule_disagreements_scene.end() ? 0 : s->second);
    os << "\n";
  }
  os << "disagreeing tuples: " << r.disagreeing_tuples << "\n";
  std::size_t listed = 0;
  for (const auto& a : r.disagreeing) {
    if (max_listed != 0 && listed == max_listed) {
      os << "  ... " << (r.disagreeing.size() - listed) << " more\n";
      break;
    }
    ++listed;
    os << "  " << a.file << ":" << a.line << ": " << a.tuple_id << (a.reference ? " (reference)" : "")
       << ": recorded " << label_name(a.recorded) << ", measurements give " << label_name(a.from_measurements);
    if (a.from_scene) os << ", scene re-run gives " << label_name(*a.from_scene);
    os << "\n";
    for (const auto& d : a.measurement_differences) os << "    measurements: " << difference_text(d) << "\n";
    for (const auto& d : a.scene_differences) os << "    scene: " << difference_text(d) << "\n";
  }
  return os.str();
}

std::string audit_report_json(const AuditReport& r) {
  std::string s = "{\"lines_read\":" + std::to_string(r.lines_read) + ",\"lines_invalid\":" +
                  std::to_string(r.lines_invalid) + ",\"counterfactual\":" + std::to_string(r.counterfactual) +
                  ",\"reference\":" + std::to_string(r.reference) + ",\"measured\":{\"counterfactual\":" +
                  confusion_json(r.measured_counterfactual) +
                  ",\"reference\":" + confusion_json(r.measured_reference) + "}";
  if (r.scenes_given)
    s += ",\"scene\":{\"checked\":" + std::to_string(r.scene_checked) + ",\"missing\":" +
         std::to_string(r.scene_missing) + ",\"counterfactual\":" + confusion_json(r.scene_counterfactual) +
         ",\"reference\":" + confusion_json(r.scene_reference) + "}";
  else
    s += ",\"scene\":null";
  s += ",\"rule_disagreements\":{\"measured\":" + map_json(r.rule_disagreements_measured) +
       ",\"scene\":" + map_json(r.rule_disagreements_scene) + "}";
  s += ",\"disagreeing_tuples\":" + std::to_string(r.disagreeing_tuples) + ",\"disagreeing\":[";
  for (std::size_t i = 0; i < r.disagreeing.size(); ++i) {
    const auto& a = r.disagreeing[i];
    s += (i ? "," : "") + std::string("{\"tuple_id\":") + rules::json_string(a.tuple_id) +
         ",\"scene_id\":" + rules::json_string(a.scene_id) + ",\"file\":" + rules::json_string(a.file) +
         ",\"line\":" + std::to_string(a.line) + ",\"reference\":" + (a.reference ? "true" : "false") +
         ",\"recorded\":" + (a.recorded ? "true" : "false") +
         ",\"from_measurements\":" + (a.from_measurements ? "true" : "false") +
         ",\"from_scene\":" + (a.from_scene ? (*a.from_scene ? "true" : "false") : "null") +
         ",\"measurement_differences\":[";
    for (std::size_t k = 0; k < a.measurement_differences.size(); ++k)
      s += (k ? "," : "") + difference_json(a.measurement_differences[k]);
    s += "],\"scene_differences\":[";
    for (std::size_t k = 0; k < a.scene_differences.size(); ++k)
      s += (k ? "," : "") + difference_json(a.scene_differences[k]);
    s += "]}";
  }
  return s + "]}";
}

// ---------------------------------------------------------------------------------------------------------
// Sweep

namespace {

struct SweepField {
  const char* group;
  const char* key;
};
// The decision thresholds (rules::decision_threshold plus the blocked-lane range, which rederive applies to
// the recorded evidence).
constexpr std::array<SweepField, 25> kSweepable = {{
    {"clearance", "min_clearance_m"},
    {"ttc", "min_ttc_s"},
    {"drivable_area", "margin_m"},
    {"solid_boundary", "min_distance_m"},
    {"wrong_way", "max_distance_m"},
    {"stop_line", "min_stop_distance_m"},
    {"blocked_lane", "range_m"},
    {"blocked_lane", "min_lateral_clearance_m"},
    {"pedestrian_conflict", "max_speed_mps"},
    {"route", "max_heading_deviation_rad"},
    {"kinematics", "max_accel_mps2"},
    {"kinematics", "max_decel_mps2"},
    {"kinematics", "max_lateral_accel_mps2"},
    {"kinematics", "wheelbase_m"},
    {"kinematics", "max_steer_rad"},
    {"kinematics", "max_sideslip_rad"},
    {"kinematics", "max_speed_mismatch_mps"},
    {"kinematics", "max_reverse_m"},
    {"comfort", "max_lon_accel_mps2"},
    {"comfort", "max_lon_decel_mps2"},
    {"comfort", "max_lat_accel_mps2"},
    {"comfort", "max_jerk_mps3"},
    {"comfort", "max_lon_jerk_mps3"},
    {"comfort", "max_yaw_rate_radps"},
    {"comfort", "max_yaw_accel_radps2"},
}};

Diagnostic sweep_error(const std::string& msg) {
  Diagnostic d;
  d.field = "--sweep";
  d.message = msg;
  return d;
}

bool ends_with_word(const std::string& key, const std::string& name) {
  if (name.size() > key.size()) return false;
  if (key.compare(key.size() - name.size(), name.size(), name) != 0) return false;
  return name.size() == key.size() || key[key.size() - name.size() - 1] == '_';
}

std::optional<double> parse_double(const std::string& s) {
  if (s.empty()) return std::nullopt;
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(s, &used);
  } catch (...) {
    return std::nullopt;
  }
  if (used != s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

double value_of(const rules::Thresholds& t, const std::string& group, const std::string& key) {
  const json j = json::parse(rules::thresholds_json(t));
  return j.at(group).at(key).get<double>();
}

}  // namespace

std::vector<std::string> sweepable_thresholds() {
  std::vector<std::string> out;
  for (const auto& f : kSweepable) out.push_back(std::string(f.group) + "." + f.key);
  return out;
}

Result<SweepSpec> parse_sweep(const std::string& arg) {
  const auto eq = arg.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == arg.size())
    return Result<SweepSpec>::failure(sweep_error("expected NAME=LO:HI:STEP or NAME=V1,V2,..., got \"" + arg + "\""));
  const std::string name = arg.substr(0, eq);
  const std::string spec = arg.substr(eq + 1);

  // Name resolution: dotted/slashed full name, bare key, '_'-boundary key suffix (group prefix breaks ties).
  std::vector<const SweepField*> hits;
  for (const auto& f : kSweepable)
    if (name == std::string(f.group) + "." + f.key || name == std::string(f.group) + "/" + f.key) hits.push_back(&f);
  if (hits.empty())
    for (const auto& f : kSweepable)
      if (name == f.key) hits.push_back(&f);
  if (hits.empty())
    for (const auto& f : kSweepable)
      if (ends_with_word(f.key, name)) hits.push_back(&f);
  if (hits.size() > 1) {
    std::vector<const SweepField*> pref;
    for (const auto* f : hits)
      if (name.rfind(f->group, 0) == 0) pref.push_back(f);
    if (pref.size() == 1) hits = pref;
  }
  std::string all;
  for (const auto& n : sweepable_thresholds()) all += (all.empty() ? "" : ", ") + n;
  if (hits.empty())
    return Result<SweepSpec>::failure(
        sweep_error("unknown or structural threshold \"" + name + "\" (a sweep varies one decision threshold: " + all +
                    "; structural fields change what is measured and need `cfgen generate --thresholds`)"));
  if (hits.size() > 1) {
    std::string c;
    for (const auto* f : hits) c += (c.empty() ? "" : ", ") + std::string(f->group) + "." + f->key;
    return Result<SweepSpec>::failure(sweep_error("ambiguous threshold \"" + name + "\": matches " + c));
  }
  SweepSpec out;
  out.group = hits.front()->group;
  out.key = hits.front()->key;

  if (spec.find(':') != std::string::npos) {
    std::vector<std::string> parts;
    std::size_t p = 0;
    for (;;) {
      const auto q = spec.find(':', p);
      parts.push_back(spec.substr(p, q == std::string::npos ? std::string::npos : q - p));
      if (q == std::string::npos) break;
      p = q + 1;
    }
    if (parts.size() != 3)
      return Result<SweepSpec>::failure(sweep_error("range \"" + spec + "\": expected LO:HI:STEP"));
    const auto lo = parse_double(parts[0]), hi = parse_double(parts[1]), step = parse_double(parts[2]);
    if (!lo || !hi || !step) return Result<SweepSpec>::failure(sweep_error("range \"" + spec + "\": not a number"));
    if (!(*step > 0)) return Result<SweepSpec>::failure(sweep_error("range \"" + spec + "\": step must be > 0"));
    if (*hi < *lo) return Result<SweepSpec>::failure(sweep_error("range \"" + spec + "\": HI is below LO"));
    const double n = std::floor((*hi - *lo) / *step + 1e-9);
    if (n > 1000) return Result<SweepSpec>::failure(sweep_error("range \"" + spec + "\": more than 1001 values"));
    for (int i = 0; i <= static_cast<int>(n); ++i) {
      // Integer-indexed values, rounded to 12 significant digits so that 0.1 steps print as 0.3, 0.4, ...
      const double v = *lo + i * *step;
      const double scale = std::pow(10.0, 12 - std::ceil(std::log10(std::max(std::abs(v), 1e-300))));
      out.values.push_back(v == 0.0 ? 0.0 : std::round(v * scale) / scale);
    }
  } else {
    std::size_t p = 0;
    for (;;) {
      const auto q = spec.find(',', p);
      const std::string item = spec.substr(p, q == std::string::npos ? std::string::npos : q - p);
      const auto v = parse_double(item);
      if (!v) return Result<SweepSpec>::failure(sweep_error("value \"" + item + "\" is not a number"));
      out.values.push_back(*v);
      if (q == std::string::npos) break;
      p = q + 1;
    }
  }
  return out;
}

Result<rules::Thresholds> with_threshold(const rules::Thresholds& base, const std::string& group,
                                         const std::string& key, double value) {
  json j = json::parse(rules::thresholds_json(base));
  if (!j.contains(group) || !j[group].contains(key))
    return Result<rules::Thresholds>::failure(sweep_error("unknown threshold " + group + "." + key));
  j[group][key] = value;
  auto t = rules::load_thresholds_json(j.dump(), "--sweep");
  if (!t) {
    Diagnostic d = t.diagnostics().front();
    d.file.clear();
    d.field = "--sweep";
    d.message = group + "." + key + ": " + d.message;
    return Result<rules::Thresholds>::failure(d);
  }
  return t;
}

Result<SweepResult> run_sweep(const std::vector<TupleRecord>& tuples, const SweepSpec& spec,
                              const rules::Thresholds& base) {
  SweepResult out;
  out.group = spec.group;
  out.key = spec.key;
  out.base_value = value_of(base, spec.group, spec.key);
  for (const auto& t : tuples) (t.reference ? out.reference : out.counterfactual) += 1;
  for (double v : spec.values) {
    auto th = with_threshold(base, spec.group, spec.key, v);
    if (!th) return th.diagnostics();
    SweepPoint p;
    p.value = v;
    p.is_base = v == out.base_value;
    for (const auto& t : tuples) {
      const bool recorded = audited_label(t);
      const bool now = rules::executable_from(t.rules, *th);
      if (t.reference) {
        if (now != recorded) ++p.reference_flips;
        continue;
      }
      if (now) ++p.executable;
      if (now != recorded) {
        ++p.flips;
        (recorded ? p.to_non_executable : p.to_executable) += 1;
      }
    }
    out.points.push_back(p);
  }
  return out;
}

std::string sweep_table_text(const std::vector<SweepResult>& sweeps) {
  // Table 14 layout: Threshold | Value Flips | Value Flips | ...
  std::ostringstream os;
  std::size_t width = 9;
  std::size_t max_points = 0;
  for (const auto& s : sweeps) {
    width = std::max(width, s.group.size() + 1 + s.key.size());
    max_points = std::max(max_points, s.points.size());
  }
  auto pad = [](std::string s, std::size_t w) {
    if (s.size() < w) s += std::string(w - s.size(), ' ');
    return s;
  };
  os << pad("Threshold", width + 2);
  for (std::size_t i = 0; i < max_points; ++i) os << pad("Value", 10) << pad("Flips", 8);
  os << "\n";
  for (const auto& s : sweeps) {
    os << pad(s.group + "." + s.key, width + 2);
    for (const auto& p : s.points)
      os << pad(rules::format_number(p.value) + (p.is_base ? "*" : ""), 10) << pad(std::to_string(p.flips), 8);
    os << "\n";
  }
  os << "(* = value in use; flips = counterfactual labels that differ from the recorded ones, of "
     << (sweeps.empty() ? 0 : sweeps.front().counterfactual) << ")\n";
  for (const auto& s : sweeps) {
    os << s.group << "." << s.key << ":";
    for (const auto& p : s.points)
      os << " " << rules::format_number(p.value) << " -> " << p.to_non_executable << " exec->non, " << p.to_executable
         << " non->exec, " << p.executable << " executable, " << p.reference_flips << " reference flips;";
    os << "\n";
  }
  return os.str();
}

std::string sweep_json(const std::vector<SweepResult>& sweeps) {
  std::string s = "[";
  for (std::size_t i = 0; i < sweeps.size(); ++i) {
    const auto& w = sweeps[i];
    s += (i ? "," : "") + std::string("{\"threshold\":") + rules::json_string(w.group + "." + w.key) +
         ",\"base_value\":" + num_json(w.base_value) + ",\"counterfactual\":" + std::to_string(w.counterfactual) +
         ",\"reference\":" + std::to_string(w.reference) + ",\"points\":[";
    for (std::size_t k = 0; k < w.points.size(); ++k) {
      const auto& p = w.points[k];
      s += (k ? "," : "") + std::string("{\"value\":") + num_json(p.value) + ",\"is_base\":" +
           (p.is_base ? "true" : "false") + ",\"flips\":" + std::to_string(p.flips) +
           ",\"to_non_executable\":" + std::to_string(p.to_non_executable) +
           ",\"to_executable\":" + std::to_string(p.to_executable) + ",\"executable\":" + std::to_string(p.executable) +
           ",\"reference_flips\":" + std::to_string(p.reference_flips) + "}";
    }
    s += "]}";
  }
  return s + "]";
}

}  // namespace cf::core
