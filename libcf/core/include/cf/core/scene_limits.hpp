#pragma once
// cf::core::SceneLimits: size limits a scene must respect before it is labelled (issue 17, "Bad input"). The
// per-scene cost is near-linear in each size (docs/performance.md, "Scaling (issue 17)"), so a scene within
// the defaults is labelled in seconds at most; a larger one is refused with a diagnostic instead of running
// for minutes. `cfgen generate --max-*` sets them (0 = no limit).

#include <cstddef>
#include <string>
#include <vector>

#include "cf/base/diagnostic.hpp"
#include "cf/scene/scene.hpp"

namespace cf::core {

struct SceneLimits {
  /// Vertices of all drivable rings together (outer rings and holes), before the union.
  std::size_t max_drivable_vertices = 500'000;
  /// Vertices of any one ring or polyline of the map: a drivable ring, a lane centreline or boundary, a
  /// crosswalk, zone or stop line.
  std::size_t max_polygon_vertices = 200'000;
  std::size_t max_lanes = 20'000;
  std::size_t max_agents = 10'000;
};

/// One error diagnostic (file `file`, field the JSON pointer of the part, message naming the size, the limit
/// and the option that sets it) per limit the scene exceeds; empty when it is within all of them.
std::vector<Diagnostic> check_scene_limits(const cf::scene::Scene& scene, const SceneLimits& limits,
                                           const std::string& file);

}  // namespace cf::core
