// SPDX-License-Identifier: MIT
// Curves from sample points (issue 5): alpha1 and Phi of eqs. (2)-(3) fitted
// to samples of a closed 3D curve. The method and its guarantees are written
// down in docs/curve_tools.md; fit.hpp states the form.
#include "perimeter/analysis/fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "perimeter/analysis/fit_distance.hpp"
#include "perimeter/analysis/fit_internal.hpp"
#include "perimeter/analysis/fourier_model.hpp"
#include "perimeter/analysis/least_squares.hpp"
#include "perimeter/analysis/polygon.hpp"
#include "perimeter/core/error.hpp"
#include "perimeter/curve/expression.hpp"
#include "perimeter/curve/expression_function.hpp"

namespace perimeter::analysis {

using namespace fit_detail;

namespace {

constexpr std::size_t kMinPoints = 6;
// e^2 = gamma s_min / N: the harmonics fade in q^N ~ exp(-gamma s_min / (2 s)),
// so they are at ~99.5% of their strength on Gamma and vanish inside
// r ~ sqrt(gamma) r_min about the centre.
constexpr double kGammaA1 = 0.01;
constexpr double kGammaPhi = 0.05;

}  // namespace

const char* to_string(FitModel m) noexcept {
  switch (m) {
    case FitModel::polar: return "polar";
    case FitModel::blobs: return "blobs";
    case FitModel::automatic: break;
  }
  return "auto";
}

bool parse_fit_model(std::string_view name, FitModel& out) noexcept {
  for (const FitModel m : {FitModel::automatic, FitModel::polar, FitModel::blobs}) {
    if (name == to_string(m)) {
      out = m;
      return true;
    }
  }
  return false;
}

void FitParams::validate() const {
  if (!(tolerance > 0) || !std::isfinite(tolerance)) throw InputError("fit: --tolerance must be a positive number");
  if (harmonics < 0 || harmonics > 40) throw InputError("fit: --harmonics must be in [1, 40] (0: automatic)");
  if (max_harmonics < 1 || max_harmonics > 40) throw InputError("fit: max_harmonics must be in [1, 40]");
  if (!(smoothing >= 0) || !std::isfinite(smoothing)) throw InputError("fit: --smoothing must be >= 0");
  if (!(max_gap > 1) || !std::isfinite(max_gap)) throw InputError("fit: --max-gap must be > 1");
  if (blob_widths < 1 || blob_widths > 8) throw InputError("fit: blob_widths must be in [1, 8]");
}

FitResult fit_curve(const std::vector<SitePoint>& pts, const FitParams& params, const std::string& source) {
  params.validate();
  const std::size_t n = pts.size();
  auto line = [&](std::size_t i) { return std::to_string(pts[i].line); };
  if (n < kMinPoints)
    throw InputError(source + ": " + std::to_string(n) + " sample(s); at least " + std::to_string(kMinPoints) +
                     " are needed to fit a closed curve");
  std::vector<Vec2> p(n);
  for (std::size_t i = 0; i < n; ++i) p[i] = xy(pts[i].p);
  Vec2 lo = p[0], hi = p[0];
  for (const auto& q : p) { lo = lo.cwiseMin(q); hi = hi.cwiseMax(q); }
  const double extent = (hi - lo).norm();
  // Repeated points: one (x, y) cannot carry two samples (the curve's
  // projection on the plane is a simple closed curve: alpha1 depends on x, y only).
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      if ((p[i] - p[j]).norm() <= 1e-9 * (1.0 + extent)) {
        const bool same = (pts[i].p - pts[j].p).norm() <= 1e-9 * (1.0 + extent);
        throw InputError(source + ":" + line(j) + ": the same " + (same ? "point" : "(x, y)") + " as line " + line(i) +
                         (same ? " (duplicate sample)" : " with another z: the curve's projection on the xy plane would cross itself"));
      }
  // Collinear: the samples span no area.
  {
    Vec2 m(0, 0);
    for (const auto& q : p) m += q;
    m /= static_cast<double>(n);
    Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
    for (const auto& q : p) C += (q - m) * (q - m).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(C);
    if (!(es.eigenvalues()(0) > 1e-12 * es.eigenvalues()(1)))
      throw InputError(source + ": the " + std::to_string(n) + " samples lie on one line (in x, y): they enclose no area");
  }

  FitResult res;
  // ---- order along the curve
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  if (is_simple(p, order)) {
    res.ordered = true;
    res.order_method = "rows in file order (the polygon through them is simple)";
  } else {
    res.ordered = false;
    order = tour(p);
    std::size_t ea = 0, eb = 0;
    if (!is_simple(p, order, &ea, &eb))
      throw InputError(source + ": cannot order the samples along one closed curve (the shortest tour found crosses "
                       "itself between lines " + line(order[ea]) + " and " + line(order[eb]) + ")");
    res.order_method = "rows not in order: ordered by a nearest-neighbour tour improved by 2-opt";
  }
  if (signed_area(p, order) < 0) std::reverse(order.begin(), order.end());
  // ---- closed? the longest gap against the median spacing
  std::vector<double> edge(n);
  for (std::size_t i = 0; i < n; ++i) edge[i] = (p[order[(i + 1) % n]] - p[order[i]]).norm();
  {
    std::vector<double> sorted = edge;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(n / 2), sorted.end());
    const double med = sorted[n / 2];
    const std::size_t g = static_cast<std::size_t>(std::max_element(edge.begin(), edge.end()) - edge.begin());
    if (edge[g] > params.max_gap * med)
      throw InputError(source + ": the samples do not close: lines " + line(order[g]) + " and " +
                       line(order[(g + 1) % n]) + " are neighbours along the curve but " + fmt(edge[g]) + " m apart, " +
                       fmt(edge[g] / med, 3) + " times the median spacing " + fmt(med) + " m (--max-gap " +
                       fmt(params.max_gap, 3) + "); sample the whole perimeter");
  }
  res.order = order;
  // The blob model's refusal, quoted after the polar model's reason.
  auto without_source = [&](const InputError& e) {
    const std::string why = e.what();
    return why.substr(std::min(why.size(), source.size() + 2));  // "SOURCE: ..."
  };
  if (params.model == FitModel::blobs) return fit_blobs(pts, order, params, source, std::move(res));
  const FitResult ordered = res;  // for the blob model, if the polar one cannot serve

  // ---- centre: the kernel of the polygon simplified within the tolerance
  // (noise below it does not count), shrunk to half its inradius
  const std::vector<std::size_t> keep = simplify(p, order, params.tolerance);
  std::vector<EdgeLine> lines;
  for (std::size_t k = 0; k < keep.size(); ++k) {
    const Vec2 a = p[order[keep[k]]], b = p[order[keep[(k + 1) % keep.size()]]];
    const Vec2 d = (b - a).normalized();
    const Vec2 nrm(-d.y(), d.x());
    lines.push_back({nrm, nrm.dot(a), k});
  }
  const Vec2 blo = lo - Vec2(extent, extent), bhi = hi + Vec2(extent, extent);
  auto margin_at = [&](const Vec2& c, std::size_t* worst) {
    double m = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < lines.size(); ++k) {
      const double v = lines[k].n.dot(c) - lines[k].b;
      if (v < m) { m = v; if (worst) *worst = k; }
    }
    return m;
  };
  double tlo = -extent, thi = extent;
  for (int it = 0; it < 80; ++it) {
    const double t = 0.5 * (tlo + thi);
    if (kernel(lines, blo, bhi, t).empty()) thi = t; else tlo = t;
  }
  const double tstar = tlo;
  if (!(tstar > 1e-9 * extent) && params.model == FitModel::automatic) {
    try {
      return fit_blobs(pts, order, params, source, ordered);
    } catch (const InputError& e) {
      throw InputError(source + ": the samples are not star-shaped, and " + without_source(e));
    }
  }
  if (!(tstar > 1e-9 * extent)) {
    const std::vector<Vec2> K = kernel(lines, blo, bhi, tstar);
    const Vec2 c = K.empty() ? Vec2(0.5 * (lo + hi)) : centroid(K);
    std::size_t w = 0;
    const double m = margin_at(c, &w);
    const std::size_t a = order[keep[lines[w].i]], b = order[keep[(lines[w].i + 1) % keep.size()]];
    throw InputError(source + ": the samples are not star-shaped: no centre sees the whole curve (within the tolerance " +
                     fmt(params.tolerance) + " m); from the best centre " + pt2(c) + " the stretch from line " +
                     line(a) + " to line " + line(b) + " is seen from behind by " + fmt(-m) +
                     " m (--model blobs or auto fits outlines of any shape)");
  }
  const std::vector<Vec2> Khalf = kernel(lines, blo, bhi, 0.5 * tstar);
  Frame F;
  F.c = centroid(Khalf);
  res.centre = F.c;
  res.kernel_margin = margin_at(F.c, nullptr);

  // ---- samples in the frame of c
  F.L = 0;
  for (const auto& q : p) F.L = std::max(F.L, (q - F.c).norm());
  double zsum = 0, wsum = 0;
  std::vector<Sample> S(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = order[k];
    const double w = 0.5 * (edge[k] + edge[(k + n - 1) % n]);
    S[i].w = w;
    wsum += w;
    zsum += w * pts[i].p.z();
  }
  F.zc = zsum / wsum;
  // Sparse samples (edges longer than 1.5 P/60, P the polygon's length):
  // pseudo-samples on the polygon's edges with a tenth of the weight keep
  // the series from wandering between waypoints (e.g. a site given by its
  // corners). They shape the fit only; the tolerance is on the samples.
  std::vector<Vec3> at_xyz(n);
  for (std::size_t i = 0; i < n; ++i) at_xyz[i] = pts[i].p;
  {
    const double P = std::accumulate(edge.begin(), edge.end(), 0.0), h = P / 60.0;
    for (std::size_t k = 0; k < n; ++k) {
      if (edge[k] <= 1.5 * h) continue;
      const int m = static_cast<int>(std::ceil(edge[k] / h)) - 1;
      const Vec3 a = pts[order[k]].p, b = pts[order[(k + 1) % n]].p;
      for (int j = 1; j <= m; ++j) {
        at_xyz.push_back(a + (b - a) * (static_cast<double>(j) / (m + 1)));
        Sample ps;
        ps.w = 0.1 * edge[k] / (m + 1);
        wsum += ps.w;
        S.push_back(ps);
      }
    }
  }
  const std::size_t nS = S.size();
  F.s_min = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < nS; ++i) {
    const Vec2 u = (xy(at_xyz[i]) - F.c) / F.L;
    S[i].s = u.squaredNorm();
    S[i].r = u.norm();
    S[i].th = std::atan2(u.y(), u.x());
    S[i].w /= wsum;
    S[i].z = (at_xyz[i].z() - F.zc) / F.L;
    F.s_min = std::min(F.s_min, S[i].s);
  }
  const int k_most = params.harmonics > 0 ? params.harmonics : params.max_harmonics;  // the largest K tried below
  for (Sample& sm : S) sm.set_trig(k_most);
  res.scale = F.L;
  if (nS > n) res.notes.push_back(std::to_string(nS - n) + " pseudo-samples on long polygon edges (weight 0.1) shape the fit between sparse samples");

  // The roughness penalty acts on W's coefficients; a change dW moves Gamma
  // by about r dW / (2 W) (scaled), so it is taken relative to W's size (the
  // mean of 1/s): a thin site (W large at its narrow sides) is not over-smoothed.
  double wbar = 0;
  for (const auto& sm : S) wbar += sm.w / sm.s;
  const double lambda_w = params.smoothing / (wbar * wbar);

  // ---- the fit for K harmonics
  // More harmonics than samples is allowed: the roughness penalty then picks
  // the smoothest series through sparse waypoints (e.g. only the corners).
  const int k_cap = params.max_harmonics;
  auto build = [&](int K, Model& md, std::string& why) -> bool {
    // 1/r^2 as a Fourier series first: c0 from its minimum.
    Fourier w;
    w.K = K;
    {
      Eigen::MatrixXd A(static_cast<Eigen::Index>(nS), 2 * K + 1);
      Eigen::VectorXd y(static_cast<Eigen::Index>(nS)), sw(static_cast<Eigen::Index>(nS));
      for (std::size_t i = 0; i < nS; ++i) {
        const auto r = static_cast<Eigen::Index>(i);
        A(r, 0) = 1.0;
        for (int k = 1; k <= K; ++k) { A(r, 2 * k - 1) = S[i].cs[2 * k - 2]; A(r, 2 * k) = S[i].cs[2 * k - 1]; }  // cos, sin(k th)
        y[r] = 1.0 / S[i].s;
        sw[r] = std::sqrt(S[i].w) * S[i].s * S[i].r / 2.0;  // d(1/s) ~ 2 dr / r^3
      }
      w.beta = solve_ls(A, y, sw, K, lambda_w);
    }
    double wmin = std::numeric_limits<double>::infinity();
    const AngleGrid& grid = angle_grid();  // theta_j = 2 pi j / kAngles, as the expression below had it
    for (int j = 0; j < kAngles; ++j) wmin = std::min(wmin, w.even_at(grid, j) + w.odd_at(grid, j));
    A1 m;
    m.f.K = K;
    m.c0 = 0.5 * std::max(wmin, 0.25);
    const int Ke = K - K % 2, Ko = K % 2 ? K : K - 1;
    int n_min = std::max({Ke - 2, Ko - 3, 2});
    n_min += n_min % 2;
    m.N = n_min;
    bool ok = false;
    for (int it = 0; it < 40; ++it) {
      m.e2 = kGammaA1 * F.s_min / m.N;
      fit_a1(m, S, lambda_w);
      double gap = 0;
      const int N = blend_order(m.f, n_min, &gap);
      if (N == 0 || N < 0) { m.c0 *= 0.5; continue; }  // W - c0 not positive enough: lower c0
      if (N <= m.N) { ok = true; break; }
      m.N = N;
    }
    if (!ok) { why = "could not make alpha1 increase along every ray from the centre (P >= (1 + 1/N)|O|)"; return false; }
    md.a1 = m;
    // kappa: |grad alpha1| ~ 1 /m on Gamma (median over the samples)
    std::vector<double> g(n);
    for (std::size_t i = 0; i < n; ++i) g[i] = m.grad_norm(S[i].s, S[i]) / F.L;
    std::nth_element(g.begin(), g.begin() + static_cast<std::ptrdiff_t>(n / 2), g.end());
    md.kappa = 1.0 / g[n / 2];
    // Phi: heights at the samples' rays' crossings of the fitted alpha1 = 0
    md.M = Ke;
    md.eh2 = kGammaPhi * F.s_min / std::max(md.M, 1);
    md.ph.K = K;
    {
      Eigen::MatrixXd A(static_cast<Eigen::Index>(nS), 2 * K + 1);
      Eigen::VectorXd y(static_cast<Eigen::Index>(nS)), sw(static_cast<Eigen::Index>(nS));
      for (std::size_t i = 0; i < nS; ++i) {
        // s on Gamma along this ray: a few Newton steps on the scaled F
        double r = S[i].r;
        for (int it = 0; it < 60; ++it) {
          double Fr = 0, Ft = 0;
          m.partials(r * r, S[i], Fr, Ft);
          if (!(Fr > 0)) break;
          const double step = -m.value(r * r, S[i]) / Fr;  // Newton along the ray (F increases along it)
          r += std::clamp(step, -0.5 * r, 0.5 * r);
          if (std::abs(step) < 1e-14) break;
        }
        const double s = r * r, q2 = s / (s + md.eh2), qM = std::pow(q2, 0.5 * md.M), qM1 = qM * std::sqrt(q2);
        const auto row = static_cast<Eigen::Index>(i);
        A(row, 0) = 1.0;
        for (int k = 1; k <= K; ++k) {
          const double f = k % 2 == 0 ? qM : qM1;
          A(row, 2 * k - 1) = f * S[i].cs[2 * k - 2];  // cos(k th)
          A(row, 2 * k) = f * S[i].cs[2 * k - 1];      // sin(k th)
        }
        y[row] = S[i].z;
        sw[row] = std::sqrt(S[i].w);
      }
      md.ph.beta = solve_ls(A, y, sw, K, params.smoothing);
    }
    md.alpha1 = a1_text(m, F, md.kappa);
    md.phi = phi_text(md.ph, md.M, md.eh2, F);
    try {
      (void)curve::Expression::compile(md.alpha1);
      (void)curve::Expression::compile(md.phi);
    } catch (const curve::ExpressionError& e) {
      why = std::string("the expression for K = ") + std::to_string(K) + " is too large: " + e.what();
      return false;
    }
    return true;
  };

  // Approximate distance of every sample for a model (first order: F/|grad F|
  // across, the height error along z), to choose K cheaply.
  auto approx_max = [&](const Model& md) {
    double worst = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double dr = md.a1.value(S[i].s, S[i]) / md.a1.grad_norm(S[i].s, S[i]) * F.L;
      const double s = S[i].s, q2 = s / (s + md.eh2), qM = std::pow(q2, 0.5 * md.M), qM1 = qM * std::sqrt(q2);
      double h = md.ph.beta[0];
      for (int k = 1; k <= md.ph.K; ++k)
        h += (k % 2 == 0 ? qM : qM1) * (md.ph.beta[2 * k - 1] * S[i].cs[2 * k - 2] + md.ph.beta[2 * k] * S[i].cs[2 * k - 1]);
      const double dz = (h - S[i].z) * F.L;
      worst = std::max(worst, std::hypot(dr, dz));
    }
    return worst;
  };

  const int k_lo = params.harmonics > 0 ? params.harmonics : 1;
  const int k_hi = params.harmonics > 0 ? params.harmonics : std::min(params.max_harmonics, k_cap);
  Model best;
  bool have = false;
  double best_max = std::numeric_limits<double>::infinity();
  Distances bestD;
  std::string why_stop;
  for (int K = k_lo; K <= k_hi; ++K) {
    Model md;
    std::string why;
    if (!build(K, md, why)) { why_stop = why; if (have) break; continue; }
    if (params.harmonics == 0 && K < k_hi && approx_max(md) > 0.9 * params.tolerance) continue;
    const auto a1 = curve::make_expression_function(md.alpha1);
    const auto ph = curve::make_expression_function(md.phi);
    Distances D = distances(*a1, *ph, F, pts);
    const double mx = *std::max_element(D.d.begin(), D.d.end());
    if (mx < best_max) { best_max = mx; best = md; bestD = std::move(D); have = true; }
    if (mx <= params.tolerance) break;
  }
  if (!have && params.model == FitModel::automatic) {
    // No polar model at all (e.g. a thin strip): the blob model, or both reasons.
    try {
      FitResult b = fit_blobs(pts, order, params, source, ordered);
      b.notes.insert(b.notes.begin(), "star-shaped, but no polar model could be built (" + why_stop + "): the blob model instead");
      return b;
    } catch (const InputError& e) {
      throw InputError(source + ": no curve could be built: " + why_stop + "; and " + without_source(e));
    }
  }
  if (!have) throw InputError(source + ": no curve could be built: " + why_stop);
  res.alpha1 = best.alpha1;
  res.phi = best.phi;
  res.kappa = best.kappa;
  res.c0 = best.a1.c0;
  res.eps2 = best.a1.e2;
  res.harmonics = best.a1.f.K;
  res.blend_order = best.a1.N;
  res.distance = bestD.d;
  res.nearest = bestD.nearest;
  res.gamma = bestD.loop;
  res.max_distance = best_max;
  double ss = 0;
  for (std::size_t i = 0; i < n; ++i) {
    ss += bestD.d[i] * bestD.d[i];
    if (bestD.d[i] > bestD.d[res.worst]) res.worst = i;
  }
  res.rms_distance = std::sqrt(ss / static_cast<double>(n));
  res.within_tolerance = best_max <= params.tolerance;
  for (std::size_t j = 0; j < res.gamma.size(); ++j) res.length += (res.gamma[(j + 1) % res.gamma.size()] - res.gamma[j]).norm();
  // A result that overflowed is refused, never written (fuzz: a sample at
  // z = 3e157 gave a Gamma of length inf; tests/fuzz/regressions/fit/).
  if (!std::isfinite(res.length) || !(res.length > 0.0) || !std::isfinite(res.max_distance) ||
      !std::isfinite(res.rms_distance)) {
    double big = 0.0;
    for (const auto& sp : pts) big = std::max(big, sp.p.cwiseAbs().maxCoeff());
    throw InputError(source + ": the fitted curve is not finite (Gamma's length overflows): samples as far out as " + fmt(big) +
                     " m overflow the fit; expected coordinates of a site, well below 1e150 m");
  }
  if (params.harmonics == 0)
    res.notes.push_back("K = " + std::to_string(res.harmonics) + ": the fewest harmonics that bring every sample within " +
                        fmt(params.tolerance) + " m" + (res.within_tolerance ? "" : " (none did, up to K = " + std::to_string(k_hi) + ")"));
  if (!why_stop.empty()) res.notes.push_back("a K was skipped: " + why_stop);
  // auto: a star-shaped outline that no K fits within the tolerance (sharp
  // corners far from the centre) gets the blob model too; the closer fit is kept.
  if (params.model == FitModel::automatic && !res.within_tolerance) {
    try {
      FitResult b = fit_blobs(pts, order, params, source, ordered);
      if (b.max_distance < res.max_distance) {
        b.notes.insert(b.notes.begin(), "star-shaped, but the polar model misses a sample by " + fmt(res.max_distance) +
                                            " m (K = " + std::to_string(res.harmonics) + "): the blob model instead");
        return b;
      }
    } catch (const InputError&) {
      // no blob model either: the polar result stands, with its distances
    }
  }
  return res;
}

}  // namespace perimeter::analysis
