// SPDX-License-Identifier: MIT
// A campaign's outputs: table.csv, summary.json and the printed summary
// (Wilson intervals), the reproducers' files.
#include "perimeter/campaign/campaign.hpp"
#include "perimeter/io/json_text.hpp"
#include "perimeter/campaign/campaign_internal.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <numbers>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "perimeter/analysis/check.hpp"
#include "perimeter/core/error.hpp"
#include "perimeter/core/random.hpp"
#include "perimeter/io/yaml_reader.hpp"
#include "perimeter/sim/simulation.hpp"

namespace perimeter::campaign {

using namespace detail;  // numbers, Rng, families

// ---------------------------------------------------------------- outputs

Interval wilson(std::size_t k, std::size_t n) {
  Interval iv;
  if (n == 0) return iv;
  const double z = 1.96, nn = static_cast<double>(n), p = static_cast<double>(k) / nn;
  const double den = 1.0 + z * z / nn;
  const double centre = (p + z * z / (2.0 * nn)) / den;
  const double half = z * std::sqrt(p * (1.0 - p) / nn + z * z / (4.0 * nn * nn)) / den;
  iv.p = p;
  iv.lo = std::max(0.0, centre - half);
  iv.hi = std::min(1.0, centre + half);
  return iv;
}

bool Row::accepted_without_simulation() const {
  if (accepted()) return true;
  if (verdict != "fails" || fails.empty()) return false;
  std::size_t b = 0;
  while (b <= fails.size()) {
    const std::size_t e = std::min(fails.find(';', b), fails.size());
    const std::string id = fails.substr(b, e - b);
    if (id != "theorem1.team" && id != "assumption3.pair_dynamics") return false;
    b = e + 1;
  }
  return true;
}

std::string table_csv(const Result& r) {
  std::ostringstream o;
  o << "index,seed,family,params,start,symmetric,saturation,v_max,dt,duration,radius,augmented_radius,epsilon,"
       "sensing_radius,size_fraction,robots,capacity_probe,capacity_bound,convergence_bound,verdict,first_fail,"
       "first_caveat,fails,collisions,min_clearance,min_distance,converged,deadlock,convergence_time,final_W,failure,reproducer,"
       "reproducer_robots,error\n";
  for (const Row& w : r.rows) {
    const bool ran = w.verdict != "error" || w.robots > 0;
    o << w.gen.index << "," << w.gen.seed << "," << w.gen.family << "," << w.gen.params << "," << w.gen.start << ","
      << (w.gen.symmetric ? 1 : 0) << "," << w.gen.saturation << "," << num(w.gen.v_max) << "," << num(w.gen.dt) << ","
      << num(w.gen.duration) << "," << num(w.gen.radius) << "," << num(w.gen.augmented_radius) << "," << num(w.gen.epsilon)
      << "," << num(w.gen.sensing_radius) << "," << num(w.gen.size_fraction) << "," << w.robots << "," << w.gen.capacity_probe << ","
      << w.capacity_bound << "," << w.convergence_bound << "," << w.verdict << "," << w.first_fail << ","
      << w.first_caveat << "," << w.fails << ",";
    if (ran && w.error.empty()) {
      o << w.collisions << "," << fixed(w.min_clearance, 9) << "," << fixed(w.min_distance, 9) << ","
        << (w.converged ? 1 : 0) << "," << (w.deadlock ? 1 : 0) << ","
        << (w.convergence_time >= 0 ? fixed(w.convergence_time, 9) : "") << "," << fixed(w.final_W, 9) << ",";
    } else {
      o << ",,,,,,,";
    }
    o << w.failure << "," << w.reproducer << "," << (w.reproducer.empty() ? "" : std::to_string(w.reproducer_robots)) << ","
      << w.error << "\n";
  }
  return o.str();
}

namespace {

struct Tally {
  std::size_t scenarios = 0, errors = 0, holds = 0, caveats = 0, fails = 0;
  std::size_t accepted_run = 0, accepted_collide = 0;
  std::size_t under_bound = 0, under_bound_converged = 0;  // accepted, N < capacity bound
  std::size_t rejected_run = 0, rejected_collide = 0, rejected_deadlock = 0, rejected_fail = 0, rejected_noconv = 0;
  std::size_t all_under = 0, all_under_converged = 0;      // any verdict, N < bound, no collision counted
  // Accepted by the assumptions alone (check's own simulations left out):
  // how often the analytic part of check alone would have let a failure through.
  std::size_t analytic_run = 0, analytic_collide = 0, analytic_noconv = 0;
  std::size_t reproducers = 0;
  std::map<std::string, std::size_t> reasons;

  void add(const Row& w) {
    ++scenarios;
    if (w.verdict == "error" || !w.error.empty()) { ++errors; return; }
    if (w.verdict == "holds") ++holds;
    if (w.verdict == "caveats") ++caveats;
    if (w.verdict == "fails") { ++fails; ++reasons[w.first_fail]; }
    const int bound = w.convergence_bound > 0 ? w.convergence_bound : w.capacity_bound;
    const bool under = static_cast<int>(w.robots) < bound;
    if (w.accepted_without_simulation()) {
      ++analytic_run;
      if (w.collisions > 0) ++analytic_collide;
      if (w.collisions > 0 || !w.converged) ++analytic_noconv;
    }
    if (under) { ++all_under; if (w.converged) ++all_under_converged; }
    if (w.accepted()) {
      ++accepted_run;
      if (w.collisions > 0) ++accepted_collide;
      if (under) { ++under_bound; if (w.converged) ++under_bound_converged; }
      if (!w.reproducer.empty()) ++reproducers;
    } else {
      ++rejected_run;
      if (w.collisions > 0) ++rejected_collide;
      if (w.deadlock) ++rejected_deadlock;
      if (w.collisions > 0 || w.deadlock) ++rejected_fail;
      if (w.collisions > 0 || !w.converged) ++rejected_noconv;
    }
  }
};

nlohmann::ordered_json rate_json(std::size_t k, std::size_t n) {
  const Interval iv = wilson(k, n);
  nlohmann::ordered_json j;
  j["k"] = k;
  j["n"] = n;
  j["rate"] = n ? iv.p : 0.0;
  j["ci95"] = {iv.lo, iv.hi};
  return j;
}

std::string rate_text(std::size_t k, std::size_t n) {
  if (n == 0) return "-/0 (no scenario)";
  const Interval iv = wilson(k, n);
  char b[128];
  std::snprintf(b, sizeof b, "%zu/%zu = %.2f%% [95%% CI %.2f%%, %.2f%%]", k, n, 100 * iv.p, 100 * iv.lo, 100 * iv.hi);
  return b;
}

template <class Key>
std::map<std::string, Tally> by(const Result& r, Key key) {
  std::map<std::string, Tally> m;
  for (const Row& w : r.rows) m[key(w)].add(w);
  return m;
}

std::string sat_of(const Row& w) { return w.gen.saturation.empty() ? "?" : w.gen.saturation; }

nlohmann::ordered_json tally_json(const Tally& t) {
  nlohmann::ordered_json j;
  j["scenarios"] = t.scenarios;
  j["errors"] = t.errors;
  j["verdicts"] = {{"holds", t.holds}, {"caveats", t.caveats}, {"fails", t.fails}};
  j["collisions_among_accepted"] = rate_json(t.accepted_collide, t.accepted_run);
  j["convergence_among_accepted_under_bound"] = rate_json(t.under_bound_converged, t.under_bound);
  j["rejected_that_collide_or_deadlock"] = rate_json(t.rejected_fail, t.rejected_run);
  return j;
}

}  // namespace

std::string summary_json(const Result& r) {
  Tally t;
  for (const Row& w : r.rows) t.add(w);
  nlohmann::ordered_json j;
  j["campaign"] = r.spec.name;
  j["source"] = r.spec.source;
  j["seed"] = r.spec.seed;
  j["scenarios"] = t.scenarios;
  j["complete"] = r.planned == 0 || r.rows.size() >= r.planned;  // false: a checkpoint of a campaign still running
  j["errors"] = t.errors;
  j["verdicts"] = {{"holds", t.holds}, {"caveats", t.caveats}, {"fails", t.fails}};
  j["accepted"] = t.accepted_run;
  j["collisions_among_accepted"] = rate_json(t.accepted_collide, t.accepted_run);
  j["convergence_among_accepted_under_bound"] = rate_json(t.under_bound_converged, t.under_bound);
  j["convergence_under_bound_any_verdict"] = rate_json(t.all_under_converged, t.all_under);
  j["rejected_that_collide_or_deadlock"] = rate_json(t.rejected_fail, t.rejected_run);
  j["rejected_that_collide"] = rate_json(t.rejected_collide, t.rejected_run);
  j["rejected_that_deadlock"] = rate_json(t.rejected_deadlock, t.rejected_run);
  j["rejected_that_collide_or_do_not_converge"] = rate_json(t.rejected_noconv, t.rejected_run);
  j["accepted_without_simulation"] = t.analytic_run;
  j["collisions_among_accepted_without_simulation"] = rate_json(t.analytic_collide, t.analytic_run);
  j["failures_among_accepted_without_simulation"] = rate_json(t.analytic_noconv, t.analytic_run);
  nlohmann::ordered_json reasons = nlohmann::ordered_json::object();
  for (const auto& [k, v] : t.reasons) reasons[k] = v;
  j["rejection_reasons"] = reasons;
  j["reproducers"] = t.reproducers;
  for (const auto& [name, key] : std::vector<std::pair<std::string, std::function<std::string(const Row&)>>>{
           {"by_family", [](const Row& w) { return w.gen.family; }},
           {"by_start", [](const Row& w) { return w.gen.start; }},
           {"by_saturation", [](const Row& w) { return sat_of(w); }}}) {
    nlohmann::ordered_json m = nlohmann::ordered_json::object();
    for (const auto& [k, v] : by(r, key)) m[k] = tally_json(v);
    j[name] = m;
  }
  return io::json_text(j);
}

std::string summary_text(const Result& r) {
  Tally t;
  for (const Row& w : r.rows) t.add(w);
  std::ostringstream o;
  o << "perimeter campaign: " << r.spec.name << " (" << r.spec.source << "), seed " << r.spec.seed << ", " << t.scenarios
    << " scenarios";
  if (r.planned > r.rows.size()) o << " (checkpoint: the first " << r.rows.size() << " of " << r.planned << ")";
  o << "\n";
  o << "  check verdicts   holds " << t.holds << ", holds with caveats " << t.caveats << ", fails " << t.fails;
  if (t.errors) o << ", errors " << t.errors;
  o << "\n";
  o << "  collisions among accepted                  " << rate_text(t.accepted_collide, t.accepted_run) << "\n";
  o << "  convergence among accepted, N < bound      " << rate_text(t.under_bound_converged, t.under_bound) << "\n";
  o << "  rejected that collide or deadlock when run " << rate_text(t.rejected_fail, t.rejected_run) << "\n";
  o << "    (collide " << rate_text(t.rejected_collide, t.rejected_run) << "; deadlock "
    << rate_text(t.rejected_deadlock, t.rejected_run) << ")\n";
  o << "  rejected that collide or do not converge   " << rate_text(t.rejected_noconv, t.rejected_run) << "\n";
  o << "  accepted by the assumptions alone (without check's simulations): " << t.analytic_run << "\n";
  o << "    of them collide                          " << rate_text(t.analytic_collide, t.analytic_run) << "\n";
  o << "    of them collide or do not converge       " << rate_text(t.analytic_noconv, t.analytic_run) << "\n";
  if (!t.reasons.empty()) {
    o << "  rejections by first failing check:";
    for (const auto& [k, v] : t.reasons) o << " " << k << " " << v << ";";
    o << "\n";
  }
  o << "  reproducers written: " << t.reproducers << "\n";
  char b[256];
  for (const auto& [title, key] : std::vector<std::pair<std::string, std::function<std::string(const Row&)>>>{
           {"family", [](const Row& w) { return w.gen.family; }},
           {"start", [](const Row& w) { return w.gen.start; }},
           {"saturation", [](const Row& w) { return sat_of(w); }}}) {
    std::snprintf(b, sizeof b, "  %-13s %6s %8s %9s %20s %22s %20s\n", ("by " + title).c_str(), "runs", "accepted",
                  "collided", "accepted collisions", "converged (acc, N<bd)", "rejected coll/dead");
    o << b;
    for (const auto& [k, v] : by(r, key)) {
      std::size_t collided = 0;
      for (const Row& w : r.rows)
        if (key(w) == k && w.collisions > 0) ++collided;
      auto pct = [](std::size_t a, std::size_t n) { return n ? fixed(100.0 * static_cast<double>(a) / static_cast<double>(n), 3) + "%" : std::string("-"); };
      std::snprintf(b, sizeof b, "  %-13s %6zu %8zu %9zu %20s %22s %20s\n", k.c_str(), v.scenarios, v.accepted_run, collided,
                    (std::to_string(v.accepted_collide) + "/" + std::to_string(v.accepted_run)).c_str(),
                    (std::to_string(v.under_bound_converged) + "/" + std::to_string(v.under_bound) + " " + pct(v.under_bound_converged, v.under_bound)).c_str(),
                    (std::to_string(v.rejected_fail) + "/" + std::to_string(v.rejected_run)).c_str());
      o << b;
    }
  }
  return o.str();
}

void write_outputs(const Result& r, const std::filesystem::path& dir, bool scenario_files) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir / "reproducers", ec);
  if (ec) throw InputError(dir.string() + ": cannot create the output folder: " + ec.message());
  // Stale reproducers of an earlier campaign in the same folder would be misread.
  for (const auto& e : fs::directory_iterator(dir / "reproducers"))
    if (e.path().extension() == ".yaml") fs::remove(e.path(), ec);
  auto write = [&](const fs::path& p, const std::string& text) {
    const fs::path tmp = p.string() + ".tmp";
    {
      std::ofstream f(tmp, std::ios::binary);
      if (!f) throw InputError(p.string() + ": cannot write");
      f << text;
      if (!f) throw InputError(p.string() + ": write failed");
    }
    fs::rename(tmp, p);
  };
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    const Row& w = r.rows[i];
    if (w.reproducer.empty()) continue;
    const Reproducer& rp = r.reproducers[i];
    std::ostringstream y;
    y << "# perimeter campaign " << r.spec.name << ", scenario " << w.gen.index << " (seed " << w.gen.seed << ", family "
      << w.gen.family << ": " << w.gen.params << "; start " << w.gen.start << ")\n";
    y << "# check: " << w.verdict << (w.first_caveat.empty() ? "" : " (first caveat: " + w.first_caveat + ")")
      << "; the run: " << w.failure << " (collisions " << w.collisions << ", min clearance " << fixed(w.min_clearance, 6)
      << " m, converged " << (w.converged ? "yes" : "no") << ", deadlock " << (w.deadlock ? "yes" : "no") << ")\n";
    y << "# reduced from " << w.robots << " to " << w.reproducer_robots << " robots that still give the " << w.failure << "\n";
    io::write_yaml(y, rp.scenario);
    write(dir / w.reproducer, y.str());
  }
  if (scenario_files) {
    fs::create_directories(dir / "scenarios", ec);
    if (ec) throw InputError((dir / "scenarios").string() + ": cannot create: " + ec.message());
    for (const Row& w : r.rows)
      if (!w.gen.yaml.empty()) write(dir / "scenarios" / (fmt_index(w.gen.index) + ".yaml"), w.gen.yaml);
  }
  write(dir / "campaign.csv", table_csv(r));
  {
    std::ostringstream o;
    o << "index,check_seconds,sim_seconds,reduce_seconds\n";
    for (const Row& w : r.rows)
      o << w.gen.index << "," << fixed(w.check_seconds, 6) << "," << fixed(w.sim_seconds, 6) << "," << fixed(w.reduce_seconds, 6) << "\n";
    write(dir / "timing.csv", o.str());
    double c = 0, s = 0, d = 0;
    for (const Row& w : r.rows) { c += w.check_seconds; s += w.sim_seconds; d += w.reduce_seconds; }
    nlohmann::ordered_json j;
    j["threads"] = r.threads;
    j["scenarios"] = r.rows.size();
    j["wall_seconds"] = r.wall_seconds;
    j["scenarios_per_second"] = r.wall_seconds > 0 ? static_cast<double>(r.rows.size()) / r.wall_seconds : 0.0;
    j["check_seconds"] = c;
    j["sim_seconds"] = s;
    j["reduce_seconds"] = d;
    write(dir / "timing.json", io::json_text(j));
  }
  write(dir / "summary.txt", summary_text(r));
  write(dir / "summary.json", summary_json(r));  // last: its presence means the folder is complete
}

}  // namespace perimeter::campaign
