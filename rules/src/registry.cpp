// Registry: an explicit, name-ordered map of rules.

#include "cf/rules/registry.hpp"

#include <iterator>
#include <stdexcept>

namespace cf::rules {

void Registry::add(std::shared_ptr<const Rule> rule) {
  if (!rule) throw std::invalid_argument("Registry::add: null rule");
  std::string name(rule->name());
  if (name.empty()) throw std::invalid_argument("Registry::add: rule with an empty name");
  if (rules_.count(name) != 0) throw std::invalid_argument("Registry::add: duplicate rule '" + name + "'");
  const auto it = rules_.emplace(std::move(name), std::move(rule)).first;
  ordered_.insert(ordered_.begin() + std::distance(rules_.begin(), it), it->second);
}

bool Registry::contains(std::string_view name) const { return rules_.find(name) != rules_.end(); }

std::vector<std::string> Registry::names() const {
  std::vector<std::string> out;
  for (const auto& [name, rule] : rules_) out.push_back(name);
  return out;
}

cf::Result<Registry> Registry::select(const std::vector<std::string>& selectors) const {
  if (selectors.empty()) return *this;
  Registry out;
  std::vector<cf::Diagnostic> errors;
  for (const auto& sel : selectors) {
    bool matched = false;
    for (const auto& [name, rule] : rules_) {
      const bool hit = sel.empty() ? false
                       : sel.back() == '.' ? name.compare(0, sel.size(), sel) == 0
                                           : name == sel;
      if (!hit) continue;
      matched = true;
      if (!out.contains(name)) out.add(rule);
    }
    if (!matched) {
      cf::Diagnostic d;
      d.field = "--rules";
      d.message = "unknown rule or prefix '" + sel + "' (rules: ";
      bool first = true;
      for (const auto& [name, rule] : rules_) {
        d.message += (first ? "" : ", ") + name;
        first = false;
      }
      d.message += ")";
      errors.push_back(std::move(d));
    }
  }
  if (!errors.empty()) return errors;
  return out;
}

}  // namespace cf::rules
