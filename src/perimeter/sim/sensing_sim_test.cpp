// SPDX-License-Identifier: MIT
// The sensing layer (sensing/sensor.hpp) inside the simulators: SwarmEngine,
// ReferenceSwarm and QuadrotorSwarm hand their controllers what it detects.
// Oracles: the controller called directly on positions recorded from the
// run (delayed, held, none), and the exact path's bits.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "perimeter/core/random.hpp"
#include "perimeter/sim/reference_swarm.hpp"
#include "perimeter/sim/quadrotor_swarm.hpp"
#include "perimeter/sim/swarm_engine.hpp"

namespace perimeter::sim {
namespace {

constexpr double kDt = 0.02;

control::TeamParams team() {
  control::TeamParams t;
  t.augmented_radius = 0.61;
  t.epsilon = 0.1;
  t.v_max = 0.25;
  return t;
}

control::Controller paper_controller() { return control::Controller(curve::make_paper_curve(), team()); }

// A heterogeneous cloud. Dense (sparse = false): most robots have several
// neighbours, many within 2 r~ + eps (modulation 0: stopped). Sparse: robots
// at least 2 r~ + eps apart with R_i beyond that, so that neighbours sit in
// Def. 3's ramp and every change of their reported positions shows.
std::vector<RobotSpec> cloud(std::size_t n, std::uint64_t seed, bool sparse = false) {
  random::Stream rng(seed);
  const double half = sparse ? 5.5 : 3.0, depth = sparse ? 5.0 : 2.5, sep = sparse ? 1.35 : 0.61;
  std::vector<RobotSpec> robots;
  while (robots.size() < n) {
    const double x = rng.uniform(-half, half);
    const double y = rng.uniform(-half, half);
    const double z = rng.uniform(-0.5 - depth, -0.5);
    const double R = sparse ? rng.uniform(1.8, 2.6) : rng.uniform(1.3, 2.0);
    const double r = rng.uniform(0.12, 0.3);
    RobotSpec s{static_cast<int>(100 + 3 * robots.size()), Vec3(x, y, z), {r, R}};
    bool ok = true;
    for (const auto& o : robots) ok &= (o.position - s.position).norm() > sep;
    if (ok) robots.push_back(s);
  }
  return robots;
}

config::SensingConfig sensing(double noise, double dropout, double delay, std::optional<double> rate) {
  config::SensingConfig c;
  c.noise = noise;
  c.dropout = dropout;
  c.delay = delay;
  c.rate = rate;
  c.seed = 11;
  return c;
}

// Positions and commands of every step, by original index.
struct Trace {
  std::vector<std::vector<Vec3>> q, v;
};

Trace run_engine_trace(const std::vector<RobotSpec>& robots, const config::SensingConfig* cfg, int steps,
                       unsigned threads = 1, std::size_t chunk = 0) {
  EngineOptions o;
  o.threads = threads;
  o.chunk = chunk;
  SwarmEngine e(paper_controller(), robots, o);
  if (cfg) e.set_sensing(*cfg, kDt);
  Trace tr;
  std::vector<metrics::RobotPair> touching;
  for (int k = 0; k < steps; ++k) {
    e.compute_commands(k * kDt, touching);
    std::vector<Vec3> q(robots.size()), v(robots.size());
    for (std::size_t i = 0; i < robots.size(); ++i) {
      q[i] = e.position(i);
      v[i] = e.command(i).v;
    }
    tr.q.push_back(q);
    tr.v.push_back(v);
    e.advance(kDt);
  }
  return tr;
}

Trace run_reference_trace(const std::vector<RobotSpec>& robots, const config::SensingConfig* cfg, int steps) {
  ReferenceSwarm s(paper_controller(), robots);
  if (cfg) s.set_sensing(*cfg, kDt);
  Trace tr;
  std::vector<metrics::RobotPair> touching;
  for (int k = 0; k < steps; ++k) {
    s.compute_commands(k * kDt, touching);
    tr.q.emplace_back(s.positions().begin(), s.positions().end());
    tr.v.emplace_back(s.velocities().begin(), s.velocities().end());
    s.advance(kDt);
  }
  return tr;
}

void expect_same_bits(const Trace& a, const Trace& b) {
  ASSERT_EQ(a.v.size(), b.v.size());
  for (std::size_t k = 0; k < a.v.size(); ++k) {
    for (std::size_t i = 0; i < a.v[k].size(); ++i) {
      ASSERT_EQ(a.q[k][i], b.q[k][i]) << "step " << k << " robot " << i;
      ASSERT_EQ(a.v[k][i], b.v[k][i]) << "step " << k << " robot " << i;
    }
  }
}

// The oracle: robot i's command at step m from the recorded trajectory, the
// neighbours chosen as the layer documents (within R_i on the positions of
// step `seen`, every other robot in index order) and reported at step
// `reported` (seen - delay, clamped at 0); i's own position is that of step m.
Vec3 oracle_command(const std::vector<RobotSpec>& robots, const Trace& tr, std::size_t i, std::size_t m,
                    std::size_t seen, std::size_t reported) {
  const control::Controller c = paper_controller();
  std::vector<Vec3> nb;
  std::vector<control::RobotId> ids;
  for (std::size_t j = 0; j < robots.size(); ++j) {
    if (j == i || !((tr.q[seen][i] - tr.q[seen][j]).norm() <= robots[i].params.sensing_radius)) continue;
    nb.push_back(tr.q[reported][j]);
    ids.push_back(robots[j].id);
  }
  control::ControlOutput out;
  c.compute(tr.q[m][i], robots[i].id, robots[i].params, nb, ids, out);
  return out.v;
}

std::size_t modulated_commands(const std::vector<RobotSpec>& robots, const Trace& tr, std::size_t m) {
  // How many robots' commands differ from the lone-robot command (a test
  // whose team never interacts could not fail).
  const control::Controller c = paper_controller();
  std::size_t count = 0;
  for (std::size_t i = 0; i < robots.size(); ++i) {
    control::ControlOutput lone;
    c.compute(tr.q[m][i], robots[i].id, robots[i].params, {}, {}, lone);
    count += lone.v != tr.v[m][i];
  }
  return count;
}

TEST(SensingInSimulators, ActiveButIdentityLayerGivesTheExactBits) {
  // rate above the control rate, no noise, no loss, no delay: the layer runs
  // (curve evaluated at the reports, lists filtered by it) and changes nothing.
  const auto robots = cloud(120, 5);
  const auto identity = sensing(0.0, 0.0, 0.0, 1000.0);
  const Trace exact = run_engine_trace(robots, nullptr, 40);
  ASSERT_GT(modulated_commands(robots, exact, 0), 10u);
  expect_same_bits(run_engine_trace(robots, &identity, 40, 2, 64), exact);
  expect_same_bits(run_reference_trace(robots, &identity, 40), exact);
  expect_same_bits(run_reference_trace(robots, nullptr, 40), exact);
}

TEST(SensingInSimulators, DropoutOneLeavesEveryRobotAlone) {
  const auto robots = cloud(80, 6);
  const auto blind = sensing(0.05, 1.0, 0.0, std::nullopt);
  const Trace exact = run_engine_trace(robots, nullptr, 1);
  ASSERT_GT(modulated_commands(robots, exact, 0), 10u);
  for (const Trace& tr : {run_engine_trace(robots, &blind, 30, 2, 64), run_reference_trace(robots, &blind, 30)}) {
    for (std::size_t m = 0; m < tr.v.size(); m += 7) {
      EXPECT_EQ(modulated_commands(robots, tr, m), 0u) << "step " << m;  // eq. (4) with phi = lambda = rho = 1
    }
  }
}

TEST(SensingInSimulators, DelayedCommandsEqualThoseFromPositionsKStepsOld) {
  const auto robots = cloud(100, 7, true);
  const auto delayed = sensing(0.0, 0.0, 3 * kDt, std::nullopt);  // k = 3 steps
  const int steps = 40;
  const Trace tr = run_engine_trace(robots, &delayed, steps, 2, 64);
  expect_same_bits(run_reference_trace(robots, &delayed, steps), tr);
  std::size_t differs_from_exact = 0;
  for (std::size_t m = 0; m < static_cast<std::size_t>(steps); ++m) {
    const std::size_t old = m >= 3 ? m - 3 : 0;
    for (std::size_t i = 0; i < robots.size(); ++i) {
      ASSERT_EQ(tr.v[m][i], oracle_command(robots, tr, i, m, m, old)) << "step " << m << " robot " << i;
      differs_from_exact += oracle_command(robots, tr, i, m, m, m) != tr.v[m][i];
    }
  }
  EXPECT_GT(differs_from_exact, 100u);  // the delay shows
}

TEST(SensingInSimulators, RateHoldsDetectionsBetweenRefreshes) {
  const auto robots = cloud(100, 8, true);
  const auto slow = sensing(0.0, 0.0, 0.0, 10.0);  // 10 Hz at dt = 0.02: refreshed every 5th step
  const int steps = 30;
  const Trace tr = run_engine_trace(robots, &slow, steps, 2, 64);
  expect_same_bits(run_reference_trace(robots, &slow, steps), tr);
  std::size_t held_differs = 0;
  for (std::size_t m = 0; m < static_cast<std::size_t>(steps); ++m) {
    const std::size_t refresh = m / 5 * 5;
    for (std::size_t i = 0; i < robots.size(); ++i) {
      ASSERT_EQ(tr.v[m][i], oracle_command(robots, tr, i, m, refresh, refresh)) << "step " << m << " robot " << i;
      held_differs += oracle_command(robots, tr, i, m, m, m) != tr.v[m][i];
    }
  }
  EXPECT_GT(held_differs, 100u);
}

TEST(SensingInSimulators, SameSeedSameBytesOnAnyThreadCountAndChunk) {
  const auto robots = cloud(120, 9, true);
  const auto noisy = sensing(0.03, 0.2, 2 * kDt, 25.0);
  const Trace one = run_engine_trace(robots, &noisy, 30, 1, 0);
  expect_same_bits(run_engine_trace(robots, &noisy, 30, 2, 64), one);
  expect_same_bits(run_engine_trace(robots, &noisy, 30, 2, 37), one);
  expect_same_bits(run_reference_trace(robots, &noisy, 30), one);
  auto other_seed = noisy;
  other_seed.seed = 12;
  const Trace other = run_engine_trace(robots, &other_seed, 2, 1, 0);
  EXPECT_NE(other.v[1], one.v[1]);
}

TEST(SensingInSimulators, RobotMovedOutsideRangeChangesNothingForRobotI) {
  // DESIGN.md: robot i's command depends only on what it detects. Robot 1
  // sits just beyond R_0 (true distance R_0 + 0.05; the noise, 0.2 m, would
  // often report it inside): moving it 50 m away changes nothing for robot 0.
  std::vector<RobotSpec> robots{{1, Vec3(2.2, 0, -1), {0.3, 1.4}},
                                {2, Vec3(2.2, 1.45, -1), {0.3, 1.4}},
                                {3, Vec3(0.85, 0, -1), {0.3, 1.4}}};
  auto far = robots;
  far[1].position = Vec3(50, 50, -1);
  const auto noisy = sensing(0.2, 0.0, 0.0, std::nullopt);
  for (int seed = 0; seed < 20; ++seed) {
    auto c = noisy;
    c.seed = static_cast<std::uint64_t>(seed);
    const Trace near_run = run_engine_trace(robots, &c, 1);
    const Trace far_run = run_engine_trace(far, &c, 1);
    ASSERT_EQ(near_run.v[0][0], far_run.v[0][0]) << "seed " << seed;
    const Trace near_ref = run_reference_trace(robots, &c, 1);
    ASSERT_EQ(near_ref.v[0][0], far_run.v[0][0]) << "seed " << seed;
  }
  // Robot 3 is detected by robot 0 (distance 1.35, between 2 r~ + eps and
  // R_0: Def. 3's delta_ij depends on it): the noise does reach robot 0's command.
  const Trace a = run_engine_trace(robots, &noisy, 1);
  const Trace exact = run_engine_trace(robots, nullptr, 1);
  EXPECT_NE(a.v[0][0], exact.v[0][0]);
}

// The quadrotor model: the layer applies on top of the mocap estimates.
TEST(SensingInSimulators, QuadrotorDropoutOneAndIdentityLayer) {
  const auto robots = cloud(12, 10);
  PipelineConfig pipe;
  pipe.mocap_noise = 1e-3;
  QuadrotorSwarmOptions qo;
  qo.threads = 1;
  QuadrotorSwarm exact(paper_controller(), robots, VehicleConfig{}, pipe, qo);
  QuadrotorSwarm identity(paper_controller(), robots, VehicleConfig{}, pipe, qo);
  identity.set_sensing(sensing(0.0, 0.0, 0.0, 1000.0));
  QuadrotorSwarm blind(paper_controller(), robots, VehicleConfig{}, pipe, qo);
  blind.set_sensing(sensing(0.0, 1.0, 0.0, std::nullopt));
  const control::Controller c = paper_controller();
  std::vector<metrics::RobotPair> touching;
  std::size_t modulated = 0;
  for (int k = 0; k < 10; ++k) {
    exact.compute_commands(k * kDt, touching);
    identity.compute_commands(k * kDt, touching);
    blind.compute_commands(k * kDt, touching);
    for (std::size_t i = 0; i < robots.size(); ++i) {
      ASSERT_EQ(identity.outputs()[i].v, exact.outputs()[i].v) << "step " << k << " robot " << i;
      control::ControlOutput lone;
      c.compute(blind.estimated_positions()[i], robots[i].id, robots[i].params, {}, {}, lone);
      ASSERT_EQ(blind.outputs()[i].v, lone.v) << "step " << k << " robot " << i;
      modulated += exact.outputs()[i].detected > 0;
    }
    ASSERT_TRUE(exact.advance());
    ASSERT_TRUE(identity.advance());
    ASSERT_TRUE(blind.advance());
  }
  EXPECT_GT(modulated, 10u);
}

}  // namespace
}  // namespace perimeter::sim
