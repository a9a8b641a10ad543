// SceneHandle caches; see scene_handle.hpp.
#include "scene_handle.hpp"

#include "cf/core/audit.hpp"
#include "cf/core/generate.hpp"
#include "cf/rules/registry.hpp"
#include "cf/rules/serialize.hpp"

namespace cf::python {

DiagnosticsError::DiagnosticsError(std::vector<Diagnostic> diagnostics) : diagnostics_(std::move(diagnostics)) {
  for (const auto& d : diagnostics_) {
    if (!message_.empty()) message_ += '\n';
    message_ += format_diagnostic(d);
  }
  if (message_.empty()) message_ = "invalid input";
}

Diagnostic argument_diagnostic(std::string field, std::string message) {
  Diagnostic d;
  d.field = std::move(field);
  d.message = std::move(message);
  return d;
}

std::shared_ptr<const ThresholdSet> make_thresholds(rules::Thresholds t, std::string file) {
  auto s = std::make_shared<ThresholdSet>();
  s->digest = rules::thresholds_digest(t);
  s->values = std::move(t);
  s->file = std::move(file);
  return s;
}

std::shared_ptr<const ThresholdSet> default_thresholds() {
  static const std::shared_ptr<const ThresholdSet> d = make_thresholds(rules::Thresholds{}, "");
  return d;
}

std::string tool_version() { return std::string("cfgen ") + CF_VERSION; }

SceneHandle::SceneHandle(scene::Scene scene, std::string file)
    : scene_(std::make_shared<const scene::Scene>(std::move(scene))), file_(std::move(file)) {
  if (scene_->ego.history.empty())
    throw DiagnosticsError({argument_diagnostic("/ego/history", "scene " + scene_->id + ": the ego has no history")});
}

std::shared_ptr<const CheckSetup> SceneHandle::setup(const std::shared_ptr<const ThresholdSet>& t,
                                                     const std::vector<std::string>& selectors) const {
  std::string key = t->digest;
  for (const auto& s : selectors) key += "\n" + s;
  std::shared_ptr<const rules::SceneContext> geo;
  {
    std::lock_guard<std::mutex> lk(mu_);
    if (auto it = setups_.find(key); it != setups_.end()) return it->second;
    if (auto it = geo_.find(t->digest); it != geo_.end()) geo = it->second;
  }
  auto registry = rules::builtin_rules(t->values).select(selectors);
  if (!registry) throw DiagnosticsError(registry.diagnostics());
  // Built outside the lock (it can take milliseconds); a concurrent builder of the same key wins the race
  // harmlessly, both results are equal.
  if (!geo) geo = std::make_shared<const rules::SceneContext>(rules::SceneContext::build(*scene_, t->values));
  auto s = std::make_shared<CheckSetup>();
  s->thresholds = t;
  s->geo = geo;
  s->rule_names = registry->names();
  s->engine = std::make_shared<const rules::RuleEngine>(std::move(registry).value(), t->values);
  std::lock_guard<std::mutex> lk(mu_);
  geo_.emplace(t->digest, geo);
  return setups_.emplace(key, std::move(s)).first->second;
}

std::shared_ptr<const ClassLabels> SceneHandle::class_labels(const std::shared_ptr<const ThresholdSet>& t) const {
  {
    std::lock_guard<std::mutex> lk(mu_);
    if (auto it = class_labels_.find(t->digest); it != class_labels_.end()) return it->second;
  }
  core::GeneratorOptions opt;
  opt.thresholds = t->values;
  opt.all_classes = true;
  opt.include_reference = false;
  opt.tool_version = tool_version();
  const core::SceneTuples tuples = core::Generator(opt).run(*scene_);
  auto labels = std::make_shared<ClassLabels>();
  for (const auto& g : tuples.tuples) {
    auto rec = core::parse_tuple_line(g.json, "<generated>", 1);
    if (!rec) {
      std::string what = "cfgen: a generated tuple does not parse: ";
      what += format_diagnostic(rec.diagnostics().front());
      throw std::logic_error(what);
    }
    if (labels->route_prior.empty()) labels->route_prior = rec->route_prior;
    labels->by_class[g.class_id] = ClassLabels::Entry{g.executable, rec->side};
  }
  std::lock_guard<std::mutex> lk(mu_);
  return class_labels_.emplace(t->digest, std::move(labels)).first->second;
}

}  // namespace cf::python
