// SPDX-License-Identifier: MIT
// The Sec. 5 experiments through the quadrotor pipeline: Fig. 8 converges
// without collision, the same team converges as kinematic robots and as
// quadrotors, runs are deterministic, and the scenario sections parse.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "perimeter/core/error.hpp"
#include "perimeter/io/run_folder.hpp"
#include "perimeter/io/scenario.hpp"
#include "perimeter/sim/reference_swarm.hpp"
#include "perimeter/sim/quadrotor_swarm.hpp"
#include "perimeter/sim/simulation.hpp"

namespace perimeter {
namespace {

const std::string kScenarios = std::string(PERIMETER_SOURCE_DIR) + "/scenarios/";

// Time to W < 1% W(0) on fig8_quadrotor.yaml, measured (seed 1, W(0) =
// 5.919): 18.2 s as quadrotors (W = 0.032 at 20 s), 18.9 s as kinematic
// robots (W = 0.041 at 20 s). The tests fly 20 s.
constexpr double kFig8Duration = 20.0;

struct WRecorder final : sim::StepObserver {
  std::vector<double> W, min_distance;
  void on_state(std::size_t, double, const sim::SwarmView&, const metrics::StepMetrics& m) override {
    W.push_back(m.W);
    min_distance.push_back(m.min_distance);
  }
};

metrics::RunSummary fly(const io::Scenario& sc, sim::StepObserver* obs = nullptr,
                        std::vector<sim::VehicleTracking>* tracking = nullptr) {
  sim::QuadrotorSwarm swarm(control::Controller(sc.curve, sc.team), sc.robots, sc.vehicle, sc.pipeline);
  const auto s = sim::run(swarm, sc.simulation, obs);
  if (tracking) *tracking = swarm.tracking();
  return s;
}

TEST(Fig8Quadrotor, ConvergesWithoutComingCloserThanTwoBodyRadii) {
  // Given the Fig. 8 team (six hummingbirds, R = 1.4, r~ = 0.6) on the pipeline
  io::Scenario sc = io::load_scenario_file(kScenarios + "fig8_quadrotor.yaml");
  ASSERT_EQ(sc.model, config::Model::quadrotor);
  ASSERT_EQ(sc.robots.size(), 6u);
  sc.simulation.duration = kFig8Duration;
  // When it flies
  WRecorder rec;
  std::vector<sim::VehicleTracking> tr;
  const metrics::RunSummary s = fly(sc, &rec, &tr);
  // Then no two vehicles ever come closer than 0.6 m (= 2 r: the bodies never
  // touch) and W falls below 1% of W(0).
  ASSERT_EQ(rec.W.size(), sc.simulation.steps() + 1);
  for (std::size_t k = 0; k < rec.min_distance.size(); ++k) {
    ASSERT_GE(rec.min_distance[k], 0.6) << "step " << k;
  }
  EXPECT_EQ(s.collisions, 0u);
  EXPECT_LT(rec.W.back(), 0.01 * rec.W.front());
  EXPECT_NEAR(rec.W.front(), s.initial_W, 0.0);
  // Every vehicle flew upright, and tracked its command on average to a few cm/s.
  ASSERT_EQ(tr.size(), 6u);
  for (const auto& v : tr) {
    EXPECT_LT(v.max_tilt_deg, 45.0) << "vehicle " << v.id;
    EXPECT_LT(v.rms_velocity_error, 0.1) << "vehicle " << v.id;
  }
}

TEST(Fig8Quadrotor, SameTeamConvergesAsKinematicRobotsAndAsQuadrotors) {
  io::Scenario sc = io::load_scenario_file(kScenarios + "fig8_quadrotor.yaml");
  sc.simulation.duration = kFig8Duration;
  WRecorder quad, kin;
  fly(sc, &quad);
  io::Scenario k = sc;
  k.model = config::Model::kinematic;
  sim::ReferenceSwarm swarm(control::Controller(k.curve, k.team), k.robots);
  sim::run(swarm, k.simulation, &kin);
  // Same curve, same start: the same W(0) (the vehicles start hovering at the
  // robots' positions), and both reach W < 1% W(0).
  ASSERT_EQ(quad.W.size(), kin.W.size());
  EXPECT_DOUBLE_EQ(quad.W.front(), kin.W.front());
  EXPECT_LT(kin.W.back(), 0.01 * kin.W.front());
  EXPECT_LT(quad.W.back(), 0.01 * quad.W.front());
  // And the quadrotors follow the kinematic W closely half-way (same
  // commands up to tracking lag): within 20% at t = 10 s (measured 0.708
  // against 0.812).
  const std::size_t mid = quad.W.size() / 2;
  EXPECT_NEAR(quad.W[mid], kin.W[mid], 0.2 * kin.W[mid]);
}

TEST(Fig8Crazyflie, ConvergesWithoutCollision) {
  // Given the Fig. 8 team flown by Crazyflies (RotorPy's parameters, gains
  // retuned in the scenario file: omega_q = 0.6 rad/s)
  io::Scenario sc = io::load_scenario_file(kScenarios + "fig8_crazyflie.yaml");
  ASSERT_EQ(sc.robots.size(), 6u);
  EXPECT_EQ(sc.vehicle.params.mass, 0.03);
  EXPECT_EQ(sc.vehicle.params.tau_m, 0.072);
  EXPECT_EQ(sc.vehicle.gains.k_q, 0.0108);
  sc.simulation.duration = kFig8Duration;
  // When it flies 20 s
  WRecorder rec;
  std::vector<sim::VehicleTracking> tr;
  const metrics::RunSummary s = fly(sc, &rec, &tr);
  // Then at every control step every pair stays apart by at least
  // r_i + r_j = 0.6 m (no collision; measured minimum 1.28 m), and W falls
  // below 1% of W(0) = 5.92 (measured 0.012, seeds 1-3: 0.008-0.016).
  ASSERT_EQ(rec.min_distance.size(), sc.simulation.steps() + 1);
  for (std::size_t k = 0; k < rec.min_distance.size(); ++k) {
    ASSERT_GE(rec.min_distance[k], 0.6) << "step " << k;
  }
  EXPECT_EQ(s.collisions, 0u);
  EXPECT_GE(s.min_clearance, 0.0);
  EXPECT_LT(rec.W.back(), 0.01 * rec.W.front());
  for (const auto& v : tr) {
    EXPECT_LT(v.max_tilt_deg, 20.0) << "vehicle " << v.id;       // measured <= 2.7
    EXPECT_LT(v.rms_velocity_error, 0.1) << "vehicle " << v.id;  // measured <= 0.065
  }
}

TEST(Fig6Quadrotor, ScenarioLoadsAndFlies) {
  io::Scenario sc = io::load_scenario_file(kScenarios + "fig6_6_quadrotor.yaml");
  EXPECT_EQ(sc.model, config::Model::quadrotor);
  sc.simulation.duration = 2.0;
  const auto s = fly(sc);
  EXPECT_EQ(s.collisions, 0u);
  EXPECT_LT(s.final_W, s.initial_W);
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Same scenario twice, and its resolved scenario.yaml: the same bytes, with
// noise, radio loss and both latencies on (every random stream in use).
TEST(QuadrotorDeterminism, SameScenarioSameBytes) {
  const auto base = std::filesystem::temp_directory_path() / ("perimeter_qdet_" + std::to_string(::getpid()));
  std::filesystem::remove_all(base);
  io::Scenario sc = io::load_scenario_file(kScenarios + "fig8_quadrotor.yaml");
  sc.simulation.duration = 2.0;
  sc.pipeline.radio_loss = 0.2;
  sc.pipeline.radio_latency = 0.01;
  sc.pipeline.mocap_latency = 0.005;
  auto write = [&](const io::Scenario& s, const std::string& name) {
    io::RunWriter w(base / name, s, 1);
    std::vector<sim::VehicleTracking> tr;
    const auto summary = fly(s, &w, &tr);
    w.commit(summary, 0.0, tr);
  };
  write(sc, "a");
  write(sc, "b");
  const io::Scenario again = io::load_scenario_file((base / "a" / "scenario.yaml").string());
  write(again, "c");
  const std::string a = slurp(base / "a" / "trajectory.csv");
  EXPECT_GT(a.size(), 10000u);
  EXPECT_EQ(a, slurp(base / "b" / "trajectory.csv"));
  EXPECT_EQ(a, slurp(base / "c" / "trajectory.csv"));
  EXPECT_EQ(slurp(base / "a" / "summary.json"), slurp(base / "c" / "summary.json"));
  const std::string summary = slurp(base / "a" / "summary.json");
  EXPECT_NE(summary.find("\"vehicles\""), std::string::npos);
  EXPECT_NE(summary.find("\"max_tilt_deg\""), std::string::npos);
  // A different seed gives a different flight.
  io::Scenario other = sc;
  other.pipeline.seed = 99;
  write(other, "d");
  EXPECT_NE(a, slurp(base / "d" / "trajectory.csv"));
  std::filesystem::remove_all(base);
}

// The 1 kHz loop and the 50 Hz commands run in chunks on a thread pool: 1
// and 2 threads (and any chunk size) must give the same trajectory bytes.
// Fig. 8's six vehicles in chunks of 2 (three chunks, so the pool is used),
// with noise, loss and latencies on; and 300 vehicles on a grid (1.5 m
// apart, so every robot has neighbours and the sensing grid is exercised).
TEST(QuadrotorDeterminism, SameBytesOnOneAndTwoThreads) {
  const auto base = std::filesystem::temp_directory_path() / ("perimeter_qthreads_" + std::to_string(::getpid()));
  std::filesystem::remove_all(base);
  io::Scenario fig8 = io::load_scenario_file(kScenarios + "fig8_quadrotor.yaml");
  fig8.simulation.duration = 2.0;
  fig8.pipeline.radio_loss = 0.2;
  fig8.pipeline.radio_latency = 0.01;
  fig8.pipeline.mocap_latency = 0.005;
  const io::Scenario grid = io::parse_scenario(R"(curve: {preset: paper, a: 3e-7, b: 3e-8, c: 3e-7, d: -0.005}
team:
  augmented_radius: 0.61
  defaults: {radius: 0.3, sensing_radius: 1.4}
  generate: {layout: grid, count: 300, spacing: 1.5, columns: 20, center: [0, 0, -1]}
simulation: {model: quadrotor, duration: 0.4}
)",
                                               "grid300.yaml");
  ASSERT_EQ(grid.robots.size(), 300u);
  auto fly_to = [&](const io::Scenario& sc, const sim::QuadrotorSwarmOptions& o, const std::string& name) {
    sim::QuadrotorSwarm swarm(control::Controller(sc.curve, sc.team), sc.robots, sc.vehicle, sc.pipeline, o);
    io::RunWriter w(base / name, sc, 1);
    const auto summary = sim::run(swarm, sc.simulation, &w);
    w.commit(summary, 0.0, swarm.tracking());
    return std::make_pair(swarm.threads(), slurp(base / name / "trajectory.csv") + slurp(base / name / "summary.json"));
  };
  for (const auto& [sc, chunk] : {std::pair{fig8, std::size_t{2}}, std::pair{grid, std::size_t{64}}}) {
    const auto [t1, one] = fly_to(sc, {1, chunk}, sc.name + "_one");
    const auto [t2, two] = fly_to(sc, {2, chunk}, sc.name + "_two");
    const auto [t3, big] = fly_to(sc, {2, 100000}, sc.name + "_one_chunk");  // a single chunk: runs on the caller
    EXPECT_EQ(t1, 1u);
    EXPECT_EQ(t2, 2u);  // the pool really ran
    EXPECT_EQ(t3, 1u);
    EXPECT_GT(one.size(), 10000u);
    EXPECT_TRUE(one == two) << sc.name << ": 1 and 2 threads differ";
    EXPECT_TRUE(one == big) << sc.name << ": chunk size changed the result";
  }
  std::filesystem::remove_all(base);
}

const char* kQuadYaml = R"(curve: {preset: paper}
team:
  augmented_radius: 0.6
  defaults: {radius: 0.3, sensing_radius: 1.4}
  robots:
    - {id: 0, position: [2.2, 0.0, -1.0]}
simulation: {model: quadrotor, duration: 1}
)";

TEST(QuadrotorScenario, SectionsParseAndRoundTrip) {
  const std::string text = std::string(kQuadYaml) +
                           "vehicle: {preset: crazyflie, mass: 0.035, layout: x, k_q: 0.06}\n"
                           "pipeline: {physics_rate: 500, mocap_rate: 100, control_rate: 25, radio_rate: 50,"
                           " radio_loss: 0.1, radio_latency: 0.004, velocity_filter: none, seed: 7}\n";
  const io::Scenario sc = io::parse_scenario(text, "q.yaml");
  EXPECT_EQ(sc.vehicle.preset, "crazyflie");
  EXPECT_EQ(sc.vehicle.params.mass, 0.035);
  EXPECT_EQ(sc.vehicle.params.f_max, dynamics::QuadrotorParams::crazyflie().f_max);  // kept from the preset
  EXPECT_EQ(sc.vehicle.params.layout, dynamics::RotorLayout::x);
  EXPECT_EQ(sc.vehicle.gains.k_q, 0.06);
  EXPECT_EQ(sc.vehicle.gains.k_R, dynamics::Se3ControllerParams::crazyflie().k_R);
  EXPECT_EQ(sc.pipeline.physics_rate, 500);
  EXPECT_EQ(sc.pipeline.control_rate, 25);
  EXPECT_EQ(sc.simulation.dt, 1.0 / 25.0);  // the control period
  EXPECT_FALSE(sc.pipeline.velocity_filter.has_value());
  EXPECT_EQ(sc.pipeline.seed, 7u);
  const io::Scenario back = io::parse_scenario(io::to_yaml(sc), "back.yaml");
  EXPECT_EQ(io::to_yaml(back), io::to_yaml(sc));
  EXPECT_EQ(back.vehicle.params.mass, 0.035);
  EXPECT_EQ(back.pipeline.radio_latency, 0.004);
  // A free rotor geometry (issue 18) has no YAML form: refused, never written as plus or x
  io::Scenario custom = sc;
  custom.vehicle.params = dynamics::QuadrotorParams::crazyflie_rotorpy();
  try {
    (void)io::to_yaml(custom);
    ADD_FAILURE() << "a custom layout was written";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("vehicle.layout: a custom rotor geometry"), std::string::npos) << e.what();
  }
}

TEST(QuadrotorScenario, ErrorsNameTheField) {
  auto error = [](const std::string& text) {
    try {
      io::parse_scenario(text, "q.yaml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string q = kQuadYaml;
  EXPECT_NE(error(q + "pipeline: {control_rate: 30}\n").find("q.yaml:8:"), std::string::npos);
  EXPECT_NE(error(q + "pipeline: {control_rate: 30}\n").find("pipeline.control_rate: expected an integer divisor"),
            std::string::npos);
  EXPECT_NE(error(q + "pipeline: {mocap_latency: .inf}\n").find("pipeline.mocap_latency: expected a finite"),
            std::string::npos);
  EXPECT_NE(error(q + "vehicle: {arm: 0}\n").find("vehicle.arm: expected a number > 0"), std::string::npos);
  std::string kin = q;
  kin.replace(kin.find("model: quadrotor"), 16, "model: kinematic");
  EXPECT_NE(error(kin + "pipeline: {seed: 3}\n").find("pipeline: only used with simulation.model: quadrotor"),
            std::string::npos);
  std::string dt = q;
  dt.replace(dt.find("duration: 1"), 11, "duration: 1, dt: 0.03");
  EXPECT_NE(error(dt).find("simulation.dt: with model quadrotor"), std::string::npos);
}

}  // namespace
}  // namespace perimeter
