// SPDX-License-Identifier: MIT
#include "perimeter/sim/simulation.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "perimeter/core/error.hpp"
#include "perimeter/sim/body_registry.hpp"
#include "perimeter/sim/quadrotor_swarm.hpp"
#include "perimeter/sim/reference_swarm.hpp"
#include "perimeter/sim/swarm_engine.hpp"

namespace perimeter::sim {
namespace {

control::Controller paper_controller() {
  control::TeamParams t;
  t.augmented_radius = 0.61;
  t.epsilon = 0.1;
  t.v_max = 0.25;
  return control::Controller(curve::make_paper_curve(), t);
}

std::vector<RobotSpec> three() {
  return {{0, Vec3(2.2, 0, -1), {0.3, 1.4}}, {1, Vec3(0, 2.2, -1), {0.3, 1.4}}, {2, Vec3(-2.2, 0.3, -1), {0.3, 1.4}}};
}

struct ViewSizes final : StepObserver {
  std::vector<std::size_t> k, size;
  void on_state(std::size_t step, double, const SwarmView& v, const metrics::StepMetrics&) override {
    k.push_back(step);
    size.push_back(v.positions.size());
  }
};

// Given 10 steps (dt 0.02 s, 0.2 s), when the loop runs with view_every = 3,
// then the observer sees every state k = 0..10 and the team only at
// k = 0, 3, 6, 9 and the last, 10; with view_every = 0, never.
TEST(RunLoop, ViewOnlyAtEveryKthStepAndTheLast) {
  SimulationConfig cfg;
  cfg.dt = 0.02;
  cfg.duration = 0.2;
  ASSERT_EQ(cfg.steps(), 10u);
  for (const bool engine : {false, true}) {
    std::unique_ptr<BodyModel> b;
    if (engine) b = std::make_unique<SwarmEngine>(paper_controller(), three());
    else b = std::make_unique<ReferenceSwarm>(paper_controller(), three());
    ViewSizes seen;
    (void)run(*b, cfg, &seen, 3);
    ASSERT_EQ(seen.k.size(), 11u);
    for (std::size_t k = 0; k <= 10; ++k) {
      EXPECT_EQ(seen.k[k], k);
      const bool wanted = k % 3 == 0 || k == 10;
      EXPECT_EQ(seen.size[k], wanted ? 3u : 0u) << "engine " << engine << " k " << k;
    }
  }
  SwarmEngine e(paper_controller(), three());
  ViewSizes never;
  (void)run(e, cfg, &never, 0);
  for (const std::size_t s : never.size) EXPECT_EQ(s, 0u);
}

// The engine's view is its state in original order: ids, positions and the
// commands of the reference simulator, bit for bit.
TEST(RunLoop, EngineViewIsTheReferenceState) {
  ReferenceSwarm ref(paper_controller(), three());
  SwarmEngine eng(paper_controller(), three());
  std::vector<metrics::RobotPair> touching;
  for (int k = 0; k < 5; ++k) {
    ref.compute_commands(0.02 * k, touching);
    eng.compute_commands(0.02 * k, touching);
    const SwarmView a = ref.view(), b = eng.view();
    ASSERT_EQ(b.robots.size(), 3u);
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(a.robots[i].id, b.robots[i].id);
      EXPECT_EQ(a.positions[i], b.positions[i]);
      EXPECT_EQ(a.velocities[i], b.velocities[i]);
      EXPECT_EQ(a.outputs[i].phi, b.outputs[i].phi);
      EXPECT_EQ(a.outputs[i].alpha1, b.outputs[i].alpha1);
    }
    ref.advance(0.02);
    eng.advance(0.02);
  }
}

// The registration: simulation.model -> the production simulator.
TEST(BodyRegistry, MakesTheScenariosModel) {
  BodySetup s;
  s.robots = three();
  s.threads = 1;
  const auto kin = make_body_model(paper_controller(), s);
  EXPECT_NE(dynamic_cast<SwarmEngine*>(kin.get()), nullptr);
  s.model = config::Model::quadrotor;
  const auto quad = make_body_model(paper_controller(), s);
  EXPECT_NE(dynamic_cast<QuadrotorSwarm*>(quad.get()), nullptr);
  // Its config check refuses a dt that is not the control period (1 / 50 Hz).
  SimulationConfig cfg;
  cfg.dt = 0.01;
  EXPECT_THROW(quad->check_config(cfg), InputError);
  cfg.dt = 0.02;
  EXPECT_NO_THROW(quad->check_config(cfg));
  s.pipeline.control_rate = 0;
  EXPECT_THROW((void)make_body_model(paper_controller(), s), InputError);
}

// EngineOptions::full_outputs: the engine keeps every robot's whole
// ControlOutput, the reference simulator's bit for bit (u before the limit,
// the xi's, theta, |Theta_i|).
TEST(SwarmEngine, FullOutputsAreTheReferenceOutputs) {
  std::vector<RobotSpec> robots = three();
  robots.push_back({7, Vec3(2.2, 0.9, -1), {0.3, 1.4}});  // a neighbour of robot 0
  ReferenceSwarm ref(paper_controller(), robots);
  EngineOptions o;
  o.full_outputs = true;
  SwarmEngine eng(paper_controller(), robots, o);
  std::vector<metrics::RobotPair> touching;
  for (int k = 0; k < 4; ++k) {
    ref.compute_commands(0.02 * k, touching);
    eng.compute_commands(0.02 * k, touching);
    for (std::size_t i = 0; i < robots.size(); ++i) {
      const control::ControlOutput &a = ref.outputs()[i], &b = eng.output(i);
      EXPECT_EQ(a.u, b.u);
      EXPECT_EQ(a.v, b.v);
      EXPECT_EQ(a.xi_phi, b.xi_phi);
      EXPECT_EQ(a.xi_lambda, b.xi_lambda);
      EXPECT_EQ(a.theta, b.theta);
      EXPECT_EQ(a.detected, b.detected);
    }
    ref.advance(0.02);
    eng.advance(0.02);
  }
  EXPECT_EQ(eng.output(0).detected, 1);  // robot 7, 0.9 m away (R = 1.4)
}

// A team of one chunk runs on the caller: no worker threads.
TEST(SwarmEngine, SmallTeamRunsOnTheCaller) {
  EngineOptions o;
  o.threads = 2;
  SwarmEngine small(paper_controller(), three(), o);
  EXPECT_EQ(small.threads(), 1u);
  o.chunk = 1;  // three chunks
  SwarmEngine split(paper_controller(), three(), o);
  EXPECT_EQ(split.threads(), 2u);
}

}  // namespace
}  // namespace perimeter::sim
