// SPDX-License-Identifier: MIT
#pragma once

#include <string>

namespace perimeter::io {

/// The whole of a user's input file, for the readers that parse text
/// (scenarios, positions, sites, campaigns). Throws perimeter::InputError
/// "PATH: is a folder, expected EXPECTED" or "PATH: cannot open the WHAT".
std::string read_input_file(const std::string& path, const std::string& what, const std::string& expected);

}  // namespace perimeter::io
