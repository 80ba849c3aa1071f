// SPDX-License-Identifier: MIT
// The run folder's reader (run_folder.hpp): metrics.csv, summary.json, the
// trajectory (trajectory.csv or trajectory.bin) with modulation_state.csv
// merged when the folder has it, and check_run_folder.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <span>
#include <sstream>

#include "perimeter/core/format.hpp"
#include "perimeter/core/error.hpp"
#include "perimeter/io/run_folder.hpp"
#include "perimeter/curve/arc_length.hpp"

namespace perimeter::io {

void check_run_folder(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    throw InputError(dir.string() + ": not a folder (expected a run folder written by `perimeter run`)");
  }
  if (!std::filesystem::is_regular_file(dir / run_folder::kScenarioYaml, ec)) {
    throw InputError(dir.string() + ": not a run folder: it has no scenario.yaml (a run folder written by "
                     "`perimeter run` holds scenario.yaml, metrics.csv, summary.json and a trajectory)");
  }
}

std::optional<std::filesystem::path> find_modulation_state(const std::filesystem::path& run_dir) {
  std::error_code ec;
  const auto p = run_dir / run_folder::kModulationStateCsv;
  if (std::filesystem::is_regular_file(p, ec)) return p;
  return std::nullopt;
}

std::optional<std::filesystem::path> find_vehicle_state(const std::filesystem::path& run_dir) {
  std::error_code ec;
  const auto p = run_dir / run_folder::kVehicleStateCsv;
  if (std::filesystem::is_regular_file(p, ec)) return p;
  return std::nullopt;
}

namespace {

// One CSV line's fields (no quoting: run folders have none); a trailing CR
// is dropped.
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

// A number written by the writer; empty gives std::nullopt.
std::optional<double> parse_field(std::string_view s, const std::string& where) {
  if (s.empty()) return std::nullopt;
  double v = 0.0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v)) {
    throw InputError(where + ": expected a number, got '" + std::string(s) + "'");
  }
  return v;
}

// Per wanted name: its column in the header (the first `required` must be there), or -1.
std::vector<int> find_columns(const std::string& header, std::span<const char* const> names, const std::string& file,
                              std::size_t required) {
  std::vector<std::string_view> f;
  split_csv(header, f);
  std::vector<int> index;
  for (std::size_t k = 0; k < names.size(); ++k) {
    int found = -1;
    for (std::size_t j = 0; j < f.size(); ++j) {
      if (f[j] == names[k]) found = static_cast<int>(j);
    }
    if (found < 0 && k < required) throw InputError(file + ":1: header: missing column '" + names[k] + "'");
    index.push_back(found);
  }
  return index;
}

std::ifstream open_read(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open (is this a run folder written by `perimeter run`?)");
  return in;
}

// An id is an integer from 0 to 2^31 - 1 (checked before the cast: a
// double outside int's range cast to int is undefined behaviour).
int parse_id(double v, std::string_view text, const std::string& where) {
  if (!(v >= 0.0 && v <= 2147483647.0 && v == std::floor(v))) {
    throw InputError(where + ": id: expected an integer from 0 to 2147483647, got '" + std::string(text) + "'");
  }
  return static_cast<int>(v);
}

}  // namespace

MetricsTable read_metrics_csv(const std::filesystem::path& path) {
  std::ifstream in = open_read(path);
  const std::string file = path.string();
  std::string line;
  if (!std::getline(in, line)) throw InputError(file + ": empty file");
  const std::vector<int> c = find_columns(line, run_folder::kMetricsColumns, file, run_folder::kMetricsRequiredColumns);
  MetricsTable m;
  std::vector<std::string_view> f;
  for (std::size_t lineno = 2; std::getline(in, line); ++lineno) {
    if (line.empty()) continue;
    split_csv(line, f);
    const std::string where = file + ":" + std::to_string(lineno);
    auto field = [&](int k) -> std::optional<double> {
      const int j = c[static_cast<std::size_t>(k)];
      if (static_cast<std::size_t>(j) >= f.size()) throw InputError(where + ": too few fields");
      return parse_field(f[static_cast<std::size_t>(j)], where);
    };
    auto required = [&](int k) {
      const auto v = field(k);
      if (!v) throw InputError(where + ": " + run_folder::kMetricsColumns[static_cast<std::size_t>(k)] + ": empty");
      return *v;
    };
    m.t.push_back(required(0));
    m.W.push_back(required(1));
    m.min_distance.push_back(field(2));
    m.min_clearance.push_back(field(3));
    m.sum_speed.push_back(required(4));
    auto optional_column = [&](int k) -> std::optional<double> {  // absent in older folders
      return c[static_cast<std::size_t>(k)] < 0 ? std::nullopt : field(k);
    };
    m.max_idle.push_back(optional_column(5));
    m.gap_max_ratio.push_back(optional_column(6));
    m.gap_min_ratio.push_back(optional_column(7));
  }
  return m;
}

std::string read_summary_json(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return "";
  std::ifstream in = open_read(path);
  std::ostringstream s;
  s << in.rdbuf();
  std::string text = s.str();
  const auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw InputError(path.string() + ": expected a JSON object (summary.json)");
  for (const char* k : run_folder::kSummaryRequiredFields) {
    if (!j.contains(k)) throw InputError(path.string() + ": missing field '" + k + "'");
  }
  return text;
}

namespace {

// Positions a trajectory may hold (docs/limits.md): |x|, |y|, |z| <= 1e12 m.
// Beyond that, extents, differences and squared distances in the figures,
// exports and the viewer's floats overflow; such a file is damaged or
// hand-made, not a run.
constexpr double kMaxCoordinate = 1e12;

// One row from its id and the kTrajectoryFields values x, y, z, vx, vy, vz,
// alpha1, alpha2, phi, lambda, rho (the order of both trajectory formats).
// `where` names the file and row for a message.
template <class Where>
void make_row(int id, const double* v, Where&& where, TrajectoryRow& r) {
  for (int k = 0; k < 3; ++k) {
    if (!(std::abs(v[k]) <= kMaxCoordinate)) {
      throw InputError(where() + ": " + "xyz"[k] + " = " + format::general(v[k], 17) + " m, expected |" + "xyz"[k] +
                       "| <= 1e12 m (a damaged trajectory?)");
    }
  }
  r.id = id;
  r.q = Vec3(v[0], v[1], v[2]);
  r.v = Vec3(v[3], v[4], v[5]);
  r.alpha1 = v[6];
  r.alpha2 = v[7];
  r.phi = v[8];
  r.lambda = v[9];
  r.rho = v[10];
  r.state.reset();
  r.vehicle.reset();
}

// A file read alongside the trajectory (modulation_state.csv,
// vehicle_state.csv): a header with at least `required` of `columns`, then
// one row per trajectory row, the same t and id in the same order.
class AlignedCsv {
 public:
  AlignedCsv(const std::filesystem::path& p, std::span<const char* const> columns, std::size_t required)
      : file_(p.string()), in_(open_read(p)) {
    std::string line;
    if (!std::getline(in_, line)) throw InputError(file_ + ": empty file");
    col_ = find_columns(line, columns, file_, required);
  }
  // Reads the row of the trajectory's row (t, id); "file:line" for messages.
  const std::string& next(double t, int id) {
    for (;;) {
      ++lineno_;
      if (!std::getline(in_, line_)) {
        throw InputError(file_ + ":" + std::to_string(lineno_) + ": ends before the trajectory (expected the row of t = " +
                         format::shortest(t) + ", robot " + std::to_string(id) + ")");
      }
      if (!line_.empty()) break;
    }
    split_csv(line_, f_);
    where_ = file_ + ":" + std::to_string(lineno_);
    const std::optional<double> row_t = parse_field(field(0), where_);
    const std::optional<double> row_id = parse_field(field(1), where_);
    if (!row_t || !row_id || *row_t != t || parse_id(*row_id, field(1), where_) != id) {
      throw InputError(where_ + ": t, id = " + std::string(field(0)) + ", " + std::string(field(1)) +
                       ", expected the trajectory's row t = " + format::shortest(t) + ", robot " + std::to_string(id));
    }
    return where_;
  }
  // Column k of the header's list, in the row last read.
  std::string_view field(std::size_t k) const {
    const auto j = static_cast<std::size_t>(col_[k]);
    if (j >= f_.size()) throw InputError(where_ + ": too few fields");
    return f_[j];
  }
  // After the trajectory's last row: nothing but blank lines may follow.
  void finish() {
    while (std::getline(in_, line_)) {
      ++lineno_;
      if (!line_.empty()) {
        throw InputError(file_ + ":" + std::to_string(lineno_) + ": a row beyond the trajectory's last");
      }
    }
  }

 private:
  std::string file_;
  std::ifstream in_;
  std::vector<int> col_;
  std::size_t lineno_ = 1;
  std::string line_, where_;
  std::vector<std::string_view> f_;
};

// modulation_state.csv: t, id, state.
class StateStream {
 public:
  explicit StateStream(const std::filesystem::path& p) : csv_(p, run_folder::kModulationStateColumns, 3) {}
  control::ModulationState next(double t, int id) {
    const std::string& where = csv_.next(t, id);
    const std::string_view s = csv_.field(2);
    if (s == "free") return control::ModulationState::free;
    if (s == "yielding") return control::ModulationState::yielding;
    if (s == "emergency") return control::ModulationState::emergency;
    throw InputError(where + ": state: expected free, yielding or emergency, got '" + std::string(s) + "'");
  }
  void finish() { csv_.finish(); }

 private:
  AlignedCsv csv_;
};

// vehicle_state.csv: t, id, then run_folder::kVehicleStateFields numbers.
class VehicleStream {
 public:
  using Row = std::array<double, run_folder::kVehicleStateFields>;
  explicit VehicleStream(const std::filesystem::path& p)
      : csv_(p, run_folder::kVehicleStateColumns, run_folder::kVehicleStateColumns.size()) {}
  Row next(double t, int id) {
    const std::string& where = csv_.next(t, id);
    Row r{};
    for (std::size_t k = 0; k < r.size(); ++k) {
      const std::optional<double> v = parse_field(csv_.field(k + 2), where + ": " + run_folder::kVehicleStateColumns[k + 2]);
      if (!v) throw InputError(where + ": " + run_folder::kVehicleStateColumns[k + 2] + ": expected a number, got ''");
      r[k] = *v;
    }
    return r;
  }
  void finish() { csv_.finish(); }

 private:
  AlignedCsv csv_;
};

// The rows' companions: modulation_state.csv, vehicle_state.csv (either may be absent).
struct Companions {
  StateStream* states = nullptr;
  VehicleStream* vehicles = nullptr;
  bool any() const noexcept { return states || vehicles; }
  void fill(double t, TrajectoryRow& r) {
    if (states) r.state = states->next(t, r.id);
    if (vehicles) r.vehicle = vehicles->next(t, r.id);
  }
  void finish() {
    if (states) states->finish();
    if (vehicles) vehicles->finish();
  }
};

// trajectory.bin (trajectory_bin.hpp): frames in order, rows in id order.
std::size_t for_each_binary_frame(const std::filesystem::path& path, const FrameCallback& callback,
                                  const FrameOptions& o, Companions& states) {
  TrajectoryBinReader reader(path);
  TrajectoryFrame f;
  std::vector<TrajectoryRow> rows(reader.robots());
  const std::vector<int>& ids = reader.ids();
  double prev_t = -std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < reader.frames(); ++k) {
    const bool wanted = !o.wanted || o.wanted(k);
    if (wanted || states.any()) {
      reader.read_frame(k, f);
    } else {
      std::uint64_t step = 0;
      reader.read_time(k, f.t, step);
    }
    if (!(f.t > prev_t)) {
      throw InputError(path.string() + ": frame " + std::to_string(k) + ": t does not increase from one step to the next");
    }
    prev_t = f.t;
    if (!wanted && !states.any()) continue;
    for (std::size_t i = 0; i < rows.size(); ++i) {
      make_row(ids[i], f.row(i).data(), [&] {
        return path.string() + ": frame " + std::to_string(k) + ", robot " + std::to_string(ids[i]);
      }, rows[i]);
      states.fill(f.t, rows[i]);
    }
    if (wanted && !callback(f.t, rows)) return reader.frames();
  }
  states.finish();
  return reader.frames();
}

std::size_t for_each_csv_frame(const std::filesystem::path& path, const FrameCallback& callback,
                               const FrameOptions& o, Companions& states) {
  std::ifstream in = open_read(path);
  const std::string file = path.string();
  std::string line;
  if (!std::getline(in, line)) throw InputError(file + ": empty file");
  const std::vector<int> c = find_columns(line, run_folder::kTrajectoryColumns, file, 13);
  std::vector<TrajectoryRow> rows;
  std::vector<int> first_ids;  // the first frame's robots, in order
  std::vector<std::string_view> f;
  double frame_t = 0.0;
  double vals[13];
  std::size_t frames = 0;  // frames completed
  std::size_t in_frame = 0;  // rows of the current frame
  bool stopped = false;
  auto where = [&](std::size_t lineno) { return file + ":" + std::to_string(lineno); };
  auto end_frame = [&](std::size_t lineno) {
    if (frames > 0 && in_frame != first_ids.size()) {
      throw InputError(where(lineno) + ": the step at t = " + format::shortest(frame_t) + " has " +
                       std::to_string(in_frame) + " rows, expected " + std::to_string(first_ids.size()) +
                       " (the first step's robots)");
    }
    const bool wanted = !o.wanted || o.wanted(frames);
    ++frames;
    if (wanted && !stopped && !callback(frame_t, rows)) stopped = true;
    rows.clear();
    in_frame = 0;
  };
  std::size_t lineno = 1;
  for (lineno = 2; std::getline(in, line); ++lineno) {
    if (line.empty()) continue;
    split_csv(line, f);
    for (std::size_t k = 0; k < 13; ++k) {
      const std::size_t j = static_cast<std::size_t>(c[k]);
      if (j >= f.size()) throw InputError(where(lineno) + ": too few fields");
      const std::string_view s = f[j];
      const auto r = std::from_chars(s.data(), s.data() + s.size(), vals[k]);
      if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(vals[k])) {
        throw InputError(where(lineno) + ": expected a number, got '" + std::string(s) + "'");
      }
    }
    const bool new_frame = in_frame == 0 || vals[0] != frame_t;
    if (new_frame && in_frame > 0) {
      if (!(vals[0] > frame_t)) {
        throw InputError(where(lineno) + ": t = " + std::string(f[static_cast<std::size_t>(c[0])]) +
                         " does not increase from one step to the next");
      }
      end_frame(lineno);
      if (stopped) return frames;
    }
    frame_t = vals[0];
    const int id = parse_id(vals[1], f[static_cast<std::size_t>(c[1])], where(lineno));
    if (frames == 0) {
      first_ids.push_back(id);
    } else if (in_frame >= first_ids.size() || first_ids[in_frame] != id) {
      throw InputError(where(lineno) + ": robot id " + std::to_string(id) + " where the first step has " +
                       (in_frame < first_ids.size() ? "robot " + std::to_string(first_ids[in_frame])
                                                    : std::string("no more robots")) +
                       " (every step lists the same robots in the same order)");
    }
    ++in_frame;
    const bool wanted = !o.wanted || o.wanted(frames);
    if (wanted || states.any()) {
      rows.emplace_back();
      make_row(id, vals + 2, [&] { return where(lineno); }, rows.back());
      states.fill(frame_t, rows.back());
    }
  }
  if (in_frame > 0) end_frame(lineno);
  if (!stopped) states.finish();
  return frames;
}

}  // namespace

std::size_t for_each_frame(const std::filesystem::path& path, const FrameCallback& callback, const FrameOptions& o) {
  std::optional<StateStream> states;
  if (!o.states.empty()) states.emplace(o.states);
  std::optional<VehicleStream> vehicles;
  if (!o.vehicles.empty()) vehicles.emplace(o.vehicles);
  Companions c{states ? &*states : nullptr, vehicles ? &*vehicles : nullptr};
  if (path.extension() == ".bin") return for_each_binary_frame(path, callback, o, c);
  return for_each_csv_frame(path, callback, o, c);
}

std::size_t count_frames(const std::filesystem::path& path) {
  if (path.extension() == ".bin") return TrajectoryBinReader(path).frames();
  FrameOptions o;
  o.wanted = [](std::size_t) { return false; };
  return for_each_frame(path, [](double, std::span<const TrajectoryRow>) { return true; }, o);
}

KeptFrames for_each_kept_frame(const std::filesystem::path& path, std::size_t stride,
                               const std::function<void(double t, std::span<const TrajectoryRow> rows)>& on_kept,
                               const FrameOptions& options) {
  KeptFrames k;
  std::vector<TrajectoryRow> last_rows;
  double last_t = 0.0;
  bool last_kept = false;
  std::size_t frame = 0;
  FrameOptions o;
  o.states = options.states;  // every frame is read: the extent covers them all
  o.vehicles = options.vehicles;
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
  }, o);
  if (!last_kept && !last_rows.empty()) on_kept(last_t, last_rows);
  return k;
}

std::optional<SurveillanceBins> read_surveillance_bins(const std::filesystem::path& dir, const curve::Curve& curve) {
  const std::filesystem::path path = dir / run_folder::kSummaryJson;
  return parse_surveillance_bins(read_summary_json(path), curve, path.string());
}

std::optional<SurveillanceBins> parse_surveillance_bins(const std::string& text, const curve::Curve& curve,
                                                        const std::string& file) {
  if (text.empty()) return std::nullopt;
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("surveillance") || !j["surveillance"].is_object())
    return std::nullopt;
  const nlohmann::json& w = j["surveillance"];
  const std::string where = file + ": surveillance.";
  auto opt = [&](const nlohmann::json& v, const std::string& field) -> std::optional<double> {
    if (v.is_null()) return std::nullopt;
    if (!v.is_number() || !std::isfinite(v.get<double>())) throw InputError(where + field + ": expected a number or null");
    return v.get<double>();
  };
  auto list = [&](const char* field) {
    if (!w.contains(field) || !w[field].is_array()) throw InputError(where + field + ": expected an array");
    std::vector<std::optional<double>> out;
    for (const auto& v : w[field]) out.push_back(opt(v, field));
    return out;
  };
  SurveillanceBins b;
  b.max_idle_of = list("bin_max_idle");
  b.mean_idle_of = list("bin_mean_idle");
  if (b.max_idle_of.empty() || b.mean_idle_of.size() != b.max_idle_of.size())
    throw InputError(where + "bin_mean_idle: expected as many bins as bin_max_idle (>= 1)");
  for (const char* f : {"from", "max_idle", "mean_idle", "ideal_idle"}) {
    if (!w.contains(f)) throw InputError(where + f + ": missing");
  }
  b.from = opt(w["from"], "from");
  b.max_idle = opt(w["max_idle"], "max_idle");
  b.mean_idle = opt(w["mean_idle"], "mean_idle");
  b.ideal_idle = opt(w["ideal_idle"], "ideal_idle");
  std::optional<curve::ArcLength> arc;
  try {
    arc.emplace(curve::ArcLength::of_curve(curve));
  } catch (const InputError&) {
    return std::nullopt;
  }
  b.length = arc->length();
  const std::size_t B = b.max_idle_of.size();
  for (std::size_t k = 0; k < B; ++k) {
    const double s = (static_cast<double>(k) + 0.5) * b.length / static_cast<double>(B);
    b.s.push_back(s);
    b.points.push_back(arc->point_at(s));
  }
  return b;
}

}  // namespace perimeter::io
