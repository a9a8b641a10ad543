// Label-quality counts over recorded tuples (`cfgen audit --quality`, docs/label-quality.md). The reading
// of a tuple is label-quality.py's, line for line: tests/cli/test_label_quality.py compares the numbers.
#include "cf/core/label_quality.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "cf/rules/serialize.hpp"

namespace cf::core {
namespace {

constexpr std::array<std::string_view, 4> kHoldClasses = {"stop", "stop_and_wait", "yield",
                                                          "follow_the_route_and_wait"};
constexpr const char* kBlockedLane = "traffic.blocked_lane";

double ratio(std::int64_t a, std::int64_t b) { return b ? static_cast<double>(a) / static_cast<double>(b) : 0.0; }

bool fails(const std::vector<rules::RuleResult>& results, std::string_view rule) {
  return std::any_of(results.begin(), results.end(),
                     [&](const rules::RuleResult& r) { return r.rule == rule && r.verdict == rules::Verdict::kFail; });
}

/// What one tuple contributes, decided once and counted into the totals and its group.
struct TupleFindings {
  bool expert = false;
  std::vector<std::string> expert_rules;  ///< non-empty = flagged
  bool rejected = false;
  bool unsafe = false;
  std::vector<std::string> fallback_rules;  ///< counted when unsafe
  bool hold = false;
  bool hold_blocked = false;
};

TupleFindings findings_of(const TupleRecord& t) {
  TupleFindings f;
  if (t.reference) {
    f.expert = true;
    f.expert_rules = failing_rule_names(t.rules);
  } else if (has_rejected_fallback(t)) {
    f.rejected = true;
    f.unsafe = fallback_unsafe(t);
    if (f.unsafe) f.fallback_rules = failing_rule_names(t.fallback_rules);
  }
  f.hold = is_stationary_hold(t);
  f.hold_blocked = f.hold && fails(t.rules, kBlockedLane);
  return f;
}

void count(QualityCounts& c, const TupleFindings& f) {
  ++c.tuples;
  if (f.expert) {
    ++c.experts;
    if (!f.expert_rules.empty()) ++c.experts_flagged;
    for (const auto& r : f.expert_rules) ++c.expert_rules[r];
  }
  if (f.rejected) {
    ++c.rejected;
    if (f.unsafe) ++c.unsafe_fallbacks;
    for (const auto& r : f.fallback_rules) ++c.fallback_rules[r];
  }
  if (f.hold) ++c.stationary_holds;
  if (f.hold_blocked) ++c.holds_rejected_by_blocked_lane;
}

void add_counts(QualityCounts& into, const QualityCounts& c) {
  into.tuples += c.tuples;
  into.experts += c.experts;
  into.experts_flagged += c.experts_flagged;
  into.rejected += c.rejected;
  into.unsafe_fallbacks += c.unsafe_fallbacks;
  into.stationary_holds += c.stationary_holds;
  into.holds_rejected_by_blocked_lane += c.holds_rejected_by_blocked_lane;
  for (const auto& [k, v] : c.expert_rules) into.expert_rules[k] += v;
  for (const auto& [k, v] : c.fallback_rules) into.fallback_rules[k] += v;
}

void add_fallback_failure(FallbackFailure& into, const FallbackFailure& f) {
  if (into.tuples == 0) {
    into = f;
    return;
  }
  into.tuples += f.tuples;
  into.measured_min = std::min(into.measured_min, f.measured_min);
  into.measured_max = std::max(into.measured_max, f.measured_max);
}

void record_scene(SceneQuality& s, const TupleRecord& t, const TupleFindings& f) {
  if (!f.expert_rules.empty()) {
    ++s.experts_flagged;
    for (const auto& r : t.rules) {
      if (r.verdict != rules::Verdict::kFail) continue;
      s.expert_failures.push_back({t.tuple_id, r.rule, r.measured, r.threshold, r.unit});
    }
  }
  if (f.unsafe) {
    ++s.unsafe_fallbacks;
    for (const auto& r : t.fallback_rules) {
      if (r.verdict != rules::Verdict::kFail) continue;
      add_fallback_failure(s.fallback_failures[r.rule], {1, r.measured, r.measured, r.threshold, r.unit});
    }
  }
  if (f.hold_blocked) ++s.holds_rejected_by_blocked_lane;
}

// --- formatting ----------------------------------------------------------------------------------------

std::string num(double v) { return std::isinf(v) ? (v > 0 ? "inf" : "-inf") : rules::format_number(v); }

std::string percent(std::int64_t a, std::int64_t b) {
  if (b == 0) return "0/0";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%lld/%lld (%.1f %%)", static_cast<long long>(a), static_cast<long long>(b),
                100.0 * ratio(a, b));
  return buf;
}

std::string pad(std::string s, std::size_t width) {
  if (s.size() < width) s += std::string(width - s.size(), ' ');
  return s;
}

// JSON is appended piece by piece (fixed key order; shortest round-trip numbers, non-finite as null).
void key(std::string& s, std::string_view k, bool first = false) {
  if (!first) s += ',';
  rules::append_json_string(s, k);
  s += ':';
}
void field(std::string& s, std::string_view k, std::int64_t v, bool first = false) {
  key(s, k, first);
  s += std::to_string(v);
}
void field(std::string& s, std::string_view k, double v) {
  key(s, k);
  rules::append_number(s, v);
}
void field(std::string& s, std::string_view k, const std::string& v) {
  key(s, k);
  rules::append_json_string(s, v);
}

void append_rule_counts(std::string& s, const std::map<std::string, std::int64_t>& m, std::int64_t denominator) {
  s += '{';
  bool first = true;
  for (const auto& [k, v] : m) {
    key(s, k, first);
    field(s += '{', "tuples", v, true);
    field(s, "rate", ratio(v, denominator));
    s += '}';
    first = false;
  }
  s += '}';
}

/// The counts' fields, without the enclosing braces.
void append_counts_fields(std::string& s, const QualityCounts& c) {
  field(s, "tuples", c.tuples, true);
  field(s, "scenes", c.scenes);
  field(s, "experts", c.experts);
  field(s, "experts_flagged", c.experts_flagged);
  field(s, "expert_flag_rate", c.expert_flag_rate());
  field(s, "scenes_with_flagged_expert", c.scenes_with_flagged_expert);
  field(s, "flagged_scene_rate", c.flagged_scene_rate());
  field(s, "rejected", c.rejected);
  field(s, "unsafe_fallbacks", c.unsafe_fallbacks);
  field(s, "unsafe_fallback_rate", c.unsafe_fallback_rate());
  field(s, "stationary_holds", c.stationary_holds);
  field(s, "holds_rejected_by_blocked_lane", c.holds_rejected_by_blocked_lane);
  key(s, "expert_rules");
  append_rule_counts(s, c.expert_rules, c.experts);
  key(s, "fallback_rules");
  append_rule_counts(s, c.fallback_rules, c.rejected);
}

void append_scene(std::string& s, const SceneQuality& q) {
  s += '{';
  key(s, "scene_id", true);
  rules::append_json_string(s, q.scene_id);
  field(s, "group", q.group);
  field(s, "experts_flagged", q.experts_flagged);
  field(s, "unsafe_fallbacks", q.unsafe_fallbacks);
  field(s, "holds_rejected_by_blocked_lane", q.holds_rejected_by_blocked_lane);
  key(s, "expert_failures");
  s += '[';
  for (std::size_t i = 0; i < q.expert_failures.size(); ++i) {
    const auto& e = q.expert_failures[i];
    if (i) s += ',';
    s += '{';
    key(s, "tuple_id", true);
    rules::append_json_string(s, e.tuple_id);
    field(s, "rule", e.rule);
    field(s, "measured", e.measured);
    field(s, "threshold", e.threshold);
    field(s, "unit", e.unit);
    s += '}';
  }
  s += ']';
  key(s, "fallback_failures");
  s += '{';
  bool first = true;
  for (const auto& [rule, f] : q.fallback_failures) {
    key(s, rule, first);
    field(s += '{', "tuples", f.tuples, true);
    field(s, "measured_min", f.measured_min);
    field(s, "measured_max", f.measured_max);
    field(s, "threshold", f.threshold);
    field(s, "unit", f.unit);
    s += '}';
    first = false;
  }
  s += "}}";
}

std::string measured_text(double v, const std::string& unit) { return num(v) + (unit.empty() ? "" : " " + unit); }

std::string scene_text(const SceneQuality& s) {
  std::ostringstream os;
  os << "  " << s.scene_id;
  if (!s.group.empty()) os << " (" << s.group << ")";
  os << ": " << s.experts_flagged << " flagged expert(s), " << s.unsafe_fallbacks << " unsafe fallback(s), "
     << s.holds_rejected_by_blocked_lane << " hold(s) rejected by " << kBlockedLane << "\n";
  for (const auto& e : s.expert_failures)
    os << "    expert " << e.rule << ": " << measured_text(e.measured, e.unit) << " (threshold "
       << measured_text(e.threshold, e.unit) << ")\n";
  for (const auto& [rule, f] : s.fallback_failures) {
    os << "    fallback " << rule << ": " << measured_text(f.measured_min, f.unit);
    if (f.measured_max != f.measured_min) os << " .. " << measured_text(f.measured_max, f.unit);
    os << " (threshold " << measured_text(f.threshold, f.unit) << ") in " << f.tuples << " tuple(s)\n";
  }
  return os.str();
}

std::string rule_table_text(const QualityCounts& c) {
  std::set<std::string> names;
  for (const auto& [k, v] : c.expert_rules) names.insert(k);
  for (const auto& [k, v] : c.fallback_rules) names.insert(k);
  std::ostringstream os;
  os << "  " << pad("rule", 28) << pad("experts flagged", 24) << "unsafe fallbacks\n";
  if (names.empty()) os << "  none\n";
  for (const auto& n : names) {
    auto e = c.expert_rules.find(n);
    auto f = c.fallback_rules.find(n);
    os << "  " << pad(n, 28) << pad(percent(e == c.expert_rules.end() ? 0 : e->second, c.experts), 24)
       << percent(f == c.fallback_rules.end() ? 0 : f->second, c.rejected) << "\n";
  }
  return os.str();
}

std::string group_table_text(const std::map<std::string, QualityCounts>& groups) {
  std::size_t width = 6;
  for (const auto& [g, c] : groups) width = std::max(width, g.size() + 2);
  std::ostringstream os;
  os << "  " << pad("group", width) << pad("scenes", 8) << pad("experts flagged", 24) << pad("unsafe fallbacks", 24)
     << "holds rejected by " << kBlockedLane << "\n";
  for (const auto& [g, c] : groups)
    os << "  " << pad(g.empty() ? "-" : g, width) << pad(std::to_string(c.scenes), 8)
       << pad(percent(c.experts_flagged, c.experts), 24) << pad(percent(c.unsafe_fallbacks, c.rejected), 24)
       << percent(c.holds_rejected_by_blocked_lane, c.stationary_holds) << "\n";
  return os.str();
}

}  // namespace

std::vector<std::string> failing_rule_names(const std::vector<rules::RuleResult>& results) {
  std::vector<std::string> out;
  for (const auto& r : results)
    if (r.verdict == rules::Verdict::kFail) out.push_back(r.rule);
  return out;
}

bool has_rejected_fallback(const TupleRecord& t) {
  return !t.reference && !t.executable && t.fallback_executable.has_value();
}

bool fallback_unsafe(const TupleRecord& t) {
  if (t.fallback_safe) return !*t.fallback_safe;
  return !failing_rule_names(t.fallback_rules).empty();
}

bool is_stationary_hold(const TupleRecord& t) {
  if (std::find(kHoldClasses.begin(), kHoldClasses.end(), t.class_id) == kHoldClasses.end()) return false;
  return std::all_of(t.candidate.speed.begin(), t.candidate.speed.end(),
                     [](double v) { return std::abs(v) < kStationarySpeedMps; });
}

double QualityCounts::expert_flag_rate() const { return ratio(experts_flagged, experts); }
double QualityCounts::unsafe_fallback_rate() const { return ratio(unsafe_fallbacks, rejected); }
double QualityCounts::flagged_scene_rate() const { return ratio(scenes_with_flagged_expert, scenes); }

void LabelQuality::add(const TupleRecord& t, const std::string& group) {
  const TupleFindings f = findings_of(t);
  QualityCounts& g = groups_[group];
  count(totals_, f);
  count(g, f);
  if (scenes_.insert(t.scene_id).second) ++totals_.scenes;
  if (group_scenes_.emplace(group, t.scene_id).second) ++g.scenes;
  if (!f.expert_rules.empty()) {
    if (flagged_scenes_.insert(t.scene_id).second) ++totals_.scenes_with_flagged_expert;
    if (group_flagged_scenes_.emplace(group, t.scene_id).second) ++g.scenes_with_flagged_expert;
  }
  if (f.expert_rules.empty() && !f.unsafe && !f.hold_blocked) return;
  auto [it, fresh] = findings_.try_emplace(t.scene_id);
  if (fresh) {
    it->second.scene_id = t.scene_id;
    it->second.group = group;
  }
  record_scene(it->second, t, f);
}

std::vector<Diagnostic> LabelQuality::add_line(std::string_view json_line, const std::string& file, int line,
                                               const std::string& group) {
  auto r = parse_tuple_line(json_line, file, line);
  if (!r) return r.diagnostics();
  add(*r, group);
  return {};
}

void LabelQuality::merge(const LabelQuality& other) {
  add_counts(totals_, other.totals_);
  for (const auto& [g, c] : other.groups_) add_counts(groups_[g], c);
  // Scene counts are distinct ids: recounted from the merged sets.
  scenes_.insert(other.scenes_.begin(), other.scenes_.end());
  group_scenes_.insert(other.group_scenes_.begin(), other.group_scenes_.end());
  flagged_scenes_.insert(other.flagged_scenes_.begin(), other.flagged_scenes_.end());
  group_flagged_scenes_.insert(other.group_flagged_scenes_.begin(), other.group_flagged_scenes_.end());
  totals_.scenes = static_cast<std::int64_t>(scenes_.size());
  totals_.scenes_with_flagged_expert = static_cast<std::int64_t>(flagged_scenes_.size());
  for (auto& [g, c] : groups_) c.scenes = c.scenes_with_flagged_expert = 0;
  for (const auto& [g, id] : group_scenes_) ++groups_[g].scenes;
  for (const auto& [g, id] : group_flagged_scenes_) ++groups_[g].scenes_with_flagged_expert;
  for (const auto& [id, s] : other.findings_) {
    auto [it, fresh] = findings_.try_emplace(id, s);
    if (fresh) continue;
    SceneQuality& m = it->second;
    m.experts_flagged += s.experts_flagged;
    m.unsafe_fallbacks += s.unsafe_fallbacks;
    m.holds_rejected_by_blocked_lane += s.holds_rejected_by_blocked_lane;
    m.expert_failures.insert(m.expert_failures.end(), s.expert_failures.begin(), s.expert_failures.end());
    for (const auto& [rule, f] : s.fallback_failures) add_fallback_failure(m.fallback_failures[rule], f);
  }
}

std::vector<const SceneQuality*> LabelQuality::worst_scenes() const {
  std::vector<const SceneQuality*> out;
  out.reserve(findings_.size());
  for (const auto& [id, s] : findings_) out.push_back(&s);
  std::stable_sort(out.begin(), out.end(), [](const SceneQuality* a, const SceneQuality* b) {
    if (a->score() != b->score()) return a->score() > b->score();
    return a->holds_rejected_by_blocked_lane > b->holds_rejected_by_blocked_lane;
  });  // ties keep the map's scene id order
  return out;
}

std::string LabelQuality::to_text(std::size_t max_scenes) const {
  const QualityCounts& c = totals_;
  std::ostringstream os;
  os << "label quality: " << c.tuples << " tuples, " << c.scenes << " scenes\n"
     << "experts flagged:  " << percent(c.experts_flagged, c.experts) << " of expert tuples; "
     << percent(c.scenes_with_flagged_expert, c.scenes) << " of scenes\n"
     << "unsafe fallbacks: " << percent(c.unsafe_fallbacks, c.rejected) << " of non-executable tuples\n"
     << "stationary holds rejected by " << kBlockedLane << ": " << percent(c.holds_rejected_by_blocked_lane, c.stationary_holds)
     << " of stationary holds\n"
     << "per rule:\n"
     << rule_table_text(c);
  if (groups_.size() > 1 || (groups_.size() == 1 && !groups_.begin()->first.empty()))
    os << "per group:\n" << group_table_text(groups_);
  const auto worst = worst_scenes();
  os << "worst scenes (flagged experts + unsafe fallbacks): " << worst.size() << " with findings\n";
  for (std::size_t i = 0; i < worst.size(); ++i) {
    if (max_scenes != 0 && i == max_scenes) {
      os << "  ... " << (worst.size() - i) << " more\n";
      break;
    }
    os << scene_text(*worst[i]);
  }
  return os.str();
}

std::string LabelQuality::to_json(std::size_t max_scenes) const {
  std::string s = "{";
  append_counts_fields(s, totals_);
  key(s, "groups");
  s += '{';
  bool first = true;
  for (const auto& [g, c] : groups_) {
    key(s, g, first);
    s += '{';
    append_counts_fields(s, c);
    s += '}';
    first = false;
  }
  s += '}';
  const auto worst = worst_scenes();
  const std::size_t listed = max_scenes == 0 ? worst.size() : std::min(max_scenes, worst.size());
  field(s, "scenes_with_findings", static_cast<std::int64_t>(worst.size()));
  field(s, "scenes_listed", static_cast<std::int64_t>(listed));
  key(s, "worst_scenes");
  s += '[';
  for (std::size_t i = 0; i < listed; ++i) {
    if (i) s += ',';
    append_scene(s, *worst[i]);
  }
  return s + "]}";
}

}  // namespace cf::core
