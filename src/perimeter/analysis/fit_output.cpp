// SPDX-License-Identifier: MIT
// The scenario YAML that `perimeter fit` writes: the fitted curve (eqs. (2)-(3)),
// the team, and comments that record how the fit was made.
#include <sstream>
#include <string>

#include "perimeter/analysis/fit.hpp"
#include "perimeter/analysis/fit_internal.hpp"

namespace perimeter::analysis {

using namespace fit_detail;

std::string fit_scenario_yaml(const FitResult& fit, const FitTeamParams& tp, const FitTeam& team, const std::string& name,
                              const std::string& points_source) {
  std::string quoted;  // a YAML double-quoted scalar
  for (const char ch : name) {
    if (ch == '"' || ch == '\\') quoted += '\\';
    if (static_cast<unsigned char>(ch) >= 0x20) quoted += ch;
  }
  std::ostringstream o;
  o << "# Fitted by `perimeter fit " << points_source << "` (docs/curve_tools.md).\n"
    << "# " << fit.order_method << "; centre (" << num(fit.centre.x()) << ", " << num(fit.centre.y()) << "), scale "
    << num(fit.scale) << " m,\n"
    << "# K = " << fit.harmonics << " harmonics, blend order N = " << fit.blend_order << ", c0 = " << num(fit.c0) << ".\n"
    << "# Distance of the samples to Gamma: max " << fmt(fit.max_distance) << " m, RMS " << fmt(fit.rms_distance)
    << " m; length of Gamma " << fmt(fit.length) << " m.\n"
    << "# alpha1 = kappa (s W - 1), W = c0 + q^N P + q^(N+1) O > 0, increasing along every ray from the centre:\n"
    << "# its only critical point is the centre, a minimum (Assumption 2). alpha2 = z - phi (eq. 2).\n"
    << "name: \"" << quoted << "\"\n"
    << "curve:\n"
    << "  alpha1: \"" << fit.alpha1 << "\"\n"
    << "  phi: \"" << fit.phi << "\"\n"
    << "  sigma: 1\n"
    << "team:\n"
    << "  augmented_radius: " << shortest(tp.team.augmented_radius) << "\n"
    << "  epsilon: " << shortest(tp.team.epsilon) << "\n"
    << "  defaults: {radius: " << shortest(tp.robot.radius) << ", sensing_radius: " << shortest(tp.robot.sensing_radius) << "}\n"
    << "  # " << team.note << " (arc bound " << team.arc_bound << ", chord packing " << team.chord_bound << ")\n"
    << "  robots:\n";
  for (std::size_t i = 0; i < team.starts.size(); ++i) {
    const Vec3& s = team.starts[i];
    // Given starts (fit --starts) exactly as read; the spaced ones to 10 digits.
    auto coord = [&](double v) { return team.given ? shortest(v) : fmt(v, 10); };
    o << "    - {id: " << i << ", position: [" << coord(s.x()) << ", " << coord(s.y()) << ", " << coord(s.z()) << "]}\n";
  }
  // v_max in its shortest exact form (0.2, as the shipped scenarios write it);
  // priority_tolerance only when set (0 is the reader's default).
  o << "control:\n  v_max: " << shortest(tp.team.v_max) << "\n  saturation: " << control::to_string(tp.team.saturation)
    << "\n";
  if (tp.team.priority_tolerance != 0.0) o << "  priority_tolerance: " << shortest(tp.team.priority_tolerance) << "\n";
  o << "simulation:\n  model: kinematic\n  dt: 0.02\n  duration: " << num(team.duration) << "\n  seed: 1\n";
  return o.str();
}

}  // namespace perimeter::analysis
