// SPDX-License-Identifier: MIT
#include "perimeter/view/run_scene.hpp"
#include "perimeter/io/json_text.hpp"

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
#include "perimeter/io/run_folder.hpp"

namespace perimeter::view {
namespace {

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

}  // namespace

std::uint8_t quantize_modulation(double v) noexcept {
  if (!(v > 0.0)) return 0;
  if (v >= 1.0) return 255;
  return static_cast<std::uint8_t>(1 + std::min(253.0, std::floor(253.0 * v)));
}

RunFrames read_trajectory(const std::filesystem::path& path, const FramesParams& params) {
  // Pass 1: the frame count (trajectory.bin: its header); pass 2: the kept
  // frames, through the run folder's reader (io/run_folder.hpp), which
  // checks every frame's shape and values.
  RunFrames fr;
  fr.logged_frames = io::count_frames(path);
  if (fr.logged_frames == 0) throw InputError(path.string() + ": no frames (a trajectory with a header only)");
  io::FrameOptions o;
  std::size_t k = 0;  // next kept frame
  o.wanted = [&](std::size_t frame) {
    return fr.source.empty() ? frame == 0 : k < fr.source.size() && fr.source[k] == frame;
  };
  io::for_each_frame(path, [&](double t, std::span<const io::TrajectoryRow> rows) {
    if (fr.source.empty()) {  // frame 0 gives N and the ids
      fr.robots = rows.size();
      for (const auto& r : rows) fr.ids.push_back(r.id);
      choose_frames(fr, params);
    }
    const std::size_t n = fr.robots;
    fr.times.push_back(t);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t off = (k * n + i) * 3;
      const double mod[3] = {rows[i].phi, rows[i].lambda, rows[i].rho};
      for (std::size_t c = 0; c < 3; ++c) {
        fr.positions[off + c] = static_cast<float>(rows[i].q[static_cast<Eigen::Index>(c)]);  // |q| <= 1e12 m: checked
        fr.modulation[off + c] = quantize_modulation(mod[c]);
      }
    }
    ++k;
    return k < fr.source.size();
  }, o);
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

  double max_body = 0.0;  // r_i + r_j of the largest bodies: the collision line, as `perimeter plot` draws it
  for (const auto& r : sc.robots) max_body = std::max(max_body, r.params.radius);
  json j;
  j["name"] = sc.name;
  j["team"] = {{"augmented_radius", sc.team.augmented_radius},
               {"epsilon", sc.team.epsilon},
               {"v_max", sc.team.v_max},
               {"collision_distance", 2.0 * max_body}};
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
  // Gamma coloured by idle time (summary.json's surveillance): the bin
  // centres, in order along Gamma, and each bin's longest idle time (null: open).
  j["curve"]["idle"] = nullptr;
  if (const auto w = io::parse_surveillance_bins(summary_text, sc.curve, "summary.json")) {
    json pts = json::array(), idle = json::array();
    double top = 0.0;
    for (std::size_t b = 0; b < w->s.size(); ++b) {
      for (int c = 0; c < 3; ++c) pts.push_back(w->points[b][c]);
      idle.push_back(w->max_idle_of[b] ? json(*w->max_idle_of[b]) : json(nullptr));
      if (w->max_idle_of[b]) top = std::max(top, *w->max_idle_of[b]);
    }
    j["curve"]["idle"] = {{"points", std::move(pts)}, {"max_idle", std::move(idle)}, {"top", top},
                          {"ideal_idle", w->ideal_idle ? json(*w->ideal_idle) : json(nullptr)}};
  }
  j["bounds"] = {{"min", {lo[0], lo[1], lo[2]}}, {"max", {hi[0], hi[1], hi[2]}}};
  j["summary"] = summary_text.empty() ? json(nullptr) : json::parse(summary_text, nullptr, false);
  if (j["summary"].is_discarded()) j["summary"] = nullptr;
  return io::json_text(j, -1);
}

}  // namespace perimeter::view
