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

// The sensing section (docs/sensing.md): read, a warning, written back only
// when not default, read back the same.
TEST(Scenario, SensingSectionReadWrittenOnlyWhenNotDefault) {
  const std::string team = "  robots:\n    - {id: 0, position: [2.2, 0, -1]}\n    - {id: 1, position: [-2.2, 0, -1]}\n";
  const Scenario plain = parse_scenario(with_team(team), "p.yaml");
  EXPECT_TRUE(plain.sensing.is_default());
  EXPECT_EQ(plain.sensing.seed, plain.seed);  // the default seed: simulation.seed
  EXPECT_EQ(to_yaml(plain).find("\nsensing:"), std::string::npos);  // (sensing_radius is written)
  const Scenario sc = parse_scenario(
      with_team(team) + "sensing: {noise: 0.02, dropout: 0.1, delay: 0.04, rate: 25, seed: 3}\n", "s.yaml");
  EXPECT_EQ(sc.sensing.noise, 0.02);
  EXPECT_EQ(sc.sensing.dropout, 0.1);
  EXPECT_EQ(sc.sensing.delay, 0.04);
  EXPECT_EQ(sc.sensing.rate, std::optional<double>(25.0));
  EXPECT_EQ(sc.sensing.seed, 3u);
  EXPECT_EQ(sc.sensing.delay_steps(sc.simulation.dt), 2);
  ASSERT_FALSE(sc.warnings.empty());
  EXPECT_NE(sc.warnings.back().find("assume exact detection"), std::string::npos) << sc.warnings.back();
  const std::string yaml = to_yaml(sc);
  EXPECT_NE(yaml.find("\nsensing:"), std::string::npos);
  const Scenario back = parse_scenario(yaml, "back.yaml");
  EXPECT_EQ(back.sensing.noise, sc.sensing.noise);
  EXPECT_EQ(back.sensing.dropout, sc.sensing.dropout);
  EXPECT_EQ(back.sensing.delay, sc.sensing.delay);
  EXPECT_EQ(back.sensing.rate, sc.sensing.rate);
  EXPECT_EQ(back.sensing.seed, sc.sensing.seed);
  EXPECT_EQ(to_yaml(back), yaml);
  try {
    parse_scenario(with_team(team) + "sensing: {dropout: 2}\n", "d.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("d.yaml:8:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("sensing.dropout: expected a probability from 0 to 1, got 2"), std::string::npos)
        << e.what();
  }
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

// Issue 14: limits are checked up front and against the numbers the run
// really uses; the message carries those numbers.
std::string error_of(const std::string& yaml) {
  try {
    (void)parse_scenario(yaml, "t.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ScenarioLimits, RobotCapFromTheCountsBeforeExpanding) {
  std::string gen = "  generate:\n";
  for (int k = 0; k < 8; ++k) gen += "    - {layout: ring, count: 10000000, radius: 1e7, center: [0, 0, " + std::to_string(k) + "]}\n";
  const std::string e = error_of(with_team(gen));
  EXPECT_NE(e.find("team: 10000000 + 10000000 + 10000000 + 10000000 + 10000000 + 10000000 + 10000000 + 10000000 = "
                   "80000000 robots; expected at most 10000000"),
            std::string::npos)
      << e;
}

TEST(ScenarioLimits, QuadrotorStepCapUsesTheControlRate) {
  // dt = 1 / control_rate = 1e-6 s: 1e6 s is 1e12 steps (the default dt would give 5e7).
  const std::string e = error_of(with_team("  robots:\n    - {id: 0, position: [2, 0, -1]}\n") +
                                 "simulation: {model: quadrotor, duration: 1e6}\n"
                                 "pipeline: {physics_rate: 1000000, control_rate: 1000000, radio_rate: 1000000}\n");
  EXPECT_NE(e.find("duration / dt = 1000000 s / 1e-06 s = 1e+12 steps; expected at most 100000000"), std::string::npos) << e;
}

TEST(ScenarioLimits, RandomPlacementPackingBound) {
  // Groemer: n <= 2 pi R^2 / (sqrt(3) d^2) + pi R / d + 1; R = 2, d = 1:
  // 14.510 + 6.283 + 1 = 21.79, so 22 robots cannot be placed in the disc.
  const std::string body = "  generate: {layout: random, count: N, radius: 2, min_separation: 1, center: [0, 0, -1]}\n";
  auto with_count = [&](int n) {
    std::string b = body;
    b.replace(b.find('N'), 1, std::to_string(n));
    return with_team(b);
  };
  const std::string e = error_of(with_count(22));
  EXPECT_NE(e.find("22 robots at separation >= 1 m cannot fit in a disc of radius 2 m: at most 21 (Groemer's packing bound)"),
            std::string::npos)
      << e;
  // Below the bound the sampler runs (and 8 fit easily).
  const Scenario sc = parse_scenario(with_count(8), "t.yaml");
  EXPECT_EQ(sc.robots.size(), 8u);
}

TEST(ScenarioLimits, SigmaAndScaleRange) {
  const std::string team = "team:\n  augmented_radius: 0.61\n  robots:\n    - {id: 0, position: [2.2, 0, -1]}\n";
  EXPECT_NE(error_of("curve: {alpha1: \"x^2 + y^2 - 4\", phi: \"1\", sigma: 1e-300}\n" + team).find("curve.sigma: |sigma| = 1e-300"),
            std::string::npos);
  EXPECT_EQ(error_of("curve: {alpha1: \"x^2 + y^2 - 4\", phi: \"1\", sigma: -1e-6}\n" + team), "");  // the limit itself
  EXPECT_NE(error_of("curve: {preset: paper, scale: 1e7}\n" + team).find("curve.scale: expected a number from 1e-06 to 1000000"),
            std::string::npos);
}

TEST(ScenarioLimits, OverflowingWAtTheStartIsRefused) {
  // alpha2 = z - 1e154: each V_i = 1e308 is finite, their sum of 3 is not.
  const std::string e = error_of(
      "curve: {alpha1: \"x\", phi: \"1e154\"}\nteam:\n  augmented_radius: 0.61\n  robots:\n"
      "    - {id: 0, position: [2.2, 0, -1]}\n    - {id: 1, position: [-2.2, 0, -1]}\n    - {id: 2, position: [0, 2.2, -1]}\n");
  EXPECT_NE(e.find("curve: W = sum of V_i (eq. 6) overflows at the start of robot 1"), std::string::npos) << e;
}

TEST(ScenarioLimits, NamesStayOneFolderUnderRuns) {
  const std::string rest = with_team("  robots:\n    - {id: 0, position: [2, 0, -1]}\n");
  for (const char* bad : {"\"../../escaped/x\"", "\"a/b\"", "\"a\\\\b\"", "\"..\"", "\".\"", "\"x..y\"", "\"a\\0b\"",
                          "\"a\\tb\"", "\"\""}) {
    const std::string e = error_of(std::string("name: ") + bad + "\n" + rest);
    EXPECT_NE(e.find("t.yaml:1:7: name: must"), std::string::npos) << bad << ": " << e;
  }
  EXPECT_EQ(parse_scenario("name: ok-name_1.v2\n" + rest, "t.yaml").name, "ok-name_1.v2");
  EXPECT_NE(error_of("name: " + std::string(201, 'a') + "\n" + rest).find("is 201 bytes long; expected at most 200"),
            std::string::npos);
}

TEST(ScenarioLimits, DeepNestingIsAMessage) {
  const std::string e = error_of("curve: " + std::string(100000, '[') + std::string(100000, ']') + "\n");
  EXPECT_NE(e.find("not valid YAML: nesting too deep"), std::string::npos) << e;
}

}  // namespace
}  // namespace perimeter::io
