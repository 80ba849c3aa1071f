// SPDX-License-Identifier: MIT
// Def. 6's ties in whole runs (docs/priority.md): teams that are symmetric
// under a half turn about the z axis, on curves that are symmetric under
// it too, keep pairs tied bit for bit (Lambda_ij == Lambda_ji, equal
// |alpha1| and |alpha2|). Under the paper's strict priority sets neither
// robot of such a pair yields and the tangential term is never
// emergency-stopped: the issue's reproducer collided at t ~ 57 s. With the
// total order (the lower id has priority) exactly one yields.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

#include "perimeter/io/scenario.hpp"
#include "perimeter/sim/reference_swarm.hpp"
#include "perimeter/sim/simulation.hpp"
#include "perimeter/sim/swarm_engine.hpp"

namespace perimeter {
namespace {

struct SymCurve {
  const char* name;
  const char* curve;  // the YAML `curve:` mapping
  double ring;        // radius of the starting ring [m], outside or inside Gamma
  double z;           // start height
};

// Every alpha1 and Phi here is even in (x, y): a half turn maps Gamma onto itself.
const SymCurve kCurves[] = {
    {"circle", "{alpha1: \"x^2 + y^2 - 9\", phi: \"0\"}", 2.0, 0.5},
    {"ellipse", "{alpha1: \"x^2/16 + y^2/4 - 1\", phi: \"-0.1*(x^2 + y^2)\"}", 5.0, 1.0},
    {"peanut", "{alpha1: \"((x^2 + y^2)^2 - 8*(x^2 - y^2) - 0.5)/20\", phi: \"1\"}", 3.5, 2.0},
    {"squircle", "{alpha1: \"(x^4 + y^4 - 81)/50\", phi: \"0.05*x*y\"}", 4.5, 0.0},
    {"paper", "{preset: paper}", 1.2, -1.0},
};

// n robots evenly on a circle of radius `ring` (n even: each robot's half-turn
// image is a robot of the team), the first at angle `phase`.
std::string ring_team(const SymCurve& c, int n, double phase) {
  std::ostringstream os;
  os.precision(17);
  os << "curve: " << c.curve << "\nteam:\n  augmented_radius: 0.6\n  epsilon: 0.1\n"
     << "  defaults: {radius: 0.3, sensing_radius: 1.4}\n  robots:\n";
  for (int k = 0; k < n; ++k) {
    const double a = phase + 2.0 * std::numbers::pi * k / n;
    os << "    - {id: " << k << ", position: [" << c.ring * std::cos(a) << ", " << c.ring * std::sin(a) << ", "
       << c.z << "]}\n";
  }
  os << "simulation: {duration: 120}\n";
  return os.str();
}

class SymmetricTeams : public ::testing::TestWithParam<std::tuple<int, int>> {};

// Given a half-turn-symmetric team on a half-turn-symmetric curve, when it
// runs for 120 s on the engine and on the reference simulator, then no
// bodies touch and both fly the same bits.
TEST_P(SymmetricTeams, NeverCollide) {
  const auto [ci, n] = GetParam();
  const SymCurve& c = kCurves[ci];
  for (const double phase : {0.0, 0.3}) {
    const io::Scenario sc = io::parse_scenario(ring_team(c, n, phase), std::string(c.name) + ".yaml");
    sim::ReferenceSwarm swarm(control::Controller(sc.curve, sc.team), sc.robots);
    const metrics::RunSummary a = sim::run(swarm, sc.simulation);
    sim::SwarmEngine engine(control::Controller(sc.curve, sc.team), sc.robots);
    const metrics::RunSummary b = sim::run(engine, sc.simulation);
    EXPECT_EQ(a.collisions, 0u) << c.name << " n = " << n << " phase " << phase;
    EXPECT_GT(a.min_clearance, 0.0) << c.name << " n = " << n << " phase " << phase;
    // The engine and the reference simulator fly the same trajectory, bit for bit.
    for (std::size_t i = 0; i < sc.robots.size(); ++i) EXPECT_EQ(swarm.positions()[i], engine.position(i));
    EXPECT_EQ(a.min_distance, b.min_distance);
    EXPECT_EQ(a.collisions, b.collisions);
  }
}

INSTANTIATE_TEST_SUITE_P(HalfTurn, SymmetricTeams,
                         ::testing::Combine(::testing::Range(0, 5), ::testing::Values(2, 4)));

// The reproducer of the issue: under the strict sets it collided at t ~ 57 s
// (min distance 0.4986 m); with the total order robot 1 yields, the pair
// converges and circulates without touching.
TEST(TieReproducer, MirroredPairOnThePeanutDoesNotCollide) {
  const io::Scenario sc = io::parse_scenario(R"(
curve: {alpha1: "((x^2 + y^2)^2 - 8*(x^2 - y^2) - 0.5)/20", phi: "1"}
team:
  augmented_radius: 0.6
  epsilon: 0.1
  defaults: {radius: 0.3, sensing_radius: 1.4}
  robots:
    - {id: 0, position: [3.5, 0, 2]}
    - {id: 1, position: [-3.5, 0, 2]}
simulation: {duration: 120}
)",
                                             "reproducer.yaml");
  sim::ReferenceSwarm swarm(control::Controller(sc.curve, sc.team), sc.robots);
  const metrics::RunSummary s = sim::run(swarm, sc.simulation);
  EXPECT_EQ(s.collisions, 0u);
  EXPECT_GT(s.min_distance, 0.6);
  EXPECT_TRUE(s.converged);
}

}  // namespace
}  // namespace perimeter
