// SPDX-License-Identifier: MIT
// The world side of the vehicle-stack profiles (profiles.hpp): `perimeter
// world --profile P`'s stand-ins for the vehicles and their bridges
// (Crazyflie high- and low-level modes, PX4 arming and offboard, a mocap
// system), what the agents' links talk to in the tests.
#include "perimeter/runtime/profile_dds.hpp"

namespace perimeter::runtime {

namespace profile_detail {
namespace {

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
      take_samples<crazyflie_interfaces_msg_dds__VelocityWorld_>(v.vel, [&](const auto& s) {
        cmds.push_back({v.id, from_time(s.header.stamp.sec, s.header.stamp.nanosec), Vec3(s.vel.x, s.vel.y, s.vel.z)});
        if (v.mode != Mode::ll) note(i, "low-level setpoints (cmd_velocity_world)");
        v.mode = Mode::ll;
        v.leveled = false;
      });
      take_samples<crazyflie_interfaces_srv_dds__NotifySetpointsStop_Request_>(v.notify, [&](const auto& s) {
        if (v.mode == Mode::ll) {
          v.mode = Mode::hl;
          v.hl_end = now;  // hover where it is
          v.hl_vz = 0.0;
          note(i, "notify_setpoints_stop: high-level commander");
        }
        reply(v.notify_reply, s.request_guid, s.request_seq, &crazyflie_interfaces_srv_dds__NotifySetpointsStop_Response__desc);
      });
      take_samples<crazyflie_interfaces_srv_dds__Takeoff_Request_>(v.takeoff, [&](const auto& s) {
        start_hl(i, now, q[i], s.height, from_time(s.duration.sec, s.duration.nanosec), false);
        reply(v.takeoff_reply, s.request_guid, s.request_seq, &crazyflie_interfaces_srv_dds__Takeoff_Response__desc);
      });
      take_samples<crazyflie_interfaces_srv_dds__Land_Request_>(v.land, [&](const auto& s) {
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
  Px4Msgs msgs_;  ///< the px4_msgs version stood in for
  std::vector<Vehicle> v_;
  std::vector<Tracked> tracked_;
  dds_entity_t array_ = 0;
  std::vector<std::pair<std::size_t, std::string>> events_;
};

class Px4World final : public WorldLink {
 public:
  Px4World(const ProfileConfig& c, Transport& net, const io::Scenario& sc) : dds_(net), flight_(sc.flight), msgs_(c.px4_msgs) {
    for (const auto& r : sc.robots) {
      const std::string ns = vehicle_name(c, r.id);
      Vehicle v;
      v.id = r.id;
      v.odom = dds_.writer(&px4_msgs_msg_dds__VehicleOdometry__desc, topic_of(ns, "fmu/out/vehicle_odometry"), Q::sensor_be_tl);
      v.ocm = dds_.reader(&px4_msgs_msg_dds__OffboardControlMode__desc, topic_of(ns, "fmu/in/offboard_control_mode"), Q::sensor_be);
      v.sp = dds_.reader(&px4_msgs_msg_dds__TrajectorySetpoint__desc, topic_of(ns, "fmu/in/trajectory_setpoint"), Q::sensor_be);
      v.vc = dds_.reader(&px4_msgs_msg_dds__VehicleCommand__desc, topic_of(ns, "fmu/in/vehicle_command"), Q::reliable10);
      v.ack = dds_.writer(&px4_msgs_msg_dds__VehicleCommandAck__desc, topic_of(ns, px4_ack_topic(msgs_)), Q::sensor_be_tl);
      v.status = dds_.writer(px4_status_desc(msgs_), topic_of(ns, px4_status_topic(msgs_)), Q::sensor_be_tl);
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
      take_samples<px4_msgs_msg_dds__OffboardControlMode_>(v.ocm, [&](const auto& s) {
        if (s.velocity) v.ocm_t = now;
      });
      take_samples<px4_msgs_msg_dds__TrajectorySetpoint_>(v.sp, [&](const auto& s) {
        const Vec3 ned(s.velocity[0], s.velocity[1], s.velocity[2]);
        if (ned.allFinite()) cmds.push_back({v.id, from_us(s.timestamp), frames::ned_to_enu(ned)});
      });
      take_samples<px4_msgs_msg_dds__VehicleCommand_>(v.vc, [&](const auto& s) {
        if (s.target_system != px4_system_id(v.id)) {
          note(i, "vehicle_command for system " + std::to_string(s.target_system) + " ignored");
          return;
        }
        std::uint8_t result = kCmdResultAccepted;
        if (s.command == kCmdDoSetMode && s.param1 == 1.0f && s.param2 == kPx4CustomMainModeOffboard) {
          if (now - v.ocm_t <= kOffboardFresh) {
            v.nav = Nav::offboard;
            note(i, "mode offboard");
          } else {
            result = kCmdResultTemporarilyRejected;  // PX4: offboard needs the setpoint stream first
            note(i, "offboard refused: no offboard_control_mode stream");
          }
        } else if (s.command == kCmdArmDisarm && s.param1 == 1.0f) {
          if (!v.armed) note(i, "armed");
          v.armed = true;
        } else if (s.command == kCmdArmDisarm && s.param1 == 0.0f) {
          if (q[i].z() <= flight_.ground + 0.05 && v.armed) {
            v.armed = false;
            note(i, "disarmed");
          } else if (v.armed) {
            result = kCmdResultTemporarilyRejected;  // not on the ground
          }
        } else if (s.command == kCmdNavLand) {
          v.nav = Nav::land;
          note(i, "mode land (NAV_LAND)");
        } else {
          result = 3;  // VEHICLE_CMD_RESULT_UNSUPPORTED by the stand-in
        }
        acknowledge(i, s, result, now);
      });
      // VehicleStatus, as PX4 publishes it (about 1-2 Hz and on changes):
      // here at 5 Hz of world time and on every change.
      const bool changed = v.armed != v.reported_armed || v.nav != v.reported_nav;
      if (changed || now - v.status_t >= 0.2) publish_status(i, now);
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
    dds_entity_t odom = 0, ocm = 0, sp = 0, vc = 0, ack = 0, status = 0;
    bool armed = false;
    Nav nav = Nav::manual;
    double ocm_t = -1e300;
    bool reported_armed = false;
    Nav reported_nav = Nav::manual;
    double status_t = -1e300;
  };
  void acknowledge(std::size_t i, const px4_msgs_msg_dds__VehicleCommand_& c, std::uint8_t result, double now) {
    px4_msgs_msg_dds__VehicleCommandAck_ a{};
    a.timestamp = to_us(now);
    a.command = c.command;
    a.result = result;
    a.target_system = c.source_system;
    a.target_component = c.source_component;
    a.from_external = false;
    check(dds_write(v_[i].ack, &a), "write vehicle_command_ack");
  }
  void publish_status(std::size_t i, double now) {
    Vehicle& v = v_[i];
    with_px4_status_type(msgs_, [&](auto m) {  // the px4_msgs version's fields
      m.timestamp = to_us(now);
      m.arming_state = v.armed ? kArmingStateArmed : kArmingStateDisarmed;
      m.nav_state = v.nav == Nav::offboard ? kNavStateOffboard : v.nav == Nav::land ? kNavStateAutoLand : kNavStatePosctl;
      m.nav_state_user_intention = m.nav_state;
      if constexpr (requires { m.nav_state_display; }) {  // 1.18: what the GCS shows, and whether offboard setpoints count
        m.nav_state_display = m.nav_state;
        m.accepts_offboard_setpoints = v.nav == Nav::offboard;
      }
      m.vehicle_type = 1;  // VEHICLE_TYPE_ROTARY_WING
      m.system_type = 2;   // MAV_TYPE_QUADROTOR
      m.system_id = px4_system_id(v.id);
      m.component_id = 1;
      m.pre_flight_checks_pass = true;
      check(dds_write(v.status, &m), "write vehicle_status");
    });
    v.reported_armed = v.armed;
    v.reported_nav = v.nav;
    v.status_t = now;
  }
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
  Px4Msgs msgs_;  ///< the px4_msgs version stood in for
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
}  // namespace profile_detail

std::unique_ptr<WorldLink> make_world_link(const ProfileConfig& c, Transport& net, const io::Scenario& sc) {
  switch (c.profile) {
    case Profile::crazyswarm2: return std::make_unique<profile_detail::CrazyswarmWorld>(c, net, sc);
    case Profile::px4: return std::make_unique<profile_detail::Px4World>(c, net, sc);
    case Profile::mocap: return std::make_unique<profile_detail::MocapWorld>(c, net, sc);
    case Profile::perimeter: break;
  }
  throw InputError("--profile perimeter has no stand-in link (the default world)");
}

}  // namespace perimeter::runtime
