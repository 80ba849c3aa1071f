// SPDX-License-Identifier: MIT
#include "perimeter/analysis/capacity.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "perimeter/core/error.hpp"
#include "perimeter/sim/simulation.hpp"

namespace perimeter::analysis {

namespace {

std::vector<Vec3> lifted_loop(const curve::Curve& c, const LevelComponent& comp) {
  std::vector<Vec3> out;
  out.reserve(comp.points.size());
  for (const auto& p : comp.points) out.emplace_back(p.x(), p.y(), c.phi().eval_grad(p.x(), p.y()).value / c.sigma());
  return out;
}

}  // namespace

int chord_packing(const std::vector<Vec3>& loop, double d, int offsets) {
  const std::size_t n = loop.size();
  if (n < 3) return 0;
  int best = 0;
  for (int o = 0; o < offsets; ++o) {
    const std::size_t start = static_cast<std::size_t>(o) * n / static_cast<std::size_t>(offsets);
    std::vector<Vec3> placed{loop[start]};
    for (std::size_t k = 1; k < n; ++k) {
      const Vec3& p = loop[(start + k) % n];
      bool far = true;
      for (const auto& q : placed) far = far && (p - q).norm() >= d;
      if (far) placed.push_back(p);
    }
    best = std::max(best, static_cast<int>(placed.size()));
  }
  return best;
}

std::vector<Vec3> random_starts(const io::Scenario& sc, const Region& r, int n, std::uint64_t seed) {
  const curve::Curve& c = sc.curve;
  const double d1 = 2.0 * sc.team.augmented_radius + sc.team.epsilon;
  const Grid& G = r.grid;
  std::vector<std::size_t> nodes;
  for (std::size_t k = 0; k < r.footprint.size(); ++k)
    if (r.footprint[k]) nodes.push_back(k);
  if (nodes.empty()) return {};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int attempt = 0; attempt < 200; ++attempt) {
    std::vector<Vec3> pts;
    for (int tries = 0; tries < 20000 && static_cast<int>(pts.size()) < n; ++tries) {
      const std::size_t k = nodes[static_cast<std::size_t>(U(rng) * static_cast<double>(nodes.size())) % nodes.size()];
      const int i = static_cast<int>(k % (G.nx + 1)), j = static_cast<int>(k / (G.nx + 1));
      const Vec2 xy = G.node(i, j) + G.h * Vec2(U(rng) - 0.5, U(rng) - 0.5);
      const double a2 = r.D1 + (0.02 + 0.96 * U(rng)) * (r.D2 - r.D1);
      const Vec3 q(xy.x(), xy.y(), (a2 + c.phi().eval_grad(xy.x(), xy.y()).value) / c.sigma());
      if (!r.in_B(c, q)) continue;
      bool far = true;
      for (const auto& p : pts) far = far && (p - q).norm() > d1 * 1.02;
      if (far) pts.push_back(q);
    }
    if (static_cast<int>(pts.size()) == n) return pts;
  }
  return {};
}

CapacityReport estimate_capacity(const io::Scenario& sc, const CapacityOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  CapacityReport rep;
  rep.scenario = sc.source;
  rep.d1 = 2.0 * sc.team.augmented_radius + sc.team.epsilon;
  const Region R = find_region(sc);
  if (R.gamma.components.empty()) throw InputError(sc.source + ": curve: alpha1 = 0 has no point near the robots: no curve to fill");
  const LevelComponent& main = R.gamma.components[0];
  const std::vector<Vec3> loop = lifted_loop(sc.curve, main);
  rep.length = lifted_length(sc.curve, main);
  rep.arc_bound = static_cast<int>(std::floor(rep.length / rep.d1));
  rep.chord_bound = chord_packing(loop, rep.d1);
  const int lo = opt.n_min > 0 ? opt.n_min : std::max(1, rep.chord_bound - 1);
  const int hi = opt.n_max > 0 ? opt.n_max : rep.arc_bound + 1;
  sim::SimulationConfig cfg = sc.simulation;
  // From random starts in B the team needs longer than a scenario's own
  // start: at least 150 s unless told otherwise.
  cfg.duration = opt.duration > 0 ? opt.duration : std::max(cfg.duration, 150.0);
  rep.duration = cfg.duration;
  const control::RobotParams params = sc.robots.empty() ? sc.defaults : sc.robots[0].params;
  for (int n = lo; n <= hi; ++n) {
    CapacityRow row;
    row.n = n;
    for (int k = 0; k < opt.runs; ++k) {
      ++row.runs;
      const std::uint64_t seed = opt.seed * 1000003ULL + static_cast<std::uint64_t>(n) * 7919ULL + static_cast<std::uint64_t>(k);
      const std::vector<Vec3> starts = random_starts(sc, R, n, seed);
      if (starts.empty()) { ++row.no_start; continue; }
      std::vector<sim::RobotSpec> robots;
      for (int i = 0; i < n; ++i) robots.push_back({i, starts[static_cast<std::size_t>(i)], params});
      sim::KinematicSwarm swarm(control::Controller(sc.curve, sc.team), robots);
      const metrics::RunSummary s = sim::run_kinematic(swarm, cfg);
      if (s.collisions > 0) ++row.collisions;
      if (s.deadlock) ++row.deadlock;
      else if (s.converged) ++row.converged;
      else ++row.slow;
    }
    rep.rows.push_back(row);
  }
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

std::string capacity_text(const CapacityReport& r) {
  std::ostringstream o;
  char b[512];
  o << "perimeter capacity: " << r.scenario << "\n\n";
  std::snprintf(b, sizeof b,
                "Gamma: length L = %.4g m (traced, lifted to 3D with z = Phi/sigma)\n"
                "geometric bound: floor(L / (2r~ + eps)) = floor(%.4g / %.4g) = %d robots (arc bound)\n"
                "  robots on Gamma at pairwise distance >= 2r~ + eps need at least that chord, hence at least that\n"
                "  much arc, between neighbours; chords are shorter than arcs on a curved Gamma, so a greedy\n"
                "  placement at chord distance %.4g fits %d (chord packing).\n\n",
                r.length, r.length, r.d1, r.arc_bound, r.d1, r.chord_bound);
  o << b;
  std::snprintf(b, sizeof b, "simulated: kinematic swarm, random starts in B, %.4g s per run\n", r.duration);
  o << b;
  o << "     N  runs  converged+circulating  slow circulation  deadlock  collisions\n";
  for (const auto& row : r.rows) {
    std::snprintf(b, sizeof b, "  %4d  %4d  %21d  %16d  %8d  %10d%s\n", row.n, row.runs, row.converged, row.slow,
                  row.deadlock, row.collisions, row.no_start ? "  (some starts could not be placed in B)" : "");
    o << b;
  }
  int always = 0, first_dead = 0;
  for (const auto& row : r.rows) {
    const int placed = row.runs - row.no_start;
    if (placed > 0 && row.converged == placed && (always == row.n - 1 || always == 0)) always = row.n;
    if (placed > 0 && row.deadlock == placed && first_dead == 0) first_dead = row.n;
  }
  o << "\n";
  if (always > 0) o << "answer: up to " << always << " robots converged and circulated in every run";
  else o << "answer: no team size converged in every run";
  if (first_dead > 0) o << "; " << first_dead << " deadlocked in every run";
  o << "; sizes between are borderline\n";
  std::snprintf(b, sizeof b, "(%.3g s)\n", r.seconds);
  o << b;
  return o.str();
}

std::string capacity_json(const CapacityReport& r) {
  nlohmann::json j;
  j["scenario"] = r.scenario;
  j["length"] = r.length;
  j["d1"] = r.d1;
  j["arc_bound"] = r.arc_bound;
  j["chord_bound"] = r.chord_bound;
  j["duration"] = r.duration;
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& row : r.rows)
    rows.push_back({{"n", row.n}, {"runs", row.runs}, {"converged", row.converged}, {"slow", row.slow},
                    {"deadlock", row.deadlock}, {"collisions", row.collisions}, {"no_start", row.no_start}});
  j["rows"] = rows;
  j["seconds"] = r.seconds;
  return j.dump(2) + "\n";
}

}  // namespace perimeter::analysis
