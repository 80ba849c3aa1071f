// SPDX-License-Identifier: MIT
// Whole-swarm behaviour on the shipped scenarios (Theorem 1, Lemma 2) and
// determinism of the run folder.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "perimeter/io/run_folder.hpp"
#include "perimeter/io/scenario.hpp"
#include "perimeter/sim/reference_swarm.hpp"
#include "perimeter/sim/simulation.hpp"
#include "perimeter/sim/swarm_engine.hpp"

namespace perimeter {
namespace {

const std::string kScenarios = std::string(PERIMETER_SOURCE_DIR) + "/scenarios/";

metrics::RunSummary run(const io::Scenario& sc) {
  sim::ReferenceSwarm swarm(control::Controller(sc.curve, sc.team), sc.robots);
  return sim::run(swarm, sc.simulation);
}

class PaperTeams : public ::testing::TestWithParam<std::string> {};

// Theorem 1: the paper's teams converge to Gamma with no collision; with
// R = 1.4 (consistent parameters) the separation never drops below
// 2 r~ (the emergency stop of Def. 4 holds).
TEST_P(PaperTeams, ConvergeWithoutCollision) {
  const io::Scenario sc = io::load_scenario_file(kScenarios + GetParam() + ".yaml");
  const metrics::RunSummary s = run(sc);
  EXPECT_TRUE(s.converged) << "final max V " << s.final_max_V;
  EXPECT_FALSE(s.deadlock);
  EXPECT_EQ(s.collisions, 0u);
  EXPECT_GT(s.min_clearance, 0.0);
  EXPECT_LT(s.final_W, 1e-4 * static_cast<double>(sc.robots.size()));
  EXPECT_LT(s.final_W, 1e-6 * s.initial_W);
  if (sc.robots[0].params.sensing_radius > 1.3) EXPECT_GE(s.min_distance, 2 * sc.team.augmented_radius);
  EXPECT_EQ(s.non_converged_count, std::optional<std::size_t>(0));  // measured: nobody left behind
  EXPECT_TRUE(s.non_converged.empty());
}

INSTANTIATE_TEST_SUITE_P(Fig6, PaperTeams,
                         ::testing::Values("fig6_2", "fig6_4", "fig6_6", "fig6_2_r14", "fig6_4_r14",
                                           "fig6_6_r14"));

// Lemma 2: eight robots do not fit on the paper's curve; the run is a deadlock.
TEST(CrowdedTeam, IsReportedAsDeadlock) {
  const io::Scenario sc = io::load_scenario_file(kScenarios + "crowded_8.yaml");
  const metrics::RunSummary s = run(sc);
  EXPECT_FALSE(s.converged);
  EXPECT_TRUE(s.deadlock);
  EXPECT_EQ(s.collisions, 0u);
  EXPECT_LT(s.tail_max_sum_speed, 1e-3 * 8 * 0.2);
}

// Issue 18: `deadlock` is a team verdict, false while most of the team
// circulates; the robots that did not converge are reported one by one, by
// id and reason. Robot 0 starts at the centre of the circle alpha1 = x^2 +
// y^2 - 4, where grad alpha1 = 0: every term of eq. (4) vanishes (grad
// alpha1^2 = 2 alpha1 grad alpha1 = 0, alpha2 = z + 1 = 0, t = grad alpha1 x
// grad alpha2 = 0), so it never moves, with V = alpha1^2 = 16, 2 m from the
// two robots circulating on Gamma (beyond R = 1.4: nobody modulates it).
TEST(NonConverged, OneRobotStuckAtACriticalPointIsNamed) {
  const io::Scenario sc = io::parse_scenario(
      "curve: {alpha1: \"x^2 + y^2 - 4\", phi: \"-1\"}\n"
      "team:\n  augmented_radius: 0.6\n  robots:\n"
      "    - {id: 7, position: [0, 0, -1]}\n    - {id: 3, position: [2, 0, -1]}\n"
      "    - {id: 5, position: [-2, 0, -1]}\n"
      "simulation: {duration: 20}\n",
      "stuck.yaml");
  const metrics::RunSummary s = run(sc);
  EXPECT_FALSE(s.converged);
  EXPECT_FALSE(s.deadlock);  // the other two circulate at v_max
  ASSERT_EQ(s.non_converged_count, std::optional<std::size_t>(1));
  ASSERT_EQ(s.non_converged.size(), 1u);
  const metrics::NonConvergedRobot& r = s.non_converged[0];
  EXPECT_EQ(r.id, 7);
  EXPECT_EQ(r.reason, metrics::NonConvergedRobot::Reason::critical_point);
  EXPECT_EQ(r.V, 16.0);
  EXPECT_EQ(r.tail_V, 16.0);
  EXPECT_EQ(r.speed, 0.0);
  EXPECT_EQ(r.position, Vec3(0, 0, -1));
  EXPECT_STREQ(metrics::to_string(r.reason), "critical_point");
}

// Lemma 2's deadlock: every robot left off Gamma is held by a neighbour.
TEST(NonConverged, DeadlockedRobotsAreBlocked) {
  const metrics::RunSummary s = run(io::load_scenario_file(kScenarios + "crowded_8.yaml"));
  ASSERT_TRUE(s.deadlock);
  ASSERT_GE(s.non_converged_count.value_or(0), 1u);
  EXPECT_EQ(s.non_converged.size(), *s.non_converged_count);
  for (const auto& r : s.non_converged) {
    EXPECT_EQ(r.reason, metrics::NonConvergedRobot::Reason::blocked) << r.id;
    EXPECT_GT(r.V, 1e-4);
  }
}

// Cut short (5 s of the 60 the team needs), every robot is still on its way.
TEST(NonConverged, ARunTooShortIsStillApproaching) {
  io::Scenario sc = io::load_scenario_file(kScenarios + "fig6_6_r14.yaml");
  sc.simulation.duration = 5.0;
  const metrics::RunSummary s = run(sc);
  ASSERT_FALSE(s.converged);
  EXPECT_FALSE(s.deadlock);
  EXPECT_EQ(s.non_converged_count, std::optional<std::size_t>(6));
  for (const auto& r : s.non_converged) {
    EXPECT_EQ(r.reason, metrics::NonConvergedRobot::Reason::approaching) << r.id;
    EXPECT_LT(r.V, r.tail_V);
    EXPECT_GT(r.speed, 1e-3 * 0.2);
  }
}

// The reasons by hand: still (|v| < 1e-3 v_max = 2e-4) with or without a
// modulating neighbour; moving with V_i falling or not.
TEST(NonConverged, Classification) {
  using R = metrics::NonConvergedRobot::Reason;
  EXPECT_EQ(metrics::classify_non_converged(1e-4, 0.2, false, 1.0, 1.0), R::critical_point);
  EXPECT_EQ(metrics::classify_non_converged(1e-4, 0.2, true, 1.0, 1.0), R::blocked);
  EXPECT_EQ(metrics::classify_non_converged(3e-4, 0.2, true, 0.5, 1.0), R::approaching);
  EXPECT_EQ(metrics::classify_non_converged(3e-4, 0.2, false, 1.0, 1.0), R::not_approaching);
  EXPECT_EQ(metrics::classify_non_converged(3e-4, 0.2, false, 2.0, 1.0), R::not_approaching);
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Same scenario twice: identical trajectory bytes. And the resolved
// scenario.yaml repeats the run exactly.
TEST(Determinism, SameScenarioSameBytes) {
  const auto base = std::filesystem::temp_directory_path() / ("perimeter_det_" + std::to_string(::getpid()));
  std::filesystem::remove_all(base);
  auto write = [&](const io::Scenario& sc, const std::string& name) {
    io::RunWriter w(base / name, sc, 1);
    sim::ReferenceSwarm swarm(control::Controller(sc.curve, sc.team), sc.robots);
    const auto s = sim::run(swarm, sc.simulation, &w);
    w.commit(s, 0.0);
  };
  const io::Scenario sc = io::parse_scenario(io::default_scenario_yaml(), "<default>");
  write(sc, "a");
  write(sc, "b");
  const io::Scenario again = io::load_scenario_file((base / "a" / "scenario.yaml").string());
  write(again, "c");
  const std::string a = slurp(base / "a" / "trajectory.csv");
  EXPECT_GT(a.size(), 100000u);
  EXPECT_EQ(a, slurp(base / "b" / "trajectory.csv"));
  EXPECT_EQ(a, slurp(base / "c" / "trajectory.csv"));
  EXPECT_EQ(slurp(base / "a" / "metrics.csv"), slurp(base / "c" / "metrics.csv"));
  std::filesystem::remove_all(base);
}

// The large-team engine writes the same trajectory, byte for byte, as the
// reference simulator, and the same run folder on 1 and 2 threads (Box2D v3's
// cross-thread determinism), also with --log-every.
TEST(Determinism, EngineMatchesReferenceOnAnyThreadCount) {
  const auto base = std::filesystem::temp_directory_path() / ("perimeter_eng_" + std::to_string(::getpid()));
  std::filesystem::remove_all(base);
  io::Scenario sc = io::parse_scenario(
      "curve: {preset: paper}\n"
      "team:\n  augmented_radius: 0.61\n  defaults: {radius: 0.3, sensing_radius: 1.5}\n"
      "  generate: {layout: random, count: 60, radius: 4.5, z_range: [-3, 0], seed: 11}\n"
      "simulation: {duration: 20}\n",
      "crowd.yaml");
  for (const std::size_t every : {1u, 7u}) {
    {
      io::RunWriter w(base / "ref", sc, every);
      sim::ReferenceSwarm swarm(control::Controller(sc.curve, sc.team), sc.robots);
      w.commit(sim::run(swarm, sc.simulation, &w), 0.0);
    }
    for (const unsigned threads : {1u, 2u}) {
      sim::EngineOptions opt;
      opt.threads = threads;
      opt.chunk = 16;
      const std::string name = "eng" + std::to_string(threads);
      io::RunWriter w(base / name, sc, every);
      sim::SwarmEngine engine(control::Controller(sc.curve, sc.team), sc.robots, opt);
      w.commit(sim::run(engine, sc.simulation, &w, every), 0.0);
    }
    const std::string ref = slurp(base / "ref" / "trajectory.csv");
    EXPECT_EQ(ref, slurp(base / "eng1" / "trajectory.csv"));
    EXPECT_EQ(ref, slurp(base / "eng2" / "trajectory.csv"));
    EXPECT_EQ(slurp(base / "eng1" / "metrics.csv"), slurp(base / "eng2" / "metrics.csv"));
    EXPECT_GT(ref.size(), 1000u);
  }
  std::filesystem::remove_all(base);
}

// The trajectory file is an exact zero-order-hold record: parsing it back,
// q(t + dt) = q(t) + dt v(t) bit for bit (shortest round-trip numbers).
TEST(RunFolder, TrajectoryIsExactZeroOrderHold) {
  const auto dir = std::filesystem::temp_directory_path() / ("perimeter_zoh_" + std::to_string(::getpid()));
  io::Scenario sc = io::load_scenario_file(kScenarios + "fig6_4_r14.yaml");
  sc.simulation.duration = 2.0;
  {
    io::RunWriter w(dir, sc, 1);
    sim::ReferenceSwarm swarm(control::Controller(sc.curve, sc.team), sc.robots);
    const auto s = sim::run(swarm, sc.simulation, &w);
    w.commit(s, 0.0);
  }
  std::ifstream in(dir / "trajectory.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "t,id,x,y,z,vx,vy,vz,alpha1,alpha2,phi,lambda,rho");
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, ',')) r.push_back(std::stod(f));
    ASSERT_EQ(r.size(), 13u);
    rows.push_back(r);
  }
  const std::size_t n = sc.robots.size();
  ASSERT_EQ(rows.size(), n * (sc.simulation.steps() + 1));
  for (std::size_t k = 0; k + n < rows.size(); ++k) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(rows[k + n][2 + c], rows[k][2 + c] + sc.simulation.dt * rows[k][5 + c]);
    }
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace perimeter
