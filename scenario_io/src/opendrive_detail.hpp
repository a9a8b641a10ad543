#pragma once
// Private helpers shared by the OpenDRIVE parser, converter and cache.
#include <string>

#include "cf/io/opendrive.hpp"

namespace cf::io::detail {

/// Lateral positions (t, m) of the inner and outer border of a lane at s.
struct LaneBorders {
  double inner_t = 0.0;
  double outer_t = 0.0;
};
LaneBorders lane_borders(const odr::Road& road, std::size_t sec, int lane_id, double s_m);

/// s of a lane end (section start or end).
double end_s(const odr::Road& road, std::size_t sec, odr::ContactPoint end);

/// Largest boundary mismatch (m) between two linked lane ends (best pairing of their two border points).
double lane_end_gap(const OpenDriveMap& map, const odr::LaneEnd& a, const odr::LaneEnd& b);

}  // namespace cf::io::detail
