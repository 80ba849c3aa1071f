// SPDX-License-Identifier: MIT
// The sites CSV of `perimeter fit`: x,y,z rows of surveyed points (optional
// header, # comments, blank lines), read with file, line and field in every error.
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "perimeter/io/input_file.hpp"
#include "perimeter/analysis/fit.hpp"
#include "perimeter/core/error.hpp"
#include "perimeter/io/csv_fields.hpp"

namespace perimeter::analysis {

namespace {

constexpr std::size_t kMaxPoints = 5000;

}  // namespace

std::vector<SitePoint> parse_site_csv(const std::string& text, const std::string& source) {
  std::vector<SitePoint> out;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  bool first = true;
  auto fail = [&](const std::string& what) { throw InputError(source + ":" + std::to_string(line_no) + ": " + what); };
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = io::trim_field(line);
    if (t.empty() || t[0] == '#') continue;
    const auto fields = io::split_fields(t);
    if (first) {
      first = false;
      if (!fields.empty() && (fields[0] == "x" || fields[0] == "X")) {
        if (fields.size() != 3 || fields[1] != "y" || fields[2] != "z")
          fail("expected the header 'x,y,z' (or no header), got '" + t + "'");
        continue;
      }
    }
    if (fields.size() != 3) fail("expected 3 fields x,y,z, got " + std::to_string(fields.size()) + " in '" + t + "'");
    SitePoint sp;
    sp.line = line_no;
    static const char* names[] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) {
      const std::string& f = fields[static_cast<std::size_t>(k)];
      double v = 0.0;
      const auto r = std::from_chars(f.data(), f.data() + f.size(), v);
      if (f.empty() || r.ec != std::errc() || r.ptr != f.data() + f.size())
        fail(std::string("field ") + names[k] + ": expected a number, got '" + f + "'");
      if (!std::isfinite(v)) fail(std::string("field ") + names[k] + ": expected a finite number, got '" + f + "'");
      sp.p[k] = v;
    }
    out.push_back(sp);
    if (out.size() > kMaxPoints)
      fail("more than " + std::to_string(kMaxPoints) + " samples (thin the survey: the fit needs far fewer)");
  }
  if (out.empty()) throw InputError(source + ": no samples (expected rows x,y,z)");
  return out;
}

std::vector<SitePoint> read_site_csv(const std::string& path) {
  return parse_site_csv(io::read_input_file(path, "points file", "a CSV file of x,y,z rows"), path);
}

}  // namespace perimeter::analysis
