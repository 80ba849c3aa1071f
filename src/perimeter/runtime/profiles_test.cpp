// SPDX-License-Identifier: MIT
// The vehicle-stack profiles (runtime/profiles.hpp) through DDS in one
// process: the world's stand-in publishes, the agent's link decodes, and
// back. Topic names carry a "unittest" prefix (--vehicle-name, --mocap-topic)
// so that no fleet test on the same machine can hear them.
#include "perimeter/runtime/profiles.hpp"
#include "perimeter/runtime/px4_versioned.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <numbers>
#include <thread>

#include "perimeter/core/error.hpp"
#include "perimeter/runtime/agent.hpp"
#include "perimeter/runtime/frames.hpp"

namespace perimeter::runtime {
namespace {

const char* kYaml = R"(curve: {preset: paper}
team:
  augmented_radius: 0.6
  epsilon: 0.1
  robots:
    - {id: 0, position: [1.0, 0, 1.3]}
    - {id: 5, position: [-1.0, 0, 1.3]}
simulation: {dt: 0.02, duration: 1}
flight: {ground: 0.0, takeoff_height: 1.0, takeoff_speed: 0.5, land_speed: 0.4, pads: [[1.0, -1.0], [-1.0, -1.0]]}
)";

// Loopback only, and outside every fleet test's domains (tests/runtime/runtime_test.sh:
// 50..67 spacing, 71..214, 215..232 profiles): the profile fleet tests publish the
// same upstream topic names. The cases run one at a time (RESOURCE_LOCK).
constexpr int kDomain = 69;

io::Scenario scenario() { return io::parse_scenario(kYaml, "p.yaml"); }

ProfileConfig config(Profile p) {
  ProfileConfig c;
  c.profile = p;
  c.name_pattern = p == Profile::px4 ? "unittest_px4_{id}" : "unittest_cf{id}";
  c.mocap_topic = "unittest/mocap/poses";
  return c;
}

/// Polls `f` (which appends to `out`) until `n` items arrived or 3 s pass.
template <class T, class F>
void collect(std::vector<T>& out, std::size_t n, F&& f) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (out.size() < n && std::chrono::steady_clock::now() < until) {
    f();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

TEST(Profiles, NamesAndOptions) {
  ProfileConfig c;
  c.profile = Profile::crazyswarm2;
  EXPECT_EQ(vehicle_name(c, 3), "cf3");
  c.profile = Profile::px4;
  EXPECT_EQ(vehicle_name(c, 3), "px4_3");
  c.name_pattern = "lab/cf2{id}";
  EXPECT_EQ(vehicle_name(c, 4), "lab/cf24");
  for (const char* bad : {"9cf{id}", "/cf{id}", "cf-{id}", "cf{id}/"}) {
    c.name_pattern = bad;
    EXPECT_THROW(vehicle_name(c, 1), InputError) << bad;
  }
  EXPECT_EQ(parse_profile("mocap", "--profile"), Profile::mocap);
  EXPECT_THROW(parse_profile("dji", "--profile"), InputError);
  EXPECT_EQ(px4_system_id(0), 1);
  EXPECT_EQ(parse_px4_msgs("1.17", "--px4-msgs"), Px4Msgs::v1_16);
  EXPECT_EQ(parse_px4_msgs("main", "--px4-msgs"), Px4Msgs::v1_18);
  EXPECT_THROW(parse_px4_msgs("1.14", "--px4-msgs"), InputError);
  EXPECT_STREQ(px4_status_topic(Px4Msgs::v1_16), "fmu/out/vehicle_status_v1");
  EXPECT_STREQ(px4_status_topic(Px4Msgs::v1_18), "fmu/out/vehicle_status_v4");
  EXPECT_STREQ(px4_ack_topic(Px4Msgs::v1_16), "fmu/out/vehicle_command_ack");
  EXPECT_STREQ(px4_ack_topic(Px4Msgs::v1_18), "fmu/out/vehicle_command_ack_v1");
}

// The PX4 stand-in and robot 5's agent link (world time `speed` x wall),
// each on its own participant over loopback, after discovery.
// `world_msgs`, `agent_msgs`: the px4_msgs version each side speaks.
struct Px4Rig {
  explicit Px4Rig(double speed, Px4Msgs world_msgs = Px4Msgs::v1_15, Px4Msgs agent_msgs = Px4Msgs::v1_15)
      : world(make_world_link(with(world_msgs), wnet, sc)), agent(make_agent_link(with(agent_msgs), anet, sc, 5, speed)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // discovery
  }
  ProfileConfig with(Px4Msgs m) const {
    ProfileConfig k = c;
    k.px4_msgs = m;
    return k;
  }
  io::Scenario sc = scenario();
  ProfileConfig c = config(Profile::px4);
  Transport wnet{kDomain, loopback_config()}, anet{kDomain, loopback_config()};
  std::unique_ptr<WorldLink> world;
  std::unique_ptr<AgentLink> agent;
};

// PX4: odometry in NED/FRD with microsecond stamps -> ENU poses in seconds;
// a pose not in NED is malformed; the agent's setpoints arrive as ENU
// velocities; the stand-in enters offboard only with the heartbeat
// stream, arms, lands on NAV_LAND and disarms on the floor.
TEST(Profiles, Px4RoundTripAndStandIn) {
  Px4Rig rig(1.0);
  auto& world = rig.world;
  auto& agent = rig.agent;
  const Vec3 q(0.5, -0.25, 1.2);
  const Eigen::Quaterniond yaw90(Eigen::AngleAxisd(std::numbers::pi / 2, Vec3::UnitZ()));
  std::vector<PoseMsg> poses;
  collect(poses, 2, [&] {
    world->publish(1, 12.345678, q, yaw90);
    world->publish_bad(1, 12.345678, q, "malformed");
    agent->take(poses);
  });
  ASSERT_GE(poses.size(), 1U);
  EXPECT_EQ(poses[0].id, 5);
  EXPECT_NEAR(poses[0].stamp, 12.345678, 1e-6);  // microseconds
  EXPECT_NEAR((poses[0].position - q).norm(), 0.0, 1e-6);  // float on the wire
  const Eigen::Quaterniond back(poses[0].qw, poses[0].qx, poses[0].qy, poses[0].qz);
  EXPECT_NEAR(back.angularDistance(yaw90), 0.0, 1e-6);
  EXPECT_GE(agent->counters().malformed, 1U);

  // The agent idles (heartbeat + zero setpoint), then takes off: offboard, arm.
  std::vector<CmdMsg> cmds;
  std::vector<Vec3> at{Vec3(1, -1, 0), Vec3(-1, -1, 0)};
  collect(cmds, 3, [&] {
    agent->command(CmdMsg{5, 1.0, Vec3(0.1, 0.2, 0.3)}, FlightState::idle);
    agent->tick(FlightState::idle, at[1], wall_seconds());
    world->take(cmds, 1.0, at);
  });
  ASSERT_GE(cmds.size(), 1U);
  EXPECT_EQ(cmds[0].id, 5);
  EXPECT_NEAR((cmds[0].v - Vec3(0.1, 0.2, 0.3)).norm(), 0.0, 1e-6);  // ENU -> NED -> ENU
  EXPECT_EQ(world->velocity(1, 1.0, at[1], cmds[0].v, 1.0), Vec3::Zero());  // disarmed
  agent->tick(FlightState::takeoff, at[1], wall_seconds());
  for (int k = 0; k < 100 && world->motors_off(1); ++k) {
    agent->command(CmdMsg{5, 1.0, Vec3(0, 0, 0.5)}, FlightState::takeoff);
    world->take(cmds, 1.0, at);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_FALSE(world->motors_off(1));
  EXPECT_NEAR((world->velocity(1, 1.0, at[1], Vec3(0, 0, 0.5), 1.0) - Vec3(0, 0, 0.5)).norm(), 0.0, 1e-12);
  // Offboard stream lost for COM_OF_LOSS_T = 1 s: Land, straight down.
  EXPECT_NEAR(world->velocity(1, 2.5, Vec3(-1, -1, 1), Vec3(0.2, 0, 0), 1.0).z(), -0.4, 1e-12);
  EXPECT_EQ(world->velocity(1, 2.6, Vec3(-1, -1, 0.0), Vec3::Zero(), 1.0), Vec3::Zero());
  EXPECT_TRUE(world->motors_off(1));  // disarmed on touchdown
  bool armed = false, offboard = false, lost = false;
  for (const auto& [i, what] : world->events()) {
    armed = armed || (i == 1 && what == "armed");
    offboard = offboard || (i == 1 && what == "mode offboard");
    lost = lost || (i == 1 && what.find("offboard lost") == 0);
  }
  EXPECT_TRUE(armed && offboard && lost);
  EXPECT_EQ(agent->counters().vehicle_commands, 2U);
}

// PX4's answers (VehicleCommandAck, VehicleStatus): an agent that asks for
// offboard before its setpoint stream runs is refused (temporarily
// rejected, as PX4 does) and armed; it reads both answers, sends set-mode
// offboard again after kCommandRetry of world time (x10 here: 0.1 s wall)
// once the stream runs, and its vehicle_state follows the status to
// "armed, offboard", with the refusal named.
// Every px4_msgs version (1.15; 1.16/1.17: vehicle_status_v1 with its
// fields; 1.18/main: vehicle_status_v4 and vehicle_command_ack_v1).
class Px4Version : public ::testing::TestWithParam<Px4Msgs> {};

TEST_P(Px4Version, RefusedOffboardIsSentAgainUntilTheStatusShowsIt) {
  Px4Rig rig(10.0, GetParam(), GetParam());
  auto& world = rig.world;
  auto& agent = rig.agent;
  std::vector<CmdMsg> cmds;
  std::vector<Vec3> at{Vec3(1, -1, 0), Vec3(-1, -1, 0)};
  agent->tick(FlightState::takeoff, at[1], wall_seconds());  // no heartbeat yet: offboard refused, armed
  bool refused_seen = false;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(4);
  while (std::chrono::steady_clock::now() < until && agent->counters().vehicle_state.rfind("armed, offboard", 0) != 0) {
    world->take(cmds, 1.0, at);
    agent->command(CmdMsg{5, 1.0, Vec3(0, 0, 0.5)}, FlightState::takeoff);
    agent->tick(FlightState::takeoff, at[1], wall_seconds());
    refused_seen = refused_seen || agent->counters().vehicle_state.find("command 176 temporarily rejected") != std::string::npos;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const LinkCounters& lc = agent->counters();
  EXPECT_EQ(lc.vehicle_state.rfind("armed, offboard", 0), 0U) << lc.vehicle_state;
  EXPECT_TRUE(refused_seen) << lc.vehicle_state;
  EXPECT_GE(lc.acks_refused, 1U);
  EXPECT_GE(lc.acks_accepted, 2U);  // arm, then the set-mode sent again
  EXPECT_GE(lc.retries, 1U);
  EXPECT_LE(lc.retries, 5U);
  EXPECT_FALSE(world->motors_off(1));
}

template <class T>
constexpr bool kHasOffboardFlag = requires(T m) { m.accepts_offboard_setpoints; m.nav_state_display; };
template <class T>
constexpr bool kHasAvoidance = requires(T m) { m.avoidance_system_required; };
template <class T>
constexpr bool kHasFailureDetector = requires(T m) { m.failure_detector_status; };

// The versions' VehicleStatus layouts as idlc compiled them from the IDL
// (written from px4_msgs release/1.15, 1.16 and 1.18): 41, 39 and 41 fields
// (one op each, plus the return), 1.18's with the fields it added.
TEST(Profiles, Px4VehicleStatusLayoutsFollowTheirVersion) {
  EXPECT_EQ(px4_msgs_msg_dds__VehicleStatus__desc.m_nops, 42U);
  EXPECT_EQ(px4_v1_16_VehicleStatus__desc.m_nops, 40U);
  EXPECT_EQ(px4_v1_18_VehicleStatus__desc.m_nops, 42U);
  for (const dds_topic_descriptor_t* d : {&px4_msgs_msg_dds__VehicleStatus__desc, &px4_v1_16_VehicleStatus__desc,
                                          &px4_v1_18_VehicleStatus__desc}) {
    EXPECT_STREQ(d->m_typename, "px4_msgs::msg::dds_::VehicleStatus_");  // what PX4 publishes, in every version
  }
  static_assert(kHasOffboardFlag<px4_v1_18_VehicleStatus_> && !kHasOffboardFlag<px4_v1_16_VehicleStatus_>);  // added in 1.18
  static_assert(kHasAvoidance<px4_msgs_msg_dds__VehicleStatus_> && !kHasAvoidance<px4_v1_16_VehicleStatus_>);  // removed in 1.16
  static_assert(kHasFailureDetector<px4_v1_16_VehicleStatus_> && !kHasFailureDetector<px4_v1_18_VehicleStatus_>);  // removed in 1.18
}

INSTANTIATE_TEST_SUITE_P(Profiles, Px4Version, ::testing::Values(Px4Msgs::v1_15, Px4Msgs::v1_16, Px4Msgs::v1_18),
                         [](const auto& info) { return std::string("px4_msgs_") + (info.param == Px4Msgs::v1_15 ? "1_15" : info.param == Px4Msgs::v1_16 ? "1_16" : "1_18"); });

// An agent told the wrong version hears none of the vehicle's answers (the
// versioned topics are other topics): it arms and asks for offboard as
// before, its vehicle_state never shows a status, and it gives up re-sending
// only because it never saw one (retries need a status).
TEST(Profiles, Px4AgentOfAnotherVersionHearsNoStatus) {
  Px4Rig rig(10.0, Px4Msgs::v1_18, Px4Msgs::v1_15);
  auto& world = rig.world;
  auto& agent = rig.agent;
  std::vector<CmdMsg> cmds;
  std::vector<Vec3> at{Vec3(1, -1, 0), Vec3(-1, -1, 0)};
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(800);
  while (std::chrono::steady_clock::now() < until) {
    world->take(cmds, 1.0, at);
    agent->command(CmdMsg{5, 1.0, Vec3(0, 0, 0.5)}, FlightState::takeoff);
    agent->tick(FlightState::takeoff, at[1], wall_seconds());
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_FALSE(world->motors_off(1));  // the commands themselves are version 0: they arrive
  EXPECT_EQ(agent->counters().acks_accepted + agent->counters().acks_refused, 0U);
  EXPECT_EQ(agent->counters().vehicle_state.find("armed"), std::string::npos) << agent->counters().vehicle_state;
}

// Crazyswarm2, from /poses (NamedPoseArray, by name) or /<name>/pose
// (PoseStamped): frame world (another frame: malformed), no
// setpoint on the ground or in takeoff, the takeoff service flown by the
// stand-in's high-level commander, setpoints on cmd_velocity_world.
class CrazyswarmSource : public ::testing::TestWithParam<const char*> {};

TEST_P(CrazyswarmSource, RoundTripAndStandIn) {
  const io::Scenario sc = scenario();
  ProfileConfig c = config(Profile::crazyswarm2);
  c.cf_pose_source = GetParam();
  Transport wnet(kDomain, loopback_config()), anet(kDomain, loopback_config());
  auto world = make_world_link(c, wnet, sc);
  auto agent = make_agent_link(c, anet, sc, 0, 1.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  std::vector<PoseMsg> poses;
  collect(poses, 2, [&] {
    world->publish(0, 3.5, Vec3(1, -1, 0), Eigen::Quaterniond(1, 0, 0, 0));
    world->publish_bad(0, 3.5, Vec3(1, -1, 0), "malformed");
    world->publish(1, 3.5, Vec3(-1, -1, 0), Eigen::Quaterniond(1, 0, 0, 0));
    agent->take(poses);
  });
  ASSERT_GE(poses.size(), 2U);
  EXPECT_GE(agent->counters().malformed, 1U);
  EXPECT_EQ(poses[0].id, 0);
  EXPECT_EQ(poses[0].position, Vec3(1, -1, 0));
  EXPECT_NEAR(poses[0].stamp, 3.5, 1e-9);
  if (std::string(GetParam()) == "poses") {
    // A body of no robot's name on /poses: handed on as id -1 (the gate counts it).
    std::vector<PoseMsg> more;
    collect(more, 1, [&] {
      world->publish_bad(0, 3.5, Vec3(1, -1, 0), "unknown");
      agent->take(more);
      std::erase_if(more, [](const PoseMsg& p) { return p.id != -1; });
    });
    EXPECT_EQ(more.size() >= 1 ? more[0].id : 0, -1);
  }
  std::vector<Vec3> at{Vec3(1, -1, 0), Vec3(-1, -1, 0)};
  std::vector<CmdMsg> cmds;
  agent->command(CmdMsg{0, 3.5, Vec3(0, 0, 0.5)}, FlightState::idle);
  agent->tick(FlightState::takeoff, at[0], wall_seconds());
  agent->command(CmdMsg{0, 3.5, Vec3(0, 0, 0.5)}, FlightState::takeoff);
  for (int k = 0; k < 100 && world->motors_off(0); ++k) {
    world->take(cmds, 4.0, at);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(cmds.empty());  // no setpoint in idle or takeoff
  ASSERT_FALSE(world->motors_off(0));
  // Takeoff to 1.0 m in 1.0 / 0.5 = 2 s: 0.5 m/s up until t = 6 s.
  EXPECT_NEAR(world->velocity(0, 5.0, at[0], Vec3::Zero(), 0.0).z(), 0.5, 1e-6);
  EXPECT_EQ(world->velocity(0, 6.1, Vec3(1, -1, 1), Vec3::Zero(), 0.0), Vec3::Zero());
  collect(cmds, 1, [&] {
    agent->command(CmdMsg{0, 6.2, Vec3(0.1, 0, 0)}, FlightState::hover);
    world->take(cmds, 6.2, at);
  });
  ASSERT_GE(cmds.size(), 1U);
  EXPECT_NEAR((cmds[0].v - Vec3(0.1, 0, 0)).norm(), 0.0, 1e-6);
  EXPECT_NEAR(cmds[0].stamp, 6.2, 1e-9);
  EXPECT_EQ(world->velocity(0, 6.3, Vec3(1, -1, 1), cmds[0].v, 6.2), cmds[0].v);   // low level
  EXPECT_EQ(world->velocity(0, 7.0, Vec3(1, -1, 1), cmds[0].v, 6.2), Vec3::Zero()); // > 0.5 s: level
  EXPECT_FALSE(world->motors_off(0));
  world->velocity(0, 8.3, Vec3(1, -1, 1), cmds[0].v, 6.2);                          // > 2 s: motors off
  EXPECT_TRUE(world->motors_off(0));
  // The takeoff service's reply (rr/cf0/takeoffReply, the request header
  // echoed) was read: one answered request, none late.
  for (int k = 0; k < 100 && agent->counters().acks_accepted == 0; ++k) {
    agent->tick(FlightState::hover, at[0], wall_seconds());
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(agent->counters().acks_accepted, 1U);
  EXPECT_EQ(agent->counters().unanswered, 0U);
  EXPECT_EQ(agent->counters().vehicle_state, "");
}

INSTANTIATE_TEST_SUITE_P(Profiles, CrazyswarmSource, ::testing::Values("poses", "pose"));

// No Crazyswarm2 server: the takeoff and (later) land requests go
// unanswered; each is counted once after 1 s of world time (x10 here) and
// named in vehicle_state.
TEST(Profiles, CrazyswarmRequestsWithoutAServerAreReportedUnanswered) {
  const io::Scenario sc = scenario();
  ProfileConfig c = config(Profile::crazyswarm2);
  Transport anet(kDomain, loopback_config());
  auto agent = make_agent_link(c, anet, sc, 0, 10.0);
  const double t0 = wall_seconds();
  agent->tick(FlightState::takeoff, Vec3(1, -1, 0), t0);
  agent->tick(FlightState::takeoff, Vec3(1, -1, 0), t0 + 0.09);  // 0.9 s of world time: not yet
  EXPECT_EQ(agent->counters().unanswered, 0U);
  agent->tick(FlightState::takeoff, Vec3(1, -1, 0), t0 + 0.11);
  EXPECT_EQ(agent->counters().unanswered, 1U);
  EXPECT_NE(agent->counters().vehicle_state.find("no reply to takeoff within 1 s"), std::string::npos)
      << agent->counters().vehicle_state;
  agent->tick(FlightState::landing, Vec3(1, -1, 1), t0 + 0.2);
  agent->tick(FlightState::landing, Vec3(1, -1, 1), t0 + 0.35);
  EXPECT_EQ(agent->counters().unanswered, 3U);  // + notify_setpoints_stop and land
  EXPECT_NE(agent->counters().vehicle_state.find("takeoff, notify_setpoints_stop, land"), std::string::npos)
      << agent->counters().vehicle_state;
  EXPECT_EQ(agent->counters().acks_accepted, 0U);
}

// Mocap: poses[k] is robot k; NaN slots, extra entries (unknown robot) and
// a short array (malformed).
TEST(Profiles, MocapArray) {
  const io::Scenario sc = scenario();
  const ProfileConfig c = config(Profile::mocap);
  Transport wnet(kDomain, loopback_config()), anet(kDomain, loopback_config());
  auto world = make_world_link(c, wnet, sc);
  auto agent = make_agent_link(c, anet, sc, 0, 1.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  std::vector<PoseMsg> poses;
  collect(poses, 4, [&] {
    world->publish(0, 2.0, Vec3(1, 2, 3), Eigen::Quaterniond(1, 0, 0, 0));
    world->lost(1, 2.0);
    world->publish_bad(0, 2.0, Vec3(1, 2, 3), "unknown");
    world->publish_bad(0, 2.0, Vec3(1, 2, 3), "malformed");
    agent->take(poses);
  });
  ASSERT_GE(poses.size(), 4U);
  EXPECT_EQ(poses[0].id, 0);
  EXPECT_EQ(poses[0].position, Vec3(1, 2, 3));
  EXPECT_EQ(poses[1].id, 5);
  EXPECT_FALSE(poses[1].position.allFinite());  // the gate counts it
  EXPECT_EQ(poses[4].id, -1);                   // the extra entry: no robot of the scenario
  EXPECT_GE(agent->counters().malformed, 1U);
}

}  // namespace
}  // namespace perimeter::runtime
