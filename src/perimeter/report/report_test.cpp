// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "perimeter/core/error.hpp"
#include "perimeter/curve/expression_function.hpp"
#include "perimeter/report/curve_trace.hpp"
#include "perimeter/report/plot_data.hpp"
#include "perimeter/io/run_folder.hpp"
#include "perimeter/sim/swarm_engine.hpp"

namespace perimeter::report {
namespace {

namespace fs = std::filesystem;

// The paper curve in polar form: alpha1 = r^4 (a c^4 - b c^2 s^2 + c_ s^4) - 1
// with c = cos(theta), s = sin(theta), so on alpha1 = 0:
// r(theta) = (a c^4 - b c^2 s^2 + c_ s^4)^(-1/4); and z = Phi = d r^2 - e.
double paper_r(double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  return std::pow(0.3 * c * c * c * c - 0.03 * c * c * s * s + 0.3 * s * s * s * s, -0.25);
}

TEST(CurveTrace, PaperCurveIsOneClosedLoopOnGamma) {
  const curve::Curve gamma = curve::make_paper_curve();
  const auto pieces = trace_curve(gamma, TraceBox{-3, 3, -3, 3});
  ASSERT_EQ(pieces.size(), 1u);
  EXPECT_TRUE(pieces[0].closed);
  const auto& pts = pieces[0].points;
  ASSERT_GT(pts.size(), 200u);
  std::vector<double> angles;
  for (const Vec3& q : pts) {
    const curve::CurveSample s = gamma.evaluate(q);
    EXPECT_LT(std::abs(s.alpha1), 1e-12);  // Newton along the exact gradient
    EXPECT_LT(std::abs(s.alpha2), 1e-12);  // z = Phi / sigma, eq. (2)
    const double th = std::atan2(q.y(), q.x());
    EXPECT_NEAR(std::hypot(q.x(), q.y()), paper_r(th), 1e-11);
    EXPECT_NEAR(q.z(), -0.5 * (q.x() * q.x() + q.y() * q.y()) - 1.0, 1e-12);
    angles.push_back(th);
  }
  // The loop goes round once: consecutive points are close in angle and
  // every direction is covered (largest gap below 2 pi / 100).
  std::sort(angles.begin(), angles.end());
  double gap = angles.front() + 2 * std::numbers::pi - angles.back();
  for (std::size_t k = 1; k < angles.size(); ++k) gap = std::max(gap, angles[k] - angles[k - 1]);
  EXPECT_LT(gap, 2 * std::numbers::pi / 100);
}

TEST(CurveTrace, SmallCurveInAHugeBoxKeepsFullResolution) {
  // A 10^4-robot team spreads over ~140 m around a curve of radius ~1.4 m:
  // the coarse grid (0.5 m cells) finds the loop, the retrace on its own box
  // resolves it.
  const curve::Curve gamma = curve::make_paper_curve();
  const auto pieces = trace_curve(gamma, TraceBox{-100, 100, -100, 100});
  ASSERT_EQ(pieces.size(), 1u);
  EXPECT_TRUE(pieces[0].closed);
  EXPECT_GT(pieces[0].points.size(), 300u);
  for (const Vec3& q : pieces[0].points) EXPECT_NEAR(std::hypot(q.x(), q.y()), paper_r(std::atan2(q.y(), q.x())), 1e-11);
}

TEST(CurveTrace, BoxCuttingTheCurveGivesOpenPiecesEndingAtTheBox) {
  // Given the right half-plane only, x in [0.5, 3]: the curve crosses x = 0.5
  // twice, so one open piece whose ends lie within one cell of the box edge.
  const curve::Curve gamma = curve::make_paper_curve();
  const TraceBox box{0.5, 3, -3, 3};
  const auto pieces = trace_curve(gamma, box, TraceParams{200, 8});
  ASSERT_EQ(pieces.size(), 1u);
  EXPECT_FALSE(pieces[0].closed);
  const double cell = 6.0 / 200;
  EXPECT_LT(pieces[0].points.front().x() - 0.5, cell);
  EXPECT_LT(pieces[0].points.back().x() - 0.5, cell);
}

TEST(CurveTrace, TwoCirclesAreTwoLoops) {
  // alpha1 = ((x-2)^2 + y^2 - 1) ((x+2)^2 + y^2 - 1): two unit circles.
  const curve::Curve c(curve::make_expression_function("((x-2)^2 + y^2 - 1)*((x+2)^2 + y^2 - 1)"),
                       curve::make_expression_function("0.5*x"), 2.0);
  const auto pieces = trace_curve(c, TraceBox{-4, 4, -2, 2});
  ASSERT_EQ(pieces.size(), 2u);
  for (const auto& p : pieces) {
    EXPECT_TRUE(p.closed);
    const double cx = p.points.front().x() > 0 ? 2.0 : -2.0;
    for (const Vec3& q : p.points) {
      EXPECT_NEAR(std::hypot(q.x() - cx, q.y()), 1.0, 1e-12);
      EXPECT_DOUBLE_EQ(q.z(), 0.25 * q.x());  // sigma z = Phi = 0.5 x
    }
  }
}

TEST(EmergencyFlags, ByHand) {
  // r~ = 0.6, eps = 0.1: the band is Delta < 2 r~ + eps = 1.3 (Def. 4).
  // Robots 0 and 1 are 1.25 apart: both inside. Robot 2 is 1.35 from robot 1
  // and farther from 0: free. Robot 3 is 1.25 from robot 4 but senses only
  // R = 1.2, so it does not detect 4 (Def. 1): free; robot 4 (R = 1.4) stops.
  const std::vector<Vec3> q{{0, 0, 0}, {1.25, 0, 0}, {2.6, 0, 0}, {0, 10, 0}, {1.25, 10, 0}};
  const std::vector<double> R{1.4, 1.4, 1.4, 1.2, 1.4};
  const std::vector<bool> f = emergency_flags(q, R, 0.6, 0.1);
  EXPECT_EQ(f, (std::vector<bool>{true, true, false, false, true}));
  // Exactly at 2 r~ + eps: delta* = 1, no stop.
  EXPECT_EQ(emergency_flags({{0, 0, 0}, {1.3, 0, 0}}, {1.4, 1.4}, 0.6, 0.1), (std::vector<bool>{false, false}));
}

class RunFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("report_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path write(const char* name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  fs::path dir_;
};

TEST_F(RunFiles, MetricsWithEmptyFields) {
  const auto p = write("metrics.csv", "t,W,min_distance,min_clearance,sum_speed\n0,2.5,,,0.4\n0.02,1.5,1.3,0.7,0.35\n");
  const io::MetricsTable m = io::read_metrics_csv(p);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_FALSE(m.min_distance[0].has_value());
  EXPECT_EQ(*m.min_distance[1], 1.3);
  EXPECT_EQ(m.W[1], 1.5);
  EXPECT_EQ(m.sum_speed[0], 0.4);
}

TEST_F(RunFiles, MalformedRowNamesFileAndLine) {
  const auto p = write("metrics.csv", "t,W,min_distance,min_clearance,sum_speed\n0,2.5,,,0.4\n0.02,abc,1.3,0.7,0.35\n");
  try {
    io::read_metrics_csv(p);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("metrics.csv:3: expected a number, got 'abc'"), std::string::npos) << e.what();
  }
  const auto q = write("m2.csv", "t,W,sum_speed\n");
  EXPECT_THROW(io::read_metrics_csv(q), InputError);
}

TEST_F(RunFiles, FramesAreGroupedByTime) {
  const std::string h = "t,id,x,y,z,vx,vy,vz,alpha1,alpha2,phi,lambda,rho\n";
  const auto p = write("trajectory.csv", h +
                                             "0,0,1,2,3,0,0,0,0,0,1,1,1\n"
                                             "0,1,4,5,6,0,0,0,0,0,1,1,1\n"
                                             "0.5,0,1.5,2,3,0,0,0,0,0,0.5,0.25,1\n"
                                             "0.5,1,4.5,5,6,0,0,0,0,0,1,1,0\n");
  std::vector<double> ts;
  std::vector<std::size_t> sizes;
  double phi = 0, x = 0;
  const std::size_t n = io::for_each_frame(p, [&](double t, std::span<const io::TrajectoryRow> rows) {
    ts.push_back(t);
    sizes.push_back(rows.size());
    phi = rows[0].phi;
    x = rows[1].q.x();
    return true;
  });
  EXPECT_EQ(n, 2u);
  EXPECT_EQ(ts, (std::vector<double>{0, 0.5}));
  EXPECT_EQ(sizes, (std::vector<std::size_t>{2, 2}));
  EXPECT_EQ(phi, 0.5);
  EXPECT_EQ(x, 4.5);
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// crowded_8 (eight robots on the paper's curve: emergency stops and
// yielding all along) simulated into a run folder, kinematic: the controller
// sees the logged positions exactly, so the recorded states (Def. 4, Def. 6)
// and their re-derivation from positions must agree.
fs::path crowded_run(const fs::path& dir, double duration) {
  io::Scenario sc = io::load_scenario_file(std::string(PERIMETER_SOURCE_DIR) + "/scenarios/crowded_8.yaml");
  sc.simulation.duration = duration;
  io::RunWriter w(dir, sc, 5);
  sim::SwarmEngine swarm(control::Controller(sc.curve, sc.team), sc.robots);  // as `perimeter run`
  const auto s = sim::run(swarm, sc.simulation, &w);
  w.commit(s, 0.0);
  return dir;
}

TEST_F(RunFiles, RecordedStatesGiveTheFiguresOfTheirRederivation) {
  // Given a new run folder (with modulation_state.csv)
  const fs::path run = crowded_run(dir_ / "run", 30.0);
  ASSERT_TRUE(fs::exists(run / io::run_folder::kModulationStateCsv));
  fs::create_directories(dir_ / "recorded");
  fs::create_directories(dir_ / "rederived");
  fs::create_directories(dir_ / "old");
  // When plotted from the recorded states and with the states re-derived
  const PlotDataInfo a = prepare_plot_data(run, dir_ / "recorded");
  PlotDataOptions o;
  o.rederive_states = true;
  const PlotDataInfo b = prepare_plot_data(run, dir_ / "rederived", o);
  EXPECT_TRUE(a.states_recorded);
  EXPECT_FALSE(b.states_recorded);
  // Then paths.csv and team.csv are the same bytes
  const std::string team = slurp(dir_ / "recorded" / "team.csv");
  EXPECT_EQ(slurp(dir_ / "recorded" / "paths.csv"), slurp(dir_ / "rederived" / "paths.csv"));
  EXPECT_EQ(team, slurp(dir_ / "rederived" / "team.csv"));
  // and both states occur (the comparison is not vacuous): some frame has
  // an emergency stop, some a robot yielding.
  std::istringstream rows(team);
  std::string line;
  std::getline(rows, line);
  std::size_t emergencies = 0, yielding = 0;
  while (std::getline(rows, line)) {
    const auto c1 = line.find(','), c2 = line.rfind(',');
    emergencies += std::stoul(line.substr(c1 + 1, c2 - c1 - 1));
    yielding += std::stoul(line.substr(c2 + 1));
  }
  EXPECT_GT(emergencies, 0u);
  EXPECT_GT(yielding, 0u);
  EXPECT_NE(slurp(dir_ / "recorded" / "info.json").find("\"states\": \"recorded\""), std::string::npos);
  // A folder of an older version (no modulation_state.csv) takes the fallback.
  fs::remove(run / io::run_folder::kModulationStateCsv);
  const PlotDataInfo c = prepare_plot_data(run, dir_ / "old");
  EXPECT_FALSE(c.states_recorded);
  EXPECT_EQ(slurp(dir_ / "old" / "team.csv"), team);
  EXPECT_NE(slurp(dir_ / "old" / "info.json").find("\"states\": \"re-derived\""), std::string::npos);
}

TEST_F(RunFiles, RecordedStatesWinOverPositions) {
  // Given a run folder whose recorded state says emergency where the
  // positions show none (as a noisy sensor or a quadrotor's motion capture can)
  const fs::path run = crowded_run(dir_ / "run", 1.0);
  std::string states = slurp(run / io::run_folder::kModulationStateCsv);
  const std::size_t row = states.find('\n') + 1;  // t = 0, robot 0: free at the start
  ASSERT_EQ(states.substr(row, 9), "0,0,free\n");
  states.replace(row, 9, "0,0,emergency\n");
  std::ofstream(run / io::run_folder::kModulationStateCsv, std::ios::binary) << states;
  fs::create_directories(dir_ / "plot");
  prepare_plot_data(run, dir_ / "plot");
  // Then the figure shows the recorded stop
  const std::string paths = slurp(dir_ / "plot" / "paths.csv");
  const std::size_t first = paths.find('\n') + 1;
  EXPECT_EQ(paths.substr(first, 4), "0,0,");
  EXPECT_EQ(paths.substr(paths.find('\n', first) - 2, 2), ",1");
  EXPECT_EQ(slurp(dir_ / "plot" / "team.csv").substr(0, 27), "t,emergency,yielding\n0,1,0\n");
  // and a state file that does not match the trajectory is an error naming it
  states.replace(row, 14, "0,3,emergency\n");
  std::ofstream(run / io::run_folder::kModulationStateCsv, std::ios::binary) << states;
  try {
    prepare_plot_data(run, dir_ / "plot");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("modulation_state.csv:2: t, id = 0, 3, expected the trajectory's row t = 0, robot 0"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace perimeter::report
