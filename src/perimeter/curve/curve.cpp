// SPDX-License-Identifier: MIT
#include "perimeter/curve/curve.hpp"

#include <cmath>
#include <sstream>

#include "perimeter/core/error.hpp"

namespace perimeter::curve {

Curve::Curve(std::shared_ptr<const PlanarFunction> alpha1, std::shared_ptr<const PlanarFunction> phi,
             double sigma)
    : alpha1_(std::move(alpha1)), phi_(std::move(phi)), sigma_(sigma) {
  if (!alpha1_ || !phi_) throw InputError("curve: alpha1 and phi are both required");
  if (!std::isfinite(sigma_)) throw InputError("curve.sigma: expected a finite number");
  if (sigma_ == 0.0)
    throw InputError("curve.sigma: must not be 0 (eq. (2): alpha2 = sigma z - phi, sigma != 0)");
}

namespace {

std::string format_number(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

// alpha1 = a x^4 - b x^2 y^2 + c y^4 - 1 (Sec. 5.3).
class PaperAlpha1 final : public PlanarFunction {
 public:
  PaperAlpha1(double a, double b, double c) : a_(a), b_(b), c_(c) {}

  PlanarGrad eval_grad(double x, double y) const noexcept override {
    const double x2 = x * x, y2 = y * y;
    PlanarGrad g;
    g.value = a_ * x2 * x2 - b_ * x2 * y2 + c_ * y2 * y2 - 1.0;
    g.dx = 4.0 * a_ * x2 * x - 2.0 * b_ * x * y2;
    g.dy = -2.0 * b_ * x2 * y + 4.0 * c_ * y2 * y;
    return g;
  }

  PlanarHessian eval_hessian(double x, double y) const noexcept override {
    const PlanarGrad g = eval_grad(x, y);
    const double x2 = x * x, y2 = y * y;
    PlanarHessian h;
    h.value = g.value;
    h.dx = g.dx;
    h.dy = g.dy;
    h.dxx = 12.0 * a_ * x2 - 2.0 * b_ * y2;
    h.dxy = -4.0 * b_ * x * y;
    h.dyy = -2.0 * b_ * x2 + 12.0 * c_ * y2;
    return h;
  }

  std::string to_expression() const override {
    return "(" + format_number(a_) + ")*x^4 - (" + format_number(b_) + ")*x^2*y^2 + (" +
           format_number(c_) + ")*y^4 - 1";
  }

 private:
  double a_, b_, c_;
};

// Phi = d (x^2 + y^2) - e, so that alpha2 = z - d (y^2 + x^2) + e (Sec. 5.3).
class PaperPhi final : public PlanarFunction {
 public:
  PaperPhi(double d, double e) : d_(d), e_(e) {}

  PlanarGrad eval_grad(double x, double y) const noexcept override {
    PlanarGrad g;
    g.value = d_ * (y * y + x * x) - e_;
    g.dx = 2.0 * d_ * x;
    g.dy = 2.0 * d_ * y;
    return g;
  }

  PlanarHessian eval_hessian(double x, double y) const noexcept override {
    const PlanarGrad g = eval_grad(x, y);
    return PlanarHessian{g.value, g.dx, g.dy, 2.0 * d_, 0.0, 2.0 * d_};
  }

  std::string to_expression() const override {
    return "(" + format_number(d_) + ")*(x^2 + y^2) - (" + format_number(e_) + ")";
  }

 private:
  double d_, e_;
};

}  // namespace

Curve make_paper_curve(const PaperCurveParams& p) {
  const char* names[] = {"a", "b", "c", "d", "e"};
  const double values[] = {p.a, p.b, p.c, p.d, p.e};
  for (int k = 0; k < 5; ++k) {
    if (!std::isfinite(values[k]))
      throw InputError(std::string("curve.") + names[k] + ": expected a finite number");
  }
  return Curve(std::make_shared<PaperAlpha1>(p.a, p.b, p.c), std::make_shared<PaperPhi>(p.d, p.e),
               1.0);
}

}  // namespace perimeter::curve
