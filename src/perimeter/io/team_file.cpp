// SPDX-License-Identifier: MIT
#include "perimeter/io/team_file.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string_view>

#include "perimeter/core/error.hpp"
#include "perimeter/io/input_file.hpp"

namespace perimeter::io {

namespace {

std::string_view trim(std::string_view s) noexcept {
  std::size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t' || s[a] == '\r')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t' || s[b - 1] == '\r')) --b;
  return s.substr(a, b - a);
}

bool ends_with(const std::string& s, std::string_view tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

enum class Column { x, y, z, id, radius, sensing_radius };
constexpr std::array<std::pair<std::string_view, Column>, 6> kColumns = {{{"x", Column::x},
                                                                           {"y", Column::y},
                                                                           {"z", Column::z},
                                                                           {"id", Column::id},
                                                                           {"radius", Column::radius},
                                                                           {"sensing_radius", Column::sensing_radius}}};

TeamFile parse_csv(std::string_view text, const std::string& source, std::size_t limit) {
  TeamFile f;
  std::vector<Column> cols;
  int line_no = 0;
  std::size_t pos = 0;
  auto fail = [&](const std::string& what) { throw InputError(source + ":" + std::to_string(line_no) + ": " + what); };
  std::array<double, 3> xyz{};
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (trim(line).empty()) continue;
    if (cols.empty()) {
      // The header: every column named once, x, y and z among them.
      std::size_t start = 0;
      bool seen[6] = {};
      for (;;) {
        const std::size_t comma = line.find(',', start);
        const std::string_view name = trim(line.substr(start, comma == std::string_view::npos ? comma : comma - start));
        bool known = false;
        for (const auto& [n, c] : kColumns) {
          if (name == n) {
            if (seen[static_cast<int>(c)]) fail("column '" + std::string(name) + "' named twice in the header");
            seen[static_cast<int>(c)] = true;
            cols.push_back(c);
            known = true;
          }
        }
        if (!known) {
          fail("unknown column '" + std::string(name) +
               "' in the header (expected x, y, z and optionally id, radius, sensing_radius)");
        }
        if (comma == std::string_view::npos) break;
        start = comma + 1;
      }
      if (!seen[0] || !seen[1] || !seen[2]) fail("the header must name the columns x, y and z (got '" + std::string(trim(line)) + "')");
      continue;
    }
    if (f.positions.size() >= limit) fail("more than " + std::to_string(limit) + " robots");
    std::size_t start = 0, k = 0;
    double radius = 0.0, sensing = 0.0;
    long long id = 0;
    for (;; ++k) {
      const std::size_t comma = line.find(',', start);
      const std::string_view field = trim(line.substr(start, comma == std::string_view::npos ? comma : comma - start));
      if (k >= cols.size()) fail("expected " + std::to_string(cols.size()) + " fields, got more");
      const Column c = cols[k];
      const std::string name(kColumns[static_cast<int>(c)].first);
      if (c == Column::id) {
        const auto r = std::from_chars(field.data(), field.data() + field.size(), id);
        if (field.empty() || r.ec != std::errc() || r.ptr != field.data() + field.size() || id < 0 ||
            id > 2'000'000'000) {
          fail("column id: expected an integer from 0 to 2000000000, got '" + std::string(field) + "'");
        }
      } else {
        double v = 0.0;
        const auto r = std::from_chars(field.data(), field.data() + field.size(), v);
        if (field.empty() || r.ec != std::errc() || r.ptr != field.data() + field.size() || !std::isfinite(v)) {
          fail("column " + name + ": expected a finite number, got '" + std::string(field) + "'");
        }
        if ((c == Column::radius || c == Column::sensing_radius) && !(v > 0.0)) {
          fail("column " + name + ": expected a number > 0 [m], got '" + std::string(field) + "'");
        }
        switch (c) {
          case Column::x: xyz[0] = v; break;
          case Column::y: xyz[1] = v; break;
          case Column::z: xyz[2] = v; break;
          case Column::radius: radius = v; break;
          default: sensing = v; break;
        }
      }
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    if (k + 1 != cols.size()) fail("expected " + std::to_string(cols.size()) + " fields, got " + std::to_string(k + 1));
    f.positions.emplace_back(xyz[0], xyz[1], xyz[2]);
    f.lines.push_back(line_no);
    for (const Column c : cols) {
      if (c == Column::id) f.ids.push_back(id);
      if (c == Column::radius) f.radius.push_back(radius);
      if (c == Column::sensing_radius) f.sensing_radius.push_back(sensing);
    }
  }
  if (cols.empty()) throw InputError(source + ": empty file, expected a header (x,y,z and optionally id, radius, sensing_radius) and one row per robot");
  if (f.positions.empty()) throw InputError(source + ": no robots (a header and no rows)");
  return f;
}

// The value of `key` in a .npy header dict ("{'descr': '<f8', 'fortran_order':
// False, 'shape': (3, 3), }"): the text after "'key':" up to the next
// top-level comma or the closing brace.
std::string_view npy_value(std::string_view header, std::string_view key) {
  const std::string quoted = "'" + std::string(key) + "'";
  const std::size_t at = header.find(quoted);
  if (at == std::string_view::npos) return {};
  std::size_t p = header.find(':', at + quoted.size());
  if (p == std::string_view::npos) return {};
  ++p;
  int depth = 0;
  std::size_t e = p;
  for (; e < header.size(); ++e) {
    const char ch = header[e];
    if (ch == '(') ++depth;
    if (ch == ')') --depth;
    if (depth == 0 && (ch == ',' || ch == '}')) break;
    if (depth < 0) break;
  }
  return trim(header.substr(p, e - p));
}

TeamFile parse_npy(std::string_view bytes, const std::string& source, std::size_t limit) {
  auto fail = [&](const std::string& what) { throw InputError(source + ": " + what); };
  if (bytes.size() < 10 || bytes.substr(0, 6) != std::string_view("\x93NUMPY", 6)) {
    fail("not a NumPy .npy file (no \\x93NUMPY magic)");
  }
  const auto major = static_cast<unsigned char>(bytes[6]);
  std::size_t header_len = 0, offset = 0;
  if (major == 1) {
    header_len = static_cast<unsigned char>(bytes[8]) | (static_cast<std::size_t>(static_cast<unsigned char>(bytes[9])) << 8);
    offset = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12) fail("truncated .npy header");
    for (int b = 0; b < 4; ++b) header_len |= static_cast<std::size_t>(static_cast<unsigned char>(bytes[8 + b])) << (8 * b);
    offset = 12;
  } else {
    fail("unsupported .npy format version " + std::to_string(major) + " (expected 1, 2 or 3)");
  }
  if (header_len > bytes.size() - offset) fail("truncated .npy header");
  const std::string_view header = bytes.substr(offset, header_len);
  const std::string_view descr = npy_value(header, "descr");
  if (descr != "'<f8'" && descr != "'<d'") {
    fail("dtype " + std::string(descr.empty() ? "(none)" : descr) + ": expected little-endian float64 ('<f8')");
  }
  if (npy_value(header, "fortran_order") != "False") fail("expected a C-order array (fortran_order: False)");
  std::string_view shape = npy_value(header, "shape");
  // "(n, 3)"
  if (shape.size() < 2 || shape.front() != '(' || shape.back() != ')') fail("bad shape in the .npy header");
  shape = shape.substr(1, shape.size() - 2);
  const std::size_t comma = shape.find(',');
  unsigned long long n = 0, m = 0;
  const std::string_view a = trim(shape.substr(0, comma)), b = comma == std::string_view::npos ? std::string_view() : trim(shape.substr(comma + 1));
  const std::string_view b_clean = !b.empty() && b.back() == ',' ? trim(b.substr(0, b.size() - 1)) : b;
  const auto ra = std::from_chars(a.data(), a.data() + a.size(), n);
  const auto rb = std::from_chars(b_clean.data(), b_clean.data() + b_clean.size(), m);
  if (comma == std::string_view::npos || ra.ec != std::errc() || ra.ptr != a.data() + a.size() || rb.ec != std::errc() ||
      rb.ptr != b_clean.data() + b_clean.size() || m != 3) {
    fail("shape (" + std::string(shape) + "): expected (n, 3), one row of x, y, z per robot");
  }
  if (n == 0) fail("no robots (shape (0, 3))");
  if (n > limit) fail(std::to_string(n) + " robots: more than " + std::to_string(limit));
  const std::size_t data = offset + header_len;
  if ((bytes.size() - data) / 24 < n) {
    fail("truncated: the header says " + std::to_string(n) + " rows, the file holds " +
         std::to_string((bytes.size() - data) / 24));
  }
  TeamFile f;
  f.positions.resize(n);
  static_assert(std::endian::native == std::endian::little, "the .npy reader assumes a little-endian host");
  for (std::size_t i = 0; i < n; ++i) {
    double v[3];
    std::memcpy(v, bytes.data() + data + 24 * i, sizeof v);
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(v[k])) {
        fail("row " + std::to_string(i) + ", column " + "xyz"[k] + ": expected a finite number, got " +
             (std::isnan(v[k]) ? "nan" : "inf"));
      }
    }
    f.positions[i] = Vec3(v[0], v[1], v[2]);
  }
  return f;
}

}  // namespace

TeamFile parse_team_file(const std::string& bytes, const std::string& source, std::size_t limit) {
  if (ends_with(source, ".npy")) return parse_npy(bytes, source, limit);
  if (ends_with(source, ".csv")) return parse_csv(bytes, source, limit);
  throw InputError(source + ": unknown team file type: expected a .csv or .npy file");
}

TeamFile read_team_file(const std::string& path, std::size_t limit) {
  if (!ends_with(path, ".npy") && !ends_with(path, ".csv")) {
    throw InputError(path + ": unknown team file type: expected a .csv or .npy file");
  }
  return parse_team_file(read_input_file(path, "team file", "a team file (.csv or .npy)"), path, limit);
}

}  // namespace perimeter::io
