// `cfgen render` end to end: the PNG is decoded with OpenCV and pixels are compared at known world positions
// (through the world -> pixel mapping `render --json` prints), never PNG bytes; the --grid contact sheet;
// `cfgen audit --render DIR` (one picture per disagreeing tuple); bad inputs leave no PNG.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <set>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli_fixture.hpp"

using namespace cf::cli::testing;

namespace {

const std::string kScenes = repo("examples/scenes");

using Rgb = std::array<int, 3>;
// The fixed palette (cf::render::Palette).
constexpr Rgb kRoadEdge{200, 120, 40}, kWhite{235, 235, 235}, kYellow{240, 200, 40}, kLane{72, 72, 78},
    kStopRed{230, 30, 30}, kVehicle{60, 120, 230}, kEgo{250, 250, 250}, kExecutable{0, 230, 90},
    kRejected{255, 60, 200}, kReference{0, 200, 255}, kSheetGap{10, 10, 10};

struct Picture {
  cv::Mat bgr;
  json info;  // render --json
  /// Pixel (col, row) of a world point in the map panel.
  cv::Point pixel(double x, double y) const {
    const double s = info.at("pixels_per_metre"), half = 0.5 * info.at("map_size_px").get<double>();
    const double cx = info.at("center_m")[0], cy = info.at("center_m")[1];
    return {static_cast<int>(std::floor((x - cx) * s + half)), static_cast<int>(std::floor(half - (y - cy) * s))};
  }
  Rgb at(cv::Point p) const {
    const auto& v = bgr.at<cv::Vec3b>(p.y, p.x);
    return {v[2], v[1], v[0]};
  }
  Rgb at_world(double x, double y) const { return at(pixel(x, y)); }
  /// The world point is inside the map panel and clear of the annotations drawn over it (title top left,
  /// north arrow top right, scale bar bottom left).
  bool clear_in_map(double x, double y) const {
    const cv::Point p = pixel(x, y);
    const int size = info.at("map_size_px");
    return p.x >= 2 && p.y >= 40 && p.x < size - 50 && p.y < size - 40;
  }
  /// Some pixel of the 3x3 block around the world point is within `tol` of `c` in every channel (edges of
  /// anti-aliased lines).
  bool near(double x, double y, const Rgb& c, int tol = 30) const {
    const cv::Point p = pixel(x, y);
    for (int dr = -1; dr <= 1; ++dr)
      for (int dc = -1; dc <= 1; ++dc) {
        const Rgb q = at({p.x + dc, p.y + dr});
        if (std::abs(q[0] - c[0]) <= tol && std::abs(q[1] - c[1]) <= tol && std::abs(q[2] - c[2]) <= tol) return true;
      }
    return false;
  }
};

std::string show(const Rgb& c) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "(%d,%d,%d)", c[0], c[1], c[2]);
  return buf;
}

Picture render(const std::string& args, const fs::path& out) {
  Picture p;
  const CliRun r = run_cfgen("render " + args + " -o " + out.string() + " --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  if (r.exit_code != 0) return p;
  p.info = json::parse(r.out);
  p.bgr = cv::imread(out.string(), cv::IMREAD_COLOR);
  EXPECT_FALSE(p.bgr.empty()) << out;
  return p;
}

/// Distance from point q to the polyline through pts.
double dist_to_polyline(const std::vector<std::array<double, 2>>& pts, double qx, double qy) {
  double best = 1e300;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const double ax = pts[i][0], ay = pts[i][1], dx = pts[i + 1][0] - ax, dy = pts[i + 1][1] - ay;
    const double l2 = dx * dx + dy * dy;
    const double t = l2 > 0 ? std::clamp(((qx - ax) * dx + (qy - ay) * dy) / l2, 0.0, 1.0) : 0.0;
    best = std::min(best, std::hypot(qx - ax - t * dx, qy - ay - t * dy));
  }
  return best;
}

/// World polyline drawn for a tuple path (ego frame at t0 -> world with the scene's ego pose), from the ego.
std::vector<std::array<double, 2>> world_path(const json& path_ego, const json& ego_pose) {
  const double x0 = ego_pose[0], y0 = ego_pose[1], yaw = ego_pose[2];
  std::vector<std::array<double, 2>> out{{x0, y0}};
  for (const auto& p : path_ego) {
    const double x = p[0], y = p[1];
    out.push_back({x0 + std::cos(yaw) * x - std::sin(yaw) * y, y0 + std::sin(yaw) * x + std::cos(yaw) * y});
  }
  return out;
}

}  // namespace

TEST(CmdRender, PixelsAtKnownWorldPositionsOfRedLight) {
  Scratch dir("render");
  const auto tuples = generate(kScenes, dir / "t.jsonl");
  const Picture pic = render(kScenes + "/red_light.json --tuples " + (dir / "t.jsonl").string(), dir / "red.png");
  ASSERT_FALSE(pic.bgr.empty());
  // Size and mapping: 800 px for 80 m around the ego at (0, 0); the legend is below the map.
  EXPECT_EQ(pic.info.at("map_size_px"), 800);
  EXPECT_EQ(pic.info.at("pixels_per_metre"), 10.0);
  EXPECT_EQ(pic.info.at("center_m"), json({0.0, 0.0}));
  EXPECT_EQ(pic.bgr.cols, 800);
  EXPECT_EQ(pic.bgr.cols, pic.info.at("width").get<int>());
  EXPECT_EQ(pic.bgr.rows, pic.info.at("height").get<int>());
  EXPECT_GT(pic.bgr.rows, 800);
  int red_tuples = 0, rejected = 0, executable = 0, reference = 0, fallback_used = 0;
  for (const auto& t : tuples) {
    if (t.at("scene_id") != "red_light") continue;
    ++red_tuples;
    if (t.at("origin") == "reference") ++reference;
    else (t.at("executable") == true ? executable : rejected) += 1;
    fallback_used += t.at("fallback_used") == true;
  }
  EXPECT_EQ(pic.info.at("tuples"), red_tuples);
  EXPECT_EQ(pic.info.at("overlays"), json({{"executable", executable}, {"rejected", rejected}, {"reference", reference},
                                           {"fallback", fallback_used > 0 ? 1 : 0}}));

  // Markings (scene: in_r/in_l boundaries at y = -1.75 road edge, y = 1.75 dashed from x = -60 with 3 m
  // dashes and gaps, so x = -16.5 is mid-dash and -19.5 mid-gap; the cross street's double solid at x = 23.5).
  EXPECT_TRUE(pic.near(-20.0, -1.75, kRoadEdge)) << show(pic.at_world(-20.0, -1.75));
  EXPECT_TRUE(pic.near(-16.5, 1.75, kWhite)) << show(pic.at_world(-16.5, 1.75));
  EXPECT_EQ(pic.at_world(-19.5, 1.75), kLane);
  EXPECT_TRUE(pic.near(23.5, -20.0, kYellow)) << show(pic.at_world(23.5, -20.0));
  // Stop line sl_main at x = 20 (signal red for the horizon), clear of the candidate paths at y = 0.
  EXPECT_TRUE(pic.near(20.0, -1.0, kStopRed)) << show(pic.at_world(20.0, -1.0));
  // car_cross: 4.5 x 1.8 m box centred at (25.25, -30) heading north; a point inside, off its heading tick.
  EXPECT_EQ(pic.at_world(24.8, -31.0), kVehicle);
  // Ego footprint (4.8 x 2 m at the origin), off its heading arrow.
  EXPECT_EQ(pic.at_world(-1.5, 0.6), kEgo);

  // Candidate paths: the terminal dot of every candidate that no later-drawn (higher) path comes within 1 m
  // of has its label's colour (drawn rejected < executable < reference).
  const json ego = json::parse(slurp(kScenes + "/red_light.json")).at("ego").at("history").back().at("pose");
  std::vector<std::pair<int, std::vector<std::array<double, 2>>>> paths;  // (layer, polyline)
  for (const auto& t : tuples) {
    if (t.at("scene_id") != "red_light") continue;
    const int layer = t.at("origin") == "reference" ? 2 : t.at("executable") == true ? 1 : 0;
    paths.emplace_back(layer, world_path(t.at("candidate").at("path"), ego));
    if (t.at("fallback_used") == true) paths.emplace_back(3, world_path(t.at("path"), ego));
  }
  int checked_rejected = 0;
  for (const auto& [layer, pl] : paths) {
    if (layer == 3) continue;
    const auto& q = pl.back();
    bool covered = std::hypot(q[0] - ego[0].get<double>(), q[1] - ego[1].get<double>()) < 4.0 ||
                   !pic.clear_in_map(q[0], q[1]);
    for (const auto& [other, opl] : paths)
      if (other > layer && dist_to_polyline(opl, q[0], q[1]) < 1.0) covered = true;
    if (covered) continue;
    const Rgb want = layer == 0 ? kRejected : layer == 1 ? kExecutable : kReference;
    EXPECT_EQ(pic.at_world(q[0], q[1]), want) << "terminal point (" << q[0] << ", " << q[1] << ") layer " << layer;
    checked_rejected += layer == 0;
  }
  EXPECT_GT(checked_rejected, 0) << "no rejected candidate is visible on its own";
}

TEST(CmdRender, ExecutableCandidateIsGreenWhereNothingCoversIt) {
  Scratch dir("render");
  // multi_lane_leader: "change to the right lane" is executable and leaves the expert's lane.
  const auto tuples = generate(kScenes + "/multi_lane_leader.json", dir / "t.jsonl");
  const Picture pic = render(kScenes + "/multi_lane_leader.json --tuples " + (dir / "t.jsonl").string(), dir / "m.png");
  ASSERT_FALSE(pic.bgr.empty());
  const json ego = json::parse(slurp(kScenes + "/multi_lane_leader.json")).at("ego").at("history").back().at("pose");
  std::vector<std::pair<int, std::vector<std::array<double, 2>>>> paths;
  for (const auto& t : tuples) {
    const int layer = t.at("origin") == "reference" ? 2 : t.at("executable") == true ? 1 : 0;
    paths.emplace_back(layer, world_path(t.at("candidate").at("path"), ego));
    if (t.at("fallback_used") == true) paths.emplace_back(3, world_path(t.at("path"), ego));
  }
  int green = 0;
  for (const auto& [layer, pl] : paths) {
    if (layer != 1) continue;
    for (std::size_t i = 3; i < pl.size(); ++i) {
      const auto& q = pl[i];
      bool covered = !pic.clear_in_map(q[0], q[1]);
      for (const auto& [other, opl] : paths)
        if (other > layer && dist_to_polyline(opl, q[0], q[1]) < 1.0) covered = true;
      if (covered) continue;
      EXPECT_TRUE(pic.near(q[0], q[1], kExecutable, 0)) << "(" << q[0] << ", " << q[1] << ") " << show(pic.at_world(q[0], q[1]));
      ++green;
    }
  }
  EXPECT_GT(green, 0);
}

TEST(CmdRender, GridContactSheetTilesTheFirstNScenes) {
  Scratch dir("render");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(kScenes))
    if (e.path().extension() == ".json") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 5u);

  const Picture sheet = render(kScenes + " --grid 3 --size 200", dir / "sheet.png");
  ASSERT_FALSE(sheet.bgr.empty());
  EXPECT_EQ(sheet.info.at("columns"), 2);  // ceil(sqrt(3))
  EXPECT_EQ(sheet.info.at("rows"), 2);
  ASSERT_EQ(sheet.info.at("tiles").size(), 3u);
  int tile_h = 0;
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(sheet.info.at("tiles")[i].at("file"), files[i]);
    EXPECT_EQ(sheet.info.at("tiles")[i].at("width"), 200);
    tile_h = std::max(tile_h, sheet.info.at("tiles")[i].at("height").get<int>());
  }
  // 2 columns of 200 px and 2 rows of the tallest tile, 4-px gaps around and between.
  EXPECT_EQ(sheet.bgr.cols, 2 * 200 + 3 * 4);
  EXPECT_EQ(sheet.bgr.rows, 2 * tile_h + 3 * 4);
  auto px = [&](int col, int row) {
    const auto& v = sheet.bgr.at<cv::Vec3b>(row, col);
    return Rgb{v[2], v[1], v[0]};
  };
  EXPECT_EQ(px(1, 1), kSheetGap);
  EXPECT_EQ(px(4 + 200 + 1, 50), kSheetGap);               // gap between the columns
  EXPECT_EQ(px(4 + 200 + 4 + 100, 4 + tile_h + 4 + 50), kSheetGap);  // empty fourth cell
  // Each tile is the scene's own picture at that size (tile_px = --size: no scaling).
  for (int i = 0; i < 3; ++i) {
    const Picture one = render(files[i] + " --size 200", dir / ("one" + std::to_string(i) + ".png"));
    ASSERT_FALSE(one.bgr.empty());
    const int c0 = 4 + (i % 2) * (200 + 4), r0 = 4 + (i / 2) * (tile_h + 4);
    const cv::Mat tile = sheet.bgr(cv::Rect(c0, r0, one.bgr.cols, one.bgr.rows));
    EXPECT_EQ(cv::norm(tile, one.bgr, cv::NORM_INF), 0.0) << "tile " << i << " differs from " << files[i];
  }
  // More tiles asked for than there are scenes: all of them, ceil(sqrt(n)) columns.
  const Picture all = render(kScenes + " --grid 50 --size 100", dir / "all.png");
  ASSERT_FALSE(all.bgr.empty());
  const int n = static_cast<int>(files.size());
  const int cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  EXPECT_EQ(all.info.at("tiles").size(), files.size());
  EXPECT_EQ(all.info.at("columns"), cols);
  EXPECT_EQ(all.bgr.cols, cols * 100 + (cols + 1) * 4);
}

TEST(CmdRender, AuditRenderDrawsEveryDisagreeingTuple) {
  Scratch dir("render");
  auto tuples = generate(kScenes, dir / "t.jsonl");
  // Two disagreeing tuples: a clearance measurement edited below the threshold, a drivable-area threshold
  // edited away from the digest's value.
  std::set<std::string> want;
  int edited = 0;
  for (auto& t : tuples) {
    if (edited == 2 || t.at("origin") != "counterfactual" || t.at("executable") != true) continue;
    for (auto& r : t["rules"]) {
      if (edited == 0 && r["rule"] == "safety.clearance" && r["verdict"] == "pass") r["measured"] = 0.05, ++edited, want.insert(t["tuple_id"]);
      else if (edited == 1 && r["rule"] == "map.drivable_area") r["threshold"] = 0.4, ++edited, want.insert(t["tuple_id"]);
    }
  }
  ASSERT_EQ(want.size(), 2u);
  write_jsonl(dir / "edited.jsonl", tuples);
  const fs::path pics = dir / "pics";
  const CliRun r = run_cfgen("audit " + (dir / "edited.jsonl").string() + " --scenes " + kScenes + " --render " +
                          pics.string() + " --max-disagree 2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out).at("audit").at("disagreeing_tuples"), 2);
  std::set<std::string> got;
  for (const auto& e : fs::directory_iterator(pics)) got.insert(e.path().filename().string());
  std::set<std::string> expected;
  for (std::string id : want) {
    for (char& c : id)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) c = '_';
    expected.insert(id + ".png");
  }
  EXPECT_EQ(got, expected);
  for (const auto& f : got) {
    const cv::Mat m = cv::imread((pics / f).string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(m.empty()) << f;
    EXPECT_EQ(m.cols, 800) << f;
    EXPECT_GT(m.rows, 800) << f;
  }
  // No disagreement: the directory is made but stays empty.
  const CliRun clean = run_cfgen("audit " + (dir / "t.jsonl").string() + " --scenes " + kScenes + " --render " +
                              (dir / "none").string());
  EXPECT_EQ(clean.exit_code, 0) << clean.err;
  EXPECT_TRUE(fs::is_empty(dir / "none"));
}

TEST(CmdRender, BadInputsGiveAnErrorAndNoPicture) {
  Scratch dir("render");
  const fs::path out = dir / "out.png";
  // A missing scene file.
  const CliRun missing = run_cfgen("render " + (dir / "nope.json").string() + " -o " + out.string());
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("nope.json"), std::string::npos) << missing.err;
  EXPECT_FALSE(fs::exists(out));
  // An invalid scene file: diagnostics with file and line.
  const CliRun bad = run_cfgen("render " + repo("tests/data/bad/missing_required.json") + " -o " + out.string());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("missing_required.json:"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(out));
  // Tuples of another scene only.
  generate(kScenes + "/red_light.json", dir / "red.jsonl");
  const CliRun other = run_cfgen("render " + kScenes + "/blocked_lane.json --tuples " + (dir / "red.jsonl").string() +
                              " -o " + out.string());
  EXPECT_EQ(other.exit_code, 1);
  EXPECT_NE(other.err.find("no tuple of scene \"blocked_lane\" in the --tuples files (they hold scenes \"red_light\")"),
            std::string::npos)
      << other.err;
  EXPECT_FALSE(fs::exists(out));
  // A tuples file with an invalid line: its diagnostic, nothing drawn.
  write_text(dir / "broken.jsonl", slurp(dir / "red.jsonl") + "{\"format\": 1}\n");
  const CliRun broken = run_cfgen("render " + kScenes + "/red_light.json --tuples " + (dir / "broken.jsonl").string() +
                               " -o " + out.string());
  EXPECT_EQ(broken.exit_code, 1);
  const int line = static_cast<int>(read_jsonl(dir / "red.jsonl").size()) + 1;
  EXPECT_NE(broken.err.find("broken.jsonl:" + std::to_string(line) + ": "), std::string::npos) << broken.err;
  EXPECT_FALSE(fs::exists(out));
  // An output directory that does not exist: a diagnostic naming the file, exit 1.
  const CliRun nodir = run_cfgen("render " + kScenes + "/red_light.json -o " + (dir / "no" / "such" / "x.png").string());
  EXPECT_EQ(nodir.exit_code, 1);
  EXPECT_NE(nodir.err.find("x.png: error: cannot write the picture"), std::string::npos) << nodir.err;
  // --grid on an empty directory.
  fs::create_directories(dir / "empty");
  const CliRun empty = run_cfgen("render " + (dir / "empty").string() + " --grid 2 -o " + out.string());
  EXPECT_EQ(empty.exit_code, 1);
  EXPECT_NE(empty.err.find("no scene files"), std::string::npos) << empty.err;
  EXPECT_FALSE(fs::exists(out));
}
