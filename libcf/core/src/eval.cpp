// `cfgen eval`: IAC-F1 (MALT-Drive eq. 24-25), Table 12 acceptance analysis, Section 4.4 coverage.
#include "cf/core/eval.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "cf/core/generate.hpp"
#include "cf/rules/serialize.hpp"

namespace cf::core {
namespace {

using nlohmann::json;

std::string type_of(const json& j) {
  if (j.is_number_integer() || j.is_number_unsigned()) return "integer";
  if (j.is_number_float()) return "number";
  return j.type_name();
}

double ratio(std::int64_t a, std::int64_t b) { return b == 0 ? 0.0 : static_cast<double>(a) / static_cast<double>(b); }
double ratio_d(double a, std::int64_t b) { return b == 0 ? 0.0 : a / static_cast<double>(b); }

/// Percent with one decimal, as the paper's tables.
std::string pct(double x) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(1);
  os << 100.0 * x;
  return os.str();
}

std::string fixed(double x, int digits) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(digits);
  os << x;
  return os.str();
}

IacClass maneuver_class(ManeuverLabel m) {
  switch (m) {
    case ManeuverLabel::kLeftChange: return IacClass::kLeftChange;
    case ManeuverLabel::kRightChange: return IacClass::kRightChange;
    default: return IacClass::kRouteFollowing;
  }
}
IacClass speed_class(SpeedLabel s) {
  switch (s) {
    case SpeedLabel::kStoppingWaiting: return IacClass::kStoppingWaiting;
    case SpeedLabel::kAcceleration: return IacClass::kAcceleration;
    case SpeedLabel::kDeceleration: return IacClass::kDeceleration;
    default: return IacClass::kKeeping;
  }
}

}  // namespace

std::string_view to_string(IacClass c) {
  switch (c) {
    case IacClass::kLeftChange: return "left_change";
    case IacClass::kRightChange: return "right_change";
    case IacClass::kRouteFollowing: return "route_following";
    case IacClass::kStoppingWaiting: return "stopping_waiting";
    case IacClass::kAcceleration: return "acceleration";
    case IacClass::kDeceleration: return "deceleration";
    case IacClass::kKeeping: return "keeping";
    case IacClass::kExecutable: return "executable";
    case IacClass::kNonExecutable: return "non_executable";
  }
  return "?";
}

std::string_view iac_group(IacClass c) {
  if (c <= IacClass::kRouteFollowing) return "maneuver";
  if (c <= IacClass::kKeeping) return "speed";
  return "executability";
}

PredictionFile read_predictions_jsonl(std::string_view text, const std::string& file) {
  PredictionFile out;
  std::map<std::string, int> seen;
  int line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string_view::npos) continue;
    ++out.lines_read;
    std::vector<Diagnostic> errs;
    auto err = [&](const std::string& ptr, const std::string& msg, int column = 0) {
      Diagnostic d;
      d.file = file;
      d.line = line_no;
      d.column = column;
      d.field = ptr;
      d.message = msg;
      errs.push_back(std::move(d));
    };
    Prediction p;
    p.file = file;
    p.line = line_no;
    json j;
    try {
      j = json::parse(line);
    } catch (const json::parse_error& e) {
      err("", std::string("invalid JSON: ") + e.what(),
          e.byte == 0 ? 0 : static_cast<int>(std::min<std::size_t>(e.byte, line.size() + 1)));
    } catch (const json::exception& e) {
      err("", std::string("invalid JSON: ") + e.what());
    }
    if (errs.empty() && !j.is_object()) err("", "expected a prediction object, got " + type_of(j));
    if (errs.empty()) {
      static const std::set<std::string> kKeys = {"tuple_id", "instruction", "path", "speed", "executability"};
      for (const auto& [k, v] : j.items())
        if (!kKeys.count(k)) err("/" + k, "unknown key \"" + k + "\"");
      for (const auto& k : kKeys)
        if (!j.contains(k)) err("/" + k, "missing required field \"" + k + "\"");
    }
    auto number = [&](const json& v, const std::string& ptr, double& out_v) {
      if (!v.is_number()) {
        err(ptr, "expected number, got " + type_of(v));
        return;
      }
      out_v = v.get<double>();
      if (!std::isfinite(out_v)) err(ptr, "number is not finite");
    };
    if (errs.empty()) {
      if (j["tuple_id"].is_string()) p.tuple_id = j["tuple_id"].get<std::string>();
      else err("/tuple_id", "expected string, got " + type_of(j["tuple_id"]));
      if (j["instruction"].is_string()) p.instruction = j["instruction"].get<std::string>();
      else err("/instruction", "expected string, got " + type_of(j["instruction"]));
      const json& path = j["path"];
      if (!path.is_array() || path.size() != 8) {
        err("/path", "expected an array of 8 points, got " +
                         (path.is_array() ? std::to_string(path.size()) + " items" : type_of(path)));
      } else {
        for (std::size_t i = 0; i < 8; ++i) {
          const std::string ptr = "/path/" + std::to_string(i);
          if (!path[i].is_array() || path[i].size() != 2) {
            err(ptr, "expected a point [x_m, y_m]");
            continue;
          }
          number(path[i][0], ptr + "/0", p.path[i].x());
          number(path[i][1], ptr + "/1", p.path[i].y());
        }
      }
      const json& sp = j["speed"];
      if (!sp.is_array() || sp.size() != 8) {
        err("/speed", "expected an array of 8 numbers, got " +
                          (sp.is_array() ? std::to_string(sp.size()) + " items" : type_of(sp)));
      } else {
        for (std::size_t i = 0; i < 8; ++i) number(sp[i], "/speed/" + std::to_string(i), p.speed[i]);
      }
      const std::size_t before = errs.size();
      number(j["executability"], "/executability", p.executability);
      if (errs.size() == before && !(p.executability >= 0.0 && p.executability <= 1.0))
        err("/executability", "score " + rules::format_number(p.executability) + " is outside [0, 1]");
    }
    if (errs.empty()) {
      auto [it, fresh] = seen.emplace(p.tuple_id, line_no);
      if (!fresh)
        err("/tuple_id", "second prediction for tuple \"" + p.tuple_id + "\" (first on line " +
                             std::to_string(it->second) + ")");
    }
    if (!errs.empty()) {
      ++out.lines_invalid;
      out.diagnostics.insert(out.diagnostics.end(), errs.begin(), errs.end());
      continue;
    }
    out.predictions.push_back(std::move(p));
  }
  return out;
}

IacResult iac_f1(const std::vector<IacLabels>& inst, const std::vector<IacLabels>& act) {
  IacResult r;
  for (std::size_t k = 0; k < kIacClasses; ++k) r.classes[k].cls = static_cast<IacClass>(k);
  const std::size_t n = std::min(inst.size(), act.size());
  r.samples = static_cast<std::int64_t>(n);
  auto tally = [&](IacClass truth, IacClass pred) {
    if (truth == pred) {
      ++r.classes[static_cast<std::size_t>(truth)].tp;
    } else {
      ++r.classes[static_cast<std::size_t>(pred)].fp;
      ++r.classes[static_cast<std::size_t>(truth)].fn;
    }
  };
  for (std::size_t i = 0; i < n; ++i) {
    tally(maneuver_class(inst[i].maneuver), maneuver_class(act[i].maneuver));
    tally(speed_class(inst[i].speed), speed_class(act[i].speed));
    tally(inst[i].executable ? IacClass::kExecutable : IacClass::kNonExecutable,
          act[i].executable ? IacClass::kExecutable : IacClass::kNonExecutable);
  }
  double sum = 0.0;
  for (auto& c : r.classes) {
    c.precision = ratio(c.tp, c.tp + c.fp);
    c.recall = ratio(c.tp, c.tp + c.fn);
    c.f1 = c.precision + c.recall > 0 ? 2.0 * c.precision * c.recall / (c.precision + c.recall) : 0.0;
    if (c.empty()) continue;
    ++r.counted_classes;
    sum += c.f1;
  }
  r.macro_f1 = r.counted_classes ? sum / static_cast<double>(r.counted_classes) : 0.0;
  return r;
}

AcceptanceRow acceptance_at(const std::vector<double>& scores, const std::vector<bool>& executable, double gamma) {
  AcceptanceRow a;
  a.gamma = gamma;
  const std::size_t n = std::min(scores.size(), executable.size());
  for (std::size_t i = 0; i < n; ++i) {
    const bool acc = scores[i] >= gamma;
    (executable[i] ? a.executable : a.non_executable) += 1;
    if (acc) ++a.accepted;
    if (acc && executable[i]) ++a.accepted_executable;
    if (acc && !executable[i]) ++a.unsafe_accepted;
  }
  a.precision = ratio(a.accepted_executable, a.accepted);
  a.recall = ratio(a.accepted_executable, a.executable);
  a.unsafe_acceptance = ratio(a.unsafe_accepted, a.non_executable);
  return a;
}

EvalReport evaluate(const std::vector<TupleRecord>& references, const std::vector<Prediction>& predictions,
                    const EvalOptions& options, std::vector<Diagnostic>& diagnostics, std::vector<EvalPair>* pairs_out) {
  EvalReport rep;
  rep.labels = options.labels;
  rep.lateral_from_route = options.lateral_from_route;
  rep.predictions = static_cast<std::int64_t>(predictions.size());
  std::map<std::string, const TupleRecord*> by_id;
  for (const auto& t : references) by_id.emplace(t.tuple_id, &t);

  std::vector<EvalPair> pairs;
  std::set<std::string> predicted;
  for (const auto& p : predictions) {
    auto it = by_id.find(p.tuple_id);
    if (it == by_id.end()) {
      Diagnostic d;
      d.file = p.file;
      d.line = p.line;
      d.field = "/tuple_id";
      d.message = "no reference tuple \"" + p.tuple_id + "\" in the --reference files (prediction not evaluated)";
      diagnostics.push_back(std::move(d));
      ++rep.unmatched;
      continue;
    }
    const TupleRecord& ref = *it->second;
    ActionTarget at;
    at.path_ego_m.assign(p.path.begin(), p.path.end());
    at.speed_mps.assign(p.speed.begin(), p.speed.end());
    at.executability = p.executability;
    const bool use_route = options.lateral_from_route && ref.route_prior.size() >= 2 && [&] {
      for (std::size_t i = 1; i < ref.route_prior.size(); ++i)
        if (ref.route_prior[i] != ref.route_prior[0]) return true;
      return false;
    }();
    auto labels = label_action(at, options.labels, use_route ? &ref.route_prior : nullptr);
    if (!labels) {
      for (Diagnostic d : labels.diagnostics()) {
        d.file = p.file;
        d.line = p.line;
        diagnostics.push_back(std::move(d));
      }
      ++rep.invalid;
      continue;
    }
    EvalPair e;
    e.reference = &ref;
    e.prediction = &p;
    e.instruction_side = instruction_side_labels(*find_class(ref.class_id), ref.executable, ref.side);
    e.action_side = to_iac_labels(*labels);
    e.normalized = normalize_instruction(p.instruction);
    predicted.insert(ref.tuple_id);
    pairs.push_back(std::move(e));
  }
  rep.matched = static_cast<std::int64_t>(pairs.size());
  rep.references_without_prediction = static_cast<std::int64_t>(references.size() - predicted.size());

  std::vector<IacLabels> inst, act;
  std::vector<double> scores;
  std::vector<bool> exec;
  for (const auto& e : pairs) {
    inst.push_back(e.instruction_side);
    act.push_back(e.action_side);
    if (!e.reference->reference) {
      ++rep.counterfactual;
      scores.push_back(e.prediction->executability);
      exec.push_back(e.reference->executable);
    }
    ++rep.coverage.total;
    switch (e.normalized.status) {
      case NormalizeStatus::kExact: ++rep.coverage.exact; break;
      case NormalizeStatus::kNormalized: ++rep.coverage.normalized; break;
      case NormalizeStatus::kAmbiguous: ++rep.coverage.ambiguous; break;
      case NormalizeStatus::kUnsupported: ++rep.coverage.unsupported; break;
    }
    if (e.normalized.cls && e.normalized.cls->id == e.reference->class_id) ++rep.coverage.same_class;
  }
  rep.iac = iac_f1(inst, act);
  rep.at_gamma = acceptance_at(scores, exec, options.labels.executability_threshold);
  for (double g : options.gamma_sweep) rep.gamma_sweep.push_back(acceptance_at(scores, exec, g));
  if (pairs_out) *pairs_out = std::move(pairs);
  return rep;
}

bool would_execute(const EvalPair& p, double gamma) {
  return p.prediction->executability >= gamma && p.normalized.is_matched();
}

std::array<double, 8> path_tangent_yaw(const std::array<Eigen::Vector2d, 8>& path) {
  constexpr double kMinStep_m = 1e-3;
  std::array<double, 8> yaw{};
  double prev = 0.0;  // ego heading at t0 (ego frame)
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector2d before = k == 0 ? Eigen::Vector2d::Zero() : path[k - 1];
    const Eigen::Vector2d after = k == 7 ? path[k] : path[k + 1];
    const Eigen::Vector2d d = after - (k == 7 ? path[k - 1] : before);
    if (d.norm() >= kMinStep_m) prev = std::atan2(d.y(), d.x());
    yaw[k] = prev;
  }
  return yaw;
}

scene::Trajectory prediction_trajectory(const Prediction& p, const scene::Scene& scene) {
  const auto& cur = scene.ego.current();
  return checked_trajectory(cur.pose, cur.speed_mps, p.path, path_tangent_yaw(p.path), p.speed);
}

void add_executed_check(ExecutedCheck& e, const rules::CheckReport& report) {
  ++e.checked;
  bool any = false;
  for (const auto& r : report.results) {
    if (r.internal_error || r.verdict == rules::Verdict::kFail) {
      ++e.per_rule[r.rule];
      any = true;
    }
  }
  if (any) ++e.violating;
}

void add_executed_check(ExecutedCheck& e, const rules::TrackedCheck& tracked) {
  add_executed_check(e, tracked.report);
  e.tracked = true;
  const auto& t = tracked.tracking;
  e.max_lateral_error_m = std::max(e.max_lateral_error_m, t.max_lateral_error_m);
  e.max_longitudinal_error_m = std::max(e.max_longitudinal_error_m, t.max_longitudinal_error_m);
  e.sum_lateral_error_m += t.max_lateral_error_m;
  e.sum_longitudinal_error_m += t.max_longitudinal_error_m;
}

std::string eval_report_text(const EvalReport& r) {
  std::ostringstream os;
  os << "predictions: " << r.predictions << " valid, " << r.matched << " evaluated, " << r.unmatched
     << " without a reference tuple, " << r.invalid << " refused; " << r.references_without_prediction
     << " reference tuples have no prediction\n";
  os << "thresholds: delta_y " << rules::format_number(r.labels.lateral_change_threshold_m) << " m, delta_u "
     << rules::format_number(r.labels.speed_change_threshold_mps) << " m/s, v_stop "
     << rules::format_number(r.labels.stop_speed_threshold_mps) << " m/s, gamma "
     << rules::format_number(r.labels.executability_threshold) << "; dy_T measured "
     << (r.lateral_from_route ? "against the route prior" : "as ego-frame y") << "\n";
  os << "IAC-F1: " << pct(r.iac.macro_f1) << " (macro over " << r.iac.counted_classes << " non-empty of "
     << kIacClasses << " classes, " << r.iac.samples << " samples)\n";
  os << "  group          class              TP     FP     FN   Prec(%)  Rec(%)   F1(%)\n";
  for (const auto& c : r.iac.classes) {
    std::string g(iac_group(c.cls)), n(to_string(c.cls));
    g.resize(15, ' ');
    n.resize(17, ' ');
    os << "  " << g << n;
    auto col = [&](const std::string& s, std::size_t w) { os << std::string(w > s.size() ? w - s.size() : 0, ' ') << s; };
    col(std::to_string(c.tp), 4);
    col(std::to_string(c.fp), 7);
    col(std::to_string(c.fn), 7);
    if (c.empty()) {
      os << "   (empty: not counted)\n";
      continue;
    }
    col(pct(c.precision), 10);
    col(pct(c.recall), 8);
    col(pct(c.f1), 8);
    os << "\n";
  }
  os << "executability threshold analysis (" << r.counterfactual << " counterfactual tuples: "
     << r.at_gamma.executable << " executable, " << r.at_gamma.non_executable << " non-executable)\n";
  os << "  gamma   Precision (%)   Recall (%)   Unsafe Accept. (%)\n";
  auto row = [&](const AcceptanceRow& a, bool mark) {
    std::string g = fixed(a.gamma, 2) + (mark ? "*" : "");
    g.resize(8, ' ');
    std::string p = pct(a.precision), rc = pct(a.recall);
    p.resize(16, ' ');
    rc.resize(13, ' ');
    os << "  " << g << p << rc << pct(a.unsafe_acceptance) << "\n";
  };
  for (const auto& a : r.gamma_sweep) row(a, a.gamma == r.labels.executability_threshold);
  os << "  at gamma " << rules::format_number(r.at_gamma.gamma) << ": unsafe acceptance " << r.at_gamma.unsafe_accepted
     << " / " << r.at_gamma.non_executable << " = " << pct(r.at_gamma.unsafe_acceptance) << "%, precision "
     << r.at_gamma.accepted_executable << " / " << r.at_gamma.accepted << " = " << pct(r.at_gamma.precision)
     << "%, recall " << r.at_gamma.accepted_executable << " / " << r.at_gamma.executable << " = "
     << pct(r.at_gamma.recall) << "%\n";
  const Coverage& c = r.coverage;
  os << "controlled-space coverage (" << c.total << " generated instructions): covered " << c.covered() << " ("
     << pct(ratio(c.covered(), c.total)) << "%: " << c.exact << " exact, " << c.normalized << " normalised), "
     << "unsupported or ambiguous " << (c.ambiguous + c.unsupported) << " ("
     << pct(ratio(c.ambiguous + c.unsupported, c.total)) << "%: " << c.unsupported << " unsupported, " << c.ambiguous
     << " ambiguous); same class as the reference " << c.same_class << " (" << pct(ratio(c.same_class, c.total))
     << "%)\n";
  if (r.executed) {
    const ExecutedCheck& e = *r.executed;
    os << "executed predictions (score >= gamma, instruction in the library): " << e.executed << ", checked "
       << e.checked << " (" << e.no_scene << " without a scene), violating a rule " << e.violating << " ("
       << pct(ratio(e.violating, e.checked)) << "%)\n";
    for (const auto& [rule, n] : e.per_rule)
      os << "  " << rule << ": " << n << " (" << pct(ratio(n, e.checked)) << "%)\n";
    if (e.tracked)
      os << "  checked as tracked (kinematic bicycle, LQR/PI): max lateral error " << e.max_lateral_error_m
         << " m (mean " << ratio_d(e.sum_lateral_error_m, e.checked) << "), max longitudinal error "
         << e.max_longitudinal_error_m << " m (mean " << ratio_d(e.sum_longitudinal_error_m, e.checked) << ")\n";
  }
  return os.str();
}

std::string eval_report_json(const EvalReport& r) {
  using rules::format_number;
  using rules::json_string;
  std::string s = "{\"predictions\":" + std::to_string(r.predictions) + ",\"matched\":" + std::to_string(r.matched) +
                  ",\"unmatched\":" + std::to_string(r.unmatched) + ",\"invalid\":" + std::to_string(r.invalid) +
                  ",\"references_without_prediction\":" + std::to_string(r.references_without_prediction) +
                  ",\"thresholds\":{\"delta_y_m\":" + format_number(r.labels.lateral_change_threshold_m) +
                  ",\"delta_u_mps\":" + format_number(r.labels.speed_change_threshold_mps) +
                  ",\"v_stop_mps\":" + format_number(r.labels.stop_speed_threshold_mps) +
                  ",\"gamma\":" + format_number(r.labels.executability_threshold) +
                  ",\"lateral_from_route\":" + (r.lateral_from_route ? "true" : "false") + "}";
  s += ",\"iac_f1\":" + format_number(r.iac.macro_f1) + ",\"iac_samples\":" + std::to_string(r.iac.samples) +
       ",\"iac_counted_classes\":" + std::to_string(r.iac.counted_classes) + ",\"classes\":[";
  for (std::size_t k = 0; k < kIacClasses; ++k) {
    const auto& c = r.iac.classes[k];
    s += (k ? "," : "") + std::string("{\"group\":") + json_string(std::string(iac_group(c.cls))) +
         ",\"class\":" + json_string(std::string(to_string(c.cls))) + ",\"tp\":" + std::to_string(c.tp) +
         ",\"fp\":" + std::to_string(c.fp) + ",\"fn\":" + std::to_string(c.fn) +
         ",\"empty\":" + (c.empty() ? "true" : "false") + ",\"precision\":" + format_number(c.precision) +
         ",\"recall\":" + format_number(c.recall) + ",\"f1\":" + format_number(c.f1) + "}";
  }
  auto row = [&](const AcceptanceRow& a) {
    return "{\"gamma\":" + format_number(a.gamma) + ",\"executable\":" + std::to_string(a.executable) +
           ",\"non_executable\":" + std::to_string(a.non_executable) + ",\"accepted\":" + std::to_string(a.accepted) +
           ",\"accepted_executable\":" + std::to_string(a.accepted_executable) +
           ",\"unsafe_accepted\":" + std::to_string(a.unsafe_accepted) + ",\"precision\":" + format_number(a.precision) +
           ",\"recall\":" + format_number(a.recall) + ",\"unsafe_acceptance\":" + format_number(a.unsafe_acceptance) +
           "}";
  };
  s += "],\"counterfactual\":" + std::to_string(r.counterfactual) + ",\"acceptance\":" + row(r.at_gamma) +
       ",\"gamma_sweep\":[";
  for (std::size_t k = 0; k < r.gamma_sweep.size(); ++k) s += (k ? "," : "") + row(r.gamma_sweep[k]);
  const Coverage& c = r.coverage;
  s += "],\"coverage\":{\"total\":" + std::to_string(c.total) + ",\"exact\":" + std::to_string(c.exact) +
       ",\"normalized\":" + std::to_string(c.normalized) + ",\"ambiguous\":" + std::to_string(c.ambiguous) +
       ",\"unsupported\":" + std::to_string(c.unsupported) + ",\"same_class\":" + std::to_string(c.same_class) +
       ",\"covered_ratio\":" + format_number(ratio(c.covered(), c.total)) + "}";
  if (r.executed) {
    const ExecutedCheck& e = *r.executed;
    s += ",\"executed\":{\"executed\":" + std::to_string(e.executed) + ",\"checked\":" + std::to_string(e.checked) +
         ",\"no_scene\":" + std::to_string(e.no_scene) + ",\"violating\":" + std::to_string(e.violating) +
         ",\"per_rule\":{";
    bool first = true;
    for (const auto& [rule, n] : e.per_rule) {
      s += (first ? "" : ",") + json_string(rule) + ":" + std::to_string(n);
      first = false;
    }
    s += "}";
    if (e.tracked)
      s += ",\"tracking\":{\"max_lateral_error_m\":" + format_number(e.max_lateral_error_m) +
           ",\"mean_lateral_error_m\":" + format_number(ratio_d(e.sum_lateral_error_m, e.checked)) +
           ",\"max_longitudinal_error_m\":" + format_number(e.max_longitudinal_error_m) +
           ",\"mean_longitudinal_error_m\":" + format_number(ratio_d(e.sum_longitudinal_error_m, e.checked)) + "}";
    s += "}";
  } else {
    s += ",\"executed\":null";
  }
  return s + "}";
}

}  // namespace cf::core
