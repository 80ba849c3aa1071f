// SPDX-License-Identifier: MIT
#pragma once

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "perimeter/io/scenario.hpp"
#include "perimeter/io/trajectory_bin.hpp"
#include "perimeter/metrics/run_metrics.hpp"
#include "perimeter/sim/simulation.hpp"

namespace perimeter::io {

/// Formats a double so that it reads back to the same double (shortest
/// round-trip form); "-0" keeps its sign.
std::string format_double(double v);

/// Writes a run folder (DESIGN.md): trajectory.csv (or trajectory.bin, or
/// no trajectory: `trajectory`), metrics.csv, summary.json, scenario.yaml.
/// Files are written under temporary names and renamed only by commit(), so
/// that a run that fails leaves no half-written result that looks whole; the
/// destructor removes what was not committed. commit() also removes a
/// trajectory file of the other format left in the folder by an older run.
class RunWriter final : public sim::StepObserver {
 public:
  /// Creates `dir` if needed. Rows are written at steps 0, K, 2K, ... and at
  /// the last step (log_every = K >= 1). Throws perimeter::InputError when
  /// the folder cannot be written.
  RunWriter(std::filesystem::path dir, const Scenario& scenario, std::size_t log_every,
            TrajectoryFormat trajectory = TrajectoryFormat::csv);
  ~RunWriter() override;
  RunWriter(const RunWriter&) = delete;
  RunWriter& operator=(const RunWriter&) = delete;

  /// trajectory's vx, vy, vz are view.velocities: the command v for
  /// kinematic robots, the true velocity for quadrotors.
  void on_state(std::size_t k, double t, const sim::SwarmView& view, const metrics::StepMetrics& m) override;

  /// Writes summary.json and scenario.yaml and renames every file into place.
  /// `vehicles` (quadrotor runs): per-vehicle tracking figures for summary.json.
  void commit(const metrics::RunSummary& summary, double wall_seconds,
              std::span<const sim::VehicleTracking> vehicles = {});

  /// The steps whose per-robot view on_state() reads, for sim::run():
  /// every log_every-th (and the last), or 0 (never) when no trajectory file
  /// is written (metrics rows come from the step's metrics alone).
  std::size_t view_every() const noexcept { return format_ == TrajectoryFormat::none ? 0 : log_every_; }

  /// Optional progress reporting (a line on a terminal).
  void set_progress(bool enabled) { progress_ = enabled; }

 private:
  std::filesystem::path dir_;
  const Scenario& scenario_;
  std::size_t log_every_;
  std::size_t last_step_;
  TrajectoryFormat format_;
  std::FILE* trajectory_ = nullptr;                 // csv
  std::unique_ptr<TrajectoryBinWriter> binary_;     // binary
  std::vector<double> frame_;                       // binary: one frame's values
  std::vector<int> binary_ids_;                     // binary: the ids of every frame, in order
  std::FILE* metrics_ = nullptr;
  bool committed_ = false;
  bool progress_ = false;
  std::chrono::steady_clock::time_point progress_start_{};  // step 0: for the rate and time left
  std::string buffer_;
};

/// Throws perimeter::InputError unless `dir` is a folder holding the
/// scenario.yaml that `perimeter run` writes into every run folder: "DIR: not
/// a folder" or "DIR: not a run folder (no scenario.yaml ...)". plot,
/// export and view call it first.
void check_run_folder(const std::filesystem::path& dir);

/// summary.json's content (also used by the CLI's printed summary).
/// With `vehicles` (a quadrotor run) it adds "physics_steps",
/// "vehicle_steps_per_second" (vehicle physics steps per wall second) and
/// "vehicles": per vehicle max and RMS |v_cmd - qdot| [m/s], max tilt [deg]
/// and rotor saturation time [s].
std::string summary_json(const Scenario& scenario, const metrics::RunSummary& s, double wall_seconds,
                         std::span<const sim::VehicleTracking> vehicles = {});

/// The run's own figures in summary.json's form, for a run without a
/// scenario (Python's run of a swarm): no "scenario", "model",
/// "convergence_tolerance" or "warnings". `robots` names the collision pairs.
std::string run_summary_json(const metrics::RunSummary& s, std::span<const config::RobotSpec> robots, double dt,
                             double wall_seconds);

}  // namespace perimeter::io
