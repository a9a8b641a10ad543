#pragma once
// cf::python::SceneHandle: one loaded scene as the Python package holds it, with the per-scene work that
// several calls share (rule geometry, the rule engine, the executability of every library class) built once
// per thresholds and cached. Thread-safe: the caches are guarded, the scene itself is immutable.
//
// Library code (docs/python.md): no Python here, so that the batch checker and the reward can be benchmarked
// and used from C++; the bindings in bind_*.cpp only convert arguments.

#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "cf/base/diagnostic.hpp"
#include "cf/core/instruction_library.hpp"
#include "cf/rules/engine.hpp"
#include "cf/rules/scene_context.hpp"
#include "cf/rules/thresholds.hpp"
#include "cf/scene/scene.hpp"

namespace cf::python {

/// Bad input for a Python call: the diagnostics the CLI would print (file:line:col: /pointer: message).
/// The bindings turn it into cfgen.DiagnosticError.
class DiagnosticsError : public std::exception {
 public:
  explicit DiagnosticsError(std::vector<Diagnostic> diagnostics);
  const char* what() const noexcept override { return message_.c_str(); }
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
  std::string message_;  ///< every diagnostic, compiler-style, one per line
};

/// A diagnostic without a file position (argument errors): `field` names the argument, e.g. "paths[3]".
Diagnostic argument_diagnostic(std::string field, std::string message);

/// Thresholds with their digest (the cache key of everything built from them).
struct ThresholdSet {
  rules::Thresholds values;
  std::string digest;  ///< rules::thresholds_digest(values)
  std::string file;    ///< where they were read ("" = paper defaults or text)
};
std::shared_ptr<const ThresholdSet> default_thresholds();
std::shared_ptr<const ThresholdSet> make_thresholds(rules::Thresholds t, std::string file);

/// The rule engine and geometry for one (scene, thresholds, rule selection).
struct CheckSetup {
  std::shared_ptr<const ThresholdSet> thresholds;
  std::shared_ptr<const rules::SceneContext> geo;
  std::shared_ptr<const rules::RuleEngine> engine;
  std::vector<std::string> rule_names;  ///< the engine's rules, in result order (from the registry)
};

/// What the generator says about every library class in this scene (all classes forced): e* (the
/// class's candidate passes every rule; non-executable classes are normally rejected), the side the scene
/// gives side_from_scene classes, and the route prior in the ego frame (from the tuples).
struct ClassLabels {
  struct Entry {
    bool executable = false;
    std::optional<core::Side> side;
  };
  std::map<std::string, Entry, std::less<>> by_class;  ///< class id -> entry
  std::vector<Eigen::Vector2d> route_prior;            ///< ego frame, metres (may be empty)
};

class SceneHandle {
 public:
  SceneHandle(scene::Scene scene, std::string file);

  const scene::Scene& scene() const { return *scene_; }
  /// The file the scene was read from ("" for text or converted logs).
  const std::string& file() const { return file_; }

  /// Rule engine and geometry for `t` and the rule `selectors` (exact names or prefixes ending in '.',
  /// empty = every registered rule). Built once per (digest, selectors). Throws DiagnosticsError for a
  /// selector that matches no rule, cf::geometry::GeometryError for invalid scene geometry.
  std::shared_ptr<const CheckSetup> setup(const std::shared_ptr<const ThresholdSet>& t,
                                          const std::vector<std::string>& selectors) const;

  /// Every class's executability in this scene under `t` (cfgen generate --all-classes --no-reference),
  /// built once per digest.
  std::shared_ptr<const ClassLabels> class_labels(const std::shared_ptr<const ThresholdSet>& t) const;

 private:
  std::shared_ptr<const scene::Scene> scene_;
  std::string file_;
  mutable std::mutex mu_;
  mutable std::map<std::string, std::shared_ptr<const rules::SceneContext>> geo_;   ///< by digest
  mutable std::map<std::string, std::shared_ptr<const CheckSetup>> setups_;         ///< by digest + selectors
  mutable std::map<std::string, std::shared_ptr<const ClassLabels>> class_labels_;  ///< by digest
};

/// The tool version recorded in tuples ("cfgen X.Y.Z", the same as the CLI's).
std::string tool_version();

}  // namespace cf::python
