// SPDX-License-Identifier: MIT
#pragma once
// The run folder's schema (DESIGN.md "Run folder", docs/run_folder.md), in
// one place: its file names, the columns of its CSV files in their order,
// the layout constants of trajectory.bin and the fields of summary.json.
// The writer (run_folder.hpp: RunFolderWriter, RunWriter), the readers
// (for_each_frame, read_metrics_csv, read_summary_json) and the Python
// bindings take them from here; nothing else spells them.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace perimeter::io::run_folder {

// ---------------------------------------------------------------- files
inline constexpr const char* kTrajectoryCsv = "trajectory.csv";
inline constexpr const char* kTrajectoryBin = "trajectory.bin";
inline constexpr const char* kMetricsCsv = "metrics.csv";
inline constexpr const char* kSummaryJson = "summary.json";
inline constexpr const char* kScenarioYaml = "scenario.yaml";
/// The fleet runtime's world only: agent modes, watchdog stops.
inline constexpr const char* kEventsCsv = "events.csv";
/// Each robot's ModulationState (free, yielding, emergency) at every logged
/// row of the trajectory, written beside either trajectory file since
/// issue 15 (docs/run_folder.md); older folders have none.
inline constexpr const char* kModulationStateCsv = "modulation_state.csv";
/// Quadrotor runs only: each vehicle's attitude, thrusts, velocity command
/// and tracking errors at every logged row of the trajectory (issue 18,
/// docs/run_folder.md); kinematic runs and older folders have none.
inline constexpr const char* kVehicleStateCsv = "vehicle_state.csv";

/// The first line of scenario.yaml as `perimeter run` writes it.
inline constexpr const char* kScenarioComment =
    "# Resolved scenario of this run: defaults applied, generators expanded.\n";

// -------------------------------------------------------------- columns
/// trajectory.csv (DESIGN.md): t, id, then the per-robot fields.
inline constexpr std::array<const char*, 13> kTrajectoryColumns = {
    "t", "id", "x", "y", "z", "vx", "vy", "vz", "alpha1", "alpha2", "phi", "lambda", "rho"};
/// The per-robot fields of a trajectory row: trajectory.csv's columns after
/// t and id, and trajectory.bin's fields, in this order.
inline constexpr std::size_t kTrajectoryFields = 11;
inline constexpr std::array<const char*, kTrajectoryFields> kTrajectoryFieldNames = {
    "x", "y", "z", "vx", "vy", "vz", "alpha1", "alpha2", "phi", "lambda", "rho"};
/// Index of phi in a row's fields (lambda, rho follow).
inline constexpr std::size_t kPhiField = 8;
/// metrics.csv (DESIGN.md); min_distance and min_clearance may be empty.
/// The first kMetricsRequiredColumns are DESIGN.md's; the surveillance
/// columns (metrics/surveillance.hpp, docs/run_folder.md) were appended by
/// issue 16 and may be empty (a gap with no robot on watch, a run folder of
/// the fleet world) or absent (an older folder).
inline constexpr std::array<const char*, 8> kMetricsColumns = {
    "t", "W", "min_distance", "min_clearance", "sum_speed", "max_idle", "gap_max_ratio", "gap_min_ratio"};
inline constexpr std::size_t kMetricsRequiredColumns = 5;
/// events.csv (world runs).
inline constexpr std::array<const char*, 4> kEventsColumns = {"t", "id", "event", "detail"};
/// modulation_state.csv: rows in trajectory order (the same t and id as the
/// trajectory's row); state is free, yielding or emergency
/// (control::ModulationState).
inline constexpr std::array<const char*, 3> kModulationStateColumns = {"t", "id", "state"};

/// vehicle_state.csv: rows in trajectory order (the same t and id as the
/// trajectory's row), then the sim::VehicleSample fields: the attitude
/// quaternion (x, y, z, w; w >= 0), the body rates [rad/s], the collective
/// thrust and the four rotor thrusts [N], the velocity command [m/s], the
/// tracking errors |v_cmd - qdot| [m/s] and |q_d - q| [m], and the tilt [deg].
inline constexpr std::size_t kVehicleStateFields = 18;
inline constexpr std::array<const char*, 2 + kVehicleStateFields> kVehicleStateColumns = {
    "t",  "id", "qx", "qy", "qz", "qw", "wx", "wy", "wz", "thrust", "f1", "f2", "f3", "f4",
    "vx_cmd", "vy_cmd", "vz_cmd", "velocity_error", "position_error", "tilt_deg"};

/// summary.json: the fields DESIGN.md promises ("at least"), in the order
/// the writer emits them among the others.
inline constexpr std::array<const char*, 10> kSummaryRequiredFields = {
    "converged",      "deadlock", "initial_W", "final_W", "min_distance", "min_clearance", "collisions",
    "steps", "wall_seconds", "robot_steps_per_second"};

/// "a,b,c\n": the header line of a CSV file of these columns.
template <std::size_t N>
std::string header_line(const std::array<const char*, N>& columns) {
  std::string s;
  for (const char* c : columns) {
    if (!s.empty()) s.push_back(',');
    s.append(c);
  }
  s.push_back('\n');
  return s;
}

// ---------------------------------------------------- trajectory.bin, v1
// All numbers little-endian (docs/run_folder.md has the table):
//
//   offset  size      field
//   0       8         magic "PERIMTRJ"
//   8       4  u32    version (1)
//   12      4  u32    header_size H: offset of frame 0 (a multiple of 8)
//   16      8  u64    robots N
//   24      8  u64    frames F (written at close; 2^64-1 while being written)
//   32      8  u64    frame_size = 16 + 88 N
//   40      4  u32    field_count (11)
//   44      4  u32    field_name_size (16)
//   48      11 x 16   field names, ASCII, NUL-padded: kTrajectoryFieldNames
//   224     4 N i32   robot ids, in the order of every frame's rows
//   ...               zero padding up to H
//   H + k frame_size: t (f64) [s], step (u64), N x 11 f64 row-major (robot-major)
inline constexpr char kTrajectoryMagic[8] = {'P', 'E', 'R', 'I', 'M', 'T', 'R', 'J'};
inline constexpr std::uint32_t kTrajectoryVersion = 1;
inline constexpr std::size_t kTrajectoryFieldNameSize = 16;
inline constexpr std::size_t kTrajectoryFixedHeader = 48;
inline constexpr std::size_t kTrajectoryNamesEnd =
    kTrajectoryFixedHeader + kTrajectoryFields * kTrajectoryFieldNameSize;  // 224
/// Frame count while the file is being written (never a valid count).
inline constexpr std::uint64_t kTrajectoryUnfinished = ~std::uint64_t{0};

}  // namespace perimeter::io::run_folder
