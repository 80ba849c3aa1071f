// SPDX-License-Identifier: MIT
#include "perimeter/io/input_file.hpp"
#include "perimeter/io/positions_csv.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include "perimeter/core/error.hpp"
#include "perimeter/io/csv_fields.hpp"

namespace perimeter::io {

std::vector<config::RobotSpec> parse_positions_csv(const std::string& text, const std::string& source,
                                                const Scenario& scenario) {
  std::unordered_map<int, std::size_t> index;
  for (std::size_t i = 0; i < scenario.robots.size(); ++i) index.emplace(scenario.robots[i].id, i);
  std::vector<config::RobotSpec> robots = scenario.robots;
  std::vector<int> seen_line(robots.size(), 0);
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  bool header = false;
  auto fail = [&](const std::string& what) -> void {
    throw InputError(source + ":" + std::to_string(line_no) + ": " + what);
  };
  while (std::getline(in, line)) {
    ++line_no;
    if (trim_field(line).empty()) continue;
    const auto fields = split_fields(line);
    if (!header) {
      if (fields.size() != 4 || fields[0] != "id" || fields[1] != "x" || fields[2] != "y" || fields[3] != "z") {
        fail("expected the header 'id,x,y,z', got '" + trim_field(line) + "'");
      }
      header = true;
      continue;
    }
    if (fields.size() != 4) fail("expected 4 fields (id,x,y,z), got " + std::to_string(fields.size()));
    long long id = 0;
    {
      const std::string& f = fields[0];
      const auto r = std::from_chars(f.data(), f.data() + f.size(), id);
      if (f.empty() || r.ec != std::errc() || r.ptr != f.data() + f.size()) fail("field id: expected an integer, got '" + f + "'");
    }
    const auto it = id < 0 || id > 2'000'000'000 ? index.end() : index.find(static_cast<int>(id));
    if (it == index.end()) {
      fail("field id: robot " + fields[0] + " is not in the scenario " + scenario.source);
    }
    const std::size_t i = it->second;
    if (seen_line[i]) fail("field id: robot " + fields[0] + " given twice (first at line " + std::to_string(seen_line[i]) + ")");
    seen_line[i] = line_no;
    static const char* names[] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) {
      const std::string& f = fields[k + 1];
      double v = 0.0;
      const auto r = std::from_chars(f.data(), f.data() + f.size(), v);
      if (f.empty() || r.ec != std::errc() || r.ptr != f.data() + f.size()) {
        fail(std::string("field ") + names[k] + ": expected a number, got '" + f + "'");
      }
      if (!std::isfinite(v)) fail(std::string("field ") + names[k] + ": expected a finite number, got '" + f + "'");
      robots[i].position[k] = v;
    }
  }
  if (!header) throw InputError(source + ": empty file, expected the header 'id,x,y,z' and one row per robot");
  for (std::size_t i = 0; i < robots.size(); ++i) {
    if (!seen_line[i]) {
      throw InputError(source + ": robot " + std::to_string(robots[i].id) + " of the scenario has no row (expected one row per robot)");
    }
  }
  check_no_overlap(robots, source, seen_line);
  return robots;
}

std::vector<config::RobotSpec> read_positions_csv(const std::string& path, const Scenario& scenario) {
  return parse_positions_csv(read_input_file(path, "positions file", "a positions file (CSV)"), path, scenario);
}

}  // namespace perimeter::io
