// SPDX-License-Identifier: MIT
// Assumption 3 in `perimeter check`, geometrically: sampled pairs of B at 2 r~,
// the robot with priority (Def. 6) moved along the integral curve of t while
// the other stays, until they separate to 2 r~ + eps ((i)-(iii)).
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "perimeter/analysis/check.hpp"
#include "perimeter/analysis/check_internal.hpp"
#include "perimeter/core/random.hpp"

namespace perimeter::analysis {

using namespace check_detail;

Assumption3Result check_assumption3(const io::Scenario& sc, const Region& reg, std::size_t pairs, std::uint64_t seed) {
  const curve::Curve& c = sc.curve;
  const double rt = sc.team.augmented_radius;
  const double d0 = 2.0 * rt, d1 = d0 + sc.team.epsilon;
  const double rsum = worst_radius_sum(sc);
  const double tol = std::max(0.0, sc.team.priority_tolerance);
  const Grid& G = reg.grid;
  random::Stream rng(seed);  // portable (core/random.hpp)
  const random::Uniform U;
  std::vector<std::size_t> nodes;
  for (std::size_t k = 0; k < reg.footprint.size(); ++k)
    if (reg.footprint[k]) nodes.push_back(k);
  std::vector<Vec2> curve_pts;
  for (const auto& comp : reg.gamma.components)
    for (const auto& p : comp.points)
      if (reg.in_footprint(p)) curve_pts.push_back(p);
  Assumption3Result res;
  if (nodes.empty()) return res;

  auto z_for = [&](const Vec2& p, double a2) { return (a2 + c.phi().eval_grad(p.x(), p.y()).value) / c.sigma(); };
  auto lam = [&](const Vec3& qi, const Vec3& qj, const Vec3& ti) { return (qi - qj).dot(ti); };  // Def. 6: Lambda_ij
  auto dir = [&](const Vec3& q, bool& okk) -> Vec3 {
    const Vec3 t = c.evaluate(q).tangent;
    const double n = t.norm();
    okk = std::isfinite(n) && n > 0.0;
    return okk ? Vec3(t / n) : Vec3(0, 0, 0);
  };
  const double ds = std::min(rt / 8.0, 0.05 * d1);
  const double s_max = 30.0 * d1;
  std::vector<Vec3> loop;
  if (!reg.gamma.components.empty())
    for (const auto& p : reg.gamma.components[0].points) loop.push_back(lift(c, p));
  // Pairs on Gamma: from every stride-th traced point a, each point where
  // the distance from a along the curve crosses 2 r~.
  std::vector<std::pair<Vec3, Vec3>> gamma_pairs;
  std::size_t next_gamma_pair = 0;
  if (loop.size() > 8) {
    const std::size_t stride = std::max<std::size_t>(1, loop.size() / std::max<std::size_t>(1, pairs / 8));
    for (std::size_t i = 0; i < loop.size(); i += stride) {
      const Vec3 a = loop[i];
      for (std::size_t j = 0; j < loop.size(); ++j) {
        const Vec3& p = loop[j];
        const Vec3& q = loop[(j + 1) % loop.size()];
        const double dp = (p - a).norm() - d0, dq = (q - a).norm() - d0;
        if ((dp < 0) != (dq < 0)) {
          const Vec3 b = p + dp / (dp - dq) * (q - p);
          gamma_pairs.emplace_back(a, a + d0 * (b - a).normalized());
        }
      }
    }
    // Interleave so that any prefix covers the whole curve.
    random::shuffle(gamma_pairs.begin(), gamma_pairs.end(), rng);
  }
  Vec3 pending(0, 0, 0);
  bool have_pending = false;
  std::vector<PairCase> fails;
  std::size_t attempts = 0;
  while (res.pairs < pairs && attempts < 50 * pairs) {
    ++attempts;
    have_pending = false;
    Vec3 q1;
    const bool near_curve = (attempts % 2 == 0) && !curve_pts.empty();
    if (attempts % 3 == 0 && !gamma_pairs.empty()) {
      // Both robots on Gamma, 2 r~ apart (where a converged team crowds),
      // enumerated along the traced curve.
      const auto& gp = gamma_pairs[next_gamma_pair++ % gamma_pairs.size()];
      q1 = gp.first;
      pending = gp.second;
      have_pending = true;
    } else if (near_curve) {
      const Vec2 p = curve_pts[static_cast<std::size_t>(U(rng) * static_cast<double>(curve_pts.size())) % curve_pts.size()];
      const double uy = U(rng), ux = U(rng);  // in this order (as g++ drew them), on every compiler
      const Vec2 xy = p + d0 * Vec2(ux - 0.5, uy - 0.5);
      const double lo = std::max(reg.D1, -0.5 * d1 * std::abs(c.sigma())), hi = std::min(reg.D2, 0.5 * d1 * std::abs(c.sigma()));
      q1 = Vec3(xy.x(), xy.y(), z_for(xy, lo + U(rng) * (hi - lo)));
    } else {
      const std::size_t k = nodes[static_cast<std::size_t>(U(rng) * static_cast<double>(nodes.size())) % nodes.size()];
      const int i = static_cast<int>(k % (G.nx + 1)), j = static_cast<int>(k / (G.nx + 1));
      const double uy = U(rng), ux = U(rng);  // in this order (as g++ drew them), on every compiler
      const Vec2 xy = G.node(i, j) + G.h * Vec2(ux - 0.5, uy - 0.5);
      q1 = Vec3(xy.x(), xy.y(), z_for(xy, reg.D1 + U(rng) * (reg.D2 - reg.D1)));
    }
    if (!reg.in_B(c, q1)) continue;
    // q2 at distance 2 r~ in a uniform direction.
    // Near Gamma, half the pairs side by side at one height (as on Gamma).
    const double uz = (near_curve && attempts % 4 == 0) ? 0.0 : 2.0 * U(rng) - 1.0, az = 2.0 * M_PI * U(rng);
    const double sxy = std::sqrt(std::max(0.0, 1.0 - uz * uz));
    Vec3 q2 = have_pending ? pending : Vec3(q1 + d0 * Vec3(sxy * std::cos(az), sxy * std::sin(az), uz));
    have_pending = false;
    if (!reg.in_B(c, q2)) continue;
    const Vec3 t1 = c.evaluate(q1).tangent, t2 = c.evaluate(q2).tangent;
    const double l12 = lam(q1, q2, t1), l21 = lam(q2, q1, t2);
    if (!std::isfinite(l12) || !std::isfinite(l21)) continue;
    // Def. 6 with the project's total order: within the tie band (exact
    // ties when priority_tolerance = 0) the lower id has priority, and the
    // positions do not say which robot has the lower id: such a pair is
    // examined in both orders.
    const double band = tol * 0.5 * (t1.norm() + t2.norm());
    const bool tied = std::abs(l12 - l21) <= band;
    if (l21 > l12) std::swap(q1, q2);  // q1: the one with priority (or either, on a tie)
    ++res.pairs;
    if (tied) ++res.ties;
    bool pair_holds = true, pair_handover = false;
    for (int order = 0; order < (tied ? 2 : 1); ++order) {
      const Vec3 first = order == 0 ? q1 : q2, second = order == 0 ? q2 : q1;
      // RK4 along the integral curve of t = grad a1 x grad a2 (arc length)
      // from the robot with priority while the other stays still (Fig. 3).
      // When the priority passes to the other robot ((iii) fails: the other
      // is ahead by more than the tie band) the roles swap, as the
      // controller would do (Def. 6), and the check goes on: the pair must
      // still separate to 2 r~ + eps without touching.
      Vec3 mover = first, fixed = second;
      Vec3 t_fixed = c.evaluate(second).tangent;
      std::string reason;
      Vec3 at = first;
      double severity = 0.0;
      bool escaped = false;
      int handovers = 0;
      for (double s = 0.0; s < s_max; s += ds) {
        bool o1, o2, o3, o4;
        Vec3& k = mover;
        const Vec3 k1 = dir(k, o1);
        const Vec3 k2 = dir(k + 0.5 * ds * k1, o2);
        const Vec3 k3 = dir(k + 0.5 * ds * k2, o3);
        const Vec3 k4 = dir(k + ds * k3, o4);
        if (!(o1 && o2 && o3 && o4)) {
          reason = "t = grad alpha1 x grad alpha2 vanishes: the robot with priority cannot move tangentially";
          at = k; severity = 1e3;
          break;
        }
        k += ds / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        const double dist = (k - fixed).norm();
        if (dist <= rsum) {  // (i)
          reason = "(i) the integral curve of the robot with priority passes " + fmt(dist) +
                   " m from the other, not more than r_i + r_j = " + fmt(rsum);
          at = k; severity = 100.0 + (rsum - dist);
          break;
        }
        if (dist > d1) { escaped = true; break; }  // (ii)
        const Vec3 tk = c.evaluate(k).tangent;
        const double lk = lam(k, fixed, tk), lf = lam(fixed, k, t_fixed);
        if (lf > lk + tol * 0.5 * (tk.norm() + t_fixed.norm())) {  // (iii) fails: the other robot now has priority
          if (++handovers > 8) {
            reason = "(iii) the priority keeps passing between the two robots and they never separate";
            at = k; severity = 50.0;
            break;
          }
          std::swap(mover, fixed);
          t_fixed = tk;
        }
      }
      if (escaped) { pair_handover = pair_handover || handovers > 0; continue; }
      if (reason.empty()) {
        reason = "(ii) the integral curve never takes the robots farther than 2 r~ + eps apart (followed " + fmt(s_max) + " m)";
        at = mover; severity = 1.0;
      }
      if (tied) reason += " (a tie of Def. 6: this order is the one where this robot has the lower id)";
      fails.push_back(PairCase{first, second, at, reason, severity});
      pair_holds = false;
      break;
    }
    if (pair_holds) {
      ++res.holds;
      if (pair_handover) ++res.handovers;
    }
  }
  std::stable_sort(fails.begin(), fails.end(), [](const auto& a, const auto& b) { return a.severity > b.severity; });
  // Worst few, spread out (not five copies of one spot).
  for (const auto& f : fails) {
    bool near = false;
    for (const auto& w : res.worst) near = near || (w.q1 - f.q1).norm() < d0;
    if (!near) res.worst.push_back(f);
    if (res.worst.size() >= 5) break;
  }
  return res;
}

}  // namespace perimeter::analysis
