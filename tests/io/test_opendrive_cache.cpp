// SHA-256 and the converted-map cache: a hit reproduces the map exactly, a changed file misses.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "cf/io/opendrive.hpp"
#include "cf/io/opendrive_cache.hpp"

namespace {

namespace fs = std::filesystem;
const std::string kData = std::string(CF_TEST_DATA_DIR) + "/opendrive/";

TEST(Sha256, KnownVectors) {
  EXPECT_EQ(cf::io::sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(cf::io::sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(cf::io::sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");  // two blocks
}

std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void expect_same_map(const cf::scene::Map& a, const cf::scene::Map& b) {
  ASSERT_EQ(a.lanes.size(), b.lanes.size());
  for (std::size_t i = 0; i < a.lanes.size(); ++i) {
    const auto& x = a.lanes[i];
    const auto& y = b.lanes[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.type, y.type);
    ASSERT_EQ(x.centerline.size(), y.centerline.size());
    for (std::size_t k = 0; k < x.centerline.size(); ++k) EXPECT_EQ(x.centerline[k], y.centerline[k]);  // bit-exact
    EXPECT_EQ(x.left.polyline, y.left.polyline);
    EXPECT_EQ(x.right.polyline, y.right.polyline);
    EXPECT_EQ(x.left.marking, y.left.marking);
    EXPECT_EQ(x.right.marking, y.right.marking);
    EXPECT_EQ(x.speed_limit_mps, y.speed_limit_mps);
    EXPECT_EQ(x.successors, y.successors);
    EXPECT_EQ(x.predecessors, y.predecessors);
    EXPECT_EQ(x.left_neighbor.has_value(), y.left_neighbor.has_value());
    EXPECT_EQ(x.junction_id, y.junction_id);
    EXPECT_EQ(x.turn, y.turn);
  }
  ASSERT_EQ(a.drivable.size(), b.drivable.size());
  for (std::size_t i = 0; i < a.drivable.size(); ++i) EXPECT_EQ(a.drivable[i].outer.vertices, b.drivable[i].outer.vertices);
  ASSERT_EQ(a.stop_lines.size(), b.stop_lines.size());
  for (std::size_t i = 0; i < a.stop_lines.size(); ++i) {
    EXPECT_EQ(a.stop_lines[i].line, b.stop_lines[i].line);
    EXPECT_EQ(a.stop_lines[i].signal_id, b.stop_lines[i].signal_id);
  }
  ASSERT_EQ(a.signals.size(), b.signals.size());
  for (std::size_t i = 0; i < a.signals.size(); ++i) {
    EXPECT_EQ(a.signals[i].controlled_lanes, b.signals[i].controlled_lanes);
    EXPECT_EQ(a.signals[i].position->position, b.signals[i].position->position);
  }
  EXPECT_EQ(a.crosswalks.size(), b.crosswalks.size());
  EXPECT_EQ(a.name, b.name);
}

class MapCache : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cf_odr_cache_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    xodr_ = (dir_ / "links.xodr").string();
    fs::copy_file(kData + "links.xodr", xodr_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  std::string xodr_;
};

TEST_F(MapCache, HitReproducesTheConvertedMap) {
  const cf::io::OpenDriveOptions opt;
  const std::string cache = (dir_ / "cache").string();
  auto first = cf::io::load_opendrive_cached(xodr_, opt, cache);
  ASSERT_TRUE(first.ok());
  EXPECT_FALSE(first->cache_hit);
  ASSERT_TRUE(fs::exists(first->cache_file));
  EXPECT_EQ(first->converted.sha256, cf::io::sha256_hex(slurp(xodr_)));
  auto second = cf::io::load_opendrive_cached(xodr_, opt, cache);
  for (const auto& d : second.diagnostics()) ADD_FAILURE() << cf::format_diagnostic(d);
  ASSERT_TRUE(second.ok());
  EXPECT_TRUE(second->cache_hit);
  EXPECT_EQ(second->cache_file, first->cache_file);
  // Identical to a fresh conversion, and to the first load.
  auto fresh = cf::io::read_opendrive_file(xodr_, opt);
  ASSERT_TRUE(fresh.ok());
  expect_same_map(second->converted.map, cf::io::to_scene_map(*fresh, opt));
  expect_same_map(second->converted.map, first->converted.map);
  EXPECT_EQ(second->converted.summary.roads, 2);
  EXPECT_EQ(second->converted.summary.lanes_by_type, first->converted.summary.lanes_by_type);
  EXPECT_EQ(cf::io::serialize_map_cache(second->converted, opt), cf::io::serialize_map_cache(first->converted, opt));
}

TEST_F(MapCache, ChangedFileOrOptionsMiss) {
  const cf::io::OpenDriveOptions opt;
  const std::string cache = (dir_ / "cache").string();
  auto first = cf::io::load_opendrive_cached(xodr_, opt, cache);
  ASSERT_TRUE(first.ok());
  std::string text = slurp(xodr_);
  text.replace(text.find("max=\"30\" unit=\"mph\""), 19, "max=\"35\" unit=\"mph\"");
  std::ofstream(xodr_, std::ios::binary | std::ios::trunc) << text;
  auto changed = cf::io::load_opendrive_cached(xodr_, opt, cache);
  ASSERT_TRUE(changed.ok());
  EXPECT_FALSE(changed->cache_hit);
  EXPECT_NE(changed->converted.sha256, first->converted.sha256);
  EXPECT_NE(changed->cache_file, first->cache_file);
  EXPECT_NEAR(*changed->converted.map.find_lane("road:1/sec:0/lane:-1")->speed_limit_mps, 35 * 0.44704, 1e-12);
  cf::io::OpenDriveOptions other = opt;
  other.max_chord_error_m = 0.05;
  auto other_opt = cf::io::load_opendrive_cached(xodr_, other, cache);
  ASSERT_TRUE(other_opt.ok());
  EXPECT_FALSE(other_opt->cache_hit);
}

TEST_F(MapCache, CorruptCacheIsAMissAndStaleOptionsAreRejected) {
  const cf::io::OpenDriveOptions opt;
  const std::string cache = (dir_ / "cache").string();
  auto first = cf::io::load_opendrive_cached(xodr_, opt, cache);
  ASSERT_TRUE(first.ok());
  std::ofstream(first->cache_file, std::ios::trunc) << "{\"format\": \"cfgen.mapcache\", \"version\": 1";
  auto again = cf::io::load_opendrive_cached(xodr_, opt, cache);
  ASSERT_TRUE(again.ok());
  EXPECT_FALSE(again->cache_hit);
  cf::io::OpenDriveOptions other = opt;
  other.drivable.shoulder = true;
  auto r = cf::io::parse_map_cache(cf::io::serialize_map_cache(first->converted, opt), "c.json", other);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.diagnostics()[0].field, "/options");
  EXPECT_EQ(r.diagnostics()[0].file, "c.json");
  // A truncated binary payload is rejected, naming the element being decoded.
  std::string doc = cf::io::serialize_map_cache(first->converted, opt);
  doc.resize(doc.size() - 10);
  auto t = cf::io::parse_map_cache(doc, "c.cfmap", opt);
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.diagnostics()[0].field, "/map/signals");
  EXPECT_NE(t.diagnostics()[0].message.find("truncated"), std::string::npos) << t.diagnostics()[0].message;
}

}  // namespace
