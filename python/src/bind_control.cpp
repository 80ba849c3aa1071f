// SPDX-License-Identifier: MIT
// control/: the decentralized controller of Sec. 3 (eq. (4), Defs 1-6, eq. (5)).
#include "bind_control.hpp"

#include <algorithm>
#include <optional>

#include "perimeter/control/controller.hpp"

namespace perimeter::python {
namespace {

using control::ControlOutput;
using control::Controller;
using control::NeighbourReport;
using control::RobotParams;

const char* state_name(control::ModulationState s) {
  switch (s) {
    case control::ModulationState::free: return "free";
    case control::ModulationState::yielding: return "yielding";
    case control::ModulationState::emergency: return "emergency";
  }
  return "free";
}

py::array_t<double> vec_copy(const Vec3& v) {
  py::array_t<double> a(3);
  double* d = a.mutable_data();
  d[0] = v.x(), d[1] = v.y(), d[2] = v.z();
  return a;
}

template <class T>
py::array_t<T> column(const std::vector<NeighbourReport>& r, T NeighbourReport::*field) {
  py::array_t<T> a(static_cast<py::ssize_t>(r.size()));
  T* d = a.mutable_data();
  for (std::size_t j = 0; j < r.size(); ++j) d[j] = r[j].*field;
  return a;
}

}  // namespace

std::vector<RobotParams> robot_params_list(const py::object& params, std::size_t n) {
  if (params.is_none()) return std::vector<RobotParams>(n);
  if (py::isinstance<RobotParams>(params)) return std::vector<RobotParams>(n, params.cast<RobotParams>());
  auto list = params.cast<std::vector<RobotParams>>();
  if (list.size() != n) {
    throw InputError("params: expected one RobotParams per robot (" + std::to_string(n) + "), got " +
                     std::to_string(list.size()));
  }
  return list;
}

py::dict team_commands(const Controller& controller, const Points& p, const std::vector<RobotParams>& params,
                       const std::vector<int>& ids) {
  const std::size_t n = p.n;
  std::vector<Vec3> positions(n);
  for (std::size_t i = 0; i < n; ++i) positions[i] = p.at(i);
  std::vector<ControlOutput> outs(n);
  std::optional<std::size_t> bad;
  {
    py::gil_scoped_release nogil;
    std::vector<Vec3> others;
    std::vector<control::RobotId> other_ids;
    others.reserve(n);
    other_ids.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      // As `perimeter control`: robot i is handed every other robot, in index
      // order, with its id (Def. 6's ties); the controller keeps those within
      // R_i (Def. 1).
      others.clear();
      other_ids.clear();
      for (std::size_t j = 0; j < n; ++j) {
        if (j != i) {
          others.push_back(positions[j]);
          other_ids.push_back(ids[j]);
        }
      }
      controller.compute(positions[i], ids[i], params[i], others, other_ids, outs[i]);
      if (!bad && !outs[i].finite()) bad = i;
    }
  }
  if (bad) {
    throw InputError("robot " + std::to_string(ids[*bad]) +
                     ": the curve is not finite at its position (the expressions are undefined there)");
  }
  const auto N = static_cast<py::ssize_t>(n);
  py::array_t<double> u({N, py::ssize_t{3}}), v({N, py::ssize_t{3}});
  py::array_t<double> phi(N), lambda(N), rho(N), xi_phi(N), xi_lambda(N), xi_rho(N), theta(N), a1(N), a2(N);
  py::array_t<int> detected(N), state(N), id(N);
  for (std::size_t i = 0; i < n; ++i) {
    const ControlOutput& o = outs[i];
    for (int k = 0; k < 3; ++k) {
      u.mutable_data()[3 * i + k] = o.u[k];
      v.mutable_data()[3 * i + k] = o.v[k];
    }
    phi.mutable_data()[i] = o.phi;
    lambda.mutable_data()[i] = o.lambda;
    rho.mutable_data()[i] = o.rho;
    xi_phi.mutable_data()[i] = o.xi_phi;
    xi_lambda.mutable_data()[i] = o.xi_lambda;
    xi_rho.mutable_data()[i] = o.xi_rho;
    theta.mutable_data()[i] = o.theta;
    a1.mutable_data()[i] = o.alpha1;
    a2.mutable_data()[i] = o.alpha2;
    detected.mutable_data()[i] = o.detected;
    state.mutable_data()[i] = static_cast<int>(o.state);
    id.mutable_data()[i] = ids[i];
  }
  py::dict d;
  d["id"] = id;
  d["u"] = u;
  d["phi"] = phi;
  d["lambda"] = lambda;
  d["rho"] = rho;
  d["v"] = v;
  d["xi_phi"] = xi_phi;
  d["xi_lambda"] = xi_lambda;
  d["xi_rho"] = xi_rho;
  d["theta"] = theta;
  d["alpha1"] = a1;
  d["alpha2"] = a2;
  d["detected"] = detected;
  d["state"] = state;
  return d;
}

void bind_control(py::module_& m) {
  py::enum_<control::Saturation>(m, "Saturation", "How the command is limited to v_max (Sec. 5.2).")
      .value("clip", control::Saturation::clip, "v = u min(1, v_max / |u|) (default)")
      .value("normalize", control::Saturation::normalize, "v = v_max u / |u|, u = 0 kept at 0")
      .value("scaled", control::Saturation::scaled,
             "v = v_max u / max(|u|, |u_free|): normalize for a free robot, slowed by the modulation");

  py::enum_<control::ModulationState>(m, "ModulationState", "A robot's mode: emergency stop dominates yielding.")
      .value("free", control::ModulationState::free, "phi = lambda = rho = 1")
      .value("yielding", control::ModulationState::yielding, "some xi < 1: a neighbour with priority is near")
      .value("emergency", control::ModulationState::emergency, "theta < 1: a neighbour inside 2 r~ + eps (Def. 4)");

  py::class_<control::TeamParams> team_class(m, "TeamParams", "Parameters shared by the whole team.");
  def_real(team_class, "augmented_radius", &control::TeamParams::augmented_radius, "r~ [m] (Def. 2)");
  def_real(team_class, "epsilon", &control::TeamParams::epsilon, "eps [m] (Defs 3-4)");
  def_real(team_class, "v_max", &control::TeamParams::v_max, "[m/s] velocity limit (Sec. 5.2)");
  def_real(team_class, "priority_tolerance", &control::TeamParams::priority_tolerance,
           "[m] Def. 6's tie band for Xi_rho (docs/priority.md); 0: exact ties only");
  team_class
      .def(py::init([](const Real& augmented_radius, const Real& epsilon, const Real& v_max,
                       control::Saturation saturation, const Real& priority_tolerance) {
             return control::TeamParams{as_real(augmented_radius, "augmented_radius", true),
                                        as_real(epsilon, "epsilon", true), as_real(v_max, "v_max", true), saturation,
                                        as_real(priority_tolerance, "priority_tolerance", true)};
           }),
           py::arg("augmented_radius") = real(0.6), py::arg("epsilon") = real(0.1), py::arg("v_max") = real(0.2),
           py::arg("saturation") = control::Saturation::clip, py::arg("priority_tolerance") = real(0.0))
      .def_readwrite("saturation", &control::TeamParams::saturation)
      .def("validate", &control::TeamParams::validate, "Raises InputError naming the field.")
      .def("__repr__", [](const control::TeamParams& t) {
        return "TeamParams(augmented_radius=" + py::repr(py::float_(t.augmented_radius)).cast<std::string>() +
               ", epsilon=" + py::repr(py::float_(t.epsilon)).cast<std::string>() +
               ", v_max=" + py::repr(py::float_(t.v_max)).cast<std::string>() + ", saturation=" +
               control::to_string(t.saturation) +
               ", priority_tolerance=" + py::repr(py::float_(t.priority_tolerance)).cast<std::string>() + ")";
      });

  py::class_<RobotParams> robot_class(m, "RobotParams", "One robot's own parameters.");
  def_real(robot_class, "radius", &RobotParams::radius, "r_i [m] body radius");
  def_real(robot_class, "sensing_radius", &RobotParams::sensing_radius, "R_i [m] detection radius (Def. 1)");
  robot_class
      .def(py::init([](const Real& radius, const Real& sensing_radius) {
             return RobotParams{as_real(radius, "radius", true), as_real(sensing_radius, "sensing_radius", true)};
           }),
           py::arg("radius") = real(0.3), py::arg("sensing_radius") = real(1.4))
      .def("__repr__", [](const RobotParams& r) {
        return "RobotParams(radius=" + py::repr(py::float_(r.radius)).cast<std::string>() +
               ", sensing_radius=" + py::repr(py::float_(r.sensing_radius)).cast<std::string>() + ")";
      });

  py::class_<NeighbourReport>(m, "NeighbourReport", "What robot i made of one neighbour j in a control step.")
      .def_readonly("detected", &NeighbourReport::detected, "j in Theta_i (Def. 1)")
      .def_readonly("priority_phi", &NeighbourReport::priority_phi, "j in Xi_phi^i: i yields to j (Def. 6)")
      .def_readonly("priority_lambda", &NeighbourReport::priority_lambda, "j in Xi_lambda^i")
      .def_readonly("priority_rho", &NeighbourReport::priority_rho, "j in Xi_rho^i")
      .def_readonly("distance", &NeighbourReport::distance, "Delta_ij [m]")
      .def_readonly("delta", &NeighbourReport::delta, "delta_ij (Def. 3)")
      .def_readonly("delta_star", &NeighbourReport::delta_star, "delta*_ij (Def. 4)");

  py::class_<ControlStep>(m, "ControlOutput",
                          "One robot's control step: eq. (4) u, the limited command v, the modulation of eq. (5)\n"
                          "and, in `reports`, what it made of each neighbour passed (dict of arrays, one entry\n"
                          "per neighbour row: detected, priority_phi, priority_lambda, priority_rho, distance,\n"
                          "delta, delta_star).")
      .def_property_readonly("u", [](const ControlStep& s) { return vec_copy(s.out.u); }, "eq. (4) before the limit [m/s]")
      .def_property_readonly("v", [](const ControlStep& s) { return vec_copy(s.out.v); }, "limited command [m/s]")
      .def_property_readonly("speed", [](const ControlStep& s) { return s.out.speed; },
                             "|v| [m/s], exact: min(|u|, v_max) (clip) or v_max (normalize, 0 for u = 0)")
      .def_property_readonly("phi", [](const ControlStep& s) { return s.out.phi; }, "eq. (5): xi_phi theta")
      .def_property_readonly("lambda_", [](const ControlStep& s) { return s.out.lambda; }, "eq. (5): xi_lambda theta")
      .def_property_readonly("rho", [](const ControlStep& s) { return s.out.rho; }, "eq. (5): xi_rho")
      .def_property_readonly("xi_phi", [](const ControlStep& s) { return s.out.xi_phi; })
      .def_property_readonly("xi_lambda", [](const ControlStep& s) { return s.out.xi_lambda; })
      .def_property_readonly("xi_rho", [](const ControlStep& s) { return s.out.xi_rho; })
      .def_property_readonly("theta", [](const ControlStep& s) { return s.out.theta; }, "product of |delta*_ij|")
      .def_property_readonly("alpha1", [](const ControlStep& s) { return s.out.alpha1; }, "alpha1(q_i)")
      .def_property_readonly("alpha2", [](const ControlStep& s) { return s.out.alpha2; }, "alpha2(q_i)")
      .def_property_readonly("detected", [](const ControlStep& s) { return s.out.detected; }, "|Theta_i|")
      .def_property_readonly("state", [](const ControlStep& s) { return s.out.state; })
      .def("finite", [](const ControlStep& s) { return s.out.finite(); }, "Whether every value is finite.")
      .def_property_readonly(
          "reports",
          [](const ControlStep& s) {
            py::dict d;
            d["detected"] = column(s.reports, &NeighbourReport::detected);
            d["priority_phi"] = column(s.reports, &NeighbourReport::priority_phi);
            d["priority_lambda"] = column(s.reports, &NeighbourReport::priority_lambda);
            d["priority_rho"] = column(s.reports, &NeighbourReport::priority_rho);
            d["distance"] = column(s.reports, &NeighbourReport::distance);
            d["delta"] = column(s.reports, &NeighbourReport::delta);
            d["delta_star"] = column(s.reports, &NeighbourReport::delta_star);
            return d;
          },
          "Per-neighbour reports as a dict of arrays (one entry per neighbour row).")
      .def_property_readonly("neighbour_reports", [](const ControlStep& s) { return s.reports; },
                             "Per-neighbour reports as a list of NeighbourReport.")
      .def("__repr__", [](const ControlStep& s) {
        auto r = [](double x) { return py::repr(py::float_(x)).cast<std::string>(); };
        return "ControlOutput(v=[" + r(s.out.v.x()) + ", " + r(s.out.v.y()) + ", " + r(s.out.v.z()) +
               "], phi=" + r(s.out.phi) + ", lambda=" + r(s.out.lambda) + ", rho=" + r(s.out.rho) + ", state=" +
               state_name(s.out.state) + ", detected=" + std::to_string(s.out.detected) + ")";
      });
  // `lambda` is a Python keyword: also reachable as getattr(out, "lambda").
  m.attr("ControlOutput").attr("lambda") = m.attr("ControlOutput").attr("lambda_");

  py::class_<Controller>(m, "Controller",
                         "The decentralized controller of Sec. 3: a robot's command from its own position and\n"
                         "parameters and the positions of the neighbours it detects (eq. (4), Defs 1-6, eq. (5)).\n"
                         "Controller(curve, team). Neighbours beyond R_i are ignored (Def. 1).")
      .def(py::init<curve::Curve, const control::TeamParams&>(), py::arg("curve"), py::arg("team") = control::TeamParams{})
      .def(
          "compute",
          [](const Controller& c, const ArrayLike& q, const RobotParams& self, const ArrayLike& neighbours,
             int id, const py::object& neighbour_ids) {
            const Vec3 qi = as_vec3(q, "q");
            const Points nb = as_point_list(neighbours, "neighbours");
            require_finite(nb, "neighbours");
            std::vector<Vec3> others(nb.n);
            for (std::size_t j = 0; j < nb.n; ++j) others[j] = nb.at(j);
            std::vector<control::RobotId> ids(nb.n);
            if (neighbour_ids.is_none()) {
              for (std::size_t j = 0; j < nb.n; ++j) ids[j] = id + 1 + static_cast<int>(j);
            } else {
              ids = neighbour_ids.cast<std::vector<control::RobotId>>();
              if (ids.size() != nb.n) {
                throw InputError("neighbour_ids: expected one id per neighbour (" + std::to_string(nb.n) + "), got " +
                                 std::to_string(ids.size()));
              }
              std::vector<control::RobotId> sorted = ids;
              sorted.push_back(id);
              std::sort(sorted.begin(), sorted.end());
              if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) {
                throw InputError("neighbour_ids: expected ids distinct from each other and from id = " +
                                 std::to_string(id) + " (they break Def. 6's ties)");
              }
            }
            ControlStep s;
            s.reports.resize(nb.n);
            c.compute(qi, id, self, others, ids, s.out, s.reports);
            if (!s.out.finite()) {  // as compute_team and `perimeter control`: no NaN command
              throw InputError("q: the curve is not finite at " + values_text(qi.data(), 3) +
                               " (the expressions are undefined there)");
            }
            return s;
          },
          py::arg("q"), py::arg("params") = RobotParams{}, py::arg("neighbours") = ArrayLike{py::array_t<double>(std::vector<py::ssize_t>{0, 3})},
          py::arg("id") = 0, py::arg("neighbour_ids") = py::none(),
          "Robot i's step from its position q (3,), its RobotParams and neighbours (n, 3) (any superset of\n"
          "Theta_i, in a fixed order). id is robot i's id and neighbour_ids (m,) the neighbours' ids: on an\n"
          "exact priority tie (Def. 6) the lower id has priority (docs/priority.md); by default the\n"
          "neighbours get ids id + 1, ..., id + m. Returns a ControlOutput with per-neighbour reports.\n"
          "Raises InputError naming q where the curve is undefined (as compute_team).")
      .def(
          "compute_team",
          [](const Controller& c, const ArrayLike& positions, const py::object& params) {
            const Points p = as_point_list(positions, "positions");
            require_finite(p, "positions");
            std::vector<int> ids(p.n);
            for (std::size_t i = 0; i < p.n; ++i) ids[i] = static_cast<int>(i);
            return team_commands(c, p, robot_params_list(params, p.n), ids);
          },
          py::arg("positions"), py::arg("params") = py::none(),
          "Every robot's step, exactly as `perimeter control`: robot i is handed every other robot (index\n"
          "order). positions (N, 3); params: one RobotParams for all, a list of N, or None (defaults).\n"
          "Returns a dict of arrays: id, u (N, 3), phi, lambda, rho, v (N, 3), xi_phi, xi_lambda, xi_rho,\n"
          "theta, alpha1, alpha2, detected, state (ModulationState values).")
      .def_property_readonly("curve", &Controller::curve)
      .def_property_readonly("team", &Controller::team);

  m.def(
      "project_f",
      [](const ArrayLike& g, const ArrayLike& b) { return control::project_f(as_vec3(g, "g"), as_vec3(b, "b")); },
      py::arg("g"), py::arg("b"),
      "f_{alpha_k}(b) of eq. (4): b if g.b >= 0, else b minus its component along g.");
  m.def(
      "limit_velocity",
      [](const ArrayLike& u_in, const Real& v_max_in, control::Saturation mode, const py::object& u_free_in) {
        const double v_max = as_real(v_max_in, "v_max", true);
        const Vec3 u = as_vec3(u_in, "u");
        std::optional<Vec3> u_free;
        if (!u_free_in.is_none()) u_free = as_vec3(ArrayLike{u_free_in}, "u_free");
        if (mode == control::Saturation::scaled && !u_free) {
          throw InputError("limit_velocity: mode scaled needs u_free (eq. (4) with phi = lambda = rho = 1)");
        }
        const double n = u.norm();
        return control::limit_velocity(u, n, u_free ? u_free->norm() : n, v_max, mode);
      },
      py::arg("u"), py::arg("v_max"), py::arg("mode") = control::Saturation::clip, py::arg("u_free") = py::none(),
      "The velocity limit (Sec. 5.2); mode scaled also needs u_free, the unmodulated eq. (4).");
  m.def(
      "vector_field",
      [](const curve::CurveSample& s, const Real& phi, const Real& lambda, const Real& rho) {
        return control::vector_field(s, as_real(phi, "phi", true), as_real(lambda, "lambda_", true),
                                     as_real(rho, "rho", true));
      },
      py::arg("sample"), py::arg("phi") = real(1.0), py::arg("lambda_") = real(1.0), py::arg("rho") = real(1.0),
      "eq. (4): u = -phi f_a2(grad a1^2) - lambda f_a1(grad a2^2) + rho t at a CurveSample.");
}

}  // namespace perimeter::python
