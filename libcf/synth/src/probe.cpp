// Raw libsumo queries for tests (no conversion at all).
#include "cf/synth/probe.hpp"

#include <libsumo/libsumo.h>

#include <stdexcept>

namespace cf::synth::probe {
namespace {
void require_live() {
  if (!libsumo::Simulation::isLoaded()) throw std::runtime_error("cf::synth::probe: no SUMO simulation is running");
}
}  // namespace

std::vector<std::string> vehicle_ids() {
  require_live();
  return libsumo::Vehicle::getIDList();
}
std::vector<std::string> person_ids() {
  require_live();
  return libsumo::Person::getIDList();
}
RawAgent vehicle(const std::string& id) {
  require_live();
  const auto p = libsumo::Vehicle::getPosition(id);
  return RawAgent{p.x, p.y, libsumo::Vehicle::getAngle(id), libsumo::Vehicle::getSpeed(id),
                  libsumo::Vehicle::getLength(id), libsumo::Vehicle::getWidth(id)};
}
RawAgent person(const std::string& id) {
  require_live();
  const auto p = libsumo::Person::getPosition(id);
  return RawAgent{p.x, p.y, libsumo::Person::getAngle(id), libsumo::Person::getSpeed(id),
                  libsumo::Person::getLength(id), libsumo::Person::getWidth(id)};
}
std::vector<std::string> traffic_light_ids() {
  require_live();
  return libsumo::TrafficLight::getIDList();
}
std::string traffic_light_state(const std::string& tls_id) {
  require_live();
  return libsumo::TrafficLight::getRedYellowGreenState(tls_id);
}
std::vector<std::string> traffic_light_link_lanes(const std::string& tls_id) {
  require_live();
  std::vector<std::string> out;
  for (const auto& links : libsumo::TrafficLight::getControlledLinks(tls_id))
    out.push_back(links.empty() ? std::string() : links.front().fromLane);
  return out;
}
}  // namespace cf::synth::probe
