#include "cf/scene/scene.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace cf::scene {
namespace {

std::size_t segment_index(const Trajectory& traj, std::int64_t t_us) {
  // Index i such that t_us[i] <= t < t_us[i+1] (clamped).
  auto it = std::upper_bound(traj.t_us.begin(), traj.t_us.end(), t_us);
  if (it == traj.t_us.begin()) return 0;
  std::size_t i = static_cast<std::size_t>(it - traj.t_us.begin()) - 1;
  return std::min(i, traj.size() - 1);
}

template <typename Vec, typename Id>
void sort_vec(Vec& v, Id id) {
  std::stable_sort(v.begin(), v.end(), [&](const auto& a, const auto& b) { return id(a) < id(b); });
}

template <typename Enum, std::size_t N>
std::optional<Enum> lookup(const std::array<std::pair<const char*, Enum>, N>& table, const std::string& s) {
  for (const auto& [name, value] : table)
    if (s == name) return value;
  return std::nullopt;
}
template <typename Enum, std::size_t N>
const char* name_of(const std::array<std::pair<const char*, Enum>, N>& table, Enum e) {
  for (const auto& [name, value] : table)
    if (value == e) return name;
  return "?";
}

constexpr std::array<std::pair<const char*, MarkingType>, 9> kMarkings{{
    {"none", MarkingType::kNone},
    {"dashed", MarkingType::kDashed},
    {"solid", MarkingType::kSolid},
    {"double_solid", MarkingType::kDoubleSolid},
    {"double_dashed", MarkingType::kDoubleDashed},
    {"solid_dashed", MarkingType::kSolidDashed},
    {"dashed_solid", MarkingType::kDashedSolid},
    {"botts_dots", MarkingType::kBottsDots},
    {"road_edge", MarkingType::kRoadEdge},
}};
constexpr std::array<std::pair<const char*, LaneType>, 8> kLaneTypes{{
    {"driving", LaneType::kDriving},
    {"shoulder", LaneType::kShoulder},
    {"parking", LaneType::kParking},
    {"bidirectional", LaneType::kBidirectional},
    {"biking", LaneType::kBiking},
    {"sidewalk", LaneType::kSidewalk},
    {"restricted", LaneType::kRestricted},
    {"other", LaneType::kOther},
}};
constexpr std::array<std::pair<const char*, ZoneKind>, 2> kZoneKinds{{
    {"junction", ZoneKind::kJunction},
    {"conflict", ZoneKind::kConflict},
}};
constexpr std::array<std::pair<const char*, SignalState>, 5> kSignalStates{{
    {"red", SignalState::kRed},
    {"yellow", SignalState::kYellow},
    {"green", SignalState::kGreen},
    {"off", SignalState::kOff},
    {"unknown", SignalState::kUnknown},
}};
constexpr std::array<std::pair<const char*, StopControl>, 3> kStopControls{{
    {"signal", StopControl::kSignal},
    {"stop_sign", StopControl::kStopSign},
    {"yield", StopControl::kYield},
}};
constexpr std::array<std::pair<const char*, AgentClass>, 4> kAgentClasses{{
    {"vehicle", AgentClass::kVehicle},
    {"pedestrian", AgentClass::kPedestrian},
    {"cyclist", AgentClass::kCyclist},
    {"static_obstacle", AgentClass::kStaticObstacle},
}};

}  // namespace

Pose2 interpolate_pose(const Trajectory& traj, std::int64_t t_us) {
  if (traj.empty()) throw std::invalid_argument("interpolate_pose: empty trajectory");
  if (t_us <= traj.t_us.front()) return traj.pose.front();
  if (t_us >= traj.t_us.back()) return traj.pose.back();
  const std::size_t i = segment_index(traj, t_us);
  const double a = static_cast<double>(t_us - traj.t_us[i]) / static_cast<double>(traj.t_us[i + 1] - traj.t_us[i]);
  const Pose2& p0 = traj.pose[i];
  const Pose2& p1 = traj.pose[i + 1];
  Pose2 out;
  out.position = p0.position + a * (p1.position - p0.position);
  out.yaw_rad = wrap_angle(p0.yaw_rad + a * wrap_angle(p1.yaw_rad - p0.yaw_rad));
  return out;
}

double interpolate_speed(const Trajectory& traj, std::int64_t t_us) {
  if (traj.empty()) throw std::invalid_argument("interpolate_speed: empty trajectory");
  if (t_us <= traj.t_us.front()) return traj.speed_mps.front();
  if (t_us >= traj.t_us.back()) return traj.speed_mps.back();
  const std::size_t i = segment_index(traj, t_us);
  const double a = static_cast<double>(t_us - traj.t_us[i]) / static_cast<double>(traj.t_us[i + 1] - traj.t_us[i]);
  return traj.speed_mps[i] + a * (traj.speed_mps[i + 1] - traj.speed_mps[i]);
}

SignalState Signal::state_at(std::int64_t t_us) const {
  SignalState s = SignalState::kUnknown;
  for (const auto& ph : states) {
    if (ph.t_us > t_us) break;
    s = ph.state;
  }
  return s;
}

const Lane* Map::find_lane(const std::string& id) const {
  auto it = std::lower_bound(lanes.begin(), lanes.end(), id, [](const Lane& l, const std::string& k) { return l.id < k; });
  if (it != lanes.end() && it->id == id) return &*it;
  for (const auto& l : lanes)  // tolerate unsorted maps
    if (l.id == id) return &l;
  return nullptr;
}

const Signal* Map::find_signal(const std::string& id) const {
  for (const auto& s : signals)
    if (s.id == id) return &s;
  return nullptr;
}

const Agent* Scene::find_agent(const std::string& id) const {
  for (const auto& a : agents)
    if (a.id == id) return &a;
  return nullptr;
}

Trajectory constant_velocity_prediction(const Pose2& pose, double speed_mps, std::int64_t horizon_us,
                                        std::int64_t step_us) {
  if (step_us <= 0) throw std::invalid_argument("constant_velocity_prediction: step_us must be > 0");
  Trajectory out;
  const Eigen::Vector2d dir(std::cos(pose.yaw_rad), std::sin(pose.yaw_rad));
  for (std::int64_t t = 0; t <= horizon_us; t += step_us) {
    Pose2 p = pose;
    p.position += dir * (speed_mps * us_to_seconds(t));
    out.push_back(t, p, speed_mps);
  }
  return out;
}

void sort_by_id(Scene& scene) {
  auto by_id = [](const auto& x) -> const std::string& { return x.id; };
  sort_vec(scene.map.lanes, by_id);
  sort_vec(scene.map.zones, by_id);
  sort_vec(scene.map.crosswalks, by_id);
  sort_vec(scene.map.stop_lines, by_id);
  sort_vec(scene.map.signals, by_id);
  sort_vec(scene.agents, by_id);
}

const char* to_string(MarkingType t) { return name_of(kMarkings, t); }
const char* to_string(LaneType t) { return name_of(kLaneTypes, t); }
const char* to_string(ZoneKind k) { return name_of(kZoneKinds, k); }
const char* to_string(SignalState s) { return name_of(kSignalStates, s); }
const char* to_string(StopControl c) { return name_of(kStopControls, c); }
const char* to_string(AgentClass c) { return name_of(kAgentClasses, c); }
std::optional<MarkingType> marking_type_from_string(const std::string& s) { return lookup(kMarkings, s); }
std::optional<LaneType> lane_type_from_string(const std::string& s) { return lookup(kLaneTypes, s); }
std::optional<ZoneKind> zone_kind_from_string(const std::string& s) { return lookup(kZoneKinds, s); }
std::optional<SignalState> signal_state_from_string(const std::string& s) { return lookup(kSignalStates, s); }
std::optional<StopControl> stop_control_from_string(const std::string& s) { return lookup(kStopControls, s); }
std::optional<AgentClass> agent_class_from_string(const std::string& s) { return lookup(kAgentClasses, s); }

}  // namespace cf::scene
