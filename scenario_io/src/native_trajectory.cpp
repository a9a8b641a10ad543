// Reader/writer of `cfgen.trajectory` files (docs/scene-format.md, "Trajectory files").
#include <cmath>

#include "cf/io/native_file.hpp"
#include "cf/io/native_trajectory.hpp"
#include "native_json.hpp"

namespace cf::io {

namespace {
using detail::child;
using detail::Collector;
using detail::Json;
namespace sc = cf::scene;
}  // namespace

const std::map<std::string, std::map<std::string, bool>>& native_trajectory_key_table() {
  static const detail::KeyTable table{
      {"Trajectory",
       {{"format", true}, {"version", true}, {"t_us", true}, {"poses", true}, {"speed_mps", true}, {"frame", false}}},
  };
  return table;
}

cf::Result<TrajectoryFile> read_trajectory_json(std::string_view text, const std::string& file_name) {
  Collector c(text, file_name, native_trajectory_key_table());
  const std::optional<Json> root = c.parse();
  if (!root) return c.finish();
  TrajectoryFile out;
  if (c.object(*root, "", "Trajectory")) {
    const Json& j = *root;
    if (const Json* f = Collector::member(j, "format"))
      if (auto v = c.string(*f, "/format"); v && *v != "cfgen.trajectory")
        c.error("/format", "expected \"cfgen.trajectory\", got " + Json(*v).dump());
    if (const Json* v = Collector::member(j, "version"))
      if (auto n = c.integer(*v, "/version"); n && *n != 1)
        c.error("/version", "unsupported version " + std::to_string(*n) + " (this reader supports version 1)");
    if (const Json* f = Collector::member(j, "frame")) {
      if (auto v = c.string(*f, "/frame")) {
        if (*v == "world")
          out.frame = TrajectoryFrame::kWorld;
        else if (*v == "ego")
          out.frame = TrajectoryFrame::kEgo;
        else
          c.error("/frame", "unknown frame " + Json(*v).dump() + " (expected one of: world, ego)");
      }
    }
    std::vector<std::optional<std::int64_t>> times;
    std::vector<Pose2> poses;
    std::vector<double> speeds;
    if (const Json* a = Collector::member(j, "t_us"); a && c.array(*a, "/t_us"))
      for (std::size_t k = 0; k < a->size(); ++k) times.push_back(c.integer((*a)[k], child("/t_us", k)));
    if (const Json* a = Collector::member(j, "poses"); a && c.array(*a, "/poses"))
      for (std::size_t k = 0; k < a->size(); ++k) poses.push_back(c.pose((*a)[k], child("/poses", k)).value_or(Pose2{}));
    if (const Json* a = Collector::member(j, "speed_mps"); a && c.array(*a, "/speed_mps"))
      for (std::size_t k = 0; k < a->size(); ++k)
        speeds.push_back(c.number((*a)[k], child("/speed_mps", k)).value_or(0.0));
    if (Collector::member(j, "t_us") && j["t_us"].is_array()) {
      if (times.empty())
        c.error("/t_us", "trajectory needs at least 1 sample");
      else if (times.front() && *times.front() != 0)
        c.error("/t_us/0", "the first sample must be at t_us = 0 (t0), got " + std::to_string(*times.front()));
    }
    for (std::size_t k = 1; k < times.size(); ++k)
      if (times[k] && times[k - 1] && *times[k] <= *times[k - 1])
        c.error(child("/t_us", k), "timestamps must increase: t_us " + std::to_string(*times[k]) + " follows " +
                                       std::to_string(*times[k - 1]));
    if (Collector::member(j, "poses") && j["poses"].is_array() && poses.size() != times.size())
      c.error("/poses", "expected " + std::to_string(times.size()) + " poses (one per t_us), got " +
                            std::to_string(poses.size()));
    if (Collector::member(j, "speed_mps") && j["speed_mps"].is_array() && speeds.size() != times.size())
      c.error("/speed_mps", "expected " + std::to_string(times.size()) + " speeds (one per t_us), got " +
                                std::to_string(speeds.size()));
    for (const auto& t : times) out.trajectory.t_us.push_back(t.value_or(0));
    out.trajectory.pose = std::move(poses);
    out.trajectory.speed_mps = std::move(speeds);
  }
  if (c.has_errors()) return c.finish();
  return out;
}

cf::scene::Trajectory to_world_frame(const TrajectoryFile& file, const cf::scene::Scene& scene) {
  if (file.frame == TrajectoryFrame::kWorld) return file.trajectory;
  const Pose2& origin = scene.ego.current().pose;
  const double c = std::cos(origin.yaw_rad), s = std::sin(origin.yaw_rad);
  sc::Trajectory out = file.trajectory;
  for (auto& p : out.pose) {
    const Eigen::Vector2d local = p.position;
    p.position = origin.position + Eigen::Vector2d(c * local.x() - s * local.y(), s * local.x() + c * local.y());
    p.yaw_rad = wrap_angle(p.yaw_rad + origin.yaw_rad);
  }
  return out;
}

cf::Result<cf::scene::Trajectory> read_trajectory_file(const std::string& path, const cf::scene::Scene& scene) {
  auto text = read_text_file(path);
  if (!text) return text.diagnostics();
  auto file = read_trajectory_json(*text, path);
  if (!file) return file.diagnostics();
  return to_world_frame(*file, scene);
}

std::string write_trajectory_json(const cf::scene::Trajectory& t) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  j["format"] = "cfgen.trajectory";
  j["version"] = 1;
  j["t_us"] = nlohmann::ordered_json::array();
  j["poses"] = nlohmann::ordered_json::array();
  j["speed_mps"] = nlohmann::ordered_json::array();
  for (std::size_t k = 0; k < t.size(); ++k) {
    j["t_us"].push_back(t.t_us[k]);
    j["poses"].push_back(detail::pose_json(t.pose[k]));
    j["speed_mps"].push_back(t.speed_mps[k]);
  }
  j["frame"] = "world";
  return detail::pretty(j);
}

}  // namespace cf::io
