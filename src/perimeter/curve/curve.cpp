// SPDX-License-Identifier: MIT
#include "perimeter/curve/curve.hpp"

#include <cctype>
#include <cmath>
#include <sstream>

#include "perimeter/core/format.hpp"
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

std::string format_number(double v) { return format::general(v, 17); }  // core/format.hpp

// The presets' batch loops (the engine's pass 1), compiled for AVX-512,
// AVX2 and the baseline and picked at load time (GCC's target_clones): the
// same expressions in the same order, IEEE operations only (the build's
// -ffp-contract=off: no fused multiply-add), hence the same bits as the
// one-point eval_grad on every clone (PlanarFunction.BatchGivesTheBitsOfOneByOne).
#define PERIMETER_BATCH_CLONES [[gnu::target_clones("default", "avx2", "arch=x86-64-v4")]]

// Sec. 5.3: alpha1 = a x^4 - b x^2 y^2 + c y^4 - 1 and its gradient.
[[gnu::always_inline]] inline void paper_alpha1_at(double a, double b, double c, double x, double y, double& value,
                                                   double& dx, double& dy) noexcept {
  const double x2 = x * x, y2 = y * y;
  value = a * x2 * x2 - b * x2 * y2 + c * y2 * y2 - 1.0;
  dx = 4.0 * a * x2 * x - 2.0 * b * x * y2;
  dy = -2.0 * b * x2 * y + 4.0 * c * y2 * y;
}

PERIMETER_BATCH_CLONES void paper_alpha1_batch(double a, double b, double c, std::size_t n, const double* __restrict x,
                                               const double* __restrict y, double* __restrict value,
                                               double* __restrict dx, double* __restrict dy) noexcept {
  for (std::size_t k = 0; k < n; ++k) paper_alpha1_at(a, b, c, x[k], y[k], value[k], dx[k], dy[k]);
}

// Sec. 5.3: Phi = d (x^2 + y^2) - e and its gradient.
[[gnu::always_inline]] inline void paper_phi_at(double d, double e, double x, double y, double& value, double& dx,
                                                double& dy) noexcept {
  value = d * (y * y + x * x) - e;
  dx = 2.0 * d * x;
  dy = 2.0 * d * y;
}

PERIMETER_BATCH_CLONES void paper_phi_batch(double d, double e, std::size_t n, const double* __restrict x,
                                            const double* __restrict y, double* __restrict value, double* __restrict dx,
                                            double* __restrict dy) noexcept {
  for (std::size_t k = 0; k < n; ++k) paper_phi_at(d, e, x[k], y[k], value[k], dx[k], dy[k]);
}

// ScaledFunction's two loops around the inner function's batch.
PERIMETER_BATCH_CLONES void scale_points(std::size_t n, double inv_s, const double* __restrict x,
                                         const double* __restrict y, double* __restrict xs,
                                         double* __restrict ys) noexcept {
  for (std::size_t i = 0; i < n; ++i) {
    xs[i] = x[i] * inv_s;
    ys[i] = y[i] * inv_s;
  }
}

PERIMETER_BATCH_CLONES void scale_values(std::size_t n, double out, double k, double* __restrict value,
                                         double* __restrict dx, double* __restrict dy) noexcept {
  for (std::size_t i = 0; i < n; ++i) {
    value[i] = out * value[i];
    dx[i] = k * dx[i];
    dy[i] = k * dy[i];
  }
}

// alpha1 = a x^4 - b x^2 y^2 + c y^4 - 1 (Sec. 5.3).
class PaperAlpha1 final : public PlanarFunction {
 public:
  PaperAlpha1(double a, double b, double c) : a_(a), b_(b), c_(c) {}

  PlanarGrad eval_grad(double x, double y) const noexcept override {
    PlanarGrad g;
    paper_alpha1_at(a_, b_, c_, x, y, g.value, g.dx, g.dy);
    return g;
  }

  void eval_grad_batch(std::size_t n, const double* __restrict x, const double* __restrict y, double* __restrict value,
                       double* __restrict dx, double* __restrict dy) const noexcept override {
    paper_alpha1_batch(a_, b_, c_, n, x, y, value, dx, dy);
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
    paper_phi_at(d_, e_, x, y, g.value, g.dx, g.dy);
    return g;
  }

  void eval_grad_batch(std::size_t n, const double* __restrict x, const double* __restrict y, double* __restrict value,
                       double* __restrict dx, double* __restrict dy) const noexcept override {
    paper_phi_batch(d_, e_, n, x, y, value, dx, dy);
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

// f(x / s, y / s) times `out` (s for both alpha1 and Phi), chain rule exact.
class ScaledFunction final : public PlanarFunction {
 public:
  ScaledFunction(std::shared_ptr<const PlanarFunction> f, double s, double out)
      : f_(std::move(f)), s_(s), inv_s_(1.0 / s), out_(out) {}

  PlanarGrad eval_grad(double x, double y) const noexcept override {
    const PlanarGrad g = f_->eval_grad(x * inv_s_, y * inv_s_);
    const double k = out_ * inv_s_;
    return PlanarGrad{out_ * g.value, k * g.dx, k * g.dy};
  }

  void eval_grad_batch(std::size_t n, const double* x, const double* y, double* value, double* dx,
                       double* dy) const noexcept override {
    double xs[kBatch], ys[kBatch];
    scale_points(n, inv_s_, x, y, xs, ys);
    f_->eval_grad_batch(n, xs, ys, value, dx, dy);
    scale_values(n, out_, out_ * inv_s_, value, dx, dy);
  }

  PlanarHessian eval_hessian(double x, double y) const noexcept override {
    const PlanarHessian h = f_->eval_hessian(x * inv_s_, y * inv_s_);
    const double k = out_ * inv_s_, k2 = k * inv_s_;
    return PlanarHessian{out_ * h.value, k * h.dx, k * h.dy, k2 * h.dxx, k2 * h.dxy, k2 * h.dyy};
  }

  // The inner expression with every x and y (whole identifiers) replaced
  // by (x / s) and (y / s).
  std::string to_expression() const override {
    const std::string in = f_->to_expression();
    const std::string sx = "(x/" + format_number(s_) + ")", sy = "(y/" + format_number(s_) + ")";
    std::string r;
    const auto ident = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
    for (std::size_t i = 0; i < in.size(); ++i) {
      const char c = in[i];
      const bool alone = (c == 'x' || c == 'y') && (i == 0 || !ident(in[i - 1])) &&
                         (i + 1 == in.size() || !ident(in[i + 1]));
      if (alone) {
        r += c == 'x' ? sx : sy;
      } else {
        r += c;
      }
    }
    return out_ == 1.0 ? r : "(" + format_number(out_) + ")*(" + r + ")";
  }

 private:
  std::shared_ptr<const PlanarFunction> f_;
  double s_, inv_s_, out_;
};

}  // namespace

Curve scale_curve(const Curve& curve, double s) {
  if (!std::isfinite(s) || !(s > 0.0)) throw InputError("curve.scale: expected a finite number > 0");
  if (s == 1.0) return curve;
  return Curve(std::make_shared<ScaledFunction>(curve.alpha1_ptr(), s, s),
               std::make_shared<ScaledFunction>(curve.phi_ptr(), s, s), curve.sigma());
}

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
