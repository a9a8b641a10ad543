#pragma once
// Shared helpers of the pybind11 bindings (bind_*.cpp): argument conversion only; the work is done by the
// Python-free code in scene_handle / batch_check / reward / scene_loading.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>
#include <vector>

#include "batch_check.hpp"
#include "scene_handle.hpp"

namespace cf::python {

namespace py = pybind11;

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

void bind_scene(py::module_& m);
void bind_check(py::module_& m);
void bind_library(py::module_& m);
void bind_reward(py::module_& m);

/// None -> paper defaults; a cfgen.Thresholds; or a path (str / os.PathLike) to a thresholds JSON file.
std::shared_ptr<const ThresholdSet> resolve_thresholds(const py::object& t);

/// Rule selectors from None / str / sequence of str.
std::vector<std::string> resolve_selectors(const py::object& rules);

/// Checks that `a` has exactly `shape` (-1 = any), else throws DiagnosticsError naming `name`.
void require_shape(const DoubleArray& a, const std::vector<py::ssize_t>& shape, const char* name);

/// The candidate arrays of scene.check / cfgen.reward: paths (N, 8, 2), speeds (N, 8), yaws None or (N, 8),
/// target_lane None / str / sequence of N (str or None). The arrays must stay alive while the batch is used.
CandidateBatch make_batch(const DoubleArray& paths, const DoubleArray& speeds, const std::optional<DoubleArray>& yaws,
                          const py::object& target_lane);

}  // namespace cf::python
