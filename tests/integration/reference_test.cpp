// SPDX-License-Identifier: MIT
// Golden control cases from an independent implementation of eqs. (4), (5)
// and Defs 1-6 (tests/reference/README.md): agreement to 1e-9 relative,
// through the same path as `perimeter control` and through the simulator.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "perimeter/io/positions_csv.hpp"
#include "perimeter/io/scenario.hpp"
#include "perimeter/sim/reference_swarm.hpp"

namespace perimeter {
namespace {

const std::string kDir = std::string(PERIMETER_SOURCE_DIR) + "/tests/reference/";

std::vector<std::vector<double>> read_expected(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "id,ux,uy,uz,phi,lambda,rho,vx,vy,vz");
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, ',')) row.push_back(std::stod(f));
    rows.push_back(row);
  }
  return rows;
}

double rel(double got, double ref) { return std::abs(got - ref) / std::max(1.0, std::abs(ref)); }

class Reference : public ::testing::TestWithParam<std::string> {};

TEST_P(Reference, ControlMatchesIndependentImplementation) {
  const std::string name = GetParam();
  const io::Scenario sc = io::load_scenario_file(kDir + name + ".yaml");
  const auto robots = io::read_positions_csv(kDir + name + ".positions.csv", sc);
  const auto expected = read_expected(kDir + name + ".expected.csv");
  ASSERT_EQ(expected.size(), robots.size());
  const control::Controller c(sc.curve, sc.team);
  sim::ReferenceSwarm swarm(c, robots);
  std::vector<metrics::RobotPair> touch;
  swarm.compute_commands(0.0, touch);
  int modulated = 0;
  for (std::size_t i = 0; i < robots.size(); ++i) {
    ASSERT_EQ(static_cast<int>(expected[i][0]), robots[i].id);
    std::vector<Vec3> others;
    std::vector<control::RobotId> ids;
    for (std::size_t j = 0; j < robots.size(); ++j) {
      if (j != i) {
        others.push_back(robots[j].position);
        ids.push_back(robots[j].id);
      }
    }
    control::ControlOutput o;
    c.compute(robots[i].position, robots[i].id, robots[i].params, others, ids, o);
    const double got[] = {o.u.x(), o.u.y(), o.u.z(), o.phi, o.lambda, o.rho, o.v.x(), o.v.y(), o.v.z()};
    for (int k = 0; k < 9; ++k) {
      EXPECT_LE(rel(got[k], expected[i][k + 1]), 1e-9) << name << " robot " << robots[i].id << " column " << k;
    }
    EXPECT_EQ(swarm.outputs()[i].u, o.u);  // the simulator's sensing gives the same command
    modulated += (o.phi < 1.0 || o.rho < 1.0);
  }
  EXPECT_GT(modulated, 0) << "the case should exercise the modulation";
}

INSTANTIATE_TEST_SUITE_P(Golden, Reference,
                         ::testing::Values("paper_0", "paper_1", "paper_2", "circle_wave_0", "circle_wave_1",
                                           "circle_wave_2"));

}  // namespace
}  // namespace perimeter
