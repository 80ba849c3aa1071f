// SPDX-License-Identifier: MIT
// A team given as a file of positions (`team.generate: {layout: file, path:
// P}`): the compact input for large teams (issue 18), read in one pass
// without a YAML node per robot.
//
//  - CSV (`.csv`): a header naming the columns, then one row per robot.
//    Columns: x, y, z (required), id, radius, sensing_radius (optional), in
//    any order; no other names. Blank lines are skipped.
//  - NumPy (`.npy`, format 1.0, 2.0 or 3.0): a C-order array of
//    little-endian float64 ('<f8') of shape (n, 3): x, y, z per robot (what
//    `numpy.save(path, positions)` writes for a float array).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "perimeter/core/types.hpp"

namespace perimeter::io {

/// What a team file holds. `ids`, `radius` and `sensing_radius` are empty
/// when the file has no such column; otherwise one value per position.
struct TeamFile {
  std::vector<Vec3> positions;
  std::vector<long long> ids;
  std::vector<double> radius;
  std::vector<double> sensing_radius;
  std::vector<int> lines;  ///< CSV: the line of each row (NumPy: empty)
};

/// Reads `path` (`.csv` or `.npy`, by its extension). Throws
/// perimeter::InputError naming the file, and the line and column (CSV) or
/// row (NumPy), for: a missing or unreadable file, another extension, a
/// bad header, a field that is not a finite number (an id: not an integer
/// in [0, 2000000000]; a radius: not > 0), a wrong field count, a truncated
/// array, another dtype, order or shape, no robots, or more than `limit`
/// rows (checked as the file is read: nothing beyond `limit` is stored).
TeamFile read_team_file(const std::string& path, std::size_t limit);

/// The same from bytes in memory; `source` names them in messages and its
/// extension picks the format.
TeamFile parse_team_file(const std::string& bytes, const std::string& source, std::size_t limit);

}  // namespace perimeter::io
