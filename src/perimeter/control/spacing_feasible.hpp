// SPDX-License-Identifier: MIT
// How fast a team can circulate at even spacing (docs/spacing.md, "Near the
// capacity bound"): when L / N < R_i the robot ahead is detected and Def. 3
// multiplies the tangential command by rho_i < 1, so the team circulates at
// rho_i times its command. This evaluates the controller itself, eq. (4)
// with eq. (5)'s modulation, on the team placed evenly along Gamma: no model
// of Def. 6's sectors, the fixed point the spacing law drives the team to.
#pragma once

#include <span>

#include "perimeter/control/controller.hpp"
#include "perimeter/curve/arc_length.hpp"

namespace perimeter::control {

struct EvenSpacingRho {
  double min_rho = 1.0;  ///< the smallest rho_i (eq. (5), Def. 3) of any robot at any offset; 1: nobody slowed
  double gap = 0.0;      ///< L / N [m]
  int slowed = 0;        ///< robots with rho_i < 1 at the offset of min_rho
};

/// Where robot k of the team goes, from a start s_0 on the loop.
enum class EvenPlacement {
  /// at arc length s_0 + k L / N (the spacing law's target while no robot
  /// is slowed to its bound);
  equal_arcs,
  /// at equal chords d (each robot d from the next, d such that the N chords
  /// close the loop): where a team whose every robot is slowed by Def. 3 to
  /// the same rho settles (equal speeds rho_i max_speed need equal rho_i,
  /// and rho_i depends on the distance to the robot ahead).
  equal_chords,
};

/// Robot k of the team (params[k], ids[k]; N = params.size() >= 2) placed
/// along the loop by `placement`, for `offsets` values of s_0 spread over
/// one gap [0, L / N); for each placement every robot's command is computed
/// from the robots within its R_k (Def. 1), and the smallest rho_i is
/// returned. Deterministic; O(N offsets) controller evaluations with a
/// spatial hash (equal_chords: O(N offsets) arc-length bisections more).
EvenSpacingRho even_spacing_rho(const Controller& controller, const curve::ArcLength& arc,
                                std::span<const RobotParams> params, std::span<const RobotId> ids, int offsets = 8,
                                EvenPlacement placement = EvenPlacement::equal_arcs);

}  // namespace perimeter::control
