#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>

#include "cf/io/native_scene.hpp"
#include "cf/io/native_trajectory.hpp"

namespace sc = cf::scene;
using cf::io::read_trajectory_json;

namespace {

std::string data(const std::string& rel) { return std::string(CF_TEST_DATA_DIR) + "/" + rel; }

sc::Scene scene_with_ego_at(double x, double y, double yaw) {
  sc::Scene s;
  sc::EgoState st;
  st.pose.position = Eigen::Vector2d(x, y);
  st.pose.yaw_rad = yaw;
  s.ego.history.push_back(st);
  return s;
}

std::vector<std::string> problems(const std::string& text) {
  const auto r = read_trajectory_json(text, "t.json");
  EXPECT_FALSE(r.ok());
  std::vector<std::string> out;
  for (const auto& d : r.diagnostics()) out.push_back(cf::format_diagnostic(d));
  return out;
}

}  // namespace

TEST(ReadTrajectory, EgoFrameIsConvertedWithTheEgoPoseAtT0) {
  const sc::Scene scene = scene_with_ego_at(100.0, 50.0, std::numbers::pi / 2);
  const auto r = cf::io::read_trajectory_file(data("scenes/trajectory_ego.json"), scene);
  ASSERT_TRUE(r.ok()) << cf::format_diagnostic(r.diagnostics().front());
  ASSERT_EQ(r->size(), 3u);
  EXPECT_EQ(r->t_us, (std::vector<std::int64_t>{0, 500000, 1000000}));
  // Ego heading north: ego-frame forward (+x) is world +y, ego-frame left (+y) is world -x.
  EXPECT_NEAR(r->pose[1].position.x(), 100.0, 1e-12);
  EXPECT_NEAR(r->pose[1].position.y(), 55.0, 1e-12);
  EXPECT_NEAR(r->pose[2].position.x(), 99.0, 1e-12);
  EXPECT_NEAR(r->pose[2].position.y(), 60.0, 1e-12);
  EXPECT_NEAR(r->pose[2].yaw_rad, 0.2 + std::numbers::pi / 2, 1e-12);
  EXPECT_EQ(r->speed_mps, (std::vector<double>{10.0, 10.0, 10.0}));
}

TEST(ReadTrajectory, WorldFrameIsTakenAsIsAndYawIsWrapped) {
  const std::string text = R"({"format": "cfgen.trajectory", "version": 1, "t_us": [0, 100000],
    "poses": [[1.0, 2.0, 0.5], [2.0, 2.0, 4.0]], "speed_mps": [1.0, 1.0]})";
  const auto r = read_trajectory_json(text, "t.json");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->frame, cf::io::TrajectoryFrame::kWorld);
  const sc::Trajectory w = cf::io::to_world_frame(*r, scene_with_ego_at(7.0, 8.0, 1.0));
  EXPECT_EQ(w.pose[0].position, Eigen::Vector2d(1.0, 2.0));
  EXPECT_NEAR(w.pose[1].yaw_rad, 4.0 - 2 * std::numbers::pi, 1e-12);
}

TEST(ReadTrajectory, ReportsEveryProblemWithItsPosition) {
  const std::string text =
      "{\"format\": \"cfgen.trajectory\", \"version\": 1, \"frame\": \"map\",\n"
      " \"t_us\": [100000, 100000],\n"
      " \"poses\": [[0.0, 0.0, 0.0]],\n"
      " \"speed_mps\": [1.0, \"fast\"], \"extra\": 1}\n";
  EXPECT_EQ(problems(text),
            (std::vector<std::string>{
                "t.json:1:55: /frame: unknown frame \"map\" (expected one of: world, ego)",
                "t.json:2:11: /t_us/0: the first sample must be at t_us = 0 (t0), got 100000",
                "t.json:2:19: /t_us/1: timestamps must increase: t_us 100000 follows 100000",
                "t.json:3:11: /poses: expected 2 poses (one per t_us), got 1",
                "t.json:4:21: /speed_mps/1: expected number, got string",
                "t.json:4:30: /extra: unknown key \"extra\" (allowed: format, frame, poses, speed_mps, t_us, version)"}));
}

TEST(ReadTrajectory, RequiresFormatVersionAndArrays) {
  EXPECT_EQ(problems(R"({"format": "cfgen.scene", "t_us": [0]})"),
            (std::vector<std::string>{"t.json:1:1: /poses: missing required key \"poses\"",
                                      "t.json:1:1: /speed_mps: missing required key \"speed_mps\"",
                                      "t.json:1:1: /version: missing required key \"version\"",
                                      "t.json:1:12: /format: expected \"cfgen.trajectory\", got \"cfgen.scene\""}));
}

TEST(WriteTrajectory, RoundTrips) {
  sc::Trajectory t;
  t.push_back(0, {{1.0 / 3.0, -2.0}, 0.25}, 4.5);
  t.push_back(500000, {{2.0, -2.5}, -3.0}, 4.75);
  const std::string text = cf::io::write_trajectory_json(t);
  const auto r = read_trajectory_json(text, "w.json");
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->trajectory.t_us, t.t_us);
  EXPECT_EQ(r->trajectory.speed_mps, t.speed_mps);
  EXPECT_EQ(r->trajectory.pose[0].position, t.pose[0].position);  // bit-exact numbers
  EXPECT_EQ(r->trajectory.pose[1].yaw_rad, -3.0);
  EXPECT_EQ(cf::io::write_trajectory_json(r->trajectory), text);
}

TEST(TrajectorySchema, MatchesTheReadersKeyTable) {
  std::ifstream in(std::string(CF_REPO_DIR) + "/schemas/trajectory.schema.json");
  ASSERT_TRUE(in.good());
  const nlohmann::json schema = nlohmann::json::parse(in);
  std::set<std::string> props, required, keys, reader_required;
  for (auto it = schema["properties"].begin(); it != schema["properties"].end(); ++it) props.insert(it.key());
  for (const auto& r : schema["required"]) required.insert(r.get<std::string>());
  for (const auto& [k, req] : cf::io::native_trajectory_key_table().at("Trajectory")) {
    keys.insert(k);
    if (req) reader_required.insert(k);
  }
  EXPECT_EQ(props, keys);
  EXPECT_EQ(required, reader_required);
  EXPECT_EQ(schema["additionalProperties"], false);
  EXPECT_EQ(schema["properties"]["frame"]["default"], "world");
}
