// Bench2Drive clip names and leaderboard route files.

#include <pugixml.hpp>
#include <cstdio>
#include <regex>
#include <string>

#include "cf/io/bench2drive.hpp"

namespace cf::io {

std::optional<Bench2DriveClipName> parse_bench2drive_clip_name(const std::string& folder_name) {
  std::string name = folder_name;
  while (!name.empty() && name.back() == '/') name.pop_back();
  if (const auto slash = name.find_last_of('/'); slash != std::string::npos) name = name.substr(slash + 1);
  // The scenario may itself contain underscores; the town, route and weather parts are anchored at the end.
  static const std::regex kPattern(R"(^(.+)_(Town[0-9]+[A-Za-z]*)_Route([0-9]+)_Weather([0-9]+)$)");
  std::smatch m;
  if (!std::regex_match(name, m, kPattern)) return std::nullopt;
  return Bench2DriveClipName{m[1].str(), m[2].str(), m[3].str(), m[4].str()};
}

namespace {

int line_of(const std::string& text, std::ptrdiff_t offset) {
  int line = 1;
  for (std::ptrdiff_t i = 0; i < offset && i < static_cast<std::ptrdiff_t>(text.size()); ++i)
    if (text[static_cast<std::size_t>(i)] == '\n') ++line;
  return line;
}

}  // namespace

Result<std::map<std::string, LeaderboardRoute>> read_leaderboard_routes(const std::string& path) {
  using R = Result<std::map<std::string, LeaderboardRoute>>;
  pugi::xml_document doc;
  const pugi::xml_parse_result pr = doc.load_file(path.c_str());
  if (!pr) {
    Diagnostic d{Severity::kError, path, 0, 0, "", std::string("invalid XML: ") + pr.description()};
    if (pr.status == pugi::status_file_not_found || pr.status == pugi::status_io_error) {
      d.message = "cannot open file";
    } else {
      // pugixml reports a byte offset; re-read the file to turn it into a line number.
      std::string text;
      if (FILE* f = std::fopen(path.c_str(), "rb")) {
        char buf[4096];
        for (std::size_t n; (n = std::fread(buf, 1, sizeof(buf), f)) > 0;) text.append(buf, n);
        std::fclose(f);
      }
      d.line = line_of(text, pr.offset);
    }
    return R::failure(std::move(d));
  }
  std::vector<Diagnostic> errors;
  const pugi::xml_node root = doc.child("routes");
  if (!root) return R::failure(Diagnostic{Severity::kError, path, 0, 0, "/", "missing root element <routes>"});
  std::map<std::string, LeaderboardRoute> out;
  int k = 0;
  for (pugi::xml_node r = root.child("route"); r; r = r.next_sibling("route"), ++k) {
    const std::string where = "/routes/route[" + std::to_string(k + 1) + "]";
    LeaderboardRoute route;
    route.id = r.attribute("id").as_string();
    route.town = r.attribute("town").as_string();
    if (route.id.empty()) {
      errors.push_back({Severity::kError, path, 0, 0, where, "missing attribute id"});
      continue;
    }
    int w = 0;
    for (pugi::xml_node p = r.child("waypoints").child("position"); p; p = p.next_sibling("position"), ++w) {
      const pugi::xml_attribute x = p.attribute("x"), y = p.attribute("y");
      if (!x || !y) {
        errors.push_back({Severity::kError, path, 0, 0, where + "/waypoints/position[" + std::to_string(w + 1) + "]",
                          "missing attribute x or y"});
        continue;
      }
      route.waypoints.emplace_back(x.as_double(), -y.as_double());  // CARLA y = -OpenDRIVE y
    }
    if (route.waypoints.size() < 2) {
      errors.push_back({Severity::kError, path, 0, 0, where + "/waypoints", "a route needs at least 2 positions"});
      continue;
    }
    if (out.count(route.id)) {
      errors.push_back({Severity::kError, path, 0, 0, where, "duplicate route id \"" + route.id + "\""});
      continue;
    }
    out.emplace(route.id, std::move(route));
  }
  if (!errors.empty()) return R(std::move(errors));
  return out;
}

}  // namespace cf::io
