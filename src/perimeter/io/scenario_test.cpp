// SPDX-License-Identifier: MIT
// Scenario parsing at the API level (the CLI suite covers the exit codes).
#include "perimeter/io/scenario.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <numbers>

#include "perimeter/core/error.hpp"

namespace perimeter::io {
namespace {

std::string with_team(const std::string& team_body) {
  return "curve: {preset: paper}\nteam:\n  augmented_radius: 0.61\n  epsilon: 0.1\n" + team_body;
}

TEST(Scenario, DefaultsAndExplicitRobots) {
  const Scenario sc = parse_scenario(with_team("  robots:\n    - {id: 4, position: [2, 0, -1]}\n"
                                               "    - {id: 9, position: [-2, 0, -1], radius: 0.2, sensing_radius: 1.6}\n"),
                                     "t.yaml");
  ASSERT_EQ(sc.robots.size(), 2u);
  EXPECT_EQ(sc.robots[0].id, 4);
  EXPECT_EQ(sc.robots[0].params.radius, 0.3);
  EXPECT_EQ(sc.robots[0].params.sensing_radius, 1.4);
  EXPECT_EQ(sc.robots[1].params.radius, 0.2);
  EXPECT_EQ(sc.robot_lines[1], 7);
  EXPECT_EQ(sc.team.v_max, 0.2);
  EXPECT_EQ(sc.team.saturation, control::Saturation::clip);
  EXPECT_EQ(sc.simulation.dt, 0.02);
  EXPECT_EQ(sc.simulation.steps(), 3000u);
  EXPECT_EQ(sc.name, "t");
  EXPECT_TRUE(sc.warnings.empty());
}

TEST(Scenario, RingGeneratorByHand) {
  // Four robots on a ring of radius 3 about (1, 0, -2), phase pi/2:
  // angles pi/2, pi, 3pi/2, 2pi -> (1, 3), (-2, 0), (1, -3), (4, 0).
  const Scenario sc = parse_scenario(
      with_team("  robots:\n    - {id: 7, position: [10, 10, 0]}\n"
                "  generate: {layout: ring, count: 4, radius: 3, center: [1, 0, -2], phase: 1.5707963267948966}\n"),
      "ring.yaml");
  ASSERT_EQ(sc.robots.size(), 5u);
  EXPECT_EQ(sc.robots[1].id, 8);  // after the largest explicit id
  const double expect[4][2] = {{1, 3}, {-2, 0}, {1, -3}, {4, 0}};
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(sc.robots[k + 1].position.x(), expect[k][0], 1e-12);
    EXPECT_NEAR(sc.robots[k + 1].position.y(), expect[k][1], 1e-12);
    EXPECT_EQ(sc.robots[k + 1].position.z(), -2.0);
  }
}

TEST(Scenario, GridGeneratorIsCentred) {
  // 6 robots, 3 columns, spacing 2: x in {-2, 0, 2}, y in {-1, 1}.
  const Scenario sc = parse_scenario(
      with_team("  generate: {layout: grid, count: 6, spacing: 2, columns: 3, center: [0, 0, -1]}\n"), "g.yaml");
  ASSERT_EQ(sc.robots.size(), 6u);
  EXPECT_EQ(sc.robots[0].position, Vec3(-2, -1, -1));
  EXPECT_EQ(sc.robots[5].position, Vec3(2, 1, -1));
}

TEST(Scenario, RandomGeneratorIsSeededAndSeparated) {
  const std::string text = with_team(
      "  generate: {layout: random, count: 40, radius: 6, center: [0, 0, -1], z_range: [-2, 0], seed: 3}\n");
  const Scenario a = parse_scenario(text, "r.yaml"), b = parse_scenario(text, "r.yaml");
  ASSERT_EQ(a.robots.size(), 40u);
  const double d1 = 2 * 0.61 + 0.1;
  for (std::size_t i = 0; i < 40; ++i) {
    EXPECT_EQ(a.robots[i].position, b.robots[i].position);  // same seed, same team
    EXPECT_LE(std::hypot(a.robots[i].position.x(), a.robots[i].position.y()), 6.0);
    EXPECT_GE(a.robots[i].position.z(), -2.0);
    EXPECT_LE(a.robots[i].position.z(), 0.0);
    for (std::size_t j = i + 1; j < 40; ++j) {
      EXPECT_GT((a.robots[i].position - a.robots[j].position).norm(), d1);  // Assumption 1(i)
    }
  }
  const Scenario c = parse_scenario(with_team("  generate: {layout: random, count: 40, radius: 6, seed: 4}\n"), "r.yaml");
  EXPECT_NE(a.robots[0].position, c.robots[0].position);
}

TEST(Scenario, ResolvedYamlRobotListRoundTripsBitForBit) {
  // Given explicit robots at awkward doubles (-0, 1e-300, 0.1 + 0.2, a large
  // coordinate with 17 significant digits) and per-robot radii
  const Scenario a = parse_scenario(
      "curve: {preset: paper}\n"
      "team:\n  augmented_radius: 0.6\n  robots:\n"
      "    - {id: 3, position: [-0.0, 1e-300, -1.0]}\n"
      "    - {id: 8, position: [0.30000000000000004, -2.5, -1.0], radius: 0.25, sensing_radius: 1.5}\n"
      "    - {id: 11, position: [12345.678901234567, 2.0, -1.0]}\n",
      "x.yaml");
  // When written and read back
  const std::string text = to_yaml(a);
  const Scenario b = parse_scenario(text, "resolved.yaml");
  // Then every robot field has the same bits (the sign of -0 included)
  ASSERT_EQ(b.robots.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(b.robots[i].id, a.robots[i].id);
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(std::bit_cast<std::uint64_t>(b.robots[i].position[c]), std::bit_cast<std::uint64_t>(a.robots[i].position[c]));
    }
    EXPECT_EQ(b.robots[i].params.radius, a.robots[i].params.radius);
    EXPECT_EQ(b.robots[i].params.sensing_radius, a.robots[i].params.sensing_radius);
  }
  EXPECT_TRUE(std::signbit(b.robots[0].position.x()));
  // and the list is in the emitter's form (%.17g numbers, one flow map a line)
  EXPECT_NE(text.find("\n  robots:\n    - {id: 3, position: [-0, 1e-300, -1], radius: "
                      "0.29999999999999999, sensing_radius: 1.3999999999999999}\n    - {id: 8, position: "
                      "[0.30000000000000004, -2.5, -1], radius: 0.25, sensing_radius: 1.5}\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("12345.678901234567, 2, -1]"), std::string::npos) << text;
  EXPECT_NE(text.find("}\ncontrol:\n"), std::string::npos) << text;
}

TEST(Scenario, ResolvedYamlRoundTrips) {
  const Scenario a = parse_scenario(
      "curve: {alpha1: \"x^2/4 + y^2 - 1\", phi: \"0.5*sin(x)\", sigma: -2}\n"
      "team:\n  augmented_radius: 0.61\n  generate: {layout: random, count: 12, radius: 5, seed: 8}\n"
      "control: {v_max: 0.3, saturation: normalize}\nsimulation: {dt: 0.01, duration: 3, seed: 5}\n",
      "x.yaml");
  const Scenario b = parse_scenario(to_yaml(a), "resolved.yaml");
  ASSERT_EQ(a.robots.size(), b.robots.size());
  for (std::size_t i = 0; i < a.robots.size(); ++i) {
    EXPECT_EQ(a.robots[i].position, b.robots[i].position);  // bit for bit
    EXPECT_EQ(a.robots[i].id, b.robots[i].id);
  }
  EXPECT_EQ(b.curve_spec.alpha1, "x^2/4 + y^2 - 1");
  EXPECT_EQ(b.curve_spec.sigma, -2.0);
  EXPECT_EQ(b.team.saturation, control::Saturation::normalize);
  EXPECT_EQ(b.simulation.dt, 0.01);
  EXPECT_EQ(b.seed, 5u);
  const Vec3 q(0.3, -0.7, 0.2);
  EXPECT_EQ(a.curve.evaluate(q).tangent, b.curve.evaluate(q).tangent);
}

TEST(Scenario, WarningsForVoidedGuarantees) {
  const Scenario sc = parse_scenario(
      with_team("  defaults: {radius: 0.3, sensing_radius: 1.0}\n  robots:\n"
                "    - {id: 0, position: [2, 0, -1]}\n    - {id: 1, position: [2, 1.2, -1]}\n"),
      "w.yaml");
  ASSERT_EQ(sc.warnings.size(), 2u);
  EXPECT_NE(sc.warnings[0].find("sensing_radius <= 2 r~ + eps"), std::string::npos);
  EXPECT_NE(sc.warnings[1].find("Assumption 1(i)"), std::string::npos);
}

TEST(Scenario, ErrorsNameFileLineAndField) {
  try {
    parse_scenario(with_team("  robots:\n    - {id: 0, position: [2, 0, -1], radius: -1}\n"), "e.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "e.yaml:6:45: team.robots[0].radius: expected a number > 0, got -1");
  }
  try {
    parse_scenario("curve: {alpha1: \"x^2 + y^2 - 1 + z\", phi: \"0\"}\nteam: {augmented_radius: 0.61, robots: []}\n",
                   "z.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("z.yaml:1:17: curve.alpha1: invalid expression at column 17"),
              std::string::npos)
        << e.what();
  }
}

TEST(Scenario, DefaultScenarioIsThePapersSixRobots) {
  const Scenario sc = parse_scenario(default_scenario_yaml(), "<default>");
  EXPECT_EQ(sc.robots.size(), 6u);
  EXPECT_EQ(sc.curve_spec.preset, "paper");
  EXPECT_EQ(sc.team.augmented_radius, 0.6);
  EXPECT_EQ(sc.robots[0].params.sensing_radius, 1.4);
}

}  // namespace
}  // namespace perimeter::io
