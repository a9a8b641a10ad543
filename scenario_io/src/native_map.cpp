// Shared map documents: selection of a scene's map from a shared map (and back), and the cache of parsed map
// documents (docs/scene-format.md, "Shared maps").
#include "cf/io/native_map.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <unordered_map>

#include "cf/base/polygon_hash.hpp"
#include "cf/base/sha256.hpp"
#include "cf/io/native_file.hpp"
#include "native_json.hpp"

namespace cf::io {

namespace {

namespace sc = cf::scene;
constexpr std::size_t kNone = static_cast<std::size_t>(-1);

/// Index of the element with `id` in a vector sorted by id, or kNone.
template <typename T>
std::size_t index_of(const std::vector<T>& v, const std::string& id) {
  const auto it = std::lower_bound(v.begin(), v.end(), id, [](const T& x, const std::string& k) { return x.id < k; });
  return it != v.end() && it->id == id ? static_cast<std::size_t>(it - v.begin()) : kNone;
}

std::string json_str(const std::string& s) { return nlohmann::json(s).dump(); }

/// Which elements of `all` a selection keeps (every one when `ids` is empty), reporting unknown ids.
template <typename T>
std::vector<char> kept_by_id(const std::vector<T>& all, const std::optional<std::vector<std::string>>& ids,
                             const std::string& ptr, const char* what, std::vector<Diagnostic>& errors) {
  std::vector<char> kept(all.size(), ids ? 0 : 1);
  if (!ids) return kept;
  for (std::size_t k = 0; k < ids->size(); ++k) {
    const std::size_t i = index_of(all, (*ids)[k]);
    if (i == kNone) {
      Diagnostic d;
      d.field = detail::child(ptr, k);
      d.message = std::string(what) + " " + json_str((*ids)[k]) + " is not in the shared map";
      errors.push_back(std::move(d));
    } else {
      kept[i] = 1;
    }
  }
  return kept;
}

void sort_map(sc::Map& map) {
  sc::Scene holder;
  holder.map = std::move(map);
  sc::sort_by_id(holder);
  map = std::move(holder.map);
}

bool same_ring(const Polygon2& a, const Polygon2& b) { return a.vertices == b.vertices; }

bool same_polygon(const PolygonWithHoles2& a, const PolygonWithHoles2& b) {
  if (!same_ring(a.outer, b.outer) || a.holes.size() != b.holes.size()) return false;
  for (std::size_t h = 0; h < a.holes.size(); ++h)
    if (!same_ring(a.holes[h], b.holes[h])) return false;
  return true;
}

std::uint64_t polygon_hash(const PolygonWithHoles2& p) { return cf::hash_polygon(p); }

template <typename T>
std::optional<std::vector<std::string>> ids_unless_all(const std::vector<T>& scene_items, const std::vector<T>& all) {
  if (scene_items.size() == all.size()) return std::nullopt;  // ids are unique and all in `all` (checked)
  std::vector<std::string> ids;
  for (const auto& x : scene_items) ids.push_back(x.id);
  return ids;
}

}  // namespace

std::string map_digest(std::string_view bytes) { return cf::sha256_hex(bytes); }

cf::Result<sc::Map> materialize_map(const sc::Map& shared, const MapSelection& sel, const std::string& pointer) {
  std::vector<Diagnostic> errors;
  const std::string sp = detail::child(pointer, "select");
  const std::vector<char> lanes = kept_by_id(shared.lanes, sel.lanes, detail::child(sp, "lanes"), "lane", errors);
  const std::vector<char> zones = kept_by_id(shared.zones, sel.zones, detail::child(sp, "zones"), "zone", errors);
  const std::vector<char> crosswalks =
      kept_by_id(shared.crosswalks, sel.crosswalks, detail::child(sp, "crosswalks"), "crosswalk", errors);
  const std::vector<char> stop_lines =
      kept_by_id(shared.stop_lines, sel.stop_lines, detail::child(sp, "stop_lines"), "stop line", errors);
  const std::vector<char> signals = kept_by_id(shared.signals, sel.signals, detail::child(sp, "signals"), "signal", errors);
  auto lane_kept = [&](const std::string& id) {
    const std::size_t i = index_of(shared.lanes, id);
    return i != kNone && lanes[i];
  };
  auto filter = [&](std::vector<std::string>& ids) {
    ids.erase(std::remove_if(ids.begin(), ids.end(), [&](const std::string& id) { return !lane_kept(id); }), ids.end());
  };

  sc::Map out;
  out.name = shared.name;
  for (std::size_t i = 0; i < shared.lanes.size(); ++i) {
    if (!lanes[i]) continue;
    sc::Lane lane = shared.lanes[i];
    filter(lane.successors);
    filter(lane.predecessors);
    if (lane.left_neighbor && !lane_kept(lane.left_neighbor->lane_id)) lane.left_neighbor.reset();
    if (lane.right_neighbor && !lane_kept(lane.right_neighbor->lane_id)) lane.right_neighbor.reset();
    out.lanes.push_back(std::move(lane));
  }
  if (!sel.drivable) {
    out.drivable = shared.drivable;
  } else {
    for (std::size_t k = 0; k < sel.drivable->size(); ++k) {
      const std::size_t i = (*sel.drivable)[k];
      if (i < shared.drivable.size()) {
        out.drivable.push_back(shared.drivable[i]);
        continue;
      }
      Diagnostic d;
      d.field = detail::child(detail::child(sp, "drivable"), k);
      d.message = "drivable index " + std::to_string(i) + " is out of range (the shared map has " +
                  std::to_string(shared.drivable.size()) + " drivable polygons)";
      errors.push_back(std::move(d));
    }
  }
  for (std::size_t i = 0; i < shared.zones.size(); ++i)
    if (zones[i]) out.zones.push_back(shared.zones[i]);
  for (std::size_t i = 0; i < shared.crosswalks.size(); ++i)
    if (crosswalks[i]) out.crosswalks.push_back(shared.crosswalks[i]);
  for (std::size_t i = 0; i < shared.stop_lines.size(); ++i) {
    if (!stop_lines[i]) continue;
    sc::StopLine sl = shared.stop_lines[i];
    filter(sl.lane_ids);
    if (sl.signal_id) {
      const std::size_t s = index_of(shared.signals, *sl.signal_id);
      const bool own = std::any_of(sel.own_signals.begin(), sel.own_signals.end(),
                                   [&](const sc::Signal& g) { return g.id == *sl.signal_id; });
      if (!own && (s == kNone || !signals[s])) {
        Diagnostic d;
        d.field = sel.stop_lines ? detail::child(detail::child(sp, "stop_lines"), static_cast<std::size_t>(
                                       std::find(sel.stop_lines->begin(), sel.stop_lines->end(), sl.id) -
                                       sel.stop_lines->begin()))
                                 : detail::child(sp, "signals");
        d.message = "stop line " + json_str(sl.id) + " needs signal " + json_str(*sl.signal_id) + ", which is not selected";
        errors.push_back(std::move(d));
      }
    }
    out.stop_lines.push_back(std::move(sl));
  }
  for (std::size_t i = 0; i < shared.signals.size(); ++i) {
    if (!signals[i]) continue;
    sc::Signal sig = shared.signals[i];
    filter(sig.controlled_lanes);
    out.signals.push_back(std::move(sig));
  }
  std::vector<char> has_states(out.signals.size(), 0);
  for (std::size_t k = 0; k < sel.signal_states.size(); ++k) {
    const auto& [id, states] = sel.signal_states[k];
    const std::size_t i = index_of(out.signals, id);
    Diagnostic d;
    d.field = detail::child(detail::child(detail::child(pointer, "signal_states"), k), "id");
    if (i == kNone) {
      d.message = "signal " + json_str(id) + " is not a selected signal of the shared map";
    } else if (has_states[i]) {
      d.message = "states of signal " + json_str(id) + " given twice";
    } else {
      has_states[i] = 1;
      out.signals[i].states = states;
      continue;
    }
    errors.push_back(std::move(d));
  }
  // The scene's own elements: ids must not repeat a selected one.
  auto add_own = [&](const auto& own, auto& into, const char* key, const char* what) {
    for (std::size_t k = 0; k < own.size(); ++k) {
      if (index_of(into, own[k].id) != kNone) {
        Diagnostic d;
        d.field = detail::child(detail::child(detail::child(pointer, key), k), "id");
        d.message = std::string(what) + " id " + json_str(own[k].id) + " is also a selected " + what + " of the shared map";
        errors.push_back(std::move(d));
      }
    }
    into.insert(into.end(), own.begin(), own.end());
  };
  add_own(sel.own_stop_lines, out.stop_lines, "stop_lines", "stop line");
  add_own(sel.own_signals, out.signals, "signals", "signal");
  if (!errors.empty()) return errors;
  sort_map(out);
  return out;
}

// ---------------------------------------------------------------------------------------------------------

struct MapSelector::Impl {
  sc::Map shared;
  std::unordered_multimap<std::uint64_t, std::size_t> drivable_by_hash;
};

MapSelector::MapSelector(sc::Map shared) : impl_(std::make_unique<Impl>()) {
  sort_map(shared);
  impl_->shared = std::move(shared);
  for (std::size_t i = 0; i < impl_->shared.drivable.size(); ++i)
    impl_->drivable_by_hash.emplace(polygon_hash(impl_->shared.drivable[i]), i);
}
MapSelector::~MapSelector() = default;
MapSelector::MapSelector(MapSelector&&) noexcept = default;
MapSelector& MapSelector::operator=(MapSelector&&) noexcept = default;

const sc::Map& MapSelector::shared() const { return impl_->shared; }

cf::Result<MapSelection> MapSelector::select(const sc::Map& scene_map_in) const {
  const sc::Map& sh = impl_->shared;
  sc::Map scene_map = scene_map_in;
  sort_map(scene_map);
  auto fail = [](std::string message) {
    Diagnostic d;
    d.field = "/map";
    d.message = "the scene's map is not a selection of the shared map: " + std::move(message);
    return cf::Result<MapSelection>::failure(std::move(d));
  };
  // Every element must be in the shared map (by id; polygons by content).
  auto check_ids = [&](const auto& items, const auto& all, const char* what) -> std::string {
    for (const auto& x : items)
      if (index_of(all, x.id) == kNone) return std::string(what) + " " + json_str(x.id) + " is not in it";
    return "";
  };
  for (const std::string& why : {check_ids(scene_map.lanes, sh.lanes, "lane"), check_ids(scene_map.zones, sh.zones, "zone"),
                                 check_ids(scene_map.crosswalks, sh.crosswalks, "crosswalk")})
    if (!why.empty()) return fail(why);
  MapSelection sel;
  // Stop lines and signals the shared map does not have are the scene's own (a log's traffic lights).
  auto split_own = [&](auto& items, const auto& all, auto& own) {
    auto shared_end = std::stable_partition(items.begin(), items.end(), [&](const auto& x) { return index_of(all, x.id) != kNone; });
    own.assign(shared_end, items.end());
    items.erase(shared_end, items.end());
  };
  split_own(scene_map.stop_lines, sh.stop_lines, sel.own_stop_lines);
  split_own(scene_map.signals, sh.signals, sel.own_signals);
  sel.lanes = ids_unless_all(scene_map.lanes, sh.lanes);
  sel.zones = ids_unless_all(scene_map.zones, sh.zones);
  sel.crosswalks = ids_unless_all(scene_map.crosswalks, sh.crosswalks);
  sel.stop_lines = ids_unless_all(scene_map.stop_lines, sh.stop_lines);
  sel.signals = ids_unless_all(scene_map.signals, sh.signals);
  std::vector<std::size_t> drivable;
  std::vector<char> used(sh.drivable.size(), 0);
  for (std::size_t k = 0; k < scene_map.drivable.size(); ++k) {
    const auto& poly = scene_map.drivable[k];
    std::size_t found = kNone;
    const auto [lo, hi] = impl_->drivable_by_hash.equal_range(polygon_hash(poly));
    for (auto it = lo; it != hi; ++it)
      if (!used[it->second] && same_polygon(sh.drivable[it->second], poly) && (found == kNone || it->second < found))
        found = it->second;
    if (found == kNone) return fail("drivable polygon " + std::to_string(k) + " is not in it");
    used[found] = 1;
    drivable.push_back(found);
  }
  bool identity = drivable.size() == sh.drivable.size();
  for (std::size_t k = 0; identity && k < drivable.size(); ++k) identity = drivable[k] == k;
  if (!identity) sel.drivable = std::move(drivable);
  for (std::size_t i = 0; i < scene_map.signals.size(); ++i) {
    const sc::Signal& s = scene_map.signals[i];
    const sc::Signal& base = sh.signals[index_of(sh.signals, s.id)];
    const bool same = s.states.size() == base.states.size() &&
                      std::equal(s.states.begin(), s.states.end(), base.states.begin(), [](const auto& a, const auto& b) {
                        return a.t_us == b.t_us && a.state == b.state;
                      });
    if (!same) sel.signal_states.emplace_back(s.id, s.states);
  }
  // The selection must reproduce the scene's map exactly (everything else of an element: geometry, markings,
  // references filtered to the selection).
  scene_map.stop_lines.insert(scene_map.stop_lines.end(), sel.own_stop_lines.begin(), sel.own_stop_lines.end());
  scene_map.signals.insert(scene_map.signals.end(), sel.own_signals.begin(), sel.own_signals.end());
  sort_map(scene_map);
  auto m = materialize_map(sh, sel);
  if (!m) return fail(m.diagnostics().front().message);
  const auto want = detail::map_json(scene_map), got = detail::map_json(*m);
  if (want != got) {
    for (const auto& [key, value] : want.items()) {
      if (got[key] == value) continue;
      const auto& a = value;
      const auto& b = got[key];
      for (std::size_t k = 0; k < a.size(); ++k)
        if (k >= b.size() || a[k] != b[k])
          return fail(key + " element " + std::to_string(k) +
                      (a[k].is_object() && a[k].contains("id") ? " (" + a[k]["id"].dump() + ")" : std::string()) +
                      " differs from the shared map's");
      return fail(key + " differs");
    }
    return fail("the maps differ");
  }
  return sel;
}

cf::Result<std::string> write_scene_json_referencing(const sc::Scene& scene, const MapSelector& shared,
                                                     const MapReference& ref) {
  auto sel = shared.select(scene.map);
  if (!sel) {
    std::vector<Diagnostic> ds = sel.diagnostics();
    for (auto& d : ds) d.message = "scene " + json_str(scene.id) + ": " + d.message;
    return ds;
  }
  return write_scene_json(scene, SceneMapReference{ref, *sel});
}

// ---------------------------------------------------------------------------------------------------------

MapCache::MapCache(std::size_t capacity_bytes) : capacity_(capacity_bytes) {}

MapCache& MapCache::global() {
  static MapCache cache([] {
    std::size_t mb = 512;
    if (const char* env = std::getenv("CFGEN_MAP_CACHE_MB")) {
      char* end = nullptr;
      const unsigned long long v = std::strtoull(env, &end, 10);
      if (end && *end == '\0' && v > 0) mb = static_cast<std::size_t>(v);
    }
    return mb * 1024 * 1024;
  }());
  return cache;
}

MapCache::Stats MapCache::stats() const {
  std::lock_guard<std::mutex> lk(mu_);
  return stats_;
}

void MapCache::insert_locked(const std::string& key, Entry e) {
  if (e.map->bytes > capacity_) return;  // too large to keep: parsed for each use
  auto old = entries_.find(key);
  if (old != entries_.end()) {
    stats_.bytes -= old->second.map->bytes;
    entries_.erase(old);
  }
  while (!entries_.empty() && stats_.bytes + e.map->bytes > capacity_) {
    auto lru = std::min_element(entries_.begin(), entries_.end(),
                                [](const auto& a, const auto& b) { return a.second.last_use < b.second.last_use; });
    stats_.bytes -= lru->second.map->bytes;
    entries_.erase(lru);
    ++stats_.evictions;
  }
  stats_.bytes += e.map->bytes;
  entries_.emplace(key, std::move(e));
  stats_.entries = entries_.size();
}

cf::Result<std::shared_ptr<const SharedMap>> MapCache::load(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const std::string key = fs::absolute(fs::path(path), ec).lexically_normal().string();
  const auto size = fs::file_size(path, ec);
  const auto mtime = ec ? fs::file_time_type{} : fs::last_write_time(path, ec);
  if (ec) {
    auto text = read_text_file(path);  // the reader's own message (no such file, a directory, unreadable)
    if (!text) return text.diagnostics();
    Diagnostic d;
    d.file = path;
    d.message = "cannot open file: " + ec.message();
    return cf::Result<std::shared_ptr<const SharedMap>>::failure(d);
  }
  const std::int64_t mtime_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(mtime.time_since_epoch()).count();
  {
    std::lock_guard<std::mutex> lk(mu_);
    auto it = entries_.find(key);
    if (it != entries_.end() && it->second.size == size && it->second.mtime_ns == mtime_ns) {
      it->second.last_use = ++clock_;
      ++stats_.hits;
      return it->second.map;
    }
    ++stats_.misses;
  }
  // Parsed outside the lock: two threads may both parse a new map; the results are equal and one is kept.
  auto text = read_text_file(path);
  if (!text) return text.diagnostics();
  auto map = read_map_json(*text, path);
  if (!map) return map.diagnostics();
  auto shared = std::make_shared<SharedMap>();
  shared->path = key;
  shared->sha256 = map_digest(*text);
  shared->bytes = text->size();
  shared->map = std::move(map).value();
  std::shared_ptr<const SharedMap> result = shared;
  std::lock_guard<std::mutex> lk(mu_);
  if (text->size() == size) insert_locked(key, Entry{result, size, mtime_ns, ++clock_});  // else: changed meanwhile
  return result;
}

}  // namespace cf::io
