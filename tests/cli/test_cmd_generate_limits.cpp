// `cfgen generate` size limits (issue 17, "Bad input"): a huge but valid scene beyond a limit is refused with a
// diagnostic naming the file and what is too large, exit 1 and nothing written; with --skip-invalid it is
// skipped and counted under "scene too large" and the other scenes are labelled.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "cli_fixture.hpp"

namespace cf::cli::testing {
namespace {

/// examples/scenes/multi_lane_leader.json with its drivable area replaced by the 200 m x 40 m strip
/// sampled with `n` boundary vertices.
json strip_scene(int n) {
  json s = json::parse(slurp(repo("examples/scenes/multi_lane_leader.json")));
  json ring = json::array();
  const double per = 480.0;
  for (int k = 0; k < n; ++k) {
    const double d = per * k / n;
    if (d < 200) ring.push_back({-50 + d, -20.0});
    else if (d < 240) ring.push_back({150.0, -20 + (d - 200)});
    else if (d < 440) ring.push_back({150 - (d - 240), 20.0});
    else ring.push_back({-50.0, 20 - (d - 440)});
  }
  s["id"] = "strip" + std::to_string(n);
  s["map"]["drivable"] = json::array({{{"outer", ring}}});
  return s;
}

TEST(CmdGenerateLimits, SceneBeyondALimitIsRefusedWithTheDiagnosticAndNothingIsWritten) {
  Scratch dir("limits");
  const auto scene = dir / "strip8000.json";
  write_text(scene, strip_scene(8000).dump());
  const auto out = dir / "out.jsonl";
  const CliRun r = run_cfgen("generate " + scene.string() + " -o " + out.string() + " -q --max-drivable-vertices 5000");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find(scene.string() + ": /map/drivable: scene too large: the drivable area has 8000 vertices, more "
                                        "than the limit 5000 (--max-drivable-vertices)"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("1 scene(s) too large; nothing written"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  // Within the (default) limits the same scene is labelled: the 8,000-vertex strip no longer hangs.
  const CliRun ok = run_cfgen("generate " + scene.string() + " -o " + out.string() + " -q");
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_FALSE(read_jsonl(out).empty());
}

TEST(CmdGenerateLimits, HugeSceneBeyondTheDefaultAgentLimitIsSkippedAndCountedInABatch) {
  Scratch dir("limits_batch");
  json s = json::parse(slurp(repo("examples/scenes/multi_lane_leader.json")));
  const json proto = s["agents"][0];
  s["id"] = "crowd";
  s["agents"] = json::array();
  for (int i = 0; i < 10'001; ++i) {  // one more than the default --max-agents
    json a = proto;
    char id[16];
    std::snprintf(id, sizeof id, "a%05d", i);
    a["id"] = id;
    for (auto& p : a["trajectory"]["poses"]) p[1] = p[1].get<double>() + 100.0 + 0.01 * i;  // off the road, valid
    s["agents"].push_back(a);
  }
  const auto crowd = dir / "crowd.json";
  write_text(crowd, s.dump());
  const auto out = dir / "out.jsonl";
  const std::string inputs = crowd.string() + " " + repo("examples/scenes/red_light.json");
  const CliRun r = run_cfgen("generate " + inputs + " -o " + out.string() + " -q");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(crowd.string() + ": /agents: scene too large: the scene has 10001 agents, more than the limit "
                                        "10000 (--max-agents)"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(out));
  const CliRun skip = run_cfgen("generate " + inputs + " -o " + out.string() + " --json --skip-invalid");
  ASSERT_EQ(skip.exit_code, 0) << skip.err;
  const json sj = json::parse(skip.out);
  EXPECT_EQ(sj["scenes_read"], 1);
  EXPECT_EQ(sj["scenes_skipped"], 1);
  EXPECT_EQ(sj["skipped_by_reason"]["scene too large"], 1);
  for (const auto& t : read_jsonl(out)) EXPECT_EQ(t["scene_id"], "red_light");
}

}  // namespace
}  // namespace cf::cli::testing
