// Bindings: cfgen.Thresholds, cfgen.Scene (loading, facts, generate), scene lists, Bench2Drive clips.

#include "bindings.hpp"
#include "cf/core/generate.hpp"
#include "cf/io/native_scene.hpp"
#include "cf/rules/serialize.hpp"
#include "parallel.hpp"
#include "scene_loading.hpp"

namespace cf::python {
namespace {

using ScenePtr = std::shared_ptr<SceneHandle>;

std::shared_ptr<ThresholdSet> thresholds_from_json(const std::string& text, const std::string& name) {
  auto r = rules::load_thresholds_json(text, name);
  if (!r) throw DiagnosticsError(r.diagnostics());
  return std::const_pointer_cast<ThresholdSet>(make_thresholds(r.value(), ""));
}

void bind_thresholds(py::module_& m) {
  py::class_<ThresholdSet, std::shared_ptr<ThresholdSet>>(
      m, "Thresholds", "Rule thresholds (schemas/thresholds.schema.json); the default is the paper's values.")
      .def(py::init([] { return std::const_pointer_cast<ThresholdSet>(default_thresholds()); }))
      .def_static("load", [](const py::object& path) { return std::const_pointer_cast<ThresholdSet>(resolve_thresholds(path)); },
                  py::arg("path"), "Reads a thresholds JSON file (missing keys keep the paper defaults). Raises DiagnosticError.")
      .def_static("from_json", &thresholds_from_json, py::arg("text"), py::arg("name") = "<string>",
                  "Thresholds from JSON text; `name` labels the diagnostics.")
      .def("to_json", [](const ThresholdSet& t) { return rules::thresholds_json(t.values); },
           "Canonical JSON of every field (what tuples record).")
      .def_property_readonly("digest", [](const ThresholdSet& t) { return t.digest; },
                             "SHA-256 of to_json() (the tuples' thresholds_digest)")
      .def_property_readonly("file", [](const ThresholdSet& t) { return t.file; }, "The file read ('' for defaults/text)")
      .def("__repr__", [](const ThresholdSet& t) { return "<cfgen.Thresholds " + t.digest.substr(0, 12) + ">"; });
}

core::GeneratorOptions generator_options(const py::object& classes, bool all_classes, bool include_reference,
                                         const py::object& thresholds) {
  core::GeneratorOptions opt;
  opt.thresholds = resolve_thresholds(thresholds)->values;
  opt.all_classes = all_classes;
  opt.include_reference = include_reference;
  opt.tool_version = tool_version();
  if (classes.is_none()) return opt;
  std::vector<Diagnostic> bad;
  for (const auto& c : classes) {
    if (!py::isinstance<py::int_>(c) && !py::isinstance<py::str>(c))
      throw py::type_error("classes must be class ids (str) or numbers 1-30 (int)");
    const core::InstructionClass* cls = py::isinstance<py::int_>(c) ? core::find_class(c.cast<int>())
                                                                    : core::find_class(c.cast<std::string>());
    if (!cls) bad.push_back(argument_diagnostic("classes", "unknown class '" + py::str(c).cast<std::string>() + "' (see cfgen.library())"));
    else opt.classes.insert(std::string(cls->id));
  }
  if (!bad.empty()) throw DiagnosticsError(std::move(bad));
  return opt;
}

/// Lines -> Python: str, or dict via json.loads.
py::list tuple_objects(const std::vector<std::string>& lines, bool as_json) {
  py::list out;
  const py::object loads = py::module_::import("json").attr("loads");
  for (const auto& l : lines) out.append(as_json ? py::object(py::str(l)) : loads(l));
  return out;
}

std::vector<std::string> run_generator(const core::Generator& gen, const SceneHandle& s) {
  std::vector<std::string> lines;
  for (auto& t : gen.run(s.scene()).tuples) lines.push_back(std::move(t.json));
  return lines;
}

py::list generate_many(const std::vector<ScenePtr>& scenes, const py::object& classes, bool all_classes,
                       bool include_reference, const py::object& thresholds, bool as_json, int jobs) {
  const core::Generator gen(generator_options(classes, all_classes, include_reference, thresholds));
  std::vector<std::vector<std::string>> per_scene(scenes.size());
  {
    py::gil_scoped_release release;
    parallel_for(scenes.size(), resolve_jobs(jobs), [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) per_scene[i] = run_generator(gen, *scenes[i]);
    });
  }
  std::vector<std::string> all;
  for (auto& v : per_scene) all.insert(all.end(), std::make_move_iterator(v.begin()), std::make_move_iterator(v.end()));
  return tuple_objects(all, as_json);
}

py::tuple pose_tuple(const Pose2& p) { return py::make_tuple(p.position.x(), p.position.y(), p.yaw_rad); }

void bind_scene_class(py::module_& m) {
  py::class_<SceneHandle, ScenePtr>(m, "Scene", "One decision time of one ego (a cfgen.scene document).")
      .def_static("load", [](const py::object& path) {
        const std::string p = py::module_::import("os").attr("fspath")(path).cast<std::string>();
        py::gil_scoped_release release;
        return read_scene_files({p}, 1).front();
      }, py::arg("path"), "Reads a native scene file. Raises DiagnosticError (file:line:col: /pointer: message).")
      .def_static("from_json", &read_scene_text, py::arg("text"), py::arg("name") = "<string>",
                  "A scene from cfgen.scene JSON text; `name` labels the diagnostics.")
      .def_property_readonly("id", [](const SceneHandle& s) { return s.scene().id; })
      .def_property_readonly("source", [](const SceneHandle& s) { return s.scene().source; })
      .def_property_readonly("file", &SceneHandle::file, "The file it was read from ('' for text / converted logs)")
      .def_property_readonly("t0_us", [](const SceneHandle& s) { return s.scene().t0_us; })
      .def_property_readonly("ego_pose", [](const SceneHandle& s) { return pose_tuple(s.scene().ego.current().pose); },
                             "(x, y, yaw) of the ego reference point at t0, world frame")
      .def_property_readonly("ego_speed_mps", [](const SceneHandle& s) { return s.scene().ego.current().speed_mps; })
      .def_property_readonly("lane_ids", [](const SceneHandle& s) {
        std::vector<std::string> ids;
        for (const auto& l : s.scene().map.lanes) ids.push_back(l.id);
        return ids;
      })
      .def_property_readonly("agent_ids", [](const SceneHandle& s) {
        std::vector<std::string> ids;
        for (const auto& a : s.scene().agents) ids.push_back(a.id);
        return ids;
      })
      .def_property_readonly("sensors", [](const SceneHandle& s) {
        py::list out;
        for (const auto& r : s.scene().sensors) out.append(py::dict(py::arg("channel") = r.channel, py::arg("t_us") = r.t_us, py::arg("path") = r.path));
        return out;
      }, "Sensor references: dicts with channel, t_us, path")
      .def("to_json", [](const SceneHandle& s) { return io::write_scene_json(s.scene()); },
           "The scene as a cfgen.scene document (deterministic; what `cfgen convert` writes)")
      .def("generate", [](const ScenePtr& s, const py::object& classes, bool all_classes, bool include_reference,
                          const py::object& thresholds, bool as_json) {
        return generate_many({s}, classes, all_classes, include_reference, thresholds, as_json, 1);
      }, py::arg("classes") = py::none(), py::arg("all_classes") = false, py::arg("include_reference") = true,
         py::arg("thresholds") = py::none(), py::arg("as_json") = false,
         "Algorithm 1 on this scene: the tuples `cfgen generate` writes for it, as dicts (or, with as_json=True, "
         "the JSONL lines byte for byte). classes: ids or numbers 1-30 (--classes); all_classes: --all-classes; "
         "include_reference=False: --no-reference.")
      .def("class_executability", [](const SceneHandle& s, const py::object& thresholds) {
        const auto labels = s.class_labels(resolve_thresholds(thresholds));
        std::map<std::string, bool> out;
        for (const auto& [id, e] : labels->by_class) out[id] = e.executable;
        return out;
      }, py::arg("thresholds") = py::none(),
         "e* of every library class in this scene (cfgen generate --all-classes --no-reference), used by the reward's r_align")
      .def("__repr__", [](const SceneHandle& s) { return "<cfgen.Scene " + s.scene().id + ">"; });
}

}  // namespace

void bind_scene(py::module_& m) {
  bind_thresholds(m);
  bind_scene_class(m);
  m.def("_read_scene_files", [](const std::vector<std::string>& files, int jobs) {
    py::gil_scoped_release release;
    return read_scene_files(files, resolve_jobs(jobs));
  }, py::arg("files"), py::arg("jobs") = 0);
  m.def("load_bench2drive", [](const py::object& clips, const py::object& maps, const py::object& routes, int every,
                               double map_radius_m, bool allow_partial, bool strict, bool skip_invalid,
                               const py::object& map_cache) {
    const py::object fspath = py::module_::import("os").attr("fspath");
    auto paths = [&](const py::object& o) {
      std::vector<std::string> v;
      if (o.is_none()) return v;
      if (py::isinstance<py::str>(o) || py::isinstance(o, py::module_::import("os").attr("PathLike"))) return std::vector<std::string>{fspath(o).cast<std::string>()};
      for (const auto& x : o) v.push_back(fspath(x).cast<std::string>());
      return v;
    };
    Bench2DriveLoad o;
    o.clips = paths(clips);
    o.maps = paths(maps);
    if (!routes.is_none()) o.routes = fspath(routes).cast<std::string>();
    if (!map_cache.is_none()) o.map_cache = fspath(map_cache).cast<std::string>();
    o.every = every;
    o.map_radius_m = map_radius_m;
    o.allow_partial = allow_partial;
    o.strict = strict;
    o.skip_invalid = skip_invalid;
    py::gil_scoped_release release;
    return load_bench2drive(o);
  }, py::arg("clips"), py::arg("maps") = py::none(), py::arg("routes") = py::none(), py::arg("every") = 1,
     py::arg("map_radius_m") = 60.0, py::arg("allow_partial") = false, py::arg("strict") = false,
     py::arg("skip_invalid") = false, py::arg("map_cache") = py::none(),
     "Scenes from Bench2Drive clips (folders with anno/, or folders of clips) converted on the fly with the town "
     "map(s), exactly as `cfgen generate --bench2drive CLIP --map TOWN.xodr` converts them. Frames without the "
     "1.5 s history / 4.0 s future are skipped (allow_partial keeps them); bad frames raise DiagnosticError "
     "unless skip_invalid.");
  m.def("_generate", &generate_many, py::arg("scenes"), py::arg("classes") = py::none(), py::arg("all_classes") = false,
        py::arg("include_reference") = true, py::arg("thresholds") = py::none(), py::arg("as_json") = false,
        py::arg("jobs") = 0);
}

}  // namespace cf::python
