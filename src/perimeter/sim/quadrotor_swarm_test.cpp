// SPDX-License-Identifier: MIT
// The Sec. 5.2 pipeline on single vehicles: hover, constant-velocity
// tracking, the mocap schedule, validation of the pipeline config.
#include "perimeter/sim/quadrotor_swarm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "perimeter/core/error.hpp"
#include "perimeter/curve/expression_function.hpp"
#include "perimeter/sim/simulation.hpp"

namespace perimeter::sim {
namespace {

// The straight "curve" alpha1 = x, alpha2 = 10 z (phi = 0, sigma = 10): on
// the line x = z = 0, grad alpha1 = e1, grad alpha2 = 10 e3, alpha1 = alpha2
// = 0, so eq. (4) gives u = rho t = e1 x 10 e3 = -10 e2 and the clipped
// command is v = v_max u / |u| = (0, -v_max, 0). Off the line
// u = (-2x, -10, -200 z), so v_z = -v_max 20 z: the line attracts with a time
// constant 1 / (20 v_max) = 0.25 s, and the command returns to the constant.
control::Controller line_controller(double v_max) {
  control::TeamParams team;
  team.v_max = v_max;
  return control::Controller(
      curve::Curve(curve::make_expression_function("x"), curve::make_expression_function("0"), 10.0), team);
}

struct Recorder final : StepObserver {
  std::vector<double> t;
  std::vector<Vec3> q, qdot, v;
  void on_state(std::size_t, double tt, const SwarmView& view, const metrics::StepMetrics&) override {
    t.push_back(tt);
    q.push_back(view.positions[0]);
    qdot.push_back(view.velocities[0]);
    v.push_back(view.outputs[0].v);
  }
};

TEST(QuadrotorSwarm, SingleVehicleTracksConstantVelocityCommand) {
  // Given one hummingbird hovering on the line, no noise, no latency
  PipelineConfig pipe;
  pipe.mocap_noise = 0.0;
  const double v_max = 0.2;
  QuadrotorSwarm swarm(line_controller(v_max), {RobotSpec{7, Vec3(0, 0, 0), {}}}, VehicleConfig{}, pipe);
  SimulationConfig cfg;
  cfg.dt = 0.02;
  cfg.duration = 6.0;
  // When the pipeline flies 6 s
  Recorder rec;
  run(swarm, cfg, &rec);
  ASSERT_EQ(rec.t.size(), 301u);
  // Then the vehicle tracks the command: eq. (8) turns the first command (a
  // step of 0.2 m/s from hover) into qddot_d = 0.2 / 0.02 = 10 m/s^2 for one
  // period, capped to acceleration_limit = 1 m/s^2; the position loop does
  // the rest, and the transient may push the vehicle off the line by a few
  // mm (bounded below). The line pulls it back (0.25 s time constant), so
  // after 3 s the command is (0, -v_max, 0) again, the vehicle flies it and
  // stays on the line.
  double max_dz = 0.0;
  for (std::size_t k = 0; k < rec.t.size(); ++k) {
    max_dz = std::max(max_dz, std::abs(rec.q[k].z()));
    EXPECT_NEAR(rec.v[k].norm(), v_max, 1e-12) << "t = " << rec.t[k];  // |u| > v_max: clipped to v_max
    if (rec.t[k] < 3.0) continue;
    EXPECT_NEAR(rec.v[k].y(), -v_max, 1e-6) << "t = " << rec.t[k];
    EXPECT_NEAR((rec.qdot[k] - rec.v[k]).norm(), 0.0, 5e-4) << "t = " << rec.t[k];
    EXPECT_NEAR(rec.q[k].x(), 0.0, 1e-6);
    EXPECT_NEAR(rec.q[k].z(), 0.0, 1e-3);
  }
  EXPECT_LT(max_dz, 0.05);
  // The distance flown: v_max t, less the start-up lag (< 5 cm).
  EXPECT_NEAR(rec.q.back().y(), -v_max * 6.0, 0.05);
  // Tracking figures: the first tick sees the whole 0.2 m/s step as error.
  const auto tr = swarm.tracking();
  ASSERT_EQ(tr.size(), 1u);
  EXPECT_EQ(tr[0].id, 7);
  EXPECT_GE(tr[0].max_velocity_error, 0.99 * v_max);
  EXPECT_LT(tr[0].rms_velocity_error, 0.1);
  EXPECT_GT(tr[0].max_tilt_deg, 1.0);
  EXPECT_LT(tr[0].max_tilt_deg, 30.0);
  EXPECT_EQ(swarm.tick(), 6000);
}

TEST(QuadrotorSwarm, FiniteDifferenceVelocityIsExactOnAStraightLineWithoutNoise) {
  // Samples at 150 Hz on a 1 kHz tick fall on ticks floor-spaced 6 or 7
  // apart; the difference uses the sample times, so on uniform motion the
  // estimate equals the true velocity up to the curvature of the start-up.
  PipelineConfig pipe;
  pipe.mocap_noise = 0.0;
  QuadrotorSwarm swarm(line_controller(0.2), {RobotSpec{0, Vec3(0, 0, 0), {}}}, VehicleConfig{}, pipe);
  std::vector<metrics::RobotPair> touching;
  for (int k = 0; k < 250; ++k) {  // 5 s
    swarm.compute_commands(0.02 * k, touching);
    swarm.advance();
  }
  swarm.compute_commands(5.0, touching);
  EXPECT_NEAR((swarm.estimated_velocities()[0] - swarm.velocities()[0]).norm(), 0.0, 1e-4);
  // The position estimate is at most one mocap period (1/150 s) old.
  EXPECT_LT((swarm.estimated_positions()[0] - swarm.positions()[0]).norm(), 0.2 / 150.0 + 1e-6);
}

TEST(QuadrotorSwarm, HoversInPlaceWithoutCommand) {
  // A robot on the line at rest is commanded along it; a robot with
  // v_max tiny is commanded almost nothing: it hovers within 1 mm.
  PipelineConfig pipe;
  pipe.mocap_noise = 0.0;
  QuadrotorSwarm swarm(line_controller(1e-9), {RobotSpec{0, Vec3(1.0, 2.0, 3.0), {}}}, VehicleConfig{}, pipe);
  SimulationConfig cfg;
  cfg.duration = 2.0;
  run(swarm, cfg);
  EXPECT_LT((swarm.positions()[0] - Vec3(1.0, 2.0, 3.0)).norm(), 1e-3);
  EXPECT_LT(swarm.tracking()[0].max_tilt_deg, 0.1);
  EXPECT_EQ(swarm.tracking()[0].saturation_time, 0.0);
}

TEST(PipelineConfig, ValidateNamesTheField) {
  auto message = [](PipelineConfig p) {
    try {
      p.validate();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message(PipelineConfig{}), "");
  PipelineConfig p;
  p.control_rate = 30;  // 1000 / 30 is not an integer
  EXPECT_NE(message(p).find("pipeline.control_rate: expected an integer divisor"), std::string::npos);
  p = {};
  p.radio_rate = 0;
  EXPECT_NE(message(p).find("pipeline.radio_rate: expected a rate > 0"), std::string::npos);
  p = {};
  p.mocap_rate = 2000;
  EXPECT_NE(message(p).find("pipeline.mocap_rate: expected at most"), std::string::npos);
  p = {};
  p.radio_loss = 1.0;
  EXPECT_NE(message(p).find("pipeline.radio_loss"), std::string::npos);
  p = {};
  p.mocap_latency = 0.0015;
  EXPECT_NE(message(p).find("pipeline.mocap_latency: expected a multiple"), std::string::npos);
  p = {};
  p.mocap_noise = -1e-3;
  EXPECT_NE(message(p).find("pipeline.mocap_noise"), std::string::npos);
  p = {};
  p.velocity_filter = 0.0;
  EXPECT_NE(message(p).find("pipeline.velocity_filter"), std::string::npos);
  p = {};
  p.acceleration_limit = -1.0;
  EXPECT_NE(message(p).find("pipeline.acceleration_limit"), std::string::npos);
}

TEST(QuadrotorSwarm, RunRejectsDtThatIsNotTheControlPeriod) {
  QuadrotorSwarm swarm(line_controller(0.2), {RobotSpec{0, Vec3(0, 0, 0), {}}}, VehicleConfig{}, PipelineConfig{});
  SimulationConfig cfg;
  cfg.dt = 0.01;
  cfg.duration = 0.1;
  EXPECT_THROW(run(swarm, cfg), InputError);
}


// sim::Vehicle, the pipeline the world flies too: a motion-capture sample
// taken at tick k is the estimate from tick k + latency on, and the
// velocity estimate is the finite difference of two samples over their
// timestamps (no filter, no noise: exact).
TEST(Vehicle, MocapSampleArrivesLatencyTicksLater) {
  PipelineConfig pipe;
  pipe.mocap_rate = 100;        // samples at ticks 0, 10, 20, ... (P = 1000)
  pipe.mocap_latency = 0.005;   // 5 ticks
  pipe.mocap_noise = 0.0;
  pipe.velocity_filter.reset();
  const VehiclePipeline vp(VehicleConfig{}, pipe);
  ASSERT_EQ(vp.mocap_delay_ticks(), 5);
  const Vec3 q0(1.0, 2.0, 3.0);
  Vehicle v(vp, q0, 0);
  v.shape(vp, Vec3(0.2, 0.0, 0.0), 0.02);  // eq. (8): move along x
  v.deliver();
  Vec3 p10(0, 0, 0);
  for (std::int64_t k = 0; k <= 15; ++k) {
    if (k == 10) p10 = v.state().position;  // what tick 10 samples (before its step)
    v.sense(vp, k, vp.mocap_samples_at(k), vp.tick_time(k));
    if (k < 15) {
      EXPECT_EQ(v.estimated_position(), q0) << "tick " << k;  // the tick-0 sample (= q0), from tick 5 on
      EXPECT_EQ(v.estimated_velocity(), Vec3::Zero());
    }
    if (k < 15) v.actuate(vp, Vec3(0.2, 0.0, 0.0));
  }
  ASSERT_GT(p10.x(), q0.x());  // the vehicle moved
  EXPECT_EQ(v.estimated_position(), p10);
  EXPECT_EQ(v.estimated_velocity(), (p10 - q0) / (vp.tick_time(10) - vp.tick_time(0)));
}

}  // namespace
}  // namespace perimeter::sim
