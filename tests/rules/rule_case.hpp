#pragma once
// Loads a data-driven rule case (tests/data/rules/<rule>/<case>.json): scene, candidate, intent, thresholds.

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include "cf/base/diagnostic.hpp"
#include "cf/io/native_scene.hpp"
#include "cf/io/native_trajectory.hpp"
#include "cf/rules/rule.hpp"
#include "cf/rules/serialize.hpp"

namespace cf::rules::test {

struct RuleCase {
  std::string name;  ///< "<rule>/<case>"
  nlohmann::json doc;
  cf::scene::Scene scene;
  cf::scene::Trajectory trajectory;
  CandidateIntent intent;
  Thresholds thresholds;
};

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + p.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline std::string join_diags(const std::vector<cf::Diagnostic>& ds) {
  std::string s;
  for (const auto& d : ds) s += cf::format_diagnostic(d) + "\n";
  return s;
}

inline RuleCase load_case(const std::filesystem::path& path) {
  RuleCase c;
  c.name = path.parent_path().filename().string() + "/" + path.stem().string();
  c.doc = nlohmann::json::parse(read_text(path));
  auto scene = cf::io::read_scene_json(c.doc.at("scene").dump(), c.name + ":scene");
  if (!scene) throw std::runtime_error("bad scene in " + c.name + ":\n" + join_diags(scene.diagnostics()));
  c.scene = std::move(scene).value();
  auto traj = cf::io::read_trajectory_json(c.doc.at("trajectory").dump(), c.name + ":trajectory");
  if (!traj) throw std::runtime_error("bad trajectory in " + c.name + ":\n" + join_diags(traj.diagnostics()));
  c.trajectory = cf::io::to_world_frame(traj.value(), c.scene);
  if (c.doc.contains("intent")) {
    const auto& in = c.doc["intent"];
    if (in.contains("target_lane_id")) c.intent.target_lane_id = in["target_lane_id"].get<std::string>();
    if (in.contains("reverse_allowed")) c.intent.reverse_allowed = in["reverse_allowed"].get<bool>();
    if (in.contains("route_lane_id")) c.intent.route_lane_id = in["route_lane_id"].get<std::string>();
  }
  if (c.doc.contains("thresholds")) {
    auto t = load_thresholds_json(c.doc["thresholds"].dump(), c.name + ":thresholds");
    if (!t) throw std::runtime_error("bad thresholds in " + c.name + ":\n" + join_diags(t.diagnostics()));
    c.thresholds = t.value();
  }
  return c;
}

/// All case files, sorted by path.
inline std::vector<std::filesystem::path> case_files() {
  std::vector<std::filesystem::path> out;
  const std::filesystem::path root = std::filesystem::path(CF_TEST_DATA_DIR) / "rules";
  for (const auto& e : std::filesystem::recursive_directory_iterator(root))
    if (e.is_regular_file() && e.path().extension() == ".json") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace cf::rules::test
