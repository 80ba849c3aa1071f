// SPDX-License-Identifier: MIT
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "perimeter/core/types.hpp"

namespace perimeter::sim {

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
  using Cell = std::array<std::int32_t, 3>;
  std::uint32_t bucket_of(const Cell& c) const noexcept;

  double cell_size_ = 1.0;
  std::uint32_t mask_ = 0;
  std::vector<Cell> cells_;                 // cell of each robot
  std::vector<std::uint32_t> bucket_start_;  // prefix sums, size buckets + 1
  std::vector<std::uint32_t> order_;         // robot indices sorted by bucket
  std::vector<std::uint32_t> fill_;          // scatter cursors (build scratch)
};

}  // namespace perimeter::sim
