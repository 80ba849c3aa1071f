// SPDX-License-Identifier: MIT
#pragma once
// What the vehicle-stack profiles (profiles.hpp) share, internal to them:
// the upstream constants, the QoS of each kind of endpoint, one profile's
// readers and writers on the Transport's participant (Dds), stamps and
// frames. The agent-side links are in profile_agents.cpp, the world's
// stand-in vehicles in profile_worlds.cpp.

#include <dds/dds.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <utility>
#include <limits>
#include <map>

#include "crazyflie_interfaces.h"
#include "geometry_msgs.h"
#include "motion_capture_tracking_interfaces.h"
#include "perimeter/core/error.hpp"
#include "perimeter/runtime/dds_take.hpp"
#include "perimeter/runtime/frames.hpp"
#include "px4_msgs.h"
#include "perimeter/runtime/px4_versioned.h"
#include "perimeter/runtime/profiles.hpp"

namespace perimeter::runtime::profile_detail {

// PX4 constants (px4_msgs release/1.15, msg/VehicleOdometry.msg, msg/VehicleCommand.msg).
constexpr std::uint8_t kPoseFrameNed = 1;
constexpr std::uint8_t kVelocityFrameNed = 1;
constexpr std::uint32_t kCmdNavLand = 21;          // VEHICLE_CMD_NAV_LAND
constexpr std::uint32_t kCmdDoSetMode = 176;       // VEHICLE_CMD_DO_SET_MODE: param1 1 (custom), param2 6 (offboard)
constexpr std::uint32_t kCmdArmDisarm = 400;       // VEHICLE_CMD_COMPONENT_ARM_DISARM: param1 1 arm, 0 disarm
constexpr float kPx4CustomMainModeOffboard = 6.0f; // PX4_CUSTOM_MAIN_MODE_OFFBOARD
// msg/VehicleCommandAck.msg and msg/VehicleStatus.msg (release/1.15).
constexpr std::uint8_t kCmdResultAccepted = 0;            // VEHICLE_CMD_RESULT_ACCEPTED
constexpr std::uint8_t kCmdResultTemporarilyRejected = 1; // VEHICLE_CMD_RESULT_TEMPORARILY_REJECTED
constexpr std::uint8_t kArmingStateDisarmed = 1, kArmingStateArmed = 2;
constexpr std::uint8_t kNavStatePosctl = 2, kNavStateOffboard = 14, kNavStateAutoLand = 18;
// The agent sends set-mode offboard / arm again while VehicleStatus does not
// show them, every kCommandRetry [s] (world time), at most kMaxRetries times.
constexpr double kCommandRetry = 1.0;
constexpr int kMaxRetries = 5;
// PX4's offboard rules as the stand-in applies them: the vehicle enters
// offboard only while OffboardControlMode arrives (within kOffboardFresh)
// and leaves it, into Land, after COM_OF_LOSS_T (default 1 s) without one.
constexpr double kOffboardFresh = 0.5;   // [s]
constexpr double kOffboardLoss = 1.0;    // [s] COM_OF_LOSS_T
// The agent's offboard heartbeat: OffboardControlMode with every setpoint
// (50 Hz at dt = 20 ms) and at least every kHeartbeat [s] wall between them.
constexpr double kHeartbeat = 0.05;      // [s] -> >= 20 Hz, PX4 needs > 2 Hz
// Crazyflie firmware: no low-level setpoint for 0.5 s: level out
// (COMMANDER_WDT_TIMEOUT_STABILIZE); for 2 s: motors off (..._SHUTDOWN).
constexpr double kCfLevel = 0.5, kCfShutdown = 2.0;
constexpr double kTouchdown = 0.01;      // [m] above the ground: landed

inline void check(dds_return_t rc, const char* what) {
  if (rc < 0) throw InputError(std::string("DDS: ") + what + " failed: " + dds_strretcode(rc));
}

enum class Q { sensor_be, sensor_be1, sensor_be_tl, reliable1, reliable10 };

inline dds_qos_t* qos(Q k) {
  dds_qos_t* q = dds_create_qos();
  switch (k) {
    case Q::sensor_be:  // a reader of poses: best effort matches any writer; keep 8, so
      // that a bad sample right after a good one does not overwrite it unseen
      dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 8);
      break;
    case Q::sensor_be1:  // a sensor-data writer: best effort, keep last 1
      dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      break;
    case Q::sensor_be_tl:  // PX4's /fmu/out writers (uXRCE-DDS): best effort, transient local
      dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      break;
    case Q::reliable1:
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      break;
    case Q::reliable10:  // ROS 2's default and services' QoS: reliable, volatile, keep last 10
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 10);
      break;
  }
  return q;
}

/// Readers and writers of one profile on the Transport's participant.
struct Dds {
  Transport& net;
  std::map<std::string, dds_entity_t> topics;
  explicit Dds(Transport& n) : net(n) {}
  dds_entity_t topic(const dds_topic_descriptor_t* d, const std::string& name) {
    auto& t = topics[name];
    if (t <= 0) {
      t = dds_create_topic(net.participant(), d, name.c_str(), nullptr, nullptr);
      check(t, ("create_topic " + name).c_str());
    }
    return t;
  }
  dds_entity_t writer(const dds_topic_descriptor_t* d, const std::string& name, Q k) {
    dds_qos_t* q = qos(k);
    const dds_entity_t w = dds_create_writer(net.participant(), topic(d, name), q, nullptr);
    dds_delete_qos(q);
    check(w, ("create_writer " + name).c_str());
    return w;
  }
  dds_entity_t reader(const dds_topic_descriptor_t* d, const std::string& name, Q k) {
    dds_qos_t* q = qos(k);
    const dds_entity_t r = dds_create_reader(net.participant(), topic(d, name), q, nullptr);
    dds_delete_qos(q);
    check(r, ("create_reader " + name).c_str());
    net.attach(r);
    return r;
  }
};

inline char kWorld[] = "world";
inline char kNotWorld[] = "map";  // a frame the agent does not expect (bad input)

inline std::uint64_t to_us(double s) noexcept { return s > 0 ? static_cast<std::uint64_t>(std::llround(s * 1e6)) : 0; }
inline double from_us(std::uint64_t us) noexcept { return static_cast<double>(us) * 1e-6; }

inline bool unit_quaternion(double w, double x, double y, double z) noexcept {
  const double n = w * w + x * x + y * y + z * z;
  return !std::isfinite(n) || std::abs(n - 1.0) < 0.1;  // non-finite: AgentCore's NaN gate counts it
}

inline std::string topic_of(const std::string& name, const std::string& tail) { return "rt/" + name + "/" + tail; }

/// VehicleStatus's descriptor for the px4_msgs version (px4_versioned.h).
inline const dds_topic_descriptor_t* px4_status_desc(Px4Msgs m) noexcept {
  switch (m) {
    case Px4Msgs::v1_16: return &px4_v1_16_VehicleStatus__desc;
    case Px4Msgs::v1_18: return &px4_v1_18_VehicleStatus__desc;
    case Px4Msgs::v1_15: break;
  }
  return &px4_msgs_msg_dds__VehicleStatus__desc;
}

/// Calls f with a sample type of VehicleStatus for the version: f(T{}) for
/// T the version's struct (every version has the fields the profile uses).
template <class F>
void with_px4_status_type(Px4Msgs m, F&& f) {
  switch (m) {
    case Px4Msgs::v1_16: f(px4_v1_16_VehicleStatus_{}); return;
    case Px4Msgs::v1_18: f(px4_v1_18_VehicleStatus_{}); return;
    case Px4Msgs::v1_15: f(px4_msgs_msg_dds__VehicleStatus_{}); return;
  }
}

}  // namespace perimeter::runtime::profile_detail
