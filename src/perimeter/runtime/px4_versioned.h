// SPDX-License-Identifier: MIT
// PX4's versioned messages that changed their fields (runtime/CMakeLists.txt):
// px4_v1_16_VehicleStatus_ (MESSAGE_VERSION 1, PX4 1.16 and 1.17, topic
// fmu/out/vehicle_status_v1) and px4_v1_18_VehicleStatus_ (MESSAGE_VERSION 4,
// PX4 1.18 and main, fmu/out/vehicle_status_v4), with their descriptors
// px4_v1_16_VehicleStatus__desc and px4_v1_18_VehicleStatus__desc; the DDS type
// name of each is px4_msgs::msg::dds_::VehicleStatus_, as PX4 publishes it.
#pragma once

#include "px4_msgs.h"  // release/1.15's px4_msgs_msg_dds__VehicleStatus_ first, under its own name

#define px4_msgs_msg_dds__VehicleStatus_ px4_v1_16_VehicleStatus_
#define px4_msgs_msg_dds__VehicleStatus__desc px4_v1_16_VehicleStatus__desc
#include "px4_msgs_v1_16.h"
#undef px4_msgs_msg_dds__VehicleStatus_
#undef px4_msgs_msg_dds__VehicleStatus__desc

#define px4_msgs_msg_dds__VehicleStatus_ px4_v1_18_VehicleStatus_
#define px4_msgs_msg_dds__VehicleStatus__desc px4_v1_18_VehicleStatus__desc
#include "px4_msgs_v1_18.h"
#undef px4_msgs_msg_dds__VehicleStatus_
#undef px4_msgs_msg_dds__VehicleStatus__desc
