// SPDX-License-Identifier: MIT
#include "perimeter/analysis/capacity.hpp"
#include "perimeter/io/json_text.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unordered_map>

#include "perimeter/core/error.hpp"
#include "perimeter/core/random.hpp"
#include "perimeter/sim/swarm_engine.hpp"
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

int chord_packing(const std::vector<Vec3>& coarse, double d, int offsets) {
  if (coarse.size() < 3 || !(d > 0.0) || !std::isfinite(d)) return 0;
  for (const auto& p : coarse)
    if (!p.allFinite()) return 0;
  // Segments no longer than d (linear subdivision: the same polyline), so a
  // segment's look-up touches a few cells of the hash grid.
  std::vector<Vec3> loop;
  {
    double total = 0.0;
    for (std::size_t k = 0; k < coarse.size(); ++k) total += (coarse[(k + 1) % coarse.size()] - coarse[k]).norm();
    if (!std::isfinite(total) || total / d > 5e7) return 0;  // beyond any team size the loader accepts
    loop.reserve(coarse.size() + static_cast<std::size_t>(total / d) + 1);
    for (std::size_t k = 0; k < coarse.size(); ++k) {
      const Vec3& a = coarse[k];
      const Vec3& b = coarse[(k + 1) % coarse.size()];
      const int parts = std::max(1, static_cast<int>(std::ceil((b - a).norm() / d)));
      for (int q = 0; q < parts; ++q) loop.push_back(a + (static_cast<double>(q) / parts) * (b - a));
    }
  }
  const std::size_t n = loop.size();
  // Arc length at each vertex.
  std::vector<double> s(n + 1, 0.0);
  for (std::size_t k = 0; k < n; ++k) s[k + 1] = s[k] + (loop[(k + 1) % n] - loop[k]).norm();
  const double L = s[n];
  if (!(L > 0.0) || !std::isfinite(L)) return 0;
  // Placed robots in a hash grid of cell d: a point is compared only with
  // the robots of the 27 cells around it (every robot within d).
  struct Key {
    long x, y, z;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const noexcept {
      return static_cast<std::size_t>(k.x * 73856093L ^ k.y * 19349663L ^ k.z * 83492791L);
    }
  };
  auto key = [&](const Vec3& p) { return Key{std::lround(std::floor(p.x() / d)), std::lround(std::floor(p.y() / d)), std::lround(std::floor(p.z() / d))}; };
  // About 2e7 elementary steps in all: each offset walks n segments and
  // places up to L / d robots (each a look-up of 27 cells).
  const double per_offset = static_cast<double>(n) + 30.0 * (L / d);
  const int offs = std::max(1, std::min(offsets, static_cast<int>(2e7 / per_offset)));
  int best = 0;
  std::vector<std::pair<double, double>> bad;
  for (int o = 0; o < offs; ++o) {
    const std::size_t start = static_cast<std::size_t>(o) * n / static_cast<std::size_t>(offs);
    std::unordered_map<Key, std::vector<Vec3>, KeyHash> grid;
    auto place = [&](const Vec3& p) { grid[key(p)].push_back(p); };
    place(loop[start]);
    int count = 1;
    // Walk the segments once around from `start`; on each, the first point
    // (parameter u in [u0, 1]) at distance >= d from every placed robot:
    // the placed robots' balls of radius d cut intervals out of [0, 1].
    double u0 = 0.0;
    for (std::size_t k = 0; k < n;) {
      const Vec3& A = loop[(start + k) % n];
      const Vec3& B = loop[(start + k + 1) % n];
      const Vec3 AB = B - A;
      const double ab2 = AB.squaredNorm();
      bad.clear();
      const Key ka = key(A), kb = key(B);
      for (long x = std::min(ka.x, kb.x) - 1; x <= std::max(ka.x, kb.x) + 1; ++x)
        for (long y = std::min(ka.y, kb.y) - 1; y <= std::max(ka.y, kb.y) + 1; ++y)
          for (long z = std::min(ka.z, kb.z) - 1; z <= std::max(ka.z, kb.z) + 1; ++z) {
            const auto it = grid.find(Key{x, y, z});
            if (it == grid.end()) continue;
            for (const Vec3& q : it->second) {
              // |A + u AB - q|^2 < d^2  <=>  ab2 u^2 + 2 b u + c < 0
              const Vec3 aq = A - q;
              const double b = AB.dot(aq), c = aq.squaredNorm() - d * d;
              if (ab2 <= 0.0) { if (c < 0) bad.emplace_back(0.0, 1.0); continue; }
              const double disc = b * b - ab2 * c;
              if (disc <= 0.0) continue;
              const double r = std::sqrt(disc);
              bad.emplace_back((-b - r) / ab2, (-b + r) / ab2);
            }
          }
      // Smallest u >= u0 outside every bad interval.
      double u = u0;
      for (bool moved = true; moved;) {
        moved = false;
        for (const auto& [lo, hi] : bad)
          if (u >= lo && u < hi) { u = hi; moved = true; }
      }
      if (u <= 1.0 && k + 1 < n + (u < 1.0 ? 1 : 0)) {
        const Vec3 p = A + u * AB;
        // Never past the start: the last segment ends at the first robot,
        // which the intervals exclude anyway.
        place(p);
        ++count;
        u0 = u + 1e-12;
        continue;  // same segment: the next robot may fit on it too (long segments)
      }
      ++k;
      u0 = 0.0;
    }
    best = std::max(best, count);
  }
  return best;
}

double packing_spacing(const std::vector<Vec3>& loop, int n, int offsets) {
  if (n < 1 || loop.size() < 3) return 0.0;
  double L = 0.0;
  for (std::size_t k = 0; k < loop.size(); ++k) L += (loop[(k + 1) % loop.size()] - loop[k]).norm();
  if (!std::isfinite(L) || !(L > 0)) return 0.0;
  double lo = 0.0, hi = L / n;  // n robots need at least n chords of d: d <= L / n
  for (int it = 0; it < 25; ++it) {  // to L / n 2^-25
    const double mid = 0.5 * (lo + hi);
    (chord_packing(loop, mid, offsets) >= n ? lo : hi) = mid;
  }
  return lo;
}

int convergence_bound(const std::vector<Vec3>& loop, double d1, int chord, double* spacing, bool* waist) {
  if (chord < 1) return chord;
  const double sK = packing_spacing(loop, chord, 8);
  if (spacing) *spacing = sK;
  int bound = sK < kSpacingMargin * d1 ? chord : chord + 1;
  // Two branches of Gamma closer than 2r~ + eps: a robot on one blocks the
  // other as it passes (measured on the issue-13 peanut: one robot fewer).
  const SelfDistance sd = gamma_self_distance(loop, 0.5 * M_PI * d1);
  const bool narrow = sd.found && sd.distance < d1;
  if (waist) *waist = narrow;
  if (narrow) bound = std::max(1, bound - 1);
  return bound;
}

std::vector<Vec3> random_starts(const io::Scenario& sc, const Region& r, int n, std::uint64_t seed) {
  const curve::Curve& c = sc.curve;
  const double d1 = 2.0 * sc.team.augmented_radius + sc.team.epsilon;
  const Grid& G = r.grid;
  std::vector<std::size_t> nodes;
  for (std::size_t k = 0; k < r.footprint.size(); ++k)
    if (r.footprint[k]) nodes.push_back(k);
  if (nodes.empty()) return {};
  random::Stream rng(seed);  // portable (core/random.hpp)
  for (int attempt = 0; attempt < 200; ++attempt) {
    std::vector<Vec3> pts;
    for (int tries = 0; tries < 20000 && static_cast<int>(pts.size()) < n; ++tries) {
      const std::size_t k = nodes[rng.below(nodes.size())];
      const int i = static_cast<int>(k % (G.nx + 1)), j = static_cast<int>(k / (G.nx + 1));
      const double ux = rng.uniform(), uy = rng.uniform();  // in this order
      const Vec2 xy = G.node(i, j) + G.h * Vec2(ux - 0.5, uy - 0.5);
      const double a2 = r.D1 + (0.02 + 0.96 * rng.uniform()) * (r.D2 - r.D1);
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
  if (!std::isfinite(rep.length))
    throw InputError(sc.source + ": curve: Gamma's 3D length is not finite (z = Phi / sigma overflows; sigma = " +
                     std::to_string(sc.curve.sigma()) + "): no capacity to estimate");
  const double arc = std::floor(rep.length / rep.d1);
  if (!(arc < 1e9)) throw InputError(sc.source + ": curve: Gamma is too long to fill (more than 1e9 robots)");
  rep.arc_bound = static_cast<int>(arc);
  rep.chord_bound = chord_packing(loop, rep.d1);
  rep.bound = convergence_bound(loop, rep.d1, std::min(rep.arc_bound, rep.chord_bound), &rep.spacing_at_chord);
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
    row.spacing = packing_spacing(loop, n, 16);
    for (int k = 0; k < opt.runs; ++k) {
      ++row.runs;
      const std::uint64_t seed = opt.seed * 1000003ULL + static_cast<std::uint64_t>(n) * 7919ULL + static_cast<std::uint64_t>(k);
      const std::vector<Vec3> starts = random_starts(sc, R, n, seed);
      if (starts.empty()) { ++row.no_start; continue; }
      std::vector<sim::RobotSpec> robots;
      for (int i = 0; i < n; ++i) robots.push_back({i, starts[static_cast<std::size_t>(i)], params});
      sim::SwarmEngine swarm(control::Controller(sc.curve, sc.team), robots);  // one thread for a team of one chunk
      const metrics::RunSummary s = sim::run(swarm, cfg);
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
  std::snprintf(b, sizeof b,
                "convergence bound (what `perimeter check` uses): %d robots fit on Gamma at pairwise distance\n"
                "  up to %.4g m (%.3g (2r~ + eps)); a team that cannot be spread %.0f%% above 2r~ + eps has no room to\n"
                "  circulate: %d or more robots are predicted not to converge; at most %d do.\n\n",
                r.chord_bound, r.spacing_at_chord, r.spacing_at_chord / r.d1, (kSpacingMargin - 1.0) * 100.0, r.bound,
                std::max(r.bound - 1, 1));
  o << b;
  std::snprintf(b, sizeof b, "simulated: kinematic swarm, random starts in B, %.4g s per run\n", r.duration);
  o << b;
  o << "     N  spacing  runs  converged+circulating  slow circulation  deadlock  collisions\n";
  for (const auto& row : r.rows) {
    std::snprintf(b, sizeof b, "  %4d  %7.4g  %4d  %21d  %16d  %8d  %10d%s\n", row.n, row.spacing, row.runs, row.converged, row.slow,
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
  j["bound"] = r.bound;
  j["spacing_at_chord_bound"] = r.spacing_at_chord;
  j["duration"] = r.duration;
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& row : r.rows)
    rows.push_back({{"n", row.n}, {"spacing", row.spacing}, {"runs", row.runs}, {"converged", row.converged}, {"slow", row.slow},
                    {"deadlock", row.deadlock}, {"collisions", row.collisions}, {"no_start", row.no_start}});
  j["rows"] = rows;
  j["seconds"] = r.seconds;
  return io::json_text(j);
}

}  // namespace perimeter::analysis
