// BEV rendering with OpenCV (private). Geometry is converted with WorldToPixel and drawn with sub-pixel
// precision (fixed-point `shift`), anti-aliased lines; fills are exact so that tests can sample them.
#include "cf/render/render.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace cf::render {
namespace {

constexpr int kShift = 4;                 // fixed-point bits of OpenCV drawing coordinates
constexpr double kSub = 1 << kShift;
constexpr double kMarkingWidth_m = 0.15;  // painted line width
constexpr double kDoubleOffset_m = 0.12;  // half distance between the two lines of a double marking
constexpr double kDash_m = 3.0;           // dash and gap length of dashed markings
constexpr double kStopLineWidth_m = 0.4;
constexpr double kStripe_m = 0.5;         // zebra stripe width (and gap)
constexpr int kLegendRow = 18;
const int kFont = cv::FONT_HERSHEY_SIMPLEX;

cv::Scalar bgr(const Rgb& c) { return cv::Scalar(c.b, c.g, c.r); }

Rgb lighter(const Rgb& c, double f) {
  auto mix = [f](std::uint8_t v) { return static_cast<std::uint8_t>(std::lround(v + (255 - v) * f)); };
  return {mix(c.r), mix(c.g), mix(c.b)};
}

struct Canvas {
  cv::Mat img;
  const WorldToPixel& w2p;
  const Palette& pal;

  cv::Point fp(const Eigen::Vector2d& world) const {  // fixed-point pixel
    const Eigen::Vector2d p = w2p(world) - Eigen::Vector2d(0.5, 0.5);  // OpenCV: pixel centres at integers
    return {static_cast<int>(std::lround(p.x() * kSub)), static_cast<int>(std::lround(p.y() * kSub))};
  }
  int px(double metres, int min_px = 1) const {
    return std::max(min_px, static_cast<int>(std::lround(metres * w2p.pixels_per_metre())));
  }
  void fill(const std::vector<Eigen::Vector2d>& ring, const Rgb& c) {
    if (ring.size() < 3) return;
    std::vector<cv::Point> pts;
    for (const auto& q : ring) pts.push_back(fp(q));
    const cv::Point* ptr = pts.data();
    const int n = static_cast<int>(pts.size());
    cv::fillPoly(img, &ptr, &n, 1, bgr(c), cv::LINE_8, kShift);
  }
  void outline(const std::vector<Eigen::Vector2d>& ring, const Rgb& c, int thickness) {
    if (ring.size() < 2) return;
    std::vector<cv::Point> pts;
    for (const auto& q : ring) pts.push_back(fp(q));
    cv::polylines(img, pts, true, bgr(c), thickness, cv::LINE_AA, kShift);
  }
  void line(const Polyline2& pl, const Rgb& c, int thickness) {
    if (pl.size() < 2) return;
    std::vector<cv::Point> pts;
    for (const auto& q : pl) pts.push_back(fp(q));
    cv::polylines(img, pts, false, bgr(c), thickness, cv::LINE_AA, kShift);
  }
  void dashed(const Polyline2& pl, const Rgb& c, int thickness, double dash_m, double gap_m) {
    double phase = 0.0;  // distance into the current dash+gap period
    const double period = dash_m + gap_m;
    for (std::size_t i = 0; i + 1 < pl.size(); ++i) {
      const Eigen::Vector2d a = pl[i], b = pl[i + 1];
      const double len = (b - a).norm();
      double s = 0.0;
      while (s < len) {
        const bool on = phase < dash_m;
        const double step = std::min(len - s, on ? dash_m - phase : period - phase);
        if (on) {
          const Eigen::Vector2d p0 = a + (b - a) * (s / len), p1 = a + (b - a) * ((s + step) / len);
          cv::line(img, fp(p0), fp(p1), bgr(c), thickness, cv::LINE_AA, kShift);
        }
        s += step;
        phase = std::fmod(phase + step, period);
      }
    }
  }
  void dots(const Polyline2& pl, const Rgb& c, int radius, double spacing_m) {
    double carry = 0.0;
    for (std::size_t i = 0; i + 1 < pl.size(); ++i) {
      const Eigen::Vector2d a = pl[i], b = pl[i + 1];
      const double len = (b - a).norm();
      for (double s = carry; s < len; s += spacing_m)
        cv::circle(img, fp(a + (b - a) * (s / len)), radius * static_cast<int>(kSub), bgr(c), cv::FILLED, cv::LINE_AA,
                   kShift);
      carry = std::fmod(carry - len, spacing_m);
      if (carry < 0) carry += spacing_m;
    }
  }
};

/// The polyline offset to its left by `d` metres (averaged vertex normals).
Polyline2 offset(const Polyline2& pl, double d) {
  Polyline2 out;
  if (pl.size() < 2) return pl;
  for (std::size_t i = 0; i < pl.size(); ++i) {
    Eigen::Vector2d t = Eigen::Vector2d::Zero();
    if (i > 0) t += (pl[i] - pl[i - 1]).normalized();
    if (i + 1 < pl.size()) t += (pl[i + 1] - pl[i]).normalized();
    if (t.norm() < 1e-9) t = (pl[std::min(i + 1, pl.size() - 1)] - pl[i > 0 ? i - 1 : 0]).normalized();
    t.normalize();
    out.push_back(pl[i] + d * Eigen::Vector2d(-t.y(), t.x()));
  }
  return out;
}

void draw_marking(Canvas& cv, const scene::Boundary& b) {
  using scene::MarkingType;
  const Polyline2& pl = b.polyline;
  if (pl.size() < 2) return;
  const int w = cv.px(kMarkingWidth_m, 2);
  const Palette& p = cv.pal;
  switch (b.marking) {
    case MarkingType::kNone: return;
    case MarkingType::kSolid: cv.line(pl, p.marking_white, w); return;
    case MarkingType::kDashed: cv.dashed(pl, p.marking_white, w, kDash_m, kDash_m); return;
    case MarkingType::kDoubleSolid:
      cv.line(offset(pl, kDoubleOffset_m), p.marking_yellow, w);
      cv.line(offset(pl, -kDoubleOffset_m), p.marking_yellow, w);
      return;
    case MarkingType::kDoubleDashed:
      cv.dashed(offset(pl, kDoubleOffset_m), p.marking_yellow, w, kDash_m, kDash_m);
      cv.dashed(offset(pl, -kDoubleOffset_m), p.marking_yellow, w, kDash_m, kDash_m);
      return;
    case MarkingType::kSolidDashed:  // solid on the left of the polyline, dashed on the right
      cv.line(offset(pl, kDoubleOffset_m), p.marking_yellow, w);
      cv.dashed(offset(pl, -kDoubleOffset_m), p.marking_yellow, w, kDash_m, kDash_m);
      return;
    case MarkingType::kDashedSolid:
      cv.dashed(offset(pl, kDoubleOffset_m), p.marking_yellow, w, kDash_m, kDash_m);
      cv.line(offset(pl, -kDoubleOffset_m), p.marking_yellow, w);
      return;
    case MarkingType::kBottsDots: cv.dots(pl, p.marking_white, std::max(1, w / 2 + 1), 1.5); return;
    case MarkingType::kRoadEdge: cv.line(pl, p.road_edge, cv.px(0.3, 3)); return;
  }
}

std::vector<Eigen::Vector2d> box_corners(const Pose2& centre, double length_m, double width_m) {
  const Eigen::Vector2d f(std::cos(centre.yaw_rad), std::sin(centre.yaw_rad));
  const Eigen::Vector2d l(-f.y(), f.x());
  const double hl = 0.5 * length_m, hw = 0.5 * width_m;
  return {centre.position + hl * f + hw * l, centre.position - hl * f + hw * l, centre.position - hl * f - hw * l,
          centre.position + hl * f - hw * l};
}

Rgb agent_colour(const Palette& p, scene::AgentClass c) {
  switch (c) {
    case scene::AgentClass::kVehicle: return p.vehicle;
    case scene::AgentClass::kPedestrian: return p.pedestrian;
    case scene::AgentClass::kCyclist: return p.cyclist;
    case scene::AgentClass::kStaticObstacle: return p.static_obstacle;
  }
  return p.vehicle;
}

Rgb overlay_colour(const Palette& p, PathOverlay::Kind k) {
  switch (k) {
    case PathOverlay::Kind::kExecutable: return p.executable;
    case PathOverlay::Kind::kRejected: return p.rejected;
    case PathOverlay::Kind::kReference: return p.reference;
    case PathOverlay::Kind::kFallback: return p.fallback;
  }
  return p.executable;
}

Rgb stop_line_colour(const Palette& p, const scene::Scene& s, const scene::StopLine& sl) {
  switch (sl.control) {
    case scene::StopControl::kStopSign: return p.stop_sign;
    case scene::StopControl::kYield: return p.yield_line;
    case scene::StopControl::kSignal: break;
  }
  const scene::Signal* sig = sl.signal_id ? s.map.find_signal(*sl.signal_id) : nullptr;
  switch (sig ? sig->state_at(0) : scene::SignalState::kUnknown) {
    case scene::SignalState::kRed: return p.stop_red;
    case scene::SignalState::kYellow: return p.stop_yellow;
    case scene::SignalState::kGreen: return p.stop_green;
    default: return p.stop_unknown;
  }
}

void text(cv::Mat& img, const std::string& s, cv::Point at, const Rgb& c, double scale = 0.45, int thick = 1) {
  cv::putText(img, s, at, kFont, scale, bgr(c), thick, cv::LINE_AA);
}

/// Text on a dark box (readable over the map).
void label(cv::Mat& img, const std::string& s, cv::Point at, const Palette& p, double scale = 0.45) {
  int base = 0;
  const cv::Size sz = cv::getTextSize(s, kFont, scale, 1, &base);
  cv::rectangle(img, cv::Point(at.x - 3, at.y - sz.height - 3), cv::Point(at.x + sz.width + 3, at.y + base + 1),
                bgr(p.legend_background), cv::FILLED);
  text(img, s, at, p.text, scale);
}

double nice_length(double target_m) {
  const double steps[] = {1, 2, 5, 10, 20, 25, 50, 100, 200, 500, 1000, 2000, 5000};
  double best = steps[0];
  for (double s : steps)
    if (s <= target_m) best = s;
  return best;
}

void draw_scale_and_north(cv::Mat& img, const WorldToPixel& w2p, const Palette& p) {
  const int size = w2p.size_px();
  const double len_m = nice_length(0.2 * size / w2p.pixels_per_metre());
  const int len_px = static_cast<int>(std::lround(len_m * w2p.pixels_per_metre()));
  const int x0 = 14, y0 = size - 16;
  cv::rectangle(img, cv::Point(x0 - 6, y0 - 22), cv::Point(x0 + len_px + 8, y0 + 8), bgr(p.legend_background),
                cv::FILLED);
  cv::line(img, cv::Point(x0, y0), cv::Point(x0 + len_px, y0), bgr(p.text), 2);
  cv::line(img, cv::Point(x0, y0 - 5), cv::Point(x0, y0 + 4), bgr(p.text), 2);
  cv::line(img, cv::Point(x0 + len_px, y0 - 5), cv::Point(x0 + len_px, y0 + 4), bgr(p.text), 2);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g m", len_m);
  text(img, buf, cv::Point(x0 + 2, y0 - 8), p.text);
  // North arrow, top right.
  const int cx = size - 24, top = 12, bottom = 52;
  cv::rectangle(img, cv::Point(cx - 14, top - 4), cv::Point(cx + 14, bottom + 18), bgr(p.legend_background), cv::FILLED);
  cv::arrowedLine(img, cv::Point(cx, bottom), cv::Point(cx, top), bgr(p.text), 2, cv::LINE_AA, 0, 0.35);
  text(img, "N", cv::Point(cx - 6, bottom + 15), p.text, 0.5, 1);
}

cv::Mat to_mat(const Image& im) {
  cv::Mat rgb(im.height, im.width, CV_8UC3, const_cast<std::uint8_t*>(im.rgb.data()));
  cv::Mat out;
  cv::cvtColor(rgb, out, cv::COLOR_RGB2BGR);
  return out;
}

Image from_mat(const cv::Mat& bgr_img) {
  cv::Mat rgb;
  cv::cvtColor(bgr_img, rgb, cv::COLOR_BGR2RGB);
  Image im;
  im.width = rgb.cols;
  im.height = rgb.rows;
  im.rgb.assign(rgb.data, rgb.data + static_cast<std::size_t>(rgb.cols) * static_cast<std::size_t>(rgb.rows) * 3);
  return im;
}

}  // namespace

WorldToPixel::WorldToPixel(const Eigen::Vector2d& center_m, double range_m, int size_px)
    : center_(center_m), scale_(size_px / range_m), size_px_(size_px) {
  if (!(range_m > 0) || size_px <= 0) throw std::invalid_argument("WorldToPixel: range_m and size_px must be > 0");
}

Eigen::Vector2d WorldToPixel::operator()(const Eigen::Vector2d& w) const {
  return {(w.x() - center_.x()) * scale_ + 0.5 * size_px_, 0.5 * size_px_ - (w.y() - center_.y()) * scale_};
}

Eigen::Vector2d WorldToPixel::to_world(const Eigen::Vector2d& p) const {
  return {center_.x() + (p.x() - 0.5 * size_px_) / scale_, center_.y() + (0.5 * size_px_ - p.y()) / scale_};
}

WorldToPixel world_to_pixel(const scene::Scene& scene, const RenderOptions& o) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  if (o.center_m) c = *o.center_m;
  else if (!scene.ego.history.empty()) c = scene.ego.current().pose.position;
  return WorldToPixel(c, o.range_m, o.size_px);
}

Image render_scene(const scene::Scene& scene, const std::vector<PathOverlay>& overlays, const RenderOptions& o) {
  if (o.size_px < 64 || o.size_px > 8192) throw std::invalid_argument("render: size_px must be in [64, 8192]");
  if (!(o.range_m > 0) || !std::isfinite(o.range_m)) throw std::invalid_argument("render: range_m must be > 0");
  const WorldToPixel w2p = world_to_pixel(scene, o);
  const Palette& p = o.palette;
  const int size = o.size_px;

  // Legend rows: one per overlay plus the fixed key.
  const int key_rows = 3;
  const int legend_h = o.legend ? kLegendRow * (static_cast<int>(overlays.size()) + key_rows + 1) + 10 : 0;
  cv::Mat img(size + legend_h, size, CV_8UC3, bgr(p.legend_background));
  cv::Mat map = img(cv::Rect(0, 0, size, size));
  map.setTo(bgr(p.background));
  Canvas c{map, w2p, p};

  // Road surface.
  for (const auto& d : scene.map.drivable) {
    c.fill(d.outer.vertices, p.drivable);
    for (const auto& h : d.holes) c.fill(h.vertices, p.background);
  }
  for (const auto& l : scene.map.lanes) {
    if (l.left.polyline.size() < 2 || l.right.polyline.size() < 2) continue;
    std::vector<Eigen::Vector2d> ring = l.left.polyline;
    ring.insert(ring.end(), l.right.polyline.rbegin(), l.right.polyline.rend());
    c.fill(ring, p.lane);
  }
  // Crosswalks: zebra stripes perpendicular to the polygon's longest edge.
  for (const auto& cw : scene.map.crosswalks) {
    const auto& v = cw.polygon.vertices;
    if (v.size() < 3) continue;
    cv::Mat mask = cv::Mat::zeros(map.size(), CV_8U);
    {
      std::vector<cv::Point> pts;
      for (const auto& q : v) pts.push_back(c.fp(q));
      const cv::Point* ptr = pts.data();
      const int n = static_cast<int>(pts.size());
      cv::fillPoly(mask, &ptr, &n, 1, cv::Scalar(255), cv::LINE_8, kShift);
    }
    Eigen::Vector2d axis(1, 0);
    double best = -1;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const Eigen::Vector2d e = v[(i + 1) % v.size()] - v[i];
      if (e.norm() > best) best = e.norm(), axis = e.normalized();
    }
    const Eigen::Vector2d across(-axis.y(), axis.x());
    double lo = 1e300, hi = -1e300, wlo = 1e300, whi = -1e300;
    for (const auto& q : v) {
      lo = std::min(lo, q.dot(axis)), hi = std::max(hi, q.dot(axis));
      wlo = std::min(wlo, q.dot(across)), whi = std::max(whi, q.dot(across));
    }
    cv::Mat layer = map.clone();
    for (double s = lo + 0.5 * kStripe_m; s < hi; s += 2 * kStripe_m) {
      const Eigen::Vector2d a = s * axis + (wlo - 1.0) * across, b = s * axis + (whi + 1.0) * across;
      cv::line(layer, c.fp(a), c.fp(b), bgr(p.crosswalk), c.px(kStripe_m, 1), cv::LINE_8, kShift);
    }
    layer.copyTo(map, mask);
  }
  for (const auto& z : scene.map.zones) c.outline(z.polygon.vertices, p.junction, 1);
  // Markings (right boundary first so that a shared boundary shows the left lane's type last).
  for (const auto& l : scene.map.lanes) draw_marking(c, l.right);
  for (const auto& l : scene.map.lanes) draw_marking(c, l.left);
  for (const auto& sl : scene.map.stop_lines) c.line(sl.line, stop_line_colour(p, scene, sl), c.px(kStopLineWidth_m, 3));
  if (scene.route.polyline.size() >= 2) c.dashed(scene.route.polyline, p.route, 1, 1.0, 1.0);

  // Agents: future centre track, dots every second, then the box at t0 and a heading tick.
  for (const auto& a : scene.agents) {
    if (a.trajectory.empty()) continue;
    const Rgb col = agent_colour(p, a.cls);
    Polyline2 fut;
    for (std::size_t i = 0; i < a.trajectory.size(); ++i)
      if (a.trajectory.t_us[i] >= 0 && a.trajectory.is_valid(i)) fut.push_back(a.trajectory.pose[i].position);
    const Rgb fc = lighter(col, 0.45);
    c.line(fut, fc, 1);
    for (std::int64_t t = scene::kMicrosPerSecond; t <= a.trajectory.t_us.back(); t += scene::kMicrosPerSecond)
      cv::circle(map, c.fp(scene::interpolate_pose(a.trajectory, t).position), 3 * static_cast<int>(kSub), bgr(fc),
                 cv::FILLED, cv::LINE_AA, kShift);
    const Pose2 pose0 = scene::interpolate_pose(a.trajectory, 0);
    const auto corners = box_corners(pose0, a.length_m, a.width_m);
    c.fill(corners, col);
    c.outline(corners, lighter(col, 0.6), 1);
    const Eigen::Vector2d f(std::cos(pose0.yaw_rad), std::sin(pose0.yaw_rad));
    cv::line(map, c.fp(pose0.position), c.fp(pose0.position + 0.5 * a.length_m * f), bgr(lighter(col, 0.7)), 1,
             cv::LINE_AA, kShift);
  }

  // Overlays: rejected below executable below reference below fallback.
  Pose2 ego0;
  if (!scene.ego.history.empty()) ego0 = scene.ego.current().pose;
  auto to_world = [&](const Eigen::Vector2d& q) {
    const double cs = std::cos(ego0.yaw_rad), sn = std::sin(ego0.yaw_rad);
    return Eigen::Vector2d(ego0.position + Eigen::Vector2d(cs * q.x() - sn * q.y(), sn * q.x() + cs * q.y()));
  };
  const PathOverlay::Kind order[] = {PathOverlay::Kind::kRejected, PathOverlay::Kind::kExecutable,
                                     PathOverlay::Kind::kReference, PathOverlay::Kind::kFallback};
  for (const auto kind : order) {
    for (const auto& ov : overlays) {
      if (ov.kind != kind) continue;
      Polyline2 pl{ego0.position};
      for (const auto& q : ov.path_ego_m) pl.push_back(to_world(q));
      const Rgb col = overlay_colour(p, kind);
      const int w = c.px(0.35, 3);
      if (kind == PathOverlay::Kind::kFallback) c.dashed(pl, col, w, 1.5, 1.0);
      else c.line(pl, col, w);
      for (std::size_t i = 1; i < pl.size(); ++i)
        cv::circle(map, c.fp(pl[i]), (w / 2 + 2) * static_cast<int>(kSub), bgr(col), cv::FILLED, cv::LINE_AA, kShift);
    }
  }

  // Ego footprint on top.
  if (!scene.ego.history.empty()) {
    const auto& fpnt = scene.ego.footprint;
    Pose2 centre = ego0;
    centre.position += fpnt.ref_to_center_m * Eigen::Vector2d(std::cos(ego0.yaw_rad), std::sin(ego0.yaw_rad));
    const auto corners = box_corners(centre, fpnt.length_m, fpnt.width_m);
    c.fill(corners, p.ego);
    c.outline(corners, p.ego_outline, 2);
    const Eigen::Vector2d f(std::cos(ego0.yaw_rad), std::sin(ego0.yaw_rad));
    cv::arrowedLine(map, c.fp(centre.position - 0.3 * fpnt.length_m * f), c.fp(centre.position + 0.4 * fpnt.length_m * f),
                    bgr(p.ego_outline), 2, cv::LINE_AA, kShift, 0.4);
  }

  label(map, o.title.empty() ? scene.id : o.title, cv::Point(8, 20), p);
  draw_scale_and_north(map, w2p, p);

  if (o.legend) {
    int y = size + kLegendRow;
    auto swatch = [&](int x, const Rgb& col, bool dashed) {
      if (dashed) {
        cv::line(img, cv::Point(x, y - 5), cv::Point(x + 8, y - 5), bgr(col), 3);
        cv::line(img, cv::Point(x + 14, y - 5), cv::Point(x + 22, y - 5), bgr(col), 3);
      } else {
        cv::line(img, cv::Point(x, y - 5), cv::Point(x + 22, y - 5), bgr(col), 3);
      }
    };
    for (const auto& ov : overlays) {
      swatch(10, overlay_colour(p, ov.kind), ov.kind == PathOverlay::Kind::kFallback);
      std::string s = ov.label;
      switch (ov.kind) {
        case PathOverlay::Kind::kExecutable: s += "  executable"; break;
        case PathOverlay::Kind::kRejected:
          s += "  rejected" + (ov.deciding_rule.empty() ? std::string() : " by " + ov.deciding_rule);
          break;
        case PathOverlay::Kind::kReference: s += "  reference (expert)"; break;
        case PathOverlay::Kind::kFallback: s += "  (dashed)"; break;
      }
      text(img, s, cv::Point(40, y), p.text);
      y += kLegendRow;
    }
    // Fixed key.
    struct Key {
      const char* name;
      Rgb col;
    };
    const Key agents[] = {{"vehicle", p.vehicle}, {"pedestrian", p.pedestrian}, {"cyclist", p.cyclist},
                          {"static", p.static_obstacle}, {"ego", p.ego}};
    const Key lines[] = {{"solid/dashed", p.marking_white}, {"double", p.marking_yellow}, {"road edge", p.road_edge},
                         {"route", p.route}};
    const Key stops[] = {{"stop: red", p.stop_red}, {"yellow", p.stop_yellow}, {"green", p.stop_green},
                         {"unknown", p.stop_unknown}, {"stop sign", p.stop_sign}, {"yield", p.yield_line}};
    auto key_row = [&](const Key* ks, int n) {
      int x = 10;
      for (int i = 0; i < n; ++i) {
        cv::rectangle(img, cv::Point(x, y - 11), cv::Point(x + 12, y + 1), bgr(ks[i].col), cv::FILLED);
        text(img, ks[i].name, cv::Point(x + 16, y), p.text, 0.4);
        int base = 0;
        x += 16 + cv::getTextSize(ks[i].name, kFont, 0.4, 1, &base).width + 14;
      }
      y += kLegendRow;
    };
    key_row(agents, 5);
    key_row(lines, 4);
    key_row(stops, 6);
  }
  return from_mat(img);
}

Image contact_sheet(const std::vector<Image>& tiles, int columns, int tile_px) {
  if (tiles.empty() || columns <= 0 || tile_px <= 0) throw std::invalid_argument("contact_sheet: nothing to tile");
  constexpr int kGap = 4;
  std::vector<cv::Mat> scaled;
  int row_h = 0;
  for (const auto& t : tiles) {
    cv::Mat m = to_mat(t), s;
    const int h = std::max(1, static_cast<int>(std::lround(static_cast<double>(t.height) * tile_px / t.width)));
    cv::resize(m, s, cv::Size(tile_px, h), 0, 0, cv::INTER_AREA);
    row_h = std::max(row_h, h);
    scaled.push_back(s);
  }
  const int cols = std::min<int>(columns, static_cast<int>(tiles.size()));
  const int rows = (static_cast<int>(tiles.size()) + cols - 1) / cols;
  cv::Mat sheet(rows * row_h + (rows + 1) * kGap, cols * tile_px + (cols + 1) * kGap, CV_8UC3, cv::Scalar(10, 10, 10));
  for (std::size_t i = 0; i < scaled.size(); ++i) {
    const int r = static_cast<int>(i) / cols, col = static_cast<int>(i) % cols;
    scaled[i].copyTo(sheet(cv::Rect(kGap + col * (tile_px + kGap), kGap + r * (row_h + kGap), scaled[i].cols, scaled[i].rows)));
  }
  return from_mat(sheet);
}

std::string encode_png(const Image& image) {
  std::vector<std::uint8_t> buf;
  if (!cv::imencode(".png", to_mat(image), buf)) throw std::runtime_error("PNG encoding failed");
  return std::string(buf.begin(), buf.end());
}

std::optional<Image> decode_image(const std::string& bytes) {
  if (bytes.empty()) return std::nullopt;
  std::vector<std::uint8_t> buf(bytes.begin(), bytes.end());
  cv::Mat m = cv::imdecode(buf, cv::IMREAD_COLOR);
  if (m.empty()) return std::nullopt;
  return from_mat(m);
}

}  // namespace cf::render
