// Bindings: cfgen.RewardWeights and the reward of eq. 20 (reward.hpp; Python wrapper cfgen.reward).
#include "bindings.hpp"
#include "parallel.hpp"
#include "reward.hpp"

namespace cf::python {
namespace {

using ScenePtr = std::shared_ptr<SceneHandle>;

void bind_weights(py::module_& m) {
  using W = RewardWeights;
  py::class_<W> c(m, "RewardWeights",
                  "Every weight and bound of cfgen.reward (docs/python.md, 'The reward'). "
                  "RewardWeights(eta_unsafe=2.0, ...) sets fields by keyword; unknown names are a TypeError.");
  c.def(py::init([](const py::kwargs& kw) {
    auto w = std::make_unique<W>();
    py::object view = py::cast(w.get(), py::return_value_policy::reference);
    for (const auto& [k, v] : kw) {
      const std::string name = k.cast<std::string>();
      if (name.empty() || name[0] == '_' || !py::hasattr(view, name.c_str()))
        throw py::type_error("RewardWeights: unknown field '" + name + "'");
      py::setattr(view, name.c_str(), v);
    }
    return w;
  }));
  c.def_readwrite("w_progress", &W::w_progress, "r_drive weight of route progress")
      .def_readwrite("w_collision", &W::w_collision, "r_drive weight of collision avoidance (collision-prefix rules)")
      .def_readwrite("w_comfort", &W::w_comfort, "r_drive weight of comfort")
      .def_readwrite("w_rules", &W::w_rules, "r_drive weight of traffic-rule/map/route compliance (the other rules)")
      .def_readwrite("eta_align", &W::eta_align, "eq. 20 eta_align")
      .def_readwrite("eta_fmt", &W::eta_fmt, "eq. 20 eta_fmt")
      .def_readwrite("eta_unsafe", &W::eta_unsafe, "eq. 20 eta_unsafe")
      .def_readwrite("fmt_exact", &W::fmt_exact, "r_fmt of a canonical text")
      .def_readwrite("fmt_normalized", &W::fmt_normalized, "r_fmt of a text that normalises to one class")
      .def_readwrite("progress_min_speed_mps", &W::progress_min_speed_mps,
                     "progress reference distance = 4 s * max(v0, this)")
      .def_readwrite("max_accel_mps2", &W::max_accel_mps2)
      .def_readwrite("max_decel_mps2", &W::max_decel_mps2)
      .def_readwrite("max_abs_jerk_mps3", &W::max_abs_jerk_mps3)
      .def_readwrite("max_lateral_accel_mps2", &W::max_lateral_accel_mps2)
      .def_readwrite("collision_prefixes", &W::collision_prefixes, "rule-name prefixes that count as collision rules")
      .def_readwrite("lateral_from_route", &W::lateral_from_route, "dy_T against the route prior (as cfgen eval)")
      .def_property("delta_y", [](const W& w) { return w.labels.lateral_change_threshold_m; },
                    [](W& w, double v) { w.labels.lateral_change_threshold_m = v; }, "Section 4.1 delta_y (m)")
      .def_property("delta_u", [](const W& w) { return w.labels.speed_change_threshold_mps; },
                    [](W& w, double v) { w.labels.speed_change_threshold_mps = v; }, "Section 4.1 delta_u (m/s)")
      .def_property("v_stop", [](const W& w) { return w.labels.stop_speed_threshold_mps; },
                    [](W& w, double v) { w.labels.stop_speed_threshold_mps = v; }, "Section 4.1 v_stop (m/s)")
      .def_property("gamma", [](const W& w) { return w.labels.executability_threshold; },
                    [](W& w, double v) { w.labels.executability_threshold = v; }, "executability threshold gamma")
      .def("validate", &validate_weights, "Raises DiagnosticError for negative weights or out-of-range thresholds.");
}

template <typename T>
py::array_t<T> vec(std::size_t n) {
  return py::array_t<T>({static_cast<py::ssize_t>(n)});
}

py::dict reward(const ScenePtr& s, const std::vector<std::string>& texts, const DoubleArray& paths,
                const DoubleArray& speeds, const DoubleArray& scores, const RewardWeights& w,
                const std::optional<DoubleArray>& yaws, const py::object& thresholds, const py::object& target_lane,
                int jobs) {
  const CandidateBatch b = make_batch(paths, speeds, yaws, target_lane);
  require_shape(scores, {static_cast<py::ssize_t>(b.n)}, "exec_scores");
  if (texts.size() != b.n)
    throw DiagnosticsError({argument_diagnostic("texts", "expected " + std::to_string(b.n) + " texts (one per path), got " +
                                                             std::to_string(texts.size()))});
  validate_batch(b, s->scene());
  const auto t = resolve_thresholds(thresholds);
  const std::size_t n = b.n;
  auto total = vec<double>(n), drive = vec<double>(n), align = vec<double>(n), fmt = vec<double>(n),
       unsafe = vec<double>(n), progress = vec<double>(n), collision = vec<double>(n), comfort = vec<double>(n),
       rules = vec<double>(n);
  auto accepted = vec<bool>(n), rules_exec = vec<bool>(n), man = vec<bool>(n), spd = vec<bool>(n), exe = vec<bool>(n);
  auto status = vec<std::int8_t>(n);
  std::vector<std::string> class_id;
  auto u8 = [](py::array_t<bool>& a) { return reinterpret_cast<std::uint8_t*>(a.mutable_data()); };
  RewardOutputs out{total.mutable_data(), drive.mutable_data(), align.mutable_data(), fmt.mutable_data(),
                    unsafe.mutable_data(), progress.mutable_data(), collision.mutable_data(), comfort.mutable_data(),
                    rules.mutable_data(), u8(accepted), u8(rules_exec), u8(man), u8(spd), u8(exe),
                    status.mutable_data(), &class_id};
  {
    py::gil_scoped_release release;
    const auto setup = s->setup(t, {});
    const auto labels = s->class_labels(t);
    compute_reward(s->scene(), *setup, *labels, texts, b, scores.data(), w, out, resolve_jobs(jobs));
  }
  py::dict d;
  d["total"] = total;
  d["r_drive"] = drive;
  d["r_align"] = align;
  d["r_fmt"] = fmt;
  d["r_unsafe"] = unsafe;
  d["progress"] = progress;
  d["collision"] = collision;
  d["comfort"] = comfort;
  d["rule_compliance"] = rules;
  d["accepted"] = accepted;
  d["rules_executable"] = rules_exec;
  d["maneuver_agree"] = man;
  d["speed_agree"] = spd;
  d["executability_agree"] = exe;
  py::list st;
  for (std::size_t i = 0; i < n; ++i) st.append(std::string(core::to_string(static_cast<core::NormalizeStatus>(status.at(i)))));
  d["status"] = st;
  py::list ids;
  for (const auto& c : class_id) ids.append(c.empty() ? py::object(py::none()) : py::object(py::str(c)));
  d["class_id"] = ids;
  return d;
}

}  // namespace

void bind_reward(py::module_& m) {
  bind_weights(m);
  m.def("_reward", &reward, py::arg("scene"), py::arg("texts"), py::arg("paths"), py::arg("speeds"),
        py::arg("exec_scores"), py::arg("weights"), py::arg("yaws") = py::none(), py::arg("thresholds") = py::none(),
        py::arg("target_lane") = py::none(), py::arg("jobs") = 1);
}

}  // namespace cf::python
