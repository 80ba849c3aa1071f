// SPDX-License-Identifier: MIT
#pragma once
// The run folder (DESIGN.md "Run folder", docs/run_folder.md): its one
// writer and its one reader. The schema (file names, columns, the binary
// layout, summary fields) is run_folder_schema.hpp; trajectory.bin's codec
// is trajectory_bin.hpp. `perimeter run` (RunWriter), the fleet runtime's
// world (RunFolderWriter), plot, export, view and Python use these.
//
// Writing: run_folder_write.cpp. Reading: run_folder_read.cpp. CSV columns
// are found by header name, so that files with added columns read.

#include <array>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "perimeter/control/controller.hpp"
#include "perimeter/core/types.hpp"
#include "perimeter/io/run_folder_schema.hpp"
#include "perimeter/io/scenario.hpp"
#include "perimeter/io/trajectory_bin.hpp"
#include "perimeter/metrics/run_metrics.hpp"
#include "perimeter/sim/simulation.hpp"

namespace perimeter::io {

/// "free", "yielding", "emergency": modulation_state.csv's words.
const char* modulation_state_name(control::ModulationState s) noexcept;

// ================================================================ writing

/// The files of one run folder, written under temporary names (NAME.partial)
/// and renamed only by commit(), so that a run that fails leaves no
/// half-written result that looks whole; the destructor removes what was not
/// committed. commit() also removes files of the schema this run did not
/// write (the other trajectory format, a modulation state file, events)
/// left in the folder by an older run: readers take what the folder holds.
/// A vehicle's vehicle_state.csv fields, in run_folder::kVehicleStateColumns'
/// order after t and id (the one row layout of `perimeter run` and `world`).
std::array<double, run_folder::kVehicleStateFields> vehicle_fields(const sim::VehicleSample& s) noexcept;

class RunFolderWriter {
 public:
  struct Options {
    TrajectoryFormat trajectory = TrajectoryFormat::csv;
    /// modulation_state.csv beside the trajectory (none without a trajectory).
    bool modulation_state = true;
    /// vehicle_state.csv beside the trajectory (quadrotor runs; none
    /// without a trajectory).
    bool vehicle_state = false;
    /// events.csv (the world's).
    bool events = false;
    /// trajectory.bin's ids when no frame is ever written (a header only).
    std::vector<int> ids;
  };

  /// Creates `dir` if needed. Throws perimeter::InputError when the folder
  /// cannot be written.
  RunFolderWriter(std::filesystem::path dir, Options options);
  ~RunFolderWriter();
  RunFolderWriter(const RunFolderWriter&) = delete;
  RunFolderWriter& operator=(const RunFolderWriter&) = delete;

  bool writes_trajectory() const noexcept { return options_.trajectory != TrajectoryFormat::none; }

  /// One logged frame of ids.size() robots: `fields` holds 11 values per
  /// robot (run_folder::kTrajectoryFieldNames), row-major; `states` one per
  /// robot (required when Options::modulation_state). A binary trajectory
  /// keeps the first frame's ids: another order is an InputError.
  void write_frame(double t, std::uint64_t step, std::span<const int> ids, std::span<const double> fields,
                   std::span<const control::ModulationState> states = {});
  /// One logged frame's vehicle_state.csv rows (Options::vehicle_state):
  /// `fields` holds run_folder::kVehicleStateFields values per robot, in the
  /// ids' order (the trajectory's frame at the same t).
  void write_vehicle_frame(double t, std::span<const int> ids, std::span<const double> fields);
  /// One row of metrics.csv at time t (a non-finite figure: an empty field).
  void write_metrics(double t, const metrics::StepMetrics& m);
  /// One row of events.csv (commas in `detail` become semicolons).
  void write_event(double t, int id, const std::string& event, const std::string& detail);

  /// Writes scenario.yaml and summary.json (the texts given) and renames
  /// every file into place, summary.json last. Throws perimeter::InputError
  /// when writing failed.
  void commit(const std::string& scenario_yaml, const std::string& summary_json);

  const std::filesystem::path& dir() const noexcept { return dir_; }

 private:
  std::filesystem::path partial(const char* name) const;
  std::filesystem::path dir_;
  Options options_;
  std::FILE* trajectory_ = nullptr;              // csv
  std::unique_ptr<TrajectoryBinWriter> binary_;  // binary
  std::FILE* states_ = nullptr;
  std::FILE* vehicles_ = nullptr;
  std::FILE* metrics_ = nullptr;
  std::FILE* events_ = nullptr;
  bool committed_ = false;
  std::string buffer_, t_text_;
};

/// scenario.yaml's text as `perimeter run` writes it: a comment line, then
/// the resolved scenario (write_yaml).
std::string scenario_yaml_text(const Scenario& scenario);

/// `perimeter run`'s observer: a RunFolderWriter fed by the simulation.
/// Rows are written at steps 0, K, 2K, ... and at the last step
/// (log_every = K >= 1).
class RunWriter final : public sim::StepObserver {
 public:
  RunWriter(std::filesystem::path dir, const Scenario& scenario, std::size_t log_every,
            TrajectoryFormat trajectory = TrajectoryFormat::csv);

  /// trajectory's vx, vy, vz are view.velocities: the command v for
  /// kinematic robots, the true velocity for quadrotors; the modulation
  /// state is view.outputs[i].state; vehicle_state.csv (quadrotor runs
  /// with a trajectory) is view.vehicles.
  void on_state(std::size_t k, double t, const sim::SwarmView& view, const metrics::StepMetrics& m) override;

  /// Writes summary.json and scenario.yaml and renames every file into place.
  /// `vehicles` (quadrotor runs): per-vehicle tracking figures for summary.json.
  void commit(const metrics::RunSummary& summary, double wall_seconds,
              std::span<const sim::VehicleTracking> vehicles = {});

  /// The steps whose per-robot view on_state() reads, for sim::run():
  /// every log_every-th (and the last), or 0 (never) when no trajectory file
  /// is written (metrics rows come from the step's metrics alone).
  std::size_t view_every() const noexcept { return files_.writes_trajectory() ? log_every_ : 0; }

  /// Optional progress reporting (a line on a terminal).
  void set_progress(bool enabled) { progress_ = enabled; }

 private:
  const Scenario& scenario_;
  std::size_t log_every_;
  std::size_t last_step_;
  RunFolderWriter files_;
  bool progress_ = false;
  std::chrono::steady_clock::time_point progress_start_{};  // step 0: for the rate and time left
  std::vector<int> ids_;
  std::vector<double> fields_;
  std::vector<control::ModulationState> states_;
  std::vector<double> vehicle_fields_;
};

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

// ================================================================ reading

/// Throws perimeter::InputError unless `dir` is a folder holding the
/// scenario.yaml that `perimeter run` writes into every run folder: "DIR: not
/// a folder" or "DIR: not a run folder (no scenario.yaml ...)". plot,
/// export and view call it first.
void check_run_folder(const std::filesystem::path& dir);

/// metrics.csv: one row per logged step.
struct MetricsTable {
  std::vector<double> t;                             ///< [s]
  std::vector<double> W;                             ///< eq. (6)
  std::vector<std::optional<double>> min_distance;   ///< [m]; empty field: not set
  std::vector<std::optional<double>> min_clearance;  ///< [m]
  std::vector<double> sum_speed;                     ///< [m/s]
  std::vector<std::optional<double>> max_idle;       ///< [s] (surveillance; empty or absent: not measured)
  std::vector<std::optional<double>> gap_max_ratio;  ///< largest gap / (L / n)
  std::vector<std::optional<double>> gap_min_ratio;  ///< smallest gap / (L / n)
  std::size_t size() const noexcept { return t.size(); }
};

/// Reads DIR/metrics.csv. Throws perimeter::InputError naming the file and
/// line of a malformed row.
MetricsTable read_metrics_csv(const std::filesystem::path& path);

/// summary.json's text, after checking that it is a JSON object holding the
/// fields of run_folder::kSummaryRequiredFields; "" when the file does not
/// exist. Throws perimeter::InputError naming the file and the field.
std::string read_summary_json(const std::filesystem::path& path);

/// summary.json's "surveillance" per bin, placed on Gamma (for plot and view).
struct SurveillanceBins {
  double length = 0.0;                    ///< L [m]
  std::optional<double> from;             ///< the window's start [s]
  std::optional<double> max_idle, mean_idle, ideal_idle;  ///< [s]
  std::vector<double> s;                  ///< bin centres' arc length [m]
  std::vector<Vec3> points;               ///< bin centres on Gamma (curve::ArcLength::of_curve, as the run)
  std::vector<std::optional<double>> max_idle_of;   ///< per bin [s]; empty: open
  std::vector<std::optional<double>> mean_idle_of;  ///< per bin [s]; empty: open
};

/// DIR/summary.json's surveillance bins, with their centres on the scenario's
/// Gamma; empty when the file or the object is absent (an older folder, a
/// curve with no closed loop) or Gamma has no closed loop. Throws
/// perimeter::InputError naming the file and field of a malformed object.
std::optional<SurveillanceBins> read_surveillance_bins(const std::filesystem::path& dir, const curve::Curve& curve);

/// The same from summary.json's text (`where` names it in errors).
std::optional<SurveillanceBins> parse_surveillance_bins(const std::string& summary_text, const curve::Curve& curve,
                                                        const std::string& where);

/// One row of the trajectory.
struct TrajectoryRow {
  int id = 0;
  Vec3 q{0, 0, 0};  ///< position [m]
  Vec3 v{0, 0, 0};  ///< velocity [m/s]
  double alpha1 = 0.0;
  double alpha2 = 0.0;
  double phi = 1.0;
  double lambda = 1.0;
  double rho = 1.0;
  /// The robot's ModulationState as the controller decided it, when the
  /// folder recorded it (modulation_state.csv); none in older folders.
  std::optional<control::ModulationState> state;
  /// A quadrotor's vehicle_state.csv row (FrameOptions::vehicles), in
  /// run_folder::kVehicleStateColumns' order after t and id; none otherwise.
  std::optional<std::array<double, run_folder::kVehicleStateFields>> vehicle;
};

/// DIR/modulation_state.csv when the folder has one.
std::optional<std::filesystem::path> find_modulation_state(const std::filesystem::path& run_dir);

/// DIR/vehicle_state.csv when the folder has one (quadrotor runs).
std::optional<std::filesystem::path> find_vehicle_state(const std::filesystem::path& run_dir);

/// Called once per logged time with every robot's row at that time, in file
/// order; return false to stop reading.
using FrameCallback = std::function<bool(double t, std::span<const TrajectoryRow> rows)>;

/// What for_each_frame() reads besides the trajectory file.
struct FrameOptions {
  /// modulation_state.csv to merge into the rows (empty: none).
  std::filesystem::path states;
  /// vehicle_state.csv to merge into the rows (empty: none).
  std::filesystem::path vehicles;
  /// Frames handed out (by index); the others are still checked but not
  /// decoded where the format allows (trajectory.bin). Empty: every frame.
  std::function<bool(std::size_t frame)> wanted;
};

/// Streams a trajectory: trajectory.csv or, for a path ending in .bin,
/// trajectory.bin, frame by frame. Every frame holds the first frame's
/// robots in the first frame's order, and t increases from frame to frame
/// (as the writer writes them). Returns the number of frames in the file
/// (all of them unless the callback stopped). Throws perimeter::InputError
/// for a malformed file, naming it and the line (frame) and field.
std::size_t for_each_frame(const std::filesystem::path& path, const FrameCallback& callback,
                           const FrameOptions& options = {});

/// The number of frames of a trajectory file (trajectory.bin: its header;
/// trajectory.csv: a checking pass).
std::size_t count_frames(const std::filesystem::path& path);

/// The frames kept by for_each_kept_frame() and the extent of every row read.
struct KeptFrames {
  std::size_t frames = 0;                                              ///< frames in the file
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());   ///< smallest x, y, z of any row
  Vec3 hi = Vec3::Constant(-std::numeric_limits<double>::infinity());  ///< largest
};

/// Streams the trajectory (as for_each_frame) and hands `on_kept` frames 0, stride,
/// 2 stride, ... and always the last one (figures and exports of long runs
/// keep their end). stride >= 1.
KeptFrames for_each_kept_frame(const std::filesystem::path& path, std::size_t stride,
                               const std::function<void(double t, std::span<const TrajectoryRow> rows)>& on_kept,
                               const FrameOptions& options = {});

/// Removes what an earlier `perimeter plot` drew into `dir`: every file
/// that its figures.json lists (plain names only: nothing outside `dir`),
/// figures.json and curve.csv. Called when a run is committed into a
/// folder (its figures would belong to the previous run) and before plot
/// draws again (a figure in a format not asked for this time would stay).
/// Other files are left alone. Returns how many files were removed.
std::size_t remove_previous_figures(const std::filesystem::path& dir);

}  // namespace perimeter::io
