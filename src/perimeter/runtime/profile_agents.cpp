// SPDX-License-Identifier: MIT
// The agent side of the vehicle-stack profiles (profiles.hpp): the links of
// `perimeter agent --profile crazyswarm2 | px4 | mocap` to Crazyswarm2's
// server, PX4's uXRCE-DDS topics and a motion-capture PoseArray.
#include "perimeter/runtime/profile_dds.hpp"

namespace perimeter::runtime {

namespace profile_detail {
namespace {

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
    // The server's replies (rmw_cyclonedds's rr/<service>Reply, the request
    // header echoed): a request is answered when its (guid, seq) comes back.
    takeoff_reply_ = dds_.reader(&crazyflie_interfaces_srv_dds__Takeoff_Response__desc, "rr/" + name + "/takeoffReply", Q::reliable10);
    land_reply_ = dds_.reader(&crazyflie_interfaces_srv_dds__Land_Response__desc, "rr/" + name + "/landReply", Q::reliable10);
    notify_reply_ = dds_.reader(&crazyflie_interfaces_srv_dds__NotifySetpointsStop_Response__desc,
                                "rr/" + name + "/notify_setpoints_stopReply", Q::reliable10);
  }
  void take(std::vector<PoseMsg>& out) override {
    if (array_ > 0) {
      // /poses: one entry per tracked body, by name; a name of no robot of
      // the scenario: id -1 (AgentCore counts it as unknown).
      take_samples<motion_capture_tracking_interfaces_msg_dds__NamedPoseArray_>(array_, [&](const auto& s) {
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
      take_samples<geometry_msgs_msg_dds__PoseStamped_>(reader, [&](const auto& s) {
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
  void tick(FlightState s, const std::optional<Vec3>& own, double wall) override {
    read_replies(wall);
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
      sent(r.request_seq, "takeoff", wall);
      ++counters_.vehicle_commands;
    } else if (s == FlightState::landing && was != FlightState::idle) {
      // Hand the vehicle back to the high-level commander, then land it.
      crazyflie_interfaces_srv_dds__NotifySetpointsStop_Request_ n{};
      n.request_guid = guid_;
      n.request_seq = ++seq_;
      n.remain_valid_millisecs = 100;
      check(dds_write(notify_, &n), "write notify_setpoints_stop request");
      sent(n.request_seq, "notify_setpoints_stop", wall);
      const double height = own ? std::max(0.0, own->z() - flight_.ground) : flight_.takeoff_height;
      crazyflie_interfaces_srv_dds__Land_Request_ r{};
      r.request_guid = guid_;
      r.request_seq = ++seq_;
      r.height = static_cast<float>(flight_.ground);
      to_time(std::max(0.5, height / flight_.land_speed), r.duration.sec, r.duration.nanosec);
      check(dds_write(land_, &r), "write land request");
      sent(r.request_seq, "land", wall);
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
  void sent(std::int64_t seq, const char* service, double wall) { pending_[seq] = {service, wall, false}; }
  // Replies to this agent's requests (another client's: ignored); a request
  // still unanswered kReplyTimeout s of world time after it was sent is
  // counted once and named in vehicle_state (the server is not running, or
  // does not serve this vehicle).
  void read_replies(double wall) {
    auto answered = [&](const auto& r) {
      if (r.request_guid != guid_) return;
      const auto it = pending_.find(r.request_seq);
      if (it == pending_.end()) return;  // a duplicate
      if (it->second.late) --counters_.unanswered;  // late, but answered
      ++counters_.acks_accepted;
      pending_.erase(it);
    };
    take_samples<crazyflie_interfaces_srv_dds__Takeoff_Response_>(takeoff_reply_, answered);
    take_samples<crazyflie_interfaces_srv_dds__Land_Response_>(land_reply_, answered);
    take_samples<crazyflie_interfaces_srv_dds__NotifySetpointsStop_Response_>(notify_reply_, answered);
    std::string late;
    for (auto& [seq, p] : pending_) {
      if (!p.late && (wall - p.wall) * speed_ > kReplyTimeout) {
        p.late = true;
        ++counters_.unanswered;
      }
      if (p.late) late += std::string(late.empty() ? "" : ", ") + p.service;
    }
    counters_.vehicle_state = late.empty() ? std::string()
                                           : "no reply to " + late + " within " + std::to_string(static_cast<int>(kReplyTimeout)) +
                                                 " s (is crazyflie_server running and serving this vehicle?)";
  }
  static constexpr double kReplyTimeout = 1.0;  ///< [s] of world time
  struct Pending {
    const char* service;
    double wall;  ///< [s] wall clock when sent
    bool late;    ///< counted unanswered
  };
  std::map<std::int64_t, Pending> pending_;  ///< requests sent, by seq, not yet answered
  dds_entity_t vel_ = 0, takeoff_ = 0, land_ = 0, notify_ = 0;
  dds_entity_t takeoff_reply_ = 0, land_reply_ = 0, notify_reply_ = 0;
  std::uint64_t guid_ = 0;
  std::int64_t seq_ = 0;
  FlightState last_ = FlightState::idle;
};

class Px4Agent final : public AgentLink {
 public:
  Px4Agent(const ProfileConfig& c, Transport& net, const io::Scenario& sc, int id, double speed)
      : dds_(net), id_(id), speed_(speed), msgs_(c.px4_msgs) {
    for (const auto& r : sc.robots) {
      odom_.push_back({r.id, dds_.reader(&px4_msgs_msg_dds__VehicleOdometry__desc,
                                         topic_of(vehicle_name(c, r.id), "fmu/out/vehicle_odometry"), Q::sensor_be)});
    }
    const std::string ns = vehicle_name(c, id);
    ocm_ = dds_.writer(&px4_msgs_msg_dds__OffboardControlMode__desc, topic_of(ns, "fmu/in/offboard_control_mode"), Q::reliable1);
    sp_ = dds_.writer(&px4_msgs_msg_dds__TrajectorySetpoint__desc, topic_of(ns, "fmu/in/trajectory_setpoint"), Q::reliable1);
    vc_ = dds_.writer(&px4_msgs_msg_dds__VehicleCommand__desc, topic_of(ns, "fmu/in/vehicle_command"), Q::reliable10);
    ack_ = dds_.reader(&px4_msgs_msg_dds__VehicleCommandAck__desc, topic_of(ns, px4_ack_topic(msgs_)), Q::sensor_be);
    status_ = dds_.reader(px4_status_desc(msgs_), topic_of(ns, px4_status_topic(msgs_)), Q::sensor_be);
  }
  void take(std::vector<PoseMsg>& out) override {
    for (const auto& [rid, reader] : odom_) {
      take_samples<px4_msgs_msg_dds__VehicleOdometry_>(reader, [&](const auto& s) {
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
    read_vehicle();
    // Offboard and armed asked for (takeoff on): sent again while the
    // vehicle's status does not show them (a command refused, an ack or the
    // command itself lost), every kCommandRetry s, at most kMaxRetries times.
    if (want_offboard_ && status_seen_ && !(armed_ && nav_ == kNavStateOffboard) && retries_ < kMaxRetries &&
        (wall - asked_wall_) * speed_ >= kCommandRetry) {
      ++retries_;
      ++counters_.retries;
      ask_offboard(wall);
    }
    if (s == last_) return;
    const FlightState was = last_;
    last_ = s;
    if (s == FlightState::takeoff) {
      want_offboard_ = true;
      ask_offboard(wall);
    } else if (s == FlightState::landing) {
      want_offboard_ = false;
      vehicle_command(kCmdNavLand, 0.0f, 0.0f);
    } else if (s == FlightState::idle && was == FlightState::landing) {
      vehicle_command(kCmdArmDisarm, 0.0f, 0.0f);
    }
  }

 private:
  void ask_offboard(double wall) {
    vehicle_command(kCmdDoSetMode, 1.0f, kPx4CustomMainModeOffboard);  // offboard first, then arm (PX4's example order)
    vehicle_command(kCmdArmDisarm, 1.0f, 0.0f);
    asked_wall_ = wall;
  }
  // The vehicle's answers: acks of our commands (counted; a refusal named in
  // vehicle_state) and its status (armed, mode).
  void read_vehicle() {
    take_samples<px4_msgs_msg_dds__VehicleCommandAck_>(ack_, [&](const auto& a) {
      if (a.result == kCmdResultAccepted) {
        ++counters_.acks_accepted;
        return;
      }
      ++counters_.acks_refused;
      last_refusal_ = "command " + std::to_string(a.command) +
                      (a.result == kCmdResultTemporarilyRejected ? " temporarily rejected" : " refused (result " + std::to_string(a.result) + ")");
    });
    with_px4_status_type(msgs_, [&](auto sample) {  // the px4_msgs version's fields
      take_samples<decltype(sample)>(status_, [&](const auto& v) {
        if (v.system_id != px4_system_id(id_)) return;  // another vehicle's status
        status_seen_ = true;
        armed_ = v.arming_state == kArmingStateArmed;
        nav_ = v.nav_state;
      });
    });
    std::string st;
    if (status_seen_) {
      st = std::string(armed_ ? "armed" : "disarmed") + ", " +
           (nav_ == kNavStateOffboard ? "offboard" : nav_ == kNavStateAutoLand ? "land" : nav_ == kNavStatePosctl ? "position" : "nav_state " + std::to_string(nav_));
    }
    if (!last_refusal_.empty()) st += (st.empty() ? "" : "; last ") + last_refusal_;
    if (want_offboard_ && retries_ >= kMaxRetries && !(armed_ && nav_ == kNavStateOffboard)) {
      st += "; not armed in offboard after " + std::to_string(kMaxRetries) + " retries";
    }
    counters_.vehicle_state = st;
  }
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
  Px4Msgs msgs_;  ///< which VehicleStatus / VehicleCommandAck topics and fields
  std::vector<std::pair<int, dds_entity_t>> odom_;
  dds_entity_t ocm_ = 0, sp_ = 0, vc_ = 0, ack_ = 0, status_ = 0;
  bool want_offboard_ = false, status_seen_ = false, armed_ = false;
  std::uint8_t nav_ = 0;
  int retries_ = 0;
  double asked_wall_ = 0.0;
  std::string last_refusal_;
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
    take_samples<geometry_msgs_msg_dds__PoseArray_>(array_, [&](const auto& s) {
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

}  // namespace
}  // namespace profile_detail

std::unique_ptr<AgentLink> make_agent_link(const ProfileConfig& c, Transport& net, const io::Scenario& sc, int id,
                                           double speed) {
  switch (c.profile) {
    case Profile::crazyswarm2: return std::make_unique<profile_detail::CrazyswarmAgent>(c, net, sc, id, speed);
    case Profile::px4: return std::make_unique<profile_detail::Px4Agent>(c, net, sc, id, speed);
    case Profile::mocap: return std::make_unique<profile_detail::MocapAgent>(c, net, sc, id);
    case Profile::perimeter: break;
  }
  throw InputError("--profile perimeter has no link (the default transport)");
}

}  // namespace perimeter::runtime
