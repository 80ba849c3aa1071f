// SPDX-License-Identifier: MIT
// The parameter rules shared by the reader and `perimeter check`, at their
// boundaries (hand-derived: Def. 2, Sec. 3, Def. 4 against one step).
#include "perimeter/io/scenario_rules.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "perimeter/core/error.hpp"

namespace perimeter::io {
namespace {

std::string scenario(const std::string& rt, const std::string& robots, const std::string& control = "v_max: 0.2",
                     const std::string& dt = "0.02") {
  return "curve: {preset: paper}\nteam:\n  augmented_radius: " + rt + "\n  epsilon: 0.1\n  robots:\n" + robots +
         "control: {" + control + "}\nsimulation: {dt: " + dt + ", duration: 1}\n";
}

bool warns(const Scenario& sc, const std::string& prefix) {
  return std::any_of(sc.warnings.begin(), sc.warnings.end(), [&](const std::string& w) { return w.rfind(prefix, 0) == 0; });
}

const char* kTwo = "    - {id: 0, position: [3, 0, -1], radius: 0.3}\n    - {id: 1, position: [-3, 0, -1], radius: 0.2}\n";

TEST(ScenarioRules, Def2HoldsAtTheBoundaryAndIsViolatedBelowIt) {
  // max_i (r_i + max_j r_j) = 0.3 + 0.3 = 0.6.
  const Scenario above = parse_scenario(scenario("0.61", kTwo), "a.yaml");
  EXPECT_EQ(rules::def2(above).verdict, rules::Def2::Verdict::holds);
  EXPECT_EQ(rules::def2(above).need, 0.6);
  EXPECT_FALSE(warns(above, "team.augmented_radius"));
  const Scenario at = parse_scenario(scenario("0.6", kTwo), "b.yaml");
  EXPECT_EQ(rules::def2(at).verdict, rules::Def2::Verdict::boundary);
  EXPECT_TRUE(warns(at, "team.augmented_radius"));
  EXPECT_THROW(parse_scenario(scenario("0.59", kTwo), "c.yaml"), InputError);
}

TEST(ScenarioRules, SensingRadiusMustExceedTwoRPlusEps) {
  // 2 r~ + eps = 1.3: R = 1.3 is not enough (Sec. 3 asks for R_i > 2 r~ + eps).
  const Scenario sc = parse_scenario(
      scenario("0.6", "    - {id: 0, position: [3, 0, -1], sensing_radius: 1.3}\n"
                      "    - {id: 1, position: [-3, 0, -1], sensing_radius: 1.3000000000000003}\n"),
      "s.yaml");
  ASSERT_EQ(rules::low_sensing(sc), std::vector<std::size_t>{0});
  EXPECT_TRUE(warns(sc, "team: sensing_radius <= 2 r~ + eps = 1.3 for 1 robot(s) (robot 0 (line 6))"));
}

TEST(ScenarioRules, OneStepAgainstTheEmergencyBandWithItsBoundaries) {
  // eps = 0.1; v_max dt = 0.5 * 0.2 = 0.1 exactly (halving is exact): one robot can cross.
  const Scenario at = parse_scenario(scenario("0.6", kTwo, "v_max: 0.5", "0.2"), "e.yaml");
  EXPECT_EQ(rules::step(at), rules::Step::robot_can_cross);
  EXPECT_TRUE(warns(at, "control.v_max * simulation.dt"));  // the reader and check draw the same line
  // 2 v_max dt = 0.1 = eps: a pair can.
  EXPECT_EQ(rules::step(parse_scenario(scenario("0.6", kTwo, "v_max: 0.25", "0.2"), "p.yaml")), rules::Step::pair_can_cross);
  const Scenario safe = parse_scenario(scenario("0.6", kTwo), "d.yaml");
  EXPECT_EQ(rules::step(safe), rules::Step::safe);
  EXPECT_FALSE(warns(safe, "control.v_max * simulation.dt"));
}

}  // namespace
}  // namespace perimeter::io
