// SPDX-License-Identifier: MIT
#include "perimeter/analysis/rollout.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "perimeter/core/error.hpp"
#include "perimeter/core/random.hpp"
#include "perimeter/sim/swarm_engine.hpp"

namespace perimeter::analysis {

namespace {

// Names the closest pair: a full scan of the pairs when the team's minimum
// distance improves (small teams), or once at the first touch.
class ClosestPair final : public sim::StepObserver {
 public:
  explicit ClosestPair(RolloutOutcome& out) : out_(out) {}

  void on_state(std::size_t, double t, const sim::SwarmView& v, const metrics::StepMetrics& m) override {
    const bool touch = m.min_clearance <= 0.0 && !touched_;
    const bool better = m.min_distance < out_.min_distance && !touched_;
    if (!touch && !better) return;
    if (touch) touched_ = true;
    out_.min_distance = m.min_distance;
    out_.time = t;
    const std::size_t n = v.positions.size();
    // O(N^2) scans are bounded: every improvement for small teams, a few
    // hundred for larger ones, and always the first touch.
    if (!touch && (n > 300 || (n > 64 && ++scans_ > 200))) { out_.id_a = out_.id_b = -1; return; }
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n; ++j) {
        const double d = (v.positions[i] - v.positions[j]).norm();
        // At a touch, the pair that touched (smallest clearance); else the closest.
        const double key = touch ? d - v.robots[i].params.radius - v.robots[j].params.radius : d;
        if (key < best) {
          best = key;
          out_.id_a = v.robots[i].id;
          out_.id_b = v.robots[j].id;
          out_.pa = v.positions[i];
          out_.pb = v.positions[j];
          out_.limit = v.robots[i].params.radius + v.robots[j].params.radius;
          if (touch) out_.min_distance = d;
        }
      }
  }

 private:
  RolloutOutcome& out_;
  bool touched_ = false;
  int scans_ = 0;
};

}  // namespace

RolloutOutcome rollout(const io::Scenario& sc, const std::vector<sim::RobotSpec>& robots,
                       const sim::SimulationConfig& cfg) {
  RolloutOutcome out;
  out.robots = robots.size();
  out.duration = cfg.duration;
  out.steps = cfg.steps();
  if (robots.size() < 2) {
    out.min_distance = std::numeric_limits<double>::infinity();
  }
  try {
    control::TeamParams team = sc.team;
    sim::SwarmEngine swarm(control::Controller(sc.curve, team), robots);
    ClosestPair obs(out);
    const metrics::RunSummary s = sim::run(swarm, cfg, &obs);
    out.collided = s.collisions > 0;
    out.converged = s.converged;
    out.deadlock = s.deadlock;
    out.final_W = std::isfinite(s.final_W) ? s.final_W : 0.0;
    out.final_max_V = std::isfinite(s.final_max_V) ? s.final_max_V : 0.0;
    if (out.collided && out.id_a < 0 && !s.collision_pairs.empty()) {
      const auto [i, j] = s.collision_pairs.front();
      out.id_a = robots[i].id;
      out.id_b = robots[j].id;
    }
  } catch (const InputError& e) {
    out.error = true;
    out.error_message = e.what();
  }
  if (!std::isfinite(out.min_distance)) out.min_distance = -1.0;  // no pair (one robot): never printed as inf
  return out;
}

std::vector<sim::RobotSpec> perturbed_team(const std::vector<sim::RobotSpec>& robots, double amplitude,
                                           double min_separation, std::uint64_t seed) {
  random::Stream rng(seed);  // portable (core/random.hpp)
  const std::size_t n = robots.size();
  std::vector<int> ids(n);
  for (std::size_t i = 0; i < n; ++i) ids[i] = robots[i].id;
  random::shuffle(ids.begin(), ids.end(), rng);
  for (int attempt = 0; attempt < 6; ++attempt, amplitude *= 0.5) {
    std::vector<sim::RobotSpec> out = robots;
    for (std::size_t i = 0; i < n; ++i) {
      out[i].position += amplitude * rng.in_unit_ball();
      out[i].id = ids[i];
    }
    bool ok = true;
    if (n <= 2000) {
      for (std::size_t i = 0; i < n && ok; ++i)
        for (std::size_t j = i + 1; j < n && ok; ++j) ok = (out[i].position - out[j].position).norm() > min_separation;
    }
    if (ok) return out;
  }
  return {};
}

}  // namespace perimeter::analysis
