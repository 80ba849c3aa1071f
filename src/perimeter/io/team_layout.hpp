// SPDX-License-Identifier: MIT
#pragma once
// Large, meaningful teams around a curve (issue 4): robots evenly spaced
// along Gamma, or a dense 3D cloud in a tube around it. Used by the
// scenario's `team.generate` layouts `on_curve` and `cloud` and by
// `perimeter bench`.

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "perimeter/core/types.hpp"
#include "perimeter/curve/arc_length.hpp"
#include "perimeter/curve/curve.hpp"
#include "perimeter/curve/curve_sampling.hpp"

namespace perimeter::io {

/// A layout that cannot be built; key() is the generator key to blame
/// ("" for the generator as a whole).
class LayoutError : public std::runtime_error {
 public:
  LayoutError(std::string key, const std::string& what) : std::runtime_error(what), key_(std::move(key)) {}
  const std::string& key() const noexcept { return key_; }

 private:
  std::string key_;
};

/// Traces Gamma in `box`, or, when box is null, in growing squares about
/// the origin (side 2, 4, 8, ... up to 2^31 m) until a closed piece lies
/// well inside one; the longest closed piece is then re-traced finely (every
/// chord of the coarse trace cut in 16, each point moved onto Gamma) and
/// returned as the arc-length parametrization the layouts place robots on
/// (curve::ArcLength::point_at). Throws LayoutError("box", ...) when there is
/// none.
curve::ArcLength trace_longest_loop(const curve::Curve& curve, const curve::SamplingBox* box);

/// Moves q onto Gamma: curve::move_onto_gamma (Newton steps on alpha1 along
/// its exact gradient, then z = Phi(x, y) / sigma, eq. (2)). False when Newton
/// does not converge (a singular gradient).
bool project_onto_gamma(const curve::Curve& curve, Vec3& q);

struct OnCurveLayout {
  std::size_t count = 0;
  double phase = 0.0;          ///< offset of the first robot, a fraction of the loop in [0, 1)
  double jitter = 0.0;         ///< each robot moved uniformly within a ball of this radius [m]
  std::uint64_t seed = 1;      ///< for the jitter
  double min_separation = 0;   ///< required pairwise distance [m] (Assumption 1: > 2 r~ + eps)
};

/// `count` robots at equal arc-length spacing L / count along the longest
/// closed piece of Gamma, each projected onto Gamma, then jittered.
/// Throws LayoutError when two robots would start min_separation or closer
/// (saying how long Gamma is and which curve.scale would fit them).
std::vector<Vec3> place_on_curve(const curve::Curve& curve, const curve::ArcLength& loop, const OnCurveLayout& layout);

struct CloudLayout {
  std::size_t count = 0;
  double radius = 1.0;        ///< tube radius about Gamma [m]
  std::uint64_t seed = 1;
  double min_separation = 0;  ///< pairwise distance [m], > 0
};

/// `count` robots uniformly in a tube of `radius` about Gamma (a uniform
/// point of the loop plus a uniform offset in the ball), every pair more
/// than min_separation apart (rejection sampling over a cell hash: linear).
/// Throws LayoutError when they do not fit.
std::vector<Vec3> place_cloud(const curve::ArcLength& loop, const CloudLayout& layout);

/// The smallest pairwise distance of `points` and a pair that has it
/// (cells of side `cell`, linear in N; exact whenever it is < cell).
struct ClosestPair {
  double distance = 0.0;
  std::size_t i = 0, j = 0;
};
ClosestPair closest_pair(const std::vector<Vec3>& points, double cell);

// ------------------------------------------------------------------
// The layouts that do not follow Gamma: `ring`, `grid` and `random`
// (`team.generate`). Every layout of the scenario is in this file.

struct RingLayout {
  std::size_t count = 0;
  Vec3 center{0, 0, 0};
  double radius = 1.0;  ///< [m]
  double phase = 0.0;   ///< angle of the first robot [rad]
};
/// `count` robots evenly spaced on a horizontal circle about `center`.
std::vector<Vec3> place_ring(const RingLayout& layout);

struct GridLayout {
  std::size_t count = 0;
  Vec3 center{0, 0, 0};
  double spacing = 1.0;     ///< distance between neighbours [m]
  std::size_t columns = 0;  ///< 0: ceil(sqrt(count))
};
/// `count` robots row by row on a horizontal square grid centred on `center`.
std::vector<Vec3> place_grid(const GridLayout& layout);

struct RandomLayout {
  std::size_t count = 0;
  Vec3 center{0, 0, 0};
  double radius = 1.0;        ///< of the disc about center [m]
  double z_min = 0.0, z_max = 0.0;  ///< heights [m]
  double min_separation = 0;  ///< pairwise distance [m], > 0
  std::uint64_t seed = 1;
};
/// `count` robots uniformly in the cylinder {|xy - center| <= radius,
/// z_min <= z <= z_max}, every pair at least min_separation apart
/// (rejection sampling over a cell hash: linear). Throws
/// LayoutError("count", ...) up front when a packing bound shows they
/// cannot fit, LayoutError("", ...) after 200 count + 10^4 attempts.
std::vector<Vec3> place_random(const RandomLayout& layout);

}  // namespace perimeter::io
