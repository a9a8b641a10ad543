// Road marks of an OpenDRIVE import joined back onto the SUMO lanes (netconvert drops them; docs/sumo.md
// "Map"). netconvert runs with --output.original-names, so every SUMO lane carries origId "<road>_<lane>"
// (several space-separated when edges were merged); cfgen's OpenDRIVE reader names the same lane
// "road:<road>/sec:<k>/lane:<lane>". A SUMO lane takes the markings of the candidate (over sections and
// merged ids) whose centreline passes closest to its own midpoint, left/right swapped when that lane runs
// the other way. Coordinates agree because netconvert runs with --offset.disable-normalization.
#include "xodr_marks.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include <pugixml.hpp>

#include "cf/io/opendrive.hpp"

namespace cf::synth::detail {
namespace {

/// "road:R/sec:S/lane:L" -> "R_L"; empty for other ids.
std::string orig_key(const std::string& id) {
  const auto r = id.find("road:"), s = id.find("/sec:"), l = id.find("/lane:");
  if (r != 0 || s == std::string::npos || l == std::string::npos || l < s) return {};
  return id.substr(5, s - 5) + "_" + id.substr(l + 6);
}

Eigen::Vector2d midpoint(const Polyline2& line) { return line[line.size() / 2]; }

/// Unit direction of `line` near its point closest to `p`.
Eigen::Vector2d direction_near(const Polyline2& line, const Eigen::Vector2d& p) {
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector2d dir(1, 0);
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Eigen::Vector2d d = line[i + 1] - line[i];
    const double l2 = d.squaredNorm();
    if (l2 <= 0) continue;
    const double t = std::clamp((p - line[i]).dot(d) / l2, 0.0, 1.0);
    const double dist = (line[i] + t * d - p).norm();
    if (dist < best) {
      best = dist;
      dir = d / std::sqrt(l2);
    }
  }
  return dir;
}

}  // namespace

cf::Result<int> join_opendrive_markings(PreparedMap& pm, const std::string& xodr_path, const std::string& label) {
  auto odr = cf::io::read_opendrive_file(xodr_path, cf::io::OpenDriveOptions{});
  if (!odr) {
    std::vector<Diagnostic> d = odr.diagnostics();
    for (auto& x : d) x.message = "reading road marks from " + label + ": " + x.message;
    return d;
  }
  const scene::Map map = cf::io::to_scene_map(odr.value(), cf::io::OpenDriveOptions{});
  std::map<std::string, std::vector<const scene::Lane*>> by_key;
  for (const auto& l : map.lanes)
    if (const std::string k = orig_key(l.id); !k.empty() && l.centerline.size() >= 2) by_key[k].push_back(&l);

  int joined = 0;
  for (auto& [id, lane] : pm.lanes) {
    if (id.empty() || id[0] == ':') continue;  // internal (junction) lanes: virtual borders, no marks
    const auto it = pm.orig_ids.find(id);
    if (it == pm.orig_ids.end() || lane.centerline.size() < 2) continue;
    const Eigen::Vector2d mid = midpoint(lane.centerline);
    const scene::Lane* best = nullptr;
    double best_d = std::numeric_limits<double>::infinity();
    std::istringstream keys(it->second);
    for (std::string k; keys >> k;) {
      const auto c = by_key.find(k);
      if (c == by_key.end()) continue;
      for (const scene::Lane* cand : c->second) {
        const double d = polyline_distance(cand->centerline, mid);
        if (d < best_d) {
          best_d = d;
          best = cand;
        }
      }
    }
    if (!best) continue;
    const bool same_way = direction_near(best->centerline, mid).dot(direction_near(lane.centerline, mid)) >= 0;
    const scene::MarkingType left = same_way ? best->left.marking : best->right.marking;
    const scene::MarkingType right = same_way ? best->right.marking : best->left.marking;
    // A curb or the network's edge (SUMO: a sidewalk or no lane beside) stays a road edge.
    if (lane.left.marking != scene::MarkingType::kRoadEdge) lane.left.marking = left;
    if (lane.right.marking != scene::MarkingType::kRoadEdge) lane.right.marking = right;
    ++joined;
  }
  return joined;
}

cf::Result<int> write_lane_change_restrictions(const PreparedMap& pm, const std::string& net_path) {
  auto fail = [&](const std::string& msg) {
    return std::vector<Diagnostic>{Diagnostic{Severity::kError, net_path, 0, 0, "", msg}};
  };
  pugi::xml_document doc;
  if (const auto r = doc.load_file(net_path.c_str(), pugi::parse_default, pugi::encoding_utf8); !r)
    return fail(std::string("cannot read the SUMO network to add lane-change restrictions: ") + r.description());
  int restricted = 0;
  for (pugi::xml_node e : doc.child("net").children("edge")) {
    if (*e.attribute("function").as_string() != '\0') continue;  // internal, crossing, walking area
    for (pugi::xml_node l : e.children("lane")) {
      const auto it = pm.lanes.find(l.attribute("id").as_string());
      if (it == pm.lanes.end()) continue;
      const scene::Lane& lane = it->second;
      // The lane's boundaries run in its travel direction: it lies right of its left boundary and left of its
      // right boundary.
      const bool no_left = scene::crossing_forbidden(lane.left.marking, /*from_left=*/false);
      const bool no_right = scene::crossing_forbidden(lane.right.marking, /*from_left=*/true);
      for (const auto& [forbidden, name] : {std::pair{no_left, "changeLeft"}, std::pair{no_right, "changeRight"}}) {
        if (!forbidden) continue;
        (l.attribute(name) ? l.attribute(name) : l.append_attribute(name)).set_value("emergency");
        ++restricted;
      }
    }
  }
  if (!doc.save_file(net_path.c_str(), "    ", pugi::format_default, pugi::encoding_utf8))
    return fail("cannot write the SUMO network with lane-change restrictions");
  return restricted;
}

}  // namespace cf::synth::detail
