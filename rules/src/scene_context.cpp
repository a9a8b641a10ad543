// SceneContext: scene -> cf_geometry translation, done once per scene.

#include "cf/rules/scene_context.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "cf/base/polygon_cache.hpp"
#include "cf/geometry/buckets.hpp"
#include "cf/geometry/error.hpp"
#include "cf/geometry/polygon.hpp"
#include "cf/scene/convex_hull.hpp"
#include "rule_util.hpp"

namespace cf::rules {

namespace {

/// Drivable areas by their polygons, shared by every scene and thread (scenes cut from one map, consecutive
/// frames of a log and repeated crops give equal polygons): DrivableArea is immutable after construction and a
/// pure function of its input, so reuse cannot change a result. Bounded: at most 32 areas built from at most
/// 4 million input vertices in all.
constexpr std::size_t kDrivableCacheEntries = 32;
constexpr std::size_t kDrivableCacheVertices = 4'000'000;

/// The drivable area of `polygons`, from the process-wide cache.
std::shared_ptr<const cf::geometry::DrivableArea> shared_drivable(const std::vector<cf::PolygonWithHoles2>& polygons) {
  static cf::PolygonCache<cf::geometry::DrivableArea> cache(kDrivableCacheEntries, kDrivableCacheVertices);
  return cache.get(polygons, [&] { return std::make_shared<const cf::geometry::DrivableArea>(polygons); });
}

}  // namespace

using cf::geometry::BoxTrack;
using cf::geometry::OrientedBox;
using cf::scene::AgentClass;
using cf::scene::MarkingType;

double Aabb::distance(const Aabb& o) const {
  const double dx = std::max({0.0, o.min.x() - max.x(), min.x() - o.max.x()});
  const double dy = std::max({0.0, o.min.y() - max.y(), min.y() - o.max.y()});
  // hypot(0, y) == y and hypot(x, 0) == x exactly (both >= 0 here): skip the costly call then.
  if (dx == 0.0) return dy;
  if (dy == 0.0) return dx;
  return std::hypot(dx, dy);
}

Aabb aabb_of(const std::vector<Eigen::Vector2d>& pts) {
  Aabb a;
  for (const auto& p : pts) a.expand(p);
  return a;
}

namespace {
/// Whether the ring edge (a, b) flips the crossing-number parity of q (the +x ray from q crosses it).
bool edge_toggles(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& q) {
  if ((a.y() > q.y()) == (b.y() > q.y())) return false;
  const double x = a.x() + (q.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
  return q.x() < x;
}
}  // namespace

bool point_in_ring(const Polygon2& ring, const Eigen::Vector2d& q) {
  const auto& v = ring.vertices;
  const std::size_t n = v.size();
  if (n < 3) return false;
  bool inside = false;
  for (std::size_t i = 0, j = n - 1; i < n; j = i++)
    if (edge_toggles(v[i], v[j], q)) inside = !inside;
  return inside;
}

namespace detail {
std::vector<Eigen::Vector2d> clip_to_convex(const std::vector<Eigen::Vector2d>& subject,
                                            const std::vector<Eigen::Vector2d>& clip) {
  // Sutherland-Hodgman: the subject clipped by each edge of the counter-clockwise convex clip polygon.
  std::vector<Eigen::Vector2d> out = subject;
  const std::size_t m = clip.size();
  if (m < 3) return {};
  auto side = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
    return (b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x());
  };
  for (std::size_t e = 0; e < m && !out.empty(); ++e) {
    const Eigen::Vector2d& a = clip[e];
    const Eigen::Vector2d& b = clip[(e + 1) % m];
    std::vector<Eigen::Vector2d> in = std::move(out);
    out.clear();
    for (std::size_t i = 0; i < in.size(); ++i) {
      const Eigen::Vector2d& p = in[i];
      const Eigen::Vector2d& q = in[(i + 1) % in.size()];
      const double sp = side(a, b, p), sq = side(a, b, q);
      if (sp >= 0) out.push_back(p);
      if ((sp >= 0) != (sq >= 0)) out.push_back(p + (sp / (sp - sq)) * (q - p));
    }
  }
  return out;
}

}  // namespace detail

Aabb aabb_of(const std::vector<Aabb>& boxes) {
  Aabb a;
  for (const Aabb& b : boxes) a.expand(b);
  return a;
}

std::vector<Aabb> window_aabbs(const std::vector<OrientedBox>& boxes, std::size_t per_window) {
  std::vector<Aabb> out;
  for (std::size_t k0 = 0; k0 + 1 < boxes.size(); k0 += per_window) {
    Aabb a;
    for (std::size_t k = k0; k <= std::min(k0 + per_window, boxes.size() - 1); ++k) a.expand(aabb_of(boxes[k]));
    out.push_back(a);
  }
  return out;
}

SceneContext::SceneContext() = default;
SceneContext::SceneContext(SceneContext&&) noexcept = default;
SceneContext& SceneContext::operator=(SceneContext&&) noexcept = default;
SceneContext::~SceneContext() = default;

const BoxTrack& SceneContext::agent_track(std::size_t i) const { return tracks_.at(i); }

std::optional<std::size_t> SceneContext::lane_by_id(const std::string& id) const {
  // lane_order_: lane indices sorted by (id, index); the first match is the lowest index with that id.
  const auto it = std::lower_bound(lane_order_.begin(), lane_order_.end(), id,
                                   [&](std::size_t i, const std::string& key) { return lanes_[i].id < key; });
  if (it != lane_order_.end() && lanes_[*it].id == id) return *it;
  return std::nullopt;
}

std::vector<std::size_t> SceneContext::lane_chain(const std::vector<std::size_t>& lanes, double max_length_m) const {
  // Shortest walk along successors and predecessors (Bellman-Ford style relaxation; lane graphs of a scene
  // are small): reaching lane j through lane l costs l's centreline length, except from the start lanes,
  // whose own length does not count (the ego can be anywhere on them). Lanes reached within the limit.
  std::vector<double> dist(lanes_.size(), detail::kInf);
  std::vector<char> start(lanes_.size(), 0);
  std::vector<std::size_t> queue;
  for (const std::size_t l : lanes)
    if (l < lanes_.size() && !start[l]) {
      start[l] = 1;
      dist[l] = 0.0;
      queue.push_back(l);
    }
  for (std::size_t qi = 0; qi < queue.size(); ++qi) {
    const std::size_t l = queue[qi];
    const double step = start[l] ? 0.0 : (lanes_[l].frame ? lanes_[l].frame->length_m() : 0.0);
    const double next = dist[l] + step;
    if (next > max_length_m) continue;
    for (const auto* nb : {&lanes_[l].successors, &lanes_[l].predecessors})
      for (const std::size_t j : *nb)
        if (next < dist[j]) {
          dist[j] = next;
          queue.push_back(j);  // re-expanded with the shorter distance
        }
  }
  std::vector<std::size_t> out;
  for (std::size_t l = 0; l < lanes_.size(); ++l)
    if (dist[l] <= max_length_m) out.push_back(l);
  return out;
}

namespace {
int ring_bucket(double y, double y_min, double inv_h, int buckets) {
  // Monotone in y (subtraction, scaling by a positive factor and floor all are), clamped.
  if (buckets <= 1) return 0;
  return std::clamp(static_cast<int>(std::floor((y - y_min) * inv_h)), 0, buckets - 1);
}
}  // namespace

bool SceneContext::lane_contains(std::size_t lane, const Eigen::Vector2d& q) const {
  const auto& v = lanes_[lane].area.vertices;
  const std::size_t n = v.size();
  if (n < 3) return false;
  const RingIndex& ix = lane_rings_[lane];
  constexpr double tol = cf::geometry::tolerance::kOnBoundary_m;
  if (!(q.y() >= ix.y_min - tol && q.y() <= ix.y_max + tol)) return false;
  // An edge toggles only when min(a.y, b.y) <= q.y < max(a.y, b.y), so only when q.y lies in the ring's
  // y-range and the edge is listed in q.y's bucket; the others cannot change the parity.
  if (q.y() >= ix.y_min && q.y() <= ix.y_max) {
    const int b = ring_bucket(q.y(), ix.y_min, ix.inv_h, ix.buckets);
    bool inside = false;
    for (int k = ix.start[static_cast<std::size_t>(b)]; k < ix.start[static_cast<std::size_t>(b) + 1]; ++k) {
      const std::size_t i = static_cast<std::size_t>(ix.edges[static_cast<std::size_t>(k)]);
      const std::size_t j = i == 0 ? n - 1 : i - 1;
      if (edge_toggles(v[i], v[j], q)) inside = !inside;
    }
    if (inside) return true;
  }
  // Boundary-inclusive whatever the frame's orientation: within tol of an edge (listed in the buckets of
  // [q.y - tol, q.y + tol]) is inside.
  const int b0 = ring_bucket(q.y() - tol, ix.y_min, ix.inv_h, ix.buckets), b1 = ring_bucket(q.y() + tol, ix.y_min, ix.inv_h, ix.buckets);
  for (int b = b0; b <= b1; ++b)
    for (int k = ix.start[static_cast<std::size_t>(b)]; k < ix.start[static_cast<std::size_t>(b) + 1]; ++k) {
      const std::size_t i = static_cast<std::size_t>(ix.edges[static_cast<std::size_t>(k)]);
      const std::size_t j = i == 0 ? n - 1 : i - 1;
      if (cf::geometry::point_segment_distance(q, v[i], v[j]) <= tol) return true;
    }
  return false;
}

void SceneContext::build_lane_grid() {
  LaneGrid& g = lane_grid_;
  g = LaneGrid{};
  for (const auto& l : lanes_) {
    if (!(l.box.min.x() <= l.box.max.x() && l.box.min.y() <= l.box.max.y())) continue;  // contains() never holds
    g.box.expand(l.box);
  }
  if (lanes_.size() < 4 || !(g.box.min.x() <= g.box.max.x()) || !g.box.min.allFinite() || !g.box.max.allFinite())
    return;  // few lanes or no finite extent: lanes_at scans every lane
  const int side = static_cast<int>(std::clamp(std::ceil(2.0 * std::sqrt(static_cast<double>(lanes_.size()))), 1.0, 64.0));
  const double wx = g.box.max.x() - g.box.min.x(), wy = g.box.max.y() - g.box.min.y();
  if (!std::isfinite(wx) || !std::isfinite(wy)) return;
  g.nx = wx > 0.0 ? side : 1;
  g.ny = wy > 0.0 ? side : 1;
  g.inv_wx = g.nx > 1 ? static_cast<double>(g.nx) / wx : 0.0;
  g.inv_wy = g.ny > 1 ? static_cast<double>(g.ny) / wy : 0.0;
  const std::size_t ncell = static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny);
  auto cells = cf::geometry::build_buckets(lanes_.size(), ncell, [&](std::size_t i, auto&& add) {
    const Aabb& b = lanes_[i].box;
    if (!(b.min.x() <= b.max.x() && b.min.y() <= b.max.y())) return;
    const int i0 = ring_bucket(b.min.x(), g.box.min.x(), g.inv_wx, g.nx), i1 = ring_bucket(b.max.x(), g.box.min.x(), g.inv_wx, g.nx);
    const int j0 = ring_bucket(b.min.y(), g.box.min.y(), g.inv_wy, g.ny), j1 = ring_bucket(b.max.y(), g.box.min.y(), g.inv_wy, g.ny);
    for (int j = j0; j <= j1; ++j)
      for (int k = i0; k <= i1; ++k)
        add(static_cast<std::size_t>(j) * static_cast<std::size_t>(g.nx) + static_cast<std::size_t>(k));
  });
  g.start = std::move(cells.start);
  g.lanes = std::move(cells.items);
  g.enabled = true;
}

void SceneContext::lanes_at(const Eigen::Vector2d& q, std::vector<std::size_t>& out) const {
  out.clear();
  const LaneGrid& g = lane_grid_;
  if (g.enabled) {
    // A lane box containing q lies inside the union box, and its cell range (monotone bucketing) covers q's
    // cell; the lanes of a cell are ascending, as the full scan would report them.
    if (!g.box.contains(q)) return;
    const std::size_t c =
        static_cast<std::size_t>(ring_bucket(q.y(), g.box.min.y(), g.inv_wy, g.ny)) * static_cast<std::size_t>(g.nx) +
        static_cast<std::size_t>(ring_bucket(q.x(), g.box.min.x(), g.inv_wx, g.nx));
    for (int k = g.start[c]; k < g.start[c + 1]; ++k) {
      const std::size_t i = static_cast<std::size_t>(g.lanes[static_cast<std::size_t>(k)]);
      if (lanes_[i].box.contains(q) && lane_contains(i, q)) out.push_back(i);
    }
    return;
  }
  for (std::size_t i = 0; i < lanes_.size(); ++i)
    if (lanes_[i].box.contains(q) && lane_contains(i, q)) out.push_back(i);
}

std::optional<std::size_t> SceneContext::best_lane_at(const Eigen::Vector2d& q, double yaw_rad) const {
  std::vector<std::size_t> in;
  lanes_at(q, in);
  // Direction differences within kHeadingTie_rad of the smallest are ties, and the lower index (= lower id) wins:
  // parallel lanes whose directions are equal in one frame differ by rounding (~1e-9 rad at coordinates of 4e6 m)
  // in a moved one, and a point on their shared boundary must pick the same lane in both.
  constexpr double kHeadingTie_rad = 1e-7;
  std::vector<double> diffs(in.size(), detail::kInf);
  double best_diff = detail::kInf;
  for (std::size_t j = 0; j < in.size(); ++j) {
    const auto& lane = lanes_[in[j]];
    if (!lane.frame) continue;
    const double h = lane.frame->heading_at_projection(q);
    double diff = std::abs(wrap_angle(yaw_rad - h));
    if (lane.bidirectional) diff = std::min(diff, std::numbers::pi - diff);
    diffs[j] = diff;
    best_diff = std::min(best_diff, diff);
  }
  for (std::size_t j = 0; j < in.size(); ++j)
    if (diffs[j] <= best_diff + kHeadingTie_rad) return in[j];  // `in` is ascending
  return std::nullopt;
}

SceneContext SceneContext::build(const cf::scene::Scene& scene, const Thresholds& t) {
  const auto& ro = t.rollout;
  if (ro.substep_us <= 0 || ro.sample_us <= 0 || ro.horizon_us <= 0 || ro.sample_us % ro.substep_us != 0 ||
      ro.horizon_us % ro.sample_us != 0)
    throw std::invalid_argument("SceneContext::build: rollout grid must satisfy substep | sample | horizon");
  SceneContext c;
  c.substep_us_ = ro.substep_us;
  c.sample_us_ = ro.sample_us;
  c.horizon_us_ = ro.horizon_us;
  const std::size_t n_dense = static_cast<std::size_t>(ro.horizon_us / ro.substep_us) + 1;

  // Agents on the dense grid.
  std::vector<BoxTrack> dyn_tracks, static_tracks;
  for (std::size_t ai = 0; ai < scene.agents.size(); ++ai) {
    const auto& a = scene.agents[ai];
    if (a.trajectory.empty())
      throw std::invalid_argument("SceneContext::build: agent '" + a.id + "' has an empty trajectory");
    BoxTrack track;
    track.boxes.reserve(n_dense);
    track.velocity_mps.reserve(n_dense);
    for (std::size_t k = 0; k < n_dense; ++k) {
      const std::int64_t tk = static_cast<std::int64_t>(k) * ro.substep_us;
      const Pose2 p = cf::scene::interpolate_pose(a.trajectory, tk);
      const double v = cf::scene::interpolate_speed(a.trajectory, tk);
      OrientedBox b;
      b.center = p.position;
      b.yaw_rad = p.yaw_rad;
      b.half_length_m = 0.5 * a.length_m;
      b.half_width_m = 0.5 * a.width_m;
      track.boxes.push_back(b);
      track.velocity_mps.emplace_back(v * std::cos(p.yaw_rad), v * std::sin(p.yaw_rad));
    }
    AgentGeo g;
    g.agent_index = ai;
    g.id = a.id;
    g.cls = a.cls;
    g.speed_t0_mps = cf::scene::interpolate_speed(a.trajectory, 0);
    g.box_t0 = track.boxes.front();
    if (a.cls == AgentClass::kStaticObstacle) {
      c.static_agents_.push_back(c.agents_.size());
      static_tracks.push_back(track);
    } else {
      c.dynamic_agents_.push_back(c.agents_.size());
      dyn_tracks.push_back(track);
    }
    c.agents_.push_back(std::move(g));
    c.windows_.push_back(window_aabbs(track.boxes, static_cast<std::size_t>(ro.sample_us / ro.substep_us)));
    c.window_unions_.push_back(aabb_of(c.windows_.back()));
    c.tracks_.push_back(std::move(track));
  }
  c.dynamic_field_ = std::make_unique<cf::geometry::ObstacleField>(std::move(dyn_tracks), ro.substep_us);
  c.static_field_ = std::make_unique<cf::geometry::ObstacleField>(std::move(static_tracks), ro.substep_us);

  if (!scene.map.drivable.empty()) c.drivable_ = shared_drivable(scene.map.drivable);
  if (Polyline2 route = cf::geometry::dedupe_polyline(scene.route.polyline); route.size() >= 2) {
    try {
      c.route_frame_.emplace(std::move(route));
    } catch (const cf::geometry::GeometryError& e) {
      c.route_error_ = e.what();  // reported by the rules that need the route, as when they built it themselves
    }
  }

  // Lanes: Frenet frame + area polygon; forbidden boundaries.
  for (std::size_t li = 0; li < scene.map.lanes.size(); ++li) {
    const auto& lane = scene.map.lanes[li];
    LaneGeo g;
    g.lane_index = li;
    g.id = lane.id;
    g.bidirectional = lane.bidirectional || lane.type == cf::scene::LaneType::kBidirectional;
    try {
      g.frame.emplace(lane.centerline);
    } catch (const cf::geometry::GeometryError&) {
      g.frame.reset();  // degenerate centreline: the lane still has an area, but no direction
    }
    if (lane.left.polyline.size() >= 2 && lane.right.polyline.size() >= 2) {
      g.area.vertices = lane.left.polyline;
      g.area.vertices.insert(g.area.vertices.end(), lane.right.polyline.rbegin(), lane.right.polyline.rend());
    }
    g.box = aabb_of(g.area.vertices);
    if (g.box.min.x() <= g.box.max.x()) {  // lanes_at is boundary-inclusive within kOnBoundary_m
      g.box.min.array() -= cf::geometry::tolerance::kOnBoundary_m;
      g.box.max.array() += cf::geometry::tolerance::kOnBoundary_m;
    }
    {
      RingIndex ix;
      const auto& v = g.area.vertices;
      const std::size_t n = v.size();
      if (n >= 3) {
        ix.y_min = g.box.min.y();
        ix.y_max = g.box.max.y();
        ix.buckets = static_cast<int>(std::min<std::size_t>(n, 256));
        const double span = ix.y_max - ix.y_min;
        if (!(span > 0.0) || !std::isfinite(span)) ix.buckets = 1;
        ix.inv_h = ix.buckets > 1 ? static_cast<double>(ix.buckets) / span : 0.0;
        auto rows = cf::geometry::build_buckets(n, static_cast<std::size_t>(ix.buckets), [&](std::size_t i, auto&& add) {
          const std::size_t j = i == 0 ? n - 1 : i - 1;
          const double lo = std::min(v[i].y(), v[j].y()), hi = std::max(v[i].y(), v[j].y());
          if (!(lo <= hi)) return;  // NaN vertex: its edge never toggles (comparisons with NaN are false)
          for (int b = ring_bucket(lo, ix.y_min, ix.inv_h, ix.buckets); b <= ring_bucket(hi, ix.y_min, ix.inv_h, ix.buckets); ++b)
            add(static_cast<std::size_t>(b));
        });
        ix.start = std::move(rows.start);
        ix.edges = std::move(rows.items);
      }
      c.lane_rings_.push_back(std::move(ix));
    }
    c.lanes_.push_back(std::move(g));
    for (const auto* side : {&lane.left, &lane.right}) {
      const bool forbidden_somewhere = cf::scene::crossing_forbidden(side->marking, true) ||
                                       cf::scene::crossing_forbidden(side->marking, false);
      if (!forbidden_somewhere || side->polyline.size() < 2) continue;
      BoundaryGeo b;
      b.id = lane.id + (side == &lane.left ? "/left" : "/right");
      b.line = cf::geometry::IndexedPolyline(side->polyline);
      b.marking = side->marking;
      b.box = aabb_of(side->polyline);
      c.boundaries_.push_back(std::move(b));
    }
  }
  c.build_lane_grid();
  c.lane_order_.resize(c.lanes_.size());
  for (std::size_t li = 0; li < c.lanes_.size(); ++li) c.lane_order_[li] = li;
  std::sort(c.lane_order_.begin(), c.lane_order_.end(), [&](std::size_t a, std::size_t b) {
    return c.lanes_[a].id < c.lanes_[b].id || (c.lanes_[a].id == c.lanes_[b].id && a < b);
  });
  for (std::size_t li = 0; li < scene.map.lanes.size(); ++li) {
    const auto& lane = scene.map.lanes[li];
    for (const auto& id : lane.successors)
      if (const auto j = c.lane_by_id(id)) c.lanes_[li].successors.push_back(*j);
    for (const auto& id : lane.predecessors)
      if (const auto j = c.lane_by_id(id)) c.lanes_[li].predecessors.push_back(*j);
  }

  if (!scene.ego.history.empty()) {
    const auto& cur = scene.ego.current();
    const auto& fp = scene.ego.footprint;
    c.followers_ = find_followers(c, cf::geometry::footprint_box(cur.pose, fp.length_m, fp.width_m, fp.ref_to_center_m),
                                  cur.speed_mps, t);
  }

  // Stop lines.
  for (std::size_t si = 0; si < scene.map.stop_lines.size(); ++si) {
    const auto& sl = scene.map.stop_lines[si];
    if (sl.line.size() < 2) continue;
    StopLineGeo g;
    g.stop_line_index = si;
    g.id = sl.id;
    g.a = sl.line.front();
    g.b = sl.line.back();
    const Eigen::Vector2d u = g.b - g.a;
    if (u.norm() <= cf::geometry::tolerance::kCoincident_m) continue;
    // Default: the line is digitised from the right edge to the left edge as seen by approaching traffic.
    g.approach_dir = Eigen::Vector2d(u.y(), -u.x()).normalized();
    bool oriented = false;
    for (const auto& lid : sl.lane_ids) {
      const auto gi = c.lane_by_id(lid);
      if (!gi) continue;
      g.lane_geo.push_back(*gi);
      const auto& lg = c.lanes_[*gi];
      if (oriented || !lg.frame) continue;
      const double h = lg.frame->heading_at_projection(0.5 * (g.a + g.b));
      const Eigen::Vector2d dir(std::cos(h), std::sin(h));
      if (dir.dot(g.approach_dir) < 0) g.approach_dir = -g.approach_dir;
      oriented = true;
    }
    std::sort(g.lane_geo.begin(), g.lane_geo.end());
    c.stop_lines_.push_back(std::move(g));
  }

  // Pedestrian / cyclist conflict zones.
  c.build_crosswalk_zones(scene, t);
  c.build_swept_path_zones(scene, t);
  c.build_sample_rows(t);
  return c;
}

namespace {

double ego_yaw_t0(const cf::scene::Scene& scene) {
  return scene.ego.history.empty() ? 0.0 : scene.ego.current().pose.yaw_rad;
}

}  // namespace

void SceneContext::build_crosswalk_zones(const cf::scene::Scene& scene, const Thresholds& t) {
  // Zone (a): the part of a crosswalk a VRU occupies while it uses it (cf::scene::uses_crosswalk: cyclists only
  // while crossing the ego's direction; docs/rules.md).
  const auto& pc = t.pedestrian_conflict;
  const auto& ro = t.rollout;
  const std::int64_t time_buffer_us = cf::scene::seconds_to_us(pc.time_buffer_s);
  const double ego_yaw = ego_yaw_t0(scene);
  for (const auto& cw : scene.map.crosswalks) {
    if (cw.polygon.vertices.size() < 3) continue;
    for (std::size_t i = 0; i < agents_.size(); ++i) {
      if (!is_vru(agents_[i].cls)) continue;
      // The VRU's boxes while it uses the crosswalk, widened by the buffer: the occupied part.
      const auto& boxes = tracks_[i].boxes;
      std::vector<Eigen::Vector2d> pts;
      std::size_t k_first = boxes.size(), k_last = 0;
      for (std::size_t k = 0; k < boxes.size(); ++k) {
        if (!cf::scene::uses_crosswalk(agents_[i].cls, boxes[k].yaw_rad, ego_yaw, pc.crossing_min_angle_rad)) continue;
        if (!cf::geometry::intersects(boxes[k], cw.polygon)) continue;
        k_first = std::min(k_first, k);
        k_last = k;
        OrientedBox wide = boxes[k];
        wide.half_length_m += pc.crosswalk_buffer_m;
        wide.half_width_m += pc.crosswalk_buffer_m;
        for (const auto& p : wide.corners()) pts.push_back(p);
      }
      if (k_first == boxes.size()) continue;
      VruZone z;
      z.id = "crosswalk:" + cw.id;
      z.agent_id = agents_[i].id;
      z.polygon.vertices = detail::clip_to_convex(cw.polygon.vertices, cf::scene::convex_hull(std::move(pts)));
      if (z.polygon.vertices.size() < 3) continue;
      z.box = aabb_of(z.polygon.vertices);
      z.t_from_us = static_cast<std::int64_t>(k_first) * ro.substep_us - time_buffer_us;
      z.t_to_us = static_cast<std::int64_t>(k_last) * ro.substep_us + time_buffer_us;
      vru_zones_.push_back(std::move(z));
    }
  }
}

namespace {
/// The bounding box of a dense track's boxes over [t_from_us, t_to_us] (t_from_us >= 0): the union of the sample
/// windows (`windows`, window_aabbs of the track with per_window = sample / substep) that meet the interval, and
/// past the track's last state that state's box swept at its velocity (box_on_track's constant-velocity
/// continuation). Contains box_on_track(track, t) for every t in the interval that is a multiple of substep_us.
Aabb track_span(const BoxTrack& track, const std::vector<Aabb>& windows, std::int64_t t_from_us, std::int64_t t_to_us,
                std::int64_t sample_us, std::int64_t substep_us) {
  Aabb a;
  const std::int64_t t_last_us = static_cast<std::int64_t>(track.boxes.size() - 1) * substep_us;
  for (std::size_t w = static_cast<std::size_t>(t_from_us / sample_us);
       w < windows.size() && static_cast<std::int64_t>(w) * sample_us <= t_to_us; ++w)
    a.expand(windows[w]);
  if (t_to_us > t_last_us || windows.empty())
    for (const std::int64_t t : {std::max(t_from_us, t_last_us), t_to_us})
      a.expand(aabb_of(cf::geometry::box_on_track(track, t, substep_us)));
  return a;
}
}  // namespace

void SceneContext::build_sample_rows(const Thresholds& t) {
  std::size_t n = 0;
  for (const auto& tr : tracks_) n = std::max(n, tr.boxes.size());
  const std::size_t per = static_cast<std::size_t>(sample_us_ / substep_us_);
  const auto reach_us = static_cast<std::int64_t>(std::ceil(t.ttc.projection_horizon_s * 1e6));
  for (std::size_t k = 0; k < n; k += per) {
    AgentSampleRow row;
    for (auto* v : {&row.cx, &row.cy, &row.vx, &row.vy, &row.radius, &row.span_min_x, &row.span_min_y, &row.span_max_x,
                    &row.span_max_y})
      v->reserve(tracks_.size());
    const auto t_us = static_cast<std::int64_t>(k) * substep_us_;
    for (std::size_t i = 0; i < tracks_.size(); ++i) {
      const auto& tr = tracks_[i];
      const OrientedBox& b = tr.boxes[std::min(k, tr.boxes.size() - 1)];
      const Eigen::Vector2d& v = tr.velocity_mps[std::min(k, tr.velocity_mps.size() - 1)];
      row.cx.push_back(b.center.x());
      row.cy.push_back(b.center.y());
      row.vx.push_back(v.x());
      row.vy.push_back(v.y());
      row.radius.push_back(std::hypot(b.half_length_m, b.half_width_m));
      const Aabb span = track_span(tr, windows_[i], t_us, t_us + reach_us, sample_us_, substep_us_);
      row.span_min_x.push_back(span.min.x());
      row.span_min_y.push_back(span.min.y());
      row.span_max_x.push_back(span.max.x());
      row.span_max_y.push_back(span.max.y());
    }
    sample_rows_.push_back(std::move(row));
  }
}

void SceneContext::build_swept_path_zones(const cf::scene::Scene& scene, const Thresholds& t) {
  // Zone (b): the swept path of every moving VRU crossing the ego's direction at t0, per 0.5 s interval.
  const auto& pc = t.pedestrian_conflict;
  const auto& ro = t.rollout;
  const std::int64_t time_buffer_us = cf::scene::seconds_to_us(pc.time_buffer_s);
  const double ego_yaw = ego_yaw_t0(scene);
  const std::size_t per_sample = static_cast<std::size_t>(ro.sample_us / ro.substep_us);
  for (std::size_t i = 0; i < agents_.size(); ++i) {
    const auto& g = agents_[i];
    if (!is_vru(g.cls) || !(std::abs(g.speed_t0_mps) > pc.moving_speed_mps)) continue;
    if (!cf::scene::crosses_heading(g.box_t0.yaw_rad, ego_yaw, pc.crossing_min_angle_rad)) continue;
    // Swept path: the hull of the boxes over each sample interval (conservative for turning VRUs).
    const auto& boxes = tracks_[i].boxes;
    for (std::size_t k0 = 0; k0 + 1 < boxes.size(); k0 += per_sample) {
      std::vector<Eigen::Vector2d> pts;
      for (std::size_t k = k0; k <= std::min(k0 + per_sample, boxes.size() - 1); ++k)
        for (const auto& p : boxes[k].corners()) pts.push_back(p);
      VruZone z;
      z.id = "swept:" + g.id;
      z.agent_id = g.id;
      z.polygon.vertices = cf::scene::convex_hull(std::move(pts));
      if (z.polygon.vertices.size() < 3) continue;
      z.box = aabb_of(z.polygon.vertices);
      z.t_from_us = static_cast<std::int64_t>(k0) * ro.substep_us - time_buffer_us;
      z.t_to_us = static_cast<std::int64_t>(std::min(k0 + per_sample, boxes.size() - 1)) * ro.substep_us + time_buffer_us;
      vru_zones_.push_back(std::move(z));
    }
  }
}

}  // namespace cf::rules
