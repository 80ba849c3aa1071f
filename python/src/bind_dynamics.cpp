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

/// `f` applied to every element of a numeric array-like of any shape (a
/// Python float for a scalar), finite values only (naming `what`).
template <class F>
py::object map_array(const ArrayLike& in, const char* what, F f) {
  if (!py::isinstance(in.obj, numpy_type("ndarray")) && !py::isinstance<py::list>(in.obj) &&
      !py::isinstance<py::tuple>(in.obj)) {
    return py::float_(f(as_real(in.obj, what, true)));
  }
  const DoubleArray a = as_array(in.obj, what, "(...)");
  require_finite_values(a.data(), static_cast<std::size_t>(a.size()), what);
  DoubleArray out(std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim()));
  for (py::ssize_t i = 0; i < a.size(); ++i) out.mutable_data()[i] = f(a.data()[i]);
  return std::move(out);
}

/// What rotor commands are: "thrust" [N] or "rotor_speed" [rad/s] (f = k_eta w^2).
bool commands_are_speeds(const std::string& command) {
  if (command == "thrust") return false;
  if (command == "rotor_speed") return true;
  throw InputError("command: expected 'thrust' or 'rotor_speed', got '" + command + "'");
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
py::tuple integrate(const QuadrotorParams& params, QuadrotorState state, const ArrayLike& rotor_commands,
                    const Real& duration_in, const Real& dt_in, const std::string& command) {
  const double duration = as_real(duration_in, "duration"), dt = as_real(dt_in, "dt");
  const bool speeds = commands_are_speeds(command);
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
  DoubleArray commands = as_array(rotor_commands.obj, "rotor_commands", expected);
  const bool per_step = commands.ndim() == 2;
  if (per_step ? (commands.shape(1) != 4 || static_cast<std::size_t>(commands.shape(0)) != K)
               : (commands.ndim() != 1 || commands.shape(0) != 4)) {
    shape_error("rotor_commands", expected, commands);
  }
  require_finite_values(commands.data(), static_cast<std::size_t>(commands.size()), "rotor_commands");
  if (speeds) {  // rotor speeds [rad/s] -> thrusts f = k_eta w^2 (negative speeds: 0)
    DoubleArray f(std::vector<py::ssize_t>(commands.shape(), commands.shape() + commands.ndim()));
    for (py::ssize_t i = 0; i < commands.size(); ++i) {
      const double w = std::max(commands.data()[i], 0.0);
      f.mutable_data()[i] = params.k_eta * w * w;
    }
    commands = f;
  }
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
  py::array_t<double> spd({T, py::ssize_t{4}});
  for (py::ssize_t i = 0; i < 4 * T; ++i) spd.mutable_data()[i] = std::sqrt(std::max(thr.data()[i], 0.0) / params.k_eta);
  traj["rotor_speeds"] = spd;
  traj["saturated"] = sat;
  return py::make_tuple(state, traj);
}

}  // namespace

void bind_dynamics(py::module_& m) {
  py::enum_<RotorLayout>(m, "RotorLayout",
                         "Rotor positions and spins (docs/conventions.md): plus (Sec. 5.1), x, or custom (set_rotors).")
      .value("plus", RotorLayout::plus)
      .value("x", RotorLayout::x)
      .value("custom", RotorLayout::custom, "the rotors of QuadrotorParams.set_rotors (any positions and yaw directions)");
  py::enum_<MotorLag>(m, "MotorLag", "What tau_m lags: thrust (default) or rotor_speed (RotorPy's model; f = k w^2).")
      .value("thrust", MotorLag::thrust, "tau_m fdot = f_cmd - f")
      .value("rotor_speed", MotorLag::rotor_speed, "tau_m wdot = w_cmd - w with f = k_eta w^2 (k_eta cancels)");
  py::enum_<Allocation>(m, "Allocation", "How a wrench (f, M) becomes rotor commands.")
      .value("unmix", Allocation::unmix, "the exact inverse of mix(); step() clamps each rotor")
      .value("moment_priority", Allocation::moment_priority, "keep M, give up collective thrust (air mode)");

  py::class_<QuadrotorParams> params_class(m, "QuadrotorParams",
                                          "Physical parameters of one quadrotor (Sec. 5.1). Defaults: the Hummingbird preset.");
  def_view(params_class, "J", &QuadrotorParams::J, "inertia, body frame [kg m^2] (3, 3)");
  def_real(params_class, "mass", &QuadrotorParams::mass, "m [kg]");
  def_real(params_class, "d", &QuadrotorParams::d, "centre of mass to rotor axis [m] (plus and x layouts)");
  def_real(params_class, "c", &QuadrotorParams::c, "yaw moment per unit thrust k_m / k_eta [m]");
  def_real(params_class, "tau_m", &QuadrotorParams::tau_m,
           "rotor time constant [s] (of thrust or rotor speed: lag); 0: instant");
  def_real(params_class, "f_max", &QuadrotorParams::f_max, "maximum thrust of one rotor [N] (= k_eta rotor_speed_max^2)");
  def_real(params_class, "g", &QuadrotorParams::g, "gravitational acceleration [m/s^2]");
  def_real(params_class, "linear_drag", &QuadrotorParams::linear_drag, "F = -linear_drag v [N s/m]");
  def_real(params_class, "k_eta", &QuadrotorParams::k_eta,
           "thrust coefficient [N/(rad/s)^2]: f = k_eta omega^2 (RotorPy's k_eta); only for rotor speeds in and out");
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
      .def_readwrite("layout", &QuadrotorParams::layout,
                     "RotorLayout.plus, .x (docs/conventions.md) or .custom (set by set_rotors)")
      .def_readwrite("lag", &QuadrotorParams::lag, "MotorLag.thrust (default) or .rotor_speed: what tau_m lags")
      .def_static("crazyflie_rotorpy", &QuadrotorParams::crazyflie_rotorpy,
                  "RotorPy's Crazyflie as RotorPy flies it (crazyflie_params.py, aero off): crazyflie()'s values\n"
                  "with RotorPy's rotors (layout = RotorLayout.custom: r1 (+,+), r2 (+,-), r3 (-,-), r4 (-,+) at\n"
                  "d = 0.043 m, rotor_directions [1, -1, 1, -1]), k_eta = 2.3e-8 and the lag on rotor speed\n"
                  "(tau_m = 0.072 s). Rotor i is RotorPy's rotor i; omega = sqrt(f / k_eta).")
      .def_static("hummingbird_rotorpy", &QuadrotorParams::hummingbird_rotorpy,
                  "RotorPy's Hummingbird as RotorPy flies it (hummingbird_params.py, aero off): RotorPy's x-frame\n"
                  "rotors and directions, k_eta = 5.57e-6, rotor-speed lag (tau_m = 0.005 s).")
      .def_property(
          "k_m", [](const QuadrotorParams& p) { return p.c * p.k_eta; },
          [](QuadrotorParams& p, const Real& v) { p.c = as_real(v, "QuadrotorParams.k_m", true) / p.k_eta; },
          "yaw moment coefficient [N m/(rad/s)^2] = c k_eta (setting it sets c = k_m / k_eta)")
      .def_property(
          "rotor_speed_max", [](const QuadrotorParams& p) { return std::sqrt(p.f_max / p.k_eta); },
          [](QuadrotorParams& p, const Real& v) {
            const double w = as_real(v, "QuadrotorParams.rotor_speed_max", true);
            p.f_max = p.k_eta * w * w;
          },
          "maximum rotor speed [rad/s] = sqrt(f_max / k_eta) (setting it sets f_max = k_eta w^2)")
      .def_property_readonly(
          "rotor_positions", [](const QuadrotorParams& p) { return Eigen::Matrix<double, 4, 3>(rotor_geometry(p).positions); },
          "(4, 3) body-frame positions of rotors 1..4 [m] for the current layout (a copy; set_rotors changes them)")
      .def_property_readonly(
          "rotor_directions", [](const QuadrotorParams& p) { return Vec4(rotor_geometry(p).directions); },
          "(4,) yaw direction of each rotor: its reaction yaw moment is rotor_directions[i] c f_i\n"
          "(+1: spins clockwise seen from above; RotorPy's quad_params['rotor_directions'])")
      .def(
          "set_rotors",
          [](QuadrotorParams& p, const ArrayLike& positions, const ArrayLike& directions) {
            const DoubleArray a = as_array(positions.obj, "positions", "(4, 3) or (4, 2)");
            if (a.ndim() != 2 || a.shape(0) != 4 || (a.shape(1) != 3 && a.shape(1) != 2)) {
              shape_error("positions", "(4, 3) or (4, 2)", a);
            }
            const auto cols = static_cast<int>(a.shape(1));
            require_finite_values(a.data(), static_cast<std::size_t>(4 * cols), "positions");
            QuadrotorParams q = p;
            q.layout = RotorLayout::custom;
            q.rotors.positions.setZero();
            for (int i = 0; i < 4; ++i)
              for (int k = 0; k < cols; ++k) q.rotors.positions(i, k) = a.data()[i * cols + k];
            q.rotors.directions = as_fixed<Vec4>(directions, "directions");
            for (int i = 0; i < 4; ++i) {
              const double d = q.rotors.directions(i);
              if (d != 1.0 && d != -1.0) {
                throw InputError("directions: expected +1 or -1 for each rotor, got " +
                                 values_text(q.rotors.directions.data(), 4));
              }
            }
            q.validate();
            p = q;
          },
          py::arg("positions"), py::arg("directions"),
          "Any rotor geometry: positions (4, 3) or (4, 2) [m] of rotors 1..4 in the body frame (FLU; z moves\n"
          "no moment), directions (4,) of +1 / -1 with RotorPy's meaning (yaw moment directions[i] c f_i).\n"
          "Sets layout = RotorLayout.custom. From RotorPy: p.set_rotors(np.array(list(\n"
          "quad_params['rotor_pos'].values())), quad_params['rotor_directions']). InputError when the rotors\n"
          "cannot hold level hover with positive thrusts (singular mixer, centre of mass outside them).")
      .def(
          "rotor_speeds",
          [](const QuadrotorParams& p, const ArrayLike& thrusts) {
            return map_array(thrusts, "thrusts", [&](double f) { return std::sqrt(std::max(f, 0.0) / p.k_eta); });
          },
          py::arg("thrusts"), "Rotor speeds [rad/s] of thrusts [N], any shape: sqrt(max(f, 0) / k_eta).")
      .def(
          "thrusts_from_rotor_speeds",
          [](const QuadrotorParams& p, const ArrayLike& speeds) {
            return map_array(speeds, "rotor_speeds", [&](double w) {
              const double v = std::max(w, 0.0);
              return p.k_eta * v * v;
            });
          },
          py::arg("rotor_speeds"), "Thrusts [N] of rotor speeds [rad/s], any shape: k_eta max(w, 0)^2.")
      .def("validate", &QuadrotorParams::validate, "Raises InputError naming the offending field.")
      .def("hover_thrust", &QuadrotorParams::hover_thrust, "m g / 4 [N]: one rotor's hover thrust.")
      .def(
          "hover_rotor_speed", [](const QuadrotorParams& p) { return std::sqrt(p.hover_thrust() / p.k_eta); },
          "sqrt(m g / (4 k_eta)) [rad/s]: one rotor's hover speed (RotorPy's Crazyflie: 1788.5 rad/s).");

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
  wrench.def(py::init([](const Real& f, const ArrayLike& M) { return Wrench{as_real(f, "f", true), as_vec3(M, "M")}; }),
             py::arg("f") = real(0.0), py::arg("M") = zeros(3));
  def_real(wrench, "f", &Wrench::f, "collective thrust [N]");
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
      [](const QuadrotorParams& p, const Real& f_in, const ArrayLike& M) {
        const double f = as_real(f_in, "f", true);
        return unmix(p, f, as_vec3(M, "M"));
      },
      py::arg("params"), py::arg("f"), py::arg("M"),
        "Exact inverse of mix: the rotor thrusts (4,) for (f, M), unsaturated.");
  m.def(
      "allocate",
      [](const QuadrotorParams& p, const Real& f_in, const ArrayLike& M, Allocation mode) {
        const double f = as_real(f_in, "f", true);
        return allocate(p, f, as_vec3(M, "M"), mode);
      },
      py::arg("params"), py::arg("f"), py::arg("M"), py::arg("mode") = Allocation::unmix,
        "Rotor commands (4,) for the wrench (f, M) (see Allocation).");
  m.def(
      "step",
      [](const QuadrotorParams& p, QuadrotorState& state, const ArrayLike& commands, const Real& dt_in,
         const std::string& command) {
        const double dt = as_real(dt_in, "dt");
        const bool speeds = commands_are_speeds(command);
        p.validate();
        check_state(state, "state");
        check_dt(dt, "dt");
        const Vec4 u = as_fixed<Vec4>(commands, "rotor_commands");
        return step(p, state, speeds ? thrusts_from_rotor_speeds(p, u) : u, dt);
      },
      py::arg("params"), py::arg("state"), py::arg("rotor_commands"), py::arg("dt"), py::arg("command") = "thrust",
      "Advances `state` IN PLACE by dt [s] under rotor commands (4,): thrusts [N] (command='thrust') or\n"
      "rotor speeds [rad/s] (command='rotor_speed': f = k_eta w^2, as RotorPy's cmd_motor_speeds); clamp to [0, f_max],\n"
      "the exact first-order rotor lag at the RK4 stage times, one RK4 step of the rigid body,\n"
      "re-orthonormalised R. Returns StepStatus. Conventions: docs/conventions.md.");
  m.def("integrate", &integrate, py::arg("params"), py::arg("state"), py::arg("rotor_commands"), py::arg("duration"),
        py::arg("dt") = real(1e-3), py::arg("command") = "thrust",
        "Flies a copy of `state` for `duration` [s] in steps of dt [s] (default 1 ms) under rotor commands\n"
        "(4,) held constant or (K, 4), one row per step: thrusts [N] (command='thrust') or rotor speeds\n"
        "[rad/s] (command='rotor_speed', f = k_eta w^2). Returns (final QuadrotorState, dict of arrays t,\n"
        "position, velocity, R, Omega, rotor_thrusts [N], rotor_speeds [rad/s] = sqrt(f / k_eta) with K + 1\n"
        "rows, saturated with K).");

  py::class_<Se3ControllerParams> gains_class(m, "Se3ControllerParams", "Gains of eq. (9).");
  def_real(gains_class, "k_q", &Se3ControllerParams::k_q, "position gain [N/m]");
  def_real(gains_class, "k_v", &Se3ControllerParams::k_v, "velocity gain [N s/m]");
  def_real(gains_class, "k_R", &Se3ControllerParams::k_R, "attitude gain [N m]");
  def_real(gains_class, "k_Omega", &Se3ControllerParams::k_Omega, "angular-rate gain [N m s/rad]");
  gains_class
      .def(py::init([](const Real& k_q, const Real& k_v, const Real& k_R, const Real& k_Omega) {
             return Se3ControllerParams{as_real(k_q, "k_q", true), as_real(k_v, "k_v", true), as_real(k_R, "k_R", true),
                                        as_real(k_Omega, "k_Omega", true)};
           }),
           py::arg("k_q") = real(8.0), py::arg("k_v") = real(3.6), py::arg("k_R") = real(3.55046875),
           py::arg("k_Omega") = real(0.13927))
      .def_static("hummingbird", &Se3ControllerParams::hummingbird)
      .def_static("crazyflie", &Se3ControllerParams::crazyflie)
      .def("validate", &Se3ControllerParams::validate);

  py::class_<Se3GainDesign> design_class(m, "Se3GainDesign",
                                         "Closed-loop targets from which design_gains() derives the gains.");
  def_real(design_class, "omega_q", &Se3GainDesign::omega_q, "position loop natural frequency [rad/s]");
  def_real(design_class, "zeta_q", &Se3GainDesign::zeta_q, "position loop damping ratio");
  def_real(design_class, "omega_R", &Se3GainDesign::omega_R, "attitude loop natural frequency [rad/s]");
  def_real(design_class, "zeta_R", &Se3GainDesign::zeta_R, "attitude loop damping ratio");
  design_class
      .def(py::init([](const Real& omega_q, const Real& zeta_q, const Real& omega_R, const Real& zeta_R) {
             return Se3GainDesign{as_real(omega_q, "omega_q", true), as_real(zeta_q, "zeta_q", true),
                                  as_real(omega_R, "omega_R", true), as_real(zeta_R, "zeta_R", true)};
           }),
           py::arg("omega_q") = real(4.0), py::arg("zeta_q") = real(0.9), py::arg("omega_R") = real(25.0),
           py::arg("zeta_R") = real(0.9))
      .def_static("hummingbird", &Se3GainDesign::hummingbird)
      .def_static("crazyflie", &Se3GainDesign::crazyflie);
  m.def("design_gains", &design_gains, py::arg("vehicle"), py::arg("design"), "Gains of eq. (9) for `vehicle`.");

  py::class_<DesiredState> desired(m, "DesiredState",
                                   "The flat outputs the SE(3) controller tracks (eq. (7), (8)), world frame.");
  desired
      .def(py::init([](const ArrayLike& q_d, const ArrayLike& qdot_d, const ArrayLike& qddot_d, const Real& psi_d,
                       const ArrayLike& Omega_d) {
             return DesiredState{as_vec3(q_d, "q_d"), as_vec3(qdot_d, "qdot_d"), as_vec3(qddot_d, "qddot_d"),
                                 as_real(psi_d, "psi_d", true), as_vec3(Omega_d, "Omega_d")};
           }),
           py::arg("q_d") = zeros(3), py::arg("qdot_d") = zeros(3), py::arg("qddot_d") = zeros(3),
           py::arg("psi_d") = real(0.0), py::arg("Omega_d") = zeros(3));
  def_real(desired, "psi_d", &DesiredState::psi_d, "yaw [rad]");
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
      [](CommandShapingState& s, const ArrayLike& u, const Real& dt_in) {
        const double dt = as_real(dt_in, "dt");
        check_dt(dt, "dt");
        return shape_command(s, as_vec3(u, "u_t"), dt);
      },
      py::arg("state"), py::arg("u_t"), py::arg("dt"),
      "eq. (8): q_d = q_prev + u dt, qdot_d = u, qddot_d = (u - u_prev) / dt; advances `state` in place.");
}

}  // namespace perimeter::python
