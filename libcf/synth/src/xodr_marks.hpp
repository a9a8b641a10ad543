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

}  // namespace cf::synth::detail
