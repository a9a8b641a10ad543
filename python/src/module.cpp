// The extension module `cfgen._cfgen`: exception type, shared converters, and the bind_* registrations.
// The public package is cfgen/__init__.py, which re-exports these names (docs/python.md).
#include "bindings.hpp"

#include "cf/rules/serialize.hpp"

namespace cf::python {

std::shared_ptr<const ThresholdSet> resolve_thresholds(const py::object& t) {
  if (t.is_none()) return default_thresholds();
  if (py::isinstance<ThresholdSet>(t)) return t.cast<std::shared_ptr<ThresholdSet>>();
  const py::object os = py::module_::import("os");
  if (py::isinstance<py::str>(t) || py::isinstance(t, os.attr("PathLike"))) {
    const std::string path = os.attr("fspath")(t).cast<std::string>();
    auto r = rules::load_thresholds_file(path);
    if (!r) throw DiagnosticsError(r.diagnostics());
    return make_thresholds(r.value(), path);
  }
  throw py::type_error("thresholds must be None, a cfgen.Thresholds or a path to a thresholds JSON file");
}

std::vector<std::string> resolve_selectors(const py::object& rules) {
  if (rules.is_none()) return {};
  if (py::isinstance<py::str>(rules)) return {rules.cast<std::string>()};
  try {
    return rules.cast<std::vector<std::string>>();
  } catch (const py::cast_error&) {
    throw py::type_error("rules must be None, a rule selector or a sequence of selectors (str)");
  }
}

void require_shape(const DoubleArray& a, const std::vector<py::ssize_t>& shape, const char* name) {
  bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  for (std::size_t i = 0; ok && i < shape.size(); ++i) ok = shape[i] < 0 || a.shape(static_cast<py::ssize_t>(i)) == shape[i];
  if (ok) return;
  auto text = [](auto dims, std::size_t n) {
    std::string s = "(";
    for (std::size_t i = 0; i < n; ++i) s += (i ? ", " : "") + (dims[i] < 0 ? std::string("N") : std::to_string(dims[i]));
    return s + (n == 1 ? ",)" : ")");
  };
  std::vector<py::ssize_t> got(a.shape(), a.shape() + a.ndim());
  throw DiagnosticsError({argument_diagnostic(name, "expected an array of shape " + text(shape, shape.size()) +
                                                        ", got shape " + text(got, got.size()))});
}

CandidateBatch make_batch(const DoubleArray& paths, const DoubleArray& speeds, const std::optional<DoubleArray>& yaws,
                          const py::object& target_lane) {
  require_shape(paths, {-1, kTargets, 2}, "paths");
  const py::ssize_t n = paths.shape(0);
  require_shape(speeds, {n, kTargets}, "speeds");
  if (yaws) require_shape(*yaws, {n, kTargets}, "yaws");
  CandidateBatch b;
  b.n = static_cast<std::size_t>(n);
  b.paths = paths.data();
  b.speeds = speeds.data();
  b.yaws = yaws ? yaws->data() : nullptr;
  if (target_lane.is_none()) return b;
  if (py::isinstance<py::str>(target_lane)) {
    b.intents.resize(1);
    b.intents[0].target_lane_id = target_lane.cast<std::string>();
    return b;
  }
  std::vector<std::optional<std::string>> lanes;
  try {
    lanes = target_lane.cast<std::vector<std::optional<std::string>>>();
  } catch (const py::cast_error&) {
    throw py::type_error("target_lane must be None, a lane id or one lane id (or None) per candidate");
  }
  if (lanes.size() != b.n)
    throw DiagnosticsError({argument_diagnostic("target_lane", "expected one entry per candidate (" + std::to_string(b.n) +
                                                                  "), got " + std::to_string(lanes.size()))});
  b.intents.resize(b.n);
  for (std::size_t i = 0; i < b.n; ++i) b.intents[i].target_lane_id = lanes[i];
  return b;
}

namespace {

py::object diagnostic_object(const Diagnostic& d) { return py::cast(d); }

void bind_diagnostics(py::module_& m) {
  py::class_<Diagnostic>(m, "Diagnostic", "One problem in an input, as the CLI prints it (file:line:col: /pointer: message).")
      .def(py::init([](std::string file, int line, int column, std::string field, std::string message,
                       const std::string& severity) {
        Diagnostic d;
        d.file = std::move(file);
        d.line = line;
        d.column = column;
        d.field = std::move(field);
        d.message = std::move(message);
        if (severity == "warning") d.severity = Severity::kWarning;
        else if (severity == "note") d.severity = Severity::kNote;
        else if (severity != "error") throw py::value_error("severity must be 'error', 'warning' or 'note'");
        return d;
      }), py::arg("file") = "", py::arg("line") = 0, py::arg("column") = 0, py::arg("field") = "",
         py::arg("message") = "", py::arg("severity") = "error")
      .def_property_readonly("severity", [](const Diagnostic& d) {
        return d.severity == Severity::kError ? "error" : d.severity == Severity::kWarning ? "warning" : "note";
      }, "'error', 'warning' or 'note'")
      .def_readonly("file", &Diagnostic::file, "The file ('' when the problem is in an argument)")
      .def_readonly("line", &Diagnostic::line, "1-based line, 0 when unknown")
      .def_readonly("column", &Diagnostic::column, "1-based column, 0 when unknown")
      .def_readonly("field", &Diagnostic::field, "JSON pointer (/agents/3/pose) or the argument (paths[2][7][1])")
      .def_readonly("message", &Diagnostic::message)
      .def("__str__", [](const Diagnostic& d) { return format_diagnostic(d); })
      .def("__repr__", [](const Diagnostic& d) { return "<cfgen.Diagnostic " + format_diagnostic(d) + ">"; });

  static py::exception<DiagnosticsError> exc(m, "DiagnosticError", PyExc_ValueError);
  exc.doc() =
      "Bad input: `str(e)` is every diagnostic, one per line, exactly as the cfgen CLI prints them; "
      "`e.diagnostics` is the list of cfgen.Diagnostic.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const DiagnosticsError& e) {
      py::list ds;
      for (const auto& d : e.diagnostics()) ds.append(diagnostic_object(d));
      py::object inst = py::reinterpret_borrow<py::object>(exc.ptr())(py::str(e.what()));
      inst.attr("diagnostics") = ds;
      PyErr_SetObject(exc.ptr(), inst.ptr());
    }
  });
}

}  // namespace
}  // namespace cf::python

PYBIND11_MODULE(_cfgen, m) {
  using namespace cf::python;
  m.doc() = "cfgen's C++ core (rules, generator, normalisation, reward); use the `cfgen` package.";
  m.attr("__version__") = CF_VERSION;
  m.attr("TOOL_VERSION") = tool_version();
  bind_diagnostics(m);
  bind_library(m);
  bind_scene(m);
  bind_check(m);
  bind_reward(m);
}
