// SPDX-License-Identifier: MIT
#pragma once

#include <string>
#include <vector>

#include "perimeter/io/scenario.hpp"

namespace perimeter::io {

/// Reads a positions file (header `id,x,y,z`, one row per robot of the
/// scenario, any order) and returns the scenario's robots, in the
/// scenario's order, placed there. Throws perimeter::InputError naming the
/// file, line and field: wrong header, wrong field count, a number that is
/// not finite, an id not in the scenario, an id twice or missing, bodies
/// that overlap.
std::vector<config::RobotSpec> read_positions_csv(const std::string& path, const Scenario& scenario);

/// The same from text (`source` names it in messages).
std::vector<config::RobotSpec> parse_positions_csv(const std::string& text, const std::string& source,
                                                const Scenario& scenario);

}  // namespace perimeter::io
