// SPDX-License-Identifier: MIT
// `perimeter check`: every finding of the report, in the order of docs/check.md
// (the curve's form, Assumptions 1-3, Theorem 1, the parameters, the capacity).
// The parts: check_region.cpp (the region and Gamma), check_assumption2.cpp
// (critical points), check_assumption3.cpp (pairs), check_simulations.cpp (the
// checks that simulate), check_report.cpp (text and JSON).
#include "perimeter/analysis/check.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "perimeter/analysis/capacity.hpp"
#include "perimeter/analysis/check_internal.hpp"
#include "perimeter/io/scenario_rules.hpp"

namespace perimeter::analysis {

using namespace check_detail;

CheckReport check_scenario(const io::Scenario& sc, const CheckOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  CheckReport rep;
  rep.scenario = sc.source;
  rep.robots = sc.robots.size();
  const curve::Curve& c = sc.curve;
  const double rt = sc.team.augmented_radius, eps = sc.team.epsilon;
  const double d1 = 2.0 * rt + eps;
  const FindingAdder add{rep};

  rep.region = find_region(sc, opt.grid_cells);
  const Region& R = rep.region;
  const LevelSet& ls = R.gamma;
  const double W = std::max(R.box.width(), R.box.height());
  const std::string box_s = "search box x in [" + fmt(R.box.x0) + ", " + fmt(R.box.x1) + "], y in [" + fmt(R.box.y0) +
                            ", " + fmt(R.box.y1) + "]";

  // ---- the curve's form (Sec. 2, eqs. 2-3)
  add("curve", "alpha1_planar", Status::pass, "alpha1 depends on x and y only (the expression grammar has no z)");
  add("curve", "sigma", Status::pass, "sigma = " + fmt(c.sigma()) + " != 0: alpha2 = sigma z - Phi(x, y) (eq. 2)");
  std::size_t closed = 0, open = 0;
  for (const auto& k : ls.components) (k.closed ? closed : open) += 1;
  if (R.grid.non_finite > 0) {
    // where?
    Vec2 where(0, 0);
    bool in_fp = false;
    for (int j = 0; j <= R.grid.ny; ++j)
      for (int i = 0; i <= R.grid.nx; ++i)
        if (!std::isfinite(R.grid.at(i, j))) {
          const Vec2 p = R.grid.node(i, j);
          if (!in_fp) where = p;
          const double d = 0.0;
          (void)d;
        }
    add("curve", "defined", Status::warn,
        "alpha1 is not finite at " + std::to_string(R.grid.non_finite) + " grid node(s) of the " + box_s + ", e.g. at " + pt(where));
  }
  if (ls.components.empty()) {
    add("curve", "components", Status::fail, "alpha1 = 0 has no point in the " + box_s + ": there is no curve");
  } else if (closed == 1 && open == 0) {
    add("curve", "components", Status::pass,
        "alpha1 = 0 is one closed curve in the " + box_s + " (xy length " + fmt(ls.components[0].length) + " m)");
  } else {
    std::string m = "alpha1 = 0 has " + std::to_string(ls.components.size()) + " component(s) in the " + box_s + " (" +
                    std::to_string(closed) + " closed, " + std::to_string(open) + " open branch(es) reaching the box boundary); Gamma must be one simple closed curve:";
    std::vector<Vec3> w;
    for (std::size_t k = 0; k < ls.components.size() && k < 6; ++k) {
      const auto& comp = ls.components[k];
      Vec2 lo = comp.points[0], hi = comp.points[0];
      for (const auto& p : comp.points) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
      m += " [" + std::to_string(k + 1) + "] " + (comp.closed ? "closed" : "open") + ", through " + pt(comp.points[0]) +
           ", x in [" + fmt(lo.x()) + ", " + fmt(hi.x()) + "], y in [" + fmt(lo.y()) + ", " + fmt(hi.y()) + "]";
      if (!comp.closed) m += " (leaves the box near " + pt(comp.points.back()) + ")";
      w.push_back(lift(c, comp.points[0]));
    }
    add("curve", "components", Status::fail, m, w);
  }
  if (!ls.components.empty()) {
    const double L = lifted_length(c, ls.components[0]);
    rep.gamma_length = std::isfinite(L) ? L : 0.0;
  }

  // ---- Assumption 2 (critical points) first: other checks use it.
  rep.critical_points = find_critical_points(c.alpha1(), R);
  auto cp_s = [&](const CriticalPoint& cp) {
    if (cp.points <= 1) return pt(cp.p);
    return "a set of " + std::to_string(cp.points) + " degenerate critical points (a ring or curve of them) through " + pt(cp.p) +
           ", x in [" + fmt(cp.lo.x()) + ", " + fmt(cp.hi.x()) + "], y in [" + fmt(cp.lo.y()) + ", " + fmt(cp.hi.y()) + "],";
  };
  const bool constant = rep.critical_points.size() == 1 && rep.critical_points[0].kind == "constant";
  std::vector<const CriticalPoint*> on_gamma, attracting_in, attracting_out, flat_in;
  for (const auto& cp : rep.critical_points) {
    if (cp.effect == "on Gamma") on_gamma.push_back(&cp);
    else if (cp.effect == "attracting") (cp.in_B ? attracting_in : attracting_out).push_back(&cp);
    else if (cp.effect == "flat" && cp.in_B) flat_in.push_back(&cp);
  }
  if (!on_gamma.empty()) {
    std::string m = "grad alpha1 = 0 on Gamma (the curve touches or crosses itself there; Assumption 2 and Lemma 3 fail) at";
    std::vector<Vec3> w;
    for (const auto* p : on_gamma) { m += " " + (p->points > 1 ? cp_s(*p) : pt(lift(c, p->p))); w.push_back(lift(c, p->p)); }
    add("curve", "simple", Status::fail, m, w);
  } else if (!ls.components.empty() && ls.median_grad > 0 && ls.min_grad < 1e-3 * ls.median_grad) {
    add("curve", "simple", Status::warn,
        "near-singular point on Gamma: |grad alpha1| = " + fmt(ls.min_grad) + " at " + pt(ls.min_grad_point) +
            " (median on Gamma " + fmt(ls.median_grad) + ")",
        {lift(c, ls.min_grad_point)});
  } else if (!ls.components.empty()) {
    add("curve", "simple", Status::pass,
        "no self-touching: min |grad alpha1| on Gamma = " + fmt(ls.min_grad) + " at " + pt(ls.min_grad_point) +
            " (median " + fmt(ls.median_grad) + ")");
  }

  // Gamma lifted to 3D (z = Phi / sigma), the main component.
  std::vector<Vec3> loop;
  bool lift_finite = true;
  if (!ls.components.empty())
    for (const auto& p : ls.components[0].points) {
      loop.push_back(lift(c, p));
      lift_finite = lift_finite && loop.back().allFinite();
    }
  if (!lift_finite) {
    add("curve", "lifted", Status::fail,
        "z = Phi / sigma is not finite on Gamma (sigma = " + fmt(c.sigma()) + "): Gamma has no point in 3D (its length, the capacity and the speed on it are undefined)");
    loop.clear();
    rep.gamma_length = 0.0;
  }
  const double rsum = worst_radius_sum(sc);
  // ---- Gamma's self-distance: two branches closer than r_i + r_j collide
  // when two robots pass them together (the integral curve of one, Gamma
  // itself, passes within r_i + r_j of the other: Assumption 3 (i) fails
  // on Gamma); closer than 2r~ + eps they block each other (capacity).
  if (loop.size() > 8) {
    // Branches: pairs farther apart along Gamma than pi/2 (2r~ + eps). Two
    // robots closer than that along the arc are within 2r~ + eps of each
    // other in 3D anyway on a gently curved Gamma (and a tight turn is the
    // capacity's business, the chord packing), so a pair of points of
    // Gamma that close is not two branches.
    rep.self_distance = gamma_self_distance(loop, 0.5 * M_PI * d1);
    const SelfDistance& sd = rep.self_distance;
    if (!sd.found) {
      add("curve", "self_distance", Status::pass, "Gamma has no two branches facing each other (no double normal between points more than pi/2 (2r~ + eps) = " + fmt(0.5 * M_PI * d1) + " m apart along it)");
    } else {
      CounterExample ce;
      ce.positions = {sd.a, sd.b};
      ce.distance = sd.distance;
      const std::string where = "Gamma passes " + fmt(sd.distance) + " m from itself between " + pt(sd.a) + " and " + pt(sd.b) +
                                " (" + fmt(sd.arc) + " m apart along it)";
      if (sd.distance <= rsum) {
        ce.limit = rsum;
        add("curve", "self_distance", Status::fail,
            where + ": not more than r_i + r_j = " + fmt(rsum) + " m: two robots passing there together collide (a waist the team cannot pass; Assumption 3 (i) fails on Gamma)",
            {sd.a, sd.b});
        rep.findings.back().counter_example = ce;
      } else if (sd.distance < d1) {
        ce.limit = d1;
        add("curve", "self_distance", Status::warn,
            where + ": less than 2r~ + eps = " + fmt(d1) + " m: robots on the two branches block each other there (fewer robots fit, see capacity)",
            {sd.a, sd.b});
        rep.findings.back().counter_example = ce;
      } else {
        add("curve", "self_distance", Status::pass, where + ": more than 2r~ + eps = " + fmt(d1) + " m");
      }
    }
  }

  // ---- Assumption 1
  {
    const std::size_t n = sc.robots.size();
    double closest = std::numeric_limits<double>::infinity();
    std::size_t ci = 0, cj = 0, close_pairs = 0;
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](auto a, auto b) { return sc.robots[a].position.x() < sc.robots[b].position.x(); });
    for (std::size_t a = 0; a < n; ++a) {
      for (std::size_t b = a + 1; b < n; ++b) {
        const auto& p = sc.robots[order[a]].position;
        const auto& q = sc.robots[order[b]].position;
        if (q.x() - p.x() > std::max(d1, closest)) break;
        const double d = (p - q).norm();
        if (d <= d1) ++close_pairs;
        if (d < closest) { closest = d; ci = order[a]; cj = order[b]; }
      }
    }
    if (n < 2) {
      add("assumption1", "separation", Status::pass, "one robot: no pair to separate");
    } else if (closest > d1) {
      add("assumption1", "separation", Status::pass,
          "initial separations > 2r~ + eps = " + fmt(d1) + " m (closest: " + fmt(closest) + " m, robots " +
              std::to_string(sc.robots[ci].id) + " and " + std::to_string(sc.robots[cj].id) + ")");
    } else {
      add("assumption1", "separation", Status::fail,
          std::to_string(close_pairs) + " pair(s) start within 2r~ + eps = " + fmt(d1) + " m; closest: robots " +
              std::to_string(sc.robots[ci].id) + " at " + pt(sc.robots[ci].position) + " and " +
              std::to_string(sc.robots[cj].id) + " at " + pt(sc.robots[cj].position) + ", " + fmt(closest) + " m apart",
          {sc.robots[ci].position, sc.robots[cj].position});
    }
    const double gtol = 1e-6 * (ls.median_grad > 0 ? ls.median_grad : 1.0);
    std::vector<Vec3> flat;
    std::string fm;
    for (const auto& r : sc.robots) {
      const curve::CurveSample s = c.evaluate(r.position);
      if (!(s.grad_alpha1.norm() > gtol)) {
        flat.push_back(r.position);
        if (flat.size() <= 5) fm += " robot " + std::to_string(r.id) + " at " + pt(r.position) + ";";
      }
    }
    if (flat.empty()) add("assumption1", "gradient", Status::pass, "grad alpha1 != 0 at every start");
    else add("assumption1", "gradient", Status::fail, "grad alpha1 = 0 (a critical point of alpha1) at the start of" + fm, flat);
    std::string bm = "B = {" + fmt(R.C1) + " < alpha1 < " + fmt(R.C2) + ", " + fmt(R.D1) + " < alpha2 < " + fmt(R.D2) +
                     "} holds every start (each robot's alpha1^2 and alpha2^2 never increase under eq. 4)";
    if (R.footprint_bounded) {
      add("assumption1", "region", Status::pass, bm + "; its xy footprint is bounded (" + fmt(R.footprint_area) + " m^2)");
    } else {
      add("assumption1", "region", Status::fail,
          bm + ", but its xy footprint reaches the " + box_s + ": B is not bounded (alpha1 does not grow away from the curve?)");
    }
  }

  // ---- Assumption 2 verdict
  {
    std::size_t rep_n = 0, sad = 0;
    for (const auto& cp : rep.critical_points) {
      if (!cp.in_B) continue;
      rep_n += cp.effect == "repelling";
      sad += cp.effect == "saddle";
    }
    if (constant) {
      const CriticalPoint& k = rep.critical_points[0];
      add("assumption2", "critical_points", Status::fail,
          "alpha1 is constant on the region (alpha1 = " + fmt(k.alpha1) + " on the " + box_s +
              "): grad alpha1 = 0 everywhere, no curve to converge to and no direction to move in",
          {Vec3(k.p.x(), k.p.y(), 0.0)});
    } else if (!attracting_in.empty()) {
      std::string m = "critical point(s) of alpha1 in B that attract the flow -grad(alpha1^2) (robots can stop there off Gamma):";
      std::vector<Vec3> w;
      for (const auto* p : attracting_in) {
        m += " " + cp_s(*p) + " local " + p->kind + " of alpha1 with alpha1 = " + fmt(p->alpha1) + ";";
        w.push_back({p->p.x(), p->p.y(), 0.0});
      }
      add("assumption2", "critical_points", Status::fail, m, w);
    } else if (!on_gamma.empty()) {
      add("assumption2", "critical_points", Status::fail, "grad alpha1 = 0 on Gamma (see curve.simple)");
    } else {
      std::string m = std::to_string(rep.critical_points.size()) + " critical point(s) of alpha1 in the search box; in B: " +
                      std::to_string(rep_n) + " repelling, " + std::to_string(sad) + " saddle(s), none attracting";
      for (const auto& cp : rep.critical_points)
        if (cp.in_B) m += "; " + cp_s(cp) + " " + cp.kind + ", alpha1 = " + fmt(cp.alpha1) + ", " + cp.effect;
      for (const auto& cp : rep.critical_points)
        if (!cp.in_B && cp.effect != "attracting") m += "; outside B: " + cp_s(cp) + " " + cp.kind + ", alpha1 = " + fmt(cp.alpha1) + ", " + cp.effect;
      if (!attracting_out.empty()) {
        m += "; attracting but outside B (|alpha1| there exceeds what robots starting in B can reach):";
        for (const auto* p : attracting_out) m += " " + cp_s(*p) + " alpha1 = " + fmt(p->alpha1);
      }
      add("assumption2", "critical_points", Status::pass, m);
    }
    if (!flat_in.empty() && !constant) {
      std::string m = "degenerate critical point(s) in B whose effect could not be decided:";
      for (const auto* p : flat_in) m += " " + cp_s(*p);
      add("assumption2", "degenerate", Status::warn, m);
    }
  }

  // ---- Assumption 3
  rep.assumption3 = check_assumption3(sc, R, opt.pairs, opt.seed);
  {
    const auto& a3 = rep.assumption3;
    const std::string base = std::to_string(a3.holds) + " of " + std::to_string(a3.pairs) + " sampled pairs (" +
                             fmt(100.0 * a3.fraction(), 5) + "%) at distance 2r~ = " + fmt(2 * rt) +
                             " in B separate to 2r~ + eps without touching ((i)-(ii))" +
                             (a3.handovers ? "; in " + std::to_string(a3.handovers) +
                                                 " of them (iii) fails literally (e.g. robots stacked vertically) and the priority passes to the other robot, which then escapes (Def. 6, Lemma 2)"
                                           : std::string("; (iii) holds throughout")) +
                             (a3.ties ? "; " + std::to_string(a3.ties) + " pair(s) tied (Def. 6: |Lambda_12 - Lambda_21| within the tie band, the id decides) examined in both orders"
                                      : std::string());
    if (a3.pairs == 0) {
      add("assumption3", "pairs", Status::warn, "no pair at distance 2r~ could be sampled in B (B too thin?)");
    } else if (a3.holds == a3.pairs) {
      add("assumption3", "pairs", Status::pass, base);
    } else {
      std::string m = base + "; worst counter-examples (q1 has priority):";
      std::vector<Vec3> w;
      for (const auto& f : a3.worst) {
        m += " q1 = " + pt(f.q1) + ", q2 = " + pt(f.q2) + ": " + f.reason + " at " + pt(f.at) + ";";
        w.push_back(f.q1);
      }
      add("assumption3", "pairs", Status::fail, m, w);
    }
  }

  // ---- Assumption 3 with the real dynamics (check_simulations.cpp)
  check_pair_dynamics(sc, opt, loop, rep);

  // ---- Theorem 1 from the scenario's own starts (check_simulations.cpp)
  check_team_rollouts(sc, opt, rep);

  // ---- parameters
  {
    // The rules the reader applies too (io/scenario_rules.hpp).
    std::vector<Vec3> low;
    std::string lm;
    double minR = std::numeric_limits<double>::infinity();
    for (const auto& r : sc.robots) minR = std::min(minR, r.params.sensing_radius);
    for (const std::size_t i : io::rules::low_sensing(sc)) {
      const auto& r = sc.robots[i];
      low.push_back(r.position);
      if (low.size() <= 5) lm += " robot " + std::to_string(r.id) + " (R = " + fmt(r.params.sensing_radius) + ")";
    }
    if (low.empty()) add("parameters", "sensing_radius", Status::pass, "R_i > 2r~ + eps = " + fmt(d1) + " for every robot (min R_i = " + fmt(minR) + "): the modulation is continuous (Sec. 3)");
    else add("parameters", "sensing_radius", Status::fail,
             std::to_string(low.size()) + " robot(s) with R_i <= 2r~ + eps = " + fmt(d1) + ":" + lm +
                 ": delta_ij is 0 for every detected neighbour and the modulation jumps at the sensing boundary (Sec. 3 needs R_i > 2r~ + eps)", low);
    const io::rules::Def2 def2 = io::rules::def2(sc);  // violated: the reader refused the scenario
    if (def2.verdict == io::rules::Def2::Verdict::holds) add("parameters", "augmented_radius", Status::pass, "r~ = " + fmt(rt) + " > r_i + max r_j = " + fmt(def2.need) + " (Def. 2)");
    else add("parameters", "augmented_radius", Status::pass, "r~ = " + fmt(rt) + " = r_i + max r_j = " + fmt(def2.need) + " (the boundary of Def. 2, as in the paper's Sec. 5.3)");
    const double step = sc.team.v_max * sc.simulation.dt;
    switch (io::rules::step(sc)) {
      case io::rules::Step::robot_can_cross:
        add("parameters", "step", Status::fail, "v_max dt = " + fmt(step) + " m >= eps = " + fmt(eps) + " m: a robot can cross the emergency band [2r~, 2r~ + eps] of Def. 4 in one step");
        break;
      case io::rules::Step::pair_can_cross:
        add("parameters", "step", Status::warn, "2 v_max dt = " + fmt(2 * step) + " m >= eps = " + fmt(eps) + " m: two robots closing head-on can cross the emergency band in one step");
        break;
      case io::rules::Step::safe:
        add("parameters", "step", Status::pass, "v_max dt = " + fmt(step) + " m, 2 v_max dt = " + fmt(2 * step) + " m < eps = " + fmt(eps) + " m: no pair crosses the emergency band in one step");
        break;
    }
    // The sensing layer (docs/sensing.md): every guarantee above assumes exact detection.
    if (!sc.sensing.is_default()) {
      add("parameters", "sensing", Status::warn,
          "this certificate assumes exact sensing (every robot within R_i detected at its exact current position at "
          "every control step, as Theorem 1 and Assumptions 1-3 do), and the runs above use it; this scenario's "
          "sensing (" + io::sensing_summary(sc.sensing) + ") is not covered");
    }
    // Even spacing (docs/spacing.md) scales each command's magnitude; the
    // certificate's runs and speeds are the paper's controller's.
    if (sc.spacing.enabled) {
      std::string lowered;  // the reader's note when it lowered the default v_c (io/scenario.cpp)
      for (const std::string& n : sc.notes) {
        if (n.rfind("spacing.nominal_speed", 0) == 0) lowered = "; here " + n;
      }
      add("parameters", "spacing", Status::warn,
          "even spacing is on: each command is the paper's scaled to the ring's speed (docs/spacing.md argues "
          "Lemmas 1-4 and Theorem 1 still hold for that positive bounded multiple), but the runs and speeds of "
          "this certificate are the paper's controller's, and near the capacity bound Def. 3 slows a team at "
          "even spacing (spacing.nominal_speed's default is then lowered to what it reaches, and `perimeter run` "
          "prints it as a note; a nominal speed given above it is not reached): spacing is not covered" + lowered);
    }
    // Simulated failures: a robot that stops in place is an obstacle with
    // Def. 6 priority that the others cannot overtake (docs/spacing.md).
    if (!sc.failures.empty()) {
      std::size_t stops = 0;
      for (const auto& f : sc.failures) stops += f.mode == config::FailureMode::stop ? 1 : 0;
      add("parameters", "failures", Status::warn,
          std::to_string(sc.failures.size()) + " robot failure(s) in the scenario (" + std::to_string(stops) +
              " stopping in place): the guarantees are for a team that keeps flying; a robot stopped on Gamma "
              "blocks the robots behind it (they cannot overtake it), so convergence of the others is not "
              "covered");
    }
    // The velocity limit (docs/saturation.md): normalize undoes eq. (5)'s slowdown.
    switch (sc.team.saturation) {
      case control::Saturation::normalize:
        add("parameters", "saturation", Status::warn,
            "saturation normalize (the paper's v_max u / |u|) keeps |v| = v_max for a robot that yields: the "
            "slowdown of eq. (5) is undone until rho = 0, yielding robots tail the one ahead and teams well under "
            "capacity often never converge (measured: 47% of 256 random teams converged, against 99% with "
            "saturation scaled, docs/saturation.md); scaled is the paper's normalisation for a free robot that "
            "keeps the slowdown");
        break;
      case control::Saturation::clip:
        add("parameters", "saturation", Status::pass,
            "saturation clip: u min(1, v_max / |u|) (where |u| >> v_max it undoes eq. (5)'s slowdown as normalize "
            "does; saturation scaled converges most reliably, docs/saturation.md)");
        break;
      case control::Saturation::scaled:
        add("parameters", "saturation", Status::pass,
            "saturation scaled: v_max u / max(|u|, |u_free|): a free robot at v_max, a yielding one slowed by eq. (5)");
        break;
    }
    // Lemma 3: grad alpha1, grad alpha2 linearly independent on Gamma <=> |t| > 0.
    double min_t = std::numeric_limits<double>::infinity(), med_t = 0.0;
    Vec3 where(0, 0, 0);
    std::vector<double> ts;
    for (const auto& comp : ls.components)
      for (const auto& p : comp.points) {
        const Vec3 q = lift(c, p);
        const double t = c.evaluate(q).tangent.norm();
        if (!std::isfinite(t)) continue;
        ts.push_back(t);
        if (t < min_t) { min_t = t; where = q; }
      }
    if (!ts.empty()) { std::nth_element(ts.begin(), ts.begin() + ts.size() / 2, ts.end()); med_t = ts[ts.size() / 2]; }
    if (ts.empty()) add("parameters", "lemma3", Status::fail, "no point of Gamma to check Lemma 3 on");
    else if (!on_gamma.empty() || !(min_t > 1e-9 * med_t)) add("parameters", "lemma3", Status::fail, "grad alpha1 and grad alpha2 are dependent on Gamma: |t| = " + fmt(min_t) + " at " + pt(where), {where});
    else add("parameters", "lemma3", Status::pass, "grad alpha1 and grad alpha2 independent on Gamma: min |t| = " + fmt(min_t) + " at " + pt(where) + " (median " + fmt(med_t) + ")");
    (void)W;
    // Circulation speed on Gamma: alone on Gamma a robot's u = rho t = t.
    if (!loop.empty()) {
      const double vmax = sc.team.v_max;
      std::vector<double> v;
      double vmin = std::numeric_limits<double>::infinity();
      Vec3 wmin(0, 0, 0);
      for (const auto& q : loop) {
        const double t = c.evaluate(q).tangent.norm();
        if (!std::isfinite(t)) continue;
        const double sp = control::limited_speed(t, t, vmax, sc.team.saturation);  // a free robot: |u| = |u_free| = |t|
        v.push_back(sp);
        if (sp < vmin) { vmin = sp; wmin = q; }
      }
      if (!v.empty()) {
        std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
        rep.speed = {vmin, v[v.size() / 2], vmax, wmin};
        const std::string m = "alone on Gamma a robot moves at |u| = |t| limited to v_max = " + fmt(vmax) + " m/s (" +
                              control::to_string(sc.team.saturation) + "): min " + fmt(vmin) + " m/s at " + pt(wmin) + ", median " +
                              fmt(rep.speed.median) + " m/s";
        if (rep.speed.median < 0.5 * vmax)
          add("parameters", "circulation_speed", Status::warn,
              m + ": the team circulates far below v_max (|grad alpha1 x grad alpha2| is small on Gamma; scale alpha1 or alpha2 up to circulate faster)", {wmin});
        else add("parameters", "circulation_speed", Status::pass, m);
      }
    }
  }

  // ---- capacity estimate (Lemma 2's N_max): the chord packing
  if (!loop.empty()) {
    const double L = lifted_length(c, ls.components[0]);
    rep.gamma_length = std::isfinite(L) ? L : 0.0;
    const double arc = std::isfinite(L) ? std::floor(L / d1) : 0.0;
    rep.capacity_bound = arc >= 0 && arc < 1e9 ? static_cast<int>(arc) : 0;
    rep.capacity.arc_bound = rep.capacity_bound;
    // Beyond 2e5 robots the packing costs seconds; on such a long curve the
    // arc bound stands in (said in the message).
    const bool packed = rep.capacity.arc_bound <= 200000;
    rep.capacity.chord_bound = packed ? chord_packing(loop, d1) : rep.capacity.arc_bound;
    const int N = static_cast<int>(sc.robots.size());
    const int chord = std::min(rep.capacity.arc_bound, rep.capacity.chord_bound);
    // The spacing at the packing (a bisection of packings): skipped for
    // very long curves (then the bound is the packing itself).
    double spacing = 0.0;
    bool waist = false;
    // (the spacing bisection costs ~25 packings: for more than 5000 robots
    // the packing itself is the bound, the conservative side)
    rep.capacity.bound = chord <= 5000 ? convergence_bound(loop, d1, chord, &spacing, &waist) : chord;
    const int K = rep.capacity.bound;
    const std::string m = "Gamma is " + fmt(rep.gamma_length) + " m long; at pairwise distance 2r~ + eps = " + fmt(d1) +
                          " m at most " + std::to_string(rep.capacity.chord_bound) + " robots fit on it (" +
                          (packed ? "chord packing" : "the arc bound: more than 2e5 robots, not packed") + "; arc bound floor(L / (2r~ + eps)) = " +
                          std::to_string(rep.capacity.arc_bound) + ")" +
                          (spacing > 0 ? ", and " + std::to_string(chord) + " can be spread at most " + fmt(spacing) + " m apart (" +
                                             fmt(spacing / d1, 3) + " (2r~ + eps); " + (spacing < kSpacingMargin * d1 ? "less" : "not less") +
                                             " than the " + fmt(kSpacingMargin, 3) + " (2r~ + eps) a ring of yielding robots needs to circulate)"
                                       : std::string()) +
                          (waist ? "; a waist narrower than 2r~ + eps (curve.self_distance) costs one more" : "") +
                          ": the convergence bound is " + std::to_string(rep.capacity.bound);
    if (N >= K && N > 1)
      add("capacity", "team_size", Status::fail,
          "the team of " + std::to_string(N) + " is at or above the convergence bound: " + m +
              "; a team that fills the curve has no room to circulate: predicted deadlock (Lemma 2; Theorem 1's convergence fails). At most " +
              std::to_string(std::max(K - 1, 1)) + " robots are predicted to converge (see `perimeter capacity`)");
    else add("capacity", "team_size", Status::pass, "team of " + std::to_string(N) + " below the convergence bound: " + m);
  }
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

}  // namespace perimeter::analysis
