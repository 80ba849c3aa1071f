// SPDX-License-Identifier: MIT
// The report of `perimeter check`: statuses and verdicts, the exit codes, and
// the report as text and as JSON (docs/check.md).
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "perimeter/analysis/check.hpp"
#include "perimeter/io/json_text.hpp"
#include "perimeter/analysis/check_internal.hpp"

namespace perimeter::analysis {

using namespace check_detail;

const char* to_string(Status s) {
  switch (s) {
    case Status::pass: return "pass";
    case Status::warn: return "warn";
    case Status::fail: return "FAIL";
  }
  return "?";
}

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::holds: return "holds";
    case Verdict::caveats: return "holds_with_caveats";
    case Verdict::fails: return "fails";
  }
  return "?";
}

int exit_code(Verdict v, bool strict) noexcept {
  switch (v) {
    case Verdict::holds: return 0;
    case Verdict::caveats: return strict ? 1 : 3;
    case Verdict::fails: return 1;
  }
  return 1;
}

Verdict CheckReport::verdict() const noexcept {
  if (!ok()) return Verdict::fails;
  return warnings() > 0 ? Verdict::caveats : Verdict::holds;
}

bool CheckReport::ok() const noexcept {
  return std::none_of(findings.begin(), findings.end(), [](const Finding& f) { return f.status == Status::fail; });
}
int CheckReport::warnings() const noexcept {
  return static_cast<int>(std::count_if(findings.begin(), findings.end(), [](const Finding& f) { return f.status == Status::warn; }));
}

std::string report_text(const CheckReport& r) {
  std::ostringstream o;
  o << "perimeter check: " << r.scenario << " (" << r.robots << " robots)\n";
  std::string group;
  const char* titles[][2] = {{"curve", "Curve form (Sec. 2)"},       {"assumption1", "Assumption 1"},
                             {"assumption2", "Assumption 2"},        {"assumption3", "Assumption 3"},
                             {"theorem1", "Theorem 1 (the scenario simulated)"},
                             {"parameters", "Parameters"},           {"capacity", "Capacity"}};
  for (const auto& t : titles) {
    bool any = false;
    for (const auto& f : r.findings) {
      if (f.group != t[0]) continue;
      if (!any) o << "\n" << t[1] << "\n";
      any = true;
      o << "  [" << to_string(f.status) << "] " << f.name << ": " << f.message << "\n";
    }
  }
  std::size_t fails = 0;
  for (const auto& f : r.findings) fails += f.status == Status::fail;
  o << "\n";
  switch (r.verdict()) {
    case Verdict::holds: o << "result: every guarantee holds (verdict: holds, exit 0)\n"; break;
    case Verdict::caveats:
      o << "result: every guarantee holds, with " << r.warnings() << " caveat(s) marked [warn] (verdict: holds_with_caveats, exit 3)\n";
      break;
    case Verdict::fails: o << "result: " << fails << " check(s) FAIL (verdict: fails, exit 1)\n"; break;
  }
  o << "(" << fmt(r.seconds, 3) << " s)\n";
  return o.str();
}

std::string report_json(const CheckReport& r) {
  using nlohmann::json;
  auto v3 = [](const Vec3& p) { return json::array({p.x(), p.y(), p.z()}); };
  json j;
  j["scenario"] = r.scenario;
  j["robots"] = r.robots;
  j["ok"] = r.ok();
  j["warnings"] = r.warnings();
  json fs = json::array();
  for (const auto& f : r.findings) {
    json w = json::array();
    for (const auto& p : f.where) w.push_back(v3(p));
    fs.push_back({{"group", f.group}, {"name", f.name}, {"status", f.status == Status::pass ? "pass" : f.status == Status::warn ? "warn" : "fail"},
                  {"message", f.message}, {"where", w}});
  }
  j["findings"] = fs;
  // One entry per check, stable ids (docs/check.md).
  json checks = json::array();
  for (const auto& f : r.findings) {
    json w = json::array();
    for (const auto& p : f.where) w.push_back(v3(p));
    json e = {{"id", f.id()}, {"group", f.group}, {"name", f.name},
              {"status", f.status == Status::pass ? "pass" : f.status == Status::warn ? "caveat" : "fail"},
              {"message", f.message}, {"where", w}};
    if (f.counter_example) {
      const CounterExample& c = *f.counter_example;
      json ps = json::array();
      for (const auto& p : c.positions) ps.push_back(v3(p));
      json ce = {{"ids", c.ids}, {"positions", ps}};
      auto num = [](const std::optional<double>& v) { return v && std::isfinite(*v) ? json(*v) : json(nullptr); };
      ce["time"] = num(c.time);
      ce["distance"] = num(c.distance);
      ce["limit"] = num(c.limit);
      e["counter_example"] = ce;
    } else {
      e["counter_example"] = nullptr;
    }
    checks.push_back(e);
  }
  j["checks"] = checks;
  j["verdict"] = to_string(r.verdict());
  j["exit_code"] = exit_code(r.verdict());
  const Region& R = r.region;
  j["region"] = {{"box", {R.box.x0, R.box.y0, R.box.x1, R.box.y1}}, {"C1", R.C1}, {"C2", R.C2}, {"D1", R.D1}, {"D2", R.D2},
                 {"bounded", R.footprint_bounded}, {"footprint_area", R.footprint_area}};
  json comps = json::array();
  for (const auto& c : R.gamma.components) comps.push_back({{"closed", c.closed}, {"open", c.touches_box}, {"xy_length", c.length}, {"points", c.points.size()}});
  j["gamma"] = {{"components", comps}, {"length", r.gamma_length}, {"min_grad_alpha1", R.gamma.min_grad}};
  json cps = json::array();
  for (const auto& c : r.critical_points)
    cps.push_back({{"x", c.p.x()}, {"y", c.p.y()}, {"alpha1", c.alpha1}, {"eigenvalues", {c.eig_min, c.eig_max}}, {"kind", c.kind}, {"effect", c.effect}, {"in_B", c.in_B},
                   {"points", c.points}, {"extent", {c.lo.x(), c.lo.y(), c.hi.x(), c.hi.y()}}});
  j["critical_points"] = cps;
  json worst = json::array();
  for (const auto& w : r.assumption3.worst) worst.push_back({{"q1", v3(w.q1)}, {"q2", v3(w.q2)}, {"at", v3(w.at)}, {"reason", w.reason}});
  j["assumption3"] = {{"pairs", r.assumption3.pairs}, {"holds", r.assumption3.holds}, {"handovers", r.assumption3.handovers}, {"fraction", r.assumption3.fraction()}, {"worst", worst}};
  j["assumption3"]["ties"] = r.assumption3.ties;
  j["capacity_bound"] = r.capacity_bound;
  j["capacity"] = {{"arc_bound", r.capacity.arc_bound}, {"chord_bound", r.capacity.chord_bound}, {"bound", r.capacity.bound},
                   {"team", r.robots}};
  j["self_distance"] = r.self_distance.found
                           ? json{{"distance", r.self_distance.distance}, {"a", v3(r.self_distance.a)}, {"b", v3(r.self_distance.b)}, {"arc", r.self_distance.arc}}
                           : json(nullptr);
  j["circulation_speed"] = {{"min", r.speed.min}, {"median", r.speed.median}, {"v_max", r.speed.v_max}, {"where_min", v3(r.speed.where_min)}};
  j["pair_simulation"] = {{"pairs", r.pair_simulation.pairs}, {"groups", r.pair_simulation.groups}, {"runs", r.pair_simulation.runs}, {"collisions", r.pair_simulation.collisions},
                          {"stuck", r.pair_simulation.stuck}, {"duration", r.pair_simulation.duration}};
  j["rollouts"] = {{"skipped", r.rollouts.skipped}, {"reason", r.rollouts.skipped_reason}, {"runs", r.rollouts.runs},
                   {"collided", r.rollouts.collided}, {"deadlocked", r.rollouts.deadlocked}, {"not_converged", r.rollouts.not_converged},
                   {"errors", r.rollouts.errors}, {"seconds", r.rollouts.seconds}};
  j["seconds"] = r.seconds;
  return io::json_text(j);
}

}  // namespace perimeter::analysis
