// SPDX-License-Identifier: MIT
#pragma once
// The data the figures of `perimeter plot` draw, prepared from a run folder
// in C++ (fast on 10^4-robot runs) for the plotting script
// (tools/plot/perimeter_plot.py), which only draws.

#include <cstddef>
#include <filesystem>
#include <vector>

#include "perimeter/io/run_folder.hpp"
#include "perimeter/io/scenario.hpp"
#include "perimeter/report/curve_trace.hpp"

namespace perimeter::report {

struct PlotDataOptions {
  std::size_t max_frames = 1500;        ///< trajectory frames kept (evenly strided, last kept)
  std::size_t max_metrics_rows = 4000;  ///< metrics rows kept (strided; last and min-distance rows kept)
  std::size_t max_robots = 24;          ///< robots drawn one by one when the team is larger than all_robots_up_to
  std::size_t all_robots_up_to = 64;    ///< teams up to this size are drawn whole
  /// Re-derive the emergency stops from positions even when the folder
  /// recorded the robots' states (modulation_state.csv): older folders'
  /// path, for comparing the two.
  bool rederive_states = false;
  /// Where curve.csv goes (empty: RUN_DIR, beside the figures).
  std::filesystem::path out_dir;
  /// info.json and metrics.csv only (the overlay of several runs): no
  /// trajectory pass, no curve.csv, no idle.csv.
  bool metrics_only = false;
};

struct PlotDataInfo {
  std::size_t robots = 0;              ///< team size
  std::vector<int> drawn_ids;          ///< robots in paths.csv
  std::size_t frames = 0;              ///< frames in trajectory.csv
  std::size_t frame_stride = 1;
  std::size_t metrics_rows = 0;        ///< rows in metrics.csv
  std::size_t curve_points = 0;        ///< rows of curve.csv
  bool states_recorded = false;        ///< the states came from modulation_state.csv
  bool has_trajectory = true;          ///< false: a `--trajectory none` run (no paths.csv, team.csv)
  bool vehicles = false;               ///< vehicles.csv written (a quadrotor run's vehicle_state.csv)
};

/// Emergency stop of robot i (theta < 1, Def. 4 and eq. (5)), recomputed
/// from logged positions: some robot j detected (Delta_ij <= R_i, Def. 1)
/// lies closer than 2 r~ + eps, where delta*_ij < 1.
/// Returns one flag per position; linear time in N (spatial hash).
std::vector<bool> emergency_flags(const std::vector<Vec3>& positions, const std::vector<double>& sensing_radius,
                                  double augmented_radius, double epsilon);

/// One frame's robots in each state: emergency stop (theta < 1, Def. 4 and
/// eq. (5)) and yielding (theta = 1 and some xi < 1: a neighbour with
/// priority, Def. 6).
struct FrameStates {
  std::vector<bool> emergency;
  std::vector<bool> yielding;
  bool recorded = false;  ///< from the rows' recorded ModulationState, not re-derived
};

/// The states of one frame's rows: the ModulationState the controller
/// recorded (modulation_state.csv) when the rows carry it and `rederive` is
/// false; else (folders written before it existed) re-derived:
/// emergency_flags() from the positions (`sensing`: each row's R_i), and
/// yielding where phi, lambda or rho < 1 without an emergency stop.
void frame_states(std::span<const io::TrajectoryRow> rows, const std::vector<double>& sensing,
                  double augmented_radius, double epsilon, bool rederive, FrameStates& out);

/// Reads RUN_DIR (scenario.yaml, metrics.csv, trajectory.csv), writes
/// RUN_DIR/curve.csv (Gamma traced over the robots' extent, see
/// curve_trace.hpp) and, into `data_dir`: info.json (team and control
/// parameters, what was decimated), metrics.csv (decimated), paths.csv
/// (`t,id,x,y,z,phi,lambda,rho,estop` for the drawn robots), team.csv
/// (`t,emergency,yielding`: robots in each state, whole team; frame_states()).
/// info.json's "states" says whether they were "recorded" or "re-derived".
/// A quadrotor run's vehicle_state.csv gives vehicles.csv
/// (`t,id,tilt_deg,thrust,velocity_error,position_error`, drawn robots, the
/// same frames) and info.json's "vehicles": true and "weight" (m g [N]).
/// A folder without a trajectory (`perimeter run --trajectory none`) gets
/// info.json's "trajectory": false, no paths.csv nor team.csv, and Gamma
/// traced about the team's starts. Throws
/// perimeter::InputError for a missing or malformed run folder.
PlotDataInfo prepare_plot_data(const std::filesystem::path& run_dir, const std::filesystem::path& data_dir,
                               const PlotDataOptions& options = {});

/// The box searched for Gamma: the robots' (x, y) extent over the run
/// (`lo`, `hi`), grown by 25% and 0.5 m on each side.
TraceBox trace_box_for(const Vec3& lo, const Vec3& hi);

}  // namespace perimeter::report
