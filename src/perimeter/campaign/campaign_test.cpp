// SPDX-License-Identifier: MIT
// perimeter campaign: a short campaign with oracles (determinism across
// thread counts, consistent rows, reproducers that reproduce, exactly
// point-symmetric mirrored starts, bad campaign files refused).
#include "perimeter/campaign/campaign.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "perimeter/core/error.hpp"

namespace perimeter::campaign {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// Small curves, small teams, short runs: a few seconds in all.
const char* kSmall = R"(name: test
seed: 3
scenarios: 10
families:
  - {kind: ellipse, a: [2.5, 3.2], b: [1.8, 2.4]}
  - {kind: paper}
  - {kind: cassini, c: [1.6, 1.9], waist: [0.3, 0.9]}
  - {kind: superellipse, a: [2, 2.6], b: [2, 2.6]}
  - {kind: star, R: [2.5, 3], amplitude: [0.05, 0.15], k: 4}
  - {kind: tilted, a: [2.5, 3.2], b: [1.8, 2.4]}
team: {size_fraction: [0.3, 1.0], max_robots: 6, radius: 0.3, augmented_factor: [1.0, 1.1], sensing_factor: [1.1, 1.5]}
starts: [{kind: random}, {kind: ring}, {kind: mirrored}]
control: {v_max: [0.2, 0.4], saturation: [clip, normalize]}
simulation: {dt: 0.04, duration: [30, 40]}
check: {pairs: 100}
reproducers: {max_runs: 3}
)";

TEST(Campaign, SameBytesOnOneAndTwoThreads) {
  const CampaignSpec spec = parse_campaign(kSmall, "small.yaml");
  RunOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const Result a = run_campaign(spec, one);
  const Result b = run_campaign(spec, two);
  const fs::path da = fs::path(testing::TempDir()) / "campaign_t1", db = fs::path(testing::TempDir()) / "campaign_t2";
  fs::remove_all(da);
  fs::remove_all(db);
  write_outputs(a, da);
  write_outputs(b, db);
  EXPECT_EQ(slurp(da / "campaign.csv"), slurp(db / "campaign.csv"));
  EXPECT_EQ(slurp(da / "summary.json"), slurp(db / "summary.json"));
  EXPECT_EQ(slurp(da / "summary.txt"), slurp(db / "summary.txt"));
  ASSERT_EQ(a.rows.size(), 10u);
  for (const Row& w : a.rows) {
    if (w.reproducer.empty()) continue;
    EXPECT_EQ(slurp(da / w.reproducer), slurp(db / w.reproducer)) << w.reproducer;
  }
  // Another seed gives another campaign.
  CampaignSpec other = spec;
  other.seed = 4;
  EXPECT_NE(table_csv(run_campaign(other, two)), table_csv(a));
}

// A checkpoint is the finished prefix of the campaign: its table is the
// beginning of the final table.
TEST(Campaign, CheckpointsArePrefixes) {
  const CampaignSpec spec = parse_campaign(kSmall, "small.yaml");
  RunOptions o;
  o.threads = 2;
  o.checkpoint_every = 3;
  std::vector<std::string> parts;
  o.checkpoint = [&](const Result& part) {
    EXPECT_LT(part.rows.size(), part.planned);
    EXPECT_NE(summary_json(part).find("\"complete\": false"), std::string::npos);
    parts.push_back(table_csv(part));
  };
  const Result r = run_campaign(spec, o);
  const std::string full = table_csv(r);
  EXPECT_NE(summary_json(r).find("\"complete\": true"), std::string::npos);
  ASSERT_GE(parts.size(), 1u);
  for (const auto& p : parts) {
    EXPECT_LT(p.size(), full.size());
    EXPECT_EQ(full.compare(0, p.size(), p), 0);
  }
}

TEST(Campaign, RowsAreConsistent) {
  const CampaignSpec spec = parse_campaign(kSmall, "small.yaml");
  RunOptions o;
  o.threads = 2;
  const Result r = run_campaign(spec, o);
  std::set<std::string> families;
  for (const Row& w : r.rows) {
    SCOPED_TRACE("scenario " + std::to_string(w.gen.index));
    ASSERT_TRUE(w.error.empty()) << w.error;
    families.insert(w.gen.family);
    EXPECT_TRUE(w.verdict == "holds" || w.verdict == "caveats" || w.verdict == "fails") << w.verdict;
    EXPECT_GE(w.robots, 2u);
    EXPECT_LE(w.robots, 6u);
    if (w.gen.start == "mirrored") { EXPECT_EQ(w.robots % 2, 0u); }
    EXPECT_EQ(w.verdict == "fails", !w.first_fail.empty());
    if (w.verdict == "caveats") { EXPECT_FALSE(w.first_caveat.empty()); }
    if (w.verdict == "holds") { EXPECT_TRUE(w.first_caveat.empty()); }
    if (w.collisions > 0) { EXPECT_LE(w.min_clearance, 0.0); }
    if (w.min_clearance <= 0.0) { EXPECT_GT(w.collisions, 0u); }
    EXPECT_NEAR(w.min_clearance, w.min_distance - 2.0 * w.gen.radius, 1e-9);
    if (w.converged) {
      EXPECT_GE(w.convergence_time, 0.0);
      EXPECT_LE(w.convergence_time, w.gen.duration + 1e-9);
      EXPECT_FALSE(w.deadlock);
    } else {
      EXPECT_LT(w.convergence_time, 0.0);
    }
    const bool should_reproduce = w.accepted() && (w.collisions > 0 || !w.converged);
    EXPECT_EQ(!w.reproducer.empty(), should_reproduce);
    EXPECT_GT(w.gen.augmented_radius, 0.0);
    EXPECT_GE(w.gen.augmented_radius, 2.0 * w.gen.radius);  // Def. 2
  }
  EXPECT_GE(families.size(), 3u);
}

// Every accepted failing scenario of a campaign gets a reproducer that,
// read back from its file, gives the same failure. (Whether a campaign finds
// any depends on check: one that simulates the team accepts none that fail.)
TEST(Campaign, CampaignReproducersReproduce) {
  CampaignSpec spec = parse_campaign(kSmall, "small.yaml");
  spec.scenarios = 8;
  RunOptions o;
  o.threads = 2;
  const Result r = run_campaign(spec, o);
  const fs::path dir = fs::path(testing::TempDir()) / "campaign_repro";
  fs::remove_all(dir);
  write_outputs(r, dir);
  for (const Row& w : r.rows) {
    if (w.reproducer.empty()) continue;
    SCOPED_TRACE(w.reproducer);
    const io::Scenario sc = io::load_scenario_file((dir / w.reproducer).string());
    EXPECT_EQ(sc.robots.size(), w.reproducer_robots);
    EXPECT_LE(sc.robots.size(), w.robots);
    EXPECT_EQ(run_failure(sc), w.failure);
  }
}

// The reducer and the reproducer file on failures that do not depend on
// check: runs too short to converge, and the tie of issue 13.
TEST(Campaign, ReproducerIsSmallerAndReproducesFromItsFile) {
  const std::string base = R"(curve: {alpha1: "x^2/9 + y^2/4 - 1", phi: "2"}
team:
  augmented_radius: 0.6
  defaults: {radius: 0.3, sensing_radius: 1.4}
  robots:
    - {id: 0, position: [3.2, 0, 2]}
    - {id: 1, position: [-3.2, 0, 2]}
    - {id: 2, position: [0, 2.3, 2.5]}
    - {id: 3, position: [0, -2.3, 1.5]}
    - {id: 4, position: [2, 1.8, 2]}
simulation: {dt: 0.04, duration: 3}
)";
  const io::Scenario sc = io::parse_scenario(base, "short.yaml");
  metrics::RunSummary s;
  ASSERT_EQ(run_failure(sc, &s), "no_convergence");
  const io::Scenario small = minimize(sc, "no_convergence", s, 10);
  EXPECT_LT(small.robots.size(), sc.robots.size());
  EXPECT_EQ(small.robots.size(), 1u);  // one robot alone does not converge in 3 s either
  std::ostringstream y;
  io::write_yaml(y, small);
  const io::Scenario back = io::parse_scenario(y.str(), "back.yaml");
  EXPECT_EQ(back.robots.size(), small.robots.size());
  EXPECT_EQ(back.robots[0].id, small.robots[0].id);
  EXPECT_EQ(back.robots[0].position, small.robots[0].position);
  EXPECT_EQ(run_failure(back), "no_convergence");
  // A budget of 0 runs keeps the team.
  EXPECT_EQ(minimize(sc, "no_convergence", s, 0).robots.size(), sc.robots.size());

  // A collision that needs no tie: robots that sense nothing (R_i = 0.05 m)
  // and meet where robot 1 converges onto robot 0's path; robots 2 and 3 are
  // bystanders. The reproducer is the colliding pair, ids kept.
  const std::string blind = R"(curve: {alpha1: "x^2/9 + y^2/4 - 1", phi: "2"}
team:
  augmented_radius: 0.6
  defaults: {radius: 0.3, sensing_radius: 0.05}
  robots:
    - {id: 0, position: [3, 0, 2]}
    - {id: 3, position: [-3, 0, 2]}
    - {id: 5, position: [0, 2.6, 2]}
    - {id: 7, position: [3.7, 0, 2]}
simulation: {dt: 0.04, duration: 30}
)";
  const io::Scenario t = io::parse_scenario(blind, "blind.yaml");
  metrics::RunSummary ts;
  ASSERT_EQ(run_failure(t, &ts), "collision");
  const io::Scenario pair = minimize(t, "collision", ts, 10);
  ASSERT_EQ(pair.robots.size(), 2u);
  EXPECT_EQ(pair.robots[0].id, 0);
  EXPECT_EQ(pair.robots[1].id, 7);
  std::ostringstream py;
  io::write_yaml(py, pair);
  metrics::RunSummary ps;
  EXPECT_EQ(run_failure(io::parse_scenario(py.str(), "pair.yaml"), &ps), "collision");
  EXPECT_LE(ps.min_clearance, 0.0);
}

TEST(Campaign, MirroredStartsArePointSymmetric) {
  CampaignSpec spec = parse_campaign(kSmall, "small.yaml");
  spec.starts = {StartKind{"mirrored"}};
  for (std::size_t i = 0; i < 12; ++i) {
    const Generated g = generate(spec, i);
    const io::Scenario sc = io::parse_scenario(g.yaml, "gen.yaml");
    SCOPED_TRACE(g.yaml);
    ASSERT_GE(sc.robots.size(), 2u);
    ASSERT_EQ(sc.robots.size() % 2, 0u);
    for (std::size_t k = 0; k + 1 < sc.robots.size(); k += 2) {
      const Vec3 p = sc.robots[k].position, q = sc.robots[k + 1].position;
      EXPECT_EQ(q.x(), -p.x());
      EXPECT_EQ(q.y(), -p.y());
      EXPECT_EQ(q.z(), p.z());
      EXPECT_GT((p - q).norm(), 2.0 * sc.team.augmented_radius + sc.team.epsilon);
    }
    if (g.family == "ellipse" || g.family == "paper" || g.family == "cassini" || g.family == "superellipse") {
      EXPECT_TRUE(g.symmetric);
    }
    // The curve is symmetric too: alpha1 and alpha2 agree bit for bit at each pair.
    if (g.symmetric) {
      for (std::size_t k = 0; k + 1 < sc.robots.size(); k += 2) {
        const auto a = sc.curve.evaluate(sc.robots[k].position), b = sc.curve.evaluate(sc.robots[k + 1].position);
        if (g.family == "star") {  // atan2 of the image differs by pi: equal up to rounding only
          EXPECT_NEAR(a.alpha1, b.alpha1, 1e-12);
          EXPECT_NEAR(a.alpha2, b.alpha2, 1e-12);
        } else {  // even polynomials: bit for bit (exact priority ties)
          EXPECT_EQ(a.alpha1, b.alpha1);
          EXPECT_EQ(a.alpha2, b.alpha2);
        }
      }
    }
  }
}

TEST(Campaign, GeneratedScenarioIsAFunctionOfSeedAndIndex) {
  const CampaignSpec spec = parse_campaign(kSmall, "small.yaml");
  EXPECT_EQ(generate(spec, 5).yaml, generate(spec, 5).yaml);
  EXPECT_NE(generate(spec, 5).yaml, generate(spec, 6).yaml);
  CampaignSpec more = spec;
  more.scenarios = 1000;  // the count does not change scenario 5
  EXPECT_EQ(generate(more, 5).yaml, generate(spec, 5).yaml);
}

void expect_bad(const std::string& text, const std::string& needle) {
  try {
    parse_campaign(text, "bad.yaml");
    ADD_FAILURE() << "accepted: " << text;
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(needle), std::string::npos) << m;
    EXPECT_EQ(m.rfind("bad.yaml:", 0), 0u) << m;
  }
}

TEST(Campaign, BadFilesNameFileLineAndField) {
  expect_bad("families: [{kind: ellipse}]\nteem: {}\n", "bad.yaml:2:1: teem: unknown key");
  expect_bad("families: [{kind: ellipse, a: [6, 3]}]\n", "families[0].a: impossible range [6, 3]");
  expect_bad("families: [{kind: ellipse, a: big}]\n", "families[0].a: expected a number, got 'big'");
  expect_bad("families: [{kind: blob}]\n", "families[0].kind: unknown family 'blob'");
  expect_bad("families: [{kind: star, k: 4.5}]\n", "families[0].k: expected integers");
  expect_bad("families: [{kind: paper, b: [0, 0.7]}]\n", "families[0].b: impossible range");
  expect_bad("families: [{kind: ellipse}]\nteam: {augmented_factor: 0.9}\n", "bad.yaml:2:26: team.augmented_factor: expected factors in [1, 10]");
  expect_bad("families: [{kind: ellipse}]\nteam: {min_robots: 5, max_robots: 3}\n", "team.max_robots: impossible");
  expect_bad("families: [{kind: ellipse}]\ncontrol: {saturation: [clip, squash]}\n", "control.saturation: unknown mode 'squash'");
  expect_bad("families: [{kind: ellipse}]\nstarts: [{kind: ring, band: 0.1}]\n", "starts[0].band: unknown key");
  expect_bad("scenarios: 10\n", "families: missing");
  expect_bad("families: [{kind: ellipse}]\nscenarios: -1\n", "scenarios: expected an integer from 1");
  expect_bad("families: [{kind: ellipse]\n", "not valid YAML");
}

TEST(Campaign, WilsonInterval) {
  const Interval a = wilson(5, 10);
  EXPECT_NEAR(a.p, 0.5, 1e-12);
  EXPECT_NEAR(a.lo, 0.2366, 1e-4);
  EXPECT_NEAR(a.hi, 0.7634, 1e-4);
  const Interval z = wilson(0, 10);
  EXPECT_EQ(z.lo, 0.0);
  EXPECT_NEAR(z.hi, 0.2775, 1e-4);
  const Interval all = wilson(100, 100);
  EXPECT_NEAR(all.lo, 0.9630, 1e-4);
  EXPECT_NEAR(all.hi, 1.0, 1e-12);
}

}  // namespace
}  // namespace perimeter::campaign
