// SPDX-License-Identifier: MIT
#include "perimeter/io/run_folder.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>
#include <sstream>

#include "perimeter/core/error.hpp"
#include "perimeter/io/scenario_run.hpp"

#include <algorithm>
#include <cmath>

namespace perimeter::io {
namespace {

namespace fs = std::filesystem;
using control::ModulationState;

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("perimeter_run_folder_test_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Two robots (ids 4, 2), three frames; robot 4 yields at frame 1, robot 2
// stops at frame 2. Field k of robot i at frame f is f + 0.25 i + k / 16,
// with -0.0 for robot 2's vz at frame 0 (signs of zeros survive).
void write_run(const fs::path& dir, TrajectoryFormat format) {
  RunFolderWriter::Options o;
  o.trajectory = format;
  o.events = true;
  o.ids = {4, 2};
  RunFolderWriter w(dir, o);
  const int ids[2] = {4, 2};
  const ModulationState states[3][2] = {{ModulationState::free, ModulationState::free},
                                        {ModulationState::yielding, ModulationState::free},
                                        {ModulationState::free, ModulationState::emergency}};
  for (int f = 0; f < 3; ++f) {
    std::vector<double> v;
    for (int i = 0; i < 2; ++i)
      for (int k = 0; k < 11; ++k) v.push_back(f + 0.25 * i + k / 16.0);
    if (f == 0) v[11 + 5] = -0.0;
    w.write_frame(0.5 * f, static_cast<std::uint64_t>(10 * f), ids, v, states[f]);
    metrics::StepMetrics m;
    m.W = 3.0 - f;
    m.min_distance = f == 0 ? std::numeric_limits<double>::infinity() : 1.5;
    m.min_clearance = 0.9;
    m.sum_speed = 0.4;
    w.write_metrics(0.5 * f, m);
  }
  w.write_event(0.5, 4, "agent_running", "a, b");
  w.commit("name: x\n", "{\"converged\": true}\n");
}

TEST(RunFolder, CsvFilesAreTheSchemasColumnsInOrder) {
  const fs::path d = temp_dir("csv");
  write_run(d, TrajectoryFormat::csv);
  const std::string traj = slurp(d / run_folder::kTrajectoryCsv);
  EXPECT_EQ(traj.substr(0, traj.find('\n') + 1), "t,id,x,y,z,vx,vy,vz,alpha1,alpha2,phi,lambda,rho\n");
  // Row 2 (frame 0, robot 2): shortest round-trip numbers, -0 kept.
  EXPECT_NE(traj.find("\n0,2,0.25,0.3125,0.375,0.4375,0.5,-0,0.625,"), std::string::npos) << traj;
  EXPECT_EQ(slurp(d / run_folder::kModulationStateCsv),
            "t,id,state\n0,4,free\n0,2,free\n0.5,4,yielding\n0.5,2,free\n1,4,free\n1,2,emergency\n");
  // The surveillance columns (appended, issue 16) are empty when not measured.
  EXPECT_EQ(slurp(d / run_folder::kMetricsCsv),
            "t,W,min_distance,min_clearance,sum_speed,max_idle,gap_max_ratio,gap_min_ratio\n0,3,,0.9,0.4,,,\n"
            "0.5,2,1.5,0.9,0.4,,,\n1,1,1.5,0.9,0.4,,,\n");
  EXPECT_EQ(slurp(d / run_folder::kEventsCsv), "t,id,event,detail\n0.5,4,agent_running,a; b\n");
  EXPECT_EQ(slurp(d / run_folder::kScenarioYaml), "name: x\n");
  for (const auto& e : fs::directory_iterator(d)) EXPECT_NE(e.path().extension(), ".partial") << e.path();
  EXPECT_FALSE(fs::exists(d / run_folder::kTrajectoryBin));
}

TEST(RunFolder, BothFormatsReadBackTheSameRowsAndStates) {
  const fs::path c = temp_dir("both_csv"), b = temp_dir("both_bin");
  write_run(c, TrajectoryFormat::csv);
  write_run(b, TrajectoryFormat::binary);
  ASSERT_EQ(find_trajectory(b), b / run_folder::kTrajectoryBin);
  auto read = [](const fs::path& dir) {
    std::vector<std::pair<double, std::vector<TrajectoryRow>>> out;
    FrameOptions o;
    o.states = *find_modulation_state(dir);
    const std::size_t n = for_each_frame(find_trajectory(dir), [&](double t, std::span<const TrajectoryRow> rows) {
      out.emplace_back(t, std::vector<TrajectoryRow>(rows.begin(), rows.end()));
      return true;
    }, o);
    EXPECT_EQ(n, 3u);
    return out;
  };
  const auto x = read(c), y = read(b);
  ASSERT_EQ(x.size(), 3u);
  ASSERT_EQ(y.size(), 3u);
  for (std::size_t f = 0; f < 3; ++f) {
    EXPECT_EQ(x[f].first, 0.5 * static_cast<double>(f));
    ASSERT_EQ(x[f].second.size(), 2u);
    for (std::size_t i = 0; i < 2; ++i) {
      const TrajectoryRow &p = x[f].second[i], &q = y[f].second[i];
      EXPECT_EQ(p.id, i == 0 ? 4 : 2);
      EXPECT_EQ(p.id, q.id);
      EXPECT_EQ(p.q, q.q);
      EXPECT_EQ(std::signbit(p.v.z()), std::signbit(q.v.z()));
      EXPECT_EQ(p.rho, static_cast<double>(f) + 0.25 * static_cast<double>(i) + 10 / 16.0);
      ASSERT_TRUE(p.state && q.state);
      EXPECT_EQ(*p.state, *q.state);
    }
  }
  EXPECT_TRUE(std::signbit(x[0].second[1].v.z()));
  EXPECT_EQ(*x[1].second[0].state, ModulationState::yielding);
  EXPECT_EQ(*x[2].second[1].state, ModulationState::emergency);
  EXPECT_EQ(count_frames(find_trajectory(c)), 3u);
  EXPECT_EQ(count_frames(find_trajectory(b)), 3u);
  // Without a state file the rows carry none (a folder of an older version).
  for_each_frame(find_trajectory(c), [&](double, std::span<const TrajectoryRow> rows) {
    EXPECT_FALSE(rows[0].state.has_value());
    return true;
  });
  // A frame filter hands out only the wanted frames.
  FrameOptions mid;
  mid.wanted = [](std::size_t k) { return k == 1; };
  std::vector<double> ts;
  for (const fs::path& p : {find_trajectory(c), find_trajectory(b)}) {
    EXPECT_EQ(for_each_frame(p, [&](double t, std::span<const TrajectoryRow>) {
      ts.push_back(t);
      return true;
    }, mid), 3u);
  }
  EXPECT_EQ(ts, (std::vector<double>{0.5, 0.5}));
}

TEST(RunFolder, CommitRemovesWhatAnOlderRunLeftAndAFailedRunLeavesNothing) {
  const fs::path d = temp_dir("stale");
  write_run(d, TrajectoryFormat::csv);
  ASSERT_TRUE(fs::exists(d / run_folder::kModulationStateCsv));
  {
    RunFolderWriter::Options o;
    o.trajectory = TrajectoryFormat::none;
    RunFolderWriter w(d, o);
    w.commit("name: y\n", "{}\n");
  }
  EXPECT_FALSE(fs::exists(d / run_folder::kTrajectoryCsv));
  EXPECT_FALSE(fs::exists(d / run_folder::kModulationStateCsv));
  EXPECT_FALSE(fs::exists(d / run_folder::kEventsCsv));
  EXPECT_EQ(slurp(d / run_folder::kScenarioYaml), "name: y\n");
  {
    RunFolderWriter w(d, RunFolderWriter::Options{});  // never committed
  }
  EXPECT_EQ(slurp(d / run_folder::kScenarioYaml), "name: y\n");
  for (const auto& e : fs::directory_iterator(d)) EXPECT_NE(e.path().extension(), ".partial") << e.path();
}

TEST(RunFolder, CommitRemovesTheFiguresOfAnEarlierPlotAndNothingElse) {
  // A plot's figures.json lists each figure's files; committing a new run
  // into the folder removes them, figures.json and curve.csv, and leaves a
  // user's own files, a listed path out of the folder and unlisted files.
  const fs::path d = temp_dir("figures");
  write_run(d, TrajectoryFormat::csv);
  const fs::path outside = temp_dir("figures-outside") / "keep.png";
  for (const char* f : {"W.png", "W.svg", "idle.pdf", "curve.csv", "notes.txt", "other.png"}) {
    std::ofstream(d / f) << "x";
  }
  std::ofstream(outside) << "x";
  std::ofstream(d / "figures.json") << R"({"run": "r", "figures": {"W": {"files": ["W.png", "W.svg"]},
    "idle": {"files": ["idle.pdf", "../figures-outside/keep.png", "/etc/passwd", ".."]}, "bad": 3}})";
  EXPECT_EQ(remove_previous_figures(d), 5u);
  for (const char* f : {"W.png", "W.svg", "idle.pdf", "curve.csv", "figures.json"}) EXPECT_FALSE(fs::exists(d / f)) << f;
  for (const char* f : {"notes.txt", "other.png", "summary.json"}) EXPECT_TRUE(fs::exists(d / f)) << f;
  EXPECT_TRUE(fs::exists(outside));
  // Through a commit, and with a figures.json that is not JSON.
  std::ofstream(d / "W.png") << "x";
  std::ofstream(d / "figures.json") << R"({"figures": {"W": {"files": ["W.png"]}}})";
  write_run(d, TrajectoryFormat::binary);
  EXPECT_FALSE(fs::exists(d / "W.png"));
  std::ofstream(d / "figures.json") << "{not json";
  EXPECT_EQ(remove_previous_figures(d), 1u);  // figures.json itself
  EXPECT_TRUE(fs::exists(d / "notes.txt"));
}

TEST(RunFolder, BadStateFilesAndSummariesNameTheFileAndField) {
  const fs::path d = temp_dir("bad");
  write_run(d, TrajectoryFormat::csv);
  auto error = [&](const std::string& states) {
    std::ofstream(d / run_folder::kModulationStateCsv, std::ios::binary) << states;
    FrameOptions o;
    o.states = d / run_folder::kModulationStateCsv;
    try {
      for_each_frame(d / run_folder::kTrajectoryCsv, [](double, std::span<const TrajectoryRow>) { return true; }, o);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error("t,id,state\n0,4,free\n0,2,sleeping\n").find("modulation_state.csv:3: state: expected free, "
                                                              "yielding or emergency, got 'sleeping'"),
            std::string::npos);
  EXPECT_NE(error("t,id,state\n0,4,free\n").find("modulation_state.csv:3: ends before the trajectory (expected the "
                                                 "row of t = 0, robot 2)"),
            std::string::npos);
  EXPECT_NE(error("t,id\n").find("modulation_state.csv:1: header: missing column 'state'"), std::string::npos);
  const std::string whole = "t,id,state\n0,4,free\n0,2,free\n0.5,4,yielding\n0.5,2,free\n1,4,free\n1,2,emergency\n";
  EXPECT_EQ(error(whole), "");
  EXPECT_NE(error(whole + "1.5,4,free\n").find("modulation_state.csv:8: a row beyond the trajectory's last"),
            std::string::npos);
  std::ofstream(d / "s.json") << "{\"converged\": true}";
  try {
    read_summary_json(d / "s.json");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("s.json: missing field 'deadlock'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read_summary_json(d / "absent.json"), "");
  std::ofstream(d / "t.json") << "[1]";
  EXPECT_THROW(read_summary_json(d / "t.json"), InputError);
}

// ---------------------------------------------------- vehicle_state.csv

// Three hummingbirds of fig8_quadrotor.yaml's ring for 1 s, without mocap
// noise (so that at t = 0 every estimate is the true start), and the same
// team as kinematic robots.
std::string quad_team(const char* model, const char* extra) {
  return std::string("name: vs\ncurve: {preset: paper}\nteam:\n  augmented_radius: 0.6\n  epsilon: 0.1\n"
                     "  defaults: {radius: 0.3, sensing_radius: 1.4}\n  robots:\n"
                     "    - {id: 0, position: [1.3184, 0.4078, -1.0]}\n"
                     "    - {id: 1, position: [0.306, 1.3456, -1.0]}\n"
                     "    - {id: 7, position: [-1.0124, 0.9378, -1.0]}\n"
                     "simulation: {model: ") + model + ", duration: 1, seed: 1}\n" + extra;
}

fs::path run_into(const std::string& name, const std::string& yaml, std::size_t log_every,
                  TrajectoryFormat format = TrajectoryFormat::csv) {
  const fs::path d = temp_dir(name);
  const Scenario sc = parse_scenario(yaml, name + ".yaml");
  RunWriter w(d, sc, log_every, format);
  const ScenarioRun r = run_scenario(sc, &w, w.view_every(), 1);
  w.commit(r.summary, r.wall_seconds, r.tracking);
  return d;
}

TEST(VehicleState, QuadrotorRowsHoldAttitudeThrustCommandAndTrackingError) {
  // Given a quadrotor run logged every 5th control step
  const fs::path d = run_into("quad", quad_team("quadrotor", "pipeline: {mocap_noise: 0}\n"), 5);
  const fs::path kin = run_into("kin", quad_team("kinematic", ""), 5);
  // When its trajectory is read with vehicle_state.csv merged
  ASSERT_TRUE(find_vehicle_state(d));
  EXPECT_FALSE(find_vehicle_state(kin)) << "kinematic run folders gain no file";
  const std::string text = slurp(d / run_folder::kVehicleStateCsv);
  EXPECT_EQ(text.substr(0, text.find('\n') + 1),
            "t,id,qx,qy,qz,qw,wx,wy,wz,thrust,f1,f2,f3,f4,vx_cmd,vy_cmd,vz_cmd,velocity_error,position_error,tilt_deg\n");
  std::vector<std::vector<TrajectoryRow>> kin_frames;
  for_each_frame(kin / run_folder::kTrajectoryCsv, [&](double, std::span<const TrajectoryRow> rows) {
    kin_frames.emplace_back(rows.begin(), rows.end());
    return true;
  });
  FrameOptions fo;
  fo.vehicles = d / run_folder::kVehicleStateCsv;
  std::size_t frames = 0;
  double max_tilt = 0.0;
  for_each_frame(d / run_folder::kTrajectoryCsv, [&](double t, std::span<const TrajectoryRow> rows) {
    EXPECT_EQ(rows.size(), 3u);
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const TrajectoryRow& r = rows[i];
      if (!r.vehicle) {
        ADD_FAILURE() << "no vehicle row at t = " << t;
        return false;
      }
      const auto& v = *r.vehicle;  // qx qy qz qw wx wy wz f f1..f4 vcmd(3) ev ep tilt
      // Then the quaternion is a unit one with w >= 0
      const double qn = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]);
      EXPECT_NEAR(qn, 1.0, 1e-12);
      EXPECT_GE(v[3], 0.0);
      // and its tilt, acos(R_33) with R_33 = 1 - 2 (qx^2 + qy^2), is the tilt column
      const double r33 = 1.0 - 2.0 * (v[0] * v[0] + v[1] * v[1]);
      EXPECT_NEAR(std::acos(std::clamp(r33, -1.0, 1.0)) * 180.0 / M_PI, v[17], 1e-6);
      // the collective thrust is the sum of the rotors'
      EXPECT_NEAR(v[7], v[8] + v[9] + v[10] + v[11], 1e-12);
      // the velocity error is |v_cmd - qdot| with the trajectory's (true) velocity
      EXPECT_NEAR((Vec3(v[12], v[13], v[14]) - r.v).norm(), v[15], 1e-12);
      EXPECT_LE(Vec3(v[12], v[13], v[14]).norm(), 0.2 + 1e-12) << "|v_cmd| <= v_max";
      max_tilt = std::max(max_tilt, v[17]);
      if (frames == 0) {
        // at t = 0 every vehicle hovers level at its start: thrust m g (hummingbird: 0.5 kg, g = 9.81),
        // no tilt; the radio has just delivered eq. (8)'s q_d = q0 + v_cmd dt (dt = 0.02 s), so
        // |q_d - q| = |v_cmd| dt; and the command is the kinematic model's first (same positions)
        EXPECT_NEAR(v[7], 0.5 * 9.81, 1e-9);
        EXPECT_EQ(v[17], 0.0);
        EXPECT_NEAR(v[16], Vec3(v[12], v[13], v[14]).norm() * 0.02, 1e-15);
        const TrajectoryRow& k = kin_frames[0][i];
        EXPECT_EQ(k.id, r.id);
        EXPECT_NEAR((Vec3(v[12], v[13], v[14]) - k.v).norm(), 0.0, 1e-15);
        EXPECT_EQ(r.v, Vec3::Zero());
        EXPECT_NEAR(v[15], k.v.norm(), 1e-15);
      }
    }
    ++frames;
    return true;
  }, fo);
  EXPECT_EQ(frames, 11u);  // steps 0, 5, ..., 50
  EXPECT_GT(max_tilt, 0.0) << "the vehicles tilt to fly";
  // and no logged tilt exceeds the summary's max tilt, taken over every 1 kHz tick
  const std::string summary = slurp(d / run_folder::kSummaryJson);
  double summary_tilt = 0.0;
  for (std::size_t p = summary.find("\"max_tilt_deg\": "); p != std::string::npos;
       p = summary.find("\"max_tilt_deg\": ", p + 1)) {
    summary_tilt = std::max(summary_tilt, std::stod(summary.substr(p + 16)));
  }
  EXPECT_LE(max_tilt, summary_tilt + 1e-9);

  // A binary trajectory gets the same vehicle_state.csv; --trajectory none gets none.
  const fs::path b = run_into("quad_bin", quad_team("quadrotor", "pipeline: {mocap_noise: 0}\n"), 5,
                              TrajectoryFormat::binary);
  EXPECT_EQ(slurp(b / run_folder::kVehicleStateCsv), text);
  const fs::path n = run_into("quad_none", quad_team("quadrotor", "pipeline: {mocap_noise: 0}\n"), 5,
                              TrajectoryFormat::none);
  EXPECT_FALSE(find_vehicle_state(n));
  FrameOptions bo;
  bo.vehicles = b / run_folder::kVehicleStateCsv;
  std::size_t bin_frames = 0;
  for_each_frame(b / run_folder::kTrajectoryBin, [&](double, std::span<const TrajectoryRow> rows) {
    for (const auto& r : rows) EXPECT_TRUE(r.vehicle);
    ++bin_frames;
    return true;
  }, bo);
  EXPECT_EQ(bin_frames, 11u);
}

TEST(VehicleState, ARowOutOfStepWithTheTrajectoryIsAnErrorNamingTheLine) {
  const fs::path d = run_into("quad_bad", quad_team("quadrotor", ""), 25);
  const fs::path p = d / run_folder::kVehicleStateCsv;
  std::string text = slurp(p);
  // Row 3 (t = 0, robot 1) becomes robot 5.
  std::size_t at = 0;
  for (int k = 0; k < 2; ++k) at = text.find('\n', at) + 1;
  text.replace(at, 3, "0,5");
  std::ofstream(p, std::ios::binary) << text;
  FrameOptions fo;
  fo.vehicles = p;
  try {
    for_each_frame(d / run_folder::kTrajectoryCsv, [](double, std::span<const TrajectoryRow>) { return true; }, fo);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("vehicle_state.csv:3: t, id = 0, 5, expected the trajectory's row t = 0, robot 1"),
              std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace perimeter::io
