// SPDX-License-Identifier: MIT
// Flight operations without middleware (docs/flying.md): every transition of
// FlightOps, the geofence and the flight plan check, SourceClock, frames.
#include "perimeter/runtime/flight_ops.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "perimeter/core/error.hpp"
#include "perimeter/core/random.hpp"
#include "perimeter/io/scenario.hpp"
#include "perimeter/runtime/frames.hpp"

namespace perimeter::runtime {
namespace {

// Two robots: pads at (0, -1) and (1, -1), starts (0, 1, 1.5) and (1, 1, 1.5);
// takeoff to 1 m. Hover points (0, -1, 1) and (1, -1, 1): robot 0's transit
// (0,-1,1) -> (0,1,1.5) passes 1.0 m from robot 1's hover point (> 0.7).
struct Rig {
  config::FlightConfig cfg;
  std::vector<config::RobotSpec> robots;
  std::vector<std::optional<Vec3>> pos;
  std::vector<double> age;
  Rig() {
    cfg.enabled = true;
    cfg.takeoff_height = 1.0;
    cfg.pads = {{0, -1}, {1, -1}};
    cfg.geofence = config::Geofence{{{-2, -2}, {2, -2}, {2, 2}, {-2, 2}}, 0.2, 2.5, 0.3, 0.5};
    robots = {{0, Vec3(0, 1, 1.5), {}}, {1, Vec3(1, 1, 1.5), {}}};
    pos = {Vec3(0, -1, 0), Vec3(1, -1, 0)};
    age = {0.0, 0.0};
  }
  FlightInput in(double now, std::size_t self) {
    FlightInput i;
    i.now = now;
    i.own = pos[self];
    i.own_age = age[self];
    i.robots = pos;
    i.robot_age = age;
    i.heartbeat_age = 0.0;
    return i;
  }
};

TEST(FlightOps, IdleTakeoffHoverGotoAtStartPerimeterLandIdle) {
  // Given robot 0 on its pad, when the operator sends takeoff then start and
  // the robots move as commanded, then it passes every state of the nominal
  // flight in order and lands where it circulated.
  Rig r;
  FlightOps a(r.cfg, r.robots, 0);
  EXPECT_EQ(a.state(), FlightState::idle);
  EXPECT_EQ(a.command_velocity(r.in(0, 0)), Vec3::Zero());
  ASSERT_TRUE(a.command(OperatorCommand::takeoff, 0.0, r.in(0, 0)));
  EXPECT_EQ(a.state(), FlightState::takeoff);
  const Vec3 up = a.command_velocity(r.in(0, 0));
  EXPECT_EQ(up, Vec3(0, 0, r.cfg.takeoff_speed));  // straight up at the climb speed
  r.pos[0] = Vec3(0, -1, 0.97);  // within arrive_tolerance of z = 1
  r.pos[1] = Vec3(1, -1, 1.0);
  a.update(r.in(2, 0));
  EXPECT_EQ(a.state(), FlightState::hover);
  ASSERT_TRUE(a.command(OperatorCommand::start, 3.0, r.in(3, 0)));
  EXPECT_EQ(a.state(), FlightState::goto_start);
  // Its turn (robot 1 hovers over its pad): straight at goto_speed to (0, 1, 1.5).
  const Vec3 v = a.command_velocity(r.in(3, 0));
  EXPECT_NEAR(v.norm(), r.cfg.goto_speed, 1e-12);
  EXPECT_NEAR(v.normalized().dot((Vec3(0, 1, 1.5) - Vec3(0, -1, 0.97)).normalized()), 1.0, 1e-12);
  r.pos[0] = Vec3(0, 0.98, 1.5);
  a.update(r.in(8, 0));
  EXPECT_EQ(a.state(), FlightState::at_start);
  a.update(r.in(8.1, 0));
  EXPECT_EQ(a.state(), FlightState::at_start);  // robot 1 not at its start yet
  r.pos[1] = Vec3(1, 1, 1.5);
  a.update(r.in(12, 0));
  EXPECT_EQ(a.state(), FlightState::perimeter);
  EXPECT_TRUE(a.wants_controller());
  ASSERT_TRUE(a.command(OperatorCommand::land, 20, r.in(20, 0)));
  EXPECT_EQ(a.state(), FlightState::landing);
  r.pos[0] = Vec3(0.3, 1.2, 1.4);
  const Vec3 down = a.command_velocity(r.in(20, 0));
  EXPECT_NEAR(down.z(), -r.cfg.land_speed, 1e-12);
  r.pos[0] = Vec3(0.3, 1.2, 0.005);
  a.update(r.in(24, 0));
  EXPECT_EQ(a.state(), FlightState::idle);
  EXPECT_EQ(a.reason(), "landed");
  // The recorded transitions, in order.
  std::vector<FlightState> seen;
  for (const auto& t : a.history()) seen.push_back(t.to);
  EXPECT_EQ(seen, (std::vector<FlightState>{FlightState::takeoff, FlightState::hover, FlightState::goto_start,
                                            FlightState::at_start, FlightState::perimeter, FlightState::landing,
                                            FlightState::idle}));
}

TEST(FlightOps, OneAtATimeTheSecondWaitsForTheFirst) {
  Rig r;
  r.pos = {Vec3(0, -1, 1), Vec3(1, -1, 1)};
  FlightOps b(r.cfg, r.robots, 1);
  ASSERT_TRUE(b.command(OperatorCommand::takeoff, 0, r.in(0, 1)));
  b.update(r.in(0.1, 1));
  ASSERT_EQ(b.state(), FlightState::hover);
  ASSERT_TRUE(b.command(OperatorCommand::start, 1, r.in(1, 1)));
  // Robot 0 still over its pad: robot 1 holds (command toward its hover point: 0 here).
  EXPECT_EQ(b.command_velocity(r.in(1, 1)), Vec3::Zero());
  EXPECT_EQ(b.reason(), "waiting for robot 0 to reach its start");
  r.pos[0] = Vec3(0, 1, 1.5);  // robot 0 at its start: robot 1 goes
  EXPECT_NEAR(b.command_velocity(r.in(2, 1)).norm(), r.cfg.goto_speed, 1e-12);
  // Committed: robot 0 moving off again does not stop robot 1's transit.
  r.pos[0] = Vec3(0, 0.5, 1.5);
  EXPECT_NEAR(b.command_velocity(r.in(2.1, 1)).norm(), r.cfg.goto_speed, 1e-12);
}

TEST(FlightOps, EmergencyStopCommandsZeroAtOnceThenLandsAndLatches) {
  Rig r;
  r.pos[0] = Vec3(0, 0, 1.2);
  FlightOps a(r.cfg, r.robots, 0);
  ASSERT_TRUE(a.command(OperatorCommand::takeoff, 0, r.in(0, 0)));
  ASSERT_TRUE(a.command(OperatorCommand::stop, 1.0, r.in(1.0, 0)));
  EXPECT_EQ(a.state(), FlightState::emergency_stop);
  EXPECT_EQ(a.command_velocity(r.in(1.0, 0)), Vec3::Zero());  // exactly 0, the same instant
  a.update(r.in(1.0 + r.cfg.failsafe.stop_hover_time - 1e-3, 0));
  EXPECT_EQ(a.state(), FlightState::emergency_stop);
  a.update(r.in(1.0 + r.cfg.failsafe.stop_hover_time, 0));
  EXPECT_EQ(a.state(), FlightState::landing);
  r.pos[0].value().z() = 0.0;
  a.update(r.in(5, 0));
  EXPECT_EQ(a.state(), FlightState::idle);
  // Latched: no takeoff until reset.
  EXPECT_FALSE(a.command(OperatorCommand::takeoff, 6, r.in(6, 0)));
  EXPECT_EQ(a.state(), FlightState::idle);
  EXPECT_TRUE(a.stop_latched());
  ASSERT_TRUE(a.command(OperatorCommand::reset, 7, r.in(7, 0)));
  EXPECT_TRUE(a.command(OperatorCommand::takeoff, 8, r.in(8, 0)));
  EXPECT_EQ(a.state(), FlightState::takeoff);
  // Reset in the air is refused.
  EXPECT_FALSE(a.command(OperatorCommand::reset, 9, r.in(9, 0)));
}

TEST(FlightOps, OwnPoseLossHoversThenLandsOpenLoopAndComesBackWhenShort) {
  Rig r;
  r.pos = {Vec3(0, -1, 1), Vec3(1, -1, 1)};
  FlightOps a(r.cfg, r.robots, 0);
  ASSERT_TRUE(a.command(OperatorCommand::takeoff, 0, r.in(0, 0)));
  a.update(r.in(0.1, 0));
  ASSERT_EQ(a.state(), FlightState::hover);
  // A short loss (0.3 s > pose_timeout 0.25 s): hover, then back to hover when it returns.
  r.age[0] = 0.3;
  a.update(r.in(1.0, 0));
  EXPECT_EQ(a.state(), FlightState::failsafe_hover);
  EXPECT_NE(a.reason().find("no own pose for 0.25 s"), std::string::npos);
  r.age[0] = 0.0;
  a.update(r.in(1.1, 0));
  EXPECT_EQ(a.state(), FlightState::hover);
  // A long one: landing after hover_time, open loop (no pose), then idle.
  r.age[0] = 0.3;
  a.update(r.in(2.0, 0));
  ASSERT_EQ(a.state(), FlightState::failsafe_hover);
  r.age[0] = 2.3;
  a.update(r.in(2.0 + r.cfg.failsafe.hover_time, 0));
  ASSERT_EQ(a.state(), FlightState::landing);
  EXPECT_EQ(a.command_velocity(r.in(4.1, 0)), Vec3(0, 0, -r.cfg.land_speed));
  // From z = 1: 1 / land_speed + 0.5 s.
  const double done = 2.0 + r.cfg.failsafe.hover_time + 1.0 / r.cfg.land_speed + 0.5;
  a.update(r.in(done - 0.01, 0));
  EXPECT_EQ(a.state(), FlightState::landing);
  a.update(r.in(done, 0));
  EXPECT_EQ(a.state(), FlightState::idle);
  EXPECT_EQ(a.reason(), "landed (open loop: no own pose)");
}

TEST(FlightOps, NeighbourAndHeartbeatLossHoverThenLand) {
  Rig r;
  r.pos = {Vec3(0, -1, 1), Vec3(1, -1, 1)};
  r.cfg.failsafe.operator_timeout = 0.5;
  FlightOps a(r.cfg, r.robots, 0);
  ASSERT_TRUE(a.command(OperatorCommand::takeoff, 0, r.in(0, 0)));
  a.update(r.in(0.1, 0));
  r.age[1] = 1.01;  // neighbour_timeout 1.0
  a.update(r.in(1, 0));
  EXPECT_EQ(a.state(), FlightState::failsafe_hover);
  EXPECT_NE(a.reason().find("no pose of robot 1"), std::string::npos);
  r.age[1] = 0;
  a.update(r.in(1.1, 0));
  ASSERT_EQ(a.state(), FlightState::hover);
  FlightInput in = r.in(2, 0);
  in.heartbeat_age = 0.6;
  a.update(in);
  EXPECT_EQ(a.state(), FlightState::failsafe_hover);
  EXPECT_NE(a.reason().find("no operator heartbeat"), std::string::npos);
  in.now = 2 + r.cfg.failsafe.hover_time;
  a.update(in);
  EXPECT_EQ(a.state(), FlightState::landing);
  // Without a heartbeat no takeoff either.
  FlightOps b(r.cfg, r.robots, 1);
  EXPECT_FALSE(b.command(OperatorCommand::takeoff, 0, in));
  EXPECT_EQ(b.state(), FlightState::idle);
}

TEST(FlightOps, GeofenceHoldsThenLands) {
  // Box |x|, |y| <= 2, margin 0.3, lookahead 0.5 s: at x = 1.55 a command of
  // 0.2 m/s along +x points to 1.65 < 2 - 0.3: allowed; at x = 1.65, to 1.75: out.
  Rig r;
  r.pos = {Vec3(1.55, 0, 1.0), Vec3(-1, -1, 1)};
  FlightOps a(r.cfg, r.robots, 0);
  ASSERT_TRUE(a.command(OperatorCommand::takeoff, 0, r.in(0, 0)));
  a.update(r.in(0.1, 0));
  EXPECT_EQ(a.vet(r.pos[0], Vec3(0.2, 0, 0), 1.0), Vec3(0.2, 0, 0));
  EXPECT_EQ(a.state(), FlightState::hover);
  r.pos[0] = Vec3(1.65, 0, 1.0);
  EXPECT_EQ(a.vet(r.pos[0], Vec3(0.2, 0, 0), 1.1), Vec3::Zero());
  EXPECT_EQ(a.state(), FlightState::failsafe_hover);
  EXPECT_NE(a.reason().find("geofence"), std::string::npos);
  // No resume even though every link is fine; landing after hover_time.
  a.update(r.in(1.2, 0));
  EXPECT_EQ(a.state(), FlightState::failsafe_hover);
  a.update(r.in(1.1 + r.cfg.failsafe.hover_time, 0));
  EXPECT_EQ(a.state(), FlightState::landing);
  EXPECT_NE(a.reason().find("geofence"), std::string::npos);
  // Landing is not fenced (it goes through the floor).
  EXPECT_EQ(a.vet(Vec3(1.65, 0, 0.1), Vec3(0, 0, -0.3), 4), Vec3(0, 0, -0.3));
}

TEST(FlightOps, HoldAndResume) {
  Rig r;
  r.pos = {Vec3(0, -1, 1), Vec3(1, -1, 1)};
  FlightOps a(r.cfg, r.robots, 0);
  ASSERT_TRUE(a.command(OperatorCommand::takeoff, 0, r.in(0, 0)));
  a.update(r.in(0.1, 0));
  ASSERT_TRUE(a.command(OperatorCommand::hold, 1, r.in(1, 0)));
  EXPECT_EQ(a.state(), FlightState::hold);
  r.pos[0] = Vec3(0.1, -1, 1);  // pushed 0.1 m: pulled back at 1/s
  EXPECT_TRUE(a.command_velocity(r.in(1.1, 0)).isApprox(Vec3(-0.1, 0, 0)));
  ASSERT_TRUE(a.command(OperatorCommand::resume, 2, r.in(2, 0)));
  EXPECT_EQ(a.state(), FlightState::hover);
  EXPECT_FALSE(a.command(OperatorCommand::resume, 3, r.in(3, 0)));  // nothing to resume
  // Start refused on the ground.
  FlightOps b(r.cfg, r.robots, 1);
  EXPECT_FALSE(b.command(OperatorCommand::start, 0, r.in(0, 1)));
}

TEST(FlightOps, LandingWaitsForARobotBelow) {
  Rig r;
  r.pos = {Vec3(0, 0, 1.5), Vec3(0.2, 0, 0.9)};  // robot 1 0.6 m below, 0.2 m aside
  FlightOps a(r.cfg, r.robots, 0);
  ASSERT_TRUE(a.command(OperatorCommand::takeoff, 0, r.in(0, 0)));
  ASSERT_TRUE(a.command(OperatorCommand::land, 1, r.in(1, 0)));
  EXPECT_EQ(a.command_velocity(r.in(1, 0)).z(), 0.0);
  EXPECT_EQ(a.reason(), "landing paused: robot 1 below");
  r.pos[1] = Vec3(1.2, 0, 0.9);  // moved aside
  EXPECT_LT(a.command_velocity(r.in(2, 0)).z(), 0.0);
}

TEST(Geofence, DepthAndPolygon) {
  // An L-shaped room: (0,0) (4,0) (4,2) (2,2) (2,4) (0,4).
  config::Geofence g{{{0, 0}, {4, 0}, {4, 2}, {2, 2}, {2, 4}, {0, 4}}, 0, 2.5, 0.3, 0.5};
  EXPECT_NEAR(g.horizontal_depth(1, 1), 1.0, 1e-12);
  EXPECT_NEAR(g.horizontal_depth(3, 3), -1.0, 1e-12);  // the missing corner: outside, 1 m from (2,2)-(3,2) edges
  EXPECT_NEAR(g.horizontal_depth(3, 1.5), 0.5, 1e-12);
  EXPECT_TRUE(g.allows(Vec3(1, 1, 1)));
  EXPECT_FALSE(g.allows(Vec3(1, 1, 2.3)));          // 0.2 below the ceiling < margin
  EXPECT_FALSE(g.allows(Vec3(1, 1, 0.1)));          // floor
  EXPECT_TRUE(g.allows(Vec3(1, 1, 0.1), false));    // floor not checked (takeoff)
  EXPECT_FALSE(g.allows(Vec3(std::nan(""), 1, 1)));
  config::FlightConfig f;
  f.geofence = config::Geofence{{{0, 0}, {4, 0}, {0, 4}, {4, 4}}, 0, 2, 0.3, 0.5};  // a bow tie
  EXPECT_THROW(f.validate(0), InputError);
}

TEST(FlightPlan, ProblemsAreNamed) {
  Rig r;
  EXPECT_EQ(r.cfg.plan_problem(r.robots), "");
  config::FlightConfig close = r.cfg;
  close.pads = {{0, -1}, {0.5, -1}};  // 0.5 < 0.3 + 0.3 + 0.1
  EXPECT_NE(close.plan_problem(r.robots).find("pads of robot 0 and robot 1 are 0.5 m apart"), std::string::npos);
  // Robot 1's transit from (1,-1,1) to (0.2, 0, 1.2) passes near robot 0 at its start? Place robot 0's start on it.
  std::vector<config::RobotSpec> blocked = {{0, Vec3(0.5, 0, 1.0), {}}, {1, Vec3(0, 1, 1.0), {}}};
  config::FlightConfig b = r.cfg;
  b.pads = {{0, -1.5}, {1, -1}};
  EXPECT_NE(b.plan_problem(blocked).find("robot 1's transit to its start passes"), std::string::npos);
  config::FlightConfig out = r.cfg;
  std::vector<config::RobotSpec> far = {{0, Vec3(0, 1.9, 1.5), {}}, {1, Vec3(1, 1, 1.5), {}}};
  EXPECT_NE(out.plan_problem(far).find("start is outside the fence"), std::string::npos);
}

TEST(SourceClock, ToleratesOffsetAndJitterAndRefusesFarStamps) {
  // Stamps = local + 1000 s + jitter in [-5, 5] ms: never refused; a stamp
  // 1 s ahead and one 1 s behind are; the estimate is 1000 s within the jitter.
  SourceClock c(0.1, 0.5);
  random::Stream rng(3);
  int refused = 0;
  for (int k = 0; k < 500; ++k) {
    const double local = 10 + 0.02 * k;
    refused += c.observe(local + 1000 + 0.005 * (2 * rng.uniform() - 1), local) != SourceClock::Verdict::ok;
  }
  EXPECT_EQ(refused, 0);
  EXPECT_NEAR(c.offset(), 1000.0, 0.005);
  EXPECT_EQ(c.observe(21 + 1001, 21), SourceClock::Verdict::future);
  EXPECT_EQ(c.observe(21 + 999, 21), SourceClock::Verdict::stale);
  EXPECT_EQ(c.observe(21 + 1000, 21), SourceClock::Verdict::ok);
  // A step of the source's clock (+5 s, every sample): refused 10 times, then learnt.
  int step_refused = 0;
  for (int k = 0; k < 40; ++k) step_refused += c.observe(30 + k * 0.02 + 1005, 30 + k * 0.02) != SourceClock::Verdict::ok;
  EXPECT_EQ(step_refused, 10);
  EXPECT_EQ(c.resyncs(), 1u);
  EXPECT_NEAR(c.offset(), 1005.0, 1e-9);
}

TEST(Frames, EnuNedAndFluFrd) {
  // East 1, north 2, up 3 is north 2, east 1, down -3.
  EXPECT_EQ(frames::enu_to_ned(Vec3(1, 2, 3)), Vec3(2, 1, -3));
  EXPECT_EQ(frames::ned_to_enu(frames::enu_to_ned(Vec3(1, 2, 3))), Vec3(1, 2, 3));
  EXPECT_EQ(frames::flu_to_frd(Vec3(1, 2, 3)), Vec3(1, -2, -3));
  // A vehicle yawed psi = 30 deg in ENU (nose 30 deg north of east) has NED
  // yaw 60 deg (from north, clockwise); its nose, a body +x vector, is the
  // same physical direction in both: R_ned_frd e1 = enu_to_ned(R_enu_flu e1).
  for (double psi : {0.0, 0.5236, -2.0, 3.0}) {
    const Eigen::Quaterniond q_enu(Eigen::AngleAxisd(psi, Vec3::UnitZ()) * Eigen::AngleAxisd(0.1, Vec3::UnitY()));
    const Eigen::Quaterniond q_ned = frames::enu_flu_to_ned_frd(q_enu);
    for (const Vec3& b : {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(0.3, -0.2, 0.9)}) {
      EXPECT_TRUE((q_ned * frames::flu_to_frd(b)).isApprox(frames::enu_to_ned(q_enu * b), 1e-12));
    }
    EXPECT_TRUE(frames::ned_frd_to_enu_flu(q_ned).isApprox(q_enu, 1e-12) ||
                frames::ned_frd_to_enu_flu(q_ned).coeffs().isApprox(-q_enu.coeffs(), 1e-12));
    const Eigen::Quaterniond yaw_only(Eigen::AngleAxisd(psi, Vec3::UnitZ()));
    const Eigen::Matrix3d R = frames::enu_flu_to_ned_frd(yaw_only).toRotationMatrix();
    EXPECT_NEAR(std::atan2(R(1, 0), R(0, 0)), frames::enu_yaw_to_ned(psi), 1e-12);
    EXPECT_NEAR(frames::ned_yaw_to_enu(frames::enu_yaw_to_ned(psi)), std::remainder(psi, 2 * std::numbers::pi), 1e-12);
  }
  EXPECT_NEAR(frames::enu_yaw_to_ned(std::numbers::pi / 6), std::numbers::pi / 3, 1e-15);
}

TEST(FlightSection, ReadWrittenBackAndBadInputNamed) {
  const std::string base = R"(curve: {preset: paper, e: -2.2, scale: 1.3}
team:
  augmented_radius: 0.6
  epsilon: 0.1
  robots:
    - {id: 0, position: [1.0, 0.0, 1.3]}
    - {id: 1, position: [-1.0, 0.0, 1.3]}
simulation: {dt: 0.02, duration: 1}
)";
  const io::Scenario plain = io::parse_scenario(base, "p.yaml");
  EXPECT_FALSE(plain.flight.enabled);
  EXPECT_EQ(io::to_yaml(plain).find("flight"), std::string::npos);  // default scenarios keep their bytes
  const std::string fl = base + R"(flight:
  takeoff_height: 0.8
  pads: [[1.0, -1.5], [-1.0, -1.5]]
  geofence: {box: {min: [-2.5, -2.5, 0.2], max: [2.5, 2.5, 2.3]}, margin: 0.3}
  failsafe: {hover_time: 1.5, operator_timeout: 0.5}
)";
  const io::Scenario sc = io::parse_scenario(fl, "f.yaml");
  ASSERT_TRUE(sc.flight.enabled);
  EXPECT_EQ(sc.flight.takeoff_height, 0.8);
  EXPECT_EQ(sc.flight.failsafe.hover_time, 1.5);
  ASSERT_TRUE(sc.flight.geofence);
  EXPECT_EQ(sc.flight.geofence->polygon.size(), 4u);
  const io::Scenario back = io::parse_scenario(io::to_yaml(sc), "back.yaml");
  EXPECT_EQ(io::to_yaml(back), io::to_yaml(sc));
  EXPECT_EQ(back.flight.pads, sc.flight.pads);
  auto message = [&](const std::string& extra) {
    try {
      io::parse_scenario(base + extra, "bad.yaml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("flight: {takeoff_height: -1}\n").find("flight.takeoff_height: expected a finite number > 0"), std::string::npos);
  EXPECT_NE(message("flight: {pads: [[0, 0]]}\n").find("flight.pads: expected one pad per robot (2)"), std::string::npos);
  EXPECT_NE(message("flight: {speed: 1}\n").find("speed"), std::string::npos);
  EXPECT_NE(message("flight: {goto: parallel}\n").find("flight.goto: unknown mode 'parallel'"), std::string::npos);
  EXPECT_NE(message("flight: {geofence: {box: {min: [0, 0, 0], max: [1, 1, 1]}}}\n").find("start is outside the fence"),
            std::string::npos);
  EXPECT_NE(message("flight: {failsafe: {hover_time: .nan}}\n").find("flight.failsafe.hover_time"), std::string::npos);
}

}  // namespace
}  // namespace perimeter::runtime
