// SPDX-License-Identifier: MIT
#include "perimeter/sim/simulation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <utility>
#include <optional>
#include <vector>

#include "perimeter/core/error.hpp"
#include "perimeter/curve/arc_length.hpp"
#include "perimeter/metrics/surveillance.hpp"
#include "perimeter/sim/body_registry.hpp"
#include "perimeter/sim/quadrotor_swarm.hpp"
#include "perimeter/sim/record_queue.hpp"
#include "perimeter/sim/reference_swarm.hpp"
#include "perimeter/sim/swarm_engine.hpp"

namespace perimeter::sim {
namespace {

// The paper's curve; the robots' r~ and eps (v_max 0.25 m/s).
control::Controller paper_controller(double augmented_radius = 0.61, double epsilon = 0.1) {
  control::TeamParams t;
  t.augmented_radius = augmented_radius;
  t.epsilon = epsilon;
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

// Every call the observer receives: the step, the time, the view's size and
// every figure of the StepMetrics, surveillance included.
struct Calls final : StepObserver {
  struct Call {
    std::size_t k;
    double t;
    std::size_t view;
    double W, max_V, min_distance, sum_speed;
    std::optional<double> max_idle, gap_max, gap_min;
    bool operator==(const Call&) const = default;
  };
  std::vector<Call> calls;
  void on_state(std::size_t k, double t, const SwarmView& v, const metrics::StepMetrics& m) override {
    calls.push_back(Call{k, t, v.positions.size(), m.W, m.max_V, m.min_distance, m.sum_speed, m.max_idle,
                         m.gap_max_ratio, m.gap_min_ratio});
  }
};

// The paper's curve with small robots (r~ = 0.1 m, eps = 0.05 m).
control::Controller small_robots_controller() { return paper_controller(0.1, 0.05); }

// 40 robots near the paper's curve (0.03-0.3 m off it, some off watch),
// spread unevenly so that they close up and overtake.
std::vector<RobotSpec> near_gamma(const curve::ArcLength& arc) {
  std::vector<RobotSpec> r;
  for (int i = 0; i < 40; ++i) {
    const double s = arc.length() * (0.025 * i + 0.004 * (i % 3));
    r.push_back({i, arc.point_at(s) + Vec3(0.0, 0.0, 0.03 + 0.3 * ((i * 7) % 5) / 4.0), {0.05, 0.4}});
  }
  return r;
}

// The surveillance records run beside the engine when its pool has a second
// thread (sim::RecordQueue): the observer must see the same calls, in the
// same order, with the same figures (bit for bit) as with the records in
// line (one thread, and the reference simulator, which has no pool), for
// any view period and any record period; the summaries must be equal too.
TEST(RunLoop, SurveillanceBesideTheEngineGivesTheSameCallsAndFigures) {
  const control::Controller ctl = small_robots_controller();
  const curve::ArcLength arc = curve::ArcLength::of_curve(ctl.curve());
  const std::vector<RobotSpec> robots = near_gamma(arc);
  SimulationConfig cfg;
  cfg.dt = 0.02;
  // 150 steps: beside or in line for the whole run; 1000 steps (every 1 and
  // 2, views every 7 steps): the run's trials, blocks of 64 steps switching
  // between the two ways, then the faster one.
  struct Case {
    double duration;
    std::size_t every, view_every;
  };
  std::vector<Case> cases;
  for (const std::size_t every : {1u, 2u, 3u}) {  // 1, 2: records beside the engine; 3: in line
    for (const std::size_t view_every : {0u, 1u, 7u, 1000u}) cases.push_back(Case{3.0, every, view_every});
  }
  cases.push_back(Case{20.0, 1, 7});
  cases.push_back(Case{20.0, 2, 0});
  for (const Case& c : cases) {
    cfg.duration = c.duration;
    const std::size_t every = c.every, view_every = c.view_every;
    {
      metrics::SurveillanceParams p;
      p.bins = 64;
      p.watch_distance = 0.2;
      p.every = every;
      p.from = 0.0;  // the window from the start: idle times to compare
      std::vector<Calls> seen;
      std::vector<metrics::RunSummary> sums;
      for (const unsigned threads : {0u, 1u, 2u, 3u}) {  // 0: the reference simulator
        std::unique_ptr<BodyModel> b;
        if (threads == 0) {
          b = std::make_unique<ReferenceSwarm>(ctl, robots);
        } else {
          EngineOptions o;
          o.threads = threads;
          o.chunk = 8;  // five chunks: the pool has its threads
          auto e = std::make_unique<SwarmEngine>(ctl, robots, o);
          EXPECT_EQ(e->threads(), threads);
          b = std::move(e);
        }
        metrics::SurveillanceAccumulator acc(arc, robots.size(), p);
        Calls calls;
        sums.push_back(run(*b, cfg, &calls, view_every, &acc));
        seen.push_back(std::move(calls));
      }
      ASSERT_EQ(seen[0].calls.size(), cfg.steps() + 1);
      std::size_t with_figures = 0;
      for (const auto& call : seen[0].calls) with_figures += call.max_idle.has_value() && call.gap_max.has_value();
      EXPECT_EQ(with_figures, cfg.steps() / every + (cfg.steps() % every != 0) + 1);  // every record, and the last
      for (std::size_t r = 1; r < seen.size(); ++r) {
        ASSERT_EQ(seen[r].calls.size(), seen[0].calls.size());
        // The engine adds W and the speeds in its slot order, the reference
        // in index order: the team sums are compared between engine runs,
        // everything else (the positions' figures) with the reference too.
        const Calls& ref = seen[r == 1 ? 0 : 1];
        for (std::size_t i = 0; i < seen[0].calls.size(); ++i) {
          Calls::Call want = ref.calls[i];
          if (r == 1) {
            want.W = seen[r].calls[i].W;
            want.sum_speed = seen[r].calls[i].sum_speed;
            want.max_V = seen[r].calls[i].max_V;
          }
          ASSERT_TRUE(seen[r].calls[i] == want) << "run " << r << " every " << every << " view_every " << view_every
                                                << " call " << i;
        }
        EXPECT_TRUE(*sums[r].surveillance == *sums[0].surveillance) << "run " << r;
        EXPECT_TRUE(sums[r].surveillance->max_idle.has_value());
        if (r > 1) {
          EXPECT_EQ(sums[r].final_W, sums[1].final_W);
        }
      }
    }
  }
}

// An observer that throws (a full disk, say) while records are queued
// beside the run: the error reaches the caller and no job is left running
// on the pool (the records read the loop's buffers).
TEST(RunLoop, ThrowingObserverWithRecordsBesideTheRunLeavesNoJob) {
  const control::Controller ctl = small_robots_controller();
  const curve::ArcLength arc = curve::ArcLength::of_curve(ctl.curve());
  const std::vector<RobotSpec> robots = near_gamma(arc);
  struct Throws final : StepObserver {
    void on_state(std::size_t k, double, const SwarmView&, const metrics::StepMetrics&) override {
      if (k == 20) throw InputError("observer: disk full");
    }
  };
  for (const std::size_t view_every : {0u, 1u}) {
    EngineOptions o;
    o.threads = 2;
    o.chunk = 8;
    SwarmEngine e(ctl, robots, o);
    metrics::SurveillanceAccumulator acc(arc, robots.size(), metrics::SurveillanceParams{});
    SimulationConfig cfg;
    cfg.duration = 1.0;
    Throws obs;
    EXPECT_THROW((void)run(e, cfg, &obs, view_every, &acc), InputError);
    EXPECT_FALSE(e.pool()->forked_running());
  }
}

// The queue's slots hold about 2^20 positions in all, 1 to 8 of them; the
// records pushed are done in order, each slot's figures those of its record.
TEST(RecordQueue, SlotsAndOrder) {
  const curve::ArcLength arc = curve::ArcLength::of_curve(curve::make_paper_curve());
  ThreadPool pool(2);
  for (const auto& [robots, slots] : std::vector<std::pair<std::size_t, std::size_t>>{{1000, 8}, {300000, 3}}) {
    metrics::SurveillanceAccumulator acc(arc, robots, metrics::SurveillanceParams{});
    RecordQueue q(acc, pool, robots);
    EXPECT_EQ(q.slots(), slots);
  }
  metrics::SurveillanceParams p;
  p.from = 0.0;
  metrics::SurveillanceAccumulator beside(arc, 3, p), inline_acc(arc, 3, p);
  RecordQueue q(beside, pool, 3);
  for (int k = 0; k < 100; ++k) {
    const double t = 0.02 * k;
    std::vector<Vec3> pos = {arc.point_at(0.1 * t), arc.point_at(2.0 + 0.2 * t), arc.point_at(5.0 - 0.1 * t)};
    std::vector<Vec3>& slot = q.next_slot();
    std::copy(pos.begin(), pos.end(), slot.begin());
    EXPECT_EQ(q.push(t, true), static_cast<std::uint64_t>(k));
    inline_acc.record(t, pos, true);
    q.wait_done(k + 1);
    EXPECT_EQ(q.step_after(k).max_idle, inline_acc.step().max_idle) << k;
    EXPECT_EQ(q.step_after(k).gap_max_ratio, inline_acc.step().gap_max_ratio) << k;
  }
  EXPECT_EQ(beside.summary().bin_max_idle, inline_acc.summary().bin_max_idle);
}

}  // namespace
}  // namespace perimeter::sim
