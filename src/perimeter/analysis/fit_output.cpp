// SPDX-License-Identifier: MIT
// The scenario YAML that `perimeter fit` writes: the fitted curve (eqs. (2)-(3)),
// the team, and comments that record how the fit was made.
#include <cstdlib>
#include <sstream>
#include <string>

#include "perimeter/analysis/fit.hpp"
#include "perimeter/analysis/fit_internal.hpp"
#include "perimeter/io/scenario.hpp"

namespace perimeter::analysis {

using namespace fit_detail;

std::string fit_scenario_yaml(const FitResult& fit, const FitTeamParams& tp, const FitTeam& team, const std::string& name,
                              const std::string& points_source) {
  // The scenario itself goes through the one writer (io::to_yaml, minimal
  // style: shortest numbers, the reader's defaults left out but for the
  // knobs every scenario shows), so that fit cannot write a key the reader
  // does not know. Only the fields the writer reads are set: sc.curve stays
  // the default object (the file's curve is curve_spec's expressions).
  io::Scenario sc;
  sc.source = points_source;
  sc.name = name;
  sc.curve_spec.alpha1 = fit.alpha1;
  sc.curve_spec.phi = fit.phi;
  sc.curve_spec.sigma = 1.0;
  sc.team = tp.team;
  sc.defaults = tp.robot;
  sc.simulation.duration = team.duration;
  for (std::size_t i = 0; i < team.starts.size(); ++i) {
    // Given starts (fit --starts) exactly as read; the spaced ones to 10 digits.
    Vec3 q = team.starts[i];
    if (!team.given) {
      for (int k = 0; k < 3; ++k) q[k] = std::strtod(fmt(q[k], 10).c_str(), nullptr);
    }
    sc.robots.push_back(config::RobotSpec{static_cast<int>(i), q, tp.robot});
  }
  std::ostringstream o;
  o << "# Fitted by `perimeter fit " << points_source << "` (docs/curve_tools.md).\n";
  if (fit.model == FitModel::blobs) {
    o << "# " << fit.order_method << "; blob model: frame centre (" << num(fit.centre.x()) << ", "
      << num(fit.centre.y()) << "), scale " << num(fit.scale) << " m,\n"
      << "# " << fit.blobs << " Gaussians of sigma = " << fmt(fit.sigma) << " m.\n"
      << "# Distance of the samples to Gamma: max " << fmt(fit.max_distance) << " m, RMS " << fmt(fit.rms_distance)
      << " m; length of Gamma " << fmt(fit.length) << " m.\n"
      << "# alpha1 = kappa (1 + beta |u|^2 - sum_k w_k exp(-|u - c_k|^2 / (2 s^2))), w_k >= 0: no critical point\n"
      << "# outside the centres' hull; inside, none attracting (checked, Assumption 2). alpha2 = z - phi (eq. 2).\n";
  } else {
    o << "# " << fit.order_method << "; centre (" << num(fit.centre.x()) << ", " << num(fit.centre.y()) << "), scale "
      << num(fit.scale) << " m,\n"
      << "# K = " << fit.harmonics << " harmonics, blend order N = " << fit.blend_order << ", c0 = " << num(fit.c0) << ".\n"
      << "# Distance of the samples to Gamma: max " << fmt(fit.max_distance) << " m, RMS " << fmt(fit.rms_distance)
      << " m; length of Gamma " << fmt(fit.length) << " m.\n"
      << "# alpha1 = kappa (s W - 1), W = c0 + q^N P + q^(N+1) O > 0, increasing along every ray from the centre:\n"
      << "# its only critical point is the centre, a minimum (Assumption 2). alpha2 = z - phi (eq. 2).\n";
  }
  o << "# Team: " << team.note << " (arc bound " << team.arc_bound << ", chord packing " << team.chord_bound << ").\n";
  io::write_yaml(o, sc, io::WriteStyle::minimal);
  return o.str();
}

}  // namespace perimeter::analysis
