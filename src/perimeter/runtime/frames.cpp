// SPDX-License-Identifier: MIT
#include "perimeter/runtime/frames.hpp"

#include <cmath>
#include <numbers>

namespace perimeter::runtime::frames {

namespace {
// ENU <-> NED: the rotation matrix [[0 1 0] [1 0 0] [0 0 -1]] (a proper
// rotation: pi about (1, 1, 0)/sqrt(2)).
const Eigen::Quaterniond& world_flip() {
  static const Eigen::Quaterniond q(Eigen::AngleAxisd(std::numbers::pi, Vec3(1, 1, 0).normalized()));
  return q;
}
// FLU <-> FRD: pi about x.
const Eigen::Quaterniond& body_flip() {
  static const Eigen::Quaterniond q(Eigen::AngleAxisd(std::numbers::pi, Vec3::UnitX()));
  return q;
}
double wrap(double a) noexcept {
  a = std::remainder(a, 2 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2 * std::numbers::pi : a;
}
}  // namespace

Eigen::Quaterniond enu_flu_to_ned_frd(const Eigen::Quaterniond& q) noexcept {
  return (world_flip() * q * body_flip()).normalized();
}

Eigen::Quaterniond ned_frd_to_enu_flu(const Eigen::Quaterniond& q) noexcept {
  return (world_flip() * q * body_flip()).normalized();  // both flips are involutions
}

double enu_yaw_to_ned(double yaw_enu) noexcept { return wrap(std::numbers::pi / 2 - yaw_enu); }
double ned_yaw_to_enu(double yaw_ned) noexcept { return wrap(std::numbers::pi / 2 - yaw_ned); }

}  // namespace perimeter::runtime::frames
