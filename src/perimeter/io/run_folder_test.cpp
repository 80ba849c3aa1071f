// SPDX-License-Identifier: MIT
#include "perimeter/io/run_folder.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>
#include <sstream>

#include "perimeter/core/error.hpp"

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

}  // namespace
}  // namespace perimeter::io
