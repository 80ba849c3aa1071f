// SPDX-License-Identifier: MIT
// Helpers shared by the files of `perimeter check` (private to perimeter_analysis):
// the number and point formats of its messages, the radii of the team, Gamma
// lifted to 3D, the finding appender, and the checks that simulate
// (check_simulations.cpp).
#pragma once

#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "perimeter/core/format.hpp"
#include "perimeter/analysis/check.hpp"
#include "perimeter/core/types.hpp"
#include "perimeter/io/scenario.hpp"

namespace perimeter::analysis::check_detail {

// Never prints nan or inf as a figure (issue 14): a non-finite value is
// named as such.
inline std::string fmt(double v, int prec = 4) { return format::general_or_named(v, prec); }  // core/format.hpp
inline std::string pt(const Vec2& p) { return "(" + fmt(p.x()) + ", " + fmt(p.y()) + ")"; }
inline std::string pt(const Vec3& p) { return "(" + fmt(p.x()) + ", " + fmt(p.y()) + ", " + fmt(p.z()) + ")"; }

// The two largest body radii: the worst r_i + r_j of Assumption 3 (i).
inline double worst_radius_sum(const io::Scenario& sc) {
  double a = 0.0, b = 0.0;
  for (const auto& r : sc.robots) {
    const double v = r.params.radius;
    if (v > a) { b = a; a = v; } else if (v > b) { b = v; }
  }
  return sc.robots.size() > 1 ? a + b : 2.0 * a;
}

inline Vec3 lift(const curve::Curve& c, const Vec2& p) {
  return {p.x(), p.y(), c.phi().eval_grad(p.x(), p.y()).value / c.sigma()};  // eq. (2): alpha2 = 0
}

// Appends a finding (without a counter-example) to the report.
struct FindingAdder {
  CheckReport& rep;
  void operator()(std::string g, std::string n, Status s, std::string m, std::vector<Vec3> w = {}) const {
    rep.findings.push_back({std::move(g), std::move(n), s, std::move(m), std::move(w), std::nullopt});
  }
};

// Assumption 3 with the real dynamics: sampled pairs and triples of B simulated
// (findings assumption3.pair_dynamics; needs the traced loop of Gamma).
void check_pair_dynamics(const io::Scenario& sc, const CheckOptions& opt, const std::vector<Vec3>& loop, CheckReport& rep);
// Theorem 1 from the scenario's own starts: the team and perturbed copies simulated
// (finding theorem1.team).
void check_team_rollouts(const io::Scenario& sc, const CheckOptions& opt, CheckReport& rep);

}  // namespace perimeter::analysis::check_detail
