// SPDX-License-Identifier: MIT
#include "perimeter/io/run_writer.hpp"

#include <charconv>
#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "perimeter/core/error.hpp"

namespace perimeter::io {

namespace {

const char* kFiles[] = {"trajectory.csv", "trajectory.bin", "metrics.csv", "summary.json", "scenario.yaml"};

std::filesystem::path partial(const std::filesystem::path& dir, const char* name) {
  return dir / (std::string(name) + ".partial");
}

std::FILE* open_write(const std::filesystem::path& p) {
  std::FILE* f = std::fopen(p.c_str(), "wb");
  if (!f) throw InputError(p.string() + ": cannot write (check the --out folder)");
  return f;
}

void append(std::string& buf, double v) {
  char tmp[32];
  const auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
  buf.append(tmp, r.ptr);
}

}  // namespace

std::string format_double(double v) {
  std::string s;
  append(s, v);
  return s;
}

RunWriter::RunWriter(std::filesystem::path dir, const Scenario& scenario, std::size_t log_every,
                     TrajectoryFormat trajectory)
    : dir_(std::move(dir)), scenario_(scenario), log_every_(log_every == 0 ? 1 : log_every),
      last_step_(scenario.simulation.steps()), format_(trajectory) {
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec || !std::filesystem::is_directory(dir_)) {
    throw InputError(dir_.string() + ": cannot create the output folder (" + ec.message() + ")");
  }
  if (format_ == TrajectoryFormat::csv) {
    trajectory_ = open_write(partial(dir_, "trajectory.csv"));
    std::fputs("t,id,x,y,z,vx,vy,vz,alpha1,alpha2,phi,lambda,rho\n", trajectory_);
  } else if (format_ == TrajectoryFormat::binary) {  // the header's ids: the first frame's order
    binary_ids_.reserve(scenario.robots.size());
    for (const auto& r : scenario.robots) binary_ids_.push_back(r.id);
  }
  metrics_ = open_write(partial(dir_, "metrics.csv"));
  std::fputs("t,W,min_distance,min_clearance,sum_speed\n", metrics_);
}

RunWriter::~RunWriter() {
  if (trajectory_) std::fclose(trajectory_);
  binary_.reset();
  if (metrics_) std::fclose(metrics_);
  if (!committed_) {
    std::error_code ec;
    for (const char* name : kFiles) std::filesystem::remove(partial(dir_, name), ec);
  }
}

void RunWriter::on_state(std::size_t k, double t, const sim::SwarmView& view,
                         const metrics::StepMetrics& m) {
  if (progress_ && (k % 50 == 0 || k == last_step_)) {
    const auto now = std::chrono::steady_clock::now();
    if (k == 0) progress_start_ = now;
    const double elapsed = std::chrono::duration<double>(now - progress_start_).count();
    const double rate = elapsed > 0 ? static_cast<double>(k) / elapsed : 0.0;  // steps per wall second
    std::fprintf(stdout, "\r  t = %8.2f s  (%3.0f%%)  W = %-12.6g  %8.3g steps/s  %6.0f s left", t,
                 100.0 * static_cast<double>(k) / static_cast<double>(std::max<std::size_t>(1, last_step_)), m.W, rate,
                 rate > 0 ? static_cast<double>(last_step_ - k) / rate : 0.0);
    std::fflush(stdout);
    if (k == last_step_) std::fputs("\r\033[K", stdout);
  }
  if (k % log_every_ != 0 && k != last_step_) return;
  buffer_.clear();
  const auto pos = view.positions;
  const auto vel = view.velocities;
  const auto out = view.outputs;
  const auto robots = view.robots;
  if (format_ == TrajectoryFormat::binary) {
    if (!binary_) {
      binary_ids_.clear();
      for (const auto& r : robots) binary_ids_.push_back(r.id);
      binary_ = std::make_unique<TrajectoryBinWriter>(partial(dir_, "trajectory.bin"), binary_ids_);
    }
    frame_.resize(robots.size() * kTrajectoryFields);
    double* p = frame_.data();
    for (std::size_t i = 0; i < robots.size(); ++i, p += kTrajectoryFields) {
      if (robots[i].id != binary_ids_[i]) {  // the header's ids hold for every frame
        throw InputError((dir_ / "trajectory.bin").string() + ": robot order changed at step " + std::to_string(k));
      }
      const double row[kTrajectoryFields] = {pos[i].x(), pos[i].y(), pos[i].z(), vel[i].x(), vel[i].y(), vel[i].z(),
                                              out[i].alpha1, out[i].alpha2, out[i].phi, out[i].lambda, out[i].rho};
      std::copy(row, row + kTrajectoryFields, p);
    }
    binary_->write_frame(t, k, frame_);
  }
  for (std::size_t i = 0; trajectory_ && i < robots.size(); ++i) {
    append(buffer_, t);
    buffer_ += ',';
    buffer_ += std::to_string(robots[i].id);
    for (const double v : {pos[i].x(), pos[i].y(), pos[i].z(), vel[i].x(), vel[i].y(), vel[i].z(),
                           out[i].alpha1, out[i].alpha2, out[i].phi, out[i].lambda, out[i].rho}) {
      buffer_ += ',';
      append(buffer_, v);
    }
    buffer_ += '\n';
  }
  if (trajectory_) std::fwrite(buffer_.data(), 1, buffer_.size(), trajectory_);
  buffer_.clear();
  append(buffer_, t);
  // A team whose pairs are all beyond one grid cell reports no distance:
  // the CSV keeps the column numeric with an empty field.
  for (const double v : {m.W, m.min_distance, m.min_clearance, m.sum_speed}) {
    buffer_ += ',';
    if (std::isfinite(v)) append(buffer_, v);
  }
  buffer_ += '\n';
  std::fwrite(buffer_.data(), 1, buffer_.size(), metrics_);
}

void check_run_folder(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    throw InputError(dir.string() + ": not a folder (expected a run folder written by `perimeter run`)");
  }
  if (!std::filesystem::is_regular_file(dir / "scenario.yaml", ec)) {
    throw InputError(dir.string() + ": not a run folder: it has no scenario.yaml (a run folder written by "
                     "`perimeter run` holds scenario.yaml, metrics.csv, summary.json and a trajectory)");
  }
}

namespace {

// The one definition of summary.json: with a scenario (`perimeter run`,
// Python's run_scenario) its name, model, tolerance and warnings too; without
// (Python's run of a swarm) the run's figures alone.
nlohmann::ordered_json summary_object(const Scenario* sc, const metrics::RunSummary& s,
                                      std::span<const config::RobotSpec> robots, double dt, double wall_seconds,
                                      std::span<const sim::VehicleTracking> vehicles) {
  using nlohmann::ordered_json;
  auto finite_or_null = [](double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); };
  ordered_json j;
  if (sc) {
    j["scenario"] = sc->name;
    j["model"] = std::string(config::to_string(sc->model));
  }
  j["robots"] = s.robots;
  j["converged"] = s.converged;
  j["deadlock"] = s.deadlock;
  j["initial_W"] = s.initial_W;
  j["final_W"] = s.final_W;
  j["final_max_V"] = s.final_max_V;
  if (sc) j["convergence_tolerance"] = sc->simulation.convergence_tolerance;
  j["converged_time"] = s.converged_time ? ordered_json(*s.converged_time) : ordered_json(nullptr);
  j["min_distance"] = finite_or_null(s.min_distance);
  j["min_distance_time"] = s.min_distance_time;
  j["min_clearance"] = finite_or_null(s.min_clearance);
  j["collisions"] = s.collisions;
  ordered_json pairs = ordered_json::array();
  for (const auto& [a, b] : s.collision_pairs) pairs.push_back({robots[a].id, robots[b].id});
  j["collision_pairs"] = pairs;
  j["tail_max_sum_speed"] = s.tail_max_sum_speed;
  j["steps"] = s.steps;
  j["dt"] = dt;
  j["duration"] = static_cast<double>(s.steps) * dt;
  j["wall_seconds"] = wall_seconds;
  const double robot_steps = static_cast<double>(s.robots) * static_cast<double>(s.steps);
  j["robot_steps_per_second"] = wall_seconds > 0 ? robot_steps / wall_seconds : 0.0;
  if (sc && sc->model == config::Model::quadrotor) {
    const double physics_steps = static_cast<double>(s.steps) * static_cast<double>(sc->pipeline.ticks_per_control());
    j["physics_dt"] = sc->pipeline.physics_dt();
    j["physics_steps"] = static_cast<std::size_t>(physics_steps);
    const double vehicle_steps = static_cast<double>(s.robots) * physics_steps;
    j["vehicle_steps_per_second"] = wall_seconds > 0 ? vehicle_steps / wall_seconds : 0.0;
    ordered_json list = ordered_json::array();
    for (const auto& v : vehicles) {
      ordered_json e;
      e["id"] = v.id;
      e["max_velocity_error"] = v.max_velocity_error;
      e["rms_velocity_error"] = v.rms_velocity_error;
      e["max_tilt_deg"] = v.max_tilt_deg;
      e["saturation_time"] = v.saturation_time;
      list.push_back(e);
    }
    j["vehicles"] = list;
  }
  if (sc) j["warnings"] = sc->warnings;
  return j;
}

}  // namespace

std::string summary_json(const Scenario& sc, const metrics::RunSummary& s, double wall_seconds,
                         std::span<const sim::VehicleTracking> vehicles) {
  return summary_object(&sc, s, sc.robots, sc.simulation.dt, wall_seconds, vehicles).dump(2) + "\n";
}

std::string run_summary_json(const metrics::RunSummary& s, std::span<const config::RobotSpec> robots, double dt,
                             double wall_seconds) {
  return summary_object(nullptr, s, robots, dt, wall_seconds, {}).dump(2) + "\n";
}

void RunWriter::commit(const metrics::RunSummary& summary, double wall_seconds,
                       std::span<const sim::VehicleTracking> vehicles) {
  const bool ok_t = !trajectory_ || std::fclose(trajectory_) == 0;
  const bool ok_m = std::fclose(metrics_) == 0;
  trajectory_ = metrics_ = nullptr;
  if (!ok_t || !ok_m) throw InputError(dir_.string() + ": writing the run failed (disk full?)");
  if (format_ == TrajectoryFormat::binary && !binary_) {  // no frame logged: a header only
    binary_ = std::make_unique<TrajectoryBinWriter>(partial(dir_, "trajectory.bin"), binary_ids_);
  }
  if (binary_) binary_->close();
  {
    std::ofstream f(partial(dir_, "scenario.yaml"), std::ios::binary);
    f << "# Resolved scenario of this run: defaults applied, generators expanded.\n";
    write_yaml(f, scenario_);
    std::ofstream g(partial(dir_, "summary.json"), std::ios::binary);
    g << summary_json(scenario_, summary, wall_seconds, vehicles);
    if (!f || !g) throw InputError(dir_.string() + ": writing the run failed (disk full?)");
  }
  // summary.json last: its presence means the folder is whole. An older
  // run's summary goes first, so a failure between renames cannot pair it
  // with this run's files.
  std::error_code rm_ec;
  std::filesystem::remove(dir_ / "summary.json", rm_ec);
  // Readers take whichever trajectory file the folder has: none may be stale.
  const std::string traj = trajectory_file_name(format_);
  for (const char* name : {"trajectory.csv", "trajectory.bin"}) {
    if (traj != name) std::filesystem::remove(dir_ / name, rm_ec);
  }
  for (const char* name : {"trajectory.csv", "trajectory.bin", "metrics.csv", "scenario.yaml", "summary.json"}) {
    if ((std::string_view(name) == "trajectory.csv" || std::string_view(name) == "trajectory.bin") && traj != name) continue;
    std::error_code ec;
    std::filesystem::rename(partial(dir_, name), dir_ / name, ec);
    if (ec) throw InputError((dir_ / name).string() + ": cannot write (" + ec.message() + ")");
  }
  committed_ = true;
}

}  // namespace perimeter::io
