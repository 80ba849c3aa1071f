// SPDX-License-Identifier: MIT
#include "perimeter/core/spatial_hash.hpp"

#include <algorithm>
#include <cmath>

namespace perimeter::spatial {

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
