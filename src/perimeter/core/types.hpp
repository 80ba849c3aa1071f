// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

namespace perimeter {

/// A point or vector in the world frame [m] (docs/conventions.md: z up).
using Vec3 = Eigen::Vector3d;

}  // namespace perimeter
