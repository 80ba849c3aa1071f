// SPDX-License-Identifier: MIT
// curve/: PlanarFunction, Curve (eq. (2)-(3)), the paper preset, expression curves.
#include <memory>

#include "common.hpp"
#include "perimeter/curve/curve.hpp"
#include "perimeter/curve/expression.hpp"
#include "perimeter/curve/expression_function.hpp"

namespace perimeter::python {
namespace {

using curve::Curve;
using curve::CurveSample;
using curve::PlanarFunction;

/// Compiles `source` for field `field`, with the scenario loader's message
/// ("curve.alpha1: invalid expression at column C: reason" + a caret line).
std::shared_ptr<const PlanarFunction> compile_field(const std::string& source, const std::string& field) {
  try {
    return curve::make_expression_function(source);
  } catch (const curve::ExpressionError& e) {
    throw InputError(field + ": invalid expression at column " + std::to_string(e.column()) + ": " + e.reason() +
                     "\n    " + source + "\n    " + std::string(e.column() > 0 ? e.column() - 1 : 0, ' ') + "^");
  }
}

std::shared_ptr<const PlanarFunction> as_function(const py::object& f, const std::string& field) {
  if (py::isinstance<py::str>(f)) return compile_field(f.cast<std::string>(), field);
  if (py::isinstance<PlanarFunction>(f)) return f.cast<std::shared_ptr<PlanarFunction>>();
  throw InputError(field + ": expected an expression (str) or a PlanarFunction");
}

// Vectorised evaluation over (3,) or (n, 3) points.
template <class F>
py::object per_point_scalar(const Curve& c, const ArrayLike& q, F&& f) {
  const Points p = as_points(q, "points");
  std::vector<double> out(p.n);
  {
    py::gil_scoped_release nogil;
    for (std::size_t i = 0; i < p.n; ++i) out[i] = f(c, p.at(i));
  }
  return scalars_out(std::move(out), p.single);
}

template <class F>
py::array_t<double> per_point_vector(const Curve& c, const ArrayLike& q, F&& f) {
  const Points p = as_points(q, "points");
  std::vector<Vec3> out(p.n);
  {
    py::gil_scoped_release nogil;
    for (std::size_t i = 0; i < p.n; ++i) out[i] = f(c, p.at(i));
  }
  return vectors_out(out, p.single);
}

// Hessians (3x3, world frame) of alpha1 (x, y only) and of alpha2 = sigma z - phi.
py::array_t<double> hessians(const Curve& c, const ArrayLike& q, bool of_alpha2) {
  const Points p = as_points(q, "points");
  py::array_t<double> a = p.single ? new_array({3, 3}) : new_array({static_cast<py::ssize_t>(p.n), 3, 3});
  double* d = a.mutable_data();
  for (std::size_t i = 0; i < p.n; ++i) {
    const Vec3 x = p.at(i);
    const curve::PlanarHessian h = of_alpha2 ? c.phi().eval_hessian(x.x(), x.y()) : c.alpha1().eval_hessian(x.x(), x.y());
    const double s = of_alpha2 ? -1.0 : 1.0;  // eq. (2): d2 alpha2 = -d2 phi (sigma z is linear)
    double* m = d + 9 * i;
    m[0] = s * h.dxx, m[1] = s * h.dxy, m[2] = 0.0;
    m[3] = s * h.dxy, m[4] = s * h.dyy, m[5] = 0.0;
    m[6] = 0.0, m[7] = 0.0, m[8] = 0.0;
  }
  return a;
}

// PlanarFunction evaluated at arrays x, y of the same shape.
template <class F>
py::array_t<double> planar_eval(const PlanarFunction& f, const DoubleArray& x, const DoubleArray& y, int width,
                                F&& fill) {
  if (x.size() != y.size()) throw InputError("x, y: expected arrays of the same size");
  std::vector<py::ssize_t> shape(x.shape(), x.shape() + x.ndim());
  if (width > 1) shape.push_back(width);
  py::array_t<double> a(shape);
  double* d = a.mutable_data();
  const double* xs = x.data();
  const double* ys = y.data();
  for (py::ssize_t i = 0; i < x.size(); ++i) fill(f, xs[i], ys[i], d + width * i);
  return a;
}

}  // namespace

void bind_curve(py::module_& m) {
  py::class_<curve::PlanarGrad>(m, "PlanarGrad", "Value and exact gradient of a function of (x, y).")
      .def_readonly("value", &curve::PlanarGrad::value)
      .def_readonly("dx", &curve::PlanarGrad::dx)
      .def_readonly("dy", &curve::PlanarGrad::dy)
      .def("__repr__", [](const curve::PlanarGrad& g) {
        return "PlanarGrad(value=" + py::repr(py::float_(g.value)).cast<std::string>() +
               ", dx=" + py::repr(py::float_(g.dx)).cast<std::string>() +
               ", dy=" + py::repr(py::float_(g.dy)).cast<std::string>() + ")";
      });
  py::class_<curve::PlanarHessian>(m, "PlanarHessian", "Value, exact gradient and exact Hessian of a function of (x, y).")
      .def_readonly("value", &curve::PlanarHessian::value)
      .def_readonly("dx", &curve::PlanarHessian::dx)
      .def_readonly("dy", &curve::PlanarHessian::dy)
      .def_readonly("dxx", &curve::PlanarHessian::dxx)
      .def_readonly("dxy", &curve::PlanarHessian::dxy)
      .def_readonly("dyy", &curve::PlanarHessian::dyy);

  py::class_<PlanarFunction, std::shared_ptr<PlanarFunction>>(
      m, "PlanarFunction",
      "A smooth scalar function of (x, y) with exact derivatives: alpha1 (Sec. 2) or Phi of eq. (2).\n"
      "Build one with make_expression_function(); a Curve holds two.")
      .def("eval_grad", &PlanarFunction::eval_grad, py::arg("x"), py::arg("y"),
           "Value and exact gradient at one point (x, y).")
      .def("eval_hessian", &PlanarFunction::eval_hessian, py::arg("x"), py::arg("y"),
           "Value, exact gradient and exact Hessian at one point (x, y).")
      .def("to_expression", &PlanarFunction::to_expression,
           "A text that the expression grammar parses back to the same function.")
      .def(
          "value",
          [](const PlanarFunction& f, const DoubleArray& x, const DoubleArray& y) {
            return planar_eval(f, x, y, 1, [](const PlanarFunction& g, double a, double b, double* o) {
              o[0] = g.eval_grad(a, b).value;
            });
          },
          py::arg("x"), py::arg("y"), "Values at arrays x, y (same shape); returns that shape.")
      .def(
          "gradient",
          [](const PlanarFunction& f, const DoubleArray& x, const DoubleArray& y) {
            return planar_eval(f, x, y, 2, [](const PlanarFunction& g, double a, double b, double* o) {
              const curve::PlanarGrad r = g.eval_grad(a, b);
              o[0] = r.dx, o[1] = r.dy;
            });
          },
          py::arg("x"), py::arg("y"), "Exact gradients (d/dx, d/dy): shape x.shape + (2,).")
      .def(
          "hessian",
          [](const PlanarFunction& f, const DoubleArray& x, const DoubleArray& y) {
            return planar_eval(f, x, y, 3, [](const PlanarFunction& g, double a, double b, double* o) {
              const curve::PlanarHessian r = g.eval_hessian(a, b);
              o[0] = r.dxx, o[1] = r.dxy, o[2] = r.dyy;
            });
          },
          py::arg("x"), py::arg("y"), "Exact second derivatives (dxx, dxy, dyy): shape x.shape + (3,).")
      .def("__repr__", [](const PlanarFunction& f) { return "PlanarFunction('" + f.to_expression() + "')"; });

  m.def(
      "make_expression_function",
      [](const std::string& source) {
        return std::const_pointer_cast<PlanarFunction>(curve::make_expression_function(source));
      },
      py::arg("source"),
      "Compiles an expression in x, y (numbers, x y pi, + - * / ^, parentheses, sin cos tan exp log\n"
      "sqrt tanh atan2 pow) into a PlanarFunction with exact derivatives. Raises ExpressionError\n"
      "(an InputError) with 'column C: reason'.");

  py::class_<CurveSample>(m, "CurveSample", "alpha1, alpha2, their gradients and the tangent at one point.")
      .def_readonly("alpha1", &CurveSample::alpha1)
      .def_readonly("alpha2", &CurveSample::alpha2, "alpha2 = sigma z - Phi(x, y), eq. (2)")
      .def_readonly("grad_alpha1", &CurveSample::grad_alpha1, "(d alpha1/dx, d alpha1/dy, 0)")
      .def_readonly("grad_alpha2", &CurveSample::grad_alpha2, "(-dPhi/dx, -dPhi/dy, sigma)")
      .def_readonly("tangent", &CurveSample::tangent, "grad alpha1 x grad alpha2 (not normalised)");

  py::class_<curve::PaperCurveParams> paper_params(m, "PaperCurveParams",
                                      "The paper's curve (Sec. 5.3): alpha1 = a x^4 - b x^2 y^2 + c y^4 - 1,\n"
                                      "alpha2 = z - d (x^2 + y^2) + e.");
  paper_params.def(py::init([](const Real& a, const Real& b, const Real& c, const Real& d, const Real& e) {
             return curve::PaperCurveParams{as_real(a, "a", true), as_real(b, "b", true), as_real(c, "c", true),
                                            as_real(d, "d", true), as_real(e, "e", true)};
           }),
           py::arg("a") = real(0.3), py::arg("b") = real(0.03), py::arg("c") = real(0.3), py::arg("d") = real(-0.5),
           py::arg("e") = real(1.0));
  def_real(paper_params, "a", &curve::PaperCurveParams::a, "a of alpha1");
  def_real(paper_params, "b", &curve::PaperCurveParams::b, "b of alpha1");
  def_real(paper_params, "c", &curve::PaperCurveParams::c, "c of alpha1");
  def_real(paper_params, "d", &curve::PaperCurveParams::d, "d of alpha2");
  def_real(paper_params, "e", &curve::PaperCurveParams::e, "e of alpha2");

  py::class_<Curve>(m, "Curve",
                    "The closed curve Gamma = {alpha1 = 0} & {alpha2 = 0} of eq. (3), alpha1 = alpha1(x, y) and\n"
                    "alpha2 = sigma z - Phi(x, y) (eq. (2)). Immutable.\n\n"
                    "Curve(alpha1, phi, sigma=1.0): alpha1 and phi are expressions (str) or PlanarFunctions.\n"
                    "See also make_paper_curve(). Every vectorised method takes one point (3,) or points (n, 3).")
      .def(py::init([](const py::object& alpha1, const py::object& phi, const Real& sigma) {
             return Curve(as_function(alpha1, "curve.alpha1"), as_function(phi, "curve.phi"),
                          as_real(sigma, "sigma", true));
           }),
           py::arg("alpha1"), py::arg("phi"), py::arg("sigma") = real(1.0))
      .def(
          "evaluate", [](const Curve& c, const ArrayLike& q) { return c.evaluate(as_vec3(q, "q", false)); },
          py::arg("q"), "CurveSample at one point q (3,).")
      .def(
          "alpha1",
          [](const Curve& c, const ArrayLike& q) {
            return per_point_scalar(c, q, [](const Curve& cc, const Vec3& x) { return cc.evaluate(x).alpha1; });
          },
          py::arg("points"), "alpha1 at (3,) -> float or (n, 3) -> (n,).")
      .def(
          "alpha2",
          [](const Curve& c, const ArrayLike& q) {
            return per_point_scalar(c, q, [](const Curve& cc, const Vec3& x) { return cc.evaluate(x).alpha2; });
          },
          py::arg("points"), "alpha2 = sigma z - Phi(x, y) (eq. (2)) at (3,) -> float or (n, 3) -> (n,).")
      .def(
          "lyapunov",
          [](const Curve& c, const ArrayLike& q) {
            return per_point_scalar(c, q, [](const Curve& cc, const Vec3& x) { return cc.lyapunov(x); });
          },
          py::arg("points"), "V = alpha1^2 + alpha2^2 (Lemma 1) at (3,) -> float or (n, 3) -> (n,).")
      .def(
          "grad_alpha1",
          [](const Curve& c, const ArrayLike& q) {
            return per_point_vector(c, q, [](const Curve& cc, const Vec3& x) { return cc.evaluate(x).grad_alpha1; });
          },
          py::arg("points"), "Exact gradient of alpha1: (3,) -> (3,) or (n, 3) -> (n, 3).")
      .def(
          "grad_alpha2",
          [](const Curve& c, const ArrayLike& q) {
            return per_point_vector(c, q, [](const Curve& cc, const Vec3& x) { return cc.evaluate(x).grad_alpha2; });
          },
          py::arg("points"), "Exact gradient of alpha2, (-dPhi/dx, -dPhi/dy, sigma): (3,) -> (3,) or (n, 3) -> (n, 3).")
      .def(
          "tangent",
          [](const Curve& c, const ArrayLike& q) {
            return per_point_vector(c, q, [](const Curve& cc, const Vec3& x) { return cc.evaluate(x).tangent; });
          },
          py::arg("points"), "t = grad alpha1 x grad alpha2 (eq. (4), not normalised): (3,) or (n, 3).")
      .def(
          "hessian_alpha1", [](const Curve& c, const ArrayLike& q) { return hessians(c, q, false); },
          py::arg("points"), "Exact Hessian of alpha1 in (x, y, z): (3,) -> (3, 3) or (n, 3) -> (n, 3, 3).")
      .def(
          "hessian_alpha2", [](const Curve& c, const ArrayLike& q) { return hessians(c, q, true); },
          py::arg("points"), "Exact Hessian of alpha2 = sigma z - Phi: (3,) -> (3, 3) or (n, 3) -> (n, 3, 3).")
      .def_property_readonly("sigma", &Curve::sigma)
      .def_property_readonly("alpha1_expression", [](const Curve& c) { return c.alpha1().to_expression(); },
                             "alpha1 as an expression in x, y.")
      .def_property_readonly("phi_expression", [](const Curve& c) { return c.phi().to_expression(); },
                             "Phi as an expression in x, y (alpha2 = sigma z - Phi).")
      .def("__repr__", [](const Curve& c) {
        return "Curve(alpha1='" + c.alpha1().to_expression() + "', phi='" + c.phi().to_expression() +
               "', sigma=" + py::repr(py::float_(c.sigma())).cast<std::string>() + ")";
      });

  m.def(
      "make_paper_curve",
      [](const Real& a, const Real& b, const Real& c, const Real& d, const Real& e) {
        return curve::make_paper_curve(curve::PaperCurveParams{as_real(a, "a", true), as_real(b, "b", true),
                                                               as_real(c, "c", true), as_real(d, "d", true),
                                                               as_real(e, "e", true)});
      },
      py::arg("a") = real(0.3), py::arg("b") = real(0.03), py::arg("c") = real(0.3), py::arg("d") = real(-0.5),
      py::arg("e") = real(1.0),
      "The paper's curve (Sec. 5.3): alpha1 = a x^4 - b x^2 y^2 + c y^4 - 1, alpha2 = z - d (x^2 + y^2) + e.");
  m.def(
      "make_expression_curve",
      [](const py::object& alpha1, const py::object& phi, const Real& sigma) {
        return Curve(compile_field(as_text(alpha1, "alpha1"), "curve.alpha1"), compile_field(as_text(phi, "phi"), "curve.phi"),
                     as_real(sigma, "sigma", true));
      },
      py::arg("alpha1"), py::arg("phi"), py::arg("sigma") = real(1.0),
      "A curve from expressions in x, y: alpha1 and Phi, alpha2 = sigma z - Phi (eq. (2)).\n"
      "Raises InputError ('curve.alpha1: invalid expression at column C: ...') as a scenario does.");
}

}  // namespace perimeter::python
