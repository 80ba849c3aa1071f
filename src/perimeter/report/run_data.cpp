// SPDX-License-Identifier: MIT
#include "perimeter/report/run_data.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "perimeter/core/error.hpp"
#include "perimeter/io/trajectory_bin.hpp"

namespace perimeter::report {

void split_csv(const std::string& line, std::vector<std::string_view>& fields) {
  fields.clear();
  std::string_view s(line);
  if (!s.empty() && s.back() == '\r') s.remove_suffix(1);
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = s.find(',', start);
    if (comma == std::string_view::npos) {
      fields.push_back(s.substr(start));
      return;
    }
    fields.push_back(s.substr(start, comma - start));
    start = comma + 1;
  }
}

std::optional<double> parse_field(std::string_view s, const std::string& where) {
  if (s.empty()) return std::nullopt;
  double v = 0.0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v)) {
    throw InputError(where + ": expected a number, got '" + std::string(s) + "'");
  }
  return v;
}

namespace {

struct Columns {
  std::vector<int> index;  // per wanted name: its column, or -1
};

Columns find_columns(const std::string& header, const std::vector<const char*>& names,
                     const std::string& file, std::size_t required) {
  std::vector<std::string_view> f;
  split_csv(header, f);
  Columns c;
  for (std::size_t k = 0; k < names.size(); ++k) {
    int found = -1;
    for (std::size_t j = 0; j < f.size(); ++j) {
      if (f[j] == names[k]) found = static_cast<int>(j);
    }
    if (found < 0 && k < required) throw InputError(file + ":1: header: missing column '" + names[k] + "'");
    c.index.push_back(found);
  }
  return c;
}

std::ifstream open_read(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open (is this a run folder written by `perimeter run`?)");
  return in;
}

}  // namespace

MetricsTable read_metrics_csv(const std::filesystem::path& path) {
  std::ifstream in = open_read(path);
  const std::string file = path.string();
  std::string line;
  if (!std::getline(in, line)) throw InputError(file + ": empty file");
  const Columns c = find_columns(line, {"t", "W", "min_distance", "min_clearance", "sum_speed"}, file, 5);
  MetricsTable m;
  std::vector<std::string_view> f;
  for (std::size_t lineno = 2; std::getline(in, line); ++lineno) {
    if (line.empty()) continue;
    split_csv(line, f);
    const std::string where = file + ":" + std::to_string(lineno);
    auto field = [&](int k) -> std::optional<double> {
      const int j = c.index[static_cast<std::size_t>(k)];
      if (static_cast<std::size_t>(j) >= f.size()) throw InputError(where + ": too few fields");
      return parse_field(f[static_cast<std::size_t>(j)], where);
    };
    auto required = [&](int k, const char* name) {
      const auto v = field(k);
      if (!v) throw InputError(where + ": " + name + ": empty");
      return *v;
    };
    m.t.push_back(required(0, "t"));
    m.W.push_back(required(1, "W"));
    m.min_distance.push_back(field(2));
    m.min_clearance.push_back(field(3));
    m.sum_speed.push_back(required(4, "sum_speed"));
  }
  return m;
}

namespace {

// Positions a trajectory may hold (docs/limits.md): |x|, |y|, |z| <= 1e12 m.
// Beyond that, extents, differences and squared distances in the figures
// and exports overflow; such a file is damaged or hand-made, not a run.
constexpr double kMaxCoordinate = 1e12;

// One row from its id and the kTrajectoryFields values x, y, z, vx, vy, vz,
// alpha1, alpha2, phi, lambda, rho (the order of both trajectory formats).
// `where` names the file and row for a message.
template <class Where>
TrajectoryRow make_row(int id, const double* v, Where&& where) {
  for (int k = 0; k < 3; ++k) {
    if (!(std::abs(v[k]) <= kMaxCoordinate)) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.17g", v[k]);
      throw InputError(where() + ": " + "xyz"[k] + " = " + buf + " m, expected |" + "xyz"[k] +
                       "| <= 1e12 m (a damaged trajectory?)");
    }
  }
  TrajectoryRow r;
  r.id = id;
  r.q = Vec3(v[0], v[1], v[2]);
  r.v = Vec3(v[3], v[4], v[5]);
  r.alpha1 = v[6];
  r.alpha2 = v[7];
  r.phi = v[8];
  r.lambda = v[9];
  r.rho = v[10];
  return r;
}

// trajectory.bin (io/trajectory_bin.hpp): frames in order, rows in id order.
std::size_t for_each_binary_frame(const std::filesystem::path& path, const FrameCallback& callback) {
  io::TrajectoryBinReader reader(path);
  io::TrajectoryFrame f;
  std::vector<TrajectoryRow> rows(reader.robots());
  std::size_t frames = 0;
  while (reader.next(f)) {
    for (std::size_t i = 0; i < rows.size(); ++i) {
      rows[i] = make_row(reader.ids()[i], f.row(i).data(), [&] {
        return path.string() + ": frame " + std::to_string(frames) + ", robot " + std::to_string(reader.ids()[i]);
      });
    }
    ++frames;
    if (!callback(f.t, rows)) return frames;
  }
  return frames;
}

}  // namespace

std::size_t for_each_frame(const std::filesystem::path& path, const FrameCallback& callback) {
  if (path.extension() == ".bin") return for_each_binary_frame(path, callback);
  std::ifstream in = open_read(path);
  const std::string file = path.string();
  std::string line;
  if (!std::getline(in, line)) throw InputError(file + ": empty file");
  const Columns c = find_columns(
      line, {"t", "id", "x", "y", "z", "vx", "vy", "vz", "alpha1", "alpha2", "phi", "lambda", "rho"}, file, 13);
  std::vector<TrajectoryRow> rows;
  std::vector<std::string_view> f;
  double frame_t = 0.0;
  std::size_t frames = 0;
  double vals[13];
  for (std::size_t lineno = 2; std::getline(in, line); ++lineno) {
    if (line.empty()) continue;
    split_csv(line, f);
    const std::string_view* fp = f.data();
    for (std::size_t k = 0; k < 13; ++k) {
      const std::size_t j = static_cast<std::size_t>(c.index[k]);
      if (j >= f.size()) throw InputError(file + ":" + std::to_string(lineno) + ": too few fields");
      const std::string_view s = fp[j];
      const auto r = std::from_chars(s.data(), s.data() + s.size(), vals[k]);
      if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(vals[k])) {
        throw InputError(file + ":" + std::to_string(lineno) + ": expected a number, got '" + std::string(s) + "'");
      }
    }
    if (!rows.empty() && vals[0] != frame_t) {
      ++frames;
      if (!callback(frame_t, rows)) return frames;
      rows.clear();
    }
    frame_t = vals[0];
    // An id is an integer from 0 to 2^31 - 1 (checked before the cast: a
    // double outside int's range cast to int is undefined behaviour).
    if (!(vals[1] >= 0.0 && vals[1] <= 2147483647.0 && vals[1] == std::floor(vals[1]))) {
      throw InputError(file + ":" + std::to_string(lineno) + ": id: expected an integer from 0 to 2147483647, got '" +
                       std::string(fp[static_cast<std::size_t>(c.index[1])]) + "'");
    }
    rows.push_back(make_row(static_cast<int>(vals[1]), vals + 2,
                            [&] { return file + ":" + std::to_string(lineno); }));
  }
  if (!rows.empty()) {
    ++frames;
    callback(frame_t, rows);
  }
  return frames;
}

KeptFrames for_each_kept_frame(const std::filesystem::path& path, std::size_t stride,
                               const std::function<void(double t, std::span<const TrajectoryRow> rows)>& on_kept) {
  KeptFrames k;
  std::vector<TrajectoryRow> last_rows;
  double last_t = 0.0;
  bool last_kept = false;
  std::size_t frame = 0;
  k.frames = for_each_frame(path, [&](double t, std::span<const TrajectoryRow> rows) {
    for (const auto& r : rows) {
      k.lo = k.lo.cwiseMin(r.q);
      k.hi = k.hi.cwiseMax(r.q);
    }
    last_kept = frame % stride == 0;
    if (last_kept) {
      on_kept(t, rows);
    } else {
      last_rows.assign(rows.begin(), rows.end());
      last_t = t;
    }
    ++frame;
    return true;
  });
  if (!last_kept && !last_rows.empty()) on_kept(last_t, last_rows);
  return k;
}

}  // namespace perimeter::report
