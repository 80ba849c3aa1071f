// SPDX-License-Identifier: MIT
// 01: one control step. A robot's own position and the positions (and ids)
// of the robots it sees in, a velocity command out: control::Controller,
// the whole on-board part of the paper (eq. (4), Defs 1-6, eq. (5), the
// velocity limit of Sec. 5.2). Links perimeter::control only.
//
// The team is tests/reference/paper_0 (ten robots packed near the paper's
// curve, so that emergency stops and priorities are all in play). Each robot
// is handed every other robot; the controller keeps those within its own R_i
// (Def. 1). The printed CSV is what `perimeter control` prints for
// paper_0.positions.csv, and matches tests/reference/paper_0.expected.csv, an
// independent implementation of the paper.
#include <array>
#include <cstdio>
#include <vector>

#include "perimeter/control/controller.hpp"
#include "perimeter/curve/curve.hpp"

using perimeter::Vec3;
namespace control = perimeter::control;

int main() {
  // The paper's curve of Sec. 5.3: alpha1 = 0.3 x^4 - 0.03 x^2 y^2 + 0.3 y^4 - 1,
  // alpha2 = z + 0.5 (x^2 + y^2) + 1.
  const perimeter::curve::Curve curve = perimeter::curve::make_paper_curve();

  control::TeamParams team;
  team.augmented_radius = 0.61;  // r~ [m] (Def. 2)
  team.epsilon = 0.1;            // eps [m] (Defs 3-4)
  team.v_max = 0.25;             // [m/s]
  team.saturation = control::Saturation::clip;
  const control::Controller controller(curve, team);  // throws perimeter::InputError on bad parameters

  control::RobotParams self;  // every robot here: r_i = 0.3 m, R_i = 1.4 m
  self.radius = 0.3;
  self.sensing_radius = 1.4;

  const std::array<Vec3, 10> q = {
      Vec3(2.386242, -0.020038, -1.354524), Vec3(2.110525, -1.260962, -1.14388),
      Vec3(2.340103, 1.229831, -2.669395),  Vec3(1.221389, -0.265127, -1.231823),
      Vec3(1.917914, 1.361942, -2.101854),  Vec3(0.418059, 0.396505, -2.785129),
      Vec3(2.579472, 0.673992, -1.535442),  Vec3(0.876293, 1.894513, -1.292382),
      Vec3(2.402181, -0.899301, -2.059902), Vec3(-0.242306, -1.044558, -1.670512)};

  std::printf("id,ux,uy,uz,phi,lambda,rho,vx,vy,vz\n");
  std::vector<Vec3> others;
  std::vector<control::RobotId> other_ids;
  std::vector<control::NeighbourReport> reports;
  for (int i = 0; i < static_cast<int>(q.size()); ++i) {
    others.clear();
    other_ids.clear();
    for (int j = 0; j < static_cast<int>(q.size()); ++j) {
      if (j == i) continue;
      others.push_back(q[j]);
      other_ids.push_back(j);
    }
    reports.assign(others.size(), {});
    control::ControlOutput out;
    controller.compute(q[i], i, self, others, other_ids, out, reports);  // const noexcept, no allocation
    std::printf("%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", i, out.u.x(), out.u.y(), out.u.z(),
                out.phi, out.lambda, out.rho, out.v.x(), out.v.y(), out.v.z());
    if (i == 3) {  // what robot 3 made of its neighbours (comment lines, after its row)
      for (std::size_t k = 0; k < others.size(); ++k) {
        const control::NeighbourReport& r = reports[k];
        if (!r.detected) continue;
        std::printf("# robot 3 sees %d at %.4f m: delta %.4f, delta* %.4f, yields on phi/lambda/rho: %d/%d/%d\n",
                    other_ids[k], r.distance, r.delta, r.delta_star, r.priority_phi, r.priority_lambda,
                    r.priority_rho);
      }
      std::printf("# robot 3: %d detected, theta %.4f, |v| %.4f m/s, %s\n", out.detected, out.theta, out.speed,
                  out.state == control::ModulationState::emergency  ? "emergency stop"
                  : out.state == control::ModulationState::yielding ? "yielding"
                                                                    : "free");
    }
  }
  return 0;
}
