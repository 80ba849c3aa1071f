// SPDX-License-Identifier: MIT
#include "perimeter/io/input_file.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "perimeter/core/error.hpp"

namespace perimeter::io {

std::string read_input_file(const std::string& path, const std::string& what, const std::string& expected) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path + ": is a folder, expected " + expected);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the " + what);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace perimeter::io
