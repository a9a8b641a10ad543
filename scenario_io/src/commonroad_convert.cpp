// CommonRoad scenario -> scenes: ego selection, decision steps, ego history and expert future, agents,
// per-scene map crop with signal states, and the route from the lanelets the ego's recorded future
// traverses. Conventions: cf/io/commonroad.hpp; decisions: docs/commonroad.md.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <numbers>
#include <set>

#include "cf/io/opendrive_lookup.hpp"
#include "commonroad_detail.hpp"

namespace cf::io {

std::string commonroad_scene_id(const std::string& stem, const std::string& ego_id, std::int64_t step) {
  char b[32];
  std::snprintf(b, sizeof b, "%05lld", static_cast<long long>(step));
  return stem + "_" + ego_id + "_" + b;
}

std::string commonroad_scene_file_name(const std::string& stem, const std::string& ego_id, std::int64_t step) {
  char b[32];
  std::snprintf(b, sizeof b, "%05lld", static_cast<long long>(step));
  return stem + "/" + ego_id + "_" + b + ".json";
}

namespace {

namespace fs = std::filesystem;
using scene::Scene;

constexpr std::int64_t kHistoryUs = 1'500'000;
constexpr std::int64_t kHistoryStrideUs = 500'000;  // 2 Hz ego history (the paper's input)
constexpr std::int64_t kFutureUs = 4'000'000;

/// A recorded track in scene terms: box-centre poses and derived speeds at the file's steps.
struct Track {
  std::vector<std::int64_t> step;
  std::vector<std::int64_t> t_us;  // absolute
  std::vector<Pose2> pose;         // box centre
  std::vector<double> speed, accel, yaw_rate;

  bool covers(std::int64_t t) const { return !t_us.empty() && t >= t_us.front() && t <= t_us.back(); }

  /// Index of the last sample with t_us <= t (precondition: covers(t)).
  std::size_t index_at(std::int64_t t) const {
    return static_cast<std::size_t>(std::upper_bound(t_us.begin(), t_us.end(), t) - t_us.begin()) - 1;
  }

  scene::EgoState state_at(std::int64_t t, std::int64_t t0) const {
    const std::size_t i = index_at(t);
    scene::EgoState s;
    s.t_us = t - t0;
    if (t_us[i] == t || i + 1 == t_us.size()) {
      s.pose = pose[i];
      s.speed_mps = speed[i];
      s.accel_mps2 = accel[i];
      s.yaw_rate_radps = yaw_rate[i];
      return s;
    }
    const double a = static_cast<double>(t - t_us[i]) / static_cast<double>(t_us[i + 1] - t_us[i]);
    s.pose.position = pose[i].position + a * (pose[i + 1].position - pose[i].position);
    s.pose.yaw_rad = wrap_angle(pose[i].yaw_rad + a * wrap_angle(pose[i + 1].yaw_rad - pose[i].yaw_rad));
    s.speed_mps = speed[i] + a * (speed[i + 1] - speed[i]);
    s.accel_mps2 = accel[i] + a * (accel[i + 1] - accel[i]);
    s.yaw_rate_radps = yaw_rate[i] + a * (yaw_rate[i + 1] - yaw_rate[i]);
    return s;
  }
};

Track make_track(const std::vector<CrState>& states, const detail::LocalBox& box, std::int64_t step_us) {
  Track tr;
  const std::size_t n = states.size();
  for (const auto& s : states) {
    const Eigen::Vector2d ax(std::cos(s.orientation_rad), std::sin(s.orientation_rad)), ay(-ax.y(), ax.x());
    tr.step.push_back(s.step);
    tr.t_us.push_back(s.step * step_us);
    tr.pose.push_back(Pose2{s.position + box.center.x() * ax + box.center.y() * ay, wrap_angle(s.orientation_rad)});
  }
  // Finite differences (central inside, one-sided at the ends) where the file gives no value.
  auto diff = [&](std::size_t i, auto&& f) {
    const std::size_t a = i > 0 ? i - 1 : i, b = i + 1 < n ? i + 1 : i;
    if (a == b) return 0.0;
    return f(a, b) / (1e-6 * static_cast<double>(tr.t_us[b] - tr.t_us[a]));
  };
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d h(std::cos(tr.pose[i].yaw_rad), std::sin(tr.pose[i].yaw_rad));
    tr.speed.push_back(states[i].velocity_mps ? *states[i].velocity_mps : diff(i, [&](std::size_t a, std::size_t b) {
      return (tr.pose[b].position - tr.pose[a].position).dot(h);
    }));
  }
  for (std::size_t i = 0; i < n; ++i) {
    tr.accel.push_back(states[i].acceleration_mps2 ? *states[i].acceleration_mps2
                                                   : diff(i, [&](std::size_t a, std::size_t b) { return tr.speed[b] - tr.speed[a]; }));
    tr.yaw_rate.push_back(states[i].yaw_rate_radps ? *states[i].yaw_rate_radps : diff(i, [&](std::size_t a, std::size_t b) {
      return wrap_angle(tr.pose[b].yaw_rad - tr.pose[a].yaw_rad);
    }));
  }
  return tr;
}

scene::AgentClass agent_class(const CrObstacle& o) {
  if (!o.is_dynamic) return scene::AgentClass::kStaticObstacle;
  if (o.type == "pedestrian") return scene::AgentClass::kPedestrian;
  if (o.type == "bicycle") return scene::AgentClass::kCyclist;
  if (o.type == "building" || o.type == "pillar" || o.type == "median_strip" || o.type == "roadBoundary")
    return scene::AgentClass::kStaticObstacle;
  return scene::AgentClass::kVehicle;
}

/// One ego: an obstacle's track, a planning problem's matched track, or a planning problem's lone state.
struct EgoTrack {
  std::string id;                        // scene ego id (obstacle or planning-problem id)
  std::optional<std::int64_t> obstacle;  // the obstacle whose track this is (excluded from the agents)
  const CrPlanningProblem* problem = nullptr;
  Track track;
  double length_m = 0.0, width_m = 0.0;
};

struct Pending {
  std::string name;  // commonroad_scene_file_name without the stem: the emission order
  std::size_t ego = 0;
  std::int64_t step = 0;
};

}  // namespace

struct CommonRoadConverter::Impl {
  CommonRoadOptions options;
  CommonRoadStats stats;
  const CommonRoadDiagnosticSink* sink = nullptr;
  bool failed = false;

  // Per-file state.
  const CommonRoadScenario* sc = nullptr;
  std::string stem;
  scene::Map map;
  std::unique_ptr<LaneLocator> locator;
  std::map<std::int64_t, Track> tracks;            // every obstacle's track
  std::map<std::int64_t, detail::LocalBox> boxes;  // every obstacle's local box

  void emit(const Diagnostic& d) {
    if (d.severity == Severity::kError) {
      ++stats.errors;
      if (options.strict) failed = true;
    } else if (d.severity == Severity::kWarning) {
      ++stats.warnings;
    }
    if (sink && *sink) (*sink)(d);
  }
  void emit_at(Severity sev, const CrSource& at, const std::string& msg) { emit({sev, sc->file, at.line, 0, at.path, msg}); }

  bool run(const CommonRoadScenario& s, const CommonRoadSceneSink& on_scene);
  std::vector<EgoTrack> select_egos();
  EgoTrack obstacle_ego(const CrObstacle& o) const;
  EgoTrack problem_ego(const CrPlanningProblem& p) const;
  std::vector<std::int64_t> eligible_steps(const EgoTrack& e, bool count);
  Scene assemble(const EgoTrack& e, std::int64_t d);
  void add_agents(Scene& s, const EgoTrack& e, std::int64_t d);
  void add_signal_states(Scene& s, std::int64_t d) const;
  void add_route(Scene& s, const EgoTrack& e, std::int64_t d) const;
};

CommonRoadConverter::CommonRoadConverter(CommonRoadOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
  if (impl_->options.every_n_steps < 1) impl_->options.every_n_steps = 1;
}
CommonRoadConverter::~CommonRoadConverter() = default;
const CommonRoadStats& CommonRoadConverter::stats() const { return impl_->stats; }
const CommonRoadOptions& CommonRoadConverter::options() const { return impl_->options; }

bool CommonRoadConverter::convert_file(const std::string& path, const CommonRoadSceneSink& on_scene,
                                       const CommonRoadDiagnosticSink& on_diagnostic) {
  impl_->sink = &on_diagnostic;
  impl_->failed = false;
  auto parsed = read_commonroad_file(path);
  for (const auto& d : parsed.diagnostics()) impl_->emit(d);
  if (!parsed) {
    ++impl_->stats.files;
    impl_->sink = nullptr;
    return false;
  }
  const bool ok = impl_->run(parsed.value(), on_scene);
  impl_->sink = nullptr;
  return ok;
}

bool CommonRoadConverter::convert(const CommonRoadScenario& sc, const CommonRoadSceneSink& on_scene,
                                  const CommonRoadDiagnosticSink& on_diagnostic) {
  impl_->sink = &on_diagnostic;
  impl_->failed = false;
  const bool ok = impl_->run(sc, on_scene);
  impl_->sink = nullptr;
  return ok;
}

bool CommonRoadConverter::Impl::run(const CommonRoadScenario& s, const CommonRoadSceneSink& on_scene) {
  ++stats.files;
  sc = &s;
  stem = fs::path(s.file).stem().string();
  if (stem.empty()) stem = s.benchmark_id.empty() ? "commonroad" : s.benchmark_id;
  std::vector<Diagnostic> notes;
  map = commonroad_map(s, &notes);
  for (const auto& n : notes) emit(n);
  locator = std::make_unique<LaneLocator>(map);
  tracks.clear();
  boxes.clear();
  for (const auto& o : s.obstacles) {
    boxes[o.id] = detail::bounding_box(o.shapes);
    tracks.emplace(o.id, make_track(o.states, boxes[o.id], s.step_us));
  }
  std::vector<EgoTrack> egos = select_egos();
  std::vector<Pending> pending;
  for (std::size_t k = 0; k < egos.size(); ++k)
    for (std::int64_t d : eligible_steps(egos[k], true))
      pending.push_back({commonroad_scene_file_name("", egos[k].id, d), k, d});
  std::sort(pending.begin(), pending.end(), [](const Pending& a, const Pending& b) { return a.name < b.name; });
  for (const auto& p : pending) {
    if (failed) break;
    Scene scene = assemble(egos[p.ego], p.step);
    ++stats.converted;
    if (!on_scene(std::move(scene))) break;
  }
  sc = nullptr;
  return !failed;
}

EgoTrack CommonRoadConverter::Impl::obstacle_ego(const CrObstacle& o) const {
  EgoTrack e;
  e.id = std::to_string(o.id);
  e.obstacle = o.id;
  e.track = tracks.at(o.id);
  e.length_m = std::max(boxes.at(o.id).length_m, 0.1);
  e.width_m = std::max(boxes.at(o.id).width_m, 0.1);
  return e;
}

EgoTrack CommonRoadConverter::Impl::problem_ego(const CrPlanningProblem& p) const {
  // The obstacle that stands at the planning problem's initial state (same step, within the match
  // tolerances; the nearest one) supplies the recorded track.
  const CrObstacle* best = nullptr;
  double best_d = std::numeric_limits<double>::infinity();
  for (const auto& o : sc->obstacles) {
    if (!o.is_dynamic) continue;
    for (const auto& st : o.states) {
      if (st.step != p.initial.step) continue;
      const double d = (st.position - p.initial.position).norm();
      const double dh = std::abs(wrap_angle(st.orientation_rad - p.initial.orientation_rad));
      if (d <= options.ego_match_distance_m && dh <= options.ego_match_heading_rad && d < best_d) {
        best_d = d;
        best = &o;
      }
    }
  }
  EgoTrack e;
  if (best) {
    e = obstacle_ego(*best);
  } else {
    detail::LocalBox box;
    e.track = make_track({p.initial}, box, sc->step_us);
    e.length_m = options.default_ego_length_m;
    e.width_m = options.default_ego_width_m;
  }
  e.id = std::to_string(p.id);
  e.problem = &p;
  return e;
}

std::vector<EgoTrack> CommonRoadConverter::Impl::select_egos() {
  std::vector<EgoTrack> egos;
  auto all_dynamic = [&] {
    std::vector<EgoTrack> out;
    for (const auto& o : sc->obstacles)
      if (o.is_dynamic) out.push_back(obstacle_ego(o));
    return out;
  };
  switch (options.ego) {
    case CommonRoadOptions::EgoMode::kAll: egos = all_dynamic(); break;
    case CommonRoadOptions::EgoMode::kIds:
      for (auto id : options.ego_ids) {
        const CrObstacle* o = sc->find_obstacle(id);
        auto pp = std::find_if(sc->planning_problems.begin(), sc->planning_problems.end(),
                               [&](const CrPlanningProblem& p) { return p.id == id; });
        if (o && o->is_dynamic) egos.push_back(obstacle_ego(*o));
        else if (pp != sc->planning_problems.end()) egos.push_back(problem_ego(*pp));
        else emit({Severity::kError, sc->file, 0, 0, "", "--ego " + std::to_string(id) + ": no dynamic obstacle or planning problem with this id"});
      }
      break;
    case CommonRoadOptions::EgoMode::kAuto: {
      for (const auto& p : sc->planning_problems) egos.push_back(problem_ego(p));
      bool any = false;
      for (const auto& e : egos) any = any || !eligible_steps(e, false).empty();
      if (!any) {
        std::string why = sc->planning_problems.empty() ? "no planning problem"
                                                        : "no planning problem has a recorded track with a decision time";
        emit({Severity::kNote, sc->file, 0, 0, "", why + ": every dynamic obstacle is an ego in turn (as --ego-all)"});
        ++stats.ego_fallbacks;
        egos = all_dynamic();
      }
      break;
    }
  }
  stats.egos += static_cast<std::int64_t>(egos.size());
  return egos;
}

std::vector<std::int64_t> CommonRoadConverter::Impl::eligible_steps(const EgoTrack& e, bool count) {
  std::vector<std::int64_t> out;
  const Track& tr = e.track;
  if (tr.step.empty()) return out;
  const std::int64_t every = options.every_n_steps;
  std::int64_t first = tr.step.front();
  first += (every - ((first % every) + every) % every) % every;
  for (std::int64_t d = first; d <= tr.step.back(); d += every) {
    // A decision step must be one of the track's own states (gaps in a track are not decision times).
    if (!std::binary_search(tr.step.begin(), tr.step.end(), d)) continue;
    const std::int64_t t = d * sc->step_us;
    if (count) ++stats.decision_steps;
    if (options.require_full_history && t - tr.t_us.front() < kHistoryUs) {
      if (count) ++stats.skipped["insufficient_history"];
      continue;
    }
    if (options.require_full_future && tr.t_us.back() - t < kFutureUs) {
      if (count) ++stats.skipped["insufficient_future"];
      continue;
    }
    out.push_back(d);
  }
  return out;
}

Scene CommonRoadConverter::Impl::assemble(const EgoTrack& e, std::int64_t d) {
  const std::int64_t t0 = d * sc->step_us;
  Scene s;
  s.source = "commonroad";
  s.id = commonroad_scene_id(stem, e.id, d);
  s.t0_us = t0;
  // Ego: 2 Hz history at -1.5, -1.0, -0.5, 0 s (those the track covers), expert future (0, 4.0 s].
  s.ego.id = e.id;
  s.ego.footprint.length_m = e.length_m;
  s.ego.footprint.width_m = e.width_m;
  s.ego.footprint.ref_to_center_m = 0.0;
  for (std::int64_t dt = -kHistoryUs; dt <= 0; dt += kHistoryStrideUs)
    if (e.track.covers(t0 + dt)) s.ego.history.push_back(e.track.state_at(t0 + dt, t0));
  scene::Trajectory fut;
  for (std::size_t i = 0; i < e.track.t_us.size(); ++i) {
    const std::int64_t dt = e.track.t_us[i] - t0;
    if (dt > 0 && dt <= kFutureUs) fut.push_back(dt, e.track.pose[i], e.track.speed[i]);
  }
  const bool future_complete = !fut.empty() && fut.t_us.back() >= kFutureUs;
  if (!fut.empty()) s.ego.expert_future = std::move(fut);

  const Eigen::Vector2d c = e.track.state_at(t0, t0).pose.position;
  s.map = crop_map(map, c, options.map_radius_m);
  add_signal_states(s, d);
  add_agents(s, e, d);
  add_route(s, e, d);

  s.meta["file"] = fs::path(sc->file).filename().string();
  s.meta["benchmark_id"] = sc->benchmark_id;
  s.meta["commonroad_version"] = sc->version;
  s.meta["step"] = std::to_string(d);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", sc->time_step_s);
  s.meta["time_step_s"] = buf;
  if (e.obstacle) s.meta["ego_obstacle_id"] = std::to_string(*e.obstacle);
  if (e.problem) s.meta["planning_problem_id"] = std::to_string(e.problem->id);
  s.meta["history_samples"] = std::to_string(s.ego.history.size());
  s.meta["future_complete"] = future_complete ? "true" : "false";
  scene::sort_by_id(s);
  return s;
}

void CommonRoadConverter::Impl::add_agents(Scene& s, const EgoTrack& e, std::int64_t d) {
  const std::int64_t t0 = d * sc->step_us;
  for (const auto& o : sc->obstacles) {
    if (e.obstacle && o.id == *e.obstacle) continue;
    const Track& tr = tracks.at(o.id);
    const detail::LocalBox& box = boxes.at(o.id);
    scene::Agent a;
    a.id = std::to_string(o.id);
    a.cls = agent_class(o);
    a.length_m = std::max(box.length_m, 0.1);
    a.width_m = std::max(box.width_m, 0.1);
    if (!o.is_dynamic) {  // static: the initial footprint over the whole window
      for (std::int64_t t : {-kHistoryUs, std::int64_t{0}, kFutureUs}) a.trajectory.push_back(t, tr.pose.front(), 0.0);
      s.agents.push_back(std::move(a));
      continue;
    }
    if (!tr.covers(t0)) continue;  // not present at the decision time
    for (std::size_t i = 0; i < tr.t_us.size(); ++i) {
      const std::int64_t dt = tr.t_us[i] - t0;
      if (dt >= -kHistoryUs && dt <= kFutureUs) a.trajectory.push_back(dt, tr.pose[i], tr.speed[i]);
    }
    // No sample in the window (a gap in the states' time indices around t0) or none before t0: start from the
    // interpolated state.
    if (a.trajectory.empty() || a.trajectory.t_us.front() > 0) {
      const scene::EgoState st = tr.state_at(t0, t0);
      scene::Trajectory t2;
      t2.push_back(0, st.pose, st.speed_mps);
      for (std::size_t i = 0; i < a.trajectory.size(); ++i)
        t2.push_back(a.trajectory.t_us[i], a.trajectory.pose[i], a.trajectory.speed_mps[i]);
      a.trajectory = std::move(t2);
    }
    const std::int64_t last = a.trajectory.t_us.back();
    if (last < kFutureUs) {  // the track ends early: constant-velocity extension, flagged
      const auto cv = scene::constant_velocity_prediction(a.trajectory.pose.back(), a.trajectory.speed_mps.back(),
                                                          kFutureUs - last, sc->step_us);
      for (std::size_t i = 1; i < cv.size(); ++i) a.trajectory.push_back(last + cv.t_us[i], cv.pose[i], cv.speed_mps[i]);
      if (a.trajectory.t_us.back() < kFutureUs)
        a.trajectory.push_back(kFutureUs, cv.pose.back(), cv.speed_mps.back());
      a.predicted = true;
    }
    s.agents.push_back(std::move(a));
  }
}

void CommonRoadConverter::Impl::add_signal_states(Scene& s, std::int64_t d) const {
  const std::int64_t hist_steps = (kHistoryUs + sc->step_us - 1) / sc->step_us;
  const std::int64_t fut_steps = (kFutureUs + sc->step_us - 1) / sc->step_us;
  for (auto& sig : s.map.signals) {
    auto it = std::find_if(sc->lights.begin(), sc->lights.end(),
                           [&](const CrTrafficLight& l) { return "tl:" + std::to_string(l.id) == sig.id; });
    if (it == sc->lights.end()) continue;
    sig.states.clear();
    for (std::int64_t k = d - hist_steps; k <= d + fut_steps; ++k) {
      const scene::SignalState st = traffic_light_state(*it, k);
      if (sig.states.empty() || sig.states.back().state != st) sig.states.push_back({(k - d) * sc->step_us, st});
    }
  }
}

void CommonRoadConverter::Impl::add_route(Scene& s, const EgoTrack& e, std::int64_t d) const {
  const Track& tr = e.track;
  const std::size_t i0 = tr.index_at(d * sc->step_us);
  // Lanelets along the recorded future: at each state, the lanelet containing the box centre whose
  // direction best matches the heading; consecutive repeats collapsed.
  Polyline2 line;
  std::vector<double> arc;
  std::vector<std::pair<std::string, double>> visits;  // lanelet, arc length where the ego entered it
  for (std::size_t i = i0; i < tr.pose.size(); ++i) {
    const Eigen::Vector2d p = tr.pose[i].position;
    if (line.empty() || (p - line.back()).norm() >= 0.5) {
      arc.push_back(line.empty() ? 0.0 : arc.back() + (p - line.back()).norm());
      line.push_back(p);
    }
    if (auto lid = locator->locate(tr.pose[i]))
      if (visits.empty() || visits.back().first != *lid) visits.push_back({*lid, arc.back()});
  }
  // Beyond the last state: the rest of the last lanelet's centreline.
  if (!visits.empty()) {
    if (const scene::Lane* last = map.find_lane(visits.back().first)) {
      const Polyline2& cl = last->centerline;
      const Eigen::Vector2d end = line.back();
      const double h = tr.pose.back().yaw_rad;
      const Eigen::Vector2d dir(std::cos(h), std::sin(h));
      for (const auto& q : cl)
        if ((q - end).dot(dir) > 0.5 && (q - line.back()).norm() >= 0.5) {
          arc.push_back(arc.back() + (q - line.back()).norm());
          line.push_back(q);
        }
    }
  }
  s.meta["route_source"] = e.track.pose.size() > 1 ? "recorded_future" : "planning_problem";
  if (e.problem && tr.pose.size() == 1) {  // a planning problem without a track: towards its goal
    for (const auto& g : e.problem->goals) {
      if (!g.shapes.empty()) {
        const Eigen::Vector2d gc = g.shapes.front().center;
        if ((gc - line.back()).norm() >= 0.5) line.push_back(gc);
      }
      for (auto lid : g.lanelets) visits.push_back({std::to_string(lid), 0.0});
      break;
    }
  }
  if (line.size() < 2) {
    const double h = tr.pose[i0].yaw_rad;
    line.push_back(line.back() + 10.0 * Eigen::Vector2d(std::cos(h), std::sin(h)));
  }
  s.route.polyline = std::move(line);
  for (std::size_t k = 0; k < visits.size(); ++k) {
    if (std::find(s.route.lane_ids.begin(), s.route.lane_ids.end(), visits[k].first) == s.route.lane_ids.end())
      s.route.lane_ids.push_back(visits[k].first);
    if (k == 0 || tr.pose.size() < 2) continue;
    const scene::Lane* prev = map.find_lane(visits[k - 1].first);
    const scene::Lane* cur = map.find_lane(visits[k].first);
    if (!prev || !cur) continue;
    std::string cmd;
    if (prev->left_neighbor && prev->left_neighbor->lane_id == cur->id) cmd = "change_left";
    else if (prev->right_neighbor && prev->right_neighbor->lane_id == cur->id) cmd = "change_right";
    else if (cur->junction_id && cur->turn && *cur->turn != "uturn") cmd = *cur->turn;
    if (!cmd.empty()) s.route.commands.push_back({visits[k].second, cmd});
  }
  // Keep only the route lanes that survived the crop, so every reference resolves.
  std::vector<std::string> kept;
  for (const auto& id : s.route.lane_ids)
    if (s.map.find_lane(id)) kept.push_back(id);
  s.route.lane_ids = std::move(kept);
}

}  // namespace cf::io
