// SPDX-License-Identifier: MIT
#include "perimeter/report/plot_data.hpp"
#include "perimeter/io/json_text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <unordered_map>

#include "perimeter/core/format.hpp"
#include "perimeter/core/error.hpp"
#include "perimeter/io/run_folder.hpp"
#include "perimeter/core/spatial_hash.hpp"

namespace perimeter::report {

std::vector<bool> emergency_flags(const std::vector<Vec3>& positions, const std::vector<double>& sensing_radius,
                                  double augmented_radius, double epsilon) {
  const double d1 = 2.0 * augmented_radius + epsilon;  // Def. 4: delta* < 1 below 2 r~ + eps
  std::vector<bool> flags(positions.size(), false);
  if (positions.size() < 2) return flags;
  spatial::NeighbourGrid grid;
  grid.build(positions, d1);
  std::vector<std::uint32_t> cand;
  for (std::size_t i = 0; i < positions.size(); ++i) {
    cand.clear();
    grid.candidates(i, cand);
    const double reach = std::min(d1, sensing_radius[i]);
    for (const std::uint32_t j : cand) {
      const double d = (positions[i] - positions[j]).norm();
      // Detected (Def. 1: Delta <= R_i) and inside the emergency band (Def. 4).
      if (d < d1 && d <= reach) {
        flags[i] = true;
        break;
      }
    }
  }
  return flags;
}

void frame_states(std::span<const io::TrajectoryRow> rows, const std::vector<double>& sensing,
                  double augmented_radius, double epsilon, bool rederive, FrameStates& out) {
  const std::size_t n = rows.size();
  out.recorded = !rederive && n > 0;
  for (const auto& r : rows) out.recorded = out.recorded && r.state.has_value();
  out.emergency.assign(n, false);
  out.yielding.assign(n, false);
  if (out.recorded) {
    for (std::size_t k = 0; k < n; ++k) {
      out.emergency[k] = *rows[k].state == control::ModulationState::emergency;
      out.yielding[k] = *rows[k].state == control::ModulationState::yielding;
    }
    return;
  }
  std::vector<Vec3> q(n);
  for (std::size_t k = 0; k < n; ++k) q[k] = rows[k].q;
  const std::vector<bool> estop = emergency_flags(q, sensing, augmented_radius, epsilon);
  for (std::size_t k = 0; k < n; ++k) {
    const io::TrajectoryRow& r = rows[k];
    out.emergency[k] = estop[k];
    // theta = 1, so some xi < 1 (eq. (5)): yielding to a robot with priority
    out.yielding[k] = !estop[k] && (r.phi < 1.0 || r.lambda < 1.0 || r.rho < 1.0);
  }
}

TraceBox trace_box_for(const Vec3& lo, const Vec3& hi) {
  const double mx = 0.25 * (hi.x() - lo.x()) + 0.5, my = 0.25 * (hi.y() - lo.y()) + 0.5;
  return TraceBox{lo.x() - mx, hi.x() + mx, lo.y() - my, hi.y() + my};
}

namespace {

std::FILE* open_out(const std::filesystem::path& p) {
  std::FILE* f = std::fopen(p.c_str(), "wb");
  if (!f) throw InputError(p.string() + ": cannot write");
  return f;
}

void close_out(std::FILE* f, const std::filesystem::path& p) {
  if (std::fclose(f) != 0) throw InputError(p.string() + ": cannot write");
}

std::string num(double v) { return format::shortest(v); }
std::string opt(const std::optional<double>& v) { return v ? format::shortest(*v) : std::string(); }

}  // namespace

PlotDataInfo prepare_plot_data(const std::filesystem::path& run_dir, const std::filesystem::path& data_dir,
                               const PlotDataOptions& o) {
  io::check_run_folder(run_dir);
  const io::Scenario sc = io::load_scenario_file((run_dir / io::run_folder::kScenarioYaml).string());
  const io::MetricsTable m = io::read_metrics_csv(run_dir / io::run_folder::kMetricsCsv);
  if (m.size() == 0) throw InputError((run_dir / io::run_folder::kMetricsCsv).string() + ": no rows");

  PlotDataInfo info;
  info.robots = sc.robots.size();
  info.metrics_rows = m.size();

  // Robots drawn one by one: all of a small team, else evenly spaced ones.
  std::vector<bool> drawn(sc.robots.size(), false);
  if (sc.robots.size() <= o.all_robots_up_to) {
    std::fill(drawn.begin(), drawn.end(), true);
  } else {
    const std::size_t k = std::max<std::size_t>(1, o.max_robots);
    for (std::size_t s = 0; s < k; ++s) drawn[s * sc.robots.size() / k] = true;
  }
  for (std::size_t i = 0; i < sc.robots.size(); ++i) {
    if (drawn[i]) info.drawn_ids.push_back(sc.robots[i].id);
  }
  std::vector<double> sensing(sc.robots.size());
  double max_r = 0.0, min_r = std::numeric_limits<double>::infinity();
  double max_R = 0.0, min_R = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < sc.robots.size(); ++i) {
    sensing[i] = sc.robots[i].params.sensing_radius;
    max_R = std::max(max_R, sensing[i]);
    min_R = std::min(min_R, sensing[i]);
    max_r = std::max(max_r, sc.robots[i].params.radius);
    min_r = std::min(min_r, sc.robots[i].params.radius);
  }

  // metrics.csv decimated: strided, keeping the last row and the row of the
  // smallest distance (a narrow dip must not vanish from Fig. 8b).
  {
    const std::size_t n = m.size();
    const std::size_t stride = (n + o.max_metrics_rows - 1) / std::max<std::size_t>(1, o.max_metrics_rows);
    std::size_t argmin = n;
    for (std::size_t k = 0; k < n; ++k) {
      if (m.min_distance[k] && (argmin == n || *m.min_distance[k] < *m.min_distance[argmin])) argmin = k;
    }
    const auto p = data_dir / "metrics.csv";
    std::FILE* f = open_out(p);
    std::fputs("t,W,min_distance,min_clearance,sum_speed\n", f);
    for (std::size_t k = 0; k < n; ++k) {
      if (k % std::max<std::size_t>(1, stride) != 0 && k + 1 != n && k != argmin) continue;
      std::fprintf(f, "%s,%s,%s,%s,%s\n", num(m.t[k]).c_str(), num(m.W[k]).c_str(), opt(m.min_distance[k]).c_str(),
                   opt(m.min_clearance[k]).c_str(), num(m.sum_speed[k]).c_str());
    }
    close_out(f, p);
  }

  // The trajectory (trajectory.bin or .csv): one pass; frames strided so that at most max_frames remain.
  // A run with `--trajectory none` has none: only the metric figures are drawn (info.json's "trajectory").
  std::error_code ec;
  info.has_trajectory = std::filesystem::is_regular_file(run_dir / io::run_folder::kTrajectoryBin, ec) ||
                        std::filesystem::is_regular_file(run_dir / io::run_folder::kTrajectoryCsv, ec);
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  if (info.has_trajectory && !o.metrics_only) {
    const std::size_t expected_frames = m.size();
    info.frame_stride = std::max<std::size_t>(1, (expected_frames + o.max_frames - 1) / std::max<std::size_t>(1, o.max_frames));
    const auto paths_p = data_dir / "paths.csv", team_p = data_dir / "team.csv";
    std::FILE* paths = open_out(paths_p);
    std::FILE* team = open_out(team_p);
    std::fputs("t,id,x,y,z,phi,lambda,rho,estop\n", paths);
    std::fputs("t,emergency,yielding\n", team);
    // Map a row's id to the robot's index in the scenario.
    std::unordered_map<int, std::size_t> index_of;
    for (std::size_t i = 0; i < sc.robots.size(); ++i) index_of[sc.robots[i].id] = i;
    std::vector<double> rr;
    FrameStates states;
    const std::filesystem::path traj_path = io::find_trajectory(run_dir);  // trajectory.bin or .csv
    const std::string traj = traj_path.string();
    io::FrameOptions fo;
    if (const auto sp = io::find_modulation_state(run_dir)) fo.states = *sp;
    // A quadrotor run's vehicle_state.csv: vehicles.csv for the vehicles figure (drawn robots).
    std::FILE* vehicles = nullptr;
    const auto vehicles_p = data_dir / "vehicles.csv";
    if (const auto vp = io::find_vehicle_state(run_dir)) {
      fo.vehicles = *vp;
      vehicles = open_out(vehicles_p);
      std::fputs("t,id,tilt_deg,thrust,velocity_error,position_error\n", vehicles);
      info.vehicles = true;
    }
    auto write_frame = [&](double t, std::span<const io::TrajectoryRow> rows) {
      rr.resize(rows.size());
      for (std::size_t k = 0; k < rows.size(); ++k) {
        const auto it = index_of.find(rows[k].id);
        if (it == index_of.end()) {
          throw InputError(traj + ": t = " + num(t) + ": robot id " + std::to_string(rows[k].id) +
                           " is not in scenario.yaml");
        }
        rr[k] = sensing[it->second];
      }
      frame_states(rows, rr, sc.team.augmented_radius, sc.team.epsilon, o.rederive_states, states);
      info.states_recorded = states.recorded;
      std::size_t n_e = 0, n_y = 0;
      for (std::size_t k = 0; k < rows.size(); ++k) {
        const io::TrajectoryRow& r = rows[k];
        n_e += states.emergency[k] ? 1 : 0;
        n_y += states.yielding[k] ? 1 : 0;
        if (!drawn[index_of[r.id]]) continue;
        if (vehicles && r.vehicle) {
          const auto& v = *r.vehicle;  // run_folder::kVehicleStateColumns after t, id
          std::fprintf(vehicles, "%s,%d,%s,%s,%s,%s\n", num(t).c_str(), r.id, num(v[17]).c_str(), num(v[7]).c_str(),
                       num(v[15]).c_str(), num(v[16]).c_str());
        }
        std::fprintf(paths, "%s,%d,%s,%s,%s,%s,%s,%s,%d\n", num(t).c_str(), r.id, num(r.q.x()).c_str(),
                     num(r.q.y()).c_str(), num(r.q.z()).c_str(), num(r.phi).c_str(), num(r.lambda).c_str(),
                     num(r.rho).c_str(), states.emergency[k] ? 1 : 0);
      }
      std::fprintf(team, "%s,%zu,%zu\n", num(t).c_str(), n_e, n_y);
    };
    // The last frame is always drawn.
    const io::KeptFrames kept = io::for_each_kept_frame(traj_path, info.frame_stride, write_frame, fo);
    info.frames = kept.frames;
    lo = kept.lo;
    hi = kept.hi;
    close_out(paths, paths_p);
    close_out(team, team_p);
    if (vehicles) close_out(vehicles, vehicles_p);
    if (info.frames == 0) throw InputError(traj + ": no rows");
  } else {
    // Gamma is traced about where the team started (scenario.yaml).
    for (const auto& r : sc.robots) {
      lo = lo.cwiseMin(r.position);
      hi = hi.cwiseMax(r.position);
    }
  }
  const std::filesystem::path out_dir = o.out_dir.empty() ? run_dir : o.out_dir;
  if (!o.metrics_only) {
    const std::vector<CurvePolyline> pieces = trace_curve(sc.curve, trace_box_for(lo, hi));
    write_curve_csv(out_dir / "curve.csv", pieces);
    for (const auto& p : pieces) info.curve_points += p.points.size() + (p.closed ? 1 : 0);
  }

  // Idle time per bin along Gamma (summary.json's surveillance), for the
  // idle and idle3d figures and, overlaid (metrics_only), compare_idle;
  // none in an older folder.
  nlohmann::ordered_json jw = nullptr;
  const std::optional<io::SurveillanceBins> bins = io::read_surveillance_bins(run_dir, sc.curve);
  if (const std::optional<io::SurveillanceBins>& w = bins) {
    const auto idle_p = data_dir / "idle.csv";
    std::FILE* f = open_out(idle_p);
    std::fputs("bin,s,x,y,z,max_idle,mean_idle\n", f);
    for (std::size_t b = 0; b < w->s.size(); ++b) {
      std::fprintf(f, "%zu,%s,%s,%s,%s,%s,%s\n", b, num(w->s[b]).c_str(), num(w->points[b].x()).c_str(),
                   num(w->points[b].y()).c_str(), num(w->points[b].z()).c_str(), opt(w->max_idle_of[b]).c_str(),
                   opt(w->mean_idle_of[b]).c_str());
    }
    close_out(f, idle_p);
    auto o = [](const std::optional<double>& v) { return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr); };
    jw = {{"length", w->length}, {"bins", w->s.size()}, {"from", o(w->from)}, {"max_idle", o(w->max_idle)},
          {"mean_idle", o(w->mean_idle)}, {"ideal_idle", o(w->ideal_idle)}};
  }

  nlohmann::ordered_json j;
  j["name"] = sc.name;
  j["model"] = std::string(config::to_string(sc.model));
  j["robots"] = info.robots;
  j["drawn_ids"] = info.drawn_ids;
  j["frames"] = info.frames;
  j["frame_stride"] = info.frame_stride;
  j["metrics_rows"] = info.metrics_rows;
  j["augmented_radius"] = sc.team.augmented_radius;
  j["epsilon"] = sc.team.epsilon;
  j["v_max"] = sc.team.v_max;
  j["min_body_radius"] = min_r;
  j["max_body_radius"] = max_r;
  j["min_sensing_radius"] = min_R;
  j["max_sensing_radius"] = max_R;
  j["dt"] = sc.simulation.dt;
  j["duration"] = sc.simulation.duration;
  j["curve_csv"] = (out_dir / "curve.csv").string();
  j["run_dir"] = run_dir.string();
  j["trajectory"] = info.has_trajectory;
  j["vehicles"] = info.vehicles;
  if (sc.model == config::Model::quadrotor) j["weight"] = sc.vehicle.params.mass * sc.vehicle.params.g;  // m g [N]
  j["states"] = info.states_recorded ? "recorded" : "re-derived";
  j["surveillance"] = jw;
  const auto p = data_dir / "info.json";
  std::FILE* f = open_out(p);
  const std::string text = io::json_text(j);
  std::fwrite(text.data(), 1, text.size(), f);
  close_out(f, p);
  return info;
}

}  // namespace perimeter::report
