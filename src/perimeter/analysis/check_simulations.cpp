// SPDX-License-Identifier: MIT
// The checks of `perimeter check` that simulate: Assumption 3 with the real
// dynamics (sampled pairs and triples of B, both id orders) and Theorem 1 from
// the scenario's own starts (the team and perturbed copies).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "perimeter/analysis/check.hpp"
#include "perimeter/analysis/check_internal.hpp"
#include "perimeter/analysis/rollout.hpp"
#include "perimeter/core/random.hpp"

namespace perimeter::analysis {

using namespace check_detail;

namespace {

std::string ids_s(int a, int b) { return "robots " + std::to_string(a) + " and " + std::to_string(b); }

// Pairs of starts for the pair simulations: both on Gamma 2r~ .. 2r~ + eps
// apart (a converged team's crowding), across a narrow waist arriving
// together, near Gamma and anywhere in B at 2r~ .. 2r~ + eps.
std::vector<std::pair<Vec3, Vec3>> sample_sim_pairs(const io::Scenario& sc, const Region& reg,
                                                    const std::vector<Vec3>& loop, const SelfDistance& sd,
                                                    std::size_t n, std::uint64_t seed) {
  const curve::Curve& c = sc.curve;
  const double d0 = 2.0 * sc.team.augmented_radius, eps = sc.team.epsilon, d1 = d0 + eps;
  const double rsum = worst_radius_sum(sc);
  random::Stream rng(seed ^ 0x5eedULL);  // portable (core/random.hpp)
  const random::Uniform U;
  std::vector<std::pair<Vec3, Vec3>> out;
  auto accept = [&](const Vec3& a, const Vec3& b) {
    if (out.size() >= n || !a.allFinite() || !b.allFinite() || !((a - b).norm() > rsum + 0.01)) return;
    if (!reg.in_B(c, a) || !reg.in_B(c, b)) return;
    out.emplace_back(a, b);
  };
  const std::size_t m = loop.size();
  const long M = static_cast<long>(m);
  auto wrap = [&](long v) { return static_cast<std::size_t>(((v % M) + M) % M); };
  // Along the loop from index a (direction dirn), the first point at 3D distance >= d.
  auto at_distance = [&](std::size_t a, double d, int dirn) -> std::optional<Vec3> {
    for (long k = 1; k < M; ++k) {
      const std::size_t i = wrap(static_cast<long>(a) + dirn * (k - 1)), j = wrap(static_cast<long>(a) + dirn * k);
      const double di = (loop[i] - loop[a]).norm() - d, dj = (loop[j] - loop[a]).norm() - d;
      if (dj >= 0 && di < 0) return Vec3(loop[i] + di / (di - dj) * (loop[j] - loop[i]));
    }
    return std::nullopt;
  };
  if (m > 8) {
    // Across a waist (branches closer than 2r~ + 2 eps): each robot upstream
    // of its end of the double normal, at equal and unequal arc offsets.
    if (sd.found && sd.distance < d1 + eps) {
      std::size_t ia = 0, ib = 0;
      for (std::size_t k = 0; k < m; ++k) {
        if ((loop[k] - sd.a).norm() < (loop[ia] - sd.a).norm()) ia = k;
        if ((loop[k] - sd.b).norm() < (loop[ib] - sd.b).norm()) ib = k;
      }
      const Vec3 tl = c.evaluate(loop[ia]).tangent;
      const int up = (loop[(ia + 1) % m] - loop[ia]).dot(tl) > 0 ? -1 : 1;  // index step against the circulation
      double seg = 0.0;
      for (std::size_t k = 0; k < m; ++k) seg += (loop[(k + 1) % m] - loop[k]).norm();
      seg /= static_cast<double>(m);
      auto upstream = [&](std::size_t i, double arc) {
        const long steps = static_cast<long>(std::lround(arc / std::max(seg, 1e-12)));
        return loop[wrap(static_cast<long>(i) + up * steps)];
      };
      for (double base : {0.55, 0.7, 0.9, 1.2})
        for (double extra : {0.0, 0.15, -0.15, 0.4})
          accept(upstream(ia, base * d1 + std::max(0.0, extra)), upstream(ib, base * d1 + std::max(0.0, -extra)));
    }
    const std::size_t on_gamma = out.size() + (n - out.size()) * 3 / 8;
    while (out.size() < on_gamma) {
      const std::size_t a = static_cast<std::size_t>(U(rng) * static_cast<double>(m)) % m;
      const int side = U(rng) < 0.5 ? 1 : -1;  // drawn before the distance (as g++ did), on every compiler
      const double dist = d0 + U(rng) * eps;
      const auto b = at_distance(a, dist, side);
      const std::size_t before = out.size();
      if (b) accept(loop[a], *b);
      if (out.size() == before && U(rng) < 0.02) break;  // give up on a Gamma outside B
    }
  }
  std::vector<std::size_t> nodes;
  for (std::size_t k = 0; k < reg.footprint.size(); ++k)
    if (reg.footprint[k]) nodes.push_back(k);
  const Grid& G = reg.grid;
  for (std::size_t attempt = 0; out.size() < n && attempt < 100 * n && !nodes.empty(); ++attempt) {
    Vec2 xy;
    double a2;
    if (attempt % 2 == 0 && m > 0) {
      const Vec3& p = loop[static_cast<std::size_t>(U(rng) * static_cast<double>(m)) % m];
      const double uy = U(rng), ux = U(rng);  // in this order (as g++ drew them), on every compiler
      xy = Vec2(p.x(), p.y()) + d0 * Vec2(ux - 0.5, uy - 0.5);
      const double lo = std::max(reg.D1, -0.5 * d1 * std::abs(c.sigma())), hi = std::min(reg.D2, 0.5 * d1 * std::abs(c.sigma()));
      a2 = lo + U(rng) * (hi - lo);
    } else {
      const std::size_t k = nodes[static_cast<std::size_t>(U(rng) * static_cast<double>(nodes.size())) % nodes.size()];
      const double uy = U(rng), ux = U(rng);  // in this order (as g++ drew them), on every compiler
      xy = G.node(static_cast<int>(k % (G.nx + 1)), static_cast<int>(k / (G.nx + 1))) + G.h * Vec2(ux - 0.5, uy - 0.5);
      a2 = reg.D1 + U(rng) * (reg.D2 - reg.D1);
    }
    const Vec3 q1(xy.x(), xy.y(), (a2 + c.phi().eval_grad(xy.x(), xy.y()).value) / c.sigma());
    const double uz = attempt % 4 == 0 ? 0.0 : 2.0 * U(rng) - 1.0, az = 2.0 * M_PI * U(rng);
    const double sxy = std::sqrt(std::max(0.0, 1.0 - uz * uz));
    accept(q1, q1 + (d0 + U(rng) * eps) * Vec3(sxy * std::cos(az), sxy * std::sin(az), uz));
  }
  return out;
}

// Small groups: three robots in a row on Gamma, consecutive ones
// 2r~ .. 2r~ + eps apart (a crowded stretch of a converged team).
std::vector<std::vector<Vec3>> sample_triples(const io::Scenario& sc, const Region& reg, const std::vector<Vec3>& loop,
                                              std::size_t n, std::uint64_t seed) {
  const double d0 = 2.0 * sc.team.augmented_radius, eps = sc.team.epsilon;
  std::vector<std::vector<Vec3>> out;
  const std::size_t m = loop.size();
  if (m < 16) return out;
  random::Stream rng(seed ^ 0x7219ULL);
  const random::Uniform U;
  for (std::size_t attempt = 0; out.size() < n && attempt < 20 * n; ++attempt) {
    std::size_t i = static_cast<std::size_t>(U(rng) * static_cast<double>(m)) % m;
    std::vector<Vec3> g{loop[i]};
    for (int r = 1; r < 3; ++r) {
      const double d = d0 + U(rng) * eps;
      std::size_t k = 1;
      while (k < m && (loop[(i + k) % m] - g.back()).norm() < d) ++k;
      if (k >= m) break;
      i = (i + k) % m;
      g.push_back(loop[i]);
    }
    bool ok = g.size() == 3 && (g[0] - g[2]).norm() > d0;
    for (const auto& q : g) ok = ok && reg.in_B(sc.curve, q);
    if (ok) out.push_back(g);
  }
  return out;
}

}  // namespace

namespace check_detail {

// ---- Assumption 3 with the real dynamics: sampled pairs simulated
// (the scenario's saturation, v_max and dt), both id orders.
void check_pair_dynamics(const io::Scenario& sc, const CheckOptions& opt, const std::vector<Vec3>& loop, CheckReport& rep) {
  const double d1 = 2.0 * sc.team.augmented_radius + sc.team.epsilon;
  const Region& R = rep.region;
  const FindingAdder add{rep};
  if (opt.sim_pairs > 0 && sc.robots.size() >= 2) {
    const auto pairs = sample_sim_pairs(sc, R, loop, rep.self_distance, opt.sim_pairs, opt.seed);
    sim::SimulationConfig cfg = sc.simulation;
    cfg.duration = std::clamp(4.0 * d1 / sc.team.v_max, 10.0, 40.0);
    if (cfg.steps() > 4000) cfg.duration = 4000 * cfg.dt;
    PairSimulation& ps = rep.pair_simulation;
    ps.duration = cfg.duration;
    // The two largest bodies (the worst r_i + r_j) and the smallest sensing radius.
    std::vector<sim::RobotSpec> team = sc.robots;
    std::sort(team.begin(), team.end(), [](const auto& a, const auto& b) { return a.params.radius > b.params.radius; });
    double minR = std::numeric_limits<double>::infinity();
    for (const auto& r : sc.robots) minR = std::min(minR, r.params.sensing_radius);
    control::RobotParams pa = team[0].params, pb = team[1].params;
    pa.sensing_radius = pb.sensing_radius = minR;
    std::optional<RolloutOutcome> hit, stuck;
    // One simulated pair or group: the worst collision and the first stop are kept.
    auto record = [&](const RolloutOutcome& o) {
      if (o.collided || o.error) {
        ++ps.collisions;
        if (!hit || o.min_distance < hit->min_distance) hit = o;
      } else if (o.deadlock && !stuck) {
        stuck = o;
      }
      if (o.deadlock && !o.collided) ++ps.stuck;
    };
    for (const auto& [qa, qb] : pairs) {
      ++ps.pairs;
      for (int order = 0; order < 2; ++order) {
        ++ps.runs;
        const std::vector<sim::RobotSpec> two{{order, qa, pa}, {1 - order, qb, pb}};
        record(rollout(sc, two, cfg));
      }
    }
    // Small groups: triples in a row on Gamma, ids ascending and descending along the row.
    if (sc.robots.size() >= 3) {
      control::RobotParams pc = team[2].params;
      pc.sensing_radius = minR;
      for (const auto& g : sample_triples(sc, R, loop, std::max<std::size_t>(4, opt.sim_pairs / 8), opt.seed)) {
        ++ps.groups;
        for (int order = 0; order < 2; ++order) {
          ++ps.runs;
          const std::vector<sim::RobotSpec> three{{order ? 2 : 0, g[0], pa}, {1, g[1], pb}, {order ? 0 : 2, g[2], pc}};
          record(rollout(sc, three, cfg));
        }
      }
    }
    const std::string base = std::to_string(ps.pairs) + " sampled pairs (on Gamma 2r~ .. 2r~ + eps apart, across narrow branches, near Gamma, in B)" +
                             (ps.groups ? " and " + std::to_string(ps.groups) + " triples in a row on Gamma" : std::string()) +
                             " simulated in both id orders with the scenario's dynamics (" +
                             std::string(control::to_string(sc.team.saturation)) + ", v_max = " + fmt(sc.team.v_max) +
                             ", dt = " + fmt(sc.simulation.dt) + ", " + fmt(ps.duration) + " s each)";
    auto ce_of = [](const RolloutOutcome& o) {
      CounterExample ce;
      if (o.id_a >= 0) { ce.ids = {o.id_a, o.id_b}; ce.positions = {o.pa, o.pb}; }
      ce.time = o.time;
      if (o.min_distance >= 0) ce.distance = o.min_distance;
      if (o.limit > 0) ce.limit = o.limit;
      return ce;
    };
    if (hit) {
      const RolloutOutcome& o = *hit;
      const std::string what = o.error ? "the run stopped: " + o.error_message
                                       : ids_s(o.id_a, o.id_b) + " collide: " + fmt(o.min_distance) + " m apart (r_i + r_j = " + fmt(o.limit) +
                                             ") at t = " + fmt(o.time) + " s, at " + pt(o.pa) + " and " + pt(o.pb);
      add("assumption3", "pair_dynamics", Status::fail, base + ": " + std::to_string(ps.collisions) + " run(s) collide; worst: " + what, {o.pa, o.pb});
      rep.findings.back().counter_example = ce_of(o);
    } else if (stuck) {
      const RolloutOutcome& o = *stuck;
      add("assumption3", "pair_dynamics", Status::warn,
          base + ": no collision; " + std::to_string(ps.stuck) + " run(s) of a pair stop off Gamma (W = " + fmt(o.final_W) + " after " + fmt(o.duration) +
              " s; closest " + ids_s(o.id_a, o.id_b) + " " + fmt(o.min_distance) + " m apart at t = " + fmt(o.time) + " s at " + pt(o.pa) + " and " + pt(o.pb) + ")",
          {o.pa, o.pb});
      rep.findings.back().counter_example = ce_of(o);
    } else {
      add("assumption3", "pair_dynamics", Status::pass, base + ": no collision, no pair stopped");
    }
  }
}

// ---- Theorem 1 from the scenario's own starts: the team itself and
// perturbed copies (ids permuted) simulated for the scenario's duration.
void check_team_rollouts(const io::Scenario& sc, const CheckOptions& opt, CheckReport& rep) {
  const double eps = sc.team.epsilon;
  const double d1 = 2.0 * sc.team.augmented_radius + eps;
  const FindingAdder add{rep};
  RolloutSummary& rs = rep.rollouts;
  const auto r0 = std::chrono::steady_clock::now();
  const std::size_t N = sc.robots.size();
  sim::SimulationConfig cfg = sc.simulation;
  const double work = static_cast<double>(N) * static_cast<double>(cfg.steps());
  int copies = opt.rollout_copies;
  while (copies > 0 && work * (1 + copies) > 2e7) --copies;
  if (N < 2) {
    rs.skipped = true;
    rs.skipped_reason = "one robot: nothing to collide with";
  } else if (N > opt.rollout_max_robots || work > 4e7) {
    rs.skipped = true;
    rs.skipped_reason = "team of " + std::to_string(N) + " robots for " + std::to_string(cfg.steps()) +
                        " steps: too large to simulate within check's budget (limit " + std::to_string(opt.rollout_max_robots) +
                        " robots, 4e7 robot-steps); run `perimeter run` to see";
  }
  if (!rs.skipped) {
    const double amp = std::min(0.01, 0.1 * eps);
    std::optional<RolloutOutcome> bad;
    int bad_run = -1;
    double worst_d = std::numeric_limits<double>::infinity();
    RolloutOutcome closest;
    for (int run = 0; run <= copies; ++run) {
      const std::vector<sim::RobotSpec> team =
          run == 0 ? sc.robots : perturbed_team(sc.robots, amp, d1, opt.seed * 7919ULL + static_cast<std::uint64_t>(run));
      if (team.empty()) continue;
      ++rs.runs;
      const RolloutOutcome o = rollout(sc, team, cfg);
      if (o.min_distance >= 0 && o.min_distance < worst_d) { worst_d = o.min_distance; closest = o; }
      rs.collided += o.collided;
      rs.errors += o.error;
      rs.deadlocked += o.deadlock && !o.collided;
      rs.not_converged += !o.converged && !o.error;
      const bool failed = o.collided || o.error || !o.converged;
      // Worst first: a collision, then an error, then a deadlock, then slowness.
      auto sev = [](const RolloutOutcome& x) { return x.collided ? 3 : x.error ? 2 : x.deadlock ? 1 : 0; };
      if (failed && (!bad || sev(o) > sev(*bad))) { bad = o; bad_run = run; }
    }
    rs.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
    const std::string base = "the team itself and " + std::to_string(rs.runs - 1) + " copies with the starts moved by at most " + fmt(amp) +
                             " m and the ids permuted, simulated for " + fmt(cfg.duration) + " s (kinematic, " +
                             control::to_string(sc.team.saturation) + ", v_max = " + fmt(sc.team.v_max) +
                             ", dt = " + fmt(cfg.dt) + ")";
    if (bad) {
      const RolloutOutcome& o = *bad;
      const std::string run_s = bad_run == 0 ? "the team itself" : "perturbed copy " + std::to_string(bad_run);
      std::string what;
      if (o.collided)
        what = ids_s(o.id_a, o.id_b) + " collide at t = " + fmt(o.time) + " s: " + fmt(o.min_distance) + " m apart (r_i + r_j = " + fmt(o.limit) + ") at " + pt(o.pa) + " and " + pt(o.pb);
      else if (o.error)
        what = "the run stopped: " + o.error_message;
      else
        what = std::string(o.deadlock ? "deadlock: the robots stop" : "no convergence") + " with W = " + fmt(o.final_W) + " (max V_i = " + fmt(o.final_max_V) +
               ") at t = " + fmt(o.duration) + " s" + (o.deadlock ? " (Lemma 2)" : "") +
               (o.id_a >= 0 ? "; closest " + ids_s(o.id_a, o.id_b) + " " + fmt(o.min_distance) + " m apart at t = " + fmt(o.time) + " s" : "");
      add("theorem1", "team", Status::fail,
          base + ": " + std::to_string(rs.collided) + " run(s) collide, " + std::to_string(rs.deadlocked) + " deadlock, " +
              std::to_string(rs.not_converged) + " do not converge; " + run_s + ": " + what,
          {o.pa, o.pb});
      CounterExample ce;
      if (o.id_a >= 0) { ce.ids = {o.id_a, o.id_b}; ce.positions = {o.pa, o.pb}; }
      ce.time = o.collided ? o.time : o.duration;
      if (o.min_distance >= 0) ce.distance = o.min_distance;
      if (o.limit > 0) ce.limit = o.limit;
      rep.findings.back().counter_example = ce;
    } else {
      add("theorem1", "team", Status::pass,
          base + ": every run converged without collision (closest: " +
              (closest.id_a >= 0 ? ids_s(closest.id_a, closest.id_b) + " " : std::string()) + fmt(closest.min_distance) +
              " m apart at t = " + fmt(closest.time) + " s)");
    }
  } else {
    add("theorem1", "team", N < 2 ? Status::pass : Status::warn, "not simulated: " + rs.skipped_reason);
  }
}

}  // namespace check_detail

}  // namespace perimeter::analysis
