// Bench2Drive clip -> scenes: frame window, history/future assembly, map crop, signals and route.
// See cf/io/bench2drive.hpp for the conventions and docs/bench2drive.md for the decisions.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <numbers>
#include <regex>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "cf/io/bench2drive.hpp"
#include "cf/io/opendrive_lookup.hpp"

namespace cf::io {

std::string bench2drive_failure_reason(const std::vector<Diagnostic>& errors) {
  for (const auto& d : errors) {
    if (d.severity != Severity::kError) continue;
    const std::string& m = d.message;
    if (m.find("gzip") != std::string::npos) return "gzip";
    if (m.rfind("invalid JSON", 0) == 0 || m.find("\\u0000") != std::string::npos) return "json";
    if (m.rfind("cannot open", 0) == 0) return "missing_file";
  }
  for (const auto& d : errors)
    if (d.severity == Severity::kError && d.message.rfind("unknown class", 0) == 0) return "unknown_class";
  return "schema";
}

namespace {

namespace fs = std::filesystem;
using scene::Scene;

constexpr int kHistorySamples = 4;
constexpr int kHistoryStrideFrames = 5;  // 2 Hz at 10 Hz
constexpr int kFutureFrames = 40;        // 4.0 s
constexpr int kFutureCheckStride = 5;    // the 0.5 s rollout grid must be covered
constexpr double kFrameS = 0.1;
constexpr std::int64_t kHorizonUs = kFutureFrames * kBench2DriveFrameUs;
constexpr double kMinBoxSizeM = 0.1;  // props may report zero extent; native scenes need sizes > 0

// ---------------------------------------------------------------------------------------------------------
// Small 2-D geometry (cf_io must not depend on cf_geometry)

bool point_in_polygon(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  bool inside = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const auto& a = poly[i];
    const auto& b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      inside = !inside;
  }
  return inside;
}

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

bool segments_intersect(const Eigen::Vector2d& p1, const Eigen::Vector2d& p2, const Eigen::Vector2d& q1,
                        const Eigen::Vector2d& q2) {
  const double d1 = cross2(q2 - q1, p1 - q1), d2 = cross2(q2 - q1, p2 - q1);
  const double d3 = cross2(p2 - p1, q1 - p1), d4 = cross2(p2 - p1, q2 - p1);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0));
}

bool polyline_crosses(const Polyline2& line, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  for (std::size_t i = 1; i < line.size(); ++i)
    if (segments_intersect(line[i - 1], line[i], a, b)) return true;
  return false;
}

/// Heading of the polyline segment nearest to p, and the distance to it.
std::pair<double, double> nearest_heading(const Polyline2& line, const Eigen::Vector2d& p) {
  double best = std::numeric_limits<double>::infinity(), heading = 0.0;
  for (std::size_t i = 1; i < line.size(); ++i) {
    const Eigen::Vector2d ab = line[i] - line[i - 1];
    const double len2 = ab.squaredNorm();
    if (len2 <= 0.0) continue;
    const double t = std::clamp((p - line[i - 1]).dot(ab) / len2, 0.0, 1.0);
    const double d = (line[i - 1] + t * ab - p).norm();
    if (d < best) {
      best = d;
      heading = std::atan2(ab.y(), ab.x());
    }
  }
  return {heading, best};
}

// ---------------------------------------------------------------------------------------------------------
// A town map with its lane locator (the OpenDRIVE reader's grid index), built once per town.

struct IndexedMap {
  scene::Map map;
  LaneLocator locator;

  explicit IndexedMap(scene::Map m) : map(sorted(std::move(m))), locator(map) {}

  static scene::Map sorted(scene::Map m) {
    scene::Scene tmp;
    tmp.map = std::move(m);
    scene::sort_by_id(tmp);
    return std::move(tmp.map);
  }

  /// The lanes whose surface contains p, sorted by id.
  std::vector<const scene::Lane*> lanes_at(const Eigen::Vector2d& p) const {
    std::vector<const scene::Lane*> out;
    for (const auto& id : locator.lanes_at(p))
      if (const auto* l = map.find_lane(id)) out.push_back(l);
    return out;
  }

  /// The map restricted to `radius` around `c`, every reference resolving (cf::io::crop_map).
  scene::Map crop(const Eigen::Vector2d& c, double radius) const { return crop_map(map, c, radius); }
};

// ---------------------------------------------------------------------------------------------------------
// Frames of one clip, loaded on demand and evicted behind the window.

struct FrameSlot {
  std::optional<Bench2DriveFrame> frame;
  std::string reason;  // why it is unusable
  std::vector<Diagnostic> errors;
};

struct ClipFrames {
  std::map<int, std::string> files;  // index -> path
  std::map<int, FrameSlot> loaded;
};

}  // namespace

// ---------------------------------------------------------------------------------------------------------

struct Bench2DriveConverter::Impl {
  Bench2DriveOptions options;
  std::map<std::string, std::unique_ptr<IndexedMap>> maps;
  std::map<std::string, LeaderboardRoute> routes;
  Bench2DriveStats stats;

  // Per-clip state.
  ClipFrames clip;
  const IndexedMap* map = nullptr;
  const LeaderboardRoute* route = nullptr;
  std::optional<Bench2DriveClipName> name;
  std::string clip_name;
  const DiagnosticSink* sink = nullptr;
  bool failed = false;

  void emit(const Diagnostic& d) {
    if (d.severity == Severity::kError) {
      ++stats.errors;
      if (options.strict) failed = true;
    } else if (d.severity == Severity::kWarning) {
      ++stats.warnings;
    }
    if (sink && *sink) (*sink)(d);
  }

  const Bench2DriveFrame* frame(int idx) {
    auto it = clip.loaded.find(idx);
    if (it == clip.loaded.end()) {
      FrameSlot slot;
      auto f = clip.files.find(idx);
      if (f == clip.files.end()) {
        slot.reason = "missing_file";
      } else {
        ++stats.frames_read;
        auto r = read_bench2drive_frame_file(f->second, idx);
        for (const auto& d : r.diagnostics()) emit(d);
        if (r.ok()) {
          slot.frame = std::move(r).value();
        } else {
          slot.reason = bench2drive_failure_reason(r.diagnostics());
          ++stats.bad_frames[slot.reason];
        }
      }
      it = clip.loaded.emplace(idx, std::move(slot)).first;
    }
    return it->second.frame ? &*it->second.frame : nullptr;
  }

  static const Bench2DriveObject* find(const Bench2DriveFrame* f, const std::string& id) {
    if (!f) return nullptr;
    for (const auto& o : f->objects)
      if (o.id == id) return &o;
    return nullptr;
  }

  /// Finite-difference speed (m/s) of an object's box centre at frame idx: backward, else forward.
  std::optional<double> fd_speed(int idx, const std::string& id, bool use_location) {
    const Bench2DriveObject* o = find(frame(idx), id);
    if (!o) return std::nullopt;
    auto xy = [&](const Bench2DriveObject* x) -> Eigen::Vector2d {
      return use_location ? x->location.head<2>() : x->center.head<2>();
    };
    if (const auto* prev = find(frame(idx - 1), id)) return (xy(o) - xy(prev)).norm() / kFrameS;
    if (const auto* next = find(frame(idx + 1), id)) return (xy(next) - xy(o)).norm() / kFrameS;
    return std::nullopt;
  }

  double ego_speed(int idx, const Bench2DriveFrame& f) {
    const auto& e = f.ego();
    if (e.speed_mps) return *e.speed_mps;
    if (f.speed_mps) return *f.speed_mps;
    if (auto v = fd_speed(idx, e.id, true)) return *v;
    return 0.0;
  }

  bool convert(const std::string& clip_dir, const SceneSink& on_scene);
  std::optional<Scene> assemble(int d, const Bench2DriveFrame& f0);
  void add_signals(Scene& scene, int d, const Bench2DriveFrame& f0, const std::vector<int>& window);
  void add_route(Scene& scene, const Bench2DriveFrame& f0);
};

Bench2DriveConverter::Bench2DriveConverter(Bench2DriveOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  if (impl_->options.every_n_frames < 1) impl_->options.every_n_frames = 1;
}
Bench2DriveConverter::~Bench2DriveConverter() = default;

void Bench2DriveConverter::add_map(const std::string& town, scene::Map map) {
  impl_->maps[town] = std::make_unique<IndexedMap>(std::move(map));
}
void Bench2DriveConverter::set_routes(std::map<std::string, LeaderboardRoute> routes) {
  impl_->routes = std::move(routes);
}
const Bench2DriveStats& Bench2DriveConverter::stats() const { return impl_->stats; }
const Bench2DriveOptions& Bench2DriveConverter::options() const { return impl_->options; }

bool Bench2DriveConverter::convert_clip(const std::string& clip_dir, const SceneSink& on_scene,
                                        const DiagnosticSink& on_diagnostic) {
  impl_->sink = &on_diagnostic;
  const bool ok = impl_->convert(clip_dir, on_scene);
  impl_->clip = ClipFrames{};
  impl_->sink = nullptr;
  return ok;
}

bool Bench2DriveConverter::Impl::convert(const std::string& clip_dir, const SceneSink& on_scene) {
  failed = false;
  ++stats.clips;
  fs::path dir(clip_dir);
  if (dir.filename().empty()) dir = dir.parent_path();
  clip_name = dir.filename().string();
  name = parse_bench2drive_clip_name(clip_name);
  if (!name)
    emit({Severity::kWarning, clip_dir, 0, 0, "",
          "folder name does not follow <Scenario>_<Town>_Route<id>_Weather<id>: town, route and weather unknown"});
  const fs::path anno = dir / "anno";
  std::error_code ec;
  if (!fs::is_directory(anno, ec)) {
    emit({Severity::kError, anno.string(), 0, 0, "", "missing anno folder (not a Bench2Drive clip)"});
    return false;
  }
  static const std::regex kFile(R"(^([0-9]{1,9})\.json(\.gz)?$)");
  std::vector<fs::path> entries;  // sorted: directory order must not reach the output
  for (const auto& entry : fs::directory_iterator(anno, ec)) entries.push_back(entry.path());
  std::sort(entries.begin(), entries.end());
  for (const auto& entry : entries) {
    const std::string fn = entry.filename().string();
    std::smatch m;
    if (!std::regex_match(fn, m, kFile)) continue;
    const int idx = std::stoi(m[1].str());
    auto [it, inserted] = clip.files.emplace(idx, entry.string());
    if (!inserted) {
      // Two files with one index (e.g. NNNNN.json and NNNNN.json.gz): prefer the gzip file (what
      // Bench2Drive writes), else the first name in sorted order.
      const bool gz_new = m[2].matched && it->second.size() >= 3 &&
                          it->second.compare(it->second.size() - 3, 3, ".gz") != 0;
      const std::string kept = gz_new ? entry.string() : it->second;
      const std::string other = gz_new ? it->second : entry.string();
      it->second = kept;
      emit({Severity::kWarning, other, 0, 0, "", "ignored: " + fs::path(kept).filename().string() + " has the same index"});
    }
  }
  if (clip.files.empty()) {
    emit({Severity::kError, anno.string(), 0, 0, "", "no anno frames (NNNNN.json.gz) in the folder"});
    return false;
  }
  map = nullptr;
  if (name) {
    if (auto it = maps.find(name->town); it != maps.end()) map = it->second.get();
  }
  if (!map && maps.size() == 1) {
    map = maps.begin()->second.get();
    if (name && !maps.begin()->first.empty() && maps.begin()->first != name->town)
      emit({Severity::kWarning, clip_dir, 0, 0, "",
            "clip town " + name->town + " differs from the only map given (" + maps.begin()->first + ")"});
  } else if (!map && !maps.empty()) {
    emit({Severity::kWarning, clip_dir, 0, 0, "", "no map for town " + (name ? name->town : std::string("?")) +
                                                       ": converting without a map"});
  }
  route = nullptr;
  if (name) {
    if (auto it = routes.find(name->route_id); it != routes.end()) route = &it->second;
  }

  for (const auto& [d, path] : clip.files) {
    if (failed) break;
    if (d % options.every_n_frames != 0) continue;
    // Evict frames behind the window (history needs d - 15 and its finite-difference neighbour d - 16).
    const int lo = d - kHistoryStrideFrames * (kHistorySamples - 1) - 1;
    clip.loaded.erase(clip.loaded.begin(), clip.loaded.lower_bound(lo));
    ++stats.decision_frames;
    // Load the window in file order so diagnostics come out in frame order; strict stops at the first error.
    for (int idx = std::max(lo, 0); idx <= d + kFutureFrames && !failed; ++idx) frame(idx);
    if (failed) break;
    const Bench2DriveFrame* f0 = frame(d);
    if (!f0) {
      ++stats.skipped[clip.loaded[d].reason];
      continue;
    }
    auto scene = assemble(d, *f0);
    if (failed) break;  // strict: an error in any frame of the window stops before the scene is emitted
    if (!scene) continue;
    ++stats.converted;
    if (!on_scene(std::move(*scene))) break;
  }
  return !failed;
}

std::optional<Scene> Bench2DriveConverter::Impl::assemble(int d, const Bench2DriveFrame& f0) {
  const auto& ego0 = f0.ego();
  const std::string file0 = clip.files[d];
  // ---- history
  std::vector<int> hist;
  for (int k = kHistorySamples - 1; k >= 0; --k) {
    const int idx = d - k * kHistoryStrideFrames;
    if (frame(idx)) hist.push_back(idx);
  }
  if (options.require_full_history && static_cast<int>(hist.size()) < kHistorySamples) {
    ++stats.skipped["insufficient_history"];
    return std::nullopt;
  }
  // ---- future
  bool full_future = true;
  for (int k = kFutureCheckStride; k <= kFutureFrames; k += kFutureCheckStride)
    if (!frame(d + k)) full_future = false;
  if (options.require_full_future && !full_future) {
    ++stats.skipped["insufficient_future"];
    return std::nullopt;
  }
  std::vector<int> fut;
  for (int k = 1; k <= kFutureFrames; ++k)
    if (frame(d + k)) fut.push_back(d + k);

  // ---- map and the off-lane check
  Scene s;
  s.source = "bench2drive";
  s.id = clip_name + "_" + [&] {
    char b[16];
    std::snprintf(b, sizeof(b), "%05d", d);
    return std::string(b);
  }();
  s.t0_us = f0.t_us;
  const Eigen::Vector2d ego_center = ego0.center.head<2>();
  if (map) {
    if (options.require_ego_on_lane && map->lanes_at(ego_center).empty()) {
      char buf[96];
      std::snprintf(buf, sizeof(buf), "(%.2f, %.2f)", ego_center.x(), ego_center.y());
      emit({Severity::kError, file0, 0, 0, "/bounding_boxes/0/center",
            std::string("ego box centre ") + buf + " (scene frame) is outside every lane of map " +
                (map->map.name.empty() ? std::string("(unnamed)") : map->map.name)});
      ++stats.skipped["off_map"];
      return std::nullopt;
    }
    s.map = map->crop(ego_center, options.map_radius_m);
  }
  if (s.map.name.empty() && name) s.map.name = name->town;

  // ---- ego
  s.ego.footprint.length_m = 2.0 * ego0.half_extent_m.x();
  s.ego.footprint.width_m = 2.0 * ego0.half_extent_m.y();
  s.ego.footprint.ref_to_center_m = ego0.bbx_loc_m.x();
  for (int idx : hist) {
    const Bench2DriveFrame& f = *frame(idx);
    scene::EgoState st;
    st.t_us = f.t_us - f0.t_us;
    st.pose = Pose2{f.ego().location.head<2>(), f.ego().yaw_rad};
    st.speed_mps = ego_speed(idx, f);
    if (f.acceleration_mps2) {
      st.accel_mps2 = f.acceleration_mps2->x();
    } else if (const Bench2DriveFrame* prev = frame(idx - 1)) {
      st.accel_mps2 = (st.speed_mps - ego_speed(idx - 1, *prev)) / kFrameS;
    }
    if (f.angular_velocity_radps) st.yaw_rate_radps = f.angular_velocity_radps->z();
    s.ego.history.push_back(st);
    // GNSS cross-check: the antenna is 1.4 m behind the actor origin.
    const double gap = (gnss_to_actor_origin(f.gnss_xy, st.pose.yaw_rad) - st.pose.position).norm();
    if (idx == d && gap > 2.0) {
      char buf[64];
      std::snprintf(buf, sizeof(buf), "%.2f", gap);
      emit({Severity::kWarning, file0, 0, 0, "/x",
            std::string("GNSS position is ") + buf + " m from bounding_boxes[0] after the 1.4 m offset"});
    }
  }
  if (!fut.empty()) {
    scene::Trajectory tr;
    for (int idx : fut) {
      const Bench2DriveFrame& f = *frame(idx);
      tr.push_back(f.t_us - f0.t_us, Pose2{f.ego().location.head<2>(), f.ego().yaw_rad}, ego_speed(idx, f));
    }
    s.ego.expert_future = std::move(tr);
  }

  // ---- agents
  std::vector<int> window = hist;
  window.insert(window.end(), fut.begin(), fut.end());
  for (const auto& o : f0.objects) {
    scene::Agent a;
    switch (o.kind) {
      case Bench2DriveKind::kVehicle:
        a.cls = (o.base_type == "bicycle") ? scene::AgentClass::kCyclist : scene::AgentClass::kVehicle;
        break;
      case Bench2DriveKind::kWalker: a.cls = scene::AgentClass::kPedestrian; break;
      case Bench2DriveKind::kStaticVehicle:
      case Bench2DriveKind::kProp: a.cls = scene::AgentClass::kStaticObstacle; break;
      default: continue;
    }
    a.id = o.id;
    a.length_m = std::max(2.0 * o.half_extent_m.x(), kMinBoxSizeM);
    a.width_m = std::max(2.0 * o.half_extent_m.y(), kMinBoxSizeM);
    const bool stationary = o.kind == Bench2DriveKind::kStaticVehicle || o.kind == Bench2DriveKind::kProp;
    if (stationary) {
      // Parked props never move (quirk Q5: their speed is not trusted): hold the t0 footprint.
      const Pose2 p{o.center.head<2>(), o.yaw_rad};
      for (int idx : hist) a.trajectory.push_back(frame(idx)->t_us - f0.t_us, p, 0.0);
      for (std::int64_t t = kBench2DriveFrameUs; t <= kHorizonUs; t += kBench2DriveFrameUs)
        a.trajectory.push_back(t, p, 0.0);
      if (map && o.kind == Bench2DriveKind::kStaticVehicle) {
        const auto lanes = map->lanes_at(o.center.head<2>());
        if (!lanes.empty()) {
          const double lane_h = nearest_heading(lanes.front()->centerline, o.center.head<2>()).first;
          const double across = std::abs(std::sin(o.yaw_rad - lane_h));
          if (across > std::sin(std::numbers::pi / 3.0) && o.half_extent_m.x() > o.half_extent_m.y())
            emit({Severity::kWarning, file0, 0, 0, o.pointer,
                  "static vehicle " + o.id + ": long side runs across lane " + lanes.front()->id +
                      " (suspect extent/rotation, quirk Q5)"});
        }
      }
      s.agents.push_back(std::move(a));
      continue;
    }
    std::int64_t last_t = 0;
    Pose2 last_pose;
    double last_speed = 0.0;
    bool speed_known_at_last = true;
    for (int idx : window) {
      const Bench2DriveObject* x = find(frame(idx), o.id);
      if (!x) continue;
      std::optional<double> v = (x->kind == Bench2DriveKind::kWalker) ? std::nullopt : x->speed_mps;
      if (!v) v = fd_speed(idx, o.id, false);
      const std::int64_t t = frame(idx)->t_us - f0.t_us;
      const Pose2 p{x->center.head<2>(), x->yaw_rad};
      a.trajectory.push_back(t, p, v.value_or(0.0));
      if (t >= 0) {
        last_t = t;
        last_pose = p;
        last_speed = v.value_or(0.0);
        speed_known_at_last = v.has_value();
      }
    }
    if (last_t < kHorizonUs) {
      if (!speed_known_at_last)
        emit({Severity::kWarning, file0, 0, 0, o.pointer,
              "agent " + o.id + ": speed unknown (single frame track); constant-velocity prediction at 0 m/s"});
      // Constant-velocity extension after the last observed sample, flagged as a prediction.
      const auto cv = scene::constant_velocity_prediction(last_pose, last_speed, kHorizonUs - last_t,
                                                          kBench2DriveFrameUs);
      for (std::size_t i = 1; i < cv.size(); ++i)
        a.trajectory.push_back(last_t + cv.t_us[i], cv.pose[i], cv.speed_mps[i]);
      a.predicted = true;
    }
    s.agents.push_back(std::move(a));
  }

  add_signals(s, d, f0, window);
  add_route(s, f0);

  // ---- sensors and provenance
  for (int idx : hist) {
    char b[64];
    std::snprintf(b, sizeof(b), "camera/rgb_front/%05d.jpg", idx);
    s.sensors.push_back({"rgb_front", frame(idx)->t_us - f0.t_us, b});
  }
  s.meta["clip"] = clip_name;
  s.meta["frame"] = std::to_string(d);
  s.meta["anno"] = "anno/" + fs::path(file0).filename().string();
  s.meta["ego_actor_id"] = ego0.id;
  s.meta["history_samples"] = std::to_string(hist.size());
  s.meta["future_complete"] = full_future ? "true" : "false";
  s.meta["map"] = map ? (map->map.name.empty() ? std::string("given") : map->map.name) : "none";
  if (name) {
    s.meta["scenario"] = name->scenario;
    s.meta["town"] = name->town;
    s.meta["route_id"] = name->route_id;
    s.meta["weather_id"] = name->weather_id;
  }
  s.meta["route_source"] = route ? "leaderboard_xml" : "anno_commands";
  scene::sort_by_id(s);
  return s;
}

void Bench2DriveConverter::Impl::add_signals(Scene& s, int d, const Bench2DriveFrame& f0,
                                             const std::vector<int>& window) {
  const auto& ego0 = f0.ego();
  for (const auto& o : f0.objects) {
    if ((o.kind != Bench2DriveKind::kTrafficLight && o.kind != Bench2DriveKind::kTrafficSign) || !o.trigger) continue;
    scene::StopControl control = scene::StopControl::kSignal;
    if (o.kind == Bench2DriveKind::kTrafficSign) {
      if (o.type_id.rfind("traffic.stop", 0) == 0) {
        control = scene::StopControl::kStopSign;
      } else if (o.type_id.rfind("traffic.yield", 0) == 0) {
        control = scene::StopControl::kYield;
      } else {
        continue;  // speed limits etc. carry no stop line
      }
    }
    const auto& tv = *o.trigger;
    const Eigen::Vector2d fx(std::cos(tv.yaw_rad), std::sin(tv.yaw_rad));
    const Eigen::Vector2d fy(-fx.y(), fx.x());
    // A map stop line inside the trigger volume (1 m margin) of the same control type replaces the proxy.
    Polygon2 grown = box_footprint(tv.center, tv.yaw_rad, tv.half_extent_m + Eigen::Vector2d(1.0, 1.0));
    const scene::StopLine* matched = nullptr;
    for (const auto& sl : s.map.stop_lines) {
      if (sl.control != control || sl.line.empty()) continue;
      Eigen::Vector2d mid = Eigen::Vector2d::Zero();
      for (const auto& p : sl.line) mid += p;
      mid /= static_cast<double>(sl.line.size());
      if (point_in_polygon(grown.vertices, mid)) {
        matched = &sl;
        break;
      }
    }
    std::string signal_id;
    if (control == scene::StopControl::kSignal) {
      signal_id = (matched && matched->signal_id) ? *matched->signal_id : "tl:" + o.id;
      scene::Signal* sig = nullptr;
      for (auto& x : s.map.signals)
        if (x.id == signal_id) sig = &x;
      if (!sig) {
        s.map.signals.push_back(scene::Signal{});
        sig = &s.map.signals.back();
        sig->id = signal_id;
      }
      sig->states.clear();
      sig->position = Pose2{o.location.head<2>(), o.rotation.yaw_rad};
      for (int idx : window) {
        const Bench2DriveObject* x = find(frame(idx), o.id);
        if (!x) continue;
        const std::int64_t t = frame(idx)->t_us - f0.t_us;
        if (sig->states.empty() || sig->states.back().state != x->light_state) sig->states.push_back({t, x->light_state});
      }
    }
    if (matched) continue;
    // Proxy: the trigger edge across the lane on the downstream side. Orientation from the map lane at the
    // trigger centre, else from the ego heading when the light/sign affects the ego, else towards the head.
    double dir = 0.0;
    std::vector<std::string> lane_ids;
    if (map) {
      for (const scene::Lane* lane : map->lanes_at(tv.center)) {
        const double h = nearest_heading(lane->centerline, tv.center).first;
        if (dir == 0.0 && std::abs(std::cos(h - tv.yaw_rad)) > 0.7) dir = std::cos(h - tv.yaw_rad) > 0 ? 1.0 : -1.0;
      }
    }
    if (dir == 0.0 && o.affects_ego) dir = std::cos(ego0.yaw_rad - tv.yaw_rad) >= 0 ? 1.0 : -1.0;
    if (dir == 0.0) dir = (o.location.head<2>() - tv.center).dot(fx) >= 0 ? 1.0 : -1.0;
    scene::StopLine sl;
    sl.id = (control == scene::StopControl::kSignal ? "tl:" : "sign:") + o.id + "/stop";
    const Eigen::Vector2d mid = tv.center + dir * tv.half_extent_m.x() * fx;
    const Eigen::Vector2d a = mid - tv.half_extent_m.y() * fy, b = mid + tv.half_extent_m.y() * fy;
    sl.line = {a, b};
    sl.control = control;
    if (control == scene::StopControl::kSignal) sl.signal_id = signal_id;
    for (const auto& l : s.map.lanes) {
      if (l.type != scene::LaneType::kDriving && l.type != scene::LaneType::kBidirectional) continue;
      if (!polyline_crosses(l.centerline, a, b)) continue;
      const double h = nearest_heading(l.centerline, mid).first;
      if (std::cos(h - tv.yaw_rad) * dir > 0.7) lane_ids.push_back(l.id);
    }
    sl.lane_ids = lane_ids;
    if (control == scene::StopControl::kSignal) {
      for (auto& x : s.map.signals)
        if (x.id == signal_id) x.controlled_lanes = lane_ids;
    }
    s.map.stop_lines.push_back(std::move(sl));
  }
  (void)d;
}

void Bench2DriveConverter::Impl::add_route(Scene& s, const Bench2DriveFrame& f0) {
  const Eigen::Vector2d ego = f0.ego().location.head<2>();
  Polyline2 line;
  if (route) {
    // Start at the projection of the ego onto the nearest route segment; keep route_ahead_m of it.
    const auto& w = route->waypoints;
    double best = std::numeric_limits<double>::infinity();
    std::size_t seg = 0;
    Eigen::Vector2d start = w.front();
    for (std::size_t i = 1; i < w.size(); ++i) {
      const Eigen::Vector2d ab = w[i] - w[i - 1];
      const double len2 = ab.squaredNorm();
      const double t = len2 > 0 ? std::clamp((ego - w[i - 1]).dot(ab) / len2, 0.0, 1.0) : 0.0;
      const Eigen::Vector2d q = w[i - 1] + t * ab;
      if ((q - ego).norm() < best) {
        best = (q - ego).norm();
        seg = i;
        start = q;
      }
    }
    line.push_back(start);
    double len = 0.0;
    for (std::size_t i = seg; i < w.size() && len < options.route_ahead_m; ++i) {
      len += (w[i] - line.back()).norm();
      if ((w[i] - line.back()).norm() > 1e-6) line.push_back(w[i]);
    }
  } else {
    line.push_back(ego);
    for (const auto* n : {&f0.command_near, &f0.command_far})
      if ((n->xy - line.back()).norm() > 0.5) line.push_back(n->xy);
  }
  if (line.size() < 2) {
    const double h = f0.ego().yaw_rad;
    line.push_back(line.back() + 10.0 * Eigen::Vector2d(std::cos(h), std::sin(h)));
    emit({Severity::kWarning, clip.files[static_cast<int>(f0.index)], 0, 0, "/x_command_near",
          "route nodes coincide with the ego: route is 10 m straight ahead"});
  }
  s.route.polyline = line;
  // Commands at the arc length of the projection of each route node onto the polyline.
  auto arc_length_of = [&](const Eigen::Vector2d& p) {
    double s_acc = 0.0, best = std::numeric_limits<double>::infinity(), s_best = 0.0;
    for (std::size_t i = 1; i < line.size(); ++i) {
      const Eigen::Vector2d ab = line[i] - line[i - 1];
      const double len = ab.norm();
      const double t = len > 0 ? std::clamp((p - line[i - 1]).dot(ab) / (len * len), 0.0, 1.0) : 0.0;
      const double dist = (line[i - 1] + t * ab - p).norm();
      if (dist < best) {
        best = dist;
        s_best = s_acc + t * len;
      }
      s_acc += len;
    }
    return s_best;
  };
  for (const auto* n : {&f0.command_near, &f0.command_far}) {
    auto cmd = road_option_to_command(n->road_option);
    if (!cmd) continue;
    const double sm = arc_length_of(n->xy);
    if (!s.route.commands.empty() && std::abs(s.route.commands.back().s_m - sm) < 1e-6 &&
        s.route.commands.back().command == *cmd)
      continue;
    s.route.commands.push_back({sm, *cmd});
  }
  std::stable_sort(s.route.commands.begin(), s.route.commands.end(),
                   [](const auto& a, const auto& b) { return a.s_m < b.s_m; });
}

}  // namespace cf::io
