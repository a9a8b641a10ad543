#pragma once
// Joins the road marks of the source .xodr onto the lanes of its netconvert import (see xodr_marks.cpp).
#include <string>

#include "cf/base/result.hpp"
#include "map_builder.hpp"

namespace cf::synth::detail {

/// Sets the left/right marking of every non-internal lane of `pm` that has an OpenDRIVE origId and a
/// matching lane in `xodr_path` (read with cfgen's OpenDRIVE reader). Returns how many lanes were joined;
/// diagnostics (prefixed with `label`) when the .xodr cannot be read.
cf::Result<int> join_opendrive_markings(PreparedMap& pm, const std::string& xodr_path, const std::string& label);

/// netconvert 1.15 imports no lane-change restriction from OpenDRIVE road marks, so SUMO's cars change lanes
/// across solid lines. Writes the restrictions the joined markings imply into the SUMO network file at
/// `net_path` (a netconvert output of the work directory): every non-internal lane of `pm` whose left (right)
/// marking forbids crossing from its side (`scene::crossing_forbidden`) gets `changeLeft` (`changeRight`) =
/// "emergency" (only emergency vehicles may cross, as traffic law allows them). Returns the number of lane
/// sides restricted; a diagnostic naming `net_path` when the file cannot be read or written.
cf::Result<int> write_lane_change_restrictions(const PreparedMap& pm, const std::string& net_path);

}  // namespace cf::synth::detail
