// SHA-256 and the converted-map cache: a hit reproduces the map exactly, a changed file misses.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <vector>

#include "cf/base/output_lock.hpp"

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

// ---- the entry is sealed: damage is a miss, never a wrong map (docs/reliability.md) -------------------------

std::vector<std::string> files_in(const fs::path& dir) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(dir)) v.push_back(e.path().filename().string());
  std::sort(v.begin(), v.end());
  return v;
}

TEST_F(MapCache, EverySingleByteChangeAndTruncationOfAnEntryIsRejected) {
  const cf::io::OpenDriveOptions opt;
  const std::string cache = (dir_ / "cache").string();
  auto first = cf::io::load_opendrive_cached(xodr_, opt, cache);
  ASSERT_TRUE(first.ok());
  const std::string pristine = slurp(first->cache_file);
  const std::size_t header = pristine.find('\n');
  ASSERT_NE(header, std::string::npos);
  ASSERT_TRUE(cf::io::parse_map_cache(pristine, "e.cfmap", opt).ok());
  std::mt19937 rng(18);
  // Every byte of the header, the newline, the first and last 64 payload bytes, 300 random payload bytes.
  std::vector<std::size_t> at;
  for (std::size_t i = 0; i <= header + 64 && i < pristine.size(); ++i) at.push_back(i);
  for (std::size_t i = pristine.size() - 64; i < pristine.size(); ++i) at.push_back(i);
  for (int i = 0; i < 300; ++i) at.push_back(std::uniform_int_distribution<std::size_t>(header, pristine.size() - 1)(rng));
  for (const std::size_t pos : at) {
    std::string bad = pristine;
    bad[pos] = static_cast<char>(bad[pos] ^ std::uniform_int_distribution<int>(1, 255)(rng));
    const auto r = cf::io::parse_map_cache(bad, "e.cfmap", opt);
    ASSERT_FALSE(r.ok()) << "byte " << pos << " changed, the entry is accepted";
    EXPECT_EQ(r.diagnostics()[0].file, "e.cfmap");
    EXPECT_TRUE(r.diagnostics()[0].line > 0 || !r.diagnostics()[0].field.empty()) << r.diagnostics()[0].message;
  }
  std::vector<std::size_t> lengths = {0, 1, header, header + 1, pristine.size() - 1};
  for (int i = 0; i < 100; ++i) lengths.push_back(std::uniform_int_distribution<std::size_t>(0, pristine.size() - 1)(rng));
  for (const std::size_t len : lengths)
    EXPECT_FALSE(cf::io::parse_map_cache(pristine.substr(0, len), "e.cfmap", opt).ok()) << "truncated to " << len;
  // A damaged entry on disk is a miss: the load converts afresh, gives the same map and rewrites the entry.
  std::string bad = pristine;
  bad[pristine.size() / 2 + header / 2] ^= 0x10;
  std::ofstream(first->cache_file, std::ios::binary | std::ios::trunc) << bad;
  auto again = cf::io::load_opendrive_cached(xodr_, opt, cache);
  ASSERT_TRUE(again.ok());
  EXPECT_FALSE(again->cache_hit);
  expect_same_map(again->converted.map, first->converted.map);
  EXPECT_EQ(slurp(first->cache_file), pristine);
}

TEST_F(MapCache, ADamagedCountIsAnErrorNotAHugeAllocation) {
  const cf::io::OpenDriveOptions opt;
  auto first = cf::io::load_opendrive_cached(xodr_, opt, (dir_ / "cache").string());
  ASSERT_TRUE(first.ok());
  std::string doc = slurp(first->cache_file);
  // The payload starts with the map name (length + bytes), then the lane count: claim 2^40 lanes.
  const std::size_t payload = doc.find('\n') + 1;
  std::uint64_t name_len = 0;
  std::memcpy(&name_len, doc.data() + payload, sizeof name_len);
  const std::uint64_t huge = std::uint64_t{1} << 40;
  std::memcpy(doc.data() + payload + 8 + name_len, &huge, sizeof huge);
  const auto r = cf::io::parse_map_cache(doc, "e.cfmap", opt);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.diagnostics()[0].field, "/map/lanes");
  EXPECT_NE(r.diagnostics()[0].message.find("bad length"), std::string::npos) << r.diagnostics()[0].message;
}

// fuzz_map_cache finding (CI, session 8): a summary count written as a float (1.33333e+123) reached
// json's get<int>, undefined behaviour (UBSan: "outside the range of representable values of type 'int'").
// Every count of the header is now checked to be an integer in [0, INT_MAX], and so is the version.
TEST_F(MapCache, ANonIntegerOrOutOfRangeHeaderCountIsALocatedError) {
  const cf::io::OpenDriveOptions opt;
  auto first = cf::io::load_opendrive_cached(xodr_, opt, (dir_ / "cache").string());
  ASSERT_TRUE(first.ok());
  const std::string doc = slurp(first->cache_file);
  const std::size_t nl = doc.find('\n');
  // Ordered as written: the cache compares its \"options\" member in order.
  const auto header = nlohmann::ordered_json::parse(doc.substr(0, nl));
  ASSERT_TRUE(header.at("summary").at("lanes_by_type").contains("driving"));
  const struct {
    const char* pointer;
    nlohmann::ordered_json value;
    const char* field;
  } cases[] = {
      {"/summary/roads", 1.33333e+123, "/summary/roads"},
      {"/summary/junctions", 2.5, "/summary/junctions"},
      {"/summary/crosswalks", -1, "/summary/crosswalks"},
      {"/summary/lane_sections", std::uint64_t{1} << 40, "/summary/lane_sections"},
      {"/summary/lanes_by_type/driving", 1e300, "/summary/lanes_by_type/driving"},
      {"/summary/signals_by_type", nlohmann::ordered_json::array(), "/summary/signals_by_type"},
      {"/summary", 7, "/summary"},
      {"/version", 1.33333e+123, "/format"},
  };
  for (const auto& c : cases) {
    auto h = header;
    h[nlohmann::ordered_json::json_pointer(c.pointer)] = c.value;
    const auto r = cf::io::parse_map_cache(h.dump() + doc.substr(nl), "e.cfmap", opt);
    ASSERT_FALSE(r.ok()) << c.pointer;
    EXPECT_EQ(r.diagnostics()[0].file, "e.cfmap");
    EXPECT_EQ(r.diagnostics()[0].field, c.field) << c.pointer << ": " << r.diagnostics()[0].message;
  }
  // The untouched header still parses (the cases above fail for their one change).
  EXPECT_TRUE(cf::io::parse_map_cache(doc, "e.cfmap", opt).ok());
  std::ifstream in(std::string(CF_TEST_DATA_DIR) + "/fuzz/fuzz_map_cache/summary_count_float.cfmap", std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  ASSERT_FALSE(ss.str().empty());
  const auto r = cf::io::parse_map_cache(ss.str(), "f.cfmap", opt);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.diagnostics()[0].field, "/summary/roads") << r.diagnostics()[0].message;
}

TEST_F(MapCache, TheWriterRemovesStaleTemporariesAndLeavesNothingElse) {
  const cf::io::OpenDriveOptions opt;
  const fs::path cache = dir_ / "cache";
  auto first = cf::io::load_opendrive_cached(xodr_, opt, cache.string());
  ASSERT_TRUE(first.ok());
  const std::string entry = fs::path(first->cache_file).filename().string();
  EXPECT_EQ(files_in(cache), std::vector<std::string>{entry});
  // Temporaries of killed writers of this entry go with the next write; another entry's stay (its own writer
  // may be alive and holds that entry's lock, not this one).
  fs::remove(first->cache_file);
  std::ofstream(cache / (entry + ".tmp.999999")) << "partial";
  std::ofstream(cache / (entry + ".tmp.1")) << "partial";
  std::ofstream(cache / "other.cfmap.tmp.5") << "partial";
  auto second = cf::io::load_opendrive_cached(xodr_, opt, cache.string());
  ASSERT_TRUE(second.ok());
  EXPECT_FALSE(second->cache_hit);
  EXPECT_EQ(files_in(cache), (std::vector<std::string>{entry, "other.cfmap.tmp.5"}));
}

TEST_F(MapCache, AnEntryLockedByAnotherWriterIsLeftToItWithoutAWarning) {
  const cf::io::OpenDriveOptions opt;
  const fs::path cache = dir_ / "cache";
  fs::create_directories(cache);
  const std::string entry =
      (cache / (cf::io::map_cache_key(cf::io::sha256_hex(slurp(xodr_)), opt) + ".cfmap")).string();
  {
    // Locks are per open file description: this one stands for another process writing the same entry.
    cf::OutputLock held(entry + ".lock", entry);
    auto r = cf::io::load_opendrive_cached(xodr_, opt, cache.string());
    ASSERT_TRUE(r.ok());
    for (const auto& d : r.diagnostics())  // the map's own notes only: no warning about the cache
      EXPECT_EQ(d.severity, cf::Severity::kNote) << cf::format_diagnostic(d);
    EXPECT_FALSE(fs::exists(entry));
    EXPECT_EQ(files_in(cache), std::vector<std::string>{fs::path(entry).filename().string() + ".lock"});
  }
  auto r = cf::io::load_opendrive_cached(xodr_, opt, cache.string());
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(fs::exists(entry));
}

TEST_F(MapCache, AFullDiskIsAWarningAndLeavesNoEntryAndNoTemporary) {
  const cf::io::OpenDriveOptions opt;
  const fs::path cache = dir_ / "cache";
  // A file-size limit of 1 KiB with SIGXFSZ ignored: writes fail with EFBIG, as they fail with ENOSPC.
  struct rlimit old {};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  auto* old_handler = std::signal(SIGXFSZ, SIG_IGN);
  struct rlimit lim = old;
  lim.rlim_cur = 1024;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &lim), 0);
  auto r = cf::io::load_opendrive_cached(xodr_, opt, cache.string());
  ::setrlimit(RLIMIT_FSIZE, &old);
  std::signal(SIGXFSZ, old_handler);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->converted.map.lanes.empty());
  std::vector<cf::Diagnostic> warnings;
  for (const auto& d : r.diagnostics())
    if (d.severity != cf::Severity::kNote) warnings.push_back(d);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0].severity, cf::Severity::kWarning);
  EXPECT_NE(warnings[0].message.find("cannot write the map cache"), std::string::npos) << warnings[0].message;
  EXPECT_NE(warnings[0].message.find("File too large"), std::string::npos) << warnings[0].message;
  EXPECT_TRUE(files_in(cache).empty()) << ::testing::PrintToString(files_in(cache));
}

// fuzz_map_cache finding (docs/reliability.md): a header number beyond double (1e999) threw nlohmann's
// out_of_range out of parse_map_cache (std::terminate in every reader of the cache). Now a located error.
TEST(MapCacheFuzzRegression, HeaderNumberBeyondDoubleIsALocatedError) {
  const cf::io::OpenDriveOptions opt;
  const auto r = cf::io::parse_map_cache("{\"format\": 1e999}\n", "e.cfmap", opt);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.diagnostics()[0].file, "e.cfmap");
  EXPECT_EQ(r.diagnostics()[0].line, 1);
  EXPECT_NE(r.diagnostics()[0].message.find("not valid JSON"), std::string::npos) << r.diagnostics()[0].message;
  std::ifstream in(std::string(CF_TEST_DATA_DIR) + "/fuzz/fuzz_map_cache/header_number_1e999.cfmap", std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  ASSERT_FALSE(ss.str().empty());
  EXPECT_FALSE(cf::io::parse_map_cache(ss.str(), "f.cfmap", opt).ok());
}

}  // namespace
