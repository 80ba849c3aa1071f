// SPDX-License-Identifier: MIT
#include "perimeter/runtime/profiles.hpp"

#include <cctype>
#include <string>

#include "perimeter/core/error.hpp"

namespace perimeter::runtime {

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

const char* to_string(Px4Msgs m) noexcept {
  switch (m) {
    case Px4Msgs::v1_15: return "1.15";
    case Px4Msgs::v1_16: return "1.16";
    case Px4Msgs::v1_18: return "1.18";
  }
  return "?";
}

Px4Msgs parse_px4_msgs(const std::string& text, const std::string& flag) {
  if (text == "1.15") return Px4Msgs::v1_15;
  if (text == "1.16" || text == "1.17") return Px4Msgs::v1_16;
  if (text == "1.18" || text == "main") return Px4Msgs::v1_18;
  throw InputError(flag + " '" + text + "': expected the px4_msgs version the vehicles run: 1.15, 1.16, 1.17, 1.18 or main");
}

const char* px4_status_topic(Px4Msgs m) noexcept {
  switch (m) {
    case Px4Msgs::v1_15: return "fmu/out/vehicle_status";
    case Px4Msgs::v1_16: return "fmu/out/vehicle_status_v1";
    case Px4Msgs::v1_18: return "fmu/out/vehicle_status_v4";
  }
  return "?";
}

const char* px4_ack_topic(Px4Msgs m) noexcept {
  return m == Px4Msgs::v1_18 ? "fmu/out/vehicle_command_ack_v1" : "fmu/out/vehicle_command_ack";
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

}  // namespace perimeter::runtime
