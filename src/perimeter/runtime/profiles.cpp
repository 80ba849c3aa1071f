// SPDX-License-Identifier: MIT
#include "perimeter/runtime/profiles.hpp"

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
#include "perimeter/runtime/frames.hpp"
#include "px4_msgs.h"

namespace perimeter::runtime {

namespace {

// PX4 constants (px4_msgs release/1.15, msg/VehicleOdometry.msg, msg/VehicleCommand.msg).
constexpr std::uint8_t kPoseFrameNed = 1;
constexpr std::uint8_t kVelocityFrameNed = 1;
constexpr std::uint32_t kCmdNavLand = 21;          // VEHICLE_CMD_NAV_LAND
constexpr std::uint32_t kCmdDoSetMode = 176;       // VEHICLE_CMD_DO_SET_MODE: param1 1 (custom), param2 6 (offboard)
constexpr std::uint32_t kCmdArmDisarm = 400;       // VEHICLE_CMD_COMPONENT_ARM_DISARM: param1 1 arm, 0 disarm
constexpr float kPx4CustomMainModeOffboard = 6.0f; // PX4_CUSTOM_MAIN_MODE_OFFBOARD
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

void check(dds_return_t rc, const char* what) {
  if (rc < 0) throw InputError(std::string("DDS: ") + what + " failed: " + dds_strretcode(rc));
}

enum class Q { sensor_be, sensor_be1, sensor_be_tl, reliable1, reliable10 };

dds_qos_t* qos(Q k) {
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
  template <class Sample, class F>
  static void take(dds_entity_t reader, F&& f) {
    constexpr std::size_t kMax = 16;
    for (;;) {
      void* buf[kMax] = {nullptr};
      dds_sample_info_t info[kMax];
      const dds_return_t n = dds_take(reader, buf, info, kMax, kMax);
      if (n <= 0) break;
      for (dds_return_t i = 0; i < n; ++i) {
        if (info[i].valid_data) f(*static_cast<const Sample*>(buf[i]));
      }
      dds_return_loan(reader, buf, n);
      if (n < static_cast<dds_return_t>(kMax)) break;
    }
  }
};

char kWorld[] = "world";
char kNotWorld[] = "map";  // a frame the agent does not expect (bad input)

std::uint64_t to_us(double s) noexcept { return s > 0 ? static_cast<std::uint64_t>(std::llround(s * 1e6)) : 0; }
double from_us(std::uint64_t us) noexcept { return static_cast<double>(us) * 1e-6; }

bool unit_quaternion(double w, double x, double y, double z) noexcept {
  const double n = w * w + x * x + y * y + z * z;
  return !std::isfinite(n) || std::abs(n - 1.0) < 0.1;  // non-finite: AgentCore's NaN gate counts it
}

std::string topic_of(const std::string& name, const std::string& tail) { return "rt/" + name + "/" + tail; }

// ---------------------------------------------------------------- agent side

class CrazyswarmAgent final : public AgentLink {
 public:
  CrazyswarmAgent(const ProfileConfig& c, Transport& net, const io::Scenario& sc, int id, double speed)
      : dds_(net), flight_(sc.flight), id_(id), speed_(speed) {
    if (c.cf_pose_source != "poses" && c.cf_pose_source != "pose") {
      throw InputError("--cf-pose-source '" + c.cf_pose_source + "': expected poses (/poses, NamedPoseArray) or pose (/<name>/pose)");
    }
    if (c.cf_pose_source == "poses") {
      for (const auto& r : sc.robots) names_[vehicle_name(c, r.id)] = r.id;
      array_ = dds_.reader(&motion_capture_tracking_interfaces_msg_dds__NamedPoseArray__desc, "rt/poses", Q::sensor_be);
    } else {
      for (const auto& r : sc.robots) {
        poses_.push_back({r.id, dds_.reader(&geometry_msgs_msg_dds__PoseStamped__desc,
                                            topic_of(vehicle_name(c, r.id), "pose"), Q::sensor_be)});
      }
    }
    const std::string name = vehicle_name(c, id);
    vel_ = dds_.writer(&crazyflie_interfaces_msg_dds__VelocityWorld__desc, topic_of(name, "cmd_velocity_world"), Q::reliable1);
    takeoff_ = dds_.writer(&crazyflie_interfaces_srv_dds__Takeoff_Request__desc, "rq/" + name + "/takeoffRequest", Q::reliable10);
    land_ = dds_.writer(&crazyflie_interfaces_srv_dds__Land_Request__desc, "rq/" + name + "/landRequest", Q::reliable10);
    notify_ = dds_.writer(&crazyflie_interfaces_srv_dds__NotifySetpointsStop_Request__desc,
                          "rq/" + name + "/notify_setpoints_stopRequest", Q::reliable10);
    guid_ = 0x7065726dULL << 32 | static_cast<std::uint64_t>(id);  // "perm" + id: this client's request id
  }
  void take(std::vector<PoseMsg>& out) override {
    if (array_ > 0) {
      // /poses: one entry per tracked body, by name; a name of no robot of
      // the scenario: id -1 (AgentCore counts it as unknown).
      Dds::take<motion_capture_tracking_interfaces_msg_dds__NamedPoseArray_>(array_, [&](const auto& s) {
        if (s.header.frame_id == nullptr || std::string(s.header.frame_id) != "world") {
          ++counters_.malformed;
          return;
        }
        const double stamp = from_time(s.header.stamp.sec, s.header.stamp.nanosec);
        for (std::uint32_t k = 0; k < s.poses._length; ++k) {
          const auto& e = s.poses._buffer[k];
          const auto& o = e.pose.orientation;
          if (e.name == nullptr || !unit_quaternion(o.w, o.x, o.y, o.z)) {
            ++counters_.malformed;
            continue;
          }
          const auto it = names_.find(e.name);
          ++counters_.samples;
          out.push_back({it == names_.end() ? -1 : it->second, stamp,
                         Vec3(e.pose.position.x, e.pose.position.y, e.pose.position.z), o.w, o.x, o.y, o.z});
        }
      });
    }
    for (const auto& [rid, reader] : poses_) {
      Dds::take<geometry_msgs_msg_dds__PoseStamped_>(reader, [&](const auto& s) {
        const auto& o = s.pose.orientation;
        if (s.header.frame_id == nullptr || std::string(s.header.frame_id) != "world" ||
            !unit_quaternion(o.w, o.x, o.y, o.z)) {
          ++counters_.malformed;
          return;
        }
        ++counters_.samples;
        out.push_back({rid, from_time(s.header.stamp.sec, s.header.stamp.nanosec),
                       Vec3(s.pose.position.x, s.pose.position.y, s.pose.position.z), o.w, o.x, o.y, o.z});
      });
    }
  }
  void command(const CmdMsg& c, FlightState s) override {
    // Idle: motors off (a setpoint would start them); takeoff and landing:
    // the high-level commander flies them (services below).
    if (s == FlightState::idle || s == FlightState::takeoff || s == FlightState::landing) return;
    crazyflie_interfaces_msg_dds__VelocityWorld_ m{};
    to_time(c.stamp, m.header.stamp.sec, m.header.stamp.nanosec);
    m.header.frame_id = kWorld;
    m.vel.x = c.v.x();
    m.vel.y = c.v.y();
    m.vel.z = c.v.z();
    m.yaw_rate = 0.0f;
    check(dds_write(vel_, &m), "write cmd_velocity_world");
    ++counters_.setpoints;
  }
  void tick(FlightState s, const std::optional<Vec3>& own, double) override {
    if (s == last_) return;
    const FlightState was = last_;
    last_ = s;
    if (s == FlightState::takeoff) {
      crazyflie_interfaces_srv_dds__Takeoff_Request_ r{};
      r.request_guid = guid_;
      r.request_seq = ++seq_;
      r.group_mask = 0;  // all groups
      r.height = static_cast<float>(flight_.ground + flight_.takeoff_height);
      // Duration in world time (wall x speed): the stand-in flies it in world time; on hardware speed is 1.
      to_time(flight_.takeoff_height / flight_.takeoff_speed, r.duration.sec, r.duration.nanosec);
      check(dds_write(takeoff_, &r), "write takeoff request");
      ++counters_.vehicle_commands;
    } else if (s == FlightState::landing && was != FlightState::idle) {
      // Hand the vehicle back to the high-level commander, then land it.
      crazyflie_interfaces_srv_dds__NotifySetpointsStop_Request_ n{};
      n.request_guid = guid_;
      n.request_seq = ++seq_;
      n.remain_valid_millisecs = 100;
      check(dds_write(notify_, &n), "write notify_setpoints_stop request");
      const double height = own ? std::max(0.0, own->z() - flight_.ground) : flight_.takeoff_height;
      crazyflie_interfaces_srv_dds__Land_Request_ r{};
      r.request_guid = guid_;
      r.request_seq = ++seq_;
      r.height = static_cast<float>(flight_.ground);
      to_time(std::max(0.5, height / flight_.land_speed), r.duration.sec, r.duration.nanosec);
      check(dds_write(land_, &r), "write land request");
      counters_.vehicle_commands += 2;
    }
    (void)speed_;
    (void)id_;
  }

 private:
  Dds dds_;
  config::FlightConfig flight_;
  int id_;
  double speed_;
  std::vector<std::pair<int, dds_entity_t>> poses_;
  std::map<std::string, int> names_;  ///< vehicle name -> robot id (/poses)
  dds_entity_t array_ = 0;
  dds_entity_t vel_ = 0, takeoff_ = 0, land_ = 0, notify_ = 0;
  std::uint64_t guid_ = 0;
  std::int64_t seq_ = 0;
  FlightState last_ = FlightState::idle;
};

class Px4Agent final : public AgentLink {
 public:
  Px4Agent(const ProfileConfig& c, Transport& net, const io::Scenario& sc, int id, double speed)
      : dds_(net), id_(id), speed_(speed) {
    for (const auto& r : sc.robots) {
      odom_.push_back({r.id, dds_.reader(&px4_msgs_msg_dds__VehicleOdometry__desc,
                                         topic_of(vehicle_name(c, r.id), "fmu/out/vehicle_odometry"), Q::sensor_be)});
    }
    const std::string ns = vehicle_name(c, id);
    ocm_ = dds_.writer(&px4_msgs_msg_dds__OffboardControlMode__desc, topic_of(ns, "fmu/in/offboard_control_mode"), Q::reliable1);
    sp_ = dds_.writer(&px4_msgs_msg_dds__TrajectorySetpoint__desc, topic_of(ns, "fmu/in/trajectory_setpoint"), Q::reliable1);
    vc_ = dds_.writer(&px4_msgs_msg_dds__VehicleCommand__desc, topic_of(ns, "fmu/in/vehicle_command"), Q::reliable10);
  }
  void take(std::vector<PoseMsg>& out) override {
    for (const auto& [rid, reader] : odom_) {
      Dds::take<px4_msgs_msg_dds__VehicleOdometry_>(reader, [&](const auto& s) {
        // Only NED poses: FRD has an arbitrary heading offset the agent cannot know.
        if (s.pose_frame != kPoseFrameNed) {
          ++counters_.malformed;
          return;
        }
        ++counters_.samples;
        const Vec3 p = frames::ned_to_enu(Vec3(s.position[0], s.position[1], s.position[2]));
        Eigen::Quaterniond att(1, 0, 0, 0);
        if (std::isfinite(s.q[0])) {
          att = frames::ned_frd_to_enu_flu(Eigen::Quaterniond(s.q[0], s.q[1], s.q[2], s.q[3]).normalized());
        }
        out.push_back({rid, from_us(s.timestamp), p, att.w(), att.x(), att.y(), att.z()});
      });
    }
  }
  void command(const CmdMsg& c, FlightState) override {
    // Offboard velocity control, every command: OffboardControlMode (the
    // heartbeat) and TrajectorySetpoint (velocity NED; position,
    // acceleration, jerk and yaw NaN: not controlled; yawspeed 0).
    last_stamp_ = c.stamp;
    const Vec3 v = frames::enu_to_ned(c.v);
    last_v_ = v;
    send(c.stamp, v);
  }
  void tick(FlightState s, const std::optional<Vec3>&, double wall) override {
    last_wall_ = wall;
    // Between commands (no pose: none computed) the heartbeat goes on, on PX4's clock (world time).
    if ((wall - last_send_) * speed_ >= kHeartbeat && have_) send(last_stamp_, last_v_);
    if (s == last_) return;
    const FlightState was = last_;
    last_ = s;
    if (s == FlightState::takeoff) {
      vehicle_command(kCmdDoSetMode, 1.0f, kPx4CustomMainModeOffboard);  // offboard first, then arm (PX4's example order)
      vehicle_command(kCmdArmDisarm, 1.0f, 0.0f);
    } else if (s == FlightState::landing) {
      vehicle_command(kCmdNavLand, 0.0f, 0.0f);
    } else if (s == FlightState::idle && was == FlightState::landing) {
      vehicle_command(kCmdArmDisarm, 0.0f, 0.0f);
    }
  }

 private:
  void send(double stamp, const Vec3& v) {
    px4_msgs_msg_dds__OffboardControlMode_ m{};
    m.timestamp = to_us(stamp);
    m.velocity = true;
    check(dds_write(ocm_, &m), "write offboard_control_mode");
    const float nan = std::numeric_limits<float>::quiet_NaN();
    px4_msgs_msg_dds__TrajectorySetpoint_ t{};
    t.timestamp = to_us(stamp);
    for (int k = 0; k < 3; ++k) t.position[k] = t.acceleration[k] = t.jerk[k] = nan;
    t.velocity[0] = static_cast<float>(v.x());
    t.velocity[1] = static_cast<float>(v.y());
    t.velocity[2] = static_cast<float>(v.z());
    t.yaw = nan;
    t.yawspeed = 0.0f;
    check(dds_write(sp_, &t), "write trajectory_setpoint");
    ++counters_.setpoints;
    last_send_ = last_wall_;
    have_ = true;
  }
  void vehicle_command(std::uint32_t command, float p1, float p2) {
    px4_msgs_msg_dds__VehicleCommand_ m{};
    m.timestamp = to_us(last_stamp_);
    m.param1 = p1;
    m.param2 = p2;
    m.command = command;
    m.target_system = px4_system_id(id_);
    m.target_component = 1;
    m.source_system = 1;
    m.source_component = 1;
    m.from_external = true;
    check(dds_write(vc_, &m), "write vehicle_command");
    ++counters_.vehicle_commands;
  }
  Dds dds_;
  int id_;
  double speed_;
  std::vector<std::pair<int, dds_entity_t>> odom_;
  dds_entity_t ocm_ = 0, sp_ = 0, vc_ = 0;
  double last_stamp_ = 0.0, last_send_ = -1e300, last_wall_ = 0.0;
  Vec3 last_v_{0, 0, 0};
  bool have_ = false;
  FlightState last_ = FlightState::idle;
};

class MocapAgent final : public AgentLink {
 public:
  MocapAgent(const ProfileConfig& c, Transport& net, const io::Scenario& sc, int id) : dds_(net), net_(net), frame_(c.mocap_frame) {
    for (const auto& r : sc.robots) order_.push_back(r.id);
    array_ = dds_.reader(&geometry_msgs_msg_dds__PoseArray__desc, "rt/" + c.mocap_topic, Q::sensor_be);
    net.add_cmd_writer(id);
  }
  void take(std::vector<PoseMsg>& out) override {
    Dds::take<geometry_msgs_msg_dds__PoseArray_>(array_, [&](const auto& s) {
      // poses[k] is robot k of the scenario; fewer entries than robots, or
      // another frame: the order or the frame cannot be trusted, all dropped.
      if (s.header.frame_id == nullptr || frame_ != s.header.frame_id || s.poses._length < order_.size()) {
        ++counters_.malformed;
        return;
      }
      const double stamp = from_time(s.header.stamp.sec, s.header.stamp.nanosec);
      for (std::uint32_t k = 0; k < s.poses._length; ++k) {
        const auto& p = s.poses._buffer[k];
        if (!unit_quaternion(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z)) {
          ++counters_.malformed;
          continue;
        }
        ++counters_.samples;
        out.push_back({k < order_.size() ? order_[k] : -1, stamp, Vec3(p.position.x, p.position.y, p.position.z),
                       p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z});
      }
    });
  }
  void command(const CmdMsg& c, FlightState) override {
    net_.publish(c);  // rt/perimeter/robot_<id>/cmd_vel, as the default profile
    ++counters_.setpoints;
  }
  void tick(FlightState, const std::optional<Vec3>&, double) override {}

 private:
  Dds dds_;
  Transport& net_;
  std::string frame_;
  std::vector<int> order_;
  dds_entity_t array_ = 0;
};

// ---------------------------------------------------------------- world side

class CrazyswarmWorld final : public WorldLink {
 public:
  CrazyswarmWorld(const ProfileConfig& c, Transport& net, const io::Scenario& sc) : dds_(net), flight_(sc.flight) {
    // motion_capture_tracking's /poses (best effort, keep last 1: its sensor-data QoS).
    array_ = dds_.writer(&motion_capture_tracking_interfaces_msg_dds__NamedPoseArray__desc, "rt/poses", Q::sensor_be1);
    for (const auto& r : sc.robots) {
      const std::string name = vehicle_name(c, r.id);
      Vehicle v;
      v.id = r.id;
      v.name = name;
      v.pose = dds_.writer(&geometry_msgs_msg_dds__PoseStamped__desc, topic_of(name, "pose"), Q::reliable10);
      v.vel = dds_.reader(&crazyflie_interfaces_msg_dds__VelocityWorld__desc, topic_of(name, "cmd_velocity_world"), Q::reliable10);
      v.takeoff = dds_.reader(&crazyflie_interfaces_srv_dds__Takeoff_Request__desc, "rq/" + name + "/takeoffRequest", Q::reliable10);
      v.land = dds_.reader(&crazyflie_interfaces_srv_dds__Land_Request__desc, "rq/" + name + "/landRequest", Q::reliable10);
      v.notify = dds_.reader(&crazyflie_interfaces_srv_dds__NotifySetpointsStop_Request__desc,
                             "rq/" + name + "/notify_setpoints_stopRequest", Q::reliable10);
      v.takeoff_reply = dds_.writer(&crazyflie_interfaces_srv_dds__Takeoff_Response__desc, "rr/" + name + "/takeoffReply", Q::reliable10);
      v.land_reply = dds_.writer(&crazyflie_interfaces_srv_dds__Land_Response__desc, "rr/" + name + "/landReply", Q::reliable10);
      v.notify_reply = dds_.writer(&crazyflie_interfaces_srv_dds__NotifySetpointsStop_Response__desc,
                                   "rr/" + name + "/notify_setpoints_stopReply", Q::reliable10);
      v_.push_back(v);
    }
  }
  void publish(std::size_t i, double stamp, const Vec3& q, const Eigen::Quaterniond& att) override {
    write(i, stamp, q, att, kWorld);
    track(i, q, att, true);
    if (i + 1 == v_.size()) flush(tracked_, stamp, kWorld);
  }
  void lost(std::size_t i, double stamp) override {
    track(i, Vec3::Zero(), Eigen::Quaterniond(1, 0, 0, 0), false);  // an untracked body is left out of /poses
    if (i + 1 == v_.size()) flush(tracked_, stamp, kWorld);
  }
  void publish_bad(std::size_t i, double stamp, const Vec3& q, const std::string& kind) override {
    const Eigen::Quaterniond id(1, 0, 0, 0);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const Vec3 bad_q = kind == "nan" ? Vec3(nan, q.y(), q.z()) : q;
    const double bad_stamp = kind == "future" ? stamp + 1e6 : kind == "stale" ? stamp - 5.0 : stamp;
    char* frame = kind == "malformed" ? kNotWorld : kWorld;
    if (kind != "unknown") write(i, bad_stamp, bad_q, id, frame);
    // And on /poses: robot i's entry bad, or (unknown) one body more, of no robot's name.
    std::vector<Tracked> a = tracked_;
    a[i] = {v_[i].name, bad_q, id, true};
    if (kind == "unknown") a.push_back({"unknown_body", q, id, true});
    flush(a, bad_stamp, frame);
  }
  void take(std::vector<CmdMsg>& cmds, double now, const std::vector<Vec3>& q) override {
    for (std::size_t i = 0; i < v_.size(); ++i) {
      Vehicle& v = v_[i];
      Dds::take<crazyflie_interfaces_msg_dds__VelocityWorld_>(v.vel, [&](const auto& s) {
        cmds.push_back({v.id, from_time(s.header.stamp.sec, s.header.stamp.nanosec), Vec3(s.vel.x, s.vel.y, s.vel.z)});
        if (v.mode != Mode::ll) note(i, "low-level setpoints (cmd_velocity_world)");
        v.mode = Mode::ll;
        v.leveled = false;
      });
      Dds::take<crazyflie_interfaces_srv_dds__NotifySetpointsStop_Request_>(v.notify, [&](const auto& s) {
        if (v.mode == Mode::ll) {
          v.mode = Mode::hl;
          v.hl_end = now;  // hover where it is
          v.hl_vz = 0.0;
          note(i, "notify_setpoints_stop: high-level commander");
        }
        reply(v.notify_reply, s.request_guid, s.request_seq, &crazyflie_interfaces_srv_dds__NotifySetpointsStop_Response__desc);
      });
      Dds::take<crazyflie_interfaces_srv_dds__Takeoff_Request_>(v.takeoff, [&](const auto& s) {
        start_hl(i, now, q[i], s.height, from_time(s.duration.sec, s.duration.nanosec), false);
        reply(v.takeoff_reply, s.request_guid, s.request_seq, &crazyflie_interfaces_srv_dds__Takeoff_Response__desc);
      });
      Dds::take<crazyflie_interfaces_srv_dds__Land_Request_>(v.land, [&](const auto& s) {
        start_hl(i, now, q[i], s.height, from_time(s.duration.sec, s.duration.nanosec), true);
        reply(v.land_reply, s.request_guid, s.request_seq, &crazyflie_interfaces_srv_dds__Land_Response__desc);
      });
    }
  }
  Vec3 velocity(std::size_t i, double t, const Vec3& q, const Vec3& setpoint, double setpoint_t) override {
    Vehicle& v = v_[i];
    switch (v.mode) {
      case Mode::off: return Vec3::Zero();
      case Mode::hl:
        if (t < v.hl_end) return Vec3(0, 0, v.hl_vz);  // linear in z over the duration
        if (v.landing) {
          v.mode = Mode::off;
          note(i, "high-level landing done: motors off");
        }
        return Vec3::Zero();
      case Mode::ll: {
        const double age = t - setpoint_t;
        if (age <= kCfLevel) return setpoint;
        if (age > kCfShutdown && q.z() > flight_.ground + kTouchdown) {
          v.mode = Mode::off;
          note(i, "no setpoint for 2 s: motors off (firmware watchdog)");
          return Vec3::Zero();
        }
        if (!v.leveled) {
          v.leveled = true;
          note(i, "no setpoint for 0.5 s: levelled (the stand-in holds still)");
        }
        return Vec3::Zero();
      }
    }
    return Vec3::Zero();
  }
  bool motors_off(std::size_t i) const override { return v_[i].mode == Mode::off; }
  std::vector<std::pair<std::size_t, std::string>> events() override { return std::exchange(events_, {}); }

 private:
  enum class Mode { off, hl, ll };
  struct Tracked {
    std::string name;
    Vec3 q{0, 0, 0};
    Eigen::Quaterniond att{1, 0, 0, 0};
    bool present = false;
  };
  void track(std::size_t i, const Vec3& q, const Eigen::Quaterniond& att, bool present) {
    if (tracked_.size() != v_.size()) {
      tracked_.resize(v_.size());
      for (std::size_t k = 0; k < v_.size(); ++k) tracked_[k].name = v_[k].name;
    }
    tracked_[i].q = q;
    tracked_[i].att = att;
    tracked_[i].present = present;
  }
  void flush(const std::vector<Tracked>& a, double stamp, char* frame) {
    std::vector<motion_capture_tracking_interfaces_msg_dds__NamedPose_> buf;
    for (const auto& t : a) {
      if (!t.present) continue;
      motion_capture_tracking_interfaces_msg_dds__NamedPose_ e{};
      e.name = const_cast<char*>(t.name.c_str());
      e.pose.position.x = t.q.x();
      e.pose.position.y = t.q.y();
      e.pose.position.z = t.q.z();
      e.pose.orientation.w = t.att.w();
      e.pose.orientation.x = t.att.x();
      e.pose.orientation.y = t.att.y();
      e.pose.orientation.z = t.att.z();
      buf.push_back(e);
    }
    motion_capture_tracking_interfaces_msg_dds__NamedPoseArray_ s{};
    to_time(stamp, s.header.stamp.sec, s.header.stamp.nanosec);
    s.header.frame_id = frame;
    s.poses._length = s.poses._maximum = static_cast<std::uint32_t>(buf.size());
    s.poses._buffer = buf.data();
    s.poses._release = false;
    check(dds_write(array_, &s), "write poses");
  }
  struct Vehicle {
    int id = 0;
    std::string name;
    dds_entity_t pose = 0, vel = 0, takeoff = 0, land = 0, notify = 0, takeoff_reply = 0, land_reply = 0, notify_reply = 0;
    Mode mode = Mode::off;
    double hl_end = 0.0, hl_vz = 0.0;
    bool landing = false, leveled = false;
  };
  void start_hl(std::size_t i, double now, const Vec3& q, double height, double duration, bool landing) {
    Vehicle& v = v_[i];
    v.mode = Mode::hl;
    v.landing = landing;
    duration = std::max(duration, 0.1);
    v.hl_end = now + duration;
    v.hl_vz = (height - q.z()) / duration;
    char buf[96];
    std::snprintf(buf, sizeof buf, "%s to z = %.2f m in %.2f s (high-level commander)", landing ? "land" : "takeoff", height, duration);
    note(i, buf);
  }
  void reply(dds_entity_t w, std::uint64_t guid, std::int64_t seq, const dds_topic_descriptor_t*) {
    crazyflie_interfaces_srv_dds__Takeoff_Response_ r{};  // the three empty responses have the same layout
    r.request_guid = guid;
    r.request_seq = seq;
    dds_write(w, &r);
  }
  void write(std::size_t i, double stamp, const Vec3& q, const Eigen::Quaterniond& att, char* frame) {
    geometry_msgs_msg_dds__PoseStamped_ s{};
    to_time(stamp, s.header.stamp.sec, s.header.stamp.nanosec);
    s.header.frame_id = frame;
    s.pose.position.x = q.x();
    s.pose.position.y = q.y();
    s.pose.position.z = q.z();
    s.pose.orientation.w = att.w();
    s.pose.orientation.x = att.x();
    s.pose.orientation.y = att.y();
    s.pose.orientation.z = att.z();
    check(dds_write(v_[i].pose, &s), "write pose");
  }
  void note(std::size_t i, const std::string& what) { events_.emplace_back(i, what); }
  Dds dds_;
  config::FlightConfig flight_;
  std::vector<Vehicle> v_;
  std::vector<Tracked> tracked_;
  dds_entity_t array_ = 0;
  std::vector<std::pair<std::size_t, std::string>> events_;
};

class Px4World final : public WorldLink {
 public:
  Px4World(const ProfileConfig& c, Transport& net, const io::Scenario& sc) : dds_(net), flight_(sc.flight) {
    for (const auto& r : sc.robots) {
      const std::string ns = vehicle_name(c, r.id);
      Vehicle v;
      v.id = r.id;
      v.odom = dds_.writer(&px4_msgs_msg_dds__VehicleOdometry__desc, topic_of(ns, "fmu/out/vehicle_odometry"), Q::sensor_be_tl);
      v.ocm = dds_.reader(&px4_msgs_msg_dds__OffboardControlMode__desc, topic_of(ns, "fmu/in/offboard_control_mode"), Q::sensor_be);
      v.sp = dds_.reader(&px4_msgs_msg_dds__TrajectorySetpoint__desc, topic_of(ns, "fmu/in/trajectory_setpoint"), Q::sensor_be);
      v.vc = dds_.reader(&px4_msgs_msg_dds__VehicleCommand__desc, topic_of(ns, "fmu/in/vehicle_command"), Q::reliable10);
      v_.push_back(v);
    }
  }
  void publish(std::size_t i, double stamp, const Vec3& q, const Eigen::Quaterniond& att) override {
    write(i, stamp, q, att, kPoseFrameNed);
  }
  void publish_bad(std::size_t i, double stamp, const Vec3& q, const std::string& kind) override {
    const Eigen::Quaterniond id(1, 0, 0, 0);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (kind == "nan") write(i, stamp, Vec3(nan, q.y(), q.z()), id, kPoseFrameNed);
    if (kind == "future") write(i, stamp + 1e6, q, id, kPoseFrameNed);
    if (kind == "stale") write(i, stamp - 5.0, q, id, kPoseFrameNed);
    if (kind == "malformed") write(i, stamp, q, id, 0);  // POSE_FRAME_UNKNOWN
  }
  void take(std::vector<CmdMsg>& cmds, double now, const std::vector<Vec3>& q) override {
    for (std::size_t i = 0; i < v_.size(); ++i) {
      Vehicle& v = v_[i];
      Dds::take<px4_msgs_msg_dds__OffboardControlMode_>(v.ocm, [&](const auto& s) {
        if (s.velocity) v.ocm_t = now;
      });
      Dds::take<px4_msgs_msg_dds__TrajectorySetpoint_>(v.sp, [&](const auto& s) {
        const Vec3 ned(s.velocity[0], s.velocity[1], s.velocity[2]);
        if (ned.allFinite()) cmds.push_back({v.id, from_us(s.timestamp), frames::ned_to_enu(ned)});
      });
      Dds::take<px4_msgs_msg_dds__VehicleCommand_>(v.vc, [&](const auto& s) {
        if (s.target_system != px4_system_id(v.id)) {
          note(i, "vehicle_command for system " + std::to_string(s.target_system) + " ignored");
          return;
        }
        if (s.command == kCmdDoSetMode && s.param1 == 1.0f && s.param2 == kPx4CustomMainModeOffboard) {
          if (now - v.ocm_t <= kOffboardFresh) {
            v.nav = Nav::offboard;
            note(i, "mode offboard");
          } else {
            note(i, "offboard refused: no offboard_control_mode stream");
          }
        } else if (s.command == kCmdArmDisarm && s.param1 == 1.0f) {
          if (!v.armed) note(i, "armed");
          v.armed = true;
        } else if (s.command == kCmdArmDisarm && s.param1 == 0.0f) {
          if (q[i].z() <= flight_.ground + 0.05 && v.armed) {
            v.armed = false;
            note(i, "disarmed");
          }
        } else if (s.command == kCmdNavLand) {
          v.nav = Nav::land;
          note(i, "mode land (NAV_LAND)");
        }
      });
    }
  }
  Vec3 velocity(std::size_t i, double t, const Vec3& q, const Vec3& setpoint, double setpoint_t) override {
    Vehicle& v = v_[i];
    if (!v.armed) return Vec3::Zero();
    switch (v.nav) {
      case Nav::manual: return Vec3::Zero();  // position hold
      case Nav::offboard:
        if (t - v.ocm_t > kOffboardLoss) {
          v.nav = Nav::land;
          note(i, "offboard lost for COM_OF_LOSS_T = 1 s: failsafe land");
          break;
        }
        return t - setpoint_t <= kOffboardLoss ? setpoint : Vec3::Zero();
      case Nav::land: break;
    }
    // Land mode: straight down at the scenario's land_speed (the stand-in's
    // MPC_LAND_SPEED); disarm on touchdown (COM_DISARM_LAND).
    if (q.z() <= flight_.ground + kTouchdown) {
      v.armed = false;
      v.nav = Nav::manual;
      note(i, "landed: disarmed");
      return Vec3::Zero();
    }
    return Vec3(0, 0, -std::min(flight_.land_speed, (q.z() - flight_.ground) / 0.2 + 0.02));
  }
  bool motors_off(std::size_t i) const override { return !v_[i].armed; }
  std::vector<std::pair<std::size_t, std::string>> events() override { return std::exchange(events_, {}); }

 private:
  enum class Nav { manual, offboard, land };
  struct Vehicle {
    int id = 0;
    dds_entity_t odom = 0, ocm = 0, sp = 0, vc = 0;
    bool armed = false;
    Nav nav = Nav::manual;
    double ocm_t = -1e300;
  };
  void write(std::size_t i, double stamp, const Vec3& q, const Eigen::Quaterniond& att, std::uint8_t frame) {
    px4_msgs_msg_dds__VehicleOdometry_ s{};
    s.timestamp = to_us(stamp);
    s.timestamp_sample = s.timestamp;
    s.pose_frame = frame;
    const Vec3 p = frames::enu_to_ned(q);
    const Eigen::Quaterniond a = frames::enu_flu_to_ned_frd(att);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (int k = 0; k < 3; ++k) {
      s.position[k] = static_cast<float>(p[k]);
      s.velocity[k] = s.angular_velocity[k] = nan;  // not estimated by the stand-in
      s.position_variance[k] = s.orientation_variance[k] = s.velocity_variance[k] = 0.0f;
    }
    s.q[0] = static_cast<float>(a.w());
    s.q[1] = static_cast<float>(a.x());
    s.q[2] = static_cast<float>(a.y());
    s.q[3] = static_cast<float>(a.z());
    s.velocity_frame = kVelocityFrameNed;
    check(dds_write(v_[i].odom, &s), "write vehicle_odometry");
  }
  void note(std::size_t i, const std::string& what) { events_.emplace_back(i, what); }
  Dds dds_;
  config::FlightConfig flight_;
  std::vector<Vehicle> v_;
  std::vector<std::pair<std::size_t, std::string>> events_;
};

class MocapWorld final : public WorldLink {
 public:
  MocapWorld(const ProfileConfig& c, Transport& net, const io::Scenario& sc) : dds_(net), net_(net), frame_(c.mocap_frame) {
    array_ = dds_.writer(&geometry_msgs_msg_dds__PoseArray__desc, "rt/" + c.mocap_topic, Q::sensor_be);
    for (const auto& r : sc.robots) net.add_cmd_reader(r.id);
    buf_.resize(sc.robots.size());
  }
  void publish(std::size_t i, double stamp, const Vec3& q, const Eigen::Quaterniond& att) override {
    set(i, q, att);
    stamp_ = stamp;
    if (i + 1 == buf_.size()) flush(frame_.c_str(), buf_.size(), stamp_);
  }
  void lost(std::size_t i, double stamp) override {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    publish(i, stamp, Vec3(nan, nan, nan), Eigen::Quaterniond(1, 0, 0, 0));
  }
  void publish_bad(std::size_t i, double stamp, const Vec3& q, const std::string& kind) override {
    // One extra array with the good poses of the others and robot i's bad one.
    std::vector<geometry_msgs_msg_dds__Pose_> keep = buf_;
    set(i, kind == "nan" ? Vec3(std::numeric_limits<double>::quiet_NaN(), q.y(), q.z()) : q, Eigen::Quaterniond(1, 0, 0, 0));
    if (kind == "nan") flush(frame_.c_str(), buf_.size(), stamp);
    if (kind == "future") flush(frame_.c_str(), buf_.size(), stamp + 1e6);
    if (kind == "stale") flush(frame_.c_str(), buf_.size(), stamp - 5.0);
    if (kind == "malformed") flush(frame_.c_str(), buf_.size() - 1, stamp);  // too short
    if (kind == "unknown") {
      buf_.push_back(buf_[i]);
      flush(frame_.c_str(), buf_.size(), stamp);  // one entry more than the team
    }
    buf_ = keep;
  }
  void take(std::vector<CmdMsg>& cmds, double, const std::vector<Vec3>&) override { net_.take(cmds); }
  Vec3 velocity(std::size_t, double, const Vec3&, const Vec3& setpoint, double) override { return setpoint; }
  bool motors_off(std::size_t) const override { return false; }
  std::vector<std::pair<std::size_t, std::string>> events() override { return {}; }

 private:
  void set(std::size_t i, const Vec3& q, const Eigen::Quaterniond& att) {
    auto& p = buf_[i];
    p.position.x = q.x();
    p.position.y = q.y();
    p.position.z = q.z();
    p.orientation.w = att.w();
    p.orientation.x = att.x();
    p.orientation.y = att.y();
    p.orientation.z = att.z();
  }
  void flush(const char* frame, std::size_t n, double stamp) {
    geometry_msgs_msg_dds__PoseArray_ s{};
    to_time(stamp, s.header.stamp.sec, s.header.stamp.nanosec);
    s.header.frame_id = const_cast<char*>(frame);
    s.poses._length = s.poses._maximum = static_cast<std::uint32_t>(n);
    s.poses._buffer = buf_.data();
    s.poses._release = false;
    check(dds_write(array_, &s), "write mocap poses");
  }
  Dds dds_;
  Transport& net_;
  std::string frame_;
  dds_entity_t array_ = 0;
  std::vector<geometry_msgs_msg_dds__Pose_> buf_;
  double stamp_ = 0.0;
};

}  // namespace

const char* to_string(Profile p) noexcept {
  switch (p) {
    case Profile::perimeter: return "perimeter";
    case Profile::crazyswarm2: return "crazyswarm2";
    case Profile::px4: return "px4";
    case Profile::mocap: return "mocap";
  }
  return "?";
}

Profile parse_profile(const std::string& text, const std::string& flag) {
  for (Profile p : {Profile::perimeter, Profile::crazyswarm2, Profile::px4, Profile::mocap}) {
    if (text == to_string(p)) return p;
  }
  throw InputError(flag + " '" + text + "': expected perimeter, crazyswarm2, px4 or mocap");
}

std::string vehicle_name(const ProfileConfig& c, int id) {
  std::string pat = c.name_pattern;
  if (pat.empty()) pat = c.profile == Profile::px4 ? "px4_{id}" : "cf{id}";
  std::string out;
  for (std::size_t k = 0; k < pat.size(); ++k) {
    if (pat.compare(k, 4, "{id}") == 0) {
      out += std::to_string(id);
      k += 3;
    } else {
      out += pat[k];
    }
  }
  bool ok = !out.empty() && out.front() != '/' && out.back() != '/';
  for (char ch : out) ok = ok && (std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '/');
  if (!ok || std::isdigit(static_cast<unsigned char>(out.front()))) {
    throw InputError("--vehicle-name '" + c.name_pattern + "': gives '" + out +
                     "', not a ROS 2 name (letters, digits, _ and /, not starting with a digit or /; {id} is the robot id)");
  }
  return out;
}

std::unique_ptr<AgentLink> make_agent_link(const ProfileConfig& c, Transport& net, const io::Scenario& sc, int id,
                                           double speed) {
  switch (c.profile) {
    case Profile::crazyswarm2: return std::make_unique<CrazyswarmAgent>(c, net, sc, id, speed);
    case Profile::px4: return std::make_unique<Px4Agent>(c, net, sc, id, speed);
    case Profile::mocap: return std::make_unique<MocapAgent>(c, net, sc, id);
    case Profile::perimeter: break;
  }
  throw InputError("--profile perimeter has no link (the default transport)");
}

std::unique_ptr<WorldLink> make_world_link(const ProfileConfig& c, Transport& net, const io::Scenario& sc) {
  switch (c.profile) {
    case Profile::crazyswarm2: return std::make_unique<CrazyswarmWorld>(c, net, sc);
    case Profile::px4: return std::make_unique<Px4World>(c, net, sc);
    case Profile::mocap: return std::make_unique<MocapWorld>(c, net, sc);
    case Profile::perimeter: break;
  }
  throw InputError("--profile perimeter has no stand-in link (the default world)");
}

}  // namespace perimeter::runtime
