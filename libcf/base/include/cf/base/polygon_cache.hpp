#pragma once
// A bounded, thread-safe cache of immutable values built from a set of polygons (the drivable areas of scenes,
// the exact unions of drivable polygon groups). A key is the polygons themselves, compared vertex for vertex on
// a hash match, never only their hash; the least recently used entries go first. A value must be a pure
// function of its key, so that a hit can never change a result.

#include <cstddef>
#include <cstdint>
#include <iterator>
#include <list>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

#include "cf/base/polygon_hash.hpp"

namespace cf {

/// FNV-1a hash of a list of polygons (hash_polygon of each, with one separator per polygon).
inline std::uint64_t hash_polygons(const std::vector<PolygonWithHoles2>& polygons) {
  std::uint64_t h = kFnvOffset;
  for (const auto& p : polygons) h = (hash_polygon(p, h) ^ 0x51afd7ed558ccd1bull) * 1099511628211ull;
  return h;
}

/// Whether two polygon lists are equal ring by ring, vertex for vertex (bit for bit).
inline bool same_polygons(const std::vector<PolygonWithHoles2>& a, const std::vector<PolygonWithHoles2>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].outer.vertices != b[i].outer.vertices || a[i].holes.size() != b[i].holes.size()) return false;
    for (std::size_t h = 0; h < a[i].holes.size(); ++h)
      if (a[i].holes[h].vertices != b[i].holes[h].vertices) return false;
  }
  return true;
}

/// Vertices of every ring of every polygon.
inline std::size_t vertex_count(const std::vector<PolygonWithHoles2>& polygons) {
  std::size_t n = 0;
  for (const auto& p : polygons) {
    n += p.outer.vertices.size();
    for (const auto& r : p.holes) n += r.vertices.size();
  }
  return n;
}

/// Values of type V by polygon key, at most `max_entries` of them built from at most `max_vertices` key vertices
/// in all. A key larger than max_vertices is built and returned but not kept.
template <class V>
class PolygonCache {
 public:
  struct Stats {
    std::size_t hits = 0, misses = 0;
  };

  PolygonCache(std::size_t max_entries, std::size_t max_vertices)
      : max_entries_(max_entries), max_vertices_(max_vertices) {}

  /// The value of `key`: a kept one, else build() (called outside the lock, so a build that throws leaves the
  /// cache as it was; two threads may build the same key, and the first kept is returned to both).
  template <class Build>
  std::shared_ptr<const V> get(const std::vector<PolygonWithHoles2>& key, const Build& build) {
    const std::uint64_t h = hash_polygons(key);
    {
      std::lock_guard<std::mutex> lk(mu_);
      if (const auto it = find(h, key); it != lru_.end()) {
        lru_.splice(lru_.begin(), lru_, it);
        ++stats_.hits;
        return it->value;
      }
      ++stats_.misses;
    }
    std::shared_ptr<const V> value = build();
    const std::size_t n = vertex_count(key);
    if (n > max_vertices_) return value;
    std::lock_guard<std::mutex> lk(mu_);
    if (const auto it = find(h, key); it != lru_.end()) return it->value;  // another thread built it meanwhile
    while (!lru_.empty() && (lru_.size() >= max_entries_ || vertices_ + n > max_vertices_)) evict_last();
    lru_.push_front(Entry{h, key, value, n});
    by_hash_.emplace(h, lru_.begin());
    vertices_ += n;
    return value;
  }

  Stats stats() {
    std::lock_guard<std::mutex> lk(mu_);
    return stats_;
  }

 private:
  struct Entry {
    std::uint64_t hash = 0;
    std::vector<PolygonWithHoles2> key;
    std::shared_ptr<const V> value;
    std::size_t vertices = 0;
  };
  using Iter = typename std::list<Entry>::iterator;

  Iter find(std::uint64_t h, const std::vector<PolygonWithHoles2>& key) {
    const auto range = by_hash_.equal_range(h);
    for (auto it = range.first; it != range.second; ++it)
      if (same_polygons(it->second->key, key)) return it->second;
    return lru_.end();
  }
  void evict_last() {
    const Iter last = std::prev(lru_.end());
    const auto range = by_hash_.equal_range(last->hash);
    for (auto it = range.first; it != range.second; ++it)
      if (it->second == last) {
        by_hash_.erase(it);
        break;
      }
    vertices_ -= last->vertices;
    lru_.pop_back();
  }

  const std::size_t max_entries_, max_vertices_;
  std::mutex mu_;
  std::list<Entry> lru_;  ///< most recently used first
  std::unordered_multimap<std::uint64_t, Iter> by_hash_;
  std::size_t vertices_ = 0;
  Stats stats_;
};

}  // namespace cf
