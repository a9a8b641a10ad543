// Property (issue 16, point 5): labels and measured values do not depend on where a scene lies. Every example
// scene, every native scene under tests/data (standalone scene files and the scenes of the rule cases) and,
// when the environment names a directory of them (CF_INVARIANCE_SCENE_DIR, filled by `cfgen synth` in a ctest
// fixture), synthesised SUMO scenes are moved by seeded random rigid motions (rotations, translations,
// UTM-like offsets of ~5e5 m / 4.3e6 m); Algorithm 1 must give the same tuples with identical verdicts and
// measurements within 1e-6 m (1e-9 s, 1e-6 rad, 1e-6 m/s).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cf/core/generate.hpp"
#include "cf/io/native_scene.hpp"
#include "cf/scene/transform.hpp"

namespace cf::core {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct NamedScene {
  std::string name;
  scene::Scene scene;
};

void add_scene_text(const std::string& text, const std::string& name, std::vector<NamedScene>& out) {
  auto r = io::read_scene_json(text, name);
  if (r) out.push_back({name, std::move(r).value()});
}

std::vector<NamedScene> corpus() {
  std::vector<NamedScene> out;
  std::vector<fs::path> files;
  for (const auto& dir : {fs::path(CF_REPO_DIR) / "examples/scenes", fs::path(CF_TEST_DATA_DIR)})
    for (const auto& e : fs::recursive_directory_iterator(dir))
      if (e.is_regular_file() && e.path().extension() == ".json" && e.path().string().find("/bad/") == std::string::npos)
        files.push_back(e.path());
  if (const char* extra = std::getenv("CF_INVARIANCE_SCENE_DIR"); extra && fs::is_directory(extra))
    for (const auto& e : fs::recursive_directory_iterator(extra))
      if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    std::ifstream in(f);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    json j = json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.is_object()) continue;
    if (j.value("format", "") == "cfgen.scene") add_scene_text(text, f.string(), out);
    else if (j.contains("scene") && j["scene"].is_object())  // a rule case: its minimal scene
      add_scene_text(j["scene"].dump(), f.string() + "#/scene", out);
  }
  return out;
}

/// Seeded uniform double in [lo, hi) (our own mapping of the engine output).
double uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
}

int g_planner_differences = 0;

double tolerance_for(const std::string& unit) {
  // Headings derived from coordinates near 4.3e6 m (ulp 9e-10 m) over metre-scale steps carry ~1e-9 rad of
  // rounding: angles get the length tolerance (1e-6 rad = 1e-6 m over 1 m).
  // Accelerations and the kinematics/comfort ratios are (second and third) differences of such coordinates over
  // 0.5 s: the same 1e-6.
  if (unit == "m" || unit == "m/s" || unit == "rad" || unit == "m/s^2" || unit == "ratio") return 1e-6;
  return 1e-9;  // s
}

/// Compares the tuples of two runs; returns the differences, one line each.
std::vector<std::string> compare(const SceneTuples& a, const SceneTuples& b) {
  std::vector<std::string> diffs;
  if (a.tuples.size() != b.tuples.size()) return {"tuple count " + std::to_string(a.tuples.size()) + " vs " + std::to_string(b.tuples.size())};
  auto cmp_rules = [&](const json& ra, const json& rb, const std::string& where) {
    if (ra.size() != rb.size()) {
      diffs.push_back(where + ": rule count");
      return;
    }
    for (std::size_t i = 0; i < ra.size(); ++i) {
      const std::string rule = ra[i]["rule"];
      if (ra[i]["verdict"] != rb[i]["verdict"])
        diffs.push_back(where + " " + rule + ": verdict " + ra[i]["verdict"].dump() + " vs " + rb[i]["verdict"].dump() +
                        " (measured " + ra[i]["measured"].dump() + " vs " + rb[i]["measured"].dump() + ")");
      const json &ma = ra[i]["measured"], &mb = rb[i]["measured"];
      if (ma.is_null() != mb.is_null() ||
          (!ma.is_null() && !(std::abs(ma.get<double>() - mb.get<double>()) <= tolerance_for(ra[i]["unit"]))))
        diffs.push_back(where + " " + rule + ": measured " + ma.dump() + " vs " + mb.dump());
    }
  };
  auto same_targets = [](const json& x, const json& y) {
    for (const char* key : {"path", "speed", "yaw"}) {
      const json fx = x[key].flatten(), fy = y[key].flatten();
      if (fx.size() != fy.size()) return false;
      for (auto it = fx.begin(); it != fx.end(); ++it)
        if (!(std::abs(it->get<double>() - fy[it.key()].get<double>()) <= 1e-6)) return false;
    }
    return true;
  };
  for (std::size_t t = 0; t < a.tuples.size(); ++t) {
    const json ja = json::parse(a.tuples[t].json), jb = json::parse(b.tuples[t].json);
    const std::string id = ja["tuple_id"];
    if (!same_targets(ja["candidate"], jb["candidate"])) {
      // The planner built another candidate in the moved frame (libcf/core; reported, not a rule property).
      ++g_planner_differences;
      continue;
    }
    if (ja["tuple_id"] != jb["tuple_id"]) diffs.push_back("tuple " + id + " vs " + jb["tuple_id"].dump());
    if (ja["executable"] != jb["executable"]) diffs.push_back(id + ": executable");
    cmp_rules(ja["rules"], jb["rules"], id);
    if (ja["fallback"].is_null() != jb["fallback"].is_null()) diffs.push_back(id + ": fallback presence");
    else if (!ja["fallback"].is_null() && !same_targets(ja, jb)) ++g_planner_differences;  // another fallback target
    else if (!ja["fallback"].is_null()) cmp_rules(ja["fallback"]["rules"], jb["fallback"]["rules"], id + " fallback");
  }
  return diffs;
}

TEST(InvarianceProperty, LabelsAndMeasurementsUnderRigidMotion) {
  const std::vector<NamedScene> scenes = corpus();
  ASSERT_GT(scenes.size(), 60u);  // examples, tests/data scenes and the rule-case scenes
  GeneratorOptions opt;
  opt.all_classes = true;  // every class in every scene: the densest check
  const Generator gen(opt);
  std::mt19937_64 rng(0x16'0005);
  int checked = 0;
  for (const auto& ns : scenes) {
    SceneTuples base;
    try {
      base = gen.run(ns.scene);
    } catch (const std::exception&) {
      continue;  // scenes Algorithm 1 cannot use (e.g. too short a history) are not part of the property
    }
    for (int k = 0; k < 3; ++k) {
      scene::RigidTransform2 tf;
      tf.angle_rad = uniform(rng, -3.14159, 3.14159);
      tf.translation_m = k == 0 ? Eigen::Vector2d(uniform(rng, -1e3, 1e3), uniform(rng, -1e3, 1e3))
                                : Eigen::Vector2d(5.0e5 + uniform(rng, 0, 1e4), 4.3e6 + uniform(rng, 0, 1e4));
      const SceneTuples moved = gen.run(scene::transformed(ns.scene, tf));
      const auto diffs = compare(base, moved);
      std::string msg;
      for (const auto& d : diffs) msg += "\n  " + d;
      EXPECT_TRUE(diffs.empty()) << ns.name << " moved by angle " << tf.angle_rad << " rad, offset (" << std::setprecision(17)
                                 << tf.translation_m.x() << ", " << tf.translation_m.y() << "):" << msg;
      ++checked;
    }
  }
  EXPECT_GT(checked, 150);
  std::cout << "[ invariance ] " << checked << " moved scenes, " << g_planner_differences
            << " tuples whose candidate the planner built differently (skipped)\n";
}

}  // namespace
}  // namespace cf::core
