// SPDX-License-Identifier: MIT
// The project's one spatial hash (issue 15, item 6): cubic cells of side h,
// the cell of a point computed in one place (clamped: any double, NaN and
// +-inf included, maps to a cell without undefined behaviour), and the two
// ways the code searches them:
//  - NeighbourGrid: a static set of positions rebuilt per step (the
//    simulators' neighbour search, scenario validation, plots);
//  - PointHash: points inserted one by one (rejection sampling of team
//    layouts, closest pairs).
// sim::SwarmEngine keeps its own cell-sorted robot layout for cache
// locality at 10^6 robots, on the same cell_coord().
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

#include "perimeter/core/types.hpp"

namespace perimeter::spatial {

/// floor(v * inv_h) clamped to [lo, hi]; NaN and -inf give lo, +inf gives hi.
/// Clamping is monotone, so points within one cell side of each other stay
/// in adjacent (or equal) cells even far out: correctness never depends on
/// the range, only speed does.
inline std::int64_t cell_coord(double v, double inv_h, std::int64_t lo, std::int64_t hi) noexcept {
  const double c = std::floor(v * inv_h);
  // Written so that the cast never sees a value outside [lo, hi] (a NaN or
  // an out-of-range double would be undefined behaviour). Inline: the
  // engine calls it three times per robot per step.
  if (!(c > static_cast<double>(lo))) return lo;  // also NaN
  if (c > static_cast<double>(hi)) return hi;
  return static_cast<std::int64_t>(c);
}

/// A cell's integer coordinates, each clamped to +-2^30.
using Cell = std::array<std::int32_t, 3>;

/// The cell of p for cells of side 1 / inv_h.
inline Cell cell_of(const Vec3& p, double inv_h) noexcept {
  // Clamped to +-2^30 so neighbours (+-1) of a boundary cell stay in int32.
  constexpr std::int64_t kLimit = std::int64_t{1} << 30;
  return {static_cast<std::int32_t>(cell_coord(p.x(), inv_h, -kLimit, kLimit)),
          static_cast<std::int32_t>(cell_coord(p.y(), inv_h, -kLimit, kLimit)),
          static_cast<std::int32_t>(cell_coord(p.z(), inv_h, -kLimit, kLimit))};
}

/// Teschner et al. (2003)'s spatial hash of a cell (three primes, xor).
inline std::uint32_t cell_hash(const Cell& c) noexcept {
  return (static_cast<std::uint32_t>(c[0]) * 73856093u) ^ (static_cast<std::uint32_t>(c[1]) * 19349663u) ^
         (static_cast<std::uint32_t>(c[2]) * 83492791u);
}

/// Spatial hash of cubic cells for neighbour search in time linear in N.
///
/// Every robot falls in one cell of side h; the cells are hashed into a table
/// of about 2N buckets and the robots counting-sorted by bucket (O(N) build,
/// memory O(N) whatever the spread of the robots: no dense grid over the
/// bounding box). A query visits the 27 cells around a robot and keeps only
/// robots whose cell matches exactly, so hash collisions cost time, never
/// duplicates. Every j with |q_i - q_j| <= h is returned.
class NeighbourGrid {
 public:
  /// Rebuilds for these positions; reuses its memory across calls.
  /// cell_size must be > 0 and finite.
  void build(std::span<const Vec3> positions, double cell_size);

  /// Appends to `out` every j != i in the 27 cells around robot i, in
  /// increasing index order (so results do not depend on the hash).
  void candidates(std::size_t i, std::vector<std::uint32_t>& out) const;

  double cell_size() const noexcept { return cell_size_; }
  std::size_t size() const noexcept { return cells_.size(); }
  /// Bytes held by the structure (for memory reports).
  std::size_t memory_bytes() const noexcept;

 private:
  /// A row-linear bucket: the (y, z) row hashed (Teschner et al.'s primes),
  /// plus x. Cells next to each other along x fall in consecutive buckets,
  /// so a query's 27 cells are 9 runs of 3 and neighbouring queries share
  /// them in the cache (at 10^6 robots a fully mixed hash made every probe
  /// a cache miss: 5x slower), while rows still land at random offsets.
  std::uint32_t bucket_of(const Cell& c) const noexcept {
    const std::uint32_t row = (static_cast<std::uint32_t>(c[1]) * 19349663u) ^ (static_cast<std::uint32_t>(c[2]) * 83492791u);
    return (row + static_cast<std::uint32_t>(c[0])) & mask_;
  }

  double cell_size_ = 1.0;
  std::uint32_t mask_ = 0;
  std::vector<Cell> cells_;                 // cell of each robot
  std::vector<std::uint32_t> bucket_start_;  // prefix sums, size buckets + 1
  std::vector<std::uint32_t> order_;         // robot indices sorted by bucket
  std::vector<std::uint32_t> fill_;          // scatter cursors (build scratch)
};

/// Points (indices into a vector that may grow) in cells of side h,
/// inserted one at a time: rejection sampling and closest pairs in linear
/// time. Cells are keyed exactly (no two cells share a list).
class PointHash {
 public:
  PointHash(const std::vector<Vec3>& pts, double h) : pts_(pts), inv_h_(1.0 / h) {}
  void insert(std::uint32_t k) { cells_[cell_of(pts_[k], inv_h_)].push_back(k); }
  /// Whether a stored point lies within distance d <= h of p.
  bool any_within(const Vec3& p, double d) const;
  /// Calls f(j) for every stored point in the 27 cells around p: cells in
  /// (dx, dy, dz) order, each cell's points in insertion order.
  template <class F>
  void around(const Vec3& p, F&& f) const {
    const Cell home = cell_of(p, inv_h_);
    for (std::int32_t dx = -1; dx <= 1; ++dx)
      for (std::int32_t dy = -1; dy <= 1; ++dy)
        for (std::int32_t dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(Cell{home[0] + dx, home[1] + dy, home[2] + dz});
          if (it == cells_.end()) continue;
          for (const std::uint32_t j : it->second) f(j);
        }
  }

 private:
  struct Hash {
    std::size_t operator()(const Cell& c) const noexcept { return cell_hash(c); }
  };
  const std::vector<Vec3>& pts_;
  double inv_h_;
  std::unordered_map<Cell, std::vector<std::uint32_t>, Hash> cells_;
};

}  // namespace perimeter::spatial
