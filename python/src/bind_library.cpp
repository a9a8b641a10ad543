// Bindings: cfgen.library(), cfgen.find_class(), cfgen.normalize() (the tables of `cfgen library` and
// `cfgen normalize`).
#include "bindings.hpp"
#include "cf/core/instruction_library.hpp"
#include "cf/core/normalize.hpp"

namespace cf::python {
namespace {

using core::InstructionClass;

py::dict iac_dict(const core::IacLabels& l) {
  py::dict d;
  d["maneuver"] = std::string(core::to_string(l.maneuver));
  d["speed"] = std::string(core::to_string(l.speed));
  d["executable"] = l.executable;
  return d;
}

void bind_class(py::module_& m) {
  constexpr auto ref = py::return_value_policy::reference;
  py::class_<InstructionClass>(m, "InstructionClass", "One canonical class of the 30-class library (Table 2).")
      .def_readonly("number", &InstructionClass::number, "1..30, Table 2 order")
      .def_property_readonly("id", [](const InstructionClass& c) { return std::string(c.id); }, "stable snake_case id")
      .def_property_readonly("text", [](const InstructionClass& c) { return std::string(c.text); }, "canonical text")
      .def_property_readonly("group", [](const InstructionClass& c) { return std::string(core::to_string(c.group)); })
      .def_property_readonly("maneuver", [](const InstructionClass& c) { return std::string(core::to_string(c.maneuver)); })
      .def_property_readonly("modulation", [](const InstructionClass& c) { return std::string(core::to_string(c.modulation)); })
      .def_property_readonly("condition", [](const InstructionClass& c) { return std::string(core::to_string(c.condition)); })
      .def_readonly("side_from_scene", &InstructionClass::side_from_scene)
      .def_property_readonly("executable_class", &InstructionClass::is_executable_class,
                             "False for the 6 non-executable classes (group 4)")
      .def_property_readonly("iac", [](const InstructionClass& c) { return iac_dict(c.iac); },
                             "instruction-side IAC labels {maneuver, speed, executable} (Section 4.1)")
      .def_property_readonly("rationale", [](const InstructionClass& c) { return std::string(c.rationale); })
      .def("__repr__", [](const InstructionClass& c) { return "<cfgen.InstructionClass " + std::to_string(c.number) + " " + std::string(c.id) + ">"; });

  m.def("library", [] {
    std::vector<const InstructionClass*> v;
    for (const auto& c : core::instruction_library()) v.push_back(&c);
    return v;
  }, ref, "The 30 canonical classes in Table 2 order (what `cfgen library` lists).");
  m.def("find_class", [](const py::object& key) -> const InstructionClass* {
    if (py::isinstance<py::int_>(key)) return core::find_class(key.cast<int>());
    const std::string s = key.cast<std::string>();
    if (const auto* c = core::find_class(s)) return c;
    return core::find_class_by_text(s);
  }, ref, py::arg("key"), "A class by id, number (1-30) or exact canonical text; None when there is none.");
}

py::dict normalize_dict(const core::NormalizeResult& r) {
  py::dict d;
  d["status"] = std::string(core::to_string(r.status));
  d["class_id"] = r.cls ? py::object(py::str(std::string(r.cls->id))) : py::object(py::none());
  d["class_no"] = r.cls ? py::object(py::int_(r.cls->number)) : py::object(py::none());
  d["canonical_text"] = r.cls ? py::object(py::str(std::string(r.cls->text))) : py::object(py::none());
  d["side"] = r.side_hint ? py::object(py::str(std::string(core::to_string(*r.side_hint)))) : py::object(py::none());
  std::vector<std::string> cands(r.candidates.begin(), r.candidates.end());
  d["candidates"] = cands;
  d["normalized_text"] = r.normalized_text;
  d["rule"] = r.rule;
  d["explanation"] = r.explanation;
  return d;
}

}  // namespace

void bind_library(py::module_& m) {
  bind_class(m);
  m.def("_normalize", [](const std::vector<std::string>& texts) {
    std::vector<core::NormalizeResult> rs(texts.size());
    {
      py::gil_scoped_release release;
      for (std::size_t i = 0; i < texts.size(); ++i) rs[i] = core::normalize_instruction(texts[i]);
    }
    py::list out;
    for (const auto& r : rs) out.append(normalize_dict(r));
    return out;
  }, py::arg("texts"));
}

}  // namespace cf::python
