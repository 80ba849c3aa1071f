// SPDX-License-Identifier: MIT
#include "perimeter/runtime/transport.hpp"

#include "perimeter/runtime/dds_take.hpp"

#include <dds/dds.h>

#include <time.h>

#include <cmath>
#include <map>

#include "geometry_msgs.h"
#include "perimeter/core/error.hpp"
#include "perimeter_msgs.h"

namespace perimeter::runtime {

std::string pose_topic(int id) { return "rt/perimeter/robot_" + std::to_string(id) + "/pose"; }
std::string cmd_topic(int id) { return "rt/perimeter/robot_" + std::to_string(id) + "/cmd_vel"; }
std::string status_topic(int id) { return "rt/perimeter/robot_" + std::to_string(id) + "/status"; }
std::string phase_topic(int id) { return "rt/perimeter/robot_" + std::to_string(id) + "/phase"; }
std::string fleet_command_topic() { return "rt/perimeter/fleet/command"; }
std::string fleet_heartbeat_topic() { return "rt/perimeter/fleet/heartbeat"; }

double system_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

const char* to_string(AgentMode m) noexcept {
  switch (m) {
    case AgentMode::running: return "running";
    case AgentMode::waiting: return "waiting";
    case AgentMode::hover: return "hover";
    case AgentMode::stopping: return "stopping";
  }
  return "?";
}

void to_time(double t, std::int32_t& sec, std::uint32_t& nanosec) noexcept {
  double s = std::floor(t);
  double ns = std::round((t - s) * 1e9);
  if (ns >= 1e9) {
    s += 1;
    ns -= 1e9;
  }
  sec = static_cast<std::int32_t>(s);
  nanosec = static_cast<std::uint32_t>(ns);
}

double from_time(std::int32_t sec, std::uint32_t nanosec) noexcept {
  return static_cast<double>(sec) + static_cast<double>(nanosec) * 1e-9;
}

std::string loopback_config() {
  return "<CycloneDDS><Domain Id=\"any\"><General><Interfaces>"
         "<NetworkInterface address=\"127.0.0.1\"/></Interfaces>"
         "<AllowMulticast>false</AllowMulticast></General>"
         "<Discovery><ParticipantIndex>auto</ParticipantIndex>"
         "<MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>"
         "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>"
         "</Domain></CycloneDDS>";
}

namespace {

/// Pose deadline [ns]: a reader that gets no pose of a robot for this long
/// (wall) has a stale view (DDS reports it as deadline-missed).
constexpr dds_duration_t kPoseDeadline = DDS_MSECS(200);

void check(dds_return_t rc, const char* what) {
  if (rc < 0) throw InputError(std::string("DDS: ") + what + " failed: " + dds_strretcode(rc));
}

enum class Kind { pose, cmd, status, op_cmd, op_heartbeat, phase };

dds_qos_t* make_qos(Kind k) {
  dds_qos_t* q = dds_create_qos();
  switch (k) {
    case Kind::pose:  // fresh data matters more than every sample
      dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_deadline(q, kPoseDeadline);
      break;
    case Kind::cmd:  // the latest command, delivered
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      break;
    case Kind::status:  // latched: a late joiner sees the last status
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
      break;
    case Kind::op_cmd:  // every command delivered, none overwritten by the next
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 32);
      break;
    case Kind::op_heartbeat:
    case Kind::phase:  // state, as the poses: the newest phase matters, not every one
      dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      break;
  }
  return q;
}

const dds_topic_descriptor_t* descriptor(Kind k) {
  switch (k) {
    case Kind::pose: return &geometry_msgs_msg_dds__PoseStamped__desc;
    case Kind::cmd: return &geometry_msgs_msg_dds__TwistStamped__desc;
    case Kind::status: return &perimeter_msgs_msg_dds__RobotStatus__desc;
    case Kind::op_cmd:
    case Kind::op_heartbeat: return &perimeter_msgs_msg_dds__FleetCommand__desc;
    case Kind::phase: return &perimeter_msgs_msg_dds__RobotPhase__desc;
  }
  return nullptr;
}

std::string topic_name(Kind k, int id) {
  switch (k) {
    case Kind::pose: return pose_topic(id);
    case Kind::cmd: return cmd_topic(id);
    case Kind::status: return status_topic(id);
    case Kind::op_cmd: return fleet_command_topic();
    case Kind::op_heartbeat: return fleet_heartbeat_topic();
    case Kind::phase: return phase_topic(id);
  }
  return "";
}

char kWorldFrame[] = "world";
char kEmpty[] = "";

}  // namespace

struct Transport::Impl {
  dds_entity_t participant = 0;
  dds_entity_t waitset = 0;
  std::map<std::pair<Kind, int>, dds_entity_t> topics;
  std::map<std::pair<Kind, int>, dds_entity_t> writers;
  std::map<std::pair<Kind, int>, dds_entity_t> readers;
  std::uint64_t deadline_missed = 0;
  bool secure = false;

  dds_entity_t topic(Kind k, int id) {
    auto& t = topics[{k, id}];
    if (t <= 0) {
      dds_qos_t* q = make_qos(k);
      t = dds_create_topic(participant, descriptor(k), topic_name(k, id).c_str(), q, nullptr);
      dds_delete_qos(q);
      check(t, "create_topic");
    }
    return t;
  }
  void add_writer(Kind k, int id) {
    if (writers.count({k, id})) return;
    dds_qos_t* q = make_qos(k);
    const dds_entity_t w = dds_create_writer(participant, topic(k, id), q, nullptr);
    dds_delete_qos(q);
    check(w, "create_writer");
    writers[{k, id}] = w;
  }
  void add_reader(Kind k, int id) {
    if (readers.count({k, id})) return;
    dds_qos_t* q = make_qos(k);
    const dds_entity_t r = dds_create_reader(participant, topic(k, id), q, nullptr);
    dds_delete_qos(q);
    check(r, "create_reader");
    readers[{k, id}] = r;
    const dds_entity_t cond = dds_create_readcondition(r, DDS_ANY_STATE);
    check(cond, "create_readcondition");
    check(dds_waitset_attach(waitset, cond, r), "waitset_attach");
  }
  dds_entity_t writer(Kind k, int id) {
    auto it = writers.find({k, id});
    if (it == writers.end()) throw InputError("DDS: no writer for " + topic_name(k, id));
    return it->second;
  }
  template <class Sample, class F>
  void take_all(Kind k, F&& f) {
    for (const auto& [key, reader] : readers) {
      if (key.first != k) continue;
      take_samples<Sample>(reader, [&](const Sample& s) { f(key.second, s); });  // dds_take.hpp
    }
  }
};

Transport::Transport(int domain, const std::string& config, const SecurityFiles* security) : impl_(std::make_unique<Impl>()) {
  if (domain < 0 || domain > 232) throw InputError("--domain: expected 0..232, got " + std::to_string(domain));
  const auto d = static_cast<dds_domainid_t>(domain);
  if (!config.empty()) {
    const dds_entity_t dom = dds_create_domain(d, config.c_str());
    // An existing domain in this process (a second Transport) is fine.
    if (dom < 0 && dom != DDS_RETCODE_PRECONDITION_NOT_MET) check(dom, "create_domain");
  }
  if (security == nullptr) {
    impl_->participant = dds_create_participant(d, nullptr, nullptr);
    check(impl_->participant, "create_participant (check CYCLONEDDS_URI)");
  } else {
    dds_qos_t* q = dds_create_qos();
    for (const auto& [name, value] : security->dds_properties()) dds_qset_prop(q, name.c_str(), value.c_str());
    impl_->participant = dds_create_participant(d, q, nullptr);
    dds_delete_qos(q);
    impl_->secure = true;
    if (impl_->participant < 0) {
      // Fail closed: no insecure participant instead.
      throw InputError("DDS Security: DDS refused to create the secure participant of identity '" +
                       security->identity + "' on domain " + std::to_string(domain) + " (" +
                       dds_strretcode(impl_->participant) + "; the DDS log above says why; files: " +
                       security->permissions.parent_path().string() + ")");
    }
  }
  impl_->waitset = dds_create_waitset(impl_->participant);
  check(impl_->waitset, "create_waitset");
}

Transport::~Transport() {
  // A secure participant is left to process exit: Debian's Cyclone DDS
  // 0.10.2 sometimes crashes (SIGSEGV in its gc thread) while deleting one
  // (docs/runtime.md, "Known defect"); peers then see its lease expire.
  if (impl_ && impl_->participant > 0 && !impl_->secure) dds_delete(impl_->participant);
}

void Transport::add_pose_writer(int id) { impl_->add_writer(Kind::pose, id); }
void Transport::add_cmd_writer(int id) { impl_->add_writer(Kind::cmd, id); }
void Transport::add_status_writer(int id) { impl_->add_writer(Kind::status, id); }
void Transport::add_pose_reader(int id) { impl_->add_reader(Kind::pose, id); }
void Transport::add_cmd_reader(int id) { impl_->add_reader(Kind::cmd, id); }
void Transport::add_status_reader(int id) { impl_->add_reader(Kind::status, id); }
void Transport::add_operator_writer() {
  impl_->add_writer(Kind::op_cmd, -1);
  impl_->add_writer(Kind::op_heartbeat, -1);
}
void Transport::add_operator_reader() {
  impl_->add_reader(Kind::op_cmd, -1);
  impl_->add_reader(Kind::op_heartbeat, -1);
}

void Transport::add_phase_writer(int id) { impl_->add_writer(Kind::phase, id); }
void Transport::add_phase_reader(int id) { impl_->add_reader(Kind::phase, id); }

void Transport::publish(const PhaseMsg& m) {
  perimeter_msgs_msg_dds__RobotPhase_ s{};
  to_time(m.stamp, s.header.stamp.sec, s.header.stamp.nanosec);
  s.header.frame_id = kEmpty;
  s.id = m.id;
  s.s = m.s;
  s.length = m.length;
  check(dds_write(impl_->writer(Kind::phase, m.id), &s), "write phase");
}

void Transport::take(std::vector<PhaseMsg>& out) {
  impl_->take_all<perimeter_msgs_msg_dds__RobotPhase_>(Kind::phase, [&](int id, const auto& s) {
    // The topic names the robot: a sample claiming another id is kept under the topic's.
    out.push_back({id, from_time(s.header.stamp.sec, s.header.stamp.nanosec), s.s, s.length});
  });
}

void Transport::publish(const OperatorMsg& m, bool heartbeat) {
  perimeter_msgs_msg_dds__FleetCommand_ s{};
  to_time(m.stamp, s.header.stamp.sec, s.header.stamp.nanosec);
  s.header.frame_id = kEmpty;
  s.target = m.target;
  s.command = m.command;
  s.seq = m.sequence;
  s.source = const_cast<char*>(m.source.c_str());
  check(dds_write(impl_->writer(heartbeat ? Kind::op_heartbeat : Kind::op_cmd, -1), &s), "write fleet command");
}

void Transport::take(std::vector<OperatorMsg>& out, std::uint64_t& heartbeats) {
  impl_->take_all<perimeter_msgs_msg_dds__FleetCommand_>(Kind::op_heartbeat, [&](int, const auto&) { ++heartbeats; });
  impl_->take_all<perimeter_msgs_msg_dds__FleetCommand_>(Kind::op_cmd, [&](int, const auto& s) {
    OperatorMsg m;
    m.target = s.target;
    m.command = s.command;
    m.sequence = s.seq;
    m.stamp = from_time(s.header.stamp.sec, s.header.stamp.nanosec);
    m.source = s.source ? s.source : "";
    out.push_back(std::move(m));
  });
}

std::uint32_t Transport::operator_readers_matched() {
  dds_publication_matched_status_t st{};
  if (dds_get_publication_matched_status(impl_->writer(Kind::op_cmd, -1), &st) != DDS_RETCODE_OK) return 0;
  return st.current_count;
}

bool Transport::wait_operator_acks(double seconds) {
  return dds_wait_for_acks(impl_->writer(Kind::op_cmd, -1), static_cast<dds_duration_t>(seconds * 1e9)) == DDS_RETCODE_OK;
}

void Transport::publish(const PoseMsg& m) {
  geometry_msgs_msg_dds__PoseStamped_ s{};
  to_time(m.stamp, s.header.stamp.sec, s.header.stamp.nanosec);
  s.header.frame_id = kWorldFrame;
  s.pose.position.x = m.position.x();
  s.pose.position.y = m.position.y();
  s.pose.position.z = m.position.z();
  s.pose.orientation.w = m.qw;  // kinematic bodies: identity; quadrotors: the true attitude
  s.pose.orientation.x = m.qx;
  s.pose.orientation.y = m.qy;
  s.pose.orientation.z = m.qz;
  check(dds_write(impl_->writer(Kind::pose, m.id), &s), "write pose");
}

void Transport::publish(const CmdMsg& m) {
  geometry_msgs_msg_dds__TwistStamped_ s{};
  to_time(m.stamp, s.header.stamp.sec, s.header.stamp.nanosec);
  s.header.frame_id = kWorldFrame;
  s.twist.linear.x = m.v.x();
  s.twist.linear.y = m.v.y();
  s.twist.linear.z = m.v.z();
  check(dds_write(impl_->writer(Kind::cmd, m.id), &s), "write cmd_vel");
}

void Transport::publish(const StatusMsg& m) {
  perimeter_msgs_msg_dds__RobotStatus_ s{};
  to_time(m.stamp, s.header.stamp.sec, s.header.stamp.nanosec);
  s.header.frame_id = kEmpty;
  s.id = m.id;
  s.mode = static_cast<std::uint8_t>(m.mode);
  s.own_pose_fresh = m.own_pose_fresh;
  s.detected = m.detected;
  s.stale_neighbours = m.stale_neighbours;
  s.phi = m.phi;
  s.lambda = m.lambda;
  s.rho = m.rho;
  s.alpha1 = m.alpha1;
  s.alpha2 = m.alpha2;
  s.commands = m.commands;
  s.message = const_cast<char*>(m.message.c_str());
  s.modulation_state = m.modulation_state;
  s.flight_state = m.flight_state;
  s.flight_reason = const_cast<char*>(m.flight_reason.c_str());
  s.transitions = m.transitions;
  s.rejected_nan = m.rejected_nan;
  s.rejected_unknown = m.rejected_unknown;
  s.rejected_future = m.rejected_future;
  s.rejected_stale = m.rejected_stale;
  s.clock_offset = m.clock_offset;
  s.reaction = m.reaction;
  s.operator_commands = m.operator_commands;
  check(dds_write(impl_->writer(Kind::status, m.id), &s), "write status");
}

void Transport::take(std::vector<PoseMsg>& out) {
  impl_->take_all<geometry_msgs_msg_dds__PoseStamped_>(Kind::pose, [&](int id, const auto& s) {
    out.push_back({id, from_time(s.header.stamp.sec, s.header.stamp.nanosec),
                   Vec3(s.pose.position.x, s.pose.position.y, s.pose.position.z), s.pose.orientation.w,
                   s.pose.orientation.x, s.pose.orientation.y, s.pose.orientation.z});
  });
}

void Transport::take(std::vector<CmdMsg>& out) {
  impl_->take_all<geometry_msgs_msg_dds__TwistStamped_>(Kind::cmd, [&](int id, const auto& s) {
    out.push_back({id, from_time(s.header.stamp.sec, s.header.stamp.nanosec),
                   Vec3(s.twist.linear.x, s.twist.linear.y, s.twist.linear.z)});
  });
}

void Transport::take(std::vector<StatusMsg>& out) {
  impl_->take_all<perimeter_msgs_msg_dds__RobotStatus_>(Kind::status, [&](int id, const auto& s) {
    StatusMsg m;
    m.id = id;
    m.stamp = from_time(s.header.stamp.sec, s.header.stamp.nanosec);
    m.mode = static_cast<AgentMode>(s.mode);
    m.own_pose_fresh = s.own_pose_fresh;
    m.detected = s.detected;
    m.stale_neighbours = s.stale_neighbours;
    m.phi = s.phi;
    m.lambda = s.lambda;
    m.rho = s.rho;
    m.alpha1 = s.alpha1;
    m.alpha2 = s.alpha2;
    m.commands = s.commands;
    m.message = s.message ? s.message : "";
    m.modulation_state = s.modulation_state;
    m.flight_state = s.flight_state;
    m.flight_reason = s.flight_reason ? s.flight_reason : "";
    m.transitions = s.transitions;
    m.rejected_nan = s.rejected_nan;
    m.rejected_unknown = s.rejected_unknown;
    m.rejected_future = s.rejected_future;
    m.rejected_stale = s.rejected_stale;
    m.clock_offset = s.clock_offset;
    m.reaction = s.reaction;
    m.operator_commands = s.operator_commands;
    out.push_back(std::move(m));
  });
}

void Transport::wait(double seconds) {
  const dds_duration_t timeout = static_cast<dds_duration_t>(std::max(0.0, seconds) * 1e9);
  dds_waitset_wait(impl_->waitset, nullptr, 0, timeout);
}

std::int32_t Transport::participant() const noexcept { return impl_->participant; }

void Transport::attach(std::int32_t reader) {
  const dds_entity_t cond = dds_create_readcondition(reader, DDS_ANY_STATE);
  check(cond, "create_readcondition");
  check(dds_waitset_attach(impl_->waitset, cond, reader), "waitset_attach");
}

std::uint64_t Transport::pose_deadline_missed() {
  for (const auto& [key, reader] : impl_->readers) {
    if (key.first != Kind::pose) continue;
    dds_requested_deadline_missed_status_t st;
    if (dds_get_requested_deadline_missed_status(reader, &st) == DDS_RETCODE_OK) impl_->deadline_missed += st.total_count_change;
  }
  return impl_->deadline_missed;
}

}  // namespace perimeter::runtime
