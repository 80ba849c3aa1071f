// SPDX-License-Identifier: MIT
// 03: a curve of your own. Gamma = {alpha1 = 0} ∩ {alpha2 = 0} (eq. (3))
// with alpha1 and Phi given as expressions in x and y (alpha2 = sigma z - Phi,
// eq. (2)), compiled once to a tape with exact derivatives. Then one robot
// alone on it, flown by a hand-written zero-order-hold loop
// q <- q + dt v: with no neighbour, V = alpha1^2 + alpha2^2 decreases
// (Lemma 1) and the robot settles on Gamma and circulates along it (Lemma 3:
// t != 0 there). Links perimeter::control only (perimeter/testing/ is
// header-only: the lemmas' invariants, to check a curve of your own).
//
// The ellipse x^2/4 + y^2 = 1 lifted onto the surface z = 0.5 sin(x) + 0.2 y.
// At q = (1, 0.5, 0.2), by hand:
//   alpha1 = 1/4 + 1/4 - 1 = -0.5,        grad alpha1 = (x/2, 2y, 0) = (0.5, 1, 0)
//   alpha2 = 0.2 - 0.5 sin 1 - 0.1,       grad alpha2 = (-0.5 cos 1, -0.2, 1)
//   t = grad alpha1 x grad alpha2 = (1, -0.5, 0.5 cos 1 - 0.1)
#include <cstdio>
#include <exception>

#include "perimeter/control/controller.hpp"
#include "perimeter/curve/curve.hpp"
#include "perimeter/curve/expression_function.hpp"
#include "perimeter/testing/invariants.hpp"

using perimeter::Vec3;
namespace control = perimeter::control;
namespace curve = perimeter::curve;

int main() {
  try {
    // Throws on an expression that does not parse, or that uses z.
    const curve::Curve gamma(curve::make_expression_function("x^2/4 + y^2 - 1"),
                             curve::make_expression_function("0.5*sin(x) + 0.2*y"), /*sigma=*/1.0);

    const Vec3 q0(1.0, 0.5, 0.2);
    const curve::CurveSample s = gamma.evaluate(q0);
    std::printf("alpha1 %.17g\nalpha2 %.17g\n", s.alpha1, s.alpha2);
    std::printf("grad_alpha1 %.17g %.17g %.17g\n", s.grad_alpha1.x(), s.grad_alpha1.y(), s.grad_alpha1.z());
    std::printf("grad_alpha2 %.17g %.17g %.17g\n", s.grad_alpha2.x(), s.grad_alpha2.y(), s.grad_alpha2.z());
    std::printf("tangent %.17g %.17g %.17g\n", s.tangent.x(), s.tangent.y(), s.tangent.z());

    control::TeamParams team;  // r~ 0.6, eps 0.1, v_max 0.2, clip (the defaults)
    const control::Controller controller(gamma, team);
    const control::RobotParams self;  // r_i 0.3, R_i 1.4

    // One robot, no neighbour: phi = lambda = rho = 1 in eq. (4).
    control::ControlOutput out;
    controller.compute(q0, 0, self, {}, {}, out);
    std::printf("u %.17g %.17g %.17g\n", out.u.x(), out.u.y(), out.u.z());
    std::printf("v %.17g %.17g %.17g\n", out.v.x(), out.v.y(), out.v.z());

    // 90 s at 50 Hz, the command held over each step (eq. (1), zero-order
    // hold). Lemma 1 is about continuous time: dV/dt <= 0. With the hold,
    // V falls step after step until the robot reaches Gamma to within what
    // steps of v_max dt = 4 mm along a curved path allow (V ~ 1e-7 to 1e-6).
    const double dt = 0.02;
    const double tolerance = 1e-4;  // the scenarios' convergence_tolerance
    Vec3 q = q0;
    double previous_V = 0.0, late_max_V = 0.0, max_rate = -1e300;
    int increases = 0;  // steps at which V grew while above the tolerance
    for (int k = 0; k <= 4500; ++k) {
      controller.compute(q, 0, self, {}, {}, out);
      const double V = out.alpha1 * out.alpha1 + out.alpha2 * out.alpha2;  // Lemma 1
      // dV/dt = grad V . u at q, the statement of Lemma 1 itself (<= 0).
      const double rate = perimeter::testing::lyapunov_rate(gamma, q, out.u);
      if (rate > max_rate) max_rate = rate;
      if (k > 0 && previous_V > tolerance && V > previous_V) ++increases;
      if (k * dt >= 60.0 && V > late_max_V) late_max_V = V;
      if (k % 500 == 0) std::printf("t %.17g V %.17g speed %.17g\n", k * dt, V, out.speed);
      previous_V = V;
      q += dt * out.v;
    }
    std::printf("max_dV_dt %.17g\n", max_rate);
    std::printf("increases_above_tolerance %d\n", increases);
    std::printf("max_V_after_60s %.17g\n", late_max_V);
    std::printf("final %.17g %.17g %.17g\n", q.x(), q.y(), q.z());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  return 0;
}
