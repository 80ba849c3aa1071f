// SPDX-License-Identifier: MIT
#include "perimeter/core/spatial_hash.hpp"

#include <algorithm>
#include <cmath>

namespace perimeter::spatial {

std::int64_t cell_coord(double v, double inv_h, std::int64_t lo, std::int64_t hi) noexcept {
  double c = std::floor(v * inv_h);
  // Written so that the cast never sees a value outside [lo, hi] (a NaN or
  // an out-of-range double would be undefined behaviour).
  if (!(c > static_cast<double>(lo))) return lo;  // also NaN
  if (c > static_cast<double>(hi)) return hi;
  return static_cast<std::int64_t>(c);
}

Cell cell_of(const Vec3& p, double inv_h) noexcept {
  // Clamped to +-2^30 so neighbours (+-1) of a boundary cell stay in int32.
  constexpr std::int64_t kLimit = std::int64_t{1} << 30;
  return {static_cast<std::int32_t>(cell_coord(p.x(), inv_h, -kLimit, kLimit)),
          static_cast<std::int32_t>(cell_coord(p.y(), inv_h, -kLimit, kLimit)),
          static_cast<std::int32_t>(cell_coord(p.z(), inv_h, -kLimit, kLimit))};
}

std::uint32_t cell_hash(const Cell& c) noexcept {
  // Teschner et al. (2003) spatial hash primes.
  return (static_cast<std::uint32_t>(c[0]) * 73856093u) ^ (static_cast<std::uint32_t>(c[1]) * 19349663u) ^
         (static_cast<std::uint32_t>(c[2]) * 83492791u);
}

bool PointHash::any_within(const Vec3& p, double d) const {
  bool hit = false;
  around(p, [&](std::uint32_t j) { hit = hit || (pts_[j] - p).norm() <= d; });
  return hit;
}

void NeighbourGrid::build(std::span<const Vec3> positions, double cell_size) {
  cell_size_ = cell_size;
  const double inv_h = 1.0 / cell_size;
  const std::size_t n = positions.size();
  std::uint32_t buckets = 1;
  while (buckets < 2 * n) buckets <<= 1;
  mask_ = buckets - 1;

  cells_.resize(n);
  order_.resize(n);
  bucket_start_.assign(static_cast<std::size_t>(buckets) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& p = positions[i];
    cells_[i] = cell_of(p, inv_h);
    ++bucket_start_[bucket_of(cells_[i]) + 1];
  }
  for (std::size_t b = 0; b < buckets; ++b) bucket_start_[b + 1] += bucket_start_[b];
  // Stable scatter: within a bucket, robots stay in index order.
  fill_.assign(bucket_start_.begin(), bucket_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) {
    order_[fill_[bucket_of(cells_[i])]++] = static_cast<std::uint32_t>(i);
  }
}

void NeighbourGrid::candidates(std::size_t i, std::vector<std::uint32_t>& out) const {
  const std::size_t first = out.size();
  const Cell& home = cells_[i];
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dz = -1; dz <= 1; ++dz) {
        const Cell c = {home[0] + dx, home[1] + dy, home[2] + dz};
        const std::uint32_t b = bucket_of(c);
        for (std::uint32_t k = bucket_start_[b]; k < bucket_start_[b + 1]; ++k) {
          const std::uint32_t j = order_[k];
          if (j != i && cells_[j] == c) out.push_back(j);
        }
      }
    }
  }
  // Few candidates per robot: insertion sort beats std::sort here.
  for (std::size_t a = first + 1; a < out.size(); ++a) {
    const std::uint32_t v = out[a];
    std::size_t b = a;
    while (b > first && out[b - 1] > v) {
      out[b] = out[b - 1];
      --b;
    }
    out[b] = v;
  }
}

std::size_t NeighbourGrid::memory_bytes() const noexcept {
  return cells_.capacity() * sizeof(Cell) +
         (bucket_start_.capacity() + order_.capacity() + fill_.capacity()) * sizeof(std::uint32_t);
}

}  // namespace perimeter::spatial
