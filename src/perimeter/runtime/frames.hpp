// SPDX-License-Identifier: MIT
// Frames (docs/conventions.md, docs/flying.md). The world frame is ENU:
// x east, y north, z up; bodies are FLU (x forward, y left, z up). Vehicle
// stacks that use NED (x north, y east, z down) and FRD bodies (x forward,
// y right, z down) — PX4 — are reached through these conversions, the same
// ones as ROS 2's px4_ros_com frame_transforms (a rotation of pi about the
// (1, 1, 0)/sqrt(2) axis between ENU and NED, of pi about x between FLU
// and FRD). Each is its own inverse.
#pragma once

#include <Eigen/Geometry>

#include "perimeter/core/types.hpp"

namespace perimeter::runtime::frames {

/// A position or velocity from ENU to NED: (x, y, z) -> (y, x, -z).
inline Vec3 enu_to_ned(const Vec3& v) noexcept { return {v.y(), v.x(), -v.z()}; }
/// NED to ENU (the same map).
inline Vec3 ned_to_enu(const Vec3& v) noexcept { return {v.y(), v.x(), -v.z()}; }
/// A body vector from FLU to FRD: (x, y, z) -> (x, -y, -z).
inline Vec3 flu_to_frd(const Vec3& v) noexcept { return {v.x(), -v.y(), -v.z()}; }
inline Vec3 frd_to_flu(const Vec3& v) noexcept { return {v.x(), -v.y(), -v.z()}; }

/// An attitude, body-to-world: q_enu_flu (FLU body in ENU) to q_ned_frd
/// (FRD body in NED): R_ned_frd = T R_enu_flu B with T the ENU->NED and B
/// the FRD->FLU rotation.
Eigen::Quaterniond enu_flu_to_ned_frd(const Eigen::Quaterniond& q) noexcept;
Eigen::Quaterniond ned_frd_to_enu_flu(const Eigen::Quaterniond& q) noexcept;

/// Yaw [rad]: ENU yaw (from east, counter-clockwise) <-> NED yaw (from
/// north, clockwise): psi_ned = pi/2 - psi_enu, wrapped to (-pi, pi].
double enu_yaw_to_ned(double yaw_enu) noexcept;
double ned_yaw_to_enu(double yaw_ned) noexcept;

}  // namespace perimeter::runtime::frames
