// SPDX-License-Identifier: MIT
// The run folder's writer (run_folder.hpp): RunFolderWriter (the files),
// RunWriter (`perimeter run`'s observer), summary.json.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "perimeter/core/format.hpp"
#include "perimeter/io/json_text.hpp"
#include "perimeter/core/error.hpp"
#include "perimeter/io/run_folder.hpp"

namespace perimeter::io {

namespace {

std::FILE* open_write(const std::filesystem::path& p) {
  std::FILE* f = std::fopen(p.c_str(), "wb");
  if (!f) throw InputError(p.string() + ": cannot write (check the --out folder)");
  return f;
}

void append(std::string& buf, double v) { format::append_shortest(buf, v); }

template <std::size_t N>
void put_header(std::FILE* f, const std::array<const char*, N>& columns) {
  const std::string h = run_folder::header_line(columns);
  std::fwrite(h.data(), 1, h.size(), f);
}

// One frame's rows "t,id,f_0,...,f_{F-1}\n" (trajectory.csv, vehicle_state.csv):
// robot i's fields are fields[i F .. i F + F).
void csv_rows(std::string& out, const std::string& t_text, std::span<const int> ids, std::span<const double> fields,
              std::size_t F) {
  out.clear();
  for (std::size_t i = 0; i < ids.size(); ++i) {
    out += t_text;
    out += ',';
    out += std::to_string(ids[i]);
    for (std::size_t k = 0; k < F; ++k) {
      out += ',';
      append(out, fields[i * F + k]);
    }
    out += '\n';
  }
}

bool close_file(std::FILE*& f) {
  if (!f) return true;
  const bool ok = std::fclose(f) == 0;
  f = nullptr;
  return ok;
}

}  // namespace

const char* modulation_state_name(control::ModulationState s) noexcept {
  switch (s) {
    case control::ModulationState::free: return "free";
    case control::ModulationState::yielding: return "yielding";
    case control::ModulationState::emergency: return "emergency";
  }
  return "free";
}

// ------------------------------------------------------------ the files

std::filesystem::path RunFolderWriter::partial(const char* name) const {
  return dir_ / (std::string(name) + ".partial");
}

RunFolderWriter::RunFolderWriter(std::filesystem::path dir, Options options)
    : dir_(std::move(dir)), options_(std::move(options)) {
  if (options_.trajectory == TrajectoryFormat::none) {
    options_.modulation_state = false;
    options_.vehicle_state = false;
  }
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec || !std::filesystem::is_directory(dir_)) {
    throw InputError(dir_.string() + ": cannot create the output folder (" + ec.message() + ")");
  }
  if (options_.trajectory == TrajectoryFormat::csv) {
    trajectory_ = open_write(partial(run_folder::kTrajectoryCsv));
    put_header(trajectory_, run_folder::kTrajectoryColumns);
  }
  if (options_.modulation_state) {
    states_ = open_write(partial(run_folder::kModulationStateCsv));
    put_header(states_, run_folder::kModulationStateColumns);
  }
  if (options_.vehicle_state) {
    vehicles_ = open_write(partial(run_folder::kVehicleStateCsv));
    put_header(vehicles_, run_folder::kVehicleStateColumns);
  }
  metrics_ = open_write(partial(run_folder::kMetricsCsv));
  put_header(metrics_, run_folder::kMetricsColumns);
  if (options_.events) {
    events_ = open_write(partial(run_folder::kEventsCsv));
    put_header(events_, run_folder::kEventsColumns);
  }
}

RunFolderWriter::~RunFolderWriter() {
  close_file(trajectory_);
  binary_.reset();
  close_file(states_);
  close_file(vehicles_);
  close_file(metrics_);
  close_file(events_);
  if (!committed_) {
    std::error_code ec;
    for (const char* name : {run_folder::kTrajectoryCsv, run_folder::kTrajectoryBin, run_folder::kModulationStateCsv,
                             run_folder::kVehicleStateCsv,
                             run_folder::kMetricsCsv, run_folder::kEventsCsv, run_folder::kSummaryJson,
                             run_folder::kScenarioYaml}) {
      std::filesystem::remove(partial(name), ec);
    }
  }
}

void RunFolderWriter::write_frame(double t, std::uint64_t step, std::span<const int> ids,
                                  std::span<const double> fields, std::span<const control::ModulationState> states) {
  constexpr std::size_t F = run_folder::kTrajectoryFields;
  const std::size_t n = ids.size();
  if (fields.size() != n * F || (options_.modulation_state && states.size() != n)) {
    throw InputError(dir_.string() + ": a frame of " + std::to_string(n) + " robots with " +
                     std::to_string(fields.size()) + " values and " + std::to_string(states.size()) +
                     " states, expected 11 values and one state per robot");
  }
  if (options_.trajectory == TrajectoryFormat::binary) {
    if (!binary_) {
      options_.ids.assign(ids.begin(), ids.end());  // the header's ids: the first frame's order
      binary_ = std::make_unique<TrajectoryBinWriter>(partial(run_folder::kTrajectoryBin), options_.ids);
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (i >= options_.ids.size() || ids[i] != options_.ids[i]) {  // the header's ids hold for every frame
        throw InputError((dir_ / run_folder::kTrajectoryBin).string() + ": robot order changed at step " +
                         std::to_string(step));
      }
    }
    binary_->write_frame(t, step, fields);
  }
  if (!trajectory_ && !states_) return;
  t_text_.clear();
  append(t_text_, t);
  if (trajectory_) {
    csv_rows(buffer_, t_text_, ids, fields, F);
    std::fwrite(buffer_.data(), 1, buffer_.size(), trajectory_);
  }
  if (states_) {
    buffer_.clear();
    for (std::size_t i = 0; i < n; ++i) {
      buffer_ += t_text_;
      buffer_ += ',';
      buffer_ += std::to_string(ids[i]);
      buffer_ += ',';
      buffer_ += modulation_state_name(states[i]);
      buffer_ += '\n';
    }
    std::fwrite(buffer_.data(), 1, buffer_.size(), states_);
  }
}

std::array<double, run_folder::kVehicleStateFields> vehicle_fields(const sim::VehicleSample& s) noexcept {
  return {s.quaternion[0],    s.quaternion[1],    s.quaternion[2],    s.quaternion[3],    s.omega.x(), s.omega.y(),
          s.omega.z(),        s.thrust,           s.rotor_thrusts[0], s.rotor_thrusts[1], s.rotor_thrusts[2],
          s.rotor_thrusts[3], s.v_cmd.x(),        s.v_cmd.y(),        s.v_cmd.z(),        s.velocity_error,
          s.position_error,   s.tilt_deg};
}

void RunFolderWriter::write_vehicle_frame(double t, std::span<const int> ids, std::span<const double> fields) {
  if (!vehicles_) return;
  constexpr std::size_t F = run_folder::kVehicleStateFields;
  const std::size_t n = ids.size();
  if (fields.size() != n * F) {
    throw InputError(dir_.string() + ": a vehicle frame of " + std::to_string(n) + " robots with " +
                     std::to_string(fields.size()) + " values, expected " + std::to_string(F) + " per robot");
  }
  t_text_.clear();
  append(t_text_, t);
  csv_rows(buffer_, t_text_, ids, fields, F);
  std::fwrite(buffer_.data(), 1, buffer_.size(), vehicles_);
}

void RunFolderWriter::write_metrics(double t, const metrics::StepMetrics& m) {
  buffer_.clear();
  append(buffer_, t);
  // A team whose pairs are all beyond one grid cell reports no distance:
  // the CSV keeps the column numeric with an empty field.
  for (const double v : {m.W, m.min_distance, m.min_clearance, m.sum_speed}) {
    buffer_ += ',';
    if (std::isfinite(v)) append(buffer_, v);
  }
  // Surveillance (appended columns): empty when not measured.
  for (const std::optional<double>& v : {m.max_idle, m.gap_max_ratio, m.gap_min_ratio}) {
    buffer_ += ',';
    if (v && std::isfinite(*v)) append(buffer_, *v);
  }
  buffer_ += '\n';
  std::fwrite(buffer_.data(), 1, buffer_.size(), metrics_);
}

void RunFolderWriter::write_event(double t, int id, const std::string& event, const std::string& detail) {
  if (!events_) return;
  std::string d = detail;
  std::replace(d.begin(), d.end(), ',', ';');
  buffer_.clear();
  append(buffer_, t);
  buffer_ += ',' + std::to_string(id) + ',' + event + ',' + d + '\n';
  std::fwrite(buffer_.data(), 1, buffer_.size(), events_);
}

std::size_t remove_previous_figures(const std::filesystem::path& dir) {
  std::size_t removed = 0;
  std::error_code ec;
  auto remove = [&](const std::filesystem::path& p) {
    if (std::filesystem::is_regular_file(p, ec) && std::filesystem::remove(p, ec)) ++removed;
  };
  const auto index = dir / "figures.json";
  if (std::filesystem::is_regular_file(index, ec)) {
    std::ifstream in(index);
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
    if (j.is_object() && j.contains("figures") && j["figures"].is_object()) {
      for (const auto& [name, fig] : j["figures"].items()) {
        if (!fig.is_object() || !fig.contains("files") || !fig["files"].is_array()) continue;
        for (const auto& f : fig["files"]) {
          if (!f.is_string()) continue;
          const std::string file = f.get<std::string>();
          // A plain file name of this folder, never a path out of it.
          if (file.empty() || file == "." || file == ".." || file.find('/') != std::string::npos) continue;
          remove(dir / file);
        }
      }
    }
    remove(index);
  }
  remove(dir / "curve.csv");
  return removed;
}

void RunFolderWriter::commit(const std::string& scenario_yaml, const std::string& summary_json) {
  const bool ok_t = close_file(trajectory_);
  const bool ok_s = close_file(states_);
  const bool ok_v = close_file(vehicles_);
  const bool ok_m = close_file(metrics_);
  const bool ok_e = close_file(events_);
  if (!ok_t || !ok_s || !ok_v || !ok_m || !ok_e) throw InputError(dir_.string() + ": writing the run failed (disk full?)");
  if (options_.trajectory == TrajectoryFormat::binary && !binary_) {  // no frame logged: a header only
    binary_ = std::make_unique<TrajectoryBinWriter>(partial(run_folder::kTrajectoryBin), options_.ids);
  }
  if (binary_) binary_->close();
  for (const auto& [name, text] : {std::pair{run_folder::kScenarioYaml, &scenario_yaml},
                                   std::pair{run_folder::kSummaryJson, &summary_json}}) {
    std::FILE* f = open_write(partial(name));
    const bool ok = std::fwrite(text->data(), 1, text->size(), f) == text->size();
    if (!close_file(f) || !ok) throw InputError(dir_.string() + ": writing the run failed (disk full?)");
  }
  // summary.json last: its presence means the folder is whole. An older
  // run's summary goes first, so a failure between renames cannot pair it
  // with this run's files.
  std::error_code rm_ec;
  std::filesystem::remove(dir_ / run_folder::kSummaryJson, rm_ec);
  // Readers take whichever files the folder has: none may be stale.
  const std::string traj = trajectory_file_name(options_.trajectory);
  const struct {
    const char* name;
    bool written;
  } files[] = {{run_folder::kTrajectoryCsv, traj == run_folder::kTrajectoryCsv},
               {run_folder::kTrajectoryBin, traj == run_folder::kTrajectoryBin},
               {run_folder::kModulationStateCsv, options_.modulation_state},
               {run_folder::kVehicleStateCsv, options_.vehicle_state},
               {run_folder::kMetricsCsv, true},
               {run_folder::kEventsCsv, options_.events},
               {run_folder::kScenarioYaml, true},
               {run_folder::kSummaryJson, true}};
  for (const auto& f : files) {
    if (!f.written) std::filesystem::remove(dir_ / f.name, rm_ec);
  }
  remove_previous_figures(dir_);  // an earlier run's figures would pass for this run's
  for (const auto& f : files) {
    if (!f.written) continue;
    std::error_code ec;
    std::filesystem::rename(partial(f.name), dir_ / f.name, ec);
    if (ec) throw InputError((dir_ / f.name).string() + ": cannot write (" + ec.message() + ")");
  }
  committed_ = true;
}

std::string scenario_yaml_text(const Scenario& scenario) {
  return std::string(run_folder::kScenarioComment) + to_yaml(scenario);
}

// ------------------------------------------------------ perimeter run

namespace {
RunFolderWriter::Options run_options(const Scenario& scenario, TrajectoryFormat trajectory) {
  RunFolderWriter::Options o;
  o.trajectory = trajectory;
  o.vehicle_state = scenario.model == config::Model::quadrotor;
  for (const auto& r : scenario.robots) o.ids.push_back(r.id);
  return o;
}
}  // namespace

RunWriter::RunWriter(std::filesystem::path dir, const Scenario& scenario, std::size_t log_every,
                     TrajectoryFormat trajectory)
    : scenario_(scenario), log_every_(log_every == 0 ? 1 : log_every), last_step_(scenario.simulation.steps()),
      files_(std::move(dir), run_options(scenario, trajectory)) {}

void RunWriter::on_state(std::size_t k, double t, const sim::SwarmView& view, const metrics::StepMetrics& m) {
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
  if (files_.writes_trajectory()) {
    const auto pos = view.positions;
    const auto vel = view.velocities;
    const auto out = view.outputs;
    const std::size_t n = view.robots.size();
    ids_.resize(n);
    states_.resize(n);
    fields_.resize(n * run_folder::kTrajectoryFields);
    double* p = fields_.data();
    for (std::size_t i = 0; i < n; ++i, p += run_folder::kTrajectoryFields) {
      ids_[i] = view.robots[i].id;
      states_[i] = out[i].state;
      const double row[run_folder::kTrajectoryFields] = {pos[i].x(), pos[i].y(), pos[i].z(), vel[i].x(),
                                                         vel[i].y(), vel[i].z(), out[i].alpha1, out[i].alpha2,
                                                         out[i].phi, out[i].lambda, out[i].rho};
      std::copy(row, row + run_folder::kTrajectoryFields, p);
    }
    files_.write_frame(t, k, ids_, fields_, states_);
    if (!view.vehicles.empty()) {
      constexpr std::size_t F = run_folder::kVehicleStateFields;
      vehicle_fields_.resize(n * F);
      double* v = vehicle_fields_.data();
      for (std::size_t i = 0; i < n; ++i, v += F) {
        const std::array<double, F> row = vehicle_fields(view.vehicles[i]);
        std::copy(row.begin(), row.end(), v);
      }
      files_.write_vehicle_frame(t, ids_, vehicle_fields_);
    }
  }
  files_.write_metrics(t, m);
}

void RunWriter::commit(const metrics::RunSummary& summary, double wall_seconds,
                       std::span<const sim::VehicleTracking> vehicles) {
  files_.commit(scenario_yaml_text(scenario_), summary_json(scenario_, summary, wall_seconds, vehicles));
}

// ------------------------------------------------------- summary.json

namespace {

// summary.json's "surveillance" (metrics/surveillance.hpp, docs/run_folder.md):
// every figure finite or null (null: not defined, e.g. no idle time yet).
nlohmann::ordered_json surveillance_object(const metrics::SurveillanceSummary& w) {
  using nlohmann::ordered_json;
  auto opt = [](const std::optional<double>& v) {
    return v && std::isfinite(*v) ? ordered_json(*v) : ordered_json(nullptr);
  };
  auto list = [&](const std::vector<std::optional<double>>& v) {
    ordered_json a = ordered_json::array();
    for (const auto& x : v) a.push_back(opt(x));
    return a;
  };
  ordered_json j;
  j["bins"] = w.bins;
  j["every"] = w.every;
  j["watch_distance"] = w.watch_distance;
  j["length"] = w.length;
  j["from"] = opt(w.from);
  j["to"] = w.to;
  j["max_idle"] = opt(w.max_idle);
  j["mean_idle"] = opt(w.mean_idle);
  j["ideal_idle"] = opt(w.ideal_idle);
  j["mean_speed"] = opt(w.mean_speed);
  j["open_bins"] = w.open_bins;
  j["max_open_idle"] = opt(w.max_open_idle);
  j["gap_max_ratio"] = opt(w.gap_max_ratio);
  j["gap_min_ratio"] = opt(w.gap_min_ratio);
  j["worst_gap_max_ratio"] = opt(w.worst_gap_max_ratio);
  j["worst_gap_min_ratio"] = opt(w.worst_gap_min_ratio);
  j["bin_max_idle"] = list(w.bin_max_idle);
  j["bin_mean_idle"] = list(w.bin_mean_idle);
  return j;
}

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
  // Robots with V_i above the tolerance at the end, and why (issue 18).
  j["non_converged_count"] = s.non_converged_count ? ordered_json(*s.non_converged_count) : ordered_json(nullptr);
  ordered_json stuck = ordered_json::array();
  for (const metrics::NonConvergedRobot& r : s.non_converged) {
    ordered_json e;
    e["id"] = r.id;
    e["reason"] = metrics::to_string(r.reason);
    e["V"] = r.V;
    e["tail_V"] = r.tail_V;
    e["speed"] = r.speed;
    e["position"] = {r.position.x(), r.position.y(), r.position.z()};
    stuck.push_back(e);
  }
  j["non_converged"] = stuck;
  if (s.surveillance) j["surveillance"] = surveillance_object(*s.surveillance);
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
  if (sc && !sc->notes.empty()) j["notes"] = sc->notes;  // only then: other run folders keep their bytes
  return j;
}

}  // namespace

std::string summary_json(const Scenario& sc, const metrics::RunSummary& s, double wall_seconds,
                         std::span<const sim::VehicleTracking> vehicles) {
  return json_text(summary_object(&sc, s, sc.robots, sc.simulation.dt, wall_seconds, vehicles));
}

std::string run_summary_json(const metrics::RunSummary& s, std::span<const config::RobotSpec> robots, double dt,
                             double wall_seconds) {
  return json_text(summary_object(nullptr, s, robots, dt, wall_seconds, {}));
}

}  // namespace perimeter::io
