// Bindings: Scene._check (batched rule checks, GIL released), Scene.rule_names, Scene.checked_trajectory.
#include <chrono>
#include <cmath>
#include <limits>

#include "bindings.hpp"
#include "parallel.hpp"

namespace cf::python {
namespace {

using ScenePtr = std::shared_ptr<SceneHandle>;

template <typename T>
py::array_t<T> new_array(std::vector<py::ssize_t> shape) {
  return py::array_t<T>(shape);
}

/// The earliest first-violation time of each row (NaN when no rule was violated).
py::array_t<double> earliest(const py::array_t<double>& fv, std::size_t n, std::size_t r) {
  auto out = new_array<double>({static_cast<py::ssize_t>(n)});
  const double* in = fv.data();
  double* o = out.mutable_data();
  for (std::size_t i = 0; i < n; ++i) {
    double t = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t j = 0; j < r; ++j)
      if (!std::isnan(in[i * r + j]) && (std::isnan(t) || in[i * r + j] < t)) t = in[i * r + j];
    o[i] = t;
  }
  return out;
}

py::dict check(const ScenePtr& s, const DoubleArray& paths, const DoubleArray& speeds,
               const std::optional<DoubleArray>& yaws, const py::object& thresholds, const py::object& target_lane,
               const py::object& rules, int jobs, bool track) {
  const CandidateBatch b = make_batch(paths, speeds, yaws, target_lane);
  validate_batch(b, s->scene());
  const auto t = track ? tracking_thresholds(resolve_thresholds(thresholds)) : resolve_thresholds(thresholds);
  const auto selectors = resolve_selectors(rules);
  std::shared_ptr<const CheckSetup> setup;
  {
    py::gil_scoped_release release;
    setup = s->setup(t, selectors);
  }
  const auto n = static_cast<py::ssize_t>(b.n), r = static_cast<py::ssize_t>(setup->rule_names.size());
  auto executable = new_array<bool>({n});
  auto verdict = new_array<std::int8_t>({n, r});
  auto measured = new_array<double>({n, r});
  auto threshold = new_array<double>({n, r});
  auto first = new_array<double>({n, r});
  BatchOutputs out;
  static_assert(sizeof(bool) == sizeof(std::uint8_t));
  out.executable = reinterpret_cast<std::uint8_t*>(executable.mutable_data());
  out.verdict = verdict.mutable_data();
  out.measured = measured.mutable_data();
  out.threshold = threshold.mutable_data();
  out.first_violation_s = first.mutable_data();
  py::object lateral = py::none(), longitudinal = py::none();
  if (track) {
    auto lat = new_array<double>({n}), lon = new_array<double>({n});
    out.tracking_lateral_error_m = lat.mutable_data();
    out.tracking_longitudinal_error_m = lon.mutable_data();
    lateral = lat;
    longitudinal = lon;
  }
  const unsigned threads = resolve_jobs(jobs);
  double seconds = 0.0;
  {
    py::gil_scoped_release release;
    const auto t0 = std::chrono::steady_clock::now();
    check_batch(s->scene(), *setup, b, out, threads, track);
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  py::dict d;
  d["rules"] = setup->rule_names;
  d["executable"] = executable;
  d["verdict"] = verdict;
  d["measured"] = measured;
  d["threshold"] = threshold;
  d["first_violation_s"] = first;
  d["earliest_violation_s"] = earliest(first, b.n, setup->rule_names.size());
  d["thresholds_digest"] = t->digest;
  d["check_seconds"] = seconds;
  d["jobs"] = threads;
  d["tracking_lateral_error_m"] = lateral;
  d["tracking_longitudinal_error_m"] = longitudinal;
  return d;
}

py::dict trajectory(const ScenePtr& s, const DoubleArray& path, const DoubleArray& speed,
                    const std::optional<DoubleArray>& yaw) {
  require_shape(path, {kTargets, 2}, "path");
  require_shape(speed, {kTargets}, "speed");
  if (yaw) require_shape(*yaw, {kTargets}, "yaw");
  CandidateBatch b;
  b.n = 1;
  b.paths = path.data();
  b.speeds = speed.data();
  b.yaws = yaw ? yaw->data() : nullptr;
  validate_batch(b, s->scene());
  const scene::Trajectory tr = checked_trajectory(s->scene(), candidate_at(b, 0));
  const auto m = static_cast<py::ssize_t>(tr.t_us.size());
  auto poses = new_array<double>({m, 3});
  auto speeds = new_array<double>({m});
  for (py::ssize_t k = 0; k < m; ++k) {
    poses.mutable_at(k, 0) = tr.pose[k].position.x();
    poses.mutable_at(k, 1) = tr.pose[k].position.y();
    poses.mutable_at(k, 2) = tr.pose[k].yaw_rad;
    speeds.mutable_at(k) = tr.speed_mps[k];
  }
  py::dict d;
  d["t_us"] = tr.t_us;
  d["poses"] = poses;
  d["speed_mps"] = speeds;
  return d;
}

}  // namespace

void bind_check(py::module_& m) {
  auto scene = py::reinterpret_borrow<py::class_<SceneHandle, ScenePtr>>(m.attr("Scene"));
  scene.def("_check", &check, py::arg("paths"), py::arg("speeds"), py::arg("yaws") = py::none(),
            py::arg("thresholds") = py::none(), py::arg("target_lane") = py::none(), py::arg("rules") = py::none(),
            py::arg("jobs") = 1, py::arg("track") = false);
  scene.def("rule_names", [](const ScenePtr& s, const py::object& thresholds, const py::object& rules) {
    return s->setup(resolve_thresholds(thresholds), resolve_selectors(rules))->rule_names;
  }, py::arg("thresholds") = py::none(), py::arg("rules") = py::none(),
     "Names of the rules scene.check runs (the registry's, in result-column order), for a rule selection.");
  scene.def("checked_trajectory", &trajectory, py::arg("path"), py::arg("speed"), py::arg("yaw") = py::none(),
            "The world-frame trajectory scene.check checks for one candidate (t = 0 .. 4 s: the ego at t0, then the "
            "8 targets): dict with t_us (list), poses (9, 3) [x, y, yaw], speed_mps (9,). yaw=None: path tangents.");
}

}  // namespace cf::python
