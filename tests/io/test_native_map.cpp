// Shared map documents and scenes that reference them (docs/scene-format.md, "Shared maps").
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cf/io/native_map.hpp"
#include "cf/io/native_scene.hpp"

namespace sc = cf::scene;
namespace fs = std::filesystem;
using cf::io::MapSelection;
using cf::io::MapSelector;

namespace {

std::string example(const std::string& name) { return std::string(CF_REPO_DIR) + "/examples/scenes/" + name + ".json"; }

sc::Scene read_example(const std::string& name) {
  auto r = cf::io::read_scene_file(example(name));
  EXPECT_TRUE(r.ok());
  return std::move(r).value();
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

/// A square drivable polygon (counter-clockwise) of side 10 m at (x, y).
cf::PolygonWithHoles2 square(double x, double y) {
  cf::PolygonWithHoles2 p;
  p.outer.vertices = {{x, y}, {x + 10, y}, {x + 10, y + 10}, {x, y + 10}};
  return p;
}

/// The red_light example's map with three extra drivable squares far from the junction: the shared map.
sc::Map shared_map() {
  sc::Map m = read_example("red_light").map;
  for (auto& sig : m.signals) sig.states.clear();  // the map holds the static part, scenes the states
  m.drivable.push_back(square(500, 500));
  m.drivable.push_back(square(600, 500));
  m.drivable.push_back(square(700, 500));
  return m;
}

class SharedMapFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cf_test_native_map_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "scenes");
    map_text_ = cf::io::write_map_json(shared_map());
    write(dir_ / "town.map.json", map_text_);
    ref_ = cf::io::MapReference{"../town.map.json", cf::io::map_digest(map_text_)};
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// The red_light scene with its map replaced by `sel` of the shared map (embedded form).
  sc::Scene cropped_scene(const MapSelection& sel) {
    sc::Scene s = read_example("red_light");
    auto m = cf::io::materialize_map(*cf::io::read_map_json(map_text_, "town.map.json"), sel);
    EXPECT_TRUE(m.ok());
    const sc::Map original = s.map;
    s.map = std::move(m).value();
    for (auto& sig : s.map.signals) sig.states = original.find_signal(sig.id)->states;
    return s;
  }

  fs::path dir_;
  std::string map_text_;
  cf::io::MapReference ref_;
};

std::vector<std::string> fields(const std::vector<cf::Diagnostic>& ds) {
  std::vector<std::string> out;
  for (const auto& d : ds) out.push_back(d.field);
  return out;
}

}  // namespace

TEST(MapDocument, RoundTripsAndValidatesLikeAnEmbeddedMap) {
  const sc::Map m = shared_map();
  const std::string text = cf::io::write_map_json(m);
  EXPECT_EQ(text.rfind("{\n  \"format\": \"cfgen.map\",\n  \"version\": 1,\n  \"name\": \"t_junction_signalised\"", 0), 0u)
      << text.substr(0, 120);
  auto back = cf::io::read_map_json(text, "m.map.json");
  ASSERT_TRUE(back.ok()) << cf::format_diagnostic(back.diagnostics().front());
  EXPECT_EQ(cf::io::write_map_json(*back), text);
  EXPECT_EQ(back->drivable.size(), 4u);

  // A dangling lane reference inside the map document is reported against the map file.
  auto j = nlohmann::json::parse(text);
  j["lanes"][0]["successors"] = {"nowhere"};
  auto bad = cf::io::read_map_json(j.dump(2), "m.map.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.diagnostics().front().file, "m.map.json");
  EXPECT_EQ(bad.diagnostics().front().field, "/lanes/0/successors/0");
  EXPECT_NE(bad.diagnostics().front().message.find("unknown lane \"nowhere\""), std::string::npos);
  EXPECT_GT(bad.diagnostics().front().line, 0);
}

TEST(MapSelection, MaterialiseDropsReferencesToUnselectedLanes) {
  auto shared = cf::io::read_map_json(cf::io::write_map_json(shared_map()), "m");
  ASSERT_TRUE(shared.ok());
  MapSelection sel;
  sel.lanes = std::vector<std::string>{"in_r", "j_r"};  // out_r (successor of j_r) and in_l (neighbour) left out
  sel.drivable = std::vector<std::size_t>{3, 0};
  sel.stop_lines = std::vector<std::string>{"sl_main"};
  sel.signals = std::vector<std::string>{"tl_main"};
  auto m = cf::io::materialize_map(*shared, sel);
  ASSERT_TRUE(m.ok()) << m.diagnostics().front().message;
  ASSERT_EQ(m->lanes.size(), 2u);
  EXPECT_EQ(m->lanes[0].id, "in_r");
  EXPECT_EQ(m->lanes[1].id, "j_r");
  EXPECT_TRUE(m->lanes[1].successors.empty());
  EXPECT_FALSE(m->lanes[0].left_neighbor.has_value());
  ASSERT_EQ(m->drivable.size(), 2u);  // in the order selected
  EXPECT_EQ(m->drivable[0].outer.vertices, shared->drivable[3].outer.vertices);
  EXPECT_TRUE(m->zones.size() == shared->zones.size());  // not restricted: all
  ASSERT_EQ(m->signals.size(), 1u);
  for (const auto& l : m->signals[0].controlled_lanes) EXPECT_TRUE(l == "in_r" || l == "j_r") << l;

  // The selector finds exactly this selection again.
  const MapSelector selector(*shared);
  auto found = selector.select(*m);
  ASSERT_TRUE(found.ok()) << found.diagnostics().front().message;
  EXPECT_EQ(found->lanes, sel.lanes);
  EXPECT_EQ(found->drivable, sel.drivable);
  EXPECT_FALSE(found->zones.has_value());
  EXPECT_EQ(found->stop_lines, sel.stop_lines);
}

TEST(MapSelection, BadSelectionsNameTheirPointer) {
  auto shared = cf::io::read_map_json(cf::io::write_map_json(shared_map()), "m");
  ASSERT_TRUE(shared.ok());
  MapSelection sel;
  sel.lanes = std::vector<std::string>{"in_r", "ghost"};
  sel.drivable = std::vector<std::size_t>{9};
  sel.signals = std::vector<std::string>{};  // sl_main needs tl_main
  sel.signal_states.emplace_back("tl_cross", std::vector<sc::Signal::Phase>{});
  auto m = cf::io::materialize_map(*shared, sel);
  ASSERT_FALSE(m.ok());
  const auto f = fields(m.diagnostics());
  EXPECT_NE(std::find(f.begin(), f.end(), "/map/select/lanes/1"), f.end());
  EXPECT_NE(std::find(f.begin(), f.end(), "/map/select/drivable/0"), f.end());
  EXPECT_NE(std::find(f.begin(), f.end(), "/map/select/signals"), f.end());
  EXPECT_NE(std::find(f.begin(), f.end(), "/map/signal_states/0/id"), f.end());
}

TEST(MapSelection, ASceneMapThatDiffersFromTheSharedMapIsRefused) {
  auto shared = cf::io::read_map_json(cf::io::write_map_json(shared_map()), "m");
  ASSERT_TRUE(shared.ok());
  const MapSelector selector(*shared);
  sc::Map m = *shared;
  m.lanes[2].centerline[0].x() += 1e-9;  // one coordinate differs
  auto r = selector.select(m);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.diagnostics().front().message.find("lanes element 2 (\"" + m.lanes[2].id + "\") differs"), std::string::npos)
      << r.diagnostics().front().message;
  sc::Map extra = *shared;
  extra.drivable.push_back(square(-900, 0));
  auto r2 = selector.select(extra);
  ASSERT_FALSE(r2.ok());
  EXPECT_NE(r2.diagnostics().front().message.find("drivable polygon 4 is not in it"), std::string::npos);
}

TEST_F(SharedMapFiles, ReferenceFormReadsAsTheEmbeddedScene) {
  MapSelection sel;
  sel.lanes = std::vector<std::string>{"in_l", "in_r", "j_l", "j_r", "out_l", "out_r"};
  sel.drivable = std::vector<std::size_t>{0, 2};
  sel.stop_lines = std::vector<std::string>{"sl_main"};
  sel.signals = std::vector<std::string>{"tl_main"};
  const sc::Scene embedded = cropped_scene(sel);
  auto selector_map = cf::io::read_map_json(map_text_, "town.map.json");
  const MapSelector selector(*selector_map);
  auto text = cf::io::write_scene_json_referencing(embedded, selector, ref_);
  ASSERT_TRUE(text.ok()) << text.diagnostics().front().message;
  const auto j = nlohmann::json::parse(*text);
  EXPECT_EQ(j["map"]["ref"]["path"], "../town.map.json");
  EXPECT_EQ(j["map"]["select"]["drivable"], nlohmann::json::array({0, 2}));
  EXPECT_FALSE(j["map"]["select"].contains("zones"));  // all zones
  ASSERT_TRUE(j["map"].contains("signal_states"));      // the scene's signal states, not the map's
  EXPECT_EQ(j["map"]["signal_states"][0]["id"], "tl_main");

  write(dir_ / "scenes" / "s.json", *text);
  auto back = cf::io::read_scene_file((dir_ / "scenes" / "s.json").string());
  ASSERT_TRUE(back.ok()) << cf::format_diagnostic(back.diagnostics().front());
  EXPECT_EQ(cf::io::write_scene_json(*back), cf::io::write_scene_json(embedded));
  EXPECT_LT(text->size(), cf::io::write_scene_json(embedded).size());
}

TEST_F(SharedMapFiles, MissingMapFileNamesSceneFilePointerAndMapPath) {
  const MapSelector selector(*cf::io::read_map_json(map_text_, "m"));
  auto text = cf::io::write_scene_json_referencing(cropped_scene({}), selector, ref_);
  ASSERT_TRUE(text.ok());
  write(dir_ / "scenes" / "s.json", *text);
  fs::remove(dir_ / "town.map.json");
  const std::string scene_path = (dir_ / "scenes" / "s.json").string();
  auto r = cf::io::read_scene_file(scene_path);
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.diagnostics().size(), 1u);
  const cf::Diagnostic& d = r.diagnostics().front();
  EXPECT_EQ(d.file, scene_path);
  EXPECT_EQ(d.field, "/map/ref/path");
  EXPECT_GT(d.line, 0);
  EXPECT_NE(d.message.find((dir_ / "town.map.json").string()), std::string::npos) << d.message;
  EXPECT_NE(d.message.find("no such file"), std::string::npos) << d.message;
}

TEST_F(SharedMapFiles, DigestMismatchNamesBothDigests) {
  const MapSelector selector(*cf::io::read_map_json(map_text_, "m"));
  auto text = cf::io::write_scene_json_referencing(cropped_scene({}), selector, ref_);
  ASSERT_TRUE(text.ok());
  write(dir_ / "scenes" / "s.json", *text);
  // The map changes after the scene was written (same content, one more space): another digest.
  const std::string changed = map_text_ + " ";
  write(dir_ / "town.map.json", changed);
  const std::string scene_path = (dir_ / "scenes" / "s.json").string();
  auto r = cf::io::read_scene_file(scene_path);
  ASSERT_FALSE(r.ok());
  const cf::Diagnostic& d = r.diagnostics().front();
  EXPECT_EQ(d.file, scene_path);
  EXPECT_EQ(d.field, "/map/ref/sha256");
  EXPECT_NE(d.message.find("digest mismatch"), std::string::npos) << d.message;
  EXPECT_NE(d.message.find(cf::io::map_digest(changed)), std::string::npos) << d.message;
  EXPECT_NE(d.message.find(ref_.sha256), std::string::npos) << d.message;
  EXPECT_NE(d.message.find("town.map.json"), std::string::npos) << d.message;
}

TEST_F(SharedMapFiles, InvalidMapFileIsReportedWithItsOwnName) {
  auto j = nlohmann::json::parse(map_text_);
  j["lanes"][0]["type"] = "highway";
  const std::string bad = j.dump(2);
  write(dir_ / "bad.map.json", bad);
  const MapSelector selector(*cf::io::read_map_json(map_text_, "m"));
  auto text = cf::io::write_scene_json_referencing(cropped_scene({}), selector,
                                                   cf::io::MapReference{"../bad.map.json", cf::io::map_digest(bad)});
  ASSERT_TRUE(text.ok());
  write(dir_ / "scenes" / "s.json", *text);
  auto r = cf::io::read_scene_file((dir_ / "scenes" / "s.json").string());
  ASSERT_FALSE(r.ok());
  ASSERT_GE(r.diagnostics().size(), 2u);
  EXPECT_EQ(r.diagnostics()[0].field, "/map/ref/path");
  EXPECT_NE(r.diagnostics()[0].message.find("is invalid"), std::string::npos);
  EXPECT_EQ(r.diagnostics()[1].file, (dir_ / "bad.map.json").lexically_normal().string());
  EXPECT_EQ(r.diagnostics()[1].field, "/lanes/0/type");
}

TEST_F(SharedMapFiles, MalformedReferencesAreReportedByPointer) {
  const MapSelector selector(*cf::io::read_map_json(map_text_, "m"));
  auto text = cf::io::write_scene_json_referencing(cropped_scene({}), selector, ref_);
  ASSERT_TRUE(text.ok());
  auto j = nlohmann::json::parse(*text);
  j["map"]["ref"]["sha256"] = "ABC";
  j["map"]["select"] = {{"lanes", {"in_r", "in_r"}}, {"drivable", {-1}}, {"roads", {}}};
  const auto r = cf::io::read_scene_json(j.dump(2), (dir_ / "scenes" / "s.json").string());
  ASSERT_FALSE(r.ok());
  const auto f = fields(r.diagnostics());
  for (const char* want : {"/map/ref/sha256", "/map/select/lanes/1", "/map/select/drivable/0", "/map/select/roads"})
    EXPECT_NE(std::find(f.begin(), f.end(), want), f.end()) << want;
}

TEST_F(SharedMapFiles, CacheParsesOnceAndNoticesAChangedFile) {
  cf::io::MapCache cache(1 << 30);
  const std::string path = (dir_ / "town.map.json").string();
  auto a = cache.load(path);
  auto b = cache.load(path);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->get(), b->get());  // the same parsed map
  EXPECT_EQ(cache.stats().hits, 1);
  EXPECT_EQ(cache.stats().misses, 1);
  EXPECT_EQ((*a)->sha256, ref_.sha256);
  write(path, map_text_ + "\n");
  auto c = cache.load(path);
  ASSERT_TRUE(c.ok());
  EXPECT_NE(c->get(), a->get());
  EXPECT_EQ((*c)->sha256, cf::io::map_digest(map_text_ + "\n"));
  EXPECT_EQ(cache.stats().entries, 1u);
}

TEST_F(SharedMapFiles, CacheEvictsTheLeastRecentlyUsedBeyondItsCapacity) {
  for (const char* n : {"a", "b", "c"}) write(dir_ / (std::string(n) + ".map.json"), map_text_);
  cf::io::MapCache cache(2 * map_text_.size() + 10);  // room for two
  const auto p = [&](const char* n) { return (dir_ / (std::string(n) + ".map.json")).string(); };
  ASSERT_TRUE(cache.load(p("a")).ok());
  ASSERT_TRUE(cache.load(p("b")).ok());
  ASSERT_TRUE(cache.load(p("a")).ok());  // a is now the most recent
  ASSERT_TRUE(cache.load(p("c")).ok());  // evicts b
  EXPECT_EQ(cache.stats().evictions, 1);
  EXPECT_EQ(cache.stats().entries, 2u);
  EXPECT_LE(cache.stats().bytes, cache.capacity_bytes());
  const auto hits = cache.stats().hits;
  ASSERT_TRUE(cache.load(p("a")).ok());
  EXPECT_EQ(cache.stats().hits, hits + 1);
  ASSERT_TRUE(cache.load(p("b")).ok());  // parsed again
  EXPECT_EQ(cache.stats().hits, hits + 1);

  cf::io::MapCache tiny(10);  // a map larger than the capacity is parsed but not kept
  ASSERT_TRUE(tiny.load(p("a")).ok());
  EXPECT_EQ(tiny.stats().entries, 0u);
}

// Stop lines and signals that only the scene has (a Bench2Drive frame's traffic lights) travel with the scene.
TEST_F(SharedMapFiles, SceneOwnStopLinesAndSignalsTravelWithTheScene) {
  sc::Scene s = cropped_scene({});
  sc::Signal own;
  own.id = "tl_log";
  own.states = {{-500000, sc::SignalState::kRed}, {1000000, sc::SignalState::kGreen}};
  own.controlled_lanes = {"in_r"};
  s.map.signals.push_back(own);
  sc::StopLine line = s.map.stop_lines.front();
  line.id = "zz_log_stop";
  line.signal_id = "tl_log";
  s.map.stop_lines.push_back(line);
  sc::sort_by_id(s);
  const MapSelector selector(*cf::io::read_map_json(map_text_, "m"));
  auto text = cf::io::write_scene_json_referencing(s, selector, ref_);
  ASSERT_TRUE(text.ok()) << text.diagnostics().front().message;
  const auto j = nlohmann::json::parse(*text);
  ASSERT_EQ(j["map"]["signals"].size(), 1u);
  EXPECT_EQ(j["map"]["signals"][0]["id"], "tl_log");
  EXPECT_EQ(j["map"]["stop_lines"][0]["id"], "zz_log_stop");
  write(dir_ / "scenes" / "s.json", *text);
  auto back = cf::io::read_scene_file((dir_ / "scenes" / "s.json").string());
  ASSERT_TRUE(back.ok()) << cf::format_diagnostic(back.diagnostics().front());
  EXPECT_EQ(cf::io::write_scene_json(*back), cf::io::write_scene_json(s));

  // An own id that repeats a selected one is an error at its pointer.
  auto bad = j;
  bad["map"]["signals"][0]["id"] = "tl_main";
  bad["map"]["stop_lines"][0]["signal_id"] = "tl_main";
  const auto r = cf::io::read_scene_json(bad.dump(2), (dir_ / "scenes" / "s.json").string());
  ASSERT_FALSE(r.ok());
  const auto f = fields(r.diagnostics());
  EXPECT_NE(std::find(f.begin(), f.end(), "/map/signals/0/id"), f.end());
}
