// SPDX-License-Identifier: MIT
#include "perimeter/view/run_scene.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "perimeter/core/error.hpp"
#include "perimeter/curve/curve_sampling.hpp"
#include "perimeter/io/trajectory_bin.hpp"

namespace perimeter::view {
namespace {

// |x|, |y|, |z| <= 1e12 m (docs/limits.md): the viewer sends positions as
// floats, and a double beyond float's range cast to float is undefined.
constexpr double kMaxCoordinate = 1e12;

struct Row {
  double t = 0;
  int id = 0;
  double v[11] = {};  // x y z vx vy vz alpha1 alpha2 phi lambda rho
};

[[noreturn]] void bad(const std::filesystem::path& f, std::size_t line, const std::string& what) {
  throw InputError(f.string() + ":" + std::to_string(line) + ": " + what);
}

// Parses a trajectory row; `full` false reads only t (skipped frames).
void parse_row(const std::string& s, const std::filesystem::path& f, std::size_t line, bool full, Row& r) {
  const char* p = s.data();
  const char* end = p + s.size();
  auto field = [&](double& out, const char* name) {
    const auto res = std::from_chars(p, end, out);
    if (res.ec != std::errc() || !std::isfinite(out)) bad(f, line, std::string("expected a finite number for ") + name);
    p = res.ptr;
    if (p < end && *p == ',') ++p;
    else if (p != end) bad(f, line, std::string("unexpected text after ") + name);
  };
  field(r.t, "t");
  if (!full) return;
  const auto res = std::from_chars(p, end, r.id);
  if (res.ec != std::errc() || res.ptr == end || *res.ptr != ',') bad(f, line, "expected an integer id");
  p = res.ptr + 1;
  static const char* names[11] = {"x", "y", "z", "vx", "vy", "vz", "alpha1", "alpha2", "phi", "lambda", "rho"};
  for (int k = 0; k < 11; ++k) field(r.v[k], names[k]);
  if (p != end) bad(f, line, "more than 13 columns");
  for (int k = 0; k < 3; ++k) {
    if (!(std::abs(r.v[k]) <= kMaxCoordinate)) bad(f, line, std::string(names[k]) + ": expected |" + names[k] + "| <= 1e12 m");
  }
}

// Kept frame k is the file's frame source[k]: min(F, budget) of them,
// evenly spaced, first and last included.
void choose_frames(RunFrames& fr, const FramesParams& params) {
  const std::size_t budget = std::max<std::size_t>(2, params.max_robot_frames / fr.robots);
  const std::size_t keep = std::min(fr.logged_frames, budget);
  for (std::size_t k = 0; k < keep; ++k) {
    const std::size_t src = keep == 1 ? 0
                                      : static_cast<std::size_t>(std::llround(static_cast<double>(k) *
                                                                              static_cast<double>(fr.logged_frames - 1) /
                                                                              static_cast<double>(keep - 1)));
    fr.source.push_back(src);
  }
  fr.positions.resize(keep * fr.robots * 3);
  fr.modulation.resize(keep * fr.robots * 3);
}

// trajectory.bin: the header gives N and F; only the kept frames are read.
RunFrames read_binary_trajectory(const std::filesystem::path& bin, const FramesParams& params) {
  io::TrajectoryBinReader reader(bin);
  RunFrames fr;
  fr.robots = reader.robots();
  fr.logged_frames = reader.frames();
  if (fr.logged_frames == 0) throw InputError(bin.string() + ": no frames");
  fr.ids = reader.ids();
  double prev_t = -std::numeric_limits<double>::infinity();
  for (std::size_t frame = 0; frame < fr.logged_frames; ++frame) {
    double t = 0;
    std::uint64_t step = 0;
    reader.read_time(frame, t, step);
    if (!(t > prev_t)) {
      throw InputError(bin.string() + ": frame " + std::to_string(frame) + ": t does not increase from one step to the next");
    }
    prev_t = t;
  }
  choose_frames(fr, params);
  io::TrajectoryFrame f;
  const std::size_t n = fr.robots;
  for (std::size_t k = 0; k < fr.source.size(); ++k) {
    reader.read_frame(fr.source[k], f);
    fr.times.push_back(f.t);
    for (std::size_t i = 0; i < n; ++i) {
      const std::span<const double> v = f.row(i);
      const std::size_t o = (k * n + i) * 3;
      for (std::size_t c = 0; c < 3; ++c) {
        if (!(std::abs(v[c]) <= kMaxCoordinate)) {
          throw InputError(bin.string() + ": frame " + std::to_string(fr.source[k]) + ", robot " +
                           std::to_string(fr.ids[i]) + ": " + "xyz"[c] + " beyond 1e12 m (a damaged trajectory?)");
        }
        fr.positions[o + c] = static_cast<float>(v[c]);
        fr.modulation[o + c] = quantize_modulation(v[8 + c]);
      }
    }
  }
  return fr;
}

}  // namespace

std::uint8_t quantize_modulation(double v) noexcept {
  if (!(v > 0.0)) return 0;
  if (v >= 1.0) return 255;
  return static_cast<std::uint8_t>(1 + std::min(253.0, std::floor(253.0 * v)));
}

RunFrames read_trajectory(const std::filesystem::path& csv, const FramesParams& params) {
  if (csv.extension() == ".bin") return read_binary_trajectory(csv, params);
  static const char* kHeader = "t,id,x,y,z,vx,vy,vz,alpha1,alpha2,phi,lambda,rho";
  std::ifstream in(csv, std::ios::binary);
  if (!in) throw InputError(csv.string() + ": cannot open (is this a run folder? see `perimeter run`)");
  std::string line;
  if (!std::getline(in, line) || line != kHeader) bad(csv, 1, std::string("expected the header ") + kHeader);

  // Pass 1: rows and rows per step (the first step's).
  RunFrames fr;
  std::size_t rows = 0;
  double t0 = 0;
  bool first_done = false;
  Row r;
  while (std::getline(in, line)) {
    if (line.empty()) bad(csv, rows + 2, "empty line");
    if (!first_done) {
      parse_row(line, csv, rows + 2, false, r);
      if (rows == 0) t0 = r.t;
      if (r.t != t0) first_done = true;
      else fr.robots = rows + 1;
    }
    ++rows;
  }
  if (rows == 0) bad(csv, 2, "no rows");
  if (rows % fr.robots != 0)
    bad(csv, rows + 1, std::to_string(rows) + " rows are not a whole number of steps of " + std::to_string(fr.robots) + " robots");
  fr.logged_frames = rows / fr.robots;
  const std::size_t n = fr.robots;
  choose_frames(fr, params);
  const std::size_t keep = fr.source.size();

  // Pass 2: parse the kept steps.
  in.clear();
  in.seekg(0);
  std::getline(in, line);
  std::size_t k = 0;
  double prev_t = -std::numeric_limits<double>::infinity();
  for (std::size_t frame = 0; frame < fr.logged_frames && k < keep; ++frame) {
    const bool kept = fr.source[k] == frame;
    for (std::size_t i = 0; i < n; ++i) {
      std::getline(in, line);
      const std::size_t lineno = frame * n + i + 2;
      parse_row(line, csv, lineno, kept, r);
      if (i == 0) {
        if (!(r.t > prev_t)) bad(csv, lineno, "t does not increase from one step to the next");
        prev_t = r.t;
        if (kept) fr.times.push_back(r.t);
      } else if (r.t != prev_t) {
        bad(csv, lineno, "step of " + std::to_string(n) + " robots ends early (t changes)");
      }
      if (!kept) continue;
      if (frame == 0) fr.ids.push_back(r.id);
      else if (fr.ids[i] != r.id) bad(csv, lineno, "robot order differs from the first step's");
      const std::size_t o = (k * n + i) * 3;
      for (int c = 0; c < 3; ++c) {
        fr.positions[o + c] = static_cast<float>(r.v[c]);
        fr.modulation[o + c] = quantize_modulation(r.v[8 + c]);
      }
    }
    if (kept) ++k;
  }
  return fr;
}

std::string frames_binary(const RunFrames& fr) {
  static_assert(sizeof(float) == 4);
  std::string out;
  out.resize(fr.positions.size() * 4 + fr.modulation.size());
  std::memcpy(out.data(), fr.positions.data(), fr.positions.size() * 4);  // x86/arm: little-endian
  std::memcpy(out.data() + fr.positions.size() * 4, fr.modulation.data(), fr.modulation.size());
  return out;
}

std::string scene_json(const io::Scenario& sc, const RunFrames& fr, const std::string& summary_text) {
  using nlohmann::json;
  std::map<int, const config::RobotSpec*> by_id;
  for (const auto& r : sc.robots) by_id[r.id] = &r;
  json robots = {{"id", json::array()}, {"radius", json::array()}, {"sensing_radius", json::array()}};
  for (int id : fr.ids) {
    const auto it = by_id.find(id);
    if (it == by_id.end())
      throw InputError("trajectory: robot id " + std::to_string(id) + " is not in scenario.yaml");
    robots["id"].push_back(id);
    robots["radius"].push_back(it->second->params.radius);
    robots["sensing_radius"].push_back(it->second->params.sensing_radius);
  }

  // Bounds of the run.
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (std::size_t k = 0; k < fr.positions.size(); k += 3)
    for (int c = 0; c < 3; ++c) {
      lo[c] = std::min(lo[c], static_cast<double>(fr.positions[k + c]));
      hi[c] = std::max(hi[c], static_cast<double>(fr.positions[k + c]));
    }

  // Gamma, searched in the run's xy box enlarged (robots converge onto it).
  const double cx = 0.5 * (lo[0] + hi[0]), cy = 0.5 * (lo[1] + hi[1]);
  const double half = 0.75 * std::max(hi[0] - lo[0], hi[1] - lo[1]) + 1.0;
  curve::GammaSamplingParams gp;
  gp.box = {cx - half, cx + half, cy - half, cy + half};
  gp.cells = 400;
  const auto loops = curve::sample_gamma(sc.curve, gp);
  json jloops = json::array();
  double glo[3] = {lo[0], lo[1], lo[2]}, ghi[3] = {hi[0], hi[1], hi[2]};
  double gxlo = 1e300, gxhi = -1e300, gylo = 1e300, gyhi = -1e300;
  for (const auto& l : loops) {
    json pts = json::array();
    for (const Vec3& q : l.points) {
      for (int c = 0; c < 3; ++c) {
        pts.push_back(q[c]);
        glo[c] = std::min(glo[c], q[c]);
        ghi[c] = std::max(ghi[c], q[c]);
      }
      gxlo = std::min(gxlo, q.x());
      gxhi = std::max(gxhi, q.x());
      gylo = std::min(gylo, q.y());
      gyhi = std::max(gyhi, q.y());
    }
    jloops.push_back({{"closed", l.closed}, {"points", std::move(pts)}});
  }
  // alpha2 = 0 over Gamma's xy box enlarged by 30% (the run's box when no Gamma).
  if (loops.empty()) {
    gxlo = lo[0], gxhi = hi[0], gylo = lo[1], gyhi = hi[1];
  }
  const double mx = 0.3 * std::max(gxhi - gxlo, 0.5), my = 0.3 * std::max(gyhi - gylo, 0.5);
  const curve::SamplingBox sbox{gxlo - mx, gxhi + mx, gylo - my, gyhi + my};
  const curve::HeightGrid grid = curve::sample_alpha2_surface(sc.curve, sbox, 48, 48);
  const double zpad = 0.25 * std::max(ghi[2] - glo[2], 1.0);

  json j;
  j["name"] = sc.name;
  j["team"] = {{"augmented_radius", sc.team.augmented_radius},
               {"epsilon", sc.team.epsilon},
               {"v_max", sc.team.v_max}};
  j["robots"] = std::move(robots);
  j["frames"] = {{"count", fr.times.size()},
                 {"robots", fr.robots},
                 {"logged", fr.logged_frames},
                 {"times", fr.times},
                 {"url", "/api/frames.bin"},
                 {"layout", "float32 positions [frame][robot][x,y,z], then uint8 modulation [frame][robot][phi,lambda,rho]: "
                            "0 = 0, 255 = 1, else 1 + floor(253 v)"}};
  j["curve"] = {{"gamma", std::move(jloops)},
                {"cylinder_z", {glo[2] - zpad, ghi[2] + zpad}},
                {"surface",
                 {{"x_min", grid.box.x_min}, {"x_max", grid.box.x_max}, {"y_min", grid.box.y_min},
                  {"y_max", grid.box.y_max}, {"nx", grid.nx}, {"ny", grid.ny}, {"z", grid.z}}}};
  j["bounds"] = {{"min", {lo[0], lo[1], lo[2]}}, {"max", {hi[0], hi[1], hi[2]}}};
  j["summary"] = summary_text.empty() ? json(nullptr) : json::parse(summary_text, nullptr, false);
  if (j["summary"].is_discarded()) j["summary"] = nullptr;
  return j.dump();
}

}  // namespace perimeter::view
