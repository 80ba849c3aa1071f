// SPDX-License-Identifier: MIT
// dynamics/: the quadrotor of Sec. 5.1, rotor mixing, the eq. (9) SE(3)
// controller and the eq. (8) command shaping.
#include <Eigen/Geometry>
#include <cmath>
#include <sstream>

#include "common.hpp"
#include "perimeter/core/format.hpp"
#include "perimeter/dynamics/command_shaping.hpp"
#include "perimeter/dynamics/quadrotor.hpp"
#include "perimeter/dynamics/se3_controller.hpp"

namespace perimeter::python {
namespace {

using namespace perimeter::dynamics;

std::string num(double v) { return format::general(v, 17); }  // core/format.hpp

void check_dt(double dt, const char* what) {
  if (!std::isfinite(dt) || !(dt > 0.0)) throw InputError(std::string(what) + ": expected a finite number > 0, got " + num(dt));
}

/// InputError naming `what`.position etc. unless every value of the state is finite.
void check_state(const QuadrotorState& s, const std::string& what) {
  require_finite_values(s.position.data(), 3, what + ".position");
  require_finite_values(s.velocity.data(), 3, what + ".velocity");
  const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> R = s.R;  // numpy's order in the message
  require_finite_values(R.data(), 9, what + ".R");
  require_finite_values(s.Omega.data(), 3, what + ".Omega");
  require_finite_values(s.rotor_thrusts.data(), 4, what + ".rotor_thrusts");
}

void check_desired(const DesiredState& d, const std::string& what) {
  require_finite_values(d.q_d.data(), 3, what + ".q_d");
  require_finite_values(d.qdot_d.data(), 3, what + ".qdot_d");
  require_finite_values(d.qddot_d.data(), 3, what + ".qddot_d");
  require_finite_values(&d.psi_d, 1, what + ".psi_d");
  require_finite_values(d.Omega_d.data(), 3, what + ".Omega_d");
}

ArrayLike zeros(py::ssize_t n) {
  py::array_t<double> a(n);
  std::fill(a.mutable_data(), a.mutable_data() + n, 0.0);
  return ArrayLike{a};
}

ArrayLike identity3() {
  py::array_t<double> a({py::ssize_t{3}, py::ssize_t{3}});
  for (int i = 0; i < 9; ++i) a.mutable_data()[i] = i % 4 == 0 ? 1.0 : 0.0;
  return ArrayLike{a};
}

/// Integrates `state` (a copy) for `duration` with steps of `dt` under
/// constant commands (4,) or one row per step (K, 4). Returns the final state
/// and every state (K + 1 rows) as arrays.
py::tuple integrate(const QuadrotorParams& params, QuadrotorState state, const ArrayLike& rotor_commands, double duration,
                    double dt) {
  params.validate();
  check_state(state, "state");
  check_dt(dt, "dt");
  if (!std::isfinite(duration) || duration < 0.0) {
    throw InputError("duration: expected a finite number >= 0, got " + num(duration));
  }
  const double ratio = duration / dt;
  const double kf = std::round(ratio);
  if (std::abs(kf - ratio) > 1e-9 * std::max(1.0, ratio)) {
    throw InputError("duration: " + num(duration) + " s is not a whole number of steps of dt = " + num(dt) + " s");
  }
  if (kf > 1e9) throw InputError("duration: more than 10^9 steps of dt");
  const auto K = static_cast<std::size_t>(kf);
  const std::string expected = "(4,) or (" + std::to_string(K) + ", 4) (one row per step)";
  const DoubleArray commands = as_array(rotor_commands.obj, "rotor_commands", expected);
  const bool per_step = commands.ndim() == 2;
  if (per_step ? (commands.shape(1) != 4 || static_cast<std::size_t>(commands.shape(0)) != K)
               : (commands.ndim() != 1 || commands.shape(0) != 4)) {
    shape_error("rotor_commands", expected, commands);
  }
  require_finite_values(commands.data(), static_cast<std::size_t>(commands.size()), "rotor_commands");
  const auto T = static_cast<py::ssize_t>(K + 1);
  py::array_t<double> t(T), pos({T, py::ssize_t{3}}), vel({T, py::ssize_t{3}}), R({T, py::ssize_t{3}, py::ssize_t{3}}),
      Om({T, py::ssize_t{3}}), thr({T, py::ssize_t{4}});
  py::array_t<bool> sat(static_cast<py::ssize_t>(K));
  double *pt = t.mutable_data(), *pp = pos.mutable_data(), *pv = vel.mutable_data(), *pR = R.mutable_data(),
         *pO = Om.mutable_data(), *pf = thr.mutable_data();
  bool* ps = sat.mutable_data();
  const double* c = commands.data();
  {
    py::gil_scoped_release nogil;
    auto record = [&](std::size_t k) {
      pt[k] = static_cast<double>(k) * dt;
      for (int i = 0; i < 3; ++i) {
        pp[3 * k + i] = state.position[i];
        pv[3 * k + i] = state.velocity[i];
        pO[3 * k + i] = state.Omega[i];
        for (int j = 0; j < 3; ++j) pR[9 * k + 3 * i + j] = state.R(i, j);
      }
      for (int i = 0; i < 4; ++i) pf[4 * k + i] = state.rotor_thrusts[i];
    };
    record(0);
    for (std::size_t k = 0; k < K; ++k) {
      const double* row = per_step ? c + 4 * k : c;
      const StepStatus s = step(params, state, Vec4(row[0], row[1], row[2], row[3]), dt);
      ps[k] = s.saturated();
      record(k + 1);
    }
  }
  py::dict traj;
  traj["t"] = t;
  traj["position"] = pos;
  traj["velocity"] = vel;
  traj["R"] = R;
  traj["Omega"] = Om;
  traj["rotor_thrusts"] = thr;
  traj["saturated"] = sat;
  return py::make_tuple(state, traj);
}

}  // namespace

void bind_dynamics(py::module_& m) {
  py::enum_<RotorLayout>(m, "RotorLayout", "Rotor positions and spins (see quadrotor.hpp): plus (Sec. 5.1) or x.")
      .value("plus", RotorLayout::plus)
      .value("x", RotorLayout::x);
  py::enum_<MotorLag>(m, "MotorLag", "What tau_m lags: thrust (default) or rotor_speed (RotorPy's model; f = k w^2).")
      .value("thrust", MotorLag::thrust, "tau_m fdot = f_cmd - f")
      .value("rotor_speed", MotorLag::rotor_speed, "tau_m wdot = w_cmd - w with f = k w^2 (k cancels)");
  py::enum_<Allocation>(m, "Allocation", "How a wrench (f, M) becomes rotor commands.")
      .value("unmix", Allocation::unmix, "the exact inverse of mix(); step() clamps each rotor")
      .value("moment_priority", Allocation::moment_priority, "keep M, give up collective thrust (air mode)");

  py::class_<QuadrotorParams> params_class(m, "QuadrotorParams",
                                          "Physical parameters of one quadrotor (Sec. 5.1). Defaults: the Hummingbird preset.");
  def_view(params_class, "J", &QuadrotorParams::J, "inertia, body frame [kg m^2] (3, 3)");
  params_class
      .def(py::init<>())
      .def_static("hummingbird", &QuadrotorParams::hummingbird,
                  "AscTec Hummingbird: RotorPy's physical values (m, J, d, k_m/k_eta, tau_m, f_max), but the plus\n"
                  "layout and thrust lag; RotorPy flies the x frame with rotor-speed lag: set layout = RotorLayout.x\n"
                  "and lag = MotorLag.rotor_speed to match it (docs/conventions.md).")
      .def_static("crazyflie", &QuadrotorParams::crazyflie,
                  "Bitcraze Crazyflie 2.x: RotorPy's physical values (m, J, d, k_m/k_eta, tau_m, f_max), but the plus\n"
                  "layout and thrust lag; RotorPy flies the x frame with rotor-speed lag: set layout = RotorLayout.x\n"
                  "and lag = MotorLag.rotor_speed to match it (docs/conventions.md).")
      .def_readwrite("mass", &QuadrotorParams::mass, "m [kg]")
      .def_readwrite("d", &QuadrotorParams::d, "centre of mass to rotor axis [m]")
      .def_readwrite("c", &QuadrotorParams::c, "yaw moment per unit thrust k_m / k_f [m]")
      .def_readwrite("tau_m", &QuadrotorParams::tau_m, "rotor time constant [s] (of thrust or rotor speed: lag); 0: instant")
      .def_readwrite("f_max", &QuadrotorParams::f_max, "maximum thrust of one rotor [N]")
      .def_readwrite("g", &QuadrotorParams::g, "gravitational acceleration [m/s^2]")
      .def_readwrite("linear_drag", &QuadrotorParams::linear_drag, "F = -linear_drag v [N s/m]")
      .def_readwrite("layout", &QuadrotorParams::layout, "RotorLayout.plus or .x (docs/conventions.md)")
      .def_readwrite("lag", &QuadrotorParams::lag, "MotorLag.thrust (default) or .rotor_speed: what tau_m lags")
      .def("validate", &QuadrotorParams::validate, "Raises InputError naming the offending field.")
      .def("hover_thrust", &QuadrotorParams::hover_thrust, "m g / 4 [N]: one rotor's hover thrust.");

  py::class_<QuadrotorState> state_class(
      m, "QuadrotorState",
      "What evolves: world-frame position and velocity, body-to-world R, body rates Omega,\n"
      "the rotors' actual thrusts. The array attributes are writable views: state.position[2] = 1\n"
      "changes the state (assigning a whole array works too). Non-finite values raise InputError\n"
      "naming the argument, here and in step, integrate and Se3Controller.compute.");
  def_view(state_class, "position", &QuadrotorState::position, "q [m] (3,)");
  def_view(state_class, "velocity", &QuadrotorState::velocity, "qdot [m/s] (3,)");
  def_view(state_class, "R", &QuadrotorState::R, "body to world rotation (3, 3), columns b1 b2 b3");
  def_view(state_class, "Omega", &QuadrotorState::Omega, "body angular velocity [rad/s] (3,)");
  def_view(state_class, "rotor_thrusts", &QuadrotorState::rotor_thrusts, "actual thrust of rotors 1..4 [N] (4,)");
  state_class
      .def(py::init([](const ArrayLike& position, const ArrayLike& velocity, const ArrayLike& R, const ArrayLike& Omega,
                       const ArrayLike& rotor_thrusts) {
             return QuadrotorState{as_vec3(position, "position"), as_vec3(velocity, "velocity"), as_fixed<Mat3>(R, "R"),
                                   as_vec3(Omega, "Omega"), as_fixed<Vec4>(rotor_thrusts, "rotor_thrusts")};
           }),
           py::arg("position") = zeros(3), py::arg("velocity") = zeros(3), py::arg("R") = identity3(),
           py::arg("Omega") = zeros(3), py::arg("rotor_thrusts") = zeros(4))
      .def_property(
          "quaternion",
          [](const QuadrotorState& s) {
            Eigen::Quaterniond q(s.R);
            q.normalize();
            if (q.w() < 0.0) q.coeffs() *= -1.0;  // one of q, -q: w >= 0
            py::array_t<double> a(4);
            for (int i = 0; i < 4; ++i) a.mutable_data()[i] = q.coeffs()[i];
            return a;
          },
          [](QuadrotorState& s, const ArrayLike& v) {
            const Vec4 c = as_fixed<Vec4>(v, "quaternion");
            const double n = c.norm();
            if (!(n > 1e-12)) throw InputError("quaternion: expected a non-zero (x, y, z, w), got norm " + num(n));
            s.R = Eigen::Quaterniond(c[3] / n, c[0] / n, c[1] / n, c[2] / n).toRotationMatrix();
          },
          "The attitude R as a unit quaternion (x, y, z, w), scalar LAST (RotorPy's state['q'], scipy's\n"
          "Rotation.as_quat), w >= 0 -- a copy: assign a (4,) array to set R (normalised), e.g.\n"
          "state.quaternion = rotorpy_state['q'].")
      .def("copy", [](const QuadrotorState& s) { return s; })
      .def("__repr__", [](const QuadrotorState& s) {
        return "QuadrotorState(position=[" + num(s.position.x()) + ", " + num(s.position.y()) + ", " +
               num(s.position.z()) + "], velocity=[" + num(s.velocity.x()) + ", " + num(s.velocity.y()) + ", " +
               num(s.velocity.z()) + "], ...)";
      });

  py::class_<Wrench> wrench(m, "Wrench", "Collective thrust f [N] along b3 and body moments M [N m].");
  wrench.def(py::init([](double f, const ArrayLike& M) { return Wrench{f, as_vec3(M, "M")}; }), py::arg("f") = 0.0,
             py::arg("M") = zeros(3))
      .def_readwrite("f", &Wrench::f);
  def_view(wrench, "M", &Wrench::M, "body moments [N m] (3,)");

  py::class_<StepStatus>(m, "StepStatus", "Which rotor commands step() clamped: bit i for rotor i + 1.")
      .def_readonly("clamped_low", &StepStatus::clamped_low)
      .def_readonly("clamped_high", &StepStatus::clamped_high)
      .def("saturated", &StepStatus::saturated);

  m.def(
      "hover_state",
      [](const QuadrotorParams& p, const ArrayLike& position) {
        p.validate();
        return hover_state(p, as_vec3(position, "position"));
      },
      py::arg("params"), py::arg("position"),
        "At rest at `position`, level, rotors at the hover thrust.");
  m.def(
      "hat", [](const ArrayLike& x) { return hat(as_vec3(x, "x")); }, py::arg("x"), "hat(x) y = x cross y (3, 3).");
  m.def(
      "vee", [](const ArrayLike& A) { return vee(as_fixed<Mat3>(A, "A")); }, py::arg("A"), "Inverse of hat for a skew-symmetric A.");
  m.def("mixer_matrix", &mixer_matrix, py::arg("params"), "The 4x4 matrix of Sec. 5.1 for params.layout.");
  m.def(
      "mix", [](const QuadrotorParams& p, const ArrayLike& f) { return mix(p, as_fixed<Vec4>(f, "rotor_thrusts")); },
      py::arg("params"), py::arg("rotor_thrusts"), "[f M] = mixer_matrix [f1..f4] (Sec. 5.1): a Wrench.");
  m.def(
      "unmix",
      [](const QuadrotorParams& p, double f, const ArrayLike& M) {
        require_finite_values(&f, 1, "f");
        return unmix(p, f, as_vec3(M, "M"));
      },
      py::arg("params"), py::arg("f"), py::arg("M"),
        "Exact inverse of mix: the rotor thrusts (4,) for (f, M), unsaturated.");
  m.def(
      "allocate",
      [](const QuadrotorParams& p, double f, const ArrayLike& M, Allocation mode) {
        require_finite_values(&f, 1, "f");
        return allocate(p, f, as_vec3(M, "M"), mode);
      },
      py::arg("params"), py::arg("f"), py::arg("M"), py::arg("mode") = Allocation::unmix,
        "Rotor commands (4,) for the wrench (f, M) (see Allocation).");
  m.def(
      "step",
      [](const QuadrotorParams& p, QuadrotorState& state, const ArrayLike& commands, double dt) {
        p.validate();
        check_state(state, "state");
        check_dt(dt, "dt");
        return step(p, state, as_fixed<Vec4>(commands, "rotor_commands"), dt);
      },
      py::arg("params"), py::arg("state"), py::arg("rotor_commands"), py::arg("dt"),
      "Advances `state` IN PLACE by dt [s] under rotor thrust commands [N] (4,): clamp to [0, f_max],\n"
      "the exact first-order rotor lag at the RK4 stage times, one RK4 step of the rigid body,\n"
      "re-orthonormalised R. Returns StepStatus. Conventions: docs/conventions.md.");
  m.def("integrate", &integrate, py::arg("params"), py::arg("state"), py::arg("rotor_commands"), py::arg("duration"),
        py::arg("dt") = 1e-3,
        "Flies a copy of `state` for `duration` [s] in steps of dt [s] (default 1 ms) under rotor commands\n"
        "(4,) held constant or (K, 4), one row per step. Returns (final QuadrotorState, dict of arrays t,\n"
        "position, velocity, R, Omega, rotor_thrusts with K + 1 rows, saturated with K).");

  py::class_<Se3ControllerParams>(m, "Se3ControllerParams", "Gains of eq. (9).")
      .def(py::init([](double k_q, double k_v, double k_R, double k_Omega) {
             return Se3ControllerParams{k_q, k_v, k_R, k_Omega};
           }),
           py::arg("k_q") = 8.0, py::arg("k_v") = 3.6, py::arg("k_R") = 3.55046875, py::arg("k_Omega") = 0.13927)
      .def_static("hummingbird", &Se3ControllerParams::hummingbird)
      .def_static("crazyflie", &Se3ControllerParams::crazyflie)
      .def_readwrite("k_q", &Se3ControllerParams::k_q, "position gain [N/m]")
      .def_readwrite("k_v", &Se3ControllerParams::k_v, "velocity gain [N s/m]")
      .def_readwrite("k_R", &Se3ControllerParams::k_R, "attitude gain [N m]")
      .def_readwrite("k_Omega", &Se3ControllerParams::k_Omega, "angular-rate gain [N m s/rad]")
      .def("validate", &Se3ControllerParams::validate);

  py::class_<Se3GainDesign>(m, "Se3GainDesign", "Closed-loop targets from which design_gains() derives the gains.")
      .def(py::init([](double omega_q, double zeta_q, double omega_R, double zeta_R) {
             return Se3GainDesign{omega_q, zeta_q, omega_R, zeta_R};
           }),
           py::arg("omega_q") = 4.0, py::arg("zeta_q") = 0.9, py::arg("omega_R") = 25.0, py::arg("zeta_R") = 0.9)
      .def_static("hummingbird", &Se3GainDesign::hummingbird)
      .def_static("crazyflie", &Se3GainDesign::crazyflie)
      .def_readwrite("omega_q", &Se3GainDesign::omega_q)
      .def_readwrite("zeta_q", &Se3GainDesign::zeta_q)
      .def_readwrite("omega_R", &Se3GainDesign::omega_R)
      .def_readwrite("zeta_R", &Se3GainDesign::zeta_R);
  m.def("design_gains", &design_gains, py::arg("vehicle"), py::arg("design"), "Gains of eq. (9) for `vehicle`.");

  py::class_<DesiredState> desired(m, "DesiredState",
                                   "The flat outputs the SE(3) controller tracks (eq. (7), (8)), world frame.");
  desired
      .def(py::init([](const ArrayLike& q_d, const ArrayLike& qdot_d, const ArrayLike& qddot_d, double psi_d,
                       const ArrayLike& Omega_d) {
             require_finite_values(&psi_d, 1, "psi_d");
             return DesiredState{as_vec3(q_d, "q_d"), as_vec3(qdot_d, "qdot_d"), as_vec3(qddot_d, "qddot_d"), psi_d,
                                 as_vec3(Omega_d, "Omega_d")};
           }),
           py::arg("q_d") = zeros(3), py::arg("qdot_d") = zeros(3), py::arg("qddot_d") = zeros(3), py::arg("psi_d") = 0.0,
           py::arg("Omega_d") = zeros(3))
      .def_readwrite("psi_d", &DesiredState::psi_d, "yaw [rad]");
  def_view(desired, "q_d", &DesiredState::q_d, "[m] (3,)");
  def_view(desired, "qdot_d", &DesiredState::qdot_d, "[m/s] (3,)");
  def_view(desired, "qddot_d", &DesiredState::qddot_d, "[m/s^2] (3,)");
  def_view(desired, "Omega_d", &DesiredState::Omega_d, "desired body angular velocity [rad/s] (3,)");

  py::class_<Se3Output>(m, "Se3Output", "Output of eq. (9).")
      .def_readonly("f", &Se3Output::f, "collective thrust [N]")
      .def_readonly("M", &Se3Output::M, "body moments [N m]")
      .def_readonly("R_d", &Se3Output::R_d, "desired attitude [r1 r2 r3]")
      .def_readonly("e_R", &Se3Output::e_R, "attitude error")
      .def_readonly("e_Omega", &Se3Output::e_Omega, "angular-rate error [rad/s]")
      .def_readonly("F", &Se3Output::F, "desired force vector [N]")
      .def_readonly("status", &Se3Output::status, "Se3Status bits: 1 zero force, 2 yaw singular, 4 inverted");

  py::class_<Se3Controller>(m, "Se3Controller",
                            "The on-board geometric controller of Sec. 5.1, eq. (9) (Lee, Leok, McClamroch 2010).\n"
                            "Se3Controller(vehicle, gains): vehicle is the controller's model (m, g, J).")
      .def(py::init<const QuadrotorParams&, const Se3ControllerParams&>(),
           py::arg("vehicle") = QuadrotorParams::hummingbird(), py::arg("gains") = Se3ControllerParams::hummingbird())
      .def(
          "compute",
          [](const Se3Controller& c, const QuadrotorState& s, const DesiredState& d) {
            check_state(s, "state");
            check_desired(d, "desired");
            Se3Output out;
            c.compute(s, d, out);
            return out;
          },
          py::arg("state"), py::arg("desired"), "f, M, R_d, e_R, e_Omega, F for a state and a desired state.")
      .def("rotor_commands", &Se3Controller::rotor_commands, py::arg("out"), py::arg("mode") = Allocation::unmix,
           "Rotor commands (4,) for (out.f, out.M).")
      .def_property_readonly("vehicle", &Se3Controller::vehicle)
      .def_property_readonly("gains", &Se3Controller::gains);
  m.def(
      "attitude_error",
      [](const ArrayLike& R, const ArrayLike& R_d) {
        bool inverted = false;
        const Vec3 e = attitude_error(as_fixed<Mat3>(R, "R"), as_fixed<Mat3>(R_d, "R_d"), inverted);
        return py::make_tuple(e, inverted);
      },
      py::arg("R"), py::arg("R_d"), "(e_R, inverted): e_R = (R_d^T R - R^T R_d)^vee / (2 sqrt(1 + tr(R_d^T R))).");

  py::class_<CommandShapingState> shaping(m, "CommandShapingState", "What eq. (8) remembers between two updates.");
  shaping.def(py::init([](const ArrayLike& q_prev, const ArrayLike& u_prev) {
                return CommandShapingState{as_vec3(q_prev, "q_prev"), as_vec3(u_prev, "u_prev")};
              }),
              py::arg("q_prev") = zeros(3), py::arg("u_prev") = zeros(3));
  def_view(shaping, "q_prev", &CommandShapingState::q_prev, "q_d of the last update [m] (3,)");
  def_view(shaping, "u_prev", &CommandShapingState::u_prev, "u of the last update [m/s] (3,)");
  m.def(
      "make_command_shaping_state", [](const ArrayLike& q0) { return make_command_shaping_state(as_vec3(q0, "q0")); },
      py::arg("q0"), "The state of eq. (8) before the first command: at q0, u_prev = 0.");
  m.def(
      "shape_command",
      [](CommandShapingState& s, const ArrayLike& u, double dt) {
        check_dt(dt, "dt");
        return shape_command(s, as_vec3(u, "u_t"), dt);
      },
      py::arg("state"), py::arg("u_t"), py::arg("dt"),
      "eq. (8): q_d = q_prev + u dt, qdot_d = u, qddot_d = (u - u_prev) / dt; advances `state` in place.");
}

}  // namespace perimeter::python
