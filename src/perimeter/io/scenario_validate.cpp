// SPDX-License-Identifier: MIT
// Checks on a resolved scenario: Def. 2's augmented radius, the sensing
// radius against 2 r~ + eps, v_max dt against eps, bodies that overlap,
// finite curve values and W (eq. (6)) at the starts, Assumption 1.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "perimeter/core/error.hpp"
#include "perimeter/io/scenario_internal.hpp"
#include "perimeter/io/scenario_rules.hpp"
#include "perimeter/core/spatial_hash.hpp"

namespace perimeter::io {

namespace scenario_detail {

namespace {

std::string robot_name(const Scenario& sc, std::size_t i) {
  std::string s = "robot " + std::to_string(sc.robots[i].id);
  if (sc.robot_lines[i] > 0) s += " (line " + std::to_string(sc.robot_lines[i]) + ")";
  return s;
}

}  // namespace

// Checks that void no guarantee are errors; those that void the paper's
// guarantees are warnings (the run still happens).
void validate(Scenario& sc) {
  const auto n = sc.robots.size();
  const double rt = sc.team.augmented_radius;
  const double d1 = 2.0 * rt + sc.team.epsilon;
  // The rules `perimeter check` reports too (io/scenario_rules.hpp).
  const rules::Def2 def2 = rules::def2(sc);
  if (def2.verdict == rules::Def2::Verdict::violated) {
    throw InputError(sc.source + ": team.augmented_radius: r~ = " + num(rt) + " must exceed r_i + max_j r_j = " +
                     num(def2.robot_need) + " for " + robot_name(sc, def2.robot) +
                     " (Def. 2: r~ = r_i + tau_i, tau_i > max r_j)");
  }
  if (def2.verdict == rules::Def2::Verdict::boundary) {
    sc.warnings.push_back("team.augmented_radius: r~ = " + num(rt) +
                           " = r_i + max_j r_j, the boundary of Def. 2 (which asks for r~ > r_i + max_j r_j), as in the paper's Sec. 5.3");
  }
  if (const std::vector<std::size_t> low = rules::low_sensing(sc); !low.empty()) {
    std::string who;
    for (std::size_t k = 0; k < low.size() && k < 5; ++k) who += (who.empty() ? "" : ", ") + robot_name(sc, low[k]);
    if (low.size() > 5) who += ", ...";
    sc.warnings.push_back("team: sensing_radius <= 2 r~ + eps = " + num(d1) + " for " + std::to_string(low.size()) +
                          " robot(s) (" + who + "): the modulation is discontinuous at the sensing boundary (Sec. 3 needs R_i > 2 r~ + eps)");
  }
  if (rules::step(sc) == rules::Step::robot_can_cross) {
    sc.warnings.push_back("control.v_max * simulation.dt = " + num(sc.team.v_max * sc.simulation.dt) +
                          " m is not below epsilon = " + num(sc.team.epsilon) +
                          " m: a robot can cross the emergency band of Def. 4 in one step");
  }
  check_no_overlap(sc.robots, sc.source, sc.robot_lines);
  if (!sc.sensing.is_default()) {
    sc.warnings.push_back("sensing: " + sensing_summary(sc.sensing) +
                          ": the paper's guarantees (Theorem 1, Assumptions 1-3) and `perimeter check`'s certificate "
                          "assume exact detection (docs/sensing.md)");
  }
  if (!sc.failures.empty()) {
    sc.warnings.push_back("failures: " + std::to_string(sc.failures.size()) +
                          " robot(s) stop following eq. (4) mid-run: a stopped robot on Gamma has priority over the "
                          "robots behind it (Def. 6), which queue behind it (docs/spacing.md)");
  }

  // Curve values at the starts, and Assumption 1.
  spatial::NeighbourGrid grid;
  std::vector<Vec3> pos(n);
  for (std::size_t i = 0; i < n; ++i) pos[i] = sc.robots[i].position;
  std::size_t flat = 0;
  double W = 0.0;  // eq. (6) at the start
  for (std::size_t i = 0; i < n; ++i) {
    const curve::CurveSample s = sc.curve.evaluate(pos[i]);
    if (!std::isfinite(s.alpha1) || !std::isfinite(s.alpha2) || !s.grad_alpha1.allFinite() ||
        !s.grad_alpha2.allFinite()) {
      throw InputError(sc.source + ": curve: not finite at the start of " + robot_name(sc, i) + " (" +
                       num(pos[i].x()) + ", " + num(pos[i].y()) + ", " + num(pos[i].z()) +
                       "): the expressions are undefined there");
    }
    if (s.grad_alpha1.squaredNorm() == 0.0) ++flat;
    // V_i = alpha1^2 + alpha2^2 (Lemma 1) and their sum W (eq. 6) must be
    // finite: |alpha| beyond ~1.3e154 overflows them to inf, which no
    // summary can present as a result.
    const double V = s.alpha1 * s.alpha1 + s.alpha2 * s.alpha2;
    W += V;
    if (!std::isfinite(V) || !std::isfinite(W)) {
      throw InputError(sc.source + ": curve: " +
                       (std::isfinite(V) ? "W = sum of V_i (eq. 6) overflows at the start of " : "V = alpha1^2 + alpha2^2 (Lemma 1) overflows at the start of ") +
                       robot_name(sc, i) + " (" + num(pos[i].x()) + ", " + num(pos[i].y()) + ", " + num(pos[i].z()) +
                       "): alpha1 = " + num(s.alpha1) + ", alpha2 = " + num(s.alpha2) +
                       " (curve.alpha1 and curve.phi must stay well below 1e154 where the robots are)");
    }
  }
  if (flat > 0) {
    sc.warnings.push_back("team: grad alpha1 = 0 at the start of " + std::to_string(flat) +
                          " robot(s) (Assumption 1(ii))");
  }
  grid.build(pos, d1);
  std::vector<std::uint32_t> cand;
  double closest = std::numeric_limits<double>::infinity();
  std::size_t ci = 0, cj = 0;
  for (std::size_t i = 0; i < n; ++i) {
    cand.clear();
    grid.candidates(i, cand);
    for (const auto j : cand) {
      const double d = (pos[i] - pos[j]).norm();
      if (j > i && d < closest) {
        closest = d;
        ci = i;
        cj = j;
      }
    }
  }
  if (closest <= d1) {
    sc.warnings.push_back("team: " + robot_name(sc, ci) + " and " + robot_name(sc, cj) + " start " + num(closest) +
                          " m apart, not more than 2 r~ + eps = " + num(d1) + " (Assumption 1(i))");
  }
}

}  // namespace scenario_detail

using scenario_detail::num;

void check_no_overlap(const std::vector<config::RobotSpec>& robots, const std::string& source,
                      const std::vector<int>& lines) {
  const std::size_t n = robots.size();
  double max_r = 0.0;
  std::vector<Vec3> pos(n);
  for (std::size_t i = 0; i < n; ++i) {
    max_r = std::max(max_r, robots[i].params.radius);
    pos[i] = robots[i].position;
  }
  spatial::NeighbourGrid grid;
  grid.build(pos, std::max(2.0 * max_r, 1e-9));
  std::vector<std::uint32_t> cand;
  auto name = [&](std::size_t i) {
    std::string s = "robot " + std::to_string(robots[i].id);
    if (i < lines.size() && lines[i] > 0) s += " (line " + std::to_string(lines[i]) + ")";
    return s;
  };
  for (std::size_t i = 0; i < n; ++i) {
    cand.clear();
    grid.candidates(i, cand);
    for (const auto j : cand) {
      if (j <= i) continue;
      const double d = (pos[i] - pos[j]).norm();
      const double contact = robots[i].params.radius + robots[j].params.radius;
      if (d <= contact) {
        throw InputError(source + ": " + name(i) + " and " + name(j) + " overlap: they are " + num(d) +
                         " m apart, expected more than r_i + r_j = " + num(contact) + " m");
      }
    }
  }
}

// The sensing section in words (scenario.hpp).
std::string sensing_summary(const config::SensingConfig& s) {
  using scenario_detail::num;
  const std::string rate = s.rate ? num(*s.rate) + " Hz" : std::string("every control step");
  return "noise " + num(s.noise) + " m, dropout " + num(s.dropout) + ", delay " + num(s.delay) + " s, rate " + rate +
         ", model " + s.model + ", seed " + std::to_string(s.seed);
}

}  // namespace perimeter::io
