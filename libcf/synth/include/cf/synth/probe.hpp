#pragma once
// cf::synth::probe — raw libsumo values, straight from the running simulation, without any conversion.
// Only valid inside `SynthOptions::on_step` (the simulation is live); otherwise they throw
// std::runtime_error. Meant for tests that compare converted scenes with what SUMO reports.

#include <string>
#include <vector>

namespace cf::synth::probe {

/// What libsumo reports for a vehicle or person: front-bumper midpoint (m, SUMO x/y), compass angle
/// (degrees, 0 = north, clockwise), speed (m/s) and the type's length/width (m).
struct RawAgent {
  double x_m = 0, y_m = 0, angle_deg = 0, speed_mps = 0, length_m = 0, width_m = 0;
};

std::vector<std::string> vehicle_ids();
std::vector<std::string> person_ids();
RawAgent vehicle(const std::string& id);
RawAgent person(const std::string& id);

std::vector<std::string> traffic_light_ids();
/// The current state string (one character per link index).
std::string traffic_light_state(const std::string& tls_id);
/// Incoming lane of each link index of a traffic light ("" when a link index has no link).
std::vector<std::string> traffic_light_link_lanes(const std::string& tls_id);

}  // namespace cf::synth::probe
