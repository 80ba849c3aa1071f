// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "perimeter/core/types.hpp"
#include "perimeter/analysis/level_set.hpp"
#include "perimeter/control/controller.hpp"

namespace perimeter::analysis {

/// One sample of the closed curve to watch (a surveyed waypoint) [m].
struct SitePoint {
  Vec3 p{0, 0, 0};
  int line = 0;  ///< source line, for messages
};

/// Reads `x,y,z` rows (optional header `x,y,z`, `#` comments, blank lines).
/// Throws perimeter::InputError naming the file, line and field.
std::vector<SitePoint> parse_site_csv(const std::string& text, const std::string& source);
std::vector<SitePoint> read_site_csv(const std::string& path);

/// The form of alpha1 (docs/curve_tools.md).
enum class FitModel : std::uint8_t {
  automatic,  ///< polar when the samples are star-shaped and it serves, else blobs (`--model auto`)
  polar,      ///< the Fourier series about a centre: refuses an outline that is not star-shaped
  blobs,      ///< the sum of Gaussians over the enclosed area: any simple outline
};
/// "auto", "polar", "blobs" (the CLI's words).
const char* to_string(FitModel m) noexcept;
/// The inverse of to_string; false for any other word.
bool parse_fit_model(std::string_view name, FitModel& out) noexcept;

/// How a curve is fitted (docs/curve_tools.md).
struct FitParams {
  double tolerance = 0.1;    ///< [m] every sample within this 3D distance of Gamma
  int harmonics = 0;         ///< K; 0: the smallest K that meets the tolerance
  int max_harmonics = 24;    ///< upper bound of the automatic search
  double smoothing = 1e-7;   ///< lambda of the roughness penalty (dimensionless)
  double max_gap = 4.0;      ///< longest polygon edge / median edge beyond which the samples "do not close"
  FitModel model = FitModel::automatic;
  /// How many of the blob model's widths are tried, widest first (1-8; the
  /// fuzz target keeps it small: the finer widths take seconds).
  int blob_widths = 8;
  void validate() const;     ///< throws perimeter::InputError
};

/// The fitted curve, eqs. (2)-(3): Gamma = {alpha1 = 0} ∩ {z - Phi = 0},
/// both expressions in the grammar of DESIGN.md (exact derivatives by AD).
///
/// With u = (x - cx)/L, v = (y - cy)/L, s = u^2 + v^2, q = sqrt(s/(s + e^2)),
/// theta the polar angle about c:
///   alpha1 = kappa (s W - 1),  W = c0 + q^N P(theta) + q^(N+1) O(theta),
/// P the even and O the odd harmonics (up to K) of a Fourier series, written
/// as homogeneous polynomials in (u, v) over powers of (s + e^2), so alpha1
/// is C-infinity, also at the centre. With P >= (1 + 1/N)|O| for every theta
/// (enforced, with a bound on the variation between the checked angles),
/// W >= c0 > 0 and d alpha1/dr >= 2 kappa c0 r / L^2 > 0 for r > 0: the only
/// critical point is the centre, a minimum with alpha1 = -kappa < 0
/// (Assumption 2), and alpha1 = 0 is one star-shaped closed curve.
/// Phi = h0 + q_h^M Ph(theta) + q_h^(M+1) Oh(theta): bounded, smooth,
/// equal to h0 at the centre.
///
/// Outlines that are not star-shaped (model "blobs", e.g. a U-shaped
/// building): with u = (x - m)/L, m the point inside the outline farthest
/// from it,
///   alpha1 = kappa (1 + beta |u|^2 - sum_k w_k exp(-|u - c_k|^2 / (2 s^2))),
/// w_k >= 0 (non-negative least squares), c_k on a grid inside the outline,
/// s = sigma / L, beta = 0.1. Outside the convex hull of the c_k and of m
/// every term of grad alpha1 points away from them: no critical point
/// there, and alpha1 -> +inf far out. Inside, every candidate sigma
/// (smoothest first) is checked with check's Assumption 2 search
/// (find_critical_points): one closed Gamma, no attracting critical point;
/// the first that also meets the tolerance is kept.
/// Phi = z_mean + sum_k v_k exp(-|u - c_k|^2 / (2 s^2)) (ridge least squares).
struct FitResult {
  FitModel model = FitModel::polar;  ///< the form used: polar or blobs (never automatic)
  double sigma = 0.0;  ///< blobs: the Gaussians' width [m]
  int blobs = 0;       ///< blobs: how many Gaussians (w_k > 0)
  std::string alpha1;  ///< expression in x, y
  std::string phi;     ///< expression in x, y (sigma = 1)
  Vec2 centre{0, 0};   ///< c [m] (blobs: m, the deepest point inside the outline)
  double scale = 1.0;  ///< L [m]: the largest distance of a sample from c in xy
  double kappa = 1.0;  ///< scale of alpha1: |grad alpha1| ~ 1 /m on Gamma
  double c0 = 0.0;     ///< W at the centre
  double eps2 = 0.0;   ///< e^2 of alpha1's blend
  int harmonics = 0;   ///< K
  int blend_order = 0; ///< N
  double kernel_margin = 0.0;  ///< [m] distance of c from the nearest edge line of the (simplified) sample polygon
  bool ordered = true;          ///< the rows were in order along the curve
  std::string order_method;     ///< how the polygon through the samples was found
  std::vector<std::size_t> order;  ///< sample indices along the polygon (counter-clockwise)
  std::vector<double> distance;    ///< per sample: 3D distance to Gamma [m]
  std::vector<Vec3> nearest;       ///< per sample: the nearest point of Gamma
  double max_distance = 0.0, rms_distance = 0.0;
  std::size_t worst = 0;           ///< index of the farthest sample
  bool within_tolerance = false;
  std::vector<Vec3> gamma;         ///< Gamma sampled densely (counter-clockwise in xy)
  double length = 0.0;             ///< 3D length of Gamma [m]
  std::vector<std::string> notes;  ///< how K was chosen, etc.
};

/// Fits alpha1 and Phi to the samples. Throws perimeter::InputError (exit 2)
/// when the samples are too few, repeated, collinear or do not close, when
/// they are not star-shaped about any centre under model "polar", or when no
/// blob model passes Assumption 2. A fit that misses the tolerance is
/// returned with within_tolerance = false.
FitResult fit_curve(const std::vector<SitePoint>& pts, const FitParams& params, const std::string& source);

/// The point of Gamma on the ray from the centre at angle theta (alpha1 is
/// increasing along every ray: one root), lifted to z = Phi.
Vec3 gamma_at(const curve::PlanarFunction& alpha1, const curve::PlanarFunction& phi, const Vec2& centre,
              double scale, double theta);

/// The team written beside the fitted curve: the controller's own parameter
/// types, written to the scenario's team and control sections.
struct FitTeamParams {
  int robots = 0;                ///< 0: about 60% of floor(L / (2 r~ + eps)), at most chord bound - 1
  control::TeamParams team;      ///< r~, eps, v_max, saturation, priority_tolerance (the controller's defaults)
  control::RobotParams robot{0.25, 1.4};  ///< every robot's r_i [m] and R_i [m]
  double offset = 1.0;           ///< [m] starts this far outside Gamma along the rays from c, and 0.5 m above
  double duration = 0.0;         ///< [s]; 0: from the distances to travel
  /// The team's start positions as given (`fit --starts FILE`); empty: the
  /// evenly spaced starts `offset` outside Gamma.
  std::vector<Vec3> starts;
  std::string starts_source;     ///< the file they came from (messages)
};

struct FitTeam {
  std::vector<Vec3> starts;
  bool given = false;  ///< the starts are FitTeamParams::starts (written exactly)
  int arc_bound = 0, chord_bound = 0;
  double duration = 0.0;
  std::string note;
};

/// Starts on the curve offset outwards, evenly spaced in arc length, with
/// pairwise distances > 2 r~ + eps (Assumption 1 (i)); or the given starts,
/// checked against the same bound and the capacity floor(L / (2 r~ + eps)).
FitTeam make_fit_team(const FitResult& fit, const FitTeamParams& team, const std::string& source);

/// The scenario (YAML) with the fitted curve and the team.
std::string fit_scenario_yaml(const FitResult& fit, const FitTeamParams& team, const FitTeam& starts,
                              const std::string& name, const std::string& points_source);

}  // namespace perimeter::analysis
