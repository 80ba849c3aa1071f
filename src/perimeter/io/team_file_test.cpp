// SPDX-License-Identifier: MIT
// Large teams (issue 18). A team given as a positions file (CSV or NumPy
// .npy): values read back exactly, every kind of bad file refused with the
// file, line/row and column named, `team.generate: {layout: file}` in a
// scenario. The run-folder size estimate `perimeter run` checks against
// --max-output: exact for trajectory.bin, against files actually written.
#include "perimeter/io/team_file.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "perimeter/core/error.hpp"
#include "perimeter/io/output_estimate.hpp"
#include "perimeter/io/run_folder.hpp"
#include "perimeter/io/scenario.hpp"
#include "perimeter/sim/body_registry.hpp"
#include "perimeter/sim/simulation.hpp"

namespace perimeter::io {
namespace {

// A .npy file as numpy.save writes it (format 1.0): magic, version, header
// length, the header dict padded with spaces to a multiple of 64 bytes and
// ended by '\n', then the little-endian float64 data.
std::string npy(const std::vector<double>& values, const std::string& shape, const std::string& descr = "'<f8'",
                const std::string& fortran = "False") {
  std::string header = "{'descr': " + descr + ", 'fortran_order': " + fortran + ", 'shape': " + shape + ", }";
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out("\x93NUMPY\x01\x00", 8);
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>(header.size() >> 8);
  out += header;
  const std::size_t at = out.size();
  out.resize(at + 8 * values.size());
  std::memcpy(out.data() + at, values.data(), 8 * values.size());
  return out;
}

std::string error_of(const std::string& bytes, const std::string& source, std::size_t limit = 100) {
  try {
    parse_team_file(bytes, source, limit);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(TeamFile, CsvColumnsInAnyOrderReadBackExactly) {
  const TeamFile f = parse_team_file(
      "z, id ,x,y,radius\n-0.5,7,2.6,0,0.25\n\n-1e-3,3,0.1,-2.5,0.3\r\n", "t.csv", 100);
  ASSERT_EQ(f.positions.size(), 2u);
  EXPECT_EQ(f.positions[0], Vec3(2.6, 0, -0.5));
  EXPECT_EQ(f.positions[1], Vec3(0.1, -2.5, -1e-3));
  EXPECT_EQ(f.ids, (std::vector<long long>{7, 3}));
  EXPECT_EQ(f.radius, (std::vector<double>{0.25, 0.3}));
  EXPECT_TRUE(f.sensing_radius.empty());
  EXPECT_EQ(f.lines, (std::vector<int>{2, 4}));
}

TEST(TeamFile, CsvErrorsNameTheLineAndColumn) {
  EXPECT_EQ(error_of("x,y\n1,2\n", "t.csv"), "t.csv:1: the header must name the columns x, y and z (got 'x,y')");
  EXPECT_EQ(error_of("x,y,z,w\n", "t.csv"),
            "t.csv:1: unknown column 'w' in the header (expected x, y, z and optionally id, radius, sensing_radius)");
  EXPECT_EQ(error_of("x,y,z,x\n", "t.csv"), "t.csv:1: column 'x' named twice in the header");
  EXPECT_EQ(error_of("x,y,z\n1,2,nan\n", "t.csv"), "t.csv:2: column z: expected a finite number, got 'nan'");
  EXPECT_EQ(error_of("x,y,z\n1,2\n", "t.csv"), "t.csv:2: expected 3 fields, got 2");
  EXPECT_EQ(error_of("x,y,z\n1,2,3,4\n", "t.csv"), "t.csv:2: expected 3 fields, got more");
  EXPECT_EQ(error_of("id,x,y,z\n1.5,0,0,0\n", "t.csv"),
            "t.csv:2: column id: expected an integer from 0 to 2000000000, got '1.5'");
  EXPECT_EQ(error_of("x,y,z,radius\n0,0,0,0\n", "t.csv"), "t.csv:2: column radius: expected a number > 0 [m], got '0'");
  EXPECT_EQ(error_of("x,y,z\n", "t.csv"), "t.csv: no robots (a header and no rows)");
  EXPECT_EQ(error_of("", "t.csv"),
            "t.csv: empty file, expected a header (x,y,z and optionally id, radius, sensing_radius) and one row per robot");
  EXPECT_EQ(error_of("x,y,z\n0,0,0\n1,1,1\n2,2,2\n", "t.csv", 2), "t.csv:4: more than 2 robots");
  EXPECT_EQ(error_of("x,y,z\n", "t.txt"), "t.txt: unknown team file type: expected a .csv or .npy file");
}

TEST(TeamFile, NpyFloat64RowsReadBackBitForBit) {
  const std::vector<double> v = {2.6, 0.0, -0.5, 0.1 + 0.2, -2.5, 1e-300};
  const TeamFile f = parse_team_file(npy(v, "(2, 3)"), "t.npy", 100);
  ASSERT_EQ(f.positions.size(), 2u);
  EXPECT_EQ(f.positions[0], Vec3(2.6, 0.0, -0.5));
  EXPECT_EQ(f.positions[1], Vec3(0.1 + 0.2, -2.5, 1e-300));
  EXPECT_TRUE(f.ids.empty());
}

TEST(TeamFile, NpyErrorsSayWhatWasExpected) {
  const std::vector<double> v = {0, 0, 0, 1, 1, 1};
  EXPECT_EQ(error_of("not numpy", "t.npy"), "t.npy: not a NumPy .npy file (no \\x93NUMPY magic)");
  EXPECT_EQ(error_of(npy(v, "(2, 3)", "'<f4'"), "t.npy"), "t.npy: dtype '<f4': expected little-endian float64 ('<f8')");
  EXPECT_EQ(error_of(npy(v, "(2, 3)", "'<f8'", "True"), "t.npy"), "t.npy: expected a C-order array (fortran_order: False)");
  EXPECT_EQ(error_of(npy(v, "(3, 2)"), "t.npy"), "t.npy: shape (3, 2): expected (n, 3), one row of x, y, z per robot");
  EXPECT_EQ(error_of(npy(v, "(6,)"), "t.npy"), "t.npy: shape (6,): expected (n, 3), one row of x, y, z per robot");
  EXPECT_EQ(error_of(npy(v, "(3, 3)"), "t.npy"), "t.npy: truncated: the header says 3 rows, the file holds 2");
  EXPECT_EQ(error_of(npy(v, "(2, 3)"), "t.npy", 1), "t.npy: 2 robots: more than 1");
  EXPECT_EQ(error_of(npy({0, 0, 0, 1, std::nan(""), 1}, "(2, 3)"), "t.npy"),
            "t.npy: row 1, column y: expected a finite number, got nan");
  std::string cut = npy(v, "(2, 3)");
  cut.resize(12);
  EXPECT_EQ(error_of(cut, "t.npy"), "t.npy: truncated .npy header");
}

// team.generate: {layout: file}: the path is relative to the scenario's
// folder; ids from the file's id column or first_id on; radii from the file
// or the block.
class TeamFileScenario : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("perimeter-team-file-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_ / "sub");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& bytes) {
    const auto p = dir_ / name;
    std::ofstream(p, std::ios::binary) << bytes;
    return p.string();
  }
  std::filesystem::path dir_;
};

TEST_F(TeamFileScenario, FileBlocksBesideListedRobots) {
  write("sub/a.csv", "id,x,y,z,sensing_radius\n10,2.6,0,-0.5,1.5\n12,-2.6,0,-0.5,1.5\n");
  write("sub/b.npy", npy({0, 2.6, -0.5, 0, -2.6, -0.5}, "(2, 3)"));
  const std::string yaml = write("sub/s.yaml", R"(curve: {preset: paper}
team:
  augmented_radius: 0.6
  robots:
    - {id: 0, position: [1.5, 1.5, -1]}
  generate:
    - {layout: file, path: a.csv, count: 2}
    - {layout: file, path: b.npy, body_radius: 0.25}
)");
  const Scenario sc = load_scenario_file(yaml);
  ASSERT_EQ(sc.robots.size(), 5u);
  EXPECT_EQ(sc.robots[1].id, 10);
  EXPECT_EQ(sc.robots[2].id, 12);
  EXPECT_EQ(sc.robots[2].position, Vec3(-2.6, 0, -0.5));
  EXPECT_EQ(sc.robots[2].params.sensing_radius, 1.5);
  EXPECT_EQ(sc.robots[3].id, 13);  // after the largest id so far
  EXPECT_EQ(sc.robots[4].id, 14);
  EXPECT_EQ(sc.robots[4].position, Vec3(0, -2.6, -0.5));
  EXPECT_EQ(sc.robots[4].params.radius, 0.25);
}

TEST_F(TeamFileScenario, BadBlocksNameTheField) {
  write("a.csv", "x,y,z\n2.6,0,-0.5\n-2.6,0,-0.5\n");
  auto error = [&](const std::string& block) {
    const std::string yaml = write("s.yaml", "curve: {preset: paper}\nteam:\n  augmented_radius: 0.6\n  generate: " + block + "\n");
    try {
      load_scenario_file(yaml);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(error("{layout: file, path: a.csv, count: 3}").find("team.generate.count: the file holds 2 robots, not 3"),
            std::string::npos);
  EXPECT_NE(error("{layout: file}").find("team.generate.path: missing"), std::string::npos);
  EXPECT_NE(error("{layout: file, path: missing.csv}").find("cannot open the team file"), std::string::npos);
  EXPECT_NE(error("{layout: file, path: a.csv, radius: 2}").find("radius"), std::string::npos);
  // Overlapping robots from a file are refused like listed ones.
  write("a.csv", "x,y,z\n2.6,0,-0.5\n2.7,0,-0.5\n");
  EXPECT_NE(error("{layout: file, path: a.csv}").find("overlap"), std::string::npos);
}

TEST(OutputEstimate, LoggedStepsAndBinarySizeByHand) {
  // 3000 steps logged every 7: states 0, 7, ..., 2996 (429 of them) and the last, 3000.
  EXPECT_EQ(estimate_run_output(6, 3000, 7, TrajectoryFormat::binary).logged_steps, 430u);
  EXPECT_EQ(estimate_run_output(6, 3000, 1, TrajectoryFormat::csv).logged_steps, 3001u);
  EXPECT_EQ(estimate_run_output(6, 3000, 3000, TrajectoryFormat::csv).logged_steps, 2u);
  const OutputEstimate b = estimate_run_output(6, 3000, 1, TrajectoryFormat::binary);
  EXPECT_EQ(b.trajectory, static_cast<double>(trajectory_header_size(6) + 3001 * (16 + 88 * 6)));
  const OutputEstimate none = estimate_run_output(6, 3000, 1, TrajectoryFormat::none);
  EXPECT_EQ(none.trajectory, 0.0);
  EXPECT_EQ(none.modulation_state, 0.0);
  EXPECT_GT(none.metrics, 0.0);
}

TEST(OutputEstimate, SizesParseInDecimalUnits) {
  EXPECT_EQ(parse_byte_size("1G", "--max-output"), 1e9);
  EXPECT_EQ(parse_byte_size("500MB", "--max-output"), 5e8);
  EXPECT_EQ(parse_byte_size("2.5k", "--max-output"), 2500.0);
  EXPECT_EQ(parse_byte_size("0", "--max-output"), 0.0);
  EXPECT_TRUE(std::isinf(parse_byte_size("none", "--max-output")));
  for (const char* bad : {"", "-1G", "1Q", "nan", "1GG", "G"}) {
    EXPECT_THROW(parse_byte_size(bad, "--max-output"), InputError) << bad;
  }
  EXPECT_EQ(human_bytes(2.1e9), "2.1 GB");
  EXPECT_EQ(human_bytes(42e6), "42 MB");
  EXPECT_EQ(human_bytes(999), "999 B");
}

TEST(OutputEstimate, MatchesTheFilesARunWrites) {
  // The default run (six robots, 3000 steps) as `perimeter run` writes it:
  // trajectory.bin to the byte; the CSV estimate within 10% of the file
  // (200 B a row against the measured ~192).
  const Scenario sc = parse_scenario(default_scenario_yaml(), "<default>");
  const auto dir = std::filesystem::temp_directory_path() / ("perimeter-estimate-" + std::to_string(::getpid()));
  for (const TrajectoryFormat f : {TrajectoryFormat::binary, TrajectoryFormat::csv}) {
    std::filesystem::remove_all(dir);
    RunWriter writer(dir, sc, 1, f);
    sim::BodySetup setup;
    setup.model = sc.model;
    setup.robots = sc.robots;
    setup.dt = sc.simulation.dt;
    setup.threads = 1;
    const auto bodies = sim::make_body_model(control::Controller(sc.curve, sc.team), setup);
    const metrics::RunSummary s = sim::run(*bodies, sc.simulation, &writer, writer.view_every());
    writer.commit(s, 0.0, {});
    const OutputEstimate e = estimate_run_output(sc.robots.size(), sc.simulation.steps(), 1, f);
    const auto actual = static_cast<double>(std::filesystem::file_size(dir / trajectory_file_name(f)));
    const auto states = static_cast<double>(std::filesystem::file_size(dir / "modulation_state.csv"));
    if (f == TrajectoryFormat::binary) {
      EXPECT_EQ(e.trajectory, actual);
    } else {
      EXPECT_NEAR(e.trajectory, actual, 0.1 * actual);
    }
    EXPECT_NEAR(e.modulation_state, states, 0.15 * states);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace perimeter::io
