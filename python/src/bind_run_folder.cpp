// SPDX-License-Identifier: MIT
// The run folder's reader for Python (io/run_folder.hpp): trajectory.bin
// and trajectory.csv into numpy arrays that Python owns (perimeter.read_trajectory
// wraps it).
#include <cmath>
#include <cstring>
#include <filesystem>
#include <optional>

#include "common.hpp"
#include "perimeter/io/run_folder.hpp"

namespace perimeter::python {

namespace {

// (t (F,), step (F,) uint64, ids (N,) int32, data (F, N, 11)), every array
// freshly allocated and writable; errors are InputError naming the file.
py::tuple read_trajectory_bin(const std::string& path) {
  io::TrajectoryBinReader reader(path);
  const auto f = static_cast<py::ssize_t>(reader.frames());
  const auto n = static_cast<py::ssize_t>(reader.robots());
  constexpr auto fields = static_cast<py::ssize_t>(io::run_folder::kTrajectoryFields);
  py::array_t<double> t(f);
  py::array_t<std::uint64_t> step(f);
  py::array_t<std::int32_t> ids(n);
  py::array_t<double> data({f, n, fields});
  std::memcpy(ids.mutable_data(), reader.ids().data(), static_cast<std::size_t>(n) * sizeof(std::int32_t));
  io::TrajectoryFrame frame;
  double* out = data.mutable_data();
  for (py::ssize_t k = 0; k < f; ++k) {
    reader.read_frame(static_cast<std::size_t>(k), frame);
    t.mutable_data()[k] = frame.t;
    step.mutable_data()[k] = frame.step;
    std::memcpy(out + k * n * fields, frame.values.data(), frame.values.size() * sizeof(double));
  }
  return py::make_tuple(t, step, ids, data);
}

// What a run folder records beside its trajectory, per frame and robot:
// modulation_state.csv (the controller's ModulationState, uint8 (F, N)) and
// vehicle_state.csv (quadrotor runs, (F, N, 18)), merged row by row by the
// run folder's one reader (io::for_each_frame with FrameOptions). None for
// a file the folder does not have.
struct Extras {
  std::vector<std::uint8_t> states;
  std::vector<double> vehicles;
  bool want_states = false, want_vehicles = false;
  void add(std::span<const io::TrajectoryRow> rows) {
    for (const auto& r : rows) {
      if (want_states) states.push_back(static_cast<std::uint8_t>(r.state.value_or(control::ModulationState::free)));
      if (want_vehicles && r.vehicle) vehicles.insert(vehicles.end(), r.vehicle->begin(), r.vehicle->end());
    }
  }
  py::object states_array(py::ssize_t f, py::ssize_t n) const {
    if (!want_states) return py::none();
    if (states.size() != static_cast<std::size_t>(f * n)) throw InputError("modulation_state.csv: not one row per trajectory row");
    py::array_t<std::uint8_t> a({f, n});
    std::copy(states.begin(), states.end(), a.mutable_data());
    return a;
  }
  py::object vehicles_array(py::ssize_t f, py::ssize_t n) const {
    if (!want_vehicles) return py::none();
    constexpr auto F = static_cast<py::ssize_t>(io::run_folder::kVehicleStateFields);
    if (vehicles.size() != static_cast<std::size_t>(f * n * F)) throw InputError("vehicle_state.csv: not one row per trajectory row");
    py::array_t<double> a({f, n, F});
    std::copy(vehicles.begin(), vehicles.end(), a.mutable_data());
    return a;
  }
};

io::FrameOptions extras_of(const std::filesystem::path& folder, Extras& x) {
  io::FrameOptions o;
  if (folder.empty()) return o;
  if (const auto s = io::find_modulation_state(folder)) {
    o.states = *s;
    x.want_states = true;
  }
  if (const auto v = io::find_vehicle_state(folder)) {
    o.vehicles = *v;
    x.want_vehicles = true;
  }
  return o;
}

// trajectory.csv through the run folder's one reader (io::for_each_frame):
// the same tuple; step = round(t / dt) with dt of the folder's scenario.yaml
// (`dt`: none when the file is read outside a run folder, step is None);
// the folder's side files merged in the same pass (Extras).
py::tuple read_trajectory_csv(const std::filesystem::path& path, std::optional<double> dt, const io::FrameOptions& opts,
                              Extras& extras) {
  std::vector<double> t, values;
  std::vector<std::int32_t> ids;
  constexpr std::size_t fields = io::run_folder::kTrajectoryFields;
  {
    py::gil_scoped_release nogil;
    io::for_each_frame(
        path,
        [&](double ft, std::span<const io::TrajectoryRow> rows) {
          if (t.empty()) {
            for (const auto& r : rows) ids.push_back(r.id);
          }
          t.push_back(ft);
          for (const auto& r : rows) {
            const double row[fields] = {r.q.x(), r.q.y(), r.q.z(), r.v.x(), r.v.y(), r.v.z(),
                                        r.alpha1, r.alpha2, r.phi, r.lambda, r.rho};
            values.insert(values.end(), row, row + fields);
          }
          extras.add(rows);
          return true;
        },
        opts);
  }
  const auto f = static_cast<py::ssize_t>(t.size());
  const auto n = static_cast<py::ssize_t>(ids.size());
  py::array_t<double> ta(f);
  py::array_t<std::int32_t> ida(n);
  py::array_t<double> data({f, n, static_cast<py::ssize_t>(fields)});
  std::copy(t.begin(), t.end(), ta.mutable_data());
  std::copy(ids.begin(), ids.end(), ida.mutable_data());
  std::copy(values.begin(), values.end(), data.mutable_data());
  py::object step = py::none();
  if (dt) {
    py::array_t<std::uint64_t> sa(f);
    for (py::ssize_t k = 0; k < f; ++k) sa.mutable_data()[k] = static_cast<std::uint64_t>(std::llround(t[k] / *dt));
    step = sa;
  }
  return py::make_tuple(ta, step, ida, data);
}

// read_trajectory: a run folder (its trajectory.bin or trajectory.csv, as
// plot, export and view find it) or a trajectory file. Returns (file, t,
// step, ids, data, states, vehicles): the last two from the folder's
// modulation_state.csv and vehicle_state.csv (None without them, and for a
// trajectory file given by its path).
py::tuple read_trajectory(const std::string& where) {
  namespace fs = std::filesystem;
  const fs::path p(where);
  std::error_code ec;
  if (!fs::exists(p, ec)) {
    throw InputError(where + ": not a run folder: no such file or folder (expected a run folder written by "
                     "`perimeter run` or perimeter.run(..., out=DIR), or its trajectory.csv or trajectory.bin)");
  }
  fs::path file = p, folder;
  if (fs::is_directory(p, ec)) {
    io::check_run_folder(p);     // "DIR: not a run folder: it has no scenario.yaml ..."
    file = io::find_trajectory(p);  // "DIR: no trajectory.csv nor trajectory.bin (a run with --trajectory none? ...)"
    folder = p;
  }
  Extras extras;
  const io::FrameOptions opts = extras_of(folder, extras);
  py::tuple r;
  if (file.extension() == ".bin") {
    r = read_trajectory_bin(file.string());
    if (extras.want_states || extras.want_vehicles) {  // the side files, checked against the frames
      py::gil_scoped_release nogil;
      io::for_each_frame(
          file,
          [&](double, std::span<const io::TrajectoryRow> rows) {
            extras.add(rows);
            return true;
          },
          opts);
    }
  } else {
    std::optional<double> dt;
    const fs::path scenario = file.parent_path() / io::run_folder::kScenarioYaml;
    if (fs::is_regular_file(scenario, ec)) dt = io::load_scenario_file(scenario.string()).simulation.dt;
    r = read_trajectory_csv(file, dt, opts, extras);
  }
  const auto f = static_cast<py::ssize_t>(py::len(r[0]));
  const auto n = static_cast<py::ssize_t>(py::len(r[2]));
  return py::make_tuple(file.string(), r[0], r[1], r[2], r[3], extras.states_array(f, n), extras.vehicles_array(f, n));
}

}  // namespace

void bind_run_folder(py::module_& m) {
  m.def("_read_trajectory_bin", &read_trajectory_bin, py::arg("path"),
        "trajectory.bin read by the C++ reader (io::TrajectoryBinReader): (t, step, ids, data (F, N, 11)), "
        "writable arrays. perimeter.read_trajectory wraps it.");
  m.def("_read_trajectory", &read_trajectory, py::arg("path"),
        "A run folder's trajectory (trajectory.bin or trajectory.csv) or a trajectory file, read by the C++\n"
        "run-folder reader: (file, t, step or None, ids, data (F, N, 11), states (F, N) uint8 or None,\n"
        "vehicles (F, N, 18) or None). perimeter.read_trajectory wraps it.");
  py::module_ schema = m.def_submodule("_run_folder", "The run folder's schema (io/run_folder_schema.hpp).");
  py::list fields;
  for (const char* f : io::run_folder::kTrajectoryFieldNames) fields.append(f);
  schema.attr("TRAJECTORY_FIELDS") = py::tuple(fields);
  py::list vfields;  // vehicle_state.csv's columns after t and id
  for (std::size_t k = 2; k < io::run_folder::kVehicleStateColumns.size(); ++k) {
    vfields.append(io::run_folder::kVehicleStateColumns[k]);
  }
  schema.attr("VEHICLE_FIELDS") = py::tuple(vfields);
  schema.attr("TRAJECTORY_BIN") = io::run_folder::kTrajectoryBin;
  schema.attr("TRAJECTORY_CSV") = io::run_folder::kTrajectoryCsv;
  schema.attr("MODULATION_STATE_CSV") = io::run_folder::kModulationStateCsv;
}

}  // namespace perimeter::python
