// cf::synth::synthesize: network + demand with SUMO's tools, simulation in-process through libsumo, scenes
// built at decision times once their 4 s future has been simulated (docs/sumo.md).
#include "cf/synth/synth.hpp"

#include <libsumo/libsumo.h>
#include <pugixml.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <limits>
#include <numbers>
#include <random>
#include <set>
#include <sstream>

#include "map_builder.hpp"
#include "xodr_marks.hpp"
#include "process.hpp"
#include "sumo_net.hpp"

namespace cf::synth {

Pose2 front_bumper_to_center(double x_m, double y_m, double angle_deg, double length_m) {
  const double th = angle_deg * std::numbers::pi / 180.0;
  Pose2 p;
  p.position = Eigen::Vector2d(x_m - 0.5 * length_m * std::sin(th), y_m - 0.5 * length_m * std::cos(th));
  p.yaw_rad = wrap_angle(std::numbers::pi / 2 - th);
  return p;
}

scene::SignalState signal_state_from_sumo(char c) {
  switch (c) {
    case 'G':
    case 'g':
      return scene::SignalState::kGreen;
    case 'y':
    case 'Y':
      return scene::SignalState::kYellow;
    case 'r':
    case 'R':
    case 'u':
    case 's':
      return scene::SignalState::kRed;
    case 'o':
    case 'O':
      return scene::SignalState::kOff;
    default:
      return scene::SignalState::kUnknown;
  }
}

scene::SignalState combine_link_states(const std::vector<scene::SignalState>& states) {
  using S = scene::SignalState;
  auto rank = [](S s) {
    switch (s) {
      case S::kRed: return 4;
      case S::kYellow: return 3;
      case S::kUnknown: return 2;
      case S::kOff: return 1;
      case S::kGreen: return 0;
    }
    return 2;
  };
  if (states.empty()) return S::kUnknown;
  S best = states.front();
  for (S s : states)
    if (rank(s) > rank(best)) best = s;
  return best;
}

namespace {

using detail::last_lines;
using detail::run_process;

constexpr std::int64_t kStepUs = 100'000;      // 0.1 s simulation step
constexpr int kHistorySteps = 15;              // 1.5 s: 4 ego frames at 2 Hz
constexpr int kHistoryStride = 5;              // 0.5 s
constexpr int kFutureSteps = 40;               // 4.0 s

std::atomic<bool> g_running{false};  // libsumo: one simulation per process

struct Sample {
  double x = 0, y = 0, angle = 0, speed = 0, accel = 0;
};

struct Track {
  scene::AgentClass cls = scene::AgentClass::kVehicle;
  double length = 0, width = 0;
  bool is_vehicle = true;
  bool passenger = false;       // SUMO vClass "passenger": the automatic ego choice takes only these
  std::int64_t first_step = 0;  // step of samples.front()
  std::deque<Sample> samples;   // contiguous steps
  std::int64_t last_step() const { return first_step + static_cast<std::int64_t>(samples.size()) - 1; }
  bool has(std::int64_t step) const { return step >= first_step && step <= last_step(); }
  const Sample& at(std::int64_t step) const { return samples[static_cast<std::size_t>(step - first_step)]; }
};

struct RouteInfo {
  std::vector<std::string> edges;
  int index = 0;
  std::string lane;
};

struct Decision {
  int k = 0;
  std::int64_t step = 0;
  std::map<std::string, RouteInfo> routes;
};

Diagnostic error(const std::string& file, const std::string& msg) {
  return Diagnostic{Severity::kError, file, 0, 0, "", msg};
}

std::string fmt_num(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

std::vector<std::string> route_file_ids(const std::string& path) {
  std::vector<std::string> ids;
  pugi::xml_document doc;
  if (!doc.load_file(path.c_str())) return ids;
  for (const auto& n : doc.child("routes").children())
    if (std::string(n.name()) == "vehicle" || std::string(n.name()) == "trip") ids.push_back(n.attribute("id").as_string());
  return ids;
}

bool file_nonempty_routes(const std::string& path) {
  pugi::xml_document doc;
  if (!doc.load_file(path.c_str())) return false;
  for (const auto& n : doc.child("routes").children())
    if (std::string(n.name()) == "vehicle" || std::string(n.name()) == "person" || std::string(n.name()) == "trip")
      return true;
  return false;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path);
}

/// Junctions that get a traffic light on generated networks: every priority junction with at least three
/// incoming normal edges (fringe nodes would get a useless light, pitfall 1 of the formats note).
std::string tls_candidates(const detail::SumoNet& net) {
  std::map<std::string, int> incoming;
  for (const auto& [id, e] : net.edges)
    if (e.function.empty()) ++incoming[e.to];
  std::string ids;
  for (const auto& [id, j] : net.junctions)
    if (j.type == "priority" && incoming[id] >= 3) ids += (ids.empty() ? "" : ",") + id;
  return ids;
}

class Synthesis {
 public:
  Synthesis(const SynthOptions& o, const SceneSink& sink) : o_(o), sink_(sink) {}

  cf::Result<SynthSummary> run() {
    // --- Environment and tools.
    sumo_home_ = o_.sumo_home;
    if (sumo_home_.empty()) {
      const char* e = std::getenv("SUMO_HOME");
      sumo_home_ = e && *e ? e : "/usr/share/sumo";
    }
    python_ = o_.python.empty() ? "/usr/bin/python3" : o_.python;
    std::string tmp_root = o_.tmp_root;
    if (tmp_root.empty()) {
      const char* t = std::getenv("TMPDIR");
      tmp_root = t && *t ? t : "/tmp";
    }
    if (auto d = check_inputs(); !d.empty()) return d;
    detail::TempDir tmp(tmp_root);
    tmp_ = &tmp;

    if (auto d = build_network(); !d.empty()) return d;
    auto net = detail::read_sumo_net(net_path_, net_label_);
    if (!net) return net.diagnostics();
    net_ = std::move(net).value();
    pm_ = detail::prepare_map(net_);
    if (o_.net == NetSource::kOpenDrive) {
      auto joined = detail::join_opendrive_markings(pm_, o_.net_file, o_.net_file);
      if (!joined) return joined.diagnostics();
      summary_.xodr_marked_lanes = *joined;
      auto restricted = detail::write_lane_change_restrictions(pm_, net_path_);
      if (!restricted) return restricted.diagnostics();
      summary_.xodr_lane_change_restrictions = *restricted;
    }
    summary_.net_name = net_name_;
    if (o_.on_network_map) {
      // The whole network with the elements exactly as the per-scene crops copy them (scenes select from it).
      scene::Map whole = detail::crop_map(pm_, Eigen::Vector2d::Zero(), std::numeric_limits<double>::infinity(), {});
      whole.name = net_name_;
      o_.on_network_map(whole);
    }
    summary_.lanes = static_cast<int>(net_.lanes.size());
    summary_.traffic_lights = static_cast<int>(net_.tl_ids.size());

    if (auto d = build_demand(); !d.empty()) return d;
    return simulate();
  }

 private:
  std::vector<Diagnostic> check_inputs() {
    std::vector<Diagnostic> d;
    if (o_.scenes < 1) d.push_back(error("", "--scenes must be at least 1"));
    if (!(o_.density > 0)) d.push_back(error("", "--density must be positive"));
    if (!(o_.interval_s > 0) || std::llround(o_.interval_s * 10) < 1 ||
        std::abs(o_.interval_s * 10 - std::round(o_.interval_s * 10)) > 1e-6)
      d.push_back(error("", "--interval must be a positive multiple of 0.1 s"));
    if (o_.warmup_s < 1.5) d.push_back(error("", "--warmup must be at least 1.5 s (the ego history)"));
    if (o_.egos_per_decision < 1) d.push_back(error("", "--egos-per-time must be at least 1"));
    if (!(o_.crop_radius_m > 0)) d.push_back(error("", "--radius must be positive"));
    if (o_.net == NetSource::kNetFile || o_.net == NetSource::kOpenDrive) {
      std::error_code ec;
      if (!std::filesystem::is_regular_file(o_.net_file, ec)) d.push_back(error(o_.net_file, "no such network file"));
    }
    auto need = [&](const std::string& exe, const std::string& why) {
      if (detail::find_executable(exe).empty())
        d.push_back(error("", "SUMO tool '" + exe + "' not found (" + why +
                                  "; install the Debian packages sumo and sumo-tools)"));
    };
    if (o_.net == NetSource::kGrid || o_.net == NetSource::kSpider) need("netgenerate", "needed for --net grid|spider");
    if (o_.net == NetSource::kOpenDrive) need("netconvert", "needed to import OpenDRIVE");
    if (detail::find_executable(python_).empty())
      d.push_back(error(python_, "Python interpreter not found (needed to run randomTrips.py)"));
    const std::string rt = sumo_home_ + "/tools/randomTrips.py";
    if (!std::filesystem::exists(rt))
      d.push_back(error(rt, "randomTrips.py not found: SUMO_HOME (" + sumo_home_ +
                                ") has no tools/ (install the Debian package sumo-tools or set SUMO_HOME)"));
    return d;
  }

  std::vector<std::string> env() const { return {"SUMO_HOME=" + sumo_home_}; }

  std::vector<Diagnostic> tool(const std::vector<std::string>& argv, const std::string& log, const std::string& what) {
    const auto r = run_process(argv, tmp_->path(), env(), tmp_->file(log));
    if (r.exit_code == 0) return {};
    return {error("", what + " failed (" + argv[0] + ", exit " + std::to_string(r.exit_code) +
                          "): " + last_lines(r.output, 4))};
  }

  std::vector<Diagnostic> build_network() {
    const std::string seed = std::to_string(o_.seed % 2147483647);
    if (o_.net == NetSource::kNetFile) {
      net_path_ = o_.net_file;
      net_label_ = o_.net_file;
      net_name_ = std::filesystem::path(o_.net_file).filename().string();
      const auto pos = net_name_.find(".net.xml");
      if (pos != std::string::npos) net_name_ = net_name_.substr(0, pos);
      return {};
    }
    if (o_.net == NetSource::kOpenDrive) {
      net_label_ = o_.net_file;
      net_name_ = std::filesystem::path(o_.net_file).stem().string();
      net_path_ = tmp_->file("net.net.xml");
      const std::string tm = sumo_home_ + "/data/typemap";
      const std::string abs = std::filesystem::absolute(o_.net_file).string();
      return tool({"netconvert", "--opendrive-files", abs, "--type-files",
                   tm + "/opendriveNetconvert.typ.xml," + tm + "/opendriveNetconvertPedestrians.typ.xml",
                   "--offset.disable-normalization", "true", "--crossings.guess", "true", "--output.original-names",
                   "true", "--no-warnings", "true", "-o", net_path_},
                  "netconvert.log", "importing " + o_.net_file + " with netconvert");
    }
    net_name_ = o_.net == NetSource::kGrid ? "grid" : "spider";
    net_label_ = net_name_ + ".net.xml";
    net_path_ = tmp_->file(net_label_);
    std::vector<std::string> base{"netgenerate"};
    if (o_.net == NetSource::kGrid) {
      base.insert(base.end(), {"--grid", "--grid.number", "3", "--grid.length", "150", "--grid.attach-length", "100"});
    } else {
      base.insert(base.end(), {"--spider", "--spider.arm-number", "5", "--spider.circle-number", "3",
                               "--spider.space-radius", "80", "--spider.omit-center", "false"});
    }
    base.insert(base.end(), {"-L", "2", "--default.lanewidth", "3.2", "-S", "13.89", "-j", "priority",
                             "--sidewalks.guess", "true", "--crossings.guess", "true", "--turn-lanes", "1",
                             "--turn-lanes.length", "40", "--no-turnarounds", "true", "--default.junctions.radius", "8",
                             "--seed", seed, "--no-warnings", "true"});
    // Pass 1 without lights finds the inner junctions; pass 2 puts lights on them.
    auto pass1 = base;
    pass1.insert(pass1.end(), {"-o", net_path_});
    if (auto d = tool(pass1, "netgenerate1.log", "generating the " + net_name_ + " network"); !d.empty()) return d;
    auto n1 = detail::read_sumo_net(net_path_, net_label_);
    if (!n1) return n1.diagnostics();
    const std::string tls = tls_candidates(*n1);
    if (tls.empty()) return {};
    auto pass2 = base;
    pass2.insert(pass2.end(), {"--tls.set", tls, "--tls.layout", "opposites", "-o", net_path_});
    return tool(pass2, "netgenerate2.log", "generating the " + net_name_ + " network with traffic lights");
  }

  std::vector<Diagnostic> build_demand() {
    // Demand duration: departures until just after the last decision needed (or --duration).
    const int times_needed = o_.ego_ids.empty()
                                 ? (o_.scenes + o_.egos_per_decision - 1) / o_.egos_per_decision
                                 : o_.scenes;
    demand_s_ = o_.duration_s > 0 ? o_.duration_s
                                  : o_.warmup_s + o_.interval_s * times_needed + kFutureSteps * 0.1;
    end_s_ = demand_s_ + 120.0;  // the simulation also stops once enough scenes were built
    // Net extent: trips shorter than a third of it are rejected (min 50 m, max 300 m as in the grid example).
    Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
    bool peds = false, bikes = false;
    for (const auto& [id, l] : net_.lanes) {
      for (const auto& p : l.shape) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      if (l.function.empty() && l.allowed.has("pedestrian")) peds = true;
      if (l.function.empty() && l.allowed.has("bicycle")) bikes = true;
    }
    const double min_dist = std::clamp((hi - lo).norm() / 3.0, 50.0, 300.0);
    write_text(tmp_->file("vtypes.add.xml"), R"(<additional>
    <vTypeDistribution id="vmix">
        <vType id="car" vClass="passenger" length="4.6" width="1.85" height="1.5" minGap="2.5" maxSpeed="16.7" accel="2.6" decel="4.5" sigma="0.5" probability="0.8"/>
        <vType id="van" vClass="delivery" length="6.0" width="2.1" height="2.5" minGap="2.5" maxSpeed="15.0" accel="2.0" decel="4.0" probability="0.12"/>
        <vType id="bus" vClass="bus" length="12.0" width="2.55" height="3.2" minGap="3.0" maxSpeed="13.9" accel="1.2" decel="4.0" probability="0.08"/>
    </vTypeDistribution>
</additional>
)");
    // Pedestrian type goes to sumo only: duarouter would rewrite its maxSpeed to 10.44 m/s (pitfall 2).
    write_text(tmp_->file("ped.type.add.xml"), R"(<additional>
    <vType id="ped" vClass="pedestrian" length="0.3" width="0.6" height="1.75" maxSpeed="1.4" speedDev="0.1"/>
</additional>
)");
    const std::string rt = sumo_home_ + "/tools/randomTrips.py";
    const std::string end = fmt_num(demand_s_);
    auto seed = [&](int k) { return std::to_string((o_.seed * 3 + static_cast<std::uint64_t>(k)) % 2147483647); };
    // A network whose every edge is a fringe edge (a single road, a ring without entries) has no valid
    // origin/destination under randomTrips' default; it then says so and suggests --allow-fringe: retry once.
    auto run_trips = [&](std::vector<std::string> args, const std::string& log, const std::string& what) {
      auto d = tool(args, log, what);
      const bool fringe = std::any_of(d.begin(), d.end(), [](const Diagnostic& x) {
        return x.message.find("--allow-fringe") != std::string::npos;
      });
      if (fringe) {
        args.push_back("--allow-fringe");
        d = tool(args, log, what + " with --allow-fringe");
      }
      return d;
    };
    if (auto d = run_trips({python_, rt, "-n", net_path_, "-a", "vtypes.add.xml", "-o", "veh.trips.xml", "-r",
                            "veh.rou.xml", "-b", "0", "-e", end, "-p", fmt_num(0.8 / o_.density), "--fringe-factor", "5",
                            "--min-distance", fmt_num(min_dist), "--seed", seed(0), "--prefix", "veh",
                            "--trip-attributes", "type=\"vmix\" departLane=\"best\" departSpeed=\"max\"", "--validate"},
                           "trips_veh.log", "randomTrips.py (vehicles)");
        !d.empty())
      return d;
    route_files_ = {"veh.rou.xml"};
    if (o_.cyclists && bikes) {
      // --vehicle-class adds SUMO's standard bicycle vType to the route file (and excludes a type attribute).
      if (auto d = run_trips({python_, rt, "-n", net_path_, "-o", "bike.trips.xml", "-r", "bike.rou.xml", "-b", "0", "-e",
                         end, "-p", fmt_num(5.0 / o_.density), "--vehicle-class", "bicycle", "--min-distance",
                         fmt_num(min_dist / 2), "--seed", seed(1), "--prefix", "bike", "--trip-attributes",
                         "departLane=\"best\"", "--validate"},
                        "trips_bike.log", "randomTrips.py (cyclists)");
          !d.empty())
        return d;
      if (file_nonempty_routes(tmp_->file("bike.rou.xml"))) route_files_.push_back("bike.rou.xml");
    }
    if (o_.pedestrians && peds) {
      if (auto d = tool({python_, rt, "-n", net_path_, "--pedestrians", "-o", "ped.rou.xml", "-b", "0", "-e", end, "-p",
                         fmt_num(1.5 / o_.density), "--min-distance", fmt_num(std::min(100.0, min_dist)), "--seed",
                         seed(2), "--prefix", "ped", "--trip-attributes", "type=\"ped\""},
                        "trips_ped.log", "randomTrips.py (pedestrians)");
          !d.empty())
        return d;
      if (file_nonempty_routes(tmp_->file("ped.rou.xml"))) route_files_.push_back("ped.rou.xml");
    }
    // Explicit egos must be vehicles of the demand.
    std::set<std::string> ids;
    for (const auto& f : route_files_)
      for (const auto& id : route_file_ids(tmp_->file(f))) ids.insert(id);
    std::vector<Diagnostic> d;
    for (const auto& e : o_.ego_ids)
      if (!ids.count(e))
        d.push_back(error("", "unknown ego id '" + e + "': no vehicle of that id in the generated demand (" +
                                  std::to_string(ids.size()) + " vehicles" +
                                  (ids.empty() ? "" : ", e.g. '" + *ids.begin() + "'") + ")"));
    return d;
  }

  cf::Result<SynthSummary> simulate() {
    bool expected = false;
    if (!g_running.compare_exchange_strong(expected, true))
      return cf::Result<SynthSummary>::failure(
          error("", "another SUMO synthesis is running in this process (libsumo runs one simulation per process)"));
    struct Release {
      ~Release() { g_running = false; }
    } release;
    std::string routes;
    for (const auto& f : route_files_) routes += (routes.empty() ? "" : ",") + tmp_->file(f);
    const std::vector<std::string> args{
        "sumo", "-n", net_path_, "-r", routes, "-a", tmp_->file("ped.type.add.xml"), "--begin", "0", "--end",
        fmt_num(end_s_), "--step-length", "0.1", "--lanechange.duration", "2.0", "--pedestrian.model", "striping",
        "--collision.action", "warn", "--collision.check-junctions", "true", "--time-to-teleport", "-1", "--seed",
        std::to_string(o_.seed % 2147483647), "--no-step-log", "true", "--no-warnings", "true",
        "--duration-log.disable", "true", "--log", tmp_->file("sumo.log"), "--verbose", "false"};
    try {
      libsumo::Simulation::start(args);
    } catch (const std::exception& e) {
      try {
        libsumo::Simulation::close();
      } catch (...) {
      }
      return cf::Result<SynthSummary>::failure(error(net_label_, std::string("SUMO could not load the simulation: ") + e.what()));
    }
    struct Closer {
      ~Closer() {
        try {
          libsumo::Simulation::close();
        } catch (...) {
        }
      }
    } closer;
    summary_.sumo_version = libsumo::Simulation::getVersion().second;
    const std::vector<std::string> tls_ids = libsumo::TrafficLight::getIDList();
    const std::int64_t warm_step = std::llround(o_.warmup_s * 10);
    const std::int64_t interval_steps = std::llround(o_.interval_s * 10);
    const std::int64_t end_step = std::llround(end_s_ * 10);
    std::deque<Decision> pending;
    std::set<std::string> seen_vehicles, seen_persons;
    int k_next = 0;
    try {
      for (std::int64_t step = 1; step <= end_step && summary_.scenes < o_.scenes; ++step) {
        libsumo::Simulation::step();
        record(step, tls_ids, seen_vehicles, seen_persons);
        if (step >= warm_step && (step - warm_step) % interval_steps == 0) {
          Decision d;
          d.k = k_next++;
          d.step = step;
          for (const auto& id : libsumo::Vehicle::getIDList())
            d.routes[id] = RouteInfo{libsumo::Vehicle::getRoute(id), libsumo::Vehicle::getRouteIndex(id),
                                     libsumo::Vehicle::getLaneID(id)};
          pending.push_back(std::move(d));
        }
        if (o_.on_step) o_.on_step(step * kStepUs);
        // One step past the horizon: the light state that governs the last 0.1 s is read one step later
        // (record()).
        while (!pending.empty() && pending.front().step + kFutureSteps < step && summary_.scenes < o_.scenes) {
          emit(pending.front());
          ++summary_.decision_times;
          pending.pop_front();
        }
        prune(pending.empty() ? step - kHistorySteps : pending.front().step - kHistorySteps);
        summary_.simulated_us = step * kStepUs;
        if (step > std::llround(demand_s_ * 10) && libsumo::Simulation::getMinExpectedNumber() == 0) break;
      }
    } catch (const libsumo::TraCIException& e) {
      return cf::Result<SynthSummary>::failure(error("", std::string("SUMO error during the simulation: ") + e.what()));
    }
    summary_.vehicles = static_cast<int>(seen_vehicles.size());
    summary_.pedestrians = static_cast<int>(seen_persons.size());
    if (!o_.ego_ids.empty() && summary_.scenes == 0)
      return cf::Result<SynthSummary>::failure(error(
          "", "no scene for the given ego id(s): they never had 1.5 s of history and 4 s of future on a road lane "
              "at a decision time (try another --warmup/--interval)"));
    if (summary_.scenes < o_.scenes)
      summary_.warnings.push_back(Diagnostic{Severity::kWarning, "", 0, 0, "",
                                             "only " + std::to_string(summary_.scenes) + " of " +
                                                 std::to_string(o_.scenes) + " scenes could be built (the simulation "
                                                 "ran out of eligible vehicles; raise --duration or --density)"});
    return summary_;
  }

  void record(std::int64_t step, const std::vector<std::string>& tls_ids, std::set<std::string>& seen_v,
              std::set<std::string>& seen_p) {
    auto push = [&](const std::string& key, bool vehicle, const std::string& id) {
      auto it = tracks_.find(key);
      if (it == tracks_.end() || it->second.last_step() + 1 != step) {
        Track t;
        t.is_vehicle = vehicle;
        if (vehicle) {
          t.length = libsumo::Vehicle::getLength(id);
          t.width = libsumo::Vehicle::getWidth(id);
          const std::string vc = libsumo::Vehicle::getVehicleClass(id);
          t.passenger = vc == "passenger";
          t.cls = vc == "bicycle" ? scene::AgentClass::kCyclist : vc == "pedestrian" ? scene::AgentClass::kPedestrian
                                                                                      : scene::AgentClass::kVehicle;
          if (t.cls == scene::AgentClass::kCyclist && !seen_v.count(id)) ++summary_.cyclists;
        } else {
          t.length = libsumo::Person::getLength(id);
          t.width = libsumo::Person::getWidth(id);
          t.cls = scene::AgentClass::kPedestrian;
        }
        t.first_step = step;
        it = tracks_.insert_or_assign(key, std::move(t)).first;
      }
      Sample s;
      if (vehicle) {
        const auto p = libsumo::Vehicle::getPosition(id);
        s = Sample{p.x, p.y, libsumo::Vehicle::getAngle(id), libsumo::Vehicle::getSpeed(id),
                   libsumo::Vehicle::getAcceleration(id)};
        seen_v.insert(id);
      } else {
        const auto p = libsumo::Person::getPosition(id);
        s = Sample{p.x, p.y, libsumo::Person::getAngle(id), libsumo::Person::getSpeed(id), 0.0};
        seen_p.insert(id);
      }
      it->second.samples.push_back(s);
    };
    for (const auto& id : libsumo::Vehicle::getIDList()) push(id, true, id);
    for (const auto& id : libsumo::Person::getIDList()) push(id, false, id);
    // SUMO switches the lights at the start of a step and moves the vehicles under the new state in the same
    // step (MSNet::simulationStep: check2Switch, then planMovements/executeMovements); the state read after
    // step() therefore governed the motion from the previous recorded positions (step - 1) to these ones.
    // Recorded at `step` it would lag the motion by one step: a car that starts on green would move 0.1 s
    // "under red" and fail traffic.stop_line (docs/sumo.md, "Signal timing").
    for (const auto& t : tls_ids) {
      std::string st = libsumo::TrafficLight::getRedYellowGreenState(t);
      auto& ch = tls_[t];
      if (ch.empty() || ch.back().second != st) ch.emplace_back(step - 1, std::move(st));
    }
  }

  void prune(std::int64_t keep_from) {
    for (auto it = tracks_.begin(); it != tracks_.end();) {
      Track& t = it->second;
      if (t.last_step() < keep_from) {
        it = tracks_.erase(it);
        continue;
      }
      while (t.first_step < keep_from && !t.samples.empty()) {
        t.samples.pop_front();
        ++t.first_step;
      }
      ++it;
    }
    for (auto& [id, ch] : tls_)
      while (ch.size() >= 2 && ch[1].first <= keep_from) ch.erase(ch.begin());
  }

  std::vector<std::string> choose_egos(const Decision& d) {
    std::vector<std::string> cand;
    for (const auto& [id, ri] : d.routes) {
      auto it = tracks_.find(id);
      if (it == tracks_.end()) continue;
      const Track& t = it->second;
      if (t.cls != scene::AgentClass::kVehicle) continue;
      // The automatic choice takes passenger cars (the ego of a driving VLA, as in Bench2Drive/CARLA and
      // nuPlan): a 12 m x 2.55 m bus cannot keep the paper's 0.20 m drivable margin on a 3 m lane. --ego
      // may name any vehicle.
      if (o_.ego_ids.empty() && !t.passenger) continue;
      if (!t.has(d.step - kHistorySteps) || !t.has(d.step + kFutureSteps)) continue;
      if (ri.lane.empty() || ri.lane[0] == ':') continue;  // on a road lane at t0
      if (!pm_.lanes.count(ri.lane)) continue;
      cand.push_back(id);
    }
    std::vector<std::string> out;
    if (!o_.ego_ids.empty()) {
      for (const auto& e : o_.ego_ids)
        if (std::find(cand.begin(), cand.end(), e) != cand.end()) out.push_back(e);
      std::sort(out.begin(), out.end());
      out.erase(std::unique(out.begin(), out.end()), out.end());
      return out;
    }
    // Deterministic shuffle (std::mt19937_64 is fully specified; no std distributions).
    std::mt19937_64 rng(o_.seed * 0x9E3779B97F4A7C15ULL + static_cast<std::uint64_t>(d.k));
    for (std::size_t i = cand.size(); i > 1; --i) std::swap(cand[i - 1], cand[rng() % i]);
    std::stable_partition(cand.begin(), cand.end(), [&](const std::string& id) { return !used_egos_.count(id); });
    const std::size_t n = std::min(cand.size(), static_cast<std::size_t>(o_.egos_per_decision));
    out.assign(cand.begin(), cand.begin() + static_cast<std::ptrdiff_t>(n));
    std::sort(out.begin(), out.end());
    return out;
  }

  void emit(const Decision& d) {
    for (const auto& ego : choose_egos(d)) {
      if (summary_.scenes >= o_.scenes) return;
      used_egos_.insert(ego);
      scene::Scene s = build_scene(d, ego);
      ++summary_.scenes;
      sink_(std::move(s));
    }
  }

  /// Remaining route lanes from the ego's lane: lane -> (via internal lanes) -> next route edge's lane ...
  std::vector<std::string> route_lanes(const RouteInfo& ri, const Eigen::Vector2d& c) const {
    std::vector<std::string> lanes{ri.lane};
    std::string cur = ri.lane;
    auto edge_of = [&](const std::string& lane) { return net_.lanes.at(lane).edge_id; };
    for (std::size_t i = static_cast<std::size_t>(ri.index) + 1; i < ri.edges.size(); ++i) {
      const std::string& next_edge = ri.edges[i];
      const detail::NetConnection* conn = nullptr;
      auto find_conn = [&](const std::string& from) -> const detail::NetConnection* {
        auto it = pm_.out_connections.find(from);
        if (it == pm_.out_connections.end()) return nullptr;
        for (const auto* cn : it->second)
          if (edge_of(cn->to_lane) == next_edge) return cn;
        return nullptr;
      };
      conn = find_conn(cur);
      if (!conn) {
        // The vehicle must change lanes first: the nearest lane of the same edge that continues.
        const auto& e = net_.edges.at(edge_of(cur));
        const int ci = net_.lanes.at(cur).index;
        for (int off = 1; off < static_cast<int>(e.lanes.size()) && !conn; ++off)
          for (int idx : {ci + off, ci - off})
            if (!conn && idx >= 0 && idx < static_cast<int>(e.lanes.size()) && (conn = find_conn(e.lanes[static_cast<std::size_t>(idx)]))) {
              cur = e.lanes[static_cast<std::size_t>(idx)];
              lanes.push_back(cur);
            }
      }
      if (!conn) break;
      // Follow the internal lanes (a via may itself continue through an internal junction).
      std::string via = conn->via;
      int guard = 0;
      while (!via.empty() && pm_.lanes.count(via) && guard++ < 8) {
        lanes.push_back(via);
        std::string next_via;
        auto it = pm_.out_connections.find(via);
        if (it != pm_.out_connections.end())
          for (const auto* cn : it->second)
            if (cn->to_lane == conn->to_lane || edge_of(cn->to_lane) == next_edge) {
              next_via = cn->via;
              break;
            }
        via = next_via;
      }
      cur = conn->to_lane;
      if (!pm_.lanes.count(cur)) break;
      lanes.push_back(cur);
      if (detail::polyline_distance(pm_.lanes.at(cur).centerline, c) > o_.crop_radius_m) break;
    }
    // Keep only lanes near the ego (the map is cropped to the same radius).
    std::vector<std::string> out;
    for (const auto& l : lanes) {
      if (!pm_.lanes.count(l)) break;
      if (!out.empty() && detail::polyline_distance(pm_.lanes.at(l).centerline, c) > o_.crop_radius_m) break;
      if (out.empty() || out.back() != l) out.push_back(l);
    }
    return out;
  }

  scene::Route build_route(const std::vector<std::string>& lanes, const Eigen::Vector2d& ego_c) const {
    scene::Route r;
    r.lane_ids = lanes;
    double s = 0;
    for (std::size_t i = 0; i < lanes.size(); ++i) {
      const scene::Lane& l = pm_.lanes.at(lanes[i]);
      Polyline2 pts = l.centerline;
      if (i == 0) {
        // Start at the ego's projection on its lane.
        std::size_t best = 0;
        double bd = 1e300;
        Eigen::Vector2d proj = pts.front();
        for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
          const Eigen::Vector2d dd = pts[k + 1] - pts[k];
          const double t = std::clamp((ego_c - pts[k]).dot(dd) / std::max(dd.squaredNorm(), 1e-12), 0.0, 1.0);
          const Eigen::Vector2d q = pts[k] + t * dd;
          if ((q - ego_c).norm() < bd) {
            bd = (q - ego_c).norm();
            best = k;
            proj = q;
          }
        }
        Polyline2 tail{proj};
        tail.insert(tail.end(), pts.begin() + static_cast<std::ptrdiff_t>(best) + 1, pts.end());
        if (detail::dedupe_polyline(tail).size() >= 2) pts = tail;
      }
      if (l.turn && (*l.turn == "left" || *l.turn == "right" || *l.turn == "straight"))
        r.commands.push_back(scene::Route::Command{s, *l.turn});
      for (const auto& p : pts) {
        if (!r.polyline.empty()) {
          const double step = (p - r.polyline.back()).norm();
          if (step <= 1e-6) continue;
          s += step;
        }
        r.polyline.push_back(p);
      }
    }
    if (r.polyline.size() < 2 && !lanes.empty()) r.polyline = pm_.lanes.at(lanes.front()).centerline;
    return r;
  }

  scene::Scene build_scene(const Decision& d, const std::string& ego_id) {
    const Track& et = tracks_.at(ego_id);
    auto center = [](const Track& t, const Sample& s) { return front_bumper_to_center(s.x, s.y, s.angle, t.length); };
    scene::Scene sc;
    sc.source = "sumo";
    sc.t0_us = d.step * kStepUs;
    char tbuf[32];
    std::snprintf(tbuf, sizeof tbuf, "t%06lld", static_cast<long long>(d.step));
    sc.id = net_name_ + "_s" + std::to_string(o_.seed) + "_" + tbuf + "_" + ego_id;
    sc.ego.id = ego_id;
    sc.ego.footprint = scene::Footprint{et.length, et.width, 0.0};
    for (std::int64_t st = d.step - kHistorySteps; st <= d.step; st += kHistoryStride) {
      const Sample& s = et.at(st);
      const Pose2 p = center(et, s);
      const Pose2 prev = center(et, et.has(st - 1) ? et.at(st - 1) : s);
      scene::EgoState es;
      es.t_us = (st - d.step) * kStepUs;
      es.pose = p;
      es.speed_mps = s.speed;
      es.accel_mps2 = s.accel;
      es.yaw_rate_radps = wrap_angle(p.yaw_rad - prev.yaw_rad) / 0.1;
      sc.ego.history.push_back(es);
    }
    scene::Trajectory fut;
    for (std::int64_t st = d.step + 1; st <= d.step + kFutureSteps; ++st)
      fut.push_back((st - d.step) * kStepUs, center(et, et.at(st)), et.at(st).speed);
    sc.ego.expert_future = std::move(fut);
    const Eigen::Vector2d c0 = sc.ego.current().pose.position;

    for (const auto& [id, t] : tracks_) {
      if (id == ego_id || !t.has(d.step)) continue;
      bool near = false;
      for (std::int64_t st = d.step; st <= std::min(d.step + kFutureSteps, t.last_step()) && !near; ++st)
        near = (center(t, t.at(st)).position - c0).norm() <= o_.crop_radius_m;
      if (!near) continue;
      scene::Agent a;
      a.id = id;
      a.cls = t.cls;
      a.length_m = t.length;
      a.width_m = t.width;
      for (std::int64_t st = d.step; st <= d.step + kFutureSteps; ++st) {
        const bool ok = t.has(st);
        const Sample& s = t.at(std::min(st, t.last_step()));
        a.trajectory.push_back((st - d.step) * kStepUs, center(t, s), ok ? s.speed : 0.0, ok);
      }
      sc.agents.push_back(std::move(a));
    }

    const std::vector<std::string> rl = route_lanes(d.routes.at(ego_id), c0);
    sc.route = build_route(rl, c0);
    sc.map = detail::crop_map(pm_, c0, o_.crop_radius_m, rl);
    sc.map.name = net_name_;
    for (auto& sig : sc.map.signals) fill_signal(sig, d.step);

    sc.meta["generator"] = "cfgen synth";
    sc.meta["sumo.net"] = net_name_;
    sc.meta["sumo.seed"] = std::to_string(o_.seed);
    sc.meta["sumo.version"] = summary_.sumo_version;
    sc.meta["sumo.decision"] = std::to_string(d.k);
    sc.meta["sumo.ego_choice"] = o_.ego_ids.empty() ? "auto" : "given";
    sc.meta["sumo.frame"] = "SUMO net x/y (m); box centres converted from front-bumper positions";
    std::string orig;
    for (const auto& l : sc.map.lanes) {
      auto it = pm_.orig_ids.find(l.id);
      if (it != pm_.orig_ids.end()) orig += (orig.empty() ? "" : ";") + l.id + "=" + it->second;
    }
    if (!orig.empty()) sc.meta["sumo.orig_ids"] = orig;
    scene::sort_by_id(sc);
    return sc;
  }

  /// Piecewise-constant lane state from the recorded state strings, from the first history frame to 4 s.
  void fill_signal(scene::Signal& sig, std::int64_t t0_step) const {
    const detail::LaneSignal& ls = pm_.signals.at(sig.id);
    auto tit = tls_.find(ls.tls);
    if (tit == tls_.end()) return;
    const auto& ch = tit->second;
    auto lane_state = [&](const std::string& st) {
      std::vector<scene::SignalState> v;
      for (int li : ls.link_indices)
        v.push_back(li < static_cast<int>(st.size()) ? signal_state_from_sumo(st[static_cast<std::size_t>(li)])
                                                     : scene::SignalState::kUnknown);
      return combine_link_states(v);
    };
    const std::int64_t from = t0_step - kHistorySteps, to = t0_step + kFutureSteps;
    for (std::size_t i = 0; i < ch.size(); ++i) {
      const std::int64_t begin = ch[i].first;
      const std::int64_t next = i + 1 < ch.size() ? ch[i + 1].first : std::numeric_limits<std::int64_t>::max();
      if (next <= from || begin > to) continue;
      const std::int64_t t = std::max(begin, from);
      const scene::SignalState s = lane_state(ch[i].second);
      if (!sig.states.empty() && sig.states.back().state == s) continue;
      sig.states.push_back(scene::Signal::Phase{(t - t0_step) * kStepUs, s});
    }
  }

  const SynthOptions& o_;
  const SceneSink& sink_;
  SynthSummary summary_;
  std::string sumo_home_, python_;
  detail::TempDir* tmp_ = nullptr;
  std::string net_path_, net_label_, net_name_;
  detail::SumoNet net_;
  detail::PreparedMap pm_;
  std::vector<std::string> route_files_;
  double demand_s_ = 0, end_s_ = 0;
  std::map<std::string, Track> tracks_;
  std::map<std::string, std::vector<std::pair<std::int64_t, std::string>>> tls_;
  std::set<std::string> used_egos_;
};

}  // namespace

cf::Result<SynthSummary> synthesize(const SynthOptions& options, const SceneSink& sink) {
  Synthesis s(options, sink);
  return s.run();
}

}  // namespace cf::synth
