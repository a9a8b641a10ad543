// Bench2Drive frame reader: CARLA -> scene conventions (hand-computed examples), Python-JSON NaN handling,
// gzip handling and the schema diagnostics.

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "cf/io/bench2drive_frame.hpp"

namespace {

using cf::io::Bench2DriveFrame;
using cf::io::Bench2DriveKind;
constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

const std::string kShared = std::string(CF_SHARED_DIR) + "/data/bench2drive-synthetic/anno/";

// ---------------------------------------------------------------------------------------------------------
// Conventions

TEST(Bench2DriveConventions, PointFlipsY) {
  const Eigen::Vector3d p = cf::io::carla_to_scene_point({12.5, 201.76, 0.7});
  EXPECT_DOUBLE_EQ(p.x(), 12.5);
  EXPECT_DOUBLE_EQ(p.y(), -201.76);
  EXPECT_DOUBLE_EQ(p.z(), 0.7);
}

TEST(Bench2DriveConventions, RotationOrderIsPitchRollYawDegrees) {
  // [pitch, roll, yaw] = [10, 20, 30] deg -> roll +20 deg, pitch -10 deg, yaw -30 deg.
  const auto e = cf::io::carla_to_scene_rotation({10.0, 20.0, 30.0});
  EXPECT_NEAR(e.roll_rad, 20.0 * kDeg, 1e-15);
  EXPECT_NEAR(e.pitch_rad, -10.0 * kDeg, 1e-15);
  EXPECT_NEAR(e.yaw_rad, -30.0 * kDeg, 1e-15);
  // Yaw wraps into (-pi, pi]: CARLA yaw -179.8 deg (clockwise) -> +179.8 deg counter-clockwise.
  EXPECT_NEAR(cf::io::carla_to_scene_rotation({0.0, 0.0, -179.8}).yaw_rad, 179.8 * kDeg, 1e-12);
  EXPECT_NEAR(cf::io::carla_to_scene_rotation({0.0, 0.0, 190.0}).yaw_rad, 170.0 * kDeg, 1e-12);
}

TEST(Bench2DriveConventions, CarlaMatrixYaw90) {
  // CARLA yaw +90 deg turns x (east) towards +y_CARLA (south): the actor's forward axis is (0, 1, 0).
  const Eigen::Matrix4d m = cf::io::carla_actor_matrix({1.0, 2.0, 3.0}, {0.0, 0.0, 90.0});
  EXPECT_NEAR(m(0, 0), 0.0, 1e-15);
  EXPECT_NEAR(m(1, 0), 1.0, 1e-15);
  EXPECT_NEAR(m(0, 1), -1.0, 1e-15);
  EXPECT_DOUBLE_EQ(m(1, 3), 2.0);
  // In the scene frame the same actor faces south = -y: yaw -90 deg, translation (1, -2, 3).
  const Eigen::Matrix4d r = cf::io::carla_to_scene_transform(m);
  EXPECT_NEAR(r(0, 0), 0.0, 1e-15);
  EXPECT_NEAR(r(1, 0), -1.0, 1e-15);
  EXPECT_DOUBLE_EQ(r(1, 3), -2.0);
}

TEST(Bench2DriveConventions, PositivePitchIsNoseUp) {
  const Eigen::Matrix4d m = cf::io::carla_actor_matrix({0, 0, 0}, {90.0, 0.0, 0.0});
  EXPECT_NEAR(m(2, 0), 1.0, 1e-15);  // forward axis points up
  const Eigen::Matrix3d r = cf::io::scene_rotation_matrix(cf::io::carla_to_scene_rotation({90.0, 0.0, 0.0}));
  EXPECT_NEAR(r(2, 0), 1.0, 1e-15);  // still nose up after the flip (pitch_rh = -90 deg about +y)
}

TEST(Bench2DriveConventions, FlippedMatrixEqualsConvertedAngles) {
  // L*T*L must equal Rz(yaw_rh) Ry(pitch_rh) Rx(roll_rh) for a general rotation (doc: "verified to 0 error").
  const Eigen::Vector3d prs(-0.4, 0.3, -179.8);
  const Eigen::Matrix4d t = cf::io::carla_to_scene_transform(cf::io::carla_actor_matrix({236, 198.2, 0}, prs));
  const Eigen::Matrix3d r = cf::io::scene_rotation_matrix(cf::io::carla_to_scene_rotation(prs));
  EXPECT_LT((t.block<3, 3>(0, 0) - r).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_DOUBLE_EQ(t(1, 3), -198.2);
}

TEST(Bench2DriveConventions, ThetaIsCompass) {
  EXPECT_NEAR(cf::io::theta_to_scene_yaw(0.0), kPi / 2, 1e-15);        // north = +y in the scene frame
  EXPECT_NEAR(cf::io::theta_to_scene_yaw(kPi / 2), 0.0, 1e-15);        // east
  EXPECT_NEAR(cf::io::theta_to_scene_yaw(kPi), -kPi / 2, 1e-15);       // south
  // Synthetic frame 0: theta = radians(0.12 + 90) = 1.572891 -> yaw = -0.12 deg.
  EXPECT_NEAR(cf::io::theta_to_scene_yaw(1.572891), -0.12 * kDeg, 1e-6);
}

TEST(Bench2DriveConventions, GnssIs1p4mBehindTheOrigin) {
  const Eigen::Vector2d o = cf::io::gnss_to_actor_origin({10.0, 5.0}, kPi / 2);
  EXPECT_NEAR(o.x(), 10.0, 1e-15);
  EXPECT_NEAR(o.y(), 6.4, 1e-15);
}

TEST(Bench2DriveConventions, YawFromWorld2Actor) {
  const Eigen::Matrix4d m = cf::io::carla_actor_matrix({204.5, 208.0, 0}, {0, 0, 30.0});
  EXPECT_NEAR(cf::io::scene_yaw_from_world2actor(m.inverse()), -30.0 * kDeg, 1e-12);
}

TEST(Bench2DriveConventions, BoxFootprintIsCounterClockwise) {
  const auto poly = cf::io::box_footprint({0, 0}, kPi / 2, {2.0, 1.0});  // facing +y, 4 m x 2 m
  ASSERT_EQ(poly.vertices.size(), 4u);
  double area2 = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    const auto& a = poly.vertices[i];
    const auto& b = poly.vertices[(i + 1) % 4];
    area2 += a.x() * b.y() - a.y() * b.x();
  }
  EXPECT_NEAR(area2 / 2, 8.0, 1e-12);
  EXPECT_NEAR(poly.vertices[0].x(), 1.0, 1e-12);  // front-right
  EXPECT_NEAR(poly.vertices[0].y(), 2.0, 1e-12);
}

TEST(Bench2DriveConventions, RoadOptions) {
  EXPECT_EQ(cf::io::road_option_to_command(1), "left");
  EXPECT_EQ(cf::io::road_option_to_command(2), "right");
  EXPECT_EQ(cf::io::road_option_to_command(3), "straight");
  EXPECT_EQ(cf::io::road_option_to_command(4), "follow");
  EXPECT_EQ(cf::io::road_option_to_command(5), "change_left");
  EXPECT_EQ(cf::io::road_option_to_command(6), "change_right");
  EXPECT_FALSE(cf::io::road_option_to_command(-1));
  EXPECT_FALSE(cf::io::road_option_to_command(7));
}

// ---------------------------------------------------------------------------------------------------------
// The shared synthetic frames (values from their README)

TEST(Bench2DriveFrame, SharedSyntheticFrame0) {
  auto r = cf::io::read_bench2drive_frame_file(kShared + "00000.json.gz", 0);
  ASSERT_TRUE(r.ok()) << cf::format_diagnostic(r.diagnostics().front());
  const Bench2DriveFrame& f = r.value();
  EXPECT_EQ(f.t_us, 0);
  ASSERT_EQ(f.objects.size(), 8u);
  const auto& ego = f.ego();
  EXPECT_EQ(ego.kind, Bench2DriveKind::kEgo);
  EXPECT_EQ(ego.id, "233");
  EXPECT_NEAR(ego.location.x(), 190.0, 1e-9);
  EXPECT_NEAR(ego.location.y(), -201.76, 1e-9);
  EXPECT_NEAR(ego.yaw_rad, -0.0020944, 1e-7);
  EXPECT_NEAR(ego.rotation.pitch_rad, 0.3 * kDeg, 1e-12);
  EXPECT_NEAR(2 * ego.half_extent_m.x(), 4.8924, 1e-12);  // extent holds half sizes
  EXPECT_NEAR(ego.bbx_loc_m.x(), -0.0063, 1e-12);
  ASSERT_TRUE(ego.speed_mps);
  EXPECT_DOUBLE_EQ(*ego.speed_mps, 8.0);
  // GNSS + 1.4 m along the heading lands on the actor origin.
  const Eigen::Vector2d o = cf::io::gnss_to_actor_origin(f.gnss_xy, ego.yaw_rad);
  EXPECT_NEAR((o - ego.location.head<2>()).norm(), 0.0, 1e-5);
  ASSERT_TRUE(f.theta_rad);
  EXPECT_NEAR(cf::io::theta_to_scene_yaw(*f.theta_rad), ego.yaw_rad, 1e-6);
  // Vehicle 243: brake NaN -> missing, with a warning naming it.
  const cf::io::Bench2DriveObject* v243 = nullptr;
  for (const auto& x : f.objects)
    if (x.id == "243") v243 = &x;
  ASSERT_NE(v243, nullptr);
  EXPECT_FALSE(v243->brake);
  EXPECT_NEAR(v243->yaw_rad, 179.8 * kDeg, 1e-9);
  bool warned = false;
  for (const auto& d : r.diagnostics())
    warned = warned || (d.severity == cf::Severity::kWarning && d.field == "/bounding_boxes/3/brake" &&
                        d.message == "NaN treated as missing");
  EXPECT_TRUE(warned);
  // Kinds in file order: ego, 3 dynamic, static, walker, light, sign.
  EXPECT_EQ(f.objects[4].kind, Bench2DriveKind::kStaticVehicle);
  EXPECT_EQ(f.objects[5].kind, Bench2DriveKind::kWalker);
  EXPECT_FALSE(f.objects[5].speed_mps);  // the file's walker speed (0) is never used
  EXPECT_EQ(f.objects[6].kind, Bench2DriveKind::kTrafficLight);
  EXPECT_EQ(f.objects[6].light_state, cf::scene::SignalState::kRed);
  EXPECT_TRUE(f.objects[6].affects_ego);
  EXPECT_EQ(f.objects[7].kind, Bench2DriveKind::kTrafficSign);
  EXPECT_EQ(f.objects[7].type_id, "traffic.stop");
  // Light 261 trigger rectangle: x in [245, 248], y in [-206.9, -200.1], counter-clockwise.
  ASSERT_TRUE(f.objects[6].trigger);
  double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9, area2 = 0;
  const auto& v = f.objects[6].trigger->polygon.vertices;
  for (std::size_t i = 0; i < v.size(); ++i) {
    xmin = std::min(xmin, v[i].x()), xmax = std::max(xmax, v[i].x());
    ymin = std::min(ymin, v[i].y()), ymax = std::max(ymax, v[i].y());
    area2 += v[i].x() * v[(i + 1) % v.size()].y() - v[i].y() * v[(i + 1) % v.size()].x();
  }
  EXPECT_NEAR(xmin, 245.0, 1e-9);
  EXPECT_NEAR(xmax, 248.0, 1e-9);
  EXPECT_NEAR(ymin, -206.9, 1e-9);
  EXPECT_NEAR(ymax, -200.1, 1e-9);
  EXPECT_GT(area2, 0.0);
  // Route nodes flip y as well.
  EXPECT_NEAR(f.command_far.xy.y(), -201.75, 1e-12);
  EXPECT_EQ(f.command_far.road_option, 3);
  // IMU yaw rate: angular_velocity z is negated.
  ASSERT_TRUE(f.angular_velocity_radps);
  EXPECT_DOUBLE_EQ(f.angular_velocity_radps->z(), -0.0);
  EXPECT_DOUBLE_EQ(f.angular_velocity_radps->x(), -0.001);
  ASSERT_TRUE(f.acceleration_mps2);
  EXPECT_DOUBLE_EQ(f.acceleration_mps2->y(), -0.02);
}

TEST(Bench2DriveFrame, EverySharedSyntheticFrameParses) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(kShared)) {
    auto r = cf::io::read_bench2drive_frame_file(e.path().string(), n);
    ASSERT_TRUE(r.ok()) << e.path();
    EXPECT_EQ(r.value().objects.size(), 8u);
    ++n;
  }
  EXPECT_EQ(n, 3);
}

// ---------------------------------------------------------------------------------------------------------
// Python JSON: accept exactly NaN / Infinity / -Infinity outside strings

std::string frame_text(const std::string& theta, const std::string& speed = "8.0",
                       const std::string& ego_location = "[1.0, 2.0, 0.0]", const std::string& extra = "") {
  return "{\n"
         "  \"x\": 0.0, \"y\": 2.0, \"theta\": " + theta + ", \"speed\": " + speed + ",\n"
         "  \"x_command_near\": 5.0, \"y_command_near\": 2.0, \"command_near\": 4,\n"
         "  \"x_command_far\": 9.0, \"y_command_far\": 2.0, \"command_far\": 3,\n"
         "  \"bounding_boxes\": [\n"
         "    {\"class\": \"ego_vehicle\", \"id\": \"1\", \"type_id\": \"NaN\", \"location\": " + ego_location + ",\n"
         "     \"rotation\": [0.0, 0.0, 0.0], \"bbx_loc\": [0.0, 0.0, 0.7], \"center\": [1.0, 2.0, 0.7],\n"
         "     \"extent\": [2.4, 0.9, 0.7], \"speed\": 8.0}" + extra + "\n"
         "  ]\n"
         "}\n";
}

const std::string kVehicleNanBrake =
    ",\n    {\"class\": \"vehicle\", \"state\": \"dynamic\", \"id\": \"2\", \"location\": [9.0, 2.0, 0.0],"
    " \"rotation\": [0.0, 0.0, 0.0], \"center\": [9.0, 2.0, 0.7], \"extent\": [2.0, 1.0, 0.7],"
    " \"speed\": 5.0, \"brake\": NaN}";

TEST(Bench2DrivePythonJson, AcceptsBareNaNAndInfinities) {
  auto r = cf::io::parse_bench2drive_frame(frame_text("NaN", "Infinity", "[1.0, 2.0, 0.0]", kVehicleNanBrake),
                                           "f.json", 3);
  ASSERT_TRUE(r.ok()) << cf::format_diagnostic(r.diagnostics().front());
  EXPECT_EQ(r.value().t_us, 300000);
  EXPECT_FALSE(r.value().theta_rad);
  EXPECT_FALSE(r.value().speed_mps);
  EXPECT_EQ(r.value().ego().type_id, "NaN");  // a string "NaN" stays a string
  EXPECT_FALSE(r.value().objects[1].brake);
  ASSERT_EQ(r.diagnostics().size(), 3u);
  EXPECT_EQ(cf::format_diagnostic(r.diagnostics()[0]), "f.json: /theta: warning: NaN treated as missing");
  EXPECT_EQ(cf::format_diagnostic(r.diagnostics()[1]), "f.json: /speed: warning: Infinity treated as missing");
  EXPECT_EQ(cf::format_diagnostic(r.diagnostics()[2]),
            "f.json: /bounding_boxes/1/brake: warning: NaN treated as missing");
  auto neg = cf::io::parse_bench2drive_frame(frame_text("-Infinity"), "f.json", 0);
  ASSERT_TRUE(neg.ok());
  EXPECT_FALSE(neg.value().theta_rad);
  // speed null (docs/anno.md: "can be None") is missing without a warning.
  auto null_speed = cf::io::parse_bench2drive_frame(frame_text("1.0", "null"), "f.json", 0);
  ASSERT_TRUE(null_speed.ok());
  EXPECT_FALSE(null_speed.value().speed_mps);
  EXPECT_TRUE(null_speed.diagnostics().empty());
}

TEST(Bench2DrivePythonJson, NaNInGeometryIsAnError) {
  auto r = cf::io::parse_bench2drive_frame(frame_text("1.0", "8.0", "[NaN, 2.0, 0.0]"), "f.json", 0);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(cf::format_diagnostic(r.diagnostics().front()),
            "f.json: /bounding_boxes/0/location/0: expected a finite number, got NaN");
}

struct Rejected {
  const char* name;
  std::string theta;  // replaces the theta value on line 2
  int column;         // expected column of the error on line 2
};

class Bench2DriveRejects : public ::testing::TestWithParam<Rejected> {};

TEST_P(Bench2DriveRejects, LooserSyntaxIsAnErrorWithLineColumn) {
  const auto& p = GetParam();
  auto r = cf::io::parse_bench2drive_frame(frame_text(p.theta), "bad.json", 0);
  ASSERT_FALSE(r.ok()) << p.name;
  const auto& d = r.diagnostics().front();
  EXPECT_EQ(d.file, "bad.json");
  EXPECT_EQ(d.line, 2) << p.name << ": " << d.message;
  EXPECT_EQ(d.column, p.column) << p.name << ": " << d.message;
  EXPECT_EQ(d.message.rfind("invalid JSON: ", 0), 0u) << d.message;
}

// Line 2 is `  "x": 0.0, "y": 2.0, "theta": <value>, ...`; the value starts at column 32. The column is that of the
// first character that cannot continue the token (nlohmann's "last read"): `nan` fails at its `a`.
INSTANTIATE_TEST_SUITE_P(
    Variants, Bench2DriveRejects,
    ::testing::Values(Rejected{"lowercase_nan", "nan", 33}, Rejected{"negative_nan", "-NaN", 33},
                      Rejected{"nan_prefix", "NaNx", 32}, Rejected{"inf", "inf", 32},
                      Rejected{"plus_infinity", "+Infinity", 32}, Rejected{"single_quotes", "'1.0'", 32},
                      Rejected{"trailing_comma", "[1.0,]", 37}, Rejected{"line_comment", "1.0 // c", 36},
                      Rejected{"block_comment", "/* c */ 1.0", 32}, Rejected{"infinity_prefix", "Infinityy", 32}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(Bench2DrivePythonJson, ErrorColumnsAfterASentinelMapToTheOriginalText) {
  // Line 2: `  "x": 0.0, "y": 2.0, "theta": NaN, "speed": nan,`; the bad token starts at column 46 and fails at
  // its `a` (column 47). The NaN before it is replaced by a longer sentinel; the column must not shift.
  auto r = cf::io::parse_bench2drive_frame(frame_text("NaN", "nan"), "bad.json", 0);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.diagnostics().front().line, 2);
  EXPECT_EQ(r.diagnostics().front().column, 47);
}

// ---------------------------------------------------------------------------------------------------------
// Schema diagnostics

TEST(Bench2DriveSchema, MissingKeysWrongTypesAndUnknownClasses) {
  auto missing = cf::io::parse_bench2drive_frame(
      frame_text("1.0", "8.0", "[1.0, 2.0, 0.0]", ",\n    {\"class\": \"walker\", \"location\": [1, 2, 3]}"), "m.json",
      0);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(cf::format_diagnostic(missing.diagnostics()[0]), "m.json: /bounding_boxes/1/id: missing required key");
  EXPECT_EQ(cf::format_diagnostic(missing.diagnostics()[1]),
            "m.json: /bounding_boxes/1/rotation: missing required key");
  auto wrong = cf::io::parse_bench2drive_frame(frame_text("\"north\""), "w.json", 0);
  ASSERT_FALSE(wrong.ok());
  EXPECT_EQ(cf::format_diagnostic(wrong.diagnostics()[0]), "w.json: /theta: expected number, got string");
  auto arr = cf::io::parse_bench2drive_frame(frame_text("1.0", "8.0", "[1.0, 2.0]"), "a.json", 0);
  ASSERT_FALSE(arr.ok());
  EXPECT_EQ(cf::format_diagnostic(arr.diagnostics()[0]),
            "a.json: /bounding_boxes/0/location: expected an array of 3 numbers, got an array of 2");
  auto cls = cf::io::parse_bench2drive_frame(
      frame_text("1.0", "8.0", "[1.0, 2.0, 0.0]", ",\n    {\"class\": \"ufo\", \"id\": \"9\"}"), "c.json", 0);
  ASSERT_FALSE(cls.ok());
  EXPECT_EQ(cf::format_diagnostic(cls.diagnostics()[0]),
            "c.json: /bounding_boxes/1/class: unknown class \"ufo\" (expected ego_vehicle, vehicle, walker, "
            "traffic_light or traffic_sign)");
  auto dup = cf::io::parse_bench2drive_frame(
      frame_text("1.0", "8.0", "[1.0, 2.0, 0.0]",
                 ",\n    {\"class\": \"traffic_light\", \"id\": \"1\", \"location\": [1, 2, 3], \"state\": 7}"),
      "d.json", 0);
  ASSERT_FALSE(dup.ok());
  EXPECT_EQ(cf::format_diagnostic(dup.diagnostics()[0]),
            "d.json: /bounding_boxes/1/state: unknown traffic light state 7 (expected 0..4)");
  bool has_dup = false, has_trigger = false;
  for (const auto& d : dup.diagnostics()) {
    has_dup = has_dup || cf::format_diagnostic(d) ==
                             "d.json: /bounding_boxes/1/id: duplicate id \"1\" (also at /bounding_boxes/0)";
    has_trigger = has_trigger || d.field == "/bounding_boxes/1/trigger_volume_location";
  }
  EXPECT_TRUE(has_dup);
  EXPECT_TRUE(has_trigger);
}

// An integer field beyond int (a traffic light's state of 2^40 or -2^40) is a located error, never a
// conversion to int (undefined behaviour); a float there is a type error.
TEST(Bench2DriveSchema, AnIntegerBeyondIntIsALocatedError) {
  for (const char* state : {"1099511627776", "-1099511627776"}) {
    auto r = cf::io::parse_bench2drive_frame(
        frame_text("1.0", "8.0", "[1.0, 2.0, 0.0]",
                   std::string(",\n    {\"class\": \"traffic_light\", \"id\": \"2\", \"location\": [1, 2, 3], "
                               "\"trigger_volume_location\": [1, 2, 3], \"state\": ") + state + "}"),
        "i.json", 0);
    ASSERT_FALSE(r.ok()) << state;
    EXPECT_EQ(cf::format_diagnostic(r.diagnostics()[0]),
              std::string("i.json: /bounding_boxes/1/state: integer out of range: ") + state);
  }
  auto f = cf::io::parse_bench2drive_frame(
      frame_text("1.0", "8.0", "[1.0, 2.0, 0.0]",
                 ",\n    {\"class\": \"traffic_light\", \"id\": \"2\", \"location\": [1, 2, 3], "
                 "\"trigger_volume_location\": [1, 2, 3], \"state\": 2.5}"),
      "i.json", 0);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(cf::format_diagnostic(f.diagnostics()[0]), "i.json: /bounding_boxes/1/state: expected integer, got number");
}

TEST(Bench2DriveSchema, ErrorsPerFrameAreCapped) {
  std::string boxes;
  for (int i = 0; i < 25; ++i) boxes += ",\n    {\"class\": \"walker\"}";  // 5 missing keys each
  auto r = cf::io::parse_bench2drive_frame(frame_text("1.0", "8.0", "[1.0, 2.0, 0.0]", boxes), "cap.json", 0);
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.diagnostics().size(), 21u);
  EXPECT_EQ(r.diagnostics()[0].field, "/bounding_boxes/1/id");
  EXPECT_EQ(cf::format_diagnostic(r.diagnostics()[20]), "cap.json: note: 105 more errors in this frame");
}

TEST(Bench2DriveSchema, FirstBoxMustBeTheEgo) {
  auto r = cf::io::parse_bench2drive_frame(
      "{\"x\": 0, \"y\": 0, \"x_command_near\": 0, \"y_command_near\": 0, \"command_near\": 4,"
      " \"x_command_far\": 0, \"y_command_far\": 0, \"command_far\": 4,"
      " \"bounding_boxes\": [{\"class\": \"vehicle\", \"id\": \"5\"}]}",
      "e.json", 0);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(cf::format_diagnostic(r.diagnostics()[0]),
            "e.json: /bounding_boxes/0/class: expected \"ego_vehicle\" (element 0 is the ego), got \"vehicle\"");
}

// ---------------------------------------------------------------------------------------------------------
// gzip

TEST(Bench2DriveGzip, TruncatedAndFakeGzipAreErrors) {
  const std::string dir = ::testing::TempDir();
  std::ifstream in(kShared + "00000.json.gz", std::ios::binary);
  std::string whole((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string cut = dir + "/b2d_cut.json.gz";
  std::ofstream(cut, std::ios::binary) << whole.substr(0, whole.size() - 12);
  auto r = cf::io::read_bench2drive_frame_file(cut, 0);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(cf::format_diagnostic(r.diagnostics()[0]),
            cut + ": truncated gzip data: stream ends after " + std::to_string(whole.size() - 12) +
                " compressed bytes without its end marker");
  // A flipped byte in the deflate data or trailer fails the CRC / stream check.
  std::string flipped = whole;
  flipped[flipped.size() - 6] = static_cast<char>(flipped[flipped.size() - 6] ^ 0x55);
  const std::string bad = dir + "/b2d_crc.json.gz";
  std::ofstream(bad, std::ios::binary) << flipped;
  auto c = cf::io::read_bench2drive_frame_file(bad, 0);
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.diagnostics()[0].message, "corrupt gzip data: incorrect data check");
  const std::string fake = dir + "/b2d_fake.json.gz";
  std::ofstream(fake, std::ios::binary) << "{\"x\": 1}";
  auto f = cf::io::read_bench2drive_frame_file(fake, 0);
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.diagnostics()[0].message, "not gzip data (missing the 1f 8b magic bytes)");
  auto none = cf::io::read_bench2drive_frame_file(dir + "/does_not_exist.json.gz", 0);
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.diagnostics()[0].message, "cannot open file");
}

}  // namespace

// Fuzzer finding (fuzz_bench2drive_frame): a number beyond double threw out of the reader.
TEST(Bench2DriveSchema, NumberBeyondDoubleIsALocatedError) {
  const std::string text = "{\n    \"x\": 11e9309993,\n    \"y\": 2\n}\n";
  auto r = cf::io::parse_bench2drive_frame(text, "f.json", 0);
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.diagnostics().size(), 1u);
  EXPECT_EQ(r.diagnostics()[0].file, "f.json");
  EXPECT_EQ(r.diagnostics()[0].line, 2);
  EXPECT_EQ(r.diagnostics()[0].message, "invalid JSON: number out of range '11e9309993'");
}

// Fuzzer finding (fuzz_bench2drive_frame): the top-level type error had neither line nor pointer.
TEST(Bench2DriveSchema, TopLevelNonObjectIsALocatedError) {
  auto r = cf::io::parse_bench2drive_frame("\n  \"frame\"\n", "f.json", 0);
  ASSERT_FALSE(r.ok());
  ASSERT_EQ(r.diagnostics().size(), 1u);
  EXPECT_EQ(r.diagnostics()[0].line, 2);
  EXPECT_EQ(r.diagnostics()[0].column, 3);
  EXPECT_EQ(r.diagnostics()[0].message, "expected a JSON object at the top level, got string");
}
