// Thresholds: schema defaults == struct defaults, loader validation, canonical JSON and digest.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cf/rules/serialize.hpp"
#include "cf/rules/thresholds.hpp"

namespace cf::rules {
namespace {

using nlohmann::json;

json load_schema() {
  std::ifstream in(std::string(CF_REPO_DIR) + "/schemas/thresholds.schema.json");
  EXPECT_TRUE(in.good());
  std::stringstream ss;
  ss << in.rdbuf();
  return json::parse(ss.str());
}

TEST(Thresholds, SchemaDefaultsEqualStructDefaults) {
  const json schema = load_schema();
  const json canonical = json::parse(thresholds_json(Thresholds{}));
  std::size_t n_schema = 0;
  for (const auto& [group, gdef] : schema.at("properties").items()) {
    ASSERT_TRUE(canonical.contains(group)) << group;
    EXPECT_FALSE(gdef.at("additionalProperties").get<bool>());
    for (const auto& [key, fdef] : gdef.at("properties").items()) {
      SCOPED_TRACE(group + "/" + key);
      ++n_schema;
      ASSERT_TRUE(canonical[group].contains(key));
      EXPECT_EQ(fdef.at("default").get<double>(), canonical[group][key].get<double>());
      EXPECT_TRUE(fdef.contains("description"));
      EXPECT_TRUE(fdef.contains("unit"));
      // Integer fields are the microsecond ones and the on/off switches; the canonical writer prints 15.0 as 15,
      // so only check that way.
      const bool is_int = (key.size() > 3 && key.compare(key.size() - 3, 3, "_us") == 0) || key == "enabled" || key == "blocking" ||
                          key == "logged_agents";
      EXPECT_EQ(fdef.at("type").get<std::string>(), is_int ? "integer" : "number");
      EXPECT_TRUE(canonical[group][key].is_number());
    }
  }
  std::size_t n_struct = 0;
  for (const auto& [group, g] : canonical.items()) n_struct += g.size();
  EXPECT_EQ(n_schema, n_struct);
}

TEST(Thresholds, PaperValuesAreTheDefaults) {
  const Thresholds t;
  EXPECT_EQ(t.rollout.horizon_us, 4'000'000);
  EXPECT_EQ(t.rollout.sample_us, 500'000);
  EXPECT_DOUBLE_EQ(t.clearance.min_clearance_m, 0.50);
  EXPECT_DOUBLE_EQ(t.ttc.min_ttc_s, 1.50);
  EXPECT_DOUBLE_EQ(t.drivable_area.margin_m, 0.20);
  EXPECT_DOUBLE_EQ(t.wrong_way.max_distance_m, 5.0);
  EXPECT_DOUBLE_EQ(t.stop_line.min_stop_distance_m, 1.0);
  EXPECT_DOUBLE_EQ(t.blocked_lane.range_m, 15.0);
  EXPECT_DOUBLE_EQ(t.blocked_lane.min_lateral_clearance_m, 0.60);
  EXPECT_DOUBLE_EQ(t.pedestrian_conflict.max_speed_mps, 0.50);
}

TEST(Thresholds, SchemaMinimaAreEnforcedByTheLoader) {
  const json schema = load_schema();
  for (const auto& [group, gdef] : schema.at("properties").items()) {
    for (const auto& [key, fdef] : gdef.at("properties").items()) {
      SCOPED_TRACE(group + "/" + key);
      const bool is_int = fdef.at("type") == "integer";
      auto try_value = [&](double v) {
        json doc;
        if (is_int)
          doc[group][key] = static_cast<std::int64_t>(v);
        else
          doc[group][key] = v;
        return load_thresholds_json(doc.dump(), "t.json");
      };
      if (fdef.contains("minimum")) {
        const double m = fdef["minimum"].get<double>();
        auto bad = try_value(m - 1.0);
        ASSERT_FALSE(bad.ok());
        EXPECT_EQ(bad.diagnostics()[0].field, "/" + group + "/" + key);
      }
      if (fdef.contains("exclusiveMinimum")) EXPECT_FALSE(try_value(fdef["exclusiveMinimum"].get<double>()).ok());
      if (fdef.contains("maximum")) EXPECT_FALSE(try_value(fdef["maximum"].get<double>() + (is_int ? 1.0 : 0.5)).ok());
    }
  }
}

TEST(Thresholds, MissingKeysKeepDefaultsAndGivenKeysAreRead) {
  auto r = load_thresholds_json(R"({"ttc": {"min_ttc_s": 2.25}, "rollout": {"substep_us": 50000}})", "t.json");
  ASSERT_TRUE(r.ok());
  EXPECT_DOUBLE_EQ(r->ttc.min_ttc_s, 2.25);
  EXPECT_EQ(r->rollout.substep_us, 50000);
  EXPECT_DOUBLE_EQ(r->clearance.min_clearance_m, 0.5);
  EXPECT_DOUBLE_EQ(r->ttc.step_s, 0.1);
}

TEST(Thresholds, UnknownKeysAndWrongTypesAreErrorsWithPointers) {
  auto r = load_thresholds_json(
      R"({"ttc": {"min_ttc": 2.0, "step_s": "fast"}, "clearence": {}, "rollout": {"horizon_us": 4.5}})", "t.json");
  ASSERT_FALSE(r.ok());
  std::vector<std::string> fields;
  for (const auto& d : r.diagnostics()) {
    EXPECT_EQ(d.file, "t.json");
    fields.push_back(d.field + ": " + d.message);
  }
  ASSERT_EQ(fields.size(), 4u);
  // nlohmann's object iteration is key-sorted, so the order is deterministic.
  EXPECT_EQ(fields[0], "/clearence: unknown key \"clearence\"");
  EXPECT_EQ(fields[1], "/rollout/horizon_us: expected integer, got number");
  EXPECT_EQ(fields[2], "/ttc/min_ttc: unknown key \"min_ttc\"");
  EXPECT_EQ(fields[3], "/ttc/step_s: expected number, got string");
}

TEST(Thresholds, SyntaxErrorReportsLineAndColumn) {
  auto r = load_thresholds_json("{\n  \"ttc\": {\n    \"min_ttc_s\": 1.5,\n  }\n}\n", "t.json");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.diagnostics()[0].line, 4);
  EXPECT_GT(r.diagnostics()[0].column, 0);
  EXPECT_NE(cf::format_diagnostic(r.diagnostics()[0]).find("t.json:4:"), std::string::npos);
}

// Found while fuzzing the cache header (docs/reliability.md): nlohmann throws out_of_range, not parse_error,
// for a number beyond double; it escaped load_thresholds_json. Now an error at the number's line:column.
TEST(Thresholds, NumberBeyondDoubleIsALocatedErrorNotAnException) {
  auto r = load_thresholds_json("{\n  \"ttc\": {\"note\": \"1e999\", \"min_ttc_s\": 1e999}\n}\n", "t.json");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.diagnostics()[0].file, "t.json");
  EXPECT_EQ(r.diagnostics()[0].line, 2);
  EXPECT_EQ(r.diagnostics()[0].column, 41);
  EXPECT_NE(r.diagnostics()[0].message.find("invalid JSON"), std::string::npos) << r.diagnostics()[0].message;
}

// fuzz_thresholds_json finding: a document that is not an object ("3") had an error without line or pointer.
TEST(Thresholds, TopLevelNonObjectIsALocatedError) {
  auto r = load_thresholds_json("\n  3\n", "t.json");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.diagnostics()[0].line, 2);
  EXPECT_EQ(r.diagnostics()[0].column, 3);
  EXPECT_NE(r.diagnostics()[0].message.find("expected an object"), std::string::npos);
  std::ifstream in(std::string(CF_TEST_DATA_DIR) + "/fuzz/fuzz_thresholds_json/top_level_integer.json");
  std::ostringstream ss;
  ss << in.rdbuf();
  ASSERT_FALSE(ss.str().empty());
  auto f = load_thresholds_json(ss.str(), "f.json");
  ASSERT_FALSE(f.ok());
  EXPECT_GT(f.diagnostics()[0].line, 0);
}

TEST(Thresholds, GridMustNest) {
  auto r = load_thresholds_json(R"({"rollout": {"substep_us": 300000}})", "t.json");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.diagnostics()[0].field, "/rollout/substep_us");
}

TEST(Thresholds, TrackingStepMustDivideTheSampleStep) {
  const auto t = load_thresholds_json(R"({"tracking":{"step_us":30000}})", "t.json");
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.diagnostics().at(0).field, "/tracking/step_us");
  EXPECT_TRUE(load_thresholds_json(R"({"tracking":{"step_us":50000}})", "t.json").ok());
}

TEST(Thresholds, TheTrackedCarIsTheKinematicsCar) {
  // kinematics.tracking drives kinematics.feasibility's car; the fields are separate only because one set is
  // structural and the other decision thresholds (thresholds.hpp).
  const Thresholds t;
  EXPECT_EQ(t.tracking.wheelbase_m, t.kinematics.wheelbase_m);
  EXPECT_EQ(t.tracking.max_steer_rad, t.kinematics.max_steer_rad);
  EXPECT_EQ(t.tracking.max_accel_mps2, t.kinematics.max_accel_mps2);
  EXPECT_EQ(t.tracking.max_decel_mps2, t.kinematics.max_decel_mps2);
}

TEST(Thresholds, MissingFileIsADiagnostic) {
  auto r = load_thresholds_file("/nonexistent/thresholds.json");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.diagnostics()[0].file, "/nonexistent/thresholds.json");
}

TEST(Thresholds, CanonicalJsonRoundTripsAndIsOrdered) {
  Thresholds t;
  t.ttc.min_ttc_s = 0.1 + 0.2;  // not a short decimal: must still round-trip exactly
  t.rollout.substep_us = 50'000;
  const std::string j = thresholds_json(t);
  EXPECT_EQ(j.rfind("{\"rollout\":{\"horizon_us\":4000000,\"sample_us\":500000,\"substep_us\":50000},", 0), 0u) << j;
  auto back = load_thresholds_json(j, "canonical");
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->ttc.min_ttc_s, t.ttc.min_ttc_s);
  EXPECT_EQ(thresholds_json(*back), j);
}

TEST(Thresholds, DigestIsSha256OfCanonicalJson) {
  // FIPS 180-2 test vectors.
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  const Thresholds a;
  Thresholds b;
  b.blocked_lane.range_m = 15.5;
  EXPECT_EQ(thresholds_digest(a), sha256_hex(thresholds_json(a)));
  EXPECT_NE(thresholds_digest(a), thresholds_digest(b));
  EXPECT_EQ(thresholds_digest(a).size(), 64u);
}

TEST(Thresholds, NumberFormatting) {
  EXPECT_EQ(format_number(0.5), "0.5");
  EXPECT_EQ(format_number(-0.0), "0");
  EXPECT_EQ(format_number(std::numeric_limits<double>::infinity()), "null");
  EXPECT_EQ(std::stod(format_number(0.1 + 0.2)), 0.1 + 0.2);
  EXPECT_EQ(json_string("a\"b\\\n"), "\"a\\\"b\\\\\\n\"");
}

}  // namespace
}  // namespace cf::rules
