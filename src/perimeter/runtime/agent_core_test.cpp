// SPDX-License-Identifier: MIT
// Robot K's controller logic without the middleware: what it publishes for
// given pose samples, against the library's controller called directly.
#include "perimeter/runtime/agent.hpp"

#include <gtest/gtest.h>

#include "perimeter/core/error.hpp"
#include "perimeter/sensing/registry.hpp"
#include "perimeter/core/random.hpp"
#include "perimeter/sim/spacing_ring.hpp"

#include <cmath>
#include <optional>

namespace perimeter::runtime {
namespace {

// Three robots: 0 and 1 are 1.35 m apart (within R = 1.4, beyond
// 2 r~ + eps = 1.3), robot 7 is far away. Robot 1 yields to robot 0 in phi
// (Def. 6: |alpha1(q_1)| = 13.34 > |alpha1(q_0)| = 12.71), with
// delta_10 = (1.35^2 - 1.3^2) / (1.4^2 - 1.3^2) = 0.491 (Def. 3): the tests
// run robot 1's agent.
const char* kYaml = R"(curve: {preset: paper}
team:
  augmented_radius: 0.6
  epsilon: 0.1
  robots:
    - {id: 0, position: [2.6, 0, -0.5]}
    - {id: 1, position: [2.6, 1.35, -0.5]}
    - {id: 7, position: [-2.6, 0, -0.5]}
simulation: {dt: 0.02, duration: 1}
)";

io::Scenario scenario() { return io::parse_scenario(kYaml, "t.yaml"); }

control::ControlOutput direct(const io::Scenario& sc, const Vec3& q, std::vector<Vec3> others) {
  const control::Controller c(sc.curve, sc.team);
  control::ControlOutput out;
  const std::vector<control::RobotId> ids = {sc.robots[0].id, sc.robots[2].id};  // robot 1's neighbours
  c.compute(q, sc.robots[1].id, sc.robots[1].params, others, ids, out);
  return out;
}

TEST(AgentCore, FirstCommandIsTheLibraryControllerOnTheReceivedPoses) {
  // Given every robot's pose at t = 0, when robot 1 steps, then it publishes
  // exactly control::Controller's command for q_1 with neighbours {q_0, q_7}.
  const io::Scenario sc = scenario();
  AgentCore a(sc, 1, AgentTimeouts{}, 1.0);
  const AgentCore::Step s0 = a.step(10.0);
  EXPECT_FALSE(s0.publish);
  EXPECT_EQ(s0.status.mode, AgentMode::waiting);
  for (const auto& r : sc.robots) a.on_pose(r.id, 0.0, r.position, 10.0);
  const AgentCore::Step s = a.step(10.0);
  ASSERT_TRUE(s.publish);
  const auto ref = direct(sc, sc.robots[1].position, {sc.robots[0].position, sc.robots[2].position});
  EXPECT_EQ(s.cmd.v, ref.v);  // bit for bit
  EXPECT_EQ(s.cmd.stamp, 0.0);
  EXPECT_EQ(s.status.detected, 1);  // robot 0 only (Def. 1)
  EXPECT_EQ(s.status.phi, ref.phi);
  EXPECT_EQ(s.status.mode, AgentMode::running);
  EXPECT_NEAR(ref.phi, (1.35 * 1.35 - 1.69) / (1.96 - 1.69), 1e-12);  // the neighbour matters
}

TEST(AgentCore, CommandsOnlyAtControlInstants) {
  // Poses every 1/150 s: a command at t = 0, none at 1/150 and 2/150, the
  // next at 3/150 = dt (1 / 150 s, three per 0.02 s control period).
  const io::Scenario sc = scenario();
  AgentCore a(sc, 1, AgentTimeouts{}, 1.0);
  std::vector<bool> published;
  for (int j = 0; j < 7; ++j) {
    const double t = j / 150.0;
    for (const auto& r : sc.robots) a.on_pose(r.id, t, r.position, 10.0 + t);
    published.push_back(a.step(10.0 + t).publish);
  }
  EXPECT_EQ(published, (std::vector<bool>{true, false, false, true, false, false, true}));
}

TEST(AgentCore, OwnPoseWatchdogHovers) {
  // No own pose for more than the timeout (0.25 s world time = 0.05 s wall
  // at speed 5): the command is zero and the status says hover.
  const io::Scenario sc = scenario();
  AgentCore a(sc, 1, AgentTimeouts{}, 5.0);
  for (const auto& r : sc.robots) a.on_pose(r.id, 0.0, r.position, 10.0);
  ASSERT_TRUE(a.step(10.0).publish);
  const AgentCore::Step before = a.step(10.049);
  EXPECT_EQ(before.status.mode, AgentMode::running);
  EXPECT_NE(before.cmd.v, Vec3::Zero());  // keep-alive: the last command again
  const AgentCore::Step s = a.step(10.051);
  EXPECT_EQ(s.status.mode, AgentMode::hover);
  EXPECT_FALSE(s.status.own_pose_fresh);
  EXPECT_TRUE(s.status_changed);
  // Zero commands, one per control period (0.02 s world = 0.004 s wall).
  const AgentCore::Step z = a.step(10.054);
  ASSERT_TRUE(z.publish);
  EXPECT_EQ(z.cmd.v, Vec3::Zero());
  EXPECT_FALSE(a.step(10.055).publish);
  // Then poses come back: it runs again.
  for (const auto& r : sc.robots) a.on_pose(r.id, 1.0, r.position, 10.2);
  const AgentCore::Step back = a.step(10.2);
  EXPECT_EQ(back.status.mode, AgentMode::running);
  EXPECT_TRUE(back.publish);
  EXPECT_NE(back.cmd.v, Vec3::Zero());
}

TEST(AgentCore, SilentNeighbourIsKeptWhereItWasLastSeen) {
  // Robot 0 is heard at t = 0 only; at t = 1 s robot 1's command uses q_0(0)
  // (stale, counted), not nothing: the same as the controller with q_0.
  const io::Scenario sc = scenario();
  AgentCore a(sc, 1, AgentTimeouts{}, 1.0);
  for (const auto& r : sc.robots) a.on_pose(r.id, 0.0, r.position, 10.0);
  a.step(10.0);
  const Vec3 q1(2.6, 1.30, -0.5);
  a.on_pose(1, 1.0, q1, 11.0);
  a.on_pose(7, 1.0, sc.robots[2].position, 11.0);
  const AgentCore::Step s = a.step(11.0);
  ASSERT_TRUE(s.publish);
  EXPECT_EQ(s.status.stale_neighbours, 1);
  EXPECT_EQ(s.cmd.v, direct(sc, q1, {sc.robots[0].position, sc.robots[2].position}).v);
  EXPECT_NE(s.cmd.v, direct(sc, q1, {sc.robots[2].position}).v);
}

TEST(AgentCore, OlderPoseDoesNotReplaceNewer) {
  const io::Scenario sc = scenario();
  AgentCore a(sc, 1, AgentTimeouts{}, 1.0);
  for (const auto& r : sc.robots) a.on_pose(r.id, 0.1, r.position, 10.0);
  a.on_pose(0, 0.05, Vec3(2.6, 0.6, -0.5), 10.0);  // reordered by jitter: ignored
  const AgentCore::Step s = a.step(10.0);
  EXPECT_EQ(s.cmd.v, direct(sc, sc.robots[1].position, {sc.robots[0].position, sc.robots[2].position}).v);
  EXPECT_NE(s.cmd.v, direct(sc, sc.robots[1].position, {Vec3(2.6, 0.6, -0.5), sc.robots[2].position}).v);
}

// The scenario's sensing: section is applied between the network and the
// controller, with the simulators' layer (sensing/sensor.hpp): oracles from
// the sensing model called directly and the controller on its reports.
control::ControlOutput direct_with(const io::Scenario& sc, const Vec3& q, const std::vector<Vec3>& others,
                                   const std::vector<control::RobotId>& ids) {
  const control::Controller c(sc.curve, sc.team);
  control::ControlOutput out;
  c.compute(q, sc.robots[1].id, sc.robots[1].params, others, ids, out);
  return out;
}

io::Scenario sensing_scenario(const std::string& section) {
  return io::parse_scenario(std::string(kYaml) + "sensing: " + section + "\n", "t.yaml");
}

TEST(AgentCoreSensing, NoisyDetectionIsTheModelsReportOfTheNeighbourInRange) {
  // Robot 1 (index 1) detects robot 0 (index 0, 1.35 m away, within R = 1.4)
  // at step 0: the command is the controller's on exactly the position the
  // gaussian model reports for (seed 3, step 0, i = 1, j = 0); robot 7 is
  // out of range and never measured.
  const io::Scenario sc = sensing_scenario("{noise: 0.05, seed: 3}");
  AgentCore a(sc, 1, AgentTimeouts{}, 1.0);
  for (const auto& r : sc.robots) a.on_pose(r.id, 0.0, r.position, 10.0);
  const AgentCore::Step s = a.step(10.0);
  ASSERT_TRUE(s.publish);
  const auto model = sensing::make_model(sc.sensing);
  Vec3 reported;
  ASSERT_TRUE(model->measure(sensing::Query{0, 1, 0, sc.robots[0].position}, reported));
  EXPECT_NE(reported, sc.robots[0].position);
  const auto ref = direct_with(sc, sc.robots[1].position, {reported}, {0});
  EXPECT_EQ(s.cmd.v, ref.v);  // bit for bit
  EXPECT_NE(s.cmd.v, direct_with(sc, sc.robots[1].position, {sc.robots[0].position}, {0}).v);
  // Step 3 (t = 0.06 s): a fresh draw for (3, 1, 0).
  for (const auto& r : sc.robots) a.on_pose(r.id, 0.06, r.position, 10.06);
  const AgentCore::Step s3 = a.step(10.06);
  ASSERT_TRUE(s3.publish);
  ASSERT_TRUE(model->measure(sensing::Query{3, 1, 0, sc.robots[0].position}, reported));
  EXPECT_EQ(s3.cmd.v, direct_with(sc, sc.robots[1].position, {reported}, {0}).v);
}

TEST(AgentCoreSensing, StepsCountFromTheFirstControlStamp) {
  // A source clock that does not start at 0 (system time, an offset): the
  // first control step is step 0 of the sensing layer and the next ones
  // follow, so the draws are those of (seed, 0, 1, 0) and (seed, 3, 1, 0);
  // no loop over the 10^9 s before the first stamp.
  const io::Scenario sc = sensing_scenario("{noise: 0.05, seed: 3}");
  AgentCore a(sc, 1, AgentTimeouts{}, 1.0);
  const double t0 = 1.7e9;
  for (const auto& r : sc.robots) a.on_pose(r.id, t0, r.position, 10.0);
  const AgentCore::Step s = a.step(10.0);
  ASSERT_TRUE(s.publish);
  const auto model = sensing::make_model(sc.sensing);
  Vec3 reported;
  ASSERT_TRUE(model->measure(sensing::Query{0, 1, 0, sc.robots[0].position}, reported));
  EXPECT_EQ(s.cmd.v, direct_with(sc, sc.robots[1].position, {reported}, {0}).v);
  for (const auto& r : sc.robots) a.on_pose(r.id, t0 + 0.06, r.position, 10.06);
  const AgentCore::Step s3 = a.step(10.06);
  ASSERT_TRUE(s3.publish);
  ASSERT_TRUE(model->measure(sensing::Query{3, 1, 0, sc.robots[0].position}, reported));
  EXPECT_EQ(s3.cmd.v, direct_with(sc, sc.robots[1].position, {reported}, {0}).v);
}

TEST(AgentCoreSensing, DelayReportsTheNeighbourAsItWasDelayStepsEarlier) {
  // delay 0.04 s = 2 control steps: at step k robot 1 sees robot 0 where it
  // was at step k - 2 (k - 2 < 0: at step 0), while the range is judged on
  // the current positions.
  const io::Scenario sc = sensing_scenario("{delay: 0.04}");
  AgentCore a(sc, 1, AgentTimeouts{}, 1.0);
  auto q0 = [](int k) { return Vec3(2.6, 0.01 * k, -0.5); };
  for (int k = 0; k <= 4; ++k) {
    const double t = 0.02 * k;
    a.on_pose(0, t, q0(k), 10.0 + t);
    a.on_pose(1, t, sc.robots[1].position, 10.0 + t);
    a.on_pose(7, t, sc.robots[2].position, 10.0 + t);
    const AgentCore::Step s = a.step(10.0 + t);
    ASSERT_TRUE(s.publish) << k;
    EXPECT_EQ(s.cmd.v, direct_with(sc, sc.robots[1].position, {q0(std::max(0, k - 2))}, {0}).v) << k;
  }
}

TEST(AgentCoreSensing, FullDropoutLeavesTheRobotAlone) {
  const io::Scenario sc = sensing_scenario("{dropout: 1}");
  AgentCore a(sc, 1, AgentTimeouts{}, 1.0);
  for (const auto& r : sc.robots) a.on_pose(r.id, 0.0, r.position, 10.0);
  const AgentCore::Step s = a.step(10.0);
  ASSERT_TRUE(s.publish);
  EXPECT_EQ(s.status.detected, 0);
  EXPECT_EQ(s.cmd.v, direct_with(sc, sc.robots[1].position, {}, {}).v);
}

TEST(AgentCore, BadSamplesNeverReachTheControllerAndAreCounted) {
  // A NaN pose of robot 0 and a pose of robot 5 (not in the scenario) are
  // refused and counted; the command is the one without them.
  const io::Scenario sc = scenario();
  AgentCore a(sc, 1, AgentTimeouts{}, 1.0);
  for (const auto& r : sc.robots) a.on_pose(r.id, 0.0, r.position, 10.0);
  EXPECT_FALSE(a.on_pose(0, 0.01, Vec3(std::nan(""), 0, 0), 10.0));
  EXPECT_FALSE(a.on_pose(0, std::nan(""), Vec3(2.6, 0.6, -0.5), 10.0));
  EXPECT_FALSE(a.on_pose(5, 0.01, Vec3(2.6, 1.0, -0.5), 10.0));
  const AgentCore::Step s = a.step(10.0);
  ASSERT_TRUE(s.publish);
  EXPECT_EQ(s.cmd.v, direct(sc, sc.robots[1].position, {sc.robots[0].position, sc.robots[2].position}).v);
  EXPECT_EQ(s.status.rejected_nan, 2u);
  EXPECT_EQ(s.status.rejected_unknown, 1u);
}

// The same three robots with a flight section (pads under the starts, no fence).
io::Scenario flight_scenario() {
  return io::parse_scenario(std::string(kYaml) + "flight: {ground: -1.5, takeoff_height: 1.0}\n", "f.yaml");
}

TEST(AgentCore, FlightStopActsBeforeTheNextControlInstant) {
  // Given robot 1 flying (takeoff), when a stop arrives between two control
  // instants, then the very next step publishes exactly 0 (not at the next
  // pose of a control instant), the status says emergency_stop and the
  // reaction time is the issue-to-receipt lag plus the wait for the step.
  const io::Scenario sc = flight_scenario();
  AgentCore a(sc, 1, AgentTimeouts{}, 1.0);
  for (const auto& r : sc.robots) a.on_pose(r.id, 0.0, Vec3(r.position.x(), r.position.y(), -1.5), 10.0);
  ASSERT_TRUE(a.step(10.0).publish);  // idle: 0
  a.on_operator(OperatorMsg{-1, static_cast<std::uint8_t>(OperatorCommand::takeoff), 1, 100.0, "t"}, 10.001, 100.002);
  EXPECT_EQ(a.ops()->state(), FlightState::takeoff);
  for (const auto& r : sc.robots) a.on_pose(r.id, 0.02, Vec3(r.position.x(), r.position.y(), -1.5), 10.02);
  const AgentCore::Step up = a.step(10.02);
  ASSERT_TRUE(up.publish);
  EXPECT_GT(up.cmd.v.z(), 0.0);
  EXPECT_NEAR(up.status.reaction, 0.002 + 0.019, 1e-9);
  // Between control instants (no new own pose): nothing to publish ...
  EXPECT_FALSE(a.step(10.021).publish);
  // ... until the stop: published at once, exactly 0.
  a.on_operator(OperatorMsg{1, static_cast<std::uint8_t>(OperatorCommand::stop), 2, 200.0, "t"}, 10.022, 200.0005);
  const AgentCore::Step st = a.step(10.0225);
  ASSERT_TRUE(st.publish);
  EXPECT_EQ(st.cmd.v, Vec3::Zero());
  EXPECT_EQ(st.status.flight_state, static_cast<std::uint8_t>(FlightState::emergency_stop));
  EXPECT_NEAR(st.status.reaction, 0.0005 + 0.0005, 1e-9);
  EXPECT_LT(st.status.reaction, sc.simulation.dt);  // within one control period
  EXPECT_TRUE(st.status_changed);
  // A stop for another robot is ignored.
  AgentCore b(sc, 0, AgentTimeouts{}, 1.0);
  b.on_operator(OperatorMsg{1, static_cast<std::uint8_t>(OperatorCommand::stop), 3, 0.0, "t"}, 10.0, 0.0);
  EXPECT_FALSE(b.ops()->stop_latched());
}

TEST(AgentCore, FlightToleratesAClockOffsetAndJitterAndRefusesAFutureStamp) {
  // Poses stamped 1000.0037 s + j/150 + U(-2, 2) ms (another host's clock):
  // one command per control period, none refused; then an own pose stamped
  // 1 s ahead is refused (counted) and its position never used.
  const io::Scenario sc = flight_scenario();
  AgentCore a(sc, 1, AgentTimeouts{}, 1.0);
  random::Stream rng(7);
  int published = 0;
  AgentCore::Step s;
  for (int j = 0; j < 150; ++j) {
    const double wall = 10.0 + j / 150.0;
    const double stamp = 1000.0037 + j / 150.0 + 0.002 * (2 * rng.uniform() - 1);
    for (const auto& r : sc.robots) a.on_pose(r.id, stamp, Vec3(r.position.x(), r.position.y(), -1.5), wall + 0.0005);
    s = a.step(wall + 0.001);
    published += s.publish;
  }
  EXPECT_NEAR(published, 50, 1);  // 1 s at dt = 0.02
  EXPECT_EQ(s.status.rejected_future + s.status.rejected_stale, 0u);
  EXPECT_NEAR(s.status.clock_offset, 1000.0037 - 10.0005, 0.003);
  EXPECT_FALSE(a.on_pose(1, 1000.0037 + 2.0, Vec3(5, 5, 5), 11.0));
  EXPECT_EQ(a.step(11.0).status.rejected_future, 1u);
  // The takeoff target is the real position (the refused pose is not known).
  a.on_operator(OperatorMsg{-1, static_cast<std::uint8_t>(OperatorCommand::takeoff), 1, 0.0, "t"}, 11.0, 0.0);
  EXPECT_NE(a.ops()->reason().find("z = -0.5 m"), std::string::npos) << a.ops()->reason();
}

// docs/flying.md, "Bad input on the wire": a refused sample is dropped, so a
// robot whose samples are all refused is not heard and the link failsafes
// act, exactly as for a killed link. Robot 1 flying (takeoff); then (a) its
// own poses all NaN: failsafe_hover "no own pose" once flight.failsafe.
// pose_timeout has passed since the last good one, not before; (b) on a
// second agent (robot 7), robot 0's poses all stamped in the future:
// failsafe_hover "no pose of robot 0" after neighbour_timeout. Every refused
// sample is counted.
TEST(AgentCore, PersistentBadSamplesTriggerTheLinkFailsafe) {
  const io::Scenario sc = flight_scenario();
  const double pose_timeout = sc.flight.failsafe.pose_timeout;
  const double neighbour_timeout = sc.flight.failsafe.neighbour_timeout;
  const double dt = sc.simulation.dt;
  auto ground = [&](const config::RobotSpec& r) { return Vec3(r.position.x(), r.position.y(), -1.5); };
  auto airborne_agent = [&](AgentCore& a) {
    // Good poses from t = -0.1 s on: the source clock learns its offset
    // (runtime::SourceClock: 8 samples) before any stamp can be judged.
    for (int j = 5; j >= 0; --j) {
      for (const auto& r : sc.robots) ASSERT_TRUE(a.on_pose(r.id, -j * dt, ground(r), 10.0 - j * dt));
    }
    ASSERT_TRUE(a.step(10.0).publish);
    a.on_operator(OperatorMsg{-1, static_cast<std::uint8_t>(OperatorCommand::takeoff), 1, 0.0, "t"}, 10.0, 0.0);
    ASSERT_EQ(a.ops()->state(), FlightState::takeoff);
  };
  // Agent `self` airborne; from t = dt on every sample of robot `bad_id` is
  // replaced by bad(t) (stamp, position); `refused` reads the status counter
  // that must count them. Takeoff until `timeout` after the last good
  // sample (t = 0), then failsafe_hover for `reason`.
  auto refused_until_failsafe = [&](int self, int bad_id, auto&& bad, auto&& refused, double timeout,
                                    const std::string& reason) {
    SCOPED_TRACE(reason);
    AgentCore a(sc, self, AgentTimeouts{}, 1.0);
    airborne_agent(a);
    std::uint32_t sent = 0;
    for (int k = 1; k * dt <= timeout + 3 * dt; ++k) {
      const double t = k * dt;
      for (const auto& r : sc.robots) {
        const bool is_bad = r.id == bad_id;
        const auto [stamp, q] = is_bad ? bad(t) : std::pair<double, Vec3>(t, ground(r));
        EXPECT_EQ(a.on_pose(r.id, stamp, q, 10.0 + t), !is_bad);
        sent += is_bad;
      }
      const AgentCore::Step s = a.step(10.0 + t);
      EXPECT_EQ(refused(s.status), sent);
      if (t < timeout - 1e-9) {
        EXPECT_EQ(a.ops()->state(), FlightState::takeoff) << "t = " << t;
      }
    }
    EXPECT_EQ(a.ops()->state(), FlightState::failsafe_hover);
    EXPECT_NE(a.ops()->reason().find(reason), std::string::npos) << a.ops()->reason();
  };
  // (a) robot 1's own poses NaN.
  refused_until_failsafe(
      1, 1, [](double t) { return std::pair<double, Vec3>(t, Vec3(std::nan(""), 0.0, -1.5)); },
      [](const auto& st) { return st.rejected_nan; }, pose_timeout, "no own pose");
  // (b) robot 0's poses stamped 10^3 s ahead, seen by robot 7.
  refused_until_failsafe(
      7, 0, [&](double t) { return std::pair<double, Vec3>(t + 1e3, ground(sc.robots[0])); },
      [](const auto& st) { return st.rejected_future; }, neighbour_timeout, "no pose of robot 0");
}

TEST(AgentCore, UnknownIdIsAnInputError) {
  EXPECT_THROW(AgentCore(scenario(), 3, AgentTimeouts{}, 1.0), InputError);
}

// Even spacing (docs/spacing.md, "Fleet runtime"): four agents in lockstep on
// the same poses, each hearing the others' phase messages of the previous
// control step, against sim::SpacingRing (the simulators' ring) fed the same
// positions: the same phases, targets, compensation and kappa, bit for bit,
// and the command is the library controller's with that kappa. Robot 3 stops
// broadcasting at step 150; after ring_timeout the others' rings hold three.
namespace spacing_case {
const char* kYaml = R"(curve: {preset: paper}
team:
  augmented_radius: 0.6
  epsilon: 0.1
  defaults: {radius: 0.3, sensing_radius: 1.4}
  generate:
    - {layout: on_curve, count: 1, phase: 0.0}
    - {layout: on_curve, count: 1, phase: 0.2}
    - {layout: on_curve, count: 1, phase: 0.45}
    - {layout: on_curve, count: 1, phase: 0.7}
control: {v_max: 0.2}
simulation: {dt: 0.02, duration: 1}
spacing: {enabled: true, nominal_speed: 0.12, gain: 1.0, min_speed: 0.04, ring_timeout: 0.5}
)";
}  // namespace spacing_case

TEST(AgentCore, SpacingIsTheSimulatorsRingBitForBit) {
  const io::Scenario sc = io::parse_scenario(spacing_case::kYaml, "s.yaml");
  ASSERT_EQ(sc.robots.size(), 4u);
  ASSERT_TRUE(sc.spacing_arc.has_value());
  const control::SpacingParams params = sc.spacing.resolve(sc.team.v_max);
  std::vector<int> ids;
  for (const auto& r : sc.robots) ids.push_back(r.id);
  sim::SpacingRing ring(params, *sc.spacing_arc, ids);
  std::vector<AgentCore> agents;
  for (int id : ids) agents.emplace_back(sc, id, AgentTimeouts{}, 1.0);
  std::vector<Vec3> q;
  for (const auto& r : sc.robots) q.push_back(r.position);
  const control::Controller c(sc.curve, sc.team);
  const double dt = sc.simulation.dt;
  const double L = sc.spacing_arc->length();
  std::vector<std::optional<PhaseMsg>> sent(4);  // the previous step's messages
  constexpr int kSilent = 150;                   // robot 3 stops broadcasting
  for (int k = 0; k < 300; ++k) {
    const double t = k * dt;
    ring.update(t, [&](std::size_t i) -> const Vec3& { return q[i]; },
                [&](std::size_t i) { return i != 3 || k < kSilent; });
    std::vector<Vec3> next = q;
    std::vector<std::optional<PhaseMsg>> now(4);
    for (std::size_t i = 0; i < 4; ++i) {
      for (std::size_t j = 0; j < 4; ++j) agents[i].on_pose(ids[j], t, q[j], 10.0 + t);
      for (std::size_t j = 0; j < 4; ++j) {
        if (j != i && sent[j]) {
          EXPECT_TRUE(agents[i].on_phase(*sent[j]));
        }
      }
      const AgentCore::Step s = agents[i].step(10.0 + t);
      ASSERT_TRUE(s.publish) << "step " << k;
      ASSERT_TRUE(s.publish_phase);
      const auto v = agents[i].spacing_view();
      ASSERT_TRUE(v.has_value());
      ASSERT_EQ(v->s, ring.phase(i)) << "robot " << i << " step " << k;
      ASSERT_EQ(v->target, ring.target(i)) << "robot " << i << " step " << k;
      ASSERT_EQ(v->comp, ring.compensation(i)) << "robot " << i << " step " << k;
      ASSERT_EQ(v->ring.fresh, ring.ring(i).fresh) << "robot " << i << " step " << k;
      ASSERT_EQ(v->ring.gap_ahead, ring.ring(i).gap_ahead);
      const double kappa = control::speed_factor(ring.speed(i), sc.curve.evaluate(q[i]).tangent.norm(), sc.team);
      ASSERT_EQ(v->kappa, kappa);
      EXPECT_EQ(s.phase.id, ids[i]);
      EXPECT_EQ(s.phase.stamp, t);
      EXPECT_EQ(s.phase.s, ring.phase(i));
      EXPECT_EQ(s.phase.length, L);
      // The command: the library controller with that kappa (neighbours in id order).
      std::vector<Vec3> others;
      std::vector<control::RobotId> oid;
      for (std::size_t j = 0; j < 4; ++j) {
        if (j != i) {
          others.push_back(q[j]);
          oid.push_back(ids[j]);
        }
      }
      control::ControlOutput out;
      c.compute(q[i], ids[i], sc.robots[i].params, others, oid, out, {}, kappa);
      ASSERT_EQ(s.cmd.v, out.v);
      next[i] = q[i] + dt * s.cmd.v;  // eq. (1)
      if (i != 3 || k < kSilent) now[i] = s.phase;
    }
    sent = now;
    q = next;
  }
  // Robot 3 is out of the others' rings (silent for 3 s > ring_timeout 0.5 s).
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(agents[i].spacing_view()->ring.fresh, 2) << i;
  // The law acted: some robot's target differed from v_c during the run (the
  // start is uneven): checked on the final compensation or target.
  bool moved = false;
  for (std::size_t i = 0; i < 4; ++i) moved = moved || ring.target(i) != params.nominal_speed;
  EXPECT_TRUE(moved);
}

TEST(AgentCore, PhaseMessagesAreGated) {
  const io::Scenario sc = io::parse_scenario(spacing_case::kYaml, "s.yaml");
  AgentCore a(sc, sc.robots[1].id, AgentTimeouts{}, 1.0);
  const double L = sc.spacing_arc->length();
  const int other = sc.robots[2].id;
  EXPECT_TRUE(a.on_phase({other, 1.0, 0.5, L}));
  EXPECT_FALSE(a.on_phase({sc.robots[1].id, 1.0, 0.5, L}));  // its own
  EXPECT_FALSE(a.on_phase({99, 1.0, 0.5, L}));                // not in the scenario
  EXPECT_FALSE(a.on_phase({other, std::nan(""), 0.5, L}));
  EXPECT_FALSE(a.on_phase({other, 1.0, std::nan(""), L}));
  EXPECT_FALSE(a.on_phase({other, 1.0, L, L}));               // s outside [0, L)
  EXPECT_FALSE(a.on_phase({other, 1.0, -0.1, L}));
  EXPECT_FALSE(a.on_phase({other, 1.0, 0.5, 2 * L}));          // another loop
  // Without spacing: no phase topic, nothing accepted, nothing published.
  const io::Scenario plain = scenario();
  AgentCore b(plain, 1, AgentTimeouts{}, 1.0);
  EXPECT_FALSE(b.spacing());
  EXPECT_FALSE(b.on_phase({0, 1.0, 0.5, L}));
  for (const auto& r : plain.robots) b.on_pose(r.id, 0.0, r.position, 10.0);
  const AgentCore::Step s = b.step(10.0);
  EXPECT_TRUE(s.publish);
  EXPECT_FALSE(s.publish_phase);
}

}  // namespace
}  // namespace perimeter::runtime
