// RuleResult -> JSON (fixed key order, shortest round-trip numbers, +inf as null).

#include "cf/rules/serialize.hpp"

namespace cf::rules {

void append_result_json(std::string& s, const RuleResult& r) {
  s.append("{\"rule\":");
  append_json_string(s, r.rule);
  s.append(",\"verdict\":");
  append_json_string(s, to_string(r.verdict));
  s.append(",\"measured\":");
  append_number(s, r.measured);
  s.append(",\"threshold\":");
  append_number(s, r.threshold);
  s.append(",\"unit\":");
  append_json_string(s, r.unit);
  s.append(",\"first_violation_us\":");
  if (r.first_violation_us) s.append(std::to_string(*r.first_violation_us));
  else s.append("null");
  s.append(",\"ids\":[");
  for (std::size_t i = 0; i < r.ids.size(); ++i) {
    if (i) s.push_back(',');
    append_json_string(s, r.ids[i]);
  }
  s.append("],\"detail\":");
  append_json_string(s, r.detail);
  s.append(",\"internal_error\":").append(r.internal_error ? "true" : "false");
  s.append(",\"evidence\":[");
  for (std::size_t i = 0; i < r.evidence.size(); ++i) {
    if (i) s.push_back(',');
    s.push_back('[');
    append_number(s, r.evidence[i].first);
    s.push_back(',');
    append_number(s, r.evidence[i].second);
    s.push_back(']');
  }
  s.push_back(']');
  if (!r.contacts.empty()) {  // only safety.clearance with a contact has them
    s.append(",\"contacts\":[");
    for (std::size_t i = 0; i < r.contacts.size(); ++i) {
      const auto& c = r.contacts[i];
      if (i) s.push_back(',');
      s.append("{\"agent\":");
      append_json_string(s, c.agent_id);
      s.append(",\"t_us\":").append(std::to_string(c.t_us));
      s.append(",\"type\":");
      append_json_string(s, c.type);
      s.append(",\"reactive\":").append(c.reactive ? "true" : "false");
      s.append(",\"at_fault\":").append(c.at_fault ? "true" : "false");
      s.push_back('}');
    }
    s.push_back(']');
  }
  s.push_back('}');
}

std::string result_json(const RuleResult& r) {
  std::string s;
  append_result_json(s, r);
  return s;
}

void append_results_json(std::string& s, const std::vector<RuleResult>& results) {
  s.push_back('[');
  for (std::size_t i = 0; i < results.size(); ++i) {
    if (i) s.push_back(',');
    append_result_json(s, results[i]);
  }
  s.push_back(']');
}

std::string results_json(const std::vector<RuleResult>& results) {
  std::string s;
  s.reserve(512 * results.size() + 2);
  append_results_json(s, results);
  return s;
}

}  // namespace cf::rules
